"""A GIF of the learned policy walking next to (above) the paper's controller, same episode.

    python -m agents.video --policy agents/policies/ppo_walker_v0.zip --out agents/results/walk.gif

Both walks start from the same seeded state (``env.reset(seed=...)``) and are drawn at real
speed (50 frames per simulated second) by the environment's renderer; the shorter walk (a
fall) holds its last frame. Top: the paper's controller; bottom: the policy.
"""

from __future__ import annotations

import argparse
import itertools
import math
import sys
from pathlib import Path
from typing import Iterable, Iterator, Optional, Sequence

import numpy as np

from agents.controllers.fixed import paper_baseline
from agents.learning.policy import load_policy
from bentknee_gym.envs import V0_ID
from bentknee_gym.policies import TRUSTED_HELP
from bentknee_gym.video import MAX_SECONDS



def frames_of(policy, seed: int, seconds: float, env_id: str = V0_ID, width: int = 600,
              height: int = 260) -> Iterator[np.ndarray]:
    """The frames of one seeded episode, one walking step's worth in memory at a time."""
    from bentknee_gym.video import iter_frames

    _, frames = iter_frames(env_id, seconds, {"render_width": width, "render_height": height},
                            lambda obs: policy.predict(obs, deterministic=True)[0], seed)
    return frames


def label(frames: Iterable[np.ndarray], text: str) -> Iterator[np.ndarray]:
    """frames with text written in their top right corner."""
    from PIL import Image, ImageDraw

    for f in frames:
        im = Image.fromarray(f)
        d = ImageDraw.Draw(im)
        w = d.textlength(text)
        d.text((im.width - w - 10, 8), text, fill=(20, 20, 20))
        yield np.asarray(im)


def side_by_side(top: Iterable[np.ndarray], bottom: Iterable[np.ndarray]
                 ) -> Iterator[np.ndarray]:
    """top above bottom, frame by frame; the shorter walk holds its last frame."""
    hold = object()
    last = [None, None]
    for pair in itertools.zip_longest(top, bottom, fillvalue=hold):
        for i, f in enumerate(pair):
            if f is not hold:
                last[i] = f
        sep = np.full((4, last[0].shape[1], 3), 80, dtype=np.uint8)
        yield np.concatenate([last[0], sep, last[1]], axis=0)


def _main(argv: Optional[Sequence[str]]) -> int:
    ap = argparse.ArgumentParser(prog="python -m agents.video", description=__doc__.split("\n\n")[0])
    ap.add_argument("--policy", required=True)
    ap.add_argument("--out", default="agents/results/walk.gif")
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--trusted", action="store_true", help=TRUSTED_HELP)
    args = ap.parse_args(argv)
    if not (math.isfinite(args.seconds) and 0 < args.seconds <= MAX_SECONDS):
        ap.error(f"--seconds must be in (0, {MAX_SECONDS:g}] s, got {args.seconds}")
    if Path(args.out).suffix.lower() not in (".gif", ".mp4"):
        ap.error(f"--out must end in .gif or .mp4, got {args.out!r}")
    from bentknee_gym.policies import PolicyFileError, single_thread
    from bentknee_gym.video import write_video

    single_thread()
    try:
        pol = load_policy(args.policy, env_id=V0_ID, trusted=args.trusted)
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        top = label(frames_of(paper_baseline(), args.seed, args.seconds),
                    "paper's controller: k = 8, alpha = 10 deg, no kick")
        bottom = label(frames_of(pol, args.seed, args.seconds), f"learned policy: {pol.name}")
        n = write_video(args.out, side_by_side(top, bottom), 50.0)
    except (PolicyFileError, OSError) as e:
        print(f"python -m agents.video: error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {args.out}: {n} frames (top: paper's controller, bottom: {args.policy})")
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    from bentknee_gym.cli import run_guarded

    return run_guarded("python -m agents.video", _main, argv)


if __name__ == "__main__":
    sys.exit(main())
