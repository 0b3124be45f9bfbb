"""A watchdog that ends a process's descendants when that process dies (Linux, /proc).

    python bentknee_gym/_reaper.py PID

Run as a script (it imports nothing of the package), started by :func:`start`. Every POLL_S it
records the descendants of PID (pid and start time, so a reused pid is never touched); once PID
is gone, it sends SIGKILL to every recorded process still alive and exits. The sweep's Ray
backend and `train.py --seeds --backend ray` start one for a local Ray instance they own: Ray's
own fate sharing ends its workers, raylet and GCS when the driver dies by kill -9, but not its
dashboard and runtime-env agents, nor the processes its workers started (the seeds' train.py),
which would stay forever.
"""

from __future__ import annotations

import os
import signal
import sys
import time

POLL_S = 0.5


def _stat(pid: int):
    """(ppid, start time) of a live, non-zombie pid, or None."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None
    if fields[0] == "Z":
        return None
    return int(fields[1]), fields[19]


def descendants(root: int) -> dict[int, str]:
    """{pid: start time} of every live descendant of root."""
    children: dict[int, list[int]] = {}
    starts: dict[int, str] = {}
    for name in os.listdir("/proc"):
        if name.isdigit():
            st = _stat(int(name))
            if st is not None:
                children.setdefault(st[0], []).append(int(name))
                starts[int(name)] = st[1]
    out, todo = {}, [root]
    while todo:
        for c in children.get(todo.pop(), []):
            if c not in out:
                out[c] = starts[c]
                todo.append(c)
    return out


def start():
    """A watchdog of this process's descendants (a Popen: terminate() and wait() it when done
    with them); None where there is no /proc."""
    import subprocess

    if not os.path.isdir("/proc"):  # pragma: no cover (not Linux)
        return None
    # Its own session: a signal to our process group does not reach it, so it can clean up.
    return subprocess.Popen([sys.executable, os.path.abspath(__file__), str(os.getpid())],
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)


def stop(reaper) -> None:
    if reaper is not None:
        reaper.terminate()
        reaper.wait()


def watch(parent: int) -> None:
    me = os.getpid()
    known: dict[int, str] = {}
    while _stat(parent) is not None:
        known.update(descendants(parent))
        known = {p: s for p, s in known.items() if p != me and _stat(p) is not None}
        time.sleep(POLL_S)
    for pid, start in known.items():
        st = _stat(pid)
        if st is not None and st[1] == start:
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass


if __name__ == "__main__":
    watch(int(sys.argv[1]))
