"""Step-to-step feedback on a within-step profile of BentKneeWalkerContinuous-v0: NON-learned.

agents.controllers.profile_gaits finds the period-1 gaits of a profile of k and ankle torque (knots in the
time since heel strike, the lock angle fixed at the env's alpha) and climbs them to the fastest
(1.22 m/s at alpha = 10 deg, open-loop unstable: largest multiplier 2.08); the chain here
stops at 1.13 (TOP_SPEED), the fastest it holds from the common start. This module holds
them the way agents.controllers.gait_chain_lqr holds v0's constant-action gaits (its GaitChainFeedback and
lqr_gain, reused): a chain of gaits from the paper's to the top, each with the discrete LQR
gain of its step map linearised in the post-impact state and the profile's knot values
(agents.controllers.profile_gaits.derivatives), and the nearest-gait rule with a lookahead climbing it.

The chain: the paper's profile (k = 8, no torque) moved in a straight line to the own_gait kick
profile of agents/best_fixed_continuous.json (each gait continued from the previous), then the
gaits agents.controllers.profile_gaits.climb visits from there to the top.

In the env the policy acts every control_dt from the observation. At the first interval after a
heel strike (the observation's time since strike tau has dropped) it estimates the post-impact
state (angles moved back by tau times the observed rates; the rates as observed) and fixes the
step's profile by the law; each interval then takes the knot at its midpoint in time since
strike (as agents.controllers.fixed.KickProfilePolicy). What the design does not model: the grid is not
aligned with heel strikes, so the first tau of each step still runs the previous interval's
action and the profile is sampled up to control_dt / 2 off its knots; the feedback absorbs it.
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from agents.controllers import profile_gaits as pg
from agents.controllers.gait_chain_lqr import (
    INTERIOR,
    Q_DIAG,
    R_WEIGHT,
    GaitChainFeedback,
    lqr_gain,
)
from bentknee_gym.envs import CONTINUOUS_ID

NAME = "linear feedback on a profile"
LOOKAHEAD = 3
"""Links up the chain from the nearest gait to the gait whose law acts (as agents.controllers.gait_chain_lqr)."""
LINKS_TO_KICK = 10
"""Gaits on the straight segment from the paper's profile to own_gait's kick profile."""
CLIMB_ITERATIONS = 80
TOP_SPEED = 1.14
"""The chain stops at the climb's last gait no faster than this [m/s] (its gait: 1.130 m/s,
largest multiplier 1.11). Measured on the benchmark's 30 nominal episodes (seeds 1000-1029,
from the common start) with LOOKAHEAD 3 (2 in brackets): top 1.086 m/s walks 1.066 (1.058),
1.101: 1.088 (1.075), 1.116: 1.096 (1.087), 1.130: 1.113 (1.090), all without a fall; 1.152
(multiplier 1.19) falls (scuffs) in 11 (5) of 30, the next gait of the climb (1.184,
multiplier 1.67) in every episode. Gaits inserted between 1.152 and 1.184 by interpolating
the profile made it worse."""


def chain(env, knots: pg.Knots = pg.KNOTS, links: int = LINKS_TO_KICK,
          iterations: int = CLIMB_ITERATIONS, top_speed: float = math.inf
          ) -> list[pg.ProfileGait]:
    """The chain of gaits, slowest first (see the module), the climb's up to top_speed."""
    paper, own = pg.starts(env, knots)[:2]
    g = pg.solve(env, knots, paper[1], paper[2])
    if g is None:
        raise ValueError("the paper's profile has no gait: the env's walker is not the paper's")
    out = [g]
    for s in np.linspace(0.0, 1.0, links + 1)[1:]:
        g = pg.solve(env, knots, paper[1] + s * (own[1] - paper[1]), out[-1].x)
        if g is None:
            raise ValueError(f"the chain of gaits breaks at {s:.2f} of the way from the "
                             f"paper's profile to own_gait's")
        out.append(g)
    path: list = []
    pg.climb(env, out[-1], iterations=iterations, path=path)
    return out + [g for g in path[1:] if g.speed <= top_speed]


def gain(env, g: pg.ProfileGait) -> np.ndarray:
    """The LQR gain (n_p x 7, zero rows for the knots on a face of the box, zero column for
    alpha) of the step map at gait g, in the knot values."""
    D, _ = pg.derivatives(env, g.knots, g.x, g.p)
    A = D[:, :6] + np.eye(6)
    idx = [i for i in range(g.p.size) if abs(g.p[i]) < INTERIOR]
    K = np.zeros((g.p.size, 7))
    K[np.ix_(idx, range(6))] = lqr_gain(A, D[:, 6:][:, idx], np.diag(Q_DIAG[:6]),
                                        R_WEIGHT * np.eye(len(idx)))
    return K


class ProfileFeedbackPolicy:
    """The controller as a policy of the continuous env (SB3's predict, one observation)."""

    def __init__(self, env, gaits: list, gains: list, lookahead: int = LOOKAHEAD,
                 name: str = NAME):
        u = env.unwrapped
        self.knots = gaits[0].knots
        self.control_dt = float(u.control_dt)
        self.alpha = float(u._alpha_lock)
        self.law = GaitChainFeedback([g.x for g in gaits], [g.p for g in gaits], gains,
                                     [g.speed for g in gaits], lookahead, name)
        self.speeds = self.law.speeds
        self.name = name
        self.reset_options = None
        self._env = env
        self.reset()

    def reset(self, seed: Optional[int] = None) -> None:
        """Forget the step in progress (the benchmark calls it before each episode)."""
        self._tau = math.inf
        self._p: Optional[np.ndarray] = None

    def step_profile(self, observation) -> np.ndarray:
        """The profile of the step that has just begun, from its first observation."""
        o = np.asarray(observation, dtype=np.float64)
        tau = o[7]
        x = np.empty(7)
        x[:3] = o[:3] - tau * o[3:6]
        x[3:6] = o[3:6]
        x[6] = o[8]
        return self.law.action(x)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        o = np.asarray(observation, dtype=np.float64)
        if o.ndim != 1:
            raise ValueError("ProfileFeedbackPolicy takes one observation at a time (it "
                             "remembers the step in progress)")
        tau = float(o[7])
        if self._p is None or tau < self._tau:
            self._p = self.step_profile(o)
        self._tau = tau
        j = int((tau + 0.5 * self.control_dt) / self.control_dt)
        i = self.knots.index(j)
        return np.array([self._p[i], self._p[self.knots.n + i]], dtype=np.float32), state

    def __repr__(self) -> str:
        return f"ProfileFeedbackPolicy({len(self.law.X)} gaits, lookahead {self.law.lookahead})"


_BUILT: dict = {}


def build(env=None, lookahead: int = LOOKAHEAD) -> ProfileFeedbackPolicy:
    """The controller on the benchmark's continuous env (the chain and gains cached per
    process; some 30 s the first time)."""
    from agents.controllers.kick_profile import env_kwargs
    from agents.evaluation.episodes import make_env

    e = make_env(CONTINUOUS_ID, **env_kwargs()) if env is None else env
    key = id(env) if env is not None else None
    if key not in _BUILT:
        gaits = chain(e, top_speed=TOP_SPEED)
        _BUILT[key] = (gaits, [gain(e, g) for g in gaits])
    return ProfileFeedbackPolicy(e, *_BUILT[key], lookahead=lookahead)


DEFAULT_FIGURE = "docs/figures/profile_feedback.png"


def _main(argv) -> int:
    import argparse
    from pathlib import Path

    ap = argparse.ArgumentParser(prog="python -m agents.controllers.profile_lqr",
                                 description="The chain of profile gaits, its LQR, and one step "
                                             "of the controller from the common start.")
    ap.add_argument("--episodes", type=int, default=30,
                    help="nominal benchmark episodes to walk (seeds 1000 ...)")
    ap.add_argument("--figure", default=None, metavar="PATH",
                    help=f"draw k(t) and the ankle torque of one step (e.g. {DEFAULT_FIGURE})")
    args = ap.parse_args(argv)
    from agents.evaluation import episodes

    if not 0 <= args.episodes <= episodes.MAX_EPISODES:
        ap.error(f"--episodes must be an integer in [0, {episodes.MAX_EPISODES}], got "
                 f"{args.episodes}")
    from agents.controllers import kick_profile
    from agents.evaluation import step_controls
    from agents.evaluation.conditions import nominal

    c = build()
    gaits = _BUILT[None][0]
    print(f"{len(gaits)} gaits, lookahead {c.law.lookahead}")
    for j, (g, K) in enumerate(zip(gaits, c.law.K)):
        D, _ = pg.derivatives(c._env, g.knots, g.x, g.p)
        A, B = D[:, :6] + np.eye(6), D[:, 6:]
        cl = np.max(np.abs(np.linalg.eigvals(A - B @ K[:, :6])))
        print(f"{j:3d}: {g.speed:.4f} m/s, period {g.metrics['period']:.3f} s, open loop "
              f"{g.multiplier:.3f}, closed loop {cl:.3f}")
    if args.episodes:
        s = episodes.evaluate(c, nominal(), args.episodes, episodes.DEFAULT_SEED,
                              CONTINUOUS_ID)["summary"]
        print(f"nominal, {args.episodes} episodes from the common start: "
              f"{s['speed_mean']:.4f} m/s, success {s['success_rate']:.2f}")
    if args.figure:
        c.reset()
        step = step_controls.continuous_step(c)
        fixed = kick_profile.load()["on_own_gait"]
        fixed = {"controls": {k: v for k, v in fixed["controls"].items() if k != "alpha_lock"},
                 "period": fixed["period"], "step_length": fixed["step_length"],
                 "speed": fixed["speed"]}
        path = step_controls.plot(step, None, fixed, Path(args.figure), cont_name=NAME)
        print(f"wrote {path}")
    return 0


def main(argv=None) -> int:
    from bentknee_gym.cli import run_guarded

    return run_guarded("python -m agents.controllers.profile_lqr", _main, argv)


if __name__ == "__main__":
    import sys

    sys.exit(main())
