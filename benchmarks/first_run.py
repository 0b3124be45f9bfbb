"""First-run time: make/reset/step of each environment and a first `bentknee gait`, on an empty
numba cache and then on the warm cache it left.

    .venv/bin/python benchmarks/first_run.py [--repeats 1] [--cases v0,continuous,gait] [--json]

Each case runs in a fresh interpreter (what a user waits: interpreter start, imports, numba's
compile or cache load, the work) with NUMBA_CACHE_DIR set to a new empty folder, so nothing
compiled earlier is used (with it set, numba reads and writes only there, not __pycache__);
then again on that folder, now warm. Prints per case the wall-clock seconds and the CPU
seconds of the child (a shared machine stretches the first more than the second), cold and
warm, their ratio, and whether the compile notice appeared on standard error (it should on
cold runs only). Medians over --repeats (a cold run takes half a minute). --json prints one
object: {case: {"cold_s", "warm_s", "cold_cpu_s", "warm_cpu_s", "ratio", "notice_cold",
"notice_warm"}, "load": ...}.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NOTICE = "bentknee_gym: compiling"

_ENV = ("import gymnasium as gym\nimport bentknee_gym  # noqa: F401\n"
        "env = gym.make({id!r})\nenv.reset(seed=0)\nenv.step(env.action_space.sample())\n")
CASES = {
    "v0": ("make/reset/step BentKneeWalker-v0",
           ["-c", _ENV.format(id="BentKneeWalker-v0")]),
    "continuous": ("make/reset/step BentKneeWalkerContinuous-v0",
                   ["-c", _ENV.format(id="BentKneeWalkerContinuous-v0")]),
    "gait": ("bentknee gait (find_gait, default walker)", ["-m", "bentknee_gym", "gait"]),
}


def run(args: list[str], cache: str) -> tuple[float, float, bool]:
    """(wall s, CPU s of the child, whether it printed the compile notice)."""
    env = {**os.environ, "NUMBA_CACHE_DIR": cache, "OMP_NUM_THREADS": "1",
           "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, *args], cwd=ROOT, env=env, capture_output=True,
                       text=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        sys.exit(f"first_run: {' '.join(args[:2])} failed:\n{p.stderr[-2000:]}")
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return wall, cpu, NOTICE in p.stderr


def measure(args: list[str], repeats: int) -> dict:
    cold, warm = [], []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory(prefix="bentknee-numba-cache-") as cache:
            cold.append(run(args, cache))
            warm.append(run(args, cache))
    med = lambda rows, i: statistics.median(r[i] for r in rows)  # noqa: E731
    out = {"cold_s": med(cold, 0), "warm_s": med(warm, 0), "cold_cpu_s": med(cold, 1),
           "warm_cpu_s": med(warm, 1), "notice_cold": all(r[2] for r in cold),
           "notice_warm": any(r[2] for r in warm)}
    out["ratio"] = out["cold_s"] / out["warm_s"]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=1, help="cold/warm pairs per case")
    ap.add_argument("--cases", default=",".join(CASES),
                    help=f"comma-separated, of {', '.join(CASES)}")
    ap.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    args = ap.parse_args()
    if args.repeats < 1:
        ap.error(f"--repeats must be an integer >= 1, got {args.repeats}")
    cases = [c for c in args.cases.split(",") if c]
    unknown = [c for c in cases if c not in CASES]
    if unknown or not cases:
        ap.error(f"--cases: unknown {unknown or 'none given'}; the cases are {', '.join(CASES)}")
    res = {c: measure(CASES[c][1], args.repeats) for c in cases}
    load = os.getloadavg()[0]
    if args.json:
        print(json.dumps({**res, "repeats": args.repeats, "load": load}))
        return
    print(f"first run in a fresh interpreter, empty NUMBA_CACHE_DIR (cold) and again (warm); "
          f"median of {args.repeats}, load average {load:.2f}")
    print(f"{'case':46s} {'cold s':>7s} {'warm s':>7s} {'ratio':>6s} {'cold CPU':>9s} "
          f"{'warm CPU':>9s}  notice cold/warm")
    for c, r in res.items():
        print(f"{CASES[c][0]:46s} {r['cold_s']:7.1f} {r['warm_s']:7.1f} {r['ratio']:6.0f} "
              f"{r['cold_cpu_s']:9.1f} {r['warm_cpu_s']:9.1f}  "
              f"{'yes' if r['notice_cold'] else 'no'}/{'yes' if r['notice_warm'] else 'no'}")


if __name__ == "__main__":
    main()
