"""BentKneeWalkerContinuous-v0: control at a fixed interval of simulated time."""

from __future__ import annotations

import math
from typing import Any, Optional

import numpy as np
from gymnasium import spaces

from ..events import FALL_REASONS
from ..params import WalkerParams, number
from ..simulator import METHODS, STATUS_STRIKE, STATUS_TIME, TRAJ_COLS, warn_if_stiff
from ._base import WalkerEnvBase
from ._config import ActionMap, as_action, choice, value_range
from ._kernels import (ACC_DX, ACC_K, ACC_OOB, ACC_TA, ACC_W_ANK_POS, ACC_W_HIP_POS, BAD_ACTION,
                       N_ACC, interval, write_obs)

OUT_OF_BOUNDS = "out_of_bounds"
GRIDS = ("episode", "strike")


class BentKneeWalkerContinuousEnv(WalkerEnvBase):
    r"""
    ## Description

    The same walker as `BentKneeWalker-v0` (the planar four-link self-excited biped with bent
    knees of "Simulation study of self-excited walking of a biped mechanism with bent knee"),
    controlled at a fixed interval instead of once per step: one env step is `control_dt`
    (default 10 ms) of simulated time, with the action held constant over it. Knee lock and
    heel strikes inside an interval are handled by the simulator (located to ~1e-12 s), so
    the walking steps do not line up with env steps.

    The action sets the hip gain k of the self-exciting hip torque T2 = -k * theta3 and an
    ankle torque on the support leg. With the default ranges the zero action is the paper's
    controller (k = 8 N m/rad, no ankle torque), and reproduces its gait;
    `env.unwrapped.baseline_action()` gives it for any configured walker. The swing knee
    locks at the walker's `alpha`.

    ## Action Space

    The action is a `Box(-1, 1, (2,), float32)`, mapped linearly onto the ranges below
    (constructor arguments): -1 gives the low end, 1 the high end. Actions outside [-1, 1] are
    clipped (as Gymnasium's conventions expect); a NaN or infinite action raises ValueError.

    | Num | Action                                   | Control Min | Control Max | Physical range (default)         | Unit    |
    |-----|------------------------------------------|-------------|-------------|----------------------------------|---------|
    | 0   | hip gain k of T2 = -k theta3             | -1          | 1           | `k_range` = (0, 16)              | N m/rad |
    | 1   | ankle torque on the support leg          | -1          | 1           | `ankle_torque_range` = (-10, 10) | N m     |

    Positive ankle torque pushes the hip forward. The hip torque is off once the swing knee
    has locked unless `hip_torque_after_lock=True` (as the paper's eq. 5).

    ## Observation Space

    The observation is a `Box(low, high, (9,), float32)`:

    | Num | Observation                                  | Min         | Max          | Unit  |
    |-----|----------------------------------------------|-------------|--------------|-------|
    | 0   | theta1: support leg (chord), from vertical   | -pi         | pi           | rad   |
    | 1   | theta2: swing thigh, from downward vertical  | -pi         | pi           | rad   |
    | 2   | theta3: swing shank, from downward vertical  | -pi         | pi           | rad   |
    | 3   | dtheta1                                      | -rate_limit | rate_limit   | rad/s |
    | 4   | dtheta2                                      | -rate_limit | rate_limit   | rad/s |
    | 5   | dtheta3                                      | -rate_limit | rate_limit   | rad/s |
    | 6   | phase: 0 swing knee free, 1 locked           | 0           | 1            |       |
    | 7   | time since the last heel strike              | 0           | step_timeout | s     |
    | 8   | alpha: bend of the support knee              | 0           | 30 deg       | rad   |

    With locked knees (`knees="locked"`) the phase is always 1 and theta3 = theta2 - alpha.
    A state outside these bounds ends the episode (fall reason "out_of_bounds") and is returned
    clipped; a non-finite simulator state ends it as a "numerical" fall and the previous
    observation is returned. Observations are always finite and inside the space.

    ## Rewards

    Per interval: *reward = forward_reward_weight * dx - energy_cost_weight * W / (m g)
    - fall_penalty * fell*, with dx the hip's advance along the ground over the interval [m],
    W the positive work of the hip motor and the ankle over it [J] and m g the walker's weight
    [N]: the same shape as `BentKneeWalker-v0`, so an episode's return is again the distance
    times (1 - cost of transport) at the defaults. Terms in `info`: `reward_forward`,
    `reward_energy`, `reward_fall`.

    ## Starting State

    As `BentKneeWalker-v0`: the cached gait of the configured walker just after a heel strike,
    theta1 and the rates perturbed by uniform noise of `reset_noise_scale`, the swing leg
    re-posed on the ground; `reset(options={"state": [6 values]})` starts from a given
    post-impact state.

    ## Episode End

    ### Termination
    A fall, as in `BentKneeWalker-v0` (`info["fall"]` names it: "scuff", "strike_behind",
    "hip_low", "backward", "timeout", "numerical", "out_of_bounds", and with a
    contact="unilateral" walker "lift_off" and "slip").

    ### Truncation
    When the simulated time reaches `max_sim_time` (default 20 s: 2000 env steps at the
    default `control_dt`). No TimeLimit wrapper is registered: the number of env steps is
    max_sim_time / control_dt, both constructor arguments, so a registered max_episode_steps
    would cut short every episode made with a longer max_sim_time or a shorter control_dt.

    ## Arguments

    Every `WalkerParams` field is an argument (see `BentKneeWalker-v0`), and `params`.

    | Parameter               | Type        | Default      | Description |
    |-------------------------|-------------|--------------|-------------|
    | `params`                | WalkerParams| `None`       | The walker (default: the paper's); field arguments apply on top |
    | `control_dt`            | float       | `0.01`       | Simulated time per env step [s], in (0, 1] |
    | `k_range`               | tuple       | `(0, 16)`    | Hip gain of action 0 [N m/rad] |
    | `ankle_torque_range`    | tuple       | `(-10, 10)`  | Ankle torque of action 1 [N m] |
    | `grid`                  | str         | `"episode"`  | Where intervals are counted from: "episode" (t = 0) or "strike" (each heel strike) |
    | `forward_reward_weight` | float       | `1`          | Weight of the hip's advance [1/m] |
    | `energy_cost_weight`    | float       | `1`          | Weight of the positive actuator work over m g [1/m] |
    | `fall_penalty`          | float       | `0`          | Subtracted on the interval that ends in a fall |
    | `max_sim_time`          | float       | `20`         | Truncation time [s] |
    | `reset_noise_scale`     | float       | `0.005`      | Starting-state noise [rad, rad/s], in [0, 0.5] |
    | `rate_limit`            | float       | `50`         | Observation bound of the rates [rad/s] |
    | `push_rate`             | float       | `0`          | Mean pushes at the hip per simulated second [1/s] |
    | `push_impulse`          | float       | `0`          | Pushes are horizontal impulses uniform in +-push_impulse [N s] |
    | `ground_height`         | float       | `0`          | Each new contact point at a height uniform in +-ground_height [m] |
    | `mass_fraction`         | float       | `0`          | Per episode, link and hip masses x U(1-f, 1+f) |
    | `length_fraction`       | float       | `0`          | Per episode, thigh and shank lengths x U(1-f, 1+f) |
    | `method`                | str         | `"dopri5"`   | Integrator: "dopri5" (adaptive) or "rk4" (fixed dt) |
    | `dt`                    | float       | `1e-3`       | RK4 step [s] |
    | `tol`                   | float       | `1e-9`       | DOPRI5 tolerance |
    | `render_mode`           | str         | `None`       | "rgb_array" or "human" |
    | `render_width`, `render_height` | int | `600`, `400` | Frame size [px] |

    With `grid="strike"` an interval that meets a heel strike ends there (that env step is
    shorter than `control_dt`) and the next interval starts at the strike, so interval j of
    every step covers [j, j + 1) control_dt of the time since strike: a policy that schedules
    its action on the time since strike meets the same grid every step. The default, "episode",
    counts intervals from the episode's start, so each step meets the grid shifted by up to
    control_dt; an episode then has more env steps than max_sim_time / control_dt.

    Pushes are applied at their exact (Poisson) times inside an interval. Every random number
    comes from the env's `np_random`: a seed fixes an episode bit for bit.

    ## Info

    Per interval: `distance` (dx) [m], `x_position` [m], `sim_time` [s], `reward_forward`,
    `reward_energy`, `reward_fall`, `fall` (None or the reason), `heel_strike` (a walking step
    ended in this interval), `steps` (walking steps so far), `phase`, `k` [N m/rad] and
    `ankle_torque` [N m] applied, `pushes` (applied in this interval). The metrics of the last
    completed walking step, as in `BentKneeWalker-v0`: `step_length`, `period`, `speed`,
    `input_power`, `mechanical_power`, `hip_work_positive`, `ankle_work`, `specific_cost`,
    `min_clearance`, `min_normal_force`, `max_friction_ratio` (inf, inf and 0, with
    `specific_cost` inf, before the first step ends: a clearance never measured is inf). No
    value is NaN.

    ## Rendering

    "rgb_array": `render()` returns the current posture as a (render_height, render_width, 3)
    uint8 frame; `metadata["render_fps"]` is 1 / control_dt, so one frame per env step plays
    at real speed. "human": a window, updated every env step at real speed.

    ## Version History

    * v0: Initial version.
    * v0, unchanged by default: the `grid` argument ("episode", the old behaviour, or "strike").

    ## References

    * "Simulation study of self-excited walking of a biped mechanism with bent knee".
    """

    CONTROLS = ("k", "ankle_torque")

    def __init__(self, params: Optional[WalkerParams] = None, *, control_dt: float = 0.01,
                 k_range: tuple = (0.0, 16.0), ankle_torque_range: tuple = (-10.0, 10.0),
                 grid: str = "episode", **kwargs: Any):
        """Arguments: the table above; the common ones (rewards, episode, disturbances,
        integrator, rendering, WalkerParams fields) are WalkerEnvBase's, passed as kwargs."""
        self.control_dt = number("control_dt", control_dt, 0.0, 1.0, lo_open=True, unit="s")
        self.grid = choice("grid", grid, GRIDS)
        # Frames one per env step play at real speed.
        self.metadata = dict(self.metadata, render_fps=1.0 / self.control_dt)
        super().__init__(params, **kwargs)
        self.k_range = value_range("k_range", k_range, unit="N m/rad")
        self.ankle_torque_range = value_range("ankle_torque_range", ankle_torque_range,
                                              unit="N m")
        # Anchors: the paper's controller maps back exactly (see ActionMap).
        self._amap = ActionMap([self.k_range, self.ankle_torque_range], [self.params.k, 0.0])
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        lo, hi = self._state_bounds()
        a_lo, a_hi = self._alpha_bounds()
        self._lo = np.array(lo + [0.0, 0.0, a_lo])
        self._hi = np.array(hi + [1.0, self.params.step_timeout, a_hi])
        self.observation_space = spaces.Box(self._lo.astype(np.float32),
                                            self._hi.astype(np.float32), dtype=np.float32)
        self._obs = np.zeros(9, dtype=np.float32)
        self._acc = np.zeros(N_ACC)
        self._ntraj = np.zeros(1, dtype=np.int64)
        self._no_traj = np.zeros((0, TRAJ_COLS))
        self._method_id = METHODS[self.method]
        self._alpha_lock = self.params.alpha_rad
        self._n_ctrl = 0
        self._grid_t0 = 0.0
        self._next_push = math.inf
        self._delta = 0.0
        self._step_info: dict = {}

    # ------------------------------------------------------------------------------------------
    def baseline_action(self) -> np.ndarray:
        """The action of the paper's controller for this walker (its k, no ankle torque);
        exact whenever the ranges allow it (the zero action with the defaults)."""
        k = self.params.k
        if not self.k_range[0] <= k <= self.k_range[1]:
            raise ValueError(f"the walker's k = {k:g} is outside k_range {self.k_range}")
        if not self.ankle_torque_range[0] <= 0.0 <= self.ankle_torque_range[1]:
            raise ValueError(f"ankle_torque_range {self.ankle_torque_range} excludes 0")
        return self._amap.inverse([k, 0.0])

    # ------------------------------------------------------------------------------------------
    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        self._reset_walker(seed, options)
        params = self.episode_params
        self._alpha_lock = params.alpha_rad
        self._n_ctrl = 0
        self._grid_t0 = 0.0
        self._n_int = 0
        self._pushes.upto(0.0)
        self._next_push = self._pushes.next_time
        self._delta = self._ground.delta(self._walker.ground_height)
        # No step yet: no clearance measured (inf, metrics.py's convention).
        self._step_info = {"step_length": 0.0, "period": 0.0, "speed": 0.0, "input_power": 0.0,
                           "mechanical_power": 0.0, "hip_work_positive": 0.0,
                           "ankle_work": 0.0, "specific_cost": math.inf,
                           "min_clearance": math.inf, "min_normal_force": math.inf,
                           "max_friction_ratio": 0.0}
        self._steps = 0
        if write_obs(self._hs, self._lo, self._hi, self._obs, True):
            raise ValueError(self._start_out_of_bounds())
        if self.render_mode == "human":
            self.render()
        return self._obs.copy(), self._info_common()

    def step(self, action):
        action = as_action(action)
        if action.shape != (2,):
            raise ValueError(f"action must have shape (2,), got {action.shape}")
        hs, acc = self._hs, self._acc
        self._n_ctrl += 1
        # Absolute stop times: no drift of the interval grid over an episode (or a step).
        t_stop = self._grid_t0 + self._n_ctrl * self.control_dt
        fresh, strike, n_push, fall = True, False, 0, None
        while True:
            t_target = t_stop if self._next_push >= t_stop else self._next_push
            status = interval(hs, self._walker.p, action, self._amap.table, self._alpha_lock,
                              self._delta, t_target, self._method_id, self.dt, self.tol,
                              self._no_traj, self._ntraj, self._walker.out, acc, fresh,
                              self._lo, self._hi, self._obs)
            fresh = False
            self._n_int += int(self._ntraj[0])  # integrator steps since the last heel strike
            if status == STATUS_TIME:
                if t_target < t_stop:
                    self._push()
                    n_push += 1
                    continue
                break
            if status == STATUS_STRIKE:
                warn_if_stiff(self._n_int, self)
                self._n_int = 0
                self._strike()
                strike = True
                if self.grid == "strike":
                    self._grid_t0, self._n_ctrl = self._walker.time, 0
                    t_stop = self._walker.time
                    break
                continue
            if status == BAD_ACTION:
                self._n_ctrl -= 1
                raise ValueError(f"action must be finite (NaN or inf given): {action!r}")
            fall = FALL_REASONS.get(status, "numerical")
            warn_if_stiff(self._n_int, self)
            break
        # Python floats throughout: vector envs copy info every step (SB3 deep-copies it),
        # and numpy scalars copy several times slower.
        a = acc.tolist()
        dx, k, ta, oob = a[ACC_DX], a[ACC_K], a[ACC_TA], a[ACC_OOB]
        if oob and fall is None:
            fall = OUT_OF_BOUNDS
        work = acc[ACC_W_HIP_POS] + acc[ACC_W_ANK_POS]
        work = float(work) if math.isfinite(work) else 0.0
        if not math.isfinite(dx):
            dx = 0.0
        x = self._x + dx
        self._x = x
        reward, info = self._reward(dx, work, fall is not None)  # info: the reward terms first
        t = self._walker.time
        if not math.isfinite(t):
            t = t_stop
        info.update(self._step_info)
        info.update(distance=dx, x_position=x, sim_time=t, fall=fall, heel_strike=strike,
                    steps=self._steps, phase=int(self._obs[6]), k=k, ankle_torque=ta,
                    pushes=n_push)
        terminated = fall is not None
        truncated = (not terminated) and t_stop >= self.max_sim_time - 1e-9 * self.control_dt
        if self.render_mode == "human":
            self.render()
        return self._obs.copy(), reward, terminated, truncated, info

    def _push(self) -> None:
        self._walker.push(float(self._pushes.impulses[0]))
        self._pushes.pop(1)
        self._pushes.upto(self._next_push)
        self._next_push = self._pushes.next_time

    def _strike(self) -> None:
        m = self._walker.last_step()
        self._ground.landed(m.pop("contact_position"))
        del m["hip_position"]
        self._step_info = m
        self._steps += 1
        self._n_strikes += 1
        self._last_speed, self._last_step_length = m["speed"], m["step_length"]
        self._delta = self._ground.delta(self._walker.ground_height)
