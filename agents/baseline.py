"""Controllers with Stable-Baselines3's ``predict()`` interface: the fixed-gain baselines,
a random policy, and trained SB3 policies loaded with their VecNormalize statistics.

- :func:`paper_baseline`: the paper's controller, k = 8 N m/rad, swing knee locking (and so the
  next support bend) at alpha = 10 deg, no kick: ``env.unwrapped.baseline_action()``.
- :func:`best_fixed_baseline`: the best *constant* action of BentKneeWalker-v0 (hip gain, lock
  angle and a kick of fixed amplitude, onset and duration every step), found by
  :func:`search_best_fixed` to maximise the benchmark's score on its nominal episodes. The
  result is cached in ``agents/best_fixed.json``; regenerate it with::

      nice .venv/bin/python -m agents.baseline search --seed 0

  (the JSON records the exact command, seed and budget it was made with).
- :func:`load_policy`: an SB3 zip (PPO, SAC or TD3) with its observation statistics beside it
  (``*_vecnormalize.npz``, or a run folder's ``.pkl``), by :mod:`bentknee_gym.policies`.

A policy is anything with ``predict(observation, state=None, episode_start=None,
deterministic=True) -> (action, state)``; observations may be one (n,) array or a batch (b, n).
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

ENV_ID = "BentKneeWalker-v0"
AGENTS_DIR = Path(__file__).resolve().parent
BEST_FIXED_PATH = AGENTS_DIR / "best_fixed.json"
POLICIES_DIR = AGENTS_DIR / "policies"
REGENERATE = "nice .venv/bin/python -m agents.baseline search --seed 0"


def make_env(env_id: str = ENV_ID, **env_kwargs):
    """gym.make with the package imported (registers the environments)."""
    import gymnasium as gym
    import bentknee_gym  # noqa: F401  (registers the environments)

    return gym.make(env_id, **env_kwargs)


def controls_of(env, action) -> dict[str, float]:
    """The physical controls an action of BentKneeWalker-v0 stands for (k [N m/rad], the lock
    angle [deg], the kick's amplitude [N m], onset [s] and duration [s]); {} if the env does not
    say. Reads the env's own action map, so the numbers follow its constructor ranges."""
    u = env.unwrapped
    a = np.asarray(action, dtype=np.float64)
    for name in ("controls", "action_to_controls", "decode_action"):
        fn = getattr(u, name, None)
        if callable(fn):
            try:
                c = fn(a)
            except Exception:  # pragma: no cover - the env's signature differs
                continue
            if isinstance(c, dict):
                return {str(k): float(v) for k, v in c.items()}
    amap = getattr(u, "action_map", None) or getattr(u, "_action_map", None)
    names = getattr(u, "action_names", None) or ("k", "alpha_lock_deg", "kick_amplitude",
                                                 "kick_onset", "kick_duration")
    if amap is not None and callable(amap):
        v = np.asarray(amap(a), dtype=np.float64)
        out = {}
        for n, x in zip(names, v):
            out[str(n)] = float(x)
        return out
    return {}


class FixedActionPolicy:
    """The same action at every step, whatever the observation (the fixed-gain controllers)."""

    def __init__(self, action: Sequence[float], name: str = "fixed",
                 controls: Optional[dict] = None):
        self.action = np.asarray(action, dtype=np.float32).copy()
        self.name = name
        self.controls = dict(controls or {})

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(observation)
        if obs.ndim >= 2:
            return np.repeat(self.action[None, :], obs.shape[0], axis=0), state
        return self.action.copy(), state

    def __repr__(self) -> str:
        return f"FixedActionPolicy({self.name!r}, {self.action.tolist()})"


class RandomPolicy:
    """Uniform random actions in [-1, 1]^n from its own seeded generator."""

    def __init__(self, n_actions: int, seed: int = 0, name: str = "random"):
        self.n = int(n_actions)
        self.seed = int(seed)
        self.rng = np.random.default_rng(seed)
        self.name = name

    def reset(self, seed: Optional[int] = None) -> None:
        self.rng = np.random.default_rng(self.seed if seed is None else seed)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(observation)
        shape = (obs.shape[0], self.n) if obs.ndim >= 2 else (self.n,)
        return self.rng.uniform(-1.0, 1.0, size=shape).astype(np.float32), state


class SB3Policy:
    """A trained SB3 model with the observation statistics of its VecNormalize (if any).

    ``predict`` takes raw observations, normalises them as training did, and returns the
    model's (deterministic by default) action.
    """

    def __init__(self, model, obs_normalizer=None, name: str = "policy",
                 meta: Optional[dict] = None, path: Optional[str] = None):
        self.model = model
        self.normalizer = obs_normalizer
        self.name = name
        self.meta = dict(meta or {})
        self.path = path

    def normalize(self, observation) -> np.ndarray:
        obs = np.asarray(observation, dtype=np.float32)
        if self.normalizer is None:
            return obs
        return np.asarray(self.normalizer.normalize_obs(obs), dtype=np.float32)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        return self.model.predict(self.normalize(observation), state=state,
                                  episode_start=episode_start, deterministic=deterministic)


def load_policy(path: str | Path, name: Optional[str] = None, device: str = "cpu",
                env_id: Optional[str] = None) -> SB3Policy:
    """Load a policy saved by train.py or agents.export: a .zip (or a run folder: its
    best_model.zip) with its observation statistics and metadata, by
    :func:`bentknee_gym.policies.load` (which finds every name train.py writes, refuses a
    normalised model without its statistics, and unpickles nothing from committed policies).
    env_id: the env it will run on (default: the one its metadata records, else ENV_ID)."""
    from bentknee_gym import policies

    lp = policies.load(path, env_id=env_id, default_env_id=ENV_ID, device=device)
    return SB3Policy(lp.model, lp.stats, name=name or lp.meta.get("name") or lp.path.stem,
                     meta=lp.meta, path=str(lp.path))


def paper_baseline(env=None, env_id: str = ENV_ID, env_kwargs: Optional[dict] = None
                   ) -> FixedActionPolicy:
    """The paper's controller (k = 8, alpha = 10 deg, no kick) as the env's exact action."""
    close = env is None
    if env is None:
        env = make_env(env_id, **(env_kwargs or {}))
    try:
        a = np.asarray(env.unwrapped.baseline_action(), dtype=np.float32)
        return FixedActionPolicy(a, "paper (k=8, alpha=10 deg)", controls_of(env, a))
    finally:
        if close:
            env.close()


def load_best_fixed(path: Path = BEST_FIXED_PATH) -> dict:
    if not Path(path).is_file():
        raise FileNotFoundError(f"{path} is missing; regenerate it with `{REGENERATE}`")
    from bentknee_gym.policies import read_json_file

    return read_json_file(Path(path))


def best_fixed_baseline(path: Path = BEST_FIXED_PATH) -> FixedActionPolicy:
    """The best constant action found by :func:`search_best_fixed` (cached in JSON)."""
    d = load_best_fixed(path)
    return FixedActionPolicy(d["action"], "best fixed", d.get("controls"))


# ------------------------------------------------------------------------------------------
# The search for the best fixed controller
# ------------------------------------------------------------------------------------------

def search_best_fixed(*, seed: int = 0, n_random: int = 400, n_generations: int = 30,
                      restarts: int = 3, popsize: int = 16, search_episodes: int = 8, final_top: int = 8,
                      env_id: str = ENV_ID, n_episodes: Optional[int] = None,
                      bench_seed: Optional[int] = None, verbose: bool = True) -> dict:
    """Maximise the benchmark's score over constant actions in [-1, 1]^n.

    The score is the benchmark's nominal mean speed (distance over the episode's full time
    budget, so a fall forfeits the rest of the episode; see agents.benchmark.episode_speed).
    1. Random search: n_random uniform actions plus the paper's and a grid of kick-free
       (k, alpha) controllers, each on the first search_episodes nominal episodes of the
       benchmark.
    2. A CMA-like evolution strategy ((mu, lambda) with diagonal step sizes adapted from the
       selected steps), n_generations of popsize, from each of the `restarts` best distinct
       actions of step 1.
    3. The final_top candidates rescored on all the benchmark's nominal episodes; the best wins.
    Every candidate's (cost of transport, speed, success) is kept to draw the front of the
    fixed controllers, the fastest fixed action at each cost: the front of the search
    episodes, its members rescored on all the nominal episodes (the front of those is kept).
    """
    from . import benchmark as bm

    n_episodes = bm.DEFAULT_EPISODES if n_episodes is None else n_episodes
    bench_seed = bm.DEFAULT_SEED if bench_seed is None else bench_seed
    rng = np.random.default_rng(seed)
    env = make_env(env_id)
    n = env.action_space.shape[0]
    paper = paper_baseline(env)
    t0 = time.time()
    seen: dict[tuple, dict] = {}

    def score(a: np.ndarray, episodes: int) -> dict:
        a = np.clip(np.asarray(a, dtype=np.float32), -1.0, 1.0)
        key = (tuple(np.round(a.astype(np.float64), 6)), episodes)
        if key not in seen:
            s = bm.evaluate(FixedActionPolicy(a), bm.nominal(), n_episodes=episodes,
                            seed=bench_seed, env=env)["summary"]
            seen[key] = {"action": [float(x) for x in a], "episodes": episodes,
                         "speed": s["speed_mean"], "success": s["success_rate"],
                         "cost_of_transport": s["cost_of_transport"],
                         "specific_cost": s["specific_cost"]}
        return seen[key]

    # 1. random search, the paper's action, and a grid of kick-free (k, alpha) controllers
    pop = [paper.action.astype(np.float64)] + [rng.uniform(-1, 1, n) for _ in range(n_random)]
    u = env.unwrapped
    if n == 5 and hasattr(u, "k_range") and hasattr(u, "alpha_range"):
        to_a = lambda v, r: 2.0 * (v - r[0]) / (r[1] - r[0]) - 1.0  # noqa: E731
        for k in np.arange(4.0, 12.01, 1.0):
            for al in np.arange(0.0, 20.01, 2.5):
                a = paper.action.astype(np.float64).copy()
                a[0], a[1] = to_a(k, u.k_range), to_a(al, u.alpha_range)
                pop.append(np.clip(a, -1.0, 1.0))
    for a in pop:
        score(a, search_episodes)
    if verbose:
        best = max(seen.values(), key=lambda r: r["speed"])
        print(f"random search: {len(seen)} actions, best {best['speed']:.4f} m/s "
              f"({time.time() - t0:.0f} s)", flush=True)

    # 2. (mu, lambda)-ES with diagonal adaptation, restarted from the best few so far
    ranked = sorted(seen.values(), key=lambda r: -r["speed"])
    starts: list[np.ndarray] = []
    for r in ranked:
        a = np.array(r["action"])
        if all(np.max(np.abs(a - b)) > 0.2 for b in starts):
            starts.append(a)
        if len(starts) == restarts:
            break
    mu = max(2, popsize // 4)
    weights = np.log(mu + 0.5) - np.log(np.arange(1, mu + 1))
    weights /= weights.sum()
    for i_start, mean in enumerate(starts):
        sigma = np.full(n, 0.3)
        for _ in range(n_generations):
            z = rng.standard_normal((popsize, n))
            cand = np.clip(mean + sigma * z, -1.0, 1.0)
            res = [score(c, search_episodes) for c in cand]
            order = np.argsort([-r["speed"] for r in res])[:mu]
            sel = cand[order]
            step = (sel - mean) / np.maximum(sigma, 1e-9)
            mean = weights @ sel
            # Diagonal adaptation: grow along axes where the selected steps are long.
            rms = np.sqrt(weights @ (step ** 2))
            sigma = np.clip(sigma * np.exp(0.3 * (rms - 1.0)), 0.01, 0.6)
            score(mean, search_episodes)
        if verbose:
            best = max(seen.values(), key=lambda r: r["speed"])
            print(f"ES run {i_start + 1}/{len(starts)}: best so far {best['speed']:.4f} m/s, "
                  f"final sigma {np.round(sigma, 3).tolist()} ({time.time() - t0:.0f} s)",
                  flush=True)

    # 3. rescore the top candidates (and the paper's) on the full nominal set
    ranked = sorted((r for r in seen.values() if r["episodes"] == search_episodes),
                    key=lambda r: -r["speed"])
    finals = [score(paper.action, n_episodes)]
    for r in ranked[:final_top]:
        finals.append(score(r["action"], n_episodes))
    best = max(finals, key=lambda r: (r["speed"], r["success"]))
    a_best = np.asarray(best["action"], dtype=np.float32)
    cands = list(seen.values())
    # The front from the search episodes, its members rescored on the full nominal set.
    rescored = [score(f["action"], n_episodes) for f in pareto_front(
        [c for c in cands if c["episodes"] == search_episodes])]
    front = pareto_front(rescored + [r for r in finals])
    out = {
        "action": best["action"],
        "controls": controls_of(env, a_best),
        "score": {"speed_mean": best["speed"], "success_rate": best["success"],
                  "cost_of_transport": best["cost_of_transport"],
                  "specific_cost": best["specific_cost"], "episodes": n_episodes,
                  "bench_seed": bench_seed},
        "paper": {"action": [float(x) for x in paper.action], "speed_mean": finals[0]["speed"],
                  "success_rate": finals[0]["success"]},
        "front": front,
        "search": {"seed": seed, "n_random": n_random, "n_generations": n_generations,
                   "restarts": restarts, "popsize": popsize, "search_episodes": search_episodes,
                   "final_top": final_top, "evaluated": len(cands),
                   "wall_time_s": round(time.time() - t0, 1), "env_id": env_id,
                   "command": f"nice .venv/bin/python -m agents.baseline search --seed {seed}"
                              + ("" if n_random == 400 else f" --n-random {n_random}")
                              + ("" if n_generations == 30 else f" --generations {n_generations}")
                              + ("" if restarts == 3 else f" --restarts {restarts}")},
    }
    env.close()
    return out


def pareto_front(cands: list[dict], min_success: float = 1.0) -> list[dict]:
    """The fastest fixed action at each cost: candidates that never fell, sorted by cost of
    transport, keeping each one faster than every cheaper one."""
    ok = [c for c in cands if c["success"] >= min_success
          and math.isfinite(c.get("cost_of_transport") or math.nan) and c["speed"] > 0]
    ok.sort(key=lambda c: (c["cost_of_transport"], -c["speed"]))
    front, vmax = [], -math.inf
    for c in ok:
        if c["speed"] > vmax:
            front.append({"cost_of_transport": c["cost_of_transport"], "speed": c["speed"],
                          "action": c["action"]})
            vmax = c["speed"]
    return front


def _main(argv: Optional[Sequence[str]]) -> int:
    ap = argparse.ArgumentParser(prog="python -m agents.baseline", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("search", help="search the best constant action; write best_fixed.json")
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--n-random", type=int, default=400)
    s.add_argument("--generations", type=int, default=30)
    s.add_argument("--restarts", type=int, default=3)
    s.add_argument("--out", default=str(BEST_FIXED_PATH))
    sub.add_parser("show", help="print the cached best fixed controller")
    args = ap.parse_args(argv)
    if args.cmd == "search":
        for flag, v, lo in (("--n-random", args.n_random, 0), ("--generations", args.generations, 0),
                            ("--restarts", args.restarts, 1)):
            if v < lo:
                ap.error(f"{flag} must be an integer >= {lo}, got {v}")
        from .benchmark import check_out_dir
        check_out_dir(str(Path(args.out).parent))
    if args.cmd == "show":
        print(json.dumps({k: v for k, v in load_best_fixed().items() if k != "front"}, indent=2))
        return 0
    out = search_best_fixed(seed=args.seed, n_random=args.n_random,
                            n_generations=args.generations, restarts=args.restarts)
    with open(args.out, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print(json.dumps({k: v for k, v in out.items() if k != "front"}, indent=2))
    print(f"wrote {args.out}")
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    """The command line: bad input (a damaged policy, statistics or metadata file, an
    unwritable --out, a bad value) is one line on stderr and exit 2; bugs keep tracebacks."""
    from bentknee_gym.cli import one_line, user_errors

    try:
        return _main(argv)
    except user_errors() as e:
        print(f"python -m agents.baseline: error: {one_line(e)}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
