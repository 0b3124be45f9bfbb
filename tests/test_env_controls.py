"""The environments' controls and rewards against their documented definitions.

* The controls applied (info) at saturation are the ends of the documented ranges, and every
  action's controls equal `controls(action)` (a separate implementation: envs._config.ActionMap
  in Python, the kernel's map_action in numba).
* BentKneeWalker-v0: the step's metrics, its energy reward -(W_hip+ + W_ankle+) / (m g) and the
  cost of transport W / (m g dx) against a dense replay of the same step (tests/independent.py).
* BentKneeWalkerContinuous-v0: with the hip off, the energy reward is the ankle's positive work,
  tau * (change of the support shank's angle), measured on the walker's points.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import bentknee_gym  # noqa: F401  (registers the environments)
from bentknee_gym.simulator import HS_BS, HS_BT, AnkleTorque, Walker

from independent import dense_step, link_angles, walker_mass, world_points

S0 = np.array([-0.19108378, -0.10381731, -0.27835024, 1.24492509, -0.60304749, -1.56524785])

V0_RANGES = dict(k_range=(1.0, 15.0), alpha_range=(2.0, 18.0), kick_torque_range=(-6.0, 4.0),
                 kick_onset_range=(0.05, 0.5), kick_duration_range=(0.0, 0.3))
V0_KEYS = ("k", "alpha_lock", "kick_torque", "kick_onset", "kick_duration")
V0_RANGE_OF = dict(zip(V0_KEYS, V0_RANGES))


@pytest.fixture(scope="module")
def v0():
    env = gym.make("BentKneeWalker-v0", **V0_RANGES, reset_noise_scale=0.0)
    yield env
    env.close()


@pytest.mark.parametrize("a", [1.0, 3.0, -1.0, -7.5])
def test_v0_saturated_actions_apply_the_range_ends(v0, a):
    v0.reset(seed=0)
    _, _, _, _, info = v0.step(np.full(5, a, dtype=np.float32))
    end = 1 if a > 0 else 0
    for key in V0_KEYS:
        assert info[key] == V0_RANGES[V0_RANGE_OF[key]][end], key
    assert {k: info[k] for k in V0_KEYS} == v0.unwrapped.controls(np.full(5, a))


def test_v0_applied_controls_equal_controls(v0):
    rng = np.random.default_rng(3)
    for _ in range(6):
        v0.reset(seed=1)
        act = rng.uniform(-1.3, 1.3, 5).astype(np.float32)
        _, _, _, _, info = v0.step(act)
        assert {k: info[k] for k in V0_KEYS} == v0.unwrapped.controls(act)
        lo = np.array([V0_RANGES[V0_RANGE_OF[k]][0] for k in V0_KEYS])
        hi = np.array([V0_RANGES[V0_RANGE_OF[k]][1] for k in V0_KEYS])
        # Inside [-1, 1] the map is the documented linear one.
        a = np.clip(act.astype(np.float64), -1.0, 1.0)
        np.testing.assert_allclose([info[k] for k in V0_KEYS], lo + (a + 1) / 2 * (hi - lo),
                                   rtol=1e-12, atol=1e-12)


C_RANGES = dict(k_range=(2.0, 12.0), ankle_torque_range=(-3.0, 5.0))


@pytest.fixture(scope="module")
def cont():
    env = gym.make("BentKneeWalkerContinuous-v0", **C_RANGES, reset_noise_scale=0.0)
    yield env
    env.close()


@pytest.mark.parametrize("a", [1.0, 2.5, -1.0, -4.0])
def test_continuous_saturated_actions_apply_the_range_ends(cont, a):
    cont.reset(seed=0)
    end = 1 if a > 0 else 0
    for _ in range(3):
        _, _, term, _, info = cont.step(np.full(2, a, dtype=np.float32))
        assert info["k"] == C_RANGES["k_range"][end]
        assert info["ankle_torque"] == C_RANGES["ankle_torque_range"][end]
        assert {"k": info["k"], "ankle_torque": info["ankle_torque"]} == \
            cont.unwrapped.controls(np.full(2, a))
        if term:
            break


def test_continuous_applied_controls_equal_controls(cont):
    cont.reset(seed=0)
    rng = np.random.default_rng(5)
    for _ in range(10):
        act = rng.uniform(-1.3, 1.3, 2).astype(np.float32)
        _, _, term, _, info = cont.step(act)
        assert {"k": info["k"], "ankle_torque": info["ankle_torque"]} == \
            cont.unwrapped.controls(act)
        if term:
            break


def _support_shank_angle(env) -> float:
    hs = env.unwrapped._hs
    row = np.zeros(12)
    row[1:7] = hs[0:6]
    row[8], row[9] = hs[HS_BS], hs[HS_BT]
    return float(link_angles(world_points(row, env.unwrapped.params))["sup_shank"])


@pytest.mark.parametrize("tau", [2.5, -2.0])
def test_continuous_energy_reward_is_the_ankle_work_with_the_hip_off(tau):
    """k = 0 (action -1 of k_range (0, 16)) and a constant ankle torque tau: the positive work
    is tau times the support shank's rotation while it turns forward (the whole interval, just
    after a heel strike), and none when tau opposes it."""
    env = gym.make("BentKneeWalkerContinuous-v0", k_range=(0.0, 16.0),
                   ankle_torque_range=(-10.0, 10.0), energy_cost_weight=2.0)
    u = env.unwrapped
    env.reset(options={"state": S0})
    mg = walker_mass(u.params) * u.params.gravity
    act = np.array([-1.0, tau / 10.0], dtype=np.float32)
    for _ in range(5):
        ang0, rate0 = _support_shank_angle(env), float(u._hs[3])
        _, _, term, _, info = env.step(act)
        assert not term and not info["heel_strike"]
        assert info["k"] == 0.0 and info["ankle_torque"] == pytest.approx(tau, rel=1e-6)
        assert rate0 > 0.0 and u._hs[3] > 0.0   # turning forward throughout
        work = info["ankle_torque"] * (_support_shank_angle(env) - ang0)
        assert abs(work) > 1e-3
        assert info["reward_energy"] == pytest.approx(-2.0 * max(work, 0.0) / mg, rel=1e-9,
                                                      abs=1e-15)
    env.close()


def test_v0_step_metrics_rewards_and_cost_of_transport_against_a_dense_replay():
    """One env step with a kick, replayed on the fine RK4 grid from the same state with the
    controls the env reports; every metric and reward term from its definition."""
    env = gym.make("BentKneeWalker-v0")
    u = env.unwrapped
    env.reset(options={"state": S0})
    start = u._hs[0:6].copy()
    prm = u.params
    act = u._amap.inverse([prm.k, prm.alpha, 3.0, 0.1, 0.2])
    _, reward, term, _, info = env.step(act)
    assert not term
    assert info["alpha_lock"] == prm.alpha   # the replay's default lock angle
    kick = AnkleTorque.pulse(info["kick_torque"], info["kick_onset"], info["kick_duration"])
    r = Walker(prm, start, method="rk4", dt=1e-4).step(k=info["k"], ankle=kick,
                                                       trajectory=True)
    assert r.fall is None
    d = dense_step(r.trajectory, prm, info["k"],
                   lambda t: kick.values[int(np.searchsorted(kick.times, t, "right")) - 1])
    assert d.ankle_work > 0.05
    rel = 1e-5   # the env's DOPRI5 (tol 1e-9) against the dense RK4 reference
    for key in ("step_length", "period", "speed", "input_power", "mechanical_power",
                "hip_work_positive", "ankle_work", "specific_cost"):
        assert info[key] == pytest.approx(getattr(d, key), rel=rel), key
    assert info["distance"] == pytest.approx(d.hip_advance, rel=rel)
    mg = walker_mass(prm) * prm.gravity
    W = d.hip_work_positive + d.ankle_work
    assert info["reward_energy"] == pytest.approx(-W / mg, rel=rel)
    assert info["reward_forward"] == pytest.approx(d.hip_advance, rel=rel)
    # Cost of transport: positive actuator work per weight and distance.
    assert -info["reward_energy"] / info["reward_forward"] == pytest.approx(
        W / (mg * d.hip_advance), rel=rel)
    assert reward == pytest.approx(d.hip_advance - W / mg, rel=rel)
    env.close()


def test_continuous_step_metrics_against_a_dense_replay():
    """The continuous env reports the last walking step's metrics (its own copy of the
    formulas, envs.walker_continuous._strike): the paper's controller held over one step,
    replayed on the fine RK4 grid."""
    env = gym.make("BentKneeWalkerContinuous-v0")
    u = env.unwrapped
    env.reset(options={"state": S0})
    act = u.baseline_action()
    for _ in range(200):
        _, _, term, _, info = env.step(act)
        assert not term
        if info["heel_strike"]:
            break
    assert info["heel_strike"] and info["steps"] == 1
    prm = u.params
    r = Walker(prm, S0, method="rk4", dt=1e-4).step(trajectory=True)
    d = dense_step(r.trajectory, prm, prm.k)
    for key in ("step_length", "period", "speed", "input_power", "mechanical_power",
                "hip_work_positive", "specific_cost", "min_clearance"):
        assert info[key] == pytest.approx(getattr(d, key), rel=1e-5), key
    env.close()


@pytest.mark.parametrize("env_id", ["BentKneeWalker-v0", "BentKneeWalkerContinuous-v0"])
def test_action_for_inverts_controls(env_id):
    u = gym.make(env_id).unwrapped
    rng = np.random.default_rng(7)
    for _ in range(5):
        c = u.controls(rng.uniform(-1, 1, len(u.CONTROLS)))
        back = u.controls(u.action_for(**c))
        np.testing.assert_allclose([back[k] for k in u.CONTROLS], [c[k] for k in u.CONTROLS],
                                   rtol=1e-6, atol=1e-6)
    # The paper's gain is an anchor: exact.
    zero = {k: 0.0 for k in u.CONTROLS}
    assert u.controls(u.action_for(**{**zero, "k": u.params.k}))["k"] == u.params.k
    with pytest.raises(ValueError, match="action_for needs exactly the controls"):
        u.action_for(k=8.0)


def test_continuous_strike_grid_restarts_the_intervals_at_each_heel_strike():
    # grid="strike" ends the interval that meets a heel strike at it, so intervals count from
    # the strike; under one constant action the walk itself is the same on both grids.
    steps = {}
    for grid in ("episode", "strike"):
        env = gym.make("BentKneeWalkerContinuous-v0", grid=grid, max_sim_time=2.0)
        obs, _ = env.reset(seed=3)
        a = env.unwrapped.baseline_action()
        t_strike, taus, speeds = None, [], []
        while True:
            obs, _, term, trunc, info = env.step(a)
            assert not term
            if info["heel_strike"]:
                speeds.append(info["speed"])
                taus.append(float(obs[7]))
                t_strike = info["sim_time"]
            elif t_strike is not None and grid == "strike":
                k = (info["sim_time"] - t_strike) / env.unwrapped.control_dt
                assert abs(k - round(k)) < 1e-9
            if trunc:
                break
        steps[grid] = (np.array(speeds), np.array(taus))
    assert len(steps["strike"][0]) == len(steps["episode"][0]) >= 2
    np.testing.assert_allclose(steps["strike"][0], steps["episode"][0], atol=1e-9)
    np.testing.assert_array_equal(steps["strike"][1], 0.0)  # each strike ends its interval
    assert np.all(steps["episode"][1] > 0.0)
    with pytest.raises(ValueError, match="grid"):
        gym.make("BentKneeWalkerContinuous-v0", grid="step")
