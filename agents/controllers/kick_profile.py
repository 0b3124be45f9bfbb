"""The fixed controllers of BentKneeWalkerContinuous-v0: the best constant hip gain and kick
profile (agents.controllers.fixed.KickProfilePolicy) at the env's configured lock angle.

The continuous env locks the swing knee at its walker's alpha, so its fixed controllers are v0's
constant actions with the lock angle fixed. The benchmark configuration is the env's default,
the paper's alpha = 10 deg: its common start is then exactly v0's benchmark start (the paper's
gait plus the reset noise). At own_gait's lock angle (15.6 deg) the paper's controller falls
in half the nominal episodes from its own gait, and at 20 deg it has no gait at all, so neither
gives a common start the paper's controller walks from.

Two fixed rows are searched here, at alpha = 10 deg:

- ``own_gait``: the fastest stable period-1 gait of a constant k and kick with the lock at 10
  deg, by agents.controllers.frontier's compass search and continuation with the lock angle pinned,
  started from the frontier's stable gaits nearest that lock angle (on the 10 ms grid its
  profile falls even from its own gait);
- ``on_own_gait``: the fastest of those stable gaits whose quantised profile walks every
  nominal episode started on the gait plus the reset noise: the benchmark's "on its own gait";
- ``from_start``: the best kick profile on the benchmark's nominal score from the common
  start, a compass search in the continuous env itself (the quantised kick is what it
  scores), started from the paper's controller, own_gait and the frontier's controls.

Both go to agents/best_fixed_continuous.json::

    nice .venv/bin/python -m agents.controllers.kick_profile --seed 0
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from agents.controllers.fixed import KickProfilePolicy, load_best_fixed
from agents.paths import BEST_FIXED_CONTINUOUS_PATH
from bentknee_gym.envs import CONTINUOUS_ID
from bentknee_gym.progress import Ticker

PATH = BEST_FIXED_CONTINUOUS_PATH
REGENERATE = "nice .venv/bin/python -m agents.controllers.kick_profile --seed 0"
# Box of the search (physical): k [N m/rad], kick torque [N m], onset [s], duration [s].
BOX = np.array([[0.0, 16.0], [-10.0, 10.0], [0.0, 0.6], [0.0, 0.4]])
NAMES = ("k", "kick_torque", "kick_onset", "kick_duration")


BENCHMARK_ALPHA = 10.0
"""The continuous env's lock angle in the benchmark [deg]: its default, the paper's."""


def benchmark_alpha() -> float:
    return BENCHMARK_ALPHA


def env_kwargs() -> dict:
    """gym.make arguments of the continuous env in the benchmark (and its training): none,
    the default walker locks at BENCHMARK_ALPHA."""
    return {}


def _controls(x: np.ndarray) -> dict:
    v = BOX[:, 0] + (np.clip(x, -1.0, 1.0) + 1.0) * 0.5 * (BOX[:, 1] - BOX[:, 0])
    return {n: float(a) for n, a in zip(NAMES, v)}


def _x(c: dict) -> np.ndarray:
    v = np.array([c[n] for n in NAMES], dtype=np.float64)
    return np.clip(2.0 * (v - BOX[:, 0]) / (BOX[:, 1] - BOX[:, 0]) - 1.0, -1.0, 1.0)


def stable_gait(alpha: float, *, seed: int = 0, max_solves: int = 400,
                verbose: bool = True, points: Optional[list] = None) -> dict:
    """The fastest stable period-1 gait of a constant k and kick with the lock angle pinned at
    alpha [deg] (agents.controllers.frontier's compass search, own_objective, continuation), started from
    the frontier's stable gaits within 2 deg of alpha, each re-solved at alpha."""
    return pinned_gait(alpha, seed=seed, max_solves=max_solves, verbose=verbose, points=points)


def pinned_gait(alpha: float, *, objective=None, accept=None, seed: int = 0,
                max_solves: int = 400, verbose: bool = True, points: Optional[list] = None,
                with_ceiling: bool = False, refill: bool = False) -> dict:
    """The fastest gait that `accept`s (default: stable) of a constant k and kick with the lock
    angle pinned at alpha [deg], by the compass on `objective` (default own_objective) from the
    three fastest frontier gaits within 2 deg of alpha (refill: the three fastest that re-solve
    at alpha; with_ceiling: agents/best_fixed.json's ceiling is a candidate too), each
    re-solved at alpha. points: receives the accepted gaits."""
    from agents.controllers import frontier as fr

    objective = fr.own_objective if objective is None else objective
    accept = fr.is_own if accept is None else accept

    class PinnedLock(fr.GaitOracle):
        def controls(self, action) -> dict:
            return {**super().controls(action), "alpha_lock": float(alpha)}

    oracle = PinnedLock(verbose=verbose)
    bf = load_best_fixed()
    near = [e for e in bf.get("front", []) + [bf["own_gait"]]
            + ([bf["ceiling"]] if with_ceiling else [])
            if abs(e["controls"]["alpha_lock"] - alpha) <= 2.0]
    near = sorted(near, key=lambda e: -e["speed"])
    if not refill:
        near = near[:3]
    rng = np.random.default_rng(seed)
    best, started = None, 0
    for e in near:
        if started == 3:
            break
        p = oracle.solve(e["action"], e["state"])
        if p is None:
            continue  # its gait does not re-solve at alpha (at 12 deg the three fastest fail)
        started += 1
        q = fr.compass(oracle, p, objective, rng=rng, max_solves=max_solves)
        stable = [x for x in oracle.points if accept(x)]
        cand = max(stable, key=lambda x: x.speed) if stable else None
        if verbose:
            print(f"  gait from {e['speed']:.3f} m/s at {e['controls']['alpha_lock']:.2f}"
                  f" deg: compass at {q.speed:.4f}, best accepted so far "
                  f"{cand.speed if cand else float('nan'):.4f} m/s ({oracle.n_solves} solves)",
                  file=sys.stderr, flush=True)
        if cand is not None and (best is None or cand.speed > best.speed):
            best = cand
    if best is None:
        raise ValueError(f"no constant-action gait found with the lock at {alpha:g} deg")
    out = fr.entry(best)
    out["solves"] = oracle.n_solves
    if points is not None:
        points.extend(x for x in oracle.points if accept(x))
    return out


def on_own_gait(env, points: list, *, episodes: int, final_episodes: int, bench_seed: int,
                search_seed: int, max_candidates: int = 60, verbose: bool = True) -> dict:
    """The fastest stable gait (of points, one per 0.005 m/s of speed, fastest first) whose
    kick profile walks every one of `episodes` search episodes started on it (its own gait
    plus the reset noise) on the env's 10 ms grid, confirmed on final_episodes benchmark
    episodes: as agents.controllers.frontier's on_own_gait, for the quantised profile."""
    from agents.controllers import frontier as fr
    from agents.evaluation import episodes as ev
    from agents.evaluation.conditions import nominal

    seen: set = set()
    tried = 0
    for p in sorted(points, key=lambda x: -x.speed):
        key = round(p.speed / 0.005)
        if key in seen:
            continue
        seen.add(key)
        e = fr.entry(p)
        try:
            pol = KickProfilePolicy.from_entry(env, e, own_gait=True)
        except ValueError:
            continue
        tried += 1
        s = ev.evaluate(pol, nominal(), episodes, search_seed, CONTINUOUS_ID, env=env)["summary"]
        if s["success_rate"] == 1.0:
            f = ev.evaluate(pol, nominal(), final_episodes, bench_seed, CONTINUOUS_ID,
                            env=env)["summary"]
            if verbose:
                print(f"  on_own_gait: {p.speed:.4f} m/s gait (multiplier {p.floquet_max:.3f})"
                      f" walks {f['success_rate']:.2f} at {f['speed_mean']:.4f} m/s "
                      f"({tried} tried)", file=sys.stderr, flush=True)
            if f["success_rate"] == 1.0:
                e["score"] = {k: f[k] for k in ("speed_mean", "success_rate", "walk_speed")} | {
                    "episodes": final_episodes, "bench_seed": bench_seed, "start": "own gait",
                    "candidates_tried": tried}
                return e
        if tried >= max_candidates:
            break
    raise ValueError(f"no stable gait's profile walks from its own gait ({tried} tried)")


def search(*, seed: int = 0, episodes: int = 8, final_episodes: int = 30, max_evals: int = 300,
           bench_seed: int = 1000, verbose: bool = True) -> dict:
    """Compass search (as agents.controllers.frontier's from_start, in the 4 controls of a kick profile)
    on the mean speed from the common start over `episodes` episodes of seeds bench_seed
    + 10000 + seed ... (not the benchmark's); the best few rescored on the benchmark's own
    final_episodes (seeds bench_seed ...)."""
    from agents.evaluation import episodes as ev
    from agents.evaluation.conditions import nominal

    t0 = time.time()
    points: list = []
    own = stable_gait(benchmark_alpha(), seed=seed, verbose=verbose, points=points)
    env = ev.env_for(nominal(), CONTINUOUS_ID, env_kwargs())
    cache: dict[tuple, dict] = {}
    search_seed = bench_seed + 10000 + 100 * seed
    ticker = Ticker("kick profiles scored", enabled=verbose)

    def score(x) -> float:
        x = np.clip(np.asarray(x, dtype=np.float64), -1.0, 1.0)
        key = tuple(np.round(x, 6).tolist())
        if key not in cache:
            ticker.tick()
            c = _controls(x)
            s = ev.evaluate(KickProfilePolicy(env, **c), nominal(), episodes, search_seed,
                            CONTINUOUS_ID, env=env)["summary"]
            cache[key] = s
        return cache[key]["speed_mean"]

    bf = load_best_fixed()
    u = env.unwrapped
    candidates = [_x({"k": u.params.k, "kick_torque": 0.0, "kick_onset": 0.0,
                      "kick_duration": 0.0}), _x(own["controls"])]
    for e in [bf.get("from_start"), bf.get("own_gait"), bf.get("on_own_gait")] + \
            list(bf.get("front", [])):
        if e:
            candidates.append(_x(e["controls"]))
    ranked = sorted(candidates, key=lambda x: -score(x))
    starts: list[np.ndarray] = []
    for x in ranked:
        if all(np.max(np.abs(x - y)) > 0.2 for y in starts):
            starts.append(x)
        if len(starts) == 3:
            break
    if verbose:
        print(f"{len(cache)} candidates, best {score(ranked[0]):.4f} m/s "
              f"({time.time() - t0:.0f} s)", file=sys.stderr, flush=True)
    per_start = max(1, (max_evals - len(cache)) // len(starts))
    rng = np.random.default_rng(seed)
    for x in starts:
        fx, step, end = score(x), 0.1, len(cache) + per_start
        while step >= 0.005 and len(cache) < end:
            improved = False
            for i in rng.permutation(4):
                for sgn in (1.0, -1.0):
                    t = np.clip(x + sgn * step * np.eye(4)[i], -1.0, 1.0)
                    ft = score(t)
                    if ft > fx:
                        x, fx, improved = t, ft, True
            if not improved:
                step *= 0.5
        if verbose:
            print(f"  start done: {fx:.4f} m/s at {_controls(x)} ({len(cache)} evaluated, "
                  f"{time.time() - t0:.0f} s)", file=sys.stderr, flush=True)
    top = sorted(cache.items(), key=lambda kv: -kv[1]["speed_mean"])[:8]
    finals = []
    for key, _ in top:
        ticker.tick(note="rescoring the best")
        c = _controls(np.array(key))
        s = ev.evaluate(KickProfilePolicy(env, **c), nominal(), final_episodes, bench_seed,
                        CONTINUOUS_ID, env=env)["summary"]
        finals.append((c, s))
    c, s = max(finals, key=lambda t: (t[1]["success_rate"] == 1.0, t[1]["speed_mean"]))
    own_s = ev.evaluate(KickProfilePolicy.from_entry(env, own, own_gait=True), nominal(),
                        final_episodes, bench_seed, CONTINUOUS_ID, env=env)["summary"]
    own["score"] = {k: own_s[k] for k in ("speed_mean", "success_rate", "walk_speed")} | {
        "episodes": final_episodes, "bench_seed": bench_seed, "start": "own gait"}
    on_own = on_own_gait(env, points, episodes=episodes, final_episodes=final_episodes,
                         bench_seed=bench_seed, search_seed=search_seed, verbose=verbose)
    return {
        "own_gait": own,
        "on_own_gait": on_own,
        "from_start": {"controls": {**c, "alpha_lock": benchmark_alpha()},
                       "score": {k: s[k] for k in ("speed_mean", "success_rate", "walk_speed",
                                                   "cost_of_transport", "step_length",
                                                   "period")}
                       | {"episodes": final_episodes, "bench_seed": bench_seed}},
        "search": {"command": REGENERATE if seed == 0 else f"{REGENERATE[:-1]}{seed}",
                   "seed": seed, "env_id": CONTINUOUS_ID, "env_kwargs": env_kwargs(),
                   "episodes": episodes, "search_seed": search_seed, "max_evals": max_evals,
                   "evaluated": len(cache) + len(finals),
                   "wall_time_s": round(time.time() - t0, 1)},
    }


def load(path: Path = PATH) -> dict:
    if not Path(path).is_file():
        raise FileNotFoundError(f"{path} is missing; regenerate it with `{REGENERATE}`")
    from bentknee_gym.policies import read_json_file

    return read_json_file(Path(path))


def baselines(env) -> list:
    """The continuous env's fixed rows: the paper's controller (k = 8, no ankle torque) and,
    when the env locks at their angle, agents/best_fixed_continuous.json's best kick profile
    from the common start and the fastest stable gait whose profile walks from that gait
    (on_own_gait; own_gait, the fastest stable gait, falls on the 10 ms grid)."""
    u = env.unwrapped
    alpha = math.degrees(u.params.alpha_rad)
    out = [KickProfilePolicy(env, u.params.k, name=f"paper (k={u.params.k:g}, "
                                                   f"alpha={alpha:.4g} deg)")]
    if not Path(PATH).is_file():
        print(f"warning: {PATH} missing; run `{REGENERATE}`", file=sys.stderr)
        return out
    d = load()
    for key, name, own in (("from_start", "best kick profile, from the start", False),
                           ("on_own_gait", "best kick profile, on its own gait", True)):
        e = d.get(key)
        if e and abs(e["controls"]["alpha_lock"] - alpha) < 1e-6:
            out.append(KickProfilePolicy.from_entry(env, e, name, own_gait=own))
    return out


def _main(argv: Optional[Sequence[str]]) -> int:
    ap = argparse.ArgumentParser(prog="python -m agents.controllers.kick_profile",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-evals", type=int, default=300)
    ap.add_argument("--out", default=str(PATH))
    args = ap.parse_args(argv)
    if args.seed < 0:
        ap.error(f"--seed must be an integer >= 0, got {args.seed}")
    if not 1 <= args.max_evals <= 100_000:
        ap.error(f"--max-evals must be an integer in [1, 100000], got {args.max_evals}")
    out = search(seed=args.seed, max_evals=args.max_evals)
    with open(args.out, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print(json.dumps(out["from_start"], indent=1))
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    from bentknee_gym.cli import run_guarded

    return run_guarded("python -m agents.controllers.kick_profile", _main, argv)


if __name__ == "__main__":
    sys.exit(main())
