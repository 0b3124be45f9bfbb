"""Fixtures shared by the test files."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from bentknee_gym import WalkerParams, find_gait


@pytest.fixture(scope="session")
def paper_gait():
    """The default walker's period-1 gait (Table 1, k = 8 N m/rad, alpha = 10 deg), searched
    once per session. Its state is read-only: no test can change it under the others."""
    g = find_gait(WalkerParams())
    assert g.found and g.stable
    g.state.setflags(write=False)
    return g


def load_script(name: str):
    """scripts/NAME.py as a module (the scripts are files of a clone, not a package)."""
    path = Path(__file__).resolve().parents[1] / "scripts" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod
