"""The integrator settings of each use of the simulator, in one place.

A :class:`SolverSettings` is what every ``Walker`` takes: the method, the RK4 step and the
DOPRI5 tolerance (the unused one is carried along, so switching ``method`` needs no other
change). The presets are the defaults of the functions named in their docstrings; a test
pins each function's signature to its preset, so a default changes here or not at all.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from .simulator import check_integrator


@dataclass(frozen=True)
class SolverSettings:
    method: str = "dopri5"
    """'rk4' (fixed step dt) or 'dopri5' (adaptive, local error below tol)."""
    dt: float = 1e-3
    """RK4 step [s], in (0, simulator.RK4_DT_MAX]."""
    tol: float = 1e-10
    """DOPRI5 tolerance, in (0, 1)."""

    def __post_init__(self) -> None:
        check_integrator(self.method, self.dt, self.tol)

    def kwargs(self) -> dict[str, Any]:
        """method, dt and tol as keyword arguments of Walker, find_gait and the environments."""
        return {"method": self.method, "dt": self.dt, "tol": self.tol}

    def replace(self, **changes: Any) -> "SolverSettings":
        return dataclasses.replace(self, **changes)


SIMULATION = SolverSettings("dopri5", 1e-3, 1e-10)
"""Walker, simulate() and ``bentknee simulate``: adaptive steps, accurate to about 1e-10 per
step, for forward walks that are read as the model's answer."""
GAIT = SolverSettings("rk4", 1e-3, 1e-11)
"""find_gait, its step map, the sweeps (sweep.SOLVER_DEFAULTS) and ``bentknee gait``: the
paper's RK4 on a fixed 1 ms grid, which keeps the step-to-step map exactly smooth for Newton's
method (an adaptive step sequence jumps with the state); tol for method='dopri5'."""
ENV = SolverSettings("dopri5", 1e-3, 1e-9)
"""The environments' method, dt and tol arguments: at 1e-9 the paper controller's per-step
speed matches find_gait to 2.3e-10 (docs/environments.md), about 4x faster than RK4 at 1 ms."""
TRAINING = ENV.replace(tol=1e-6)
"""train.py's --sim-tol for its training and evaluation envs: 1e-6 is about 2.4x faster than
ENV for the same gaits to 1e-4 m (docs/training.md); the benchmark always runs ENV."""
