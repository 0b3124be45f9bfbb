"""The fixed controllers: the same action, or the same kick profile, at every step.

- :func:`paper_baseline`: the paper's controller, k = 8 N m/rad, swing knee locking (and so the
  next support bend) at alpha = 10 deg, no kick: ``env.unwrapped.baseline_action()``.
- :func:`best_fixed_baseline`: a *constant* action of BentKneeWalker-v0 (hip gain, lock angle
  and a kick of fixed amplitude, onset and duration every step) from ``agents/best_fixed.json``,
  which :mod:`agents.controllers.frontier` writes: ``"from_start"``, the best from the
  benchmark's common start, or ``"on_own_gait"``, the fastest stable gait of a constant action
  that walks every nominal episode started on that gait plus the reset noise
  (:attr:`FixedActionPolicy.reset_options`). Regenerate the JSON with::

      nice .venv/bin/python -m agents.controllers.frontier --seed 0

  (the JSON records the exact command, seed, budget and wall time it was made with).
- :class:`KickProfilePolicy`: a constant action of v0 as a policy of the continuous env.
- :class:`RandomPolicy`: uniform random actions.

Every controller has Stable-Baselines3's ``predict()`` (:mod:`agents.evaluation.episodes`).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from bentknee_gym.envs import V0_ID

from ..evaluation.episodes import controls_of, make_env
from ..paths import BEST_FIXED_PATH

REGENERATE = "nice .venv/bin/python -m agents.controllers.frontier --seed 0"


class FixedActionPolicy:
    """The same action at every step, whatever the observation (the fixed-gain controllers)."""

    def __init__(self, action: Sequence[float], name: str = "fixed",
                 controls: Optional[dict] = None, reset_options: Optional[dict] = None):
        self.action = np.asarray(action, dtype=np.float32).copy()
        self.name = name
        self.controls = dict(controls or {})
        self.reset_options = reset_options
        """env.reset options of this controller's episodes (None: the env's own start)."""

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(observation)
        if obs.ndim >= 2:
            return np.repeat(self.action[None, :], obs.shape[0], axis=0), state
        return self.action.copy(), state

    def __repr__(self) -> str:
        return f"FixedActionPolicy({self.name!r}, {self.action.tolist()})"


class KickProfilePolicy:
    """A constant action of BentKneeWalker-v0 (hip gain k, a kick of amplitude kick_torque from
    kick_onset for kick_duration after each heel strike) as a policy of
    BentKneeWalkerContinuous-v0, which decides every control_dt: k at every interval, and the
    kick torque in the intervals whose midpoint lies inside [onset, onset + duration] of the
    time since heel strike (observation 7), else no ankle torque. The lock angle is not the
    policy's: the continuous env locks at its configured alpha.

    Why the midpoint: each kick edge then falls within control_dt / 2 of v0's (the first
    interval's start would delay both edges by up to control_dt). The profile is not exact: an
    interval's action holds to its end, so the edges are quantised to the control grid, which
    is not aligned with heel strikes, and a kick still on at a heel strike carries on into the
    next step until the interval ends (v0 cuts it at the strike). Both vanish with control_dt
    (tests/test_kick_profile.py measures it)."""

    def __init__(self, env, k: float, kick_torque: float = 0.0, kick_onset: float = 0.0,
                 kick_duration: float = 0.0, name: str = "kick profile",
                 reset_options: Optional[dict] = None):
        u = env.unwrapped
        if not hasattr(u, "control_dt"):
            raise ValueError(f"a kick profile is a policy of BentKneeWalkerContinuous-v0, not "
                             f"of {type(u).__name__}")
        for nm, v, lo, hi in (("k", k, *u.k_range),
                              ("kick_torque", kick_torque, *u.ankle_torque_range),
                              ("kick_onset", kick_onset, 0.0, math.inf),
                              ("kick_duration", kick_duration, 0.0, math.inf)):
            if not (math.isfinite(v) and lo <= v <= hi):
                raise ValueError(f"{nm} must be in [{lo:g}, {hi:g}], got {v!r}")
        self.control_dt = float(u.control_dt)
        self.onset, self.duration = float(kick_onset), float(kick_duration)
        self.off = u.action_for(k=k, ankle_torque=0.0)
        self.on = u.action_for(k=k, ankle_torque=kick_torque)
        self.name = name
        self.controls = {"k": float(k), "alpha_lock": math.degrees(u.params.alpha_rad),
                         "kick_torque": float(kick_torque), "kick_onset": self.onset,
                         "kick_duration": self.duration}
        self.reset_options = reset_options

    @classmethod
    def from_entry(cls, env, entry: dict, name: str = "kick profile",
                   own_gait: bool = False) -> "KickProfilePolicy":
        """From a best_fixed.json entry (its controls); own_gait: each episode starts on the
        entry's own period-1 gait (its lock angle must be the env's alpha)."""
        c = entry["controls"]
        opts = None
        if own_gait:
            alpha = math.degrees(env.unwrapped.params.alpha_rad)
            if abs(c["alpha_lock"] - alpha) > 1e-6:
                raise ValueError(f"the entry locks at {c['alpha_lock']:g} deg, the env at "
                                 f"{alpha:g} deg: its own gait is not a gait of this env")
            opts = own_gait_start(entry, env, c)
        return cls(env, c["k"], c["kick_torque"], c["kick_onset"], c["kick_duration"],
                   name=name, reset_options=opts)

    def kicking(self, observation) -> np.ndarray:
        t = np.asarray(observation, dtype=np.float64)[..., 7] + 0.5 * self.control_dt
        return (t >= self.onset) & (t < self.onset + self.duration)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        kick = self.kicking(observation)
        return np.where(kick[..., None], self.on, self.off).astype(np.float32), state

    def __repr__(self) -> str:
        return f"KickProfilePolicy({self.name!r}, {self.controls})"


class RandomPolicy:
    """Uniform random actions in [-1, 1]^n from its own seeded generator."""

    def __init__(self, n_actions: int, seed: int = 0, name: str = "random"):
        self.n = int(n_actions)
        self.seed = int(seed)
        self.rng = np.random.default_rng(seed)
        self.name = name

    def reset(self, seed: Optional[int] = None) -> None:
        self.rng = np.random.default_rng(self.seed if seed is None else seed)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(observation)
        shape = (obs.shape[0], self.n) if obs.ndim >= 2 else (self.n,)
        return self.rng.uniform(-1.0, 1.0, size=shape).astype(np.float32), state


def paper_baseline(env=None, env_id: str = V0_ID, env_kwargs: Optional[dict] = None
                   ) -> FixedActionPolicy:
    """The paper's controller (k = 8, alpha = 10 deg, no kick) as the env's exact action."""
    close = env is None
    if env is None:
        env = make_env(env_id, **(env_kwargs or {}))
    try:
        a = np.asarray(env.unwrapped.baseline_action(), dtype=np.float32)
        return FixedActionPolicy(a, "paper (k=8, alpha=10 deg)", controls_of(env, a))
    finally:
        if close:
            env.close()


def load_best_fixed(path: Path = BEST_FIXED_PATH) -> dict:
    if not Path(path).is_file():
        raise FileNotFoundError(f"{path} is missing; regenerate it with `{REGENERATE}`")
    from bentknee_gym.policies import read_json_file

    return read_json_file(Path(path))


BEST_FIXED_NAMES = {"from_start": "best fixed, from the start",
                    "on_own_gait": "best fixed, on its own gait"}
"""The benchmark's two best fixed rows (keys of best_fixed.json). "on_own_gait" is the
fastest stable gait that walks every nominal episode from its own gait plus the reset noise;
"own_gait", the fastest stable gait, is too close to the end of its branch for that."""


def best_fixed_baseline(which: str = "from_start", path: Path = BEST_FIXED_PATH,
                        env=None) -> FixedActionPolicy:
    """A constant action of best_fixed.json: "from_start" (episodes start as everyone's), or
    "on_own_gait", "own_gait", "ceiling" (each episode starts on that action's own period-1
    gait plus the env's reset noise; the gait is re-solved with the env's integrator from the
    JSON's state)."""
    if which not in ("from_start", "on_own_gait", "own_gait", "ceiling"):
        raise ValueError(f"which must be one of from_start, on_own_gait, own_gait, ceiling; "
                         f"got {which!r}")
    d = load_best_fixed(path)
    if which not in d:
        raise ValueError(f"{path} has no {which!r} entry; regenerate it with `{REGENERATE}`")
    e = d[which]
    opts = None
    if which != "from_start":
        opts = own_gait_start(e, make_env() if env is None else env)
    return FixedActionPolicy(e["action"], BEST_FIXED_NAMES.get(which, f"best fixed, {which}"),
                             e.get("controls"), opts)


def own_gait_start(entry: dict, env, controls: Optional[dict] = None) -> dict:
    """env.reset options that start a best_fixed.json entry on its own gait: the fixed point
    for the env's integrator (found by Newton from the entry's state) and its bend. controls:
    the entry's physical controls (default: its action through the env's map, v0's)."""
    from bentknee_gym import find_gait
    from bentknee_gym.simulator import AnkleTorque

    u = env.unwrapped
    c = controls if controls is not None else \
        u.controls(np.asarray(entry["action"], dtype=np.float32))
    g = find_gait(u.params.replace(k=c["k"], alpha=c["alpha_lock"]), entry["state"],
                  method=u.method, dt=u.dt, tol=u.tol, continuation=False, period2=False,
                  ankle=AnkleTorque.pulse(c["kick_torque"], c["kick_onset"],
                                          c["kick_duration"]))
    if not g.found:
        raise ValueError(f"the gait of {c} is not found near the recorded state with the env's "
                         f"integrator; regenerate best_fixed.json with `{REGENERATE}`")
    return {"gait": [float(v) for v in g.state], "alpha": c["alpha_lock"]}


def _main(argv: Optional[Sequence[str]]) -> int:
    ap = argparse.ArgumentParser(prog="python -m agents.controllers.fixed", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("show", help="print the cached best fixed controllers")
    ap.parse_args(argv)
    d = load_best_fixed()
    print(json.dumps({k: v for k, v in d.items() if k != "front"}, indent=2))
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    from bentknee_gym.cli import run_guarded

    return run_guarded("python -m agents.controllers.fixed", _main, argv)


if __name__ == "__main__":
    sys.exit(main())
