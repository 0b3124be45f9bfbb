"""What a continuous-env policy learned: its hip gain k(t) and ankle torque over one walking
step, next to the kick of a BentKneeWalker-v0 policy and the continuous env's best fixed kick
profile.

    python -m agents.gain_schedule_figure [--policy agents/policies/ppo_walker_continuous.zip]
        [--v0-policy agents/policies/ppo_walker_v0.zip] [--out docs/figures/gain_schedule.png]

The step drawn, and how its controls are read: :mod:`agents.evaluation.step_controls`.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Optional, Sequence

from agents.evaluation.step_controls import continuous_step, plot, v0_step
from agents.learning.policy import load_policy
from agents.paths import POLICIES_DIR, REPO_DIR
from bentknee_gym.envs import CONTINUOUS_ID, V0_ID

DEFAULT_POLICY = POLICIES_DIR / "ppo_walker_continuous.zip"
DEFAULT_V0 = POLICIES_DIR / "ppo_walker_v0.zip"
DEFAULT_OUT = REPO_DIR / "docs" / "figures" / "gain_schedule.png"


def _main(argv: Optional[Sequence[str]]) -> int:
    ap = argparse.ArgumentParser(prog="python -m agents.gain_schedule_figure",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("--policy", default=str(DEFAULT_POLICY), help="a continuous-env policy zip")
    ap.add_argument("--v0-policy", default=str(DEFAULT_V0), help="a BentKneeWalker-v0 policy")
    ap.add_argument("--out", default=str(DEFAULT_OUT))
    args = ap.parse_args(argv)
    from agents.controllers import kick_profile
    from bentknee_gym.policies import single_thread

    single_thread()

    pol = load_policy(args.policy, env_id=CONTINUOUS_ID)
    cont = continuous_step(pol)
    v0 = v0_step(load_policy(args.v0_policy, env_id=V0_ID))
    fixed = kick_profile.load().get("from_start")
    if fixed is not None:
        fixed = {**fixed, "controls": dict(fixed["controls"])}
        fixed["controls"].pop("alpha_lock", None)
        fixed.update(period=fixed["score"]["period"], step_length=fixed["score"]["step_length"],
                     speed=fixed["score"]["walk_speed"])
    path = plot(cont, v0, fixed, Path(args.out), cont_name=Path(args.policy).stem,
                v0_name=Path(args.v0_policy).stem)
    print(f"continuous: {cont['n_steps']} steps, last: {cont['step_length']:.4f} m in "
          f"{cont['period']:.4f} s; k in [{cont['k'].min():.3f}, {cont['k'].max():.3f}], ankle "
          f"torque in [{cont['torque'].min():.3f}, {cont['torque'].max():.3f}] N m")
    print(f"v0: {v0['controls']}, {v0['step_length']:.4f} m in {v0['period']:.4f} s")
    print(f"wrote {path}")
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    from bentknee_gym.cli import run_guarded

    return run_guarded("python -m agents.gain_schedule_figure", _main, argv)


if __name__ == "__main__":
    sys.exit(main())
