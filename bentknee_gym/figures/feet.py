"""Fig. 8: the foot radius, for every reading of the paper's foot."""

from __future__ import annotations

from typing import Optional

from ..sweep import Sweeper, line_parents
from ._common import (BASE, FULL, GAIT_COLUMNS, PAPER, PARAM_COLUMNS, QUICK, STAR, PathLike,
                      _gait_rows, _legend_handles, _new_figure, _out, _plot_gait_curve, _save,
                      _Session, _write_csv)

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
