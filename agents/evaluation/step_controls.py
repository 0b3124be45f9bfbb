"""The controls a policy applies over one walking step, measured on the benchmark's first
nominal episode and drawn: k(t) and the ankle torque against the time since heel strike.

Each controller walks env.reset(seed=1000), its env's common start; the step is the last
complete walking step before 15 s (the gait after the start's transient). A continuous-env
policy's controls are the ones the env applied (info "k" and "ankle_torque", one value per
10 ms interval); a v0 policy's are the per-step action's k and kick pulse. A fall before 15 s
gives the last complete step and says so in the legend.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np

from bentknee_gym.envs import CONTINUOUS_ID, V0_ID

from .episodes import make_env

SEED = 1000


T_DRAW = 15.0


def continuous_step(policy, seed: int = SEED, t_draw: float = T_DRAW) -> dict:
    """One walking step of a continuous-env policy: per interval the time since heel strike
    at its start [s], k [N m/rad] and ankle torque [N m]; the step's length, period, speed."""
    env = make_env(CONTINUOUS_ID)
    obs, info = env.reset(seed=seed, options=getattr(policy, "reset_options", None))
    steps: list[dict] = []
    cur = {"t": [], "k": [], "torque": []}
    done, fall = False, None
    while not done:
        t_since = float(obs[7])
        a, _ = policy.predict(obs, deterministic=True)
        obs, _, term, trunc, info = env.step(a)
        done = term or trunc
        cur["t"].append(t_since)
        cur["k"].append(info["k"])
        cur["torque"].append(info["ankle_torque"])
        if info["heel_strike"] and not term:
            steps.append({**{k: np.array(v) for k, v in cur.items()},
                          "step_length": info["step_length"], "period": info["period"],
                          "speed": info["speed"], "end_time": info["sim_time"]})
            cur = {"t": [], "k": [], "torque": []}
        if term:
            fall = info["fall"]
        if info["sim_time"] >= t_draw and steps:
            break
    if not steps:
        raise ValueError(f"the policy completes no walking step (fall: {fall})")
    # The interval holding a heel strike counts to the step it ends (it started in it).
    s = steps[-1]
    return {**s, "fall": fall, "n_steps": len(steps)}


def v0_step(policy, seed: int = SEED, t_draw: float = T_DRAW) -> dict:
    """The controls of a v0 policy's last complete step before t_draw."""
    env = make_env(V0_ID)
    obs, info = env.reset(seed=seed, options=getattr(policy, "reset_options", None))
    last, fall, done = None, None, False
    while not done:
        a, _ = policy.predict(obs, deterministic=True)
        obs, _, term, trunc, info = env.step(a)
        done = term or trunc
        if term:
            fall = info["fall"]
            break
        last = {"controls": env.unwrapped.controls(a), "step_length": info["step_length"],
                "period": info["period"], "speed": info["speed"]}
        if info["sim_time"] >= t_draw:
            break
    if last is None:
        raise ValueError(f"the v0 policy completes no walking step (fall: {fall})")
    return {**last, "fall": fall}


def plot(cont: dict, v0: Optional[dict], fixed: Optional[dict], path: Path,
         cont_name: str = "continuous policy", v0_name: str = "v0 policy") -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ak, at) = plt.subplots(2, 1, figsize=(7.5, 5.6), sharex=True, constrained_layout=True)
    t_end = max(cont["period"], v0["period"] if v0 else 0.0)
    lab = (f"{cont_name}: step {cont['step_length']:.3f} m, period {cont['period']:.3f} s, "
           f"{cont['speed']:.3f} m/s" + (f" (falls: {cont['fall']})" if cont["fall"] else ""))
    t = np.append(cont["t"], cont["t"][-1] + 0.01)
    ak.step(t, np.append(cont["k"], cont["k"][-1]), where="post", color="C0", label=lab)
    at.step(t, np.append(cont["torque"], cont["torque"][-1]), where="post", color="C0",
            label=cont_name)
    for d, name, color in ((v0, v0_name, "C3"), (fixed, "best fixed kick profile", "0.4")):
        if not d:
            continue
        c = d["controls"]
        T = d["period"]
        on, off = c["kick_onset"], min(T, c["kick_onset"] + c["kick_duration"])
        lab = name + (f": step {d['step_length']:.3f} m, period {T:.3f} s, "
                      f"{d['speed']:.3f} m/s" if "step_length" in d else "")
        if "alpha_lock" in c:
            lab += f", lock {c['alpha_lock']:.1f} deg"
        ak.plot([0, T], [c["k"], c["k"]], color=color, ls="--", label=lab)
        tt = [0, on, on, off, off, T]
        at.plot(tt, [0, 0, c["kick_torque"], c["kick_torque"], 0, 0], color=color, ls="--",
                label=name)
    ak.set_ylabel("hip gain k [N m/rad]")
    at.set_ylabel("ankle torque [N m]")
    at.set_xlabel("time since heel strike [s]")
    ak.set_title("one walking step (benchmark episode seed 1000, the last step before 15 s)",
                 fontsize=10)
    ak.set_xlim(0, t_end * 1.05)
    for a in (ak, at):
        a.grid(alpha=0.3)
    ak.legend(fontsize=7, loc="best")
    at.legend(fontsize=7, loc="best")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
