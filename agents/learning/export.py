"""Copy a train.py run's best model into agents/policies/ with how it was made.

    python -m agents.learning.export runs/NAME ppo_walker_v0 [--dest agents/policies]

writes DEST/NAME.zip (the model), DEST/NAME_vecnormalize.npz (its observation statistics as
plain arrays: mean, var, clip, epsilon; loading it unpickles nothing) and DEST/NAME.json (the run's command, seed, options, hyperparameters, versions, steps, wall time
and best evaluation), which agents.learning.policy.load_policy and the benchmark read.
For your own runs: a run folder from before train.py wrote .npz statistics has only a .pkl,
which export unpickles.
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
from bentknee_gym.policies import PolicyFileError, load_obs_stats, read_json_file, stats_candidates
from bentknee_gym.runio import atomic_write


def export(run_dir: Path, name: str, dest: Path = POLICIES_DIR, which: str = "best") -> Path:
    run_dir, dest = Path(run_dir), Path(dest)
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
