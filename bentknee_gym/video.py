"""Videos of a walk: the paper's controller or a trained policy, to GIF or MP4, at real speed.

``bentknee video --out walk.gif [--policy PATH]`` calls :func:`record_video`.
"""

from __future__ import annotations

import io
import itertools
import math
import os
import struct
from pathlib import Path
from typing import Callable, Iterable, Iterator, Optional

import numpy as np

from ._extras import require

DEFAULT_FPS = 50.0
MAX_SECONDS = 3600.0
"""The longest video [simulated s]: an hour of walking (some 0.2 MB a second); the frames
stream, so only this bounds what a command writes."""


def load_policy(policy_path: str | os.PathLike, env_id: str,
                env_kwargs: Optional[dict] = None, trusted: bool = False
                ) -> Callable[[np.ndarray], np.ndarray]:
    """A function obs -> action (deterministic) from a Stable-Baselines3 PPO, SAC or TD3 zip,
    with its observation statistics, by :func:`bentknee_gym.policies.load` (every file name
    train.py and agents.learning.export write; a model recorded as normalised without its statistics is
    an error naming the file). trusted: the files are yours (a .pkl may be unpickled)."""
    from .policies import load

    lp = load(policy_path, env_id=env_id, trusted=trusted)

    def act(obs: np.ndarray) -> np.ndarray:
        return lp.predict(obs, deterministic=True)[0]

    return act


def walk_frames(env_id: str = "BentKneeWalker-v0", seconds: float = 10.0,
                env_kwargs: Optional[dict] = None,
                policy: Optional[Callable[[np.ndarray], np.ndarray]] = None, seed: int = 0,
                fps: Optional[float] = None) -> tuple[list[np.ndarray], float]:
    """:func:`iter_frames` as a list (for short walks; videos stream the iterator)."""
    rate, frames = iter_frames(env_id, seconds, env_kwargs, policy, seed, fps)
    return list(frames), rate


def iter_frames(env_id: str = "BentKneeWalker-v0", seconds: float = 10.0,
                env_kwargs: Optional[dict] = None,
                policy: Optional[Callable[[np.ndarray], np.ndarray]] = None, seed: int = 0,
                fps: Optional[float] = None) -> tuple[float, Iterator[np.ndarray]]:
    """The frame rate and an iterator over the frames of one episode of at most `seconds` of
    simulated time (one walking step's frames in memory at a time).

    policy: obs -> action (default: the env's baseline_action(), the paper's controller).
    BentKneeWalker-v0 contributes every frame of each walking step; the continuous env one
    frame every so many control intervals. The walk stops early at a fall.
    """
    import gymnasium as gym

    import bentknee_gym  # noqa: F401  (registers the environments)

    kwargs = dict(env_kwargs or {})
    kwargs.setdefault("max_sim_time", float(seconds))
    try:
        env = gym.make(env_id, render_mode="rgb_array", **kwargs)
    except TypeError as e:  # an argument the env does not take (its message names it)
        raise ValueError(f"env_kwargs: {str(e).split(' was raised from')[0]}") from None
    u = env.unwrapped
    native = float(u.metadata["render_fps"])
    stepwise = hasattr(u, "render_step_frames")
    if stepwise:
        rate = native  # frames come from the walking steps at the env's own rate
        stride = 1
    else:
        rate = min(DEFAULT_FPS, native) if fps is None else float(fps)
        stride = max(1, int(round(native / rate)))
        rate = native / stride

    def frames() -> Iterator[np.ndarray]:
        try:
            obs, _ = env.reset(seed=seed)
            act = policy if policy is not None else (lambda _o: u.baseline_action())
            if stepwise:
                # Frames at n / fps for n = 0, 1, ... below `seconds`; a fall ends on its posture.
                left, done, term = int(math.ceil(seconds * rate - 1e-9)), False, False
                while not done and left > 0:
                    obs, _, term, trunc, info = env.step(act(obs))
                    for f in u.render_step_frames()[:left]:
                        left -= 1
                        yield f
                    done = term or trunc or info["sim_time"] >= seconds
                if term:
                    yield env.render()
            else:
                yield env.render()
                n, done = 0, False
                while not done:
                    obs, _, term, trunc, info = env.step(act(obs))
                    n += 1
                    done = term or trunc or info["sim_time"] >= seconds - 1e-9
                    if n % stride == 0 or term:
                        yield env.render()
        finally:
            env.close()

    return rate, frames()


def write_video(out_path: str | os.PathLike, frames: Iterable[np.ndarray], fps: float) -> int:
    """Write frames (H, W, 3 uint8; any iterable, consumed one at a time, so memory does not
    grow with the video's length) to a .gif (Pillow) or .mp4 (imageio-ffmpeg). Returns the
    number of frames."""
    out = Path(out_path)
    ext = out.suffix.lower()
    if ext not in (".gif", ".mp4"):
        raise ValueError(f"out_path must end in .gif or .mp4, got {str(out)!r}")
    it = iter(frames)
    first = next(it, None)
    if first is None:
        raise ValueError("no frames to write")
    writer = _GifWriter(out, fps) if ext == ".gif" else _Mp4Writer(out, fps)
    n = 0
    try:
        try:
            for f in itertools.chain([first], it):
                writer.append(f)
                n += 1
        finally:
            writer.close()
    except BaseException:  # a full disk, Ctrl-C: no torn video left to be mistaken for one
        out.unlink(missing_ok=True)
        raise
    return n


class _Mp4Writer:
    def __init__(self, out: Path, fps: float):
        self.out, self.fps, self._gen = out, fps, None

    def append(self, frame: np.ndarray) -> None:
        if self._gen is None:
            imageio_ffmpeg = require("imageio_ffmpeg", "video", "writing MP4")
            h, w = frame.shape[:2]
            self._gen = imageio_ffmpeg.write_frames(str(self.out), (w, h), fps=self.fps,
                                                    macro_block_size=2,
                                                    ffmpeg_log_level="error")
            self._gen.send(None)
        self._gen.send(np.ascontiguousarray(frame[:, :, :3]))

    def close(self) -> None:
        if self._gen is not None:
            self._gen.close()


class _GifWriter:
    """A GIF written frame by frame: one global palette (from the renderer's colours and the
    first frame: quantising every frame adaptively takes ~50 times longer and makes colours
    flicker), each frame LZW-encoded by Pillow on its own and appended to the file.
    (Pillow's multi-frame save keeps every frame until the end.)"""

    def __init__(self, out: Path, fps: float):
        self.f = open(out, "wb")
        # GIF frame times are whole centiseconds (players round to 10 ms): 50 fps is exact.
        self.delay = max(1, int(round(100.0 / fps)))
        self.palette = None

    def _start(self, frame: np.ndarray) -> None:
        Image = require("PIL.Image", "video", "writing GIF")

        from . import render

        colours = [render.BACKGROUND, render.GROUND, *render.LEGS, render.JOINT, render.HIP,
                   render.TRAIL, render.TEXT]
        w = frame.shape[1]
        strip = np.repeat(np.array(colours, dtype=np.uint8)[None, :, :], 4, axis=0)
        strip = np.repeat(strip, w // len(colours) + 1, axis=1)[:, :w]
        self.palette = Image.fromarray(np.concatenate([frame[:, :, :3], strip])).quantize(
            colors=64, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE)
        table = bytes(self.palette.getpalette()[:768])
        self.table = table + bytes(768 - len(table))
        h = frame.shape[0]
        self.f.write(b"GIF89a" + struct.pack("<HHBBB", w, h, 0xF7, 0, 0) + self.table)
        self.f.write(b"\x21\xFF\x0BNETSCAPE2.0\x03\x01\x00\x00\x00")  # loop forever

    def append(self, frame: np.ndarray) -> None:
        Image = require("PIL.Image", "video", "writing GIF")
        if self.palette is None:
            self._start(frame)
        im = Image.fromarray(np.ascontiguousarray(frame[:, :, :3])).quantize(
            palette=self.palette, dither=Image.Dither.NONE)
        buf = io.BytesIO()
        im.save(buf, format="GIF", optimize=False)
        table, image = _gif_image_block(buf.getvalue())
        # Graphic control: disposal "do not dispose", the delay, no transparency.
        self.f.write(b"\x21\xF9\x04\x04" + struct.pack("<H", self.delay) + b"\x00\x00")
        if table is not None and table != self.table[:len(table)]:
            # Pillow chose another table for this frame: carry it as the frame's own.
            bits = (len(table) // 3).bit_length() - 2
            image = image[:9] + bytes([image[9] | 0x80 | bits]) + table + image[10:]
        self.f.write(image)

    def close(self) -> None:
        if not self.f.closed:
            if self.palette is not None:
                self.f.write(b"\x3B")
            self.f.close()


def _gif_image_block(b: bytes) -> tuple[Optional[bytes], bytes]:
    """(global colour table, image descriptor + LZW data) of a one-frame GIF."""
    packed = b[10]
    pos = 13
    table = None
    if packed & 0x80:
        n = 3 * 2 ** ((packed & 7) + 1)
        table, pos = b[13:13 + n], 13 + n
    while pos < len(b):
        c = b[pos]
        if c == 0x21:  # an extension: skip its sub-blocks
            pos += 2
            while b[pos]:
                pos += b[pos] + 1
            pos += 1
        elif c == 0x2C:
            start = pos
            if b[pos + 9] & 0x80:
                raise RuntimeError("unexpected local colour table in Pillow's GIF frame")
            pos += 11  # descriptor (10 bytes) and the LZW minimum code size
            while b[pos]:
                pos += b[pos] + 1
            return table, b[start:pos + 1]
        else:
            break
    raise RuntimeError("no image in Pillow's GIF frame")


def record_video(out_path: str | os.PathLike, policy_path: Optional[str | os.PathLike] = None,
                 env_id: str = "BentKneeWalker-v0", seconds: float = 10.0,
                 env_kwargs: Optional[dict] = None, *, seed: int = 0,
                 fps: Optional[float] = None, trusted: bool = False) -> int:
    """Record a walk to out_path (.gif or .mp4) at real speed; returns the number of frames.

    policy_path: a Stable-Baselines3 PPO, SAC or TD3 zip with its observation statistics (see
    bentknee_gym.policies for the names); None walks the paper's controller (the env's
    baseline_action()). env_id, env_kwargs: the environment, as for gym.make (render_mode is
    set here; max_sim_time defaults to seconds). seconds: simulated time [s]; the video stops
    early at a fall. fps: frame rate of the continuous env's video (default 50; v0 always uses
    its render_fps, 50). trusted: the policy's files are yours (see bentknee_gym.policies).
    """
    if not (isinstance(seconds, (int, float)) and math.isfinite(seconds)
            and 0 < seconds <= MAX_SECONDS):
        raise ValueError(f"seconds must be in (0, {MAX_SECONDS:g}], got {seconds!r}")
    if Path(out_path).suffix.lower() not in (".gif", ".mp4"):
        raise ValueError(f"out_path must end in .gif or .mp4, got {str(out_path)!r}")
    mp4 = Path(out_path).suffix.lower() == ".mp4"
    for module in ("pygame", "PIL") + (("imageio_ffmpeg",) if mp4 else ()):
        require(module, "video", "recording a video")  # before a minute of simulation, not after
    policy = None if policy_path is None else load_policy(policy_path, env_id, env_kwargs,
                                                                trusted)
    rate, frames = iter_frames(env_id, seconds, env_kwargs, policy, seed, fps)
    return write_video(out_path, frames, rate)
