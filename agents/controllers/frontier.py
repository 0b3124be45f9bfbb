"""The frontier of fixed controllers: every constant action of BentKneeWalker-v0 at its own gait.

A constant action (hip gain k, lock angle, kick) walks, if it walks for ever, on its period-1
gait: the fixed point of the step map of the walker with params.k = k, params.alpha = the lock
angle (the lock angle is the next step's bend) and the kick as the ankle-torque profile
(:func:`bentknee_gym.find_gait` with ``ankle=``). This module searches those gaits over the v0
action box and writes ``agents/best_fixed.json``:

- ``own_gait``: the fastest *stable* period-1 gait (largest Floquet multiplier <= 0.999);
- ``on_own_gait``: the fastest stable gait that walks every nominal benchmark episode started on
  it plus the reset noise (own_gait's basin, at the end of its branch, is smaller than that
  noise): the benchmark's "best fixed, on its own gait";
- ``ceiling``: the fastest period-1 gait, stable or not (what a per-step policy that found the
  right constant action and stabilised it would walk);
- ``from_start``: the constant action with the best benchmark score from the benchmark's common
  start (the paper's gait plus reset noise), the baseline the benchmark had before;
- ``front``: the stable gaits that are the fastest at their cost of transport.

The optimiser is a compass (pattern) search in action space, written here, with continuation:
every trial point is reached from the incumbent by marching along the segment between them in
small steps, each step's Newton solve starting from the previous fixed point. Why not CMA-ES or
scipy's Nelder-Mead: both propose points far from any solved gait, where Newton started from
the nearest known fixed point either fails or lands on another branch, and the fast gaits lie
on a narrow branch that ends in scuffs; a compass step is short by construction, handles the
box by clipping (the optima sit on its faces: full kick torque and duration), and needs no
derivative of a map whose gaits vanish at the branch's ends. For ``own_gait`` the compass
maximises speed minus a penalty on the largest multiplier above 1 (the fastest stable gait
lies on the stability boundary, which a hard constraint would not let the compass slide
along) and the fastest stable gait met on the way is the result. Globality comes from many
starts: the kick-free gaits of a grid over (k, lock angle), reached by find_gait's own continuation
from the paper's gait, each then continued along the kick (amplitude up from 0) to a few kick
timings.

``python -m agents.controllers.frontier --seed 0`` regenerates the JSON (4-12 minutes on 2 cores, with the
load; the JSON records the command, seed, budget, wall time, gaits solved and the machine's load).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np

from agents.controllers.fixed import FixedActionPolicy, paper_baseline
from agents.evaluation.episodes import make_env
from agents.paths import BEST_FIXED_PATH, check_out_dir
from bentknee_gym import WalkerParams, find_gait
from bentknee_gym.envs import V0_ID
from bentknee_gym.gait import Gait
from bentknee_gym.progress import Ticker
from bentknee_gym.simulator import AnkleTorque

METHOD, DT = "rk4", 1e-3
"""The step map of the search: `bentknee gait`'s default integrator, so each entry reproduces
with that command."""
MAX_MARCH = 0.04
"""Largest continuation step along a segment in action space (of the [-1, 1] box)."""
KICK_ONSETS = (0.0, 0.05, 0.1, 0.2, 0.3)
"""Kick onsets [s] the kick-free starts are continued to (full torque and duration)."""
START_K = (2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0)
START_LOCK = (0.0, 4.0, 8.0, 10.0, 12.0, 16.0, 20.0)
REGENERATE = "nice .venv/bin/python -m agents.controllers.frontier --seed 0"


@dataclass
class Point:
    """A constant action and its period-1 gait (speed etc. of that gait)."""

    action: np.ndarray
    controls: dict
    gait: Gait

    @property
    def speed(self) -> float:
        return float(self.gait.speed)

    @property
    def stable(self) -> bool:
        return bool(self.gait.stable)

    @property
    def floquet_max(self) -> float:
        return float(self.gait.floquet_max)

    @property
    def cost_of_transport(self) -> float:
        return float(self.gait.cost_of_transport)


def params_of(controls: dict) -> tuple[WalkerParams, AnkleTorque]:
    """The walker and kick whose period-1 gait is a constant action's."""
    return (WalkerParams(k=controls["k"], alpha=controls["alpha_lock"]),
            AnkleTorque.pulse(controls["kick_torque"], controls["kick_onset"],
                              controls["kick_duration"]))


def gait_command(controls: dict, state: Optional[Sequence[float]] = None) -> str:
    """The `bentknee gait` command that finds this gait (with --guess: exactly this branch)."""
    c = controls
    cmd = (f"bentknee gait --k {c['k']!r} --alpha {c['alpha_lock']!r} --kick-torque "
           f"{c['kick_torque']!r} --kick-onset {c['kick_onset']!r} --kick-duration "
           f"{c['kick_duration']!r}")
    if state is not None:
        cmd += " --guess=" + ",".join(repr(float(v)) for v in state)  # "=": it may start with -
    return cmd + " --json"


class GaitOracle:
    """Gaits of constant actions, solved by continuation from gaits already known."""

    def __init__(self, env=None, verbose: bool = False):
        self.env = make_env(V0_ID) if env is None else env
        self.n_solves = 0
        self.points: list[Point] = []
        # Each stage of search() prints when it ends; a stage runs for minutes of solves.
        self.ticker = Ticker("frontier: gait solves", enabled=verbose)

    def controls(self, action) -> dict:
        return self.env.unwrapped.controls(np.asarray(action, dtype=np.float64))

    def solve(self, action, guess=None, continuation: bool = False) -> Optional[Point]:
        """The gait of one action from a guess (None: find_gait's own start and continuation)."""
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        c = self.controls(a)
        try:
            prm, ankle = params_of(c)
        except ValueError:
            return None
        self.n_solves += 1
        self.ticker.tick(note=f"{len(self.points)} gaits found")
        g = find_gait(prm, guess, method=METHOD, dt=DT, ankle=ankle,
                      continuation=continuation, period2=False)
        if not g.found or not (g.speed > 0.0):
            return None
        p = Point(a, c, g)
        self.points.append(p)
        return p

    def reach(self, src: Point, target, max_step: float = MAX_MARCH,
              min_step: float = MAX_MARCH / 16) -> Optional[Point]:
        """March from src's gait to the target action in steps of at most max_step (the step
        halving down to min_step where Newton fails): the target's gait on src's branch."""
        b = np.clip(np.asarray(target, dtype=np.float64), -1.0, 1.0)
        cur, h = src, max_step
        while True:
            gap = b - cur.action
            dist = float(np.max(np.abs(gap)))
            if dist == 0.0:
                return cur
            frac = min(1.0, h / dist)
            a = b if frac >= 1.0 else cur.action + frac * gap
            p = self.solve(a, cur.gait.state)
            if p is None:
                h *= 0.5
                if h < min_step:
                    return None
                continue
            cur = p
            h = min(max_step, 2.0 * h)


def compass(oracle: GaitOracle, start: Point, objective: Callable[[Point], float], *,
            rng: np.random.Generator, step0: float = 0.16, step_min: float = 0.005,
            max_solves: int = 500) -> Point:
    """Maximise objective over the box by a compass search whose 2n poll directions are
    +-the columns of a random rotation, drawn anew at each poll (the optima lie on the stability
    boundary or a branch's end, ridges that no coordinate direction follows); every trial is
    reached by continuation from the incumbent, and a successful direction is tried again at
    double length (pattern move). The step halves after a poll without success."""
    best, fbest = start, objective(start)
    step = step0
    budget_end = oracle.n_solves + max_solves
    n = best.action.size
    while step >= step_min and oracle.n_solves < budget_end:
        q, _ = np.linalg.qr(rng.standard_normal((n, n)))
        improved = False
        for d0 in np.concatenate([q.T, -q.T]):
            if oracle.n_solves >= budget_end:
                break
            d = step * d0
            trial = np.clip(best.action + d, -1.0, 1.0)
            if np.max(np.abs(trial - best.action)) < 1e-12:
                continue
            p = oracle.reach(best, trial)
            if p is None or not objective(p) > fbest:
                continue
            best, fbest, improved = p, objective(p), True
            while oracle.n_solves < budget_end:
                trial = np.clip(best.action + 2.0 * d, -1.0, 1.0)
                if np.max(np.abs(trial - best.action)) < 1e-12:
                    break
                p = oracle.reach(best, trial)
                if p is None or not objective(p) > fbest:
                    break
                best, fbest, d = p, objective(p), 2.0 * d
            break
        if not improved:
            step *= 0.5
    return best


STABLE_MAX = 1.0 - 1e-3
"""own_gait's largest Floquet multiplier is at most this (stable with a hair of margin)."""
PENALTY = 5.0
"""Speed [m/s] charged per unit of the largest multiplier above STABLE_MAX while searching."""


def own_objective(p: Point) -> float:
    """The fastest stable gait lies on the stability boundary; a hard constraint would stop the
    compass at the first bend of that boundary, so slightly unstable gaits are admitted at a
    penalty and the best stable gait seen on the way is the result (see :func:`run`)."""
    return p.speed - PENALTY * max(0.0, p.floquet_max - STABLE_MAX)


def is_own(p: Point) -> bool:
    return p.floquet_max <= STABLE_MAX


def ceiling_objective(p: Point) -> float:
    return p.speed


def stable_front(points: Sequence[Point], resolution: float = 0.01) -> list[Point]:
    """The stable gaits each faster than every cheaper one (by cost of transport), thinned to
    one per `resolution` [m/s] of speed, and the fastest stable gait."""
    ok = [p for p in points if is_own(p) and math.isfinite(p.cost_of_transport)
          and p.cost_of_transport > 0.0]
    ok.sort(key=lambda p: (p.cost_of_transport, -p.speed))
    front, vmax = [], -math.inf
    fastest = max((q.speed for q in ok), default=math.inf)
    for p in ok:
        if p.speed > vmax + resolution or (p.speed == fastest and p.speed > vmax):
            front.append(p)
            vmax = p.speed
    return front


def _distinct(points: Sequence[Point], key: Callable[[Point], float], n: int,
              sep: float = 0.2) -> list[Point]:
    out: list[Point] = []
    for p in sorted(points, key=lambda q: -key(q)):
        if not math.isfinite(key(p)):
            break
        if all(np.max(np.abs(p.action - q.action)) > sep for q in out):
            out.append(p)
        if len(out) == n:
            break
    return out


def _action_of(env, k: float, lock: float, torque: float, onset: float, duration: float):
    u = env.unwrapped
    vals = (k, lock, torque, onset, duration)
    rngs = (u.k_range, u.alpha_range, u.kick_torque_range, u.kick_onset_range,
            u.kick_duration_range)
    return np.array([2.0 * (v - lo) / (hi - lo) - 1.0 for v, (lo, hi) in zip(vals, rngs)])


def global_starts(oracle: GaitOracle, verbose: bool = True) -> list[Point]:
    """Kick-free gaits over a (k, lock angle) grid, each continued along the kick (amplitude
    from 0 to the range's top, full duration) to each of KICK_ONSETS."""
    env = oracle.env
    u = env.unwrapped
    t_max, d_max = u.kick_torque_range[1], u.kick_duration_range[1]
    out = []
    for k in START_K:
        for lock in START_LOCK:
            free = oracle.solve(_action_of(env, k, lock, 0.0, KICK_ONSETS[0], d_max),
                                continuation=True)
            if free is None:
                continue
            for onset in KICK_ONSETS:
                p = oracle.reach(free, _action_of(env, k, lock, t_max, onset, d_max))
                if p is not None:
                    out.append(p)
    if verbose:
        print(f"starts: {len(out)} kicked gaits from the grid ({oracle.n_solves} solves)",
              file=sys.stderr, flush=True)
    return out


def finalise(oracle: GaitOracle, p: Point) -> Point:
    """The same gait at the float32 action the env takes (its controls move by < 1e-6)."""
    a32 = np.asarray(p.action, dtype=np.float32).astype(np.float64)
    q = oracle.solve(a32, p.gait.state)
    if q is None:
        raise RuntimeError(f"the gait at {p.action} is lost at its float32 action")
    q.action = a32
    return q


def entry(p: Point, extra: Optional[dict] = None) -> dict:
    g = p.gait
    d = {"controls": p.controls, "action": [float(np.float32(x)) for x in p.action],
         "speed": p.speed, "floquet_max": p.floquet_max, "stable": p.stable,
         "cost_of_transport": p.cost_of_transport, "step_length": float(g.step_length),
         "period": float(g.period), "ankle_work": float(g.ankle_work),
         "min_clearance": float(g.min_clearance),
         "state": [float(v) for v in g.state], "gait_command": gait_command(p.controls, g.state)}
    d.update(extra or {})
    return d


# --------------------------------------------------------------------------------------------
# from_start: the best constant action scored from the benchmark's common start
# --------------------------------------------------------------------------------------------

def search_from_start(candidates: Sequence[np.ndarray], *, episodes: int, final_episodes: int,
                      bench_seed: int, max_evals: int, final_top: int = 10,
                      verbose: bool = True) -> dict:
    """Compass search on the benchmark's nominal score (mean speed, falls charged) over
    search episodes, started from the best few of the candidates (the paper's action and the
    previous best first, then the frontier's gaits); the best final_top and the first two
    candidates rescored on final_episodes, the best of those wins."""
    from agents.evaluation import episodes as ev
    from agents.evaluation.conditions import nominal

    env = ev.env_for(nominal())
    cache: dict[tuple, float] = {}
    ticker = Ticker("from_start: actions scored", enabled=verbose)

    def score(a, n=episodes) -> float:
        a = np.clip(np.asarray(a, dtype=np.float32), -1.0, 1.0)
        key = (tuple(a.tolist()), n)
        if key not in cache:
            ticker.tick(note=f"best {max(cache.values(), default=0.0):.4f} m/s")
            s = ev.evaluate(FixedActionPolicy(a), nominal(), n_episodes=n, seed=bench_seed,
                            env=env)["summary"]
            cache[key] = s["speed_mean"]
        return cache[key]

    ranked = sorted(candidates, key=lambda a: -score(a))
    starts: list[np.ndarray] = []
    for a in ranked:
        if all(np.max(np.abs(a - b)) > 0.2 for b in starts):
            starts.append(np.asarray(a, dtype=np.float64))
        if len(starts) == 3:
            break
    if verbose:
        print(f"from_start: {len(cache)} candidates, best {score(ranked[0]):.4f} m/s",
              file=sys.stderr, flush=True)
    n_dim = len(starts[0])
    per_start = max(1, (max_evals - len(cache)) // len(starts))
    for x in starts:
        fx, step, end = score(x), 0.1, len(cache) + per_start
        while step >= 0.005 and len(cache) < end:
            improved = False
            for i in range(n_dim):
                for sgn in (1.0, -1.0):
                    t = np.clip(x + sgn * step * np.eye(n_dim)[i], -1.0, 1.0)
                    ft = score(t)
                    if ft > fx:
                        x, fx, improved = t, ft, True
            if not improved:
                step *= 0.5
    top = sorted({k[0]: v for k, v in cache.items() if k[1] == episodes}.items(),
                 key=lambda kv: -kv[1])[:final_top]
    # The candidates given first (the paper's, the previous best) are always rescored: a
    # search on few episodes can only replace them by beating them on all of them.
    keep = [tuple(np.asarray(a, np.float32).tolist()) for a in candidates[:2]]
    finals = []
    for a in dict.fromkeys([a for a, _ in top] + keep):
        ticker.tick(note="rescoring the best")
        s = ev.evaluate(FixedActionPolicy(np.array(a, np.float32)), nominal(),
                        n_episodes=final_episodes, seed=bench_seed, env=env)["summary"]
        finals.append((np.array(a, np.float64), s))
    a, s = max(finals, key=lambda t: (t[1]["speed_mean"], t[1]["success_rate"]))
    return {"action": a, "score": {"speed_mean": s["speed_mean"],
                                   "success_rate": s["success_rate"],
                                   "cost_of_transport": s["cost_of_transport"],
                                   "specific_cost": s["specific_cost"],
                                   "episodes": final_episodes, "bench_seed": bench_seed},
            "evaluated": len(cache) + len(finals)}


def search_on_own_gait(oracle: GaitOracle, own: Point, *, max_candidates: int = 60,
                       verbose: bool = True, t0: float = 0.0) -> dict:
    """The fastest stable gait whose benchmark episodes, each started on it plus the reset
    noise, all walk: the candidate for the benchmark's "best fixed, on its own gait".

    The fastest stable gait (own_gait) sits where the stable branch ends and its basin
    shrinks to nothing: the benchmark's reset noise of 0.005 knocks it off. So the stable gaits
    met in the search are tried from the fastest down (one per mm/s of speed), each first on
    8 nominal episodes, then on all of them; the first that never falls wins."""
    from agents.controllers.fixed import own_gait_start
    from agents.evaluation import episodes as ev
    from agents.evaluation.conditions import nominal

    benv = ev.env_for(nominal())
    pool = sorted((p for p in oracle.points if is_own(p)), key=lambda p: -p.speed)
    tried, last = 0, math.inf
    ticker = Ticker("on_own_gait: gaits tried", enabled=verbose)
    for p in [own] + pool:
        if p.speed > last - 1e-3 or tried >= max_candidates:
            continue
        last = p.speed
        tried += 1
        ticker.tick(note=f"this one {p.speed:.4f} m/s")
        try:
            q = finalise(oracle, p)
            e = entry(q)
            pol = FixedActionPolicy(e["action"], reset_options=own_gait_start(e, benv))
        except (RuntimeError, ValueError):
            continue
        s = ev.evaluate(pol, nominal(), 8, ev.DEFAULT_SEED, env=benv)["summary"]
        if s["success_rate"] < 1.0:
            continue
        s = ev.evaluate(pol, nominal(), ev.DEFAULT_EPISODES, ev.DEFAULT_SEED,
                        env=benv)["summary"]
        if s["success_rate"] < 1.0:
            continue
        if verbose:
            print(f"on_own_gait: {q.speed:.4f} m/s (multiplier {q.floquet_max:.3f}) walks "
                  f"every nominal episode; {tried} tried ({time.time() - t0:.0f} s)",
                  file=sys.stderr, flush=True)
        e["score"] = {"speed_mean": s["speed_mean"], "success_rate": s["success_rate"],
                      "walk_speed": s["walk_speed"], "episodes": ev.DEFAULT_EPISODES,
                      "bench_seed": ev.DEFAULT_SEED, "candidates_tried": tried}
        return e
    raise RuntimeError(f"none of {tried} stable gaits walks every nominal episode")


# --------------------------------------------------------------------------------------------
def search(*, seed: int = 0, n_starts: int = 6, max_solves: int = 500, polish: int = 3,
           from_start_evals: int = 400, verbose: bool = True) -> dict:
    """The whole search; returns what best_fixed.json holds."""
    from agents.evaluation import episodes as ev

    t0 = time.time()
    load0 = os.getloadavg()
    rng = np.random.default_rng(seed)
    oracle = GaitOracle(verbose=verbose)
    starts = global_starts(oracle, verbose)

    def run(objective, admissible, name) -> Point:
        # The kicked starts are mostly unstable; stable gaits are met on the marches to them
        # (part of the way up the kick), so every admissible gait solved so far may start.
        pool = [p for p in oracle.points if admissible(p)] if name == "own_gait" else starts
        for s in _distinct(pool, objective, n_starts):
            p = compass(oracle, s, objective, rng=rng, max_solves=max_solves)
            if verbose:
                print(f"{name}: start {s.speed:.4f} -> {p.speed:.4f} m/s (multiplier "
                      f"{p.floquet_max:.3f}; {oracle.n_solves} solves, {time.time() - t0:.0f} s)",
                      file=sys.stderr, flush=True)
        # Polish: restart the compass from the best admissible gait so far with a shorter
        # first step (fresh poll directions) while that still gains.
        for _ in range(polish):
            best = max((p for p in oracle.points if admissible(p)), key=lambda p: p.speed)
            p = compass(oracle, best, objective, rng=rng, step0=0.04, max_solves=max_solves)
            if verbose:
                print(f"{name}: polish {best.speed:.4f} -> {p.speed:.4f} m/s "
                      f"({oracle.n_solves} solves, {time.time() - t0:.0f} s)", file=sys.stderr,
                      flush=True)
            if not p.speed > best.speed + 1e-4:
                break
        # Every gait solved so far counts, on whichever run's way it was met.
        return max((p for p in oracle.points if admissible(p)), key=lambda p: p.speed)

    own = run(own_objective, is_own, "own_gait")
    ceiling = run(ceiling_objective, lambda p: True, "ceiling")

    own, ceiling = finalise(oracle, own), finalise(oracle, ceiling)
    front = []
    for p in stable_front(oracle.points):
        try:
            front.append(finalise(oracle, p))
        except RuntimeError:  # a gait at the brink of its branch: leave it out of the front
            pass
    front = stable_front(front + [own])

    on_own = search_on_own_gait(oracle, own, verbose=verbose, t0=t0)

    prev = None
    try:
        from agents.controllers.fixed import load_best_fixed

        old = load_best_fixed()
        prev = old.get("from_start", old).get("action")
    except (FileNotFoundError, AttributeError):
        pass
    paper = paper_baseline(oracle.env).action.astype(np.float64)
    cands = [paper, np.asarray(prev if prev is not None else paper, np.float64)] \
        + [p.action for p in front] + [own.action]
    fs = search_from_start(cands, episodes=8, final_episodes=ev.DEFAULT_EPISODES,
                           bench_seed=ev.DEFAULT_SEED, max_evals=from_start_evals,
                           verbose=verbose)
    fs_point = oracle.solve(fs["action"], continuation=True)
    fs_controls = oracle.controls(np.asarray(fs["action"], np.float32))
    from_start = {"controls": fs_controls,
                  "action": [float(np.float32(x)) for x in fs["action"]],
                  "score": fs["score"]}
    if fs_point is not None:
        from_start.update({k: v for k, v in entry(fs_point).items()
                           if k not in ("controls", "action")})
    else:
        from_start.update({"speed": None, "floquet_max": None, "cost_of_transport": None,
                           "state": None, "gait_command": None})
    wall = time.time() - t0
    return {
        "own_gait": entry(own),
        "on_own_gait": on_own,
        "ceiling": entry(ceiling),
        "from_start": from_start,
        "front": [entry(p) for p in front],
        "search": {
            "command": REGENERATE if seed == 0 else REGENERATE.replace("--seed 0",
                                                                       f"--seed {seed}"),
            "seed": seed, "optimiser": "compass search with continuation (agents.controllers.frontier)",
            "gait_map": {"method": METHOD, "dt": DT},
            "budget": {"start_grid": {"k": START_K, "alpha_lock": START_LOCK,
                                      "kick_onset": KICK_ONSETS},
                       "starts_per_objective": n_starts, "max_solves_per_run": max_solves,
                       "polish_rounds": polish,
                       "from_start_evals": from_start_evals, "from_start_episodes": 8},
            "gaits_evaluated": oracle.n_solves, "from_start_scored": fs["evaluated"],
            "wall_time_s": round(wall, 1),
            "load_average_1min": {"start": round(load0[0], 2),
                                  "end": round(os.getloadavg()[0], 2)},
            "cpus": os.cpu_count(), "env_id": V0_ID,
        },
    }


def _main(argv: Optional[Sequence[str]]) -> int:
    ap = argparse.ArgumentParser(prog="python -m agents.controllers.frontier",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--starts", type=int, default=6, help="starts per objective (default 6)")
    ap.add_argument("--max-solves", type=int, default=500,
                    help="gait solves per compass run (default 500)")
    ap.add_argument("--from-start-evals", type=int, default=400,
                    help="constant actions scored from the common start (default 400)")
    ap.add_argument("--out", default=str(BEST_FIXED_PATH))
    args = ap.parse_args(argv)
    # the bounds keep a search within a day on this machine
    for flag, v, hi in (("--starts", args.starts, 100), ("--max-solves", args.max_solves, 100_000),
                        ("--from-start-evals", args.from_start_evals, 100_000)):
        if not 1 <= v <= hi:
            ap.error(f"{flag} must be an integer in [1, {hi}], got {v}")
    try:  # before minutes of search, not after
        check_out_dir(str(Path(args.out).parent))
    except ValueError as e:
        ap.error(str(e))
    out = search(seed=args.seed, n_starts=args.starts, max_solves=args.max_solves,
                 from_start_evals=args.from_start_evals)
    with open(args.out, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    for k in ("own_gait", "ceiling", "from_start"):
        e = out[k]
        print(f"{k}: speed {e.get('speed')}, floquet_max {e.get('floquet_max')}, controls "
              f"{e['controls']}")
    s = out["search"]
    print(f"{s['gaits_evaluated']} gaits in {s['wall_time_s']} s; wrote {args.out}")
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    from bentknee_gym.cli import run_guarded

    return run_guarded("python -m agents.controllers.frontier", _main, argv)


if __name__ == "__main__":
    sys.exit(main())
