"""The run folder: config.json (every option, the hyperparameters, versions), state.json, the
lock a writer holds, the model files and checkpoints, and the checkpoint a resume starts from.

A run folder (runs/<env>__<algo>__s<seed>__<time>/ unless --run-dir) holds:
  config.json                  every option, the hyperparameters, package versions, command
  state.json                   status (running / finished / interrupted), steps, best eval
  best_model.zip, best_vecnormalize.{pkl,npz}   the best model by evaluation return
  last_model.zip, last_vecnormalize.{pkl,npz}   the model when training ended or was interrupted
  checkpoints/model_<N>_steps.zip (+ model_vecnormalize_<N>_steps.{pkl,npz}, replay_buffer.pkl)
  (the .pkl is what a resume restores; the .npz, its observation statistics as plain arrays,
  is what the loader reads: nothing of a run folder is unpickled to benchmark or watch it)
  evaluations.npz, evaluations.jsonl        every evaluation (returns, speed, success, cost)
  monitor/<i>.monitor.csv      training episodes;   tb/   TensorBoard logs
  benchmark/benchmark.{json,md,png}         the benchmark of the best model (unless --no-benchmark)

While a process writes a run folder it holds an OS lock on RUN/.lock (released on any exit,
kill -9 included): a second writer, or a resume of a live run, exits 2 naming that process.
Every run file is replaced atomically, each checkpoint is read back after it is written, and
a resume skips a damaged newest checkpoint for the newest intact one, saying which and why.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import json
import os
import platform
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from agents.learning.options import OptionError, env_kwargs_of
from bentknee_gym.runio import (ObsStats, RunLock, RunLockedError, atomic_write,
                               checkpoint_problem, newest_intact_checkpoint, zip_mismatch)

SEEDS_FILE = "seeds.json"  # what makes a folder a seeds folder (agents.learning.seed_runner)


def selection_score(evaluation: dict) -> float:
    """What the kept model (best_model.zip) is chosen by: an evaluation's "score" (train.py
    --select), or its mean return for evaluations written before "score" existed."""
    return evaluation.get("score", evaluation["mean_return"])


@dataclass
class Run:
    dir: Path
    config: dict
    state: dict
    resumed: bool
    lock: RunLock  # held until the process exits: a second writer is refused
    pending_resume: dict | None = None  # what record_resume writes to config.json

    @property
    def ckpt_dir(self) -> Path:
        return self.dir / "checkpoints"

    def write_state(self) -> None:
        write_json(self.dir / "state.json", self.state)


def write_json(path: Path, data: dict) -> None:
    with atomic_write(path) as f:
        json.dump(data, f, indent=2, default=str)
        f.write("\n")


def save_replacing(save, path: Path) -> None:
    """save(tmp) then rename onto path, so a kill mid-write leaves the old file, never a torn
    one (SB3 writes its zips and pickles in place)."""
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    try:
        save(str(tmp))
    except BaseException:  # e.g. a full disk: no torn temporary left behind
        tmp.unlink(missing_ok=True)
        raise
    os.replace(tmp, path)


def read_json(path: Path, default=None):
    if not path.is_file():
        return default
    with open(path) as f:
        return json.load(f)


def saved_options(resume: str) -> dict:
    """The options a run folder (or a seeds folder: its options, all seeds) was started with;
    OptionError if it is neither."""
    cfg = Path(resume) / "config.json"
    if (Path(resume) / SEEDS_FILE).is_file():
        cfg = Path(resume) / SEEDS_FILE
    elif not cfg.is_file():
        raise OptionError(f"--resume {resume}: no config.json there")
    with open(cfg) as f:
        saved = json.load(f)["options"]
    # Runs before the hyperparams files recorded normalize as an option (always true).
    if saved.get("normalize", True) is not True:
        raise OptionError(f"--resume {resume}: a run without normalization cannot resume "
                          f"here (normalize is a hyperparameter now)")
    return saved


def prepare_run(opts, hp: dict, resume: str | None, command: str) -> Run:
    """The run folder, locked, with its config.json written (a resume appends to it)."""
    import gymnasium as gym
    import stable_baselines3 as sb3
    import torch

    import bentknee_gym

    if opts.run_dir is None:
        stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
        opts.run_dir = str(Path(opts.runs_root) / f"{opts.env_id}__{opts.algo}__s{opts.seed}"
                                                  f"__{stamp}")
    run_dir = Path(opts.run_dir)
    try:
        lock = RunLock(run_dir).acquire()
    except RunLockedError as e:
        raise OptionError(f"--{'resume' if resume else 'run-dir'}: {e}") from None
    if not resume and (run_dir / "state.json").is_file():
        lock.release()
        raise OptionError(f"--run-dir {run_dir} already holds a run: --resume it or choose "
                          f"another --run-dir")
    (run_dir / "checkpoints").mkdir(parents=True, exist_ok=True)
    versions = {"bentknee_gym": bentknee_gym.__version__, "stable_baselines3": sb3.__version__,
                "torch": torch.__version__, "gymnasium": gym.__version__,
                "numpy": np.__version__, "python": platform.python_version()}
    options = dataclasses.asdict(opts)
    config = read_json(run_dir / "config.json") if resume else None
    if config is None:
        config = {"options": options, "hyperparams": hp, "versions": versions,
                  "command": command, "created": _dt.datetime.now().isoformat(timespec="seconds"),
                  "algo": opts.algo, "env_id": opts.env_id, "seed": opts.seed,
                  "env_kwargs": opts.env_kwargs, "timesteps": opts.timesteps,
                  "name": run_dir.name, "host": platform.node(),
                  # what bentknee_gym.policies reads to know that statistics must come along
                  "normalize": bool(hp.get("normalize", False))}
        config["env_kwargs_effective"] = env_kwargs_of(opts)
        write_json(run_dir / "config.json", config)
        pending = None
    else:  # recorded by record_resume, once a checkpoint is chosen
        pending = {"options": options, "command": command, "versions": versions,
                   "at": _dt.datetime.now().isoformat(timespec="seconds")}
    return Run(run_dir, config, read_json(run_dir / "state.json", {}) or {}, bool(resume), lock,
               pending)


def record_resume(run: Run, opts) -> None:
    """config.json's record of this resume: its options (e.g. a longer --timesteps) and a
    'resumed' entry; written only once resume_point has chosen where to start, so that a
    resume that ends in an error leaves config.json as it was."""
    pending, run.pending_resume = run.pending_resume, None
    if pending is None:
        return
    run.config["options"] = pending.pop("options")
    run.config["timesteps"] = opts.timesteps
    run.config.setdefault("resumed", []).append(pending)
    run.config["env_kwargs_effective"] = env_kwargs_of(opts)
    write_json(run.dir / "config.json", run.config)


def find_checkpoint(folder: Path, stats_needed: bool, fits=None):
    """The newest intact checkpoint that fits (see newest_intact_checkpoint): (steps, model
    zip, statistics or None), or None. A damaged newer one (a truncated zip or statistics
    file), or one of another algorithm or environment, is skipped, saying which and why."""
    found = newest_intact_checkpoint(folder, stats_needed, fits)
    if found is None:
        return None
    steps, model_zip, stats, skipped = found
    for p, why in skipped:
        print(f"--resume: skipping checkpoint {p.name}: {why}", file=sys.stderr)
    if model_zip is None:
        raise OptionError(f"--resume: no checkpoint in {folder} is intact and of this run")
    return steps, model_zip, stats


def resume_point(run: Run, hp: dict, resume: str | None, opts):
    """find_checkpoint's answer for a resume (None for a new run, or a resume of a run that
    has no checkpoint yet: it starts from scratch, saying so). A checkpoint must be of the
    run's algorithm and env's spaces, read from its zip's data JSON (nothing unpickled)."""
    if not resume:
        return None
    import gymnasium as gym

    import bentknee_gym  # noqa: F401  (registers the environments)

    env = gym.make(opts.env_id, **env_kwargs_of(opts))
    try:
        spaces = env.observation_space, env.action_space
    finally:
        env.close()
    ckpt = find_checkpoint(run.ckpt_dir, bool(hp.get("normalize")),
                           lambda data: zip_mismatch(data, opts.algo, *spaces))
    if ckpt is None:
        print(f"--resume {resume}: no checkpoint yet, starting the run from scratch",
              file=sys.stderr)
    record_resume(run, opts)
    return ckpt


def save_vecnormalize(model, path: Path) -> Path | None:
    """The VecNormalize pickle at path (what a resume restores, return statistics too) and
    its observation statistics as plain arrays beside it (path with .npz: what the loader
    reads without unpickling)."""
    vn = model.get_vec_normalize_env()
    if vn is None:
        return None
    save_replacing(vn.save, path)
    ObsStats.from_vecnormalize(vn).save(path.with_suffix(".npz"))
    return path


def save_model(model, path: Path) -> None:
    save_replacing(model.save, path)


def save_checkpoint(model, run: Run) -> Path:
    steps = model.num_timesteps
    path = run.ckpt_dir / f"model_{steps}_steps.zip"
    save_model(model, path)
    stats = save_vecnormalize(model, run.ckpt_dir / f"model_vecnormalize_{steps}_steps.pkl")
    if hasattr(model, "replay_buffer"):
        save_replacing(model.save_replay_buffer, run.ckpt_dir / "replay_buffer.pkl")
    problem = checkpoint_problem(path, stats)  # read back now, not first at a resume
    if problem is not None:
        print(f"warning: checkpoint {path.name} reads back damaged: {problem}", file=sys.stderr)
    return path
