"""Beyond the paper: the (alpha, k) map of where the walker walks, how fast and how stably."""

from __future__ import annotations

import math
from typing import Optional

import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap, Normalize
from matplotlib.lines import Line2D

from ..sweep import Sweeper, comb_parents, gait_class, nearest
from ._common import (BASE, CLASS_COLORS, FULL, GAIT_COLUMNS, PAPER, PARAM_COLUMNS, QUICK, STAR,
                      PathLike, _edges, _gait_rows, _new_figure, _out, _save, _Session, _speed,
                      _val, _write_csv)


def fig_map(out_dir: PathLike, *, quick: bool = False, sweeper: Optional[Sweeper] = None) -> dict:
    """The (alpha, k) plane: where a stable gait exists, its speed, and the largest Floquet
    multiplier of the period-1 gait."""
    out = _out(out_dir)
    res = QUICK if quick else FULL
    alphas, ks = list(res.map_alpha), list(res.map_k)
    params = [BASE.replace(alpha=a, k=k) for a in alphas for k in ks]
    parents = comb_parents((len(alphas), len(ks)), (nearest(alphas, 10.0), nearest(ks, 8.0)))
    with _Session(out, sweeper) as sw:
        recs = sw.gaits(params, parents, desc="map alpha-k")
    shape = (len(alphas), len(ks))
    cls = np.array([gait_class(r) for r in recs]).reshape(shape)
    code = np.vectorize({"none": 0, "unstable": 1, "period2": 2, "stable": 3}.get)(cls)
    speed = np.array([_speed(r) for r in recs]).reshape(shape)
    fmax = np.array([_val(r, "floquet_max") if r.get("found") else math.nan
                     for r in recs]).reshape(shape)
    ea, ek = _edges(alphas), _edges(ks)
    fig = _new_figure(15, 4.8)
    axes = fig.subplots(1, 3)
    cmap = ListedColormap([CLASS_COLORS[c] for c in ("none", "unstable", "period2", "stable")])
    axes[0].pcolormesh(ea, ek, code.T, cmap=cmap, norm=BoundaryNorm([-0.5, 0.5, 1.5, 2.5, 3.5], 4))
    axes[0].legend(handles=[Line2D([], [], marker="s", ls="none", color=CLASS_COLORS[c], ms=8,
                                   label=lab) for c, lab in
                            (("stable", "stable period-1"), ("period2", "stable period-2"),
                             ("unstable", "unstable only"), ("none", "no gait"))]
                   + [Line2D([], [], **STAR, label="paper")], fontsize=7, loc="lower right")
    axes[0].set_title("where the walker walks", fontsize=10)
    m = axes[1].pcolormesh(ea, ek, np.ma.masked_invalid(speed).T, cmap="viridis")
    fig.colorbar(m, ax=axes[1], label="speed of the stable gait [m/s]")
    axes[1].set_title("speed (period-1 or period-2 attractor)", fontsize=10)
    logf = np.log10(fmax)
    finite = logf[np.isfinite(logf)]
    # Diverging at |lambda| = 1: blue is stable, red unstable.
    span = max(0.05, float(np.max(np.abs(finite)))) if finite.size else 1.0
    m = axes[2].pcolormesh(ea, ek, np.ma.masked_invalid(logf).T, cmap="coolwarm",
                           norm=Normalize(-span, span))
    fig.colorbar(m, ax=axes[2], label="log10 of the largest |Floquet multiplier| (period-1)")
    axes[2].set_title("stability of the period-1 gait", fontsize=10)
    for ax in axes:
        ax.set_xlabel("bend angle alpha [deg]")
        ax.set_ylabel("feedback gain k [N m/rad]")
        ax.plot([0.0], [PAPER["straight_leg_k"]], **STAR)
        ax.plot([12.0], [PAPER["alpha12_k"]], **STAR)
        ax.axvline(PAPER["alpha_limit"], color="k", ls="--", lw=0.8)
        ax.set_xlim(ea[0], ea[-1])
        ax.set_ylim(min(ek[0], PAPER["straight_leg_k"] - 0.5), ek[-1])
    axes[0].annotate("paper: straight leg\nwalks at k = 4.6", (0.0, PAPER["straight_leg_k"]),
                     xytext=(6, -14), textcoords="offset points", fontsize=7)
    axes[0].annotate("paper: alpha = 12 deg\nneeds k ~ 7", (12.0, PAPER["alpha12_k"]),
                     xytext=(-20, -22), textcoords="offset points", fontsize=7)
    axes[0].annotate("paper: walks for\nalpha < 17 deg", (PAPER["alpha_limit"], 1),
                     xycoords=("data", "axes fraction"), xytext=(3, -22),
                     textcoords="offset points", fontsize=7)
    fig.suptitle("Beyond the paper: the (alpha, k) plane, gamma3 = 0.15, point feet")
    png = _save(fig, out / "map_alpha_k.png")
    csv_path = _write_csv(out / "map_alpha_k.csv", _gait_rows(params, recs),
                          GAIT_COLUMNS + PARAM_COLUMNS)
    return {"png": png, "csv": csv_path}
