"""The compile notice: said once on standard error when numba's cache is cold, never when warm.

The cold/warm test is _jit.kernel_cached, which reads numba's own cache index; it is checked
here on a small kernel of a module written to a temporary folder (compiling it takes a moment),
and end to end in a fresh interpreter whose NUMBA_CACHE_DIR is empty, where making a Walker
says it once (a Walker compiles only its small reset kernel).
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import numba
import pytest

from bentknee_gym import _jit

ROOT = Path(__file__).resolve().parents[1]
NOTICE = "bentknee_gym: compiling"

KERNEL = '''
from bentknee_gym._jit import jit


@jit
def twice(x):
    return 2.0 * x
'''


def _load(path: Path, name: str):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture
def kernel_file(tmp_path, monkeypatch):
    """A cache=True kernel in its own file, cached under an empty NUMBA_CACHE_DIR."""
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path / "cache"))
    path = tmp_path / "tiny_kernel.py"
    path.write_text(KERNEL)
    return path


def test_kernel_cached_reads_numbas_index(kernel_file):
    kernel = _load(kernel_file, "tiny_kernel").twice
    assert not _jit.kernel_cached(kernel)
    assert kernel(1.5) == 3.0
    assert _jit.kernel_cached(kernel)
    # A fresh import of the same source finds it; an edited source does not (numba would
    # compile it again).
    assert _jit.kernel_cached(_load(kernel_file, "tiny_kernel_again").twice)
    kernel_file.write_text(KERNEL.replace("2.0 * x", "x + x"))
    assert not _jit.kernel_cached(_load(kernel_file, "tiny_kernel_edited").twice)


def test_notice_once_when_cold_and_never_when_warm(kernel_file, monkeypatch, capsys):
    kernel = _load(kernel_file, "tiny_kernel").twice
    monkeypatch.setattr(_jit, "_noticed", False)
    assert _jit.notice_if_cold(kernel)
    assert not _jit.notice_if_cold(kernel)  # once per process
    err = capsys.readouterr().err
    assert err.count(NOTICE) == 1 and f"about {_jit.COLD_COMPILE_SECONDS} s" in err
    kernel(1.0)
    monkeypatch.setattr(_jit, "_noticed", False)
    assert not _jit.notice_if_cold(kernel)
    assert capsys.readouterr().err == ""


def test_no_notice_for_the_simulator_once_compiled(paper_gait, monkeypatch, capsys):
    """The session has walked (paper_gait), so walk() is in the cache: nothing is said."""
    from bentknee_gym.simulator import walk
    monkeypatch.setattr(_jit, "_noticed", False)
    assert not _jit.notice_if_cold(walk)
    assert NOTICE not in capsys.readouterr().err


def test_a_walker_on_an_empty_cache_says_it_once(tmp_path):
    code = ("import bentknee_gym as b\n"
            "p = b.WalkerParams()\n"
            "b.Walker(p, [0.2, -0.2, -0.4, -1.0, 1.0, 1.0])\n"
            "b.Walker(p, [0.2, -0.2, -0.4, -1.0, 1.0, 1.0])\n")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path), "PYTHONPATH": str(ROOT)}
    p = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    assert p.stderr.count(NOTICE) == 1, p.stderr
