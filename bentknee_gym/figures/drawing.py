"""The walker drawn on axes: its landmarks at frames of a few steps, the legs and the feet."""

from __future__ import annotations

import math

import numpy as np

from ..params import WalkerParams
from ..solver import GAIT

def _walk_frames(params: WalkerParams, state, n_steps: int = 4, dt_frame: float = 0.06):
    """World coordinates of the walker's landmarks at frames every dt_frame seconds of n_steps
    steps from state: a list of (step index, t, points[N_POINTS x 2], shank angles)."""
    from ..dynamics import N_POINTS, points
    from ..simulator import Walker
    p = params.to_array()
    sl = params.slope_rad
    d = np.array([math.cos(sl), -math.sin(sl)])
    n = np.array([math.sin(sl), math.cos(sl)])
    w = Walker(params, state, method=GAIT.method, dt=GAIT.dt)
    frames, steps = [], []
    buf = np.empty((N_POINTS, 2))
    for j in range(n_steps):
        r = w.step(trajectory=True)
        if r.fall is not None:
            break
        steps.append(r)
        traj = r.trajectory
        # The last row is the next step's post-impact state; it is drawn as that step's first.
        rows = traj[:-1]
        t0 = rows[0, 0]
        next_t = t0
        for row in rows:
            if row[0] + 1e-9 < next_t:
                continue
            next_t += dt_frame
            points(row[1:4], p, row[8], row[9], buf)
            world = buf + row[10] * d + row[11] * n
            frames.append((j, row[0], world.copy(), row[1] + row[8], row[3]))
    return frames, steps


def _draw_foot(ax, centre, direction_angle, R, color) -> None:
    # Arc of the foot around the shank's downward axis, about 0.12 m of it either side.
    half = min(math.radians(50.0), 0.12 / R)
    a = np.linspace(direction_angle - half, direction_angle + half, 20)
    ax.plot(centre[0] + R * np.sin(a), centre[1] - R * np.cos(a), color=color, lw=0.8)


def _draw_frames(ax, params: WalkerParams, frames) -> None:
    from ..dynamics import (PT_CONTACT, PT_HIP, PT_SUP_ARC, PT_SUP_KNEE, PT_SUP_TIP, PT_SW_ARC,
                            PT_SW_KNEE, PT_SW_TIP)
    colors = ("#1f77b4", "#d62728")  # the two physical legs; support and swing alternate
    R = params.foot_radius
    for j, _, P, psi_s, th3 in frames:
        sup, sw = colors[j % 2], colors[(j + 1) % 2]
        ax.plot(*P[[PT_SUP_TIP, PT_SUP_KNEE, PT_HIP]].T, color=sup, lw=1.0, alpha=0.75)
        ax.plot(*P[[PT_HIP, PT_SW_KNEE, PT_SW_TIP]].T, color=sw, lw=1.0, alpha=0.75)
        ax.plot(*P[PT_HIP], "o", color="k", ms=2.5)
        if R > 0:
            # The support shank points down along -(sin psi, cos psi) from its arc centre.
            _draw_foot(ax, P[PT_SUP_ARC], -psi_s, R, sup)
            _draw_foot(ax, P[PT_SW_ARC], th3, R, sw)
        ax.plot(*P[PT_CONTACT], ".", color="k", ms=2)


_PT_NAMES = ("contact", "sup_knee", "hip", "sw_knee", "sw_tip", "sup_tip", "sw_arc", "sw_low",
             "sup_arc")
