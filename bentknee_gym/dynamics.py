"""Equations of motion of the walker, derived from its kinematics.

Nothing here is transcribed from the paper's appendix, which is not self-consistent:
docs/model.md says where, and gives this derivation in full.
Each body's centre of mass is written as a sum of link vectors whose angles are linear in the
generalised coordinates q = (theta1, theta2, theta3). With J = dp/dq for each point, the
Lagrangian gives

    M(q) q'' + h(q, q') = Q,     M = sum m J^T J + sum I w w^T,
    h = sum m J^T (dJ/dt q') + dV/dq,

and the 2-DOF locked phase (swing knee rigid at flexion alpha_lock, theta3 = theta2 - alpha_lock)
is the same system restricted by q = A p, A = [[1, 0], [0, 1], [0, 1]]: A^T M A p'' = A^T (Q - h).

Frame: x forward, y up. The ground is the line through the origin with direction
d = (cos s, -sin s) and upward normal n = (sin s, cos s) for a slope s (downhill positive).
Unit vectors: e(a) = (sin a, cos a) points up at angle a from the upward vertical (support
leg), u(a) = (sin a, -cos a) points down at angle a from the downward vertical (swing leg).
The support foot's arc centre is C = R n + R psi_s d, psi_s = theta1 + beta_shank being the
support shank's angle: rolling without slip moves it parallel to the ground by R per radian.
Where the arc sits on the shank (WalkerParams.foot_geometry) enters only through its centre's
offset from the knee in the shank's frame, (c_par, c_perp) = (p[P_FOOT_PAR], p[P_FOOT_PERP]):
a swing shank at down-angle a has C - K = c_par u(a) + c_perp u'(a), u'(a) = (cos a, sin a);
the support shank, at down-angle -psi_s, has K - C = c_par e(psi_s) - c_perp f(psi_s) with
f(a) = (cos a, -sin a).

The hip torque T2 (generalised force +T2 on theta2) has its reaction on the support leg; since
theta1 and theta2 turn in opposite physical senses, that reaction is +T2 on theta1 as well, and
the hip's relative rotation rate is dtheta1 + dtheta2. The knee damper's torque T3 enters the
shank row with +T3 and the thigh row with -T3. An ankle torque T_a on the support leg is +T_a on
theta1 (positive pushes the hip forward).
"""

from __future__ import annotations

import math

import numpy as np
from ._jit import jit, jit_inline, jit_splice

from .params import (P_AS, P_AT, P_FOOT_PAR, P_FOOT_PERP, P_G, P_GAMMA3, P_HIP_AFTER_LOCK, P_IS,
                     P_IT, P_LS, P_LT, P_MH, P_MS, P_MT, P_R, P_SLOPE)

SWING, LOCKED = 0, 1
"""Phases: SWING has the swing knee free (3 DOF), LOCKED has it rigid at alpha_lock (2 DOF)."""

# Layout of the ODE state y: q, q', then the integrated actuator quantities of one step.
Y_E_IN = 6        # integral of |dtheta2 * T2| (paper eq. 6 numerator) [J]
Y_W_HIP_POS = 7   # positive mechanical work of the hip motor [J]
Y_W_HIP_ABS = 8   # integral of |T2 * (dtheta1 + dtheta2)| [J]
Y_W_HIP_NET = 9   # net mechanical work of the hip motor [J]
Y_W_ANK_POS = 10  # positive work of the ankle torque [J]
Y_W_ANK_NET = 11  # net work of the ankle torque [J]
Y_D_KNEE = 12     # energy dissipated by the knee damper (>= 0) [J]
Y_E_IN_NET = 13   # integral of dtheta2 * T2, signed [J]
NY = 14
# The |.| and max(., 0) integrals (Y_E_IN, Y_W_HIP_POS, Y_W_HIP_ABS, Y_W_ANK_POS) have kinks
# where their integrands change sign. The simulator does not trust the integrator with them: it
# integrates the signed powers and splits each step at the sign change (simulator._abs_works).


@jit
def bend_offsets_nb(lt, ls, alpha):
    """beta_shank, beta_thigh of a rigid leg with knee flexion alpha (see params.bend_offsets)."""
    if alpha == 0.0:
        return 0.0, 0.0
    bs = math.atan2(lt * math.sin(alpha), ls + lt * math.cos(alpha))
    return bs, alpha - bs


@jit
def support_hip_column(th1, p, bs, bt):
    """d(hip)/d(theta1) of the support leg rolling on its foot, for the given support bend."""
    lt, R, sl = p[P_LT], p[P_R], p[P_SLOPE]
    cp, cn = p[P_FOOT_PAR], p[P_FOOT_PERP]
    ps, pt = th1 + bs, th1 - bt
    ss, cs, st, ct = math.sin(ps), math.cos(ps), math.sin(pt), math.cos(pt)
    dx, dy = math.cos(sl), -math.sin(sl)
    jx = R * dx + cp * cs + cn * ss + lt * ct
    jy = R * dy - cp * ss + cn * cs - lt * st
    return jx, jy


@jit
def support_hip_column_tip(th1, p, bs, bt):
    """d(hip)/d(theta1) of the support leg pivoting about its shank tip (the point-foot
    impact of WalkerParams.foot_impact = 'tip')."""
    lt, ls = p[P_LT], p[P_LS]
    ps, pt = th1 + bs, th1 - bt
    return ls * math.cos(ps) + lt * math.cos(pt), -ls * math.sin(ps) - lt * math.sin(pt)


@jit
def geometry(bs, bt):
    """The support leg's offsets as the hot loop uses them: (beta_shank, cos, sin of
    beta_shank, cos, sin of beta_thigh)."""
    g = np.empty(5)
    g[0] = bs
    g[1], g[2] = math.cos(bs), math.sin(bs)
    g[3], g[4] = math.cos(bt), math.sin(bt)
    return g


@jit_inline
def mass_matrix_bias_fast(y, p, geo, M, h):
    """Fill M (3x3) and h (3) of M q'' + h = Q for the swing phase (knee free), from the state
    y (q = y[0:3], q' = y[3:6]) and the support geometry geo (see :func:`geometry`)."""
    lt, mt, ms = p[P_LT], p[P_MT], p[P_MS]
    at, as_, it, is_, mh, g = p[P_AT], p[P_AS], p[P_IT], p[P_IS], p[P_MH], p[P_G]
    R, sl, cp, cn = p[P_R], p[P_SLOPE], p[P_FOOT_PAR], p[P_FOOT_PERP]
    th1, th2, th3 = y[0], y[1], y[2]
    w1, w2, w3 = y[3] * y[3], y[4] * y[4], y[5] * y[5]
    s1, c1 = math.sin(th1), math.cos(th1)
    # psi_s = theta1 + beta_shank, psi_t = theta1 - beta_thigh, by the addition theorems.
    ss, cs = s1 * geo[1] + c1 * geo[2], c1 * geo[1] - s1 * geo[2]
    st, ct = s1 * geo[3] - c1 * geo[4], c1 * geo[3] + s1 * geo[4]
    s2, c2, s3, c3 = math.sin(th2), math.cos(th2), math.sin(th3), math.cos(th3)
    if sl == 0.0:
        dx, dy = 1.0, 0.0
    else:
        dx, dy = math.cos(sl), -math.sin(sl)

    # Columns d/dtheta1 of the support chain (all support points move with theta1 only) and
    # the bias terms dJ/dt q' (centripetal, -link * e * dtheta1^2). The knee is
    # K = C + c_par e(psi_s) - c_perp f(psi_s), e' = f, f' = -e.
    jk1x, jk1y = R * dx + cp * cs + cn * ss, R * dy - cp * ss + cn * cs
    bk1x, bk1y = (cn * cs - cp * ss) * w1, -(cp * cs + cn * ss) * w1
    jhx, jhy = jk1x + lt * ct, jk1y - lt * st
    bhx, bhy = bk1x - lt * st * w1, bk1y - lt * ct * w1
    jgsx, jgsy = jk1x - as_ * cs, jk1y + as_ * ss
    bgsx, bgsy = bk1x + as_ * ss * w1, bk1y + as_ * cs * w1
    jgtx, jgty = jhx - at * ct, jhy + at * st
    bgtx, bgty = bhx + at * st * w1, bhy + at * ct * w1

    # Swing links: u(a) = (sin a, -cos a), u'(a) = (cos a, sin a).
    # Swing thigh centre: H + at u2; swing knee: H + lt u2; swing shank centre: K2 + as u3.
    btx, bty = bhx - at * s2 * w2, bhy + at * c2 * w2
    bk2x, bk2y = bhx - lt * s2 * w2, bhy + lt * c2 * w2
    bssx, bssy = bk2x - as_ * s3 * w3, bk2y + as_ * c3 * w3

    jh2 = jhx * jhx + jhy * jhy
    M[0, 0] = (mh + mt + ms) * jh2 + ms * (jgsx * jgsx + jgsy * jgsy) \
        + mt * (jgtx * jgtx + jgty * jgty) + it + is_
    jh_u2 = jhx * c2 + jhy * s2
    jh_u3 = jhx * c3 + jhy * s3
    M[0, 1] = (mt * at + ms * lt) * jh_u2
    M[0, 2] = ms * as_ * jh_u3
    M[1, 1] = mt * at * at + ms * lt * lt + it
    M[1, 2] = ms * lt * as_ * (c2 * c3 + s2 * s3)
    M[2, 2] = ms * as_ * as_ + is_
    M[1, 0] = M[0, 1]
    M[2, 0] = M[0, 2]
    M[2, 1] = M[1, 2]

    # h = sum m J^T bias + g sum m J_y^T
    h[0] = mh * (jhx * bhx + jhy * bhy) + ms * (jgsx * bgsx + jgsy * bgsy) \
        + mt * (jgtx * bgtx + jgty * bgty) + mt * (jhx * btx + jhy * bty) \
        + ms * (jhx * bssx + jhy * bssy) \
        + g * ((mh + mt + ms) * jhy + ms * jgsy + mt * jgty)
    h[1] = mt * at * (c2 * btx + s2 * bty) + ms * lt * (c2 * bssx + s2 * bssy) \
        + g * (mt * at + ms * lt) * s2
    h[2] = ms * as_ * (c3 * bssx + s3 * bssy) + g * ms * as_ * s3


@jit
def support_force_fast(y, dy, p, geo):
    """(N, T): the ground's force on the support foot [N], N along the ground's upward normal n
    and T along the ground direction d (forward), from the state y and its rates dy
    (q'' = dy[3:6]) in either phase. The ground is the only external body besides gravity and
    the motors' torques are internal (the ankle torque is a couple), so the force is the rate
    of the walker's linear momentum minus gravity: F = sum m (J q'' + dJ/dt q') + m g (0, 1),
    with the columns and bias terms of :func:`mass_matrix_bias_fast`. A rolling foot's contact
    point moves; the force is still the resultant of the ground's action on it."""
    s1, c1, s2, c2, s3, c3 = angle_trig(y)
    return support_force_trig(y, dy, p, geo, s1, c1, s2, c2, s3, c3)


@jit_splice
def angle_trig(y):
    """(sin, cos) of theta1, theta2, theta3 of the state y: what the kinematics of a state
    share, so the hot loop computes them once per state."""
    return (math.sin(y[0]), math.cos(y[0]), math.sin(y[1]), math.cos(y[1]), math.sin(y[2]),
            math.cos(y[2]))


@jit_inline
def support_force_trig(y, dy, p, geo, s1, c1, s2, c2, s3, c3):
    """support_force_fast with the state's angle_trig given."""
    lt, mt, ms = p[P_LT], p[P_MT], p[P_MS]
    at, as_, mh, g = p[P_AT], p[P_AS], p[P_MH], p[P_G]
    R, sl, cp, cn = p[P_R], p[P_SLOPE], p[P_FOOT_PAR], p[P_FOOT_PERP]
    a1, a2, a3 = dy[3], dy[4], dy[5]
    w1, w2, w3 = y[3] * y[3], y[4] * y[4], y[5] * y[5]
    ss, cs = s1 * geo[1] + c1 * geo[2], c1 * geo[1] - s1 * geo[2]
    st, ct = s1 * geo[3] - c1 * geo[4], c1 * geo[3] + s1 * geo[4]
    dx, dy_ = math.cos(sl), -math.sin(sl)
    jk1x, jk1y = R * dx + cp * cs + cn * ss, R * dy_ - cp * ss + cn * cs
    bk1x, bk1y = (cn * cs - cp * ss) * w1, -(cp * cs + cn * ss) * w1
    jhx, jhy = jk1x + lt * ct, jk1y - lt * st
    bhx, bhy = bk1x - lt * st * w1, bk1y - lt * ct * w1
    # Support shank and thigh centres, and the hip, move with theta1 only.
    fx = mh * (jhx * a1 + bhx) + ms * ((jk1x - as_ * cs) * a1 + bk1x + as_ * ss * w1) \
        + mt * ((jhx - at * ct) * a1 + bhx + at * st * w1)
    fy = mh * (jhy * a1 + bhy) + ms * ((jk1y + as_ * ss) * a1 + bk1y + as_ * cs * w1) \
        + mt * ((jhy + at * st) * a1 + bhy + at * ct * w1)
    # Swing thigh centre H + a_t u(theta2), swing shank centre H + l_t u(theta2) + a_s u(theta3).
    fx += mt * (jhx * a1 + bhx + at * (c2 * a2 - s2 * w2)) \
        + ms * (jhx * a1 + bhx + lt * (c2 * a2 - s2 * w2) + as_ * (c3 * a3 - s3 * w3))
    fy += mt * (jhy * a1 + bhy + at * (s2 * a2 + c2 * w2)) \
        + ms * (jhy * a1 + bhy + lt * (s2 * a2 + c2 * w2) + as_ * (s3 * a3 + c3 * w3))
    fy += (mh + 2.0 * (mt + ms)) * g
    return fx * (-dy_) + fy * dx, fx * dx + fy * dy_


@jit
def momentum_fast(y, p, geo):
    """(P_n, P_d): the walker's linear momentum [N s] along the ground's normal n and direction
    d, sum m J q' with the columns of :func:`mass_matrix_bias_fast`."""
    lt, mt, ms = p[P_LT], p[P_MT], p[P_MS]
    at, as_, mh = p[P_AT], p[P_AS], p[P_MH]
    R, sl, cp, cn = p[P_R], p[P_SLOPE], p[P_FOOT_PAR], p[P_FOOT_PERP]
    th1, th2, th3 = y[0], y[1], y[2]
    v1, v2, v3 = y[3], y[4], y[5]
    s1, c1 = math.sin(th1), math.cos(th1)
    ss, cs = s1 * geo[1] + c1 * geo[2], c1 * geo[1] - s1 * geo[2]
    st, ct = s1 * geo[3] - c1 * geo[4], c1 * geo[3] + s1 * geo[4]
    s2, c2, s3, c3 = math.sin(th2), math.cos(th2), math.sin(th3), math.cos(th3)
    dx, dy_ = math.cos(sl), -math.sin(sl)
    jk1x, jk1y = R * dx + cp * cs + cn * ss, R * dy_ - cp * ss + cn * cs
    jhx, jhy = jk1x + lt * ct, jk1y - lt * st
    px = (mh + 2.0 * mt + 2.0 * ms) * jhx * v1 - ms * as_ * cs * v1 - ms * lt * ct * v1 \
        - mt * at * ct * v1 + (mt * at + ms * lt) * c2 * v2 + ms * as_ * c3 * v3
    py = (mh + 2.0 * mt + 2.0 * ms) * jhy * v1 + ms * as_ * ss * v1 + ms * lt * st * v1 \
        + mt * at * st * v1 + (mt * at + ms * lt) * s2 * v2 + ms * as_ * s3 * v3
    return px * (-dy_) + py * dx, px * dx + py * dy_


@jit
def mass_matrix_bias(q, qd, p, bs, bt, M, h):
    """Fill M (3x3) and h (3) of M q'' + h = Q for the swing phase (knee free).

    bs, bt: the support leg's beta_shank and beta_thigh [rad].
    """
    y = np.empty(6)
    for i in range(3):
        y[i] = q[i]
        y[3 + i] = qd[i]
    mass_matrix_bias_fast(y, p, geometry(bs, bt), M, h)


@jit
def potential_energy(q, p, bs, bt):
    """V = g sum m y of the centres of mass, in the frame of the support step [J]."""
    lt, mt, ms = p[P_LT], p[P_MT], p[P_MS]
    at, as_, mh, g = p[P_AT], p[P_AS], p[P_MH], p[P_G]
    R, sl, cp, cn = p[P_R], p[P_SLOPE], p[P_FOOT_PAR], p[P_FOOT_PERP]
    th1, th2, th3 = q[0], q[1], q[2]
    ps, pt = th1 + bs, th1 - bt
    yc = R * math.cos(sl) - R * ps * math.sin(sl)
    yk1 = yc + cp * math.cos(ps) + cn * math.sin(ps)
    yh = yk1 + lt * math.cos(pt)
    ygs = yk1 - as_ * math.cos(ps)
    ygt = yh - at * math.cos(pt)
    ysw_t = yh - at * math.cos(th2)
    yk2 = yh - lt * math.cos(th2)
    ysw_s = yk2 - as_ * math.cos(th3)
    return g * (mh * yh + ms * ygs + mt * ygt + mt * ysw_t + ms * ysw_s)


@jit
def kinetic_energy(q, qd, p, bs, bt):
    M = np.empty((3, 3))
    h = np.empty(3)
    mass_matrix_bias(q, qd, p, bs, bt, M, h)
    e = 0.0
    for i in range(3):
        for j in range(3):
            e += 0.5 * qd[i] * M[i, j] * qd[j]
    return e


@jit_inline
def rhs_fast(y, dy, p, geo, phase, k, ta, M, h):
    """dy/dt of the ODE state y (layout Y_*) in the given phase.

    geo: support geometry (see :func:`geometry`); k: hip gain [N m/rad]; ta: ankle torque on
    the support leg [N m]. M, h: scratch arrays. Of y it reads only q, q' (y[0:6]): the
    integrators' first stage copies just those (integrate.rk4_step).
    """
    mass_matrix_bias_fast(y, p, geo, M, h)
    hip_on = phase == SWING or p[P_HIP_AFTER_LOCK] != 0.0
    t2 = -k * y[2] if hip_on else 0.0
    if phase == SWING:
        t3 = -p[P_GAMMA3] * (y[5] - y[4])
        r0 = t2 + ta - h[0]
        r1 = t2 - t3 - h[1]
        r2 = t3 - h[2]
        # Cofactor solve of the symmetric positive definite 3x3 system.
        a, b, c = M[0, 0], M[0, 1], M[0, 2]
        d, e, f = M[1, 1], M[1, 2], M[2, 2]
        A = d * f - e * e
        B = c * e - b * f
        C = b * e - c * d
        inv = 1.0 / (a * A + b * B + c * C)
        D = a * f - c * c
        E = b * c - a * e
        F = a * d - b * b
        dy[3] = (A * r0 + B * r1 + C * r2) * inv
        dy[4] = (B * r0 + D * r1 + E * r2) * inv
        dy[5] = (C * r0 + E * r1 + F * r2) * inv
        dy[Y_D_KNEE] = -t3 * (y[5] - y[4])
    else:
        m11 = M[0, 0]
        m12 = M[0, 1] + M[0, 2]
        m22 = M[1, 1] + 2.0 * M[1, 2] + M[2, 2]
        r1 = t2 + ta - h[0]
        r2 = t2 - h[1] - h[2]
        inv = 1.0 / (m11 * m22 - m12 * m12)
        a2 = (m11 * r2 - m12 * r1) * inv
        dy[3] = (m22 * r1 - m12 * r2) * inv
        dy[4] = a2
        dy[5] = a2
        dy[Y_D_KNEE] = 0.0
    dy[0] = y[3]
    dy[1] = y[4]
    dy[2] = y[5]
    dy[Y_E_IN] = abs(y[4] * t2)
    dy[Y_E_IN_NET] = y[4] * t2
    ph = t2 * (y[3] + y[4])
    dy[Y_W_HIP_POS] = ph if ph > 0.0 else 0.0
    dy[Y_W_HIP_ABS] = abs(ph)
    dy[Y_W_HIP_NET] = ph
    pa = ta * y[3]
    dy[Y_W_ANK_POS] = pa if pa > 0.0 else 0.0
    dy[Y_W_ANK_NET] = pa


@jit_splice
def rhs_phase(y, dy, p, geo, phase, k, ta, M, h):
    """:func:`rhs_fast` with the phase a constant of each call: the right-hand side is
    compiled once per phase with its phase branch folded away (a DOPRI5 step runs 1.3x as
    fast as with the phase a variable); the caller branches once on the phase."""
    if phase == SWING:
        rhs_fast(y, dy, p, geo, SWING, k, ta, M, h)
    else:
        rhs_fast(y, dy, p, geo, LOCKED, k, ta, M, h)


@jit
def rhs_call(y, dy, p, geo, phase, k, ta, M, h):
    """:func:`rhs_phase` as a function call, for the kernels that evaluate it once per event
    (heel strike, a work integrand's sign change): one compiled copy instead of one inlined
    into each of them."""
    rhs_phase(y, dy, p, geo, phase, k, ta, M, h)


@jit
def rhs(y, dy, p, bs, bt, phase, k, ta, M, h, r):
    """dy/dt of the ODE state y (layout Y_*) in the given phase (bs, bt: support offsets [rad];
    r: unused scratch, kept for a stable signature). See :func:`rhs_fast`."""
    rhs_fast(y, dy, p, geometry(bs, bt), phase, k, ta, M, h)


# Points of the walker in the frame of the current support step ------------------------------
PT_CONTACT, PT_SUP_KNEE, PT_HIP, PT_SW_KNEE, PT_SW_TIP, PT_SUP_TIP, PT_SW_ARC, PT_SW_LOW, \
    PT_SUP_ARC = range(9)
N_POINTS = 9


@jit
def points(q, p, bs, bt, out):
    """Fill out (N_POINTS x 2) with the walker's landmark points (PT_* rows) [m]."""
    lt, ls, R, sl = p[P_LT], p[P_LS], p[P_R], p[P_SLOPE]
    cp, cn = p[P_FOOT_PAR], p[P_FOOT_PERP]
    th1, th2, th3 = q[0], q[1], q[2]
    ps, pt = th1 + bs, th1 - bt
    dx, dy = math.cos(sl), -math.sin(sl)
    nx, ny = math.sin(sl), math.cos(sl)
    cx, cy = R * nx + R * ps * dx, R * ny + R * ps * dy
    out[PT_SUP_ARC, 0], out[PT_SUP_ARC, 1] = cx, cy
    out[PT_CONTACT, 0], out[PT_CONTACT, 1] = cx - R * nx, cy - R * ny
    sps, cps = math.sin(ps), math.cos(ps)
    kx, ky = cx + cp * sps - cn * cps, cy + cp * cps + cn * sps
    out[PT_SUP_TIP, 0], out[PT_SUP_TIP, 1] = kx - ls * sps, ky - ls * cps
    out[PT_SUP_KNEE, 0], out[PT_SUP_KNEE, 1] = kx, ky
    hx, hy = kx + lt * math.sin(pt), ky + lt * math.cos(pt)
    out[PT_HIP, 0], out[PT_HIP, 1] = hx, hy
    k2x, k2y = hx + lt * math.sin(th2), hy - lt * math.cos(th2)
    out[PT_SW_KNEE, 0], out[PT_SW_KNEE, 1] = k2x, k2y
    out[PT_SW_TIP, 0], out[PT_SW_TIP, 1] = k2x + ls * math.sin(th3), k2y - ls * math.cos(th3)
    ax = k2x + cp * math.sin(th3) + cn * math.cos(th3)
    ay = k2y - cp * math.cos(th3) + cn * math.sin(th3)
    out[PT_SW_ARC, 0], out[PT_SW_ARC, 1] = ax, ay
    out[PT_SW_LOW, 0], out[PT_SW_LOW, 1] = ax - R * nx, ay - R * ny


@jit
def swing_foot_fast(y, p, geo):
    """Swing foot and hip from the state y and support geometry geo: (height of the swing foot's
    lowest point above the ground, its rate, how far the swing arc centre is ahead of the support
    arc centre along the ground, hip height above the ground, hip position along the ground
    relative to the step frame) [m, m/s, m, m, m]."""
    s1, c1, s2, c2, s3, c3 = angle_trig(y)
    return swing_foot_trig(y, p, geo, s1, c1, s2, c2, s3, c3)


@jit_inline
def swing_foot_trig(y, p, geo, s1, c1, s2, c2, s3, c3):
    """swing_foot_fast with the state's angle_trig given."""
    lt, R, sl = p[P_LT], p[P_R], p[P_SLOPE]
    cp, cn = p[P_FOOT_PAR], p[P_FOOT_PERP]
    th1 = y[0]
    ss, cs = s1 * geo[1] + c1 * geo[2], c1 * geo[1] - s1 * geo[2]
    st, ct = s1 * geo[3] - c1 * geo[4], c1 * geo[3] + s1 * geo[4]
    if sl == 0.0:
        dx, dy, nx, ny = 1.0, 0.0, 0.0, 1.0
    else:
        dx, dy = math.cos(sl), -math.sin(sl)
        nx, ny = -dy, dx
    # Hip relative to the support arc centre, and the swing arc centre relative to the hip.
    hx = cp * ss - cn * cs + lt * st
    hy = cp * cs + cn * ss + lt * ct
    ax = lt * s2 + cp * s3 + cn * c3
    ay = -lt * c2 - cp * c3 + cn * s3
    # Heights along n: the support arc centre is R above the ground.
    hip_h = R + hx * nx + hy * ny
    foot_h = hip_h + ax * nx + ay * ny - R
    ahead = (hx + ax) * dx + (hy + ay) * dy
    hip_d = R * (th1 + geo[0]) + hx * dx + hy * dy
    jhx = R * dx + cp * cs + cn * ss + lt * ct
    jhy = R * dy - cp * ss + cn * cs - lt * st
    vx = jhx * y[3] + lt * c2 * y[4] + (cp * c3 - cn * s3) * y[5]
    vy = jhy * y[3] + lt * s2 * y[4] + (cp * s3 + cn * c3) * y[5]
    foot_hd = vx * nx + vy * ny
    return foot_h, foot_hd, ahead, hip_h, hip_d


@jit
def swing_foot(q, qd, p, bs, bt):
    """:func:`swing_foot_fast` from q, q' and the support offsets bs, bt [rad]."""
    y = np.empty(6)
    for i in range(3):
        y[i] = q[i]
        y[3 + i] = qd[i]
    return swing_foot_fast(y, p, geometry(bs, bt))
