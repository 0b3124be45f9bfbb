"""One seeded episode of a policy, and the envs episodes run in.

A policy is anything with Stable-Baselines3's ``predict(observation, state=None,
episode_start=None, deterministic=True) -> (action, state)``; observations may be one (n,)
array or a batch (b, n). A controller may also have ``reset_options``: the ``options`` of its
episodes' ``env.reset``, and ``reset(seed)``, called before each episode.

Speed of an episode: the distance the hip advanced / max(simulated time, max_sim_time), so a
walker that falls is charged the rest of the episode standing still.
"""

from __future__ import annotations

import json
import math
from typing import Optional

import numpy as np

from bentknee_gym.envs import V0_ID

from .conditions import Condition, nominal
from .statistics import summarise

DEFAULT_EPISODES = 30
MAX_EPISODES = 1000
"""The most episodes per condition any command takes (a benchmark of 1000 is some hours)."""
DEFAULT_SEED = 1000


def make_env(env_id: str = V0_ID, **env_kwargs):
    """gym.make with the package imported (registers the environments)."""
    import gymnasium as gym

    import bentknee_gym  # noqa: F401  (registers the environments)

    return gym.make(env_id, **env_kwargs)


def controls_of(env, action) -> dict[str, float]:
    """The physical controls an action stands for (for BentKneeWalker-v0: k [N m/rad], the
    lock angle [deg], the kick's amplitude [N m], onset [s] and duration [s]): the env's own
    ``controls()``, so the numbers follow its constructor ranges."""
    return env.unwrapped.controls(np.asarray(action, dtype=np.float64))


def _f(info: dict, key: str, default: float = math.nan) -> float:
    v = info.get(key, default)
    try:
        return float(v)
    except (TypeError, ValueError):
        return default


def step_energies(info: dict, mg: float) -> tuple[float, float]:
    """(hip input energy of eq. 6 [J], positive actuator work hip + ankle [J]) of one step."""
    period = _f(info, "period")
    e_in = _f(info, "input_power") * period
    w_pos = _f(info, "hip_work_positive", math.nan) + _f(info, "ankle_work", 0.0)
    return e_in, w_pos


def run_episode(env, policy, seed: int, record: bool = False) -> dict:
    """One episode from env.reset(seed=seed) with policy.predict(deterministic=True)."""
    if hasattr(policy, "reset"):
        policy.reset(seed)
    obs, info = env.reset(seed=int(seed), options=getattr(policy, "reset_options", None))
    u = env.unwrapped
    x0 = _f(info, "x_position", 0.0)
    mg = float(u.episode_params.total_mass * u.episode_params.gravity) \
        if hasattr(u, "episode_params") else 8.0 * 9.81
    t_max = float(getattr(u, "max_sim_time", 20.0))
    steps, lengths, periods = 0, [], []
    e_in = w_pos = ret = 0.0
    trace = []
    terminated = truncated = False
    while not (terminated or truncated):
        action, _ = policy.predict(obs, deterministic=True)
        if record:
            trace.append({"obs": [float(x) for x in obs],
                          "action": [float(x) for x in np.asarray(action).ravel()],
                          "controls": controls_of(env, action)})
        obs, r, terminated, truncated, info = env.step(action)
        ret += float(r)
        steps += 1
        # v0: every env step is a walking step. The continuous env repeats the last step's
        # metrics in every interval and flags the interval with the heel strike.
        new_step = bool(info.get("heel_strike", True))
        L, T = _f(info, "step_length"), _f(info, "period")
        if new_step and not info.get("fall") and math.isfinite(L) and math.isfinite(T) \
                and T > 0:
            lengths.append(L)
            periods.append(T)
        if new_step or info.get("fall"):
            # Works of the step (for a falling v0 step: up to the fall).
            a, b = step_energies(info, mg)
            e_in += a if math.isfinite(a) else 0.0
            w_pos += b if math.isfinite(b) else 0.0
        if record:
            trace[-1].update({k: _f(info, k) for k in ("step_length", "period", "speed",
                                                        "ankle_work", "input_power")})
    x1 = _f(info, "x_position", x0)
    sim_time = _f(info, "sim_time", math.nan)
    dist = x1 - x0
    ep = {"seed": int(seed), "steps": steps, "distance": dist, "sim_time": sim_time,
          "speed": dist / max(sim_time, t_max) if math.isfinite(sim_time) else math.nan,
          "fell": bool(terminated), "fall": info.get("fall") if terminated else None,
          "return": ret, "mg": mg, "input_energy": e_in, "positive_work": w_pos,
          "step_lengths": lengths, "periods": periods}
    if record:
        ep["trace"] = trace
    return ep


_ENVS: dict = {}


def env_for(condition: Condition, env_id: str = V0_ID, env_kwargs: Optional[dict] = None):
    """One env per (env_id, kwargs) in this process (gaits are found once per walker)."""
    kw = {**(env_kwargs or {}), **condition.kwargs}
    key = (env_id, json.dumps(kw, sort_keys=True))
    if key not in _ENVS:
        _ENVS[key] = make_env(env_id, **kw)
    return _ENVS[key]


def evaluate(policy, condition: Condition, n_episodes: int = DEFAULT_EPISODES,
             seed: int = DEFAULT_SEED, env_id: str = V0_ID, env=None,
             env_kwargs: Optional[dict] = None, keep_episodes: bool = False) -> dict:
    """Run episodes seed, seed + 1, ... of one condition; returns summary (and episodes)."""
    if env is None or condition.kwargs:
        env = env_for(condition, env_id, env_kwargs)
    eps = [run_episode(env, policy, seed + i) for i in range(n_episodes)]
    out = {"summary": summarise(eps)}
    if keep_episodes:
        out["episodes"] = [{k: v for k, v in e.items() if k not in ("step_lengths", "periods")}
                           for e in eps]
    return out


def action_trace(policy, seed: int = DEFAULT_SEED, condition: Optional[Condition] = None,
                 env_id: str = V0_ID) -> dict:
    """One episode with every step's observation, action and the controls they mean."""
    env = env_for(condition or nominal(), env_id)
    return run_episode(env, policy, seed, record=True)
