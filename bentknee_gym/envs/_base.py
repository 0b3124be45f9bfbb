"""What both environments share: the walker and its gait, the episode's disturbances, the
starting state, the observation bounds, the reward, the controls of an action and the renderer.

The constructors follow Gymnasium's MuJoCo v5 environments: this base declares the options
common to both (the reward weights, the episode, the disturbances, the integrator, rendering,
and every WalkerParams field through ``**walker``); each environment declares only its own
(its action ranges, control_dt) and forwards the rest as ``**kwargs``. A keyword that is
neither is a TypeError naming it.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Optional

import gymnasium as gym
import numpy as np

from ..gait import double_support_state
from ..params import ALPHA_MAX_DEG, WalkerParams, bend_offsets, number
from ..simulator import RK4_DT_MAX, Walker
from ..solver import ENV
from ._config import choice, gait_state, walker_params
from ._disturbances import Disturbances
from ._kernels import repose

RENDER_FPS = 50


class WalkerEnvBase(gym.Env):
    """Base of BentKneeWalker-v0 and BentKneeWalkerContinuous-v0: the constructor arguments
    both take (their docstrings' Arguments tables; unknown keywords are a TypeError naming
    them), the reward, controls(), resets, bounds and rendering. A subclass sets CONTROLS and
    ``_amap`` (its action map) and forwards its **kwargs here."""

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": RENDER_FPS}
    CONTROLS: tuple[str, ...] = ()
    """Names of the physical controls of the action's entries, in order (as in ``info``)."""

    def __init__(self, params: Optional[WalkerParams] = None, *,
                 forward_reward_weight: float = 1.0, energy_cost_weight: float = 1.0,
                 fall_penalty: float = 0.0, max_sim_time: float = 20.0,
                 reset_noise_scale: float = 0.005, rate_limit: float = 50.0,
                 push_rate: float = 0.0, push_impulse: float = 0.0, ground_height: float = 0.0,
                 mass_fraction: float = 0.0, length_fraction: float = 0.0,
                 method: str = ENV.method, dt: float = ENV.dt, tol: float = ENV.tol,
                 render_mode: Optional[str] = None, render_width: int = 600,
                 render_height: int = 400, **walker: Any):
        self.params = walker_params(params, walker)
        self.forward_reward_weight = number("forward_reward_weight", forward_reward_weight)
        self.energy_cost_weight = number("energy_cost_weight", energy_cost_weight)
        self.fall_penalty = number("fall_penalty", fall_penalty)
        self.max_sim_time = number("max_sim_time", max_sim_time, 0.0, math.inf, lo_open=True,
                                   hi_open=True, unit="s")
        self.reset_noise_scale = number("reset_noise_scale", reset_noise_scale, 0.0, 0.5)
        self.rate_limit = number("rate_limit", rate_limit, 0.0, math.inf, lo_open=True,
                                 hi_open=True, unit="rad/s")
        self.set_disturbances(push_rate=push_rate, push_impulse=push_impulse,
                              ground_height=ground_height, mass_fraction=mass_fraction,
                              length_fraction=length_fraction)
        self.method = choice("method", method, ("rk4", "dopri5"))
        self.dt = number("dt", dt, 0.0, RK4_DT_MAX, lo_open=True, unit="s")
        self.tol = number("tol", tol, 0.0, 1e-2, lo_open=True)
        if render_mode is not None:
            choice("render_mode", render_mode, self.metadata["render_modes"])
        self.render_mode = render_mode
        self.render_width = int(number("render_width", render_width, 16, 8192))
        self.render_height = int(number("render_height", render_height, 16, 8192))

        self._gait, self.gait_found = gait_state(self.params)
        self._walker = Walker(self.params, self._gait, method=self.method, dt=self.dt,
                              tol=self.tol)
        self.episode_params = self.params
        """The walker of the current episode (differs from params when bodies are randomised)."""
        self._renderer = None
        self._n_strikes = 0
        self._last_speed = 0.0
        self._last_step_length = 0.0
        self._x = 0.0
        self._mg = self.params.total_mass * self.params.gravity
        self._hs = self._walker.hs  # what the env kernels take (and tests read)

    def set_disturbances(self, **disturbances: float) -> None:
        """Replace the disturbances (the constructor's push_rate, push_impulse, ground_height,
        mass_fraction, length_fraction; those not given are off) from the next reset on, so a
        wrapper or a curriculum can set them on an env it did not construct."""
        names = [f.name for f in dataclasses.fields(Disturbances)]
        unknown = sorted(set(disturbances) - set(names))
        if unknown:
            raise ValueError(f"unknown disturbance {unknown[0]!r}: the disturbances are "
                             f"{', '.join(names)}")
        self.disturbances = Disturbances(**disturbances)
        self._pushes = self.disturbances.pushes()
        self._ground = self.disturbances.ground()

    # Observation bounds --------------------------------------------------------------------
    def _state_bounds(self) -> tuple[list[float], list[float]]:
        """theta1..3 within +-pi [rad], rates within +-rate_limit [rad/s]."""
        lo = [-math.pi] * 3 + [-self.rate_limit] * 3
        return lo, [-v for v in lo]

    def _start_out_of_bounds(self) -> str:
        return (f"the starting state {np.round(self._walker.state, 4).tolist()} lies outside the "
                f"observation bounds (angles within +-pi rad, rates within +-rate_limit = "
                f"{self.rate_limit:g} rad/s): raise rate_limit")

    @staticmethod
    def _alpha_bounds() -> tuple[float, float]:
        return 0.0, math.radians(ALPHA_MAX_DEG)

    # Reset ---------------------------------------------------------------------------------
    def _reset_walker(self, seed: Optional[int], options: Optional[dict]) -> None:
        if options is not None and not isinstance(options, dict):
            raise ValueError(f"options must be a dict (e.g. {{'state': [...]}}) or None, got "
                             f"{options!r}")
        super().reset(seed=seed)
        rng = self.np_random
        params = self.disturbances.episode_params(self.params, rng)
        if params is not self._walker.params:
            self._walker = Walker(params, self._gait, method=self.method, dt=self.dt,
                                  tol=self.tol)
        self.episode_params = params
        self._hs = self._walker.hs
        alpha = self._start_alpha(params, options)
        self._walker.restart(self._start_state(params, rng, options, alpha), alpha)
        self._mg = params.total_mass * params.gravity
        self._pushes.reset(rng)
        self._ground.reset(rng, self._walker.support_contact)
        self._x = self._walker.hip_position
        self._n_strikes = 0
        self._last_speed = 0.0
        self._last_step_length = 0.0
        if self._renderer is not None:
            self._renderer.reset()

    def _start_alpha(self, params: WalkerParams, options: Optional[dict]) -> float:
        """The starting support knee's bend [rad]: options["alpha"] [deg] or the walker's."""
        if options and options.get("alpha") is not None:
            return math.radians(number("options['alpha']", options["alpha"], 0.0,
                                       ALPHA_MAX_DEG, unit="deg"))
        return params.alpha_rad

    def _checked_state(self, options: dict, key: str) -> np.ndarray:
        s = np.array(options[key], dtype=np.float64)  # a copy: the noise is added to it
        lo, hi = self._state_bounds()
        if s.shape != (6,) or not np.all(np.isfinite(s)) or np.any(s < lo) or np.any(s > hi):
            raise ValueError(f"options[{key!r}] must be 6 finite numbers (theta1, theta2, "
                             f"theta3 within +-pi rad, their rates within +-{self.rate_limit:g}"
                             f" rad/s), got {options[key]!r}")
        return s

    def _start_state(self, params: WalkerParams, rng: np.random.Generator,
                     options: Optional[dict], alpha: float) -> np.ndarray:
        if options and options.get("state") is not None:
            return self._checked_state(options, "state")
        # options["gait"]: another gait (a controller's own) in place of the walker's, with the
        # same reset noise drawn from the same generator.
        custom = bool(options) and options.get("gait") is not None
        s = self._checked_state(options, "gait") if custom else self._gait.copy()
        scale = self.reset_noise_scale
        if scale > 0.0:
            noise = rng.uniform(-scale, scale, size=4)
            s[0] += noise[0]
            s[3:] += noise[1:]
        if scale > 0.0 or params is not self.params:
            s[1], s[2] = self._swing_on_ground(params, s, alpha)
        return s

    def _swing_on_ground(self, params: WalkerParams, s: np.ndarray,
                         alpha: float) -> tuple[float, float]:
        """theta2, theta3 that put the swing foot back on the ground (knee at flexion alpha
        [rad]) for support angle s[0]: the starting posture stays a double-support one."""
        _, bs, bt = bend_offsets(params.thigh_length, params.shank_length, alpha)
        c0 = s[1] - bt
        c = repose(self._walker.p, s[0], bs, bt, bs, bt, c0)
        if math.isfinite(c) and abs(c - c0) < 0.5:
            return c + bt, c - bs
        try:
            q = double_support_state(params.replace(alpha=math.degrees(alpha)), s[0])
            return q[1], q[2]
        except ValueError:
            return s[1], s[2]

    # Rendering -----------------------------------------------------------------------------
    @property
    def renderer(self):
        """The WalkerRenderer (created on first use; None without a render_mode)."""
        if self._renderer is None and self.render_mode is not None:
            from ..render import WalkerRenderer
            self._renderer = WalkerRenderer(self.render_mode, self.params.leg_length,
                                            self.render_width, self.render_height,
                                            fps=self.metadata["render_fps"])
        return self._renderer

    def _terrain(self):
        """Edges and heights of the stepped ground for the renderer (None: level)."""
        if self.disturbances.ground_height <= 0.0:
            return None
        holds = self._ground.footholds
        edges = [0.5 * (a[0] + b[0]) for a, b in zip(holds[:-1], holds[1:])]
        ahead = self._last_step_length if self._last_step_length > 0.0 \
            else 0.2 * self.params.leg_length
        edges.append(holds[-1][0] + 0.5 * ahead)
        return edges, [h for _, h in holds] + [self._ground.pending]

    def _draw(self, q, bs, bt, off_d, off_n, support_leg, sim_time):
        return self.renderer.frame(self._walker.p, q, bs, bt, off_d, off_n, support_leg,
                                   speed=self._last_speed, sim_time=sim_time,
                                   terrain=self._terrain())

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("You are calling render method without specifying any render mode. "
                            "You can specify the render_mode at initialization, "
                            f'e.g. gym.make("{self.spec.id if self.spec else "..."}", '
                            'render_mode="rgb_array")')
            return None
        return self._draw(*self._walker.pose(), self._n_strikes % 2, self._walker.time)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict:
        # A pygame surface does not pickle; the renderer is recreated on the next frame.
        d = self.__dict__.copy()
        d["_renderer"] = None
        return d

    # Reward and controls ---------------------------------------------------------------------
    def _reward(self, dx: float, work: float, fell: bool) -> tuple[float, dict[str, float]]:
        """(reward, reward_info) of an env step: the hip's advance dx [m], the positive actuator
        work W [J] and whether the step ends in a fall (the docstrings' Rewards section)."""
        r_fwd = self.forward_reward_weight * dx
        r_energy = -self.energy_cost_weight * work / self._mg
        r_fall = -self.fall_penalty if fell else 0.0
        return r_fwd + r_energy + r_fall, {"reward_forward": r_fwd, "reward_energy": r_energy,
                                           "reward_fall": r_fall}

    def controls(self, action) -> dict[str, float]:
        """The physical controls an action maps to (after clipping), named as in ``info``."""
        a = np.asarray(action, dtype=np.float64)
        n = len(self.CONTROLS)
        if a.shape != (n,):
            raise ValueError(f"action must have shape ({n},), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite (NaN or inf given): {action!r}")
        return dict(zip(self.CONTROLS, self._amap(a).tolist()))

    def action_for(self, **controls: float) -> np.ndarray:
        """The action whose controls() are these (every name of CONTROLS, physical units):
        exact where a range's anchor makes it so (k = params.k), else to float32 resolution."""
        if set(controls) != set(self.CONTROLS):
            raise ValueError(f"action_for needs exactly the controls {', '.join(self.CONTROLS)},"
                             f" got {', '.join(sorted(controls)) or 'none'}")
        return self._amap.inverse([float(controls[c]) for c in self.CONTROLS])

    # Helpers for the subclasses ------------------------------------------------------------
    @staticmethod
    def _finite(v: float, default: float = 0.0) -> float:
        v = float(v)
        return v if math.isfinite(v) else default

    def _time(self) -> float:
        return self._walker.time

    def _info_common(self) -> dict[str, Any]:
        return {"x_position": self._x, "sim_time": self._time()}
