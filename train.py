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
is written; 4. prepare_run: the run folder; 5. make_envs; 6. make_model; 7. the callbacks:
checkpoints, evaluation, Ctrl-C; 8. train; 9. benchmark; 10. seeds: this script once per seed,
in parallel processes or on Ray, and agents.learning.seeds' summary; 11. main.

A run folder (runs/<env>__<algo>__s<seed>__<time>/ unless --run-dir) holds:
  config.json                  every option, the hyperparameters, package versions, command
  state.json                   status (running / finished / interrupted), steps, best eval
  best_model.zip, best_vecnormalize.pkl     the best model by evaluation return
  last_model.zip, last_vecnormalize.pkl     the model when training ended or was interrupted
  checkpoints/model_<N>_steps.zip (+ model_vecnormalize_<N>_steps.pkl, replay_buffer.pkl)
  evaluations.npz, evaluations.jsonl        every evaluation (returns, speed, success, cost)
  monitor/<i>.monitor.csv      training episodes;   tb/   TensorBoard logs
  benchmark/benchmark.{json,md,png}         the benchmark of the best model (unless --no-benchmark)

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

import argparse
import ast
import copy
import dataclasses
import datetime as _dt
import json
import math
import os
import platform
import shlex
import signal
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bentknee_gym._extras import MissingExtra, require
from bentknee_gym.runio import (RunLock, RunLockedError, atomic_write, checkpoint_problem,
                               newest_intact_checkpoint)
from bentknee_gym.solver import TRAINING

ROOT = Path(__file__).resolve().parent
HYPERPARAMS_DIR = ROOT / "hyperparams"
ALGOS = ("ppo", "sac", "td3")
ENV_IDS = ("BentKneeWalker-v0", "BentKneeWalkerContinuous-v0")  # bentknee_gym.envs.ENV_IDS


# ---------------------------------------------------------------------------------------------
# 1. The options: one field each, its docstring is its --help line
# ---------------------------------------------------------------------------------------------
@dataclass
class Options:
    env_id: str = "BentKneeWalker-v0"
    """Gymnasium id: BentKneeWalker-v0 or BentKneeWalkerContinuous-v0."""
    algo: str = "ppo"
    """ppo, sac or td3 (sac and td3 are for the continuous env); reads hyperparams/ALGO.yml."""
    timesteps: int | None = None
    """Total env steps (default: the hyperparams file's n_timesteps, 300000 for PPO on v0)."""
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
    """Episodes per evaluation, seeds eval_seed .. eval_seed + n - 1 (>= 1)."""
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


# Options that fix what a run is: --resume refuses to change them.
STRUCTURAL = ("env_id", "algo", "n_envs", "env_kwargs", "hyperparams_file", "hyperparams",
              "seed", "sim_tol", "seeds")
SEEDS_FILE = "seeds.json"  # what makes a folder a seeds folder (section 11)
# Keys of RL Baselines3 Zoo's format that are not the algorithm's own arguments.
ZOO_KEYS = ("n_envs", "n_timesteps", "normalize", "policy", "policy_kwargs", "noise_type",
            "noise_std", "callback", "env_wrapper")
# What the hyperparams files may name under the Zoo's "callback" and "env_wrapper" keys
# (train.py imports nothing else by name): agents/learning/priors.py's priors (the action mean at a
# frontier action, behaviour clones of the linear feedback or of a kick profile), its
# start-state curriculum (training envs only), its training reward and its training
# disturbances.
NAMED = {"callback": ("agents.learning.priors.ActionMeanPrior",
                      "agents.learning.clones.CloneFeedback",
                      "agents.learning.clones.KickProfileClone",
                      "agents.learning.clones.CloneProfileFeedback"),
         "env_wrapper": ("agents.learning.priors.GaitStarts",
                         "agents.learning.priors.TrainingReward",
                         "agents.learning.priors.TrainingDisturbances")}


class OptionError(ValueError):
    """A user's mistake in an option: printed as one line, exit status 2."""


def field_docs(cls) -> dict[str, str]:
    """The docstring under each field of a dataclass, joined to one line."""
    tree = ast.parse(Path(__file__).read_text())
    node = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == cls.__name__)
    docs, last = {}, None
    for stmt in node.body:
        if isinstance(stmt, ast.AnnAssign):
            last = stmt.target.id
        elif last and isinstance(stmt, ast.Expr) and isinstance(stmt.value, ast.Constant):
            docs[last] = " ".join(stmt.value.value.split())
            last = None
    return docs


def _json_object(s: str) -> dict:
    try:
        v = json.loads(s)
    except json.JSONDecodeError as e:
        raise argparse.ArgumentTypeError(f"not valid JSON: {s!r} ({e})") from None
    if not isinstance(v, dict):
        raise argparse.ArgumentTypeError(f"expected a JSON object, got {s!r}")
    return v


def _bool(s: str) -> bool:
    if s.lower() in ("1", "true", "yes", "on"):
        return True
    if s.lower() in ("0", "false", "no", "off"):
        return False
    raise argparse.ArgumentTypeError(f"expected true or false, got {s!r}")


def _optional(convert):
    def optional(s: str):
        return None if s.lower() == "none" else convert(s)

    optional.__name__ = convert.__name__  # argparse names the type in its error message
    return optional


def _converter(f: dataclasses.Field):
    """argparse's type for a field, from its annotation (a string: postponed annotations)."""
    base = {"bool": _bool, "int": int, "float": float, "dict": _json_object, "str": str,
            "list[int]": int}
    kind = f.type.split("|")[0].strip()
    return _optional(base[kind]) if "None" in f.type else base[kind]


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors: usage and one line, exit 2
        self.print_usage(sys.stderr)
        self.exit(2, f"train.py: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="train.py", description=__doc__.split("\n\n")[0],
                 argument_default=argparse.SUPPRESS)
    docs = field_docs(Options)
    for f in dataclasses.fields(Options):
        default = f.default_factory() if f.default is dataclasses.MISSING else f.default
        meta = {"dict": "JSON", "bool": "BOOL", "int": "N", "float": "X"}.get(
            f.type.split("|")[0].strip())
        nargs = "+" if f.type.startswith("list") else None  # --seeds 0 1 2
        ap.add_argument("--" + f.name.replace("_", "-"), type=_converter(f), metavar=meta,
                        nargs=nargs,
                        help=(docs[f.name] + ("" if default is None else f" (default {default})"))
                        .replace("%", "%%"))
    ap.add_argument("--no-benchmark", dest="benchmark", action="store_false",
                    help="the same as --benchmark false")
    ap.add_argument("--config", metavar="FILE",
                    help="YAML or JSON of these options (keys as the long flags, - or _), or a "
                         "run's config.json")
    ap.add_argument("--resume", metavar="RUN_DIR", help="continue a run from its newest checkpoint "
                    "(a seeds folder: every seed that has not finished)")
    return ap


def load_config_file(path: str) -> dict:
    """The options of a YAML or JSON file (or of a run's config.json): OptionError if unusable."""
    try:
        text = Path(path).read_text()
    except OSError as e:
        raise OptionError(f"--config {path}: cannot read it ({e.strerror})") from None
    try:
        if path.endswith((".yaml", ".yml")):
            import yaml

            data = yaml.safe_load(text) or {}
        else:
            data = json.loads(text)
    except Exception as e:  # yaml's and json's parse errors have no common base
        first = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise OptionError(f"--config {path}: not valid {'YAML' if 'yaml' in path else 'JSON'} "
                          f"({first})") from None
    if not isinstance(data, dict):
        raise OptionError(f"--config {path}: expected a mapping of options")
    if "options" in data:  # a run's config.json works as a config too (not its folder)
        data = {k: v for k, v in data["options"].items() if k != "run_dir"}
    # Runs before the hyperparams files recorded normalize as an option (always true, as
    # the files' normalize is): accept that, refuse anything else.
    if data.get("normalize", True) is not True:
        raise OptionError(f"--config {path}: normalize is a hyperparameter now: "
                          f"--hyperparams '{{\"normalize\": false}}'")
    data.pop("normalize", None)
    known = {f.name for f in dataclasses.fields(Options)}
    out = {}
    for k, v in data.items():
        key = str(k).replace("-", "_")
        if key not in known:
            raise OptionError(f"--config {path}: unknown option {k!r} (known: "
                              f"{', '.join(sorted(known))})")
        out[key] = v
    return out


def resolve_options(argv=None) -> tuple[Options, dict, str | None]:
    """(options, the flags given on the command line, the run folder to resume or None).
    Precedence: defaults < --config FILE < command-line flags; --resume takes the run's saved
    options (the flags may change only what is not STRUCTURAL)."""
    ns = vars(build_parser().parse_args(argv))
    config = ns.pop("config", None)
    resume = ns.pop("resume", None)
    values = dataclasses.asdict(Options())
    if config:
        values.update(load_config_file(config))
    if resume:
        cfg = Path(resume) / "config.json"
        if (Path(resume) / SEEDS_FILE).is_file():  # a seeds folder: its options, all seeds
            cfg = Path(resume) / SEEDS_FILE
        elif not cfg.is_file():
            raise OptionError(f"--resume {resume}: no config.json there")
        with open(cfg) as f:
            saved = json.load(f)["options"]
        if saved.get("normalize", True) is not True:  # see load_config_file
            raise OptionError(f"--resume {resume}: a run without normalization cannot resume "
                              f"here (normalize is a hyperparameter now)")
        for k, v in ns.items():
            if k in STRUCTURAL and v != saved.get(k):
                raise OptionError(f"--resume: {k} cannot change ({saved.get(k)!r} -> {v!r})")
        values.update({k: v for k, v in saved.items() if k in values})
        values["run_dir"] = str(resume)
    values.update(ns)
    return Options(**values), ns, resume


# ---------------------------------------------------------------------------------------------
# 2. The hyperparameters: hyperparams/<algo>.yml, RL Baselines3 Zoo's format
# ---------------------------------------------------------------------------------------------
def load_hyperparams(env_id: str, algo: str, overrides: dict, file: str | None = None) -> dict:
    """The file's entry for env_id with the overrides applied (OptionError if there is none).
    file: --hyperparams-file (default hyperparams/ALGO.yml)."""
    import yaml

    path = HYPERPARAMS_DIR / f"{algo}.yml" if file is None else Path(file)
    if not path.is_absolute() and not path.exists() and (ROOT / path).exists():
        path = ROOT / path  # hyperparams/x.yml from another folder than the clone
    try:
        with open(path) as f:
            table = yaml.safe_load(f) or {}
    except OSError as e:
        raise OptionError(f"--hyperparams-file {file}: cannot read it ({e.strerror})") from None
    except yaml.YAMLError:
        raise OptionError(f"--hyperparams-file {file}: not a YAML file") from None
    if not isinstance(table, dict) or env_id not in table:
        name = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path
        raise OptionError(f"--algo {algo}: {name} has no entry for {env_id} "
                          f"(entries: {', '.join(sorted(table) if isinstance(table, dict) else [])})")
    hp = {**table[env_id], **copy.deepcopy(overrides)}
    if isinstance(hp.get("policy_kwargs"), str):
        hp["policy_kwargs"] = parse_dict_call(hp["policy_kwargs"], "policy_kwargs")
    return hp


def parse_dict_call(text: str, name: str) -> dict:
    """The Zoo writes policy_kwargs as Python, "dict(net_arch=[64, 64])", and eval()s it; here
    only dict(...) of literal values is accepted, read without running anything."""
    try:
        call = ast.parse(text, mode="eval").body
        if not (isinstance(call, ast.Call) and isinstance(call.func, ast.Name)
                and call.func.id == "dict" and not call.args):
            raise ValueError
        return {kw.arg: ast.literal_eval(kw.value) for kw in call.keywords}
    except (SyntaxError, ValueError):
        raise OptionError(f"{name} must be dict(key=literal, ...), got {text!r}") from None


def named(hp: dict, key: str) -> list[tuple[Any, dict]]:
    """The hyperparams' "callback" or "env_wrapper" entry in the Zoo's notation (a name,
    {name: kwargs}, or a list of them) as (class, kwargs); OptionError outside NAMED[key]."""
    import importlib

    entries = hp.get(key) or []
    entries = entries if isinstance(entries, list) else [entries]
    out = []
    for entry in entries:
        name, kwargs = (next(iter(entry.items())) if isinstance(entry, dict) and len(entry) == 1
                        else (entry, {}))
        if name not in NAMED[key] or not isinstance(kwargs, dict):
            raise OptionError(f"--hyperparams: {key} must be one of {', '.join(NAMED[key])} "
                              f"(optionally {{name: {{kwargs}}}}), got {entry!r}")
        if str(ROOT) not in sys.path:
            sys.path.insert(0, str(ROOT))  # agents/ lives beside train.py, not in the package
        module, cls = name.rsplit(".", 1)
        out.append((getattr(importlib.import_module(module), cls), kwargs))
    return out


def make_callbacks(hp: dict) -> list:
    """The action-mean priors the hyperparams name (OptionError for bad arguments)."""
    try:
        return [cls(**kw) for cls, kw in named(hp, "callback")]
    except (TypeError, ValueError, FileNotFoundError) as e:
        raise OptionError(f"--hyperparams: callback: {e}") from None


def command_line_reward(opts: Options, hp: dict) -> dict:
    """--env-kwargs energy_cost_weight beats the file's TrainingReward wrapper (flags beat
    files, as for every option): the wrapper is dropped from the run's hyperparameters, and
    the run says so."""
    wrappers = hp.get("env_wrapper") or []
    wrappers = wrappers if isinstance(wrappers, list) else [wrappers]
    keep = [w for w in wrappers if "agents.learning.priors.TrainingReward" not in
            (w if isinstance(w, dict) else {w: None})]
    if "energy_cost_weight" in opts.env_kwargs and len(keep) < len(wrappers):
        print(f"--env-kwargs energy_cost_weight {opts.env_kwargs['energy_cost_weight']} "
              f"replaces the hyperparams' agents.learning.priors.TrainingReward", file=sys.stderr)
        hp = {**hp, "env_wrapper": keep}
    return hp


def wrap_env(hp: dict, evaluation: bool = False):
    """The env wrappers the hyperparams name, as one function of an env (or None). The
    evaluation env takes only those that shape the reward (EVALUATION true), not the
    start-state curriculum: evaluations start as the benchmark does."""
    wrappers = [(cls, kw) for cls, kw in named(hp, "env_wrapper")
                if not evaluation or getattr(cls, "EVALUATION", False)]
    if not wrappers:
        return None

    def wrap(env):
        for cls, kw in wrappers:
            env = cls(env, **kw)
        return env

    return wrap


def schedule(v):
    """The Zoo's notation: "lin_0.001" decays linearly from 0.001 to 0 over the run."""
    if isinstance(v, str) and v.startswith("lin_"):
        v0 = float(v[4:])
        return lambda progress_remaining: progress_remaining * v0
    return v


# ---------------------------------------------------------------------------------------------
# 3. Validation: every option and hyperparameter, before the run folder exists
# ---------------------------------------------------------------------------------------------
def _integer(name: str, v: Any, lo: int, hi: float = math.inf) -> None:
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        rng = f">= {lo}" if hi == math.inf else f"in [{lo}, {hi}]"
        raise OptionError(f"--{name.replace('_', '-')} must be an integer {rng}, got {v!r}")


def validate_choices(opts: Options) -> None:
    """What choosing the hyperparameters needs: OptionError unless it is valid."""
    if opts.env_id not in ENV_IDS:
        raise OptionError(f"--env-id must be one of {', '.join(ENV_IDS)}, got {opts.env_id!r}")
    if opts.algo not in ALGOS:
        raise OptionError(f"--algo must be one of {', '.join(ALGOS)}, got {opts.algo!r}")
    for name in ("env_kwargs", "hyperparams"):
        if not isinstance(getattr(opts, name), dict):
            raise OptionError(f"--{name.replace('_', '-')} must be a JSON object, "
                              f"got {getattr(opts, name)!r}")


def validate(opts: Options, hp: dict) -> None:
    """OptionError naming the first bad option or hyperparameter and its valid range."""
    if opts.vec_env not in ("dummy", "subproc"):
        raise OptionError(f"--vec-env must be dummy or subproc, got {opts.vec_env!r}")
    for name, lo, hi in (("timesteps", 1, math.inf), ("n_envs", 1, math.inf),
                         ("seed", 0, 2**32 - 1), ("eval_freq", 0, math.inf),
                         ("eval_episodes", 1, math.inf), ("eval_seed", 0, 2**32 - 1),
                         ("checkpoint_freq", 0, math.inf), ("torch_threads", 1, math.inf),
                         ("verbose", 0, 2), ("benchmark_episodes", 1, math.inf),
                         ("benchmark_seed", 0, 2**32 - 1)):
        _integer(name, getattr(opts, name), lo, hi)
    if opts.sim_tol is not None:
        t = opts.sim_tol
        if isinstance(t, bool) or not isinstance(t, (int, float)) or not 0 < t <= 1e-2:
            raise OptionError(f"--sim-tol must be a number in (0, 0.01] or none, got {t!r}")
    if opts.seeds is not None:
        if not isinstance(opts.seeds, list) or not opts.seeds:
            raise OptionError(f"--seeds must be one or more integers >= 0, got {opts.seeds!r}")
        for s in opts.seeds:
            _integer("seeds", s, 0, 2**32 - 1)
        if len(set(opts.seeds)) != len(opts.seeds):
            raise OptionError(f"--seeds must be distinct, got {opts.seeds!r}")
    if opts.parallel is not None:
        _integer("parallel", opts.parallel, 1)
    if opts.backend not in ("local", "ray"):
        raise OptionError(f"--backend must be local or ray, got {opts.backend!r}")
    if opts.address is not None and opts.backend != "ray":
        raise OptionError("--address is for --backend ray")
    for name in ("progress_bar", "benchmark"):
        if not isinstance(getattr(opts, name), bool):
            raise OptionError(f"--{name.replace('_', '-')} must be true or false, "
                              f"got {getattr(opts, name)!r}")
    for key in ("n_timesteps", "n_envs"):
        if key in opts.hyperparams:
            raise OptionError(f"--hyperparams: {key} is set with --"
                              f"{'timesteps' if key == 'n_timesteps' else 'n-envs'}")
    # The algorithm's own arguments are the valid hyperparameters (and the Zoo's keys).
    import inspect

    from stable_baselines3 import PPO, SAC, TD3

    cls = {"ppo": PPO, "sac": SAC, "td3": TD3}[opts.algo]
    valid = set(inspect.signature(cls.__init__).parameters) - {"self", "env", "seed", "device",
                                                                "verbose", "tensorboard_log"}
    valid = {v for v in valid if not v.startswith("_")} | set(ZOO_KEYS)
    unknown = sorted(set(hp) - valid)
    if unknown:
        raise OptionError(f"--hyperparams: unknown key(s) {', '.join(unknown)} for "
                          f"{opts.algo} (valid: {', '.join(sorted(valid))})")
    if opts.algo != "td3" and ("noise_type" in hp or "noise_std" in hp):
        raise OptionError(f"--hyperparams: noise_type and noise_std are for td3, not {opts.algo}")
    if hp.get("noise_type", "normal") != "normal":
        raise OptionError(f"--hyperparams: noise_type must be normal, got {hp['noise_type']!r}")
    if make_callbacks(hp) and opts.algo != "ppo":
        raise OptionError(f"--hyperparams: callback (an action-mean prior) is for ppo, not "
                          f"{opts.algo}")
    # The environment validates its own arguments: make one (it finds no gait until reset).
    import gymnasium as gym

    import bentknee_gym  # noqa: F401  (registers the environments)

    try:
        env = gym.make(opts.env_id, **env_kwargs_of(opts))
    except (TypeError, ValueError) as e:
        msg = str(e).split(" was raised from the environment creator")[0]
        raise OptionError(f"--env-kwargs: {msg}") from None
    try:
        wrap = wrap_env(hp)
        if wrap is not None:
            wrap(env)

    except (TypeError, ValueError, FileNotFoundError) as e:
        raise OptionError(f"--hyperparams: env_wrapper: {e}") from None
    finally:
        env.close()


def env_kwargs_of(opts: Options) -> dict:
    """The training and evaluation envs' arguments: env_kwargs, with --sim-tol as "tol"."""
    kw = dict(opts.env_kwargs)
    if opts.sim_tol is not None:
        kw.setdefault("tol", float(opts.sim_tol))
    return kw


# ---------------------------------------------------------------------------------------------
# 4. The run folder: config.json (every option, the hyperparameters, versions) and state.json
# ---------------------------------------------------------------------------------------------
@dataclass
class Run:
    dir: Path
    config: dict
    state: dict
    resumed: bool
    lock: RunLock  # held until the process exits: a second writer is refused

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
    save(str(tmp))
    os.replace(tmp, path)


def read_json(path: Path, default=None):
    if not path.is_file():
        return default
    with open(path) as f:
        return json.load(f)


def prepare_run(opts: Options, hp: dict, resume: str | None, command: str) -> Run:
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
    else:
        config["options"] = options  # e.g. a longer --timesteps when resuming
        config["timesteps"] = opts.timesteps
        config.setdefault("resumed", []).append(
            {"command": command, "at": _dt.datetime.now().isoformat(timespec="seconds"),
             "versions": versions})
    config["env_kwargs_effective"] = env_kwargs_of(opts)
    write_json(run_dir / "config.json", config)
    return Run(run_dir, config, read_json(run_dir / "state.json", {}) or {}, bool(resume), lock)


def find_checkpoint(folder: Path, stats_needed: bool):
    """The newest intact checkpoint: (steps, model zip, statistics or None), or None. A
    damaged newer one (a truncated zip or statistics file) is skipped, saying which and why."""
    found = newest_intact_checkpoint(folder, stats_needed)
    if found is None:
        return None
    steps, model_zip, stats, skipped = found
    for p, why in skipped:
        print(f"--resume: skipping checkpoint {p.name}: {why}", file=sys.stderr)
    if model_zip is None:
        raise OptionError(f"--resume: every checkpoint in {folder} is damaged")
    return steps, model_zip, stats


# ---------------------------------------------------------------------------------------------
# 5. The environments: n_envs seeded copies in a VecEnv for training, one env for evaluation
# ---------------------------------------------------------------------------------------------
def make_envs(opts: Options, hp: dict, run: Run, ckpt):
    import gymnasium as gym
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    env_kwargs = env_kwargs_of(opts)
    start_steps = ckpt[0] if ckpt else 0
    subproc = opts.vec_env == "subproc" and opts.n_envs > 1
    # "module:id" so that worker processes register the environments themselves.
    venv = make_vec_env(f"bentknee_gym:{opts.env_id}", n_envs=opts.n_envs,
                        seed=opts.seed + start_steps,  # fresh episodes after a resume, seeded
                        env_kwargs=env_kwargs, monitor_dir=str(run.dir / "monitor"),
                        monitor_kwargs={"override_existing": not run.resumed},
                        wrapper_class=wrap_env(hp),
                        vec_env_cls=SubprocVecEnv if subproc else DummyVecEnv)
    if hp.get("normalize", False):
        if ckpt and ckpt[2] is not None:
            # The checkpoint's flags too: a prior that froze the statistics
            # (agents.learning.clones.KickProfileClone sets training False) stays frozen on resume,
            # and a normalize: {norm_reward: false} run keeps its raw rewards.
            venv = VecNormalize.load(str(ckpt[2]), venv)
        else:
            norm = hp["normalize"] if isinstance(hp["normalize"], dict) else {}
            venv = VecNormalize(venv, **{"gamma": hp.get("gamma", 0.99), **norm})
    eval_env = gym.make(opts.env_id, **env_kwargs)
    wrap = wrap_env(hp, evaluation=True)
    return venv, (eval_env if wrap is None else wrap(eval_env))


# ---------------------------------------------------------------------------------------------
# 6. The model: new from the hyperparameters, or the checkpoint's with its step count
# ---------------------------------------------------------------------------------------------
def make_model(opts: Options, hp: dict, venv, run: Run, ckpt):
    from stable_baselines3 import PPO, SAC, TD3
    from stable_baselines3.common.noise import NormalActionNoise

    cls = {"ppo": PPO, "sac": SAC, "td3": TD3}[opts.algo]
    if ckpt:
        model = cls.load(str(ckpt[1]), env=venv, device="cpu", tensorboard_log=str(run.dir / "tb"))
        rb = run.ckpt_dir / "replay_buffer.pkl"
        if opts.algo != "ppo" and rb.is_file():
            model.load_replay_buffer(str(rb))
        print(f"resumed {run.dir} at {model.num_timesteps} steps from {ckpt[1].name}", flush=True)
        return model
    kw = {k: v for k, v in hp.items() if k not in ZOO_KEYS or k == "policy_kwargs"}
    for key in ("learning_rate", "clip_range"):
        if key in kw:
            kw[key] = schedule(kw[key])
    if "noise_std" in hp:
        n_act = venv.action_space.shape[0]
        kw["action_noise"] = NormalActionNoise(np.zeros(n_act), hp["noise_std"] * np.ones(n_act))
    model = cls(hp.get("policy", "MlpPolicy"), venv, seed=opts.seed, device="cpu",
                verbose=opts.verbose, tensorboard_log=str(run.dir / "tb"), **kw)
    for cb in make_callbacks(hp):  # the action-mean prior: a new model starts from it
        try:
            cb.apply(model)
        except ValueError as e:
            raise OptionError(f"--hyperparams: callback: {e}") from None
    return model


# ---------------------------------------------------------------------------------------------
# 7. Callbacks: checkpoints, evaluation, Ctrl-C
# ---------------------------------------------------------------------------------------------
class StopRequested:
    """SIGINT / SIGTERM set a flag; training stops at the next env step (a second Ctrl-C
    raises KeyboardInterrupt at once, still caught in train())."""

    def __init__(self):
        self.flag = False
        self._old = {}

    def __enter__(self):
        for s in (signal.SIGINT, signal.SIGTERM):
            self._old[s] = signal.signal(s, self._handler)
        return self

    def _handler(self, signum, frame):
        if self.flag:
            raise KeyboardInterrupt
        self.flag = True
        print(f"\n{signal.Signals(signum).name}: stopping after this env step and saving "
              f"(again to abort at once)", file=sys.stderr, flush=True)

    def __exit__(self, *exc):
        for s, h in self._old.items():
            signal.signal(s, h)
        return False


def save_vecnormalize(model, path: Path) -> Path | None:
    vn = model.get_vec_normalize_env()
    if vn is None:
        return None
    save_replacing(vn.save, path)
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


class Snapshot:
    """What a clean stop restores: the step count and the VecNormalize statistics as they
    were when the last completed update ended (a rollout cut short is redone on resume)."""

    def __init__(self, model):
        self.model = model
        self.on_policy = not hasattr(model, "replay_buffer")
        self.take()

    def take(self):
        self.steps = self.model.num_timesteps
        vn = self.model.get_vec_normalize_env()
        self.rms = None if vn is None else (copy.deepcopy(vn.obs_rms), copy.deepcopy(vn.ret_rms))

    def restore(self):
        if not self.on_policy:
            return  # off-policy: every transition so far is in the replay buffer
        self.model.num_timesteps = self.steps
        vn = self.model.get_vec_normalize_env()
        if vn is not None and self.rms is not None:
            vn.obs_rms, vn.ret_rms = copy.deepcopy(self.rms[0]), copy.deepcopy(self.rms[1])


def evaluate(model, eval_env, opts: Options, t_start: float) -> dict:
    """The fixed evaluation episodes with the current deterministic policy (raw rewards)."""
    from agents import evaluation as ev
    from agents.learning.policy import SB3Policy

    pol = SB3Policy(model, model.get_vec_normalize_env())
    eps = [ev.run_episode(eval_env, pol, opts.eval_seed + i) for i in range(opts.eval_episodes)]
    s = ev.summarise(eps)
    return {"timesteps": int(model.num_timesteps), "returns": [e["return"] for e in eps],
            "lengths": [e["steps"] for e in eps], "mean_return": s["return_mean"],
            "speed": s["speed_mean"], "success_rate": s["success_rate"],
            "cost_of_transport": s["cost_of_transport"], "step_length": s["step_length"],
            "period": s["period"], "wall_time": time.time() - t_start}


def make_callback(opts: Options, run: Run, eval_env, stop: StopRequested, start_steps: int,
                  t_start: float):
    """Checkpoints and evaluations at multiples of their frequencies in env steps (so they
    fall at the same steps after a resume), clean stops, and the Snapshot."""
    from stable_baselines3.common.callbacks import BaseCallback

    def next_multiple(freq: int, steps: int) -> int:
        return (steps // freq + 1) * freq if freq > 0 else np.iinfo(np.int64).max

    class RunCallback(BaseCallback):
        def __init__(self):
            super().__init__()
            self.snapshot = None
            self.evals = []
            f = run.dir / "evaluations.jsonl"
            if run.resumed and f.is_file():
                with open(f) as fh:
                    self.evals = [json.loads(line) for line in fh if line.strip()]
                # Evaluations after the checkpoint belong to a branch about to be redone.
                self.evals = [e for e in self.evals if e["timesteps"] <= start_steps]
                self._write_evals()
            self.best = max([e["mean_return"] for e in self.evals], default=-np.inf)

        def _on_training_start(self) -> None:
            self.snapshot = Snapshot(self.model)
            self.next_ckpt = next_multiple(opts.checkpoint_freq, self.model.num_timesteps)
            self.next_eval = next_multiple(opts.eval_freq, self.model.num_timesteps)

        def _on_rollout_start(self) -> None:
            # The previous rollout has been trained on: a clean point to snapshot and save.
            self.snapshot.take()
            if self.model.num_timesteps >= self.next_ckpt:
                save_checkpoint(self.model, run)
                self.next_ckpt = next_multiple(opts.checkpoint_freq, self.model.num_timesteps)
            if self.model.num_timesteps >= self.next_eval:
                self.evaluate()
                self.next_eval = next_multiple(opts.eval_freq, self.model.num_timesteps)

        def _on_step(self) -> bool:
            return not stop.flag

        def evaluate(self) -> None:
            r = evaluate(self.model, eval_env, opts, t_start)
            self.evals.append(r)
            self._write_evals()
            # A resume that is already at its --timesteps never calls learn(), which is what
            # makes SB3's logger: the evaluation is kept, TensorBoard just does not see it.
            if getattr(self.model, "_logger", None) is not None:
                for k in ("mean_return", "speed", "success_rate", "cost_of_transport"):
                    self.logger.record(f"eval/{k}", r[k])
                self.logger.dump(self.model.num_timesteps)
            if r["mean_return"] > self.best:
                self.best = r["mean_return"]
                save_model(self.model, run.dir / "best_model.zip")
                save_vecnormalize(self.model, run.dir / "best_vecnormalize.pkl")
                run.state.update(best={k: r[k] for k in ("timesteps", "mean_return", "speed",
                                                         "success_rate")})
                run.write_state()
            if opts.verbose or not opts.progress_bar:
                print(f"eval at {r['timesteps']}: return {r['mean_return']:.3f}, speed "
                      f"{r['speed']:.3f} m/s, success {r['success_rate']:.2f}, cost of "
                      f"transport {r['cost_of_transport']:.3f}", flush=True)

        def _write_evals(self) -> None:
            with atomic_write(run.dir / "evaluations.jsonl") as f:
                for e in self.evals:
                    f.write(json.dumps(e) + "\n")
            if self.evals:
                col = lambda k: np.array([e[k] for e in self.evals])  # noqa: E731
                with atomic_write(run.dir / "evaluations.npz", "wb") as f:
                    np.savez(f, timesteps=col("timesteps"), results=col("returns"),
                             ep_lengths=col("lengths"), speed=col("speed"),
                             success_rate=col("success_rate"),
                             cost_of_transport=col("cost_of_transport"))

    return RunCallback()


# ---------------------------------------------------------------------------------------------
# 8. Training: until opts.timesteps, or a clean stop on Ctrl-C; then the last and best models
# ---------------------------------------------------------------------------------------------
def train(model, opts: Options, run: Run, eval_env, start_steps: int) -> str:
    """Train to opts.timesteps; returns "finished" or "interrupted"."""
    t_start = time.time()
    status = "finished"
    run.state.update(status="running", pid=os.getpid(), timesteps_target=opts.timesteps)
    run.write_state()
    print(f"run folder {run.dir}: {opts.algo.upper()} on {opts.env_id}, {opts.n_envs} envs, "
          f"seed {opts.seed}, {model.num_timesteps} -> {opts.timesteps} steps", flush=True)
    with StopRequested() as stop:
        # Evaluations' wall_time counts the earlier segments of a resumed run too (the
        # seeds' learning curves against wall-clock read it).
        callback = make_callback(opts, run, eval_env, stop, start_steps,
                                 t_start - float(run.state.get("wall_time_s", 0.0)))
        try:
            remaining = opts.timesteps - model.num_timesteps
            if remaining > 0:
                model.learn(total_timesteps=remaining, callback=callback,
                            reset_num_timesteps=False, tb_log_name=opts.algo.upper(),
                            progress_bar=opts.progress_bar)
            if stop.flag:
                status = "interrupted"
        except KeyboardInterrupt:
            status = "interrupted"
        # Saving is not interrupted by a further Ctrl-C.
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        if status == "interrupted" and callback.snapshot is not None:
            callback.snapshot.restore()
        elif status == "finished" and opts.eval_freq > 0 and \
                (not callback.evals or callback.evals[-1]["timesteps"] != model.num_timesteps):
            callback.model = model
            callback.evaluate()  # the final model is a candidate for best too
        save_checkpoint(model, run)
        save_model(model, run.dir / "last_model.zip")
        save_vecnormalize(model, run.dir / "last_vecnormalize.pkl")
        if not (run.dir / "best_model.zip").is_file():  # no evaluation ran: the last is best
            save_model(model, run.dir / "best_model.zip")
            save_vecnormalize(model, run.dir / "best_vecnormalize.pkl")
        run.state.update(status=status, timesteps=int(model.num_timesteps),
                         wall_time_s=round(time.time() - t_start, 1)
                         + run.state.get("wall_time_s", 0.0))
        run.state.pop("pid", None)
        run.write_state()
    print(f"{status} at {model.num_timesteps} steps after {time.time() - t_start:.0f} s; "
          f"saved to {run.dir}", flush=True)
    return status


# ---------------------------------------------------------------------------------------------
# 9. The benchmark of the best model against the baselines, on the benchmark's own episodes
# ---------------------------------------------------------------------------------------------
# Environment arguments that do not shape the walker or its action: training's reward
# weights, disturbances and integrator settings stay out of the benchmark (it sets its own
# disturbances and runs the env's default integrator).
NOT_WALKER = {"forward_reward_weight", "energy_cost_weight", "fall_penalty", "push_rate",
              "push_impulse", "ground_height", "mass_fraction", "length_fraction",
              "reset_noise_scale", "method", "dt", "tol", "max_sim_time"}


def benchmark(opts: Options, run_dir: Path, command: str) -> None:
    from agents import benchmark as bm
    from agents import evaluation as ev
    from agents import reports
    from agents.controllers.fixed import BEST_FIXED_NAMES, best_fixed_baseline, paper_baseline
    from agents.learning.policy import load_policy
    from agents.paths import BEST_FIXED_PATH
    from bentknee_gym.envs import CONTINUOUS_ID, V0_ID

    base_kwargs = {k: v for k, v in opts.env_kwargs.items() if k not in NOT_WALKER}
    ctrls = [paper_baseline(env_id=opts.env_id, env_kwargs=base_kwargs)]
    if opts.env_id == V0_ID and not base_kwargs and BEST_FIXED_PATH.is_file():
        # both: from the common start, and on its own gait (the stronger one nominally), and
        # the strongest non-learned controller, the linear feedback along gaits (both starts)
        from agents.controllers.gait_chain_lqr import feedback_baseline

        ctrls += [best_fixed_baseline(which) for which in BEST_FIXED_NAMES]
        ctrls += [feedback_baseline("common"), feedback_baseline("own")]
    elif opts.env_id == CONTINUOUS_ID:
        from agents.controllers.kick_profile import baselines

        # its fixed rows are kick profiles (the paper's controller is the first)
        ctrls = baselines(ev.env_for(ev.nominal(), opts.env_id, base_kwargs))
    ctrls.append(load_policy(run_dir / "best_model.zip", name=f"{run_dir.name} (best)"))
    print(f"benchmark: {len(ctrls)} controllers, {opts.benchmark_episodes} episodes per "
          f"condition", flush=True)
    bench = bm.run_benchmark(ctrls, n_episodes=opts.benchmark_episodes,
                             seed=opts.benchmark_seed, env_id=opts.env_id, env_kwargs=base_kwargs)
    paths = reports.write_outputs(bench, run_dir / "benchmark", command=command)
    print(reports.markdown_table(bench))
    print("wrote " + ", ".join(str(p) for p in paths.values()), flush=True)


# ---------------------------------------------------------------------------------------------
# 10. Seeds: independent runs of the same options, in parallel, and their summary
# ---------------------------------------------------------------------------------------------
# Each seed is this script run again as a separate process with --seed S --run-dir
# SEEDS/NAME__sS, so its folder is exactly a single run's (lock, checkpoints, resume, benchmark)
# and a killed seed is resumed by itself. The parent only schedules them and writes SEEDS_FILE
# (the options and the seeds' folders) and agents.learning.seeds' summary from their evaluation files.
SEEDS_ONLY = ("seeds", "parallel", "backend", "address", "run_dir", "runs_root", "seed")


def as_flags(values: dict) -> list[str]:
    """Options as this script's command-line flags (the inverse of build_parser)."""
    out = []
    for k, v in values.items():
        flag = "--" + k.replace("_", "-")
        if isinstance(v, list):
            out += [flag, *map(str, v)]
        elif isinstance(v, bool):
            out += [flag, "true" if v else "false"]
        elif isinstance(v, dict):
            out += [flag, json.dumps(v)]
        else:
            out += [flag, "none" if v is None else str(v)]
    return out


def seed_commands(opts: Options, given: dict, seeds_dir: Path, runs: dict) -> dict[int, list]:
    """The command of each seed that has not finished: a fresh run, or --resume of its folder
    with the flags given now that a resume may change (e.g. a longer --timesteps)."""
    defaults = dataclasses.asdict(Options())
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
            cmds[s] = [sys.executable, str(ROOT / "train.py"), "--resume", str(d),
                       *as_flags(later)]
        else:
            cmds[s] = [sys.executable, str(ROOT / "train.py"),
                       *as_flags({**common, "seed": s, "run_dir": str(d)})]
    return cmds


def run_command(cmd: list, log: str) -> int:
    """One seed's process, its output to its log; the exit status."""
    import subprocess

    with open(log, "a") as f:
        return subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, cwd=ROOT).returncode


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

    if address:
        ray.init(address=address, log_to_driver=False)
    else:
        ray.init(num_cpus=parallel, include_dashboard=False, log_to_driver=False)
    try:
        task = ray.remote(num_cpus=1)(run_command)
        refs = {s: task.remote(c, logs[s]) for s, c in cmds.items()}
        return {s: ray.get(r) for s, r in refs.items()}
    finally:
        ray.shutdown()


def run_seeds(opts: Options, given: dict, resume: str | None, command: str) -> int:
    """Train every seed (or, resuming, every unfinished one), then write the summary."""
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


# ---------------------------------------------------------------------------------------------
# 11. main
# ---------------------------------------------------------------------------------------------
def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    command = " ".join(shlex.quote(a) for a in ["train.py", *argv])
    try:
        for module in ("stable_baselines3", "yaml"):
            require(module, "train", "train.py")
        opts, given, resume = resolve_options(argv)
        validate_choices(opts)
        hp = command_line_reward(opts, load_hyperparams(opts.env_id, opts.algo, opts.hyperparams,
                                                        opts.hyperparams_file))
        if opts.timesteps is None:
            opts.timesteps = int(hp.get("n_timesteps", 0))
        if opts.n_envs is None:
            opts.n_envs = int(hp.get("n_envs", 1))
        validate(opts, hp)
        if opts.seeds is not None:
            return run_seeds(opts, given, resume, command)
        run = prepare_run(opts, hp, resume, command)
    except OptionError as e:
        print(f"train.py: error: {e}", file=sys.stderr)
        return 2
    except MissingExtra as e:
        print(f"train.py: {e}", file=sys.stderr)
        return 1

    import torch
    from stable_baselines3.common.utils import set_random_seed

    sys.path.insert(0, str(ROOT))  # agents/ lives beside train.py, not in the package
    torch.set_num_threads(opts.torch_threads)
    set_random_seed(opts.seed)
    try:
        ckpt = find_checkpoint(run.ckpt_dir, bool(hp.get("normalize"))) if resume else None
    except OptionError as e:
        print(f"train.py: error: {e}", file=sys.stderr)
        return 2
    if resume and ckpt is None:
        print(f"--resume {resume}: no checkpoint yet, starting the run from scratch",
              file=sys.stderr)
    venv, eval_env = make_envs(opts, hp, run, ckpt)
    t_model = time.time()
    model = make_model(opts, hp, venv, run, ckpt)
    if not ckpt:
        # A new model's initialisation counts as training time: a behaviour-cloned prior
        # (agents.learning.clones.CloneFeedback) takes longer than the RL after it.
        run.state["wall_time_s"] = round(time.time() - t_model, 1) + float(
            run.state.get("wall_time_s", 0.0))
    status = train(model, opts, run, eval_env, start_steps=ckpt[0] if ckpt else 0)
    try:
        venv.close()
    except Exception:  # subprocess workers already gone after a terminal Ctrl-C
        pass
    if status == "interrupted":
        print(f"resume with: python train.py --resume {run.dir}", flush=True)
        return 130
    if opts.benchmark:
        benchmark(opts, run.dir, command)
    return 0


if __name__ == "__main__":
    sys.exit(main())
