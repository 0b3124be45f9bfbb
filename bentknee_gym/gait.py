"""Gaits: fixed points of the step-to-step (Poincare) map taken just after heel strike.

:func:`find_gait` solves P(x) = x by Newton's method with a central-difference Jacobian,
reports the Floquet multipliers (eigenvalues of dP/dx) and, when the period-1 gait is
flip-unstable (a real multiplier below -1), looks for the period-2 gait, a fixed point of P(P(x)).
Without a guess it looks for the gait the walker walks (``select="attractor"``): it walks forward
from its start and from a few other post-impact states, runs Newton from where the walker
settles and from the plain start, and returns the stable gait (the fastest of several), else the
gait with a stable period-2 gait, else the unstable gait nearest the start; every distinct gait
found is listed in ``Gait.gaits``. With a guess, or continuation=False, it returns the gait
nearest the start (``select="nearest"``), as branch-following callers need.
When a plain start does not converge it continues the gait from the default walker's along a
straight path in parameter space, and a kicked walker's (``ankle=``, an ankle-torque profile on
the support leg every step) from its kick-free gait along the kick: the amplitude up from 0,
then the onset.

Map coordinates x: the post-impact state (theta1, theta2, theta3, dtheta1, dtheta2, dtheta3)
with free knees; (theta1, theta2, dtheta1, dtheta2) with locked knees (theta3 = theta2 - alpha).
Perturbing x off the double-support manifold gives the extra multipliers that are ~0: the map
sends every state back onto it. One more is structurally ~0: after the heel strike the three
rates follow from the two pre-impact rates.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np
from scipy.optimize import brentq

from .dynamics import swing_foot
from .metrics import step_metrics
from .params import WalkerParams, bend_offsets
from .simulator import AnkleTorque, StepResult, Walker
from .solver import GAIT

# Post-impact state of the default walker's gait (alpha = 10 deg, k = 8), used only as a
# starting point for Newton's method and continuation; tests check it converges.
_SEED_STATE = (-0.19108378, -0.10381731, -0.27835024, 1.24492509, -0.60304749, -1.56524785)
_SEED_PARAMS = WalkerParams()

class _StepMetric:
    """A metric of the gait read through to its fixed point's step (``Gait.speed`` is
    ``Gait.step.speed``; NaN when no gait was found). A descriptor, one per name declared on
    Gait, rather than a ``__getattr__`` over a list of names: readers, ``dir()`` and type
    checkers see each one."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, gait: Optional["Gait"], owner: Optional[type] = None) -> float:
        if gait is None:
            return self  # type: ignore[return-value]  # on the class: the descriptor itself
        step = gait.step
        return getattr(step, self.name) if step is not None else math.nan


@dataclass
class Period2Gait:
    """A period-2 gait: two alternating post-impact states and the metrics of the double step
    (lengths and periods of both steps, speed = total length / total time)."""

    states: tuple
    floquet: np.ndarray
    stable: bool
    steps: tuple
    step_lengths: tuple
    periods: tuple
    speed: float
    input_power: float
    mechanical_power: float
    specific_cost: float
    min_clearance: float

    def as_dict(self) -> dict:
        return {
            "stable": bool(self.stable),
            "floquet_max": float(np.max(np.abs(self.floquet))),
            "floquet": [[float(z.real), float(z.imag)] for z in self.floquet],
            "states": [[float(v) for v in s] for s in self.states],
            "step_lengths": [float(v) for v in self.step_lengths],
            "periods": [float(v) for v in self.periods],
            "step_length": float(np.mean(self.step_lengths)),
            "period": float(np.mean(self.periods)),
            "speed": float(self.speed),
            "input_power": float(self.input_power),
            "mechanical_power": float(self.mechanical_power),
            "specific_cost": float(self.specific_cost),
            "min_clearance": float(self.min_clearance),
        }


@dataclass
class Gait:
    """Result of :func:`find_gait`. When found is False the metric fields are NaN."""

    params: WalkerParams
    found: bool
    state: Optional[np.ndarray] = None
    floquet: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))
    stable: bool = False
    step: Optional[StepResult] = None
    period2: Optional[Period2Gait] = None
    residual: float = math.nan
    iterations: int = 0
    continued: bool = False
    message: str = ""
    ankle: AnkleTorque = field(default_factory=AnkleTorque)
    gaits: list = field(default_factory=list)
    """Every distinct period-1 gait the search found (Gait objects, this one among them, in
    the order found; their own ``gaits`` empty, ``period2`` searched for this one and for any
    flip-unstable one weighed for a stable period-2 gait)."""

    @property
    def cost_of_transport(self) -> float:
        """Positive hip and ankle work of a step over m g times its length (the benchmark's
        and the env's energy_cost_weight's measure)."""
        step = self.step
        if step is None or not step.step_length > 0.0:
            return math.nan
        mg = self.params.total_mass * self.params.gravity
        return (step.hip_work_positive + step.ankle_work) / (mg * step.step_length)

    @property
    def floquet_max(self) -> float:
        return float(np.max(np.abs(self.floquet))) if self.floquet.size else math.nan

    @property
    def period_doubled(self) -> bool:
        return self.period2 is not None and self.period2.stable

    @property
    def flip_unstable(self) -> bool:
        return bool(np.any((np.abs(self.floquet.imag) < 1e-9) & (self.floquet.real < -1.0)))

    # The metrics of the fixed point's step, StepResult's fields of the same names, in the
    # order of as_dict() (METRIC_KEYS below is this list).
    step_length = _StepMetric()
    period = _StepMetric()
    speed = _StepMetric()
    input_power = _StepMetric()
    mechanical_power = _StepMetric()
    specific_cost = _StepMetric()
    min_clearance = _StepMetric()
    t_lock = _StepMetric()
    hip_work = _StepMetric()
    ankle_work = _StepMetric()
    knee_damper_loss = _StepMetric()
    knee_lock_loss = _StepMetric()
    heel_strike_loss = _StepMetric()
    min_normal_force = _StepMetric()
    max_friction_ratio = _StepMetric()
    strike_impulse_normal = _StepMetric()
    strike_friction_ratio = _StepMetric()
    lock_impulse_normal = _StepMetric()
    lock_friction_ratio = _StepMetric()

    def as_dict(self, nested: bool = True) -> dict:
        d = {
            "found": bool(self.found),
            "stable": bool(self.stable),
            "floquet_max": _num(self.floquet_max),
            "period_doubled": bool(self.period_doubled),
            "flip_unstable": bool(self.flip_unstable),
        }
        for k in METRIC_KEYS:
            d[k] = _num(getattr(self, k))
        d["cost_of_transport"] = _num(self.cost_of_transport)
        d["floquet"] = [[float(z.real), float(z.imag)] for z in self.floquet]
        d["state"] = None if self.state is None else [float(v) for v in self.state]
        d["residual"] = _num(self.residual)
        d["iterations"] = int(self.iterations)
        d["continued"] = bool(self.continued)
        d["message"] = self.message
        d["period2"] = None if self.period2 is None else self.period2.as_dict()
        if nested:
            d["gaits"] = [dict(e.as_dict(nested=False), primary=e is self) for e in self.gaits]
        return d


METRIC_KEYS = tuple(k for k, v in vars(Gait).items() if isinstance(v, _StepMetric))
"""The names of Gait's step metrics, in declaration order (the keys of ``bentknee gait
--json`` between the flags and cost_of_transport)."""


def _num(v: float):
    v = float(v)
    return v if math.isfinite(v) else None


# --------------------------------------------------------------------------------------------
def double_support_state(params: WalkerParams, theta1: float, rates: Sequence[float] = (0, 0, 0),
                         alpha_swing: Optional[float] = None) -> np.ndarray:
    """A post-impact state with the support leg at theta1 [rad] and the swing foot on the ground
    behind it, its knee at flexion alpha_swing [rad] (default: the params' alpha)."""
    a_sup = params.alpha_rad
    a_sw = a_sup if alpha_swing is None else alpha_swing
    _, bs, bt = bend_offsets(params.thigh_length, params.shank_length, a_sup)
    _, bs_w, bt_w = bend_offsets(params.thigh_length, params.shank_length, a_sw)
    p = params.to_array()

    def height(chord_angle):
        q = np.array([theta1, chord_angle + bt_w, chord_angle - bs_w])
        return swing_foot(q, np.zeros(3), p, bs, bt)[0]

    # The trailing root: the first sign change scanning forward from far behind (the other
    # root is where the swing leg would coincide with the support leg).
    grid = np.linspace(-1.5, 0.5, 401)
    hs = [height(c) for c in grid]
    for i in range(len(grid) - 1):
        if hs[i] > 0.0 >= hs[i + 1]:
            c = brentq(height, grid[i], grid[i + 1], xtol=1e-15)
            break
    else:
        raise ValueError(f"no double-support posture with theta1 = {theta1}")
    return np.array([theta1, c + bt_w, c - bs_w, *rates], dtype=float)


def initial_guess(params: WalkerParams) -> np.ndarray:
    """The default walker's gait, with the swing leg re-posed on the ground for this walker's
    geometry and the rates scaled by sqrt(g / leg length)."""
    scale = math.sqrt((params.gravity / params.leg_length)
                      / (_SEED_PARAMS.gravity / _SEED_PARAMS.leg_length))
    rates = np.asarray(_SEED_STATE[3:]) * scale
    try:
        return double_support_state(params, _SEED_STATE[0], rates)
    except ValueError:
        return np.array(_SEED_STATE, dtype=float)


class StepMap:
    """The step-to-step map of a walker, on the map coordinates x."""

    def __init__(self, params: WalkerParams, method: str = GAIT.method, dt: float = GAIT.dt,
                 tol: float = GAIT.tol, ankle: Optional[AnkleTorque] = None):
        self.params = params
        self.ankle = AnkleTorque() if ankle is None else ankle
        self.method, self.dt, self.tol = method, dt, tol
        self.locked = params.knees == "locked"
        self.alpha = params.alpha_rad
        self.walker = Walker(params, _SEED_STATE, method=method, dt=dt, tol=tol)

    def to_state(self, x: np.ndarray) -> np.ndarray:
        if self.locked:
            return np.array([x[0], x[1], x[1] - self.alpha, x[2], x[3], x[3]])
        return np.asarray(x, float)

    def to_x(self, state: np.ndarray) -> np.ndarray:
        s = np.asarray(state, float)
        return np.array([s[0], s[1], s[3], s[4]]) if self.locked else s.copy()

    def __call__(self, x: np.ndarray, trajectory: bool = False) -> tuple[Optional[np.ndarray], StepResult]:
        self.walker.reset(self.to_state(x))
        r = self.walker.step(ankle=self.ankle, trajectory=trajectory)
        if r.fall is not None:
            return None, r
        return self.to_x(r.state), r

    def iterate(self, x: np.ndarray, n: int) -> Optional[np.ndarray]:
        for _ in range(n):
            x, _ = self(x)
            if x is None:
                return None
        return x

    def jacobian(self, x: np.ndarray, n: int = 1, eps: float = 1e-6) -> Optional[np.ndarray]:
        """Central-difference Jacobian of the n-times applied map."""
        m = x.size
        J = np.empty((m, m))
        for j in range(m):
            d = np.zeros(m)
            d[j] = eps * max(1.0, abs(x[j]))
            xp = self.iterate(x + d, n)
            xm = self.iterate(x - d, n)
            if xp is None or xm is None:
                return None
            J[:, j] = (xp - xm) / (2.0 * d[j])
        return J


def _newton(smap: StepMap, x: np.ndarray, n: int = 1, max_iter: int = 25, tol: float = 1e-10):
    """Fixed point of the n-times applied map; returns (x, jacobian, residual, iterations)."""
    res = math.inf
    J = None
    for it in range(1, max_iter + 1):
        fx = smap.iterate(x, n)
        if fx is None:
            return None, None, math.inf, it
        r = fx - x
        res = float(np.max(np.abs(r)))
        J = smap.jacobian(x, n)
        if J is None:
            return None, None, math.inf, it
        if res < tol:
            return x, J, res, it
        try:
            dx = np.linalg.solve(J - np.eye(x.size), -r)
        except np.linalg.LinAlgError:
            return None, None, math.inf, it
        # Backtrack until the residual falls (a full step may leave the walking region).
        lam = 1.0
        while lam > 1e-3:
            xn = x + lam * dx
            fn = smap.iterate(xn, n)
            if fn is not None and np.max(np.abs(fn - xn)) < res:
                break
            lam *= 0.5
        else:
            return None, None, res, it
        x = xn
    return (x, J, res, max_iter) if res < 1e-7 else (None, None, res, max_iter)


def _attractor_start(smap: StepMap, x: np.ndarray, n_steps: int = 40) -> Optional[np.ndarray]:
    """Walk forward from x; the last state, or None on a fall."""
    return smap.iterate(x, n_steps)


def _period2(smap: StepMap, x1: np.ndarray, J1: np.ndarray) -> Optional[Period2Gait]:
    vals, vecs = np.linalg.eig(J1)
    i = int(np.argmin(vals.real))
    v = np.real(vecs[:, i])
    starts = []
    # Forward simulation from a perturbed period-1 gait settles on a stable 2-cycle if there is
    # one; the flip eigenvector gives Newton a start when the transient falls.
    for sgn in (1.0, -1.0):
        xs = _attractor_start(smap, x1 + sgn * 1e-3 * v, 60)
        if xs is not None:
            starts.append(xs)
    for eps in (1e-2, 3e-2):
        starts.append(x1 + eps * v)
    for s in starts:
        x2, J2, res, _ = _newton(smap, s, n=2)
        if x2 is None or np.max(np.abs(x2 - x1)) < 1e-6:
            continue
        xb, ra = smap(x2)
        _, rb = smap(xb)
        fl = _sorted(np.linalg.eigvals(J2))
        # The two steps as one: their lengths, periods and energies summed.
        m = step_metrics(ra.step_length + rb.step_length, ra.period + rb.period,
                         ra.input_power * ra.period + rb.input_power * rb.period,
                         ra.mechanical_power * ra.period + rb.mechanical_power * rb.period,
                         smap.params.total_mass * smap.params.gravity,
                         min(ra.min_clearance, rb.min_clearance))
        return Period2Gait(states=(smap.to_state(x2), smap.to_state(xb)), floquet=fl,
                           stable=bool(np.all(np.abs(fl) < 1.0)), steps=(ra, rb),
                           step_lengths=(ra.step_length, rb.step_length),
                           periods=(ra.period, rb.period), speed=m["speed"],
                           input_power=m["input_power"],
                           mechanical_power=m["mechanical_power"],
                           specific_cost=m["specific_cost"], min_clearance=m["min_clearance"])
    return None


def _sorted(vals: np.ndarray) -> np.ndarray:
    return vals[np.argsort(-np.abs(vals), kind="stable")]


SELECT = ("attractor", "nearest")
WALK_STEPS = 60
"""Steps a walk from a start may take to settle before Newton takes over anyway."""
SETTLED = 1e-3
"""A walk has settled when one step moves the map coordinates less than this (Newton from there
converges in a few iterations, to the gait the walk approaches)."""
NEAR_STABLE = 1e-3
"""A walk that comes this close to a stable gait already found is in its basin: it stops."""
NEAR_CYCLE = 1e-2
"""A settled walk (or a 2-cycle's mean, off the flip-unstable fixed point it circles by about
the square of the cycle's amplitude) this close to a gait already found is that gait."""
SAME_GAIT = 1e-6
"""Two fixed points closer than this (relative, map coordinates) are one gait."""


def spread_starts(params: WalkerParams, state: np.ndarray) -> list[np.ndarray]:
    """Post-impact states around a start, for the attractor search: the support leg 20% less
    and 20% more inclined, and the support leg's rate 10% lower and higher, each with the swing
    foot re-posed on the ground (starts with no double-support posture are left out)."""
    s = np.asarray(state, float)
    out = []
    for f_theta, f_rate in ((0.8, 1.0), (1.2, 1.0), (1.0, 0.9), (1.0, 1.1)):
        rates = s[3:].copy()
        rates[0] *= f_rate
        try:
            out.append(double_support_state(params, s[0] * f_theta, rates))
        except ValueError:
            continue
    return out


def _settle(smap: StepMap, x: np.ndarray, stable: list, known: list = ()
            ) -> tuple[str, Optional[np.ndarray]]:
    """Walk forward from x: ('fall', None), ('known', None) on nearing a gait of stable, or
    ('settled', state) once a step moves the state less than SETTLED (or after WALK_STEPS).
    A walk that settles on a 2-cycle instead (two steps move it less than SETTLED) returns
    the mean of its two states, where Newton finds the flip-unstable gait between them. A
    settled state within NEAR_CYCLE of a gait of known (a 2-cycle's mean: within the larger of
    that and the cycle's half-amplitude) gives ('known', None): Newton would find that gait
    again."""
    before = None
    for _ in range(WALK_STEPS):
        xn, _ = smap(x)
        if xn is None:
            return "fall", None
        if any(np.max(np.abs(xn - xs)) < NEAR_STABLE for xs in stable):
            return "known", None
        if np.max(np.abs(xn - x)) < SETTLED:
            settled, near = xn, NEAR_CYCLE
        elif before is not None and np.max(np.abs(xn - before)) < SETTLED:
            # The cycle circles a gait within its own amplitude.
            settled, near = 0.5 * (xn + x), max(NEAR_CYCLE, 0.5 * np.max(np.abs(xn - x)))
        else:
            before, x = x, xn
            continue
        if any(np.max(np.abs(settled - xk)) < near for xk in known):
            return "known", None
        return "settled", settled
    return "settled", x


def _is_stable(J: np.ndarray) -> bool:
    return bool(np.all(np.abs(np.linalg.eigvals(J)) < 1.0))


def _nearest(smap: StepMap, x0: np.ndarray) -> list:
    """Newton from x0, else from where a walk of 30 steps from x0 ends: [fixed point] or []."""
    x, J, res, it = _newton(smap, x0)
    if x is None:
        # Walking forward first brings a poor guess nearer to a stable gait.
        xw = _attractor_start(smap, x0, 30)
        if xw is not None:
            x, J, res, it = _newton(smap, xw)
    return [] if x is None else [(x, J, res, it, False)]


def _attractors(smap: StepMap, x0: np.ndarray, starts: list) -> list:
    """Every distinct fixed point found by Newton from x0 and from where walks from x0 and the
    other starts settle (a walk stops early when it nears a stable one already found)."""
    found = []

    def add(r):
        x, J, res, it = r
        if x is None:
            return
        if any(np.max(np.abs(x - f[0]) / np.maximum(1.0, np.abs(x))) < SAME_GAIT
               for f in found):
            return
        found.append((x, J, res, it, False))

    add(_newton(smap, x0))
    for s in [x0] + starts:
        status, xs = _settle(smap, s, [f[0] for f in found if _is_stable(f[1])],
                             [f[0] for f in found])
        if status == "settled":
            add(_newton(smap, xs))
    return found


def _plain_starts(smap: StepMap, starts: list) -> list:
    """The first fixed point Newton finds from the starts in turn: [fixed point] or []."""
    for s in starts:
        x, J, res, it = _newton(smap, s)
        if x is not None:
            return [(x, J, res, it, False)]
    return []


def find_gait(params: Optional[WalkerParams] = None, guess: Optional[Sequence[float]] = None, *,
              method: str = GAIT.method, dt: float = GAIT.dt, tol: float = GAIT.tol,
              continuation: bool = True, period2: bool = True,
              ankle: Optional[AnkleTorque] = None, select: Optional[str] = None) -> Gait:
    """The period-1 gait of a walker (and its period-2 gait when that one is flip-unstable).

    guess: a post-impact state to start from (default: :func:`initial_guess`). select:
    'attractor' walks forward from the start and from :func:`spread_starts` and runs Newton
    from where the walker settles and from the start; the gait returned is the stable one
    (the fastest of several), else one whose period-2 gait is stable, else the unstable one
    nearest the start. When that finds none, continuation (below), then Newton from the
    spread starts. 'nearest' runs Newton from the start only (from a 30-step walk's end if
    that fails): the gait nearest the start, the branch a caller following gaits pins. The
    default is 'attractor' unless a guess or continuation=False asks for a local solve.
    ``Gait.gaits`` lists every distinct gait found. method/dt/tol: the integrator of the step map ('rk4' on
    the fixed 1 ms grid keeps the map exactly smooth; 'dopri5' is adaptive). ankle: the
    support leg's ankle-torque profile, the same every step (default none); a constant
    action of BentKneeWalker-v0 is params.k = its gain, params.alpha = its lock angle (the
    next step's bend) and ankle = ``AnkleTorque.pulse`` of its kick.
    """
    params = WalkerParams() if params is None else params
    ankle = AnkleTorque() if ankle is None else ankle
    if not isinstance(ankle, AnkleTorque):
        raise ValueError(f"ankle must be an AnkleTorque, got {ankle!r}")
    if select is None:
        select = "attractor" if guess is None and continuation else "nearest"
    if select not in SELECT:
        raise ValueError(f"select must be one of {SELECT}, got {select!r}")
    smap = StepMap(params, method=method, dt=dt, tol=tol, ankle=ankle)
    start = initial_guess(params) if guess is None else np.asarray(guess, float)
    x0 = smap.to_x(start)
    spread = [smap.to_x(s) for s in spread_starts(params, start)] if select == "attractor" \
        else []
    found = _attractors(smap, x0, spread) if select == "attractor" else _nearest(smap, x0)
    if not found and continuation and guess is None:
        best = _continue(params, smap) if ankle.is_zero else _continue_kick(params, smap)
        found = [] if best is None else [best]
    if not found:
        found = _plain_starts(smap, spread)
    if not found:
        return Gait(params=params, found=False, ankle=ankle,
                    message="Newton's method did not converge"
                    + (" (continuation from the default walker failed too)" if continuation
                       else ""))
    gaits, jac = [], {}
    for x, J, res, it, continued in found:
        fl = _sorted(np.linalg.eigvals(J))
        _, step = smap(x)
        g = Gait(params=params, found=True, state=smap.to_state(x), floquet=fl,
                 stable=bool(np.all(np.abs(fl) < 1.0)), step=step, residual=res,
                 iterations=it, continued=continued, ankle=ankle)
        gaits.append(g)
        jac[id(g)] = (x, J)
    primary = _select(gaits, jac, smap, x0, period2)
    if period2 and primary.flip_unstable and primary.period2 is None:
        primary.period2 = _period2(smap, *jac[id(primary)])
    primary.gaits = gaits
    return primary


def _select(gaits: list, jac: dict, smap: StepMap, x0: np.ndarray, period2: bool) -> Gait:
    """The stable gait (the fastest of several), else the flip-unstable one nearest x0 whose
    period-2 gait is stable (searched when period2), else the gait nearest x0."""
    stable = [g for g in gaits if g.stable]
    if stable:
        return max(stable, key=lambda g: g.speed)
    by_distance = sorted(gaits, key=lambda g: float(np.max(np.abs(jac[id(g)][0] - x0))))
    if period2 and len(gaits) > 1:
        for g in by_distance:
            if g.flip_unstable:
                g.period2 = _period2(smap, *jac[id(g)])
                if g.period2 is not None and g.period2.stable:
                    return g
    return by_distance[0]


_CONTINUOUS_FIELDS = [f.name for f in dataclasses.fields(WalkerParams)
                      if f.type in ("float", float)]


def _follow(make_map, x, total_it: int = 0, max_halvings: int = 6):
    """Follow a fixed point along s = 0 .. 1 of the maps make_map(s), x a fixed point of
    make_map(0); the step in s halves when Newton fails. (x, J, res, iterations, True) at s = 1,
    or None."""
    s, ds = 0.0, 0.125
    J = res = None
    while s < 1.0:
        s_new = min(1.0, s + ds)
        try:
            m = make_map(s_new)
        except ValueError:
            return None
        xn, Jn, rn, itn = _newton(m, x)
        total_it += itn
        if xn is None:
            ds *= 0.5
            if ds < 0.125 / 2 ** max_halvings:
                return None
            continue
        x, J, res = xn, Jn, rn
        s = s_new
        ds = min(0.25, ds * 1.5)
    return x, J, res, total_it, True


def _continue(params: WalkerParams, smap: StepMap, max_halvings: int = 6):
    """Follow the default walker's gait along params(s) = default + s (params - default)."""
    start = _SEED_PARAMS.replace(knees=params.knees,
                                 hip_torque_after_lock=params.hip_torque_after_lock)
    s_map = StepMap(start, method=smap.method, dt=smap.dt, tol=smap.tol)
    x, J, res, it = _newton(s_map, s_map.to_x(np.array(_SEED_STATE)))
    if x is None:
        return None
    a = {f: getattr(start, f) for f in _CONTINUOUS_FIELDS}
    b = {f: getattr(params, f) for f in _CONTINUOUS_FIELDS}

    def make_map(s):
        if s >= 1.0:
            return smap
        pr = params.replace(**{f: a[f] + s * (b[f] - a[f]) for f in _CONTINUOUS_FIELDS})
        return StepMap(pr, method=smap.method, dt=smap.dt, tol=smap.tol)

    return _follow(make_map, x, it, max_halvings)


# Onset [s] at which the amplitude is raised when raising it at the requested onset fails: an
# early push, which the gaits of the hints in the kick's design tolerate best.
_REFERENCE_ONSET = 0.05


def _continue_kick(params: WalkerParams, smap: StepMap):
    """Follow the walker's kick-free gait along its kick: the amplitude of each piece of the
    profile up from 0 (at the requested timing, else at an early onset, then the onset moved
    to the requested one)."""
    free = find_gait(params, method=smap.method, dt=smap.dt, tol=smap.tol, period2=False)
    if not free.found:
        return None
    x0 = smap.to_x(free.state)
    prof = smap.ankle

    def scaled(times, s):
        return StepMap(params, method=smap.method, dt=smap.dt, tol=smap.tol,
                       ankle=AnkleTorque(times, tuple(s * v for v in prof.values)))

    r = _follow(lambda s: scaled(prof.times, s) if s < 1.0 else smap, x0, free.iterations)
    if r is not None or len(prof.times) != 3:
        return r
    # A pulse (0, onset, onset + duration): raise it at the reference onset, then move it.
    onset, end = prof.times[1], prof.times[2]
    ref = (0.0, _REFERENCE_ONSET, _REFERENCE_ONSET + end - onset)
    r = _follow(lambda s: scaled(ref, s), x0, free.iterations)
    if r is None:
        return None
    x, _, _, it, _ = r

    def moved(s):
        if s >= 1.0:
            return smap
        o = ref[1] + s * (onset - ref[1])
        return StepMap(params, method=smap.method, dt=smap.dt, tol=smap.tol,
                       ankle=AnkleTorque((0.0, o, o + end - onset), prof.values))

    return _follow(moved, x, it)


def simulate(params: WalkerParams, n_steps: int, state: Optional[Sequence[float]] = None, *,
             method: str = "dopri5", dt: float = 1e-3, tol: float = 1e-10,
             trajectory: bool = False) -> list[StepResult]:
    """Walk n_steps steps from a post-impact state (default: the walker's gait, found by
    :func:`find_gait`, or its initial guess if none is found). Stops early at a fall; the last
    result then carries the reason."""
    if isinstance(n_steps, bool) or not isinstance(n_steps, (int, np.integer)) or n_steps < 1:
        raise ValueError(f"n_steps must be an integer >= 1, got {n_steps!r}")
    if state is None:
        g = find_gait(params)
        state = g.state if g.found else initial_guess(params)
    w = Walker(params, state, method=method, dt=dt, tol=tol)
    results = []
    for _ in range(int(n_steps)):
        r = w.step(trajectory=trajectory)
        results.append(r)
        if r.fall is not None:
            break
    return results
