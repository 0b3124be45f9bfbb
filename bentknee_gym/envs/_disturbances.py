"""Disturbances for robustness work: pushes at the hip, uneven ground, randomised bodies.

All off by default; every random number comes from the environment's np_random, in a fixed
order, so a seed fixes an episode bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..params import WalkerParams, number


@dataclass(frozen=True)
class Disturbances:
    push_rate: float = 0.0
    """Mean number of pushes per second of simulated time (a Poisson process) [1/s]."""
    push_impulse: float = 0.0
    """Largest push: each is a horizontal impulse at the hip uniform in [-push_impulse,
    push_impulse] [N s] (positive forward)."""
    ground_height: float = 0.0
    """Each new contact point lies at a height uniform in [-ground_height, ground_height] [m]
    above the nominal ground (level or sloped)."""
    mass_fraction: float = 0.0
    """Per episode, thigh, shank and hip masses each scaled by a factor uniform in
    [1 - f, 1 + f] (inertias scale with them)."""
    length_fraction: float = 0.0
    """Per episode, thigh and shank lengths each scaled by a factor uniform in [1 - f, 1 + f]
    (centres of mass scale with them, inertias with the square)."""

    def __post_init__(self) -> None:
        number("push_rate", self.push_rate, 0.0, 1000.0, unit="1/s")
        number("push_impulse", self.push_impulse, 0.0, 100.0, unit="N s")
        number("ground_height", self.ground_height, 0.0, 0.5, unit="m")
        number("mass_fraction", self.mass_fraction, 0.0, 1.0, hi_open=True)
        number("length_fraction", self.length_fraction, 0.0, 1.0, hi_open=True)

    def pushes(self) -> "Pushes":
        """A push schedule of these disturbances (empty until reset)."""
        return Pushes(self.push_rate, self.push_impulse)

    def ground(self) -> "Ground":
        """The contact heights of these disturbances (level until reset)."""
        return Ground(self.ground_height)

    @property
    def randomises_body(self) -> bool:
        return self.mass_fraction > 0.0 or self.length_fraction > 0.0

    def episode_params(self, params: WalkerParams, rng: np.random.Generator) -> WalkerParams:
        """The walker of one episode: params itself unless bodies are randomised."""
        if not self.randomises_body:
            return params
        fm = rng.uniform(1.0 - self.mass_fraction, 1.0 + self.mass_fraction, size=3)
        fl = rng.uniform(1.0 - self.length_fraction, 1.0 + self.length_fraction, size=2)
        return params.replace(
            thigh_mass=params.thigh_mass * fm[0], shank_mass=params.shank_mass * fm[1],
            hip_mass=params.hip_mass * fm[2],
            thigh_length=params.thigh_length * fl[0], shank_length=params.shank_length * fl[1],
            thigh_com=params.thigh_com * fl[0], shank_com=params.shank_com * fl[1],
            thigh_inertia=params.thigh_inertia * fm[0] * fl[0] ** 2,
            shank_inertia=params.shank_inertia * fm[1] * fl[1] ** 2)


class Pushes:
    """The push schedule of an episode: absolute times [s] and impulses [N s], drawn ahead
    from the Poisson process as far as a caller needs."""

    def __init__(self, rate: float, impulse: float):
        self.on = rate > 0.0 and impulse > 0.0
        self.rate, self.impulse = rate, impulse
        self.times = np.zeros(0)
        self.impulses = np.zeros(0)
        self._rng = None
        self._last = 0.0

    def reset(self, rng: np.random.Generator) -> None:
        self._rng = rng
        self._last = 0.0
        self.times = np.zeros(0)
        self.impulses = np.zeros(0)

    @property
    def next_time(self) -> float:
        return float(self.times[0]) if self.times.size else math.inf

    def upto(self, t_end: float) -> tuple[np.ndarray, np.ndarray]:
        """The pending pushes, drawn at least as far as t_end."""
        if self.on and self._last <= t_end:
            t, ts, js = self._last, [], []
            while t <= t_end:
                t += self._rng.exponential(1.0 / self.rate)
                ts.append(t)
                js.append(self._rng.uniform(-self.impulse, self.impulse))
            self._last = t
            self.times = np.concatenate([self.times, ts])
            self.impulses = np.concatenate([self.impulses, js])
        return self.times, self.impulses

    def pop(self, n: int = 1) -> None:
        self.times = self.times[n:]
        self.impulses = self.impulses[n:]


class Ground:
    """Heights of the contact points: the pending one (where the swing foot will land) is
    drawn when the previous step lands, so the walker's delta is known for the whole swing."""

    def __init__(self, height: float):
        self.height = height
        self.pending = 0.0
        self.footholds: list[tuple[float, float]] = []
        """(world position along the ground, height) of the contacts so far, for rendering."""

    def reset(self, rng: np.random.Generator, contact: float) -> None:
        self._rng = rng
        self.footholds = [(contact, 0.0)]
        self.pending = self._draw()

    def _draw(self) -> float:
        return self._rng.uniform(-self.height, self.height) if self.height > 0.0 else 0.0

    def delta(self, support_height: float) -> float:
        """Height of the pending contact above the support ground [m] (simulator's delta)."""
        return self.pending - support_height

    def landed(self, contact: float) -> None:
        self.footholds.append((contact, self.pending))
        if len(self.footholds) > 64:
            del self.footholds[0]
        self.pending = self._draw()
