"""The continuous env's ceiling at a lock angle: the fastest periodic gait of a within-step
profile, by constrained optimisation (SLSQP) rather than agents.controllers.profile_gaits' climb.

Decision variables z = (x, p): the post-impact state x (6 values; the support bend is the lock
angle after any step) and the action of EVERY control interval of the step, p = (k_0 .. k_{N-1},
ankle torque_0 .. _{N-1}) in action units, box [-1, 1]: profile_gaits' step map on N knots of
one interval each (Knots.uniform(1, N)), the grid aligned with the heel strike. The step's
period is not fixed: interval N - 1's value holds to the end of the step, and N (default
N_INTERVALS, 0.48 s) covers every optimum's step (periods 0.427-0.440 s at 10-20 deg, so the
values past the strike are inert and their derivatives zero).

    maximise speed(x, p)   subject to   F(x, p) - x = 0            (6 periodicity equalities)
                                        min clearance(x, p) >= 0    (the swing foot's lowest dip)
                                        period - t_lock >= LOCK_MARGIN   (knee lock before strike)
                                        -1 <= p <= 1,

no fall (a step that falls has no F; the simulator's events, scuff and strike behind among
them, decide it). Derivatives of every output by central differences through the step map (one
side at a face of the box), each Jacobian one sweep of 2 (6 + 2N) steps. A step that falls
inside a line search returns a large residual, so SLSQP backs off.

The certificate of a solution: SLSQP's own exit and its multipliers of the constraints, and a
first-order (KKT) check done here at the solution with fresh derivatives: the multipliers of the
equalities, the active inequalities and the active bounds by least squares on grad f = J^T lam,
the residual's largest component (the first-order optimality measure) and whether the active
inequalities' and bounds' multipliers have the right sign.

Starts, at each lock angle: the constant k and one kick of the fastest constant-action gait at
that lock (agents.controllers.kick_profile.pinned_gait with frontier's ceiling_objective: the
v0 ceiling's class at that lock; at 19.96 deg it starts from the v0 ceiling itself) as a profile
on the grid (on the v0 gait's state, projected onto the gaits, where the quantised kick has no
gait of its own), at CLIMB_AT profile_gaits' climb from its table's own_gait start, and the
previous lock's optimum carried over by continuation. A start whose step falls at once gives
no optimum (SLSQP's first subproblem is singular there).

    nice .venv/bin/python -m agents.controllers.profile_optimum --max-iter 150   # 7 locks, ~26 min
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from agents.controllers import profile_gaits as pg
from bentknee_gym.progress import Ticker
from bentknee_gym.simulator import O_T_LOCK

N_INTERVALS = 48
"""Control intervals of the profile (0.48 s), the last holding to the step's end."""
LOCKS = (10.0, 12.0, 14.0, 16.0, 18.0, 19.96, 20.0)
"""The lock angles of the sweep [deg]; 19.96 is the v0 ceiling's (agents/best_fixed.json)."""
FELL = 10.0
"""Residual of every equality (and minus the inequalities) at a step that falls."""
LOCK_MARGIN = 1e-3
"""The swing knee must lock at least this long [s] before the heel strike. Unconstrained, the
optimum slides to a lock a fraction of a microsecond before the strike, the edge of a scuff:
there the central differences' neighbours fall, the derivatives turn one-sided and SLSQP stalls
off the manifold. The margin's multiplier in the certificate is what it costs (d speed / d
margin)."""
ACTIVE = 1e-6
"""A bound within this of its limit is active in the KKT check [action units]."""
ACTIVE_INEQUALITY = 1e-4
"""An inequality within this of its limit is active in the KKT check [m, s] (SLSQP leaves the
lock margin some 1e-6 s inside)."""
CLIMB_AT = (10.0,)
"""Lock angles [deg] where profile_gaits' climb (its table's own_gait start) is a start too: the
benchmark's, where its table stands; elsewhere the previous lock's optimum continues."""
OUT = Path("agents/results/continuous/profile_optimum.json")
FIGURE = Path("docs/figures/continuous_ceiling.png")
REGENERATE = "nice .venv/bin/python -m agents.controllers.profile_optimum"


def make(alpha: float):
    """The continuous env with its swing knee locking at alpha [deg] (the benchmark's own
    at 10 deg, its default)."""
    from agents.evaluation.episodes import make_env
    from bentknee_gym.envs import CONTINUOUS_ID

    return make_env(CONTINUOUS_ID, alpha=float(alpha))


class Problem:
    """The NLP of one env (its lock angle) on N one-interval knots; evaluations cached."""

    def __init__(self, env, n: int = N_INTERVALS, lock_margin: float = LOCK_MARGIN):
        self.env, self.n, self.lock_margin = env, n, float(lock_margin)
        self.knots = pg.Knots.uniform(1, n)
        self.alpha = float(env.unwrapped._alpha_lock)
        self._cache: dict = {}
        self._jac: dict = {}
        self.ticker: Optional[Ticker] = None
        self.best: Optional[tuple] = None  # (speed, z) of the fastest feasible point evaluated
        self._good: Optional[np.ndarray] = None  # the last Jacobian at a step that stands

    def x7(self, z) -> np.ndarray:
        return np.concatenate([z[:6], [self.alpha]])

    def outputs(self, z) -> np.ndarray:
        """(F(x, p) - x (6), speed, min clearance, period - t_lock - lock_margin) of one step
        from z."""
        z = np.asarray(z, dtype=np.float64)
        key = z.tobytes()
        out = self._cache.get(key)
        if out is None:
            y, fell, m = pg.step_map(self.env, self.knots, self.x7(z), z[6:])
            if fell:
                out = np.array([FELL] * 6 + [0.0, -FELL, -FELL])
            else:
                t_lock = float(self.env.unwrapped._walker.out[O_T_LOCK])
                clr = min(float(m["min_clearance"]), 1.0)  # inf: no dip met, far from binding
                out = np.concatenate([y[:6] - z[:6], [m["speed"], clr,
                                                      m["period"] - t_lock - self.lock_margin]])
            if len(self._cache) > 4096:
                self._cache.clear()
            self._cache[key] = out
        # on every call, cached or not: solve_from resets best at each start
        if (np.max(np.abs(out[:6])) < 1e-6 and min(out[7:]) >= 0.0
                and (self.best is None or out[6] > self.best[0])):
            self.best = (float(out[6]), z.copy())
        return out

    def jacobian(self, z) -> np.ndarray:
        """d outputs / d z (9 x (6 + 2N)) by central differences (one side at a face of the
        box; one side too where a neighbour falls)."""
        z = np.asarray(z, dtype=np.float64)
        key = z.tobytes()
        if key in self._jac:
            return self._jac[key]
        f0 = self.outputs(z)
        if f0[0] == FELL and self._good is not None:
            # at a step that falls every neighbour falls too: a zero Jacobian would make
            # SLSQP's subproblem singular, so the last standing point's linearisation is used
            return self._good
        J = np.zeros((f0.size, z.size))
        for j in range(z.size):
            eps = pg.EPS_X if j < 6 else pg.EPS_P
            hi = z[j] + eps if j < 6 else min(z[j] + eps, 1.0)
            lo = z[j] - eps if j < 6 else max(z[j] - eps, -1.0)
            up, dn = z.copy(), z.copy()
            up[j], dn[j] = hi, lo
            fu, fd = self.outputs(up), self.outputs(dn)
            if fu[0] == FELL and fd[0] != FELL:
                fu, hi = f0, z[j]
            elif fd[0] == FELL and fu[0] != FELL:
                fd, lo = f0, z[j]
            J[:, j] = (fu - fd) / (hi - lo)
        if self.ticker is not None:
            self.ticker.tick(note=f"speed {f0[6]:.5f} m/s, residual {np.max(np.abs(f0[:6])):.1e}")
        self._jac = {key: J}
        if f0[0] != FELL:
            self._good = J
        return J

    def z0(self, g: pg.ProfileGait) -> np.ndarray:
        """A profile gait (any knots) as a point of this problem."""
        return np.concatenate([g.x[:6], g.knots.resample(g.p, self.knots)])

    def gait(self, z) -> Optional[pg.ProfileGait]:
        """z's profile and its fixed point re-solved by Newton from z's state."""
        return pg.solve(self.env, self.knots, z[6:], self.x7(z))


def optimise(prob: Problem, z0, max_iter: int = 100, ftol: float = 1e-9):
    """SLSQP from z0: the scipy result."""
    from scipy.optimize import minimize

    n6 = 6
    cons = [{"type": "eq", "fun": lambda z: prob.outputs(z)[:n6],
             "jac": lambda z: prob.jacobian(z)[:n6]},
            {"type": "ineq", "fun": lambda z: prob.outputs(z)[7:],
             "jac": lambda z: prob.jacobian(z)[7:]}]
    bounds = [(None, None)] * n6 + [(-1.0, 1.0)] * (2 * prob.n)
    return minimize(lambda z: -prob.outputs(z)[6], np.clip(z0, [b[0] or -np.inf for b in bounds],
                                                           [b[1] or np.inf for b in bounds]),
                    jac=lambda z: -prob.jacobian(z)[6], method="SLSQP", bounds=bounds,
                    constraints=cons, options={"maxiter": max_iter, "ftol": ftol})


def certificate(prob: Problem, z) -> dict:
    """First-order (KKT) check of maximising speed at z: grad speed = sum of multipliers times
    the gradients of the equalities, the active inequalities and the active bounds, solved by
    least squares; the residual's largest component is the optimality measure."""
    z = np.asarray(z, dtype=np.float64)
    f = prob.outputs(z)
    prob._jac = {}  # fresh derivatives at the solution
    J = prob.jacobian(z)
    g = J[6]
    ineq = [i for i in (7, 8) if f[i] <= ACTIVE_INEQUALITY]
    p = z[6:]
    at_hi = np.flatnonzero(p >= 1.0 - ACTIVE)
    at_lo = np.flatnonzero(p <= -1.0 + ACTIVE)
    rows = [J[:6]] + [J[i:i + 1] for i in ineq]
    # A bound's gradient (as a constraint "-1 <= p_j", "p_j <= 1", both written >= 0):
    for j in at_lo:
        e = np.zeros(z.size)
        e[6 + j] = 1.0
        rows.append(e[None])
    for j in at_hi:
        e = np.zeros(z.size)
        e[6 + j] = -1.0
        rows.append(e[None])
    A = np.vstack(rows)
    # max speed: grad speed + sum mu_i grad c_i = 0 with mu_i >= 0 for c_i >= 0
    lam = np.linalg.lstsq(A.T, -g, rcond=None)[0]
    r = g + A.T @ lam
    scale = max(1.0, float(np.max(np.abs(g))))
    mu = lam[6:]
    return {"speed": float(f[6]), "constraint_residual": float(np.max(np.abs(f[:6]))),
            "inequalities": {"min_clearance": float(f[7]), "lock_margin": float(f[8])},
            "active_inequalities": [("min_clearance", "lock_margin")[i - 7] for i in ineq],
            "active_bounds": int(at_hi.size + at_lo.size),
            "kkt_residual": float(np.max(np.abs(r))),
            "kkt_residual_relative": float(np.max(np.abs(r)) / scale),
            "largest_multiplier": float(np.max(np.abs(lam))) if lam.size else 0.0,
            "largest_equality_multiplier": float(np.max(np.abs(lam[:6]))),
            "wrong_sign_multipliers": int(np.sum(mu < -1e-3 * scale)),
            "multipliers_of_inequalities": {("min_clearance", "lock_margin")[i - 7]: float(v)
                                            for i, v in zip(ineq, mu)},
            "most_negative_multiplier": float(np.min(mu)) if mu.size else 0.0,
            "gradient_norm": float(np.linalg.norm(g))}


def project(prob: Problem, z, iterations: int = 8) -> np.ndarray:
    """A point off the manifold of gaits moved onto it by Gauss-Newton in (x, p) (the least
    change, as profile_gaits.climb's corrector; the profile clipped to the box), so that SLSQP
    does not start where its first linearisation is singular (it did from the constant kick at
    14 deg); z unchanged if a step falls."""
    z = np.asarray(z, dtype=np.float64).copy()
    for _ in range(iterations):
        r = prob.outputs(z)[:6]
        if r[0] == FELL or np.max(np.abs(r)) < 1e-10:
            break
        y = z - np.linalg.pinv(prob.jacobian(z)[:6]) @ r
        y[6:] = np.clip(y[6:], -1.0, 1.0)
        if prob.outputs(y)[0] == FELL:
            break
        z = y
    return z


@dataclass
class Optimum:
    """A solved start: its gait at the start, the optimum's gait, SLSQP's report and the
    certificate."""

    start: str
    start_speed: Optional[float]
    gait: pg.ProfileGait
    z: np.ndarray
    solver: dict
    certificate: dict

    @property
    def speed(self) -> float:
        return self.gait.speed


def solve_from(prob: Problem, name: str, start, max_iter: int = 100,
               log=None) -> Optional["Optimum"]:
    """SLSQP from start (a ProfileGait, or a point z of the problem that need not be a gait),
    the result's gait re-solved by Newton (so it is a fixed point to 1e-10, not to SLSQP's
    tolerance) and certified; None if the result has no gait."""
    prob.best = None
    if isinstance(start, pg.ProfileGait):
        z0, start_speed = prob.z0(start), start.speed
    else:
        z0, start_speed = project(prob, start), None
    r = optimise(prob, z0, max_iter=max_iter)
    nit, restarts = int(r.nit), 0
    # SLSQP can stop early where a line search ended on a step that falls ("Singular matrix C
    # in LSQ subproblem", "Positive directional derivative for linesearch"): restart it from
    # the fastest nearly periodic point evaluated, with the iterations left
    while r.status not in (0, 9) and prob.best is not None and nit < max_iter and restarts < 5:
        restarts += 1
        if log:
            log(f"  {name}: SLSQP stopped ({r.message}) after {nit} iterations; restart "
                f"{restarts} from {prob.best[0]:.4f} m/s")
        r = optimise(prob, prob.best[1], max_iter=max_iter - nit)
        nit += int(r.nit)
    q = prob.gait(r.x)
    # SLSQP's last iterate can be a step that falls (its line search ended on one): then the
    # fastest nearly periodic point it evaluated, re-solved
    fallback = q is None or (prob.best is not None and prob.best[0] > q.speed + 1e-9)
    if fallback and prob.best is not None:
        q2 = prob.gait(prob.best[1])
        if q2 is not None and (q is None or q2.speed > q.speed):
            q = q2
    if q is None:
        if log:
            log(f"  {name}: SLSQP ended ({r.message}) where Newton finds no gait")
        return None
    z = np.concatenate([q.x[:6], q.p])
    cert = certificate(prob, z)
    solver = {"method": "SLSQP", "status": int(r.status), "message": str(r.message),
              "result_is_last_iterate": bool(np.max(np.abs(z - r.x)) < 1e-6),
              "iterations": nit, "restarts": restarts, "last_run_iterations": int(r.nit),
              "speed": float(-r.fun),
              "constraint_residual": float(np.max(np.abs(prob.outputs(r.x)[:6]))),
              "largest_multiplier": float(np.max(np.abs(r.multipliers)))
              if getattr(r, "multipliers", None) is not None else None}
    if log:
        log(f"  {name}: {start_speed or math.nan:.4f} -> {q.speed:.4f} m/s ({nit} iterations, "
            f"{r.message}); KKT residual {cert['kkt_residual']:.1e}, largest multiplier "
            f"{cert['largest_multiplier']:.3g}")
    return Optimum(name, start_speed, q, z, solver, cert)


def constant_start(prob: Problem, alpha: float, seed: int = 0, max_solves: int = 300,
                   verbose: bool = True):
    """(the fastest constant-action gait's entry with the lock pinned at alpha, its kick as a
    profile on the grid, that profile's gait on the grid or None: the quantised kick can
    scuff before it repeats, the v0 ceiling's does)."""
    from agents.controllers import frontier as fr
    from agents.controllers import kick_profile as kp

    e = kp.pinned_gait(alpha, objective=fr.ceiling_objective, accept=lambda x: True,
                       seed=seed, max_solves=max_solves, verbose=verbose, with_ceiling=True,
                       refill=True)
    c = e["controls"]
    p = pg.kick_profile(prob.env, prob.knots, c["k"], c["kick_torque"], c["kick_onset"],
                        c["kick_duration"])
    g = pg.solve(prob.env, prob.knots, p, np.array([*e["state"], prob.alpha]))
    return e, p, g


CONTINUATION_DEG = 0.5
"""Largest lock-angle step [deg] of the continuation from the previous lock's optimum (Newton
from the 10 deg optimum finds no gait at 14 deg in one jump)."""


def continued(g: pg.ProfileGait, alpha: float):
    """g's profile and gait carried to the lock angle alpha [deg] by Newton in steps of at most
    CONTINUATION_DEG, halved down to 1/16 of it where Newton fails (at 10.5 deg from the 10 deg
    optimum it does), the profile held: its gait there, or where Newton breaks, the last
    gait's (x, p) as a point that SLSQP starts from off the manifold."""
    cur, a, h = g, math.degrees(float(g.x[6])), CONTINUATION_DEG
    while abs(alpha - a) > 1e-12:
        b = a + max(-h, min(h, alpha - a))
        q = pg.solve(make(b), cur.knots, cur.p, np.concatenate([cur.x[:6], [math.radians(b)]]))
        if q is None:
            h *= 0.5
            if h < CONTINUATION_DEG / 16:
                return np.concatenate([cur.x[:6], cur.p])
            continue
        cur, a, h = q, b, min(CONTINUATION_DEG, 2 * h)
    return cur


def at_lock(alpha: float, *, n: int = N_INTERVALS, lock_margin: float = LOCK_MARGIN,
            previous: Optional[pg.ProfileGait] = None,
            max_iter: int = 100, climb_iterations: int = 80, max_solves: int = 300,
            log=None, ticker: Optional[Ticker] = None) -> dict:
    """Every start at one lock angle, each optimised; the row of the results JSON."""
    env = make(alpha)
    prob = Problem(env, n, lock_margin)
    prob.ticker = ticker
    try:
        e, p, g = constant_start(prob, alpha, max_solves=max_solves, verbose=log is not None)
    except ValueError as err:  # no constant-action gait re-solves at this lock: go on without
        if log:
            log(f"{alpha:g} deg: {err}")
        e = p = g = None
    row = {"alpha_lock": alpha, "intervals": n, "lock_margin": lock_margin,
           "constant": None if e is None else {k: e[k] for k in (
               "controls", "speed", "floquet_max", "period", "state", "solves")},
           "constant_on_grid": None if g is None else {"speed": g.speed,
                                                        "multiplier": g.multiplier,
                                                        "period": float(g.metrics["period"])}}
    starts: list = []
    if e is not None:
        if log:
            log(f"{alpha:g} deg: constant action {e['speed']:.4f} m/s (v0 step map); its kick "
                f"on the grid {'no gait' if g is None else f'{g.speed:.4f} m/s'}")
        # without a gait on the grid, SLSQP starts off the manifold, on the v0 gait's state
        starts.append(("constant kick", g if g is not None else np.concatenate([e["state"], p])))
    if any(abs(alpha - a) < 1e-9 for a in CLIMB_AT):
        name, p0, x0 = pg.starts(env)[1]
        g0 = pg.solve(env, pg.KNOTS, p0, x0)
        if g0 is not None:
            top = pg.climb(env, g0, iterations=climb_iterations)
            starts.append((f"climb from {name}", top))
            row["climb"] = {"start": name, "speed": top.speed,
                            "period": float(top.metrics["period"])}
    if previous is not None:
        starts.append(("previous lock's optimum", continued(previous, alpha)))
    results = []
    for name, s in starts:
        o = solve_from(prob, name, s, max_iter=max_iter, log=log)
        if o is not None:
            results.append(o)
    row["starts"] = [{"start": o.start, "start_speed": o.start_speed, "speed": o.speed,
                      "solver": o.solver, "certificate": o.certificate} for o in results]
    if results:
        best = max(results, key=lambda o: o.speed)
        row["optimum"] = {"start": best.start, "speed": best.speed,
                          "period": float(best.gait.metrics["period"]),
                          "step_length": float(best.gait.metrics["step_length"]),
                          "multiplier": best.gait.multiplier,
                          "state": best.gait.x[:6].tolist(), "profile": best.gait.p.tolist(),
                          "certificate": best.certificate, "solver": best.solver}
        row["_gait"] = best.gait
    return row


def sweep(locks: Sequence[float] = LOCKS, *, n: int = N_INTERVALS,
          lock_margin: float = LOCK_MARGIN, max_iter: int = 200, max_solves: int = 300,
          log=None, previous: Optional[pg.ProfileGait] = None) -> list[dict]:
    """at_lock at each lock angle, in order, each continued from the previous optimum (the
    first from `previous`, if given)."""
    ticker = Ticker("profile optimum: Jacobians", enabled=log is not None)
    rows, prev = [], previous
    for a in locks:
        r = at_lock(a, n=n, lock_margin=lock_margin, previous=prev, max_iter=max_iter, max_solves=max_solves, log=log,
                    ticker=ticker)
        prev = r.pop("_gait", None) or prev
        rows.append(r)
    return rows


def row_gait(row: dict) -> Optional[pg.ProfileGait]:
    """A results row's optimum re-solved in its env (None if the row has none)."""
    if "optimum" not in row:
        return None
    o = row["optimum"]
    env = make(row["alpha_lock"])
    return pg.solve(env, pg.Knots.uniform(1, int(row["intervals"])), o["profile"],
                    np.array([*o["state"], env.unwrapped._alpha_lock]))


def plot(rows: list[dict], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    a = [r["alpha_lock"] for r in rows]
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ax.plot(a, [r["constant"]["speed"] if r["constant"] else math.nan for r in rows], "o-",
            label="constant action per step (v0 frontier at the lock)")
    ax.plot(a, [r["constant_on_grid"]["speed"] if r["constant_on_grid"] else math.nan
                for r in rows], "s:", label="its kick on the 10 ms grid")
    ax.plot(a, [r["optimum"]["speed"] if "optimum" in r else math.nan for r in rows], "^-",
            label="profile within the step (SLSQP optimum)")
    ax.set_xlabel("lock angle [deg]")
    ax.set_ylabel("speed of the periodic gait [m/s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _main(argv: Optional[Sequence[str]]) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="python -m agents.controllers.profile_optimum",
                                 description="The fastest periodic gait of a within-step "
                                             "profile of the continuous env at each lock angle, "
                                             "by SLSQP.")
    ap.add_argument("--locks", default=",".join(f"{a:g}" for a in LOCKS),
                    help="comma-separated lock angles [deg], each in [0, 30]")
    ap.add_argument("--intervals", type=int, default=N_INTERVALS,
                    help="control intervals of the profile, in [10, 200]")
    ap.add_argument("--lock-margin", type=float, default=LOCK_MARGIN,
                    help="least time [s] from knee lock to heel strike, in [0, 0.05]")
    ap.add_argument("--max-iter", type=int, default=200, help="SLSQP iterations, in [1, 10000]")
    ap.add_argument("--max-solves", type=int, default=300,
                    help="gait solves of each constant-action compass start, in [1, 100000]")
    ap.add_argument("--out", default=str(OUT), metavar="PATH")
    ap.add_argument("--merge", action="store_true",
                    help="replace only these locks' rows of an existing --out, continuing "
                         "from its optimum at the nearest lower lock")
    ap.add_argument("--figure", default=str(FIGURE), metavar="PATH")
    args = ap.parse_args(argv)
    try:
        locks = [float(s) for s in args.locks.split(",")]
    except ValueError:
        ap.error(f"--locks must be comma-separated numbers in [0, 30], got {args.locks!r}")
    if not locks or not all(0.0 <= a <= 30.0 for a in locks):
        ap.error(f"--locks must be comma-separated numbers in [0, 30], got {args.locks!r}")
    if not 10 <= args.intervals <= 200:
        ap.error(f"--intervals must be an integer in [10, 200], got {args.intervals}")
    if not 0.0 <= args.lock_margin <= 0.05:
        ap.error(f"--lock-margin must be a number in [0, 0.05], got {args.lock_margin}")
    if not 1 <= args.max_iter <= 10_000:
        ap.error(f"--max-iter must be an integer in [1, 10000], got {args.max_iter}")
    if not 1 <= args.max_solves <= 100_000:
        ap.error(f"--max-solves must be an integer in [1, 100000], got {args.max_solves}")
    t0 = time.time()
    out = Path(args.out)
    old: dict = {}
    previous = None
    if args.merge:
        old = json.loads(out.read_text())
        below = [r for r in old["locks"] if r["alpha_lock"] < min(locks) and "optimum" in r]
        if below:
            previous = row_gait(max(below, key=lambda r: r["alpha_lock"]))
    rows = sweep(locks, n=args.intervals, lock_margin=args.lock_margin, max_iter=args.max_iter,
                 max_solves=args.max_solves, previous=previous,
                 log=lambda line: print(line, file=sys.stderr, flush=True))
    for r in rows:
        o = r.get("optimum")
        grid = r["constant_on_grid"]
        const = r["constant"]["speed"] if r["constant"] else math.nan
        print(f"{r['alpha_lock']:6.2f} deg: constant {const:.4f} m/s "
              f"(on the grid {grid['speed'] if grid else math.nan:.4f}), profile optimum "
              + ("none" if o is None else
                 f"{o['speed']:.4f} m/s from {o['start']}, period {o['period']:.3f} s, "
                 f"KKT residual {o['certificate']['kkt_residual']:.1e}, largest multiplier "
                 f"{o['certificate']['largest_multiplier']:.3g}, constraint residual "
                 f"{o['certificate']['constraint_residual']:.1e}"))
    given = sys.argv[1:] if argv is None else list(argv)
    command = " ".join([REGENERATE, *given])
    if old:
        new_locks = {r["alpha_lock"] for r in rows}
        rows = sorted([r for r in old["locks"] if r["alpha_lock"] not in new_locks] + rows,
                      key=lambda r: r["alpha_lock"])
        commands = old.get("commands", [old.get("command")]) + [command]
        wall = old.get("wall_time_s", 0.0) + round(time.time() - t0, 1)
    else:
        commands, wall = [command], round(time.time() - t0, 1)
    out.parent.mkdir(parents=True, exist_ok=True)
    from bentknee_gym.runio import atomic_write

    with atomic_write(out) as f:  # a sweep of half an hour is never left half-written
        f.write(json.dumps({"commands": commands, "intervals": args.intervals,
                            "lock_margin": args.lock_margin, "max_iter": args.max_iter,
                            "max_solves": args.max_solves, "grid": "aligned with heel "
                            "strike (interval j covers [j dt, (j + 1) dt) since strike)",
                            "wall_time_s": wall, "locks": rows}, indent=1) + "\n")
    print(f"wrote {out}; {plot(rows, Path(args.figure))}")
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    from bentknee_gym.cli import run_guarded

    return run_guarded("python -m agents.controllers.profile_optimum", _main, argv)


if __name__ == "__main__":
    sys.exit(main())
