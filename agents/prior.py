"""A prior for a new policy's action from the fixed-controller frontier.

PPO's Gaussian policy starts with its action mean near zero, which for BentKneeWalker-v0 is the
paper's controller (0.49 m/s): the mean then has far to travel (a kick of several N m) and
PPO moves it by a fraction of the exploration noise per update. The frontier
(agents/best_fixed.json, written by agents.frontier) already knows the fastest constant
actions. :class:`ActionMeanPrior` starts the policy *at* one of them: the final action layer's
weights are set to zero and its bias to the frontier action, so the untrained deterministic
policy walks that constant action whatever it observes, and training only has to learn the
step-to-step feedback that holds the gait (the constant actions alone are unstable or fall from
the common start). It is a prior taken from the fixed-controller search, not something the
policy found by itself; docs/training.md says so.

It is a Stable-Baselines3 callback so that RL Baselines3 Zoo applies it from
hyperparams/ppo.yml as train.py does (the Zoo's ``callback`` key)::

    callback:
      - agents.prior.ActionMeanPrior: {gait: ceiling}

The prior is applied once, to a model at step 0: a resumed run keeps what it learned.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from agents.baseline import BEST_FIXED_PATH, load_best_fixed

GAITS = ("own_gait", "on_own_gait", "ceiling", "from_start")
FRONT_BEST = "front_best"
"""The prior named by the training reward itself: see :func:`front_best`."""


def front_best(energy_cost_weight: float, path: Path = BEST_FIXED_PATH) -> dict:
    """The gait of best_fixed.json's front (stable constant-action gaits) that the env's reward
    pays most for at this energy weight w: a step of length d and positive work W earns
    d - w W / (m g) = d (1 - w CoT), so a gait earns v (1 - w CoT) per second, and over an
    episode of fixed duration the fastest such rate has the largest return. At w = 0 it is the
    fastest stable gait (own_gait); as w grows it moves down the front to cheaper, slower gaits
    (w 3: 0.66 m/s at CoT 0.11; w 8: 0.47 m/s at CoT 0.05)."""
    w = energy_cost_weight
    if isinstance(w, bool) or not isinstance(w, (int, float)) or not 0 <= w < float("inf"):
        raise ValueError(f"energy_cost_weight must be a finite number >= 0, got {w!r}")
    front = load_best_fixed(path).get("front") or []
    if not front:
        raise ValueError(f"{path} has no front of stable gaits (regenerate it)")
    return max(front, key=lambda p: p["speed"] * (1.0 - w * p["cost_of_transport"]))


def energy_cost_weight_of(env) -> float:
    """The reward's energy weight of an env or of every env of a VecEnv (they must agree)."""
    if hasattr(env, "get_attr"):  # a VecEnv (VecNormalize included)
        ws = set(float(w) for w in env.get_attr("energy_cost_weight"))
        if len(ws) != 1:
            raise ValueError(f"the training envs' energy_cost_weight differ: {sorted(ws)}")
        return ws.pop()
    return float(env.unwrapped.energy_cost_weight)


def prior_action(gait: str | Sequence[float], path: Path = BEST_FIXED_PATH,
                 energy_cost_weight: float | None = None) -> np.ndarray:
    """The action a prior names: a best_fixed.json entry's name, "front_best" (the front's gait
    best for the reward at energy_cost_weight, :func:`front_best`), or the action itself."""
    if isinstance(gait, str):
        if gait == FRONT_BEST and energy_cost_weight is not None:
            return np.asarray(front_best(energy_cost_weight, path)["action"], dtype=np.float32)
        if gait not in GAITS:
            raise ValueError(f"gait must be one of {', '.join(GAITS + (FRONT_BEST,))} or a list "
                             f"of actions in [-1, 1], got {gait!r}")
        return np.asarray(load_best_fixed(path)[gait]["action"], dtype=np.float32)
    a = np.asarray(gait, dtype=np.float32)
    if a.ndim != 1 or not np.all(np.isfinite(a)) or np.any(np.abs(a) > 1):
        raise ValueError(f"gait must be one of {', '.join(GAITS)} or a list of actions in "
                         f"[-1, 1], got {gait!r}")
    return a


def set_action_mean(model, action: np.ndarray) -> None:
    """The policy's mean action becomes `action` for every observation (an on-policy
    Gaussian policy: PPO's or A2C's action_net)."""
    import torch

    net = getattr(model.policy, "action_net", None)
    if not isinstance(net, torch.nn.Linear):
        raise ValueError(f"an action-mean prior needs a policy with a linear action_net "
                         f"(PPO's MlpPolicy), not {type(model.policy).__name__}")
    if net.out_features != action.shape[0]:
        raise ValueError(f"the prior has {action.shape[0]} actions, the policy "
                         f"{net.out_features}")
    with torch.no_grad():
        net.weight.zero_()
        net.bias.copy_(torch.as_tensor(action, dtype=net.bias.dtype))


class ActionMeanPrior(BaseCallback):
    """Start a new policy's action mean at a frontier action (see the module's docstring).

    gait: "own_gait", "on_own_gait", "ceiling" or "from_start" (best_fixed.json's entries),
    "front_best" (the front's gait best for the training envs' own reward, :func:`front_best`:
    for the energy trade-off, where a fast gait's energy cost outweighs its distance), or the
    action itself as a list."""

    def __init__(self, gait: str | Sequence[float] = "own_gait", verbose: int = 0):
        super().__init__(verbose)
        self.gait = gait
        # a bad name fails here, before training starts; front_best waits for the envs
        self.action = None if gait == FRONT_BEST else prior_action(gait)

    def apply(self, model) -> None:
        if model.num_timesteps == 0:
            action = self.action
            if action is None:
                action = prior_action(FRONT_BEST,
                                      energy_cost_weight=energy_cost_weight_of(model.get_env()))
            set_action_mean(model, action)

    def _on_training_start(self) -> None:
        self.apply(self.model)

    def _on_step(self) -> bool:
        return True


class GaitStarts:
    """A start-state curriculum for training envs: with probability `fraction` an episode
    starts on one of the frontier's gaits (best_fixed.json's recorded post-impact state and
    its lock angle, plus the env's reset noise) instead of the common start, so that the
    policy also meets the fast gaits it must learn to hold ("feedback": the top of
    agents.feedback's chain of gaits, 1.27 m/s). Evaluation and the benchmark keep
    the common start (train.py wraps only its training envs).

    A gymnasium.Wrapper factory, for the Zoo's ``env_wrapper`` key and train.py::

        env_wrapper:
          - agents.prior.GaitStarts: {fraction: 0.5, gaits: [own_gait, ceiling]}

    table: "best_fixed" (v0's frontier) or "best_fixed_continuous" (the continuous env's
    gaits at its lock angle, agents.kick_profile).
    """

    EVALUATION = False  # train.py's evaluation env starts as the benchmark's

    TABLES = ("best_fixed", "best_fixed_continuous")

    def __new__(cls, env, fraction: float = 0.5, gaits: Sequence[str] = ("own_gait",),
                table: str = "best_fixed"):
        import gymnasium as gym

        if not (isinstance(fraction, (int, float)) and 0 <= fraction <= 1):
            raise ValueError(f"fraction must be in [0, 1], got {fraction!r}")
        if table not in cls.TABLES:
            raise ValueError(f"table must be one of {', '.join(cls.TABLES)} (agents/TABLE.json:"
                             f" the v0 frontier's or the continuous env's gaits), got {table!r}")
        if table == "best_fixed":
            entries = load_best_fixed()
        else:
            from agents import kick_profile

            entries = kick_profile.load()
        starts = []
        for g in gaits:
            if g == "feedback":  # the top of agents.feedback's chain of gaits (v0)
                if table != "best_fixed":
                    raise ValueError("gaits: feedback names a BentKneeWalker-v0 gait; it needs "
                                     "table best_fixed")
                from agents.feedback import top_start

                starts.append(top_start())
                continue
            if g == FRONT_BEST:  # resolved at the first reset: TrainingReward may come after
                if table != "best_fixed":
                    raise ValueError("gaits: front_best names a BentKneeWalker-v0 gait; it "
                                     "needs table best_fixed")
                starts.append(None)
                continue
            if g not in GAITS or g == "from_start" or g not in entries:
                raise ValueError(f"gaits must name entries of {table}.json with a gait "
                                 f"({', '.join(x for x in GAITS if x != 'from_start')}), "
                                 f"feedback or front_best, got {g!r}")
            starts.append(_start_of(entries[g]))

        class _GaitStarts(gym.Wrapper):
            def __init__(self, env):
                super().__init__(env)
                self._rng = np.random.default_rng(0)
                self._front = None

            def reset(self, *, seed=None, options=None):
                if seed is not None:  # seeded with the env: the same curriculum each run
                    self._rng = np.random.default_rng([seed, 7919])
                if options is None and self._rng.random() < fraction:
                    options = starts[int(self._rng.integers(len(starts)))]
                    if options is None:  # front_best, at the reward this env trains on
                        if self._front is None:
                            self._front = _start_of(front_best(energy_cost_weight_of(self.env)))
                        options = self._front
                return self.env.reset(seed=seed, options=options)

        return _GaitStarts(env)


def _start_of(entry: dict) -> dict:
    """reset() options that start an episode on a best_fixed.json gait."""
    return {"gait": [float(v) for v in entry["state"]],
            "alpha": float(entry["controls"]["alpha_lock"])}


def _env_default_energy_cost_weight() -> float:
    import inspect

    from bentknee_gym.envs._base import WalkerEnvBase

    return float(inspect.signature(WalkerEnvBase.__init__).parameters["energy_cost_weight"]
                 .default)


def training_energy_cost_weight(env_kwargs: dict, hyperparams: dict) -> float:
    """The energy weight a train.py run's training reward had, from its config.json (its
    env_kwargs and its hyperparameters as run): a TrainingReward wrapper sets it on the envs
    after they are made, so it wins; else env_kwargs' energy_cost_weight; else the env's
    default. (train.py drops the file's TrainingReward when --env-kwargs sets the weight.)"""
    wrappers = hyperparams.get("env_wrapper") or []
    for w in wrappers if isinstance(wrappers, list) else [wrappers]:
        if isinstance(w, dict) and "agents.prior.TrainingReward" in w:
            kw = w["agents.prior.TrainingReward"] or {}
            return float(kw.get("energy_cost_weight", _env_default_energy_cost_weight()))
        if w == "agents.prior.TrainingReward":
            return _env_default_energy_cost_weight()
    if "energy_cost_weight" in env_kwargs:
        return float(env_kwargs["energy_cost_weight"])
    return _env_default_energy_cost_weight()


class TrainingReward:
    """The training envs' energy weight of the reward (the env's own energy_cost_weight, 1 by
    default) set from the hyperparams file, so that the Zoo and train.py train on the same
    reward although the Zoo's files carry no env arguments. The benchmark judges speed, falls
    and cost of transport itself, whatever the training reward was.

        env_wrapper:
          - agents.prior.TrainingReward: {energy_cost_weight: 0}
    """

    EVALUATION = True  # train.py's evaluations (which pick the best model) score the same reward

    def __new__(cls, env, energy_cost_weight: float | None = None):
        w = _env_default_energy_cost_weight() if energy_cost_weight is None else \
            energy_cost_weight
        if isinstance(w, bool) or not isinstance(w, (int, float)) or not 0 <= w < float("inf"):
            raise ValueError(f"energy_cost_weight must be a finite number >= 0, got {w!r}")
        env.unwrapped.energy_cost_weight = float(w)
        return env


class TrainingDisturbances:
    """The env's own disturbances (pushes at the hip, uneven ground, randomised masses and
    lengths: the env arguments push_rate, push_impulse, ground_height, mass_fraction,
    length_fraction) set from the hyperparams file, so that a robust recipe is the file alone,
    for train.py and the Zoo alike. The evaluation env gets them too (train.py keeps the best
    model by its evaluations: the one that walks best under them); the benchmark runs its own
    conditions whatever the training saw.

        env_wrapper:
          - agents.prior.TrainingDisturbances: {push_rate: 1.0, push_impulse: 0.4}
    """

    EVALUATION = True

    def __new__(cls, env, **disturbances: float):
        env.unwrapped.set_disturbances(**disturbances)  # validates names and ranges
        return env


class CloneFeedback(BaseCallback):
    """Start a new PPO policy as a copy of agents.feedback's controller (LQR along a chain of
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

        callback:
          - agents.prior.CloneFeedback: {rounds: 8, episodes: 40}
    """

    @staticmethod
    def loss(mean, labels):
        return clone_loss(mean, labels)

    def __init__(self, rounds: int = 8, episodes: int = 40, action_noise: float = 0.005,
                 epochs: int = 100, batch_size: int = 256, learning_rate: float = 1e-3,
                 stats_count: float = 1e6, lookahead: int | None = None,
                 seed: int | None = None, verbose: int = 0):
        super().__init__(verbose)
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

    def _on_training_start(self) -> None:
        self.apply(self.model)

    def _on_step(self) -> bool:
        return True


class KickProfileClone(BaseCallback):
    """Start a new PPO policy of BentKneeWalkerContinuous-v0 as a behaviour clone of a fixed
    kick profile (agents.baseline.KickProfilePolicy: constant k, the kick torque inside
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
          - agents.prior.KickProfileClone: {profile: own_gait}
    """

    PROFILES = ("own_gait", "from_start")

    def __init__(self, profile: str = "own_gait", steps: int = 16000, epochs: int = 40,
                 noise: float = 0.1, log_std: float = -2.0, seed: int = 0, verbose: int = 0):
        super().__init__(verbose)
        from agents import kick_profile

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

        from agents.baseline import KickProfilePolicy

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
        G = np.zeros_like(R)
        acc = np.zeros(n_env)
        for t in range(len(R) - 1, -1, -1):
            acc = R[t] + model.gamma * acc * (1.0 - D[t])
            G[t] = acc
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
    from agents.baseline import make_env
    from agents.feedback import LOOKAHEAD, build

    ctrl = build(lookahead=LOOKAHEAD if cfg.lookahead is None else cfg.lookahead)
    own = ctrl.on_own_gait().reset_options
    env = make_env()
    seed = cfg.seed if cfg.seed is not None else int(getattr(model, "seed", None) or 0)
    rng = np.random.default_rng(seed)
    obs_all: list = []

    def actor(o, r):
        return ctrl.action(o) if r == 0 else _mean_action(model, o)

    for r in range(cfg.rounds):
        for e in range(cfg.episodes):
            opts = own if e % 2 else None
            obs, _ = env.reset(seed=seed * 100003 + r * 1009 + e, options=opts)
            for _ in range(200):
                obs_all.append(obs.copy())
                a = actor(obs, r) + cfg.action_noise * rng.standard_normal(5)
                obs, _, term, trunc, _ = env.step(np.clip(a, -1.0, 1.0))
                if term or trunc:
                    break
        X = np.asarray(obs_all, dtype=np.float64)
        _fit_mean(model, X, ctrl.action(X), cfg, seed, r, "CloneFeedback")
    env.close()
    return cfg.report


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
    if cfg.verbose:
        print(f"{who} round {r}: {cfg.report}", flush=True)


class CloneProfileFeedback(CloneFeedback):
    """Start a new PPO policy of BentKneeWalkerContinuous-v0 as a copy of
    agents.profile_feedback's controller (LQR on a within-step profile along a chain of gaits,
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
          - agents.prior.CloneProfileFeedback: {rounds: 6, episodes: 16}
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
                         stats_count, None, seed, verbose)
        if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
            raise ValueError(f"steps must be an integer >= 1, got {steps!r}")
        self.steps = steps

    def apply(self, model) -> None:
        if model.num_timesteps == 0:
            clone_profile_feedback(model, self)


def clone_profile_feedback(model, cfg: CloneProfileFeedback) -> dict:
    """The behaviour cloning of :class:`CloneProfileFeedback` on `model` (in place)."""
    from agents.baseline import make_env
    from agents.kick_profile import CONT_ID, env_kwargs
    from agents.profile_feedback import build

    env = make_env(CONT_ID, **env_kwargs())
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
