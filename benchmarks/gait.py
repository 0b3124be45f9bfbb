"""Wall time of find_gait on the paper's walkers: the attractor-first search against Newton from
the plain start alone (select='nearest', the search before the attractor-first one), in one
process.

    .venv/bin/python benchmarks/gait.py [--repeats 5]

Prints per walker the median seconds of each and their ratio, and the ratio of the totals.
Compile time excluded (one warm-up call first).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

from bentknee_gym import WalkerParams, find_gait  # noqa: E402
from bentknee_gym.simulator import AnkleTorque  # noqa: E402

WALKERS = {
    "alpha=10 k=8 (default)": (WalkerParams(), None),
    "alpha=0": (WalkerParams(alpha=0.0), None),
    "alpha=5": (WalkerParams(alpha=5.0), None),
    "alpha=15": (WalkerParams(alpha=15.0), None),
    "alpha=12 k=7.2": (WalkerParams(alpha=12.0, k=7.2), None),
    "default + kick 2 N m at 0.05 s for 0.1 s": (WalkerParams(), AnkleTorque.pulse(2.0, 0.05, 0.1)),
}


def timed(params, ankle, select, repeats):
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        g = find_gait(params, ankle=ankle, select=select)
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), g


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    find_gait(WalkerParams())  # compile
    tot = {"nearest": 0.0, "attractor": 0.0}
    print(f"{'walker':42s} {'nearest [s]':>12s} {'attractor [s]':>14s} {'ratio':>6s}  gaits")
    for name, (prm, ankle) in WALKERS.items():
        tn, _ = timed(prm, ankle, "nearest", a.repeats)
        ta, g = timed(prm, ankle, "attractor", a.repeats)
        tot["nearest"] += tn
        tot["attractor"] += ta
        print(f"{name:42s} {tn:12.4f} {ta:14.4f} {ta / tn:6.2f}  {len(g.gaits)}")
    print(f"{'total':42s} {tot['nearest']:12.4f} {tot['attractor']:14.4f} "
          f"{tot['attractor'] / tot['nearest']:6.2f}")


if __name__ == "__main__":
    main()
