"""Copy a train.py run's best model into agents/policies/ with how it was made.

    python -m agents.learning.export runs/NAME ppo_walker_v0 [--dest agents/policies]
    python -m agents.learning.export logs/ppo/BentKneeWalker-v0_1 NAME   (an RL Zoo run)

writes DEST/NAME.zip (the model), DEST/NAME_vecnormalize.npz (its observation statistics as
plain arrays: mean, var, clip, epsilon; loading it unpickles nothing) and DEST/NAME.json (the run's command, seed, options, hyperparameters, versions, steps, wall time
and best evaluation), which agents.learning.policy.load_policy and the benchmark read.
An RL Zoo run (``python -m rl_zoo3.train -f logs``) is exported the same way: its
best_model.zip (or ENV.zip, the final model; --which last), ENV/vecnormalize.pkl converted to
.npz, and its args.yml, config.yml and command.txt as the JSON.
For your own runs: a run folder from before train.py wrote .npz statistics, and a Zoo run, have
only a .pkl, which export unpickles.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path
from typing import Optional, Sequence

from agents.learning.priors import training_energy_cost_weight
from agents.paths import POLICIES_DIR
from bentknee_gym.envs import ENV_IDS
from bentknee_gym.policies import (PolicyFileError, load_obs_stats, read_json_file, read_zip_data,
                                   stats_candidates)
from bentknee_gym.zoo_runs import zoo_dir, zoo_metadata
from bentknee_gym.runio import atomic_write


def _zoo_meta(run_dir: Path, env_dir: Path, env_id: str, name: str, which: str) -> tuple:
    """(model zip, statistics file or None, metadata) of an RL Zoo run."""
    model = run_dir / "best_model.zip"
    if which == "last" or not model.is_file():
        model = run_dir / f"{env_id}.zip"
    if not model.is_file():
        raise PolicyFileError(f"no {model} (nor best_model.zip) in the RL Zoo run {run_dir}")
    zoo = zoo_metadata(env_dir)
    stats = env_dir / "vecnormalize.pkl"
    if zoo["normalize"] and not stats.is_file():
        raise PolicyFileError(f"{model} was trained with normalize but {stats} is missing")
    data = read_zip_data(model)
    hp = zoo["zoo"]["hyperparams"]
    meta = {"name": name, "command": zoo.get("command"), "seed": zoo["zoo"]["args"].get("seed"),
            "algo": zoo["algo"], "env_id": zoo["env_id"], "env_kwargs": zoo["env_kwargs"],
            "training_env_kwargs": zoo["env_kwargs"],
            "energy_cost_weight": training_energy_cost_weight(zoo["env_kwargs"], hp),
            "timesteps": data.get("num_timesteps"), "model": model.name, "hyperparams": hp,
            "zoo_args": zoo["zoo"]["args"], "run": run_dir.name, "trained_with": "rl_zoo3"}
    return model, stats if zoo["normalize"] else None, meta


def export(run_dir: Path, name: str, dest: Path = POLICIES_DIR, which: str = "best") -> Path:
    run_dir, dest = Path(run_dir), Path(dest)
    zoo = zoo_dir(run_dir, ENV_IDS)
    if zoo is not None:
        model, stats_file, meta = _zoo_meta(run_dir, zoo[0], zoo[1], name, which)
        stats = load_obs_stats(stats_file, trusted=True) if stats_file is not None else None
        return _write(model, stats, meta, dest, name)
    model = run_dir / f"{which}_model.zip"
    if not model.is_file():
        raise PolicyFileError(f"no {model}")
    cfg = read_json_file(run_dir / "config.json") if (run_dir / "config.json").is_file() \
        else None
    if cfg is None or not isinstance(cfg.get("options"), dict):
        raise PolicyFileError(f"{run_dir / 'config.json'}: missing or without 'options' "
                              f"(is {run_dir} a train.py run folder?)")
    state = read_json_file(run_dir / "state.json") if (run_dir / "state.json").is_file() else {}
    o = cfg["options"]
    # The statistics the loader would use for this model (it refuses a normalised model
    # without them), converted to plain arrays.
    stats_file = next((c for c in stats_candidates(model) if c.is_file()), None)
    normalized = cfg.get("normalize", cfg.get("hyperparams", {}).get("normalize", True))
    if stats_file is None and normalized:
        raise PolicyFileError(f"{model} was trained with normalize: true but "
                              f"{which}_vecnormalize.pkl is missing in {run_dir}")
    # exporting is saying the run is yours: a run from before the .npz files (train.py
    # writes both now) has only its pickle
    stats = load_obs_stats(stats_file, trusted=True) if stats_file is not None else None
    try:
        meta = {
            "name": name,
            "command": cfg["command"] if not cfg.get("resumed") else
            [cfg["command"]] + [r["command"] for r in cfg["resumed"]],
            "seed": o["seed"], "algo": o["algo"], "env_id": o["env_id"],
            "env_kwargs": o["env_kwargs"],
            "training_env_kwargs": cfg.get("env_kwargs_effective", o["env_kwargs"]),
            # what the training reward had (a hyperparams TrainingReward, the env_kwargs' or
            # the env's default), not just the env_kwargs'
            "energy_cost_weight": training_energy_cost_weight(o["env_kwargs"],
                                                              cfg["hyperparams"]),
            "timesteps": state.get("timesteps", o["timesteps"]), "model": which,
            "best_evaluation": state.get("best"), "training_wall_time_s": state.get("wall_time_s"),
            "hyperparams": cfg["hyperparams"], "options": o, "versions": cfg["versions"],
            "run": run_dir.name, "host": cfg.get("host"),
        }
    except (KeyError, AttributeError) as e:
        raise PolicyFileError(f"{run_dir / 'config.json'}: no valid {e.args[0]!r} entry "
                              f"(not written by train.py?)") from None
    return _write(model, stats, meta, dest, name)


def _write(model: Path, stats, meta: dict, dest: Path, name: str) -> Path:
    meta["normalize"] = stats is not None
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(model, dest / f"{name}.zip")
    if stats is not None:
        stats.save(dest / f"{name}_vecnormalize.npz")
    with atomic_write(dest / f"{name}.json") as f:
        json.dump(meta, f, indent=2, default=str)
        f.write("\n")
    return dest / f"{name}.zip"


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m agents.learning.export", description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir")
    ap.add_argument("name")
    ap.add_argument("--dest", default=str(POLICIES_DIR))
    ap.add_argument("--which", choices=("best", "last"), default="best")
    args = ap.parse_args(argv)
    if not args.name or "/" in args.name or args.name in (".", ".."):
        ap.error(f"name must be a plain file name, got {args.name!r}")
    try:
        print(f"wrote {export(Path(args.run_dir), args.name, Path(args.dest), args.which)}")
    except (PolicyFileError, OSError) as e:
        print(f"python -m agents.learning.export: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
