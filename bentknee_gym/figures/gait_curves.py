"""Fig. 5: the gait's figures against the bend angle, as curves."""

from __future__ import annotations

from typing import Optional

from ..sweep import Sweeper, line_parents, nearest
from ._common import (BASE, FULL, GAIT_COLUMNS, PAPER, PARAM_COLUMNS, QUICK, STAR, PathLike,
                      _gait_rows, _legend_handles, _new_figure, _out, _plot_gait_curve, _save,
                      _Session, _write_csv)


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
