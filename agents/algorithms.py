"""The table of standard algorithms trained from scratch (issue 20), from the runs' own files.

    python -m agents.algorithms --runs runs/table --out agents/results/algorithms

Each cell is an algorithm on an environment, five seeds of ``train.py --seeds`` in
``RUNS/<cell>`` (CELLS gives each cell's folder name and command). From scratch: no prior, no
clone, no starts on model gaits, nothing from agents/best_fixed*.json; the env's own reward
and start. Per cell, from each seed's folder: its best model (the one train.py keeps) walked
on the benchmark's nominal episodes (seeds 1000-1029, a fall charged as standing still; the
result cached in the seed's ``final_evaluation.json`` with the model's sha256), the success
rate, and the seed's wall-clock. Over seeds: the interquartile mean of that speed with a 95%
stratified bootstrap interval over seeds, by the `rliable` package (the rliable extra; one task
a cell, so its strata are the seeds), and the performance profiles with rliable's bands. Beside
each env's cells, the benchmark's non-learned rows of the same env, read from its
benchmark.json. Figures: learning curves a env (evaluation speed against env steps and against
wall-clock, the IQM over seeds with its bootstrap band) and performance profiles (the fraction
of runs whose final speed exceeds tau).

A cell whose folder is missing or not finished is listed as such, never averaged.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np

from agents.evaluation.statistics import BOOTSTRAP_SEED, CONFIDENCE, N_RESAMPLES, iqm
from agents.learning.seeds import curve_band, read_evaluations, seed_dirs_of
from agents.paths import RESULTS_DIR

V0, CONTINUOUS = "BentKneeWalker-v0", "BentKneeWalkerContinuous-v0"
FINAL_EPISODES, FINAL_SEED = 30, 1000  # the benchmark's nominal episodes
SEEDS = (0, 1, 2, 3, 4)


@dataclass(frozen=True)
class Cell:
    name: str  # its folder under --runs
    algo: str
    env_id: str
    hyperparams_file: Optional[str] = None  # default hyperparams/ALGO.yml

    @property
    def command(self) -> str:
        file = f" --hyperparams-file {self.hyperparams_file}" if self.hyperparams_file else ""
        return (f"train.py --algo {self.algo} --env-id {self.env_id}{file} --seeds "
                f"{' '.join(map(str, SEEDS))} --no-benchmark --run-dir RUNS/{self.name}")


CELLS = (
    Cell("v0_ppo", "ppo", V0, "hyperparams/ppo_scratch.yml"),
    Cell("v0_sac", "sac", V0), Cell("v0_td3", "td3", V0), Cell("v0_tqc", "tqc", V0),
    Cell("continuous_ppo", "ppo", CONTINUOUS, "hyperparams/ppo_scratch.yml"),
    Cell("continuous_sac", "sac", CONTINUOUS), Cell("continuous_td3", "td3", CONTINUOUS),
    Cell("continuous_tqc", "tqc", CONTINUOUS),
)
BENCHMARKS = {V0: RESULTS_DIR / "benchmark.json",
              CONTINUOUS: RESULTS_DIR / "continuous" / "benchmark.json"}


def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def walk_nominal(model_path: Path, env_id: str, episodes: int) -> dict:
    """The model on the benchmark's nominal episodes: mean speed (falls charged) and success."""
    from agents.evaluation import episodes as ev
    from agents.evaluation.conditions import nominal
    from bentknee_gym import policies

    pol = policies.load(model_path, env_id=env_id)
    s = ev.evaluate(pol, nominal(), episodes, FINAL_SEED, env_id)["summary"]
    return {"speed": float(s["speed_mean"]), "success_rate": float(s["success_rate"])}


def final_evaluation(seed_dir: Path, env_id: str, episodes: int = FINAL_EPISODES,
                     walk: Callable[[Path, str, int], dict] = walk_nominal) -> Optional[dict]:
    """The seed's best model on the nominal episodes, from final_evaluation.json when it holds
    this model and episode count, else walked (and cached); None without a best model."""
    model = Path(seed_dir) / "best_model.zip"
    if not model.is_file():
        return None
    cache = Path(seed_dir) / "final_evaluation.json"
    digest = sha256(model)
    if cache.is_file():
        c = json.loads(cache.read_text())
        if c.get("model_sha256") == digest and c.get("episodes") == episodes \
                and c.get("seed") == FINAL_SEED:
            return c
    c = {"model_sha256": digest, "episodes": episodes, "seed": FINAL_SEED,
         **walk(model, env_id, episodes)}
    from bentknee_gym.runio import atomic_write

    with atomic_write(cache) as f:
        json.dump(c, f, indent=1)
    return c


def _rliable():
    from bentknee_gym._extras import require

    return (require("rliable.library", "rliable", "python -m agents.algorithms"),
            require("rliable.metrics", "rliable", "python -m agents.algorithms"))


def iqm_interval(speeds: Sequence[float]) -> tuple[float, float, float]:
    """(IQM, low, high): rliable's interquartile mean of the seeds' speeds and its 95%
    stratified percentile bootstrap interval (N_RESAMPLES resamples, seeded)."""
    library, metrics = _rliable()
    scores = {"cell": np.asarray(speeds, dtype=np.float64).reshape(-1, 1)}  # runs x tasks
    with warnings.catch_warnings():  # arch's notice that RandomState is on its way out
        warnings.simplefilter("ignore", FutureWarning)
        point, ci = library.get_interval_estimates(
            scores, lambda s: np.array([metrics.aggregate_iqm(s)]), reps=N_RESAMPLES,
            confidence_interval_size=CONFIDENCE,
            random_state=np.random.RandomState(BOOTSTRAP_SEED))
    return float(point["cell"][0]), float(ci["cell"][0, 0]), float(ci["cell"][1, 0])


def performance_profile(speeds: Sequence[float], taus: np.ndarray):
    """(fraction of runs with speed > tau, its 95% band's low and high) at each tau: rliable's
    score-distribution profile and its stratified bootstrap band."""
    library, _ = _rliable()
    scores = {"cell": np.asarray(speeds, dtype=np.float64).reshape(-1, 1)}
    state = np.random.get_state()  # create_performance_profile takes no random_state: it
    np.random.seed(BOOTSTRAP_SEED)  # draws from numpy's global generator, restored after
    try:
        point, band = library.create_performance_profile(
            scores, taus, reps=2000, confidence_interval_size=CONFIDENCE)
    finally:
        np.random.set_state(state)
    return point["cell"], band["cell"][0], band["cell"][1]


def cell_summary(cell: Cell, folder: Path, episodes: int = FINAL_EPISODES,
                 walk: Callable[[Path, str, int], dict] = walk_nominal) -> dict:
    """One row of the table: each seed's final speed, success and wall-clock, and over the
    finished seeds the IQM of the speed with its interval."""
    out = {"cell": cell.name, "algo": cell.algo, "env_id": cell.env_id,
           "command": cell.command, "seeds": []}
    if not (Path(folder) / "seeds.json").is_file():
        return {**out, "status": "not run"}
    for seed, d in sorted(seed_dirs_of(folder).items()):
        state = json.loads((d / "state.json").read_text()) if (d / "state.json").is_file() \
            else {}
        row = {"seed": seed, "status": state.get("status", "missing"),
               "timesteps": state.get("timesteps"), "wall_time_s": state.get("wall_time_s")}
        if row["status"] == "finished":
            row.update(final_evaluation(d, cell.env_id, episodes, walk) or {})
        out["seeds"].append(row)
    done = [r for r in out["seeds"] if "speed" in r]
    out["status"] = "finished" if len(done) == len(out["seeds"]) == len(SEEDS) else \
        f"{len(done)} of {len(SEEDS)} seeds finished"
    if out["status"] == "finished":
        v = [r["speed"] for r in done]
        mid, lo, hi = iqm_interval(v)
        out.update(iqm_speed=mid, iqm_speed_ci=[lo, hi], worst_speed=float(min(v)),
                   success_rate=float(np.mean([r["success_rate"] for r in done])),
                   wall_time_s=float(np.median([r["wall_time_s"] for r in done])),
                   timesteps=int(max(r["timesteps"] for r in done)))
    return out


def baselines(env_id: str, path: Optional[Path] = None) -> list[tuple[str, float, float]]:
    """(name, nominal speed, success) of the benchmark's non-learned rows for env_id."""
    from agents.benchmark import BASELINE_TYPES

    path = BENCHMARKS[env_id] if path is None else path
    bench = json.loads(Path(path).read_text())
    kinds = {c["name"]: c["type"] for c in bench["meta"]["controllers"]}
    return [(name, float(conds["nominal"]["speed_mean"]), float(conds["nominal"]["success_rate"]))
            for name, conds in bench["results"].items() if kinds.get(name) in BASELINE_TYPES]


def markdown(cells: list[dict]) -> str:
    lines = ["# Standard algorithms from scratch", "",
             "Built by `python -m agents.algorithms` from the runs' own files (agents/"
             "algorithms.py says how). Speed: the best model of each seed on the benchmark's 30 "
             "nominal episodes, a fall charged as standing still; IQM over the 5 seeds with its "
             "95% stratified bootstrap interval (both by rliable).", ""]
    for env_id in (V0, CONTINUOUS):
        lines += [f"## {env_id}", "",
                  "| algorithm | steps | IQM speed [m/s] | worst seed | success | wall-clock "
                  "a seed [s] | status |", "|---|---|---|---|---|---|---|"]
        for c in (c for c in cells if c["env_id"] == env_id):
            if "iqm_speed" in c:
                lo, hi = c["iqm_speed_ci"]
                lines.append(f"| {c['algo'].upper()} | {c['timesteps']} | {c['iqm_speed']:.3f} "
                             f"[{lo:.3f}, {hi:.3f}] | {c['worst_speed']:.3f} | "
                             f"{c['success_rate']:.2f} | {c['wall_time_s']:.0f} | "
                             f"{c['status']} |")
            else:
                lines.append(f"| {c['algo'].upper()} | | | | | | {c['status']} |")
        lines += ["", "Non-learned rows of the benchmark, nominal:", ""]
        for name, v, s in baselines(env_id):
            lines.append(f"- {name}: {v:.3f} m/s, success {s:.2f}")
        lines += ["", "Commands (RUNS: the --runs folder):", ""]
        lines += [f"- `{c['command']}`" for c in cells if c["env_id"] == env_id]
        lines.append("")
    return "\n".join(lines)


def plot(cells: list[dict], runs: Path, out: Path) -> list[Path]:
    """curves_<env>.png and profiles.png; nothing without matplotlib (the figures extra)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("agents.algorithms: no matplotlib (the figures extra): no plots", file=sys.stderr)
        return []
    written = []
    for env_id, tag in ((V0, "v0"), (CONTINUOUS, "continuous")):
        mine = [c for c in cells if c["env_id"] == env_id and c["status"] == "finished"]
        if not mine:
            continue
        fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
        for c in mine:
            evals = [read_evaluations(d) for d in seed_dirs_of(runs / c["cell"]).values()]
            evals = [e for e in evals if e]
            if not evals:
                continue
            for ax, key in zip(axes, ("timesteps", "wall_time")):
                xs = [np.array([e[key] for e in ev], dtype=float) for ev in evals]
                ys = [np.array([e["speed"] for e in ev], dtype=float) for ev in evals]
                grid = np.linspace(max(x[0] for x in xs), min(x[-1] for x in xs), 40)
                mid, lo, hi = curve_band(xs, ys, grid, statistic=iqm)
                ax.plot(grid, mid, label=c["algo"].upper())
                ax.fill_between(grid, lo, hi, alpha=0.2)
        for ax, label in zip(axes, ("env steps", "wall-clock [s]")):
            ax.set_xlabel(label)
            ax.grid(alpha=0.3)
        axes[0].set_ylabel("evaluation speed [m/s], IQM over seeds")
        axes[0].legend(fontsize=8)
        fig.suptitle(f"{env_id}: from scratch")
        fig.tight_layout()
        fig.savefig(out / f"curves_{tag}.png", dpi=110)
        plt.close(fig)
        written.append(out / f"curves_{tag}.png")
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for ax, env_id in zip(axes, (V0, CONTINUOUS)):
        taus = np.linspace(0.0, 1.4, 141)
        for c in (c for c in cells if c["env_id"] == env_id and c["status"] == "finished"):
            mid, lo, hi = performance_profile([r["speed"] for r in c["seeds"] if "speed" in r],
                                              taus)
            line = ax.step(taus, mid, where="post", label=c["algo"].upper())[0]
            ax.fill_between(taus, lo, hi, step="post", alpha=0.2, color=line.get_color())
        for _, v, _ in baselines(env_id):
            ax.axvline(v, color="grey", lw=0.6, ls=":")
        ax.set_title(env_id, fontsize=9)
        ax.set_xlabel("tau: final nominal speed [m/s]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("fraction of runs with speed > tau")
    axes[0].legend(fontsize=8)
    fig.suptitle("performance profiles (dotted: the benchmark's non-learned rows)")
    fig.tight_layout()
    fig.savefig(out / "profiles.png", dpi=110)
    plt.close(fig)
    return written + [out / "profiles.png"]


def build(runs: Path, out: Path, episodes: int = FINAL_EPISODES,
          walk: Callable[[Path, str, int], dict] = walk_nominal,
          make_plots: bool = True) -> list[dict]:
    from bentknee_gym.runio import atomic_write

    out.mkdir(parents=True, exist_ok=True)
    cells = [cell_summary(c, runs / c.name, episodes, walk) for c in CELLS]
    with atomic_write(out / "table.json") as f:
        json.dump({"episodes": episodes, "seed": FINAL_SEED, "cells": cells}, f, indent=1)
        f.write("\n")
    with atomic_write(out / "table.md") as f:
        f.write(markdown(cells))
    if make_plots:
        plot(cells, runs, out)
    return cells


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m agents.algorithms",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", required=True, help="the folder holding the cells' seeds folders")
    ap.add_argument("--out", default=str(RESULTS_DIR / "algorithms"))
    ap.add_argument("--episodes", type=int, default=FINAL_EPISODES,
                    help="nominal episodes for each seed's final evaluation")
    a = ap.parse_args(argv)
    from agents.evaluation.episodes import MAX_EPISODES

    if not 1 <= a.episodes <= MAX_EPISODES:
        ap.error(f"--episodes must be an integer in [1, {MAX_EPISODES}], got {a.episodes}")
    if not Path(a.runs).is_dir():
        ap.error(f"--runs {a.runs} is not a folder")
    build(Path(a.runs), Path(a.out), a.episodes)
    print((Path(a.out) / "table.md").read_text(), end="")
    return 0


if __name__ == "__main__":
    from bentknee_gym.cli import run_guarded

    sys.exit(run_guarded("python -m agents.algorithms", main, None))
