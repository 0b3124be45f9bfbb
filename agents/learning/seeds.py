"""The summary of a multi-seed training run (``train.py --seeds ...``), from the runs' own files.

Each seed is an ordinary run folder; this reads their ``evaluations.jsonl`` (every evaluation:
steps, wall-clock, the mean speed and success of the fixed evaluation episodes) and their
``state.json``, and writes beside them:

- ``summary.json`` and ``summary.md``: one row per seed (its status, steps, wall-clock, and the
  evaluation of the model train.py keeps as best: run_folder.selection_score's highest), and
  over seeds the interquartile mean (IQM: the mean of the middle 50%, ``scipy.stats.trim_mean(x, 0.25)``, as
  rliable defines it) of that best-model speed with a 95% percentile bootstrap interval
  (``scipy.stats.bootstrap``, resampling seeds);
- ``learning_curves.png``: evaluation speed against env steps and against wall-clock, the mean
  over seeds with a 95% bootstrap interval of the mean at each point.

With few seeds the interval is coarse (5 seeds have 126 distinct resamples): it says how much
the figure would move with other seeds, no more.

    python -m agents.learning.seeds runs/SEEDS_DIR        # re-summarise (e.g. after a resume)
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from agents.evaluation.statistics import (
    BOOTSTRAP_SEED,
    CONFIDENCE,
    N_RESAMPLES,
    bootstrap_interval,
    iqm,
)
from agents.learning.run_folder import selection_score


def read_evaluations(run_dir: Path) -> list[dict]:
    f = Path(run_dir) / "evaluations.jsonl"
    if not f.is_file():
        return []
    with open(f) as fh:
        return [json.loads(line) for line in fh if line.strip()]


def seed_row(seed: int, run_dir: Path) -> dict:
    """A seed's figures from its own files: the best evaluation (by its score, the model
    train.py keeps as best_model.zip) and the last."""
    evals = read_evaluations(run_dir)
    state = {}
    if (Path(run_dir) / "state.json").is_file():
        state = json.loads((Path(run_dir) / "state.json").read_text())
    row = {"seed": seed, "run_dir": Path(run_dir).name, "status": state.get("status", "missing"),
           "timesteps": state.get("timesteps", evals[-1]["timesteps"] if evals else 0),
           "wall_time_s": state.get("wall_time_s"), "n_evaluations": len(evals)}
    if evals:
        best = max(evals, key=selection_score)  # the first of equal scores
        row.update(best_timesteps=best["timesteps"], best_speed=best["speed"],
                   best_success_rate=best["success_rate"], best_return=best["mean_return"],
                   best_cost_of_transport=best["cost_of_transport"],
                   last_speed=evals[-1]["speed"], last_success_rate=evals[-1]["success_rate"])
    return row


def summarise(seed_dirs: dict[int, Path]) -> dict:
    """Per-seed rows and the IQM with its interval over the seeds that have evaluations."""
    rows = [seed_row(s, d) for s, d in sorted(seed_dirs.items())]
    speeds = [r["best_speed"] for r in rows if "best_speed" in r]
    out = {"seeds": rows, "n_seeds": len(rows), "n_evaluated": len(speeds),
           "statistic": "interquartile mean over seeds of the best model's evaluation speed",
           "confidence": CONFIDENCE, "n_resamples": N_RESAMPLES, "method": "percentile"}
    if speeds:
        lo, hi = bootstrap_interval(speeds)
        success = [r["best_success_rate"] for r in rows if "best_speed" in r]
        out.update(iqm_speed=iqm(speeds), iqm_speed_ci=[lo, hi], mean_speed=float(np.mean(speeds)),
                   worst_speed=float(np.min(speeds)), min_success_rate=float(np.min(success)))
    return out


def markdown(summary: dict) -> str:
    lines = ["| seed | status | steps | wall-clock [s] | best at | speed [m/s] | success | "
             "last speed [m/s] |", "|---|---|---|---|---|---|---|---|"]
    for r in summary["seeds"]:
        wall = "" if r.get("wall_time_s") is None else f"{r['wall_time_s']:.0f}"
        if "best_speed" in r:
            lines.append(f"| {r['seed']} | {r['status']} | {r['timesteps']} | {wall} | "
                         f"{r['best_timesteps']} | {r['best_speed']:.3f} | "
                         f"{r['best_success_rate']:.2f} | {r['last_speed']:.3f} |")
        else:
            lines.append(f"| {r['seed']} | {r['status']} | {r['timesteps']} | {wall} | | | | |")
    if "iqm_speed" in summary:
        lo, hi = summary["iqm_speed_ci"]
        lines += ["", f"Interquartile mean over {summary['n_evaluated']} seeds of the best "
                      f"model's evaluation speed: {summary['iqm_speed']:.3f} m/s (95% bootstrap "
                      f"interval {lo:.3f}-{hi:.3f}); worst seed {summary['worst_speed']:.3f} "
                      f"m/s, lowest success {summary['min_success_rate']:.2f}."]
    return "\n".join(lines) + "\n"


def curve_band(xs: list[np.ndarray], ys: list[np.ndarray], grid: np.ndarray,
               statistic=np.mean):
    """The statistic (the mean; agents.algorithms: the IQM) over seeds of curves interpolated
    on grid, and its 95% bootstrap interval."""
    from scipy.stats import bootstrap

    Y = np.array([np.interp(grid, x, y) for x, y in zip(xs, ys)])
    mean = np.array([statistic(col) for col in Y.T])
    if len(Y) < 2:
        return mean, mean, mean
    lo, hi = np.empty_like(mean), np.empty_like(mean)
    for j in range(Y.shape[1]):
        col = Y[:, j]
        if np.all(col == col[0]):
            lo[j] = hi[j] = col[0]
            continue
        ci = bootstrap((col,), statistic, confidence_level=CONFIDENCE, n_resamples=999,
                       method="percentile", random_state=np.random.default_rng(BOOTSTRAP_SEED)
                       ).confidence_interval
        lo[j], hi[j] = ci.low, ci.high
    return mean, lo, hi


def plot(seed_dirs: dict[int, Path], path: Path) -> Path | None:
    """learning_curves.png; None (and why, on stderr) without matplotlib or evaluations."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("agents.learning.seeds: no matplotlib (the figures extra): no learning-curve plot",
              file=sys.stderr)
        return None
    curves = {s: read_evaluations(d) for s, d in seed_dirs.items()}
    curves = {s: e for s, e in curves.items() if e}
    if not curves:
        return None
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
    for ax, key, label in ((axes[0], "timesteps", "env steps"),
                           (axes[1], "wall_time", "wall-clock [s]")):
        xs = [np.array([e[key] for e in ev], dtype=float) for ev in curves.values()]
        ys = [np.array([e["speed"] for e in ev], dtype=float) for ev in curves.values()]
        for s, x, y in zip(curves, xs, ys):
            ax.plot(x, y, lw=0.7, alpha=0.5, label=f"seed {s}")
        # Over the range every seed covers, so the mean never extrapolates a seed.
        grid = np.linspace(max(x[0] for x in xs), min(x[-1] for x in xs), 60)
        mean, lo, hi = curve_band(xs, ys, grid)
        ax.plot(grid, mean, color="k", lw=1.8, label="mean")
        ax.fill_between(grid, lo, hi, color="k", alpha=0.15, label="95% interval")
        ax.set_xlabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("evaluation speed [m/s]")
    axes[0].legend(fontsize=7)
    fig.suptitle(f"evaluation speed over {len(curves)} seeds")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_summary(seeds_dir: Path, seed_dirs: dict[int, Path]) -> dict:
    """summary.json, summary.md and learning_curves.png in seeds_dir; returns the summary."""
    from bentknee_gym.runio import atomic_write

    seeds_dir = Path(seeds_dir)
    s = summarise(seed_dirs)
    with atomic_write(seeds_dir / "summary.json") as f:
        json.dump(s, f, indent=2)
        f.write("\n")
    with atomic_write(seeds_dir / "summary.md") as f:
        f.write(markdown(s))
    plot(seed_dirs, seeds_dir / "learning_curves.png")
    return s


def seed_dirs_of(seeds_dir: Path) -> dict[int, Path]:
    """The seed run folders that train.py --seeds recorded in seeds.json."""
    meta = json.loads((Path(seeds_dir) / "seeds.json").read_text())
    return {int(s): Path(seeds_dir) / name for s, name in meta["runs"].items()}


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m agents.learning.seeds", description=__doc__.split("\n")[0])
    ap.add_argument("seeds_dir", help="the folder train.py --seeds wrote")
    a = ap.parse_args(argv)
    if not (Path(a.seeds_dir) / "seeds.json").is_file():
        print(f"agents.learning.seeds: error: seeds_dir {a.seeds_dir} has no seeds.json (not a folder of "
              f"train.py --seeds)", file=sys.stderr)
        return 2
    s = write_summary(Path(a.seeds_dir), seed_dirs_of(Path(a.seeds_dir)))
    print(markdown(s), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
