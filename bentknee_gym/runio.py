"""Run-folder files that a crash cannot tear and a second writer cannot share.

- :func:`atomic_write`: write to a temporary file in the same folder, fsync, then
  ``os.replace`` it over the target: a reader sees the old file or the new one, never half.
- :class:`RunLock`: an OS lock (``fcntl.flock``) on ``RUN/.lock``, held while a process writes
  the run. The kernel drops it when the process ends in any way (kill -9 included), so a dead
  run never leaves a stale lock; the file records the holder's pid for the error message.
- :class:`ObsStats`, :func:`load_obs_stats`: a model's observation statistics file (an .npz of
  plain arrays), and :class:`PolicyFileError` for a damaged one. They are here, not in
  :mod:`bentknee_gym.policies` (which re-exports them), so that :func:`checkpoint_problem` can
  check a checkpoint's statistics with imports that run one way: policies imports runio.
- :func:`checkpoint_problem`, :func:`newest_intact_checkpoint`: which checkpoint of a run can
  be resumed from.
"""

from __future__ import annotations

import contextlib
import errno
import json
import math
import os
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator

import numpy as np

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


def disk_full(e: BaseException) -> bool:
    """An OSError of a full disk or an exhausted quota: not the user's input, but a state
    the commands end on with one line naming where they were writing."""
    return isinstance(e, OSError) and e.errno in (errno.ENOSPC, errno.EDQUOT)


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


# ------------------------------------------------------------------------------------------
# Observation statistics: the run's own file beside each model, checked as a checkpoint's part
# ------------------------------------------------------------------------------------------

class PolicyFileError(ValueError):
    """A policy, statistics or metadata file that is missing, damaged or inconsistent (the
    message names the file)."""


STATS_KEYS = ("mean", "var", "clip", "epsilon")


@dataclass(frozen=True)
class ObsStats:
    """VecNormalize's observation normalisation as plain numbers:
    clip((obs - mean) / sqrt(var + epsilon), -clip, clip)."""

    mean: np.ndarray
    var: np.ndarray
    clip: float
    epsilon: float

    def __post_init__(self):
        mean, var = np.asarray(self.mean, np.float64), np.asarray(self.var, np.float64)
        if mean.ndim != 1 or var.shape != mean.shape:
            raise ValueError(f"mean and var must be 1-d arrays of one length, got shapes "
                             f"{mean.shape} and {var.shape}")
        if not (np.all(np.isfinite(mean)) and np.all(np.isfinite(var)) and np.all(var >= 0)):
            raise ValueError("mean must be finite and var finite and >= 0")
        if not (math.isfinite(self.clip) and self.clip > 0):
            raise ValueError(f"clip must be a finite number > 0, got {self.clip!r}")
        if not (math.isfinite(self.epsilon) and self.epsilon >= 0):
            raise ValueError(f"epsilon must be a finite number >= 0, got {self.epsilon!r}")
        object.__setattr__(self, "mean", mean)
        object.__setattr__(self, "var", var)

    def normalize_obs(self, obs) -> np.ndarray:
        """The same arithmetic, in the same order and precision, as VecNormalize's."""
        o = np.asarray(obs)
        return np.clip((o - self.mean) / np.sqrt(self.var + self.epsilon),
                       -self.clip, self.clip).astype(np.float32)

    @classmethod
    def from_vecnormalize(cls, vn) -> "ObsStats":
        return cls(np.array(vn.obs_rms.mean), np.array(vn.obs_rms.var), float(vn.clip_obs),
                   float(vn.epsilon))

    def save(self, path: str | os.PathLike) -> Path:
        """Write an .npz of plain float64 arrays (no pickled object), atomically."""
        path = Path(path)
        with atomic_write(path, "wb") as f:
            np.savez(f, mean=self.mean, var=self.var, clip=np.float64(self.clip),
                     epsilon=np.float64(self.epsilon))
        return path


PICKLE_REFUSED = ("{path}: a pickle, and loading one runs whatever code it holds; refused "
                  "unless the file is yours: convert the run with `python -m "
                  "agents.learning.export RUN NAME` (writes .npz statistics), or pass "
                  "trusted=True (--trusted on the commands)")
"""The one refusal of a .pkl; docs/safety.md quotes it."""

TRUSTED_HELP = ("the policy's files are yours: allow unpickling its .pkl statistics and "
                "Stable-Baselines3's own load of the zip (never for a file someone else "
                "made: see docs/safety.md)")
"""--trusted's help on every command that loads a policy."""


def load_obs_stats(path: str | os.PathLike, trusted: bool = False) -> ObsStats:
    """Statistics from an .npz (plain arrays, nothing unpickled) or, with ``trusted=True``
    only, a VecNormalize .pkl (unpickled: runs code). A damaged file is a PolicyFileError
    naming it; so is a .pkl without ``trusted``."""
    path = Path(path)
    if path.suffix == ".npz":
        try:
            with np.load(path, allow_pickle=False) as z:
                missing = [k for k in STATS_KEYS if k not in z.files]
                if missing:
                    raise PolicyFileError(f"{path}: observation statistics lack "
                                          f"{', '.join(missing)} (need {', '.join(STATS_KEYS)})")
                return ObsStats(z["mean"], z["var"], float(z["clip"]), float(z["epsilon"]))
        except PolicyFileError:
            raise
        except (OSError, ValueError, TypeError, KeyError, zipfile.BadZipFile, EOFError) as e:
            raise PolicyFileError(f"{path}: not a readable observation-statistics .npz ({e})"
                                  ) from None
    if path.suffix == ".pkl":
        import pickle

        if not trusted:
            raise PolicyFileError(PICKLE_REFUSED.format(path=path))
        try:
            with open(path, "rb") as f:
                vn = pickle.load(f)  # a VecNormalize without its venv: only its statistics used
            return ObsStats.from_vecnormalize(vn)
        except Exception as e:  # any damage of an arbitrary pickle
            raise PolicyFileError(f"{path}: not a readable VecNormalize pickle "
                                  f"({type(e).__name__}: {e})") from None
    raise PolicyFileError(f"{path}: observation statistics must be a .npz (or a VecNormalize "
                          f".pkl), got {path.suffix or 'no suffix'}")


# ------------------------------------------------------------------------------------------
# Checkpoints
# ------------------------------------------------------------------------------------------

def read_zip_data(path: str | os.PathLike) -> dict:
    """The JSON ``data`` entry of a Stable-Baselines3 model zip, parsed: JSON only, nothing
    unpickled. A damaged or foreign zip is a PolicyFileError naming it."""
    path = Path(path)
    try:
        with zipfile.ZipFile(path) as z:
            bad = z.testzip()
            if bad is not None:
                raise PolicyFileError(f"{path}: damaged entry {bad} in the model zip")
            data = json.loads(z.read("data"))
    except PolicyFileError:
        raise
    except (OSError, zipfile.BadZipFile, KeyError, ValueError, EOFError) as e:
        raise PolicyFileError(f"{path}: not a readable Stable-Baselines3 model zip ({e})"
                              ) from None
    if not isinstance(data, dict):
        raise PolicyFileError(f"{path}: its data entry is not a JSON object")
    return data


def zip_algorithm(data: dict) -> str | None:
    """ppo, sac, td3 or tqc from a zip's data, by its policy class's module and the algorithm's
    own hyperparameters (SB3 writes them as plain JSON beside the pickled entries)."""
    module = str((data.get("policy_class") or {}).get("__module__", ""))
    if module.startswith("stable_baselines3.sac"):
        return "sac"
    if module.startswith("stable_baselines3.td3"):
        return "td3"
    if module.startswith("sb3_contrib.tqc"):
        return "tqc"
    if module.startswith("stable_baselines3.common") and "clip_range" in data:
        return "ppo"
    return None


def _space_of(entry) -> tuple | None:
    """(dtype, shape, low, high) of a Box as SB3's JSON gives it (numpy's repr strings)."""
    if not isinstance(entry, dict) or "_shape" not in entry:
        return None
    try:
        raw = entry["_shape"]  # a list; a string in some SB3 versions
        shape = tuple(json.loads(raw) if isinstance(raw, str) else raw)
        low, high = (np.array(str(entry[k]).strip("[]").split(), dtype=float)
                     for k in ("low", "high"))
    except (KeyError, ValueError, TypeError):
        return None
    return str(entry.get("dtype")), shape, low, high


def zip_mismatch(data: dict, algo: str, observation_space, action_space) -> str | None:
    """Why a checkpoint's model is not of this run (another algorithm, or another env's
    spaces), from its data JSON alone; None if it fits."""
    found = zip_algorithm(data)
    if found != algo:
        return f"a {found.upper() if found else 'non-Stable-Baselines3'} model, not {algo.upper()}"
    for key, space in (("observation_space", observation_space),
                       ("action_space", action_space)):
        got = _space_of(data.get(key))
        if got is None:
            return f"its {key} is not a readable Box"
        dtype, shape, low, high = got
        if dtype != str(space.dtype) or shape != tuple(space.shape):
            return (f"its {key} is {dtype} {list(shape)}, this run's {space.dtype} "
                    f"{list(space.shape)}")
        if not (np.allclose(low, space.low.ravel()) and np.allclose(high, space.high.ravel())):
            return f"its {key} has other bounds than this run's"
    return None


def checkpoint_problem(model_zip: str | os.PathLike, stats: str | os.PathLike | None) -> str | None:
    """Why a checkpoint cannot be resumed from (a truncated or damaged model zip or statistics
    file), or None if it is intact. Reads the files; unpickles nothing."""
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


def newest_intact_checkpoint(folder: str | os.PathLike, stats_needed: bool = True,
                             fits: Callable[[dict], str | None] | None = None):
    """(steps, model zip, statistics file or None, [(skipped zip, why), ...]) of the newest
    checkpoints/model_N_steps.zip that :func:`checkpoint_problem` passes; (None, None, None,
    skipped) if every one is damaged; None if there is none. stats_needed: a checkpoint
    without its model_vecnormalize_N_steps file is damaged. fits: data JSON -> why the model
    is not of this run (e.g. :func:`zip_mismatch`), or None."""
    import re

    folder = Path(folder)
    found = []
    for p in folder.glob("model_*_steps.zip"):
        m = re.fullmatch(r"model_(\d+)_steps\.zip", p.name)
        if m:
            found.append((int(m.group(1)), p))
    skipped = []
    for steps, p in sorted(found, reverse=True):
        # the .pkl, which VecNormalize.load reads on resume (the .npz beside it has no
        # return statistics)
        stats = folder / f"model_vecnormalize_{steps}_steps.pkl"
        stats = stats if stats.is_file() else None
        why = (f"model_vecnormalize_{steps}_steps.pkl is missing"
               if stats is None and stats_needed else checkpoint_problem(p, stats))
        if why is None and fits is not None:
            why = fits(read_zip_data(p))
        if why is None:
            return steps, p, stats, skipped
        skipped.append((p, why))
    return None if not skipped else (None, None, None, skipped)
