"""What the figures share: the paper's numbers, the walkers and grids (:class:`Resolution`),
the sweeper of a figure (its session), a new figure and its saving, the CSV of gaits, and the
gait curves and their legend."""

from __future__ import annotations

import csv
import dataclasses
import math
from pathlib import Path
from typing import Optional, Sequence, Union

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ..params import WalkerParams
from ..sweep import Sweeper, gait_class, params_dict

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


def _speed(r: dict) -> float:
    """Speed of the walker's attractor: the stable period-1 or period-2 gait, else NaN."""
    c = gait_class(r)
    if c == "stable":
        return _val(r, "speed")
    if c == "period2":
        return _val(r, "p2_speed")
    return math.nan


def _edges(v: Sequence[float]) -> np.ndarray:
    v = np.asarray(v, float)
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = (v[1:] + v[:-1]) / 2.0
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])
