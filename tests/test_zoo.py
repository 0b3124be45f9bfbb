"""hyperparams/*.yml in RL Baselines3 Zoo's format: the Zoo trains from them as train.py does.

The Zoo run takes some 20-40 s on 2 cores (its imports, eight environments, four PPO updates):
it is the only way to show that the file is what the Zoo reads, so it stays. Skipped where
rl_zoo3 is not installed (the `zoo` extra; CI installs it).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]

yaml = pytest.importorskip("yaml")


@pytest.mark.parametrize("algo", sorted(p.stem for p in (ROOT / "hyperparams").glob("*.yml")))
def test_every_entry_is_a_valid_train_py_configuration(algo, monkeypatch):
    """Each file's entries pass train.py's validation: known env ids, the algorithm's own
    arguments or the Zoo's keys, policy_kwargs readable without eval."""
    pytest.importorskip("stable_baselines3")
    import train

    text = (ROOT / "hyperparams" / f"{algo}.yml").read_text()
    table = yaml.safe_load(text)
    assert table, algo
    # YAML keeps the last of two equal keys silently: a pasted entry would shadow another
    for node in yaml.compose_all(text):
        stack = [node]
        while stack:
            n = stack.pop()
            if isinstance(n, yaml.MappingNode):
                keys = [k.value for k, _ in n.value]
                assert len(keys) == len(set(keys)), f"{algo}.yml repeats a key: {keys}"
                stack += [v for _, v in n.value]
            elif isinstance(n, yaml.SequenceNode):
                stack += n.value
    file = f"hyperparams/{algo}.yml" if algo.startswith("ppo_") else None
    algo = "ppo" if file else algo
    for env_id in table:
        opts = train.Options(env_id=env_id, algo=algo, hyperparams_file=file)
        hp = train.load_hyperparams(env_id, algo, {}, file)
        assert {"n_envs", "n_timesteps", "policy"} <= set(hp)  # the Zoo requires n_timesteps
        opts.timesteps, opts.n_envs = int(hp["n_timesteps"]), int(hp["n_envs"])
        train.validate(opts, hp)
        assert isinstance(hp["policy_kwargs"], dict)


@pytest.fixture(scope="module")
def zoo_run(tmp_path_factory):
    """A tiny model trained by `python -m rl_zoo3.train` from hyperparams/ppo_prior.yml."""
    pytest.importorskip("rl_zoo3")
    logs = tmp_path_factory.mktemp("logs")
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", "BentKneeWalker-v0",
           "--gym-packages", "bentknee_gym", "--conf-file", str(ROOT / "hyperparams" / "ppo_prior.yml"),
           "-n", "2048", "-f", str(logs), "--eval-freq", "-1", "--seed", "0",
           "--env-kwargs", "tol:1e-6"]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-3000:]
    return logs / "ppo" / "BentKneeWalker-v0_1"


@pytest.mark.slow
def test_rl_zoo_trains_from_the_file(zoo_run):
    from stable_baselines3 import PPO

    out = zoo_run
    model = PPO.load(str(out / "BentKneeWalker-v0.zip"), device="cpu")
    entry = yaml.safe_load((ROOT / "hyperparams" / "ppo_prior.yml").read_text())[
        "BentKneeWalker-v0"]
    # The file's values reached the model: rollouts, envs, policy_kwargs (the Zoo eval()s
    # them), VecNormalize (normalize: true), the step budget.
    assert model.n_steps == entry["n_steps"] and model.n_envs == entry["n_envs"]
    assert model.num_timesteps == 2048
    assert model.policy.net_arch == [64, 64]
    # log_std starts at -2 (std 0.14, the Zoo's default is 0, std 1, which falls at once);
    # four updates move it by a few hundredths
    np.testing.assert_allclose(model.policy.log_std.detach().numpy(), -2.0, atol=0.2)
    assert (out / "BentKneeWalker-v0" / "vecnormalize.pkl").is_file()
    assert len(list(out.glob("*.monitor.csv"))) == entry["n_envs"]


@pytest.mark.slow
def test_a_zoo_model_works_in_the_projects_own_tools(zoo_run, tmp_path, capsys):
    """The Zoo's model through bentknee_gym.policies (its statistics and env found in the Zoo's
    layout; its pickle refused unless trusted), the benchmark, bentknee video, and
    agents.learning.export (to a policy that loads with nothing unpickled, acting the same)."""
    from agents.benchmark import run_benchmark
    from agents.learning.export import main as export_main
    from agents.learning.policy import load_policy
    from bentknee_gym import cli, policies

    z = zoo_run / "BentKneeWalker-v0.zip"
    with pytest.raises(policies.PolicyFileError, match="BentKneeWalker-v0/vecnormalize.pkl"):
        policies.load(z)
    lp = policies.load(z, trusted=True)
    assert lp.env_id == "BentKneeWalker-v0" and lp.env_kwargs == {"tol": 1e-6}
    assert lp.stats_path == zoo_run / "BentKneeWalker-v0" / "vecnormalize.pkl"
    assert lp.meta["normalize"] is True and lp.meta["algo"] == "ppo"
    bench = run_benchmark([load_policy(z, trusted=True)], n_episodes=1, families=[],
                          verbose=False)
    (row,) = bench["results"].values()
    assert row["nominal"]["episodes"] == 1 and math.isfinite(row["nominal"]["speed_mean"])
    assert cli.main(["video", "--out", str(tmp_path / "z.gif"), "--policy", str(z),
                     "--trusted", "--seconds", "0.2"]) == 0
    assert cli.main(["video", "--out", str(tmp_path / "y.gif"), "--policy", str(z),
                     "--seconds", "0.2"]) == 2
    assert "--trusted" in capsys.readouterr().err
    assert export_main([str(zoo_run), "zoo_tiny", "--dest", str(tmp_path)]) == 0
    exported = policies.load(tmp_path / "zoo_tiny.zip")  # nothing unpickled
    assert exported.stats_path.suffix == ".npz"
    meta = json.loads((tmp_path / "zoo_tiny.json").read_text())
    assert meta["timesteps"] == 2048 and "rl_zoo3.train" in meta["command"]
    obs = np.random.default_rng(0).normal(size=(50, 7)).astype(np.float32)
    assert np.array_equal(exported.predict(obs)[0], lp.predict(obs)[0])
