"""One training run: the envs, the model, the callbacks (checkpoints, evaluations, a clean
stop) and the training loop. The end-of-run benchmark of the best model is
agents.benchmark.benchmark_run (a layer above: it measures against the controllers).

Ctrl-C (SIGINT) or SIGTERM: training stops after the current env step, the model, the
VecNormalize statistics (and the replay buffer) are saved as they were at the last completed
update, and train() returns "interrupted" (train.py exits 130). A resume continues from the
newest checkpoint with its statistics and step count. The same seed and options give the same
learning curve on the same machine (one torch thread, DummyVecEnv, seeded envs and evaluation
episodes).
"""

from __future__ import annotations

import copy
import json
import os
import signal
import sys
import time

import numpy as np

from agents.learning.hyperparams import (ROOT, ZOO_KEYS, algo_class, make_callbacks, schedule,
                                         wrap_env)
from agents.learning.options import OptionError, env_kwargs_of
from agents.learning.run_folder import (Run, save_checkpoint, save_model, save_vecnormalize,
                                        selection_score)
from bentknee_gym.runio import atomic_write


def setup_process(opts) -> None:
    """Torch's threads and every generator's seed, before any env or model exists; a seed
    of --seeds ends with its parent."""
    import torch
    from stable_baselines3.common.utils import set_random_seed

    from agents.learning.parent_watch import exit_with_parent

    exit_with_parent()
    sys.path.insert(0, str(ROOT))  # agents/ lives beside train.py, not in the package
    torch.set_num_threads(opts.torch_threads)
    set_random_seed(opts.seed)


# ---------------------------------------------------------------------------------------------
# The environments: n_envs seeded copies in a VecEnv for training, one env for evaluation
# ---------------------------------------------------------------------------------------------
def make_envs(opts, hp: dict, run: Run, ckpt):
    import gymnasium as gym
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    env_kwargs = env_kwargs_of(opts)
    start_steps = ckpt[0] if ckpt else 0
    subproc = opts.vec_env == "subproc" and opts.n_envs > 1
    # "module:id" so that worker processes register the environments themselves.
    venv = make_vec_env(f"bentknee_gym:{opts.env_id}", n_envs=opts.n_envs,
                        seed=opts.seed + start_steps,  # fresh episodes after a resume, seeded
                        env_kwargs=env_kwargs, monitor_dir=str(run.dir / "monitor"),
                        monitor_kwargs={"override_existing": not run.resumed},
                        wrapper_class=wrap_env(hp),
                        vec_env_cls=SubprocVecEnv if subproc else DummyVecEnv)
    if hp.get("normalize", False):
        if ckpt and ckpt[2] is not None:
            # The checkpoint's flags too: a prior that froze the statistics
            # (agents.learning.clones.KickProfileClone sets training False) stays frozen on resume,
            # and a normalize: {norm_reward: false} run keeps its raw rewards.
            venv = VecNormalize.load(str(ckpt[2]), venv)
        else:
            norm = hp["normalize"] if isinstance(hp["normalize"], dict) else {}
            venv = VecNormalize(venv, **{"gamma": hp.get("gamma", 0.99), **norm})
    eval_env = gym.make(opts.env_id, **env_kwargs)
    wrap = wrap_env(hp, evaluation=True)
    return venv, (eval_env if wrap is None else wrap(eval_env))


# ---------------------------------------------------------------------------------------------
# The model: new from the hyperparameters, or the checkpoint's with its step count
# ---------------------------------------------------------------------------------------------
def make_model(opts, hp: dict, venv, run: Run, ckpt):
    from stable_baselines3.common.noise import NormalActionNoise

    t_start = time.time()
    cls = algo_class(opts.algo)
    if ckpt:
        model = cls.load(str(ckpt[1]), env=venv, device="cpu", tensorboard_log=str(run.dir / "tb"))
        rb = run.ckpt_dir / "replay_buffer.pkl"
        if opts.algo != "ppo" and rb.is_file():
            model.load_replay_buffer(str(rb))
        print(f"resumed {run.dir} at {model.num_timesteps} steps from {ckpt[1].name}", flush=True)
        return model
    kw = {k: v for k, v in hp.items() if k not in ZOO_KEYS or k == "policy_kwargs"}
    for key in ("learning_rate", "clip_range"):
        if key in kw:
            kw[key] = schedule(kw[key])
    if "noise_std" in hp:
        n_act = venv.action_space.shape[0]
        kw["action_noise"] = NormalActionNoise(np.zeros(n_act), hp["noise_std"] * np.ones(n_act))
    model = cls(hp.get("policy", "MlpPolicy"), venv, seed=opts.seed, device="cpu",
                verbose=opts.verbose, tensorboard_log=str(run.dir / "tb"), **kw)
    for cb in make_callbacks(hp):  # the action-mean prior: a new model starts from it
        try:
            cb.apply(model)
        except ValueError as e:
            raise OptionError(f"--hyperparams: callback: {e}") from None
    # A new model's initialisation counts as training time: a behaviour-cloned prior
    # (agents.learning.clones.CloneFeedback) takes longer than the RL after it.
    run.state["wall_time_s"] = round(time.time() - t_start, 1) + float(
        run.state.get("wall_time_s", 0.0))
    return model


# ---------------------------------------------------------------------------------------------
# Callbacks: checkpoints, evaluation, Ctrl-C
# ---------------------------------------------------------------------------------------------
class StopRequested:
    """SIGINT / SIGTERM set a flag; training stops at the next env step (a second Ctrl-C
    raises KeyboardInterrupt at once, still caught in train())."""

    def __init__(self):
        self.flag = False
        self._old = {}

    def __enter__(self):
        for s in (signal.SIGINT, signal.SIGTERM):
            self._old[s] = signal.signal(s, self._handler)
        return self

    def _handler(self, signum, frame):
        if self.flag:
            raise KeyboardInterrupt
        self.flag = True
        print(f"\n{signal.Signals(signum).name}: stopping after this env step and saving "
              f"(again to abort at once)", file=sys.stderr, flush=True)

    def __exit__(self, *exc):
        for s, h in self._old.items():
            signal.signal(s, h)
        return False


class Snapshot:
    """What a clean stop restores: the step count and the VecNormalize statistics as they
    were when the last completed update ended (a rollout cut short is redone on resume)."""

    def __init__(self, model):
        self.model = model
        self.on_policy = not hasattr(model, "replay_buffer")
        self.take()

    def take(self):
        self.steps = self.model.num_timesteps
        vn = self.model.get_vec_normalize_env()
        self.rms = None if vn is None else (copy.deepcopy(vn.obs_rms), copy.deepcopy(vn.ret_rms))

    def restore(self):
        if not self.on_policy:
            return  # off-policy: every transition so far is in the replay buffer
        self.model.num_timesteps = self.steps
        vn = self.model.get_vec_normalize_env()
        if vn is not None and self.rms is not None:
            vn.obs_rms, vn.ret_rms = copy.deepcopy(self.rms[0]), copy.deepcopy(self.rms[1])


def disturbance_mix(env):
    """The DisturbanceMix in env's wrappers, or None."""
    from agents.learning.priors import DisturbanceMix

    while env is not None:
        if isinstance(env, DisturbanceMix):
            return env
        env = getattr(env, "env", None)
    return None


def evaluate(model, eval_env, opts, t_start: float) -> dict:
    """The fixed evaluation episodes with the current deterministic policy (raw rewards), and
    each condition's mean return under a DisturbanceMix. "score", what the kept model is
    chosen by: with --select worst the worst condition's mean return, each condition walked by
    every n-th episode (n conditions); with --select mean the mean return, the conditions as
    the mix draws them."""
    from agents import evaluation as ev
    from agents.learning.policy import SB3Policy

    pol = SB3Policy(model, model.get_vec_normalize_env())
    mix = disturbance_mix(eval_env)
    names = ["none"] if mix is None else mix.names
    eps, walked = [], []
    try:
        for i in range(opts.eval_episodes):
            if mix is not None and opts.select == "worst":
                mix.condition = i % len(names)
            eps.append(ev.run_episode(eval_env, pol, opts.eval_seed + i))
            walked.append(0 if mix is None else mix.walked)
    finally:
        if mix is not None:
            mix.condition = None
    s = ev.summarise(eps)
    by_condition = {name: float(np.mean([e["return"] for e, w in zip(eps, walked) if w == c]))
                    for c, name in enumerate(names) if c in walked}
    worst = min(by_condition.values())
    return {"timesteps": int(model.num_timesteps), "returns": [e["return"] for e in eps],
            "lengths": [e["steps"] for e in eps], "mean_return": s["return_mean"],
            "conditions": [names[w] for w in walked], "condition_returns": by_condition,
            "worst_return": worst, "score": worst if opts.select == "worst" else s["return_mean"],
            "speed": s["speed_mean"], "success_rate": s["success_rate"],
            "cost_of_transport": s["cost_of_transport"], "step_length": s["step_length"],
            "period": s["period"], "wall_time": time.time() - t_start}


def make_callback(opts, run: Run, eval_env, stop: StopRequested, start_steps: int,
                  t_start: float):
    """Checkpoints and evaluations at multiples of their frequencies in env steps (so they
    fall at the same steps after a resume), clean stops, and the Snapshot."""
    from stable_baselines3.common.callbacks import BaseCallback

    def next_multiple(freq: int, steps: int) -> int:
        return (steps // freq + 1) * freq if freq > 0 else np.iinfo(np.int64).max

    class RunCallback(BaseCallback):
        def __init__(self):
            super().__init__()
            self.snapshot = None
            self.evals = []
            f = run.dir / "evaluations.jsonl"
            if run.resumed and f.is_file():
                with open(f) as fh:
                    self.evals = [json.loads(line) for line in fh if line.strip()]
                # Evaluations after the checkpoint belong to a branch about to be redone.
                self.evals = [e for e in self.evals if e["timesteps"] <= start_steps]
                self._write_evals()
            self.best = max(map(selection_score, self.evals), default=-np.inf)

        def _on_training_start(self) -> None:
            self.snapshot = Snapshot(self.model)
            self.next_ckpt = next_multiple(opts.checkpoint_freq, self.model.num_timesteps)
            self.next_eval = next_multiple(opts.eval_freq, self.model.num_timesteps)

        def _on_rollout_start(self) -> None:
            # The previous rollout has been trained on: a clean point to snapshot and save.
            self.snapshot.take()
            if self.model.num_timesteps >= self.next_ckpt:
                save_checkpoint(self.model, run)
                self.next_ckpt = next_multiple(opts.checkpoint_freq, self.model.num_timesteps)
            if self.model.num_timesteps >= self.next_eval:
                self.evaluate()
                self.next_eval = next_multiple(opts.eval_freq, self.model.num_timesteps)

        def _on_step(self) -> bool:
            return not stop.flag

        def evaluate(self) -> None:
            r = evaluate(self.model, eval_env, opts, t_start)
            self.evals.append(r)
            self._write_evals()
            # A resume that is already at its --timesteps never calls learn(), which is what
            # makes SB3's logger: the evaluation is kept, TensorBoard just does not see it.
            if getattr(self.model, "_logger", None) is not None:
                for k in ("mean_return", "speed", "success_rate", "cost_of_transport"):
                    self.logger.record(f"eval/{k}", r[k])
                self.logger.dump(self.model.num_timesteps)
            if r["score"] > self.best:
                self.best = r["score"]
                save_model(self.model, run.dir / "best_model.zip")
                save_vecnormalize(self.model, run.dir / "best_vecnormalize.pkl")
                run.state.update(best={k: r[k] for k in ("timesteps", "mean_return", "score",
                                                         "speed", "success_rate")})
                run.write_state()
            if opts.verbose or not opts.progress_bar:
                worst = "" if len(r["condition_returns"]) < 2 else \
                    f" (worst condition {r['worst_return']:.3f})"
                print(f"eval at {r['timesteps']}: return {r['mean_return']:.3f}{worst}, speed "
                      f"{r['speed']:.3f} m/s, success {r['success_rate']:.2f}, cost of "
                      f"transport {r['cost_of_transport']:.3f}", flush=True)

        def _write_evals(self) -> None:
            with atomic_write(run.dir / "evaluations.jsonl") as f:
                for e in self.evals:
                    f.write(json.dumps(e) + "\n")
            if self.evals:
                col = lambda k: np.array([e[k] for e in self.evals])  # noqa: E731
                with atomic_write(run.dir / "evaluations.npz", "wb") as f:
                    np.savez(f, timesteps=col("timesteps"), results=col("returns"),
                             ep_lengths=col("lengths"), speed=col("speed"),
                             success_rate=col("success_rate"),
                             cost_of_transport=col("cost_of_transport"))

    return RunCallback()


# ---------------------------------------------------------------------------------------------
# Training: until opts.timesteps, or a clean stop on Ctrl-C; then the last and best models
# ---------------------------------------------------------------------------------------------
def train(model, opts, run: Run, eval_env, start_steps: int) -> str:
    """Train to opts.timesteps; returns "finished" or "interrupted"."""
    t_start = time.time()
    status = "finished"
    run.state.update(status="running", pid=os.getpid(), timesteps_target=opts.timesteps)
    run.write_state()
    print(f"run folder {run.dir}: {opts.algo.upper()} on {opts.env_id}, {opts.n_envs} envs, "
          f"seed {opts.seed}, {model.num_timesteps} -> {opts.timesteps} steps", flush=True)
    with StopRequested() as stop:
        # Evaluations' wall_time counts the earlier segments of a resumed run too (the
        # seeds' learning curves against wall-clock read it).
        callback = make_callback(opts, run, eval_env, stop, start_steps,
                                 t_start - float(run.state.get("wall_time_s", 0.0)))
        try:
            remaining = opts.timesteps - model.num_timesteps
            if remaining > 0:
                model.learn(total_timesteps=remaining, callback=callback,
                            reset_num_timesteps=False, tb_log_name=opts.algo.upper(),
                            progress_bar=opts.progress_bar)
            if stop.flag:
                status = "interrupted"
        except KeyboardInterrupt:
            status = "interrupted"
        # Saving is not interrupted by a further Ctrl-C.
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        if status == "interrupted" and callback.snapshot is not None:
            callback.snapshot.restore()
        elif status == "finished" and opts.eval_freq > 0 and \
                (not callback.evals or callback.evals[-1]["timesteps"] != model.num_timesteps):
            callback.model = model
            callback.evaluate()  # the final model is a candidate for best too
        save_checkpoint(model, run)
        save_model(model, run.dir / "last_model.zip")
        save_vecnormalize(model, run.dir / "last_vecnormalize.pkl")
        if not (run.dir / "best_model.zip").is_file():  # no evaluation ran: the last is best
            save_model(model, run.dir / "best_model.zip")
            save_vecnormalize(model, run.dir / "best_vecnormalize.pkl")
        run.state.update(status=status, timesteps=int(model.num_timesteps),
                         wall_time_s=round(time.time() - t_start, 1)
                         + run.state.get("wall_time_s", 0.0))
        run.state.pop("pid", None)
        run.write_state()
    print(f"{status} at {model.num_timesteps} steps after {time.time() - t_start:.0f} s; "
          f"saved to {run.dir}", flush=True)
    return status
