"""The benchmark: baselines and learned policies on identical seeded episodes.

``python -m agents.benchmark [--policy PATH ...] [--controller MODULE:FACTORY ...]`` runs the
paper's controller, the best fixed controller twice (agents/best_fixed.json: "from the start",
and "on its own gait", each episode started on that constant action's own gait), each policy
(default: every agents/policies/*.zip) and each user controller (any object with SB3's
``predict()``, made by calling FACTORY from MODULE) on BentKneeWalker-v0, nominal and under
each disturbance at the strengths in FAMILIES, and writes benchmark.json, benchmark.md and
benchmark.png to --out (default agents/results/). A learned controller is judged in each
condition against the strongest fixed row there (the two best fixed ones and the paper's).

Episodes: episode i of every condition is ``env.reset(seed=seed + i)`` for every controller,
so all controllers meet the same reset noise and (as far as the env draws them from its seeded
np_random) the same disturbances; "best fixed, on its own gait" adds its own gait as the point
the noise is added to (``reset(options={"gait": ..., "alpha": ...})``). An episode lasts until
the env truncates it (its max_sim_time, 20 s by default) or the walker falls.

Per controller and condition:
- speed [m/s]: distance the hip advanced / max(simulated time, max_sim_time). A walker that
  finishes walks at distance / time; one that falls is charged the rest of the episode
  standing still. Mean over episodes with a 95% Student-t interval. This is the score.
- success: the fraction of episodes without a fall (95% Wilson interval in the JSON).
- specific cost (the paper's eq. 7): hip input energy (the integral of |dtheta2 T2|) / (m g d).
- cost of transport: positive actuator work, hip and ankle, / (m g d), the quantity the env's
  energy_cost_weight charges. Both are totals over the condition's episodes (sum of energies
  over sum of m g d).
- step length [m] and period [s]: means over every completed step.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np

from bentknee_gym.policies import single_thread  # noqa: F401  (agents.schedule, tests)

from . import front as energy_front
from .baseline import (AGENTS_DIR, BEST_FIXED_NAMES, BEST_FIXED_PATH, ENV_ID, POLICIES_DIR,
                       FixedActionPolicy, KickProfilePolicy, RandomPolicy, best_fixed_baseline,
                       controls_of, load_best_fixed, load_policy, make_env, paper_baseline)

CONT_ID = "BentKneeWalkerContinuous-v0"
ENV_IDS = (ENV_ID, CONT_ID)
FIXED_TYPES = ("FixedActionPolicy", "KickProfilePolicy")
"""The fixed controllers' classes: of BentKneeWalker-v0 and of the continuous env."""

DEFAULT_EPISODES = 30
DEFAULT_SEED = 1000
DEFAULT_OUT = AGENTS_DIR / "results"

# Disturbance families: the env argument that sets the strength, the stated strengths, and the
# arguments held fixed while it varies.
FAMILIES: dict[str, dict[str, Any]] = {
    "push": {"param": "push_impulse", "levels": [0.05, 0.1, 0.2, 0.4, 0.8], "unit": "N s",
             "fixed": {"push_rate": 1.0},
             "what": "horizontal impulses at the hip, uniform in +-strength, 1 per second "
                     "on average (Poisson)"},
    "ground": {"param": "ground_height", "levels": [0.0005, 0.001, 0.002, 0.005, 0.01], "unit": "m",
               "fixed": {},
               "what": "each new contact point at a height uniform in +-strength"},
    "mass": {"param": "mass_fraction", "levels": [0.1, 0.2, 0.3], "unit": "",
             "fixed": {},
             "what": "thigh, shank and hip masses each scaled by U(1 - f, 1 + f) per episode"},
    "length": {"param": "length_fraction", "levels": [0.05, 0.1, 0.2], "unit": "",
               "fixed": {},
               "what": "thigh and shank lengths each scaled by U(1 - f, 1 + f) per episode"},
}


@dataclass(frozen=True)
class Condition:
    family: str
    strength: float = 0.0
    kwargs: dict = field(default_factory=dict, hash=False, compare=False)

    @property
    def label(self) -> str:
        if self.family == "nominal":
            return "nominal"
        unit = FAMILIES[self.family]["unit"]
        return f"{self.family} {self.strength:g}{(' ' + unit) if unit else ''}"


def nominal() -> Condition:
    return Condition("nominal", 0.0, {})


def conditions(families: Optional[Sequence[str]] = None) -> list[Condition]:
    """Nominal first, then each family at each of its strengths."""
    fams = list(FAMILIES) if families is None else [f for f in families if f != "nominal"]
    out = [nominal()]
    for f in fams:
        spec = FAMILIES[f]
        for s in spec["levels"]:
            out.append(Condition(f, float(s), {**spec["fixed"], spec["param"]: float(s)}))
    return out


# ------------------------------------------------------------------------------------------
# Episodes
# ------------------------------------------------------------------------------------------

def _f(info: dict, key: str, default: float = math.nan) -> float:
    v = info.get(key, default)
    try:
        return float(v)
    except (TypeError, ValueError):
        return default


def step_energies(info: dict, mg: float) -> tuple[float, float]:
    """(hip input energy of eq. 6 [J], positive actuator work hip + ankle [J]) of one step."""
    period = _f(info, "period")
    e_in = _f(info, "input_power") * period
    w_pos = _f(info, "hip_work_positive", math.nan) + _f(info, "ankle_work", 0.0)
    return e_in, w_pos


def run_episode(env, policy, seed: int, record: bool = False) -> dict:
    """One episode from env.reset(seed=seed) with policy.predict(deterministic=True)."""
    if hasattr(policy, "reset"):
        policy.reset(seed)
    obs, info = env.reset(seed=int(seed), options=getattr(policy, "reset_options", None))
    u = env.unwrapped
    x0 = _f(info, "x_position", 0.0)
    mg = float(u.episode_params.total_mass * u.episode_params.gravity) \
        if hasattr(u, "episode_params") else 8.0 * 9.81
    t_max = float(getattr(u, "max_sim_time", 20.0))
    steps, lengths, periods = 0, [], []
    e_in = w_pos = ret = 0.0
    trace = []
    terminated = truncated = False
    while not (terminated or truncated):
        action, _ = policy.predict(obs, deterministic=True)
        if record:
            trace.append({"obs": [float(x) for x in obs],
                          "action": [float(x) for x in np.asarray(action).ravel()],
                          "controls": controls_of(env, action)})
        obs, r, terminated, truncated, info = env.step(action)
        ret += float(r)
        steps += 1
        # v0: every env step is a walking step. The continuous env repeats the last step's
        # metrics in every interval and flags the interval with the heel strike.
        new_step = bool(info.get("heel_strike", True))
        L, T = _f(info, "step_length"), _f(info, "period")
        if new_step and not info.get("fall") and math.isfinite(L) and math.isfinite(T) \
                and T > 0:
            lengths.append(L)
            periods.append(T)
        if new_step or info.get("fall"):
            # Works of the step (for a falling v0 step: up to the fall).
            a, b = step_energies(info, mg)
            e_in += a if math.isfinite(a) else 0.0
            w_pos += b if math.isfinite(b) else 0.0
        if record:
            trace[-1].update({k: _f(info, k) for k in ("step_length", "period", "speed",
                                                        "ankle_work", "input_power")})
    x1 = _f(info, "x_position", x0)
    sim_time = _f(info, "sim_time", math.nan)
    dist = x1 - x0
    ep = {"seed": int(seed), "steps": steps, "distance": dist, "sim_time": sim_time,
          "speed": dist / max(sim_time, t_max) if math.isfinite(sim_time) else math.nan,
          "fell": bool(terminated), "fall": info.get("fall") if terminated else None,
          "return": ret, "mg": mg, "input_energy": e_in, "positive_work": w_pos,
          "step_lengths": lengths, "periods": periods}
    if record:
        ep["trace"] = trace
    return ep


# ------------------------------------------------------------------------------------------
# Statistics
# ------------------------------------------------------------------------------------------

def t_interval(x: Sequence[float], level: float = 0.95) -> tuple[float, float, float]:
    """(mean, low, high): the Student-t confidence interval of the mean."""
    from scipy import stats

    a = np.asarray(x, dtype=np.float64)
    a = a[np.isfinite(a)]
    if a.size == 0:
        return math.nan, math.nan, math.nan
    m = float(a.mean())
    if a.size == 1:
        return m, math.nan, math.nan
    half = float(stats.t.ppf(0.5 + level / 2, a.size - 1) * a.std(ddof=1) / math.sqrt(a.size))
    return m, m - half, m + half


def wilson_interval(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    from scipy import stats

    if n == 0:
        return math.nan, math.nan
    z = float(stats.norm.ppf(0.5 + level / 2))
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def summarise(episodes: list[dict]) -> dict:
    n = len(episodes)
    m, lo, hi = t_interval([e["speed"] for e in episodes])
    ok = sum(1 for e in episodes if not e["fell"])
    s_lo, s_hi = wilson_interval(ok, n)
    mgd = sum(e["mg"] * e["distance"] for e in episodes if e["distance"] > 0)
    e_in = sum(e["input_energy"] for e in episodes if e["distance"] > 0)
    w_pos = sum(e["positive_work"] for e in episodes if e["distance"] > 0)
    lengths = [x for e in episodes for x in e["step_lengths"]]
    periods = [x for e in episodes for x in e["periods"]]
    # Speed while walking: distance / time of the episodes that did not fall.
    walk = [e["distance"] / e["sim_time"] for e in episodes if not e["fell"] and e["sim_time"] > 0]
    falls: dict[str, int] = {}
    for e in episodes:
        if e["fell"]:
            falls[str(e["fall"])] = falls.get(str(e["fall"]), 0) + 1
    return {
        "episodes": n, "speed_mean": m, "speed_ci95": [lo, hi],
        "success_rate": ok / n if n else math.nan, "success_ci95": [s_lo, s_hi],
        "specific_cost": e_in / mgd if mgd > 0 else math.nan,
        "cost_of_transport": w_pos / mgd if mgd > 0 else math.nan,
        "step_length": float(np.mean(lengths)) if lengths else math.nan,
        "period": float(np.mean(periods)) if periods else math.nan,
        "walk_speed": float(np.mean(walk)) if walk else math.nan,
        "distance_mean": float(np.mean([e["distance"] for e in episodes])) if n else math.nan,
        "return_mean": float(np.mean([e["return"] for e in episodes])) if n else math.nan,
        "falls": falls,
    }


# ------------------------------------------------------------------------------------------
# Running
# ------------------------------------------------------------------------------------------

_ENVS: dict = {}


def env_for(condition: Condition, env_id: str = ENV_ID, env_kwargs: Optional[dict] = None):
    """One env per (env_id, kwargs) in this process (gaits are found once per walker)."""
    kw = {**(env_kwargs or {}), **condition.kwargs}
    key = (env_id, json.dumps(kw, sort_keys=True))
    if key not in _ENVS:
        _ENVS[key] = make_env(env_id, **kw)
    return _ENVS[key]


def evaluate(policy, condition: Condition, n_episodes: int = DEFAULT_EPISODES,
             seed: int = DEFAULT_SEED, env_id: str = ENV_ID, env=None,
             env_kwargs: Optional[dict] = None, keep_episodes: bool = False) -> dict:
    """Run episodes seed, seed + 1, ... of one condition; returns summary (and episodes)."""
    if env is None or condition.kwargs:
        env = env_for(condition, env_id, env_kwargs)
    eps = [run_episode(env, policy, seed + i) for i in range(n_episodes)]
    out = {"summary": summarise(eps)}
    if keep_episodes:
        out["episodes"] = [{k: v for k, v in e.items() if k not in ("step_lengths", "periods")}
                           for e in eps]
    return out


def committed_policies(env_id: str = ENV_ID) -> list[str]:
    """agents/policies/*.zip trained on env_id (as their JSON says; no JSON: v0)."""
    from bentknee_gym.policies import metadata_path, read_json_file

    out = []
    for p in sorted(POLICIES_DIR.glob("*.zip")):
        m = metadata_path(p)
        trained = read_json_file(m).get("env_id", ENV_ID) if m is not None else ENV_ID
        if trained == env_id:
            out.append(str(p))
    return out


def tradeoff_policies() -> list[str]:
    """agents/policies/tradeoff/*.zip in the order of the energy_cost_weight they were
    trained with (their JSON's), for the trade-off table and plot."""
    from bentknee_gym.policies import metadata_path, read_json_file

    def weight(p: Path) -> float:
        m = metadata_path(p)
        return float(read_json_file(m).get("energy_cost_weight", math.inf)) if m else math.inf

    return [str(p) for p in sorted((POLICIES_DIR / "tradeoff").glob("*.zip"),
                                   key=lambda p: (weight(p), p.name))]


def default_controllers(policies: Sequence[str] = (), include_committed: bool = True,
                        random: bool = False, controllers: Sequence[str] = (),
                        env_id: str = ENV_ID, feedback: bool = True) -> list:
    """The baselines of env_id, then the policies (default: the committed ones of env_id),
    the user's controllers and optionally a random policy. BentKneeWalker-v0: the paper's
    controller, the two best fixed ones (agents/best_fixed.json) and, with `feedback`, the two
    linear-feedback rows (agents.feedback); the continuous env: the paper's controller, the
    best kick profiles at its lock angle (agents.kick_profile) and, with `feedback`, the linear
    feedback on a within-step profile (agents.profile_feedback)."""
    if env_id not in ENV_IDS:
        raise ValueError(f"--env must be one of {', '.join(ENV_IDS)}, got {env_id!r}")
    if env_id == ENV_ID:
        ctrls = [paper_baseline()]
        if Path(BEST_FIXED_PATH).is_file():
            ctrls += [best_fixed_baseline(w, env=env_for(nominal())) for w in BEST_FIXED_NAMES]
            if feedback:
                from .feedback import feedback_baseline

                ctrls += [feedback_baseline("common"), feedback_baseline("own")]
        else:
            print(f"warning: {BEST_FIXED_PATH} missing; run `python -m agents.frontier`",
                  file=sys.stderr)
    else:
        from .kick_profile import baselines

        ctrls = baselines(env_for(nominal(), env_id))
        if feedback:
            from .profile_feedback import build

            ctrls.append(build())
    paths = list(policies)
    if not paths and include_committed and not controllers:
        paths = committed_policies(env_id)
    for p in paths:
        ctrls.append(load_policy(p, env_id=env_id))
    for spec in controllers:
        ctrls.append(load_controller(spec))
    if random:
        env = make_env(env_id)
        ctrls.append(RandomPolicy(env.action_space.shape[0], seed=0))
        env.close()
    # Unique names (two files with the same stem).
    names: dict[str, int] = {}
    for c in ctrls:
        if c.name in names:
            names[c.name] += 1
            c.name = f"{c.name} ({names[c.name]})"
        else:
            names[c.name] = 1
    return ctrls


def load_controller(spec: str):
    """A user's controller from "module:factory" (module importable, factory a callable
    returning an object with SB3's predict(); its name is its .name, else spec)."""
    import importlib

    mod, sep, attr = spec.partition(":")
    if not sep or not mod or not attr:
        raise ValueError(f"--controller must be MODULE:FACTORY (e.g. mypkg.ctrl:make), got "
                         f"{spec!r}")
    try:
        factory = importlib.import_module(mod)
        for part in attr.split("."):
            factory = getattr(factory, part)
    except (ImportError, AttributeError) as e:
        raise ValueError(f"--controller {spec}: {e}") from None
    obj = factory() if callable(factory) and not hasattr(factory, "predict") else factory
    if not callable(getattr(obj, "predict", None)):
        raise ValueError(f"--controller {spec}: {type(obj).__name__} has no predict() method")
    if not isinstance(getattr(obj, "name", None), str):
        try:
            obj.name = spec
        except AttributeError:
            raise ValueError(f"--controller {spec}: cannot set its name; give it a str .name") \
                from None
    return obj


def run_benchmark(controllers: list, *, n_episodes: int = DEFAULT_EPISODES,
                  seed: int = DEFAULT_SEED, families: Optional[Sequence[str]] = None,
                  env_id: str = ENV_ID, env_kwargs: Optional[dict] = None,
                  nominal_only: Sequence = (), verbose: bool = True) -> dict:
    """Every controller on every condition (the same episode seeds for all); env_kwargs
    (e.g. a walker's foot_radius) apply under every condition. The nominal_only controllers
    (the energy trade-off policies) run the nominal episodes only, for the speed-cost plot."""
    conds = conditions(families)
    t0 = time.time()
    results: dict[str, dict] = {}
    for c in controllers:
        results[c.name] = {}
        for cond in conds:
            results[c.name][cond.label] = evaluate(c, cond, n_episodes, seed, env_id,
                                                  env_kwargs=env_kwargs)["summary"]
        if verbose:
            nom = results[c.name]["nominal"]
            print(f"  {c.name}: nominal {nom['speed_mean']:.4f} m/s, success "
                  f"{nom['success_rate']:.2f} ({time.time() - t0:.0f} s)", file=sys.stderr,
                  flush=True)
    extra: dict[str, dict] = {}
    for c in nominal_only:
        extra[c.name] = {"nominal": evaluate(c, nominal(), n_episodes, seed, env_id,
                                             env_kwargs=env_kwargs)["summary"]}
        if verbose:
            nom = extra[c.name]["nominal"]
            print(f"  {c.name} (nominal only): {nom['speed_mean']:.4f} m/s, success "
                  f"{nom['success_rate']:.2f}, cost of transport "
                  f"{nom['cost_of_transport']:.3f} ({time.time() - t0:.0f} s)", file=sys.stderr,
                  flush=True)
    import bentknee_gym

    meta = {
        "env_id": env_id, "env_kwargs": dict(env_kwargs or {}), "episodes": n_episodes,
        "seed": seed,
        "episode_seeds": f"{seed} .. {seed + n_episodes - 1} (env.reset(seed=...))",
        "package_version": bentknee_gym.__version__,
        "conditions": [{"label": c.label, "family": c.family, "strength": c.strength,
                        "env_kwargs": c.kwargs} for c in conds],
        "families": {k: {kk: vv for kk, vv in v.items()} for k, v in FAMILIES.items()
                     if families is None or k in families},
        "controllers": [controller_meta(c) for c in controllers],
        "nominal_only_controllers": [controller_meta(c) for c in nominal_only],
        "wall_time_s": round(time.time() - t0, 1),
    }
    try:
        bf = load_best_fixed()
        meta["ceiling"] = {k: bf["ceiling"][k] for k in ("speed", "floquet_max", "stable",
                                                         "controls")}
        meta["own_gait"] = {k: bf["own_gait"][k] for k in ("speed", "floquet_max", "controls")}
        if env_id == CONT_ID:
            from .kick_profile import load

            own = load()["own_gait"]
            meta["own_gait_at_alpha"] = {k: own[k] for k in ("speed", "floquet_max",
                                                             "controls")}
    except (FileNotFoundError, KeyError):
        pass
    bench = {"meta": meta, "results": results, "nominal_only": extra}
    bench["verdicts"] = verdicts(bench)
    if env_id == ENV_ID and not env_kwargs:  # the front is of this walker's v0 gaits
        try:
            bench["beyond_front"] = energy_front.checks(bench, load_best_fixed()["front"])
        except (FileNotFoundError, KeyError):
            pass
    return bench


FIXED_NAMES = tuple(BEST_FIXED_NAMES.values())
BASELINE_TYPES = FIXED_TYPES + ("GaitChainFeedback", "ProfileFeedbackPolicy")
"""The non-learned controllers: constant actions, kick profiles, agents.feedback's LQR
along gaits and agents.profile_feedback's on a within-step profile."""


def verdicts(bench: dict) -> list[dict]:
    """Each learned controller in each condition against the strongest (by mean speed)
    non-learned row there (BASELINE_TYPES: the two best fixed ones, the paper's, which is the
    strongest under some body changes, and the two linear-feedback rows). "beats" when its 95%
    interval lies above that row's, "loses" when below, else "overlaps". Every other
    controller but the random one counts as learned."""
    res = bench["results"]
    kinds = {c["name"]: c["type"] for c in bench["meta"]["controllers"]}
    fixed = [n for n in res if kinds.get(n) in BASELINE_TYPES]
    learned = [n for n in res if kinds.get(n) not in (*BASELINE_TYPES, "RandomPolicy")]
    out = []
    if not fixed:
        return out
    for label in [c["label"] for c in bench["meta"]["conditions"]]:
        ref = max(fixed, key=lambda n: res[n][label]["speed_mean"])
        r = res[ref][label]
        for n in learned:
            s = res[n][label]
            lo, hi = s["speed_ci95"]
            rlo, rhi = r["speed_ci95"]
            v = "overlaps"
            if math.isfinite(lo) and math.isfinite(rhi) and lo > rhi:
                v = "beats"
            elif math.isfinite(hi) and math.isfinite(rlo) and hi < rlo:
                v = "loses"
            elif not math.isfinite(lo) and s["speed_mean"] != r["speed_mean"]:
                v = "beats" if s["speed_mean"] > r["speed_mean"] else "loses"
            out.append({"condition": label, "controller": n, "stronger_fixed": ref,
                        "fixed_speed": r["speed_mean"], "speed": s["speed_mean"],
                        "difference": s["speed_mean"] - r["speed_mean"], "verdict": v})
    return out


def repo_path(path) -> str:
    """`path` relative to the repository when it lies inside it: a results file names the
    committed policies, never the folder of the clone that measured them."""
    p = Path(path).resolve()
    try:
        return p.relative_to(AGENTS_DIR.parent).as_posix()
    except ValueError:
        return str(path)


def controller_meta(c) -> dict:
    d: dict[str, Any] = {"name": c.name, "type": type(c).__name__}
    if isinstance(c, FixedActionPolicy):
        d["action"] = [float(x) for x in c.action]
        d["controls"] = c.controls
    if isinstance(c, KickProfilePolicy):
        d["controls"] = c.controls
    if getattr(c, "reset_options", None):
        d["reset_options"] = c.reset_options
    if getattr(c, "path", None):
        d["path"] = repo_path(c.path)
    meta = getattr(c, "meta", None)
    if meta:
        d["trained"] = {k: meta[k] for k in ("command", "seed", "algo", "env_id", "env_kwargs",
                                             "timesteps", "energy_cost_weight")
                        if k in meta}
    return d


# ------------------------------------------------------------------------------------------
# Reporting
# ------------------------------------------------------------------------------------------

def _fmt(x: float, nd: int = 3) -> str:
    return "-" if x is None or not math.isfinite(x) else f"{x:.{nd}f}"


def table_rows(bench: dict) -> list[list[str]]:
    rows = []
    labels = [c["label"] for c in bench["meta"]["conditions"]]
    for label in labels:
        for name, res in bench["results"].items():
            s = res[label]
            lo, hi = s["speed_ci95"]
            ci = f"[{_fmt(lo)}, {_fmt(hi)}]" if math.isfinite(lo) else ""
            rows.append([label, name, f"{_fmt(s['speed_mean'])} {ci}",
                         f"{s['success_rate']:.2f}", _fmt(s["specific_cost"]),
                         _fmt(s["cost_of_transport"]), _fmt(s["step_length"]),
                         _fmt(s["period"])])
    return rows


HEADER = ["condition", "controller", "speed [m/s] (95% CI)", "success", "specific cost",
          "cost of transport", "step [m]", "period [s]"]


def markdown_table(bench: dict) -> str:
    rows = table_rows(bench)
    lines = ["| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    prev = None
    for r in rows:
        lab = r[0] if r[0] != prev else ""
        prev = r[0]
        lines.append("| " + " | ".join([lab] + r[1:]) + " |")
    return "\n".join(lines)


def markdown_report(bench: dict, command: str = "") -> str:
    m = bench["meta"]
    out = ["# Benchmark", ""]
    if command:
        out += [f"Command: `{command}`", ""]
    out += [f"{m['env_id']}, {m['episodes']} episodes per condition, episode seeds "
            f"{m['episode_seeds']}; bentknee-gym {m['package_version']}.", "",
            "Speed: distance / max(time, max_sim_time) (a fall is charged the rest of the "
            "episode), mean and 95% t-interval. Success: episodes without a fall. Specific cost:"
            " hip input energy (paper eq. 6-7) / (m g d). Cost of transport: positive hip and "
            "ankle work / (m g d).", "", markdown_table(bench), ""]
    if bench.get("verdicts"):
        out += ["Learned controllers against the strongest fixed row (paper, best fixed from "
                "the start, best fixed on its own gait) in each condition (beats / loses: the "
                "95% intervals do not overlap):", "",
                "| condition | controller | strongest fixed | its speed | speed | difference | "
                "verdict |", "|---|---|---|---|---|---|---|"]
        for v in bench["verdicts"]:
            out.append(f"| {v['condition']} | {v['controller']} | {v['stronger_fixed']} | "
                       f"{_fmt(v['fixed_speed'])} | {_fmt(v['speed'])} | "
                       f"{v['difference']:+.3f} | {v['verdict']} |")
        out += [""]
    ceiling = bench["meta"].get("ceiling")
    if ceiling:
        out += [f"Fastest constant-action gait (agents/best_fixed.json `ceiling`, stable or "
                f"not): {ceiling['speed']:.3f} m/s, largest Floquet multiplier "
                f"{ceiling['floquet_max']:.2f}; the fastest stable one (`own_gait`): "
                f"{bench['meta']['own_gait']['speed']:.3f} m/s.", ""]
    own_a = bench["meta"].get("own_gait_at_alpha")
    if own_a:
        out += [f"The fastest stable gait of a constant k and kick with the lock angle at "
                f"{own_a['controls']['alpha_lock']:g} deg (agents/best_fixed_continuous.json "
                f"`own_gait`): {own_a['speed']:.3f} m/s, largest Floquet multiplier "
                f"{own_a['floquet_max']:.3f}.", ""]
    if bench.get("nominal_only"):
        out += ["Energy trade-off (nominal episodes only; policies trained with other "
                "energy_cost_weight values):", "",
                "| controller | energy_cost_weight | speed [m/s] (95% CI) | success | "
                "cost of transport | specific cost | step [m] | period [s] |",
                "|---|---|---|---|---|---|---|---|"]
        ecw = {c["name"]: c.get("trained", {}).get("energy_cost_weight", "")
               for c in m.get("nominal_only_controllers", [])}
        for name, res in bench["nominal_only"].items():
            s = res["nominal"]
            lo, hi = s["speed_ci95"]
            out.append(f"| {name} | {ecw.get(name, '')} | {_fmt(s['speed_mean'])} "
                       f"[{_fmt(lo)}, {_fmt(hi)}] | {s['success_rate']:.2f} | "
                       f"{_fmt(s['cost_of_transport'])} | {_fmt(s['specific_cost'])} | "
                       f"{_fmt(s['step_length'])} | {_fmt(s['period'])} |")
        out += [""]
    out += energy_front.markdown(bench.get("beyond_front", []))
    out += ["Conditions:", ""]
    for k, v in m["families"].items():
        unit = f" {v['unit']}" if v["unit"] else ""
        out.append(f"- {k}: `{v['param']}` = {', '.join(f'{x:g}' for x in v['levels'])}{unit}"
                   f" ({v['what']}; also {v['fixed']})" if v["fixed"] else
                   f"- {k}: `{v['param']}` = {', '.join(f'{x:g}' for x in v['levels'])}{unit}"
                   f" ({v['what']})")
    out += ["", "Controllers:", ""]
    for c in m["controllers"]:
        line = f"- {c['name']}"
        if "controls" in c and c["controls"]:
            line += ": " + ", ".join(f"{k} = {v:.4g}" for k, v in c["controls"].items())
        if "trained" in c and "command" in c["trained"]:
            cmd = c["trained"]["command"]
            cmd = " && ".join(cmd) if isinstance(cmd, list) else cmd
            line += f": trained with `{cmd}` (seed {c['trained'].get('seed')})"
        out.append(line)
    for c in m.get("nominal_only_controllers", []):
        if "trained" in c and "command" in c["trained"]:
            cmd = c["trained"]["command"]
            cmd = " && ".join(cmd) if isinstance(cmd, list) else cmd
            out.append(f"- {c['name']} (trade-off): trained with `{cmd}`")
    return "\n".join(out) + "\n"


def plot(bench: dict, path: Path, front: Optional[list] = None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    m = bench["meta"]
    fams = list(m["families"])
    fig = plt.figure(figsize=(13, 5.2), constrained_layout=True)
    gs = fig.add_gridspec(2, 1 + max(1, (len(fams) + 1) // 2), width_ratios=[2.2] + [1] * max(1, (len(fams) + 1) // 2))
    ax = fig.add_subplot(gs[:, 0])
    names = list(bench["results"])
    colors = {n: plt.cm.tab10(i % 10) for i, n in enumerate(names)}
    if front:
        fx = [p["cost_of_transport"] for p in front]
        fy = [p["speed"] for p in front]
        ax.step(fx, fy, where="post", color="0.5", lw=1.2, label="front of stable constant-action gaits")
        ax.plot(fx, fy, ".", color="0.5", ms=4)
    for n in names:
        s = bench["results"][n]["nominal"]
        if not math.isfinite(s["cost_of_transport"]):
            continue
        lo, hi = s["speed_ci95"]
        yerr = None if not math.isfinite(lo) else [[s["speed_mean"] - lo], [hi - s["speed_mean"]]]
        ax.errorbar([s["cost_of_transport"]], [s["speed_mean"]], yerr=yerr, fmt="o", ms=8,
                    color=colors[n], label=f"{n} (success {s['success_rate']:.2f})")
    for i, (n, res) in enumerate(bench.get("nominal_only", {}).items()):
        s = res["nominal"]
        if not math.isfinite(s["cost_of_transport"]):
            continue
        ax.plot([s["cost_of_transport"]], [s["speed_mean"]], "s", ms=7, mfc="none",
                color=plt.cm.Dark2(i % 8), mew=1.6,
                label=f"{n} (success {s['success_rate']:.2f})")
        ax.annotate(n.replace("ppo_", ""), (s["cost_of_transport"], s["speed_mean"]),
                    textcoords="offset points", xytext=(6, -10), fontsize=7,
                    color=plt.cm.Dark2(i % 8))
    ceiling = m.get("ceiling")
    if ceiling:
        ax.axhline(ceiling["speed"], color="k", ls="--", lw=1,
                   label=f"fastest constant-action gait ({ceiling['speed']:.2f} m/s, "
                         f"unstable)" if not ceiling.get("stable") else
                   f"fastest constant-action gait ({ceiling['speed']:.2f} m/s)")
    ax.set_xlabel("cost of transport (positive hip + ankle work / m g d)")
    ax.set_ylabel("mean speed [m/s] (falls charged)")
    ax.set_title("nominal episodes: speed against cost")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    for i, f in enumerate(fams):
        a = fig.add_subplot(gs[i % 2, 1 + i // 2])
        spec = m["families"][f]
        xs = [0.0] + list(spec["levels"])
        for n in names:
            ys = [bench["results"][n]["nominal"]["success_rate"]]
            for s in spec["levels"]:
                lab = next(c["label"] for c in m["conditions"]
                           if c["family"] == f and c["strength"] == s)
                ys.append(bench["results"][n][lab]["success_rate"])
            a.plot(xs, ys, "o-", color=colors[n], ms=4, label=n)
        a.set_ylim(-0.05, 1.05)
        a.set_xlabel(f"{spec['param']}" + (f" [{spec['unit']}]" if spec["unit"] else ""))
        a.set_ylabel("success rate")
        a.set_title(f, fontsize=10)
        a.grid(alpha=0.3)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_outputs(bench: dict, out_dir: Path, command: str = "", make_plot: bool = True
                  ) -> dict[str, Path]:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {"json": out_dir / "benchmark.json", "md": out_dir / "benchmark.md"}
    bench = dict(bench)
    bench["meta"] = {**bench["meta"], "command": command}
    with open(paths["json"], "w") as f:
        json.dump(bench, f, indent=1, default=_json_default)
        f.write("\n")
    with open(paths["md"], "w") as f:
        f.write(markdown_report(bench, command))
    if make_plot:
        front = None
        try:
            front = load_best_fixed().get("front")
        except FileNotFoundError:
            pass
        paths["png"] = out_dir / "benchmark.png"
        plot(bench, paths["png"], front)
    return paths


def check_out_dir(out: str) -> None:
    """Refuse an --out that cannot be written before the benchmark runs (minutes)."""
    p = Path(out).resolve()
    while not p.exists():
        p = p.parent
    if not p.is_dir() or not os.access(p, os.W_OK):
        raise ValueError(f"--out {out}: {p} is not a writable folder")


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)


def action_trace(policy, seed: int = DEFAULT_SEED, condition: Optional[Condition] = None,
                 env_id: str = ENV_ID) -> dict:
    """One episode with every step's observation, action and the controls they mean."""
    env = env_for(condition or nominal(), env_id)
    return run_episode(env, policy, seed, record=True)


def _main(argv: Optional[Sequence[str]]) -> int:
    single_thread()
    ap = argparse.ArgumentParser(prog="python -m agents.benchmark",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("--env", default=ENV_ID, metavar="ENV_ID",
                    help=f"the environment: {' or '.join(ENV_IDS)} (default {ENV_ID}); the "
                         f"continuous env's baselines are its kick profiles")
    ap.add_argument("--policy", action="append", default=[], metavar="PATH",
                    help="an SB3 zip (or a train.py run folder); repeatable. Default: every "
                         "agents/policies/*.zip trained on --env")
    ap.add_argument("--controller", action="append", default=[], metavar="MODULE:FACTORY",
                    help="your controller: FACTORY() from the importable MODULE returns an "
                         "object with SB3's predict(); repeatable (docs/benchmark.md)")
    ap.add_argument("--no-committed", action="store_true",
                    help="without --policy: only the baselines")
    ap.add_argument("--tradeoff", action="append", default=[], metavar="PATH",
                    help="a policy run on the nominal episodes only, for the speed-cost plot; "
                         "repeatable. Default: agents/policies/tradeoff/*.zip")
    ap.add_argument("--no-tradeoff", action="store_true", help="no trade-off policies")
    ap.add_argument("--random", action="store_true", help="also a uniform random policy")
    ap.add_argument("--episodes", type=int, default=DEFAULT_EPISODES)
    ap.add_argument("--seed", type=int, default=DEFAULT_SEED)
    ap.add_argument("--families", default=",".join(FAMILIES),
                    help="comma-separated disturbance families (nominal always runs)")
    ap.add_argument("--out", default=str(DEFAULT_OUT))
    ap.add_argument("--no-plot", action="store_true")
    ap.add_argument("--trace", metavar="PATH",
                    help="print the controls PATH's policy uses over one nominal episode, exit")
    args = ap.parse_args(argv)
    if args.episodes < 1:
        ap.error(f"--episodes must be an integer >= 1, got {args.episodes}")
    if args.env not in ENV_IDS:
        ap.error(f"--env must be one of {', '.join(ENV_IDS)}, got {args.env!r}")
    if not args.trace:
        check_out_dir(args.out)
    if args.trace:
        pol = load_policy(args.trace, env_id=args.env)
        tr = action_trace(pol, seed=args.seed, env_id=args.env)
        for i, s in enumerate(tr["trace"]):
            c = ", ".join(f"{k} {v:7.3f}" for k, v in s["controls"].items())
            print(f"step {i:3d}: {c} | step {s['step_length']:.3f} m, period "
                  f"{s['period']:.3f} s, speed {s['speed']:.3f} m/s")
        print(f"distance {tr['distance']:.3f} m in {tr['sim_time']:.2f} s, fall: {tr['fall']}")
        return 0
    fams = [f for f in args.families.split(",") if f and f != "nominal"]
    for f in fams:
        if f not in FAMILIES:
            ap.error(f"unknown family {f!r}; choose from {', '.join(FAMILIES)}")
    try:
        ctrls = default_controllers(args.policy, include_committed=not args.no_committed,
                                    random=args.random, controllers=args.controller,
                                    env_id=args.env)
    except ValueError as e:
        ap.error(str(e))
    trade = [] if args.no_tradeoff or (args.env != ENV_ID and not args.tradeoff) else [
        load_policy(p, env_id=args.env) for p in (
            args.tradeoff or tradeoff_policies())]
    bench = run_benchmark(ctrls, n_episodes=args.episodes, seed=args.seed, families=fams,
                          env_id=args.env, nominal_only=trade)
    command = "python -m agents.benchmark" + ("" if argv is None and len(sys.argv) <= 1 else
                                              " " + " ".join(argv if argv is not None
                                                             else sys.argv[1:]))
    paths = write_outputs(bench, Path(args.out), command, make_plot=not args.no_plot)
    print(markdown_table(bench))
    print("wrote " + ", ".join(str(p) for p in paths.values()))
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    from bentknee_gym.cli import run_guarded

    return run_guarded("python -m agents.benchmark", _main, argv)


if __name__ == "__main__":
    sys.exit(main())
