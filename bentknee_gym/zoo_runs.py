"""The layout of an RL Baselines3 Zoo run (``python -m rl_zoo3.train -f logs``), read without
running anything from it, for :mod:`bentknee_gym.policies` and ``agents.learning.export``:

    logs/ALGO/ENV_N/ENV.zip                      the final model (best_model.zip with evaluation,
    logs/ALGO/ENV_N/rl_model_S_steps.zip         checkpoints with rl_model_vecnormalize_S_steps.pkl)
    logs/ALGO/ENV_N/ENV/vecnormalize.pkl         its VecNormalize statistics (a pickle)
    logs/ALGO/ENV_N/ENV/args.yml, config.yml     the command's arguments, the hyperparameters
    logs/ALGO/ENV_N/ENV/command.txt              the command

The Zoo writes args.yml and config.yml with PyYAML's ``!!python/object/apply:
collections.OrderedDict`` tag; they are read here by a safe loader that knows only that tag (as
a dict of its pairs), so a hostile file constructs no object.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path
from typing import Optional

from .runio import PolicyFileError

ORDERED_DICT_TAG = "tag:yaml.org,2002:python/object/apply:collections.OrderedDict"


def zoo_dir(run_dir: Path, env_ids) -> Optional[tuple[Path, str]]:
    """(the ENV folder with args.yml, env id) if run_dir is a Zoo run's folder."""
    for env_id in env_ids:
        d = run_dir / env_id
        if (d / "args.yml").is_file():
            return d, env_id
    return None


def _read_yaml(path: Path) -> dict:
    try:
        import yaml
    except ImportError:
        raise PolicyFileError(f"reading {path} (an RL Zoo run's) needs PyYAML: pip install "
                              f"'bentknee-gym[train]'") from None

    class ZooLoader(yaml.SafeLoader):
        pass

    def ordered(loader, node):
        pairs = loader.construct_sequence(node.value[0], deep=True) if node.value else []
        return {k: v for k, v in pairs}

    ZooLoader.add_constructor(ORDERED_DICT_TAG, ordered)
    try:
        with open(path) as f:
            data = yaml.load(f, Loader=ZooLoader)  # noqa: S506 (a SafeLoader with one tag)
    except (OSError, yaml.YAMLError, TypeError, ValueError, IndexError) as e:
        raise PolicyFileError(f"{path}: not a readable RL Zoo file "
                              f"({' '.join(str(e).split())[:200]})") from None
    if not isinstance(data, dict):
        raise PolicyFileError(f"{path}: expected a mapping")
    return data


def _normalises(value) -> bool:
    """The Zoo's normalize hyperparameter: a bool, or a dict (or its repr) of VecNormalize's
    arguments, whose norm_obs defaults to True."""
    if isinstance(value, str):
        try:
            value = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            return value.strip().lower() == "true"
    if isinstance(value, dict):
        return bool(value.get("norm_obs", True))
    return bool(value)


def zoo_metadata(env_dir: Path) -> dict:
    """algo, env_id, env_kwargs, normalize (as bentknee_gym.policies reads them from NAME.json)
    and the Zoo's hyperparameters, from a Zoo run's ENV folder."""
    args = _read_yaml(env_dir / "args.yml")
    config = _read_yaml(env_dir / "config.yml") if (env_dir / "config.yml").is_file() else {}
    out = {"algo": args.get("algo"), "env_id": args.get("env"),
           "env_kwargs": args.get("env_kwargs") or {},
           "normalize": _normalises(config.get("normalize", False)),
           "zoo": {"args": args, "hyperparams": config}}
    cmd = env_dir / "command.txt"
    if cmd.is_file():
        out["command"] = cmd.read_text().strip()
    return out


def zoo_stats_candidates(model_path: Path, env_dir: Path) -> list[Path]:
    """Where a Zoo model's statistics are: a checkpoint's own, then the run's."""
    m = re.fullmatch(r"rl_model_(\d+)_steps\.zip", model_path.name)
    own = [model_path.with_name(f"rl_model_vecnormalize_{m.group(1)}_steps.pkl")] if m else []
    return own + [env_dir / "vecnormalize.pkl"]
