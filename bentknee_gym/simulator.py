"""The hybrid cycle of one walking step, and forward simulation.

A walker's whole state lives in one float64 array ``hs`` (layout HS_* below) so that the numba
kernel :func:`advance` can integrate it, handle knee lock and heel strike, and stop at a given
time, a heel strike or a fall. :func:`walk_step` runs one step from a post-impact state with
per-step gain, lock angle and ankle-torque profile, and :func:`simulate` runs many.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np
from ._jit import jit, jit_inline

from .dynamics import (LOCKED, NY, SWING, Y_D_KNEE, Y_E_IN, Y_E_IN_NET, Y_W_ANK_NET, Y_W_ANK_POS,
                       Y_W_HIP_ABS, Y_W_HIP_NET, Y_W_HIP_POS, bend_offsets_nb, geometry,
                       kinetic_energy, momentum_fast, rhs_fast, support_force_fast, swing_foot,
                       swing_foot_fast)
from .events import (ARM_HEIGHT, EVENT_TOL, FALL_BACKWARD, FALL_HIP_LOW, FALL_LIFT_OFF,
                     FALL_NUMERICAL, FALL_REASONS, FALL_SLIP,
                     FALL_SCUFF, FALL_STRIKE_BEHIND, FALL_TIMEOUT, G_FOOT, G_LOCK, guard, locate)
from .impacts import heel_strike, hip_impulse, knee_lock
from .integrate import DOPRI5, METHODS, RK4, W_ROWS, dopri5_step, rk4_step, step_to
from .params import (ALPHA_MAX_DEG, P_BACKWARD, P_FRICTION, P_HIP_AFTER_LOCK, P_HIP_MIN,
                     P_KNEES_LOCKED, P_LS, P_LT, P_R, P_STEP_TIMEOUT, P_UNILATERAL,
                     WalkerParams)

# Layout of the hybrid state hs.
HS_PHASE = NY          # SWING or LOCKED
HS_T = NY + 1          # simulated time since the start [s]
HS_T_STRIKE = NY + 2   # time of the last heel strike [s]
HS_ARMED = NY + 3      # 1 once the swing foot has lifted off
HS_ALPHA = NY + 4      # bend of the support knee [rad]
HS_BS = NY + 5         # beta_shank of the support leg [rad]
HS_BT = NY + 6         # beta_thigh of the support leg [rad]
HS_OFF_D = NY + 7      # world position along the ground of the step frame's origin [m]
HS_OFF_N = NY + 8      # world height (along the normal) of the support ground [m]
HS_S0 = NY + 9         # world position of the support contact at the last heel strike [m]
HS_HIP0 = NY + 10      # world position of the hip at the last heel strike [m]
HS_MIN_CLR = NY + 11   # smallest swing-foot clearance so far in this step [m]
HS_T_LOCK = NY + 12    # time of knee lock after heel strike, -1 before [s]
HS_H = NY + 13         # last step size of the adaptive integrator [s]
HS_PASSED = NY + 14    # 1 once the swing foot is ahead of the support foot
HS_KE_LOCK = NY + 15   # kinetic energy lost at this step's knee lock [J]
HS_FOOT0 = NY + 16     # swing-foot height at the last heel strike [m]
HS_MIN_N = NY + 17     # smallest normal force on the support foot so far in this step [N]
HS_MAX_FR = NY + 18    # largest |tangential| / normal force so far in this step
HS_LOCK_IN = NY + 19   # normal impulse on the support foot at this step's knee lock [N s]
HS_LOCK_FR = NY + 20   # |tangential| / normal impulse there
HS_N = NY + 21

# Step metrics that advance() writes when a heel strike ends a step.
O_STEP_LENGTH, O_PERIOD, O_T_LOCK, O_E_IN, O_W_HIP_POS, O_W_HIP_ABS, O_W_HIP_NET, O_W_ANK_POS, \
    O_W_ANK_NET, O_D_KNEE, O_MIN_CLR, O_KE_LOCK, O_KE_STRIKE, O_HIP_D, O_CONTACT_D, O_MIN_N, \
    O_MAX_FR, O_STRIKE_IN, O_STRIKE_FR, O_LOCK_IN, O_LOCK_FR = range(21)
N_OUT = 21

STATUS_TIME, STATUS_STRIKE = 0, 1
NO_CLEARANCE = 1e9
MIN_STEP = 0.01
SINK_DEPTH = 1e-3
"""A swing foot that sinks this far below where it stood, instead of lifting off, scuffs [m]."""
H_MAX = 0.05
"""Largest adaptive step [s]; a guard that dips below zero inside a step is caught by _dip."""
"""A heel strike less than this fraction of the leg length ahead of the support foot is a fall."""
TRAJ_COLS = 12  # t, q(3), qd(3), phase, beta_shank, beta_thigh, off_d, off_n
TRAJ_ROWS0 = 2048  # first size of a trajectory buffer; it doubles when a step needs more
STIFF_STEPS = 200_000
"""Integrator steps in one walking step beyond which a warning says the walker is stiff (a
step of the default walker takes a few hundred; gamma3 = 1e6 takes millions)."""
RK4_DT_MAX = 0.05
"""Largest RK4 step [s], a sanity bound, not an accuracy promise. A step of the default walker
lasts 0.62 s; with knee lock and heel strike located inside a step, RK4 at dt = 0.01, 0.02,
0.05, 0.1 s gives its step length to 1e-7, 2e-6, 8e-5, 1e-3 m, and at dt = 0.5 s it scuffs
on the second step after reporting a 0.136 m 'step'."""


def check_integrator(method: str, dt: float, tol: float) -> None:
    """The one validator of the integrator settings (every Walker, so find_gait and simulate;
    the environments check their dt against the same RK4_DT_MAX)."""
    if method not in METHODS:
        raise ValueError(f"method must be one of {tuple(METHODS)}, got {method!r}")
    if not (isinstance(dt, (int, float, np.floating, np.integer)) and math.isfinite(dt)
            and 0.0 < dt <= RK4_DT_MAX):
        raise ValueError(f"dt must be a number in (0, {RK4_DT_MAX:g}] s, got {dt!r}")
    if not (isinstance(tol, (int, float, np.floating, np.integer)) and math.isfinite(tol)
            and 0.0 < tol < 1.0):
        raise ValueError(f"tol must be in (0, 1), got {tol!r}")


def warn_if_stiff(n_steps: int, owner) -> None:
    """Warn once per owner (a Walker or an env) when one walking step took more than
    STIFF_STEPS integrator steps."""
    if n_steps > STIFF_STEPS and not getattr(owner, "_warned_stiff", False):
        import warnings

        owner._warned_stiff = True
        warnings.warn(f"one walking step took {n_steps} integrator steps (more than "
                      f"{STIFF_STEPS}): the walker is stiff (a large gamma3?); each step will "
                      f"be slow", RuntimeWarning, stacklevel=3)


def check_pushes(pushes) -> list[tuple[float, float]]:
    """(time since heel strike [s], impulse [N s]) pairs: finite, times >= 0."""
    out = []
    for i, pair in enumerate(pushes):
        try:
            t, imp = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise ValueError(f"pushes[{i}] must be a (time [s], impulse [N s]) pair of numbers, "
                             f"got {pair!r}") from None
        if not (math.isfinite(t) and t >= 0.0):
            raise ValueError(f"pushes[{i}]: time must be a finite number >= 0 s, got {t!r}")
        if not math.isfinite(imp):
            raise ValueError(f"pushes[{i}]: impulse must be a finite number [N s], got {imp!r}")
        out.append((t, imp))
    return out


@jit_inline
def record_row(traj, ntraj, hs):
    """Append a row (TRAJ_COLS: t, q, dq, phase, bs, bt, off_d, off_n) while there is room.
    ntraj counts every row, kept or not: callers see an overflow (and grow the buffer), and it
    counts the integrator's steps for the stiffness warning at the price of an increment."""
    i = ntraj[0]
    ntraj[0] = i + 1
    if i < traj.shape[0]:
        traj[i, 0] = hs[HS_T]
        for j in range(6):
            traj[i, 1 + j] = hs[j]
        traj[i, 7] = hs[HS_PHASE]
        traj[i, 8] = hs[HS_BS]
        traj[i, 9] = hs[HS_BT]
        traj[i, 10] = hs[HS_OFF_D]
        traj[i, 11] = hs[HS_OFF_N]


@jit
def _hermite_min(h0, d0, h1, d1, dt):
    """Smallest value of the cubic Hermite interpolant on [0, dt] with a minimum inside."""
    return _hermite_argmin(h0, d0, h1, d1, dt)[1]


@jit
def _dip(gid, method, y0, h, g0, gd0, g1, gd1, p, geo, phase, k, ta, alpha_lock, delta, ye, W,
         M, hv, tol):
    """A guard positive at both ends of a step may still dip below zero inside it (a foot that
    grazes the ground within one long adaptive step). If the Hermite interpolant of the guard
    has its minimum below zero there, re-step to that minimum and, if the guard really is
    negative, return the located crossing before it; otherwise return -1."""
    if not (g0 > 0.0 and g1 > 0.0 and gd0 < 0.0 and gd1 > 0.0):
        return -1.0
    s, m = _hermite_argmin(g0, gd0, g1, gd1, h)
    if m >= 0.0:
        return -1.0
    tm = s * h
    step_to(method, y0, tm, p, geo, phase, k, ta, ye, W, M, hv, tol)
    gm = guard(gid, ye, p, geo, alpha_lock, delta)
    if gm >= 0.0:
        return -1.0
    return locate(gid, method, y0, tm, g0, gm, p, geo, phase, k, ta, alpha_lock, delta, ye, W,
                  M, hv, tol)


@jit
def _hermite_argmin(h0, d0, h1, d1, dt):
    """(s, value) at the minimum of the cubic Hermite interpolant on s in [0, 1]."""
    lo, hi = 0.0, 1.0
    for _ in range(40):
        s = 0.5 * (lo + hi)
        # Derivative of the Hermite basis combination with respect to s.
        dv = (6 * s * s - 6 * s) * h0 + (3 * s * s - 4 * s + 1) * dt * d0 \
            + (-6 * s * s + 6 * s) * h1 + (3 * s * s - 2 * s) * dt * d1
        if dv < 0.0:
            lo = s
        else:
            hi = s
    s = 0.5 * (lo + hi)
    return s, ((2 * s ** 3 - 3 * s * s + 1) * h0 + (s ** 3 - 2 * s * s + s) * dt * d0
               + (-2 * s ** 3 + 3 * s * s) * h1 + (s ** 3 - s * s) * dt * d1)


@jit
def _abs_increment(ga, gda, gb, gdb, h, dG):
    """Integral of |g| over a step of length h, given g and dg/dt at both ends and the signed
    integral dG from the integrator. Without a sign change it is |dG|; with one, the step is
    split at the zero of the cubic Hermite interpolant of g and the part before it integrated
    on that cubic (2-point Gauss is exact for a cubic), the rest being dG minus that part."""
    if ga * gb >= 0.0:
        return abs(dG)
    lo, hi = 0.0, 1.0
    for _ in range(60):
        s = 0.5 * (lo + hi)
        v = ((2 * s ** 3 - 3 * s * s + 1) * ga + (s ** 3 - 2 * s * s + s) * h * gda
             + (-2 * s ** 3 + 3 * s * s) * gb + (s ** 3 - s * s) * h * gdb)
        if (v > 0.0) == (ga > 0.0):
            lo = s
        else:
            hi = s
    sz = 0.5 * (lo + hi)
    part = 0.0
    for node in (0.21132486540518713, 0.7886751345948129):
        s = sz * node
        part += 0.5 * sz * ((2 * s ** 3 - 3 * s * s + 1) * ga + (s ** 3 - 2 * s * s + s) * h * gda
                            + (-2 * s ** 3 + 3 * s * s) * gb + (s ** 3 - s * s) * h * gdb)
    part *= h
    return abs(part) + abs(dG - part)


@jit_inline
def _abs_works(ya, yb, W, h, p, geo, phase, k, ta, M, hv, fb):
    """Update yb's kinked work integrals (Y_E_IN, Y_W_HIP_ABS, Y_W_HIP_POS, Y_W_ANK_POS) for the
    step ya -> yb of length h from the signed integrals. W[0] = f(ya); fb is scratch, filled
    with f(yb) only when an integrand changes sign in the step."""
    hip_on = phase == SWING or p[P_HIP_AFTER_LOCK] != 0.0
    c = -k if hip_on else 0.0
    # The three signed powers: dtheta2*T2, T2*(dtheta1 + dtheta2), ta*dtheta1, with T2 = c*theta3.
    gin_a, gin_b = c * ya[4] * ya[2], c * yb[4] * yb[2]
    ghp_a, ghp_b = c * ya[2] * (ya[3] + ya[4]), c * yb[2] * (yb[3] + yb[4])
    gan_a, gan_b = ta * ya[3], ta * yb[3]
    d_in = yb[Y_E_IN_NET] - ya[Y_E_IN_NET]
    d_hip = yb[Y_W_HIP_NET] - ya[Y_W_HIP_NET]
    d_ank = yb[Y_W_ANK_NET] - ya[Y_W_ANK_NET]
    if not (gin_a * gin_b < 0.0 or ghp_a * ghp_b < 0.0 or gan_a * gan_b < 0.0):
        # The common case, kept free of calls: no integrand changes sign in this step.
        yb[Y_E_IN] = ya[Y_E_IN] + abs(d_in)
        yb[Y_W_HIP_ABS] = ya[Y_W_HIP_ABS] + abs(d_hip)
        yb[Y_W_HIP_POS] = ya[Y_W_HIP_POS] + 0.5 * (abs(d_hip) + d_hip)
        yb[Y_W_ANK_POS] = ya[Y_W_ANK_POS] + 0.5 * (abs(d_ank) + d_ank)
        return
    rhs_fast(yb, fb, p, geo, phase, k, ta, M, hv)
    fa = W[0]
    i_in = _abs_increment(gin_a, c * (fa[4] * ya[2] + ya[4] * fa[2]), gin_b,
                          c * (fb[4] * yb[2] + yb[4] * fb[2]), h, d_in)
    i_hip = _abs_increment(ghp_a, c * (fa[2] * (ya[3] + ya[4]) + ya[2] * (fa[3] + fa[4])), ghp_b,
                           c * (fb[2] * (yb[3] + yb[4]) + yb[2] * (fb[3] + fb[4])), h, d_hip)
    i_ank = _abs_increment(gan_a, ta * fa[3], gan_b, ta * fb[3], h, d_ank)
    yb[Y_E_IN] = ya[Y_E_IN] + i_in
    yb[Y_W_HIP_ABS] = ya[Y_W_HIP_ABS] + i_hip
    yb[Y_W_HIP_POS] = ya[Y_W_HIP_POS] + 0.5 * (i_hip + d_hip)
    yb[Y_W_ANK_POS] = ya[Y_W_ANK_POS] + 0.5 * (i_ank + d_ank)


@jit
def start_step(hs, p, off_d, off_n, t):
    """Set the per-step bookkeeping of hs for a step starting now from its post-impact state."""
    knees_locked = p[P_KNEES_LOCKED] != 0.0
    hs[HS_PHASE] = LOCKED if knees_locked else SWING
    hs[HS_T] = t
    hs[HS_T_STRIKE] = t
    hs[HS_ARMED] = 0.0
    hs[HS_OFF_D] = off_d
    hs[HS_OFF_N] = off_n
    foot_h, _, _, _, hip_d = swing_foot(hs[0:3], hs[3:6], p, hs[HS_BS], hs[HS_BT])
    hs[HS_FOOT0] = foot_h
    R = p[P_R]
    hs[HS_S0] = off_d + R * (hs[0] + hs[HS_BS])
    hs[HS_HIP0] = off_d + hip_d
    hs[HS_MIN_CLR] = NO_CLEARANCE
    hs[HS_T_LOCK] = 0.0 if knees_locked else -1.0
    hs[HS_PASSED] = 0.0
    hs[HS_KE_LOCK] = 0.0
    hs[HS_MIN_N] = math.inf
    hs[HS_MAX_FR] = 0.0
    hs[HS_LOCK_IN] = 0.0   # no NaN in hs: kernels' states compare equal (reported NaN
    hs[HS_LOCK_FR] = 0.0   # by StepResult when the knees are locked and never lock)
    for i in range(6, NY):
        hs[i] = 0.0


@jit_inline
def _ratio(t, n):
    """|t| / n, the friction coefficient a contact needs; infinite when n <= 0."""
    return abs(t) / n if n > 0.0 else math.inf


@jit_inline
def _contact_fall(n, t, p):
    """The fall a unilateral, frictional contact makes of normal n and tangential t (force or
    impulse), or 0: lift-off below n = 0, slip beyond |t| = friction * n."""
    if p[P_UNILATERAL] == 0.0:
        return 0
    if n < 0.0:
        return FALL_LIFT_OFF
    if abs(t) > p[P_FRICTION] * n:
        return FALL_SLIP
    return 0


@jit_inline
def _track_force(hs, y, f, p, geo):
    """Fold the support foot's force at state y (rates f) into the step's minimum normal force
    and largest friction ratio; returns the fall a unilateral contact makes of it, or 0."""
    n, t = support_force_fast(y, f, p, geo)
    if n < hs[HS_MIN_N]:
        hs[HS_MIN_N] = n
    r = _ratio(t, n)
    if r > hs[HS_MAX_FR]:
        hs[HS_MAX_FR] = r
    return _contact_fall(n, t, p)


@jit
def advance(hs, p, k, ta, alpha_lock, delta, t_stop, method, dt, tol, traj, ntraj, out):
    """Integrate the hybrid state hs until simulated time t_stop, a heel strike or a fall.

    k: hip gain [N m/rad]; ta: ankle torque on the support leg [N m], constant in this call;
    alpha_lock: flexion at which the swing knee locks [rad]; delta: height of the ground where
    the swing foot lands, relative to the support ground [m]; method: RK4 (fixed step dt) or
    DOPRI5 (adaptive, tolerance tol); traj/ntraj: rows of the dense trajectory are appended
    while there is room. Returns STATUS_TIME, STATUS_STRIKE (hs is then the next step's
    post-impact state and out holds the finished step's metrics) or a FALL_* code (hs is the
    state at the fall).
    """
    W = np.empty((W_ROWS, NY))
    M = np.empty((3, 3))
    hv = np.empty(3)
    y0 = np.empty(NY)
    y1 = np.empty(NY)
    ye = np.empty(NY)
    ye2 = np.empty(NY)
    fb = np.empty(NY)
    knees_locked = p[P_KNEES_LOCKED] != 0.0
    timeout = p[P_STEP_TIMEOUT]
    for i in range(NY):
        y0[i] = hs[i]
    have_k1 = False
    h_ad = hs[HS_H] if hs[HS_H] > 0.0 else 1e-3
    h_max = H_MAX
    bs, bt = hs[HS_BS], hs[HS_BT]
    geo = geometry(bs, bt)
    fh0, fhd0, ah0, _, _ = swing_foot_fast(y0, p, geo)
    while True:
        t = hs[HS_T]
        phase = int(hs[HS_PHASE])
        t_left = t_stop - t
        t_out = hs[HS_T_STRIKE] + timeout - t
        if t_out <= 0.0:
            return FALL_TIMEOUT
        if t_left <= 0.0:
            return STATUS_TIME
        # Take one step (adaptive: retry until accepted), never past t_stop or the timeout.
        if method == RK4:
            h = dt
            if h > t_left:
                h = t_left
            if h > t_out:
                h = t_out
            rk4_step(y0, h, p, geo, phase, k, ta, y1, W, M, hv)
        else:
            while True:
                h = h_ad
                if h > h_max:
                    h = h_max
                clipped = False
                if h >= t_left:
                    h = t_left
                    clipped = True
                if h >= t_out:
                    h = t_out
                    clipped = True
                err = dopri5_step(y0, h, p, geo, phase, k, ta, y1, W, M, hv, True, have_k1,
                                  tol)
                have_k1 = True
                if not math.isfinite(err):
                    err = 1e10
                fac = 0.9 * (err + 1e-300) ** -0.2
                fac = min(5.0, max(0.2, fac))
                if err <= 1.0:
                    if not clipped:
                        h_ad = h * fac
                    break
                h_ad = h * fac
                if h_ad < 1e-12:
                    return FALL_NUMERICAL
        finite = True
        for i in range(6):
            if not math.isfinite(y1[i]):
                finite = False
        if not finite:
            return FALL_NUMERICAL
        # The support foot's force at the step's start, where W[0] = f(y0) is at hand (RK4's
        # first stage, DOPRI5's first or first-same-as-last stage): one cheap evaluation per
        # accepted step; the pre-impact state is added at the heel strike.
        c = _track_force(hs, y0, W[0], p, geo)
        if c != 0:
            return c

        # Guards at both ends of the step.
        fh1, fhd1, ah1, hip_h1, hip_d1 = swing_foot_fast(y1, p, geo)
        tau = h + 1.0
        which = -1
        if phase == SWING:
            gl0 = guard(G_LOCK, y0, p, geo, alpha_lock, delta)
            gl1 = guard(G_LOCK, y1, p, geo, alpha_lock, delta)
            # A step starts with the knee exactly at its lock angle; rounding must not decide
            # whether a knee that extends at once locks or hyperextends.
            if -EVENT_TOL <= gl0 < 0.0:
                gl0 = 0.0
            if gl0 >= 0.0 and gl1 < 0.0:
                tau = locate(G_LOCK, method, y0, h, gl0, gl1, p, geo, phase, k, ta,
                             alpha_lock, delta, ye, W, M, hv, tol)
                which = G_LOCK
            elif gl0 > 0.0 and gl1 > 0.0 and y0[4] - y0[5] < 0.0 < y1[4] - y1[5]:
                tl = _dip(G_LOCK, method, y0, h, gl0, y0[4] - y0[5], gl1, y1[4] - y1[5], p, geo,
                          phase, k, ta, alpha_lock, delta, ye, W, M, hv, tol)
                if tl >= 0.0:
                    tau = tl
                    which = G_LOCK
        if hs[HS_ARMED] != 0.0:
            if fh0 - delta > 0.0 and fh1 - delta <= 0.0:
                tf = locate(G_FOOT, method, y0, h, fh0 - delta, fh1 - delta, p, geo, phase, k,
                            ta, alpha_lock, delta, ye2, W, M, hv, tol)
            elif fh0 - delta > 0.0 and fh1 - delta > 0.0 and fhd0 < 0.0 < fhd1:
                tf = _dip(G_FOOT, method, y0, h, fh0 - delta, fhd0, fh1 - delta, fhd1, p, geo,
                          phase, k, ta, alpha_lock, delta, ye2, W, M, hv, tol)
                if tf < 0.0:
                    tf = h + 1.0
            else:
                tf = h + 1.0
            if tf < tau:
                tau = tf
                which = G_FOOT
                for i in range(NY):
                    ye[i] = ye2[i]

        if which >= 0:
            _abs_works(y0, ye, W, tau, p, geo, phase, k, ta, M, hv, fb)
        if which == G_LOCK:
            for i in range(NY):
                hs[i] = ye[i]
            hs[HS_T] = t + tau
            ke0 = kinetic_energy(hs[0:3], hs[3:6], p, bs, bt)
            pn0, pd0 = momentum_fast(hs, p, geo)
            qd = np.empty(3)
            knee_lock(hs[0:3], hs[3:6], p, bs, bt, qd)
            hs[3], hs[4], hs[5] = qd[0], qd[1], qd[2]
            hs[2] = hs[1] - alpha_lock
            # The support foot takes the lock's impulse: the walker's momentum change.
            pn1, pd1 = momentum_fast(hs, p, geo)
            hs[HS_LOCK_IN] = pn1 - pn0
            hs[HS_LOCK_FR] = _ratio(pd1 - pd0, pn1 - pn0)
            c = _contact_fall(pn1 - pn0, pd1 - pd0, p)
            if c != 0:
                return c
            hs[HS_KE_LOCK] = ke0 - kinetic_energy(hs[0:3], hs[3:6], p, bs, bt)
            hs[HS_PHASE] = LOCKED
            hs[HS_T_LOCK] = hs[HS_T] - hs[HS_T_STRIKE]
            record_row(traj, ntraj, hs)
            for i in range(NY):
                y0[i] = hs[i]
            fh0, fhd0, ah0, _, _ = swing_foot_fast(y0, p, geo)
            have_k1 = False
            continue

        if which == G_FOOT:
            for i in range(NY):
                hs[i] = ye[i]
            hs[HS_T] = t + tau
            record_row(traj, ntraj, hs)
            fh, _, ahead, _, hip_d = swing_foot_fast(hs, p, geo)
            if phase == SWING and not knees_locked:
                return FALL_SCUFF
            # A foot landing on (or behind) the support foot is a stalled walker, not a step:
            # a rigid swing leg reaches the ground there when it swings back onto the support leg.
            if ahead <= MIN_STEP * (p[P_LT] + p[P_LS]):
                return FALL_STRIKE_BEHIND
            # Finished step: metrics, then the impact and the next step's frame.
            rhs_fast(ye, fb, p, geo, phase, k, ta, M, hv)
            c = _track_force(hs, ye, fb, p, geo)
            if c != 0:
                return c
            out[O_MIN_N] = hs[HS_MIN_N]
            out[O_MAX_FR] = hs[HS_MAX_FR]
            out[O_LOCK_IN] = hs[HS_LOCK_IN]
            out[O_LOCK_FR] = hs[HS_LOCK_FR]
            pn0, pd0 = momentum_fast(hs, p, geo)
            R = p[P_R]
            off_d = hs[HS_OFF_D]
            # The new contact lies under the swing arc centre, R * psi_s ahead of the origin.
            contact_d = off_d + R * (hs[0] + bs) + ahead
            out[O_STEP_LENGTH] = contact_d - hs[HS_S0]
            out[O_PERIOD] = hs[HS_T] - hs[HS_T_STRIKE]
            out[O_T_LOCK] = hs[HS_T_LOCK]
            out[O_E_IN] = hs[Y_E_IN]
            out[O_W_HIP_POS] = hs[Y_W_HIP_POS]
            out[O_W_HIP_ABS] = hs[Y_W_HIP_ABS]
            out[O_W_HIP_NET] = hs[Y_W_HIP_NET]
            out[O_W_ANK_POS] = hs[Y_W_ANK_POS]
            out[O_W_ANK_NET] = hs[Y_W_ANK_NET]
            out[O_D_KNEE] = hs[Y_D_KNEE]
            out[O_MIN_CLR] = hs[HS_MIN_CLR]
            out[O_KE_LOCK] = hs[HS_KE_LOCK]
            out[O_HIP_D] = off_d + hip_d
            out[O_CONTACT_D] = contact_d
            ke0 = kinetic_energy(hs[0:3], hs[3:6], p, bs, bt)
            qn = np.empty(3)
            qdn = np.empty(3)
            bs_new, bt_new = heel_strike(hs[0:3], hs[3:6], p, bs, bt, alpha_lock,
                                         knees_locked, qn, qdn)
            for i in range(3):
                hs[i] = qn[i]
                hs[3 + i] = qdn[i]
            hs[HS_ALPHA] = alpha_lock
            hs[HS_BS] = bs_new
            hs[HS_BT] = bt_new
            out[O_KE_STRIKE] = ke0 - kinetic_energy(hs[0:3], hs[3:6], p, bs_new, bt_new)
            # The new support foot takes the whole heel-strike impulse (the old one leaves
            # with none): the walker's momentum change, the same ground frame before and after.
            pn1, pd1 = momentum_fast(hs, p, geometry(bs_new, bt_new))
            out[O_STRIKE_IN] = pn1 - pn0
            out[O_STRIKE_FR] = _ratio(pd1 - pd0, pn1 - pn0)
            c = _contact_fall(pn1 - pn0, pd1 - pd0, p)
            start_step(hs, p, contact_d - R * (qn[0] + bs_new), hs[HS_OFF_N] + delta, hs[HS_T])
            hs[HS_H] = h_ad
            record_row(traj, ntraj, hs)
            if c != 0:
                # A fall at the impact: the fallen step's contact figures stay readable in hs.
                hs[HS_MIN_N] = out[O_MIN_N]
                hs[HS_MAX_FR] = out[O_MAX_FR]
                return c
            return STATUS_STRIKE

        # No event inside the step: accept it.
        _abs_works(y0, y1, W, h, p, geo, phase, k, ta, M, hv, fb)
        if hs[HS_ARMED] == 0.0:
            if fh1 > ARM_HEIGHT and (not knees_locked or ah1 > 0.0):
                hs[HS_ARMED] = 1.0
            elif fh1 < hs[HS_FOOT0] - SINK_DEPTH and not knees_locked:
                # A swing foot that sinks instead of lifting off would walk through the ground.
                for i in range(NY):
                    hs[i] = y1[i]
                hs[HS_T] = t + h
                return FALL_SCUFF
        elif phase == SWING or knees_locked:
            if fhd0 < 0.0 and fhd1 >= 0.0:
                m = _hermite_min(fh0, fhd0, fh1, fhd1, h)
                if m < hs[HS_MIN_CLR]:
                    hs[HS_MIN_CLR] = m
        if hs[HS_PASSED] == 0.0 and ah0 <= 0.0 and ah1 > 0.0:
            hs[HS_PASSED] = 1.0
            s = ah0 / (ah0 - ah1)
            m = fh0 + s * (fh1 - fh0)
            if hs[HS_ARMED] != 0.0 and m < hs[HS_MIN_CLR]:
                hs[HS_MIN_CLR] = m
        for i in range(NY):
            hs[i] = y1[i]
            y0[i] = y1[i]
        fh0, fhd0, ah0 = fh1, fhd1, ah1
        hs[HS_T] = t + h
        hs[HS_H] = h_ad
        if method == DOPRI5:
            # FSAL: f(y1) is the next step's first stage.
            for i in range(NY):
                W[0, i] = W[6, i]
        record_row(traj, ntraj, hs)
        if hip_h1 < p[P_HIP_MIN]:
            return FALL_HIP_LOW
        if hs[HS_OFF_D] + hip_d1 < hs[HS_HIP0] - p[P_BACKWARD]:
            return FALL_BACKWARD


# --------------------------------------------------------------------------------------------
# Python API
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class AnkleTorque:
    """Ankle torque on the support leg as a piecewise-constant function of the time since heel
    strike: value[i] [N m] from times[i] to times[i+1] [s] (times[0] = 0, the last value holds
    to the end of the step). ``AnkleTorque.pulse(amplitude, onset, duration)`` is the kick."""

    times: tuple = (0.0,)
    values: tuple = (0.0,)

    def __post_init__(self):
        if len(self.times) != len(self.values) or len(self.times) == 0:
            raise ValueError("AnkleTorque: times and values must have the same, nonzero length")
        t = np.asarray(self.times, float)
        v = np.asarray(self.values, float)
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
            raise ValueError("AnkleTorque: times and values must be finite")
        if t[0] != 0.0 or np.any(np.diff(t) <= 0.0):
            raise ValueError("AnkleTorque: times must start at 0 and increase strictly")

    @classmethod
    def pulse(cls, amplitude: float, onset: float, duration: float) -> "AnkleTorque":
        """amplitude [N m] from onset to onset + duration after heel strike [s]."""
        for name, v in (("amplitude", amplitude), ("onset", onset), ("duration", duration)):
            if not math.isfinite(v):
                raise ValueError(f"kick {name} must be finite, got {v!r}")
        if onset < 0.0 or duration < 0.0:
            raise ValueError(f"kick onset and duration must be >= 0 s, got {onset}, {duration}")
        if amplitude == 0.0 or duration == 0.0:
            return cls()
        if onset == 0.0:
            return cls((0.0, duration), (amplitude, 0.0))
        return cls((0.0, onset, onset + duration), (0.0, amplitude, 0.0))

    @property
    def is_zero(self) -> bool:
        return all(v == 0.0 for v in self.values)


@dataclass
class StepResult:
    """One walking step, heel strike to heel strike. Powers in W, works in J, times in s."""

    state: Optional[np.ndarray]
    """Post-impact state (theta1, theta2, theta3, dtheta1, dtheta2, dtheta3) of the next step
    [rad, rad/s], or the state at the fall."""
    fall: Optional[str] = None
    """None, or one of events.FALL_NAMES."""
    step_length: float = math.nan
    period: float = math.nan
    speed: float = math.nan
    t_lock: float = math.nan
    input_power: float = math.nan
    """Paper eq. 6: (1/T) integral of |dtheta2 * T2| dt."""
    mechanical_power: float = math.nan
    """(1/T) integral of |T2 * (dtheta1 + dtheta2)| dt: the hip motor's mean absolute power."""
    specific_cost: float = math.nan
    """Paper eq. 7: input_power / (m g V)."""
    hip_work: float = math.nan
    """Net mechanical work of the hip motor."""
    hip_work_positive: float = math.nan
    ankle_work: float = math.nan
    """Positive work of the ankle torque."""
    ankle_work_net: float = math.nan
    knee_damper_loss: float = math.nan
    knee_lock_loss: float = math.nan
    heel_strike_loss: float = math.nan
    min_clearance: float = math.nan
    hip_position: float = math.nan
    """World position of the hip along the ground at the heel strike that ends the step [m]."""
    contact_position: float = math.nan
    min_normal_force: float = math.nan
    """Smallest normal force of the ground on the support foot over the step [N], sampled at
    every accepted integrator step and just before the heel strike (negative: the ground
    would have to pull; docs/contact.md)."""
    max_friction_ratio: float = math.nan
    """Largest |tangential| / normal force over the step: the friction coefficient the step
    needs (infinite where the normal force is <= 0)."""
    strike_impulse_normal: float = math.nan
    """Normal impulse on the new support foot at the heel strike that ends the step [N s]
    (> 0: the ground pushes)."""
    strike_friction_ratio: float = math.nan
    """|tangential| / normal impulse of that heel strike."""
    lock_impulse_normal: float = math.nan
    """Normal impulse on the support foot at the swing knee's lock [N s] (NaN with locked
    knees: no lock)."""
    lock_friction_ratio: float = math.nan
    sim_time: float = math.nan
    trajectory: Optional[np.ndarray] = None
    """Rows (t, q, qd, phase, beta_shank, beta_thigh, off_d, off_n) if requested."""

    def as_dict(self) -> dict:
        d = {k: v for k, v in self.__dict__.items() if k not in ("trajectory", "state")}
        d["state"] = None if self.state is None else [float(x) for x in self.state]
        return d


def contact_info(status: int, out: np.ndarray, hs: np.ndarray) -> dict:
    """The envs' info keys of the support foot's contact after advance() returned status: the
    finished step's (out) after a heel strike, else the step so far (hs; inf and 0 before its
    first integrator step)."""
    src, i_n, i_r = (out, O_MIN_N, O_MAX_FR) if status == STATUS_STRIKE \
        else (hs, HS_MIN_N, HS_MAX_FR)
    return {"min_normal_force": float(src[i_n]), "max_friction_ratio": float(src[i_r])}


_RADIAN_LOOKALIKE = math.radians(ALPHA_MAX_DEG)


def lock_angle_rad(name: str, degrees) -> float:
    """A knee angle given in degrees at the public edge, checked, in radians.

    Until version 0.1 Walker took these in radians; a value in (0, radians(30 deg)] is what
    such a call passes (10 deg is 0.1745), and as a bend of under half a degree it is no
    walker's, so it is refused rather than silently read as degrees.
    """
    if isinstance(degrees, bool) or not isinstance(degrees, (int, float, np.integer,
                                                             np.floating)):
        raise ValueError(f"{name} must be a number of degrees in [0, {ALPHA_MAX_DEG:g}], "
                         f"got {degrees!r}")
    v = float(degrees)
    if not (math.isfinite(v) and 0.0 <= v <= ALPHA_MAX_DEG):
        raise ValueError(f"{name} must be a finite number of degrees in [0, {ALPHA_MAX_DEG:g}],"
                         f" got {degrees!r}")
    if 0.0 < v <= _RADIAN_LOOKALIKE:
        raise ValueError(f"{name} is in degrees, in [0, {ALPHA_MAX_DEG:g}]; {degrees!r} looks "
                         f"like radians ({math.degrees(v):.4g} deg): pass degrees")
    return math.radians(v)


class Walker:
    """A walker's hybrid state and the loop that advances it, in Python.

    Parameters: the walker; the initial post-impact state (6 numbers; default: its gait from
    :func:`bentknee_gym.gait.find_gait` is not searched here, give one); method 'rk4' or
    'dopri5'; dt of RK4 [s]; tol of DOPRI5; alpha_support: the bend of the starting support
    knee [deg] (default the params' alpha). Angles at this edge are in degrees, as in
    WalkerParams; the state is in radians.
    """

    def __init__(self, params: WalkerParams, state: Sequence[float], *, method: str = "dopri5",
                 dt: float = 1e-3, tol: float = 1e-10, alpha_support: Optional[float] = None):
        check_integrator(method, dt, tol)
        self.params = params
        self.p = params.to_array()
        self.method = METHODS[method]
        self.dt = float(dt)
        self.tol = float(tol)
        self.hs = np.zeros(HS_N)
        self.out = np.zeros(N_OUT)
        self._empty_traj = np.zeros((0, TRAJ_COLS))
        self._ntraj = np.zeros(1, dtype=np.int64)
        self._traj_rows = TRAJ_ROWS0
        self.reset(state, alpha_support)

    def reset(self, state: Sequence[float], alpha_support: Optional[float] = None) -> None:
        """Start from a post-impact state with the support knee bent at alpha_support [deg]
        (default: the params' alpha)."""
        s = np.asarray(state, dtype=float)
        if s.shape != (6,) or not np.all(np.isfinite(s)):
            raise ValueError(f"state must be 6 finite numbers (theta1, theta2, theta3, dtheta1, "
                             f"dtheta2, dtheta3), got {state!r}")
        alpha = self.params.alpha_rad if alpha_support is None \
            else lock_angle_rad("alpha_support", alpha_support)
        self.hs[:] = 0.0
        self.hs[0:6] = s
        self.hs[HS_ALPHA] = alpha
        bs, bt = bend_offsets_nb(self.p[P_LT], self.p[P_LS], alpha)
        self.hs[HS_BS], self.hs[HS_BT] = bs, bt
        if self.params.knees == "locked":
            self.hs[2] = self.hs[1] - alpha
            self.hs[5] = self.hs[4]
        start_step(self.hs, self.p, -self.p[P_R] * (s[0] + bs), 0.0, 0.0)

    @property
    def state(self) -> np.ndarray:
        return self.hs[0:6].copy()

    @property
    def time(self) -> float:
        return float(self.hs[HS_T])

    @property
    def phase(self) -> int:
        return int(self.hs[HS_PHASE])

    def advance(self, t_stop: float, k: float, ankle_torque: float, alpha_lock: float,
                delta: float = 0.0, traj: Optional[np.ndarray] = None) -> int:
        """Run the kernel; returns its status (see :func:`advance`)."""
        self._ntraj[0] = 0
        return advance(self.hs, self.p, k, ankle_torque, alpha_lock, delta, t_stop,
                       self.method, self.dt, self.tol,
                       self._empty_traj if traj is None else traj, self._ntraj, self.out)

    def push(self, impulse_x: float, impulse_y: float = 0.0) -> None:
        """Apply an impulse [N s] to the hip now (x forward, y up); the support foot holds."""
        qd = np.empty(3)
        hip_impulse(self.hs[0:3], self.hs[3:6], self.p, self.hs[HS_BS], self.hs[HS_BT],
                    self.phase == LOCKED, float(impulse_x), float(impulse_y), qd)
        self.hs[3:6] = qd

    def step(self, k: Optional[float] = None, alpha_lock: Optional[float] = None,
             ankle: Optional[AnkleTorque] = None, delta: float = 0.0,
             trajectory: bool = False,
             pushes: Sequence[tuple[float, float]] = ()) -> StepResult:
        """Walk to the next heel strike (or fall). k [N m/rad] and alpha_lock [deg, the swing
        knee's lock angle and so the next step's bend] default to the params'; ankle: the support leg's ankle-torque profile; delta: height of the ground
        where the swing foot lands [m]; pushes: (time since heel strike [s], horizontal impulse
        [N s]) pairs applied to the hip, in time order."""
        prm = self.params
        k = prm.k if k is None else float(k)
        alpha_lock = prm.alpha_rad if alpha_lock is None \
            else lock_angle_rad("alpha_lock", alpha_lock)
        if prm.knees == "locked":
            alpha_lock = float(self.hs[HS_ALPHA])
        pushes = check_pushes(pushes)
        profile = ankle if ankle is not None else AnkleTorque()
        start = self.hs.copy()
        cap = self._traj_rows if trajectory else 0
        while True:
            result, n_rows, most = self._step(k, alpha_lock, profile, delta, cap, pushes)
            if most <= cap or not trajectory:
                break
            # Rows were dropped: redo the step from its start with room for all of them.
            self.hs[:] = start
            cap = self._traj_rows = max(2 * cap, most + 64)
        warn_if_stiff(n_rows, self)
        return result

    def _step(self, k, alpha_lock, profile, delta, cap, pushes):
        """One step with a trajectory buffer of cap rows (0: none): (result, integrator steps,
        the most rows one segment needed)."""
        trajectory = cap > 0
        t0 = float(self.hs[HS_T_STRIKE])
        rows = []
        traj = None
        n_rows = most = 0
        if trajectory:
            traj = np.zeros((cap, TRAJ_COLS))
            # The step's first row: the post-impact state.
            rows.append(np.concatenate([[self.hs[HS_T]], self.hs[0:6],
                                        [self.hs[HS_PHASE], self.hs[HS_BS], self.hs[HS_BT],
                                         self.hs[HS_OFF_D], self.hs[HS_OFF_N]]])[None, :])
        status = STATUS_TIME
        # Segments between the profile's breakpoints and the pushes, each at constant torque.
        times = list(profile.times) + [math.inf]
        cuts = sorted(set([t for t in times[1:-1]] + [float(t) for t, _ in pushes]))
        push_at = {}
        for t, imp in pushes:
            push_at[float(t)] = push_at.get(float(t), 0.0) + float(imp)
        t_rel = 0.0
        for t_cut in cuts + [math.inf]:
            i = int(np.searchsorted(np.asarray(times), t_rel, side="right")) - 1
            ta = float(profile.values[i])
            status = self.advance(t0 + t_cut, k, ta, alpha_lock, delta, traj)
            n_rows += int(self._ntraj[0])
            most = max(most, int(self._ntraj[0]))
            if traj is not None:
                rows.append(traj[:self._ntraj[0]].copy())
            if status != STATUS_TIME:
                break
            if t_cut in push_at:
                self.push(push_at[t_cut])
            t_rel = t_cut
        return self._result(status, rows if trajectory else None), n_rows, most

    def _result(self, status: int, rows) -> StepResult:
        traj = np.concatenate(rows) if rows else None
        if status == STATUS_STRIKE:
            o = self.out
            T = o[O_PERIOD]
            L = o[O_STEP_LENGTH]
            V = L / T
            P = o[O_E_IN] / T
            mg = self.params.total_mass * self.params.gravity
            clr = o[O_MIN_CLR]
            return StepResult(
                state=self.state, fall=None, step_length=L, period=T, speed=V,
                t_lock=o[O_T_LOCK], input_power=P, mechanical_power=o[O_W_HIP_ABS] / T,
                specific_cost=P / (mg * V) if V > 0 else math.inf,
                hip_work=o[O_W_HIP_NET], hip_work_positive=o[O_W_HIP_POS],
                ankle_work=o[O_W_ANK_POS], ankle_work_net=o[O_W_ANK_NET],
                knee_damper_loss=o[O_D_KNEE], knee_lock_loss=o[O_KE_LOCK],
                heel_strike_loss=o[O_KE_STRIKE],
                min_clearance=clr if clr < NO_CLEARANCE else math.nan,
                hip_position=o[O_HIP_D], contact_position=o[O_CONTACT_D],
                min_normal_force=o[O_MIN_N], max_friction_ratio=o[O_MAX_FR],
                strike_impulse_normal=o[O_STRIKE_IN], strike_friction_ratio=o[O_STRIKE_FR],
                lock_impulse_normal=math.nan if self.params.knees == "locked" else o[O_LOCK_IN],
                lock_friction_ratio=math.nan if self.params.knees == "locked" else o[O_LOCK_FR],
                sim_time=self.time, trajectory=traj)
        return StepResult(state=self.state, fall=FALL_REASONS.get(status, "numerical"),
                          sim_time=self.time, trajectory=traj)


def simulate(params: WalkerParams, n_steps: int, state: Optional[Sequence[float]] = None, *,
             method: str = "dopri5", dt: float = 1e-3, tol: float = 1e-10,
             trajectory: bool = False) -> list[StepResult]:
    """Walk n_steps steps from a post-impact state (default: the walker's gait, found by
    :func:`bentknee_gym.gait.find_gait`, or its initial guess if none is found). Stops early
    at a fall; the last result then carries the reason."""
    if isinstance(n_steps, bool) or not isinstance(n_steps, (int, np.integer)) or n_steps < 1:
        raise ValueError(f"n_steps must be an integer >= 1, got {n_steps!r}")
    if state is None:
        from .gait import find_gait, initial_guess
        g = find_gait(params)
        state = g.state if g.found else initial_guess(params)
    w = Walker(params, state, method=method, dt=dt, tol=tol)
    results = []
    for _ in range(int(n_steps)):
        r = w.step(trajectory=trajectory)
        results.append(r)
        if r.fall is not None:
            break
    return results
