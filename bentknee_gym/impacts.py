"""Knee lock and heel strike as constrained impulse problems.

Both impacts are plastic and instantaneous. An impulse acts only along the directions that the
new constraints forbid, so with J_post the map from the post-impact generalised rates to the
velocities of a model that contains the pre-impact motion too, the velocity jump solves

    (J_post^T M J_post) p+ = J_post^T M v-,

i.e. the generalised momentum along every admissible direction is conserved and the new rates
are the M-orthogonal projection of the old ones (so an impact never gains kinetic energy).

Knee lock: the 3-DOF swing-phase model itself, J_post = A (theta3' = theta2'); the impulsive
knee torque acts along (0, -1, 1), so p1 and p2 + p3 of M q' are conserved.

Heel strike: a free-floating 6-DOF model z = (x_hip, y_hip, phi_At, phi_As, phi_Bt, phi_Bs) of
both legs (A: the old support leg, B: the old swing leg; phi the angles of thigh and shank from
the downward vertical, counter-clockwise). Impulses act at the new contact and at B's knee (its
brake holds it at the lock angle); the old support foot leaves the ground and A's knee is free.
So the angular momentum of the whole walker about the new contact, of leg A about the hip and of
A's shank about its knee are conserved.

With a foot (R > 0) the new contact is the arc's contact point and the new support leg rolls
from the impact on (foot_impact = 'contact'). foot_impact = 'tip' takes the impulse at the shank
tip instead, the new support leg pivoting about it, as point-foot impact equations would; the
rolling dynamics then starts from those rates (a modelling reading, not a consistent impact:
see docs/feet.md).
"""

from __future__ import annotations

import math

import numpy as np
from numba import types
from ._jit import jit, runtime

from .dynamics import mass_matrix_bias, support_hip_column, support_hip_column_tip
from .params import P_AS, P_AT, P_IMPACT_TIP, P_IS, P_IT, P_LS, P_LT, P_MH, P_MS, P_MT

try:  # numba's own binding of LAPACK's dgesv: the routine np.linalg.solve calls
    from numba.np.linalg import F_INT_nptype as _F_INT, _LAPACK

    _XGESV = _LAPACK().numba_xgesv(types.float64)
except Exception:  # pragma: no cover  (another numba: np.linalg.solve itself, below)
    _XGESV = None


if _XGESV is not None:
    @jit
    def solve(a, b):
        """np.linalg.solve(a, b) for a square float64 matrix a and a vector b: the same call
        of LAPACK's dgesv numba makes for it, on the same copies (a in Fortran order, b), so
        the same numbers and the same errors, without np.linalg.solve's generic layout
        handling, whose compile (its slice checks format error messages) took 5 s of a cold
        first step. tests/test_impacts.py compares it bit for bit with scipy's dgesv."""
        n = a.shape[0]
        for i in range(n):
            for j in range(n):
                if not math.isfinite(a[i, j]):
                    raise np.linalg.LinAlgError("Array must not contain infs or NaNs.")
        for i in range(n):
            if not math.isfinite(b[i]):
                raise np.linalg.LinAlgError("Array must not contain infs or NaNs.")
        af = np.empty((n, n))  # a in Fortran order: af[j, i] = a[i, j]
        x = np.empty(n)
        for i in range(n):
            x[i] = b[i]
            for j in range(n):
                af[j, i] = a[i, j]
        ipiv = np.empty(n, dtype=_F_INT)
        r = _XGESV(100, n, 1, af.ctypes, n, ipiv.ctypes, x.ctypes, n)  # 100: ord("d")
        # (af and ipiv read after the call: numba keeps them alive through it)
        if r < 0 or af.size != n * n or ipiv.size != n:
            raise RuntimeError("LAPACK's dgesv is unavailable (scipy.linalg.cython_lapack)")
        if r > 0:
            raise np.linalg.LinAlgError("Matrix is singular to machine precision.")
        return x
else:  # pragma: no cover
    @jit
    def solve(a, b):
        """np.linalg.solve(a, b)."""
        return np.linalg.solve(a, b)


@jit
def knee_lock(q, qd, p, bs, bt, qd_out):
    """Rates just after the swing knee locks (qd_out[1] == qd_out[2])."""
    M = np.empty((3, 3))
    h = np.empty(3)
    mass_matrix_bias(q, qd, p, bs, bt, M, h)
    # Momentum along the admissible directions (1,0,0) and (0,1,1).
    mq = M @ qd
    r1 = mq[0]
    r2 = mq[1] + mq[2]
    m11 = M[0, 0]
    m12 = M[0, 1] + M[0, 2]
    m22 = M[1, 1] + 2.0 * M[1, 2] + M[2, 2]
    det = m11 * m22 - m12 * m12
    qd_out[0] = (m22 * r1 - m12 * r2) / det
    qd_out[1] = (m11 * r2 - m12 * r1) / det
    qd_out[2] = qd_out[1]


@jit
def floating_mass_matrix(z, p):
    """6x6 mass matrix of the free two-leg chain in z = (x_hip, y_hip, phi_At, phi_As, phi_Bt,
    phi_Bs)."""
    lt, mt, ms = p[P_LT], p[P_MT], p[P_MS]
    at, as_, it, is_, mh = p[P_AT], p[P_AS], p[P_IT], p[P_IS], p[P_MH]
    Me = np.zeros((6, 6))
    mleg = mt + ms
    m_all = mh + 2.0 * mleg
    Me[0, 0] = m_all
    Me[1, 1] = m_all
    for leg in range(2):
        it_ = 2 + 2 * leg     # thigh angle index
        is_i = 3 + 2 * leg    # shank angle index
        ct, st = math.cos(z[it_]), math.sin(z[it_])
        cs, ss = math.cos(z[is_i]), math.sin(z[is_i])
        # u'(phi) = (cos phi, sin phi): velocity of a point at distance r along u(phi).
        ft = mt * at + ms * lt     # first moment of the leg about the hip along the thigh
        fs = ms * as_
        Me[0, it_] = ft * ct
        Me[1, it_] = ft * st
        Me[0, is_i] = fs * cs
        Me[1, is_i] = fs * ss
        Me[it_, it_] = mt * at * at + ms * lt * lt + it
        Me[is_i, is_i] = ms * as_ * as_ + is_
        Me[it_, is_i] = ms * lt * as_ * (ct * cs + st * ss)
    for i in range(6):
        for j in range(i):
            Me[i, j] = Me[j, i]
    return Me


@jit
def support_jacobian(th1, p, bs, bt, stance_first, at_tip=False):
    """6x3 map from (theta1', theta2', theta3') rates to z rates when leg B (stance_first=False:
    leg A) is the support leg with offsets bs, bt, rolling on its foot (at_tip: pivoting about
    its shank tip)."""
    J = np.zeros((6, 3))
    if at_tip:
        jx, jy = support_hip_column_tip(th1, p, bs, bt)
    else:
        jx, jy = support_hip_column(th1, p, bs, bt)
    J[0, 0] = jx
    J[1, 0] = jy
    sup = 2 if stance_first else 4
    swg = 4 if stance_first else 2
    # A support link's down-angle is minus its up-angle: phi = -(theta1 -/+ beta).
    J[sup, 0] = -1.0
    J[sup + 1, 0] = -1.0
    J[swg, 1] = 1.0
    J[swg + 1, 2] = 1.0
    return J


@jit
def heel_strike(q, qd, p, bs, bt, alpha_lock, knees_locked, q_out, qd_out):
    """Post-impact state of the next step, legs relabelled.

    q, qd: pre-impact state (the swing knee locked at alpha_lock, so theta3 = theta2 -
    alpha_lock); bs, bt: the old support leg's offsets. The new support leg is the old swing leg
    with bend alpha_lock; the new swing leg's knee starts at the old support bend bs + bt. With
    knees_locked, the new swing knee stays rigid too (compass gait): then qd_out[2] == qd_out[1].
    """
    bs_new = math.atan2(p[P_LT] * math.sin(alpha_lock), p[P_LS] + p[P_LT] * math.cos(alpha_lock)) \
        if alpha_lock != 0.0 else 0.0
    bt_new = alpha_lock - bs_new
    # Angles: z = (., ., A thigh, A shank, B thigh, B shank); A = old support.
    z = np.zeros(6)
    z[2] = -(q[0] - bt)
    z[3] = -(q[0] + bs)
    z[4] = q[1]
    z[5] = q[2]
    q_out[0] = bt_new - q[1]
    q_out[1] = z[2]
    q_out[2] = z[3]
    Me = floating_mass_matrix(z, p)
    # (run-time flags: one compiled support_jacobian for both calls)
    J_old = support_jacobian(q[0], p, bs, bt, runtime(True), runtime(False))
    J_new = support_jacobian(q_out[0], p, bs_new, bt_new, runtime(False), p[P_IMPACT_TIP] != 0.0)
    v_minus = J_old @ qd
    # With locked knees the new swing knee stays rigid: only (theta1', theta2') are free.
    A = np.zeros((3, 2))
    A[0, 0] = 1.0
    A[1, 1] = 1.0
    A[2, 1] = 1.0
    Jp = J_new @ A if knees_locked else J_new
    sol = solve(Jp.T @ Me @ Jp, Jp.T @ (Me @ v_minus))
    qd_out[0] = sol[0]
    qd_out[1] = sol[1]
    qd_out[2] = sol[1] if knees_locked else sol[2]
    return bs_new, bt_new


@jit
def hip_impulse(q, qd, p, bs, bt, locked, px, py, qd_out):
    """Rates after an impulse (px, py) [N s] on the hip (a push), the support foot staying on the
    ground: M dq' = J_hip^T P, restricted to theta3' = theta2' when the swing knee is locked."""
    M = np.empty((3, 3))
    h = np.empty(3)
    mass_matrix_bias(q, qd, p, bs, bt, M, h)
    jx, jy = support_hip_column(q[0], p, bs, bt)
    # Only theta1 moves the hip in these coordinates (the swing leg hangs from it).
    g1 = jx * px + jy * py
    if locked:
        m11 = M[0, 0]
        m12 = M[0, 1] + M[0, 2]
        m22 = M[1, 1] + 2.0 * M[1, 2] + M[2, 2]
        det = m11 * m22 - m12 * m12
        d1 = m22 * g1 / det
        d2 = -m12 * g1 / det
        qd_out[0] = qd[0] + d1
        qd_out[1] = qd[1] + d2
        qd_out[2] = qd[2] + d2
    else:
        r = np.zeros(3)
        r[0] = g1
        d = solve(M, r)
        for i in range(3):
            qd_out[i] = qd[i] + d[i]
