"""What a train.py run records and restores: its VecNormalize flags across a resume."""

from __future__ import annotations

import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("yaml")

@pytest.mark.parametrize("training, norm_reward", [(False, True), (False, False), (True, True)])
def test_resume_keeps_the_checkpoints_vecnormalize_flags(tmp_path, training, norm_reward):
    """A checkpoint's VecNormalize comes back with its own training and norm_reward flags:
    agents.prior.KickProfileClone freezes the statistics (training False), and a resume used
    to switch them back on (and reward normalisation with them)."""
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    import train

    opts, _, _ = train.resolve_options(["--run-dir", str(tmp_path / "run"), "--n-envs", "2",
                                        "--timesteps", "16"])
    hp = train.load_hyperparams(opts.env_id, opts.algo, {})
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
