"""A seed's train.py process ends with the process that started it.

`train.py --seeds` (agents.learning.seed_runner) starts each seed with PARENT_ENV set to its own
pid (or, on Ray, the worker's). If that process dies, even by kill -9, the seed would train on
as an orphan holding its folder's lock, so that a `--resume` of the seeds folder is refused
until someone kills it by hand. Instead the seed notices within POLL_S that its parent is gone,
stops the way Ctrl-C stops it (SIGTERM: save, release the lock, exit 130), and if it is still
alive GRACE_S later (e.g. busy in a prior's clone, which does not poll the stop flag) kills
itself; its checkpoints are written by rename, so the newest one stays intact either way.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time

PARENT_ENV = "BENTKNEE_SEED_PARENT"
POLL_S = 0.5
GRACE_S = 20.0


def _watch(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(POLL_S)
    print(f"train.py: the process that started this seed (pid {parent}) is gone: stopping and "
          f"saving", file=sys.stderr, flush=True)
    os.kill(os.getpid(), signal.SIGTERM)
    time.sleep(GRACE_S)
    os.kill(os.getpid(), signal.SIGKILL)


def exit_with_parent() -> None:
    """Start the watch if this process was started by a seed runner (PARENT_ENV set)."""
    parent = os.environ.get(PARENT_ENV)
    if not parent:
        return
    try:
        pid = int(parent)
    except ValueError:
        return
    threading.Thread(target=_watch, args=(pid,), name="parent-watch", daemon=True).start()
