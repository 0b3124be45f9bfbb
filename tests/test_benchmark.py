"""agents.benchmark and agents.controllers.fixed: determinism, the paper's gait, the ordering of the
baselines and a random policy, the committed policy, and the report files."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from agents import benchmark as bm
from agents import evaluation as ev
from agents import reports
from bentknee_gym.policies import single_thread
from bentknee_gym.envs import CONTINUOUS_ID, V0_ID
from agents.paths import POLICIES_DIR
from agents.controllers.fixed import (RandomPolicy, best_fixed_baseline, load_best_fixed,
                                      paper_baseline)
from agents.evaluation.episodes import make_env

ROOT = Path(__file__).resolve().parents[1]
single_thread()  # the continuous policy's 2000 calls an episode (see single_thread)

GAIT_SPEED = 0.4909  # bentknee_gym.find_gait(WalkerParams()).speed, README


@pytest.fixture(scope="module")
def paper():
    return paper_baseline()


@pytest.fixture(scope="module")
def best():
    return best_fixed_baseline()


@pytest.fixture(scope="module")
def nominal_scores(paper, best):
    """The benchmark's score on its own nominal episodes (all of them, default seed)."""
    env = make_env(V0_ID, **{})
    rnd = RandomPolicy(env.action_space.shape[0], seed=0)
    out = {}
    for name, pol in (("paper", paper), ("best", best), ("random", rnd)):
        out[name] = ev.evaluate(pol, ev.nominal(), ev.DEFAULT_EPISODES, ev.DEFAULT_SEED)["summary"]
    return out


def test_paper_baseline_is_the_papers_controller(paper):
    env = make_env()
    c = env.unwrapped.controls(paper.action)
    assert c["k"] == 8.0 and c["alpha_lock"] == 10.0 and c["kick_torque"] == 0.0


def test_paper_baseline_reproduces_the_gait_speed(paper):
    from bentknee_gym import WalkerParams, find_gait

    v = find_gait(WalkerParams()).speed
    assert abs(v - GAIT_SPEED) < 1e-4
    # Started exactly on the gait, every step of the benchmark's episode walks at its speed.
    env = make_env(reset_noise_scale=0.0)
    ep = ev.run_episode(env, paper, seed=0)
    assert not ep["fell"]
    speeds = np.array(ep["step_lengths"]) / np.array(ep["periods"])
    np.testing.assert_allclose(speeds, v, rtol=1e-6)
    assert ep["speed"] == pytest.approx(v, rel=2e-3)
    # On the benchmark's nominal (noisy) episodes, the walks that do not fall walk at it too.
    s = ev.evaluate(paper, ev.nominal(), 10, ev.DEFAULT_SEED)["summary"]
    assert s["walk_speed"] == pytest.approx(v, rel=0.01)


def test_benchmark_is_deterministic_for_a_seed(paper, best):
    from agents.controllers.gait_chain_lqr import feedback_baseline

    ctrls = [paper, best, feedback_baseline("common"), feedback_baseline("own")]
    kw = dict(n_episodes=3, seed=123, families=["push", "ground"], verbose=False)
    a = bm.run_benchmark(ctrls, **kw)
    b = bm.run_benchmark(ctrls, **kw)
    assert json.dumps(a["results"], sort_keys=True) == json.dumps(b["results"], sort_keys=True)
    c = bm.run_benchmark(ctrls, **{**kw, "seed": 124})
    assert json.dumps(a["results"], sort_keys=True) != json.dumps(c["results"], sort_keys=True)


def test_continuous_benchmark_is_deterministic_for_a_seed():
    from agents.controllers import profile_lqr as fb

    # The continuous env's rows: its kick profiles, the linear feedback on a profile and the
    # committed continuous policy.
    ctrls = bm.default_controllers(env_id=CONTINUOUS_ID)
    kinds = {type(c).__name__ for c in ctrls}
    assert {"KickProfilePolicy", "ProfileFeedbackPolicy", "SB3Policy"} <= kinds, kinds
    kw = dict(n_episodes=1, seed=123, families=["push"], env_id=CONTINUOUS_ID, verbose=False)
    a = bm.run_benchmark(ctrls, **kw)
    b = bm.run_benchmark(ctrls, **kw)
    assert json.dumps(a["results"], sort_keys=True) == json.dumps(b["results"], sort_keys=True)
    c = bm.run_benchmark(ctrls, **{**kw, "seed": 124})
    assert json.dumps(a["results"], sort_keys=True) != json.dumps(c["results"], sort_keys=True)
    # The non-learned rows (kick profiles, profile feedback) are what the learned policy is
    # judged against.
    assert {v["stronger_fixed"] for v in a["verdicts"]} <= {c.name for c in ctrls
                                                             if type(c).__name__ in
                                                             bm.BASELINE_TYPES}
    assert all(v["controller"] != fb.NAME for v in a["verdicts"])
    assert a["verdicts"]


def test_random_policy_is_deterministic_for_a_seed():
    env = make_env()
    a = ev.run_episode(env, RandomPolicy(5, seed=4), seed=7)
    b = ev.run_episode(env, RandomPolicy(5, seed=4), seed=7)
    assert a == b


def test_best_fixed_at_least_as_fast_as_the_paper(nominal_scores, best):
    p, b = nominal_scores["paper"], nominal_scores["best"]
    assert b["speed_mean"] >= p["speed_mean"]
    # the cache agrees with what the benchmark measures now
    cached = load_best_fixed()["from_start"]["score"]
    assert cached["speed_mean"] == pytest.approx(b["speed_mean"], rel=1e-6), \
        "agents/best_fixed.json is stale: regenerate it (its search.command)"
    assert cached["episodes"] == ev.DEFAULT_EPISODES and cached["bench_seed"] == ev.DEFAULT_SEED


def test_random_policy_scores_below_both(nominal_scores):
    r = nominal_scores["random"]
    assert r["speed_mean"] < nominal_scores["paper"]["speed_mean"]
    assert r["speed_mean"] < nominal_scores["best"]["speed_mean"]
    assert r["success_rate"] < nominal_scores["paper"]["success_rate"]


def test_best_fixed_json_is_regenerable():
    d = load_best_fixed()
    a = d["from_start"]["action"]
    assert len(a) == 5 and all(-1 <= x <= 1 for x in a)
    assert "agents.controllers.frontier" in d["search"]["command"]
    assert d["front"] and all(p["cost_of_transport"] > 0 for p in d["front"])
    speeds = [p["speed"] for p in d["front"]]
    assert speeds == sorted(speeds)  # a front: faster only at a higher cost


def test_statistics():
    m, lo, hi = ev.t_interval([1.0, 2.0, 3.0])
    assert m == 2.0 and lo == pytest.approx(2 - 4.302653 / math.sqrt(3), rel=1e-6)
    assert hi == pytest.approx(2 + 4.302653 / math.sqrt(3), rel=1e-6)
    lo, hi = ev.wilson_interval(10, 10)
    assert hi == pytest.approx(1.0) and 0.69 < lo < 0.73
    eps = [{"speed": 0.5, "fell": False, "mg": 78.48, "distance": 10.0, "sim_time": 20.0,
            "input_energy": 50.0, "positive_work": 60.0, "step_lengths": [0.3],
            "periods": [0.6], "return": 9.0, "fall": None},
           {"speed": 0.1, "fell": True, "mg": 78.48, "distance": 2.0, "sim_time": 4.0,
            "input_energy": 10.0, "positive_work": 12.0, "step_lengths": [0.3],
            "periods": [0.6], "return": 2.0, "fall": "scuff"}]
    s = ev.summarise(eps)
    assert s["success_rate"] == 0.5 and s["falls"] == {"scuff": 1}
    assert s["cost_of_transport"] == pytest.approx(72.0 / (78.48 * 12.0))
    assert s["walk_speed"] == pytest.approx(0.5)


def committed_policies():
    """The benchmark's policies and the recipe's five seeds (agents/policies/seeds/)."""
    return sorted([*POLICIES_DIR.glob("*.zip"), *(POLICIES_DIR / "seeds").glob("*.zip")])


def test_committed_policy_loads_and_walks():
    zips = committed_policies()
    assert zips, f"no policy committed in {POLICIES_DIR}"
    from agents.learning.policy import load_policy

    for z in zips:
        meta = json.loads(z.with_suffix(".json").read_text())
        # PPO's 64x64 zips are 0.15 MB; SAC's (sac_walker_continuous: a 256x256 actor, two
        # critics and their targets, and the Adam states SB3's load requires) 3.1 MB.
        limit = 4_000_000 if meta.get("algo") in ("sac", "td3") else 1_000_000
        assert z.stat().st_size < limit, f"{z} is not small"
        cmds = meta["command"] if isinstance(meta["command"], list) else [meta["command"]]
        assert all("train.py" in c for c in cmds) and "seed" in meta
        pol = load_policy(z)
        assert pol.normalizer is not None  # its VecNormalize statistics came with it
        env_id = meta.get("env_id", V0_ID)  # the continuous policy runs in its own env
        ep = ev.run_episode(ev.env_for(ev.nominal(), env_id), pol, seed=ev.DEFAULT_SEED)
        assert ep["steps"] >= 1 and math.isfinite(ep["speed"]) and ep["distance"] > 0


def test_report_files(tmp_path, paper, best):
    bench = bm.run_benchmark([paper, best], n_episodes=2, seed=5, families=["mass"],
                             verbose=False)
    paths = reports.write_outputs(bench, tmp_path, command="test")
    md = paths["md"].read_text()
    assert "| nominal |" in md and "mass 0.1" in md and "best fixed" in md
    data = json.loads(paths["json"].read_text())
    assert set(data["results"]) == {paper.name, best.name}
    assert paths["png"].stat().st_size > 10_000


def test_results_name_policies_relative_to_the_repository(tmp_path):
    """benchmark.json is committed: it names a committed policy by its place in the repository,
    not by the clone's folder, and keeps a path outside the repository as given."""
    class Named:
        name = "p"

        def __init__(self, path):
            self.path = path

    inside = bm.controller_meta(Named(str(POLICIES_DIR / "ppo_walker_v0.zip")))
    assert inside["path"] == "agents/policies/ppo_walker_v0.zip"
    outside = bm.controller_meta(Named(str(tmp_path / "x.zip")))
    assert outside["path"] == str(tmp_path / "x.zip")


def test_robustness_front_from_planted_results():
    """Each point is a row's nominal speed and its worst success over the three headline
    conditions; the front of each class (learned, not learned) keeps the rows no other row of
    the class dominates; a row without all three conditions is left out."""
    def row(speed, *succ):
        labels = ["nominal", "push 0.4 N s", "ground 0.005 m", "mass 0.1"]
        return {lb: {"speed_mean": speed if lb == "nominal" else 0.0, "success_rate": s}
                for lb, s in zip(labels, (1.0, *succ))}

    bench = {"meta": {"controllers": [{"name": n, "type": t} for n, t in (
                 ("fast", "SB3Policy"), ("robust", "SB3Policy"), ("dominated", "SB3Policy"),
                 ("lqr", "GaitChainFeedback"), ("random", "RandomPolicy"))],
                      "robustness_only_controllers": [{"name": "lqr top", "type":
                                                       "GaitChainFeedback"}]},
             "results": {"fast": row(1.3, 0.0, 0.5, 0.2), "robust": row(1.1, 1.0, 1.0, 0.97),
                         "dominated": row(1.0, 0.9, 1.0, 1.0), "lqr": row(1.2, 0.0, 0.0, 0.0),
                         "random": row(0.0, 1.0, 1.0, 1.0)},
             "robustness_only": {"lqr top": row(1.05, 1.0, 1.0, 0.6),
                                 "nominal only": {"nominal": {"speed_mean": 2.0,
                                                              "success_rate": 1.0}}}}
    pts = {p["name"]: p for p in bm.robustness_points(bench)}
    assert set(pts) == {"fast", "robust", "dominated", "lqr", "lqr top"}
    assert pts["fast"]["worst_success"] == 0.0 and pts["robust"]["worst_success"] == 0.97
    assert pts["robust"]["speed"] == 1.1 and pts["lqr top"]["worst_success"] == 0.6
    assert [n for n, p in pts.items() if p["on_front"]] == ["fast", "robust", "lqr", "lqr top"]
    assert not pts["lqr"]["learned"] and pts["dominated"]["learned"]


def test_the_committed_robustness_front_is_read_from_the_results():
    """The committed benchmark.json's speed-robustness points are the ones its own results
    give (the plot and the table are drawn from them, never typed in)."""
    bench = json.loads((POLICIES_DIR.parent / "results" / "benchmark.json").read_text())
    assert bench["robustness_front"] == bm.robustness_points(bench)
    assert any(p["learned"] for p in bench["robustness_front"])
    assert any(not p["learned"] for p in bench["robustness_front"])


def test_where_a_run_lies_in_the_recipes_spread(tmp_path):
    """The end-of-run report places the run's nominal and headline rows in the range of the
    recipe's seeds, read from a benchmark.json of those seeds."""
    labels = ["nominal", "push 0.4 N s", "ground 0.005 m", "mass 0.1"]

    def row(v, s):
        return {lb: {"speed_mean": v, "success_rate": s} for lb in labels}

    f = tmp_path / "benchmark.json"
    f.write_text(json.dumps({
        "meta": {"controllers": [{"name": n, "type": "SB3Policy"} for n in ("s0", "s1", "s2")]
                 + [{"name": "paper", "type": "FixedActionPolicy"}]},
        "results": {"s0": row(1.10, 0.9), "s1": row(1.20, 1.0), "s2": row(1.15, 0.95),
                    "paper": row(0.49, 0.0)}}))
    spread = bm.recipe_spread(f)
    assert spread["seeds"] == 3
    assert spread["nominal"] == {"speed": (1.10, 1.20), "success": (0.9, 1.0)}
    text = bm.where_in_spread(row(1.25, 1.0), spread)
    assert "3 committed seeds" in text and text.count("above the range") == 4
    assert "below the range" in bm.where_in_spread(row(1.0, 0.5), spread)
    assert "inside the range" in bm.where_in_spread(row(1.12, 0.95), spread)
    assert bm.recipe_spread(tmp_path / "missing.json") is None


def test_the_tuning_episodes_are_not_the_benchmarks(tmp_path):
    """scripts/tuning_eval.py, which recipes are chosen with, walks other episodes than the
    benchmark's test set, and refuses bad input with one line and exit status 2."""
    import subprocess
    import sys

    root = POLICIES_DIR.parents[1]
    sys.path.insert(0, str(root / "scripts"))
    try:
        import tuning_eval
    finally:
        sys.path.pop(0)
    bench = set(range(ev.DEFAULT_SEED, ev.DEFAULT_SEED + 1000))
    assert not bench & set(range(tuning_eval.TUNING_SEED, tuning_eval.TUNING_SEED + 1000))
    p = subprocess.run([sys.executable, str(root / "scripts" / "tuning_eval.py"), "--episodes",
                        "0"], capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert p.returncode == 2 and p.stderr.strip().count("\n") == 0
    assert "--episodes must be an integer in [1, 1000]" in p.stderr
