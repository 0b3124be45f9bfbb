"""Frames of the environments and videos of a walk (pygame off-screen, SDL dummy driver)."""

from __future__ import annotations

import math
import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import gymnasium as gym
import numpy as np
import pytest

import bentknee_gym  # noqa: F401
from bentknee_gym import render
from bentknee_gym.video import record_video, walk_frames

V0, CONT = "BentKneeWalker-v0", "BentKneeWalkerContinuous-v0"
W, H = 600, 400


def _colour_at(frame, col, row):
    return tuple(int(c) for c in frame[int(round(row)), int(round(col))])


@pytest.mark.parametrize("env_id", [V0, CONT])
@pytest.mark.parametrize("kwargs", [{}, dict(foot_radius=0.15, slope=3.0, ground_height=0.02)])
def test_rgb_array_frames_have_the_documented_shape_and_are_not_blank(env_id, kwargs):
    env = gym.make(env_id, render_mode="rgb_array", **kwargs)
    env.reset(seed=0)
    for _ in range(3):
        env.step(env.unwrapped.baseline_action())
    f = env.render()
    assert f.shape == (H, W, 3) and f.dtype == np.uint8
    drawn = np.any(f != np.array(render.BACKGROUND, np.uint8), axis=2)
    assert 0.01 < drawn.mean() < 0.5
    colours = {tuple(c) for c in f.reshape(-1, 3)[::7]}
    assert render.LEGS[0] in colours and render.LEGS[1] in colours and render.HIP in colours
    env.close()


def test_frame_size_is_configurable():
    env = gym.make(V0, render_mode="rgb_array", render_width=320, render_height=240)
    env.reset(seed=0)
    assert env.render().shape == (240, 320, 3)


def test_a_known_posture_is_drawn_where_expected():
    """Support chord vertical, swing leg straight and 0.5 rad forward: the hip sits above the
    contact at the chord's length, the knees and links where the geometry puts them."""
    env = gym.make(V0, render_mode="rgb_array").unwrapped
    env.reset(seed=0, options={"state": [0.0, 0.5, 0.5, 0.0, 0.0, 0.0]})
    f = env.render()
    lt = ls = 0.4
    a = math.radians(10.0)
    chord = math.sqrt(lt * lt + ls * ls + 2 * lt * ls * math.cos(a))
    beta_s = a / 2  # equal links split the bend evenly
    scale = 0.6 * H / (lt + ls)  # px/m
    col0, row0 = 0.4 * W, 0.85 * H  # hip column, ground row (the renderer's camera)
    px = lambda x, y: (col0 + x * scale, row0 - y * scale)  # noqa: E731  (contact at x = 0)
    hip = px(0.0, chord)
    sup_knee = px(ls * math.sin(beta_s), ls * math.cos(beta_s))
    sw_knee = px(lt * math.sin(0.5), chord - lt * math.cos(0.5))
    sw_tip = px((lt + ls) * math.sin(0.5), chord - (lt + ls) * math.cos(0.5))
    mid = lambda p, q: ((p[0] + q[0]) / 2, (p[1] + q[1]) / 2)  # noqa: E731
    assert _colour_at(f, *hip) == render.HIP
    assert _colour_at(f, *sup_knee) == render.JOINT
    assert _colour_at(f, *sw_knee) == render.JOINT
    assert _colour_at(f, *mid(px(0.0, 0.0), sup_knee)) == render.LEGS[0]   # support shank
    assert _colour_at(f, *mid(sup_knee, hip)) == render.LEGS[0]            # support thigh
    assert _colour_at(f, *mid(hip, sw_knee)) == render.LEGS[1]             # swing thigh
    assert _colour_at(f, *mid(sw_knee, sw_tip)) == render.LEGS[1]          # swing shank
    assert _colour_at(f, 0.9 * W, row0) == render.GROUND
    assert _colour_at(f, 0.9 * W, 0.3 * H) == render.BACKGROUND
    assert _colour_at(f, col0 - 0.3 * scale, hip[1]) == render.BACKGROUND


def test_legs_keep_their_colours_across_a_heel_strike():
    env = gym.make(V0, render_mode="rgb_array", reset_noise_scale=0.0).unwrapped
    env.reset(seed=0)
    env.step(env.baseline_action())
    first = env.render_step_frames()
    env.step(env.baseline_action())
    second = env.render_step_frames()
    # The leg that swung in the first step supports the second, in the same colour: across
    # the strike each colour's pixels stay where they were (the limbs move a few pixels).
    def mask(frame, colour):
        return np.all(frame == np.array(colour, np.uint8), axis=2)

    before, after = first[-1], second[0]
    for i in (0, 1):
        same = np.sum(mask(before, render.LEGS[i]) & mask(after, render.LEGS[i]))
        swapped = np.sum(mask(before, render.LEGS[i]) & mask(after, render.LEGS[1 - i]))
        assert same > 3 * swapped


def test_v0_step_frames_cover_the_step_at_real_speed():
    env = gym.make(V0, render_mode="rgb_array").unwrapped
    fps = env.metadata["render_fps"]
    env.reset(seed=0)
    assert env.render_step_frames() == []
    total = 0
    for _ in range(4):
        _, _, _, _, info = env.step(env.baseline_action())
        frames = env.render_step_frames()
        assert abs(len(frames) - info["period"] * fps) <= 1
        assert all(f.shape == (H, W, 3) for f in frames)
        assert not np.array_equal(frames[0], frames[len(frames) // 2])
        total += len(frames)
    assert abs(total - info["sim_time"] * fps) <= 1


def test_step_frames_need_rgb_array_mode():
    env = gym.make(V0).unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="rgb_array"):
        env.render_step_frames()


@pytest.mark.parametrize("env_id", [V0, CONT])
def test_human_mode_runs_headless(env_id):
    env = gym.make(env_id, render_mode="human")
    env.reset(seed=0)
    env.step(env.unwrapped.baseline_action())
    assert env.render() is None
    env.close()
    env.close()


def test_render_without_a_mode_warns_and_returns_none():
    env = gym.make(V0).unwrapped
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None


def test_continuous_frame_rate_is_real_time():
    env = gym.make(CONT, render_mode="rgb_array", control_dt=0.02)
    assert env.unwrapped.metadata["render_fps"] == 50.0
    assert gym.make(CONT).unwrapped.metadata["render_fps"] == 100.0


# Videos -----------------------------------------------------------------------------------
def test_record_baseline_gif(tmp_path):
    from PIL import Image
    out = tmp_path / "walk.gif"
    n = record_video(out, seconds=2.0)
    assert n == 2.0 * 50
    with Image.open(out) as im:
        assert im.n_frames == n and im.size == (W, H)
        assert im.info["duration"] == 20 and im.info["loop"] == 0


def test_continuous_walk_frames():
    frames, fps = walk_frames(CONT, seconds=1.0)
    assert fps == 50.0 and len(frames) == 51


def test_record_policy_with_vecnormalize(tmp_path):
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize
    venv = VecNormalize(DummyVecEnv([lambda: gym.make(CONT)]))
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=32, device="cpu", seed=0)
    model.save(tmp_path / "policy.zip")
    venv.save(tmp_path / "vecnormalize.pkl")
    from bentknee_gym.policies import PolicyFileError

    with pytest.raises(PolicyFileError, match="a pickle"):  # a .pkl only with trusted
        record_video(tmp_path / "p.gif", policy_path=tmp_path / "policy.zip", env_id=CONT,
                     seconds=0.5)
    n = record_video(tmp_path / "p.gif", policy_path=tmp_path / "policy.zip", env_id=CONT,
                     seconds=0.5, trusted=True)
    assert 1 <= n <= 26


def test_video_arguments_are_checked(tmp_path):
    with pytest.raises(ValueError, match="gif or .mp4"):
        record_video(tmp_path / "walk.avi", seconds=1.0)
    with pytest.raises(ValueError, match="seconds"):
        record_video(tmp_path / "walk.gif", seconds=0.0)
    with pytest.raises(FileNotFoundError):
        record_video(tmp_path / "walk.gif", policy_path=tmp_path / "none.zip")


def test_mp4_needs_an_ffmpeg_backend_or_writes_one(tmp_path):
    out = tmp_path / "walk.mp4"
    try:
        n = record_video(out, seconds=0.5)
    except RuntimeError as e:
        assert "imageio[ffmpeg]" in str(e)
    else:
        assert n > 0 and out.stat().st_size > 0


def test_gymnasium_record_video_writes_the_continuous_env(tmp_path):
    """RecordVideo (moviepy, in the video extra) at the env's render_fps: one frame a step."""
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    env = RecordVideo(gym.make(CONT, render_mode="rgb_array", max_sim_time=0.5),
                      str(tmp_path / "videos"), episode_trigger=lambda e: e == 0, disable_logger=True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, term, trunc, _ = env.step(env.action_space.sample() * 0)
        done = term or trunc
    env.close()
    (video,) = (tmp_path / "videos").glob("*.mp4")
    assert video.stat().st_size > 1000
