"""The step figures' one implementation (metrics.step_metrics) and its convention for a
clearance that was never measured: inf, in every place that reports one."""

import math

import gymnasium as gym
import numpy as np
import pytest

import bentknee_gym  # noqa: F401  (registers the environments)
from bentknee_gym import Walker, WalkerParams, find_gait
from bentknee_gym.metrics import NO_CLEARANCE, step_metrics


def test_step_metrics_definitions():
    m = step_metrics(0.3, 0.6, 1.2, 2.4, 100.0, 0.02)
    assert m["speed"] == 0.3 / 0.6 and m["input_power"] == 1.2 / 0.6
    assert m["mechanical_power"] == 2.4 / 0.6
    assert m["specific_cost"] == (1.2 / 0.6) / (100.0 * (0.3 / 0.6))
    assert m["min_clearance"] == 0.02
    fell = step_metrics(0.0, 0.2, 0.5, 0.7, 100.0, 0.01, fell=True)
    assert fell["speed"] == 0.0 and fell["specific_cost"] == math.inf
    assert fell["input_power"] == 0.5 / 0.2
    broken = step_metrics(0.0, math.nan, math.nan, math.inf, 100.0, math.nan, fell=True)
    assert not any(isinstance(v, float) and math.isnan(v) for v in broken.values())


def test_a_clearance_never_measured_is_inf_and_composes():
    assert step_metrics(0.3, 0.6, 1.0, 1.0, 1.0, NO_CLEARANCE)["min_clearance"] == math.inf
    assert step_metrics(0.3, 0.6, 1.0, 1.0, 1.0, math.nan)["min_clearance"] == math.inf
    # The period-2 gait's clearance is the min of its steps': inf leaves the other's.
    assert min(math.inf, 0.01) == 0.01


def test_a_step_that_falls_before_lift_off_has_no_clearance():
    """A swing foot driven into the ground scuffs before any clearance is taken: the figures
    the environments report say inf, not 0 or NaN."""
    g = find_gait(WalkerParams())
    s = np.array(g.state)
    s[4:6] = (3.0, 3.0)  # the trailing foot starts downwards
    w = Walker(WalkerParams(), s)
    assert w.step().fall == "scuff"
    w.reset(s)
    status, _ = w.walk(8.0, w.params.alpha_rad, np.zeros(1), np.zeros(1))
    assert status < 0
    m = w.last_step(fell=True)
    assert m["min_clearance"] == math.inf and m["speed"] == 0.0 and m["step_length"] == 0.0


def test_a_walked_step_has_a_finite_clearance_in_walker_and_envs():
    g = find_gait(WalkerParams())
    r = Walker(WalkerParams(), g.state).step()
    assert 0.0 < r.min_clearance < 0.1
    env = gym.make("BentKneeWalker-v0", reset_noise_scale=0.0)
    env.reset(seed=0)
    _, _, term, _, info = env.step(env.unwrapped.baseline_action())
    assert not term and info["min_clearance"] == pytest.approx(r.min_clearance, rel=1e-6)
    env.close()


def test_continuous_env_reports_inf_before_its_first_step():
    env = gym.make("BentKneeWalkerContinuous-v0")
    env.reset(seed=0)
    _, _, _, _, info = env.step(env.unwrapped.baseline_action())
    assert not info["heel_strike"] and info["min_clearance"] == math.inf
    env.close()
