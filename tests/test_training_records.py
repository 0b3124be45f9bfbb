"""What a train.py run records and restores: the energy weight its training reward really had
(agents.learning.export's policy JSON), and its VecNormalize flags across a resume."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("yaml")

TR = "agents.learning.priors.TrainingReward"


@pytest.mark.parametrize("env_kwargs, wrappers, want", [
    ({}, [{TR: {"energy_cost_weight": 0}}], 0.0),      # hyperparams/ppo.yml's recipe
    ({}, [{"agents.learning.priors.GaitStarts": {}}, {TR: {"energy_cost_weight": 2.5}}], 2.5),
    ({"energy_cost_weight": 3}, [], 3.0),              # --env-kwargs (the file's TR dropped)
    ({}, [], 1.0),                                      # the env's default
    ({}, [{TR: {}}], 1.0),                              # TrainingReward's default: the env's
])
def test_training_energy_cost_weight(env_kwargs, wrappers, want):
    from agents.learning.priors import training_energy_cost_weight

    assert training_energy_cost_weight(env_kwargs, {"env_wrapper": wrappers}) == want


def fake_run(tmp_path: Path, env_kwargs: dict, hyperparams: dict) -> Path:
    """A run folder as train.py leaves it, as far as agents.learning.export reads it (a model it only
    copies; no statistics: normalize false)."""
    d = tmp_path / "run"
    d.mkdir()
    (d / "best_model.zip").write_bytes(b"not read")
    opts = {"seed": 0, "algo": "ppo", "env_id": "BentKneeWalker-v0", "env_kwargs": env_kwargs,
            "timesteps": 10}
    (d / "config.json").write_text(json.dumps({
        "options": opts, "command": "train.py", "hyperparams": hyperparams, "versions": {},
        "normalize": False}))
    return d


@pytest.mark.parametrize("env_kwargs, hyperparams, want", [
    ({}, {"env_wrapper": [{TR: {"energy_cost_weight": 0}}]}, 0.0),
    ({"energy_cost_weight": 8}, {"env_wrapper": []}, 8.0),
])
def test_export_records_the_training_rewards_energy_weight(tmp_path, env_kwargs, hyperparams,
                                                          want):
    """Before, a run of hyperparams/ppo.yml (TrainingReward 0, nothing in env_kwargs) was
    exported as energy_cost_weight 1.0."""
    from agents.learning.export import export

    out = export(fake_run(tmp_path, env_kwargs, hyperparams), "p", tmp_path / "dest")
    assert json.loads(out.with_suffix(".json").read_text())["energy_cost_weight"] == want


def test_committed_policy_jsons_record_their_training_weight():
    """Each committed v0 policy's JSON says the weight its own hyperparameters trained with."""
    from agents.learning.priors import training_energy_cost_weight

    root = Path(__file__).resolve().parents[1] / "agents" / "policies"
    metas = [json.loads(p.read_text()) for p in sorted(root.glob("**/*.json"))]
    metas = [m for m in metas if "hyperparams" in m]
    assert len(metas) >= 5
    for m in metas:
        assert m["energy_cost_weight"] == training_energy_cost_weight(m["env_kwargs"],
                                                                      m["hyperparams"]), m["name"]


@pytest.mark.parametrize("training, norm_reward", [(False, True), (False, False), (True, True)])
def test_resume_keeps_the_checkpoints_vecnormalize_flags(tmp_path, training, norm_reward):
    """A checkpoint's VecNormalize comes back with its own training and norm_reward flags:
    agents.learning.clones.KickProfileClone freezes the statistics (training False), and a resume used
    to switch them back on (and reward normalisation with them)."""
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    import train

    opts, _, _ = train.resolve_options(["--run-dir", str(tmp_path / "run"), "--n-envs", "2",
                                        "--timesteps", "16", "--hyperparams-file",
                                        "hyperparams/ppo_prior.yml"])
    hp = train.load_hyperparams(opts.env_id, opts.algo, {}, "hyperparams/ppo_prior.yml")
    train.validate(opts, hp)
    run = train.prepare_run(opts, hp, None, "test")
    saved = VecNormalize(make_vec_env("bentknee_gym:BentKneeWalker-v0", n_envs=2),
                         norm_reward=norm_reward)
    saved.training = training
    pkl = tmp_path / "stats.pkl"
    saved.save(str(pkl))
    venv, _ = train.make_envs(opts, hp, run, (0, None, pkl))
    assert isinstance(venv, VecNormalize)
    assert (venv.training, venv.norm_reward) == (training, norm_reward)
