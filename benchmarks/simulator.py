"""Simulated seconds per wall-clock second of the simulator, on one core.

    .venv/bin/python benchmarks/simulator.py [--repeats 7] [--steps 200] [--json]

Walks the alpha = 10 deg gait (k = 8) with
  - the hybrid loop, RK4 at the paper's 1 ms (events located inside steps),
  - the hybrid loop, adaptive DOPRI5 at the tolerance that keeps the step length within 1e-6
    of a DOPRI5 run at 1e-12,
and times a bare numba RK4 of the 3-DOF swing ODE with no events, no impacts, no guards (the
ceiling), reporting each as a ratio to it. Medians over repeats, the three interleaved in each
repeat (a shared machine slows them alike); compile time excluded. --json prints
{"bare": ..., "rk4": ..., "dopri5": ...} (simulated seconds per wall second) and the ratios.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import numpy as np

os.environ.setdefault("OMP_NUM_THREADS", "1")

from bentknee_gym import Walker, WalkerParams, find_gait  # noqa: E402
from bentknee_gym.dynamics import NY  # noqa: E402
from bentknee_gym.integrate import bare_rk4  # noqa: E402
from bentknee_gym.params import bend_offsets  # noqa: E402


def _clocks():
    return time.perf_counter(), time.process_time()


def _rates(sim_seconds, c0):
    """(simulated s per wall s, per CPU s of this process) since the clocks c0."""
    wall, cpu = time.perf_counter() - c0[0], time.process_time() - c0[1]
    return sim_seconds / wall, sim_seconds / cpu


def walk_rate(params, state, method, n_steps, **kw):
    w = Walker(params, state, method=method, **kw)
    w.step()  # compile / warm up
    w.reset(state)
    c0 = _clocks()
    for _ in range(n_steps):
        r = w.step()
        assert r.fall is None, r.fall
    return _rates(w.time, c0)


def bare_rate(params, state, seconds, dt=1e-3, chunk=2.0):
    """The bare ODE for `seconds` of simulated time, in chunks of `chunk` s from the gait's
    state (a swing phase stays bounded for a few seconds without events: the leg just swings),
    so that it runs as long as the hybrid loop it is compared with."""
    _, bs, bt = bend_offsets(params.thigh_length, params.shank_length, params.alpha_rad)
    y = np.zeros(NY)
    y[:6] = state
    p = params.to_array()
    bare_rk4(y.copy(), p, bs, bt, params.k, dt, 10)
    n = int(chunk / dt)
    reps = max(1, round(seconds / chunk))
    c0 = _clocks()
    for _ in range(reps):
        bare_rk4(y.copy(), p, bs, bt, params.k, dt, n)
    return _rates(reps * n * dt, c0)


def tolerance_for_accuracy(params, state, target=1e-6):
    ref = Walker(params, state, method="dopri5", tol=1e-12).step().step_length
    for tol in (1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 1e-8, 1e-9, 1e-10):
        err = abs(Walker(params, state, method="dopri5", tol=tol).step().step_length - ref)
        if err < target:
            return tol, err
    return 1e-10, err


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--steps", type=int, default=200, help="walking steps per repeat")
    ap.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    args = ap.parse_args()
    for name in ("repeats", "steps"):
        if getattr(args, name) < 1:
            ap.error(f"--{name} must be an integer >= 1, got {getattr(args, name)}")
    params = WalkerParams()
    gait = find_gait(params)
    tol, err = tolerance_for_accuracy(params, gait.state)
    sim_time = args.steps * gait.period
    runs = {"bare": [], "rk4": [], "dopri5": []}
    for _ in range(args.repeats):
        runs["bare"].append(bare_rate(params, gait.state, seconds=sim_time))
        runs["rk4"].append(walk_rate(params, gait.state, "rk4", args.steps, dt=1e-3))
        runs["dopri5"].append(walk_rate(params, gait.state, "dopri5", args.steps, tol=tol))
    wall = {k: statistics.median(v[0] for v in r) for k, r in runs.items()}
    cpu = {k: statistics.median(v[1] for v in r) for k, r in runs.items()}
    b, r, d = wall["bare"], wall["rk4"], wall["dopri5"]
    if args.json:
        print(json.dumps({**wall, "rk4_vs_bare": r / b, "dopri5_vs_bare": d / b,
                          "per_cpu_second": cpu, "dopri5_tol": tol, "steps": args.steps,
                          "repeats": args.repeats, "load": os.getloadavg()[0]}))
        return
    print(f"alpha = 10 deg gait, {args.steps} steps per repeat, median of {args.repeats}")
    print(f"(load average {os.getloadavg()[0]:.2f}; per CPU s: the same runs over this "
          f"process's CPU time, what a shared machine distorts least)")
    print(f"{'integrator':48s} {'sim s / wall s':>15s} {'vs bare ODE':>12s} {'per CPU s':>10s} "
          f"{'vs bare':>8s}")
    for key, name in (("bare", "bare RK4 swing ODE, 1 ms, no events (ceiling)"),
                      ("rk4", "hybrid loop, RK4 1 ms, located events"),
                      ("dopri5", f"hybrid loop, DOPRI5 tol {tol:g} (step err {err:.1e})")):
        print(f"{name:48s} {wall[key]:15.0f} {wall[key] / b:12.2f} {cpu[key]:10.0f} "
              f"{cpu[key] / cpu['bare']:8.2f}")


if __name__ == "__main__":
    main()
