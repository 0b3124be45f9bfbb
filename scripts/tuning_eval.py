#!/usr/bin/env python
"""Score policies on the tuning episodes: nominal and the three headline disturbances.

    python scripts/tuning_eval.py agents/policies/ppo_walker_v0_robust.zip runs/NAME [...]
    python scripts/tuning_eval.py --episodes 20 --lqr-top 0.9 --lqr-top 0.7

A recipe or a variant is chosen on these episodes (seeds 20000, 20001, ...), never on the
benchmark's (1000-1029), which stay the test set: a choice made on the benchmark's episodes
measures higher there than on fresh ones. Prints, per policy, speed [m/s] / success under
nominal, pushes of 0.4 N s, 5 mm ground and masses +-10% (agents.evaluation.HEADLINE).
docs/studies/2026-12-21-fast-and-robust.md's tables come from it.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

TUNING_SEED = 20000
ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))  # agents/ lives in the clone, beside scripts/


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="scripts/tuning_eval.py",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("policy", nargs="*", help="an SB3 zip or a train.py run folder")
    ap.add_argument("--trusted", action="store_true", help="the policies' files are yours: "
                    "allow unpickling their .pkl statistics (see docs/safety.md)")
    ap.add_argument("--lqr-top", type=float, action="append", default=[], metavar="LOCK",
                    help="also the linear feedback along gaits with this chain top (0 < LOCK <= 1)")
    ap.add_argument("--lookahead-top", action="append", default=[], metavar="LOCK",
                    help="also the two-step lookahead (agents.controllers.step_lookahead) with "
                         "this top's lock angle action, or 'default'")
    ap.add_argument("--episodes", type=int, default=30, help="episodes per condition")
    args = ap.parse_args(argv)
    from agents.evaluation.episodes import MAX_EPISODES

    if not 1 <= args.episodes <= MAX_EPISODES:
        raise ValueError(f"--episodes must be an integer in [1, {MAX_EPISODES}], got "
                         f"{args.episodes}")
    for t in args.lqr_top:
        if not 0.0 < t <= 1.0:
            raise ValueError(f"--lqr-top must be in (0, 1], got {t:g}")
    for p in args.policy:
        if not Path(p).exists():
            raise ValueError(f"policy {p}: no such file or folder")
    tops = []
    for t in args.lookahead_top:
        try:
            tops.append(None if t == "default" else float(t))
        except ValueError:
            raise ValueError(f"--lookahead-top must be a number or 'default', got {t!r}") from None
    if not args.policy and not args.lqr_top and not tops:
        raise ValueError("name at least one policy, --lqr-top or --lookahead-top")

    from bentknee_gym.policies import single_thread

    from agents.controllers.gait_chain_lqr import build
    from agents.evaluation import evaluate, headline, nominal
    from agents.learning.policy import load_policy

    single_thread()
    conds = [nominal(), *headline()]
    print("policy: " + " | ".join(c.label for c in conds) + " (speed / success)")
    named = [(f"lqr top {t:g}", build(top_lock=t)) for t in args.lqr_top]
    if tops:
        from agents.controllers.step_lookahead import StepLookahead

        named += [(repr(la), la) for la in (StepLookahead(top_lock=t) for t in tops)]
    named += [(p, load_policy(p, trusted=args.trusted)) for p in args.policy]
    for name, pol in named:
        row = [evaluate(pol, c, args.episodes, TUNING_SEED)["summary"] for c in conds]
        print(f"{name}: " + " | ".join(f"{s['speed_mean']:.3f} / {s['success_rate']:.2f}"
                                        for s in row), flush=True)
    return 0


if __name__ == "__main__":
    from bentknee_gym.cli import run_guarded

    sys.exit(run_guarded("scripts/tuning_eval.py", main, sys.argv[1:]))
