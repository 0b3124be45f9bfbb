"""agents.learning.priors as train.py applies it from hyperparams/ppo_prior.yml: the untrained policy walks
the configured frontier action, the curriculum starts episodes on frontier gaits (training
envs only), the training reward's energy weight."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
PRIOR = "hyperparams/ppo_prior.yml"  # the constant-action prior's recipe

pytest.importorskip("stable_baselines3")
pytest.importorskip("yaml")


def untrained(tmp_path, overrides: dict):
    import train

    opts, _, _ = train.resolve_options(["--run-dir", str(tmp_path / "run"), "--n-envs", "2",
                                        "--timesteps", "16", "--hyperparams-file", PRIOR])
    hp = train.load_hyperparams(opts.env_id, opts.algo, overrides, PRIOR)
    opts.n_envs = 2
    train.validate(opts, hp)
    run = train.prepare_run(opts, hp, None, "test")
    venv, eval_env = train.make_envs(opts, hp, run, None)
    return train.make_model(opts, hp, venv, run, None), venv, eval_env, hp


@pytest.mark.parametrize("gait", ["own_gait", "ceiling"])
def test_untrained_policy_acts_the_configured_prior(tmp_path, gait):
    from agents.controllers.fixed import load_best_fixed

    prior = [{"agents.learning.priors.ActionMeanPrior": {"gait": gait}}]
    model, venv, _, _ = untrained(tmp_path, {"callback": prior})
    obs = np.random.default_rng(0).normal(size=(50, venv.observation_space.shape[0]))
    a, _ = model.predict(obs.astype(np.float32), deterministic=True)
    want = np.clip(load_best_fixed()[gait]["action"], -1, 1)
    np.testing.assert_allclose(a, np.broadcast_to(want, a.shape), atol=1e-6)


def test_the_file_names_a_prior_and_without_it_the_policy_starts_near_zero(tmp_path):
    import train

    hp = train.load_hyperparams("BentKneeWalker-v0", "ppo", {}, PRIOR)
    assert any("agents.learning.priors.ActionMeanPrior" in c for c in hp["callback"])
    model, venv, _, _ = untrained(tmp_path, {"callback": []})
    a, _ = model.predict(np.zeros((1, venv.observation_space.shape[0]), np.float32),
                         deterministic=True)
    assert np.max(np.abs(a)) < 0.05  # SB3's small initial action layer, not the prior


def test_gait_starts_start_training_episodes_on_the_gait_and_evaluation_at_the_common_start(
        tmp_path):
    import gymnasium as gym

    import bentknee_gym  # noqa: F401
    from agents.controllers.fixed import load_best_fixed
    from agents.learning.priors import GaitStarts

    e = load_best_fixed()["ceiling"]
    on_gait = {"gait": e["state"], "alpha": e["controls"]["alpha_lock"]}
    env = gym.make("BentKneeWalker-v0")
    plain, _ = env.reset(seed=4)
    gaited, _ = env.reset(seed=4, options=on_gait)
    assert not np.allclose(plain, gaited)
    np.testing.assert_array_equal(GaitStarts(env, 1.0, ["ceiling"]).reset(seed=4)[0], gaited)
    np.testing.assert_array_equal(GaitStarts(env, 0.0, ["ceiling"]).reset(seed=4)[0], plain)
    half = GaitStarts(env, 0.5, ["ceiling"])
    starts = [np.array_equal(half.reset(seed=s)[0], env.reset(seed=s)[0]) for s in range(40)]
    assert 8 < sum(starts) < 32  # about half at the common start
    with pytest.raises(ValueError, match="fraction must be in"):
        GaitStarts(env, 1.5)
    with pytest.raises(ValueError, match="gaits must name"):
        GaitStarts(env, 0.5, ["from_start"])
    # train.py's evaluation env takes the reward weight, not the curriculum
    _, _, eval_env, _ = untrained(tmp_path, {})
    assert eval_env.unwrapped.energy_cost_weight == 0.0
    np.testing.assert_array_equal(eval_env.reset(seed=4)[0], plain)


def test_energy_weight_on_the_command_line_beats_the_file(capsys):
    import train

    hp = train.load_hyperparams("BentKneeWalker-v0", "ppo", {}, PRIOR)
    assert {"agents.learning.priors.TrainingReward": {"energy_cost_weight": 0}} in hp["env_wrapper"]
    opts = train.Options(env_kwargs={"energy_cost_weight": 3})
    out = train.command_line_reward(opts, hp)
    assert [w for w in out["env_wrapper"] if "agents.learning.priors.TrainingReward" in w] == []
    assert len(out["env_wrapper"]) == len(hp["env_wrapper"]) - 1  # the curriculum stays
    assert "replaces the hyperparams' agents.learning.priors.TrainingReward" in capsys.readouterr().err
    assert train.command_line_reward(train.Options(), hp) == hp


def test_a_bad_prior_is_one_line_exit_2(tmp_path, monkeypatch, capsys):
    import train

    monkeypatch.chdir(tmp_path)
    bad = {"callback": [{"agents.learning.priors.ActionMeanPrior": {"gait": "fast"}}]}
    assert train.main(["--hyperparams", json.dumps(bad), "--run-dir",
                       str(tmp_path / "never")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "gait must be one of" in err[0]
    assert not (tmp_path / "never").exists()


def _planted_best_fixed(tmp_path):
    """A best_fixed.json whose front is three gaits: (cost, speed) (0.05, 0.4), (0.1, 0.6),
    (0.3, 1.1). Return rates v (1 - w c): w 0: 1.1 wins; w 2: 0.36, 0.48, 0.44 (0.6 wins);
    w 8: 0.24, 0.12, -1.54 (0.4 wins)."""
    front = [{"cost_of_transport": c, "speed": v, "action": [a] * 5, "state": [a] * 6,
              "controls": {"alpha_lock": 10 * a}}
             for c, v, a in ((0.05, 0.4, -0.5), (0.1, 0.6, 0.0), (0.3, 1.1, 0.5))]
    p = tmp_path / "best_fixed.json"
    p.write_text(json.dumps({"front": front}))
    return p


@pytest.mark.parametrize("w, speed", [(0, 1.1), (1, 1.1), (2, 0.6), (8, 0.4), (100, 0.4)])
def test_front_best_is_the_gait_the_reward_pays_most_for(tmp_path, w, speed):
    from agents.learning.priors import front_best, prior_action

    path = _planted_best_fixed(tmp_path)
    assert front_best(w, path)["speed"] == speed
    a = prior_action("front_best", path, energy_cost_weight=w)
    assert a.tolist() == front_best(w, path)["action"]
    with pytest.raises(ValueError, match="energy_cost_weight must be"):
        front_best(-1, path)


def test_front_best_without_an_energy_term_is_own_gait():
    """At weight 0 the trade-off recipe's prior is the main recipe's (own_gait: the front's
    fastest gait)."""
    from agents.controllers.fixed import load_best_fixed
    from agents.learning.priors import front_best

    bf = load_best_fixed()
    assert front_best(0)["action"] == bf["own_gait"]["action"]
    assert front_best(8)["speed"] < front_best(3)["speed"] < front_best(0)["speed"]


def test_front_best_prior_and_starts_follow_the_training_reward(tmp_path):
    """With the energy weight 3 on the command line the untrained policy acts front_best(3)'s
    action, and the curriculum starts on its gait; with the weight from TrainingReward
    (wrapped after the curriculum) the same."""
    import train
    from agents.learning.priors import GaitStarts, TrainingReward, front_best

    want = front_best(3)
    hp_over = {"callback": [{"agents.learning.priors.ActionMeanPrior": {"gait": "front_best"}}],
               "env_wrapper": [{"agents.learning.priors.GaitStarts": {"fraction": 1.0,
                                                            "gaits": ["front_best"]}}]}
    opts, _, _ = train.resolve_options(["--run-dir", str(tmp_path / "run"), "--n-envs", "2",
                                        "--timesteps", "16", "--env-kwargs",
                                        '{"energy_cost_weight": 3}', "--hyperparams-file", PRIOR])
    hp = train.load_hyperparams(opts.env_id, opts.algo, hp_over, PRIOR)
    train.validate(opts, hp)
    run = train.prepare_run(opts, hp, None, "test")
    venv, _ = train.make_envs(opts, hp, run, None)
    model = train.make_model(opts, hp, venv, run, None)
    obs = np.random.default_rng(0).normal(size=(20, venv.observation_space.shape[0]))
    a, _ = model.predict(obs.astype(np.float32), deterministic=True)
    np.testing.assert_allclose(a, np.broadcast_to(np.clip(want["action"], -1, 1), a.shape),
                               atol=1e-6)

    import gymnasium as gym

    env = gym.make("BentKneeWalker-v0")
    on_gait, _ = env.reset(seed=4, options={"gait": want["state"],
                                            "alpha": want["controls"]["alpha_lock"]})
    wrapped = TrainingReward(GaitStarts(env, 1.0, ["front_best"]), energy_cost_weight=3)
    np.testing.assert_array_equal(wrapped.reset(seed=4)[0], on_gait)
    fast = TrainingReward(GaitStarts(gym.make("BentKneeWalker-v0"), 1.0, ["front_best"]),
                          energy_cost_weight=0)
    assert not np.array_equal(fast.reset(seed=4)[0], on_gait)  # weight 0: own_gait's start


def test_training_disturbances_are_the_env_arguments_in_training_and_evaluation(tmp_path):
    """hyperparams/ppo_feedback_robust.yml's TrainingDisturbances: train.py's training and
    evaluation envs walk bit for bit the episodes of an env made with the same arguments (the
    pushes and footholds come from the same draws; the file's reward has no energy term), and
    they are not the nominal episodes."""
    import gymnasium as gym

    import bentknee_gym  # noqa: F401
    import train
    from agents.learning.hyperparams import wrap_env
    from agents.learning.priors import TrainingDisturbances

    file = "hyperparams/ppo_feedback_robust.yml"
    hp = train.load_hyperparams("BentKneeWalker-v0", "ppo", {}, file)
    kw = [w["agents.learning.priors.TrainingDisturbances"] for w in hp["env_wrapper"]
          if "agents.learning.priors.TrainingDisturbances" in w]
    assert len(kw) == 1 and kw[0]["push_impulse"] > 0 and kw[0]["ground_height"] > 0

    def episode(env, seed=3, n=8):
        a = np.asarray(env.unwrapped.baseline_action(), dtype=np.float32)  # the paper's
        rows = [env.reset(seed=seed)[0]]
        for _ in range(n):
            obs, r, term, trunc, info = env.step(a)
            rows.append(np.append(obs, [r, info.get("pushes", 0)]))
            if term or trunc:
                break
        return np.concatenate(rows)

    direct = episode(gym.make("BentKneeWalker-v0", energy_cost_weight=0, **kw[0]))
    assert not np.array_equal(direct, episode(gym.make("BentKneeWalker-v0",
                                                       energy_cost_weight=0)))
    for evaluation in (False, True):
        env = wrap_env(hp, evaluation=evaluation)(gym.make("BentKneeWalker-v0"))
        assert env.unwrapped.disturbances.push_impulse == kw[0]["push_impulse"]
        if evaluation:  # (training episodes start half on the top gait: not the same start)
            np.testing.assert_array_equal(episode(env), direct)
    with pytest.raises(ValueError, match="unknown disturbance 'push'"):
        TrainingDisturbances(gym.make("BentKneeWalker-v0"), push=0.4)


def test_returns_to_go_are_discounted_sums_cut_at_episode_ends():
    """G_t = r_t + gamma r_{t+1} + ... up to the end of t's episode (D marks a step that
    ends one), summed here term by term for two envs with ends at different steps."""
    from agents.learning.clones import returns_to_go

    rng = np.random.default_rng(0)
    R = rng.normal(size=(7, 2))
    D = np.zeros((7, 2))
    D[2, 0] = D[4, 1] = D[6, 0] = 1.0
    gamma = 0.9
    G = returns_to_go(R, D, gamma)
    for e in range(2):
        for t in range(7):
            want, k = 0.0, t
            while k < 7:
                want += gamma ** (k - t) * R[k, e]
                if D[k, e]:
                    break
                k += 1
            assert G[t, e] == pytest.approx(want, rel=1e-12), (t, e)


def test_disturbance_mix_walks_one_disturbance_at_a_time():
    """DisturbanceMix: every episode walks the nominal env or exactly one of the given
    disturbances (pushes with their rate), each often, drawn from the reset seed; bad names
    are refused by the env's own check."""
    import gymnasium as gym

    import bentknee_gym  # noqa: F401
    from agents.learning.priors import DisturbanceMix

    given = {"push_rate": 1.0, "push_impulse": 0.4, "ground_height": 0.005,
             "mass_fraction": 0.1}
    env = DisturbanceMix(gym.make("BentKneeWalker-v0"), **given)
    seen = []
    for seed in range(40):
        env.reset(seed=seed)
        d = env.unwrapped.disturbances
        on = {k: getattr(d, k) for k in given if getattr(d, k)}
        assert on in ({}, {"push_rate": 1.0, "push_impulse": 0.4}, {"ground_height": 0.005},
                      {"mass_fraction": 0.1})
        seen.append(tuple(sorted(on)))
    assert all(seen.count(k) >= 4 for k in set(seen)) and len(set(seen)) == 4
    env.reset(seed=7)
    first = env.unwrapped.disturbances
    env.reset(seed=7)
    assert env.unwrapped.disturbances == first
    with pytest.raises(ValueError, match="unknown disturbance 'push'"):
        DisturbanceMix(gym.make("BentKneeWalker-v0"), push=0.4)


def test_evaluation_gives_each_mixed_condition_its_share_and_keeps_by_the_worst(monkeypatch):
    """train.py's evaluation under a DisturbanceMix. --select worst: episode i walks condition
    i mod n (the disturbances on in that episode are the condition's own) and the score the
    kept model is chosen by is the lowest per-condition mean return. --select mean: the mix
    draws each episode's condition as in training, and the score is the mean return. Either
    way the per-condition means are those of the episodes that walked the condition, and the
    mix draws again afterwards."""
    from types import SimpleNamespace

    import gymnasium as gym

    import bentknee_gym  # noqa: F401
    from agents.learning import experiment
    from agents.learning.priors import DisturbanceMix

    given = {"push_rate": 1.0, "push_impulse": 0.4, "ground_height": 0.005,
             "mass_fraction": 0.1}
    names = ["none", "push", "ground", "mass"]
    assert DisturbanceMix.condition_names(**given) == names
    env = DisturbanceMix(gym.make("BentKneeWalker-v0", tol=1e-6), **given)
    on = {"none": {}, "push": {"push_rate": 1.0, "push_impulse": 0.4},
          "ground": {"ground_height": 0.005}, "mass": {"mass_fraction": 0.1}}
    walked = []
    real_reset = env.reset

    def reset(**kw):
        out = real_reset(**kw)
        d = env.unwrapped.disturbances
        walked.append({k: getattr(d, k) for k in given if getattr(d, k)})
        return out

    env.reset = reset

    class Baseline:  # the paper's controller: falls under pushes and rough ground
        def predict(self, obs, deterministic=True):
            return env.unwrapped.baseline_action(), None

    class Model:
        num_timesteps = 0

        def get_vec_normalize_env(self):
            return None

    import agents.learning.policy as policy_module

    monkeypatch.setattr(policy_module, "SB3Policy", lambda model, vn: Baseline())
    results = {}
    for sel in ("worst", "mean"):
        walked.clear()
        r = results[sel] = experiment.evaluate(Model(), env, SimpleNamespace(
            eval_episodes=12, eval_seed=20000, select=sel), 0.0)
        assert walked == [on[c] for c in r["conditions"]]
        for name in set(r["conditions"]):
            mine = [x for x, c in zip(r["returns"], r["conditions"]) if c == name]
            assert r["condition_returns"][name] == pytest.approx(np.mean(mine))
        assert r["worst_return"] == min(r["condition_returns"].values())
    assert results["worst"]["conditions"] == names * 3
    assert results["mean"]["conditions"] != names * 3  # drawn, not in turn
    r = results["worst"]
    assert r["score"] == r["worst_return"] < r["mean_return"]  # it falls in some conditions
    assert results["mean"]["score"] == results["mean"]["mean_return"]
    assert env.condition is None


def test_the_run_keeps_the_model_of_the_best_score(tmp_path, monkeypatch):
    """train.py's evaluation callback saves best_model.zip whenever an evaluation's score beats
    every earlier one, not its mean return: planted evaluations whose best mean return (the
    first) has the worst score."""
    from types import SimpleNamespace

    from agents.learning import experiment
    from agents.learning.run_folder import Run

    planted = iter([{"mean_return": 9.0, "score": 1.0}, {"mean_return": 8.0, "score": 5.0},
                    {"mean_return": 7.0, "score": 3.0}])
    saved = []

    def fake_evaluate(model, eval_env, opts, t_start):
        r = next(planted)
        return {"timesteps": len(saved) * 100, "returns": [], "lengths": [], "speed": 1.0,
                "success_rate": 1.0, "cost_of_transport": 0.2, "condition_returns": {},
                "worst_return": r["score"], **r}

    monkeypatch.setattr(experiment, "evaluate", fake_evaluate)
    monkeypatch.setattr(experiment, "save_model", lambda model, path: saved.append(path.name))
    monkeypatch.setattr(experiment, "save_vecnormalize", lambda model, path: None)
    run = Run(dir=tmp_path, config={}, state={}, resumed=False, lock=None)
    cb = experiment.make_callback(SimpleNamespace(verbose=0, progress_bar=True), run, None,
                                  SimpleNamespace(flag=False), 0, 0.0)
    cb.model = SimpleNamespace(num_timesteps=0)  # BaseCallback's, set by learn()
    best_after = []
    for _ in range(3):
        cb.evaluate()
        best_after.append(run.state["best"]["score"])
    assert best_after == [1.0, 5.0, 5.0]
    assert saved == ["best_model.zip", "best_model.zip"]
