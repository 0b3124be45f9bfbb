"""The hybrid cycle of one walking step, and forward simulation.

A walker's whole state lives in one float64 array ``hs`` (layout HS_* below) so that the numba
kernel :func:`walk`, the walking step, can integrate it under an ankle-torque profile and
pushes, handle knee lock and heel strike, and stop at a given time, a heel strike or a fall;
Walker.step and both environments run it. Forward simulation of many steps is gait.simulate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np
from ._jit import jit, jit_inline, jit_splice, notice_if_cold, runtime

from .dynamics import (LOCKED, NY, SWING, Y_D_KNEE, Y_E_IN, Y_E_IN_NET, Y_W_ANK_NET, Y_W_ANK_POS,
                       Y_W_HIP_ABS, Y_W_HIP_NET, Y_W_HIP_POS, angle_trig, bend_offsets_nb,
                       geometry, kinetic_energy, momentum_fast, rhs_call, support_force_fast,
                       support_force_trig, swing_foot, swing_foot_fast, swing_foot_trig)
from .events import (ARM_HEIGHT, EVENT_TOL, FALL_BACKWARD, FALL_HIP_LOW, FALL_LIFT_OFF,
                     FALL_NUMERICAL, FALL_REASONS, FALL_SLIP,
                     FALL_SCUFF, FALL_STRIKE_BEHIND, FALL_TIMEOUT, G_FOOT, G_LOCK, guard, locate)
from .impacts import heel_strike, hip_impulse, knee_lock
from .integrate import DOPRI5, METHODS, RK4, W_ROWS, dopri5_step, rk4_step, step_to
from .metrics import NO_CLEARANCE, step_metrics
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

# Step metrics that walk() writes when a heel strike ends a step.
O_STEP_LENGTH, O_PERIOD, O_T_LOCK, O_E_IN, O_W_HIP_POS, O_W_HIP_ABS, O_W_HIP_NET, O_W_ANK_POS, \
    O_W_ANK_NET, O_D_KNEE, O_MIN_CLR, O_KE_LOCK, O_KE_STRIKE, O_HIP_D, O_CONTACT_D, O_MIN_N, \
    O_MAX_FR, O_STRIKE_IN, O_STRIKE_FR, O_LOCK_IN, O_LOCK_FR = range(21)
N_OUT = 21

STATUS_TIME, STATUS_STRIKE = 0, 1
MIN_STEP = 0.01
SINK_DEPTH = 1e-3
"""A swing foot that sinks this far below where it stood, instead of lifting off, scuffs [m]."""
H_MAX = 0.05
"""Largest adaptive step [s]; a guard that dips below zero inside a step is caught by _dip."""
"""A heel strike less than this fraction of the leg length ahead of the support foot is a fall."""
# Columns of a trajectory row (StepResult.trajectory, the environments' frames): time [s], q
# (3) [rad], qd (3) [rad/s], phase, beta_shank and beta_thigh of the support leg [rad], the
# step frame's origin along the ground and its height [m].
TR_T, TR_Q, TR_QD, TR_PHASE, TR_BS, TR_BT, TR_OFF_D, TR_OFF_N = 0, 1, 4, 7, 8, 9, 10, 11
TRAJ_COLS = 12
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
        traj[i, TR_T] = hs[HS_T]
        for j in range(6):
            traj[i, TR_Q + j] = hs[j]
        traj[i, TR_PHASE] = hs[HS_PHASE]
        traj[i, TR_BS] = hs[HS_BS]
        traj[i, TR_BT] = hs[HS_BT]
        traj[i, TR_OFF_D] = hs[HS_OFF_D]
        traj[i, TR_OFF_N] = hs[HS_OFF_N]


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


@jit_splice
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
    _abs_works_split(ya, yb, W, h, p, geo, phase, k, ta, M, hv, fb, c, gin_a, gin_b, ghp_a,
                     ghp_b, gan_a, gan_b, d_in, d_hip, d_ank)


@jit
def _abs_works_split(ya, yb, W, h, p, geo, phase, k, ta, M, hv, fb, c, gin_a, gin_b, ghp_a,
                     ghp_b, gan_a, gan_b, d_in, d_hip, d_ank):
    """_abs_works where an integrand changes sign inside the step (out of line: rare)."""
    rhs_call(yb, fb, p, geo, phase, k, ta, M, hv)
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


@jit_splice
def _ratio(t, n):
    """|t| / n, the friction coefficient a contact needs; infinite when n <= 0."""
    return abs(t) / n if n > 0.0 else math.inf


@jit_splice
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


@jit_splice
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


# --------------------------------------------------------------------------------------------
# The hybrid automaton, one function per part (the Drake compass-gait layout): the flow is
# integrate.rk4_step / dopri5_step on dynamics.rhs_fast; the guards are events.guard; the
# resets are _lock_knee and _strike_heel. walk() strings them together.
# --------------------------------------------------------------------------------------------

GO = 1
"""_take_step's code for 'a step was taken' (STATUS_TIME and the FALL_* codes end the call)."""


@jit_splice
def _take_step(y0, y1, p, geo, phase, k, ta, t, t_stop, t_timeout, method, dt, tol, W, M, hv,
               h_ad, have_k1):
    """Integrate y0 (at time t) -> y1 by one step, never past t_stop or the step's timeout
    t_timeout (the last heel strike + step_timeout): RK4 at dt, or DOPRI5 retried until its
    error estimate accepts. Returns (code, h, next adaptive h): GO, or STATUS_TIME /
    FALL_TIMEOUT / FALL_NUMERICAL with nothing integrated."""
    t_left = t_stop - t
    t_out = t_timeout - t
    if t_out <= 0.0:
        return FALL_TIMEOUT, 0.0, h_ad
    if t_left <= 0.0:
        return STATUS_TIME, 0.0, h_ad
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
            if h > H_MAX:
                h = H_MAX
            clipped = False
            if h >= t_left:
                h = t_left
                clipped = True
            if h >= t_out:
                h = t_out
                clipped = True
            err = dopri5_step(y0, h, p, geo, phase, k, ta, y1, W, M, hv, runtime(True), have_k1,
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
                return FALL_NUMERICAL, h, h_ad
    for i in range(6):
        if not math.isfinite(y1[i]):
            return FALL_NUMERICAL, h, h_ad
    return GO, h, h_ad


@jit
def _first_event(hs, y0, y1, h, phase, fh0, fhd0, fh1, fhd1, p, geo, k, ta, alpha_lock,
                 delta, method, tol, ye, ye2, W, M, hv):
    """The first guard that crosses zero inside the step y0 -> y1 of length h, or dips below
    zero between two positive ends: (G_LOCK, G_FOOT or -1, the time tau into the step); ye
    holds the state at tau. fh, fhd: the swing foot's height and rate at both ends. (The guard
    ids go to locate and _dip as run-time values: one compiled locate serves both guards.)"""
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
            tau = locate(runtime(G_LOCK), method, y0, h, gl0, gl1, p, geo, phase, k, ta,
                         alpha_lock, delta, ye, W, M, hv, tol)
            which = G_LOCK
        elif gl0 > 0.0 and gl1 > 0.0 and y0[4] - y0[5] < 0.0 < y1[4] - y1[5]:
            tl = _dip(runtime(G_LOCK), method, y0, h, gl0, y0[4] - y0[5], gl1, y1[4] - y1[5],
                      p, geo, phase, k, ta, alpha_lock, delta, ye, W, M, hv, tol)
            if tl >= 0.0:
                tau = tl
                which = G_LOCK
    if hs[HS_ARMED] != 0.0:
        if fh0 - delta > 0.0 and fh1 - delta <= 0.0:
            tf = locate(runtime(G_FOOT), method, y0, h, fh0 - delta, fh1 - delta, p, geo, phase,
                        k, ta, alpha_lock, delta, ye2, W, M, hv, tol)
        elif fh0 - delta > 0.0 and fh1 - delta > 0.0 and fhd0 < 0.0 < fhd1:
            tf = _dip(runtime(G_FOOT), method, y0, h, fh0 - delta, fhd0, fh1 - delta, fhd1, p,
                      geo, phase, k, ta, alpha_lock, delta, ye2, W, M, hv, tol)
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
        _abs_works(y0, ye, W, tau, p, geo, phase, k, ta, M, hv, ye2)
    return which, tau


@jit_splice
def _may_have_event(hs, y0, y1, phase, fh0, fhd0, fh1, fhd1, alpha_lock, delta):
    """Whether _first_event can find anything in the step: a guard changes sign, or one that
    is positive at both ends has a minimum inside (its rate changes sign upwards). The common
    step has none and skips _first_event's call."""
    if phase == SWING:
        gl0 = (y0[1] - y0[2]) - alpha_lock
        gl1 = (y1[1] - y1[2]) - alpha_lock
        if gl0 >= -EVENT_TOL and (gl1 < 0.0 or y0[4] - y0[5] < 0.0 < y1[4] - y1[5]):
            return True
    if hs[HS_ARMED] != 0.0 and fh0 - delta > 0.0 and (fh1 - delta <= 0.0
                                                     or fhd0 < 0.0 < fhd1):
        return True
    return False


@jit
def _lock_knee(hs, ye, t, tau, p, geo, alpha_lock, traj, ntraj):
    """Reset map of knee lock at the state ye, tau into the step that started at t: the swing
    knee's plastic impact; the walker enters LOCKED. Returns a contact fall or 0."""
    bs, bt = hs[HS_BS], hs[HS_BT]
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
    return 0


@jit_splice
def _step_so_far(hs, out):
    """The step's duration, works and extremes so far into out: at its heel strike and at a
    fall alike."""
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


@jit
def _strike_heel(hs, ye, t, tau, phase, p, geo, k, ta, alpha_lock, delta, h_ad, out, traj,
                 ntraj, fb, M, hv):
    """Reset map of heel strike at the state ye, tau into the step that started at t: the
    finished step's metrics go to out, then the impact, legs swap, the next step's frame.
    Returns STATUS_STRIKE or the fall the contact makes (scuff, strike behind, lift-off,
    slip)."""
    knees_locked = p[P_KNEES_LOCKED] != 0.0
    bs, bt = hs[HS_BS], hs[HS_BT]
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
    rhs_call(ye, fb, p, geo, phase, k, ta, M, hv)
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
    _step_so_far(hs, out)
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


@jit_splice
def _accept(hs, y0, y1, t, h, phase, fh0, fhd0, ah0, fh1, fhd1, ah1, p, geo, k, ta, W, M,
            hv, fb):
    """Accept the event-free step y0 -> y1: the kinked work integrals, lift-off, the swing
    foot's clearance, whether it has passed the support foot; hs and y0 become y1. Returns
    FALL_SCUFF for a swing foot that sinks instead of lifting off, else 0."""
    knees_locked = p[P_KNEES_LOCKED] != 0.0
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
    hs[HS_T] = t + h
    return 0


@jit_splice
def _fell(hs, hip_h, hip_d, p):
    """The falls of an accepted step: hip too low, or moved too far back."""
    if hip_h < p[P_HIP_MIN]:
        return FALL_HIP_LOW
    if hs[HS_OFF_D] + hip_d < hs[HS_HIP0] - p[P_BACKWARD]:
        return FALL_BACKWARD
    return 0


@jit
def _glide(hs, y0, y1, p, geo, phase, k, ta, alpha_lock, delta, t_stop, method, dt, tol, W,
           M, hv, h_ad, have_k1, fh0, fhd0, ah0, traj, ntraj):
    """The inner loop: steps of one phase that need none of the automaton's machinery (the
    swing foot lifted off, no guard changing sign or dipping, no work integrand changing
    sign, no clearance minimum or passing of the support foot, no fall), each taken
    (_take_step) and accepted as walk() would. Returns at the first step that needs more,
    before changing anything, so that walk() takes it again with the whole automaton (the
    same step from the same state: the same numbers), or at t_stop or the timeout:
    (fh0, fhd0, ah0, h_ad, have_k1) at the state it stopped in.

    Compiled once for both phases: the integrator steps evaluate each phase's own compiled
    right-hand side (dynamics.rhs_phase), its phase branch folded away."""
    knees_locked = p[P_KNEES_LOCKED] != 0.0
    track_min = phase == SWING or knees_locked
    t_timeout = hs[HS_T_STRIKE] + p[P_STEP_TIMEOUT]
    hip_on = phase == SWING or p[P_HIP_AFTER_LOCK] != 0.0
    c = -k if hip_on else 0.0
    # The angles' sines and cosines at y0, shared by its force and (as the last step's y1) its
    # swing-foot kinematics: computed once per state.
    s1, c1, s2, c2, s3, c3 = angle_trig(y0)
    while True:
        t = hs[HS_T]
        h_prev = h_ad
        if method == RK4 and dt <= t_stop - t and dt <= t_timeout - t:
            # _take_step's RK4 step when neither end cuts it short, spelled out: the inner
            # loop's most frequent line, and measurably faster without the clipping branches.
            h = dt
            rk4_step(y0, h, p, geo, phase, k, ta, y1, W, M, hv)
            finite = True
            for i in range(6):
                if not math.isfinite(y1[i]):
                    finite = False
            if not finite:
                break
        else:
            code, h, h_ad = _take_step(y0, y1, p, geo, phase, k, ta, t, t_stop, t_timeout,
                                       method, dt, tol, W, M, hv, h_ad, have_k1)
            if code != GO:
                h_ad = h_prev
                break
            have_k1 = True
        n, tf = support_force_trig(y0, W[0], p, geo, s1, c1, s2, c2, s3, c3)
        if p[P_UNILATERAL] != 0.0 and (n < 0.0 or abs(tf) > p[P_FRICTION] * n):
            h_ad = h_prev
            break
        s1n, c1n, s2n, c2n, s3n, c3n = angle_trig(y1)
        fh1, fhd1, ah1, hip_h1, hip_d1 = swing_foot_trig(y1, p, geo, s1n, c1n, s2n, c2n, s3n,
                                                         c3n)
        if (_may_have_event(hs, y0, y1, phase, fh0, fhd0, fh1, fhd1, alpha_lock, delta)
                # (the clearance minimum; the foot guard's dip test above already catches it
                # but for a rate of exactly 0 at the step's end)
                or (track_min and fhd0 < 0.0 and fhd1 >= 0.0)
                or (hs[HS_PASSED] == 0.0 and ah0 <= 0.0 and ah1 > 0.0)
                or hip_h1 < p[P_HIP_MIN]
                or hs[HS_OFF_D] + hip_d1 < hs[HS_HIP0] - p[P_BACKWARD]):
            h_ad = h_prev
            break
        gin_a, gin_b = c * y0[4] * y0[2], c * y1[4] * y1[2]
        ghp_a, ghp_b = c * y0[2] * (y0[3] + y0[4]), c * y1[2] * (y1[3] + y1[4])
        gan_a, gan_b = ta * y0[3], ta * y1[3]
        if gin_a * gin_b < 0.0 or ghp_a * ghp_b < 0.0 or gan_a * gan_b < 0.0:
            h_ad = h_prev
            break
        # Accept, as walk() does.
        if n < hs[HS_MIN_N]:
            hs[HS_MIN_N] = n
        r = _ratio(tf, n)
        if r > hs[HS_MAX_FR]:
            hs[HS_MAX_FR] = r
        d_in = y1[Y_E_IN_NET] - y0[Y_E_IN_NET]
        d_hip = y1[Y_W_HIP_NET] - y0[Y_W_HIP_NET]
        d_ank = y1[Y_W_ANK_NET] - y0[Y_W_ANK_NET]
        y1[Y_E_IN] = y0[Y_E_IN] + abs(d_in)
        y1[Y_W_HIP_ABS] = y0[Y_W_HIP_ABS] + abs(d_hip)
        y1[Y_W_HIP_POS] = y0[Y_W_HIP_POS] + 0.5 * (abs(d_hip) + d_hip)
        y1[Y_W_ANK_POS] = y0[Y_W_ANK_POS] + 0.5 * (abs(d_ank) + d_ank)
        for i in range(NY):
            hs[i] = y1[i]
            y0[i] = y1[i]
        hs[HS_T] = t + h
        hs[HS_H] = h_ad
        fh0, fhd0, ah0 = fh1, fhd1, ah1
        s1, c1, s2, c2, s3, c3 = s1n, c1n, s2n, c2n, s3n, c3n
        if method == DOPRI5:
            for i in range(NY):
                W[0, i] = W[6, i]
        record_row(traj, ntraj, hs)
    return fh0, fhd0, ah0, h_ad, have_k1


@jit
def reset_walker(hs, p, state, alpha):
    """hs becomes the start of a step from the post-impact state (6 values) with the support
    knee bent at alpha [rad], at time 0 and the world origin (Walker.reset)."""
    for i in range(HS_N):
        hs[i] = 0.0
    for i in range(6):
        hs[i] = state[i]
    hs[HS_ALPHA] = alpha
    bs, bt = bend_offsets_nb(p[P_LT], p[P_LS], alpha)
    hs[HS_BS], hs[HS_BT] = bs, bt
    if p[P_KNEES_LOCKED] != 0.0:
        hs[2] = hs[1] - alpha
        hs[5] = hs[4]
    start_step(hs, p, -p[P_R] * (state[0] + bs), 0.0, 0.0)


@jit
def push(hs, p, impulse_x, impulse_y):
    """An impulse [N s] on the hip now (x forward, y up); the support foot holds."""
    qd = np.empty(3)
    hip_impulse(hs[0:3], hs[3:6], p, hs[HS_BS], hs[HS_BT], hs[HS_PHASE] == LOCKED,
                impulse_x, impulse_y, qd)
    for i in range(3):
        hs[3 + i] = qd[i]


@jit
def hip_x(hs, p):
    """World position of the hip along the ground [m]."""
    _, _, _, _, hip_d = swing_foot_fast(hs, p, geometry(hs[HS_BS], hs[HS_BT]))
    return hs[HS_OFF_D] + hip_d


@jit
def _partial_step(hs, p, out):
    """out for a step that ended in a fall: the step so far (no step length, no contact)."""
    out[O_STEP_LENGTH] = 0.0
    _step_so_far(hs, out)
    out[O_HIP_D] = hip_x(hs, p)
    out[O_CONTACT_D] = math.nan
    out[O_MIN_N] = hs[HS_MIN_N]
    out[O_MAX_FR] = hs[HS_MAX_FR]
    if hs[HS_T] != hs[HS_T_STRIKE]:
        # (A fall at the impact itself keeps that impact's figures.)
        out[O_KE_STRIKE] = math.nan
        out[O_STRIKE_IN] = math.nan
        out[O_STRIKE_FR] = math.nan
    out[O_LOCK_IN] = hs[HS_LOCK_IN]
    out[O_LOCK_FR] = hs[HS_LOCK_FR]


@jit
def walk(hs, p, k, alpha_lock, ta_t, ta_v, delta, push_t, push_j, t_stop, method, dt, tol,
         traj, ntraj, out):
    """The walking step: integrate the hybrid state hs until t_stop, a heel strike or a fall,
    with hip gain k [N m/rad], the swing knee locking at alpha_lock [rad] (with rigid knees
    the bend never changes: the support's is kept), an ankle torque piecewise constant in the
    time since heel strike (ta_v[i] [N m] from ta_t[i] to ta_t[i + 1] [s], ta_t[0] = 0, the
    last to the end) and horizontal pushes on the hip at absolute times push_t [s] (sorted) of
    impulses push_j [N s], those before the end applied. delta: height of the ground where the
    swing foot lands, relative to the support ground [m]; method: RK4 (fixed step dt) or
    DOPRI5 (adaptive, tolerance tol); traj/ntraj: rows of the dense trajectory are appended
    while there is room (ntraj counts the rows the call produced).

    Returns (status, pushes applied): STATUS_TIME, STATUS_STRIKE (hs is then the next step's
    post-impact state and out holds the finished step's metrics) or a FALL_* code (hs is the
    state at the fall, out the partial step: _partial_step).

    Between torque changes and pushes (the segments) runs the hybrid automaton, its integrator
    restarted at each; the automaton is written out here rather than called, so that numba
    links the whole simulator into one compiled kernel the less.
    """
    if p[P_KNEES_LOCKED] != 0.0:
        alpha_lock = hs[HS_ALPHA]
    t0 = hs[HS_T_STRIKE]
    n_seg = ta_t.shape[0]
    seg = 0
    while seg + 1 < n_seg and t0 + ta_t[seg + 1] <= hs[HS_T]:
        seg += 1
    n_push = push_t.shape[0]
    ip = 0
    W = np.empty((W_ROWS, NY))
    M = np.empty((3, 3))
    hv = np.empty(3)
    y0 = np.empty(NY)
    y1 = np.empty(NY)
    ye = np.empty(NY)
    ye2 = np.empty(NY)
    while True:
        tb = t0 + ta_t[seg + 1] if seg + 1 < n_seg else math.inf
        tp = push_t[ip] if ip < n_push else math.inf
        ts = tb if tb < tp else tp
        if t_stop < ts:
            ts = t_stop
        # The hybrid automaton until ts with the segment's ankle torque ta.
        ta = ta_v[seg]
        for i in range(NY):
            y0[i] = hs[i]
        have_k1 = False
        h_ad = hs[HS_H] if hs[HS_H] > 0.0 else 1e-3
        geo = geometry(hs[HS_BS], hs[HS_BT])
        fh0, fhd0, ah0, _, _ = swing_foot_fast(y0, p, geo)
        while True:
            phase = int(hs[HS_PHASE])
            # Most steps: the inner loop of this phase, to the first step that needs more.
            if hs[HS_ARMED] != 0.0:
                fh0, fhd0, ah0, h_ad, have_k1 = _glide(
                    hs, y0, y1, p, geo, phase, k, ta, alpha_lock, delta, ts, method, dt, tol,
                    W, M, hv, h_ad, have_k1, fh0, fhd0, ah0, traj, ntraj)
            # 1. Take a step (the flow).
            t = hs[HS_T]
            status, h, h_ad = _take_step(y0, y1, p, geo, phase, k, ta, t, ts,
                                         hs[HS_T_STRIKE] + p[P_STEP_TIMEOUT], method, dt, tol,
                                         W, M, hv, h_ad, have_k1)
            if status != GO:
                break
            have_k1 = True
            # The support foot's force at the step's start, where W[0] = f(y0) is at hand
            # (RK4's first stage, DOPRI5's first or first-same-as-last stage).
            status = _track_force(hs, y0, W[0], p, geo)
            if status != 0:
                break
            # 2. The first event in it (the guards): which, when, the state there (ye).
            fh1, fhd1, ah1, hip_h1, hip_d1 = swing_foot_fast(y1, p, geo)
            which, tau = -1, 0.0
            if _may_have_event(hs, y0, y1, phase, fh0, fhd0, fh1, fhd1, alpha_lock, delta):
                which, tau = _first_event(hs, y0, y1, h, phase, fh0, fhd0, fh1, fhd1, p, geo,
                                          k, ta, alpha_lock, delta, method, tol, ye, ye2, W,
                                          M, hv)
            # 3. Apply it (the resets).
            if which == G_LOCK:
                status = _lock_knee(hs, ye, t, tau, p, geo, alpha_lock, traj, ntraj)
                if status != 0:
                    break
                for i in range(NY):
                    y0[i] = hs[i]
                fh0, fhd0, ah0, _, _ = swing_foot_fast(y0, p, geo)
                have_k1 = False
                continue
            if which == G_FOOT:
                status = _strike_heel(hs, ye, t, tau, phase, p, geo, k, ta, alpha_lock, delta,
                                      h_ad, out, traj, ntraj, ye2, M, hv)
                break
            # 4. No event: accept the step.
            status = _accept(hs, y0, y1, t, h, phase, fh0, fhd0, ah0, fh1, fhd1, ah1, p, geo,
                             k, ta, W, M, hv, ye2)
            if status != 0:
                break
            fh0, fhd0, ah0 = fh1, fhd1, ah1
            hs[HS_H] = h_ad
            if method == DOPRI5:
                # FSAL: f(y1) is the next step's first stage.
                for i in range(NY):
                    W[0, i] = W[6, i]
            record_row(traj, ntraj, hs)
            # 5. The fall tests.
            status = _fell(hs, hip_h1, hip_d1, p)
            if status != 0:
                break
        # The segment ended: at ts (a push, a torque change or the end), a strike or a fall.
        if status != STATUS_TIME:
            break
        if ts == t_stop and t_stop < tp and t_stop < tb:
            break
        if tp <= tb and tp <= t_stop:
            push(hs, p, push_j[ip], 0.0)
            ip += 1
        if tb <= tp and tb <= t_stop:
            seg += 1
        if ts >= t_stop:
            break
    if status < 0:
        _partial_step(hs, p, out)
    return status, ip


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
        # The kernel's arrays, made once (Walker.step passes them every step).
        object.__setattr__(self, "_arrays", (t, v))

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


_NO_ANKLE_TORQUE = AnkleTorque()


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
    """A walker's hybrid state and the kernel that advances it.

    Parameters: the walker; the initial post-impact state (6 numbers; default: its gait from
    :func:`bentknee_gym.gait.find_gait` is not searched here, give one); method 'rk4' or
    'dopri5'; dt of RK4 [s]; tol of DOPRI5; alpha_support: the bend of the starting support
    knee [deg] (default the params' alpha). Angles at this edge are in degrees, as in
    WalkerParams; the state is in radians.

    ``hs`` (layout HS_*), ``p`` (params.to_array()) and ``out`` (the last step's O_* figures)
    are the arrays the numba kernels take; the environments pass them to their own kernels
    and otherwise use the methods and properties below.
    """

    def __init__(self, params: WalkerParams, state: Sequence[float], *, method: str = "dopri5",
                 dt: float = 1e-3, tol: float = 1e-10, alpha_support: Optional[float] = None):
        check_integrator(method, dt, tol)
        notice_if_cold(walk)  # (every use of the kernels makes a Walker first)
        self.params = params
        self.p = params.to_array()
        self.method = METHODS[method]
        self.dt = float(dt)
        self.tol = float(tol)
        self.hs = np.zeros(HS_N)
        self.out = np.zeros(N_OUT)
        self.mg = params.total_mass * params.gravity
        self._empty_traj = np.zeros((0, TRAJ_COLS))
        self._ntraj = np.zeros(1, dtype=np.int64)
        self._traj_rows = TRAJ_ROWS0
        self._no_pushes = np.zeros(0)
        self._const_t = np.zeros(1)
        self._const_v = np.zeros(1)
        self.reset(state, alpha_support)

    # State -------------------------------------------------------------------------------
    def reset(self, state: Sequence[float], alpha_support: Optional[float] = None) -> None:
        """Start from a post-impact state with the support knee bent at alpha_support [deg]
        (default: the params' alpha)."""
        s = np.asarray(state, dtype=float)
        if s.shape != (6,) or not np.all(np.isfinite(s)):
            raise ValueError(f"state must be 6 finite numbers (theta1, theta2, theta3, dtheta1, "
                             f"dtheta2, dtheta3), got {state!r}")
        alpha = self.params.alpha_rad if alpha_support is None \
            else lock_angle_rad("alpha_support", alpha_support)
        reset_walker(self.hs, self.p, s, alpha)

    def restart(self, state: np.ndarray, alpha: float) -> None:
        """reset() for callers that have checked their input: alpha in radians."""
        reset_walker(self.hs, self.p, state, alpha)

    @property
    def state(self) -> np.ndarray:
        return self.hs[0:6].copy()

    @property
    def time(self) -> float:
        return float(self.hs[HS_T])

    @property
    def step_time(self) -> float:
        """Time since the last heel strike [s]."""
        return float(self.hs[HS_T] - self.hs[HS_T_STRIKE])

    @property
    def phase(self) -> int:
        return int(self.hs[HS_PHASE])

    @property
    def alpha(self) -> float:
        """Bend of the support knee [rad]."""
        return float(self.hs[HS_ALPHA])

    @property
    def hip_position(self) -> float:
        """World position of the hip along the ground [m]."""
        return float(hip_x(self.hs, self.p))

    @property
    def support_contact(self) -> float:
        """World position along the ground of the support foot's contact at the last heel
        strike [m]."""
        return float(self.hs[HS_S0])

    @property
    def ground_height(self) -> float:
        """Height of the support ground (along the normal) [m]."""
        return float(self.hs[HS_OFF_N])

    def pose(self) -> tuple:
        """(q, beta_shank, beta_thigh, frame origin along the ground, its height): what a
        renderer draws."""
        hs = self.hs
        return hs[0:3], hs[HS_BS], hs[HS_BT], hs[HS_OFF_D], hs[HS_OFF_N]

    # Dynamics ----------------------------------------------------------------------------
    def advance(self, t_stop: float, k: float, ankle_torque: float, alpha_lock: float,
                delta: float = 0.0, traj: Optional[np.ndarray] = None) -> int:
        """Walk with a constant ankle torque [N m] until t_stop [s], a heel strike or a fall
        (alpha_lock in radians); returns the kernel's status (see :func:`walk`)."""
        self._const_v[0] = ankle_torque
        return self.walk(k, alpha_lock, self._const_t, self._const_v, delta, t_stop=t_stop,
                         traj=traj)[0]

    def walk(self, k: float, alpha_lock: float, ta_t: np.ndarray, ta_v: np.ndarray,
             delta: float = 0.0, push_t: Optional[np.ndarray] = None,
             push_j: Optional[np.ndarray] = None, t_stop: float = math.inf,
             traj: Optional[np.ndarray] = None) -> tuple[int, int]:
        """The kernel :func:`walk` on this walker, for callers that have checked their input
        (alpha_lock in radians, push times absolute): (status, pushes applied)."""
        self._ntraj[0] = 0
        return walk(self.hs, self.p, k, alpha_lock, ta_t, ta_v, delta,
                    self._no_pushes if push_t is None else push_t,
                    self._no_pushes if push_j is None else push_j, t_stop, self.method,
                    self.dt, self.tol, self._empty_traj if traj is None else traj,
                    self._ntraj, self.out)

    @property
    def rows(self) -> int:
        """Trajectory rows (= integrator steps, about) the last advance/walk produced."""
        return int(self._ntraj[0])

    def push(self, impulse_x: float, impulse_y: float = 0.0) -> None:
        """Apply an impulse [N s] to the hip now (x forward, y up); the support foot holds."""
        push(self.hs, self.p, float(impulse_x), float(impulse_y))

    def step(self, k: Optional[float] = None, alpha_lock: Optional[float] = None,
             ankle: Optional[AnkleTorque] = None, delta: float = 0.0,
             trajectory: bool = False,
             pushes: Sequence[tuple[float, float]] = ()) -> StepResult:
        """Walk to the next heel strike (or fall). k [N m/rad] and alpha_lock [deg, the swing
        knee's lock angle and so the next step's bend] default to the params'; ankle: the
        support leg's ankle-torque profile; delta: height of the ground where the swing foot
        lands [m]; pushes: (time since heel strike [s], horizontal impulse [N s]) pairs
        applied to the hip, in time order."""
        prm = self.params
        k = prm.k if k is None else float(k)
        alpha_lock = prm.alpha_rad if alpha_lock is None \
            else lock_angle_rad("alpha_lock", alpha_lock)
        ta_t, ta_v = (ankle if ankle is not None else _NO_ANKLE_TORQUE)._arrays
        pushes = check_pushes(pushes)
        if pushes:
            pushes.sort(key=lambda tj: tj[0])
            t0 = float(self.hs[HS_T_STRIKE])
            push_t = np.array([t0 + t for t, _ in pushes])
            push_j = np.array([j for _, j in pushes])
        else:
            push_t = push_j = self._no_pushes
        traj = None
        if trajectory:
            start = self.hs.copy()
            while True:
                traj = np.zeros((self._traj_rows, TRAJ_COLS))
                status, _ = self._walk_rows(k, alpha_lock, ta_t, ta_v, delta, push_t, push_j,
                                            traj)
                if self.rows <= traj.shape[0]:
                    break
                # Rows were dropped: redo the step from its start with room for all of them.
                self.hs[:] = start
                self._traj_rows = max(2 * traj.shape[0], self.rows + 64)
            traj = traj[:self.rows].copy()
        else:
            status, _ = self.walk(k, alpha_lock, ta_t, ta_v, delta, push_t, push_j)
        warn_if_stiff(self.rows, self)
        return self._result(status, traj)

    def _walk_rows(self, k, alpha_lock, ta_t, ta_v, delta, push_t, push_j, traj):
        """walk() with the step's post-impact state as the trajectory's first row."""
        self._ntraj[0] = 0
        record_row(traj, self._ntraj, self.hs)
        return walk(self.hs, self.p, k, alpha_lock, ta_t, ta_v, delta, push_t, push_j,
                    math.inf, self.method, self.dt, self.tol, traj, self._ntraj, self.out)

    # Results -----------------------------------------------------------------------------
    def last_step(self, fell: bool = False) -> dict:
        """The figures of the step the last walk() ended, as the environments report them: a
        heel strike's whole step, or (fell) the step so far, with speed 0 (step_metrics).
        Also its hip_position (at its end) and contact_position (where it landed) [m]."""
        o = self.out
        d = step_metrics(float(o[O_STEP_LENGTH]), float(o[O_PERIOD]), float(o[O_E_IN]),
                         float(o[O_W_HIP_ABS]), self.mg, float(o[O_MIN_CLR]), fell)
        w_hip, w_ank = float(o[O_W_HIP_POS]), float(o[O_W_ANK_POS])
        d["hip_work_positive"] = w_hip if math.isfinite(w_hip) else 0.0
        d["ankle_work"] = w_ank if math.isfinite(w_ank) else 0.0
        d["min_normal_force"] = float(o[O_MIN_N])
        d["max_friction_ratio"] = float(o[O_MAX_FR])
        d["hip_position"] = float(o[O_HIP_D])
        d["contact_position"] = float(o[O_CONTACT_D])
        return d

    def _result(self, status: int, traj) -> StepResult:
        if status != STATUS_STRIKE:
            return StepResult(state=self.state, fall=FALL_REASONS.get(status, "numerical"),
                              sim_time=self.time, trajectory=traj)
        o = self.out
        m = step_metrics(o[O_STEP_LENGTH], o[O_PERIOD], o[O_E_IN], o[O_W_HIP_ABS], self.mg,
                         o[O_MIN_CLR])
        locked = self.params.knees == "locked"
        return StepResult(
            state=self.state, fall=None, **m, t_lock=o[O_T_LOCK],
            hip_work=o[O_W_HIP_NET], hip_work_positive=o[O_W_HIP_POS],
            ankle_work=o[O_W_ANK_POS], ankle_work_net=o[O_W_ANK_NET],
            knee_damper_loss=o[O_D_KNEE], knee_lock_loss=o[O_KE_LOCK],
            heel_strike_loss=o[O_KE_STRIKE],
            hip_position=o[O_HIP_D], contact_position=o[O_CONTACT_D],
            min_normal_force=o[O_MIN_N], max_friction_ratio=o[O_MAX_FR],
            strike_impulse_normal=o[O_STRIKE_IN], strike_friction_ratio=o[O_STRIKE_FR],
            lock_impulse_normal=math.nan if locked else o[O_LOCK_IN],
            lock_friction_ratio=math.nan if locked else o[O_LOCK_FR],
            sim_time=self.time, trajectory=traj)
