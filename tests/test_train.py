"""train.py end to end: every artefact, --config, resume, reproducibility, Ctrl-C.

Each run is a subprocess of a few thousand env steps in a temporary folder, with tiny PPO
rollouts so that several updates, evaluations and checkpoints happen.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
TRAIN = ROOT / "train.py"

pytest.importorskip("stable_baselines3")
pytest.importorskip("yaml")

# 4 envs x 64 steps = 256 steps per update; evaluation and checkpoint every 512 steps.
# train.py's mechanics on the constant-action prior's recipe: it needs no behaviour clone
# (the default recipe's takes a minute or more).
TINY = ["--hyperparams-file", "hyperparams/ppo_prior.yml", "--n-envs", "4", "--eval-freq", "512", "--eval-episodes", "2", "--checkpoint-freq",
        "512", "--progress-bar", "false", "--hyperparams",
        json.dumps({"n_steps": 64, "batch_size": 64, "n_epochs": 2})]


def run(args, timeout=300, check=True):
    p = subprocess.run([sys.executable, str(TRAIN), *args], cwd=ROOT, capture_output=True,
                       text=True, timeout=timeout)
    if check and p.returncode != 0:
        raise AssertionError(f"train.py {' '.join(args)} exited {p.returncode}\n"
                             f"stdout:\n{p.stdout[-3000:]}\nstderr:\n{p.stderr[-3000:]}")
    return p


def load_json(p: Path):
    with open(p) as f:
        return json.load(f)


def policy_params(zip_path: Path) -> list[np.ndarray]:
    from stable_baselines3 import PPO

    m = PPO.load(str(zip_path), device="cpu")
    return [v.detach().numpy().copy() for v in m.policy.state_dict().values()]


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    """A 1024-step run from a YAML --config (one option overridden on the command line),
    ending with a one-episode benchmark."""
    d = tmp_path_factory.mktemp("train")
    cfg = d / "cfg.yaml"
    cfg.write_text("timesteps: 4096\nseed: 3\nn-envs: 4\nenv_kwargs:\n  energy_cost_weight: 0.5\n")
    run_dir = d / "run"
    p = run(["--config", str(cfg), "--timesteps", "1024", "--run-dir", str(run_dir), *TINY,
             "--benchmark-episodes", "1"])
    return run_dir, p


@pytest.mark.slow
def test_every_artefact_is_written(first_run):
    run_dir, p = first_run
    cfg = load_json(run_dir / "config.json")
    opts = cfg["options"]
    # --config applied, the command line wins over it, every option recorded
    assert opts["seed"] == 3 and opts["timesteps"] == 1024
    assert opts["env_kwargs"] == {"energy_cost_weight": 0.5}
    import bentknee_gym

    assert cfg["versions"]["bentknee_gym"] == bentknee_gym.__version__
    import dataclasses

    import train

    assert set(opts) == {f.name for f in dataclasses.fields(train.Options)}
    # the hyperparameters: the file's entry for the env, with --hyperparams on top
    assert cfg["hyperparams"]["n_steps"] == 64 and cfg["hyperparams"]["gamma"] == 0.98
    assert cfg["hyperparams"]["policy_kwargs"]["log_std_init"] == -2.0
    state = load_json(run_dir / "state.json")
    assert state["status"] == "finished" and state["timesteps"] == 1024
    for f in ("best_model.zip", "best_vecnormalize.pkl", "last_model.zip",
              "last_vecnormalize.pkl", "evaluations.npz", "evaluations.jsonl",
              "checkpoints/model_512_steps.zip", "checkpoints/model_vecnormalize_512_steps.pkl",
              "checkpoints/model_1024_steps.zip",
              "benchmark/benchmark.json", "benchmark/benchmark.md", "benchmark/benchmark.png"):
        assert (run_dir / f).is_file(), f
    assert len(list((run_dir / "monitor").glob("*.monitor.csv"))) == 4
    assert list((run_dir / "tb").rglob("events.out.tfevents.*"))
    ev = np.load(run_dir / "evaluations.npz")
    assert list(ev["timesteps"]) == [512, 1024]
    assert ev["results"].shape == (2, 2)
    # the benchmark's table was printed and names the run's policy and both baselines
    assert "| nominal |" in p.stdout and "best fixed" in p.stdout and "paper" in p.stdout
    assert "linear feedback along gaits" in p.stdout  # the strongest non-learned row
    bench = load_json(run_dir / "benchmark" / "benchmark.json")
    assert any("(best)" in n for n in bench["results"])


@pytest.mark.slow
def test_resume_continues_step_count_and_statistics(first_run, tmp_path):
    import shutil

    src, _ = first_run
    run_dir = tmp_path / "run"
    shutil.copytree(src, run_dir)
    vn_before = (run_dir / "checkpoints" / "model_vecnormalize_1024_steps.pkl").read_bytes()
    p = run(["--resume", str(run_dir), "--timesteps", "1536", "--no-benchmark"])
    assert "resumed" in p.stdout and "at 1024 steps" in p.stdout
    state = load_json(run_dir / "state.json")
    assert state["status"] == "finished" and state["timesteps"] == 1536
    assert (run_dir / "checkpoints" / "model_1536_steps.zip").is_file()
    cfg = load_json(run_dir / "config.json")
    assert cfg["options"]["timesteps"] == 1536 and len(cfg["resumed"]) == 1
    assert cfg["options"]["seed"] == 3  # from the saved run, not the defaults
    from stable_baselines3 import PPO

    assert PPO.load(str(run_dir / "last_model.zip"), device="cpu").num_timesteps == 1536
    ev = np.load(run_dir / "evaluations.npz")
    assert list(ev["timesteps"]) == [512, 1024, 1536]
    # the statistics carried on from the checkpoint's (more observations counted)
    import pickle

    before = pickle.loads(vn_before)
    with open(run_dir / "last_vecnormalize.pkl", "rb") as f:
        after = pickle.load(f)
    assert after.obs_rms.count > before.obs_rms.count
    # the TensorBoard log continues in the same folder
    assert len(list((run_dir / "tb").iterdir())) == 1
    # a structural option cannot change on resume
    bad = run(["--resume", str(run_dir), "--algo", "sac"], check=False)
    assert bad.returncode != 0 and "cannot change" in bad.stderr


@pytest.mark.slow
def test_same_seed_same_learning_curve(first_run, tmp_path):
    src, _ = first_run
    run_dir = tmp_path / "again"
    run(["--config", str(src / "config.json"), "--run-dir", str(run_dir), "--no-benchmark"])
    a = [json.loads(x) for x in (src / "evaluations.jsonl").read_text().splitlines()]
    b = [json.loads(x) for x in (run_dir / "evaluations.jsonl").read_text().splitlines()]
    assert [e["returns"] for e in a] == [e["returns"] for e in b]
    for x, y in zip(policy_params(src / "last_model.zip"),
                    policy_params(run_dir / "last_model.zip")):
        np.testing.assert_array_equal(x, y)
    ma = (src / "monitor" / "0.monitor.csv").read_text().splitlines()[2:]
    mb = (run_dir / "monitor" / "0.monitor.csv").read_text().splitlines()[2:]
    assert [r.split(",")[:2] for r in ma] == [r.split(",")[:2] for r in mb]


@pytest.mark.slow
def test_sigint_saves_model_and_stats(tmp_path):
    run_dir = tmp_path / "interrupted"
    proc = subprocess.Popen([sys.executable, str(TRAIN), "--timesteps", "1000000", "--run-dir",
                             str(run_dir), *TINY, "--no-benchmark"], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        first = run_dir / "checkpoints" / "model_512_steps.zip"
        t0 = time.time()
        while not first.is_file():
            assert proc.poll() is None, proc.communicate()
            assert time.time() - t0 < 180, "no checkpoint within 180 s"
            time.sleep(0.2)
        time.sleep(1.0)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, (out, err)
    assert "SIGINT" in err and "--resume" in out
    state = load_json(run_dir / "state.json")
    assert state["status"] == "interrupted"
    steps = state["timesteps"]
    # rolled back to the last completed update: a whole number of 256-step rollouts
    assert steps >= 512 and steps % 256 == 0
    for f in ("last_model.zip", "last_vecnormalize.pkl", f"checkpoints/model_{steps}_steps.zip",
              f"checkpoints/model_vecnormalize_{steps}_steps.pkl"):
        assert (run_dir / f).is_file(), f
    from stable_baselines3 import PPO

    assert PPO.load(str(run_dir / "last_model.zip"), device="cpu").num_timesteps == steps
    # and it resumes from exactly there
    p = run(["--resume", str(run_dir), "--timesteps", str(steps + 256), "--no-benchmark"])
    assert f"at {steps} steps" in p.stdout
    assert load_json(run_dir / "state.json")["timesteps"] == steps + 256


def test_help_lists_every_option():
    p = run(["--help"])
    for flag in ("--env-id", "--timesteps", "--n-envs", "--seed", "--algo", "--env-kwargs",
                 "--run-dir", "--resume", "--eval-freq", "--config"):
        assert flag in p.stdout, flag


def test_importing_train_runs_nothing(tmp_path):
    """The guard: an import (what a SubprocVecEnv worker does to the main module) parses no
    arguments, imports no torch and writes nothing."""
    code = ("import sys; sys.argv = ['train.py', '--timesteps', 'not-a-number']; import train; "
            "assert 'torch' not in sys.modules and 'stable_baselines3' not in sys.modules; "
            "print(sorted(f.name for f in __import__('dataclasses').fields(train.Options))[:2])")
    p = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                       env={**__import__("os").environ, "PYTHONPATH": str(ROOT)}, timeout=60)
    assert p.returncode == 0, p.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_subproc_vec_env_trains(tmp_path):
    """Two worker processes (forkserver: each imports train.py as a module) train 256 steps."""
    run_dir = tmp_path / "sub"
    run(["--hyperparams-file", "hyperparams/ppo_prior.yml", "--vec-env", "subproc", "--n-envs", "2", "--timesteps", "256", "--eval-freq", "0",
         "--run-dir", str(run_dir), "--no-benchmark", "--progress-bar", "false",
         "--hyperparams", json.dumps({"n_steps": 64, "batch_size": 64, "n_epochs": 1})])
    assert load_json(run_dir / "state.json")["timesteps"] == 256
    assert len(list((run_dir / "monitor").glob("*.monitor.csv"))) == 2


BAD = [
    (["--timesteps", "0"], "--timesteps must be an integer in [1, 1000000000]"),
    (["--timesteps", "10000000000"], "--timesteps must be an integer in [1, 1000000000]"),
    (["--n-envs", "0"], "--n-envs must be an integer in [1, 256]"),
    (["--n-envs", "100000"], "--n-envs must be an integer in [1, 256]"),
    (["--eval-episodes", "0"], "--eval-episodes must be an integer in [1, 1000]"),
    (["--benchmark-episodes", "5000"], "--benchmark-episodes must be an integer in [1, 1000]"),
    (["--checkpoint-freq", "10000000000"], "--checkpoint-freq must be an integer in [0, "),
    (["--torch-threads", "1000"], "--torch-threads must be an integer in [1, 256]"),
    (["--seeds", *map(str, range(101))], "--seeds must be at most 100 seeds"),
    (["--seeds", "0", "--parallel", "1000"], "--parallel must be an integer in [1, 256]"),
    (["--sim-tol", "0.5"], "--sim-tol must be a number in (0, 0.01]"),
    (["--env-id", "Walker2d-v5"], "--env-id must be one of BentKneeWalker-v0"),
    (["--env-kwargs", '{"alpha": 99}'], "--env-kwargs: alpha must be a finite number in [0, 30]"),
    (["--env-kwargs", '{"no_such": 1}'], "--env-kwargs: unknown argument(s) no_such"),
    (["--env-kwargs", "[1, 2]"], "--env-kwargs: expected a JSON object"),
    (["--hyperparams", '{"n_step": 64}'], "--hyperparams: unknown key(s) n_step for ppo"),
    (["--config", "does-not-exist.yaml"], "--config does-not-exist.yaml: cannot read it"),
    (["--hyperparams-file", "hyperparams/ppo_profile.yml"],
     "hyperparams/ppo_profile.yml has no entry for BentKneeWalker-v0"),
    (["--hyperparams-file", "nope.yml"], "--hyperparams-file nope.yml: cannot read it"),
    (["--hyperparams-file", "hyperparams/ppo_feedback.yml", "--env-id",
      "BentKneeWalkerContinuous-v0"], "ppo_feedback.yml has no entry for BentKneeWalkerContinuous"),
]


@pytest.mark.parametrize("args,message", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_option_is_one_line_and_creates_nothing(tmp_path, monkeypatch, capsys, args,
                                                    message):
    import train

    monkeypatch.chdir(tmp_path)
    run_dir = tmp_path / "never"
    try:
        status = train.main([*args, "--run-dir", str(run_dir)])
    except SystemExit as e:  # argparse's own errors
        status = e.code
    err = capsys.readouterr().err
    assert status == 2
    assert message in err.strip().splitlines()[-1], err
    assert list(tmp_path.iterdir()) == []


def test_bad_option_exit_status_at_the_command_line(tmp_path):
    p = run(["--n-envs", "0", "--run-dir", str(tmp_path / "never")], check=False)
    assert p.returncode == 2 and p.stderr.strip() == "train.py: error: --n-envs must be an " \
        "integer in [1, 256], got 0"
    assert not (tmp_path / "never").exists()


def test_the_algorithms_train_accepts_are_the_loaders():
    from agents.learning.options import ALGOS

    from bentknee_gym.policies import ALGOS as LOADED

    assert ALGOS == LOADED


def test_the_env_ids_train_accepts_are_the_registered_ones():
    from agents.learning.options import ENV_IDS

    from bentknee_gym.envs import ENV_IDS as REGISTERED

    assert ENV_IDS == REGISTERED


@pytest.mark.parametrize("key", ["callback", "env_wrapper"])
def test_an_unknown_callback_or_wrapper_is_named_once(tmp_path, monkeypatch, capsys, key):
    import train

    monkeypatch.chdir(tmp_path)
    assert train.main(["--hyperparams", json.dumps({key: [{"x.Y": {}}]}), "--run-dir",
                       str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"train.py: error: --hyperparams: {key} must be one of ")
    assert err.count("--hyperparams") == 1 and "\n" not in err


def test_the_timesteps_help_names_the_main_recipes_budget():
    import re

    import train
    from agents.learning.options import field_docs

    said = re.search(r"n_timesteps, (\d+) for PPO on v0", field_docs(train.Options)["timesteps"])
    hp = train.load_hyperparams("BentKneeWalker-v0", "ppo", {})
    assert said and int(said.group(1)) == int(hp["n_timesteps"])
