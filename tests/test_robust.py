"""The committed robust policy (agents/policies/ppo_walker_v0_robust, trained under the env's
disturbances by hyperparams/ppo_feedback_robust.yml) walks through the disturbances the fast
clone falls under: the benchmark's first episodes of each of the issue's three conditions,
without a fall. (ppo_walker_v0, trained on the nominal walker, falls in most such episodes:
success 0.13 under pushes of 0.4 N s over the benchmark's 30.) Some 10 s on 2 cores."""

from __future__ import annotations

import pytest

pytest.importorskip("stable_baselines3")

import agents.benchmark as bm  # noqa: E402
from agents import evaluation as ev
from bentknee_gym.policies import single_thread
from agents.paths import POLICIES_DIR  # noqa: E402
from agents.learning.policy import load_policy

single_thread()  # as the benchmark runs

ROBUST = POLICIES_DIR / "ppo_walker_v0_robust.zip"
CONDITIONS = [ev.Condition("push", 0.4, {"push_rate": 1.0, "push_impulse": 0.4}),
              ev.Condition("ground", 0.005, {"ground_height": 0.005}),
              ev.Condition("mass", 0.1, {"mass_fraction": 0.1})]


def test_robust_policy_is_committed_and_benchmarked():
    assert str(ROBUST) in bm.committed_policies()  # the benchmark's default rows list it


@pytest.mark.parametrize("condition", CONDITIONS, ids=lambda c: c.label)
def test_robust_policy_walks_the_benchmarks_disturbed_episodes(condition):
    pol = load_policy(ROBUST)
    s = ev.evaluate(pol, condition, n_episodes=2, seed=ev.DEFAULT_SEED)["summary"]
    assert s["success_rate"] == 1.0, s["falls"]
    assert s["speed_mean"] > 1.0  # twice the paper controller's 0.49 m/s
