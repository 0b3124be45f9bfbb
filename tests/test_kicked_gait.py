"""Gaits of kicked walkers (find_gait with ankle=), against the simulator and the env; the
lock angle's unit at Walker's edge; the gait command's kick flags."""

import json
import math

import gymnasium as gym
import numpy as np
import pytest

import bentknee_gym  # noqa: F401  (registers the environments)
from bentknee_gym import Walker, WalkerParams, find_gait
from bentknee_gym.cli import main as cli_main
from bentknee_gym.simulator import AnkleTorque

# The example: k = 8, lock angle 10 deg, 10 N m from 0.15 s for 0.4 s.
KICK = AnkleTorque.pulse(10.0, 0.15, 0.4)


@pytest.fixture(scope="module")
def kicked():
    return find_gait(WalkerParams(), ankle=KICK)


def test_kicked_gait_is_the_kicked_walkers_fixed_point(kicked, paper_gait):
    g = kicked
    assert g.found and g.continued and g.residual < 1e-10
    free = paper_gait
    # The kick moves the gait (a find_gait that ignored it would return the free one).
    assert np.max(np.abs(g.state - free.state)) > 1e-2 and g.speed > 2 * free.speed
    w = Walker(WalkerParams(), g.state, method="rk4", dt=1e-3)
    for _ in range(3):
        r = w.step(ankle=KICK)
        np.testing.assert_allclose(r.state, g.state, rtol=0, atol=1e-9)
    assert r.speed == pytest.approx(g.speed, rel=1e-9)
    # Without the kick the same state does not come back.
    r0 = Walker(WalkerParams(), g.state, method="rk4", dt=1e-3).step()
    assert r0.fall is not None or np.max(np.abs(r0.state - g.state)) > 1e-3


def test_kicked_gait_metrics(kicked):
    g = kicked
    assert g.stable and 0.8 < g.floquet_max < 1.0
    assert g.ankle_work > 0 and g.ankle == KICK
    mg = g.params.total_mass * g.params.gravity
    cot = (g.step.hip_work_positive + g.step.ankle_work) / (mg * g.step_length)
    assert g.cost_of_transport == pytest.approx(cot, rel=1e-12)
    assert g.as_dict()["cost_of_transport"] == pytest.approx(cot, rel=1e-12)


@pytest.mark.parametrize("k,lock,amp,onset,dur", [(9.6, 18.6, 10.0, 0.03, 0.4),
                                                 (8.0, 10.0, 10.0, 0.15, 0.4)])
def test_env_started_on_a_kicked_gait_walks_at_its_speed(k, lock, amp, onset, dur):
    env = gym.make("BentKneeWalker-v0", method="rk4", dt=1e-3, reset_noise_scale=0.0).unwrapped
    action = env._amap.inverse([k, lock, amp, onset, dur])
    c = env.controls(action)
    g = find_gait(WalkerParams(k=c["k"], alpha=c["alpha_lock"]),
                  ankle=AnkleTorque.pulse(c["kick_torque"], c["kick_onset"], c["kick_duration"]))
    assert g.found
    env.reset(seed=0, options={"state": g.state, "alpha": c["alpha_lock"]})
    for _ in range(4):
        _, _, term, _, info = env.step(action)
        assert not term
        assert info["speed"] == pytest.approx(g.speed, rel=1e-6)
    # Started with the env's default support bend (10 deg) instead, the first step differs.
    if lock != 10.0:
        env.reset(seed=0, options={"state": g.state})
        _, _, term, _, info = env.step(action)
        assert term or abs(info["speed"] - g.speed) > 1e-3


def test_env_gait_option_adds_the_same_reset_noise():
    env = gym.make("BentKneeWalker-v0").unwrapped
    g = find_gait(WalkerParams(), ankle=KICK)
    o1, _ = env.reset(seed=3)
    o2, _ = env.reset(seed=3, options={"gait": g.state})
    base = env._gait
    # Same noise on theta1 and the rates, added to a different gait.
    np.testing.assert_allclose(o1[[0, 3, 4, 5]] - base[[0, 3, 4, 5]],
                               o2[[0, 3, 4, 5]] - g.state[[0, 3, 4, 5]], atol=1e-6)
    with pytest.raises(ValueError, match="alpha"):
        env.reset(seed=3, options={"gait": g.state, "alpha": 40.0})


@pytest.mark.parametrize("params", [WalkerParams(), WalkerParams(alpha=0.0),
                                    WalkerParams(foot_radius=0.1, k=6.0)])
def test_zero_kick_gives_exactly_the_kick_free_gait(params):
    ref = find_gait(params)
    for ankle in (AnkleTorque(), AnkleTorque.pulse(0.0, 0.1, 0.2),
                  AnkleTorque.pulse(3.0, 0.1, 0.0)):
        g = find_gait(params, ankle=ankle)
        assert g.found == ref.found and g.continued == ref.continued
        assert np.array_equal(g.state, ref.state) and g.speed == ref.speed


def test_walker_lock_angle_is_in_degrees(paper_gait):
    free = paper_gait
    a = Walker(WalkerParams(), free.state).step()
    b = Walker(WalkerParams(), free.state).step(alpha_lock=10.0)
    assert np.array_equal(a.state, b.state)
    c = Walker(WalkerParams(), free.state).step(alpha_lock=12.0)
    assert not np.allclose(c.state, a.state)
    with pytest.raises(ValueError, match="looks like radians"):
        Walker(WalkerParams(), free.state).step(alpha_lock=math.radians(10.0))
    for bad in (-1.0, 31.0, math.nan):
        with pytest.raises(ValueError, match=r"alpha_lock must be .*\[0, 30\]"):
            Walker(WalkerParams(), free.state).step(alpha_lock=bad)
    with pytest.raises(ValueError, match="alpha_support"):
        Walker(WalkerParams(), free.state, alpha_support=-2.0)


def test_gait_cli_kick_flags(capsys):
    assert cli_main(["gait", "--kick-torque", "10", "--kick-onset", "0.15",
                     "--kick-duration", "0.4", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    g = find_gait(WalkerParams(), ankle=KICK)
    assert d["speed"] == g.speed and d["ankle_work"] == g.ankle_work
    assert d["cost_of_transport"] == g.cost_of_transport
    assert d["state"] == [float(v) for v in g.state]
    for argv in (["--kick-onset", "-0.1"], ["--kick-duration", "-1"],
                 ["--kick-torque", "nan"], ["--guess", "1,2,3"]):
        assert cli_main(["gait", *argv]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and argv[0] in err


def test_env_gait_option_leaves_the_callers_array_alone(paper_gait):
    env = gym.make("BentKneeWalker-v0").unwrapped
    g = paper_gait
    s = g.state.copy()
    env.reset(seed=1, options={"gait": s})
    assert np.array_equal(s, g.state)
