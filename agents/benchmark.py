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
import math
import sys
import time
from pathlib import Path
from typing import Any, Optional, Sequence

from bentknee_gym.envs import CONTINUOUS_ID, ENV_IDS, V0_ID
from bentknee_gym.policies import TRUSTED_HELP, PolicyFileError, single_thread

from .controllers.fixed import (
    BEST_FIXED_NAMES,
    FixedActionPolicy,
    KickProfilePolicy,
    RandomPolicy,
    best_fixed_baseline,
    load_best_fixed,
    paper_baseline,
)
from .evaluation import front as energy_front
from .evaluation.conditions import FAMILIES, conditions, headline, nominal
from .evaluation.episodes import (
    DEFAULT_EPISODES,
    DEFAULT_SEED,
    MAX_EPISODES,
    action_trace,
    env_for,
    evaluate,
    make_env,
)
from .learning.policy import load_policy
from .paths import BEST_FIXED_PATH, POLICIES_DIR, RESULTS_DIR, check_out_dir, repo_path
from .reports import markdown_table, write_outputs

FIXED_TYPES = ("FixedActionPolicy", "KickProfilePolicy")
"""The fixed controllers' classes: of BentKneeWalker-v0 and of the continuous env."""


def committed_policies(env_id: str = V0_ID) -> list[str]:
    """agents/policies/*.zip trained on env_id (as their JSON says; no JSON: v0)."""
    from bentknee_gym.policies import metadata_path, read_json_file

    out = []
    for p in sorted(POLICIES_DIR.glob("*.zip")):
        m = metadata_path(p)
        trained = read_json_file(m).get("env_id", V0_ID) if m is not None else V0_ID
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
                        env_id: str = V0_ID, feedback: bool = True, trusted: bool = False
                        ) -> list:
    """The baselines of env_id, then the policies (default: the committed ones of env_id),
    the user's controllers and optionally a random policy. BentKneeWalker-v0: the paper's
    controller, the two best fixed ones (agents/best_fixed.json) and, with `feedback`, the two
    linear-feedback rows (agents.controllers.gait_chain_lqr) and the two-step lookahead
    (agents.controllers.step_lookahead); the continuous env: the paper's controller, the
    best kick profiles at its lock angle (agents.controllers.kick_profile) and, with `feedback`, the linear
    feedback on a within-step profile (agents.controllers.profile_lqr). trusted: the
    policies' files are yours (bentknee_gym.policies.load)."""
    if env_id not in ENV_IDS:
        raise ValueError(f"--env must be one of {', '.join(ENV_IDS)}, got {env_id!r}")
    if env_id == V0_ID:
        ctrls = [paper_baseline()]
        if Path(BEST_FIXED_PATH).is_file():
            ctrls += [best_fixed_baseline(w, env=env_for(nominal())) for w in BEST_FIXED_NAMES]
            if feedback:
                from agents.controllers.gait_chain_lqr import feedback_baseline

                ctrls += [feedback_baseline("common"), feedback_baseline("own")]
                from agents.controllers.step_lookahead import lookahead_baseline

                ctrls.append(lookahead_baseline())  # some 3 minutes of the benchmark's CPU
        else:
            print(f"warning: {BEST_FIXED_PATH} missing; run `python -m agents.controllers.frontier`",
                  file=sys.stderr)
    else:
        from agents.controllers.kick_profile import baselines

        ctrls = baselines(env_for(nominal(), env_id))
        if feedback:
            from agents.controllers.profile_lqr import build

            ctrls.append(build())
    paths = list(policies)
    if not paths and include_committed and not controllers:
        paths = committed_policies(env_id)
    for p in paths:
        ctrls.append(load_policy(p, env_id=env_id, trusted=trusted))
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
                  env_id: str = V0_ID, env_kwargs: Optional[dict] = None,
                  nominal_only: Sequence = (), robustness_only: Sequence = (),
                  verbose: bool = True) -> dict:
    """Every controller on every condition (the same episode seeds for all); env_kwargs
    (e.g. a walker's foot_radius) apply under every condition. The nominal_only controllers
    (the energy trade-off policies) run the nominal episodes only, for the speed-cost plot;
    the robustness_only ones (the chain's slower tops) the nominal and the HEADLINE
    conditions, for the front of speed against robustness."""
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
    front: dict[str, dict] = {}
    for c in robustness_only:
        front[c.name] = {cond.label: evaluate(c, cond, n_episodes, seed, env_id,
                                              env_kwargs=env_kwargs)["summary"]
                         for cond in [nominal(), *headline()]}
        if verbose:
            print(f"  {c.name} (robustness front): "
                  + ", ".join(f"{k} {v['speed_mean']:.3f}/{v['success_rate']:.2f}"
                              for k, v in front[c.name].items())
                  + f" ({time.time() - t0:.0f} s)", file=sys.stderr, flush=True)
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
        "robustness_only_controllers": [controller_meta(c) for c in robustness_only],
        "wall_time_s": round(time.time() - t0, 1),
    }
    try:
        bf = load_best_fixed()
        meta["ceiling"] = {k: bf["ceiling"][k] for k in ("speed", "floquet_max", "stable",
                                                         "controls")}
        meta["own_gait"] = {k: bf["own_gait"][k] for k in ("speed", "floquet_max", "controls")}
        if env_id == CONTINUOUS_ID:
            from agents.controllers.kick_profile import load

            own = load()["own_gait"]
            meta["own_gait_at_alpha"] = {k: own[k] for k in ("speed", "floquet_max",
                                                             "controls")}
    except (FileNotFoundError, KeyError):
        pass
    bench = {"meta": meta, "results": results, "nominal_only": extra, "robustness_only": front}
    bench["verdicts"] = verdicts(bench)
    bench["robustness_front"] = robustness_points(bench)
    if env_id == V0_ID and not env_kwargs:  # the front is of this walker's v0 gaits
        try:
            bench["beyond_front"] = energy_front.checks(bench, load_best_fixed()["front"])
        except (FileNotFoundError, KeyError):
            pass
    return bench


FIXED_NAMES = tuple(BEST_FIXED_NAMES.values())
BASELINE_TYPES = FIXED_TYPES + ("GaitChainFeedback", "ProfileFeedbackPolicy", "StepLookahead")
"""The non-learned controllers: constant actions, kick profiles, agents.controllers.gait_chain_lqr's LQR
along gaits, agents.controllers.profile_lqr's on a within-step profile and
agents.controllers.step_lookahead's lookahead on the step map."""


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


def robustness_points(bench: dict) -> list[dict]:
    """Speed against robustness: each controller's nominal mean speed and its worst success
    rate over the HEADLINE conditions (rows that did not run all three are left out), learned
    or not (BASELINE_TYPES), from a benchmark's results and robustness_only rows; each point
    says whether it is on its class's front (no other point of the class is at least as fast
    and at least as robust, and better in one)."""
    labels = [c.label for c in headline()]
    meta = bench["meta"]
    kinds = {c["name"]: c["type"] for c in meta["controllers"]
             + meta.get("robustness_only_controllers", [])}
    rows = {**bench["results"], **bench.get("robustness_only", {})}
    pts = []
    for name, res in rows.items():
        if kinds.get(name) == "RandomPolicy" or not all(lb in res for lb in labels):
            continue
        succ = {lb: res[lb]["success_rate"] for lb in labels}
        pts.append({"name": name, "learned": kinds.get(name) not in BASELINE_TYPES,
                    "speed": res["nominal"]["speed_mean"],
                    "nominal_success": res["nominal"]["success_rate"],
                    "worst_success": min(succ.values()), "success": succ})
    for p in pts:
        p["on_front"] = not any(
            q is not p and q["learned"] == p["learned"] and q["speed"] >= p["speed"]
            and q["worst_success"] >= p["worst_success"]
            and (q["speed"] > p["speed"] or q["worst_success"] > p["worst_success"])
            for q in pts)
    return pts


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


# Environment arguments that do not shape the walker or its action: training's reward
# weights, disturbances and integrator settings stay out of the benchmark (it sets its own
# disturbances and runs the env's default integrator).
NOT_WALKER = {"forward_reward_weight", "energy_cost_weight", "fall_penalty", "push_rate",
              "push_impulse", "ground_height", "mass_fraction", "length_fraction",
              "reset_noise_scale", "method", "dt", "tol", "max_sim_time"}


def benchmark_run(opts, run_dir: Path, command: str) -> None:
    """train.py's end-of-run benchmark: the run's best model against the baselines of its env,
    on the benchmark's own episodes (opts: train.py's Options), into RUN_DIR/benchmark/."""
    base_kwargs = {k: v for k, v in opts.env_kwargs.items() if k not in NOT_WALKER}
    ctrls = [paper_baseline(env_id=opts.env_id, env_kwargs=base_kwargs)]
    if opts.env_id == V0_ID and not base_kwargs and BEST_FIXED_PATH.is_file():
        # both: from the common start, and on its own gait (the stronger one nominally), and
        # the linear feedback along gaits (both starts); not the two-step lookahead, which
        # would add some 3 minutes to every run (agents/results/benchmark.json has its row)
        from .controllers.gait_chain_lqr import feedback_baseline

        ctrls += [best_fixed_baseline(which) for which in BEST_FIXED_NAMES]
        ctrls += [feedback_baseline("common"), feedback_baseline("own")]
    elif opts.env_id == CONTINUOUS_ID:
        from .controllers.kick_profile import baselines

        # its fixed rows are kick profiles (the paper's controller is the first)
        ctrls = baselines(env_for(nominal(), opts.env_id, base_kwargs))
    # the run this process just trained: its own files
    ctrls.append(load_policy(run_dir / "best_model.zip", name=f"{run_dir.name} (best)",
                             trusted=True))
    print(f"benchmark: {len(ctrls)} controllers, {opts.benchmark_episodes} episodes per "
          f"condition", flush=True)
    bench = run_benchmark(ctrls, n_episodes=opts.benchmark_episodes,
                          seed=opts.benchmark_seed, env_id=opts.env_id, env_kwargs=base_kwargs)
    paths = write_outputs(bench, run_dir / "benchmark", command=command)
    print(markdown_table(bench))
    print("wrote " + ", ".join(str(p) for p in paths.values()), flush=True)
    if (opts.env_id, opts.algo, opts.hyperparams_file, opts.hyperparams) == (V0_ID, "ppo", None,
                                                                              {}):
        spread = recipe_spread()
        if spread is not None:
            print(where_in_spread(bench["results"][ctrls[-1].name], spread), flush=True)


RECIPE_SEEDS = RESULTS_DIR / "main_seeds" / "benchmark.json"
"""The benchmark of the main command's recipe (hyperparams/ppo.yml's BentKneeWalker-v0 entry)
over its committed seeds (agents/policies/main_seeds/)."""


def recipe_spread(path: Path = RECIPE_SEEDS) -> Optional[dict]:
    """Over the recipe's seeds (the learned rows of their benchmark), per condition of the
    nominal and HEADLINE ones: the lowest and highest mean speed and success rate, and how many
    seeds (None without the file)."""
    if not Path(path).is_file():
        return None
    from bentknee_gym.policies import read_json_file

    bench = read_json_file(Path(path))
    learned = {c["name"] for c in bench["meta"]["controllers"] if c["type"] == "SB3Policy"}
    res = {n: r for n, r in bench["results"].items() if n in learned}  # not the baselines
    labels = ["nominal", *(c.label for c in headline())]
    out = {"seeds": len(res)}
    for lb in labels:
        v = [r[lb]["speed_mean"] for r in res.values()]
        s = [r[lb]["success_rate"] for r in res.values()]
        out[lb] = {"speed": (min(v), max(v)), "success": (min(s), max(s))}
    return out


def where_in_spread(result: dict, spread: dict) -> str:
    """Where one run's benchmark row lies in the recipe's spread over seeds: floating-point
    differences between machines make a run one draw from that spread."""
    lines = [f"This run against the recipe's {spread['seeds']} committed seeds on the same "
             f"episodes (agents/results/main_seeds):"]
    for lb, r in spread.items():
        if lb == "seeds":
            continue
        v, s = result[lb]["speed_mean"], result[lb]["success_rate"]
        (vlo, vhi), (slo, shi) = r["speed"], r["success"]
        place = "inside" if vlo <= v <= vhi else ("below" if v < vlo else "above")
        lines.append(f"  {lb}: {v:.3f} m/s, success {s:.2f} (seeds {vlo:.3f}-{vhi:.3f} m/s, "
                     f"success {slo:.2f}-{shi:.2f}: speed {place} the range)")
    return "\n".join(lines)


def _main(argv: Optional[Sequence[str]]) -> int:
    single_thread()
    ap = argparse.ArgumentParser(prog="python -m agents.benchmark",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("--env", default=V0_ID, metavar="V0_ID",
                    help=f"the environment: {' or '.join(ENV_IDS)} (default {V0_ID}); the "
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
    ap.add_argument("--no-robustness-front", action="store_true",
                    help="without the linear feedback's slower tops (v0), which run the nominal "
                         "and the three headline conditions for the speed-robustness front")
    ap.add_argument("--random", action="store_true", help="also a uniform random policy")
    ap.add_argument("--trusted", action="store_true", help=TRUSTED_HELP)
    ap.add_argument("--episodes", type=int, default=DEFAULT_EPISODES)
    ap.add_argument("--seed", type=int, default=DEFAULT_SEED)
    ap.add_argument("--families", default=",".join(FAMILIES),
                    help="comma-separated disturbance families (nominal always runs)")
    ap.add_argument("--out", default=str(RESULTS_DIR))
    ap.add_argument("--no-plot", action="store_true")
    ap.add_argument("--trace", metavar="PATH",
                    help="print the controls PATH's policy uses over one nominal episode, exit")
    args = ap.parse_args(argv)
    if not 1 <= args.episodes <= MAX_EPISODES:
        ap.error(f"--episodes must be an integer in [1, {MAX_EPISODES}], got {args.episodes}")
    if args.env not in ENV_IDS:
        ap.error(f"--env must be one of {', '.join(ENV_IDS)}, got {args.env!r}")
    if not args.trace:
        check_out_dir(args.out)
    if args.trace:
        pol = load_policy(args.trace, env_id=args.env, trusted=args.trusted)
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
                                    env_id=args.env, trusted=args.trusted)
    except PolicyFileError:
        raise  # a file's problem, not the arguments': one line, no usage (run_guarded)
    except ValueError as e:
        ap.error(str(e))
    front = []
    if args.env == V0_ID and not args.no_robustness_front and Path(BEST_FIXED_PATH).is_file():
        from .controllers import gait_chain_lqr, step_lookahead

        front = gait_chain_lqr.front_baselines() + step_lookahead.front_baselines()
    trade = [] if args.no_tradeoff or (args.env != V0_ID and not args.tradeoff) else [
        load_policy(p, env_id=args.env, trusted=args.trusted) for p in (
            args.tradeoff or tradeoff_policies())]
    bench = run_benchmark(ctrls, n_episodes=args.episodes, seed=args.seed, families=fams,
                          env_id=args.env, nominal_only=trade, robustness_only=front)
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
