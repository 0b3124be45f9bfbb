"""The environments' own kernels, one call per env step on top of simulator.walk (the walking
step every caller runs): map the action to controls, account the env step's works, write the
observation. Walking itself (segments of a torque profile, pushes, the hybrid loop) is the
simulator's.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import jit, runtime
from ..dynamics import Y_E_IN, Y_W_ANK_POS, Y_W_HIP_ABS, Y_W_HIP_POS, geometry, swing_foot_fast
from ..simulator import (HS_ALPHA, HS_PHASE, HS_T, HS_T_STRIKE, O_E_IN, O_W_ANK_POS,
                         O_W_HIP_ABS, O_W_HIP_POS, STATUS_STRIKE, hip_x, record_row, walk)

BAD_ACTION = 99
"""Status of interval() for a NaN or infinite action (the env raises ValueError)."""

# Accumulators of interval() over one env step (acc[...]).
ACC_DX, ACC_W_HIP_POS, ACC_W_ANK_POS, ACC_E_IN, ACC_W_HIP_ABS, ACC_K, ACC_TA, ACC_OOB = range(8)
N_ACC = 8


# What walk_step() writes to res[...]: the controls the action mapped to, the pushes applied,
# whether the observation left its bounds. The step's figures are the walker's (Walker.out).
R_K, R_ALPHA_DEG, R_AMP, R_ONSET, R_DUR, R_PUSHES, R_OOB = range(7)
N_RES = 7


@jit
def map_action(act, amap, i):
    """Entry i of the action, clipped to [-1, 1], mapped linearly onto [amap[0, i], amap[1, i]],
    the anchor action amap[2, i] exactly onto amap[3, i] (envs._config.ActionMap, the same
    float64 arithmetic)."""
    a = float(act[i])
    if a == amap[2, i]:
        return amap[3, i]
    a = min(1.0, max(-1.0, a))
    return min(amap[1, i], amap[0, i] + (a + 1.0) * 0.5 * (amap[1, i] - amap[0, i]))


@jit
def walk_step(hs, p, act, amap, delta, push_t, push_j, method, dt, tol, traj, ntraj, out, res,
              ta_t, ta_v, lo, hi, obs):
    """One env step of BentKneeWalker-v0: map the action (k, lock angle [deg], kick torque,
    onset, duration) through amap, walk to the next heel strike or a fall (simulator.walk),
    write the observation. Returns walk()'s status, or BAD_ACTION (nothing done).

    Kick: ankle torque from onset to onset + duration after the heel strike (none if the
    torque or the duration is 0; AnkleTorque.pulse's profile, built in ta_t, ta_v: 3 rows
    of room). push_t, push_j: absolute times [s] and impulses [N s] of pushes, sorted. Rows
    of the trajectory (starting with the post-impact state) go to traj. res receives R_*.
    """
    for i in range(5):
        if not math.isfinite(act[i]):
            return BAD_ACTION
    # (run-time indices: one compiled map_action, not one per entry)
    k = map_action(act, amap, runtime(0))
    alpha_deg = map_action(act, amap, runtime(1))
    amp = map_action(act, amap, runtime(2))
    onset = map_action(act, amap, runtime(3))
    dur = map_action(act, amap, runtime(4))
    res[R_K], res[R_ALPHA_DEG], res[R_AMP], res[R_ONSET], res[R_DUR] = \
        k, alpha_deg, amp, onset, dur
    ta_t[0], ta_v[0] = 0.0, 0.0
    n = 1
    if amp != 0.0 and dur > 0.0:
        if onset == 0.0:
            ta_v[0] = amp
        else:
            ta_t[1], ta_v[1] = onset, amp
            n = 2
        ta_t[n], ta_v[n] = onset + dur, 0.0
        n += 1
    ntraj[0] = 0
    record_row(traj, ntraj, hs)
    status, n_push = walk(hs, p, k, math.radians(alpha_deg), ta_t[:n], ta_v[:n], delta,
                          push_t, push_j, math.inf, method, dt, tol, traj, ntraj, out)
    res[R_PUSHES] = n_push
    res[R_OOB] = 1.0 if write_obs(hs, lo, hi, obs, runtime(False)) else 0.0
    return status


@jit
def interval(hs, p, act, amap, alpha_lock, delta, t_stop, method, dt, tol, traj, ntraj, out,
             acc, fresh, lo, hi, obs):
    """One piece of an env step of BentKneeWalkerContinuous-v0: advance hs to t_stop (or a
    heel strike, or a fall) with the hip gain and ankle torque that the action act (2 values,
    clipped to [-1, 1]) maps to through amap, then write the observation.

    acc accumulates the hip's advance and the actuator works over the call (zeroed first when
    fresh), and holds the controls used and whether the observation left its bounds. Returns
    walk()'s status, or BAD_ACTION (nothing done).
    """
    if not (math.isfinite(act[0]) and math.isfinite(act[1])):
        return BAD_ACTION
    k = map_action(act, amap, runtime(0))
    ta = map_action(act, amap, runtime(1))
    if fresh:
        for i in range(N_ACC):
            acc[i] = 0.0
    acc[ACC_K] = k
    acc[ACC_TA] = ta
    x0 = hip_x(hs, p)
    w_hip0, w_ank0 = hs[Y_W_HIP_POS], hs[Y_W_ANK_POS]
    e_in0, w_abs0 = hs[Y_E_IN], hs[Y_W_HIP_ABS]
    ntraj[0] = 0
    # The constant torque as a one-piece profile (made here: cheaper than passing arrays in).
    ta_t = np.zeros(1)
    ta_v = np.full(1, ta)
    no_push = ta_t[:0]
    status, _ = walk(hs, p, k, alpha_lock, ta_t, ta_v, delta, no_push, no_push, t_stop,
                     method, dt, tol, traj, ntraj, out)
    if status == STATUS_STRIKE:
        # The step's integrals were reset by the strike; its totals are in out.
        acc[ACC_W_HIP_POS] += out[O_W_HIP_POS] - w_hip0
        acc[ACC_W_ANK_POS] += out[O_W_ANK_POS] - w_ank0
        acc[ACC_E_IN] += out[O_E_IN] - e_in0
        acc[ACC_W_HIP_ABS] += out[O_W_HIP_ABS] - w_abs0
    else:
        acc[ACC_W_HIP_POS] += hs[Y_W_HIP_POS] - w_hip0
        acc[ACC_W_ANK_POS] += hs[Y_W_ANK_POS] - w_ank0
        acc[ACC_E_IN] += hs[Y_E_IN] - e_in0
        acc[ACC_W_HIP_ABS] += hs[Y_W_HIP_ABS] - w_abs0
    acc[ACC_DX] += hip_x(hs, p) - x0
    acc[ACC_OOB] = 1.0 if write_obs(hs, lo, hi, obs, runtime(True)) else 0.0
    return status


@jit
def write_obs(hs, lo, hi, obs, continuous):
    """Fill obs (float32) from hs, clipped to [lo, hi]; returns True if a value was outside
    (or not finite), in which case the previous obs is kept for that value.

    Layout: theta1..3, their rates, then (continuous) phase and time since heel strike, then
    the support bend alpha [rad].
    """
    n = obs.shape[0]
    bad = False
    for i in range(n):
        if i < 6:
            v = hs[i]
        elif not continuous or i == n - 1:
            v = hs[HS_ALPHA]
        elif i == 6:
            v = hs[HS_PHASE]
        else:
            v = hs[HS_T] - hs[HS_T_STRIKE]
        if not math.isfinite(v):
            bad = True
            continue
        if v < lo[i]:
            v = lo[i]
            bad = True
        elif v > hi[i]:
            v = hi[i]
            bad = True
        obs[i] = v
    return bad


@jit
def repose(p, theta1, bs, bt, bs_w, bt_w, c0):
    """Chord angle c of the swing leg (knee flexion with offsets bs_w, bt_w) that puts its foot
    on the ground behind the support leg at theta1, by Newton from c0; NaN if it fails."""
    y = np.zeros(6)
    geo = geometry(bs, bt)
    y[0] = theta1
    c = c0
    for _ in range(30):
        y[1], y[2] = c + bt_w, c - bs_w
        f, _, _, _, _ = swing_foot_fast(y, p, geo)
        if abs(f) < 1e-14:
            return c
        eps = 1e-7
        y[1], y[2] = c + eps + bt_w, c + eps - bs_w
        f1, _, _, _, _ = swing_foot_fast(y, p, geo)
        d = (f1 - f) / eps
        if d == 0.0 or not math.isfinite(d):
            return math.nan
        c -= f / d
    y[1], y[2] = c + bt_w, c - bs_w
    f, _, _, _, _ = swing_foot_fast(y, p, geo)
    return c if abs(f) < 1e-12 else math.nan
