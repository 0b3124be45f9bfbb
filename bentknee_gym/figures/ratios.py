"""Fig. 6 and 7: the mass and length ratios, on (ratio, k) grids judged walkable by two criteria
(a stable gait exists; a forward walk from the standard start does not fall)."""

from __future__ import annotations

import math
from typing import Callable, Optional, Sequence

import numpy as np
from matplotlib.colors import Normalize
from matplotlib.lines import Line2D

from ..params import WalkerParams
from ..sweep import WALK_SECONDS, Sweeper, comb_parents, gait_class, nearest
from ._common import (BASE, FULL, GAIT_COLUMNS, PAPER_FIG6, PARAM_COLUMNS, QUICK, PathLike,
                      _gait_rows, _legend_handles, _new_figure, _out, _plot_gait_curve, _save,
                      _Session, _speed, _write_csv)


def mass_share_params(r: float, base: WalkerParams = BASE) -> WalkerParams:
    """Shank share r of the 4 kg leg; centres of mass in the middle, rod-scaled inertia."""
    mt, ms = 4.0 * (1.0 - r), 4.0 * r
    return base.replace(thigh_mass=mt, shank_mass=ms, thigh_inertia=0.027 * mt / 2.0,
                        shank_inertia=0.027 * ms / 2.0)


def length_share_params(r: float, base: WalkerParams = BASE) -> WalkerParams:
    """Shank share r of the 0.8 m leg; centres of mass in the middle, rod-scaled inertia."""
    lt, ls = 0.8 * (1.0 - r), 0.8 * r
    return base.replace(thigh_length=lt, shank_length=ls, thigh_com=lt / 2.0,
                        shank_com=ls / 2.0, thigh_inertia=0.027 * (lt / 0.4) ** 2,
                        shank_inertia=0.027 * (ls / 0.4) ** 2)


RATIOS: dict[str, tuple[str, Callable[[float, WalkerParams], WalkerParams]]] = {
    "mass": ("shank mass / leg mass (4 kg)", mass_share_params),
    "length": ("shank length / leg length (0.8 m)", length_share_params),
}


WALK_COLUMNS = ("walks", "fall", "t_walked", "steps", "speed", "step_length", "period",
                "input_power", "specific_cost", "step_length_spread")
"""Columns of a forward walk (sweep.walk_point) in the CSVs, prefixed walk_."""
WALK_T1_COLUMNS = ("walks", "fall", "t_walked")
"""Columns of the walk from the Table-1 walker's gait instead, prefixed walk_table1_."""


def _ratio_grid(sw: Sweeper, kind: str, ratios: Sequence[float], ks: Sequence[float],
                desc: str):
    """Gaits on the (ratio, k) grid at alpha = 15, a comb rooted at (0.5, k = 8), and the
    forward walk of every point from the standard start (walkability as the paper may have
    judged it: WALK_SECONDS without a fall); the walk's record is in each extra row, walk_*."""
    make = RATIOS[kind][1]
    base = BASE.replace(alpha=15.0)
    params = [make(r, base.replace(k=k)) for r in ratios for k in ks]
    parents = comb_parents((len(ratios), len(ks)), (nearest(ratios, 0.5), nearest(ks, 8.0)))
    recs = sw.gaits(params, parents, desc=desc)
    walks = sw.walks(params, WALK_SECONDS, start=ratio_start(sw), desc=f"{desc} walks")
    # The same from the Table-1 walker's gait (gait.initial_guess): how much the start decides.
    walks_t1 = sw.walks(params, WALK_SECONDS, start=None, desc=f"{desc} walks (Table-1 start)")
    extra = [{"ratio": r, "ratio_kind": kind} for r in ratios for _ in ks]
    for e, w, w1 in zip(extra, walks, walks_t1):
        e.update({f"walk_{c}": w.get(c) for c in WALK_COLUMNS})
        e.update({f"walk_table1_{c}": w1.get(c) for c in WALK_T1_COLUMNS})
    return params, recs, extra


RATIO_REFERENCE = BASE.replace(alpha=15.0)
"""The walker of Fig. 6 and 7 with the equal split, k = 8: its gait is their standard start."""


def ratio_start(sw: Sweeper) -> tuple[WalkerParams, list]:
    """The standard start of the forward walks of Fig. 6 and 7: the reference walker's
    attractor (its stable period-1 gait, or the first state of its stable period-2 gait)."""
    rec = sw.gaits([RATIO_REFERENCE], desc="fig6/7 start")[0]
    cls = gait_class(rec)
    if cls not in ("stable", "period2"):
        raise RuntimeError("the reference walker of Fig. 6/7 has no stable gait to start from")
    return RATIO_REFERENCE, rec["p2_state"] if cls == "period2" else rec["state"]


def _walk_speed(e: dict) -> float:
    return float(e["walk_speed"]) if e.get("walk_walks") else math.nan


def walkable_counts(ratios: Sequence[float], ks: Sequence[float], recs: Sequence[dict],
                    extra: Sequence[dict]) -> dict[str, list[int]]:
    """For each ratio, how many k of the grid are walkable by each criterion: 'fixed point' (a
    stable period-1 or period-2 gait exists), 'forward walk' (walks WALK_SECONDS from the
    standard start, the reference walker's gait) and the same from the Table-1 walker's gait.
    Points are in the grid's order, ratio-major."""
    nk = len(ks)
    fixed, walk, walk_t1 = [], [], []
    for i in range(len(ratios)):
        sl = slice(i * nk, (i + 1) * nk)
        fixed.append(sum(gait_class(r) in ("stable", "period2") for r in recs[sl]))
        walk.append(sum(bool(e.get("walk_walks")) for e in extra[sl]))
        walk_t1.append(sum(bool(e.get("walk_table1_walks")) for e in extra[sl]))
    return {"fixed point": fixed, "forward walk": walk,
            "forward walk, Table-1 start": walk_t1}


def fig6(out_dir: PathLike, *, quick: bool = False, sweeper: Optional[Sweeper] = None) -> dict:
    """Walkable range of k against the shank's share of (a) the leg mass and (b) the leg
    length, at alpha = 15 deg, coloured by speed, by two criteria side by side: a stable gait
    exists (fixed point of the step map, top row) and the walker walks WALK_SECONDS from the
    standard start without a fall (middle row); the bottom row counts the walkable k of each."""
    out = _out(out_dir)
    res = QUICK if quick else FULL
    ratios, ks = list(res.ratios), list(res.fig6_k)
    fig = _new_figure(12, 12)
    axes = fig.subplots(3, 2)
    rows = []
    data = {}
    with _Session(out, sweeper) as sw:
        for kind in RATIOS:
            data[kind] = _ratio_grid(sw, kind, ratios, ks, f"fig6 {kind}")
    speeds = [_speed(r) for kind in data for r in data[kind][1]]
    speeds += [_walk_speed(e) for kind in data for e in data[kind][2]]
    finite = [v for v in speeds if math.isfinite(v)]
    norm = Normalize(min(finite, default=0.0), max(finite, default=1.0))
    sc = None
    dk = ks[1] - ks[0] if len(ks) > 1 else 1.0
    for col, (tag, kind) in enumerate((("a", "mass"), ("b", "length"))):
        params, recs, extra = data[kind]
        rows += _gait_rows(params, recs, extra)
        x = np.array([e["ratio"] for e in extra])
        y = np.array([p.k for p in params])
        cls = np.array([gait_class(r) for r in recs])
        v = np.array([_speed(r) for r in recs])
        ax = axes[0, col]
        m = cls == "stable"
        sc = ax.scatter(x[m], y[m], c=v[m], cmap="viridis", norm=norm, marker="o", s=42,
                        edgecolors="k", linewidths=0.3)
        m = cls == "period2"
        ax.scatter(x[m], y[m], c=v[m], cmap="viridis", norm=norm, marker="^", s=42,
                   edgecolors="k", linewidths=0.3)
        m = cls == "unstable"
        ax.scatter(x[m], y[m], color="0.6", marker="x", s=14, linewidths=0.8)
        m = cls == "none"
        ax.scatter(x[m], y[m], color="0.85", marker=".", s=6)
        ax.set_title(f"({tag}) {kind} ratio, fixed point: a stable gait exists", fontsize=10)
        ax = axes[1, col]
        walks = np.array([bool(e.get("walk_walks")) for e in extra])
        wv = np.array([_walk_speed(e) for e in extra])
        ax.scatter(x[walks], y[walks], c=wv[walks], cmap="viridis", norm=norm, marker="s", s=40,
                   edgecolors="k", linewidths=0.3)
        ax.scatter(x[~walks], y[~walks], color="0.75", marker=".", s=6)
        ax.set_title(f"({tag}) {kind} ratio, forward walk: {WALK_SECONDS:g} s without a fall",
                     fontsize=10)
        ax = axes[2, col]
        counts = walkable_counts(ratios, ks, recs, extra)
        for (label, c), color, mk in zip(counts.items(), ("#2ca02c", "#1f77b4", "#9467bd"),
                                         ("o", "s", "d")):
            ax.plot(ratios, np.array(c) * dk, marker=mk, color=color, label=label, ms=4)
        ax.set_ylabel(f"walkable k: grid points x {dk:g} [N m/rad]")
        ax.set_title(f"({tag}) width of the walkable range of k", fontsize=10)
        ax.legend(fontsize=7, loc="upper right")
        for row in range(3):
            ax = axes[row, col]
            for label, r in PAPER_FIG6[kind].items():
                ax.axvline(r, color="k", ls="--" if label == "fastest" else ":", lw=0.9)
                ax.annotate(f"paper: {label}", (r, 1.0), xycoords=("data", "axes fraction"),
                            rotation=90, fontsize=7, va="top", ha="right",
                            xytext=(-2, -3), textcoords="offset points")
            ax.set_xlabel(RATIOS[kind][0])
            if row < 2:
                ax.set_ylabel("feedback gain k [N m/rad]")
            ax.grid(alpha=0.3)
    if sc is not None:
        fig.colorbar(sc, ax=axes[:2, :], label="speed V [m/s] (stable gait, or mean of the walk)")
    handles = [Line2D([], [], marker="o", color="gray", ls="none", label="stable period-1"),
               Line2D([], [], marker="^", color="gray", ls="none", label="stable period-2"),
               Line2D([], [], marker="x", color="0.6", ls="none", label="unstable gait only"),
               Line2D([], [], marker="s", color="gray", ls="none", label="walks (forward)"),
               Line2D([], [], marker=".", color="0.8", ls="none", label="no gait / falls"),
               Line2D([], [], color="k", ls="--", label="paper: fastest"),
               Line2D([], [], color="k", ls=":", label="paper: broadest range of k")]
    fig.legend(handles=handles, loc="outside lower center", ncol=7, fontsize=8)
    axes[0, 1].text(0.01, 0.01, "paper's 'shank length ratio around 67%' read as a share; as "
                    "shank/thigh it would be a share of 0.4", transform=axes[0, 1].transAxes,
                    fontsize=6.5, va="bottom")
    fig.suptitle("Fig. 6: walkable range of k, by two criteria (forward walks start from the "
                 "gait of the equal split at k = 8, or of Table 1 at alpha = 10 deg)")
    png = _save(fig, out / "fig6_walkable_k.png")
    csv_path = _write_csv(out / "fig6_walkable_k.csv", rows,
                          ("ratio_kind", "ratio") + GAIT_COLUMNS
                          + tuple(f"walk_{c}" for c in WALK_COLUMNS)
                          + tuple(f"walk_table1_{c}" for c in WALK_T1_COLUMNS) + PARAM_COLUMNS)
    return {"png": png, "csv": csv_path}


def fig7(out_dir: PathLike, *, quick: bool = False, sweeper: Optional[Sweeper] = None) -> dict:
    """Step length, period, input power and specific cost against the two ratios at
    alpha = 15 deg, k = 8 (the k = 8 row of Fig. 6: computed once when both run)."""
    out = _out(out_dir)
    res = QUICK if quick else FULL
    ratios = list(res.ratios)
    fig = _new_figure(10, 10)
    axes = fig.subplots(4, 2)
    panels = (("step_length", "step length [m]"), ("period", "period [s]"),
              ("input_power", "input power P [W]"), ("specific_cost", "specific cost E"))
    trend = {"mass": "increase", "length": "decrease"}
    rows = []
    with _Session(out, sweeper) as sw:
        data = {kind: _ratio_grid(sw, kind, ratios, [8.0], f"fig7 {kind}") for kind in RATIOS}
    for col, kind in enumerate(("mass", "length")):
        params, recs, extra = data[kind]
        rows += _gait_rows(params, recs, extra)
        for row, (key, label) in enumerate(panels):
            ax = axes[row, col]
            _plot_gait_curve(ax, ratios, recs, key, "#2ca02c")
            wy = np.array([float(e[f"walk_{key}"]) if e.get("walk_walks") else math.nan
                           for e in extra])
            ax.plot(ratios, wy, "s--", color="#1f77b4", ms=4, lw=0.9, mfc="none")
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
            ax.text(0.02, 0.95, f"paper: all four {trend[kind]} with the shank's share",
                    transform=ax.transAxes, fontsize=7, va="top")
        axes[-1, col].set_xlabel(RATIOS[kind][0])
        axes[0, col].set_title(f"({'ab'[col]}) {kind} ratio, alpha = 15 deg, k = 8", fontsize=10)
    handles = _legend_handles({"fixed point (gait of the step map)": "#2ca02c"})
    handles.insert(1, Line2D([], [], color="#1f77b4", marker="s", mfc="none", ls="--", ms=4,
                             label=f"forward walk, {WALK_SECONDS:g} s from the standard start "
                                   "(mean of its last quarter; gaps: falls)"))
    fig.legend(handles=handles, loc="outside lower center", ncol=3, fontsize=8)
    fig.suptitle("Fig. 7: effect of the mass and length ratios, by two criteria")
    png = _save(fig, out / "fig7_ratios.png")
    csv_path = _write_csv(out / "fig7_ratios.csv", rows,
                          ("ratio_kind", "ratio") + GAIT_COLUMNS
                          + tuple(f"walk_{c}" for c in WALK_COLUMNS) + PARAM_COLUMNS)
    return {"png": png, "csv": csv_path}
