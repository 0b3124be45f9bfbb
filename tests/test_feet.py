"""The readings of the paper's foot (WalkerParams.foot_geometry, foot_impact).

test_dynamics.py compares every geometry's equations of motion with the sympy Lagrangian and
test_impacts.py every geometry's heel strike with momentum balances; here:

* the options are validated with a one-line error listing the valid values;
* R = 0 makes every reading the point foot, bit for bit, over whole steps;
* with R > 0 the readings are different walkers (so the comparisons above are not vacuous);
* energy is conserved without actuators (k = 0, gamma3 = 0) in both phases for each geometry;
* the tip impact conserves the angular momenta about the tip (not about the contact), as a
  point foot's impact would, and equals the contact impact when R = 0.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bentknee_gym import dynamics as dyn
from bentknee_gym.impacts import heel_strike
from bentknee_gym.params import FOOT_GEOMETRIES, FOOT_IMPACTS, WalkerParams
from bentknee_gym.simulator import HS_BS, HS_BT, HS_PHASE, Walker
from test_impacts import Walker as RefWalker
from test_impacts import strike_state

READINGS = [(g, i) for g in FOOT_GEOMETRIES for i in FOOT_IMPACTS]
# A near-gait post-impact state of the default walker (alpha = 10 deg, k = 8).
S0 = np.array([-0.19108378, -0.10381731, -0.27835024, 1.24492509, -0.60304749, -1.56524785])


@pytest.mark.parametrize("name, bad, valid", [("foot_geometry", "shank", FOOT_GEOMETRIES),
                                              ("foot_geometry", 1.0, FOOT_GEOMETRIES),
                                              ("foot_impact", "heel", FOOT_IMPACTS)])
def test_options_validated(name, bad, valid):
    with pytest.raises(ValueError) as e:
        WalkerParams(**{name: bad})
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith(name)
    assert all(v in msg for v in valid)


@pytest.mark.parametrize("geometry, impact", READINGS)
def test_point_foot_is_the_same_for_every_reading(geometry, impact):
    """R = 0: the same kernel array, and bit-identical steps."""
    base = WalkerParams(slope=1.0)
    prm = base.replace(foot_geometry=geometry, foot_impact=impact)
    a, b = base.to_array(), prm.to_array()
    assert np.array_equal(np.delete(a, 20), np.delete(b, 20))   # all but P_IMPACT_TIP
    wa, wb = Walker(base, S0), Walker(prm, S0)
    for _ in range(3):
        ra, rb = wa.step(), wb.step()
        assert ra.fall is None and rb.fall is None
        assert np.array_equal(wa.state, wb.state)
        assert ra.step_length == rb.step_length and ra.period == rb.period


def test_readings_differ_with_a_foot():
    """R > 0: each geometry is a different walker (mass matrix, swing-foot height) and the
    tip impact gives different post-impact rates."""
    q, qd = S0[:3], S0[3:]
    Ms, feet = [], []
    for geometry in FOOT_GEOMETRIES:
        prm = WalkerParams(foot_radius=0.3, foot_geometry=geometry)
        w = Walker(prm, S0)
        M, h = np.empty((3, 3)), np.empty(3)
        dyn.mass_matrix_bias(q, qd, w.p, w.hs[HS_BS], w.hs[HS_BT], M, h)
        Ms.append(M)
        # Mid-swing (S0 has the swing foot on the ground, at height 0 for every geometry).
        feet.append(dyn.swing_foot(np.array([0.05, 0.2, -0.1]), qd, w.p, w.hs[HS_BS],
                                   w.hs[HS_BT])[0])
    for i in range(3):
        for j in range(i):
            assert np.max(np.abs(Ms[i] - Ms[j])) > 1e-3
            assert abs(feet[i] - feet[j]) > 1e-4
    wa = Walker(WalkerParams(foot_radius=0.3), S0)
    wb = Walker(WalkerParams(foot_radius=0.3, foot_impact="tip"), S0)
    ra, rb = wa.step(), wb.step()
    assert ra.fall is None and rb.fall is None
    assert ra.step_length == rb.step_length          # the same step, a different impact
    assert np.array_equal(wa.state[:3], wb.state[:3])
    assert np.max(np.abs(wa.state[3:] - wb.state[3:])) > 1e-3


@pytest.mark.parametrize("geometry", FOOT_GEOMETRIES)
@pytest.mark.parametrize("phase", ["swing", "locked"])
def test_energy_conserved_without_actuators(geometry, phase):
    prm = WalkerParams(k=0.0, gamma3=0.0, foot_radius=0.3, slope=3.0, foot_geometry=geometry)
    s = S0.copy()
    if phase == "locked":
        s[2], s[5] = s[1] - prm.alpha_rad, s[4]
    w = Walker(prm, s, method="dopri5", tol=1e-12)
    if phase == "locked":
        w.hs[HS_PHASE] = dyn.LOCKED

    def energy():
        q, qd = w.hs[0:3].copy(), w.hs[3:6].copy()
        bs, bt = w.hs[HS_BS], w.hs[HS_BT]
        K = dyn.kinetic_energy(q, qd, w.p, bs, bt)
        return K + dyn.potential_energy(q, w.p, bs, bt), K

    E0, K0 = energy()
    q0 = w.state
    assert w.advance(0.1, 0.0, 0.0, prm.alpha_rad) == 0
    E1, K1 = energy()
    assert np.max(np.abs(w.state[:3] - q0[:3])) > 0.05 and abs(K1 - K0) > 0.05 * K0
    assert abs(E1 - E0) < 1e-9 * K0


def _strike(prm, th1=0.3, v=(-1.1, 0.7)):
    alpha = prm.alpha_rad
    w_old = RefWalker(prm, alpha)
    th2 = strike_state(w_old, th1, alpha)
    assert th2 is not None
    q = np.array([th1, th2, th2 - alpha])
    qd = np.array([v[0], v[1], v[1]])
    qo, qdo = np.empty(3), np.empty(3)
    heel_strike(q, qd, prm.to_array(), w_old.bs, w_old.bt, alpha, False, qo, qdo)
    return w_old, q, qd, qo, qdo


@pytest.mark.parametrize("geometry", ["shank_axis", "chord"])
def test_tip_impact_conserves_momenta_about_the_tip(geometry):
    prm = WalkerParams(foot_radius=0.3, foot_geometry=geometry, foot_impact="tip", slope=2.0)
    w_old, q, qd, qo, qdo = _strike(prm)
    # After the impact the new support leg pivots about its tip: the point-foot walker with
    # the same links, its contact at the tip, carries those rates.
    w_pt = RefWalker(prm.replace(foot_radius=0.0), prm.alpha_rad)
    old, new = w_old.points(q), w_pt.points(qo)
    checks = [(old["tip_w"], new["P"], None, None),
              (old["H"], new["H"], ("sup_thigh", "sup_shank"), ("sw_thigh", "sw_shank")),
              (old["K1"], new["K2"], ("sup_shank",), ("sw_shank",))]
    scale = w_old.angular_momentum(q, qd, old["tip_w"])[1]
    for o0, o1, n0, n1 in checks:
        L0, _ = w_old.angular_momentum(q, qd, o0, n0)
        L1, _ = w_pt.angular_momentum(qo, qdo, o1, n1)
        assert abs(L1 - L0) <= 1e-12 * scale, (L0, L1)
    # ... and not about the arc's contact point (so the two impacts really differ).
    contact = RefWalker(prm.replace(foot_impact="contact"), prm.alpha_rad)
    L0, _ = w_old.angular_momentum(q, qd, old["low_w"])
    L1, _ = contact.angular_momentum(qo, qdo, contact.points(qo)["P"])
    assert abs(L1 - L0) > 1e-4 * scale


def test_tip_and_contact_impacts_agree_without_a_foot():
    a = _strike(WalkerParams(foot_impact="tip", slope=2.0))
    b = _strike(WalkerParams(foot_impact="contact", slope=2.0))
    assert np.array_equal(a[3], b[3]) and np.array_equal(a[4], b[4])
    assert math.isfinite(a[4][0])
