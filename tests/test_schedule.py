"""agents.gain_schedule_figure: the controls it draws are the ones the env applied."""

import gymnasium as gym
import numpy as np

import bentknee_gym  # noqa: F401
from agents.evaluation import step_controls
from agents.controllers.fixed import KickProfilePolicy


def test_a_kick_profiles_step_is_its_profile(tmp_path):
    env = gym.make("BentKneeWalkerContinuous-v0")
    pol = KickProfilePolicy(env, 8.5, 3.0, 0.18, 0.13)
    s = step_controls.continuous_step(pol, t_draw=5.0)
    assert s["n_steps"] >= 5 and s["fall"] is None
    assert np.allclose(s["k"], 8.5)
    mid = s["t"] + 0.005
    inside = (mid >= 0.18) & (mid < 0.31)
    assert np.allclose(s["torque"][inside], 3.0) and np.allclose(s["torque"][~inside], 0.0)
    assert s["t"][0] < 0.01 and abs(s["t"][-1] + 0.01 - s["period"]) < 0.011
    path = step_controls.plot(s, None, None, tmp_path / "s.png")
    assert path.stat().st_size > 5_000
