"""The integrator settings: one frozen object per use, and every default read from it."""

from __future__ import annotations

import dataclasses
import inspect

import pytest

from bentknee_gym import Walker, find_gait, simulate, solver
from bentknee_gym.cli import build_parser
from bentknee_gym.envs._base import WalkerEnvBase
from bentknee_gym.gait import StepMap
from bentknee_gym.solver import ENV, GAIT, SIMULATION, TRAINING, SolverSettings
from bentknee_gym.sweep import SOLVER_DEFAULTS


def _defaults(fn) -> dict:
    sig = inspect.signature(fn)
    return {k: sig.parameters[k].default for k in ("method", "dt", "tol")}


@pytest.mark.parametrize("fn, preset", [(Walker.__init__, SIMULATION), (simulate, SIMULATION),
                                        (find_gait, GAIT), (StepMap.__init__, GAIT),
                                        (WalkerEnvBase.__init__, ENV)])
def test_each_default_is_its_preset(fn, preset):
    assert _defaults(fn) == preset.kwargs()


def test_sweeps_cli_and_train_read_the_presets():
    assert {k: SOLVER_DEFAULTS[k] for k in ("method", "dt", "tol")} == GAIT.kwargs()
    for command, preset in (("gait", GAIT), ("simulate", SIMULATION)):
        ns = build_parser().parse_args([command])
        assert SolverSettings(ns.method, ns.dt, ns.tol) == preset
    train = pytest.importorskip("train")
    assert train.Options().sim_tol == TRAINING.tol
    assert TRAINING == dataclasses.replace(ENV, tol=1e-6)


def test_the_presets_are_distinct_and_frozen():
    presets = [SIMULATION, GAIT, ENV, TRAINING]
    assert len(set(presets)) == 4
    with pytest.raises(dataclasses.FrozenInstanceError):
        GAIT.tol = 1.0  # type: ignore[misc]
    assert solver.GAIT.method == "rk4"  # the step map's smoothness depends on the fixed grid


@pytest.mark.parametrize("kw, name", [({"method": "euler"}, "method"), ({"dt": 0.0}, "dt"),
                                      ({"dt": 1.0}, "dt"), ({"tol": 0.0}, "tol"),
                                      ({"tol": float("nan")}, "tol")])
def test_bad_settings_are_one_line_errors(kw, name):
    with pytest.raises(ValueError, match=rf"^{name} must ") as e:
        SolverSettings(**kw)
    assert "\n" not in str(e.value)
