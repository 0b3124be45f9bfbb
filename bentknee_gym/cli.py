"""The ``bentknee`` command (also ``python -m bentknee_gym``).

    bentknee gait --alpha 10 --k 8 --foot-radius 0 [--json]
    bentknee gait --k 8 --alpha 10 --kick-torque 10 --kick-onset 0.15 --kick-duration 0.4
    bentknee simulate --steps 20 [--json] [walker options]
    bentknee figures --out figures/ [--backend process|ray] [--quick]
    bentknee video --out walk.gif [--policy PATH]

Every WalkerParams field is an option of ``gait`` and ``simulate`` (``--alpha`` and ``--slope``
in degrees). A bad value exits with status 2 and the validation message, no traceback.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import re
import sys
from pathlib import Path
from typing import Callable, Optional, Sequence

from ._extras import MissingExtra
from .params import CONTACT_MODES, FOOT_GEOMETRIES, FOOT_IMPACTS, WalkerParams
from .runio import TRUSTED_HELP, disk_full
from .solver import GAIT, SIMULATION

MAX_STEPS = 100_000
"""The most walking steps `bentknee simulate` takes (some minutes; its table is one line a step)."""
MAX_WORKERS = 256

_HELP = {
    "thigh_length": "thigh length l_t [m]",
    "shank_length": "shank length l_s [m]",
    "thigh_mass": "thigh mass [kg]",
    "shank_mass": "shank mass [kg]",
    "thigh_com": "thigh centre of mass from the hip [m]",
    "shank_com": "shank centre of mass from the knee [m]",
    "thigh_inertia": "thigh inertia about its centre of mass [kg m^2]",
    "shank_inertia": "shank inertia about its centre of mass [kg m^2]",
    "hip_mass": "point mass at the hip [kg]",
    "gravity": "gravity [m/s^2]",
    "slope": "ground slope, downhill positive [deg]",
    "k": "hip feedback gain of T2 = -k theta3 [N m/rad]",
    "gamma3": "swing-knee damper [N m s/rad]",
    "alpha": "bend angle of the support knee [deg]",
    "foot_radius": "radius of the circular feet [m] (0: point feet)",
    "foot_geometry": "where the foot arc sits on the shank (see docs/feet.md)",
    "foot_impact": "where the heel-strike impulse acts: the arc's contact point or the tip",
    "contact": "ideal: the foot never lifts off or slips; unilateral: lift-off and slip are "
               "falls (docs/contact.md)",
    "friction": "foot-ground friction coefficient, with --contact unilateral",
    "hip_min_height": "fall when the hip is below this fraction of the leg length",
    "step_timeout": "fall when no heel strike comes within this time [s]",
    "backward_limit": "fall when the hip moves back by this fraction of the leg length",
}


_CHOICES = {"foot_geometry": FOOT_GEOMETRIES, "foot_impact": FOOT_IMPACTS,
            "contact": CONTACT_MODES}


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # argparse takes "-1e-3" for an option (its pattern knows only -1 and -1.5); no option
        # here looks like a number, so every negative number is a value.
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message):  # argparse's own errors: usage, then exit 2 (no traceback)
        self.print_usage(sys.stderr)
        self.exit(2, f"bentknee: error: {message}\n")


_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|nan)$", re.IGNORECASE)


def _add_walker_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("walker (defaults: the paper's Table 1, k = 8, alpha = 10 deg)")
    defaults = WalkerParams()
    for f in dataclasses.fields(WalkerParams):
        opt = "--" + f.name.replace("_", "-")
        if f.name == "knees":
            g.add_argument(opt, choices=("free", "locked"), default=defaults.knees,
                           help="free: the paper's walker; locked: rigid legs (compass gait)")
        elif f.name in _CHOICES:
            g.add_argument(opt, choices=_CHOICES[f.name], default=getattr(defaults, f.name),
                           help=f"{_HELP[f.name]} (default {getattr(defaults, f.name)})")
        elif f.name == "hip_torque_after_lock":
            g.add_argument(opt, action="store_true",
                           help="keep the hip torque on after the swing knee locks")
        else:
            g.add_argument(opt, type=float, default=getattr(defaults, f.name),
                           metavar="X", help=f"{_HELP[f.name]} (default {getattr(defaults, f.name):g})")


def _params(ns: argparse.Namespace) -> WalkerParams:
    from .simulator import check_integrator
    check_integrator(ns.method, ns.dt, ns.tol)  # before any work
    return WalkerParams(**{f.name: getattr(ns, f.name) for f in dataclasses.fields(WalkerParams)})


def _integrator_options(p: argparse.ArgumentParser, preset) -> None:
    """--method, --dt, --tol with a solver.SolverSettings preset's values as defaults."""
    p.add_argument("--method", choices=("rk4", "dopri5"), default=preset.method,
                   help=f"integrator (default {preset.method}): rk4 at --dt, or adaptive "
                        f"dopri5 at --tol")
    p.add_argument("--dt", type=float, default=preset.dt,
                   help=f"RK4 step [s] (default {preset.dt:g})")
    p.add_argument("--tol", type=float, default=preset.tol,
                   help=f"dopri5 tolerance (default {preset.tol:g})")


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def _kick(ns: argparse.Namespace):
    """The ankle-torque pulse of the kick flags (the same every step)."""
    from .simulator import AnkleTorque
    for flag, v in (("--kick-torque", ns.kick_torque), ("--kick-onset", ns.kick_onset),
                    ("--kick-duration", ns.kick_duration)):
        if not math.isfinite(v):
            raise ValueError(f"{flag} must be a finite number, got {v!r}")
    for flag, v in (("--kick-onset", ns.kick_onset), ("--kick-duration", ns.kick_duration)):
        if v < 0.0:
            raise ValueError(f"{flag} must be >= 0 s, got {v:g}")
    return AnkleTorque.pulse(ns.kick_torque, ns.kick_onset, ns.kick_duration)


def _guess(text: Optional[str]):
    if text is None:
        return None
    try:
        v = [float(x) for x in text.split(",")]
    except ValueError:
        v = []
    if len(v) != 6 or not all(math.isfinite(x) for x in v):
        raise ValueError(f"--guess must be 6 comma-separated finite numbers (theta1, theta2, "
                         f"theta3 [rad], their rates [rad/s]), got {text!r}")
    return v


def cmd_gait(ns: argparse.Namespace) -> int:
    from .gait import find_gait
    params = _params(ns)
    g = find_gait(params, _guess(ns.guess), method=ns.method, dt=ns.dt, tol=ns.tol,
                  ankle=_kick(ns), select=ns.select)
    d = g.as_dict()
    if ns.json:
        print(json.dumps(d))
        return 0
    if not g.found:
        print(f"no gait found: {g.message}")
        return 0
    print(f"period-1 gait ({'stable' if g.stable else 'unstable'}"
          f"{', flip-unstable' if g.flip_unstable else ''}"
          f"{', reached by continuation' if g.continued else ''})")
    rows = [("step length [m]", d["step_length"]), ("period [s]", d["period"]),
            ("speed [m/s]", d["speed"]), ("input power P, eq. 6 [W]", d["input_power"]),
            ("mechanical hip power [W]", d["mechanical_power"]),
            ("specific cost E, eq. 7", d["specific_cost"]),
            ("ankle work per step [J]", d["ankle_work"]),
            ("cost of transport", d["cost_of_transport"]),
            ("min foot clearance [m]", d["min_clearance"]), ("knee lock after [s]", d["t_lock"]),
            ("min normal force [N]", d["min_normal_force"]),
            ("friction needed in the step", d["max_friction_ratio"]),
            ("friction needed at heel strike", d["strike_friction_ratio"]),
            ("largest |Floquet multiplier|", d["floquet_max"])]
    for name, v in rows:
        print(f"  {name:30s} {_fmt(v)}")
    print("  Floquet multipliers           "
          + ", ".join(f"{complex(re, im):.4f}" for re, im in d["floquet"]))
    if g.period2 is not None:
        p2 = d["period2"]
        print(f"period-2 gait ({'stable' if p2['stable'] else 'unstable'}): step lengths "
              f"{p2['step_lengths'][0]:.4f}, {p2['step_lengths'][1]:.4f} m, periods "
              f"{p2['periods'][0]:.4f}, {p2['periods'][1]:.4f} s, speed {p2['speed']:.4f} m/s, "
              f"largest |multiplier| {p2['floquet_max']:.4f}")
    others = [e for e in d["gaits"] if not e["primary"]]
    if others:
        print(f"other period-1 gaits found ({len(others)}):")
        for e in others:
            print(f"  {'stable' if e['stable'] else 'unstable'}: step length "
                  f"{_fmt(e['step_length'])} m, period {_fmt(e['period'])} s, speed "
                  f"{_fmt(e['speed'])} m/s, largest |multiplier| {_fmt(e['floquet_max'])}")
    return 0


def cmd_simulate(ns: argparse.Namespace) -> int:
    from .gait import simulate
    if not 1 <= ns.steps <= MAX_STEPS:
        raise ValueError(f"--steps must be an integer in [1, {MAX_STEPS}], got {ns.steps}")
    params = _params(ns)
    results = simulate(params, ns.steps, method=ns.method, dt=ns.dt, tol=ns.tol)
    keys = ("step_length", "period", "speed", "input_power", "mechanical_power",
            "specific_cost", "min_clearance", "hip_position", "fall")
    if ns.json:
        print(json.dumps([{"step": i + 1, **{k: _jsonable(getattr(r, k)) for k in keys}}
                          for i, r in enumerate(results)]))
        return 0
    print("step " + " ".join(f"{k:>14s}" for k in keys))
    for i, r in enumerate(results):
        print(f"{i + 1:4d} " + " ".join(f"{_fmt(getattr(r, k)):>14s}" for k in keys))
    return 0


def _jsonable(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return float(v) if hasattr(v, "__float__") and not isinstance(v, (str, bool)) else v


def cmd_figures(ns: argparse.Namespace) -> int:
    from .figures import make_all
    if ns.workers is not None and not 1 <= ns.workers <= MAX_WORKERS:
        raise ValueError(f"--workers must be an integer in [1, {MAX_WORKERS}], got "
                         f"{ns.workers}")
    try:
        written = make_all(ns.out, backend=ns.backend, workers=ns.workers, quick=ns.quick,
                           address=ns.address, cache=not ns.no_cache, only=ns.only)
    except KeyboardInterrupt:
        where = ("no cache kept (--no-cache)" if ns.no_cache else
                 f"finished points are cached in {Path(ns.out) / '.cache'}; run the same "
                 f"command again to resume")
        print(f"\nbentknee figures: interrupted; {where}", file=sys.stderr)
        return 130
    for name, files in written.items():
        print(f"{name}: {files['png']}  {files['csv']}")
    return 0


def cmd_video(ns: argparse.Namespace) -> int:
    from .video import MAX_SECONDS, record_video
    if not (math.isfinite(ns.seconds) and 0 < ns.seconds <= MAX_SECONDS):
        raise ValueError(f"--seconds must be in (0, {MAX_SECONDS:g}] s, got {ns.seconds:g}")
    kwargs = _json_object("--env-kwargs", ns.env_kwargs) if ns.env_kwargs else {}
    _check_env_id(ns.env_id)
    _check_writable("--out", ns.out)
    if ns.policy:
        from .policies import single_thread

        single_thread()
    record_video(ns.out, policy_path=ns.policy, env_id=ns.env_id, seconds=ns.seconds,
                 env_kwargs=kwargs, trusted=ns.trusted)
    print(f"wrote {ns.out}")
    return 0


def _json_object(flag: str, text: str) -> dict:
    try:
        v = json.loads(text)
    except json.JSONDecodeError as e:
        raise ValueError(f"{flag} is not valid JSON: {text!r} ({e})") from None
    if not isinstance(v, dict):
        raise ValueError(f"{flag} must be a JSON object like '{{\"foot_radius\": 0.1}}', "
                         f"got {text!r}")
    return v


def _check_env_id(env_id: str) -> None:
    import gymnasium as gym

    from . import envs  # noqa: F401  (registers the environments)
    ours = sorted(k for k in gym.registry if k.startswith("BentKnee"))
    if env_id not in ours:
        raise ValueError(f"--env-id must be one of {', '.join(ours)}, got {env_id!r}")


def _check_writable(flag: str, path: str) -> None:
    """Refuse an output path that cannot be written before any work is done."""
    folder = Path(path).resolve().parent
    if not folder.is_dir():
        raise ValueError(f"{flag} {path}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise ValueError(f"{flag} {path}: folder {folder} is not writable")
    if Path(path).is_dir():
        raise ValueError(f"{flag} {path} is a folder, expected a file name")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="bentknee", description="The self-excited bent-knee biped walker.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("gait", help="find the period-1 (and period-2) gait of a walker")
    _add_walker_options(p)
    _integrator_options(p, GAIT)
    k = p.add_argument_group("kick: a pulse of ankle torque on the support leg every step "
                             "(BentKneeWalker-v0's actions 2-4; default none)")
    k.add_argument("--kick-torque", type=float, default=0.0, metavar="A",
                   help="amplitude [N m], positive pushes the hip forward (default 0)")
    k.add_argument("--kick-onset", type=float, default=0.0, metavar="S",
                   help="start after the heel strike [s] (default 0)")
    k.add_argument("--kick-duration", type=float, default=0.0, metavar="S",
                   help="duration [s], cut short by the next heel strike (default 0)")
    p.add_argument("--guess", default=None, metavar="S",
                   help="post-impact state to start Newton from, 6 comma-separated numbers "
                        "[rad, rad/s], as --guess=S when S starts with - (default: the gait finder's own start and continuation); "
                        "picks one gait where several coexist")
    p.add_argument("--select", choices=("attractor", "nearest"), default=None,
                   help="attractor: the gait the walker settles on (the stable one, the "
                        "fastest of several), every gait found listed; nearest: Newton from "
                        "the start only (default: attractor, nearest with --guess)")
    p.add_argument("--json", action="store_true",
                   help="one JSON object on stdout (cost_of_transport: positive hip and ankle "
                        "work / (m g step length))")
    p.set_defaults(func=cmd_gait)

    p = sub.add_parser("simulate", help="walk a number of steps from the gait; one row per step")
    _add_walker_options(p)
    _integrator_options(p, SIMULATION)
    p.add_argument("--steps", type=int, default=20, help="number of steps (default 20)")
    p.add_argument("--json", action="store_true", help="a JSON list of steps on stdout")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("figures", help="regenerate the paper's figures 4-8 and the maps")
    p.add_argument("--out", default="figures", help="output folder (default figures/)")
    p.add_argument("--backend", choices=("process", "ray"), default="process")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("--quick", action="store_true", help="coarse grids, for a smoke test")
    p.add_argument("--address", default=None, help="Ray cluster address (with --backend ray)")
    p.add_argument("--no-cache", action="store_true",
                   help="recompute every point (default: resume from OUT/.cache)")
    p.add_argument("--only", nargs="+", default=None, metavar="FIG",
                   help="some figures: fig4 fig5 fig6 fig7 fig8 map_alpha_k basin")
    p.set_defaults(func=cmd_figures)

    p = sub.add_parser("video", help="record a walk of the baseline or a policy to GIF/MP4")
    p.add_argument("--out", required=True, help="output file, .gif or .mp4")
    p.add_argument("--policy", default=None, help="a Stable-Baselines3 model zip (default: "
                   "the paper's fixed-gain controller)")
    p.add_argument("--env-id", default="BentKneeWalker-v0")
    p.add_argument("--seconds", type=float, default=6.0, help="simulated time (default 6)")
    p.add_argument("--env-kwargs", default=None, help="JSON of environment arguments")
    p.add_argument("--trusted", action="store_true", help=TRUSTED_HELP)
    p.set_defaults(func=cmd_video)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = build_parser()
    ns = parser.parse_args(argv)
    try:
        return ns.func(ns)
    except MissingExtra as e:  # not the user's input: the install lacks an extra
        print(f"bentknee: {e}", file=sys.stderr)
        return 1
    except user_errors() as e:
        if disk_full(e):  # not the user's input either: where it wrote, and what was kept
            kept = {"figures": f"; the finished points are in {Path(str(ns.out)) / '.cache'}, "
                               f"and the same command resumes from them once there is space",
                    "video": " (the partial video was removed)"}.get(ns.command, "")
            print(f"bentknee: error: {e.strerror} writing {getattr(ns, 'out', '') or '.'}"
                  f"{kept}", file=sys.stderr)
            return 1
        print(f"bentknee: error: {one_line(e)}", file=sys.stderr)
        return 2


def user_errors() -> tuple:
    """What bad input raises (a one-line message, exit 2); anything else is a bug and keeps
    its traceback. ImportError: an optional dependency (Ray, Stable-Baselines3) missing;
    OSError: a file that cannot be read or written; gymnasium's errors: a wrong env id."""
    errs = [ValueError, OSError, ImportError]
    try:
        from gymnasium.error import Error as GymError
        errs.append(GymError)
    except ImportError:  # pragma: no cover
        pass
    return tuple(errs)


def one_line(e: BaseException) -> str:
    text = " ".join(str(e).split()) or type(e).__name__
    return text if isinstance(e, ValueError) else f"{text} ({type(e).__name__})"


def run_guarded(prog: str, fn: Callable[[Optional[Sequence[str]]], int],
                argv: Optional[Sequence[str]]) -> int:
    """fn(argv) for a command line: bad input (a damaged file, an unwritable --out, a bad
    value) is one line on stderr naming prog and exit 2; Ctrl-C is one line and exit 130 (the
    commands write their results only at the end, so nothing is half-written); bugs keep their
    tracebacks."""
    try:
        return fn(argv)
    except KeyboardInterrupt:
        print(f"\n{prog}: interrupted; nothing written", file=sys.stderr)
        return 130
    except user_errors() as e:
        print(f"{prog}: error: {one_line(e)}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
