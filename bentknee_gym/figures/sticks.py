"""Fig. 4: stick figures of the paper's three walkers."""

from __future__ import annotations

from typing import Optional

from ..sweep import Sweeper, gait_class
from ._common import (BASE, GAIT_COLUMNS, PARAM_COLUMNS, PathLike, _gait_rows, _new_figure, _out,
                      _save, _Session, _write_csv)
from .drawing import _PT_NAMES, _draw_frames, _walk_frames

FIG4_CASES = (("a", "alpha = 0, R = 0", {"alpha": 0.0}),
              ("b", "alpha = 10 deg, R = 0", {"alpha": 10.0}),
              ("c", "alpha = 10 deg, R = 0.3 m", {"alpha": 10.0, "foot_radius": 0.3}))
FIG4_PAPER = {"a": "paper: 0.18 m, 0.64 s, 0.28 m/s", "b": "paper: 0.31 m, < 0.64 s, 0.5 m/s",
              "c": "paper: 0.65 m/s"}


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
