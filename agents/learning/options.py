"""train.py's options as a command line: the parser generated from its ``Options`` dataclass
(each field's docstring is its --help line), --config files, the options' validation, and
the inverse, options as flags (what --seeds runs each seed with).

The dataclass itself stays in train.py, where a user reads what the flags are; every
function here takes it, or an instance of it, as an argument.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import inspect
import json
import math
import sys
from pathlib import Path
from typing import Any

ALGOS = ("ppo", "sac", "td3", "tqc")  # bentknee_gym.policies.ALGOS (a test checks they agree)
# bentknee_gym.envs.ENV_IDS, spelled out so that --help does not import the simulator
# (tests/test_train.py checks they agree)
ENV_IDS = ("BentKneeWalker-v0", "BentKneeWalkerContinuous-v0")
# Upper bounds (a typo of a few zeros is refused, not run for weeks or until the disk is full)
MAX_TIMESTEPS = 10**9
MAX_PROCESSES = 256  # envs, torch threads, seeds at once
MAX_SEEDS = 100
# Options that fix what a run is: --resume refuses to change them.
STRUCTURAL = ("env_id", "algo", "n_envs", "env_kwargs", "hyperparams_file", "hyperparams",
              "seed", "sim_tol", "seeds")


class OptionError(ValueError):
    """A user's mistake in an option: printed as one line, exit status 2."""


def field_docs(cls) -> dict[str, str]:
    """The docstring under each field of a dataclass, joined to one line."""
    # The source file, not the class object: field docstrings are not kept at run time.
    tree = ast.parse(Path(inspect.getfile(cls)).read_text())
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


def build_parser(options_cls, description: str) -> argparse.ArgumentParser:
    """One flag per field of options_cls, and --no-benchmark, --config and --resume."""
    ap = _Parser(prog="train.py", description=description, argument_default=argparse.SUPPRESS)
    docs = field_docs(options_cls)
    for f in dataclasses.fields(options_cls):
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


def load_config_file(path: str, options_cls) -> dict:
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
    known = {f.name for f in dataclasses.fields(options_cls)}
    out = {}
    for k, v in data.items():
        key = str(k).replace("-", "_")
        if key not in known:
            raise OptionError(f"--config {path}: unknown option {k!r} (known: "
                              f"{', '.join(sorted(known))})")
        out[key] = v
    return out


def _integer(name: str, v: Any, lo: int, hi: float = math.inf) -> None:
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        rng = f">= {lo}" if hi == math.inf else f"in [{lo}, {hi}]"
        raise OptionError(f"--{name.replace('_', '-')} must be an integer {rng}, got {v!r}")


def validate_choices(opts) -> None:
    """What choosing the hyperparameters needs: OptionError unless it is valid."""
    if opts.env_id not in ENV_IDS:
        raise OptionError(f"--env-id must be one of {', '.join(ENV_IDS)}, got {opts.env_id!r}")
    if opts.algo not in ALGOS:
        raise OptionError(f"--algo must be one of {', '.join(ALGOS)}, got {opts.algo!r}")
    for name in ("env_kwargs", "hyperparams"):
        if not isinstance(getattr(opts, name), dict):
            raise OptionError(f"--{name.replace('_', '-')} must be a JSON object, "
                              f"got {getattr(opts, name)!r}")


def validate_options(opts) -> None:
    """OptionError naming the first bad option and its valid range (after the hyperparameters
    are read: --timesteps and --n-envs default to the file's)."""
    from agents.evaluation.episodes import MAX_EPISODES  # here: --help imports no simulator

    if opts.vec_env not in ("dummy", "subproc"):
        raise OptionError(f"--vec-env must be dummy or subproc, got {opts.vec_env!r}")
    if opts.select not in ("worst", "mean"):
        raise OptionError(f"--select must be mean or worst, got {opts.select!r}")
    for name, lo, hi in (("timesteps", 1, MAX_TIMESTEPS), ("n_envs", 1, MAX_PROCESSES),
                         ("seed", 0, 2**32 - 1), ("eval_freq", 0, MAX_TIMESTEPS),
                         ("eval_episodes", 1, MAX_EPISODES), ("eval_seed", 0, 2**32 - 1),
                         ("checkpoint_freq", 0, MAX_TIMESTEPS),
                         ("torch_threads", 1, MAX_PROCESSES), ("verbose", 0, 2),
                         ("benchmark_episodes", 1, MAX_EPISODES),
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
        if len(opts.seeds) > MAX_SEEDS:
            raise OptionError(f"--seeds must be at most {MAX_SEEDS} seeds, got "
                              f"{len(opts.seeds)}")
        if len(set(opts.seeds)) != len(opts.seeds):
            raise OptionError(f"--seeds must be distinct, got {opts.seeds!r}")
    if opts.parallel is not None:
        _integer("parallel", opts.parallel, 1, MAX_PROCESSES)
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


def env_kwargs_of(opts) -> dict:
    """The training and evaluation envs' arguments: env_kwargs, with --sim-tol as "tol"."""
    kw = dict(opts.env_kwargs)
    if opts.sim_tol is not None:
        kw.setdefault("tol", float(opts.sim_tol))
    return kw


def as_flags(values: dict) -> list[str]:
    """Options as train.py's command-line flags (the inverse of build_parser)."""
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
