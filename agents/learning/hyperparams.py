"""The hyperparameters: hyperparams/<algo>.yml in RL Baselines3 Zoo's format, keyed by
environment id (the Zoo trains from the same files), the callbacks and env wrappers they name
by dotted path, the Zoo's schedules, and the hyperparameters' validation.
"""

from __future__ import annotations

import ast
import copy
import sys
from pathlib import Path
from typing import Any

from agents.learning.options import OptionError, env_kwargs_of

ROOT = Path(__file__).resolve().parents[2]  # the clone: train.py, agents/, hyperparams/
HYPERPARAMS_DIR = ROOT / "hyperparams"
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
                         "agents.learning.priors.TrainingDisturbances",
                         "agents.learning.priors.DisturbanceMix")}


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


# The activations the Zoo's Optuna samplers choose among, as its files spell them (nn.Tanh).
ACTIVATIONS = ("Tanh", "ReLU", "ELU", "LeakyReLU")


def parse_dict_call(text: str, name: str) -> dict:
    """The Zoo writes policy_kwargs as Python, "dict(net_arch=[64, 64], activation_fn=nn.ReLU)",
    and eval()s it; here only dict(...) of literal values and the ACTIVATIONS as nn.NAME are
    accepted, read without running anything."""

    def value(node):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                and node.value.id == "nn" and node.attr in ACTIVATIONS:
            from torch import nn

            return getattr(nn, node.attr)
        return ast.literal_eval(node)

    try:
        call = ast.parse(text, mode="eval").body
        if not (isinstance(call, ast.Call) and isinstance(call.func, ast.Name)
                and call.func.id == "dict" and not call.args):
            raise ValueError
        return {kw.arg: value(kw.value) for kw in call.keywords}
    except (SyntaxError, ValueError):
        raise OptionError(f"{name} must be dict(key=literal or nn.{'/'.join(ACTIVATIONS)}, "
                          f"...), got {text!r}") from None


def command_line_reward(opts, hp: dict) -> dict:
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
    except OptionError:  # a ValueError already saying what is wrong: not wrapped twice
        raise
    except (TypeError, ValueError, FileNotFoundError) as e:
        raise OptionError(f"--hyperparams: callback: {e}") from None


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


def algo_class(algo: str):
    from bentknee_gym._extras import require
    from bentknee_gym.policies import algorithm_classes

    classes = algorithm_classes()
    if algo not in classes:  # tqc without sb3-contrib: the extra's message
        require("sb3_contrib", "train", f"--algo {algo}")
    return classes[algo]


def validate_hyperparams(opts, hp: dict) -> None:
    """OptionError naming the first bad hyperparameter; the env, made once, checks its own
    arguments (--env-kwargs) and the wrappers' (it finds no gait until reset)."""
    # The algorithm's own arguments are the valid hyperparameters (and the Zoo's keys).
    import inspect

    valid = set(inspect.signature(algo_class(opts.algo).__init__).parameters) - {
        "self", "env", "seed", "device", "verbose", "tensorboard_log"}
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
    except OptionError:
        raise
    except (TypeError, ValueError, FileNotFoundError) as e:
        raise OptionError(f"--hyperparams: env_wrapper: {e}") from None
    finally:
        env.close()
