"""The paper's figures 4 to 8 and two maps it could not afford, as PNG plus the data as CSV.

One function per figure, each ``fig*(out_dir, *, quick=False, sweeper=None) -> {"png", "csv"}``;
:func:`make_all` runs them all on one shared :class:`~bentknee_gym.sweep.Sweeper` (a process pool
or a Ray cluster, and an on-disk cache under ``out_dir/.cache`` so an interrupted run resumes).

Every figure draws the paper's stated numbers (``PAPER`` below) as black stars or dashed lines
so that agreement and disagreement show, and tells gaits apart: filled circles are stable
period-1 gaits, hollow circles unstable ones, triangles the stable period-2 gait that a
flip-unstable period-1 gait hands over to (both of its steps where steps differ).

Every CSV row of a gait carries all WalkerParams fields, so any row can be recomputed with
``bentknee gait`` or :func:`~bentknee_gym.gait.find_gait`.

Choices the paper leaves open (Fig. 6 and 7): each link's centre of mass stays at its middle and
its inertia scales as a uniform rod's, I = 0.027 kg m^2 * (m / 2 kg) * (l / 0.4 m)^2. Table 1's
0.027 is itself 1.0125 m l^2 / 12 for m = 2 kg, l = 0.4 m (and its leg's 0.21 is 4 * 0.8^2 / 12 =
0.213), so the scaling keeps the rod model and reproduces Table 1 exactly at the equal split.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import time
from pathlib import Path
from typing import Callable, Optional, Sequence, Union

import numpy as np

from ._extras import require

require("matplotlib", "figures", "bentknee figures")
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.colors import BoundaryNorm, ListedColormap, Normalize  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from .params import WalkerParams  # noqa: E402
from .solver import GAIT  # noqa: E402
from .sweep import (WALK_SECONDS, Sweeper, comb_parents, gait_class, line_parents,  # noqa: E402
                    nearest, params_dict)

PathLike = Union[str, Path]

# The paper's stated results (k = 8, gamma3 = 0.15 unless said), from its text.
PAPER = {
    "alpha0": {"alpha": 0.0, "step_length": 0.18, "period": 0.64, "speed": 0.28},
    "alpha10": {"alpha": 10.0, "step_length": 0.31, "period_below": 0.64, "speed": 0.50},
    "foot": {0.3: 0.65, 0.4: 0.70},            # foot radius [m] -> speed [m/s], alpha = 10
    "toe_strike_radius": 0.4,                  # beyond it the swing toe strikes
    "straight_leg_k": 4.6,                     # alpha = 0 walks stably from this k
    "alpha12_k": 7.0,                          # alpha = 12 deg needs about this k
    "alpha_limit": 17.0,                       # walks for alpha below this
    "cost_peak_alpha": 8.0,                    # E peaks near here
}
# The paper's text on Fig. 6 (it states no numbers): shank mass share ~0.3 gives the
# broadest range of k, a shank "a little" heavier than the thigh the highest speed; a shank a
# little shorter than the thigh the highest speed, and "shank length ratio around 67%" the
# broadest range (read as a share here; as shank/thigh it would be a share of 0.4).
PAPER_FIG6 = {"mass": {"broadest k": 0.3, "fastest": 0.55},
              "length": {"broadest k": 0.67, "fastest": 0.45}}

BASE = WalkerParams()   # Table 1, k = 8, alpha = 10 deg, point feet
STAR = dict(marker="*", color="k", markersize=13, linestyle="none", zorder=5)
CLASS_COLORS = {"stable": "#2ca02c", "period2": "#1f77b4", "unstable": "#ff7f0e",
                "none": "#eeeeee"}


def _grid(lo: float, hi: float, step: float) -> list[float]:
    # Rounded so that the same value built by two figures is the same cache key.
    n = int(round((hi - lo) / step))
    return [round(lo + i * step, 9) for i in range(n + 1)]


@dataclasses.dataclass(frozen=True)
class Resolution:
    """The grids of every figure: full ones for make_all, a few points for quick=True."""

    fig5_alpha: tuple
    fig5_k: tuple
    ratios: tuple
    fig6_k: tuple
    fig8_radius: tuple
    map_alpha: tuple
    map_k: tuple
    basin_n: int
    basin_steps: int


FULL = Resolution(
    fig5_alpha=tuple(_grid(0.0, 18.0, 0.5)), fig5_k=(7.0, 8.0),
    ratios=tuple(_grid(0.1, 0.9, 0.05)), fig6_k=tuple(_grid(3.0, 14.0, 0.5)),
    fig8_radius=tuple(_grid(0.0, 0.5, 0.01)),
    map_alpha=tuple(_grid(0.0, 20.0, 0.5)), map_k=tuple(_grid(2.0, 14.0, 0.5)),
    basin_n=51, basin_steps=30)
# Chosen where gaits exist, so that a quick run pays no failing searches (2-4 s each).
QUICK = Resolution(
    fig5_alpha=(0.0, 10.0, 12.0), fig5_k=(7.0, 8.0), ratios=(0.4, 0.5), fig6_k=(8.0, 8.5),
    fig8_radius=(0.0, 0.1, 0.2), map_alpha=(0.0, 10.0, 12.0), map_k=(7.0, 8.0),
    basin_n=4, basin_steps=20)


# Shared helpers ----------------------------------------------------------------------------
class _Session:
    """The caller's sweeper, or a private one (process pool, cache in out_dir) closed after."""

    def __init__(self, out_dir: Path, sweeper: Optional[Sweeper]):
        self.own = sweeper is None
        self.sweeper = sweeper or Sweeper("process", cache=out_dir / ".cache" / "points.jsonl")

    def __enter__(self) -> Sweeper:
        return self.sweeper

    def __exit__(self, *exc) -> None:
        if self.own:
            self.sweeper.close()


def _out(out_dir: PathLike) -> Path:
    p = Path(out_dir)
    p.mkdir(parents=True, exist_ok=True)
    return p


def _new_figure(w: float, h: float) -> Figure:
    fig = Figure(figsize=(w, h), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, path: Path) -> Path:
    fig.savefig(path)
    return path


GAIT_COLUMNS = ("class", "found", "stable", "flip_unstable", "floquet_max", "step_length",
                "period", "speed", "input_power", "mechanical_power", "specific_cost",
                "min_clearance", "t_lock", "p2_found", "p2_stable", "p2_floquet_max",
                "p2_step_length_a", "p2_step_length_b", "p2_period_a", "p2_period_b",
                "p2_speed", "p2_input_power", "p2_specific_cost", "p2_min_clearance", "start")
PARAM_COLUMNS = tuple(f.name for f in dataclasses.fields(WalkerParams))


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ""
    return str(v)


def _write_csv(path: Path, rows: Sequence[dict], columns: Sequence[str]) -> Path:
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for r in rows:
            w.writerow([_cell(r.get(c)) for c in columns])
    return path


def _gait_rows(params: Sequence[WalkerParams], records: Sequence[dict],
               extra: Optional[Sequence[dict]] = None) -> list[dict]:
    rows = []
    for i, (p, r) in enumerate(zip(params, records)):
        row = dict(extra[i]) if extra else {}
        row.update({k: r.get(k) for k in GAIT_COLUMNS if k != "class"})
        row["class"] = gait_class(r)
        row.update(params_dict(p))
        rows.append(row)
    return rows


def _val(r: dict, key: str) -> float:
    v = r.get(key)
    return math.nan if v is None else float(v)


def _plot_gait_curve(ax, x: Sequence[float], recs: Sequence[dict], key: str, color: str,
                     label: Optional[str] = None) -> None:
    """Period-1 values as a line (filled markers where stable, hollow where not) and the stable
    period-2 gait as triangles (for step length and period: both of its steps)."""
    x = np.asarray(x, float)
    y = np.array([_val(r, key) if r.get("found") else math.nan for r in recs])
    st = np.array([bool(r.get("stable")) for r in recs])
    ax.plot(x, y, "-", color=color, lw=1.2, label=label)
    ax.plot(x[st], y[st], "o", color=color, ms=4)
    ax.plot(x[~st], y[~st], "o", mfc="white", mec=color, ms=4)
    p2 = np.array([gait_class(r) == "period2" for r in recs])
    if not p2.any():
        return
    if key in ("step_length", "period"):
        for s in ("a", "b"):
            y2 = np.array([_val(r, f"p2_{key}_{s}") for r in recs])
            ax.plot(x[p2], y2[p2], "^", color=color, ms=5, alpha=0.8)
    else:
        y2 = np.array([_val(r, f"p2_{key}") for r in recs])
        ax.plot(x[p2], y2[p2], "^", color=color, ms=5, alpha=0.8)


def _legend_handles(colors: dict[str, str]) -> list:
    h = [Line2D([], [], color=c, lw=1.2, marker="o", ms=4, label=name)
         for name, c in colors.items()]
    h += [Line2D([], [], color="gray", marker="o", ms=4, ls="none", label="stable period-1"),
          Line2D([], [], color="gray", marker="o", mfc="white", ms=4, ls="none",
                 label="unstable period-1"),
          Line2D([], [], color="gray", marker="^", ms=5, ls="none", label="stable period-2"),
          Line2D([], [], **STAR, label="paper")]
    return h


# Fig. 4: stick figures ---------------------------------------------------------------------
FIG4_CASES = (("a", "alpha = 0, R = 0", {"alpha": 0.0}),
              ("b", "alpha = 10 deg, R = 0", {"alpha": 10.0}),
              ("c", "alpha = 10 deg, R = 0.3 m", {"alpha": 10.0, "foot_radius": 0.3}))
FIG4_PAPER = {"a": "paper: 0.18 m, 0.64 s, 0.28 m/s", "b": "paper: 0.31 m, < 0.64 s, 0.5 m/s",
              "c": "paper: 0.65 m/s"}


def _walk_frames(params: WalkerParams, state, n_steps: int = 4, dt_frame: float = 0.06):
    """World coordinates of the walker's landmarks at frames every dt_frame seconds of n_steps
    steps from state: a list of (step index, t, points[N_POINTS x 2], shank angles)."""
    from .dynamics import N_POINTS, points
    from .simulator import Walker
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
    from .dynamics import (PT_CONTACT, PT_HIP, PT_SUP_ARC, PT_SUP_KNEE, PT_SUP_TIP, PT_SW_ARC,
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


def fig4(out_dir: PathLike, *, quick: bool = False, sweeper: Optional[Sweeper] = None) -> dict:
    """Stick figures of two walking cycles (four steps) for the paper's three cases at k = 8,
    with step length, period and speed written on each. Where the period-1 gait is
    flip-unstable the figure draws the stable period-2 gait the walker actually settles on."""
    out = _out(out_dir)
    params = [BASE.replace(**kw) for _, _, kw in FIG4_CASES]
    with _Session(out, sweeper) as sw:
        recs = sw.gaits(params, desc="fig4")
    fig = _new_figure(14, 7)
    axes = fig.subplots(3, 1, sharex=True)
    frame_rows = []
    for ax, (tag, title, _), prm, rec in zip(axes, FIG4_CASES, params, recs):
        cls = gait_class(rec)
        if cls == "none":
            ax.text(0.5, 0.5, "no gait found", transform=ax.transAxes, ha="center")
            continue
        state = rec["p2_state"] if cls == "period2" else rec["state"]
        frames, steps = _walk_frames(prm, state, n_steps=2 if quick else 4)
        _draw_frames(ax, prm, frames)
        for j, t, P, _, _ in frames:
            frame_rows.append({"case": tag, "step": j, "t": t,
                               **{f"{name}_{xy}": P[i, c] for i, name in enumerate(_PT_NAMES)
                                  for c, xy in enumerate("xy")}})
        if cls == "period2":
            desc = (f"period-2 gait (period-1 flip-unstable, |lambda| {rec['floquet_max']:.2f}): "
                    f"steps {rec['p2_step_length_a']:.3f} / {rec['p2_step_length_b']:.3f} m, "
                    f"periods {rec['p2_period_a']:.3f} / {rec['p2_period_b']:.3f} s, "
                    f"V {rec['p2_speed']:.3f} m/s")
        else:
            desc = (f"{'stable' if rec['stable'] else 'UNSTABLE'} period-1 gait "
                    f"(|lambda| {rec['floquet_max']:.2f}): step {rec['step_length']:.3f} m, "
                    f"period {rec['period']:.3f} s, V {rec['speed']:.3f} m/s")
        ax.set_title(f"({tag}) {title}, k = 8 N m/rad: {desc}\n{FIG4_PAPER[tag]}", loc="left",
                     fontsize=9)
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_aspect("equal")
        ax.set_ylim(-0.05, 0.95)
        ax.set_ylabel("y [m]")
    axes[-1].set_xlabel("x [m]")
    png = _save(fig, out / "fig4_stick_figures.png")
    csv_path = _write_csv(out / "fig4_stick_figures.csv",
                          _gait_rows(params, recs, [{"case": c[0]} for c in FIG4_CASES]),
                          ("case",) + GAIT_COLUMNS + PARAM_COLUMNS)
    _write_csv(out / "fig4_stick_figures_frames.csv", frame_rows,
               ["case", "step", "t"] + [f"{n}_{xy}" for n in _PT_NAMES for xy in "xy"])
    return {"png": png, "csv": csv_path}


_PT_NAMES = ("contact", "sup_knee", "hip", "sw_knee", "sw_tip", "sup_tip", "sw_arc", "sw_low",
             "sup_arc")


# Fig. 5: bend angle ------------------------------------------------------------------------
def fig5(out_dir: PathLike, *, quick: bool = False, sweeper: Optional[Sweeper] = None) -> dict:
    """Speed, input power, specific cost, step length, period (and the largest Floquet
    multiplier) against the bend angle alpha, for k = 7 and k = 8."""
    out = _out(out_dir)
    res = QUICK if quick else FULL
    alphas = list(res.fig5_alpha)
    params, parents, extra = [], [], []
    for k in res.fig5_k:
        off = len(params)
        params += [BASE.replace(alpha=a, k=k) for a in alphas]
        parents += [None if p is None else p + off
                    for p in line_parents(len(alphas), nearest(alphas, 10.0))]
        extra += [{"k_line": k} for _ in alphas]
    with _Session(out, sweeper) as sw:
        recs = sw.gaits(params, parents, desc="fig5")
    fig = _new_figure(12, 7)
    axes = fig.subplots(2, 3).ravel()
    panels = (("speed", "speed V [m/s]"), ("input_power", "input power P, eq. 6 [W]"),
              ("specific_cost", "specific cost E, eq. 7"), ("step_length", "step length [m]"),
              ("period", "period [s]"), ("floquet_max", "largest |Floquet multiplier|"))
    colors = {7.0: "#9467bd", 8.0: "#2ca02c"}
    n = len(alphas)
    for i, k in enumerate(res.fig5_k):
        sl = slice(i * n, (i + 1) * n)
        for ax, (key, _) in zip(axes, panels):
            _plot_gait_curve(ax, alphas, recs[sl], key, colors.get(k, "k"))
    for ax, (_, label) in zip(axes, panels):
        ax.set_xlabel("bend angle alpha [deg]")
        ax.set_ylabel(label)
        ax.axvline(PAPER["alpha_limit"], color="k", ls="--", lw=0.8)
        ax.grid(alpha=0.3)
    a0, a10 = PAPER["alpha0"], PAPER["alpha10"]
    axes[0].plot([0, 10], [a0["speed"], a10["speed"]], **STAR)
    axes[3].plot([0, 10], [a0["step_length"], a10["step_length"]], **STAR)
    axes[4].plot([0], [a0["period"]], **STAR)
    axes[4].plot([10], [a10["period_below"]], marker="v", color="k", ms=8, ls="none")
    axes[4].annotate("paper: a little\nbelow 0.64 s", (10, a10["period_below"]), fontsize=7,
                     xytext=(4, 6), textcoords="offset points")
    axes[2].axvline(PAPER["cost_peak_alpha"], color="k", ls=":", lw=1.0)
    axes[2].annotate("paper: E peaks\nnear 8 deg", (PAPER["cost_peak_alpha"], 0), fontsize=7,
                     xycoords=("data", "axes fraction"), xytext=(3, 5), textcoords="offset points")
    axes[5].axhline(1.0, color="k", lw=0.8)
    axes[0].annotate("paper: walks for\nalpha < 17 deg", (PAPER["alpha_limit"], 1),
                     xycoords=("data", "axes fraction"), xytext=(-3, -22), ha="right",
                     textcoords="offset points", fontsize=7)
    fig.legend(handles=_legend_handles({f"k = {k:g} N m/rad": colors.get(k, "k")
                                        for k in res.fig5_k}),
               loc="outside lower center", ncol=6, fontsize=8)
    fig.suptitle("Fig. 5: effect of the bend angle (dashed: the paper's walking limit)")
    png = _save(fig, out / "fig5_bend_angle.png")
    csv_path = _write_csv(out / "fig5_bend_angle.csv", _gait_rows(params, recs, extra),
                          ("k_line",) + GAIT_COLUMNS + PARAM_COLUMNS)
    return {"png": png, "csv": csv_path}


# Fig. 6 and 7: mass and length ratios ------------------------------------------------------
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


def _speed(r: dict) -> float:
    """Speed of the walker's attractor: the stable period-1 or period-2 gait, else NaN."""
    c = gait_class(r)
    if c == "stable":
        return _val(r, "speed")
    if c == "period2":
        return _val(r, "p2_speed")
    return math.nan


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


# Fig. 8: foot radius -----------------------------------------------------------------------
FOOT_READINGS = (
    ("shank_axis-contact", "shank_axis", "contact",
     "centre on the shank axis, impulse at the contact (default)", "#2ca02c"),
    ("chord-contact", "chord", "contact", "centre on the bent leg's chord, impulse at the contact",
     "#1f77b4"),
    ("below_tip-contact", "below_tip", "contact", "centre at the tip (leg longer by R)",
     "#9467bd"),
    ("shank_axis-tip", "shank_axis", "tip", "centre on the shank axis, impulse at the tip",
     "#d62728"),
    ("chord-tip", "chord", "tip", "centre on the chord, impulse at the tip", "#ff7f0e"),
)
"""The readings of the paper's foot drawn in Fig. 8: (tag, foot_geometry, foot_impact, label,
colour). The tag names the reading's CSV, fig8_foot_radius_<tag>.csv."""


def fig8(out_dir: PathLike, *, quick: bool = False, sweeper: Optional[Sweeper] = None) -> dict:
    """Step length, speed and period (and stability and foot clearance) against the foot
    radius R at alpha = 10 deg, k = 8, for every reading of the paper's foot (FOOT_READINGS),
    each continued from the point foot. One CSV of all readings and one per reading."""
    out = _out(out_dir)
    res = QUICK if quick else FULL
    radii = list(res.fig8_radius)
    n = len(radii)
    params, parents, extra = [], [], []
    for tag, geometry, impact, _, _ in FOOT_READINGS:
        off = len(params)
        params += [BASE.replace(foot_radius=r, foot_geometry=geometry, foot_impact=impact)
                   for r in radii]
        # One chain per reading from the point foot (the same gait for every reading).
        parents += [None if p is None else p + off for p in line_parents(n, 0)]
        extra += [{"reading": tag} for _ in radii]
    with _Session(out, sweeper) as sw:
        recs = sw.gaits(params, parents, desc="fig8")
    fig = _new_figure(13, 7.5)
    axes = fig.subplots(2, 3).ravel()
    panels = (("step_length", "step length [m]"), ("speed", "speed V [m/s]"),
              ("period", "period [s]"), ("floquet_max", "largest |Floquet multiplier|"),
              ("min_clearance", "min swing-foot clearance [m]"),
              ("specific_cost", "specific cost E"))
    colors = {}
    csvs = {}
    for i, (tag, _, _, label, color) in enumerate(FOOT_READINGS):
        sl = slice(i * n, (i + 1) * n)
        colors[label] = color
        for ax, (key, _) in zip(axes, panels):
            _plot_gait_curve(ax, radii, recs[sl], key, color)
        # Where the branch continued from the point foot ends, if it ends inside the grid.
        last = None
        for r, rec in zip(radii, recs[sl]):
            if not rec.get("found"):
                break
            last = r
        if last is not None and last < radii[-1]:
            axes[1].axvline(last, color=color, ls=":", lw=1.0)
        csvs[tag] = _write_csv(out / f"fig8_foot_radius_{tag}.csv",
                               _gait_rows(params[sl], recs[sl], extra[sl]),
                               ("reading",) + GAIT_COLUMNS + PARAM_COLUMNS)
    for ax, (_key, label) in zip(axes, panels):
        ax.set_xlabel("foot radius R [m]")
        ax.set_ylabel(label)
        ax.axvline(PAPER["toe_strike_radius"], color="k", ls="--", lw=0.8)
        ax.grid(alpha=0.3)
    axes[0].plot([0.0], [PAPER["alpha10"]["step_length"]], **STAR)
    foot = PAPER["foot"]
    axes[1].plot([0.0] + list(foot), [PAPER["alpha10"]["speed"]] + list(foot.values()), **STAR)
    axes[3].axhline(1.0, color="k", lw=0.8)
    axes[1].annotate("paper: beyond 0.4 m\nthe swing toe strikes", (PAPER["toe_strike_radius"], 0),
                     xycoords=("data", "axes fraction"), xytext=(3, 5),
                     textcoords="offset points", fontsize=7)
    axes[1].text(0.02, 0.98, "dotted: a reading's gait lost beyond", transform=axes[1].transAxes,
                 fontsize=7, va="top")
    fig.legend(handles=_legend_handles(colors), loc="outside lower center", ncol=3, fontsize=8)
    fig.suptitle("Fig. 8: effect of the foot radius, alpha = 10 deg, k = 8 N m/rad, "
                 "for each reading of the paper's foot")
    png = _save(fig, out / "fig8_foot_radius.png")
    csv_path = _write_csv(out / "fig8_foot_radius.csv", _gait_rows(params, recs, extra),
                          ("reading",) + GAIT_COLUMNS + PARAM_COLUMNS)
    return {"png": png, "csv": csv_path, "csvs": csvs}


# Beyond the paper: the (alpha, k) map -----------------------------------------------------
def _edges(v: Sequence[float]) -> np.ndarray:
    v = np.asarray(v, float)
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = (v[1:] + v[:-1]) / 2.0
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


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


# Beyond the paper: the basin of attraction -----------------------------------------------
BASIN_RANGE = {"dtheta1": 0.15, "dtheta3": 2.5}  # half-widths of the slice [rad/s]
BASIN_TOL = 1e-4
OUTCOMES = ("returned", "walking", "scuff", "strike_behind", "other fall")
OUTCOME_COLORS = ("#2ca02c", "#ffdd57", "#d62728", "#9467bd", "#7f7f7f")


def basin_point(point: dict, parent: Optional[dict]) -> dict:
    """Walk from point["state"] for point["n_steps"] steps; did the walker return to the gait?

    The record: outcome ("returned": within BASIN_TOL of the gait at the end; "walking": no
    fall but elsewhere, e.g. another attractor; else the fall's name), steps walked, the first
    step after which it stayed within BASIN_TOL, and the final distance from the gait."""
    from .simulator import Walker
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


# All of them -------------------------------------------------------------------------------
# Order matters only for speed: the map's grid holds Fig. 5's points and Fig. 6's holds
# Fig. 7's, so those come out of the cache.
FIGURES: dict[str, Callable[..., dict]] = {
    "map_alpha_k": fig_map, "fig5": fig5, "fig4": fig4, "fig6": fig6, "fig7": fig7,
    "fig8": fig8, "basin": fig_basin,
}


def make_all(out_dir: PathLike = "figures", backend: str = "process",
             workers: Optional[int] = None, quick: bool = False, *,
             address: Optional[str] = None, cache: bool = True, progress: bool = True,
             only: Optional[Sequence[str]] = None) -> dict[str, dict]:
    """Regenerate every figure (or those named in ``only``, keys of FIGURES) into out_dir.

    backend: "process" (``workers`` processes, default all cores) or "ray" (``address`` of a
    cluster, default a local instance); cache: keep finished points in out_dir/.cache so that a
    rerun or an interrupted run resumes (entries are keyed on the simulator's source, so a
    changed simulator recomputes); quick: a few points per figure. Returns, per figure, the
    paths of its PNG and CSV.
    """
    out = _out(out_dir)
    names = list(FIGURES) if only is None else list(only)
    unknown = [n for n in names if n not in FIGURES]
    if unknown:
        raise ValueError(f"unknown figures {unknown}; valid: {list(FIGURES)}")
    cache_path = out / ".cache" / "points.jsonl" if cache else None
    written = {}
    t_all = time.perf_counter()
    with Sweeper(backend, workers, cache=cache_path, progress=progress, address=address) as sw:
        for name in names:
            t0 = time.perf_counter()
            written[name] = FIGURES[name](out, quick=quick, sweeper=sw)
            if progress:
                print(f"{name}: {written[name]['png']} ({time.perf_counter() - t0:.1f} s)",
                      flush=True)
    if progress:
        print(f"all figures in {time.perf_counter() - t_all:.1f} s "
              f"({sw.stats.computed} points computed, {sw.stats.cached} from the cache)",
              flush=True)
    return written
