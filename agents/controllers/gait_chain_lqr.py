"""Linear step-to-step feedback along a chain of constant-action gaits: a NON-learned controller.

The fastest constant action of BentKneeWalker-v0 (agents/best_fixed.json's ``ceiling``, 1.33
m/s) walks an unstable period-1 gait: a deviation grows by its largest Floquet multiplier (2.45)
every step, so the constant action alone falls within a few steps of any noise. The v0
observation is the whole post-impact state and the support bend, so a controller can close the
loop on the step map

    x_{n+1} = F(x_n, a_n),   x = (theta1, theta2, theta3, dtheta1, dtheta2, dtheta3, alpha).

This module linearises F at a gait (x*, a*) by central finite differences through the env itself
(``reset(options={"state", "alpha"})`` and one ``step``: the same integrator, action map and
clipping a policy meets), x_{n+1} - x* ~ A (x_n - x*) + B (a_n - a*), and takes the discrete
LQR gain K of (A, B) (``scipy.linalg.solve_discrete_are``): a = clip(a* - K (x - x*), -1, 1).
Only action components inside the box feed back (:func:`feedback_inputs`): the ceiling's kick
torque and lock angle sit on faces of the box, where clipping would remove half of any
feedback; its hip gain k, kick onset and duration are interior, and they suffice.

From the benchmark's common start (the paper's gait, 0.49 m/s) one linear law at the ceiling
is far outside its region: it scuffs on the first step. So the controller is a chain of gaits
from the paper's to the ceiling's (:data:`WAYPOINTS`, each gait continued from the previous
one by agents.controllers.frontier's marching), each with its own LQR gain, and a rule that climbs it: take
the gait nearest to the observed state (weighted distance), and apply the law of the gait
``lookahead`` links further up the chain (the last gait's when that is past the end), or, at
the two gaits :data:`JUMPS` names, much further: from the paper's gait to gait 9's law, and
from gait 9 to the top's, so that it is on the top's law from the third step. On the chain's
top gait the rule applies the top's law: there it is plain LQR.

It is a model-based baseline designed from the simulator (its Jacobians and gaits), not
learned: the benchmark's rows "linear feedback along gaits" (from the common start) and
"linear feedback, on its own gait" (started on the ceiling's gait plus the reset noise), the
strongest non-learned controllers compared there. :class:`CloneFeedback` initialises a PPO
policy from it (behaviour cloning), so a policy trained that way is initialised from a
controller designed from the model: docs/training.md says so.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

from agents.controllers.fixed import load_best_fixed, own_gait_start
from agents.evaluation.episodes import make_env
from agents.paths import BEST_FIXED_PATH
from bentknee_gym.progress import Ticker

N_OBS = 7
ACTION_NAMES = ("k", "alpha_lock", "kick_torque", "kick_onset", "kick_duration")
NAME = "linear feedback along gaits"
NAME_OWN = "linear feedback, on its own gait"
Q_DIAG = (1.0, 1.0, 1.0, 0.01, 0.01, 0.01, 1.0)
"""LQR state weights: angles [rad] 1, rates [rad/s] 0.01 (they are some 10x larger)."""
R_WEIGHT = 0.01
"""LQR action weight (action units): large gains are allowed, clipping bounds them."""
INTERIOR = 0.98
"""An action component feeds back where |a*| < INTERIOR (clear of the box's faces)."""
DISTANCE_WEIGHTS = (1.0, 1.0, 1.0, 0.1, 0.1, 0.1, 1.0)
"""Weights of the nearest-gait distance: angles and alpha [rad] 1, rates [rad/s] 0.1."""
LOOKAHEAD = 3
"""Links up the chain from the nearest gait to the gait whose law acts. Measured from the
common start (the benchmark's first 10 nominal episodes, LINKS (10, 10, 1), top 0.97): 1 climbs
slowly (1.046 m/s), 2 gives 1.165, 3 1.206, all without a fall; 4 and 5 fall in every
episode."""
JUMPS = {0: 9, 9: 21}
"""Exceptions to the LOOKAHEAD rule, nearest gait -> the gait whose law acts: from the paper's
gait straight to the law of gait 9 (kick torque 0.9 of the ceiling's), and from gait 9 to the
top's. A uniform lookahead of 4 or more falls; these two jumps do not, and they shorten the
climb from some 7 steps to 3. Found by :func:`search_jumps` (``python -m agents.controllers.gait_chain_lqr
--jumps``) for this chain (LINKS, TOP_LOCK): a coordinate search over each gait's acting law
for the slowest of 3 nominal episodes and 4 with action noise of std 0.003 (so that a policy
cloned from it, never exact, does not fall off the climb)."""
WAYPOINTS = ("lock angle to the walker's alpha", "kick torque to 0", "the paper's action")
"""The chain from the ceiling down: its lock angle to the walker's alpha (10 deg), then its
kick torque to 0, then every component to the paper's action (LINKS), reversed. (The
straight segment from own_gait to the ceiling has no continuous branch of gaits.)"""


def reset_to(env, x: Sequence[float]) -> None:
    """Put env's walker on the post-impact state x (6 values and alpha [rad]), no noise."""
    env.unwrapped.reset(options={"state": [float(v) for v in x[:6]],
                                 "alpha": math.degrees(float(x[6]))})


def step_map(env, x: Sequence[float], action: Sequence[float]) -> tuple[np.ndarray, bool]:
    """One walking step of env from x (6 state values and alpha [rad]) with `action`: the next
    x in float64 (the simulator's state, not the float32 observation) and whether it fell."""
    from bentknee_gym.simulator import HS_ALPHA

    u = env.unwrapped
    reset_to(env, x)
    terminated = u.step(np.asarray(action, dtype=np.float64))[2]
    return np.array([*u._hs[:6], u._hs[HS_ALPHA]], dtype=np.float64), bool(terminated)


def linearise(env, x_star, a_star, eps_x: float = 1e-5, eps_a: float = 1e-4):
    """(A, B, F(x*, a*)) of the env's step map: central differences in each of the 7 state and
    5 action coordinates (steps eps_x [rad, rad/s] and eps_a [action units]; one-sided for an
    action on a face of the box: the chain's top has its kick torque there)."""
    x0 = np.asarray(x_star, dtype=np.float64)
    a0 = np.asarray(a_star, dtype=np.float64)
    x1, fell = step_map(env, x0, a0)
    if fell:
        raise ValueError("the step from x_star with a_star falls: not a gait")
    A = np.zeros((N_OBS, N_OBS))
    B = np.zeros((N_OBS, a0.size))
    for j in range(N_OBS):
        d = np.zeros(N_OBS)
        d[j] = eps_x
        A[:, j] = (step_map(env, x0 + d, a0)[0] - step_map(env, x0 - d, a0)[0]) / (2 * eps_x)
    for j in range(a0.size):
        # one-sided at a face of the box (the env clips the side beyond it)
        hi = min(a0[j] + eps_a, 1.0)
        lo = max(a0[j] - eps_a, -1.0)
        up, dn = a0.copy(), a0.copy()
        up[j], dn[j] = hi, lo
        B[:, j] = (step_map(env, x0, up)[0] - step_map(env, x0, dn)[0]) / (hi - lo)
    return A, B, x1


def lqr_gain(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Discrete LQR: the K minimising sum x'Qx + u'Ru for x+ = A x + B u, u = -K x."""
    from scipy.linalg import solve_discrete_are

    P = solve_discrete_are(A, B, Q, R)
    return np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)


def feedback_inputs(a_star: Sequence[float]) -> list[int]:
    """The action components that feed back at a*: with a kick, the interior ones among k and
    the kick's torque, onset and duration (the lock angle sets the next alpha, a state, and
    with it the chain's nearest-gait rule would chase its own input); without a kick (torque
    0: onset and duration do nothing) k, the lock angle and the torque."""
    a = np.asarray(a_star)
    if a[2] == 0.0:
        return [0, 1, 2]
    return [i for i in (0, 2, 3, 4) if abs(a[i]) < INTERIOR]


def gait_gain(env, x_star, a_star) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(K (5 x 7, zero rows for the components held at a*), A, B) at one gait."""
    A, B, _ = linearise(env, x_star, a_star)
    idx = feedback_inputs(a_star)
    K = np.zeros((len(a_star), N_OBS))
    K[idx] = lqr_gain(A, B[:, idx], np.diag(Q_DIAG), R_WEIGHT * np.eye(len(idx)))
    return K, A, B


TOP_LOCK = 0.985
"""The chain's top: the ceiling's action with the lock angle action at 0.985 (19.85 deg, the
ceiling's 19.96), its gait 1.304 m/s. Nearer the ceiling the gait is fragile in a way no
linear law mends (its episodes end in scuffs, the swing foot touching the ground before its
knee locks): on the ceiling itself (lock action 0.996) the LQR loses 8 of 20 episodes from
its own gait plus the reset noise, and all 20 with action noise of std 0.003; at 0.99 it
loses 11 of 20 with noise 0.003; at 0.985 1 of 20 with 0.003 and 19 with 0.01; at 0.98 none
with 0.003 and 13 of 20 with 0.01; at 0.97 none with 0.003 and 3 of 20 with 0.01. Slower tops
survive pushes better (20 episodes at 0.4 N s: 1 survives at 0.985 and 0.98, 4 at 0.97, 10
at 0.94, 17 at 0.90). ``python -m agents.controllers.gait_chain_lqr --tops`` measures it (:func:`top_survival`).
The top was 0.97 (1.274 m/s) until the JUMPS shortened the climb: with them (each top's own,
searched), 0.97 walks 1.247 m/s from the common start, 0.98 1.263, 0.985 1.267, 0.99 1.281
but falls under action noise of 0.003 (docs/benchmark.md)."""
LINKS = (10, 10, 1)
"""Links of the chain's three segments (see WAYPOINTS): the last, the hip gain and kick timing
moved to the paper's with the kick off, changes the gait little (0.491 m/s all along) and a
link there only slows the climb."""


def gait_chain(env, path=BEST_FIXED_PATH, top_lock: float = TOP_LOCK,
               links: Sequence[int] = LINKS) -> list[tuple[np.ndarray, list]]:
    """(action, post-impact state) of the chain's gaits, from the paper's to the top, solved
    on agents.controllers.frontier's step map (RK4) by marching (see WAYPOINTS and TOP_LOCK)."""
    from agents.controllers.frontier import GaitOracle

    ce = load_best_fixed(path)["ceiling"]
    oracle = GaitOracle(env)
    p = oracle.solve(ce["action"], ce["state"])
    top = np.array(ce["action"], dtype=np.float64)
    top[1] = top_lock
    p = None if p is None else oracle.reach(p, top)
    if p is None:
        raise ValueError(f"the ceiling's gait of {path} (or the chain's top) is not found "
                         f"again; regenerate it")
    a0 = np.asarray(env.unwrapped.baseline_action(), dtype=np.float64)
    w1 = p.action.copy()
    w1[1] = a0[1]
    w2 = w1.copy()
    w2[2] = a0[2]
    pts = [p]
    for w, n in zip((w1, w2, a0), links):
        start = pts[-1].action.copy()
        for s in np.linspace(0.0, 1.0, n + 1)[1:]:
            q = oracle.reach(pts[-1], start + s * (w - start))
            if q is None:
                raise ValueError(f"the chain of gaits breaks at "
                                 f"{np.round(start + s * (w - start), 3).tolist()}")
            pts.append(q)
    return [(q.action.copy(), q.gait.state.tolist()) for q in pts[::-1]]


def chain_laws(n: int, lookahead: int = LOOKAHEAD, jumps: Optional[dict] = None) -> np.ndarray:
    """laws[j]: the gait whose law acts when gait j of a chain of n is the nearest,
    min(j + lookahead, n - 1) but where `jumps` ({nearest: acting}) says otherwise."""
    laws = np.minimum(np.arange(n) + int(lookahead), n - 1)
    for j, t in (jumps or {}).items():
        if not (0 <= int(j) < n and int(j) <= int(t) < n):
            raise ValueError(f"jumps must map a gait j to a gait t with 0 <= j <= t < {n}, "
                             f"got {j} -> {t}")
        laws[int(j)] = int(t)
    return laws


class GaitChainFeedback:
    """a = clip(A*_t - K_t (x - X*_t), -1, 1), t = laws[nearest gait] (by default
    min(nearest + lookahead, last)): SB3's predict() interface, one observation or a batch.
    Not learned (see the module)."""

    def __init__(self, X, A, K, speeds=None, lookahead: int = LOOKAHEAD, name: str = NAME,
                 reset_options: Optional[dict] = None, laws: Optional[Sequence[int]] = None):
        self.X = np.asarray(X, dtype=np.float64)
        self.A = np.asarray(A, dtype=np.float64)
        self.K = np.asarray(K, dtype=np.float64)
        self.speeds = None if speeds is None else np.asarray(speeds, dtype=np.float64)
        self.lookahead = int(lookahead)
        self.laws = chain_laws(len(self.X), self.lookahead) if laws is None else \
            np.asarray(laws, dtype=np.int64)
        if self.laws.shape != (len(self.X),) or np.any(self.laws < 0) \
                or np.any(self.laws >= len(self.X)):
            raise ValueError(f"laws must be {len(self.X)} gait indices in [0, {len(self.X) - 1}]")
        self.name = name
        self.reset_options = reset_options
        """env.reset options of this controller's episodes (None: the common start)."""
        self._w = np.asarray(DISTANCE_WEIGHTS)

    def target(self, x: np.ndarray) -> np.ndarray:
        """Index of the gait whose law acts, per row of x (n, 7)."""
        d = (((x[:, None, :] - self.X[None]) * self._w) ** 2).sum(-1)
        return self.laws[np.argmin(d, axis=1)]

    def action(self, observation) -> np.ndarray:
        x = np.asarray(observation, dtype=np.float64)
        xb = np.atleast_2d(x)
        t = self.target(xb)
        a = self.A[t] - np.einsum("nij,nj->ni", self.K[t], xb - self.X[t])
        a = np.clip(a, -1.0, 1.0)
        return a if x.ndim == 2 else a[0]

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        return self.action(observation).astype(np.float32), state

    def on_own_gait(self) -> "GaitChainFeedback":
        """The same controller, its episodes started on the chain's top (the ceiling's gait)
        plus the env's reset noise."""
        top = self.X[-1]
        return GaitChainFeedback(self.X, self.A, self.K, self.speeds, self.lookahead, NAME_OWN,
                                 {"gait": top[:6].tolist(), "alpha": math.degrees(top[6])},
                                 self.laws)

    def __repr__(self) -> str:
        base = chain_laws(len(self.X), self.lookahead)
        jumps = {j: int(t) for j, (t, b) in enumerate(zip(self.laws, base)) if t != b}
        return f"GaitChainFeedback({len(self.X)} gaits, lookahead {self.lookahead}, " \
               f"jumps {jumps})"


_CHAINS: dict = {}


def build(env=None, path=BEST_FIXED_PATH, lookahead: int = LOOKAHEAD,
          top_lock: float = TOP_LOCK, links: Sequence[int] = LINKS,
          jumps: Optional[dict] = None) -> GaitChainFeedback:
    """The controller: the chain's gaits re-solved with env's integrator (default: the
    benchmark's env, the env's default tolerance), their LQR gains, and the climbing rule
    (lookahead, and JUMPS for the default chain; jumps={} for none). A few seconds the first
    time; the chain is cached per process (and per path, top and links)."""
    key = (str(path), top_lock, tuple(links), None if env is None else id(env))
    if key not in _CHAINS:
        e = make_env() if env is None else env
        X, A, K, V = [], [], [], []
        for a, s in gait_chain(e, path, top_lock, links):
            start = own_gait_start({"action": a.tolist(), "state": s}, e)
            x = np.array([*start["gait"], math.radians(start["alpha"])])
            X.append(x)
            A.append(a)
            K.append(gait_gain(e, x, a)[0])
            e.unwrapped.reset(options={"state": start["gait"], "alpha": start["alpha"]})
            V.append(e.unwrapped.step(a)[4]["speed"])
        _CHAINS[key] = (np.array(X), np.array(A), np.array(K), np.array(V))
    if jumps is None:
        jumps = JUMPS if (top_lock, tuple(links)) == (TOP_LOCK, tuple(LINKS)) else {}
    laws = chain_laws(len(_CHAINS[key][0]), lookahead, jumps)
    return GaitChainFeedback(*_CHAINS[key], lookahead=lookahead, laws=laws)


class _Noisy:
    """A controller's action plus Gaussian noise of std sigma (its own generator, seeded):
    what a policy cloned from it, never exact, might do."""

    def __init__(self, ctrl: GaitChainFeedback, sigma: float, seed: int):
        self.ctrl, self.sigma = ctrl, float(sigma)
        self.rng = np.random.default_rng(seed)
        self.reset_options = ctrl.reset_options

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        a = self.ctrl.action(observation) + self.sigma * self.rng.standard_normal(5)
        return np.clip(a, -1.0, 1.0).astype(np.float32), state


def climb_score(ctrl: GaitChainFeedback, env, seeds: Sequence[int] = (1000, 1001, 1002),
                noisy_seeds: Sequence[int] = (1003, 1004, 1005, 1006),
                sigma: float = 0.003) -> float:
    """The slowest of the episodes from the common start (env.reset seeds `seeds`, and
    `noisy_seeds` with action noise of std sigma): speed over the 20 s, 0 for a fall."""
    from agents.evaluation.episodes import run_episode

    pols = [(ctrl, s) for s in seeds] + [(_Noisy(ctrl, sigma, k), s)
                                         for k, s in enumerate(noisy_seeds)]
    eps = [run_episode(env, p, s) for p, s in pols]
    return min(0.0 if e["fall"] is not None else float(e["speed"]) for e in eps)


def search_jumps(ctrl: GaitChainFeedback, env, sweeps: int = 2,
                 gaits: Optional[Sequence[int]] = None, verbose: bool = False,
                 **score_kw) -> tuple[dict, float]:
    """Coordinate search over the chain's laws (for each nearest gait j in `gaits`, default
    all, every acting gait t >= j) maximising :func:`climb_score`, from ctrl's laws; stops
    after `sweeps` passes or a pass that changes nothing. Returns (jumps, score): the laws
    that differ from the lookahead rule, and the score they reach."""
    n = len(ctrl.X)
    base = chain_laws(n, ctrl.lookahead)
    laws = ctrl.laws.copy()

    ticker = Ticker("jumps: climbs scored", enabled=verbose)

    def score(lw):
        ticker.tick()
        return climb_score(GaitChainFeedback(ctrl.X, ctrl.A, ctrl.K, ctrl.speeds,
                                             ctrl.lookahead, laws=lw), env, **score_kw)

    best = score(laws)
    for sweep in range(sweeps):
        changed = False
        for j in (range(n - 1) if gaits is None else gaits):
            for t in range(j, n):
                if t == laws[j]:
                    continue
                trial = laws.copy()
                trial[j] = t
                v = score(trial)
                if v > best + 1e-5:
                    best, laws, changed = v, trial, True
            if verbose:
                print(f"sweep {sweep}, gait {j}: laws {laws.tolist()}, {best:.4f} m/s",
                      flush=True)
        if not changed:
            break
    return {j: int(t) for j, t in enumerate(laws) if t != base[j]}, best


def top_start() -> dict:
    """env.reset options that start on the chain's top gait (its bend with it)."""
    return build().on_own_gait().reset_options


def feedback_baseline(start: str = "common") -> GaitChainFeedback:
    """The benchmark's rows: "common" (episodes start as everyone's) or "own" (on the
    ceiling's gait plus the reset noise)."""
    if start not in ("common", "own"):
        raise ValueError(f"start must be common or own, got {start!r}")
    c = build()
    return c if start == "common" else c.on_own_gait()


FRONT_TOPS = (0.95, 0.9, 0.85, 0.8, 0.7)
"""Slower tops of the chain (lock-angle actions below TOP_LOCK), for the front of speed against
robustness: a slower top leaves the kick and the lock angle room to answer a push (on the
tuning episodes, seeds 20000-20019: top 0.985 1.267 m/s and success 0.00 under pushes of 0.4
N s, 0.9 1.142 and 0.55, 0.7 1.068 and 1.00)."""


def front_baselines(tops: Sequence[float] = FRONT_TOPS) -> list[GaitChainFeedback]:
    """The controller with each of `tops` as its chain's top, from the common start, climbed by
    the lookahead rule alone (the JUMPS were searched for the default top only)."""
    out = []
    for t in tops:
        c = build(top_lock=t)
        c.name = f"{NAME}, top {t:g}"
        out.append(c)
    return out


# ------------------------------------------------------------------------------------------
# Period-2 schedules: does alternating two actions walk faster than the top's constant one?
# ------------------------------------------------------------------------------------------
def period2_gait(env, a1, a2, x0, tol: float = 1e-10, max_iter: int = 12):
    """The fixed point of the env's double step map x -> F(F(x, a1), a2) by Newton's method
    (central-difference Jacobian) from x0, and its speed (both steps' length over both
    periods) and largest multiplier: (x, speed, (speed1, speed2), multiplier) or None."""
    def f2(x):
        y, fell1 = step_map(env, x, a1)
        z, fell2 = step_map(env, y, a2)
        return z, fell1 or fell2

    x = np.asarray(x0, dtype=np.float64).copy()
    J = None
    for _ in range(max_iter):
        r, fell = f2(x)
        if fell:
            return None
        J = np.zeros((N_OBS, N_OBS))
        for j in range(N_OBS):
            d = np.zeros(N_OBS)
            d[j] = 1e-6
            J[:, j] = (f2(x + d)[0] - f2(x - d)[0]) / 2e-6
        if np.max(np.abs(r - x)) < tol:
            break
        # lstsq: the structural zero multipliers make J - I nearly singular in some directions
        x = x + np.linalg.lstsq(J - np.eye(N_OBS), x - r, rcond=None)[0]
    else:
        return None
    u = env.unwrapped
    u.reset(options={"state": x[:6].tolist(), "alpha": math.degrees(x[6])})
    i1, i2 = u.step(np.asarray(a1))[4], u.step(np.asarray(a2))[4]
    if i1["fall"] or i2["fall"]:
        return None
    v = (i1["step_length"] + i2["step_length"]) / (i1["period"] + i2["period"])
    return x, float(v), (float(i1["speed"]), float(i2["speed"])), \
        float(np.max(np.abs(np.linalg.eigvals(J))))


def period2_table(amplitudes: Sequence[float] = (0.02, 0.05, 0.1)) -> list[dict]:
    """a1 = a* + d e_i, a2 = a* - d e_i around the chain's top for each action component i
    and amplitude d: the period-2 gait's speed beside the top's own."""
    env = make_env()
    c = build(env)
    xs, a0 = c.X[-1], c.A[-1]
    rows = []
    for i, name in enumerate(ACTION_NAMES):
        for amp in amplitudes:
            d = np.zeros(len(a0))
            d[i] = amp
            r = period2_gait(env, np.clip(a0 + d, -1, 1), np.clip(a0 - d, -1, 1), xs)
            rows.append({"component": name, "amplitude": amp,
                         "speed": None if r is None else r[1],
                         "step_speeds": None if r is None else r[2],
                         "multiplier": None if r is None else r[3]})
    return rows


TOP_LOCKS = (0.996, 0.99, 0.985, 0.98, 0.97, 0.96, 0.94, 0.90)


def top_survival(top_lock: float, episodes: int = 20, noise: Sequence[float] = (0.003, 0.01),
                 push_impulse: float = 0.4) -> dict:
    """The LQR at the top gait of a chain with this lock action, started on that gait plus the
    reset noise (episode seeds 0..episodes-1): how many of the episodes walk to the end
    without action noise, with Gaussian action noise of each std (its own generator, seed 0),
    and under pushes of push_impulse [N s] (one per second)."""
    env = make_env()
    c = build(env, top_lock=top_lock, links=(0, 0, 0)).on_own_gait()

    def survivors(e, sigma, rng):
        ok = 0
        for seed in range(episodes):
            obs, _ = e.reset(seed=seed, options=c.reset_options)
            while True:
                a = c.action(obs) + sigma * rng.standard_normal(len(c.A[-1]))
                obs, _, term, trunc, info = e.step(np.clip(a, -1.0, 1.0))
                if term or trunc:
                    break
            ok += info["fall"] is None
        return ok

    out = {"top_lock": top_lock, "speed": float(c.speeds[-1]), "episodes": episodes,
           "clean": survivors(env, 0.0, np.random.default_rng(0))}
    for sigma in noise:
        out[f"noise {sigma:g}"] = survivors(env, sigma, np.random.default_rng(0))
    out[f"push {push_impulse:g} N s"] = survivors(
        make_env(push_rate=1.0, push_impulse=push_impulse), 0.0, np.random.default_rng(0))
    return out


def _main(argv: Optional[Sequence[str]]) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="python -m agents.controllers.gait_chain_lqr",
                                 description="The chain of gaits, its LQR gains, and period-2 "
                                             "schedules around its top.")
    ap.add_argument("--period2", action="store_true", help="also the period-2 table")
    ap.add_argument("--jumps", action="store_true",
                    help="search the climb's jumps again (a few minutes) and print them")
    ap.add_argument("--tops", action="store_true",
                    help="also how the LQR at tops nearer the ceiling survives noise and pushes")
    args = ap.parse_args(argv)
    env = make_env()
    c = build(env)
    print(f"{len(c.X)} gaits, lookahead {c.lookahead}")
    for j, (a, v) in enumerate(zip(c.A, c.speeds)):
        A, B, _ = linearise(env, c.X[j], a)
        op = np.max(np.abs(np.linalg.eigvals(A)))
        cl = np.max(np.abs(np.linalg.eigvals(A - B @ c.K[j])))
        print(f"{j:3d}: speed {v:.4f} m/s, open loop {op:.3f}, closed loop {cl:.3f}, "
              f"action {np.round(a, 3).tolist()}")
    print(f"jumps {JUMPS}: {climb_score(c, env):.4f} m/s; none: "
          f"{climb_score(build(env, jumps={}), env):.4f} m/s (the slowest of the climb's "
          f"3 nominal and 4 noisy episodes)")
    if args.jumps:
        jumps, v = search_jumps(build(env, jumps={}), env, verbose=True)
        print(f"jumps found: {jumps}, {v:.4f} m/s")
    if args.period2:
        print(f"period 1 at the top: {c.speeds[-1]:.4f} m/s")
        for r in period2_table():
            s = "no period-2 gait" if r["speed"] is None else (
                f"{r['speed']:.4f} m/s (steps {r['step_speeds'][0]:.4f}, "
                f"{r['step_speeds'][1]:.4f}), largest multiplier {r['multiplier']:.2f}")
            print(f"  {r['component']:>13} +-{r['amplitude']:.2f}: {s}")
    if args.tops:
        for lock in TOP_LOCKS:
            r = top_survival(lock)
            print("  " + ", ".join(f"{k} {v:.4f}" if isinstance(v, float) else f"{k} {v}"
                                   for k, v in r.items()), flush=True)
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    from bentknee_gym.cli import run_guarded

    return run_guarded("python -m agents.controllers.gait_chain_lqr", _main, argv)


if __name__ == "__main__":
    import sys

    sys.exit(main())
