"""agents.evaluation.front: the check of whether a controller lies beyond the front of stable
constant-action gaits, on planted fronts and points, on the committed front itself, and in the
benchmark's report."""

from __future__ import annotations

import math

import pytest

from agents import benchmark as bm
from agents import evaluation as ev
from agents import reports
from bentknee_gym.policies import single_thread
from agents.evaluation import front as F
from agents.controllers.fixed import load_best_fixed

# A planted front: (cost of transport, speed), faster with cost, as agents.controllers.frontier writes it.
PLANTED = [{"cost_of_transport": c, "speed": v, "controls": {"k": k}}
           for k, (c, v) in enumerate([(0.05, 0.4), (0.10, 0.6), (0.20, 0.9), (0.30, 1.1)])]


@pytest.mark.parametrize("cost, expected", [
    (0.01, None),   # cheaper than every gait
    (0.05, 0.4),    # exactly a gait's cost: that gait counts (cost <= c)
    (0.0999, 0.4),  # just below the next step
    (0.15, 0.6),
    (0.25, 0.9),
    (5.0, 1.1),     # dearer than every gait: the fastest
])
def test_front_speed_is_the_step_function(cost, expected):
    ref = F.front_speed(PLANTED, cost)
    assert (ref is None) if expected is None else ref["speed"] == expected


@pytest.mark.parametrize("cost, speed, verdict, margin", [
    (0.15, 0.70, "yes", 0.10),               # faster than the step by more than 0.01
    (0.15, 0.605, "within resolution", 0.005),
    (0.15, 0.60, "no", 0.0),                 # on the front is not beyond it
    (0.25, 0.872, "no", -0.028),             # behind (the old ppo_ecw1's kind of point)
    (0.09, 0.62, "yes", 0.22),               # cheaper than the 0.6 m/s gait and faster
    (0.01, 0.10, "yes", 0.10),               # cheaper than every gait: beyond standing still
])
def test_beyond_front_verdicts_and_margins(cost, speed, verdict, margin):
    r = F.beyond_front(PLANTED, cost, speed)
    assert r["beyond"] == verdict
    assert r["margin"] == pytest.approx(margin, abs=1e-12)
    assert r["front_speed"] == pytest.approx(speed - margin, abs=1e-12)


def test_beyond_front_refuses_bad_input():
    with pytest.raises(ValueError, match="front is empty"):
        F.beyond_front([], 0.1, 0.5)
    with pytest.raises(ValueError, match="cost of transport"):
        F.beyond_front(PLANTED, math.nan, 0.5)


def test_no_gait_of_the_committed_front_lies_beyond_it():
    """Each of best_fixed.json's front gaits is on the front (margin 0, "no"), and 0.02 m/s
    faster at the same cost it is beyond; the front is a non-decreasing step function."""
    front = load_best_fixed()["front"]
    assert len(front) >= 5
    for p in front:
        on = F.beyond_front(front, p["cost_of_transport"], p["speed"])
        assert on["beyond"] == "no" and on["margin"] <= 0.0
        assert F.beyond_front(front, p["cost_of_transport"], p["speed"] + 0.02)["beyond"] == "yes"
    costs = sorted(p["cost_of_transport"] for p in front)
    speeds = [F.front_speed(front, c)["speed"] for c in costs]
    assert speeds == sorted(speeds)


def _summary(speed, cost, lo=None):
    lo = speed if lo is None else lo
    return {"speed_mean": speed, "speed_ci95": [lo, speed + (speed - lo)],
            "cost_of_transport": cost, "success_rate": 1.0}


def test_checks_over_a_planted_benchmark_and_its_report():
    """The rows of a benchmark (controllers and nominal-only trade-off policies) with their
    verdicts, judged on the lower end of the 95% interval, in the JSON and the report."""
    bench = {"meta": {"controllers": [{"name": "fast", "type": "SB3Policy"},
                                      {"name": "rnd", "type": "RandomPolicy"},
                                      {"name": "fell", "type": "SB3Policy"}]},
             "results": {"fast": {"nominal": _summary(1.0, 0.2, lo=0.95)},
                         "rnd": {"nominal": _summary(0.0, 0.01)},
                         "fell": {"nominal": _summary(0.0, math.nan)}},
             "nominal_only": {"ecw1": {"nominal": _summary(0.89, 0.25, lo=0.889)}}}
    rows = {r["controller"]: r for r in F.checks(bench, PLANTED)}
    assert set(rows) == {"fast", "ecw1"}  # not the random policy, not the one without a cost
    assert rows["fast"]["speed"] == 0.95 and rows["fast"]["beyond"] == "yes"
    assert rows["fast"]["margin"] == pytest.approx(0.05)
    assert rows["ecw1"]["type"] == "trade-off" and rows["ecw1"]["beyond"] == "no"
    md = "\n".join(F.markdown(list(rows.values())))
    assert "| ecw1 | 0.250 | 0.889 | 0.900 | no | -0.011 |" in md
    assert "| fast | 0.200 | 0.950 | 0.900 | yes | +0.050 |" in md


def test_benchmark_report_carries_the_check(tmp_path):
    """run_benchmark stores the check for BentKneeWalker-v0 and the report prints it: the
    paper's controller (0.49 m/s at a cost of 0.09) lies behind the front."""
    import json

    from agents.controllers.fixed import paper_baseline

    bench = bm.run_benchmark([paper_baseline()], n_episodes=1, families=[], verbose=False)
    (row,) = bench["beyond_front"]
    assert row["controller"] == paper_baseline().name and row["beyond"] == "no"
    assert row["front_speed"] > row["speed"]
    paths = reports.write_outputs(bench, tmp_path, make_plot=False)
    assert "Beyond the front of stable constant-action gaits" in paths["md"].read_text()
    assert json.loads(paths["json"].read_text())["beyond_front"][0]["beyond"] == "no"


def test_committed_tradeoff_policies_lie_beyond_the_front():
    """Each agents/policies/tradeoff policy, on the benchmark's first nominal episode, is
    faster than every stable constant-action gait that costs as little (by more than the
    front's resolution); they are listed by the energy weight they were trained with."""
    import json
    from pathlib import Path

    from agents.learning.policy import load_policy

    single_thread()
    paths = bm.tradeoff_policies()
    weights = [json.loads(Path(p).with_suffix(".json").read_text())["energy_cost_weight"]
               for p in paths]
    assert len(paths) >= 4 and weights == sorted(weights)
    front = load_best_fixed()["front"]
    for p in paths:
        s = ev.evaluate(load_policy(p), ev.nominal(), 1, ev.DEFAULT_SEED)["summary"]
        r = F.beyond_front(front, s["cost_of_transport"], s["speed_mean"])
        assert s["success_rate"] == 1.0 and r["beyond"] == "yes", (p, r)
