"""The frontier of fixed controllers (agents/controllers/frontier.py, agents/best_fixed.json) and the
benchmark's use of it: the recorded gaits reproduce through `bentknee gait`, the own-gait
baseline walks at its gait's speed, the optimiser on a small problem, --controller, and the
verdicts against the stronger fixed row. The search itself is not run here (minutes)."""

from __future__ import annotations

import json
import math
import shlex
from pathlib import Path

import numpy as np
import pytest

from agents import benchmark as bm
from agents import evaluation as ev
from agents.controllers import frontier as fr
from agents.controllers.fixed import best_fixed_baseline, load_best_fixed
from agents.evaluation.episodes import make_env
from bentknee_gym import WalkerParams, find_gait
from bentknee_gym.cli import main as cli_main
from bentknee_gym.simulator import AnkleTorque

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def bf():
    return load_best_fixed()


@pytest.fixture(scope="module")
def env():
    return make_env()


def test_recorded_frontier_meets_the_issue(bf):
    own, ceil = bf["own_gait"], bf["ceiling"]
    assert own["stable"] and own["floquet_max"] <= fr.STABLE_MAX
    assert own["speed"] >= 1.10
    assert ceil["speed"] >= own["speed"] and ceil["speed"] >= 1.31
    s = bf["search"]
    assert "agents.controllers.frontier" in s["command"] and s["seed"] == 0
    assert s["gaits_evaluated"] > 1000 and 0 < s["wall_time_s"] < 900


@pytest.mark.parametrize("which", ["own_gait", "on_own_gait", "ceiling", "from_start"])
def test_entry_controls_are_what_its_action_does(bf, env, which):
    e = bf[which]
    assert all(-1.0 <= a <= 1.0 for a in e["action"])
    assert env.unwrapped.controls(np.asarray(e["action"], np.float32)) == e["controls"]


@pytest.mark.parametrize("which", ["own_gait", "on_own_gait", "ceiling"])
def test_entry_reproduces_through_the_cli(bf, which, capsys):
    e = bf[which]
    argv = shlex.split(e["gait_command"])
    assert argv[0] == "bentknee"
    assert cli_main(argv[1:]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["found"] and d["stable"] == e["stable"]
    np.testing.assert_allclose(d["state"], e["state"], rtol=0, atol=1e-9)
    assert d["speed"] == pytest.approx(e["speed"], rel=1e-9)
    assert d["floquet_max"] == pytest.approx(e["floquet_max"], rel=1e-6)
    assert d["cost_of_transport"] == pytest.approx(e["cost_of_transport"], rel=1e-9)


def test_front_is_a_front_of_stable_gaits(bf):
    front = bf["front"]
    assert len(front) >= 5
    cots = [p["cost_of_transport"] for p in front]
    speeds = [p["speed"] for p in front]
    assert cots == sorted(cots) and speeds == sorted(speeds) and cots[0] > 0
    assert all(p["floquet_max"] <= fr.STABLE_MAX for p in front)
    assert speeds[-1] == pytest.approx(bf["own_gait"]["speed"], rel=1e-9)


def test_best_fixed_on_its_own_gait_walks_at_its_gait_speed(bf):
    e = bf["on_own_gait"]
    assert e["stable"] and e["speed"] <= bf["own_gait"]["speed"]
    pol = best_fixed_baseline("on_own_gait")
    assert pol.name == "best fixed, on its own gait"
    s = ev.evaluate(pol, ev.nominal(), ev.DEFAULT_EPISODES, ev.DEFAULT_SEED)["summary"]
    assert s["success_rate"] == 1.0
    assert s["walk_speed"] == pytest.approx(e["speed"], rel=2e-3)
    assert s["speed_mean"] == pytest.approx(e["score"]["speed_mean"], rel=1e-9)
    # The same action from everyone's start does not reach that gait (the issue's point).
    plain = best_fixed_baseline("on_own_gait")
    plain.reset_options = None
    s0 = ev.evaluate(plain, ev.nominal(), 5, ev.DEFAULT_SEED)["summary"]
    assert s0["speed_mean"] < 0.9 * s["speed_mean"]


def test_oracle_continuation_lands_on_find_gaits_kicked_gait(env):
    o = fr.GaitOracle(env)
    free = o.solve(fr._action_of(env, 8.0, 10.0, 0.0, 0.15, 0.4), continuation=True)
    p = o.reach(free, fr._action_of(env, 8.0, 10.0, 10.0, 0.15, 0.4))
    assert p is not None and o.n_solves > 5
    c = p.controls
    g = find_gait(WalkerParams(k=c["k"], alpha=c["alpha_lock"]),
                  ankle=AnkleTorque.pulse(c["kick_torque"], c["kick_onset"], c["kick_duration"]))
    np.testing.assert_allclose(p.gait.state, g.state, rtol=0, atol=1e-9)


class _Disk:
    """A toy 'gait map': a gait exists inside the disk |a| < 0.8 only, and its speed is
    a0 + a1, so the best point is on the edge, (0.8, 0.8) / sqrt 2, reachable only by moves
    that stay inside."""

    class P:
        def __init__(self, a):
            self.action = np.asarray(a, float)
            self.speed = float(self.action[0] + self.action[1])

    def __init__(self):
        self.n_solves = 0

    def reach(self, src, target):
        self.n_solves += 1
        t = np.clip(np.asarray(target, float), -1, 1)
        return self.P(t) if np.linalg.norm(t) < 0.8 else None


def test_compass_finds_the_edge_of_the_existence_region():
    o = _Disk()
    p = fr.compass(o, _Disk.P(np.zeros(5)), fr.ceiling_objective,
                   rng=np.random.default_rng(0), max_solves=3000)
    assert p.speed == pytest.approx(0.8 * math.sqrt(2), abs=0.02)
    assert np.linalg.norm(p.action) < 0.8


def test_own_objective_penalises_instability():
    class P:
        speed, floquet_max = 1.0, 0.5
    assert fr.own_objective(P()) == 1.0
    P.floquet_max = 1.2
    assert fr.own_objective(P()) < 0.0 and not fr.is_own(P())


# --controller ------------------------------------------------------------------------------
CONTROLLER_MODULE = '''
import numpy as np

class Zero:
    name = "zero kick-free"
    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return np.zeros(5, np.float32), state

def make():
    return Zero()

not_a_controller = 3
'''


def test_controller_option_loads_any_predict_object(tmp_path, monkeypatch, capsys):
    (tmp_path / "my_ctrl_mod.py").write_text(CONTROLLER_MODULE)
    monkeypatch.syspath_prepend(str(tmp_path))
    c = bm.load_controller("my_ctrl_mod:make")
    assert c.name == "zero kick-free"
    ep = ev.run_episode(ev.env_for(ev.nominal()), c, seed=ev.DEFAULT_SEED)
    assert not ep["fell"] and ep["distance"] > 5
    for bad in ("my_ctrl_mod", "no_such_module_xyz:make", "my_ctrl_mod:missing",
                "my_ctrl_mod:not_a_controller"):
        with pytest.raises(ValueError, match="--controller"):
            bm.load_controller(bad)
    with pytest.raises(SystemExit) as e:
        bm.main(["--controller", "my_ctrl_mod", "--no-plot", "--out", str(tmp_path)])
    assert e.value.code == 2 and "MODULE:FACTORY" in capsys.readouterr().err


def _row(m, lo, hi):
    return {"speed_mean": m, "speed_ci95": [lo, hi]}


def test_verdicts_use_the_strongest_fixed_row_per_condition():
    names = bm.FIXED_NAMES
    fixed = {"type": "FixedActionPolicy"}
    bench = {"meta": {"conditions": [{"label": "nominal"}, {"label": "push"},
                                     {"label": "mass"}],
                      "controllers": [{"name": "paper", **fixed}, {"name": names[0], **fixed},
                                      {"name": names[1], **fixed},
                                      {"name": "ppo", "type": "SB3Policy"}]},
             "results": {"paper": {"nominal": _row(0.5, 0.49, 0.51), "push": _row(0.1, 0, 0.2),
                                   "mass": _row(0.9, 0.85, 0.95)},
                         names[0]: {"nominal": _row(0.6, 0.59, 0.61), "push": _row(0.5, 0.4, 0.6),
                                    "mass": _row(0.3, 0.2, 0.4)},
                         names[1]: {"nominal": _row(1.1, 1.09, 1.11), "push": _row(0.2, 0.1, 0.3),
                                    "mass": _row(0.3, 0.2, 0.4)},
                         "ppo": {"nominal": _row(1.0, 0.99, 1.01), "push": _row(0.7, 0.65, 0.75),
                                 "mass": _row(0.92, 0.8, 1.0)}}}
    v = {x["condition"]: x for x in bm.verdicts(bench)}
    assert set(x["controller"] for x in v.values()) == {"ppo"}
    assert v["nominal"]["stronger_fixed"] == names[1] and v["nominal"]["verdict"] == "loses"
    assert v["push"]["stronger_fixed"] == names[0] and v["push"]["verdict"] == "beats"
    assert v["mass"]["stronger_fixed"] == "paper" and v["mass"]["verdict"] == "overlaps"


@pytest.mark.parametrize("which", ["own_gait", "ceiling"])
def test_entry_reproduces_through_the_cli_without_a_guess(bf, which, capsys):
    """The plain command (the gait finder's own continuation along the kick) finds the same
    gait: the entry is no artefact of the search's path."""
    e = bf[which]
    argv = shlex.split(e["gait_command"].split(" --guess")[0])
    assert cli_main(argv[1:] + ["--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["found"] and d["speed"] == pytest.approx(e["speed"], rel=1e-9)
    np.testing.assert_allclose(d["state"], e["state"], rtol=0, atol=1e-8)
