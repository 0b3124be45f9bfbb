"""The one loader of trained Stable-Baselines3 policies (PPO, SAC, TD3) and their observation
statistics, used by ``bentknee video``, agents.learning.policy.load_policy and agents.video.

Where the statistics are, for a model zip MODEL (the names train.py and agents.learning.export write):

- ``NAME.zip``                       ->  ``NAME_vecnormalize.npz`` (or ``.pkl``)
- ``best_model.zip`` (``last_``, ``final_``...)  ->  ``best_vecnormalize.npz`` (or ``.pkl``)
- ``checkpoints/model_N_steps.zip``  ->  ``checkpoints/model_vecnormalize_N_steps.npz`` (or ``.pkl``)
- any of them                        ->  ``vecnormalize.npz`` / ``vecnormalize.pkl`` beside it
- an RL Zoo run's ``ENV.zip``, ``best_model.zip``, ``rl_model_N_steps.zip``  ->  its
  ``rl_model_vecnormalize_N_steps.pkl``, ``ENV/vecnormalize.pkl`` (:mod:`bentknee_gym.zoo_runs`)

Whether the model was trained on normalised observations is recorded, not guessed: ``NAME.json``
beside an exported policy, or the run's ``config.json`` (in the model's folder or its parent,
for checkpoints) says ``options.normalize``, or a Zoo run's ``ENV/args.yml`` and
``config.yml``. A model recorded as normalised whose statistics
are missing is an error naming the files looked for.

Safety (see docs/safety.md): nothing from a file is unpickled unless the caller says the
files are theirs (``trusted=True``, ``--trusted`` on the commands). ``.npz`` statistics are
plain arrays read with ``allow_pickle=False`` and every ``.npz`` candidate is tried before any
``.pkl``; a ``.pkl`` (a pickle: loading it runs whatever it holds) is refused without
``trusted``, naming the two ways on. Model zips are read with every cloudpickled entry of their
``data`` replaced (``custom_objects``) and the weights loaded by torch with
``weights_only=True``, so neither runs code from the file; ``trusted=True`` is SB3's own load.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

# The statistics file and its error live in runio, which checks checkpoints without importing
# this module; they are re-exported here, where their users import them.
from .runio import (STATS_KEYS, TRUSTED_HELP, ObsStats, PolicyFileError,  # noqa: F401
                    load_obs_stats, read_zip_data)
from .zoo_runs import zoo_dir, zoo_metadata, zoo_stats_candidates

ALGOS = ("ppo", "sac", "td3", "tqc")
MISSING_SB3 = ("loading a trained policy needs Stable-Baselines3: "
               "pip install 'bentknee-gym[train]'")


class PolicyNotFoundError(PolicyFileError, FileNotFoundError):
    """No file where a policy or its statistics should be."""


def single_thread() -> None:
    """Torch on one thread, for a command that runs a policy step by step: a policy here is
    a small MLP called once per env step (2000 times an episode in the continuous env), and
    torch's default thread pool made each call some 20x slower on the loaded 2-core machine
    (an episode of the SAC policy: 18.5 s against 0.8 s). The benchmark, the schedule plot and
    both video commands call it; train.py sets its --torch-threads (default 1) itself."""
    import torch

    torch.set_num_threads(1)


def algorithm_classes() -> dict:
    """{name: class} of the algorithms in ALGOS (PolicyFileError without Stable-Baselines3)."""
    try:
        import stable_baselines3  # noqa: F401
    except ImportError:
        raise PolicyFileError(MISSING_SB3) from None
    from stable_baselines3 import PPO, SAC, TD3

    out = {"ppo": PPO, "sac": SAC, "td3": TD3}
    try:  # TQC is sb3-contrib's (the train extra has it)
        from sb3_contrib import TQC

        out["tqc"] = TQC
    except ImportError:
        pass
    return out


# ------------------------------------------------------------------------------------------
# Observation statistics
# ------------------------------------------------------------------------------------------

def stats_candidates(model_path: str | os.PathLike) -> list[Path]:
    """Where the statistics of a model zip may be, in order of preference: every .npz before
    any .pkl, so that a pickle is never chosen over plain arrays beside it."""
    p = Path(model_path)
    stem = p.name[:-4] if p.name.endswith(".zip") else p.name
    stems = []
    m = re.fullmatch(r"model_(\d+)_steps", stem)
    if m:  # train.py's checkpoints
        stems.append(f"model_vecnormalize_{m.group(1)}_steps")
    if stem.endswith("_model"):  # best_model, last_model, final_model
        stems.append(stem[:-len("_model")] + "_vecnormalize")
    stems.append(stem + "_vecnormalize")  # agents.learning.export's NAME.zip
    stems.append("vecnormalize")
    stems = list(dict.fromkeys(stems))
    return [p.with_name(s + suffix) for suffix in (".npz", ".pkl") for s in stems]


# ------------------------------------------------------------------------------------------
# Metadata: what the model is and whether it was normalised
# ------------------------------------------------------------------------------------------

def read_json_file(path: Path) -> dict:
    try:
        with open(path) as f:
            data = json.load(f)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise PolicyFileError(f"{path}: not a readable JSON file ({e})") from None
    if not isinstance(data, dict):
        raise PolicyFileError(f"{path}: expected a JSON object, got {type(data).__name__}")
    return data


def metadata_path(model_path: Path) -> Optional[Path]:
    """NAME.json beside NAME.zip, else the run's config.json (its folder, or the parent of
    checkpoints/)."""
    cands = [model_path.with_suffix(".json"), model_path.parent / "config.json"]
    if model_path.parent.name == "checkpoints":
        cands.append(model_path.parent.parent / "config.json")
    return next((c for c in cands if c.is_file()), None)


def _meta_fields(meta: dict, where: Path) -> dict:
    """algo, env_id, env_kwargs, normalize from NAME.json or config.json (either layout)."""
    opts = meta.get("options", {})
    if not isinstance(opts, dict):
        raise PolicyFileError(f"{where}: 'options' must be an object")
    out = {}
    for key in ("algo", "env_id", "env_kwargs", "normalize"):
        if key in meta:
            out[key] = meta[key]
        elif key in opts:
            out[key] = opts[key]
    if "algo" in out and str(out["algo"]).lower() not in ALGOS:
        raise PolicyFileError(f"{where}: algo must be one of {', '.join(ALGOS)}, got "
                              f"{out['algo']!r}")
    if "env_id" in out:
        from .envs import ENV_IDS

        # Gymnasium's "module:EnvId" form would import the module a stranger's file names
        if out["env_id"] not in ENV_IDS:
            raise PolicyFileError(f"{where}: env_id must be one of {', '.join(ENV_IDS)} (the "
                                  f"registered environments), got {out['env_id']!r}")
    if "env_kwargs" in out and not isinstance(out["env_kwargs"], dict):
        raise PolicyFileError(f"{where}: env_kwargs must be an object")
    if "normalize" in out and not isinstance(out["normalize"], bool):
        raise PolicyFileError(f"{where}: normalize must be true or false")
    return out


# ------------------------------------------------------------------------------------------
# The model
# ------------------------------------------------------------------------------------------

def _safe_objects(data: dict, algo_cls, env_id: str, env_kwargs: dict) -> dict:
    """custom_objects replacing every cloudpickled entry of a zip's data: the spaces from the
    env itself, the algorithm's MlpPolicy, and neutral values for what only training uses."""
    import gymnasium as gym

    import bentknee_gym  # noqa: F401  (registers the environments)

    env = gym.make(env_id, **env_kwargs)
    try:
        spaces = {"observation_space": env.observation_space, "action_space": env.action_space}
    finally:
        env.close()
    out = {}
    for key, item in data.items():
        if not (isinstance(item, dict) and ":serialized:" in item):
            continue
        if key in spaces:
            out[key] = spaces[key]
        elif key == "policy_class":
            out[key] = algo_cls.policy_aliases["MlpPolicy"]
        elif key in _TRAINING_ONLY:
            out[key] = _TRAINING_ONLY[key]
        else:  # buffers, last observations, noise, buffer classes: training state
            out[key] = None
    if "buffer_size" in data:  # off-policy: no 300k-transition replay buffer for inference
        out["buffer_size"] = 1
    return out


# Entries of a zip that only training reads, with values that keep SB3's _setup_model happy.
# (the RL Zoo pickles learning_rate too: a schedule object in place of train.py's float; TQC
# its target_entropy, a numpy float)
_TRAINING_ONLY = {"lr_schedule": lambda _progress: 0.0, "learning_rate": 0.0, "clip_range": 0.0,
                  "train_freq": 1, "target_entropy": 0.0}


def load_model(path: str | os.PathLike, algo: Optional[str] = None, *, env_id: Optional[str] = None,
               env_kwargs: Optional[dict] = None, device: str = "cpu", trusted: bool = False):
    """An SB3 model for inference. Without ``trusted``, nothing pickled in the zip is executed:
    the env (env_id, env_kwargs) supplies the spaces. ``trusted=True`` is SB3's own load, which
    unpickles the zip's entries (your own files only)."""
    path = Path(path)
    algos = algorithm_classes()
    data = read_zip_data(path)
    names = [algo.lower()] if algo else list(ALGOS)
    errors = []
    for a in names:
        cls = algos[a]
        if not trusted and env_id is None:
            raise PolicyFileError(f"{path}: loading without unpickling needs the env id "
                                  f"(from NAME.json or config.json beside it)")
        try:
            custom = None if trusted else _safe_objects(data, cls, env_id, dict(env_kwargs or {}))
            return cls.load(str(path), device=device, custom_objects=custom)
        except PolicyFileError:
            raise
        except Exception as e:  # not this algorithm's zip (or damaged): try the next
            errors.append(f"{a.upper()}: {type(e).__name__}: {str(e).splitlines()[0][:160]}")
    raise PolicyFileError(f"{path}: could not load it as {' or '.join(n.upper() for n in names)}"
                          f" ({'; '.join(errors)})")


@dataclass
class LoadedPolicy:
    model: object
    stats: Optional[ObsStats]
    meta: dict
    path: Path
    stats_path: Optional[Path]
    meta_path: Optional[Path]
    env_id: Optional[str]
    env_kwargs: dict

    def predict(self, obs, deterministic: bool = True):
        o = self.stats.normalize_obs(obs) if self.stats is not None else \
            np.asarray(obs, dtype=np.float32)
        return self.model.predict(o, deterministic=deterministic)


def resolve_model_path(path: str | os.PathLike) -> Path:
    """A zip, a zip without its suffix, or a run folder (its best_model.zip)."""
    p = Path(path)
    if p.is_dir():
        p = p / "best_model.zip"
    elif not p.suffix and not p.exists():
        p = p.with_suffix(".zip")
    if not p.is_file():
        raise PolicyNotFoundError(f"no policy at {p}")
    return p


def load(path: str | os.PathLike, *, env_id: Optional[str] = None,
         stats_path: Optional[str | os.PathLike] = None, default_env_id: Optional[str] = None,
         device: str = "cpu", trusted: bool = False) -> LoadedPolicy:
    """A model zip with its statistics and metadata (see the module's docstring).

    env_id: the environment the caller will run it on; a policy recorded for another
    environment is a PolicyFileError. stats_path: an explicit statistics file (.npz or .pkl).
    default_env_id: the env to take the spaces from when neither env_id nor the metadata
    names one (a wrong guess fails on the weights' shapes, it is not silent).
    trusted: the files are yours: a .pkl of statistics may be unpickled, and the zip is read
    by SB3's own (unpickling) load. Without it a .pkl is refused (PolicyFileError).
    """
    from .envs import ENV_IDS

    p = resolve_model_path(path)
    mp = metadata_path(p)
    meta = read_json_file(mp) if mp is not None else {}
    cands = stats_candidates(p)
    zoo = zoo_dir(p.parent, ENV_IDS) if mp is None else None
    if zoo is not None:  # an RL Zoo run: its args.yml and ENV/vecnormalize.pkl
        mp = zoo[0] / "args.yml"
        meta = zoo_metadata(zoo[0])
        cands += zoo_stats_candidates(p, zoo[0])
    fields = _meta_fields(meta, mp) if mp is not None else {}
    rec_env = fields.get("env_id")
    if env_id is not None and rec_env is not None and rec_env != env_id:
        raise PolicyFileError(f"{p} is a policy of {rec_env} ({mp}), not of {env_id}")
    env_id = env_id or rec_env or default_env_id
    env_kwargs = dict(fields.get("env_kwargs") or {})
    if stats_path is not None:
        sp = Path(stats_path)
        if not sp.is_file():
            raise PolicyNotFoundError(f"no observation statistics at {sp}")
    else:
        sp = next((c for c in cands if c.is_file()), None)
    if sp is None and fields.get("normalize") is True:
        first_pkl = next(c for c in cands if c.suffix == ".pkl")
        looked = f"{cands[0].name} or {first_pkl.relative_to(p.parent)}"
        raise PolicyFileError(f"{p} was trained on normalised observations ({mp.name} says "
                              f"normalize: true) but its statistics are missing: expected "
                              f"{looked} in {p.parent}")
    if sp is None and "normalize" not in fields:
        import warnings

        warnings.warn(f"{p}: no metadata says whether it was trained on normalised "
                      f"observations and no statistics are beside it; using raw observations",
                      UserWarning, stacklevel=2)
    if sp is not None and fields.get("normalize") is False and stats_path is None:
        sp = None  # a stray statistics file beside a model trained without them
    stats = load_obs_stats(sp, trusted=trusted) if sp is not None else None
    algo = fields.get("algo")
    model = load_model(p, algo, env_id=env_id, env_kwargs=env_kwargs, device=device,
                       trusted=trusted)
    n_obs = getattr(model.observation_space, "shape", (None,))[0]
    if stats is not None and n_obs is not None and stats.mean.shape[0] != n_obs:
        raise PolicyFileError(f"{sp}: statistics of {stats.mean.shape[0]} observations, but the "
                              f"model {p} takes {n_obs}")
    return LoadedPolicy(model, stats, meta, p, sp, mp, env_id, env_kwargs)

