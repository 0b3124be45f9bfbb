"""Issue 20's tuning: the Zoo's Optuna search shared by processes through SQLite, and its best
trial back as a hyperparams entry that train.py and the Zoo both take."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_policy_kwargs_take_the_samplers_activations_and_nothing_else():
    pytest.importorskip("torch")
    from torch import nn

    from agents.learning.hyperparams import parse_dict_call
    from agents.learning.options import OptionError

    kw = parse_dict_call("dict(net_arch=[64], activation_fn=nn.Tanh)", "policy_kwargs")
    assert kw == {"net_arch": [64], "activation_fn": nn.Tanh}
    for bad in ("dict(activation_fn=nn.Sigmoid)", "dict(x=__import__('os'))",
                "dict(activation_fn=torch.nn.ReLU)", "print(1)"):
        with pytest.raises(OptionError, match="policy_kwargs must be dict"):
            parse_dict_call(bad, "policy_kwargs")


@pytest.mark.slow
def test_two_processes_share_one_study_and_its_best_trial_loads_back(tmp_path):
    """Two `rl_zoo3.train -optimize` processes (one trial each, tiny) on one SQLite study; the
    best of its two trials, merged into ppo_scratch.yml's entry, passes train.py's validation
    with the trial's values (some 25 s on 2 cores)."""
    optuna = pytest.importorskip("optuna")
    pytest.importorskip("rl_zoo3")
    pytest.importorskip("pandas")
    import yaml

    import train
    from agents.learning import tuning

    storage = f"sqlite:///{tmp_path / 'study.db'}"
    optuna.create_study(storage=storage, study_name="t", direction="maximize")
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", "BentKneeWalker-v0",
           "--gym-packages", "bentknee_gym", "--conf-file", "hyperparams/ppo_scratch.yml",
           "-optimize", "--n-trials", "1", "--n-jobs", "1", "--storage", storage,
           "--study-name", "t", "--sampler", "random", "--pruner", "none", "-n", "64",
           "--n-evaluations", "1", "--eval-episodes", "1", "--env-kwargs", "tol:1e-6",
           "--hyperparams", "n_envs:1"]
    procs = [subprocess.Popen(cmd + ["--seed", str(s), "-f", str(tmp_path / f"logs{s}")],
                              cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              text=True) for s in (1, 2)]
    outs = [p.communicate(timeout=600)[0] for p in procs]
    assert [p.returncode for p in procs] == [0, 0], "\n".join(o[-2000:] for o in outs)
    study = optuna.load_study(storage=storage, study_name="t")
    assert len(study.trials) == 2
    entry, info = tuning.best_entry(storage, "t", "ppo", "BentKneeWalker-v0",
                                    "hyperparams/ppo_scratch.yml")
    assert info["trial"] == study.best_trial.number and info["completed"] == 2
    assert entry["n_steps"] == 2 ** study.best_trial.params["n_steps_pow"]
    assert entry["gamma"] == pytest.approx(1 - study.best_trial.params["one_minus_gamma"])
    f = tmp_path / "tuned.yml"
    f.write_text(tuning.as_yaml("BentKneeWalker-v0", entry, info, storage, "t"))
    assert yaml.safe_load(f.read_text())["BentKneeWalker-v0"]["n_steps"] == entry["n_steps"]
    opts, _, _ = train.resolve_options(["--hyperparams-file", str(f)])
    hp = train.read_hyperparams(opts)
    train.validate(opts, hp)
    assert hp["policy_kwargs"]["activation_fn"].__name__ == \
        study.best_trial.params["activation_fn"].replace("tanh", "Tanh").replace("relu", "ReLU")


def test_a_missing_study_is_one_line_exit_2(tmp_path, capsys):
    pytest.importorskip("optuna")
    from agents.learning import tuning

    storage = f"sqlite:///{tmp_path / 'none.db'}"
    assert tuning.main(["--storage", storage, "--study-name", "x", "--algo", "ppo",
                        "--env-id", "BentKneeWalker-v0"]) == 2
    assert capsys.readouterr().err.strip() == (
        f"python -m agents.learning.tuning: error: --study-name x: no such study in {storage}")
