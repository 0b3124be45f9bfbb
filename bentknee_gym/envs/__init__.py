"""Gymnasium environments of the walker (registered on ``import bentknee_gym``).

* ``BentKneeWalker-v0`` (:class:`BentKneeWalkerEnv`): one env step per walking step.
* ``BentKneeWalkerContinuous-v0`` (:class:`BentKneeWalkerContinuousEnv`): one env step per
  control interval (10 ms by default).

``gym.make("bentknee_gym:BentKneeWalker-v0")`` works without importing the package first:
Gymnasium imports the module named before the colon, which registers both. Use that form
where environments are made in fresh processes (Stable-Baselines3's SubprocVecEnv with its
default start method): the plain id is only known where ``bentknee_gym`` was imported.
"""

from .walker_continuous import BentKneeWalkerContinuousEnv
from .walker_v0 import BentKneeWalkerEnv

V0_ID = "BentKneeWalker-v0"
CONTINUOUS_ID = "BentKneeWalkerContinuous-v0"
ENV_IDS = (V0_ID, CONTINUOUS_ID)

__all__ = ["BentKneeWalkerEnv", "BentKneeWalkerContinuousEnv", "CONTINUOUS_ID", "ENV_IDS", "V0_ID",
           "register_envs"]


def register_envs() -> None:
    """Register BentKneeWalker-v0 and BentKneeWalkerContinuous-v0 with Gymnasium (idempotent).

    No max_episode_steps: the environments truncate themselves at max_sim_time.
    """
    from gymnasium.envs.registration import register, registry

    entry = {V0_ID: "bentknee_gym.envs.walker_v0:BentKneeWalkerEnv",
             CONTINUOUS_ID: "bentknee_gym.envs.walker_continuous:BentKneeWalkerContinuousEnv"}
    for env_id, entry_point in entry.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry_point)
