"""Behaviour clones: a new policy started as a copy of a controller, before any RL.

Each clone is a Stable-Baselines3 callback applied once, to a model at step 0 (a resumed run
keeps what it learned), so that RL Baselines3 Zoo applies it from a hyperparams file as
train.py does (the Zoo's ``callback`` key):

- :class:`CloneFeedback`: BentKneeWalker-v0, DAgger from the LQR along a chain of gaits
  (:mod:`agents.controllers.gait_chain_lqr`, designed from the model).
- :class:`CloneProfileFeedback`: BentKneeWalkerContinuous-v0, DAgger from the LQR on a
  within-step profile (:mod:`agents.controllers.profile_lqr`).
- :class:`KickProfileClone`: BentKneeWalkerContinuous-v0, a clone of a fixed kick profile and
  its value function.

What a clone walks comes from the controller it copies, not from learning: the benchmark and
the policy cards say so.
"""

from __future__ import annotations

import sys

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback


class CloneFeedback(BaseCallback):
    """Start a new PPO policy as a copy of agents.controllers.gait_chain_lqr's controller (LQR along a chain of
    gaits, designed from the model): behaviour cloning with DAgger, before any RL.

    The data are observations from episodes at the common start and on the ceiling's gait
    (half each, plus the env's reset noise; seeded by `seed`, default the model's seed),
    labelled with the controller's action. Round 0
    acts with the controller, each later round with the policy being cloned (its mean), both
    plus Gaussian action noise of std `action_noise` so that the data cover the states the
    deviations reach (DAgger: the states the cloned policy itself visits, labelled by the
    expert). The policy's mean (mlp_extractor's policy net and action_net) is then fitted by
    least squares to the labels (where a label is on a face of the box, the mean clipped to
    the box: the action the env applies), on the observations as the model sees them: with
    VecNormalize,
    its observation statistics are first set to the data's mean and variance, with the weight
    of `stats_count` observations so that training's own observations move them little (the
    cloned map is a map of normalised observations). The log std stays as policy_kwargs set
    it. Applied once, to a model at step 0 (a resumed run keeps what it learned).

    `top_lock`: the lock-angle action of the chain's top gait (default the controller's own,
    gait_chain_lqr.TOP_LOCK; a lower top is slower with headroom). `disturbances`: the env's
    own disturbances (``set_disturbances`` arguments: push_rate, push_impulse, ground_height,
    mass_fraction, ...) in every other pair of episodes, so that the data also hold the states
    a push, a step in the ground or another body lead to, labelled with the controller's
    recovery (DAgger with the disturbances on). `value_steps`: after the clone, the value
    function is fitted on the discounted rewards to go of that many steps of the clone's own
    rollouts in the training envs (:func:`fit_value`), so that PPO's first updates weigh the
    clone's actions with a critic of the clone, not a random one. `teacher`: "feedback" (the
    linear feedback along gaits) or "lookahead" (agents.controllers.step_lookahead's two-step
    lookahead on the step map, its top the chain's gait 20; some 15 ms a label, each
    observation labelled once).

        callback:
          - agents.learning.clones.CloneFeedback: {rounds: 8, episodes: 40}
    """

    TEACHERS = ("feedback", "lookahead")

    @staticmethod
    def loss(mean, labels):
        return clone_loss(mean, labels)

    def __init__(self, rounds: int = 8, episodes: int = 40, action_noise: float = 0.005,
                 epochs: int = 100, batch_size: int = 256, learning_rate: float = 1e-3,
                 stats_count: float = 1e6, lookahead: int | None = None,
                 seed: int | None = None, top_lock: float | None = None,
                 disturbances: dict | None = None, value_steps: int = 0,
                 teacher: str = "feedback", verbose: int = 0):
        super().__init__(verbose)
        if teacher not in self.TEACHERS:
            raise ValueError(f"teacher must be one of {', '.join(self.TEACHERS)}, got {teacher!r}")
        if teacher == "lookahead" and top_lock is not None:
            raise ValueError("top_lock is the linear feedback's; the lookahead keeps its own top")
        self.teacher = teacher
        if isinstance(value_steps, bool) or not isinstance(value_steps, int) or value_steps < 0:
            raise ValueError(f"value_steps must be an integer >= 0, got {value_steps!r}")
        self.value_steps = value_steps
        if top_lock is not None and (isinstance(top_lock, bool)
                                     or not isinstance(top_lock, (int, float))
                                     or not 0.0 < top_lock <= 1.0):
            raise ValueError(f"top_lock must be a number in (0, 1] or null, got {top_lock!r}")
        if disturbances is not None and not isinstance(disturbances, dict):
            raise ValueError(f"disturbances must be a mapping of the env's disturbance "
                             f"arguments or null, got {disturbances!r}")
        self.top_lock = None if top_lock is None else float(top_lock)
        self.disturbances = dict(disturbances or {})
        if lookahead is not None and (isinstance(lookahead, bool)
                                      or not isinstance(lookahead, int) or lookahead < 0):
            raise ValueError(f"lookahead must be an integer >= 0 or null, got {lookahead!r}")
        self.lookahead = lookahead
        for name, v, lo in (("rounds", rounds, 1), ("episodes", episodes, 1),
                            ("epochs", epochs, 1), ("batch_size", batch_size, 1)):
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise ValueError(f"{name} must be an integer >= {lo}, got {v!r}")
        for name, v in (("action_noise", action_noise), ("learning_rate", learning_rate),
                        ("stats_count", stats_count)):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 <= v < 1e12:
                raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
        self.rounds, self.episodes, self.action_noise = rounds, episodes, float(action_noise)
        self.epochs, self.batch_size, self.lr = epochs, batch_size, float(learning_rate)
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int)
                                 or seed < 0):
            raise ValueError(f"seed must be an integer >= 0 or null, got {seed!r}")
        self.stats_count, self.seed = float(stats_count), seed
        self.report: dict = {}

    def apply(self, model) -> None:
        if model.num_timesteps == 0:
            clone_feedback(model, self)
            if self.value_steps:
                self.report["value"] = v = fit_value(model, self.value_steps, self.epochs,
                                                     self.batch_size, self.lr,
                                                     self.report["seed"])
                print(f"CloneFeedback: critic fitted on {v['samples']} steps of the clone's "
                      f"walks (rms error {v['rmse']:.3f}, returns' spread "
                      f"{v['return_std']:.3f})", file=sys.stderr, flush=True)

    def _on_training_start(self) -> None:
        self.apply(self.model)

    def _on_step(self) -> bool:
        return True


class KickProfileClone(BaseCallback):
    """Start a new PPO policy of BentKneeWalkerContinuous-v0 as a behaviour clone of a fixed
    kick profile (agents.controllers.fixed.KickProfilePolicy: constant k, the kick torque inside
    [onset, onset + duration] after heel strike), and its value function on that profile's
    returns, before PPO fine-tunes it.

    The clone is fitted on `steps` env steps of the training envs themselves (their curriculum
    of starts and their VecNormalize, whose statistics these steps also initialise), driven by
    the profile plus Gaussian action noise `noise` (so the clone also meets the states next to
    the profile's walk, each labelled with the profile's own action): least squares on the
    action mean, `epochs` passes; then the value head is regressed on the discounted
    (normalised) rewards to go. The policy's log std is set to `log_std`. The VecNormalize
    statistics are then frozen (its `training` off: observations and rewards keep the scales
    the clone was fitted with; statistics that followed the training episodes, falls
    included, would shift every input of the cloned network under it).
    Like ActionMeanPrior
    it is a prior taken from the fixed-controller search (agents/best_fixed_continuous.json),
    applied once, to a model at step 0::

        callback:
          - agents.learning.clones.KickProfileClone: {profile: own_gait}
    """

    PROFILES = ("own_gait", "from_start")

    def __init__(self, profile: str = "own_gait", steps: int = 16000, epochs: int = 40,
                 noise: float = 0.1, log_std: float = -2.0, seed: int = 0, verbose: int = 0):
        super().__init__(verbose)
        from agents.controllers import kick_profile

        if profile not in self.PROFILES:
            raise ValueError(f"profile must be one of {', '.join(self.PROFILES)} "
                             f"(agents/best_fixed_continuous.json), got {profile!r}")
        for name, v, lo in (("steps", steps, 1), ("epochs", epochs, 1)):
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise ValueError(f"{name} must be an integer >= {lo}, got {v!r}")
        if not (isinstance(noise, (int, float)) and 0 <= noise <= 1):
            raise ValueError(f"noise must be in [0, 1], got {noise!r}")
        self.profile = profile
        self.controls = kick_profile.load()[profile]["controls"]
        self.steps, self.epochs, self.noise = steps, epochs, float(noise)
        self.log_std, self.seed = float(log_std), int(seed)
        self.fit: dict = {}

    def _profile(self, venv):
        import gymnasium as gym

        from agents.controllers.fixed import KickProfilePolicy

        kw = {k: venv.get_attr(k)[0] for k in ("control_dt", "k_range", "ankle_torque_range")}
        env = gym.make("BentKneeWalkerContinuous-v0", **kw)
        c = self.controls
        return KickProfilePolicy(env, c["k"], c["kick_torque"], c["kick_onset"],
                                 c["kick_duration"])

    def apply(self, model) -> None:
        if model.num_timesteps != 0:
            return
        import torch
        from stable_baselines3.common.vec_env import VecNormalize

        venv = model.get_env()
        net = getattr(model.policy, "action_net", None)
        if not isinstance(net, torch.nn.Linear):
            raise ValueError(f"a behaviour-clone prior needs PPO's MlpPolicy, not "
                             f"{type(model.policy).__name__}")
        prof = self._profile(venv)
        norm = venv if isinstance(venv, VecNormalize) else None
        rng = np.random.default_rng(self.seed)
        n_env = venv.num_envs
        venv.seed(self.seed)
        obs = venv.reset()
        raw_obs, labels, rewards, dones = [], [], [], []
        for _ in range(max(1, self.steps // n_env)):
            raw = norm.get_original_obs() if norm is not None else obs
            a, _ = prof.predict(raw)
            raw_obs.append(raw.copy())
            labels.append(a)
            noisy = np.clip(a + self.noise * rng.standard_normal(a.shape), -1.0, 1.0)
            obs, r, done, _ = venv.step(noisy.astype(np.float32))
            rewards.append(r)
            dones.append(done)
        raw_obs, labels = np.concatenate(raw_obs), np.concatenate(labels)
        x = norm.normalize_obs(raw_obs) if norm is not None else raw_obs
        # Rewards to go per env, cut at episode ends; the last 3 / (1 - gamma) steps of the
        # window lack their tails and are not fitted.
        R, D = np.array(rewards), np.array(dones)
        G = returns_to_go(R, D, model.gamma)
        tail = min(len(R) - 1, int(3.0 / (1.0 - model.gamma)))
        keep = np.zeros_like(R, dtype=bool)
        keep[: len(R) - tail] = True
        pol = model.policy
        xt = torch.as_tensor(x, dtype=torch.float32)
        yt = torch.as_tensor(labels, dtype=torch.float32)
        gt = torch.as_tensor(G.reshape(-1), dtype=torch.float32)
        kt = torch.as_tensor(keep.reshape(-1))
        params = list(pol.mlp_extractor.parameters()) + list(pol.action_net.parameters()) + \
            list(pol.value_net.parameters()) + list(pol.features_extractor.parameters())
        opt = torch.optim.Adam(params, lr=1e-3)
        gen = torch.Generator().manual_seed(self.seed)
        n = xt.shape[0]
        for _ in range(self.epochs):
            for idx in torch.randperm(n, generator=gen).split(256):
                lat_pi, lat_vf = pol.mlp_extractor(pol.extract_features(xt[idx]))
                loss = ((pol.action_net(lat_pi) - yt[idx]) ** 2).mean()
                m = kt[idx]
                if m.any():
                    v = pol.value_net(lat_vf).squeeze(-1)
                    loss = loss + ((v[m] - gt[idx][m]) ** 2).mean()
                opt.zero_grad()
                loss.backward()
                opt.step()
        with torch.no_grad():
            pol.log_std.fill_(self.log_std)
            lat_pi, _ = pol.mlp_extractor(pol.extract_features(xt))
            err = (pol.action_net(lat_pi) - yt).abs()
        if norm is not None:
            norm.training = False
        self.fit = {"samples": int(n), "mean_abs_error": err.mean(0).tolist(),
                    "fraction_off_by_0.1": (err > 0.1).float().mean(0).tolist()}
        print(f"KickProfileClone({self.profile}): {n} samples, mean |error| "
                  f"{np.round(self.fit['mean_abs_error'], 4).tolist()}, off by > 0.1 "
                  f"{np.round(self.fit['fraction_off_by_0.1'], 4).tolist()}", flush=True)

    def _on_training_start(self) -> None:
        self.apply(self.model)

    def _on_step(self) -> bool:
        return True


def _policy_mean(model, obs_norm):
    import torch

    pol = model.policy
    feats = pol.extract_features(torch.as_tensor(obs_norm, dtype=torch.float32),
                                 pol.pi_features_extractor)
    return pol.action_net(pol.mlp_extractor.forward_actor(feats))


def clone_loss(mean, labels):
    """Mean squared error of the policy's mean against the controller's (clipped) actions,
    where a label is on a face of the box (|label| = 1: the top's kick torque) of the mean
    clipped to the box: the env makes the same action of any mean beyond the face, and a plain
    least-squares fit of a smooth net sits just inside it (0.9996) and walks a slower gait."""
    m = mean.where(labels.abs() < 1.0, mean.clamp(-1.0, 1.0))
    return ((m - labels) ** 2).mean()


def clone_feedback(model, cfg: CloneFeedback) -> dict:
    """The behaviour cloning of :class:`CloneFeedback` on `model` (in place); returns what it
    did (samples, final loss, the cloned policy's disagreement with the controller)."""
    from agents.controllers.gait_chain_lqr import LOOKAHEAD, build
    from agents.evaluation.episodes import make_env

    top = {} if cfg.top_lock is None else {"top_lock": cfg.top_lock}
    ctrl = build(lookahead=LOOKAHEAD if cfg.lookahead is None else cfg.lookahead, **top)
    own = ctrl.on_own_gait().reset_options
    if cfg.teacher == "lookahead":
        from agents.controllers.step_lookahead import StepLookahead

        ctrl = _Labelled(StepLookahead())
    env = make_env()
    disturbed = None
    if cfg.disturbances:
        disturbed = make_env()
        disturbed.unwrapped.set_disturbances(**cfg.disturbances)  # validates names and ranges
    seed = cfg.seed if cfg.seed is not None else int(getattr(model, "seed", None) or 0)
    rng = np.random.default_rng(seed)
    obs_all: list = []

    def actor(o, r):
        return ctrl.action(o) if r == 0 else _mean_action(model, o)

    for r in range(cfg.rounds):
        for e in range(cfg.episodes):
            opts = own if e % 2 else None
            ep_env = disturbed if disturbed is not None and (e // 2) % 2 else env
            obs, _ = ep_env.reset(seed=seed * 100003 + r * 1009 + e, options=opts)
            for _ in range(200):
                obs_all.append(obs.copy())
                a = actor(obs, r) + cfg.action_noise * rng.standard_normal(5)
                obs, _, term, trunc, _ = ep_env.step(np.clip(a, -1.0, 1.0))
                if term or trunc:
                    break
        X = np.asarray(obs_all, dtype=np.float64)
        _fit_mean(model, X, ctrl.action(X), cfg, seed, r, "CloneFeedback")
    env.close()
    if disturbed is not None:
        disturbed.close()
    return cfg.report


class _Labelled:
    """A one-observation teacher labelling a batch, each observation computed once (DAgger
    relabels every round's growing data set; the lookahead costs some 15 ms a label)."""

    def __init__(self, teacher):
        self.teacher = teacher
        self.labels: dict[bytes, np.ndarray] = {}

    def action(self, observation) -> np.ndarray:
        x = np.asarray(observation, dtype=np.float64)
        rows = np.atleast_2d(x)
        out = np.empty((rows.shape[0], 5))
        for i, row in enumerate(rows):
            key = row.tobytes()
            if key not in self.labels:
                self.labels[key] = self.teacher.action(row)
            out[i] = self.labels[key]
        return out if x.ndim == 2 else out[0]


def returns_to_go(R: np.ndarray, D: np.ndarray, gamma: float) -> np.ndarray:
    """Discounted rewards to go of (steps, envs) rewards R, cut where D marks an episode end."""
    G = np.zeros_like(R)
    acc = np.zeros(R.shape[1])
    for t in range(len(R) - 1, -1, -1):
        acc = R[t] + gamma * acc * (1.0 - D[t])
        G[t] = acc
    return G


def fit_value(model, steps: int, epochs: int, batch_size: int, learning_rate: float,
              seed: int) -> dict:
    """Fit `model`'s value function (the value half of mlp_extractor and value_net) to the
    discounted rewards to go of `steps` steps of its own stochastic rollouts in its training
    envs (their wrappers, disturbances and reward normalisation: what PPO will see), cut at
    episode ends; the steps after an env's last episode end lack their tails and are not
    fitted. Returns the fit's figures."""
    import torch

    venv = model.get_env()
    n_env = venv.num_envs
    venv.seed(seed)
    obs = venv.reset()
    X, R, D = [], [], []
    for _ in range(max(1, steps // n_env)):
        a, _ = model.predict(obs, deterministic=False)
        X.append(obs.copy())
        obs, r, done, _ = venv.step(a)
        R.append(r)
        D.append(done)
    R, D = np.array(R), np.array(D, dtype=np.float64)
    G = returns_to_go(R, D, gamma=model.gamma)
    ended = np.where(D.any(0), len(D) - 1 - np.argmax(D[::-1], axis=0), -1)
    keep = np.arange(len(D))[:, None] <= ended[None, :]
    x = torch.as_tensor(np.asarray(X)[keep], dtype=torch.float32)
    g = torch.as_tensor(G[keep], dtype=torch.float32)
    pol = model.policy
    params = list(pol.mlp_extractor.value_net.parameters()) + list(pol.value_net.parameters())
    opt = torch.optim.Adam(params, lr=learning_rate)
    gen = torch.Generator().manual_seed(seed)

    def value(xb):
        return pol.value_net(pol.mlp_extractor.forward_critic(
            pol.extract_features(xb, pol.vf_features_extractor))).squeeze(-1)

    for _ in range(epochs):
        for idx in torch.randperm(len(x), generator=gen).split(batch_size):
            loss = ((value(x[idx]) - g[idx]) ** 2).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
    with torch.no_grad():
        err = value(x) - g
    return {"samples": int(len(x)), "return_std": float(g.std()),
            "rmse": float(err.pow(2).mean().sqrt())}


def _normalised(model, X) -> np.ndarray:
    """Observations as the model sees them: float32, through its VecNormalize if it has one."""
    vn = model.get_vec_normalize_env()
    Xf = np.asarray(X, dtype=np.float32)
    return Xf if vn is None else np.asarray(vn.normalize_obs(Xf), dtype=np.float32)


def _mean_action(model, observation) -> np.ndarray:
    """The policy's mean action at one observation (a DAgger round acting with the clone)."""
    import torch

    with torch.no_grad():
        return _policy_mean(model, _normalised(model, np.asarray(observation)[None]))[0].numpy()


def _fit_mean(model, X: np.ndarray, labels: np.ndarray, cfg, seed: int, r: int,
              who: str) -> None:
    """One DAgger round's fit: the VecNormalize statistics set to the data's (weight
    cfg.stats_count), then the policy's mean (policy net and action_net) fitted to the labels
    by cfg.loss; cfg.report gets the round's figures."""
    import torch

    vn = model.get_vec_normalize_env()
    if vn is not None and vn.norm_obs:
        vn.obs_rms.mean = X.mean(0)
        vn.obs_rms.var = X.var(0)
        vn.obs_rms.count = cfg.stats_count
    Y = torch.as_tensor(labels, dtype=torch.float32)
    Xn = torch.as_tensor(_normalised(model, X))
    params = (list(model.policy.mlp_extractor.policy_net.parameters())
              + list(model.policy.action_net.parameters()))
    opt = torch.optim.Adam(params, lr=cfg.lr)
    g = torch.Generator().manual_seed(seed + r)
    n = len(X)
    for _ in range(cfg.epochs):
        perm = torch.randperm(n, generator=g)
        for i in range(0, n, cfg.batch_size):
            idx = perm[i:i + cfg.batch_size]
            loss = cfg.loss(_policy_mean(model, Xn[idx]), Y[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()
    with torch.no_grad():
        err = (_policy_mean(model, Xn).clamp(-1, 1) - Y).abs()
    cfg.report = {"samples": n, "round": r, "seed": seed, "mse": float((err ** 2).mean()),
                  "max_abs_error": float(err.max()),
                  "mean_abs_error": float(err.mean())}
    # a clone takes a minute or more: one line a round, so that it is not a silent minute
    print(f"{who}: DAgger round {r + 1} of {cfg.rounds}, {n} samples, mean |error| "
          f"{cfg.report['mean_abs_error']:.4f}", file=sys.stderr, flush=True)
    if cfg.verbose:
        print(f"{who} round {r}: {cfg.report}", flush=True)


class CloneProfileFeedback(CloneFeedback):
    """Start a new PPO policy of BentKneeWalkerContinuous-v0 as a copy of
    agents.controllers.profile_lqr's controller (LQR on a within-step profile along a chain of gaits,
    designed from the model): behaviour cloning with DAgger, as :class:`CloneFeedback` does
    for v0's controller.

    The controller remembers the profile it chose at the last heel strike; the policy sees
    only the observation (the state, phase, time since strike tau and alpha), from which, on
    the nominal walker, the strike state and so the profile are determined. So the labels are
    taken along each episode by the controller shadowing it (its memory follows the episode
    whoever acts), not by a batch call. Episodes of `steps` env steps (8 s by default: the climb
    from the common start takes some 4 s), half at the common start, half on the chain's top
    gait plus the reset noise; round 0 acts with the controller, later rounds with the clone's
    mean, both plus action noise. Then as CloneFeedback (statistics, least squares on the
    mean)::

        callback:
          - agents.learning.clones.CloneProfileFeedback: {rounds: 6, episodes: 16}
    """

    @staticmethod
    def loss(mean, labels):
        # plain least squares: the committed ppo_walker_continuous was cloned so, before
        # clone_loss existed; a refit with clone_loss has not been measured
        return ((mean - labels) ** 2).mean()

    def __init__(self, rounds: int = 6, episodes: int = 16, steps: int = 800,
                 action_noise: float = 0.005, epochs: int = 30, batch_size: int = 512,
                 learning_rate: float = 1e-3, stats_count: float = 1e6,
                 seed: int | None = None, verbose: int = 0):
        super().__init__(rounds, episodes, action_noise, epochs, batch_size, learning_rate,
                         stats_count, None, seed, verbose=verbose)
        if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
            raise ValueError(f"steps must be an integer >= 1, got {steps!r}")
        self.steps = steps

    def apply(self, model) -> None:
        if model.num_timesteps == 0:
            clone_profile_feedback(model, self)


def clone_profile_feedback(model, cfg: CloneProfileFeedback) -> dict:
    """The behaviour cloning of :class:`CloneProfileFeedback` on `model` (in place)."""
    from agents.controllers.kick_profile import env_kwargs
    from agents.controllers.profile_lqr import build
    from agents.evaluation.episodes import make_env
    from bentknee_gym.envs import CONTINUOUS_ID

    env = make_env(CONTINUOUS_ID, **env_kwargs())
    ctrl = build(env)
    own = ctrl.law.on_own_gait().reset_options  # the chain's top gait
    seed = cfg.seed if cfg.seed is not None else int(getattr(model, "seed", None) or 0)
    rng = np.random.default_rng(seed)
    obs_all: list = []
    labels: list = []

    for r in range(cfg.rounds):
        for e in range(cfg.episodes):
            obs, _ = env.reset(seed=seed * 100003 + r * 1009 + e,
                               options=own if e % 2 else None)
            ctrl.reset()
            for _ in range(cfg.steps):
                label = ctrl.predict(obs)[0]
                obs_all.append(obs.copy())
                labels.append(label)
                a = (label if r == 0 else _mean_action(model, obs)) \
                    + cfg.action_noise * rng.standard_normal(2)
                obs, _, term, trunc, _ = env.step(np.clip(a, -1.0, 1.0))
                if term or trunc:
                    break
        _fit_mean(model, np.asarray(obs_all, dtype=np.float64), np.asarray(labels), cfg, seed,
                  r, "CloneProfileFeedback")
    env.close()
    return cfg.report
