"""--seeds: independent runs of the same options, in parallel processes or on Ray, and their
summary (agents.learning.seeds).

Each seed is train.py run again as a separate process with --seed S --run-dir SEEDS/NAME__sS,
so its folder is exactly a single run's (lock, checkpoints, resume, benchmark) and a killed
seed is resumed by itself. The parent only schedules them and writes SEEDS_FILE (the options
and the seeds' folders) and agents.learning.seeds' summary from their evaluation files.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import os
import sys
from pathlib import Path

from agents.learning.hyperparams import ROOT
from agents.learning.options import STRUCTURAL, OptionError, as_flags
from agents.learning.parent_watch import PARENT_ENV
from agents.learning.run_folder import SEEDS_FILE, read_json, write_json
from bentknee_gym import _reaper
from bentknee_gym._extras import require
from bentknee_gym.runio import RunLock, RunLockedError

TRAIN_PY = ROOT / "train.py"  # what each seed runs (run by path: this package never imports it)
SEEDS_ONLY = ("seeds", "parallel", "backend", "address", "run_dir", "runs_root", "seed")


def seed_commands(opts, given: dict, seeds_dir: Path, runs: dict) -> dict[int, list]:
    """The command of each seed that has not finished: a fresh run, or --resume of its folder
    with the flags given now that a resume may change (e.g. a longer --timesteps)."""
    defaults = dataclasses.asdict(type(opts)())
    common = {k: v for k, v in dataclasses.asdict(opts).items()
              if k not in SEEDS_ONLY and v != defaults[k]}
    common["progress_bar"] = False  # the seeds share one terminal: their logs say the progress
    later = {k: v for k, v in given.items() if k not in SEEDS_ONLY and k not in STRUCTURAL}
    later["progress_bar"] = False
    cmds = {}
    for s in opts.seeds:
        d = seeds_dir / runs[str(s)]
        state = read_json(d / "state.json", {}) or {}
        done = state.get("status") == "finished" and (
            not opts.benchmark or (d / "benchmark" / "benchmark.json").is_file())
        if done:
            continue
        if (d / "config.json").is_file():
            cmds[s] = [sys.executable, str(TRAIN_PY), "--resume", str(d), *as_flags(later)]
        else:
            cmds[s] = [sys.executable, str(TRAIN_PY),
                       *as_flags({**common, "seed": s, "run_dir": str(d)})]
    return cmds


def run_command(cmd: list, log: str) -> int:
    """One seed's process, its output to its log; the exit status. The seed ends itself if
    the process running this dies (agents.learning.parent_watch)."""
    import subprocess

    env = {**os.environ, PARENT_ENV: str(os.getpid())}
    with open(log, "a") as f:
        return subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, cwd=ROOT,
                              env=env).returncode


def run_local(cmds: dict, logs: dict, parallel: int) -> dict[int, int]:
    """At most `parallel` seeds at once as child processes; Ctrl-C reaches them through the
    terminal's process group and each saves itself (exit 130)."""
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=parallel) as pool:
        futures = {s: pool.submit(run_command, c, logs[s]) for s, c in cmds.items()}
        try:
            return {s: f.result() for s, f in futures.items()}
        except KeyboardInterrupt:  # the children had the same SIGINT: wait while they save
            print("\nSIGINT: every seed is saving itself", file=sys.stderr, flush=True)
            return {s: f.result() for s, f in futures.items()}


def run_ray(cmds: dict, logs: dict, parallel: int, address: str | None) -> dict[int, int]:
    """One Ray task per seed (1 CPU each: a run uses one core). The workers run this clone's
    train.py at the same path and write the same run folders: on a cluster, a clone at the
    same path on a filesystem every node shares."""
    require("ray", "ray", "train.py --backend ray")
    import ray

    # The task travels by value, as it did when it was train.py's own function: a worker
    # needs only subprocess, not this package (whose import would import the simulator).
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    reaper = None
    if address:
        ray.init(address=address, log_to_driver=False)
    else:
        ray.init(num_cpus=parallel, include_dashboard=False, log_to_driver=False)
        reaper = _reaper.start()  # a kill -9 of this process takes the local Ray and seeds
    try:
        task = ray.remote(num_cpus=1)(run_command)
        refs = {s: task.remote(c, logs[s]) for s, c in cmds.items()}
        return {s: ray.get(r) for s, r in refs.items()}
    finally:
        ray.shutdown()
        _reaper.stop(reaper)


def run_seeds(opts, given: dict, resume: str | None, command: str) -> int:
    """Train every seed (or, resuming, every unfinished one), then write the summary; the exit
    status (130 if every unfinished seed was interrupted)."""
    from agents.learning import seeds as seeds_summary

    if opts.run_dir is None:
        stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
        opts.run_dir = str(Path(opts.runs_root) / f"{opts.env_id}__{opts.algo}__seeds__{stamp}")
    seeds_dir = Path(opts.run_dir)
    try:
        lock = RunLock(seeds_dir).acquire()
    except RunLockedError as e:
        raise OptionError(f"--{'resume' if resume else 'run-dir'}: {e}") from None
    try:
        meta = read_json(seeds_dir / SEEDS_FILE)
        if meta is not None and not resume:
            raise OptionError(f"--run-dir {seeds_dir} already holds seeds: --resume it or "
                              f"choose another --run-dir")
        if meta is None:
            meta = {"options": dataclasses.asdict(opts), "command": command,
                    "created": _dt.datetime.now().isoformat(timespec="seconds"),
                    "runs": {str(s): f"{seeds_dir.name}__s{s}" for s in opts.seeds}}
        else:
            meta.setdefault("resumed", []).append(command)
        write_json(seeds_dir / SEEDS_FILE, meta)
        cmds = seed_commands(opts, given, seeds_dir, meta["runs"])
        logs = {s: str(seeds_dir / f"{meta['runs'][str(s)]}.log") for s in cmds}
        parallel = opts.parallel or os.cpu_count() or 1
        print(f"seeds folder {seeds_dir}: {len(cmds)} of {len(opts.seeds)} seeds to train, "
              f"{parallel} at once on {opts.backend}; logs {seeds_dir}/*.log", flush=True)
        if opts.backend == "ray":
            status = run_ray(cmds, logs, parallel, opts.address)
        else:
            status = run_local(cmds, logs, parallel)
        summary = seeds_summary.write_summary(seeds_dir, seeds_summary.seed_dirs_of(seeds_dir))
    finally:
        lock.release()
    print(seeds_summary.markdown(summary), end="")
    failed = {s: rc for s, rc in status.items() if rc != 0}
    if failed:
        print(f"seeds that did not finish (exit status): {failed}; continue them with: "
              f"python train.py --resume {seeds_dir}", file=sys.stderr)
        return 130 if all(rc == 130 for rc in failed.values()) else 1
    print(f"wrote {seeds_dir}/summary.json, summary.md, learning_curves.png", flush=True)
    return 0
