"""Guards (witness functions) of the hybrid cycle, their location inside a step, and falls.

A guard is a smooth function of the configuration whose downward zero crossing is an event:
    knee lock    (theta2 - theta3) - alpha_lock    in the swing phase
    foot contact  height of the swing foot's lowest point above the ground - delta
(delta: height of the ground where the swing foot lands, nonzero on uneven ground).
"""

from __future__ import annotations

from ._jit import jit, jit_splice

from .dynamics import swing_foot_fast
from .integrate import step_to

G_LOCK, G_FOOT = 0, 1

# Fall reasons, a fixed list. The codes are what the kernel returns (negative), the names are
# what users see in StepResult.fall and in the environments' info["fall"].
FALL_SCUFF = -1          # swing foot touched the ground before the swing knee locked, or sank
#                          into it instead of lifting off (simulator.SINK_DEPTH)
FALL_STRIKE_BEHIND = -2  # swing foot touched the ground behind, or within 1% of leg length
#                          ahead of, the support foot (simulator.MIN_STEP)
FALL_HIP_LOW = -3        # hip below hip_min_height * leg length
FALL_BACKWARD = -4       # hip moved back more than backward_limit * leg length
FALL_TIMEOUT = -5        # no heel strike within step_timeout
FALL_NUMERICAL = -6      # the integrator produced a non-finite state
FALL_LIFT_OFF = -7       # contact='unilateral': the ground would have to pull the support foot
#                          down (normal force, or an impact's normal impulse, below 0)
FALL_SLIP = -8           # contact='unilateral': the support foot needs more friction than
#                          WalkerParams.friction (|tangential| > friction * normal)
FALL_REASONS = {
    FALL_SCUFF: "scuff",
    FALL_STRIKE_BEHIND: "strike_behind",
    FALL_HIP_LOW: "hip_low",
    FALL_BACKWARD: "backward",
    FALL_TIMEOUT: "timeout",
    FALL_NUMERICAL: "numerical",
    FALL_LIFT_OFF: "lift_off",
    FALL_SLIP: "slip",
}
FALL_NAMES = tuple(FALL_REASONS.values())

ARM_HEIGHT = 1e-7
"""The swing foot counts as lifted off once it is this high [m]; contact before is ignored."""
EVENT_TOL = 1e-13
"""Events are located to this residual of the guard, or this bracket in time [s]."""


@jit_splice
def guard(gid, y, p, geo, alpha_lock, delta):
    if gid == G_LOCK:
        return (y[1] - y[2]) - alpha_lock
    fh, _, _, _, _ = swing_foot_fast(y, p, geo)
    return fh - delta


@jit
def locate(gid, method, y0, h, g0, g1, p, geo, phase, k, ta, alpha_lock, delta, out, W, M,
           hv, tol):
    """Length tau in [0, h] of the step from y0 at which guard gid crosses zero downwards
    (g0 >= 0 >= g1), by the Illinois variant of regula falsi on re-stepped states. out holds
    the state at tau."""
    a, fa, b, fb = 0.0, g0, h, g1
    last = 0
    c = b
    for _ in range(100):
        if fa == fb:
            c = 0.5 * (a + b)
        else:
            c = (a * fb - b * fa) / (fb - fa)
            if c <= a or c >= b:
                c = 0.5 * (a + b)
        step_to(method, y0, c, p, geo, phase, k, ta, out, W, M, hv, tol)
        fc = guard(gid, out, p, geo, alpha_lock, delta)
        if abs(fc) < EVENT_TOL or b - a < EVENT_TOL:
            return c
        if fc > 0.0:
            a, fa = c, fc
            if last == 1:
                fb *= 0.5
            last = 1
        else:
            b, fb = c, fc
            if last == -1:
                fa *= 0.5
            last = -1
    return c
