"""The benchmark's conditions: nominal, and each disturbance family at its strengths.

A condition is a set of env arguments (bentknee_gym's disturbances: pushes, uneven ground,
randomised masses and lengths) under which every controller walks the same seeded episodes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional, Sequence

# Disturbance families: the env argument that sets the strength, the stated strengths, and the
# arguments held fixed while it varies.
FAMILIES: dict[str, dict[str, Any]] = {
    "push": {"param": "push_impulse", "levels": [0.05, 0.1, 0.2, 0.4, 0.8], "unit": "N s",
             "fixed": {"push_rate": 1.0},
             "what": "horizontal impulses at the hip, uniform in +-strength, 1 per second "
                     "on average (Poisson)"},
    "ground": {"param": "ground_height", "levels": [0.0005, 0.001, 0.002, 0.005, 0.01], "unit": "m",
               "fixed": {},
               "what": "each new contact point at a height uniform in +-strength"},
    "mass": {"param": "mass_fraction", "levels": [0.1, 0.2, 0.3], "unit": "",
             "fixed": {},
             "what": "thigh, shank and hip masses each scaled by U(1 - f, 1 + f) per episode"},
    "length": {"param": "length_fraction", "levels": [0.05, 0.1, 0.2], "unit": "",
               "fixed": {},
               "what": "thigh and shank lengths each scaled by U(1 - f, 1 + f) per episode"},
}


@dataclass(frozen=True)
class Condition:
    family: str
    strength: float = 0.0
    kwargs: dict = field(default_factory=dict, hash=False, compare=False)

    @property
    def label(self) -> str:
        if self.family == "nominal":
            return "nominal"
        unit = FAMILIES[self.family]["unit"]
        return f"{self.family} {self.strength:g}{(' ' + unit) if unit else ''}"


def nominal() -> Condition:
    return Condition("nominal", 0.0, {})


def condition(family: str, strength: float) -> Condition:
    """One family at one strength, with the family's fixed arguments."""
    spec = FAMILIES[family]
    return Condition(family, float(strength), {**spec["fixed"], spec["param"]: float(strength)})


def conditions(families: Optional[Sequence[str]] = None) -> list[Condition]:
    """Nominal first, then each family at each of its strengths."""
    fams = list(FAMILIES) if families is None else [f for f in families if f != "nominal"]
    return [nominal()] + [condition(f, s) for f in fams for s in FAMILIES[f]["levels"]]


HEADLINE = (("push", 0.4), ("ground", 0.005), ("mass", 0.1))
"""The three disturbances a fast and robust policy is held to (README's table, the robustness
front): pushes of up to 0.4 N s once a second, ground of +-5 mm, masses +-10%."""


TARGET_SPEED, TARGET_SUCCESS = 1.22, 0.97
"""The fast-and-robust target: nominal speed >= 1.22 m/s with no fall (0.92 x the ceiling)
and success >= 0.97 under each HEADLINE disturbance (the corner the robustness plot marks)."""


def headline() -> list[Condition]:
    return [condition(f, s) for f, s in HEADLINE]
