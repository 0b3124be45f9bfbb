"""Step metrics recomputed from a dense trajectory, independently of the simulator's bookkeeping.

The simulator integrates its works and powers as extra ODE states and derives step length,
speed and the paper's eq. 6 and eq. 7 from them (metrics.step_metrics). Here the
same quantities are rebuilt from the trajectory rows alone (t, q, qd, phase, beta_shank,
beta_thigh, off_d, off_n): positions of the landmark points by dynamics.points (itself proven
against the sympy derivation in test_dynamics.py), link angles measured on those points with
atan2, their rates by finite differences in time, torques from their definitions (T2 = -k theta3,
T3 = -gamma3 (dtheta3 - dtheta2)), and integrals by the trapezoidal rule. Kinetic and potential
energy come from the centres of mass and the links' angular rates, not from the mass matrix.

Nothing here calls the kernel's work integrals, the mass matrix or the metric formulas of
simulator.py / gait.py; a wrong definition there disagrees with these numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bentknee_gym import dynamics as dyn
from bentknee_gym.params import WalkerParams


def walker_mass(prm: WalkerParams) -> float:
    """m of eq. 7, from the bodies: two thighs, two shanks and the hip mass [kg]."""
    return 2 * prm.thigh_mass + 2 * prm.shank_mass + prm.hip_mass


def world_points(row: np.ndarray, prm: WalkerParams, q=None) -> np.ndarray:
    """Landmark points (dynamics.PT_* rows) of a trajectory row in world coordinates [m]: the
    step frame's origin lies off_d along the ground and off_n along its normal."""
    s = prm.slope_rad
    out = np.empty((dyn.N_POINTS, 2))
    dyn.points(np.asarray(row[1:4] if q is None else q, float), prm.to_array(), row[8], row[9],
               out)
    d = np.array([math.cos(s), -math.sin(s)])
    n = np.array([math.sin(s), math.cos(s)])
    return out + row[10] * d + row[11] * n


def _up_angle(v):
    """Angle of vector(s) v from the upward vertical, positive towards +x (clockwise)."""
    return np.arctan2(v[..., 0], v[..., 1])


def _down_angle(v):
    """Angle of vector(s) v from the downward vertical, positive towards +x (anticlockwise)."""
    return np.arctan2(v[..., 0], -v[..., 1])


def link_angles(P: np.ndarray) -> dict:
    """Absolute link angles measured on world points P (..., N_POINTS, 2) [rad]."""
    H, K1, K2 = P[..., dyn.PT_HIP, :], P[..., dyn.PT_SUP_KNEE, :], P[..., dyn.PT_SW_KNEE, :]
    return {
        "sup_shank": _up_angle(K1 - P[..., dyn.PT_SUP_TIP, :]),   # clockwise-positive
        "sup_thigh": _up_angle(H - K1),                           # clockwise-positive
        "sw_thigh": _down_angle(K2 - H),                          # anticlockwise-positive
        "sw_shank": _down_angle(P[..., dyn.PT_SW_TIP, :] - K2),   # anticlockwise-positive
    }


def coms(P: np.ndarray, prm: WalkerParams) -> list:
    """(mass, inertia, centre of mass, link key) of every body, from the points P."""
    H, K1, K2 = P[dyn.PT_HIP], P[dyn.PT_SUP_KNEE], P[dyn.PT_SW_KNEE]
    lt, ls, at, as_ = prm.thigh_length, prm.shank_length, prm.thigh_com, prm.shank_com
    return [
        (prm.hip_mass, 0.0, H, None),
        (prm.thigh_mass, prm.thigh_inertia, H + at / lt * (K1 - H), "sup_thigh"),
        (prm.shank_mass, prm.shank_inertia, K1 + as_ / ls * (P[dyn.PT_SUP_TIP] - K1),
         "sup_shank"),
        (prm.thigh_mass, prm.thigh_inertia, H + at / lt * (K2 - H), "sw_thigh"),
        (prm.shank_mass, prm.shank_inertia, K2 + as_ / ls * (P[dyn.PT_SW_TIP] - K2),
         "sw_shank"),
    ]


def energies(row: np.ndarray, prm: WalkerParams, eps: float = 1e-6) -> tuple[float, float]:
    """(kinetic, potential) energy of a row [J]: velocities of the centres of mass and link
    rates by central differences of the positions along q + e qd (the support contact rolling,
    the frame fixed)."""
    q, qd = row[1:4], row[4:7]
    Pp, Pm, P0 = (world_points(row, prm, q + eps * qd), world_points(row, prm, q - eps * qd),
                  world_points(row, prm))
    ap, am = link_angles(Pp), link_angles(Pm)
    K = V = 0.0
    for (m, inertia, cp, key), (_, _, cm, _), (_, _, c0, _) in zip(
            coms(Pp, prm), coms(Pm, prm), coms(P0, prm)):
        v = (cp - cm) / (2 * eps)
        K += 0.5 * m * float(v @ v)
        if key is not None:
            w = (ap[key] - am[key]) / (2 * eps)
            K += 0.5 * inertia * w * w
        V += m * prm.gravity * c0[1]
    return K, V


@dataclass
class DenseStep:
    step_length: float
    period: float
    speed: float
    input_power: float        # eq. 6
    mechanical_power: float   # (1/T) integral |T2 * relative hip rate|
    specific_cost: float      # eq. 7
    hip_work: float           # net
    hip_work_positive: float
    ankle_work: float         # positive
    ankle_work_net: float
    knee_damper_loss: float
    hip_advance: float        # world x of the hip, pre-impact row minus first row [m]
    contact_start: np.ndarray  # world position of the support contact at the first row
    contact_end: np.ndarray    # world position of the swing foot's lowest point at the strike
    t_lock: float
    min_clearance: float      # see _clearance


def _clearance(rows, P, prm) -> float:
    """MODEL.md's minimum foot clearance during the swing, after lift-off: the lowest of the
    swing foot's local minima of height while its knee swings free, and of its height as it
    passes the support foot (linear between rows) [m]. Heights above the support ground."""
    s = prm.slope_rad
    n = np.array([math.sin(s), math.cos(s)])
    d = np.array([math.cos(s), -math.sin(s)])
    h = P[:, dyn.PT_SW_LOW] @ n - rows[0, 11]
    ahead = (P[:, dyn.PT_SW_ARC] - P[:, dyn.PT_SUP_ARC]) @ d
    lift = int(np.argmax(h > 1e-7))
    swing = rows[:, 7] == dyn.SWING
    cands = [h[i] for i in range(lift + 1, len(h) - 1)
             if swing[i] and h[i] <= h[i - 1] and h[i] <= h[i + 1]]
    i = int(np.argmax(ahead > 0.0))
    if ahead[i] > 0.0 and i > lift:
        w = ahead[i - 1] / (ahead[i - 1] - ahead[i])
        cands.append(h[i - 1] + w * (h[i] - h[i - 1]))
    return min(cands) if cands else math.nan


def _trapz(f, t):
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)))


def dense_step(traj: np.ndarray, prm: WalkerParams, k: float, ankle=lambda t: 0.0) -> DenseStep:
    """Metrics of one step from Walker.step(trajectory=True).trajectory (its rows up to the
    pre-impact row; the last row is the next step's post-impact state). k: the hip gain used
    [N m/rad]; ankle(t_since_strike): the ankle torque applied [N m] (piecewise constant).

    Requires a fine fixed-step trajectory (RK4 with dt ~ 1e-4 s): the rates are finite
    differences of positions and the integrals trapezoidal.
    """
    rows = traj[:-1]
    # A segment boundary or an event can leave a row a rounding error after the previous one;
    # such a pair would ruin a finite difference. Keep the later row (it carries the event).
    t_all = rows[:, 0]
    keep = np.ones(len(rows), dtype=bool)
    for i in range(len(rows) - 2, 0, -1):
        if t_all[i + 1] - t_all[i] < 1e-9:
            keep[i] = False
    rows = rows[keep]
    t = rows[:, 0]
    P = np.array([world_points(r, prm) for r in rows])
    ang = {key: np.unwrap(v) for key, v in link_angles(P).items()}
    locked = rows[:, 7] == dyn.LOCKED
    i_lock = int(np.argmax(locked)) if locked.any() else len(rows) - 1
    # Positions are continuous at the knee lock, rates are not: the swing phase's rates are
    # differenced on its rows plus the lock row's positions, the locked phase's on its own.
    runs = [(0, i_lock + 1, True), (i_lock, len(rows), False)] if not locked[0] \
        else [(0, len(rows), False)]
    t0 = t[0]
    e_in = e_mech = w_hip = w_hip_pos = w_ank = w_ank_pos = d_knee = 0.0
    for a, b, swing in runs:
        if b - a < 3:
            continue
        tt = t[a:b]
        rate = {key: np.gradient(v[a:b], tt, edge_order=2) for key, v in ang.items()}
        hip_on = swing or prm.hip_torque_after_lock
        T2 = -k * ang["sw_shank"][a:b] if hip_on else np.zeros(b - a)
        # Relative rotation rate of the two thighs, both anticlockwise: the swing thigh's
        # angle is anticlockwise-positive, the support thigh's clockwise-positive.
        rel = rate["sw_thigh"] + rate["sup_thigh"]
        e_in += _trapz(np.abs(rate["sw_thigh"] * T2), tt)
        e_mech += _trapz(np.abs(T2 * rel), tt)
        w_hip += _trapz(T2 * rel, tt)
        w_hip_pos += _trapz(np.maximum(T2 * rel, 0.0), tt)
        ta = np.array([ankle(x - t0) for x in 0.5 * (tt[1:] + tt[:-1])])
        # The ankle torque is piecewise constant: integrate it per interval, at its midpoint.
        pw = ta * 0.5 * (rate["sup_shank"][1:] + rate["sup_shank"][:-1])
        w_ank += float(np.sum(pw * np.diff(tt)))
        w_ank_pos += float(np.sum(np.maximum(pw, 0.0) * np.diff(tt)))
        if swing:
            dk = rate["sw_shank"] - rate["sw_thigh"]
            d_knee += _trapz(prm.gamma3 * dk * dk, tt)
    T = t[-1] - t[0]
    c_start = P[0, dyn.PT_CONTACT]
    c_end = P[-1, dyn.PT_SW_LOW]
    d = np.array([math.cos(prm.slope_rad), -math.sin(prm.slope_rad)])
    L = float((c_end - c_start) @ d)
    V = L / T
    Pin = e_in / T
    return DenseStep(
        step_length=L, period=T, speed=V, input_power=Pin, mechanical_power=e_mech / T,
        specific_cost=Pin / (walker_mass(prm) * prm.gravity * V), hip_work=w_hip,
        hip_work_positive=w_hip_pos, ankle_work=w_ank_pos, ankle_work_net=w_ank,
        knee_damper_loss=d_knee, hip_advance=float((P[-1, dyn.PT_HIP] - P[0, dyn.PT_HIP]) @ d),
        contact_start=c_start, contact_end=c_end,
        t_lock=float(t[i_lock] - t0) if locked.any() else math.nan,
        min_clearance=_clearance(rows, P, prm))
