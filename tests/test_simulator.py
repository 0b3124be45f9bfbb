"""The hybrid cycle: integrators agree, events are located, work balances, falls are named."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bentknee_gym import FALL_NAMES, AnkleTorque, Walker, WalkerParams, find_gait, simulate
from bentknee_gym.dynamics import NY, SWING, geometry, rhs_fast, swing_foot
from bentknee_gym.impacts import knee_lock
from bentknee_gym.params import bend_offsets


def test_rk4_and_dopri5_agree_on_the_gait(paper_gait):
    r_rk4 = Walker(WalkerParams(), paper_gait.state, method="rk4", dt=1e-3).step()
    r_dp = Walker(WalkerParams(), paper_gait.state, method="dopri5", tol=1e-10).step()
    assert r_rk4.fall is None and r_dp.fall is None
    assert r_rk4.step_length == pytest.approx(r_dp.step_length, rel=1e-6)
    assert r_rk4.period == pytest.approx(r_dp.period, rel=1e-6)
    np.testing.assert_allclose(r_rk4.state, r_dp.state, rtol=0, atol=1e-6)


def test_swing_phase_matches_scipy_dop853(paper_gait):
    """An integrator we did not write: scipy's DOP853 with its own event location, on the same
    right-hand side, must put the knee lock at the same time and state."""
    p = WalkerParams()
    pa = p.to_array()
    _, bs, bt = bend_offsets(p.thigh_length, p.shank_length, p.alpha_rad)
    geo = geometry(bs, bt)
    M, h = np.empty((3, 3)), np.empty(3)

    def f(t, y):
        dy = np.empty(NY)
        rhs_fast(y, dy, pa, geo, SWING, p.k, 0.0, M, h)
        return dy

    def lock(t, y):
        return (y[1] - y[2]) - p.alpha_rad
    lock.terminal, lock.direction = True, -1

    y0 = np.zeros(NY)
    y0[:6] = paper_gait.state
    # The knee starts exactly at alpha and flexes: skip the start so the event is the lock.
    sol = solve_ivp(f, (0, 0.05), y0, method="DOP853", rtol=1e-12, atol=1e-12)
    sol = solve_ivp(f, (0.05, 2.0), sol.y[:, -1], method="DOP853", rtol=1e-12, atol=1e-12,
                    events=lock)
    t_lock = sol.t_events[0][0]
    y_lock = sol.y_events[0][0]

    w = Walker(p, paper_gait.state, method="rk4", dt=1e-3)
    traj = np.zeros((5000, 12))
    w.advance(10.0, p.k, 0.0, p.alpha_rad, traj=traj)  # runs through lock to heel strike
    assert w.out[2] == pytest.approx(t_lock, abs=1e-9)
    row = traj[np.argmin(np.abs(traj[:, 0] - t_lock))]
    qd = np.empty(3)
    knee_lock(y_lock[:3], y_lock[3:6], pa, bs, bt, qd)
    np.testing.assert_allclose(row[1:4], y_lock[:3], atol=1e-8)
    np.testing.assert_allclose(row[4:7], qd, atol=1e-7)


@pytest.mark.parametrize("method", ["rk4", "dopri5"])
def test_events_are_located_on_their_guards(paper_gait, method):
    p = WalkerParams()
    w = Walker(p, paper_gait.state, method=method)
    r = w.step(trajectory=True)
    tr = r.trajectory
    # The row recorded at knee lock sits on the lock guard.
    locked = tr[tr[:, 7] == 1]
    assert locked[0, 2] - locked[0, 3] == pytest.approx(p.alpha_rad, abs=1e-12)
    # The last row before the impact: swing foot on the ground.
    pre = tr[-2]
    fh = swing_foot(pre[1:4], pre[4:7], p.to_array(), pre[8], pre[9])[0]
    assert abs(fh) < 1e-12


def test_step_map_is_smooth(paper_gait):
    """Events snapped to the grid would make P jump by ~dt * rate; located events keep the
    finite differences consistent across step sizes."""
    from bentknee_gym.gait import StepMap
    m = StepMap(WalkerParams())
    x = m.to_x(paper_gait.state)
    J1 = m.jacobian(x, eps=1e-5)
    J2 = m.jacobian(x, eps=1e-7)
    assert np.max(np.abs(J1 - J2)) < 1e-4 * max(1.0, np.max(np.abs(J1)))


def test_energy_balance_over_a_gait_cycle(paper_gait):
    """On a period-1 gait the walker's energy returns to its value: hip work = damper loss +
    knee-lock loss + heel-strike loss."""
    r = Walker(WalkerParams(), paper_gait.state, method="dopri5", tol=1e-11).step()
    losses = r.knee_damper_loss + r.knee_lock_loss + r.heel_strike_loss
    assert r.hip_work == pytest.approx(losses, rel=1e-7)
    assert r.knee_lock_loss > 0 and r.heel_strike_loss > 0 and r.knee_damper_loss > 0


def test_kick_does_work_and_speeds_up(paper_gait):
    w = Walker(WalkerParams(), paper_gait.state)
    base = w.step()
    w.reset(paper_gait.state)
    kicked = w.step(ankle=AnkleTorque.pulse(5.0, 0.1, 0.2))
    assert kicked.fall is None
    assert kicked.ankle_work > 0.1
    assert kicked.speed > base.speed


def test_falls_are_named():
    res = simulate(WalkerParams(k=0.0), 10)
    assert res[-1].fall in FALL_NAMES
    g = find_gait(WalkerParams())
    w = Walker(WalkerParams(), g.state)
    r = w.step(pushes=[(0.2, -3.0)])
    while r.fall is None:
        r = w.step()
    assert r.fall in FALL_NAMES
    assert np.all(np.isfinite(r.state))


def test_simulate_continues_the_gait(paper_gait):
    res = simulate(WalkerParams(), 5, state=paper_gait.state)
    assert len(res) == 5
    for r in res:
        assert r.speed == pytest.approx(paper_gait.speed, rel=1e-6)
    # Hip positions advance by one step length per step.
    x = [r.hip_position for r in res]
    np.testing.assert_allclose(np.diff(x), paper_gait.step_length, rtol=1e-6)


def test_walker_rejects_bad_input(paper_gait):
    p = WalkerParams()
    with pytest.raises(ValueError, match="method"):
        Walker(p, paper_gait.state, method="euler")
    with pytest.raises(ValueError, match="dt"):
        Walker(p, paper_gait.state, method="rk4", dt=-1.0)
    with pytest.raises(ValueError, match="state"):
        Walker(p, [np.nan] * 6)
    with pytest.raises(ValueError, match="state"):
        Walker(p, [0.0] * 5)
    with pytest.raises(ValueError, match="n_steps"):
        simulate(p, 0)
    with pytest.raises(ValueError, match="onset"):
        AnkleTorque.pulse(1.0, -0.1, 0.1)
    with pytest.raises(ValueError, match="amplitude"):
        AnkleTorque.pulse(math.nan, 0.1, 0.1)


def test_a_swing_foot_that_sinks_instead_of_lifting_off_scuffs(paper_gait):
    """The contact check waits for lift-off; a foot driven down into the ground first must not
    walk through it."""
    s = np.array(paper_gait.state)
    # Rotate the trailing leg's rates so its foot starts downwards.
    s[4:6] = (3.0, 3.0)
    r = Walker(WalkerParams(), s).step()
    assert r.fall == "scuff"
