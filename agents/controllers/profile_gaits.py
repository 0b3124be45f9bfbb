"""How fast can a periodic gait of BentKneeWalkerContinuous-v0 go with the lock angle fixed?

The continuous env holds its action (hip gain k, ankle torque) for control_dt (10 ms) and locks
the swing knee at its walker's alpha (10 deg in the benchmark). A periodic gait with within-step
control is then a *profile*: k and the ankle torque as piecewise-constant functions of the time
since heel strike, on knots that are whole multiples of control_dt, the last knot's value
holding to the end of the step. Its period-1 gait is the fixed point of the step map

    x_{n+1} = F(x_n, p),   x = (theta1, theta2, theta3, dtheta1, dtheta2, dtheta3, alpha),

with p the knot values in action units ([-1, 1], the env's own action map), alpha the support
bend (always the lock angle after the first step; a coordinate so agents.controllers.gait_chain_lqr's linearise
and LQR apply unchanged).

The step map runs on the env's own walker (``env.unwrapped._walker``: the same parameters,
integrator, tolerance, lock angle and action map a policy meets), one Walker.advance per 10 ms
interval (the env's step is the same kernel call), with the grid aligned to the heel strike:
interval j covers [j dt, (j + 1) dt) of the time since strike. In the env itself the grid is
not aligned (a step's period is no multiple of dt), so a policy meets each profile shifted by
up to dt: the fixed point here is what an aligned grid gives, not what the shifted grid allows
(the controller of agents/controllers/profile_lqr.py has to live with the shift).

:func:`climb` climbs the speed of the fixed point: gradient ascent on the manifold of gaits
{(x, p): F(x, p) = x} (derivatives by central differences through the step map), each move
corrected back onto it and the gait re-solved by Newton, a move halved until the new gait
exists and is faster. Stability is not required (feedback can hold an unstable gait).
:func:`maximise`, ascent in p alone with the implicit-function derivative
dv/dp = v_p + v_x (I - F_x)^-1 F_p, stalls where the branch of gaits folds (1.139 m/s from the
own_gait kick profile, where climb reaches 1.220).

    nice .venv/bin/python -m agents.controllers.profile_gaits            # the feasibility table, 12 s
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from agents.controllers.gait_chain_lqr import reset_to
from bentknee_gym.simulator import HS_ALPHA, STATUS_STRIKE, STATUS_TIME

N_X = 7


@dataclass(frozen=True)
class Knots:
    """Knot layout of a profile: knot i starts at starts[i] control intervals after heel
    strike (starts[0] = 0, increasing); its value holds until the next knot's start, the last
    knot's to the end of the step. A profile p has 2 * len(starts) values: k at every knot,
    then the ankle torque at every knot, in action units."""

    starts: tuple

    def __post_init__(self):
        s = list(self.starts)
        if not s or s[0] != 0 or any(b <= a for a, b in zip(s, s[1:])):
            raise ValueError(f"knot starts must begin at 0 and increase, got {s}")

    @classmethod
    def uniform(cls, width: int, n: int) -> "Knots":
        """n knots of `width` control intervals each."""
        return cls(tuple(range(0, width * n, width)))

    @property
    def n(self) -> int:
        return len(self.starts)

    def index(self, j: int) -> int:
        """The knot that covers control interval j of the step."""
        return int(np.searchsorted(self.starts, j, side="right") - 1)

    def actions(self, p: Sequence[float], n_intervals: int) -> np.ndarray:
        """(n_intervals, 2) actions of the intervals 0 .. n_intervals - 1 of a step."""
        p = np.asarray(p, dtype=np.float64)
        idx = np.searchsorted(self.starts, np.arange(n_intervals), side="right") - 1
        return np.stack([p[idx], p[self.n + idx]], axis=1)

    def resample(self, p: Sequence[float], other: "Knots") -> np.ndarray:
        """The same profile on other's knots (each new knot takes the value at its start)."""
        p = np.asarray(p, dtype=np.float64)
        idx = [self.index(s) for s in other.starts]
        return np.concatenate([p[idx], p[self.n + np.asarray(idx)]])


def walk_profile(env, knots: Knots, p, max_intervals: Optional[int] = None):
    """Walk one step from the env's current walker (just reset to a post-impact state) with
    the profile p on the aligned grid: (status, intervals used). The walker ends at the next
    heel strike (status STRIKE) or where it fell."""
    u = env.unwrapped
    w = u._walker
    dt = u.control_dt
    n = max_intervals or int(math.ceil(u.params.step_timeout / dt)) + 1
    acts = knots.actions(p, n)
    status = -1
    for j in range(n):
        c = u.controls(acts[j])
        status = w.advance((j + 1) * dt, c["k"], c["ankle_torque"], u._alpha_lock, u._delta)
        if status != STATUS_TIME:
            return status, j + 1
    return status, n


def step_map(env, knots: Knots, x, p) -> tuple[np.ndarray, bool, dict]:
    """x_{n+1} = F(x, p): (next post-impact x, fell, the step's metrics (speed, period,
    step_length, ...)) of one step of the profile p from x; x_{n+1} is NaN if it fell (so a
    finite-difference neighbour that falls poisons the derivative visibly)."""
    reset_to(env, x)
    status, _ = walk_profile(env, knots, p)
    w = env.unwrapped._walker
    hs = w.hs
    x1 = np.array([*hs[:6], hs[HS_ALPHA]], dtype=np.float64)
    if status != STATUS_STRIKE:
        return np.full(N_X, math.nan), True, {}
    return x1, False, w.last_step()


# ------------------------------------------------------------------------------------------
# Period-1 gaits of a profile and the climb to the fastest
# ------------------------------------------------------------------------------------------
EPS_X, EPS_P = 1e-6, 1e-5
"""Central-difference steps in the state [rad, rad/s] and the profile [action units]."""


def fixed_point(env, knots: Knots, p, x0, tol: float = 1e-10, max_iter: int = 30):
    """The post-impact state x with F(x, p) = x, by Newton's method from x0 (Jacobian by
    central differences in the 6 state coordinates; alpha is the lock angle after any step):
    (x, F_x (6 x 6), metrics of its step) or None if Newton fails or a step falls."""
    x = np.asarray(x0, dtype=np.float64).copy()
    x[6] = env.unwrapped._alpha_lock
    for _ in range(max_iter):
        r, fell, m = step_map(env, knots, x, p)
        if fell:
            return None
        J = np.zeros((6, 6))
        for j in range(6):
            d = np.zeros(N_X)
            d[j] = EPS_X
            J[:, j] = (step_map(env, knots, x + d, p)[0][:6]
                       - step_map(env, knots, x - d, p)[0][:6]) / (2 * EPS_X)
        err = np.max(np.abs(r[:6] - x[:6]))
        if not np.all(np.isfinite(J)):
            return None  # a neighbour fell: no derivative here
        if err < tol:
            return x, J, m
        if not np.isfinite(err) or err > 0.5:
            return None
        dx = np.linalg.lstsq(J - np.eye(6), x[:6] - r[:6], rcond=None)[0]
        # damped: the map is strongly nonlinear near the fast gaits (Newton's full step can
        # land where the walker falls), so halve the step until the residual drops
        for _ in range(8):
            y = x.copy()
            y[:6] += dx
            ry, fell, _ = step_map(env, knots, y, p)
            if not fell and np.max(np.abs(ry[:6] - y[:6])) < err:
                break
            dx = 0.5 * dx
        else:
            return None
        x = y
    return None


def speed_gradient(env, knots: Knots, x, J, p) -> tuple[np.ndarray, np.ndarray]:
    """(d speed / d p, d x / d p) along the branch of fixed points: v_p + v_x (I - F_x)^-1 F_p
    and (I - F_x)^-1 F_p (6 x n, the predictor of a move in p)."""
    p = np.asarray(p, dtype=np.float64)

    def vf(xx, pp):
        y, fell, m = step_map(env, knots, xx, pp)
        return y[:6], (m["speed"] if not fell else math.nan)

    v_x = np.zeros(6)
    for j in range(6):
        d = np.zeros(N_X)
        d[j] = EPS_X
        v_x[j] = (vf(x + d, p)[1] - vf(x - d, p)[1]) / (2 * EPS_X)
    F_p = np.zeros((6, p.size))
    v_p = np.zeros(p.size)
    for j in range(p.size):
        hi, lo = min(p[j] + EPS_P, 1.0), max(p[j] - EPS_P, -1.0)
        up, dn = p.copy(), p.copy()
        up[j], dn[j] = hi, lo
        (yu, vu), (yd, vd) = vf(x, up), vf(x, dn)
        F_p[:, j] = (yu - yd) / (hi - lo)
        v_p[j] = (vu - vd) / (hi - lo)
    dx = np.linalg.solve(np.eye(6) - J, F_p)
    return v_p + v_x @ dx, dx


@dataclass
class ProfileGait:
    """A profile and its period-1 gait."""

    knots: Knots
    p: np.ndarray
    x: np.ndarray
    J: np.ndarray
    metrics: dict

    @property
    def speed(self) -> float:
        return float(self.metrics["speed"])

    @property
    def multiplier(self) -> float:
        """Largest |Floquet multiplier| (open loop, the profile held)."""
        return float(np.max(np.abs(np.linalg.eigvals(self.J))))


def solve(env, knots: Knots, p, x0) -> Optional[ProfileGait]:
    """The profile's period-1 gait by Newton from x0 (7 values), or None."""
    r = fixed_point(env, knots, p, x0)
    if r is None:
        return None
    return ProfileGait(knots, np.asarray(p, dtype=np.float64).copy(), *r)


def maximise(env, g: ProfileGait, iterations: int = 40, step: float = 0.2,
             min_step: float = 1e-5, log=None) -> ProfileGait:
    """Projected gradient ascent of the gait's speed over its profile (box [-1, 1]); each move
    halved until the moved profile has a gait (Newton from the current one) that is faster."""
    for it in range(iterations):
        grad, dxdp = speed_gradient(env, g.knots, g.x, g.J, g.p)
        # components pushing against a face of the box do not move
        free = ~(((g.p >= 1.0) & (grad > 0)) | ((g.p <= -1.0) & (grad < 0)))
        grad = np.where(free, grad, 0.0)
        norm = np.linalg.norm(grad)
        if norm == 0.0:
            break
        moved = False
        while step >= min_step:
            dp = np.clip(g.p + step * grad / norm, -1.0, 1.0) - g.p
            # predictor: the branch's tangent (the gait moves fast with the profile here)
            x0 = g.x.copy()
            x0[:6] += dxdp @ dp
            q = solve(env, g.knots, g.p + dp, x0)
            if q is not None and q.speed > g.speed:
                g, moved = q, True
                step *= 1.5
                break
            step *= 0.5
        if log:
            log(f"  iteration {it}: {g.speed:.4f} m/s, period {g.metrics['period']:.3f} s, "
                f"multiplier {g.multiplier:.3f}, step {step:.4f}")
        if not moved:
            break
    return g


def derivatives(env, knots: Knots, x, p):
    """(F_x - I | F_p) (6 x (6 + n)) and (v_x | v_p) at (x, p), by central differences (one
    side at a face of the box)."""
    p = np.asarray(p, dtype=np.float64)
    n = p.size
    D = np.zeros((6, 6 + n))
    dv = np.zeros(6 + n)

    def vf(xx, pp):
        y, fell, m = step_map(env, knots, xx, pp)
        return y[:6], (m["speed"] if not fell else math.nan)

    for j in range(6):
        d = np.zeros(N_X)
        d[j] = EPS_X
        (yu, vu), (yd, vd) = vf(x + d, p), vf(x - d, p)
        D[:, j] = (yu - yd) / (2 * EPS_X)
        dv[j] = (vu - vd) / (2 * EPS_X)
    D[:, :6] -= np.eye(6)
    for j in range(n):
        hi, lo = min(p[j] + EPS_P, 1.0), max(p[j] - EPS_P, -1.0)
        up, dn = p.copy(), p.copy()
        up[j], dn[j] = hi, lo
        (yu, vu), (yd, vd) = vf(x, up), vf(x, dn)
        D[:, 6 + j] = (yu - yd) / (hi - lo)
        dv[6 + j] = (vu - vd) / (hi - lo)
    return D, dv


def climb(env, g: ProfileGait, iterations: int = 60, step: float = 0.02,
          min_step: float = 1e-5, log=None, path: Optional[list] = None) -> ProfileGait:
    """Gradient ascent of the speed on the manifold of gaits {(x, p): F(x, p) = x}: the speed's
    gradient in (x, p) projected onto the manifold's tangent (the null space of
    (F_x - I | F_p)), so the climb passes the folds where the gait turns back in p alone
    (:func:`maximise` stops at them); each move corrected back onto the manifold by
    Gauss-Newton in (x, p) with the move's Jacobian, then by Newton in x alone (the profile
    clipped to the box). A move is halved until the corrected gait is faster. path: receives
    every gait of the climb, the start first."""
    n = g.p.size
    if path is not None:
        path.append(g)
    for it in range(iterations):
        D, dv = derivatives(env, g.knots, g.x, g.p)
        if not (np.all(np.isfinite(D)) and np.all(np.isfinite(dv))):
            break  # a neighbour of the gait falls: the edge of the branch
        N = np.linalg.svd(D)[2][6:].T           # tangent basis, (6 + n) x n
        # coordinates pinned at a face of the box and pushed outwards: project them out
        t = N @ (N.T @ dv)
        for _ in range(3):
            pinned = ((g.p >= 1.0) & (t[6:] > 0)) | ((g.p <= -1.0) & (t[6:] < 0))
            if not pinned.any():
                break
            M = np.zeros((pinned.sum(), 6 + n))
            M[np.arange(pinned.sum()), 6 + np.flatnonzero(pinned)] = 1.0
            C = np.vstack([D, M])
            Nc = np.linalg.svd(C)[2][np.linalg.matrix_rank(C):].T
            t = Nc @ (Nc.T @ dv)
        norm = np.linalg.norm(t)
        if norm == 0.0:
            break
        moved = False
        while step >= min_step:
            z = np.concatenate([g.x[:6], g.p]) + step * t / norm
            pinv = np.linalg.pinv(D)
            ok = True
            for _ in range(4):  # chord Gauss-Newton back to the manifold
                if not np.all(np.isfinite(z)):
                    ok = False
                    break
                x = np.concatenate([z[:6], [g.x[6]]])
                y, fell, _ = step_map(env, g.knots, x, z[6:])
                if fell:
                    ok = False
                    break
                r = y[:6] - z[:6]
                if np.max(np.abs(r)) < 1e-9:
                    break
                z = z - pinv @ r
            if ok:
                z[6:] = np.clip(z[6:], -1.0, 1.0)
                q = solve(env, g.knots, z[6:], np.concatenate([z[:6], [g.x[6]]]))
                if q is not None and q.speed > g.speed:
                    g, moved = q, True
                    if path is not None:
                        path.append(g)
                    step *= 1.5
                    break
            step *= 0.5
        if log:
            log(f"  iteration {it}: {g.speed:.4f} m/s, period {g.metrics['period']:.3f} s, "
                f"multiplier {g.multiplier:.3f}, step {step:.5f}")
        if not moved:
            break
    return g


# ------------------------------------------------------------------------------------------
# Starts and the feasibility table
# ------------------------------------------------------------------------------------------
KNOTS = Knots.uniform(5, 12)
"""The table's profile: 12 knots of 50 ms (5 control intervals) each, the last holding past
0.6 s. 1-interval knots (120 values) from the best gait found no faster move."""


def kick_profile(env, knots: Knots, k: float, kick_torque: float = 0.0,
                 kick_onset: float = 0.0, kick_duration: float = 0.0) -> np.ndarray:
    """A constant k and one kick as a profile on knots (each knot takes the value at the
    midpoint of its first interval, as agents.controllers.fixed.KickProfilePolicy decides)."""
    u = env.unwrapped
    dt = u.control_dt
    p = np.zeros(2 * knots.n)
    for i, s in enumerate(knots.starts):
        t = (s + 0.5) * dt
        ta = kick_torque if kick_onset <= t < kick_onset + kick_duration else 0.0
        p[i], p[knots.n + i] = u.action_for(k=k, ankle_torque=ta)
    return p


def starts(env, knots: Knots = KNOTS) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(name, profile, state guess) of the climbs: the paper's controller on its gait and the
    kick profiles of agents/best_fixed_continuous.json on theirs."""
    from agents.controllers.kick_profile import load

    u = env.unwrapped
    out = [("paper", kick_profile(env, knots, u.params.k),
            np.array([*u._gait, u._alpha_lock]))]
    d = load()
    for key in ("own_gait", "on_own_gait"):
        e = d[key]
        out.append((key, kick_profile(env, knots, **{n: e["controls"][n] for n in (
            "k", "kick_torque", "kick_onset", "kick_duration")}),
            np.array([*e["state"], u._alpha_lock])))
    return out


def table(env=None, iterations: int = 80, log=None) -> list[dict]:
    """Each start's gait and the gait its climb ends on (speed, period, largest multiplier).
    log: receives a line per start and per climb iteration (the climb takes minutes)."""
    from agents.controllers.kick_profile import env_kwargs
    from agents.evaluation.episodes import make_env
    from bentknee_gym.envs import CONTINUOUS_ID

    env = make_env(CONTINUOUS_ID, **env_kwargs()) if env is None else env
    rows = []
    for name, p, x in starts(env):
        g = solve(env, KNOTS, p, x)
        if g is None:
            rows.append({"start": name, "speed": None})
            continue
        if log:
            log(f"{name}: {g.speed:.4f} m/s, climbing")
        top = climb(env, g, iterations=iterations, log=log)
        u = env.unwrapped
        acts = KNOTS.actions(top.p, KNOTS.starts[-1] + 1)[list(KNOTS.starts)]
        ctl = [u.controls(a) for a in acts]
        rows.append({"start": name, "speed": g.speed, "multiplier": g.multiplier,
                     "climbed": top.speed, "period": float(top.metrics["period"]),
                     "climbed_multiplier": top.multiplier,
                     "k": [c["k"] for c in ctl], "ankle_torque": [c["ankle_torque"] for c in ctl]})
    return rows


def _main(argv: Optional[Sequence[str]]) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="python -m agents.controllers.profile_gaits",
                                 description="The fastest period-1 gaits of a within-step "
                                             "profile of the continuous env (lock angle fixed).")
    ap.add_argument("--iterations", type=int, default=80, help="climb iterations per start")
    args = ap.parse_args(argv)
    if not 0 <= args.iterations <= 10_000:
        ap.error(f"--iterations must be an integer in [0, 10000], got {args.iterations}")
    print(f"profile: {KNOTS.n} knots of {KNOTS.starts[1] * 10} ms (k and ankle torque)")
    for r in table(iterations=args.iterations,
                   log=lambda line: print(line, file=sys.stderr, flush=True)):
        if r["speed"] is None:
            print(f"{r['start']:>12}: no gait")
            continue
        print(f"{r['start']:>12}: {r['speed']:.4f} m/s (multiplier {r['multiplier']:.3f}) -> "
              f"{r['climbed']:.4f} m/s, period {r['period']:.3f} s, multiplier "
              f"{r['climbed_multiplier']:.3f}")
        print(f"{'':>14}k [N m/rad]  {' '.join(f'{v:5.2f}' for v in r['k'])}")
        print(f"{'':>14}torque [N m] {' '.join(f'{v:5.2f}' for v in r['ankle_torque'])}")
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    from bentknee_gym.cli import run_guarded

    return run_guarded("python -m agents.controllers.profile_gaits", _main, argv)


if __name__ == "__main__":
    import sys

    sys.exit(main())
