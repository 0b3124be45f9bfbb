"""agents.controllers.gait_chain_lqr: the linearised step map predicts the env, the LQR holds an unstable gait
the constant action alone falls from, and agents.learning.clones.CloneFeedback copies the controller
into an untrained PPO policy."""

from __future__ import annotations

import math

import numpy as np
import pytest



@pytest.fixture(scope="module")
def env():
    from agents.evaluation.episodes import make_env

    return make_env()


@pytest.fixture(scope="module")
def ctrl():
    from agents.controllers.gait_chain_lqr import build

    return build()


def test_the_chain_climbs_from_the_papers_gait_to_a_fast_unstable_one(ctrl, env):
    from agents.controllers.gait_chain_lqr import linearise

    assert len(ctrl.X) >= 10
    np.testing.assert_allclose(ctrl.A[0], env.unwrapped.baseline_action(), atol=1e-12)
    assert ctrl.speeds[0] == pytest.approx(0.49, abs=0.01)  # the paper's gait
    assert ctrl.speeds[-1] > 1.25  # past every stable constant-action gait (1.105)
    A, B, x1 = linearise(env, ctrl.X[-1], ctrl.A[-1])
    np.testing.assert_allclose(x1, ctrl.X[-1], atol=1e-6)  # a fixed point of the env's map
    assert np.max(np.abs(np.linalg.eigvals(A))) > 2.0  # open loop: unstable
    closed = A - B @ ctrl.K[-1]
    assert np.max(np.abs(np.linalg.eigvals(closed))) < 0.6


def test_the_jacobians_predict_a_small_perturbation(ctrl, env):
    from agents.controllers.gait_chain_lqr import linearise, step_map

    x0, a0 = ctrl.X[-1], ctrl.A[-1]
    A, B, x1 = linearise(env, x0, a0)
    rng = np.random.default_rng(3)
    for _ in range(3):
        dx = 1e-4 * rng.standard_normal(7)
        da = 1e-3 * rng.standard_normal(5)
        da[2] = -abs(da[2])  # the torque sits on the box's face: only inwards
        got = step_map(env, x0 + dx, a0 + da)[0] - x1
        want = A @ dx + B @ da
        assert np.linalg.norm(got - want) < 0.05 * np.linalg.norm(want)


def test_the_lqr_holds_the_gait_the_constant_action_falls_from(ctrl, env):
    from agents.controllers.fixed import FixedActionPolicy
    from agents import evaluation as ev

    own = ctrl.on_own_gait()
    held = ev.run_episode(env, own, seed=1000)
    assert held["fall"] is None and held["speed"] > 1.25
    # the last observation is back on the gait
    obs, _ = env.reset(seed=1000, options=own.reset_options)
    for _ in range(20):
        obs = env.step(own.action(obs))[0]
    assert np.max(np.abs(obs - ctrl.X[-1])) < 1e-3
    assert np.max(np.abs(own.action(obs) - ctrl.A[-1])) < 1e-3
    open_loop = ev.run_episode(env, FixedActionPolicy(ctrl.A[-1], reset_options=own.reset_options),
                               seed=1000)
    assert open_loop["fall"] is not None


def test_from_the_common_start_it_climbs_without_a_fall(ctrl, env):
    from agents import evaluation as ev

    ep = ev.run_episode(env, ctrl, seed=1000)
    assert ep["fall"] is None and ep["speed"] > 1.1


def test_the_jumps_climb_to_the_top_in_a_few_steps_and_walk_past_095_of_the_ceiling(ctrl, env):
    from agents import evaluation as ev
    from agents.controllers.fixed import load_best_fixed
    from agents.controllers.gait_chain_lqr import JUMPS, build

    assert ctrl.laws[0] == JUMPS[0] > ctrl.lookahead  # the paper's gait jumps up the chain
    target = 0.95 * load_best_fixed()["ceiling"]["speed"]
    ep = ev.run_episode(env, ctrl, seed=1000, record=True)
    assert ep["fall"] is None and ep["speed"] >= target
    # on the top's law within 4 steps, and on the top gait from then on
    laws = [int(ctrl.target(np.array([t["obs"]]))[0]) for t in ep["trace"]]
    assert laws[4:] == [len(ctrl.X) - 1] * (len(laws) - 4)
    plain = ev.run_episode(env, build(env, jumps={}), seed=1000)
    assert plain["fall"] is None and plain["speed"] < ep["speed"] - 0.02


def test_search_jumps_finds_the_first_jump(env):
    from agents import evaluation as ev
    from agents.controllers.gait_chain_lqr import build, search_jumps

    plain = build(env, jumps={})
    jumps, v = search_jumps(plain, env, sweeps=1, gaits=[0], seeds=(1000,), noisy_seeds=())
    assert set(jumps) == {0} and jumps[0] > plain.lookahead
    assert v > ev.run_episode(env, plain, seed=1000)["speed"] + 0.02


def test_chain_laws_refuse_a_jump_down_or_off_the_chain():
    from agents.controllers.gait_chain_lqr import chain_laws

    assert chain_laws(5, 3, {0: 2}).tolist() == [2, 4, 4, 4, 4]
    with pytest.raises(ValueError, match="jumps must map"):
        chain_laws(5, 3, {3: 1})
    with pytest.raises(ValueError, match="jumps must map"):
        chain_laws(5, 3, {0: 5})


def test_clone_feedback_makes_the_untrained_mean_the_controller(ctrl):
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.learning.clones import CloneFeedback

    venv = VecNormalize(make_vec_env("bentknee_gym:BentKneeWalker-v0", n_envs=1, seed=0))
    model = PPO("MlpPolicy", venv, seed=0, device="cpu", n_steps=64, batch_size=64,
                policy_kwargs=dict(net_arch=[64, 64], log_std_init=-4.0))
    cb = CloneFeedback(rounds=1, episodes=6, epochs=150, action_noise=0.0)
    obs0 = venv.reset()
    before = model.predict(obs0, deterministic=True)[0]
    cb.apply(model)
    # states of other episodes than the clone's (seeds 500.., the common start and the top),
    # as the model sees them (normalised by its statistics)
    from agents.evaluation.episodes import make_env

    env, X = make_env(), []
    for seed, opts in ((500, None), (501, ctrl.on_own_gait().reset_options)):
        obs, _ = env.reset(seed=seed, options=opts)
        for _ in range(30):
            X.append(obs)
            obs, _, term, trunc, _ = env.step(ctrl.action(obs))
            if term or trunc:
                break
    X = np.asarray(X, dtype=np.float32)
    got = model.predict(venv.normalize_obs(X), deterministic=True)[0]
    want = ctrl.action(X)
    assert np.mean(np.abs(got - want)) < 0.03
    assert np.mean(np.abs(before - ctrl.action(venv.get_original_obs()))) > 0.1
    assert cb.report["samples"] > 100
    again = CloneFeedback(rounds=1, episodes=1, epochs=1)
    model.num_timesteps = 10  # a resumed model keeps what it learned
    w = model.policy.action_net.weight.detach().clone()
    again.apply(model)
    assert np.array_equal(w.numpy(), model.policy.action_net.weight.detach().numpy())


def test_clone_loss_fits_a_face_of_the_box_by_the_clipped_mean():
    import torch

    from agents.learning.clones import clone_loss

    y = torch.tensor([[1.0, 0.5, -1.0]])
    assert float(clone_loss(torch.tensor([[1.3, 0.5, -1.2]]), y)) == 0.0  # beyond a face: exact
    assert float(clone_loss(torch.tensor([[0.9, 0.5, -1.0]]), y)) == pytest.approx(0.01 / 3)
    assert float(clone_loss(torch.tensor([[1.0, 0.6, -1.0]]), y)) == pytest.approx(0.01 / 3)
    m = torch.tensor([[1.3, 0.5, -1.0]], requires_grad=True)
    clone_loss(m, y).backward()
    assert m.grad.abs().sum() == 0.0  # nothing pulls a mean beyond the face back inside


def test_clone_feedback_refuses_bad_arguments():
    from agents.learning.clones import CloneFeedback

    with pytest.raises(ValueError, match="rounds must be an integer >= 1"):
        CloneFeedback(rounds=0)
    with pytest.raises(ValueError, match="action_noise must be a finite number"):
        CloneFeedback(action_noise=-1)
    with pytest.raises(ValueError, match="lookahead must be an integer"):
        CloneFeedback(lookahead=-2)
    with pytest.raises(ValueError, match=r"top_lock must be a number in \(0, 1\]"):
        CloneFeedback(top_lock=1.5)
    with pytest.raises(ValueError, match="disturbances must be a mapping"):
        CloneFeedback(disturbances=0.4)
    with pytest.raises(ValueError, match="value_steps must be an integer >= 0"):
        CloneFeedback(value_steps=-1)
    assert math.isfinite(CloneFeedback().stats_count)


def test_clone_with_disturbances_and_a_fitted_critic():
    """DAgger with the disturbances on labels the states pushes lead to (its data differ from
    the nominal clone's), a bad disturbance name is the env's one-line error, and the critic
    fitted on the clone's rollouts predicts their returns to go better than the untrained
    critic does (its error below the returns' spread)."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.learning.clones import CloneFeedback

    def model():
        venv = VecNormalize(make_vec_env("bentknee_gym:BentKneeWalker-v0", n_envs=2, seed=0))
        return PPO("MlpPolicy", venv, seed=0, device="cpu", n_steps=64, batch_size=64,
                   policy_kwargs=dict(net_arch=[64, 64], log_std_init=-4.0))

    plain, pushed = model(), model()
    CloneFeedback(rounds=1, episodes=4, epochs=5).apply(plain)
    cb = CloneFeedback(rounds=1, episodes=4, epochs=30, value_steps=512,
                       disturbances={"push_rate": 2.0, "push_impulse": 0.8})
    cb.apply(pushed)
    a = plain.get_vec_normalize_env().obs_rms.mean
    b = pushed.get_vec_normalize_env().obs_rms.mean
    assert not np.allclose(a, b)  # other episodes: the statistics are the data's
    v = cb.report["value"]
    assert v["samples"] > 100 and v["rmse"] < 0.5 * v["return_std"]
    with pytest.raises(ValueError, match="unknown disturbance 'push'"):
        CloneFeedback(rounds=1, episodes=1, epochs=1, disturbances={"push": 0.4}).apply(model())
