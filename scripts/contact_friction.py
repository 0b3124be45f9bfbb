"""The friction the support foot needs: the paper's gaits and the committed policy's gait.

    .venv/bin/python scripts/contact_friction.py [--seed 0]

For each gait (find_gait, RK4 1 ms; its period-2 steps too where there is one): the smallest
normal force over the step [N] and the largest |tangential| / normal force (mu_step), and at
the heel strike and the knee lock the normal impulse [N s] and its |tangential| / normal ratio.
The policy (agents/policies/ppo_walker_v0.zip) is run deterministically through
BentKneeWalker-v0 from reset(seed) and its steps traced through info (and the env's last
step record for the impulses). docs/contact.md reports the output.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bentknee_gym import WalkerParams, find_gait  # noqa: E402
from bentknee_gym.simulator import O_LOCK_FR, O_LOCK_IN, O_STRIKE_FR, O_STRIKE_IN  # noqa: E402

GAITS = [dict(alpha=0.0), dict(alpha=5.0), dict(alpha=10.0), dict(alpha=15.0),
         dict(alpha=12.0, k=7.0), dict(alpha=10.0, foot_radius=0.3)]


def _row(name, s):
    print(f"{name:34s} {s.min_normal_force:8.2f} {s.max_friction_ratio:8.3f} "
          f"{s.strike_impulse_normal:8.3f} {s.strike_friction_ratio:8.3f} "
          f"{s.lock_impulse_normal:8.3f} {s.lock_friction_ratio:8.3f}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    print(f"{'gait':34s} {'N_min':>8s} {'mu_step':>8s} {'I_n hs':>8s} {'mu hs':>8s} "
          f"{'I_n lock':>8s} {'mu lock':>8s}")
    for kw in GAITS:
        g = find_gait(WalkerParams(**kw))
        name = " ".join(f"{k}={v:g}" for k, v in kw.items())
        _row(f"{name} ({'stable' if g.stable else 'unstable'})", g.step)
        if g.period2 is not None:
            for i, s in enumerate(g.period2.steps):
                _row(f"  its period-2 gait, step {i + 1}", s)
    print(f"mg = {WalkerParams().total_mass * WalkerParams().gravity:.2f} N")

    from agents.learning.policy import load_policy
    from agents.evaluation.episodes import make_env
    pol = load_policy(Path(__file__).resolve().parents[1] / "agents/policies/ppo_walker_v0.zip")
    env = make_env()
    obs, _ = env.reset(seed=a.seed)
    rows = []
    while True:
        act, _ = pol.predict(obs, deterministic=True)
        obs, _, term, trunc, info = env.step(act)
        if info["fall"] is None:
            o = env.unwrapped._walker.out
            rows.append((info["speed"], info["min_normal_force"], info["max_friction_ratio"],
                         o[O_STRIKE_IN], o[O_STRIKE_FR], o[O_LOCK_IN], o[O_LOCK_FR]))
        if term or trunc:
            break
    R = np.array(rows)
    print(f"policy ppo_walker_v0, seed {a.seed}: {len(R)} steps, fall {info['fall']}, mean speed "
          f"{R[:, 0].mean():.3f} m/s")
    for name, col, lo in (("N_min", 1, True), ("mu_step", 2, False), ("I_n hs", 3, True),
                          ("mu hs", 4, False), ("I_n lock", 5, True), ("mu lock", 6, False)):
        v = R[:, col]
        ext = np.nanmin(v) if lo else np.nanmax(v)
        print(f"  {name:9s} {'min' if lo else 'max'} {ext:8.3f}  median {np.nanmedian(v):8.3f}")


if __name__ == "__main__":
    main()
