"""Run-folder files that a crash cannot tear and a second writer cannot share.

- :func:`atomic_write`: write to a temporary file in the same folder, fsync, then
  ``os.replace`` it over the target: a reader sees the old file or the new one, never half.
- :class:`RunLock`: an OS lock (``fcntl.flock``) on ``RUN/.lock``, held while a process writes
  the run. The kernel drops it when the process ends in any way (kill -9 included), so a dead
  run never leaves a stale lock; the file records the holder's pid for the error message.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import Iterator

LOCK_NAME = ".lock"


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "w", **open_kwargs) -> Iterator:
    """``with atomic_write(p) as f: f.write(...)``: p appears complete or not at all (an
    exception inside the block leaves p as it was)."""
    if mode not in ("w", "wb"):
        raise ValueError(f"mode must be 'w' or 'wb', got {mode!r}")
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # as open() would make it (mkstemp makes 0600)
        with os.fdopen(fd, mode, **open_kwargs) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


class RunLockedError(RuntimeError):
    """Another live process holds the run folder."""


class RunLock:
    """Exclusive, non-blocking lock on a run folder (``with RunLock(run_dir): ...``).

    Raises RunLockedError naming the holder's pid if another process has it.
    """

    def __init__(self, run_dir: str | os.PathLike):
        self.run_dir = Path(run_dir)
        self.path = self.run_dir / LOCK_NAME
        self._fd = None

    def holder(self) -> str:
        try:
            return self.path.read_text().strip() or "unknown"
        except OSError:
            return "unknown"

    def acquire(self) -> "RunLock":
        import fcntl

        if self._fd is not None:
            return self
        self.run_dir.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise RunLockedError(f"{self.run_dir} is in use by another process "
                                 f"(pid {self.holder()}); wait for it or stop it") from None
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self._fd = fd
        return self

    def release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)  # closing drops the flock
            self._fd = None

    def __enter__(self) -> "RunLock":
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


def checkpoint_problem(model_zip: str | os.PathLike, stats: str | os.PathLike | None) -> str | None:
    """Why a checkpoint cannot be resumed from (a truncated or damaged model zip or statistics
    file), or None if it is intact. Reads the files; unpickles nothing."""
    import zipfile

    model_zip = Path(model_zip)
    try:
        with zipfile.ZipFile(model_zip) as z:
            bad = z.testzip()
            if bad is not None:
                return f"{model_zip.name}: damaged entry {bad}"
            if "data" not in z.namelist() or "policy.pth" not in z.namelist():
                return f"{model_zip.name}: not a Stable-Baselines3 model zip"
    except (OSError, zipfile.BadZipFile, EOFError) as e:
        return f"{model_zip.name}: {e}"
    if stats is not None:
        stats = Path(stats)
        if stats.suffix == ".npz":
            from .policies import PolicyFileError, load_obs_stats

            try:
                load_obs_stats(stats)
            except PolicyFileError as e:
                return str(e)
        else:  # a pickle: check that it is complete without running it
            import pickletools

            try:
                with open(stats, "rb") as f:
                    for _ in pickletools.genops(f):
                        pass
            except (OSError, ValueError, EOFError) as e:
                return f"{stats.name}: truncated or damaged pickle ({e})"
    return None


def newest_intact_checkpoint(folder: str | os.PathLike, stats_needed: bool = True):
    """(steps, model zip, statistics file or None, [(skipped zip, why), ...]) of the newest
    checkpoints/model_N_steps.zip that :func:`checkpoint_problem` passes; (None, None, None,
    skipped) if every one is damaged; None if there is none. stats_needed: a checkpoint without its model_vecnormalize_N_steps file is damaged."""
    import re

    folder = Path(folder)
    found = []
    for p in folder.glob("model_*_steps.zip"):
        m = re.fullmatch(r"model_(\d+)_steps\.zip", p.name)
        if m:
            found.append((int(m.group(1)), p))
    skipped = []
    for steps, p in sorted(found, reverse=True):
        stats = next((s for s in (folder / f"model_vecnormalize_{steps}_steps.npz",
                                  folder / f"model_vecnormalize_{steps}_steps.pkl")
                      if s.is_file()), None)
        why = (f"model_vecnormalize_{steps}_steps.pkl is missing"
               if stats is None and stats_needed else checkpoint_problem(p, stats))
        if why is None:
            return steps, p, stats, skipped
        skipped.append((p, why))
    return None if not skipped else (None, None, None, skipped)
