"""The figures of a walking step (or of several: a period-2 gait), computed in one place.

Used by Walker.step (StepResult), gait's period-2 gait and both environments' info.

A clearance never measured is inf. The minimum clearance of a step is taken where the swing
foot's height has a local minimum after lift-off, and where the foot passes the support foot;
a step that ends (or falls) before either has no finite clearance, and inf is the value that
composes: the clearance of two steps is the min of theirs, and "clearance above 1 cm" holds
for a step that never came near the ground.
"""

from __future__ import annotations

import math

NO_CLEARANCE = 1e9
"""The kernel's starting value of a step's smallest clearance (hs and out hold floats with no
inf or NaN); anything at or above it is reported as inf."""


def step_metrics(step_length: float, period: float, input_energy: float, hip_work_abs: float,
                 mg: float, min_clearance: float, fell: bool = False) -> dict:
    """speed, input_power (paper eq. 6), mechanical_power, specific_cost (paper eq. 7) and
    min_clearance of a step of step_length [m] taking period [s], with input_energy (the
    integral of |dtheta2 T2|) and hip_work_abs (the integral of |T2 (dtheta1 + dtheta2)|) [J];
    mg: the walker's weight [N]. A fallen step (fell) has speed 0 and specific cost inf; a
    non-finite period or energy counts as 0 (no value is NaN)."""
    T = period if math.isfinite(period) else 0.0
    e_in = input_energy if math.isfinite(input_energy) else 0.0
    w_abs = hip_work_abs if math.isfinite(hip_work_abs) else 0.0
    V = step_length / T if (T > 0.0 and not fell) else 0.0
    P = e_in / T if T > 0.0 else 0.0
    clr = min_clearance if (math.isfinite(min_clearance) and min_clearance < NO_CLEARANCE) \
        else math.inf
    return {"step_length": step_length, "period": T, "speed": V, "input_power": P,
            "mechanical_power": w_abs / T if T > 0.0 else 0.0,
            "specific_cost": P / (mg * V) if V > 0.0 else math.inf,
            "min_clearance": clr}
