"""The tasks of a sweep, top-level functions that worker processes import by name: a walker's
gait by continuation from its neighbour's (:func:`gait_point`) and walkability by forward
simulation (:func:`walk_point`), with the points they take."""

from __future__ import annotations

import dataclasses
from typing import Optional, Sequence

from ..params import WalkerParams
from ..solver import GAIT

SOLVER_DEFAULTS = {**GAIT.kwargs(), "period2": True}
"""find_gait's options of a sweep's gait points (solver.GAIT and the period-2 search)."""
WALK_SECONDS = 30.0
"""How long a walker must walk from the standard start, without a fall, to count as walkable
by forward simulation [s] (about 50 steps of the paper's gaits). Measured on the Fig. 6 grids
walked for 120 s (docs/walkability.md): every fall came within the first 30 s, so 30 s
separates the walkers that fall from those that keep walking."""



# The gait task -----------------------------------------------------------------------------
P2_MAX = 2.5
"""Search a period-2 gait only when the period-1 gait's flip multiplier is at most this large in
modulus: the search costs 1-5 s, and over the ~800 flip-unstable gaits of make_all's grids every
stable period-2 gait sat next to a period-1 gait with |lambda| <= 1.67 (the 2-cycle born at
lambda = -1 loses its own stability soon after; unstable ones were found up to 2.5). None:
always search, as find_gait does."""
FALLBACKS = ("boundary", "always")


def params_dict(params: WalkerParams) -> dict:
    return {f.name: getattr(params, f.name) for f in dataclasses.fields(WalkerParams)}


def gait_points(params: Sequence[WalkerParams], *, continuation: bool = True,
                p2_max: Optional[float] = P2_MAX, fallback: str = "boundary",
                predict: Optional[Sequence[bool]] = None, **solver) -> list[dict]:
    """The points of :func:`gait_point` for these walkers. solver: find_gait's method, dt, tol,
    period2; p2_max: see :data:`P2_MAX`; fallback and predict: see :func:`gait_point`."""
    unknown = set(solver) - set(SOLVER_DEFAULTS)
    if unknown:
        raise ValueError(f"unknown solver options {sorted(unknown)}; "
                         f"valid: {sorted(SOLVER_DEFAULTS)}")
    if fallback not in FALLBACKS:
        raise ValueError(f"fallback must be one of {FALLBACKS}, got {fallback!r}")
    opts = {**SOLVER_DEFAULTS, **solver}
    predict = [False] * len(params) if predict is None else list(predict)
    return [{"params": params_dict(p), "solver": opts, "continuation": bool(continuation),
             "p2_max": None if p2_max is None else float(p2_max), "fallback": fallback,
             "predict": bool(predict[i])}
            for i, p in enumerate(params)]


def gait_tasks(params: Sequence[WalkerParams], parents: Optional[Sequence[Optional[int]]] = None,
               *, continuation: bool = True, **options) -> tuple[list[dict], Optional[list]]:
    """The points and the forest that :meth:`Sweeper.gaits` runs (continuation=False drops the
    forest: every point on its own)."""
    use = list(parents) if (continuation and parents is not None) else None
    predict = equal_steps(use, params) if use is not None else None
    return gait_points(params, continuation=continuation, predict=predict, **options), use


def equal_steps(parents: Sequence[Optional[int]], params: Sequence[WalkerParams]) -> list[bool]:
    """For each point, whether it lies one equal step beyond its parent on the straight line
    from its grandparent: there a secant predictor extrapolates the grandparent's and parent's
    gaits to a better first guess."""
    dicts = [params_dict(p) for p in params]
    out = []
    for i, p in enumerate(parents):
        q = parents[p] if p is not None else None
        ok = q is not None
        if ok:
            a, b, c = dicts[q], dicts[p], dicts[i]
            for name, v in c.items():
                if isinstance(v, (bool, str)):
                    ok = ok and a[name] == b[name] == v
                else:
                    ok = ok and abs((v - b[name]) - (b[name] - a[name])) \
                        <= 1e-9 * max(1.0, abs(v))
        out.append(ok)
    return out


def gait_point(point: dict, parent: Optional[dict]) -> dict:
    """find_gait at point["params"], started from the parent's gait when there is one.

    Without a seed the point gets find_gait's own search (from the default walker, with its
    continuation). With one, Newton starts from it, and first, when point["predict"] is set and
    the parent was itself continued from its parent, from the secant prediction
    2 x_parent - x_grandparent (one Newton iteration fewer). If neither converges the search
    runs too when point["fallback"] is "always", or (the default, "boundary") only when the
    parent itself found a gait: a chain that has just left the walkable region checks that no
    other gait is there, but does not pay the 2-4 s of a failing search at every point beyond.
    ``seed_state`` of the record is the gait it found or, failing that, the seed it was given,
    so a chain keeps its last gait as the guess across a gap; ``prev_state`` is the parent's
    gait it was continued from.
    """
    from ..gait import find_gait
    solver = dict(point["solver"])
    want_p2 = bool(solver.pop("period2", True))
    p2_max = point.get("p2_max", P2_MAX)
    seed = parent.get("seed_state") if (parent and point.get("continuation", True)) else None
    try:
        prm = WalkerParams(**point["params"])
    except ValueError as e:  # a grid corner outside the valid parameters: no walker there
        return {**_no_gait(str(e)), "valid": False, "start": "invalid", "seed_state": seed,
                "prev_state": None}
    g = None
    start = "independent"
    if seed is not None:
        guesses = [seed]
        if point.get("predict") and parent.get("found") and parent.get("prev_state"):
            guesses.insert(0, [2.0 * x - y for x, y in zip(parent["state"], parent["prev_state"])])
        for guess in guesses:
            g = find_gait(prm, guess=guess, period2=False, **solver)
            if g.found:
                break
        start = "neighbour"
        if not g.found:
            g = None
            search = point.get("fallback") == "always" or bool(parent.get("found"))
            start = "independent after neighbour" if search else "neighbour failed"
    if g is None and start != "neighbour failed":
        g = find_gait(prm, period2=False, **solver)
    if g is not None and want_p2 and g.found and g.flip_unstable \
            and (p2_max is None or g.floquet_max <= p2_max):
        # From its own fixed point Newton converges at once; only the 2-cycle search is paid.
        g2 = find_gait(prm, guess=g.state, period2=True, **solver)
        if g2.found:
            g = g2
    rec = gait_record(g) if g is not None else _no_gait("Newton's method did not converge "
                                                         "from the neighbour's gait")
    rec["start"] = start
    rec["seed_state"] = rec.get("state") if rec["found"] else seed
    rec["prev_state"] = parent.get("state") if (start == "neighbour" and parent.get("found")) \
        else None
    return rec


_METRICS = ("step_length", "period", "speed", "input_power", "mechanical_power",
            "specific_cost", "min_clearance", "t_lock")


def gait_record(g) -> dict:
    """A flat, JSON-ready summary of a Gait (period-2 values prefixed p2_)."""
    d = g.as_dict()
    rec = {"valid": True, "found": d["found"], "stable": d["stable"],
           "flip_unstable": d["flip_unstable"], "period_doubled": d["period_doubled"],
           "floquet_max": d["floquet_max"]}
    for k in _METRICS:
        rec[k] = d.get(k)
    rec.update(state=d["state"], floquet=d["floquet"], iterations=d["iterations"],
               continued=d["continued"], message=d["message"])
    p2 = d.get("period2")
    rec["p2_found"] = p2 is not None
    if p2 is not None:
        rec.update(p2_stable=p2["stable"], p2_floquet_max=p2["floquet_max"],
                   p2_speed=p2["speed"], p2_input_power=p2["input_power"],
                   p2_specific_cost=p2["specific_cost"], p2_min_clearance=p2["min_clearance"],
                   p2_step_length=p2["step_length"], p2_period=p2["period"],
                   p2_step_length_a=p2["step_lengths"][0], p2_step_length_b=p2["step_lengths"][1],
                   p2_period_a=p2["periods"][0], p2_period_b=p2["periods"][1],
                   p2_state=p2["states"][0])
    return rec


def _no_gait(message: str) -> dict:
    rec = {"valid": True, "found": False, "stable": False, "flip_unstable": False,
           "period_doubled": False, "floquet_max": None}
    rec.update({k: None for k in _METRICS})
    rec.update(state=None, floquet=[], iterations=0, continued=False, message=message,
               p2_found=False)
    return rec


GAIT_CLASSES = ("stable", "period2", "unstable", "none")


def gait_class(rec: dict) -> str:
    """'stable' (period-1), 'period2' (period-1 flip-unstable, period-2 stable), 'unstable'
    (a gait exists but no stable one was found) or 'none'."""
    if not rec.get("found"):
        return "none"
    if rec.get("stable"):
        return "stable"
    if rec.get("p2_found") and rec.get("p2_stable"):
        return "period2"
    return "unstable"


# The walk task: walkability as forward simulation --------------------------------------
WALK_TAIL = 0.25
"""The metrics of a walk are the means over this last share of its steps (after the transient
from the start)."""


def walk_points(params: Sequence[WalkerParams], seconds: float = WALK_SECONDS, *,
                start: Optional[tuple[WalkerParams, Sequence[float]]] = None,
                method: str = GAIT.method, dt: float = GAIT.dt) -> list[dict]:
    """The points of :func:`walk_point` for these walkers. start: (reference walker, its
    post-impact state) that every walker starts from, re-posed (:func:`reposed_start`);
    None: gait.initial_guess, the Table-1 walker's gait at alpha = 10 deg, k = 8."""
    if not (isinstance(seconds, (int, float)) and not isinstance(seconds, bool)
            and 0.0 < seconds < float("inf")):
        raise ValueError(f"seconds must be a finite number > 0, got {seconds!r}")
    ref = None if start is None else {"params": params_dict(start[0]),
                                      "state": [float(v) for v in start[1]]}
    return [{"params": params_dict(p), "seconds": float(seconds), "start": ref,
             "method": method, "dt": float(dt)} for p in params]


def reposed_start(params: WalkerParams, ref_params: WalkerParams,
                  ref_state: Sequence[float]):
    """The reference walker's post-impact state for this walker: the same support-leg angle and
    rates scaled by sqrt(g / leg length), the swing foot put on the ground behind (as
    gait.initial_guess does with the Table-1 gait); the reference state itself if this walker
    has no such posture."""
    import numpy as np
    from ..gait import double_support_state
    scale = ((params.gravity / params.leg_length)
             / (ref_params.gravity / ref_params.leg_length)) ** 0.5
    rates = np.asarray(ref_state[3:], float) * scale
    try:
        return double_support_state(params, float(ref_state[0]), rates)
    except ValueError:
        return np.asarray(ref_state, float)


def walk_point(point: dict, parent: Optional[dict] = None) -> dict:
    """Walk from the standard start (point["start"], see :func:`walk_points`) for
    point["seconds"] of simulated time. ``walks``: no fall in that time; then
    the means over the last WALK_TAIL of the steps (speed = distance / time) and
    ``step_length_spread``, max - min step length over them (0 for a settled period-1 gait,
    > 0 for a period-2 or irregular one). Otherwise the fall's name and when it came."""
    from ..gait import initial_guess
    from ..simulator import Walker
    try:
        prm = WalkerParams(**point["params"])
    except ValueError as e:
        return {"valid": False, "walks": False, "fall": None, "t_walked": 0.0, "steps": 0,
                "message": str(e)}
    ref = point.get("start")
    s0 = initial_guess(prm) if ref is None else \
        reposed_start(prm, WalkerParams(**ref["params"]), ref["state"])
    w = Walker(prm, s0, method=point.get("method", GAIT.method), dt=point.get("dt", GAIT.dt))
    seconds = float(point["seconds"])
    steps = []
    while w.time < seconds:
        r = w.step()
        if r.fall is not None:
            return {"valid": True, "walks": False, "fall": r.fall, "t_walked": w.time,
                    "steps": len(steps)}
        steps.append(r)
    tail = steps[-max(1, int(round(WALK_TAIL * len(steps)))):]
    T = sum(r.period for r in tail)
    dist = sum(r.step_length for r in tail)
    speed = dist / T
    power = sum(r.input_power * r.period for r in tail) / T
    lengths = [r.step_length for r in tail]
    return {"valid": True, "walks": True, "fall": None, "t_walked": w.time, "steps": len(steps),
            "speed": speed, "step_length": dist / len(tail), "period": T / len(tail),
            "input_power": power,
            "specific_cost": power / (prm.total_mass * prm.gravity * speed),
            "step_length_spread": max(lengths) - min(lengths)}
