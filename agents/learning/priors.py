"""A prior for a new policy's action from the fixed-controller frontier.

PPO's Gaussian policy starts with its action mean near zero, which for BentKneeWalker-v0 is the
paper's controller (0.49 m/s): the mean then has far to travel (a kick of several N m) and
PPO moves it by a fraction of the exploration noise per update. The frontier
(agents/best_fixed.json, written by agents.controllers.frontier) already knows the fastest constant
actions. :class:`ActionMeanPrior` starts the policy *at* one of them: the final action layer's
weights are set to zero and its bias to the frontier action, so the untrained deterministic
policy walks that constant action whatever it observes, and training only has to learn the
step-to-step feedback that holds the gait (the constant actions alone are unstable or fall from
the common start). It is a prior taken from the fixed-controller search, not something the
policy found by itself; docs/training.md says so.

It is a Stable-Baselines3 callback so that RL Baselines3 Zoo applies it from
hyperparams/ppo.yml as train.py does (the Zoo's ``callback`` key)::

    callback:
      - agents.learning.priors.ActionMeanPrior: {gait: ceiling}

The prior is applied once, to a model at step 0: a resumed run keeps what it learned.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from agents.controllers.fixed import load_best_fixed
from agents.paths import BEST_FIXED_PATH

GAITS = ("own_gait", "on_own_gait", "ceiling", "from_start")
FRONT_BEST = "front_best"
"""The prior named by the training reward itself: see :func:`front_best`."""


def front_best(energy_cost_weight: float, path: Path = BEST_FIXED_PATH) -> dict:
    """The gait of best_fixed.json's front (stable constant-action gaits) that the env's reward
    pays most for at this energy weight w: a step of length d and positive work W earns
    d - w W / (m g) = d (1 - w CoT), so a gait earns v (1 - w CoT) per second, and over an
    episode of fixed duration the fastest such rate has the largest return. At w = 0 it is the
    fastest stable gait (own_gait); as w grows it moves down the front to cheaper, slower gaits
    (w 3: 0.66 m/s at CoT 0.11; w 8: 0.47 m/s at CoT 0.05)."""
    w = energy_cost_weight
    if isinstance(w, bool) or not isinstance(w, (int, float)) or not 0 <= w < float("inf"):
        raise ValueError(f"energy_cost_weight must be a finite number >= 0, got {w!r}")
    front = load_best_fixed(path).get("front") or []
    if not front:
        raise ValueError(f"{path} has no front of stable gaits (regenerate it)")
    return max(front, key=lambda p: p["speed"] * (1.0 - w * p["cost_of_transport"]))


def energy_cost_weight_of(env) -> float:
    """The reward's energy weight of an env or of every env of a VecEnv (they must agree)."""
    if hasattr(env, "get_attr"):  # a VecEnv (VecNormalize included)
        ws = set(float(w) for w in env.get_attr("energy_cost_weight"))
        if len(ws) != 1:
            raise ValueError(f"the training envs' energy_cost_weight differ: {sorted(ws)}")
        return ws.pop()
    return float(env.unwrapped.energy_cost_weight)


def prior_action(gait: str | Sequence[float], path: Path = BEST_FIXED_PATH,
                 energy_cost_weight: float | None = None) -> np.ndarray:
    """The action a prior names: a best_fixed.json entry's name, "front_best" (the front's gait
    best for the reward at energy_cost_weight, :func:`front_best`), or the action itself."""
    if isinstance(gait, str):
        if gait == FRONT_BEST and energy_cost_weight is not None:
            return np.asarray(front_best(energy_cost_weight, path)["action"], dtype=np.float32)
        if gait not in GAITS:
            raise ValueError(f"gait must be one of {', '.join(GAITS + (FRONT_BEST,))} or a list "
                             f"of actions in [-1, 1], got {gait!r}")
        return np.asarray(load_best_fixed(path)[gait]["action"], dtype=np.float32)
    a = np.asarray(gait, dtype=np.float32)
    if a.ndim != 1 or not np.all(np.isfinite(a)) or np.any(np.abs(a) > 1):
        raise ValueError(f"gait must be one of {', '.join(GAITS)} or a list of actions in "
                         f"[-1, 1], got {gait!r}")
    return a


def set_action_mean(model, action: np.ndarray) -> None:
    """The policy's mean action becomes `action` for every observation (an on-policy
    Gaussian policy: PPO's or A2C's action_net)."""
    import torch

    net = getattr(model.policy, "action_net", None)
    if not isinstance(net, torch.nn.Linear):
        raise ValueError(f"an action-mean prior needs a policy with a linear action_net "
                         f"(PPO's MlpPolicy), not {type(model.policy).__name__}")
    if net.out_features != action.shape[0]:
        raise ValueError(f"the prior has {action.shape[0]} actions, the policy "
                         f"{net.out_features}")
    with torch.no_grad():
        net.weight.zero_()
        net.bias.copy_(torch.as_tensor(action, dtype=net.bias.dtype))


class ActionMeanPrior(BaseCallback):
    """Start a new policy's action mean at a frontier action (see the module's docstring).

    gait: "own_gait", "on_own_gait", "ceiling" or "from_start" (best_fixed.json's entries),
    "front_best" (the front's gait best for the training envs' own reward, :func:`front_best`:
    for the energy trade-off, where a fast gait's energy cost outweighs its distance), or the
    action itself as a list."""

    def __init__(self, gait: str | Sequence[float] = "own_gait", verbose: int = 0):
        super().__init__(verbose)
        self.gait = gait
        # a bad name fails here, before training starts; front_best waits for the envs
        self.action = None if gait == FRONT_BEST else prior_action(gait)

    def apply(self, model) -> None:
        if model.num_timesteps == 0:
            action = self.action
            if action is None:
                action = prior_action(FRONT_BEST,
                                      energy_cost_weight=energy_cost_weight_of(model.get_env()))
            set_action_mean(model, action)

    def _on_training_start(self) -> None:
        self.apply(self.model)

    def _on_step(self) -> bool:
        return True


class GaitStarts:
    """A start-state curriculum for training envs: with probability `fraction` an episode
    starts on one of the frontier's gaits (best_fixed.json's recorded post-impact state and
    its lock angle, plus the env's reset noise) instead of the common start, so that the
    policy also meets the fast gaits it must learn to hold ("feedback": the top of
    agents.controllers.gait_chain_lqr's chain of gaits, 1.27 m/s). Evaluation and the benchmark keep
    the common start (train.py wraps only its training envs).

    A gymnasium.Wrapper factory, for the Zoo's ``env_wrapper`` key and train.py::

        env_wrapper:
          - agents.learning.priors.GaitStarts: {fraction: 0.5, gaits: [own_gait, ceiling]}

    table: "best_fixed" (v0's frontier) or "best_fixed_continuous" (the continuous env's
    gaits at its lock angle, agents.controllers.kick_profile).
    """

    EVALUATION = False  # train.py's evaluation env starts as the benchmark's

    TABLES = ("best_fixed", "best_fixed_continuous")

    def __new__(cls, env, fraction: float = 0.5, gaits: Sequence[str] = ("own_gait",),
                table: str = "best_fixed"):
        import gymnasium as gym

        if not (isinstance(fraction, (int, float)) and 0 <= fraction <= 1):
            raise ValueError(f"fraction must be in [0, 1], got {fraction!r}")
        if table not in cls.TABLES:
            raise ValueError(f"table must be one of {', '.join(cls.TABLES)} (agents/TABLE.json:"
                             f" the v0 frontier's or the continuous env's gaits), got {table!r}")
        if table == "best_fixed":
            entries = load_best_fixed()
        else:
            from agents.controllers import kick_profile

            entries = kick_profile.load()
        starts = []
        for g in gaits:
            if g == "feedback":  # the top of agents.controllers.gait_chain_lqr's chain of gaits (v0)
                if table != "best_fixed":
                    raise ValueError("gaits: feedback names a BentKneeWalker-v0 gait; it needs "
                                     "table best_fixed")
                from agents.controllers.gait_chain_lqr import top_start

                starts.append(top_start())
                continue
            if g == FRONT_BEST:  # resolved at the first reset: TrainingReward may come after
                if table != "best_fixed":
                    raise ValueError("gaits: front_best names a BentKneeWalker-v0 gait; it "
                                     "needs table best_fixed")
                starts.append(None)
                continue
            if g not in GAITS or g == "from_start" or g not in entries:
                raise ValueError(f"gaits must name entries of {table}.json with a gait "
                                 f"({', '.join(x for x in GAITS if x != 'from_start')}), "
                                 f"feedback or front_best, got {g!r}")
            starts.append(_start_of(entries[g]))

        class _GaitStarts(gym.Wrapper):
            def __init__(self, env):
                super().__init__(env)
                self._rng = np.random.default_rng(0)
                self._front = None

            def reset(self, *, seed=None, options=None):
                if seed is not None:  # seeded with the env: the same curriculum each run
                    self._rng = np.random.default_rng([seed, 7919])
                if options is None and self._rng.random() < fraction:
                    options = starts[int(self._rng.integers(len(starts)))]
                    if options is None:  # front_best, at the reward this env trains on
                        if self._front is None:
                            self._front = _start_of(front_best(energy_cost_weight_of(self.env)))
                        options = self._front
                return self.env.reset(seed=seed, options=options)

        return _GaitStarts(env)


def _start_of(entry: dict) -> dict:
    """reset() options that start an episode on a best_fixed.json gait."""
    return {"gait": [float(v) for v in entry["state"]],
            "alpha": float(entry["controls"]["alpha_lock"])}


def _env_default_energy_cost_weight() -> float:
    import inspect

    from bentknee_gym.envs._base import WalkerEnvBase

    return float(inspect.signature(WalkerEnvBase.__init__).parameters["energy_cost_weight"]
                 .default)


def training_energy_cost_weight(env_kwargs: dict, hyperparams: dict) -> float:
    """The energy weight a train.py run's training reward had, from its config.json (its
    env_kwargs and its hyperparameters as run): a TrainingReward wrapper sets it on the envs
    after they are made, so it wins; else env_kwargs' energy_cost_weight; else the env's
    default. (train.py drops the file's TrainingReward when --env-kwargs sets the weight.)"""
    wrappers = hyperparams.get("env_wrapper") or []
    for w in wrappers if isinstance(wrappers, list) else [wrappers]:
        if isinstance(w, dict) and "agents.learning.priors.TrainingReward" in w:
            kw = w["agents.learning.priors.TrainingReward"] or {}
            return float(kw.get("energy_cost_weight", _env_default_energy_cost_weight()))
        if w == "agents.learning.priors.TrainingReward":
            return _env_default_energy_cost_weight()
    if "energy_cost_weight" in env_kwargs:
        return float(env_kwargs["energy_cost_weight"])
    return _env_default_energy_cost_weight()


class TrainingReward:
    """The training envs' energy weight of the reward (the env's own energy_cost_weight, 1 by
    default) set from the hyperparams file, so that the Zoo and train.py train on the same
    reward although the Zoo's files carry no env arguments. The benchmark judges speed, falls
    and cost of transport itself, whatever the training reward was.

        env_wrapper:
          - agents.learning.priors.TrainingReward: {energy_cost_weight: 0}
    """

    EVALUATION = True  # train.py's evaluations (which pick the best model) score the same reward

    def __new__(cls, env, energy_cost_weight: float | None = None):
        w = _env_default_energy_cost_weight() if energy_cost_weight is None else \
            energy_cost_weight
        if isinstance(w, bool) or not isinstance(w, (int, float)) or not 0 <= w < float("inf"):
            raise ValueError(f"energy_cost_weight must be a finite number >= 0, got {w!r}")
        env.unwrapped.energy_cost_weight = float(w)
        return env


class TrainingDisturbances:
    """The env's own disturbances (pushes at the hip, uneven ground, randomised masses and
    lengths: the env arguments push_rate, push_impulse, ground_height, mass_fraction,
    length_fraction) set from the hyperparams file, so that a robust recipe is the file alone,
    for train.py and the Zoo alike. The evaluation env gets them too (train.py keeps the best
    model by its evaluations: the one that walks best under them); the benchmark runs its own
    conditions whatever the training saw.

        env_wrapper:
          - agents.learning.priors.TrainingDisturbances: {push_rate: 1.0, push_impulse: 0.4}
    """

    EVALUATION = True

    def __new__(cls, env, **disturbances: float):
        env.unwrapped.set_disturbances(**disturbances)  # validates names and ranges
        return env


class DisturbanceMix(gym.Wrapper):
    """One disturbance at a time: each episode walks under one of the given disturbances alone,
    or none, drawn uniformly (push: push_rate with push_impulse; ground: ground_height; mass:
    mass_fraction; length: length_fraction), as the benchmark measures them, one condition at a
    time. TrainingDisturbances puts them all on at once, a harder walk than any benchmark
    condition, and so trains a more cautious, slower policy. The evaluation env mixes them too.
    The draw is seeded by the episode's reset seed (else it goes on from the last one).

        env_wrapper:
          - agents.learning.priors.DisturbanceMix: {push_rate: 1.0, push_impulse: 0.4,
                                                    ground_height: 0.005, mass_fraction: 0.1}
    """

    EVALUATION = True
    GROUPS = {"push": ("push_rate", "push_impulse"), "ground": ("ground_height",),
              "mass": ("mass_fraction",), "length": ("length_fraction",)}

    def __init__(self, env, **disturbances: float):
        super().__init__(env)
        env.unwrapped.set_disturbances(**disturbances)  # validates names and ranges
        self.names = self.condition_names(**disturbances)
        self.choices = [{}] + [{k: disturbances[k] for k in self.GROUPS[g] if k in disturbances}
                               for g in self.names[1:]]
        self.rng = np.random.default_rng(0)
        # train.py's evaluation with --select worst sets this to an index of names for its
        # next episode (an equal share of them each), then back to None (drawn again).
        self.condition: int | None = None
        self.walked = 0  # the index of names the current episode walks

    @classmethod
    def condition_names(cls, **disturbances: float) -> list[str]:
        """"none" and each group of GROUPS that disturbances name, in GROUPS' order."""
        return ["none"] + [g for g, keys in cls.GROUPS.items()
                           if any(k in disturbances for k in keys)]

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        drawn = int(self.rng.integers(len(self.choices)))  # drawn always: same stream either way
        self.walked = drawn if self.condition is None else self.condition
        self.env.unwrapped.set_disturbances(**self.choices[self.walked])
        return self.env.reset(seed=seed, options=options)
