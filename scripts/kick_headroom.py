#!/usr/bin/env python
"""What headroom in the kick costs at the fast tops: their gaits with the kick off the box's face.

    python scripts/kick_headroom.py                      # the lookahead's tops, kicks 1.0 0.95 0.9 0.8
    python scripts/kick_headroom.py --kicks 1 0.9 --tops 0.9193

Every gait of the linear feedback chain's last link (1.186-1.304 m/s, the lookahead's tops) has
its kick torque at the action box's face (10 N m). A per-step controller answers a push with
the next step's action; where the kick is already at its face, only the lock angle and the gain
are left to answer with. This solves the periodic gait of each top's action with the kick
torque (action units) lowered to each of --kicks, the rest of the action kept, and prints its
speed: how much nominal speed a top with that much room in the kick gives up.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))  # agents/ lives in the clone, beside scripts/


def headroom(tops, kicks) -> list[dict]:
    """For each top lock action and each kick (action units): the gait's speed (None: no
    gait of that action continued from the top's)."""
    from agents.controllers import gait_chain_lqr as gl
    from agents.controllers.frontier import GaitOracle
    from agents.controllers.step_lookahead import top_gait

    chain = gl.build()
    oracle = GaitOracle(gl.make_env())
    rows = []
    for t in tops:
        x, a, v = top_gait(chain, t)
        for kick in kicks:
            b = a.copy()
            b[2] = kick
            p = oracle.solve(b, np.asarray(x[:6]))
            rows.append({"top_lock": t, "top_speed": v, "kick": kick,
                         "speed": None if p is None else float(p.speed)})
    return rows


def main(argv=None) -> int:
    from agents.controllers.step_lookahead import FRONT_TOPS

    ap = argparse.ArgumentParser(prog="scripts/kick_headroom.py",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("--tops", type=float, nargs="+", default=list(FRONT_TOPS),
                    help="lock-angle actions of the tops, on the chain's last link "
                         "(default the lookahead's front tops)")
    ap.add_argument("--kicks", type=float, nargs="+", default=[1.0, 0.95, 0.9, 0.8],
                    help="kick torques in action units, each in (0, 1]")
    args = ap.parse_args(argv)
    for name, vals in (("--tops", args.tops), ("--kicks", args.kicks)):
        if not all(0.0 < v <= 1.0 for v in vals):  # action units; run_guarded: one line, exit 2
            raise ValueError(f"{name} must be numbers in (0, 1], got {vals}")
    rows = headroom(args.tops, args.kicks)  # a top off the chain's last link: ValueError, one line
    print("top lock | top speed [m/s] | kick | speed [m/s]")
    for r in rows:
        s = "no gait" if r["speed"] is None else f"{r['speed']:.4f}"
        print(f"{r['top_lock']:.4f} | {r['top_speed']:.4f} | {r['kick']:.2f} | {s}")
    return 0


if __name__ == "__main__":
    from bentknee_gym.cli import run_guarded

    sys.exit(run_guarded("scripts/kick_headroom.py", main, None))
