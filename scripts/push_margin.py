#!/usr/bin/env python
"""Falls in the push's own step: which gaits a per-step controller cannot save from a push.

    python scripts/push_margin.py agents/policies/ppo_walker_v0.zip runs/NAME [...]
    python scripts/push_margin.py --chain            # the linear feedback's chain of gaits

A v0 policy decides once per step, at the heel strike, so in the step a push lands in it walks
the action it chose before the push. For a gait (the post-impact state and that action), this
walks the step again with one push at each of --times instants spread over the step (midpoints
of equal parts) and each of --impulses impulses spread over +-0.4 N s (the benchmark's
headline push, zero left out), and counts the pushes after which the walker falls before the
next heel strike: no decision of the policy can prevent those. A policy's gait is where it
walks after 30 nominal steps from tuning episode 20000. Pushes arrive at 1 per second in the
benchmark, so a gait whose fraction of such falls is p keeps an episode of 20 s from falling in
a push's step with probability about exp(-20 p) (pushes that hit the gait itself; the climb
and recoveries aside). Falls in later steps, after the push, are the policy's to prevent: what
this prints does not bound them.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))  # agents/ lives in the clone, beside scripts/

PUSH = 0.4  # N s: agents.evaluation.conditions' headline push
RATE, EPISODE_S = 1.0, 20.0  # pushes per second and the episode's length in the benchmark
RECENT = 4  # steps: a push this soon after another meets a walker still recovering


def same_step_falls(env, hs: np.ndarray, action, times: int, impulses: int) -> dict:
    """Fractions of (time, impulse) pushes after which the step from hybrid state hs with
    `action` ends in a fall: all, backward and forward; and the unpushed step's period."""
    from bentknee_gym.simulator import AnkleTorque, Walker

    u = env.unwrapped
    c = u.controls(np.asarray(action, dtype=np.float32))
    ankle = AnkleTorque.pulse(c["kick_torque"], c["kick_onset"], c["kick_duration"])
    w = Walker(u.params, hs[:6], method="dopri5", tol=u.tol)
    w.hs[:] = hs
    free = w.step(c["k"], c["alpha_lock"], ankle=ankle)
    if free.fall is not None:
        raise ValueError("the gait falls without a push")
    period = float(free.period)
    js = np.linspace(-PUSH, PUSH, 2 * impulses + 1)
    js = js[js != 0.0]
    fell = np.zeros((times, js.size), dtype=bool)
    for i, tau in enumerate((np.arange(times) + 0.5) / times * period):
        for k, j in enumerate(js):
            w.hs[:] = hs
            fell[i, k] = w.step(c["k"], c["alpha_lock"], ankle=ankle,
                                pushes=[(float(tau), float(j))]).fall is not None
    p = float(fell.mean())
    return {"period": period, "fall": p, "backward": float(fell[:, js < 0].mean()),
            "forward": float(fell[:, js > 0].mean()), "episode_bound": float(np.exp(
                -RATE * EPISODE_S * p))}


def policy_gait(env, policy, steps: int = 30, seed: int = 20000):
    """(hybrid state, action, speed) where policy walks after `steps` nominal steps."""
    obs, info = env.reset(seed=seed, options=getattr(policy, "reset_options", None))
    for _ in range(steps):
        a, _ = policy.predict(obs, deterministic=True)
        obs, _, terminated, truncated, info = env.step(a)
        if terminated or truncated:
            raise ValueError(f"the policy falls within {steps} nominal steps")
    a, _ = policy.predict(obs, deterministic=True)
    return env.unwrapped._walker.hs.copy(), a, float(info["speed"])


def falls_by_step(policy, episodes: int, seed: int = 20000) -> dict:
    """The policy's falls under the headline pushes on tuning episodes seed, seed + 1, ...:
    in the step a push landed in (of those, how many within RECENT steps of an earlier push,
    the walker still off its gait), one or more steps after the last push, or with no push."""
    from agents.evaluation import episodes as ev
    from agents.evaluation.conditions import condition

    env = ev.env_for(condition("push", PUSH))
    out = {"episodes": episodes, "in_push_step": 0, "soon_after_another": 0, "later": 0,
           "no_push": 0}
    for s in range(seed, seed + episodes):
        obs, info = env.reset(seed=s, options=getattr(policy, "reset_options", None))
        pushed, n, done = [], 0, False
        while not done:
            a, _ = policy.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = env.step(a)
            if info.get("pushes"):
                pushed.append(n)
            n += 1
            done = terminated or truncated
        if info.get("fall"):
            key = "no_push" if not pushed else "in_push_step" if pushed[-1] == n - 1 else "later"
            out[key] += 1
            if key == "in_push_step" and len(pushed) > 1 and pushed[-1] - pushed[-2] <= RECENT:
                out["soon_after_another"] += 1
    return out


def chain_gaits(env):
    """(name, hybrid state, action, speed) of each gait of the linear feedback's chain."""
    from agents.controllers.gait_chain_lqr import build
    from bentknee_gym.simulator import Walker

    u = env.unwrapped
    c = build(env)
    for j, (x, a, v) in enumerate(zip(c.X, c.A, c.speeds)):
        lock = u.controls(np.asarray(a, dtype=np.float32))["alpha_lock"]
        hs = Walker(u.params, x[:6], method="dopri5", tol=u.tol, alpha_support=lock).hs.copy()
        yield f"chain gait {j}", hs, a, float(v)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="scripts/push_margin.py",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("policy", nargs="*", help="a v0 SB3 zip or a train.py run folder")
    ap.add_argument("--chain", action="store_true", help="also every gait of the chain")
    ap.add_argument("--times", type=int, default=24, help="push instants over the step")
    ap.add_argument("--impulses", type=int, default=8,
                    help="impulses on each side of zero up to 0.4 N s")
    ap.add_argument("--episodes", type=int, default=0,
                    help="also walk each policy on this many tuning episodes under the pushes "
                         "and say where it fell: in a push's step or later")
    ap.add_argument("--trusted", action="store_true",
                    help="the policies' files are yours: a .pkl of statistics may be unpickled")
    args = ap.parse_args(argv)
    for name, lo in (("times", 1), ("impulses", 1), ("episodes", 0)):
        if not lo <= getattr(args, name) <= 1000:
            ap.error(f"--{name} must be an integer in [{lo}, 1000], got {getattr(args, name)}")
    if not args.policy and not args.chain:
        ap.error("give a policy or --chain")
    from agents.evaluation import episodes as ev
    from agents.evaluation.conditions import nominal
    from bentknee_gym import policies

    env = ev.env_for(nominal())
    gaits, falls = [], {}
    for path in args.policy:
        pol = policies.load(path, env_id="BentKneeWalker-v0", trusted=args.trusted)
        gaits.append((path, *policy_gait(env, pol)))
        if args.episodes:
            falls[path] = falls_by_step(pol, args.episodes)
    if args.chain:
        gaits += list(chain_gaits(env))
    print(f"gait: speed [m/s], period [s], fraction of pushes (+-{PUSH} N s, {args.times} "
          f"instants x {2 * args.impulses}) that fell in their own step: all / backward / "
          f"forward; exp(-{EPISODE_S:.0f} p)")
    for name, hs, a, v in gaits:
        r = same_step_falls(env, hs, a, args.times, args.impulses)
        print(f"{name}: {v:.3f}, {r['period']:.3f}, {r['fall']:.3f} / {r['backward']:.3f} / "
              f"{r['forward']:.3f}; {r['episode_bound']:.2f}", flush=True)
    for path, f in falls.items():
        print(f"{path}: under the pushes, {f['in_push_step'] + f['later'] + f['no_push']} of "
              f"{f['episodes']} episodes fell: {f['in_push_step']} in a push's step "
              f"({f['soon_after_another']} within {RECENT} steps of an earlier push), "
              f"{f['later']} later, {f['no_push']} with no push")
    return 0


if __name__ == "__main__":
    from bentknee_gym.cli import run_guarded

    sys.exit(run_guarded("scripts/push_margin.py", main, None))
