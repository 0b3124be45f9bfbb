"""The benchmark's reports: benchmark.json, benchmark.md (tables, verdicts, the energy
front's check, the conditions and controllers) and benchmark.png (speed against cost of
transport, success against each disturbance's strength), from a benchmark's result dict
(:func:`agents.benchmark.run_benchmark`)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Optional

import numpy as np

from .controllers.fixed import load_best_fixed
from .evaluation import front as energy_front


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
    out += robustness_markdown(bench.get("robustness_front", []))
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


def robustness_markdown(points: list) -> list[str]:
    if not points:
        return []
    labels = list(points[0]["success"])
    out = ["Speed against robustness (benchmark_robustness.png): nominal speed and the worst "
           f"success rate over {', '.join(labels)}; * on its class's front (learned, or not):",
           "", "| controller | learned | nominal speed [m/s] | "
           + " | ".join(f"success: {lb}" for lb in labels) + " | worst | front |",
           "|---|---|---|" + "---|" * len(labels) + "---|---|"]
    for p in sorted(points, key=lambda p: (-p["worst_success"], -p["speed"])):
        out.append(f"| {p['name']} | {'yes' if p['learned'] else 'no'} | {_fmt(p['speed'])} | "
                   + " | ".join(f"{p['success'][lb]:.2f}" for lb in labels)
                   + f" | {p['worst_success']:.2f} | {'*' if p['on_front'] else ''} |")
    return out + [""]


def plot_robustness(points: list, path: Path) -> None:
    """Nominal speed against the worst headline success rate, learned and non-learned points,
    each class's front drawn as a staircase."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8.5, 5.5), constrained_layout=True)
    for learned, color, marker, what in ((False, "0.35", "s", "not learned"),
                                         (True, "C3", "o", "learned")):
        pts = [p for p in points if p["learned"] == learned]
        if not pts:
            continue
        ax.plot([p["worst_success"] for p in pts], [p["speed"] for p in pts], marker,
                color=color, ms=7, ls="none", label=what)
        front = sorted((p for p in pts if p["on_front"]), key=lambda p: -p["worst_success"])
        if len(front) > 1:
            ax.step([p["worst_success"] for p in front], [p["speed"] for p in front],
                    where="post", color=color, lw=1, alpha=0.7)
        for p in pts:
            ax.annotate(p["name"], (p["worst_success"], p["speed"]), textcoords="offset points",
                        xytext=(5, 3), fontsize=6.5, color=color)
    from agents.evaluation.conditions import TARGET_SPEED, TARGET_SUCCESS

    top = max(TARGET_SPEED + 0.05, max(p["speed"] for p in points) + 0.03)
    ax.fill_between([TARGET_SUCCESS, 1.12], TARGET_SPEED, top, color="C2", alpha=0.12, lw=0)
    ax.annotate(f"target: >= {TARGET_SPEED:g} m/s,\n>= {TARGET_SUCCESS:g} in all three",
                (TARGET_SUCCESS, top), textcoords="offset points", xytext=(-70, -22),
                fontsize=7, color="C2")
    labels = list(points[0]["success"])
    ax.set_xlabel("worst success rate over " + ", ".join(labels))
    ax.set_ylabel("nominal mean speed [m/s] (falls charged)")
    ax.set_xlim(-0.05, 1.12)
    ax.set_title("speed against robustness, the benchmark's episodes")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    fig.savefig(path, dpi=110)
    plt.close(fig)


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
        if bench.get("robustness_front"):
            paths["robustness_png"] = out_dir / "benchmark_robustness.png"
            plot_robustness(bench["robustness_front"], paths["robustness_png"])
    return paths


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)
