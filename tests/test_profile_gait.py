"""Within-step profiles of the continuous env: their step map, gaits and the feedback on them."""


import gymnasium as gym
import numpy as np
import pytest

import bentknee_gym  # noqa: F401
from agents.controllers import profile_lqr as pf
from agents.controllers import profile_gaits as pg


@pytest.fixture(scope="module")
def env():
    return gym.make("BentKneeWalkerContinuous-v0")


def test_knots_cover_the_step_and_resample_exactly():
    kn = pg.Knots.uniform(5, 3)
    p = np.array([0.1, 0.2, 0.3, -0.1, -0.2, -0.3])
    a = kn.actions(p, 17)
    assert a.shape == (17, 2)
    np.testing.assert_array_equal(a[:5, 0], 0.1)
    np.testing.assert_array_equal(a[5:10, 1], -0.2)
    np.testing.assert_array_equal(a[10:, 0], 0.3)  # the last knot holds to the step's end
    fine = pg.Knots.uniform(1, 15)
    np.testing.assert_array_equal(fine.actions(kn.resample(p, fine), 17), a)
    with pytest.raises(ValueError, match="knot starts"):
        pg.Knots((1, 2))


def test_the_papers_profile_has_the_papers_gait(env):
    # k = 8 and no torque at every knot is the paper's controller: its fixed point is the
    # env's cached gait (found by another solver, bentknee_gym.find_gait), at 0.49 m/s.
    u = env.unwrapped
    p = pg.kick_profile(env, pg.KNOTS, u.params.k)
    np.testing.assert_array_equal(p, 0.0)
    g = pg.solve(env, pg.KNOTS, p, np.array([*u._gait, u._alpha_lock]) + 0.01)
    assert g is not None
    np.testing.assert_allclose(g.x[:6], u._gait, atol=1e-6)
    assert g.speed == pytest.approx(0.4909, abs=5e-4)
    assert g.multiplier < 1.0  # the paper's gait is stable


def test_speed_gradient_matches_a_finite_difference_of_the_branch(env):
    # The implicit-function derivative of the gait's speed against re-solving the gait.
    u = env.unwrapped
    p = pg.kick_profile(env, pg.KNOTS, u.params.k, 2.0, 0.1, 0.2)
    g = pg.solve(env, pg.KNOTS, p, np.array([*u._gait, u._alpha_lock]))
    assert g is not None
    grad, _ = pg.speed_gradient(env, pg.KNOTS, g.x, g.J, g.p)
    d = np.zeros_like(p)
    d[pg.KNOTS.n + 3] = 1e-3  # the torque knot at 0.15-0.2 s
    up, dn = pg.solve(env, pg.KNOTS, p + d, g.x), pg.solve(env, pg.KNOTS, p - d, g.x)
    fd = (up.speed - dn.speed) / 2e-3
    assert grad[pg.KNOTS.n + 3] == pytest.approx(fd, rel=1e-3)
    assert abs(fd) > 1e-3


def test_climb_makes_the_gait_faster_and_keeps_it_a_gait(env):
    u = env.unwrapped
    g = pg.solve(env, pg.KNOTS, pg.kick_profile(env, pg.KNOTS, u.params.k),
                 np.array([*u._gait, u._alpha_lock]))
    top = pg.climb(env, g, iterations=3)
    assert top.speed > g.speed + 0.02
    x1, fell, m = pg.step_map(env, top.knots, top.x, top.p)
    assert not fell
    np.testing.assert_allclose(x1[:6], top.x[:6], atol=1e-8)


def test_profile_feedback_walks_faster_than_every_fixed_profile():
    # 3 s from the benchmark's common start: the controller climbs its chain (the best fixed
    # kick profile from the start walks 0.56 m/s, agents/best_fixed_continuous.json).
    env = gym.make("BentKneeWalkerContinuous-v0", max_sim_time=3.0)
    c = pf.build()
    assert c.speeds[0] == pytest.approx(0.491, abs=1e-3) and c.speeds[-1] > 1.1
    obs, _ = env.reset(seed=1000)
    c.reset()
    steps = 0
    while True:
        a, _ = c.predict(obs)
        obs, _, term, trunc, info = env.step(a)
        steps += info["heel_strike"]
        if term or trunc:
            break
    assert not term
    assert info["x_position"] / 3.0 > 0.8
    assert info["speed"] > 1.0  # the last step's
    with pytest.raises(ValueError, match="one observation"):
        c.predict(np.zeros((2, 9), dtype=np.float32))


@pytest.mark.parametrize("mod, argv, word", [(pg, ["--iterations", "-1"], "--iterations"),
                                             (pf, ["--episodes", "-2"], "--episodes")])
def test_command_lines_refuse_bad_counts(mod, argv, word, capsys):
    with pytest.raises(SystemExit) as e:
        mod.main(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert word in err and "Traceback" not in err


def test_clone_profile_feedback_labels_along_the_episode_and_fits_the_mean():
    # One short DAgger round on a small PPO policy: every observation of its episode is
    # labelled by the controller shadowing it, and the fitted mean follows the labels (the
    # untrained mean acts near 0, the paper's controller, while the labels' torque knots
    # climb towards 1 within the 1.2 s).
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.learning.clones import CloneProfileFeedback

    venv = VecNormalize(make_vec_env("bentknee_gym:BentKneeWalkerContinuous-v0", n_envs=1,
                                     seed=0))
    model = PPO("MlpPolicy", venv, seed=0, device="cpu", n_steps=64, batch_size=64,
                policy_kwargs=dict(net_arch=[32, 32], log_std_init=-4.0))
    cb = CloneProfileFeedback(rounds=1, episodes=1, steps=120, epochs=200, batch_size=64,
                              action_noise=0.0)
    cb.apply(model)
    assert cb.report["samples"] == 120
    assert cb.report["mean_abs_error"] < 0.05
    with pytest.raises(ValueError, match="steps"):
        CloneProfileFeedback(steps=0)
