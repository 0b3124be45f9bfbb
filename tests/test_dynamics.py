"""The equations of motion of bentknee_gym.dynamics against an independent sympy derivation.

Everything the kernels are compared with is built here, from the geometry stated in
docs/model.md and the docstring of dynamics.py, never from the code under test:

* the positions of the five masses (support shank, support thigh, hip point mass, swing thigh,
  swing shank) as functions of q = (theta1, theta2, theta3);
* each body's physical (counter-clockwise) angular velocity, computed from its link vector
  r as (r x r') / |r|^2, so the senses of theta1 (clockwise) and theta2, theta3
  (counter-clockwise) are derived, not assumed;
* L = T - V, from which M(q) = d2T/dq'^2 and h = (d/dq dT/dq') q' - dT/dq + dV/dq;
* the generalised forces by virtual work, Q_j = sum_k tau_k d(omega_k)/d(q'_j), from torques
  stated physically (hip motor on the swing thigh with its reaction on the support leg, knee
  damper on the swing shank with its reaction on the swing thigh, ankle torque on the support
  leg);
* the locked phase as the Lagrangian restricted to theta3 = theta2 - alpha_lock.

Parameters are drawn at random (lengths, masses, centre-of-mass offsets, inertias, hip mass,
foot radius 0 and > 0 on every foot geometry, nonzero slope, bend 0..30 deg) through
WalkerParams, so the mapping of to_array() is exercised too.

The foot geometries are built here from their descriptions (WalkerParams.foot_geometry), as the
arc's centre placed a distance rho from the shank tip along a direction turned gamma from the
shank axis towards the hip: 'shank_axis' rho = R, gamma = 0; 'chord' rho = R, gamma = beta_shank
(the chord of the bent leg); 'below_tip' rho = 0. The code instead uses the centre's offset from
the knee in the shank frame.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from bentknee_gym import dynamics as dyn
from bentknee_gym.params import FOOT_GEOMETRIES, WalkerParams, bend_offsets

# ------------------------------------------------------------------------------------------
# The independent derivation
# ------------------------------------------------------------------------------------------

TH = sp.symbols("theta1:4", real=True)
W = sp.symbols("omega1:4", real=True)
(LT, LS, MT, MS, AT, AS, IT, IS, MH, G, SL, R, BS, BT, K, GAM, TA, ALK, RHO, FG) = sp.symbols(
    "l_t l_s m_t m_s a_t a_s I_t I_s m_h g s R beta_s beta_t k gamma3 T_a alpha_lock rho gamma_f",
    real=True)
PAR = (LT, LS, MT, MS, AT, AS, IT, IS, MH, G, SL, R, BS, BT, RHO, FG)


def _e(a):
    """Unit vector at angle a from the upward vertical, positive forward."""
    return sp.Matrix([sp.sin(a), sp.cos(a)])


def _u(a):
    """Unit vector at angle a from the downward vertical, positive forward."""
    return sp.Matrix([sp.sin(a), -sp.cos(a)])


def _rate(expr, q, w):
    """d/dt of expr(q) along q' = w."""
    return sum((sp.diff(expr, qi) * wi for qi, wi in zip(q, w)), sp.Integer(0))


def _omega(r, q, w):
    """Physical (counter-clockwise) angular velocity of a body with link vector r(q)."""
    rd = r.applyfunc(lambda c: _rate(c, q, w))
    return sp.simplify((r[0] * rd[1] - r[1] * rd[0]) / (r[0] ** 2 + r[1] ** 2))


def _lagrange(T, V, q, w):
    """M and h of M q'' + h = Q from T(q, w) (quadratic in w) and V(q)."""
    n = len(q)
    M = sp.Matrix(n, n, lambda i, j: sp.diff(T, w[i], w[j]))
    h = sp.Matrix(n, 1, lambda i, _: sum((sp.diff(T, w[i], q[j]) * w[j] for j in range(n)),
                                         sp.Integer(0)) - sp.diff(T, q[i]) + sp.diff(V, q[i]))
    return M, h


class Derivation:
    """The walker's kinematics and equations of motion, derived from the model description."""

    def __init__(self):
        th1, th2, th3 = TH
        d = sp.Matrix([sp.cos(SL), -sp.sin(SL)])
        n = sp.Matrix([sp.sin(SL), sp.cos(SL)])
        psi_s, psi_t = th1 + BS, th1 - BT
        C = R * n + R * psi_s * d                    # support arc centre (rolls without slip)
        tip_s = C - RHO * _e(psi_s - FG)             # support shank tip: the centre is rho
        #                                              from it, gamma_f back from the shank axis
        K1 = tip_s + LS * _e(psi_s)                  # support knee
        H = K1 + LT * _e(psi_t)                      # hip
        K2 = H + LT * _u(th2)                        # swing knee
        tip_w = K2 + LS * _u(th3)                    # swing shank tip
        A = tip_w - RHO * _u(th3 + FG)               # swing arc centre
        self.pts = {"C": C, "K1": K1, "H": H, "tip_s": tip_s, "K2": K2, "tip_w": tip_w, "A": A,
                    "P": C - R * n, "low_w": A - R * n}
        self.d, self.n = d, n
        # Centres of mass with their masses.
        coms = [(MS, K1 - AS * _e(psi_s)),   # support shank
                (MT, H - AT * _e(psi_t)),    # support thigh
                (MH, H),                     # hip point mass
                (MT, H + AT * _u(th2)),      # swing thigh
                (MS, K2 + AS * _u(th3))]     # swing shank
        self.coms = coms
        # Physical angular velocities from each body's link vector.
        self.om_ss = _omega(K1 - tip_s, TH, W)
        self.om_st = _omega(H - K1, TH, W)
        self.om_wt = _omega(K2 - H, TH, W)
        self.om_ws = _omega(tip_w - K2, TH, W)
        om = (self.om_ss, self.om_st, self.om_wt, self.om_ws)
        T = sp.Integer(0)
        for m, r in coms:
            v = r.applyfunc(lambda c: _rate(c, TH, W))
            T += m * (v[0] ** 2 + v[1] ** 2) / 2
        T += (IS * self.om_ss ** 2 + IT * self.om_st ** 2 + IT * self.om_wt ** 2
              + IS * self.om_ws ** 2) / 2
        V = G * sum((m * r[1] for m, r in coms), sp.Integer(0))
        self.T, self.V = T, V
        self.M, self.h = _lagrange(T, V, TH, W)

        # Generalised forces by virtual work from the physical torques (counter-clockwise
        # positive): hip motor T2 = -k theta3 on the swing thigh, reaction on the support leg;
        # knee damper T3 = -gamma3 * (relative rate) on the swing shank, reaction on the
        # swing thigh; ankle torque on the support leg, T_a > 0 pushing the hip forward
        # (clockwise, i.e. -T_a counter-clockwise).
        T2 = -K * th3
        T3 = -GAM * (self.om_ws - self.om_wt)
        torques = [(T2, self.om_wt), (-T2, self.om_st), (T3, self.om_ws), (-T3, self.om_wt),
                   (-TA, self.om_ss)]
        self.Q = sp.Matrix([sum((tau * sp.diff(o, wj) for tau, o in torques), sp.Integer(0))
                            for wj in W])
        self.powers = {"e_in": sp.Abs(W[1] * T2),
                       "hip": T2 * (self.om_wt - self.om_st),
                       "ankle": -TA * self.om_ss,
                       "damper": -T3 * (self.om_ws - self.om_wt)}

        # Locked phase: theta3 = theta2 - alpha_lock, theta3' = theta2'.
        sub = {th3: th2 - ALK, W[2]: W[1]}
        q2, w2 = (th1, th2), (W[0], W[1])
        self.Ml, self.hl = _lagrange(T.subs(sub), V.subs(sub), q2, w2)
        hip_torques = [(T2, self.om_wt), (-T2, self.om_st)]
        ankle = [(-TA, self.om_ss)]
        self.Ql_hip = sp.Matrix([sum((tau.subs(sub) * sp.diff(o.subs(sub), wj)
                                      for tau, o in hip_torques), sp.Integer(0)) for wj in w2])
        self.Ql_ankle = sp.Matrix([sum((tau * sp.diff(o.subs(sub), wj) for tau, o in ankle),
                                       sp.Integer(0)) for wj in w2])

        args = (TH, W, PAR)
        fargs = (TH, W, PAR, (K, GAM, TA))
        lam = lambda args_, expr: sp.lambdify(args_, expr, modules="numpy", cse=True)  # noqa
        self.f_M = lam(args, self.M)
        self.f_h = lam(args, self.h)
        self.f_Q = lam(fargs, self.Q)
        self.f_TV = lam(args, [T, V])
        self.f_pow = lam(fargs, [self.powers[k] for k in ("e_in", "hip", "ankle", "damper")])
        largs = (TH[:2], W[:2], PAR, (K, TA, ALK))
        self.f_Ml = lam(largs, self.Ml)
        self.f_hl = lam(largs, self.hl)
        self.f_Ql_hip = lam(largs, self.Ql_hip)
        self.f_Ql_ankle = lam(largs, self.Ql_ankle)
        self.pt_names = list(self.pts)
        f_pts = lam((TH, PAR), [self.pts[k] for k in self.pt_names])
        self.f_pts = lambda q, par: dict(zip(self.pt_names, f_pts(q, par)))
        foot_h = self.pts["low_w"].dot(n)
        feats = [foot_h, _rate(foot_h, TH, W), (A - C).dot(d), H.dot(n), H.dot(d)]
        self.f_swing = lam(args, feats)
        self.f_omega = lam(args, list(om))


@pytest.fixture(scope="module")
def der():
    return Derivation()


# ------------------------------------------------------------------------------------------
# Random walkers and states
# ------------------------------------------------------------------------------------------

def random_params(rng, R=None, slope=None, alpha=None, **over):
    lt, ls = rng.uniform(0.2, 0.7), rng.uniform(0.2, 0.7)
    kw = dict(thigh_length=lt, shank_length=ls,
              thigh_mass=rng.uniform(0.3, 5.0), shank_mass=rng.uniform(0.3, 5.0),
              thigh_com=rng.choice([0.0, lt, rng.uniform(0, lt), rng.uniform(0, lt)]),
              shank_com=rng.choice([0.0, ls, rng.uniform(0, ls), rng.uniform(0, ls)]),
              thigh_inertia=rng.choice([0.0, rng.uniform(0, 0.1)]),
              shank_inertia=rng.uniform(0.001, 0.1),
              hip_mass=rng.choice([0.0, rng.uniform(0, 10.0)]),
              gravity=rng.uniform(1.0, 20.0),
              slope=rng.uniform(-15, 15) if slope is None else slope,
              foot_radius=rng.choice([0.0, rng.uniform(0.01, 0.9) * ls]) if R is None else R,
              alpha=rng.uniform(0, 30) if alpha is None else alpha,
              k=rng.uniform(-5, 15), gamma3=rng.uniform(0, 1))
    kw.update(over)
    return WalkerParams(**kw)


def foot_rho_gamma(prm: WalkerParams, bs: float) -> tuple[float, float]:
    """rho, gamma of the derivation for the walker's foot geometry (see the module docstring);
    bs: beta_shank of the walker's own bend alpha."""
    return {"shank_axis": (prm.foot_radius, 0.0), "chord": (prm.foot_radius, bs),
            "below_tip": (0.0, 0.0)}[prm.foot_geometry]


def sym_par(prm: WalkerParams):
    """The parameter tuple of the derivation, taken from the fields (not from to_array)."""
    _, bs, bt = bend_offsets(prm.thigh_length, prm.shank_length, math.radians(prm.alpha))
    rho, gam = foot_rho_gamma(prm, bs)
    return (prm.thigh_length, prm.shank_length, prm.thigh_mass, prm.shank_mass, prm.thigh_com,
            prm.shank_com, prm.thigh_inertia, prm.shank_inertia, prm.hip_mass, prm.gravity,
            math.radians(prm.slope), prm.foot_radius, bs, bt, rho, gam), bs, bt


def random_state(rng):
    q = np.array([rng.uniform(-0.8, 0.8), rng.uniform(-1.2, 1.2), rng.uniform(-1.5, 1.0)])
    qd = rng.uniform(-4, 4, 3)
    return q, qd


def code_M_h(q, qd, prm, bs, bt):
    M, h = np.empty((3, 3)), np.empty(3)
    dyn.mass_matrix_bias(q, qd, prm.to_array(), bs, bt, M, h)
    return M, h


N_CASES = 60


def _cases(seed, n=N_CASES, **kw):
    rng = np.random.default_rng(seed)
    fixed_geom = kw.pop("foot_geometry", None)
    out = []
    for i in range(n):
        # Force the interesting corners in: point foot, rolling foot, level, sloped.
        R = 0.0 if i % 4 == 0 else None
        slope = 0.0 if i % 3 == 0 else None
        geom = fixed_geom or FOOT_GEOMETRIES[(i // 4) % len(FOOT_GEOMETRIES)]
        prm = random_params(rng, R=R, slope=slope, foot_geometry=geom, **kw)
        q, qd = random_state(rng)
        out.append((prm, q, qd))
    return out


# ------------------------------------------------------------------------------------------
# Support-leg geometry
# ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("lt, ls, alpha_deg", [(0.4, 0.4, 10.0), (0.3, 0.5, 25.0),
                                                (0.55, 0.25, 30.0), (0.4, 0.45, 0.5),
                                                (0.2, 0.7, 17.0)])
@pytest.mark.parametrize("theta1", [0.0, 0.3, -0.25])
def test_bend_offsets_geometry(lt, ls, alpha_deg, theta1):
    """Build the rigid support leg from (chord, beta_shank, beta_thigh) and measure it."""
    alpha = math.radians(alpha_deg)
    chord, bs, bt = bend_offsets(lt, ls, alpha)
    e = lambda a: np.array([math.sin(a), math.cos(a)])  # noqa: E731
    tip = np.zeros(2)
    knee = tip + ls * e(theta1 + bs)
    hip = knee + lt * e(theta1 - bt)
    # Hip-to-tip distance is the chord, and the chord is at theta1 from the upward vertical.
    assert np.linalg.norm(hip - tip) == pytest.approx(chord, rel=1e-13)
    assert math.atan2(hip[0] - tip[0], hip[1] - tip[1]) == pytest.approx(theta1, abs=1e-13)
    # The knee flexion (angle between the shank's and the thigh's directions) is alpha.
    a, b = knee - tip, hip - knee
    flex = math.atan2(a[0] * b[1] - a[1] * b[0], a @ b)   # thigh turned counter-clockwise
    assert flex == pytest.approx(alpha, abs=1e-13)
    # The knee is ahead of the chord: positive along the chord's forward normal.
    fwd = np.array([math.cos(theta1), -math.sin(theta1)])
    off = (knee - tip) @ fwd
    if alpha > 0:
        assert off > 0
    assert off == pytest.approx(ls * math.sin(bs), abs=1e-14)
    assert off == pytest.approx(lt * math.sin(bt), abs=1e-14)
    if theta1 == 0.0 and alpha > 0:
        assert knee[0] > tip[0] and knee[0] > hip[0]
    # The numba twin gives the same split.
    assert np.allclose(dyn.bend_offsets_nb(lt, ls, alpha), (bs, bt), rtol=1e-15, atol=1e-16)


def test_bend_offsets_straight_leg():
    chord, bs, bt = bend_offsets(0.4, 0.35, 0.0)
    assert (chord, bs, bt) == (pytest.approx(0.75, rel=1e-15), 0.0, 0.0)


def test_derived_angular_velocities(der):
    """The senses used by the model: the support leg turns clockwise with theta1, the swing
    links counter-clockwise with theta2 and theta3 (derived from the link vectors)."""
    assert sp.simplify(der.om_ss + W[0]) == 0
    assert sp.simplify(der.om_st + W[0]) == 0
    assert sp.simplify(der.om_wt - W[1]) == 0
    assert sp.simplify(der.om_ws - W[2]) == 0


def test_support_foot_rolls_without_slip(der):
    """The material point of the support foot at the contact has zero velocity, the contact
    lies on the ground line and the arc centre stays R above it (checks the derivation's
    foot model, which the code must then match)."""
    C, P = der.pts["C"], der.pts["P"]
    vC = C.applyfunc(lambda c: _rate(c, TH, W))
    omega = der.om_ss                                  # counter-clockwise
    r = P - C
    v_material = vC + omega * sp.Matrix([-r[1], r[0]])
    assert sp.simplify(v_material[0]) == 0 and sp.simplify(v_material[1]) == 0
    assert sp.simplify(P.dot(der.n)) == 0
    assert sp.simplify(C.dot(der.n) - R) == 0


# ------------------------------------------------------------------------------------------
# Mass matrix and bias terms
# ------------------------------------------------------------------------------------------

def _close(a, b, rel):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(np.max(np.abs(b)), 1e-300)
    assert np.max(np.abs(a - b)) <= rel * scale, (a, b)


@pytest.mark.parametrize("seed", [1, 2])
def test_mass_matrix_and_bias(der, seed):
    for prm, q, qd in _cases(seed):
        par, bs, bt = sym_par(prm)
        M, h = code_M_h(q, qd, prm, bs, bt)
        M_ref = np.array(der.f_M(q, qd, par), float)
        h_ref = np.array(der.f_h(q, qd, par), float).ravel()
        _close(M, M_ref, 1e-10)
        _close(h, h_ref, 1e-10)
        # Velocity and gravity parts separately (gravity alone at zero rates).
        M0, h0 = code_M_h(q, np.zeros(3), prm, bs, bt)
        _close(h0, np.array(der.f_h(q, np.zeros(3), par), float).ravel(), 1e-10)
        _close(h - h0, h_ref - np.array(der.f_h(q, np.zeros(3), par), float).ravel(), 1e-9)


def test_mass_matrix_positive_definite_and_symmetric():
    for prm, q, qd in _cases(7, n=40):
        _, bs, bt = sym_par(prm)
        M, _ = code_M_h(q, qd, prm, bs, bt)
        assert np.array_equal(M, M.T)
        assert np.min(np.linalg.eigvalsh(M)) > 0


def test_energies(der):
    for prm, q, qd in _cases(3, n=40):
        par, bs, bt = sym_par(prm)
        T_ref, V_ref = der.f_TV(q, qd, par)
        p = prm.to_array()
        assert dyn.kinetic_energy(q, qd, p, bs, bt) == pytest.approx(T_ref, rel=1e-10)
        assert dyn.potential_energy(q, p, bs, bt) == pytest.approx(
            V_ref, rel=1e-10, abs=1e-10 * prm.total_mass * prm.gravity * prm.leg_length)


# ------------------------------------------------------------------------------------------
# Generalised forces and accelerations
# ------------------------------------------------------------------------------------------

def _rhs(q, qd, prm, bs, bt, phase, k, ta):
    y = np.zeros(dyn.NY)
    y[0:3], y[3:6] = q, qd
    dy = np.full(dyn.NY, np.nan)
    dyn.rhs(y, dy, prm.to_array(), bs, bt, phase, k, ta, np.empty((3, 3)), np.empty(3),
            np.empty(3))
    return dy


@pytest.mark.parametrize("seed", [11, 12])
def test_swing_phase_accelerations_and_powers(der, seed):
    rng = np.random.default_rng(seed + 100)
    for prm, q, qd in _cases(seed):
        par, bs, bt = sym_par(prm)
        k, ta = prm.k, rng.uniform(-3, 3)
        dy = _rhs(q, qd, prm, bs, bt, dyn.SWING, k, ta)
        fpar = (k, prm.gamma3, ta)
        M = np.array(der.f_M(q, qd, par), float)
        h = np.array(der.f_h(q, qd, par), float).ravel()
        Q = np.array(der.f_Q(q, qd, par, fpar), float).ravel()
        acc = np.linalg.solve(M, Q - h)
        _close(dy[3:6], acc, 1e-9)
        assert np.array_equal(dy[0:3], qd)
        e_in, hip, ankle, damper = (float(x) for x in der.f_pow(q, qd, par, fpar))
        dyd = dy[dyn.Y_D_KNEE]
        assert dy[dyn.Y_E_IN] == pytest.approx(e_in, rel=1e-12, abs=1e-15)
        assert dy[dyn.Y_W_HIP_NET] == pytest.approx(hip, rel=1e-12, abs=1e-15)
        assert dy[dyn.Y_W_HIP_ABS] == pytest.approx(abs(hip), rel=1e-12, abs=1e-15)
        assert dy[dyn.Y_W_HIP_POS] == pytest.approx(max(hip, 0.0), rel=1e-12, abs=1e-15)
        assert dy[dyn.Y_W_ANK_NET] == pytest.approx(ankle, rel=1e-12, abs=1e-15)
        assert dy[dyn.Y_W_ANK_POS] == pytest.approx(max(ankle, 0.0), rel=1e-12, abs=1e-15)
        assert dyd == pytest.approx(damper, rel=1e-12, abs=1e-15) and dyd >= 0.0
        # Power balance: the generalised forces do exactly the actuators' work.
        assert Q @ qd == pytest.approx(hip + ankle - damper, rel=1e-10, abs=1e-12)


def test_generalised_forces_separately(der):
    """Each actuator alone, so a sign error cannot hide behind another term."""
    for prm, q, qd in _cases(21, n=20):
        par, bs, bt = sym_par(prm)
        M = np.array(der.f_M(q, qd, par), float)
        h = np.array(der.f_h(q, qd, par), float).ravel()
        for k, gam, ta in [(6.0, 0.0, 0.0), (0.0, 0.7, 0.0), (0.0, 0.0, 2.5)]:
            prm_i = prm.replace(gamma3=gam)
            Q = np.array(der.f_Q(q, qd, par, (k, gam, ta)), float).ravel()
            dy = _rhs(q, qd, prm_i, bs, bt, dyn.SWING, k, ta)
            _close(dy[3:6], np.linalg.solve(M, Q - h), 1e-9)
    # The physical forces themselves: hip +T2 on both theta1 and theta2; damper -T3 on the
    # thigh row and +T3 on the shank row; ankle +T_a on theta1.
    q, qd = np.array([0.1, -0.2, -0.4]), np.array([1.0, -0.5, 2.0])
    par = sym_par(WalkerParams())[0]
    assert np.allclose(np.array(der.f_Q(q, qd, par, (2.0, 0.0, 0.0)), float).ravel(),
                       [0.8, 0.8, 0.0])
    assert np.allclose(np.array(der.f_Q(q, qd, par, (0.0, 0.5, 0.0)), float).ravel(),
                       [0.0, 1.25, -1.25])
    assert np.allclose(np.array(der.f_Q(q, qd, par, (0.0, 0.0, 1.5)), float).ravel(),
                       [1.5, 0.0, 0.0])


@pytest.mark.parametrize("hip_after_lock", [False, True])
def test_locked_phase_accelerations(der, hip_after_lock):
    rng = np.random.default_rng(31 + hip_after_lock)
    for prm, q, qd in _cases(31 + hip_after_lock, n=40,
                             hip_torque_after_lock=hip_after_lock):
        par, bs, bt = sym_par(prm)
        alpha_lock = rng.uniform(0, 0.5)
        k, ta = prm.k, rng.uniform(-3, 3)
        q = np.array([q[0], q[1], q[1] - alpha_lock])
        qd = np.array([qd[0], qd[1], qd[1]])
        dy = _rhs(q, qd, prm, bs, bt, dyn.LOCKED, k, ta)
        lp = (k, ta, alpha_lock)
        Ml = np.array(der.f_Ml(q[:2], qd[:2], par, lp), float)
        hl = np.array(der.f_hl(q[:2], qd[:2], par, lp), float).ravel()
        Ql = np.array(der.f_Ql_ankle(q[:2], qd[:2], par, lp), float).ravel()
        if hip_after_lock:
            Ql = Ql + np.array(der.f_Ql_hip(q[:2], qd[:2], par, lp), float).ravel()
        acc = np.linalg.solve(Ml, Ql - hl)
        _close(dy[3:5], acc, 1e-9)
        assert dy[5] == dy[4]
        assert dy[dyn.Y_D_KNEE] == 0.0
        t2 = -k * q[2] if hip_after_lock else 0.0
        assert dy[dyn.Y_W_HIP_NET] == pytest.approx(t2 * (qd[0] + qd[1]), rel=1e-12, abs=1e-15)
        assert dy[dyn.Y_W_ANK_NET] == pytest.approx(ta * qd[0], rel=1e-12, abs=1e-15)


# ------------------------------------------------------------------------------------------
# Landmark points and the swing foot
# ------------------------------------------------------------------------------------------

def test_points(der):
    names = {dyn.PT_CONTACT: "P", dyn.PT_SUP_KNEE: "K1", dyn.PT_HIP: "H",
             dyn.PT_SW_KNEE: "K2", dyn.PT_SW_TIP: "tip_w", dyn.PT_SUP_TIP: "tip_s",
             dyn.PT_SW_ARC: "A", dyn.PT_SW_LOW: "low_w", dyn.PT_SUP_ARC: "C"}
    assert sorted(names) == list(range(dyn.N_POINTS))
    for prm, q, _ in _cases(41, n=40):
        par, bs, bt = sym_par(prm)
        out = np.full((dyn.N_POINTS, 2), np.nan)
        dyn.points(q, prm.to_array(), bs, bt, out)
        ref = der.f_pts(q, par)
        for i, name in names.items():
            assert np.allclose(out[i], np.array(ref[name], float).ravel(), rtol=0, atol=1e-13), \
                name
        # Link lengths, measured on the code's points.
        lt, ls = prm.thigh_length, prm.shank_length
        dist = lambda a, b, out=out: np.linalg.norm(out[a] - out[b])  # noqa: E731
        assert dist(dyn.PT_HIP, dyn.PT_SUP_KNEE) == pytest.approx(lt, rel=1e-12)
        assert dist(dyn.PT_HIP, dyn.PT_SW_KNEE) == pytest.approx(lt, rel=1e-12)
        assert dist(dyn.PT_SUP_TIP, dyn.PT_SUP_KNEE) == pytest.approx(ls, rel=1e-12)
        assert dist(dyn.PT_SW_TIP, dyn.PT_SW_KNEE) == pytest.approx(ls, rel=1e-12)
        if prm.foot_radius > 0:
            R = prm.foot_radius
            assert dist(dyn.PT_SUP_ARC, dyn.PT_CONTACT) == pytest.approx(R, rel=1e-12)
            # The tip is on the arc, or (below_tip) at its centre.
            rho = 0.0 if prm.foot_geometry == "below_tip" else R
            assert dist(dyn.PT_SUP_ARC, dyn.PT_SUP_TIP) == pytest.approx(rho, rel=1e-12, abs=1e-14)
            assert dist(dyn.PT_SW_ARC, dyn.PT_SW_TIP) == pytest.approx(rho, rel=1e-12, abs=1e-14)


def test_swing_foot(der):
    eps = 1e-6
    for prm, q, qd in _cases(51, n=40):
        par, bs, bt = sym_par(prm)
        p = prm.to_array()
        got = np.array(dyn.swing_foot(q, qd, p, bs, bt))
        ref = np.array(der.f_swing(q, qd, par), float)
        assert np.allclose(got, ref, rtol=1e-12, atol=1e-13)
        # The rate by central finite differences of the code's own height along q + t qd.
        fp = dyn.swing_foot(q + eps * qd, qd, p, bs, bt)[0]
        fm = dyn.swing_foot(q - eps * qd, qd, p, bs, bt)[0]
        assert got[1] == pytest.approx((fp - fm) / (2 * eps), rel=1e-6, abs=1e-8)
        # Height of the lowest point = distance of the swing arc's circle to the ground line.
        out = np.empty((dyn.N_POINTS, 2))
        dyn.points(q, p, bs, bt, out)
        n = np.array([math.sin(prm.slope_rad), math.cos(prm.slope_rad)])
        assert got[0] == pytest.approx(out[dyn.PT_SW_ARC] @ n - prm.foot_radius, abs=1e-13)
        assert got[3] == pytest.approx(out[dyn.PT_HIP] @ n, abs=1e-13)
