"""BentKneeWalker-v0: one decision per walking step."""

from __future__ import annotations

import math
from typing import Any, Optional

import numpy as np
from gymnasium import spaces

from ..events import FALL_REASONS
from ..params import ALPHA_MAX_DEG, WalkerParams
from ..simulator import (METHODS, STATUS_STRIKE, TR_BS, TR_BT, TR_OFF_D, TR_OFF_N, TR_Q,
                         TR_T, TRAJ_COLS, TRAJ_ROWS0, warn_if_stiff)
from ._base import WalkerEnvBase
from ._config import ActionMap, as_action, value_range
from ._kernels import (BAD_ACTION, N_RES, R_ALPHA_DEG, R_AMP, R_DUR, R_K, R_ONSET, R_OOB,
                       R_PUSHES, walk_step, write_obs)

OUT_OF_BOUNDS = "out_of_bounds"


class BentKneeWalkerEnv(WalkerEnvBase):
    r"""
    ## Description

    The planar four-link self-excited biped walker with bent knees of "Simulation study of
    self-excited walking of a biped mechanism with bent knee": two identical legs (thigh and
    shank, 0.4 m and 2 kg each by default) joined at the hip, point or round feet, level ground
    by default. A hip motor drives the swing thigh with the self-exciting torque
    T2 = -k * theta3 (theta3 the swing shank's absolute angle); the swing knee swings freely
    with a damper until it extends to the lock angle, where it locks; the support knee is held
    bent at alpha by a brake. With k = 8 N m/rad and alpha = 10 deg the walker settles into a
    stable gait at about 0.49 m/s.

    One env step is one walking step, from heel strike to heel strike. The agent chooses, for
    the coming step, the hip gain k, the lock angle of the swing knee (which becomes the next
    support leg's bend alpha) and a kick: a pulse of ankle torque on the support leg, the
    paper's own suggestion for walking faster. `env.unwrapped.baseline_action()` is the
    action of the paper's controller (k and alpha of the configured walker, no kick); with the
    default ranges it is the zero action.

    Angles follow the paper: theta1 is the support leg's foot-to-hip chord from the upward
    vertical, theta2 and theta3 the swing thigh and shank from the downward vertical, all
    positive forward, in radians.

    ## Action Space

    The action is a `Box(-1, 1, (5,), float32)`, mapped linearly onto the ranges below
    (constructor arguments): -1 gives the low end, 1 the high end. Actions outside [-1, 1] are
    clipped (as Gymnasium's conventions expect); a NaN or infinite action raises ValueError.

    | Num | Action                                          | Control Min | Control Max | Physical range (default)        | Unit    |
    |-----|-------------------------------------------------|-------------|-------------|---------------------------------|---------|
    | 0   | hip gain k of T2 = -k theta3                    | -1          | 1           | `k_range` = (0, 16)             | N m/rad |
    | 1   | lock angle of the swing knee (next step's alpha)| -1          | 1           | `alpha_range` = (0, 20)         | deg     |
    | 2   | kick: ankle torque on the support leg           | -1          | 1           | `kick_torque_range` = (-10, 10) | N m     |
    | 3   | kick onset after the heel strike                | -1          | 1           | `kick_onset_range` = (0, 0.6)   | s       |
    | 4   | kick duration                                   | -1          | 1           | `kick_duration_range` = (0, 0.4)| s       |

    Positive ankle torque pushes the hip forward. The kick is a constant torque from onset to
    onset + duration after the heel strike (cut short by the next heel strike); a torque or a
    duration of 0 is no kick. With `knees="locked"` the lock angle is ignored.

    ## Observation Space

    The observation is a `Box(low, high, (7,), float32)`: the post-impact state at the start
    of the coming step and the bend of its support leg.

    | Num | Observation                                | Min         | Max        | Unit  |
    |-----|--------------------------------------------|-------------|------------|-------|
    | 0   | theta1: support leg (chord), from vertical | -pi         | pi         | rad   |
    | 1   | theta2: swing thigh                        | -pi         | pi         | rad   |
    | 2   | theta3: swing shank                        | -pi         | pi         | rad   |
    | 3   | dtheta1                                    | -rate_limit | rate_limit | rad/s |
    | 4   | dtheta2                                    | -rate_limit | rate_limit | rad/s |
    | 5   | dtheta3                                    | -rate_limit | rate_limit | rad/s |
    | 6   | alpha: bend of the support knee            | 0           | 30 deg     | rad   |

    At a fall the observation is the state at the fall. A state outside these bounds ends the
    episode (fall reason "out_of_bounds") and is returned clipped; a non-finite simulator state
    ends it as a "numerical" fall and the previous observation is returned. Observations are
    always finite and inside the space.

    ## Rewards

    *reward = forward_reward_weight * dx - energy_cost_weight * W / (m g) - fall_penalty * fell*

    - *dx*: how far the hip advanced along the ground during the step [m].
    - *W*: positive actuator work of the step [J], the hip motor's (positive part of
      T2 (dtheta1 + dtheta2)) plus the ankle's (positive part of T_a dtheta1); m g is the
      walker's weight [N].
    - *fell*: 1 on the step that ends in a fall, else 0.

    At the defaults (weights 1, no fall penalty) an episode's return is the distance walked
    times (1 - its cost of transport). The terms are in `info` as `reward_forward`,
    `reward_energy` (<= 0 for a positive weight) and `reward_fall`.

    ## Starting State

    The gait of the configured walker (its period-1 fixed point from `bentknee_gym.find_gait`,
    found once per configuration and process and cached; the gait finder's initial guess, with
    a warning, when there is none), with theta1 and the three rates perturbed by independent
    uniform noise in [-reset_noise_scale, reset_noise_scale] and the swing leg re-posed so that
    its foot is on the ground (double support, knee at flexion alpha). With randomised bodies
    the nominal gait is re-posed for the episode's walker.
    `reset(options={"state": [theta1, theta2, theta3, dtheta1, dtheta2, dtheta3]})` starts
    from that post-impact state exactly; `options={"gait": [6 values]}` starts from that gait
    instead of the walker's, with the same reset noise (a constant action's own gait:
    `bentknee_gym.find_gait` with `ankle=`); `options["alpha"]` [deg] is the starting support
    knee's bend with either (default: the walker's alpha; a constant action's gait has its lock
    angle).

    ## Episode End

    ### Termination
    The walker falls (`info["fall"]` names the reason, one of `bentknee_gym.FALL_NAMES` or
    "out_of_bounds"): the swing foot scuffs before its knee locks ("scuff"), lands behind the
    support foot ("strike_behind"), the hip drops below `hip_min_height` of the leg length
    ("hip_low"), moves back more than `backward_limit` of it ("backward"), no heel strike within
    `step_timeout` ("timeout"), the integrator fails ("numerical"), the state leaves the
    observation bounds ("out_of_bounds"), or, for a walker with contact="unilateral", the
    support foot lifts off ("lift_off") or slips ("slip"; docs/contact.md).

    ### Truncation
    When the simulated time at the end of a step reaches `max_sim_time` (default 20 s, about 32
    steps of the paper's gait). No TimeLimit wrapper is registered.

    ## Arguments

    `gym.make("BentKneeWalker-v0", **kwargs)`; every `WalkerParams` field is an argument too
    (`thigh_length`, `shank_length`, `thigh_mass`, `shank_mass`, `thigh_com`, `shank_com`,
    `thigh_inertia`, `shank_inertia`, `hip_mass`, `gravity`, `slope` [deg], `k`, `gamma3`,
    `alpha` [deg], `foot_radius`, `hip_torque_after_lock`, `knees`, `hip_min_height`,
    `step_timeout`, `backward_limit`, with the paper's defaults), e.g.
    `gym.make("BentKneeWalker-v0", foot_radius=0.2, alpha=8)`, or `params=WalkerParams(...)`.
    Bad values raise ValueError naming the argument and its range.

    | Parameter               | Type        | Default      | Description |
    |-------------------------|-------------|--------------|-------------|
    | `params`                | WalkerParams| `None`       | The walker (default: the paper's); field arguments apply on top |
    | `k_range`               | tuple       | `(0, 16)`    | Hip gain of action 0 [N m/rad] |
    | `alpha_range`           | tuple       | `(0, 20)`    | Lock angle of action 1 [deg], within [0, 30] |
    | `kick_torque_range`     | tuple       | `(-10, 10)`  | Ankle torque of action 2 [N m] |
    | `kick_onset_range`      | tuple       | `(0, 0.6)`   | Kick onset of action 3 [s], >= 0 |
    | `kick_duration_range`   | tuple       | `(0, 0.4)`   | Kick duration of action 4 [s], >= 0 |
    | `forward_reward_weight` | float       | `1`          | Weight of the hip's advance [1/m] |
    | `energy_cost_weight`    | float       | `1`          | Weight of the positive actuator work over m g [1/m] |
    | `fall_penalty`          | float       | `0`          | Subtracted on the step that ends in a fall |
    | `max_sim_time`          | float       | `20`         | Truncation time [s] |
    | `reset_noise_scale`     | float       | `0.005`      | Starting-state noise [rad, rad/s], in [0, 0.5] |
    | `rate_limit`            | float       | `50`         | Observation bound of the rates [rad/s] |
    | `push_rate`             | float       | `0`          | Mean pushes at the hip per simulated second [1/s] |
    | `push_impulse`          | float       | `0`          | Pushes are horizontal impulses uniform in +-push_impulse [N s] |
    | `ground_height`         | float       | `0`          | Each new contact point at a height uniform in +-ground_height [m] |
    | `mass_fraction`         | float       | `0`          | Per episode, link and hip masses x U(1-f, 1+f) |
    | `length_fraction`       | float       | `0`          | Per episode, thigh and shank lengths x U(1-f, 1+f) |
    | `method`                | str         | `"dopri5"`   | Integrator: "dopri5" (adaptive) or "rk4" (the paper's, fixed dt) |
    | `dt`                    | float       | `1e-3`       | RK4 step [s] |
    | `tol`                   | float       | `1e-9`       | DOPRI5 tolerance |
    | `render_mode`           | str         | `None`       | "rgb_array" or "human" |
    | `render_width`, `render_height` | int | `600`, `400` | Frame size [px] |

    Every random number (noise, pushes, ground, bodies) comes from the env's `np_random`: a
    seed fixes an episode bit for bit.

    ## Info

    After each step: `step_length` [m], `period` [s], `speed` [m/s], `input_power` [W] (paper
    eq. 6), `mechanical_power` [W], `hip_work_positive` [J], `ankle_work` [J] (positive),
    `specific_cost` (paper eq. 7), `min_clearance` [m], `min_normal_force` [N] and
    `max_friction_ratio` (the support foot's smallest normal force and largest |tangential| /
    normal force over the step, docs/contact.md), `distance` (= dx) [m], `x_position`
    (hip along the ground) [m], `sim_time` [s], `reward_forward`, `reward_energy`,
    `reward_fall`, `fall` (None or the reason), and the controls applied: `k` [N m/rad],
    `alpha_lock` [deg], `kick_torque` [N m], `kick_onset` [s], `kick_duration` [s], `pushes`
    (how many). For a step that ends in a fall the step metrics cover the partial step:
    `step_length` and `speed` are 0, `specific_cost` is inf, and `min_clearance` is inf if it
    was never measured. No value is NaN.

    ## Rendering

    "rgb_array": `render()` returns the current posture as a (render_height, render_width, 3)
    uint8 frame; `env.unwrapped.render_step_frames()` returns every frame of the last walking
    step at `metadata["render_fps"]` (50) frames per simulated second, for videos at real
    speed. "human": each `step()` plays its walking step in a window at real speed.

    `gymnasium.wrappers.RecordVideo` calls `render()` once per env step, so on this env it
    records one frame per walking step (about 0.6 s of walking per frame: some 30 times too
    fast at 50 fps). For a video at real speed use `bentknee video --out walk.mp4` or collect
    `render_step_frames()` after each step (see docs/environments.md).

    ## Version History

    * v0: Initial version.

    ## References

    * "Simulation study of self-excited walking of a biped mechanism with bent knee" (the
      paper this project reproduces; Table 1 gives the default walker).
    """

    CONTROLS = ("k", "alpha_lock", "kick_torque", "kick_onset", "kick_duration")

    def __init__(self, params: Optional[WalkerParams] = None, *,
                 k_range: tuple = (0.0, 16.0), alpha_range: tuple = (0.0, 20.0),
                 kick_torque_range: tuple = (-10.0, 10.0), kick_onset_range: tuple = (0.0, 0.6),
                 kick_duration_range: tuple = (0.0, 0.4), **kwargs: Any):
        """Arguments: the table above; the common ones (rewards, episode, disturbances,
        integrator, rendering, WalkerParams fields) are WalkerEnvBase's, passed as kwargs."""
        super().__init__(params, **kwargs)
        self.k_range = value_range("k_range", k_range, unit="N m/rad")
        self.alpha_range = value_range("alpha_range", alpha_range, 0.0, ALPHA_MAX_DEG, "deg")
        self.kick_torque_range = value_range("kick_torque_range", kick_torque_range, unit="N m")
        self.kick_onset_range = value_range("kick_onset_range", kick_onset_range, 0.0, 100.0, "s")
        self.kick_duration_range = value_range("kick_duration_range", kick_duration_range, 0.0,
                                               100.0, "s")
        # Anchors: the paper's controller maps back exactly (see ActionMap).
        self._amap = ActionMap([self.k_range, self.alpha_range, self.kick_torque_range,
                                self.kick_onset_range, self.kick_duration_range],
                               [self.params.k, self.params.alpha, 0.0, None, 0.0])
        self.action_space = spaces.Box(-1.0, 1.0, (5,), np.float32)
        lo, hi = self._state_bounds()
        a_lo, a_hi = self._alpha_bounds()
        self._lo = np.array(lo + [a_lo])
        self._hi = np.array(hi + [a_hi])
        self.observation_space = spaces.Box(self._lo.astype(np.float32),
                                            self._hi.astype(np.float32), dtype=np.float32)
        self._obs = np.zeros(7, dtype=np.float32)
        self._res = np.zeros(N_RES)
        self._ta_t = np.zeros(3)  # room for the kick's profile (walk_step)
        self._ta_v = np.zeros(3)
        self._no_pushes = np.zeros(0)
        self._ntraj = np.zeros(1, dtype=np.int64)
        # Rows of the last step, kept only when frames will be drawn; the buffer grows when a
        # step needs more rows.
        self._traj = np.zeros((0 if self.render_mode is None else TRAJ_ROWS0, TRAJ_COLS))
        self._frames_rows = self._traj[:0]
        self._step_leg = 0
        self._method_id = METHODS[self.method]

    # ------------------------------------------------------------------------------------------
    def baseline_action(self) -> np.ndarray:
        """The action of the paper's controller for this walker: its k and alpha, no kick.

        Exact (it maps back to exactly params.k and params.alpha and a zero kick) whenever
        the ranges allow it, as the defaults do (it is then the zero action); ValueError if a
        value lies outside its range or no kick-free action exists.
        """
        p = self.params
        for name, v, (lo, hi) in (("k", p.k, self.k_range), ("alpha", p.alpha, self.alpha_range)):
            if not lo <= v <= hi:
                raise ValueError(f"the walker's {name} = {v:g} is outside {name}_range "
                                 f"{(lo, hi)}: no action reproduces it")
        t_lo, t_hi = self.kick_torque_range
        d_lo, d_hi = self.kick_duration_range
        onset = 0.5 * sum(self.kick_onset_range)  # irrelevant without a kick
        if t_lo <= 0.0 <= t_hi:
            kick = (0.0, onset, 0.5 * (d_lo + d_hi))
        elif d_lo == 0.0:
            kick = (0.5 * (t_lo + t_hi), onset, 0.0)
        else:
            raise ValueError("no kick-free action: kick_torque_range excludes 0 and "
                             "kick_duration_range starts above 0")
        return self._amap.inverse([p.k, p.alpha, *kick])

    # ------------------------------------------------------------------------------------------
    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        self._reset_walker(seed, options)
        if write_obs(self._hs, self._lo, self._hi, self._obs, False):
            raise ValueError(self._start_out_of_bounds())
        self._frames_rows = self._traj[:0]
        self._step_leg = 0
        if self.render_mode == "human":
            self.render()
        return self._obs.copy(), self._info_common()

    def step(self, action):
        action = as_action(action)
        if action.shape != (5,):
            raise ValueError(f"action must have shape (5,), got {action.shape}")
        hs, res, walker = self._hs, self._res, self._walker
        t0 = walker.time
        if self._pushes.on:
            push_t, push_j = self._pushes.upto(t0 + self.episode_params.step_timeout)
        else:
            push_t = push_j = self._no_pushes
        self._step_leg = self._n_strikes % 2
        delta = self._ground.delta(walker.ground_height)
        start = hs.copy() if self._traj.shape[0] else None
        while True:
            status = walk_step(hs, walker.p, action, self._amap.table, delta, push_t, push_j,
                               self._method_id, self.dt, self.tol, self._traj, self._ntraj,
                               walker.out, res, self._ta_t, self._ta_v, self._lo, self._hi,
                               self._obs)
            if start is None or self._ntraj[0] <= self._traj.shape[0]:
                break
            # Rows were dropped: redo the step from its start (same inputs, same result) with
            # room for all of them.
            hs[:] = start
            self._traj = np.zeros((max(2 * self._traj.shape[0], int(self._ntraj[0]) + 64),
                                   TRAJ_COLS))
        warn_if_stiff(int(self._ntraj[0]), self)
        if status == BAD_ACTION:
            raise ValueError(f"action must be finite (NaN or inf given): {action!r}")
        ctl = res.tolist()
        k, alpha_deg, amp = ctl[R_K], ctl[R_ALPHA_DEG], ctl[R_AMP]
        onset, dur, oob = ctl[R_ONSET], ctl[R_DUR], ctl[R_OOB]
        n_pushes = int(ctl[R_PUSHES])
        if n_pushes:
            self._pushes.pop(n_pushes)
        self._frames_rows = self._traj[:self._ntraj[0]]
        fall = None if status == STATUS_STRIKE else FALL_REASONS.get(status, "numerical")
        if oob and fall is None:
            fall = OUT_OF_BOUNDS
        m = walker.last_step(fell=fall is not None)
        if status == STATUS_STRIKE:
            self._ground.landed(m["contact_position"])
            self._n_strikes += 1
        fin = self._finite
        x_new = fin(m.pop("hip_position"), self._x)
        del m["contact_position"]
        dx = x_new - self._x
        self._x = x_new
        V, L = m["speed"], m["step_length"]
        w_hip, w_ank = m["hip_work_positive"], m["ankle_work"]
        reward, reward_info = self._reward(dx, w_hip + w_ank, fall is not None)
        if fall is None:
            self._last_speed, self._last_step_length = V, L
        t = fin(walker.time, t0)
        info = {
            **m, "distance": dx, "x_position": x_new, "sim_time": t,
            **reward_info, "fall": fall, "k": k, "alpha_lock": alpha_deg, "kick_torque": amp,
            "kick_onset": onset, "kick_duration": dur, "pushes": n_pushes,
        }
        terminated = fall is not None
        truncated = (not terminated) and t >= self.max_sim_time
        if self.render_mode == "human":
            self._play_frames()
        return self._obs.copy(), reward, terminated, truncated, info

    # Frames -----------------------------------------------------------------------------------
    def render_step_frames(self) -> list[np.ndarray]:
        """Every frame of the last walking step, at metadata["render_fps"] frames per simulated
        second (frame times on the global grid n / fps, so consecutive steps' frames join at
        real speed). Needs render_mode="rgb_array"; [] before the first step."""
        if self.render_mode != "rgb_array":
            raise ValueError(f'render_step_frames needs render_mode="rgb_array", not '
                             f'{self.render_mode!r}')
        return self._play_frames()

    def _play_frames(self) -> list:
        rows = self._frames_rows
        if rows.shape[0] < 2:
            return []
        fps = self.metadata["render_fps"]
        t = rows[:, TR_T]
        # The last rows are the strike: the frames stop before it (the next step starts there).
        n0, n1 = math.ceil(t[0] * fps - 1e-9), math.ceil(t[-1] * fps - 1e-9)
        frames = []
        for n in range(n0, n1):
            tf = n / fps
            i = min(max(int(np.searchsorted(t, tf, side="right")) - 1, 0), rows.shape[0] - 2)
            a, b = rows[i], rows[i + 1]
            # Interpolate within a frame and phase only; across an impact take the earlier row.
            if b[TR_T] > a[TR_T] and a[TR_OFF_D] == b[TR_OFF_D] and a[TR_BS] == b[TR_BS]:
                w = (tf - a[TR_T]) / (b[TR_T] - a[TR_T])
                q = a[TR_Q:TR_Q + 3] + w * (b[TR_Q:TR_Q + 3] - a[TR_Q:TR_Q + 3])
            else:
                q = a[TR_Q:TR_Q + 3]
            f = self._draw(q, a[TR_BS], a[TR_BT], a[TR_OFF_D], a[TR_OFF_N], self._step_leg, tf)
            if f is not None:
                frames.append(f)
        return frames
