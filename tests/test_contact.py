"""The support foot's contact force and impact impulses against hand-derived cases, and the
unilateral, frictional contact that makes lift-off and slip falls."""

import math
import subprocess
import sys

import numpy as np
import pytest

from bentknee_gym import Walker, WalkerParams, find_gait
from bentknee_gym.dynamics import NY, SWING, LOCKED, geometry, rhs_fast, support_force_fast
from bentknee_gym.gait import double_support_state

BETA = 1e-7   # foot mass of the simplest walker: the hand formulas neglect it


def _simplest(**kw):
    """Garcia's simplest walker with g, l, m of our choosing: a hip point mass on massless
    rigid legs (a foot mass BETA keeps the swing dynamics regular)."""
    base = dict(thigh_length=0.5, shank_length=0.5, thigh_mass=0.0, shank_mass=BETA,
                thigh_com=0.25, shank_com=0.5, thigh_inertia=0.0, shank_inertia=0.0,
                hip_mass=3.0, gravity=9.81, slope=0.0, k=0.0, gamma3=0.0, alpha=0.0,
                knees="locked")
    base.update(kw)
    return WalkerParams(**base)


def _force(p, q, qd, phase=LOCKED):
    """(N, T) from the dynamics' own accelerations at (q, qd)."""
    y = np.zeros(NY)
    y[0:3], y[3:6] = q, qd
    f = np.zeros(NY)
    geo = geometry(0.0, 0.0)
    rhs_fast(y, f, p.to_array(), geo, phase, p.k, 0.0, np.empty((3, 3)), np.empty(3))
    return support_force_fast(y, f, p.to_array(), geo)


@pytest.mark.parametrize("slope", [0.0, 4.0])
def test_standing_leg_carries_the_weight(slope):
    """Both legs upright and still: a static walker. The ground carries m g: m g cos s along
    its normal and, on a slope s, m g sin s up the slope (friction ratio tan s)."""
    p = WalkerParams(slope=slope, alpha=0.0)
    s = math.radians(slope)
    mg = p.total_mass * p.gravity
    n, t = _force(p, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], SWING)
    assert n == pytest.approx(mg * math.cos(s), rel=1e-12)
    assert t == pytest.approx(-mg * math.sin(s), abs=1e-12 * mg)
    assert abs(t) / n == pytest.approx(math.tan(s), abs=1e-12)


@pytest.mark.parametrize("theta,rate", [(0.2, 1.5), (-0.3, 2.5), (0.1, 4.6)])
def test_inverted_pendulum_leg(theta, rate):
    """A hip mass m on a massless leg of length l at angle theta, rate w: the leg is a
    two-force member with compression C = m g cos(theta) - m l w^2, so the ground's force is C
    along the leg: N = C cos(theta), T = C sin(theta)."""
    p = _simplest()
    m, leg, g = p.hip_mass, p.leg_length, p.gravity
    C = m * g * math.cos(theta) - m * leg * rate ** 2
    n, t = _force(p, [theta, -theta, -theta], [rate, 0.0, 0.0])
    assert n == pytest.approx(C * math.cos(theta), rel=1e-5, abs=1e-5)
    assert t == pytest.approx(C * math.sin(theta), rel=1e-5, abs=1e-5)


def test_step_minimum_is_the_hand_formula_along_the_step():
    """Over a step of the simplest walker, the reported minimum normal force is the minimum
    of m cos(theta) (g cos(theta) - l w^2) along the step's own trajectory."""
    p = _simplest(slope=math.degrees(0.009), gravity=1.0, hip_mass=1.0)
    g = find_gait(p, guess=double_support_state(p, -0.2 + 0.009, rates=(0.2, 0.0, 0.0)))
    assert g.found
    w = Walker(p, g.state, method="rk4", dt=1e-3)
    r = w.step(trajectory=True)
    th, om = r.trajectory[:-1, 1], r.trajectory[:-1, 4]
    s = 0.009
    C = np.cos(th) * 1.0 - 1.0 * om ** 2   # compression (m = g = l = 1), th from the vertical
    # The ground's normal n = (sin s, cos s) makes angle th - s with the leg.
    N = C * np.cos(th - s)
    assert r.min_normal_force == pytest.approx(N.min(), rel=1e-5)
    assert r.max_friction_ratio == pytest.approx(np.max(np.abs(np.tan(th - s))), rel=1e-5)


def test_compass_heel_strike_impulse_by_hand():
    """At the simplest walker's heel strike the hip's velocity turns from perpendicular to the
    old leg (angle a) to perpendicular to the new one (angle b), its rate scaled by cos(a - b)
    (angular momentum about the new contact): impulse m (v+ - v-), normal part > 0."""
    s = 0.009
    p = _simplest(slope=math.degrees(s), gravity=1.0, hip_mass=2.0)
    g = find_gait(p, guess=double_support_state(p, -0.2 + s, rates=(0.2, 0.0, 0.0)))
    r = Walker(p, g.state, method="rk4", dt=1e-3).step(trajectory=True)
    assert r.fall is None
    pre = r.trajectory[-2]
    a, b, om = pre[1], -pre[2], pre[4]
    m, leg = p.hip_mass, p.leg_length
    v_minus = leg * om * np.array([math.cos(a), -math.sin(a)])
    v_plus = leg * om * math.cos(a - b) * np.array([math.cos(b), -math.sin(b)])
    imp = m * (v_plus - v_minus)
    n, d = np.array([math.sin(s), math.cos(s)]), np.array([math.cos(s), -math.sin(s)])
    assert imp @ n > 0.0
    assert r.strike_impulse_normal == pytest.approx(imp @ n, rel=1e-5)
    assert r.strike_friction_ratio == pytest.approx(abs(imp @ d) / (imp @ n), rel=1e-5)
    assert math.isnan(r.lock_impulse_normal)   # locked knees: no knee lock


def test_gait_json_reports_contact(paper_gait):
    d = paper_gait.as_dict()
    assert 0.0 < d["min_normal_force"] < WalkerParams().total_mass * 9.81
    assert 0.0 < d["max_friction_ratio"] < 1.0
    assert d["strike_impulse_normal"] > 0.0


def test_unilateral_contact_makes_named_falls(paper_gait):
    g = paper_gait
    need = max(g.max_friction_ratio, g.strike_friction_ratio, g.lock_friction_ratio)
    ok = Walker(WalkerParams(contact="unilateral", friction=need * 1.05), g.state).step()
    assert ok.fall is None
    slip = Walker(WalkerParams(contact="unilateral", friction=need * 0.95), g.state).step()
    assert slip.fall == "slip"
    # A pendulum swung over too fast: the ground would have to pull it down.
    p = _simplest()
    x = double_support_state(p, -0.25, rates=(5.0, 0.0, 0.0))
    assert 5.0 ** 2 * p.leg_length > p.gravity   # C = m g cos - m l w^2 < 0 at the start
    assert Walker(p, x).step().fall != "lift_off"   # the ideal contact holds it down
    r = Walker(p.replace(contact="unilateral", friction=10.0), x).step()
    assert r.fall == "lift_off" and r.sim_time < 1e-2


@pytest.mark.parametrize("kw,word", [({"contact": "sticky"}, "contact"),
                                     ({"friction": 0.0}, "friction"),
                                     ({"friction": float("nan")}, "friction")])
def test_contact_options_validated(kw, word):
    with pytest.raises(ValueError, match=word):
        WalkerParams(**kw)


def test_cli_friction_error_exits_2():
    r = subprocess.run([sys.executable, "-m", "bentknee_gym", "gait", "--friction", "-1"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "friction" in r.stderr and "Traceback" not in r.stderr


def test_env_info_reports_contact():
    import gymnasium as gym
    import bentknee_gym  # noqa: F401
    for env_id in ("BentKneeWalker-v0", "BentKneeWalkerContinuous-v0"):
        env = gym.make(env_id)
        env.reset(seed=0)
        _, _, _, _, info = env.step(env.action_space.sample() * 0.0)
        assert "min_normal_force" in info and "max_friction_ratio" in info
        assert not math.isnan(info["min_normal_force"])
        env.close()
