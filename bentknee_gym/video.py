"""Videos of a walk: the paper's controller or a trained policy, to GIF or MP4, at real speed.

``bentknee video --out walk.gif [--policy PATH]`` calls :func:`record_video`.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from ._extras import require

DEFAULT_FPS = 50.0
VECNORMALIZE_FILE = "vecnormalize.pkl"
"""A VecNormalize pickle with this name beside the policy normalises its observations."""


def load_policy(policy_path: str | os.PathLike, env_id: str,
                env_kwargs: Optional[dict] = None) -> Callable[[np.ndarray], np.ndarray]:
    """A function obs -> action from a Stable-Baselines3 PPO zip (deterministic actions),
    normalising observations with NAME_vecnormalize.pkl or vecnormalize.pkl beside it."""
    import gymnasium as gym
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    path = Path(policy_path)
    if not path.exists():
        raise FileNotFoundError(f"no policy at {path}")
    model = PPO.load(str(path), device="cpu")
    norm = None
    # train.py's exports name the statistics after the policy (NAME_vecnormalize.pkl), so
    # several policies can share a folder; a run folder has a plain vecnormalize.pkl.
    candidates = [path.with_name(f"{path.stem}_{VECNORMALIZE_FILE}"),
                  path.with_name(VECNORMALIZE_FILE)]
    pkl = next((c for c in candidates if c.exists()), None)
    if pkl is not None:
        kwargs = dict(env_kwargs or {})
        norm = VecNormalize.load(str(pkl), DummyVecEnv([lambda: gym.make(env_id, **kwargs)]))
        norm.training = False
        norm.norm_reward = False

    def act(obs: np.ndarray) -> np.ndarray:
        o = norm.normalize_obs(obs) if norm is not None else obs
        action, _ = model.predict(o, deterministic=True)
        return action

    return act


def walk_frames(env_id: str = "BentKneeWalker-v0", seconds: float = 10.0,
                env_kwargs: Optional[dict] = None,
                policy: Optional[Callable[[np.ndarray], np.ndarray]] = None, seed: int = 0,
                fps: Optional[float] = None) -> tuple[list[np.ndarray], float]:
    """Frames of one episode of at most `seconds` of simulated time, and their frame rate.

    policy: obs -> action (default: the env's baseline_action(), the paper's controller).
    BentKneeWalker-v0 contributes every frame of each walking step; the continuous env one
    frame every so many control intervals. The walk stops early at a fall.
    """
    import gymnasium as gym

    import bentknee_gym  # noqa: F401  (registers the environments)

    kwargs = dict(env_kwargs or {})
    kwargs.setdefault("max_sim_time", float(seconds))
    env = gym.make(env_id, render_mode="rgb_array", **kwargs)
    try:
        u = env.unwrapped
        native = float(u.metadata["render_fps"])
        obs, _ = env.reset(seed=seed)
        act = policy if policy is not None else (lambda _o: u.baseline_action())
        if hasattr(u, "render_step_frames"):
            fps = native  # frames come from the walking steps at the env's own rate
            frames, done, term = [], False, False
            while not done:
                obs, _, term, trunc, info = env.step(act(obs))
                frames.extend(u.render_step_frames())
                done = term or trunc or info["sim_time"] >= seconds
            # Frames at n / fps for n = 0, 1, ... below `seconds`; a fall ends on its posture.
            frames = frames[:int(math.ceil(seconds * fps - 1e-9))]
            if term:
                frames.append(env.render())
        else:
            fps = min(DEFAULT_FPS, native) if fps is None else float(fps)
            stride = max(1, int(round(native / fps)))
            fps = native / stride
            frames = [env.render()]
            n = 0
            done = False
            while not done:
                obs, _, term, trunc, info = env.step(act(obs))
                n += 1
                done = term or trunc or info["sim_time"] >= seconds - 1e-9
                if n % stride == 0 or term:
                    frames.append(env.render())
        return frames, fps
    finally:
        env.close()


def write_video(out_path: str | os.PathLike, frames: list[np.ndarray], fps: float) -> None:
    """Write frames (H, W, 3 uint8) to a .gif (Pillow) or .mp4 (imageio; needs
    imageio-ffmpeg or PyAV)."""
    out = Path(out_path)
    ext = out.suffix.lower()
    if not frames:
        raise ValueError("no frames to write")
    if ext == ".gif":
        _write_gif(out, frames, fps)
    elif ext == ".mp4":
        iio = require("imageio.v3", "video", "writing MP4")
        try:
            iio.imwrite(out, np.stack(frames), extension=".mp4", fps=fps)
        except (ImportError, OSError, ValueError, RuntimeError) as e:
            raise RuntimeError("writing MP4 needs an ffmpeg backend for imageio: "
                               "pip install imageio[ffmpeg] (or av)") from e
    else:
        raise ValueError(f"out_path must end in .gif or .mp4, got {str(out)!r}")


def _write_gif(out: Path, frames: list[np.ndarray], fps: float) -> None:
    Image = require("PIL.Image", "video", "writing GIF")

    from . import render

    # One palette for the whole video, from a few frames and the renderer's own colours:
    # quantising every frame adaptively takes ~50 times longer and makes colours flicker.
    pick = [frames[i] for i in np.linspace(0, len(frames) - 1, min(8, len(frames))).astype(int)]
    colours = [render.BACKGROUND, render.GROUND, *render.LEGS, render.JOINT, render.HIP,
               render.TRAIL, render.TEXT]
    strip = np.repeat(np.array(colours, dtype=np.uint8)[None, :, :], 4, axis=0)
    strip = np.repeat(strip, frames[0].shape[1] // len(colours) + 1, axis=1)[:, :frames[0].shape[1]]
    palette = Image.fromarray(np.concatenate(pick + [strip])).quantize(
        colors=64, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE)
    ims = [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in frames]
    # GIF frame times are whole milliseconds (players round to 10 ms): 50 fps is exact.
    ims[0].save(out, save_all=True, append_images=ims[1:], duration=int(round(1000.0 / fps)),
                loop=0, optimize=False)


def record_video(out_path: str | os.PathLike, policy_path: Optional[str | os.PathLike] = None,
                 env_id: str = "BentKneeWalker-v0", seconds: float = 10.0,
                 env_kwargs: Optional[dict] = None, *, seed: int = 0,
                 fps: Optional[float] = None) -> int:
    """Record a walk to out_path (.gif or .mp4) at real speed; returns the number of frames.

    policy_path: a Stable-Baselines3 PPO zip (with vecnormalize.pkl beside it if it was
    trained on normalised observations); None walks the paper's controller (the env's
    baseline_action()). env_id, env_kwargs: the environment, as for gym.make (render_mode is
    set here; max_sim_time defaults to seconds). seconds: simulated time [s]; the video stops
    early at a fall. fps: frame rate of the continuous env's video (default 50; v0 always uses
    its render_fps, 50).
    """
    if not (isinstance(seconds, (int, float)) and math.isfinite(seconds) and seconds > 0):
        raise ValueError(f"seconds must be a finite number > 0, got {seconds!r}")
    if Path(out_path).suffix.lower() not in (".gif", ".mp4"):
        raise ValueError(f"out_path must end in .gif or .mp4, got {str(out_path)!r}")
    for module in ("pygame", "PIL", "imageio"):  # before a minute of simulation, not after
        require(module, "video", "recording a video")
    policy = None if policy_path is None else load_policy(policy_path, env_id, env_kwargs)
    frames, rate = walk_frames(env_id, seconds, env_kwargs, policy, seed, fps)
    write_video(out_path, frames, rate)
    return len(frames)
