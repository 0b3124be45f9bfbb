"""train.py's run folder under misuse: a second writer, a resume of a live run, a resume past
a damaged checkpoint (issue 12). Real train.py processes on tiny budgets."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
TINY = ["--hyperparams-file", "hyperparams/ppo_prior.yml", "--n-envs", "2", "--eval-freq", "128", "--eval-episodes", "1", "--checkpoint-freq",
        "128", "--progress-bar", "false", "--no-benchmark", "--hyperparams",
        json.dumps({"n_steps": 64, "batch_size": 64, "n_epochs": 1})]

pytest.importorskip("stable_baselines3")
pytestmark = pytest.mark.slow  # every test here runs train.py end to end


def train(*args, timeout=300):
    return subprocess.run([sys.executable, str(ROOT / "train.py"), *args], cwd=ROOT, env=ENV,
                          capture_output=True, text=True, timeout=timeout)


def test_a_second_writer_and_a_resume_of_a_live_run_are_refused(tmp_path):
    run = tmp_path / "run"
    live = subprocess.Popen([sys.executable, str(ROOT / "train.py"), "--timesteps", "10000000",
                             "--run-dir", str(run), *TINY], cwd=ROOT, env=ENV,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 120
        while not (run / "state.json").is_file():  # written once the lock is held
            assert live.poll() is None and time.time() < deadline
            time.sleep(0.2)
        for args in (["--timesteps", "256", "--run-dir", str(run), *TINY],
                     ["--resume", str(run)]):
            p = train(*args)
            assert p.returncode == 2, p.stderr[-2000:]
            assert p.stderr.count("\n") == 1 and f"pid {live.pid}" in p.stderr, p.stderr
        assert live.poll() is None  # the live run was not disturbed
    finally:
        live.kill()
        live.wait(30)
    # killed with -9, it leaves no stale lock: the resume is accepted
    p = train("--resume", str(run), "--timesteps", "128")
    assert p.returncode == 0, p.stderr[-2000:]


def test_resume_falls_back_past_a_truncated_checkpoint(tmp_path):
    run = tmp_path / "run"
    p = train("--timesteps", "256", "--run-dir", str(run), *TINY)
    assert p.returncode == 0, p.stderr[-2000:]
    newest = run / "checkpoints" / "model_256_steps.zip"
    data = newest.read_bytes()
    newest.write_bytes(data[: len(data) // 2])
    p = train("--resume", str(run), "--timesteps", "384")
    assert p.returncode == 0, p.stderr[-2000:]
    assert "skipping checkpoint model_256_steps.zip" in p.stderr
    assert "from model_128_steps.zip" in p.stdout
    evals = [json.loads(line) for line in (run / "evaluations.jsonl").read_text().splitlines()]
    assert [e["timesteps"] for e in evals] == [128, 256, 384]
    assert not list(run.glob(".*.tmp*")) and not list(run.glob("checkpoints/.*.tmp*"))
    # every checkpoint damaged: one line, exit 2
    for z in (run / "checkpoints").glob("model_*_steps.zip"):
        z.write_bytes(b"PK\x03\x04 torn")
    p = train("--resume", str(run), "--timesteps", "512")
    assert p.returncode == 2 and "no checkpoint" in p.stderr.splitlines()[-1], p.stderr


def test_resume_skips_checkpoints_of_another_algorithm_or_env(tmp_path):
    """A newer checkpoint that is a SAC model, or a PPO model of the continuous env, is
    skipped by its zip's data JSON (one line each) for the older intact one; a resume that
    finds none of this run fails with one line and leaves config.json as it was."""
    import gymnasium as gym
    from stable_baselines3 import PPO, SAC

    import bentknee_gym  # noqa: F401

    run = tmp_path / "run"
    p = train("--timesteps", "256", "--run-dir", str(run), *TINY)
    assert p.returncode == 0, p.stderr[-2000:]
    ck = run / "checkpoints"
    stats = ck / "model_vecnormalize_256_steps.pkl"
    for steps, model in ((512, SAC("MlpPolicy", gym.make("BentKneeWalker-v0"))),
                         (640, PPO("MlpPolicy", gym.make("BentKneeWalkerContinuous-v0")))):
        model.save(ck / f"model_{steps}_steps.zip")
        (ck / f"model_vecnormalize_{steps}_steps.pkl").write_bytes(stats.read_bytes())
    before = json.loads((run / "config.json").read_text())
    assert "resumed" not in before
    p = train("--resume", str(run), "--timesteps", "384")
    assert p.returncode == 0, p.stderr[-2000:]
    skips = [line for line in p.stderr.splitlines() if "skipping checkpoint" in line]
    assert len(skips) == 2, p.stderr
    assert "model_640_steps.zip" in skips[0] and "observation_space" in skips[0]
    assert "model_512_steps.zip" in skips[1] and "SAC" in skips[1] and "PPO" in skips[1]
    assert "from model_256_steps.zip" in p.stdout
    assert len(json.loads((run / "config.json").read_text())["resumed"]) == 1
    # only foreign checkpoints left: one line, exit 2, config.json untouched
    for z in ck.glob("model_*_steps.zip"):
        if z.name not in ("model_512_steps.zip", "model_640_steps.zip"):
            z.unlink()
    before = (run / "config.json").read_text()
    p = train("--resume", str(run), "--timesteps", "512")
    assert p.returncode == 2 and "no checkpoint" in p.stderr.splitlines()[-1], p.stderr
    assert (run / "config.json").read_text() == before


def test_config_records_normalisation_for_the_loader(tmp_path):
    run = tmp_path / "run"
    p = train("--timesteps", "128", "--run-dir", str(run), *TINY[:-2], "--hyperparams",
              json.dumps({"n_steps": 64, "batch_size": 64, "n_epochs": 1, "normalize": False}))
    assert p.returncode == 0, p.stderr[-2000:]
    assert json.loads((run / "config.json").read_text())["normalize"] is False
    from bentknee_gym import policies
    lp = policies.load(run / "best_model.zip", env_id="BentKneeWalker-v0")
    assert lp.stats is None


def test_resume_already_at_its_timesteps_finishes_cleanly(tmp_path):
    run = tmp_path / "run"
    p = train("--timesteps", "256", "--run-dir", str(run), *TINY)
    assert p.returncode == 0, p.stderr[-2000:]
    # as a run killed between its last checkpoint and that checkpoint's evaluation leaves it
    evals = (run / "evaluations.jsonl").read_text().splitlines()
    (run / "evaluations.jsonl").write_text("\n".join(evals[:-1]) + "\n")
    p = train("--resume", str(run), "--timesteps", "128")  # the newest checkpoint is at 256
    assert p.returncode == 0, p.stderr[-2000:]
    assert json.loads((run / "state.json").read_text())["status"] == "finished"
    evals = [json.loads(line) for line in (run / "evaluations.jsonl").read_text().splitlines()]
    assert evals[-1]["timesteps"] == 256  # the final model was evaluated after all


def test_ctrl_c_in_the_clone_phase_is_one_line_and_exit_130(tmp_path):
    """The main recipe's clone (CloneFeedback) runs before PPO's first step: Ctrl-C there once
    gave a raw traceback. It says where the run is and exits 130; --resume starts it again."""
    import signal

    run = tmp_path / "run"
    # Python turns SIGINT into KeyboardInterrupt only if it was not ignored at its start, and a
    # suite launched in the background (cmd &, nohup) passes it on ignored: as a terminal would
    p = subprocess.Popen([sys.executable, str(ROOT / "train.py"), "--timesteps", "2048",
                          "--no-benchmark", "--progress-bar", "false", "--run-dir", str(run)],
                         cwd=ROOT, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    err = []
    try:
        for line in p.stderr:  # the clone prints a line per DAgger round
            err.append(line)
            if "DAgger round 1 of" in line:
                break
        else:
            raise AssertionError("".join(err)[-2000:])
        p.send_signal(signal.SIGINT)
        # (a kernel compiling on a cold cache under load defers the signal for a while)
        out, rest = p.communicate(timeout=300)
    finally:
        p.kill()
    lines = [x for x in rest.strip().splitlines() if x.strip()]
    assert p.returncode == 130, rest[-2000:]
    # the one line (a DAgger round that ended before the signal may have printed its own)
    said = [x for x in lines if "interrupted" in x]
    assert len(said) == 1 and said[0] == lines[-1] and "--resume" in said[0], rest
    assert all("DAgger round" in x for x in lines[:-1]) and "Traceback" not in rest, rest
    assert json.loads((run / "state.json").read_text())["status"] == "interrupted"


def test_the_main_recipes_clone_untrained_by_rl_walks_from_the_common_start(tmp_path):
    """train.py with no hyperparameters file (hyperparams/ppo.yml, the main command's recipe) on
    a tiny budget: a quarter of its DAgger (4 rounds of 20 episodes, not 8 of 40), the critic's
    fit skipped (it moves no action) and one PPO update at learning rate 0, so the model is the
    recipe's clone of the linear feedback (1.267 m/s) as RL would start from it. It walks two
    tuning episodes from the common start without a fall, faster than every fixed controller
    (1.101 m/s on its own gait)."""
    from agents.evaluation.conditions import nominal
    from agents.evaluation.episodes import env_for, run_episode
    from agents.learning.clones import CloneFeedback
    from agents.learning.policy import load_policy

    run = tmp_path / "run"
    clone = {"rounds": 4, "episodes": 20, "epochs": 200, "value_steps": 0}
    r = train("--timesteps", "512", "--eval-freq", "0", "--checkpoint-freq", "0",
              "--progress-bar", "false", "--no-benchmark", "--run-dir", str(run),
              "--hyperparams", json.dumps({"learning_rate": 0.0, "callback": [
                  {f"{CloneFeedback.__module__}.CloneFeedback": clone}]}), timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    config = json.loads((run / "config.json").read_text())
    assert config["options"]["hyperparams_file"] is None  # the main command's own file
    policy = load_policy(run / "last_model.zip", trusted=True)
    env = env_for(nominal())
    for seed in (20000, 20001):
        ep = run_episode(env, policy, seed)
        assert ep["fall"] is None and ep["speed"] > 1.2, (seed, ep["fall"], ep["speed"])
