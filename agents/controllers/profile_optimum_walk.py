"""What the env's grid costs at the continuous ceiling: its optimum walked with feedback.

agents.controllers.profile_optimum finds the fastest periodic gait of a within-step profile
with the 10 ms grid aligned to the heel strike. The env's grid is not aligned (its intervals
run from the episode's start; a step's period is no multiple of 10 ms), so a policy meets each
step's profile shifted by up to one interval. Here the optimum (its row of
agents/results/continuous/profile_optimum.json) is held by agents.controllers.profile_lqr's
feedback (its LQR gain of the step map in the post-impact state and the 2N interval values,
and its ProfileFeedbackPolicy, unchanged) twice:

- on the aligned grid: the step map itself, the law fixing each step's profile from its
  post-impact state, started off the gait by `kick` in theta1's rate;
- in the env (noise 0, started on the gait), on its default grid (counted from the episode's
  start: the first step is aligned, the rest are not) and on grid="strike" (intervals counted
  from each heel strike, aligned like the step map).

The difference of their speeds is the shift's cost.

    nice .venv/bin/python -m agents.controllers.profile_optimum_walk --lock 10
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from agents.controllers import profile_gaits as pg
from agents.controllers import profile_lqr as pf
from agents.controllers import profile_optimum as po

KICK = 1e-3
"""Start of the aligned walk: the gait's post-impact state with theta1's rate moved by this
[rad/s] (a fifth of the env's reset noise: 1e-2 scuffs at the first step, the optimum sits on
the lock margin), so that the law has something to correct."""


def optimum(row: dict, **env_kwargs):
    """(env at the row's lock angle, the row's optimum re-solved on its grid)."""
    from agents.evaluation.episodes import make_env
    from bentknee_gym.envs import CONTINUOUS_ID

    env = make_env(CONTINUOUS_ID, alpha=float(row["alpha_lock"]), **env_kwargs)
    o = row["optimum"]
    kn = pg.Knots.uniform(1, int(row["intervals"]))
    g = pg.solve(env, kn, o["profile"], np.array([*o["state"], env.unwrapped._alpha_lock]))
    if g is None:
        raise ValueError(f"the optimum at {row['alpha_lock']:g} deg has no gait in this env")
    return env, g


def aligned_walk(env, g: pg.ProfileGait, K: np.ndarray, steps: int = 40,
                 kick: float = KICK) -> dict:
    """The law on the aligned grid: x_{n+1} = F(x_n, clip(p* - K (x_n - x*)))."""
    x = g.x.copy()
    x[3] += kick
    speeds, dist = [], []
    for _ in range(steps):
        p = np.clip(g.p - K @ (x - g.x), -1.0, 1.0)
        y, fell, m = pg.step_map(env, g.knots, x, p)
        if fell:
            return {"fell": True, "steps": len(speeds), "speed": math.nan}
        speeds.append(m["speed"])
        dist.append(float(np.max(np.abs(y[:6] - g.x[:6]))))
        x = y
    return {"fell": False, "steps": steps, "speed": float(np.mean(speeds[steps // 2:])),
            "distance_to_gait": dist[-1]}


def env_walk(env, g: pg.ProfileGait, K: np.ndarray, seconds: float = 10.0) -> dict:
    """ProfileFeedbackPolicy on the one gait in the env, started on the gait: the mean speed
    (distance / time) over the second half of the walk, or the fall."""
    pol = pf.ProfileFeedbackPolicy(env, [g], [K], lookahead=0)
    obs, _ = env.reset(options={"state": g.x[:6].tolist()})
    pol.reset()
    dt = env.unwrapped.control_dt
    n = int(round(seconds / dt))
    x_half = t_half = None
    info: dict = {}
    for i in range(n):
        a, _ = pol.predict(obs)
        obs, _, term, trunc, info = env.step(a)
        if i + 1 == n // 2:
            x_half, t_half = info["x_position"], info["sim_time"]
        if term:
            return {"fell": info["fall"], "time": info["sim_time"], "steps": info["steps"],
                    "speed": math.nan}
        if trunc:
            break
    return {"fell": None, "time": info["sim_time"], "steps": info["steps"],
            "speed": (info["x_position"] - x_half) / (info["sim_time"] - t_half)}


def measure(row: dict, seconds: float = 10.0) -> dict:
    """The law's closed-loop multiplier, its walk on the aligned grid (the step map) and in the
    env on each grid ("episode", the benchmark's, and "strike", aligned)."""
    env, g = optimum(row, reset_noise_scale=0.0, max_sim_time=seconds)
    K = pf.gain(env, g)
    D, _ = pg.derivatives(env, g.knots, g.x, g.p)
    cl = float(np.max(np.abs(np.linalg.eigvals(D[:, :6] + np.eye(6) - D[:, 6:] @ K[:, :6]))))
    out = {"alpha_lock": row["alpha_lock"], "gait_speed": g.speed,
           "open_loop_multiplier": g.multiplier, "closed_loop_multiplier": cl,
           "step_map": aligned_walk(env, g, K)}
    for grid in ("episode", "strike"):
        e, _ = optimum(row, reset_noise_scale=0.0, max_sim_time=seconds, grid=grid)
        out[f"env_grid_{grid}"] = env_walk(e, g, K, seconds)
    return out


def _main(argv: Optional[Sequence[str]]) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="python -m agents.controllers.profile_optimum_walk",
                                 description="The continuous ceiling walked with LQR on the "
                                             "aligned grid and in the env.")
    ap.add_argument("--lock", type=float, default=10.0,
                    help="lock angle [deg] of a row of the results JSON")
    ap.add_argument("--seconds", type=float, default=10.0, help="env walk, in (0, 100]")
    ap.add_argument("--results", default=str(po.OUT), metavar="PATH")
    args = ap.parse_args(argv)
    if not 0.0 < args.seconds <= 100.0:
        ap.error(f"--seconds must be a number in (0, 100], got {args.seconds}")
    rows = json.loads(Path(args.results).read_text())["locks"]
    row = [r for r in rows if abs(r["alpha_lock"] - args.lock) < 1e-9 and "optimum" in r]
    if not row:
        ap.error(f"--lock must be one of {[r['alpha_lock'] for r in rows]} (the rows of "
                 f"{args.results} with an optimum), got {args.lock:g}")
    m = measure(row[0], args.seconds)
    print(json.dumps(m, indent=1))
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    from bentknee_gym.cli import run_guarded

    return run_guarded("python -m agents.controllers.profile_optimum_walk", _main, argv)


if __name__ == "__main__":
    sys.exit(main())
