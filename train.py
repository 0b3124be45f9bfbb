#!/usr/bin/env python
"""train.py: learn a gain schedule and kick timing for the bent-knee walker.

    python train.py                                   # PPO on BentKneeWalker-v0
    python train.py --timesteps 300000 --seed 1 --env-kwargs '{"energy_cost_weight": 3}'
    python train.py --algo sac --env-id BentKneeWalkerContinuous-v0
    python train.py --config my_run.yaml              # the same options in YAML or JSON
    python train.py --resume runs/NAME                # continue from its last checkpoint
    python train.py --seeds 0 1 2 3 4                 # independent seeds in parallel, a summary

Reads top to bottom: 1. the options (a dataclass; the command line is generated from it);
2. the hyperparameters, read from hyperparams/<algo>.yml in RL Baselines3 Zoo's format, keyed
by environment id (the Zoo trains from the same file); 3. validation of both, before anything
is written; 4. main: the run folder, the envs, the model, training (checkpoints, evaluations,
a clean stop on Ctrl-C), the benchmark of the best model; or, with --seeds, this script once
per seed, in parallel processes or on Ray, and their summary. The work of each step is in
agents/learning/ (options, hyperparams, run_folder, experiment, seed_runner), one job a module.

A run folder (runs/<env>__<algo>__s<seed>__<time>/ unless --run-dir) holds config.json (every
option, the hyperparameters, package versions, the command), state.json, the best and the
last model with their VecNormalize statistics, checkpoints/, evaluations.npz and .jsonl,
monitor/, tb/ and benchmark/ (agents/learning/run_folder.py lists them).

Ctrl-C (SIGINT) or SIGTERM: training stops after the current env step, the model, the
VecNormalize statistics (and the replay buffer) are saved as they were at the last completed
update, and the script exits with status 130. --resume continues from the newest checkpoint
with its statistics and step count. The same seed and options give the same learning curve
on the same machine (one torch thread, DummyVecEnv, seeded envs and evaluation episodes).
A bad option exits with status 2 and a one-line message before any folder is created. While
a process writes a run folder it holds an OS lock on RUN/.lock (released on any exit, kill -9
included): a second writer, or a resume of a live run, exits 2 naming that process. Every run
file is replaced atomically, each checkpoint is read back after it is written, and --resume
skips a damaged newest checkpoint for the newest intact one, saying which and why.
"""

from __future__ import annotations

import dataclasses
import shlex
import sys
from dataclasses import dataclass, field

from agents.learning.experiment import make_envs, make_model, setup_process, train
from agents.learning.hyperparams import command_line_reward, load_hyperparams, validate_hyperparams
from agents.learning.options import (STRUCTURAL, OptionError, build_parser, load_config_file,
                                     validate_choices, validate_options)
from agents.learning.run_folder import prepare_run, resume_point, saved_options
from agents.learning.seed_runner import run_seeds
from bentknee_gym._extras import MissingExtra, require
from bentknee_gym.runio import disk_full
from bentknee_gym.solver import TRAINING


# ---------------------------------------------------------------------------------------------
# 1. The options: one field each, its docstring is its --help line
# ---------------------------------------------------------------------------------------------
@dataclass
class Options:
    env_id: str = "BentKneeWalker-v0"
    """Gymnasium id: BentKneeWalker-v0 or BentKneeWalkerContinuous-v0."""
    algo: str = "ppo"
    """ppo, sac, td3 or tqc (sb3-contrib's); reads hyperparams/ALGO.yml."""
    timesteps: int | None = None
    """Total env steps (default: the hyperparams file's n_timesteps, 200000 for PPO on v0)."""
    n_envs: int | None = None
    """Parallel training envs (default: the hyperparams file's n_envs)."""
    vec_env: str = "dummy"
    """dummy (one process) or subproc (one process per env)."""
    seed: int = 0
    """Seed of the model, the training envs and the exploration (>= 0)."""
    env_kwargs: dict = field(default_factory=dict)
    """gym.make arguments as a JSON object, e.g. '{"energy_cost_weight": 3}'."""
    hyperparams_file: str | None = None
    """The hyperparameters file in the Zoo's format (default hyperparams/ALGO.yml), e.g.
    hyperparams/ppo_feedback.yml (the committed policy's recipe)."""
    hyperparams: dict = field(default_factory=dict)
    """Overrides of the hyperparams file's entry as a JSON object, e.g. '{"n_steps": 128}'."""
    sim_tol: float | None = TRAINING.tol
    """DOPRI5 tolerance of the training and evaluation envs, in (0, 0.01] (solver.TRAINING;
    the env's default, solver.ENV's 1e-9, is ~2.4x slower for the same gaits to 1e-4 m; an
    env_kwargs "tol" wins; the benchmark always runs the env's default)."""
    eval_freq: int = 20_000
    """Env steps between evaluations (0: none)."""
    eval_episodes: int = 10
    """Episodes per evaluation, seeds eval_seed .. eval_seed + n - 1 (>= 1; with --select
    worst give 10 a condition, 40 for the main recipe's mix of none, push, ground, mass)."""
    select: str = "mean"
    """Which evaluation keeps the best model: mean (the best mean return) or worst (the best
    worst condition's mean return, the evaluation env's mixed conditions walked in turn)."""
    eval_seed: int = 10_000
    """Seed of the first evaluation episode: every evaluation sees the same episodes."""
    checkpoint_freq: int = 40_000
    """Env steps between checkpoints (0: only at the end)."""
    run_dir: str | None = None
    """The run folder (default runs/<env>__<algo>__s<seed>__<YYYYmmdd-HHMMSS>)."""
    runs_root: str = "runs"
    """Parent of default run folders."""
    torch_threads: int = 1
    """Torch threads (64x64 MLPs: more only add overhead on 2 cores)."""
    progress_bar: bool = True
    """Show a progress bar (true or false)."""
    verbose: int = 0
    """Stable-Baselines3's verbosity, 0 to 2."""
    benchmark: bool = True
    """Benchmark the best model against the baselines at the end (true or false)."""
    benchmark_episodes: int = 30
    """Benchmark episodes per condition (>= 1)."""
    benchmark_seed: int = 1000
    """Seed of the first benchmark episode."""
    seeds: list[int] | None = None
    """Several seeds as independent runs (e.g. --seeds 0 1 2 3 4): each its own run folder
    RUN_DIR/NAME__s<seed> inside the seeds folder --run-dir, a summary beside them."""
    parallel: int | None = None
    """Seeds trained at once (default: the machine's cores)."""
    backend: str = "local"
    """Where --seeds run: local (processes on this machine) or ray (a Ray cluster)."""
    address: str | None = None
    """--backend ray: the cluster's HOST:PORT (default: a local Ray for this command)."""


def resolve_options(argv=None) -> tuple[Options, dict, str | None]:
    """(options, the flags given on the command line, the run folder to resume or None).
    Precedence: defaults < --config FILE < command-line flags; --resume takes the run's saved
    options (the flags may change only what is not STRUCTURAL)."""
    ns = vars(build_parser(Options, __doc__.split("\n\n")[0]).parse_args(argv))
    config = ns.pop("config", None)
    resume = ns.pop("resume", None)
    values = dataclasses.asdict(Options())
    if config:
        values.update(load_config_file(config, Options))
    if resume:
        saved = saved_options(resume)  # a run's config.json, or a seeds folder's seeds.json
        for k, v in ns.items():
            if k in STRUCTURAL and v != saved.get(k):
                raise OptionError(f"--resume: {k} cannot change ({saved.get(k)!r} -> {v!r})")
        values.update({k: v for k, v in saved.items() if k in values})
        values["run_dir"] = str(resume)
    values.update(ns)
    return Options(**values), ns, resume


# ---------------------------------------------------------------------------------------------
# 2. The hyperparameters: hyperparams/<algo>.yml (or --hyperparams-file), --hyperparams on top
# ---------------------------------------------------------------------------------------------
def read_hyperparams(opts: Options) -> dict:
    """The file's entry for the env with the overrides; --timesteps and --n-envs default to
    its n_timesteps and n_envs."""
    hp = command_line_reward(opts, load_hyperparams(opts.env_id, opts.algo, opts.hyperparams,
                                                    opts.hyperparams_file))
    if opts.timesteps is None:
        opts.timesteps = int(hp.get("n_timesteps", 0))
    if opts.n_envs is None:
        opts.n_envs = int(hp.get("n_envs", 1))
    return hp


# ---------------------------------------------------------------------------------------------
# 3. Validation: every option and hyperparameter, before the run folder exists
# ---------------------------------------------------------------------------------------------
def validate(opts: Options, hp: dict) -> None:
    """OptionError naming the first bad option or hyperparameter and its valid range."""
    validate_options(opts)
    validate_hyperparams(opts, hp)


# ---------------------------------------------------------------------------------------------
# 4. main
# ---------------------------------------------------------------------------------------------
def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    command = " ".join(shlex.quote(a) for a in ["train.py", *argv])
    try:
        for module in ("stable_baselines3", "yaml"):
            require(module, "train", "train.py")
        opts, given, resume = resolve_options(argv)
        validate_choices(opts)
        hp = read_hyperparams(opts)
        validate(opts, hp)
        if opts.seeds is not None:
            return run_seeds(opts, given, resume, command)
        run = prepare_run(opts, hp, resume, command)
        setup_process(opts)
        ckpt = resume_point(run, hp, resume, opts)
    except OptionError as e:
        print(f"train.py: error: {e}", file=sys.stderr)
        return 2
    except MissingExtra as e:
        print(f"train.py: {e}", file=sys.stderr)
        return 1

    try:
        venv, eval_env = make_envs(opts, hp, run, ckpt)
        model = make_model(opts, hp, venv, run, ckpt)
        status = train(model, opts, run, eval_env, start_steps=ckpt[0] if ckpt else 0)
        try:
            venv.close()
        except Exception:  # subprocess workers already gone after a terminal Ctrl-C
            pass
        if status == "interrupted":
            print(f"resume with: python train.py --resume {run.dir}", flush=True)
            return 130
        if opts.benchmark:
            from agents.benchmark import benchmark_run

            benchmark_run(opts, run.dir, command)
    except KeyboardInterrupt:  # in a prior's clone, or the benchmark (train() saves itself)
        if run.state.get("status") != "finished":
            run.state["status"] = "interrupted"
            run.write_state()
        print(f"\ntrain.py: interrupted; {run.dir} keeps what was saved: python train.py "
              f"--resume {run.dir}", file=sys.stderr)
        return 130
    except OSError as e:
        if not disk_full(e):
            raise
        # every file is renamed into place: the newest checkpoint on disk is whole
        print(f"train.py: error: {e.strerror} writing {run.dir}: free some space, then "
              f"python train.py --resume {run.dir}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
