"""The fixed controllers in the continuous env: a v0 constant action as a policy of the time
since heel strike (agents.controllers.fixed.KickProfilePolicy) walks v0's walk.

The continuous env holds each action for control_dt, so the kick's edges land on the control
grid (within control_dt / 2 of v0's with the midpoint rule) and a kick still on at a heel strike
runs on to the interval's end. The steps then differ from v0's by an amount that must shrink
with control_dt, and at control_dt = 1 ms be small: that is what these tests check. The gait
is from_start (agents/best_fixed.json: a kick of 3.3 N m, largest Floquet multiplier 0.78),
damped enough that the per-step differences do not build up along the 20 steps."""

import gymnasium as gym
import numpy as np
import pytest

import bentknee_gym  # noqa: F401
from agents.controllers.fixed import KickProfilePolicy, load_best_fixed, own_gait_start

N_STEPS = 20


@pytest.fixture(scope="module")
def entry():
    return load_best_fixed()["from_start"]


@pytest.fixture(scope="module")
def v0_walk(entry):
    env = gym.make("BentKneeWalker-v0", reset_noise_scale=0.0)
    start = own_gait_start(entry, env)
    env.reset(seed=0, options=start)
    L, T = [], []
    for _ in range(N_STEPS):
        _, _, term, _, info = env.step(np.asarray(entry["action"], np.float32))
        assert not term
        L.append(info["step_length"])
        T.append(info["period"])
    return start, np.array(L), np.array(T)


def continuous_walk(entry, start, control_dt, onset_shift=0.0):
    c = entry["controls"]
    env = gym.make("BentKneeWalkerContinuous-v0", alpha=c["alpha_lock"], control_dt=control_dt,
                   reset_noise_scale=0.0, max_sim_time=30.0)
    pol = KickProfilePolicy(env, c["k"], c["kick_torque"], c["kick_onset"] + onset_shift,
                            c["kick_duration"])
    obs, _ = env.reset(seed=0, options={"state": start["gait"]})
    L, T = [], []
    while len(L) < N_STEPS:
        a, _ = pol.predict(obs)
        obs, _, term, trunc, info = env.step(a)
        assert not (term or trunc), info["fall"]
        if info["heel_strike"]:
            L.append(info["step_length"])
            T.append(info["period"])
    return np.array(L), np.array(T)


def test_kick_profile_walks_v0s_walk(entry, v0_walk):
    start, L0, T0 = v0_walk
    err = {}
    for cdt in (0.01, 0.001):
        L, T = continuous_walk(entry, start, cdt)
        err[cdt] = max(np.abs(L - L0).max(), np.abs(T - T0).max())
    # Measured: 1.2e-2 at 10 ms, 7e-4 at 1 ms (the edges' error is O(control_dt)).
    assert err[0.001] < 1.5e-3, err
    assert err[0.001] < err[0.01] / 4, err


def test_the_mean_step_resolves_the_kick_timing(entry, v0_walk):
    # The per-step differences on a grid scatter around v0's step (the grid's phase at the
    # heel strike changes every step); their mean is v0's to 4e-6 m at 1 ms, while a kick
    # 5 ms late (the 10 ms grid's worst case) shortens the mean step by 2.4e-4 m.
    start, L0, _ = v0_walk
    L, _ = continuous_walk(entry, start, 0.001)
    assert abs((L - L0).mean()) < 4e-5
    L, _ = continuous_walk(entry, start, 0.001, onset_shift=0.005)
    assert (L - L0).mean() < -1e-4


def test_profile_actions(entry):
    env = gym.make("BentKneeWalkerContinuous-v0")
    c = entry["controls"]
    pol = KickProfilePolicy(env, c["k"], c["kick_torque"], c["kick_onset"], c["kick_duration"])
    obs = np.zeros((3, 9), np.float32)
    obs[:, 7] = [0.0, c["kick_onset"], c["kick_onset"] + c["kick_duration"]]
    a, _ = pol.predict(obs)
    ctl = [env.unwrapped.controls(x) for x in a]
    assert all(abs(x["k"] - c["k"]) < 1e-5 for x in ctl)
    assert [round(x["ankle_torque"], 4) for x in ctl] == [0.0, round(c["kick_torque"], 4), 0.0]
    with pytest.raises(ValueError, match="kick_torque"):
        KickProfilePolicy(env, 8.0, 11.0)
    with pytest.raises(ValueError, match="BentKneeWalkerContinuous"):
        KickProfilePolicy(gym.make("BentKneeWalker-v0"), 8.0)
