"""scripts/kick_headroom.py: what room in the kick costs at the lookahead's fast tops."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from conftest import load_script

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def kh():
    return load_script("kick_headroom")


def test_the_top_with_its_own_kick_is_its_gait_and_less_kick_walks_slower(kh):
    """At the kick of the top itself the solved gait is the top's (its speed to 1e-6); with the
    kick a tenth off the face it is slower by more than 0.05 m/s (the claim of the study)."""
    rows = kh.headroom([0.9193], [1.0, 0.9])
    own, less = rows
    assert own["speed"] == pytest.approx(own["top_speed"], abs=1e-6)
    assert less["speed"] is not None and less["speed"] < own["speed"] - 0.05


def test_bad_input_is_one_line_and_exit_2():
    """A kick outside (0, 1] and a top off the chain's last link (the controller's own check):
    one line on stderr, exit status 2, no traceback."""
    for args, says in ((["--kicks", "1.5"], "--kicks"), (["--tops", "0.5"], "top_lock must be in")):
        r = subprocess.run([sys.executable, str(ROOT / "scripts/kick_headroom.py"), *args],
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 2, r.stderr
        lines = [x for x in r.stderr.splitlines() if x.strip() and "compiling" not in x]
        assert len(lines) == 1 and says in lines[0], r.stderr
