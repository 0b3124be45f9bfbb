"""Does a controller lie beyond the front of stable constant-action gaits?

agents/best_fixed.json's ``front`` (agents.controllers.frontier.stable_front) lists stable constant-action
gaits of BentKneeWalker-v0, each faster than every cheaper one, by cost of transport (positive
hip and ankle work / m g d, the benchmark's definition). As a function of cost it is a step
function: the fastest stable constant action that costs at most c,

    v_front(c) = max { v_i : c_i <= c }        (0 below the cheapest gait: standing costs 0)

A controller walking at speed v for cost of transport c lies beyond the front when
v > v_front(c): no stable constant-action gait is both as cheap and as fast. The margin is
v - v_front(c). The front was thinned to one gait per `resolution` (0.01 m/s) of speed, so a
gait the search found but dropped is at most that much faster than the step function; a margin
of (0, resolution] is therefore reported as within the front's resolution, not as beyond it.

The controller's speed is the lower end of its 95% interval over the benchmark's nominal
episodes (its mean when the interval is undefined); its cost of transport is the episodes'
total. Both include the start from the benchmark's common state, while the front's gaits are
periodic orbits walked from their own fixed point: the comparison favours the front.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

RESOLUTION = 0.01
"""[m/s] agents.controllers.frontier.stable_front's default thinning of the front (one gait per 0.01 m/s)."""


def front_speed(front: Sequence[dict], cost: float) -> Optional[dict]:
    """The front's fastest gait with cost_of_transport <= cost (None if every gait costs more)."""
    if not math.isfinite(cost):
        raise ValueError(f"cost of transport must be finite, got {cost!r}")
    ok = [p for p in front if p["cost_of_transport"] <= cost]
    return max(ok, key=lambda p: p["speed"], default=None)


def beyond_front(front: Sequence[dict], cost: float, speed: float,
                 resolution: float = RESOLUTION) -> dict:
    """The verdict for one controller: "yes" (faster than v_front(cost) by more than
    `resolution`), "within resolution" (faster by at most that) or "no"; the margin [m/s]
    and the front gait it is measured against."""
    if not front:
        raise ValueError("the front is empty (agents/best_fixed.json without a front?)")
    if not (math.isfinite(speed) and resolution >= 0):
        raise ValueError(f"speed must be finite and resolution >= 0, got {speed!r}, "
                         f"{resolution!r}")
    ref = front_speed(front, cost)
    v_front = 0.0 if ref is None else float(ref["speed"])
    margin = float(speed) - v_front
    verdict = "yes" if margin > resolution else ("within resolution" if margin > 0 else "no")
    return {"cost_of_transport": float(cost), "speed": float(speed), "front_speed": v_front,
            "front_cost_of_transport": None if ref is None else float(ref["cost_of_transport"]),
            "front_controls": None if ref is None else ref.get("controls"),
            "margin": margin, "beyond": verdict}


def _speed_of(summary: dict) -> float:
    lo = summary.get("speed_ci95", [math.nan])[0]
    return float(lo) if lo is not None and math.isfinite(lo) else float(summary["speed_mean"])


def checks(bench: dict, front: Sequence[dict], resolution: float = RESOLUTION) -> list[dict]:
    """beyond_front for every nominal row of a benchmark (agents.benchmark.run_benchmark's
    results and its nominal-only trade-off policies) but the random policy and rows without
    a finite cost of transport (e.g. every episode fell at once)."""
    kinds = {c["name"]: c["type"] for c in bench["meta"].get("controllers", [])}
    rows = [(n, r, kinds.get(n, "")) for n, r in bench["results"].items()]
    rows += [(n, r, "trade-off") for n, r in bench.get("nominal_only", {}).items()]
    out = []
    for name, res, kind in rows:
        s = res.get("nominal")
        if kind == "RandomPolicy" or s is None or not math.isfinite(s["cost_of_transport"]):
            continue
        out.append({"controller": name, "type": kind,
                    **beyond_front(front, s["cost_of_transport"], _speed_of(s), resolution)})
    return out


def markdown(rows: Sequence[dict], resolution: float = RESOLUTION) -> list[str]:
    """The report's table of :func:`checks` (lines)."""
    if not rows:
        return []
    out = [f"Beyond the front of stable constant-action gaits (agents/best_fixed.json `front`:"
           f" the fastest stable constant action at that cost of transport or less; speed: "
           f"the lower end of the nominal 95% interval; \"within resolution\": faster by at "
           f"most the front's {resolution:g} m/s thinning):", "",
           "| controller | cost of transport | speed [m/s] | front's speed at that cost | "
           "beyond the front | margin [m/s] |", "|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['controller']} | {r['cost_of_transport']:.3f} | {r['speed']:.3f} | "
                   f"{r['front_speed']:.3f} | {r['beyond']} | {r['margin']:+.3f} |")
    return out + [""]
