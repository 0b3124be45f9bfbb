"""A trained Stable-Baselines3 policy as a controller: the model with the observation
statistics of its VecNormalize, loaded by :mod:`bentknee_gym.policies` (which unpickles
nothing from committed policies)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np

from bentknee_gym.envs import V0_ID


class SB3Policy:
    """A trained SB3 model with the observation statistics of its VecNormalize (if any).

    ``predict`` takes raw observations, normalises them as training did, and returns the
    model's (deterministic by default) action.
    """

    def __init__(self, model, obs_normalizer=None, name: str = "policy",
                 meta: Optional[dict] = None, path: Optional[str] = None):
        self.model = model
        self.normalizer = obs_normalizer
        self.name = name
        self.meta = dict(meta or {})
        self.path = path

    def normalize(self, observation) -> np.ndarray:
        obs = np.asarray(observation, dtype=np.float32)
        if self.normalizer is None:
            return obs
        return np.asarray(self.normalizer.normalize_obs(obs), dtype=np.float32)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        return self.model.predict(self.normalize(observation), state=state,
                                  episode_start=episode_start, deterministic=deterministic)


def load_policy(path: str | Path, name: Optional[str] = None, device: str = "cpu",
                env_id: Optional[str] = None, trusted: bool = False) -> SB3Policy:
    """Load a policy saved by train.py or agents.learning.export: a .zip (or a run folder: its
    best_model.zip) with its observation statistics and metadata, by
    :func:`bentknee_gym.policies.load` (which finds every name train.py writes, refuses a
    normalised model without its statistics, and unpickles nothing unless ``trusted``).
    env_id: the env it will run on (default: the one its metadata records, else BentKneeWalker-v0).
    trusted: the files are yours (a .pkl of statistics may be unpickled)."""
    from bentknee_gym import policies

    lp = policies.load(path, env_id=env_id, default_env_id=V0_ID, device=device,
                       trusted=trusted)
    return SB3Policy(lp.model, lp.stats, name=name or lp.meta.get("name") or lp.path.stem,
                     meta=lp.meta, path=str(lp.path))
