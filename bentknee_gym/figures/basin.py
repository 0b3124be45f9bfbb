"""Beyond the paper: the basin of attraction of the default gait, and its sweep task
(:func:`basin_point`, whose cache key hashes this file: keep what decides its record here)."""

from __future__ import annotations

import math
from typing import Optional

import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap, Normalize
from matplotlib.lines import Line2D

from ..params import WalkerParams
from ..solver import GAIT
from ..sweep import Sweeper, params_dict
from ._common import (BASE, FULL, QUICK, PathLike, _edges, _new_figure, _out, _save, _Session,
                      _write_csv)

BASIN_RANGE = {"dtheta1": 0.15, "dtheta3": 2.5}  # half-widths of the slice [rad/s]
BASIN_TOL = 1e-4
OUTCOMES = ("returned", "walking", "scuff", "strike_behind", "other fall")
OUTCOME_COLORS = ("#2ca02c", "#ffdd57", "#d62728", "#9467bd", "#7f7f7f")


def basin_point(point: dict, parent: Optional[dict]) -> dict:
    """Walk from point["state"] for point["n_steps"] steps; did the walker return to the gait?

    The record: outcome ("returned": within BASIN_TOL of the gait at the end; "walking": no
    fall but elsewhere, e.g. another attractor; else the fall's name), steps walked, the first
    step after which it stayed within BASIN_TOL, and the final distance from the gait."""
    from ..simulator import Walker
    prm = WalkerParams(**point["params"])
    gait = np.asarray(point["gait_state"], float)
    w = Walker(prm, point["state"], method=GAIT.method, dt=GAIT.dt)
    n = int(point["n_steps"])
    entered = None
    for i in range(n):
        r = w.step()
        if r.fall is not None:
            return {"outcome": r.fall, "steps": i, "returned_after": None, "distance": None}
        dist = float(np.max(np.abs(w.state - gait)))
        if dist < point["tol"]:
            entered = i + 1 if entered is None else entered
        else:
            entered = None
    return {"outcome": "returned" if entered is not None else "walking", "steps": n,
            "returned_after": entered, "distance": dist}


def fig_basin(out_dir: PathLike, *, quick: bool = False,
              sweeper: Optional[Sweeper] = None) -> dict:
    """Basin of attraction of the default gait (alpha = 10 deg, k = 8) in the slice of
    post-impact states that changes the support-leg rate dtheta1 and the swing-shank rate
    dtheta3 (posture and dtheta2 at the gait's)."""
    out = _out(out_dir)
    res = QUICK if quick else FULL
    with _Session(out, sweeper) as sw:
        g = sw.gaits([BASE], desc="basin gait")[0]
        if not g["found"]:
            raise RuntimeError("the default walker has no gait; cannot draw its basin")
        gait = np.asarray(g["state"], float)
        d1 = np.linspace(-BASIN_RANGE["dtheta1"], BASIN_RANGE["dtheta1"], res.basin_n)
        d3 = np.linspace(-BASIN_RANGE["dtheta3"], BASIN_RANGE["dtheta3"], res.basin_n)
        points, extra = [], []
        for a in d1:
            for b in d3:
                s = gait.copy()
                s[3] += a
                s[5] += b
                points.append({"params": params_dict(BASE), "state": [float(v) for v in s],
                               "gait_state": [float(v) for v in gait],
                               "n_steps": res.basin_steps, "tol": BASIN_TOL})
                extra.append({"d_dtheta1": float(a), "d_dtheta3": float(b)})
        recs = sw.run(basin_point, points, desc="basin")
    n = res.basin_n
    outcome = np.array([r["outcome"] for r in recs]).reshape(n, n)
    code = np.full((n, n), OUTCOMES.index("other fall"))
    for i, name in enumerate(OUTCOMES[:-1]):
        code[outcome == name] = i
    after = np.array([math.nan if r["returned_after"] is None else r["returned_after"]
                      for r in recs], float).reshape(n, n)
    steps = np.array([r["steps"] for r in recs], float).reshape(n, n)
    fig = _new_figure(14, 5.2)
    axes = fig.subplots(1, 2)
    e1, e3 = _edges(d3), _edges(d1)
    axes[0].pcolormesh(e1, e3, code, cmap=ListedColormap(OUTCOME_COLORS),
                       norm=BoundaryNorm(np.arange(len(OUTCOMES) + 1) - 0.5, len(OUTCOMES)))
    axes[0].legend(handles=[Line2D([], [], marker="s", ls="none", color=c, ms=8, label=o)
                            for o, c in zip(OUTCOMES, OUTCOME_COLORS)], fontsize=7,
                   loc="upper right")
    axes[0].set_title(f"outcome after {res.basin_steps} steps", fontsize=10)
    fell = ~np.isin(outcome, ("returned", "walking"))
    m = axes[1].pcolormesh(e1, e3, np.ma.masked_where(~fell, steps), cmap="Reds_r",
                           norm=Normalize(0, res.basin_steps))
    fig.colorbar(m, ax=axes[1], label="steps walked before the fall")
    m = axes[1].pcolormesh(e1, e3, np.ma.masked_invalid(after), cmap="Greens_r",
                           norm=Normalize(1, res.basin_steps))
    fig.colorbar(m, ax=axes[1], label="steps until within 1e-4 rad(/s) of the gait")
    axes[1].set_title("how soon it returns (green) or falls (red)", fontsize=10)
    for ax in axes:
        ax.plot([0.0], [0.0], marker="+", color="k", ms=12, mew=2)
        ax.set_xlabel("change of the swing-shank rate dtheta3 after heel strike [rad/s]")
        ax.set_ylabel("change of the support-leg rate dtheta1 [rad/s]")
    fig.suptitle(f"Beyond the paper: basin of attraction of the gait at alpha = 10 deg, k = 8 "
                 f"(+: the gait, |lambda|max = {g['floquet_max']:.2f})")
    png = _save(fig, out / "basin.png")
    rows = [{**e, **r, **{f"state{i}": v for i, v in enumerate(p["state"])}}
            for e, r, p in zip(extra, recs, points)]
    csv_path = _write_csv(out / "basin.csv", rows,
                          ("d_dtheta1", "d_dtheta3", "outcome", "steps", "returned_after",
                           "distance") + tuple(f"state{i}" for i in range(6)))
    return {"png": png, "csv": csv_path}
