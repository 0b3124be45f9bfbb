"""A lookahead on the step map: at each heel strike, the action whose next two post-impact
states land nearest a target gait, found on the nominal walker's own model.

The linear feedback along gaits (agents.controllers.gait_chain_lqr) acts on the step map's
linearisation at its gaits; after a push, on rough ground or with other masses the state is
far from them and the linear law falls (it keeps none of 30 episodes at pushes of 0.4 N s).
This controller starts from the same law's action and improves it by Gauss-Newton on the
nonlinear step map, simulated on a copy of the nominal walker (the env itself, undisturbed):

- the cost of an action a from the post-impact state x is the distance (the LQR's weights)
  of the next state F(x, a), and of the one after it, F(F(x, a), a2) with a2 the linear law's
  action there, from the target gait's state, plus a small weight on a - a*;
- an action after which either step falls is refused; if the law's own action falls, up to
  12 actions drawn around it (seeded, so the controller is deterministic) are tried first;
- the target is the chain's acting gait while it climbs, and its top is a gait of the top's
  action with a lower lock angle (TOP_LOCK): the chain's own top (1.30 m/s) falls in the step
  of one forward push in five, a gait near 1.2 m/s in none (docs/studies/2026-12-22-
  worst-condition.md).

**A controller designed from the model, not learned**: it knows the nominal walker exactly
(not the disturbances) and simulates some 20-30 walking steps a decision (about 0.5 s of CPU
an episode). What it gives and how it was chosen: docs/studies/2026-12-22-step-lookahead.md.
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from agents.controllers import gait_chain_lqr as gl

NAME = "two-step lookahead on the step map"
TOP_LOCK: Optional[float] = None
"""The lock angle action of the target top; None: the chain's gait below its top (gait 20,
1.186 m/s), the fastest of the tops tried whose tuning episodes kept every walk under all
three headline disturbances."""
ACTION_WEIGHT = 1e-3
ITERATIONS = 2
TRIES = 12  # actions drawn around the law's when the law's own action falls


class StepLookahead:
    """SB3's predict() interface on one observation (the post-impact state and alpha)."""

    def __init__(self, top_lock: Optional[float] = TOP_LOCK, iterations: int = ITERATIONS,
                 action_weight: float = ACTION_WEIGHT, tol: float = 1e-6,
                 name: Optional[str] = None):
        from agents.evaluation.episodes import make_env

        self.model = make_env(tol=tol)  # the nominal walker, the controller's own copy
        self.chain = gl.build()
        self.top_lock = top_lock
        self.x_top, self.a_top, self.top_speed = top_gait(self.chain, top_lock)
        # The second step's law at the top: the LQR at the top gait itself (the chain's law
        # there aims at the faster, fragile gait above it).
        self.k_top = gl.gait_gain(self.model, self.x_top, self.a_top)[0]
        self.iterations, self.action_weight = int(iterations), float(action_weight)
        self.w = np.sqrt(np.asarray(gl.Q_DIAG))
        self.name = name or f"{NAME}, top {self.top_speed:.3f} m/s"
        self.reset_options = None

    def _target(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t = int(self.chain.target(x[None])[0])
        # the top's neighbours in the chain act towards the top gait (faster ones are fragile)
        if self.chain.speeds[t] >= self.top_speed - 1e-9 or t >= len(self.chain.X) - 2:
            return self.x_top, self.a_top
        return np.asarray(self.chain.X[t]), np.asarray(self.chain.A[t])

    def law(self, x: np.ndarray, target=None) -> np.ndarray:
        """The linear law: the chain's while it climbs, the top gait's own LQR at the top
        (target: x's, when the caller has it)."""
        xs, _ = self._target(x) if target is None else target
        if xs is self.x_top:
            return np.clip(self.a_top - self.k_top @ (x - self.x_top), -1.0, 1.0)
        return np.clip(self.chain.action(x), -1.0, 1.0)

    def residual(self, x: np.ndarray, a: np.ndarray, target) -> Optional[np.ndarray]:
        """The weighted distances of the next two states from the target, None if one falls."""
        xs, a_s = target
        x1, fell = gl.step_map(self.model, x, np.clip(a, -1.0, 1.0))
        if fell:
            return None
        x2, fell = gl.step_map(self.model, x1, self.law(x1))
        if fell:
            return None
        return np.concatenate([self.w * (x1 - xs), self.w * (x2 - xs),
                               math.sqrt(self.action_weight) * (a - a_s)])

    def action(self, observation) -> np.ndarray:
        x = np.asarray(observation, dtype=np.float64)
        target = self._target(x)
        a = self.law(x, target)
        r = self.residual(x, a, target)
        if r is None:
            rng = np.random.default_rng(0)
            for _ in range(TRIES):
                trial = np.clip(a + 0.3 * rng.standard_normal(a.size), -1.0, 1.0)
                r = self.residual(x, trial, target)
                if r is not None:
                    a = trial
                    break
            else:
                return a  # nothing tried survives two steps: the law's action
        cost = float(r @ r)
        for _ in range(self.iterations):
            J = np.empty((r.size, a.size))
            for i in range(a.size):
                h = 1e-3 if a[i] < 1.0 - 1e-3 else -1e-3  # inside the box
                ai = a.copy()
                ai[i] += h
                ri = self.residual(x, ai, target)
                if ri is None:
                    return a
                J[:, i] = (ri - r) / h
            step = -np.linalg.lstsq(J, r, rcond=None)[0]
            for frac in (1.0, 0.5, 0.25):
                trial = np.clip(a + frac * step, -1.0, 1.0)
                rt = self.residual(x, trial, target)
                if rt is not None and float(rt @ rt) < cost:
                    a, r, cost = trial, rt, float(rt @ rt)
                    break
            else:
                break
        return a

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        return self.action(observation).astype(np.float32), state

    def __repr__(self) -> str:
        return f"StepLookahead(top_lock={self.top_lock}, top {self.top_speed:.3f} m/s)"


_TOPS: dict = {}


def top_gait(chain, top_lock: Optional[float]) -> tuple[np.ndarray, np.ndarray, float]:
    """(post-impact state and alpha, action, speed) of the gait of the chain top's action with
    the lock angle action top_lock, continued from the chain's gait just below (cached); None:
    that gait below itself."""
    from agents.controllers.frontier import GaitOracle

    if top_lock is None:
        return (np.asarray(chain.X[-2], dtype=np.float64),
                np.asarray(chain.A[-2], dtype=np.float64), float(chain.speeds[-2]))
    key = (id(chain), top_lock)
    if key not in _TOPS:
        lo, hi = np.asarray(chain.A[-2], dtype=np.float64), np.asarray(chain.A[-1], np.float64)
        if not lo[1] - 1e-9 <= top_lock <= hi[1] + 1e-9:
            raise ValueError(f"top_lock must be in [{lo[1]:.4f}, {hi[1]:.4f}] (the chain's last "
                             f"link), got {top_lock}")
        a = hi.copy()
        a[1] = top_lock
        oracle = GaitOracle(gl.make_env())
        p = oracle.solve(a, np.asarray(chain.X[-2][:6]))
        if p is None:
            raise ValueError(f"no gait at top_lock {top_lock}")
        x = np.array([*p.gait.state, math.radians(p.controls["alpha_lock"])])
        _TOPS[key] = (x, a, float(p.speed))
    return _TOPS[key]


FRONT_TOPS = (0.9029, 0.9193, 0.9357, 0.9522)
"""Faster tops (lock-angle actions on the chain's last link, 1.198-1.245 m/s; the default's
1.186 is its low end) for the benchmark's front of speed against robustness: every gait of that
link has its kick at the box's face (10 N m), so a faster top answers a push with the lock
angle and the gain alone."""


def front_baselines(tops=FRONT_TOPS) -> list[StepLookahead]:
    """The lookahead with each of `tops` as its target top (the benchmark's robustness-only
    rows, beside agents.controllers.gait_chain_lqr.front_baselines' slower chain tops)."""
    return [StepLookahead(top_lock=t) for t in tops]


def lookahead_baseline() -> StepLookahead:
    """The benchmark's row (`--controller agents.controllers.step_lookahead:lookahead_baseline`)."""
    return StepLookahead()
