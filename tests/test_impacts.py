"""Knee lock and heel strike against impulse-momentum balances computed independently.

The reference kinematics here is a plain numpy transcription of the geometry of docs/model.md (the
same description test_dynamics.py derives symbolically); velocities come from complex-step
differentiation of the positions, so they are exact to rounding and owe nothing to the code
under test. From them: kinetic energy, generalised momentum M q', and angular momenta of sets
of bodies about chosen points, which the impacts must conserve:

* knee lock (impulsive knee torque and support-contact impulse): p1 and p2 + p3; physically the
  whole walker's angular momentum about the support contact and the swing leg's about the hip;
* heel strike (impulses at the new contact and the new support knee's brake): the whole walker
  about the new contact, the new swing leg (old support leg) about the hip and its shank about
  its knee; positions are continuous (the new support chain anchored at the new contact
  reproduces the old hip and every other point).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from bentknee_gym.impacts import heel_strike, knee_lock
from bentknee_gym.params import FOOT_GEOMETRIES, WalkerParams, bend_offsets

SETTINGS = settings(max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])

# ------------------------------------------------------------------------------------------
# Reference kinematics (numpy, complex-step safe)
# ------------------------------------------------------------------------------------------


def _e(a):
    return np.array([np.sin(a), np.cos(a)])


def _u(a):
    return np.array([np.sin(a), -np.cos(a)])


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


class Walker:
    def __init__(self, prm: WalkerParams, alpha_support: float):
        self.prm = prm
        self.lt, self.ls = prm.thigh_length, prm.shank_length
        self.mt, self.ms, self.mh = prm.thigh_mass, prm.shank_mass, prm.hip_mass
        self.at, self.as_ = prm.thigh_com, prm.shank_com
        self.It, self.Is = prm.thigh_inertia, prm.shank_inertia
        self.R = prm.foot_radius
        # The arc's centre is rho from the shank tip, gamma back from the shank axis towards
        # the hip (WalkerParams.foot_geometry; 'chord' uses the walker's own bend alpha).
        _, bs_design, _ = bend_offsets(self.lt, self.ls, prm.alpha_rad)
        self.rho, self.gam = {"shank_axis": (self.R, 0.0), "chord": (self.R, bs_design),
                              "below_tip": (0.0, 0.0)}[prm.foot_geometry]
        s = prm.slope_rad
        self.d = np.array([math.cos(s), -math.sin(s)])
        self.n = np.array([math.sin(s), math.cos(s)])
        _, self.bs, self.bt = bend_offsets(self.lt, self.ls, alpha_support)

    def points(self, q):
        ps, pt = q[0] + self.bs, q[0] - self.bt
        R = self.R
        C = R * self.n + R * ps * self.d
        tip_s = C - self.rho * _e(ps - self.gam)
        K1 = tip_s + self.ls * _e(ps)
        H = K1 + self.lt * _e(pt)
        K2 = H + self.lt * _u(q[1])
        tip_w = K2 + self.ls * _u(q[2])
        A = tip_w - self.rho * _u(q[2] + self.gam)
        return dict(
            C=C, P=C - R * self.n, K1=K1, H=H, K2=K2, A=A, low_w=A - R * self.n,
            tip_s=tip_s, tip_w=tip_w,
            # centres of mass
            g_ss=K1 - self.as_ * _e(ps), g_st=H - self.at * _e(pt),
            g_wt=H + self.at * _u(q[1]), g_ws=K2 + self.as_ * _u(q[2]))

    # bodies: (name, mass, inertia, centre-of-mass key, link (from, to) for the rotation)
    def bodies(self):
        return [("sup_shank", self.ms, self.Is, "g_ss", ("tip_s", "K1")),
                ("sup_thigh", self.mt, self.It, "g_st", ("K1", "H")),
                ("hip", self.mh, 0.0, "H", None),
                ("sw_thigh", self.mt, self.It, "g_wt", ("H", "K2")),
                ("sw_shank", self.ms, self.Is, "g_ws", ("K2", "tip_w"))]

    def state(self, q, qd):
        """Positions, velocities and counter-clockwise angular velocities of every body."""
        hc = 1e-30
        q, qd = np.asarray(q, float), np.asarray(qd, float)
        pts = self.points(q)
        # Complex step along the unit direction of qd (no underflow for tiny rates).
        sc = float(np.max(np.abs(qd)))
        if sc == 0.0:
            vel = {k: np.zeros(2) for k in pts}
        else:
            ptsc = self.points(q + 1j * hc * (qd / sc))
            vel = {k: ptsc[k].imag * (sc / hc) for k in ptsc}
        out = []
        for name, m, inertia, key, link in self.bodies():
            if link is None:
                om = 0.0
            else:
                r = pts[link[1]] - pts[link[0]]
                rd = vel[link[1]] - vel[link[0]]
                om = _cross(r, rd) / (r @ r)
            out.append(dict(name=name, m=m, I=inertia, r=pts[key], v=vel[key], om=om))
        return pts, vel, out

    def kinetic(self, q, qd):
        _, _, bodies = self.state(q, qd)
        return sum(0.5 * b["m"] * (b["v"] @ b["v"]) + 0.5 * b["I"] * b["om"] ** 2
                   for b in bodies)

    def mass_matrix(self, q):
        M = np.zeros((3, 3))
        cols = [self.state(q, np.eye(3)[j])[2] for j in range(3)]
        for i in range(3):
            for j in range(3):
                M[i, j] = sum(bi["m"] * (bi["v"] @ bj["v"]) + bi["I"] * bi["om"] * bj["om"]
                              for bi, bj in zip(cols[i], cols[j]))
        return M

    def angular_momentum(self, q, qd, about, names=None):
        """sum (r - O) x m v + I omega over the named bodies (absolute velocities), and the
        sum of the absolute values of its terms (a magnitude to scale tolerances)."""
        _, _, bodies = self.state(q, qd)
        L, mag = 0.0, 0.0
        for b in bodies:
            if names is not None and b["name"] not in names:
                continue
            t1 = _cross(b["r"] - about, b["m"] * b["v"])
            t2 = b["I"] * b["om"]
            L += t1 + t2
            mag += abs(t1) + abs(t2)
        return L, mag


# ------------------------------------------------------------------------------------------
# Strategies
# ------------------------------------------------------------------------------------------

@st.composite
def walkers(draw, max_alpha=30.0):
    lt = draw(st.floats(0.25, 0.6))
    ls = draw(st.floats(0.25, 0.6))
    return WalkerParams(
        thigh_length=lt, shank_length=ls,
        thigh_mass=draw(st.floats(0.2, 5.0)), shank_mass=draw(st.floats(0.2, 5.0)),
        thigh_com=draw(st.floats(0.0, 1.0)) * lt, shank_com=draw(st.floats(0.0, 1.0)) * ls,
        thigh_inertia=draw(st.sampled_from([0.0, 0.01, 0.027, 0.08])),
        shank_inertia=draw(st.sampled_from([0.005, 0.027, 0.08])),
        hip_mass=draw(st.sampled_from([0.0, 0.5, 3.0, 10.0])),
        slope=draw(st.sampled_from([0.0, 0.0, -4.0, 3.0, 6.5])),
        foot_radius=draw(st.sampled_from([0.0, 0.0, 0.1, 0.3])) * ls / 0.4,
        foot_geometry=draw(st.sampled_from(FOOT_GEOMETRIES)),
        alpha=draw(st.floats(0.0, max_alpha)))


# Tiny rates make momenta underflow to subnormals, where relative 1e-12 means nothing.
rates = st.floats(-4.0, 4.0).map(lambda v: 0.0 if abs(v) < 1e-9 else v)


def _rel(a, b, scale, tol=1e-12):
    assert abs(a - b) <= tol * scale, (a, b, scale)


# ------------------------------------------------------------------------------------------
# Knee lock
# ------------------------------------------------------------------------------------------

@SETTINGS
@given(prm=walkers(), th1=st.floats(-0.6, 0.6), th2=st.floats(-1.0, 1.0),
       flex=st.floats(0.0, 0.8), qd=st.tuples(rates, rates, rates))
def test_knee_lock(prm, th1, th2, flex, qd):
    w = Walker(prm, prm.alpha_rad)
    q = np.array([th1, th2, th2 - flex])
    qd = np.array(qd)
    out = np.full(3, np.nan)
    knee_lock(q, qd, prm.to_array(), w.bs, w.bt, out)
    assert out[1] == out[2]
    # Generalised momentum along the admissible directions (1,0,0) and (0,1,1).
    M = w.mass_matrix(q)
    p0, p1 = M @ qd, M @ out
    scale = np.sum(np.abs(M) @ np.abs(qd))       # a typical momentum of this state
    _rel(p1[0], p0[0], scale)
    _rel(p1[1] + p1[2], p0[1] + p0[2], scale)
    # Physically: whole walker about the support contact, swing leg about the hip.
    pts = w.points(q)
    lscale = max(w.angular_momentum(q, qd, pts["P"])[1], w.angular_momentum(q, out, pts["P"])[1])
    for about, names in ((pts["P"], None), (pts["H"], ("sw_thigh", "sw_shank"))):
        L0, _ = w.angular_momentum(q, qd, about, names)
        L1, _ = w.angular_momentum(q, out, about, names)
        _rel(L1, L0, lscale)
    # A plastic impact never gains energy; it loses exactly the relative-motion part.
    T0, T1 = w.kinetic(q, qd), w.kinetic(q, out)
    assert T1 <= T0 * (1 + 1e-12) + 1e-15
    dv = qd - out
    assert T0 - T1 == pytest.approx(0.5 * dv @ M @ dv, rel=1e-8, abs=1e-12 * T0 + 1e-15)


def test_knee_lock_without_relative_motion_is_identity():
    prm = WalkerParams()
    w = Walker(prm, prm.alpha_rad)
    q, qd = np.array([0.1, 0.2, 0.0]), np.array([0.7, -1.3, -1.3])
    out = np.empty(3)
    knee_lock(q, qd, prm.to_array(), w.bs, w.bt, out)
    assert np.allclose(out, qd, rtol=1e-13, atol=1e-14)


# ------------------------------------------------------------------------------------------
# Heel strike
# ------------------------------------------------------------------------------------------

def strike_state(w: Walker, th1: float, alpha_lock: float):
    """theta2 that puts the locked swing foot's lowest point on the ground ahead."""
    def height(th2):
        return w.points(np.array([th1, th2, th2 - alpha_lock]))["low_w"] @ w.n

    def ahead(th2):
        p = w.points(np.array([th1, th2, th2 - alpha_lock]))
        return (p["A"] - p["C"]) @ w.d

    grid = np.linspace(-0.3, 1.4, 341)
    hs = np.array([height(x) for x in grid])
    for i in range(len(grid) - 1):
        if hs[i] < 0.0 <= hs[i + 1]:
            th2 = brentq(height, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-15)
            if ahead(th2) > 0.0:
                return th2
    return None


def _strike_case(prm, alpha_lock, th1, v1, v2):
    w_old = Walker(prm, prm.alpha_rad)
    th2 = strike_state(w_old, th1, alpha_lock)
    assume(th2 is not None)
    q = np.array([th1, th2, th2 - alpha_lock])
    qd = np.array([v1, v2, v2])
    return w_old, q, qd


def _check_strike(prm, alpha_lock, w_old, q, qd, knees_locked):
    q_out, qd_out = np.full(3, np.nan), np.full(3, np.nan)
    bs_new, bt_new = heel_strike(q, qd, prm.to_array(), w_old.bs, w_old.bt, alpha_lock,
                                 knees_locked, q_out, qd_out)
    _, bs_ref, bt_ref = bend_offsets(prm.thigh_length, prm.shank_length, alpha_lock)
    assert (bs_new, bt_new) == (pytest.approx(bs_ref, abs=1e-15), pytest.approx(bt_ref,
                                                                                abs=1e-15))
    w_new = Walker(prm, alpha_lock)
    # The old swing thigh's angle from the downward vertical equals minus the new support
    # thigh's angle from the upward vertical, theta1' - beta_thigh'.
    assert q[1] == pytest.approx(-(q_out[0] - bt_new), abs=1e-14)

    # Positions are continuous: everything measured from the new contact point.
    old, new = w_old.points(q), w_new.points(q_out)
    O_old, O_new = old["low_w"], new["P"]
    lt = prm.thigh_length
    pairs = [("H", "H"), ("A", "C"), ("K2", "K1"), ("tip_w", "tip_s"), ("K1", "K2"),
             ("tip_s", "tip_w"), ("C", "A"), ("g_ss", "g_ws"), ("g_st", "g_wt"),
             ("g_wt", "g_st"), ("g_ws", "g_ss")]
    for a, b in pairs:
        assert np.allclose(old[a] - O_old, new[b] - O_new, rtol=0, atol=1e-13 * lt), (a, b)
    # The new contact is on the ground, the old support contact too (both in their frames).
    assert abs(O_old @ w_old.n) < 1e-13

    # Kinetic energy never increases.
    T0, T1 = w_old.kinetic(q, qd), w_new.kinetic(q_out, qd_out)
    assert T1 <= T0 * (1 + 1e-12) + 1e-15

    # Angular momenta, before about the old points, after about the same points of the new
    # configuration (translation-invariant, so relative vectors suffice).
    checks = [(O_old, O_new, None, None)]        # whole walker about the new contact
    checks.append((old["H"], new["H"], ("sup_thigh", "sup_shank"), ("sw_thigh", "sw_shank")))
    if not knees_locked:                         # the new swing shank about its (free) knee
        checks.append((old["K1"], new["K2"], ("sup_shank",), ("sw_shank",)))
    # Tolerances relative to a typical magnitude: the whole walker's angular momentum terms.
    scale = max(w_old.angular_momentum(q, qd, O_old)[1],
                w_new.angular_momentum(q_out, qd_out, O_new)[1])
    for o0, o1, names0, names1 in checks:
        L0, _ = w_old.angular_momentum(q, qd, o0, names0)
        L1, _ = w_new.angular_momentum(q_out, qd_out, o1, names1)
        _rel(L1, L0, scale)
    return q_out, qd_out, T0, T1


@SETTINGS
@given(prm=walkers(max_alpha=20.0), alpha_lock_deg=st.floats(0.0, 20.0),
       th1=st.floats(0.2, 0.45), v1=rates, v2=rates)
def test_heel_strike_free_knee(prm, alpha_lock_deg, th1, v1, v2):
    alpha_lock = math.radians(alpha_lock_deg)
    w_old, q, qd = _strike_case(prm, alpha_lock, th1, v1, v2)
    q_out, qd_out, _, _ = _check_strike(prm, alpha_lock, w_old, q, qd, False)
    # The new swing knee starts at the old support bend.
    assert q_out[1] - q_out[2] == pytest.approx(prm.alpha_rad, abs=1e-13)


@SETTINGS
@given(prm=walkers(max_alpha=20.0), th1=st.floats(0.2, 0.45), v1=rates, v2=rates)
def test_heel_strike_locked_knees(prm, th1, v1, v2):
    prm = prm.replace(knees="locked")
    alpha = prm.alpha_rad
    w_old, q, qd = _strike_case(prm, alpha, th1, v1, v2)
    q_out, qd_out, _, _ = _check_strike(prm, alpha, w_old, q, qd, True)
    assert qd_out[1] == qd_out[2]
    assert q_out[1] - q_out[2] == pytest.approx(alpha, abs=1e-13)


# ------------------------------------------------------------------------------------------
# A push at the hip (impacts.hip_impulse)
# ------------------------------------------------------------------------------------------

@SETTINGS
@given(prm=walkers(), th1=st.floats(-0.5, 0.5), th2=st.floats(-0.8, 0.8),
       flex=st.floats(0.0, 0.8), qd=st.tuples(rates, rates, rates), locked=st.booleans(),
       px=st.floats(-5.0, 5.0), py=st.floats(-5.0, 5.0))
def test_hip_push(prm, th1, th2, flex, qd, locked, px, py):
    """An impulse P at the hip with the support foot held: the whole walker's angular
    momentum about the support contact changes by (H - contact) x P; nothing but the hip joint
    acts on the swing leg, so its angular momentum about the hip is unchanged (and, with the
    knee free, its shank's about the knee); the work done is P . (v_hip- + v_hip+) / 2."""
    from bentknee_gym.impacts import hip_impulse
    w = Walker(prm, prm.alpha_rad)
    q = np.array([th1, th2, th2 - flex])
    qd = np.array(qd)
    if locked:
        qd[2] = qd[1]
    out = np.full(3, np.nan)
    hip_impulse(q, qd, prm.to_array(), w.bs, w.bt, locked, px, py, out)
    if locked:
        assert out[1] == out[2]
    pts, vel0, _ = w.state(q, qd)
    _, vel1, _ = w.state(q, out)
    imp = np.array([px, py])
    # |H - P| |imp|, not |(H - P) x imp|: a cross product that cancels to roundoff (the hip
    # straight above the contact, a vertical push) has no relative accuracy of its own.
    scale = max(w.angular_momentum(q, qd, pts["P"])[1], w.angular_momentum(q, out, pts["P"])[1],
                np.linalg.norm(pts["H"] - pts["P"]) * np.linalg.norm(imp))
    L0, _ = w.angular_momentum(q, qd, pts["P"])
    L1, _ = w.angular_momentum(q, out, pts["P"])
    _rel(L1 - L0, _cross(pts["H"] - pts["P"], imp), scale)
    checks = [(pts["H"], ("sw_thigh", "sw_shank"))]
    if not locked:
        checks.append((pts["K2"], ("sw_shank",)))
    for about, names in checks:
        _rel(w.angular_momentum(q, out, about, names)[0],
             w.angular_momentum(q, qd, about, names)[0], scale)
    T0, T1 = w.kinetic(q, qd), w.kinetic(q, out)
    work = imp @ (vel0["H"] + vel1["H"]) / 2
    assert T1 - T0 == pytest.approx(work, abs=1e-11 * (T0 + T1 + abs(work)) + 1e-14)


def test_solve_is_lapack_dgesv():
    """impacts.solve, the impacts' linear solve, makes np.linalg.solve's LAPACK call (dgesv)
    on the same copies: bit for bit the numbers of scipy's dgesv, whatever the conditioning,
    and np.linalg.solve's errors."""
    from scipy.linalg import lapack

    from bentknee_gym.impacts import solve
    rng = np.random.default_rng(24)
    for n in (2, 3):
        for _ in range(300):
            a = rng.normal(size=(n, n)) * 10.0 ** rng.uniform(-6, 6, size=(n, n))
            b = rng.normal(size=n) * 10.0 ** rng.uniform(-6, 6)
            assert np.array_equal(solve(a, b), lapack.dgesv(a, b)[2])
    with pytest.raises(np.linalg.LinAlgError, match="singular"):
        solve(np.ones((3, 3)), np.ones(3))
    with pytest.raises(np.linalg.LinAlgError, match="infs or NaNs"):
        solve(np.eye(3), np.array([1.0, np.nan, 0.0]))
