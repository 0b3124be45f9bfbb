"""The cache of a sweep's finished points, and the keys it is looked up by: the task, the point
and the source of the code that decides the record (:func:`code_fingerprint`)."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Callable, Optional, Union

# The modules whose source decides a gait, and the task's own module (the file that defines
# the task function: sweep/tasks.py for the gait and walk tasks, figures/basin.py for the basin's),
# not the rest of the sweep package: the cache is keyed on them so that a changed simulator
# never serves stale points. metrics (the step figures), solver (the gait finder's settings)
# and _jit (how the kernels compile) decide a record too.
_CODE_MODULES = ("params", "dynamics", "impacts", "integrate", "events", "metrics", "simulator",
                 "solver", "gait", "_jit")
_fingerprints: dict[str, str] = {}


def _file_hash(*paths: Path) -> str:
    h = hashlib.sha1()
    for path in paths:
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def code_fingerprint(module: Optional[str] = None) -> str:
    """Hash of the simulator's source files and, if given, of a task's module."""
    if module not in _fingerprints:
        here = Path(__file__).parent.parent  # bentknee_gym/, this file is in bentknee_gym/sweep/
        paths = [here / f"{name}.py" for name in _CODE_MODULES]
        if module is not None:
            import importlib
            src = getattr(importlib.import_module(module), "__file__", None)
            if src:
                paths.append(Path(src))
        _fingerprints[module] = _file_hash(*paths)
    return _fingerprints[module]


def task_name(fn: Callable) -> str:
    return f"{fn.__module__}:{fn.__qualname__}"


def point_key(fn: Callable, point: dict) -> str:
    blob = json.dumps({"task": task_name(fn), "point": point,
                       "code": code_fingerprint(fn.__module__)}, sort_keys=True)
    return hashlib.sha1(blob.encode()).hexdigest()


def _normalise(record: dict) -> dict:
    # Fresh and cached records must compare equal: both go through the same JSON round trip.
    return json.loads(json.dumps(record))


class PointCache:
    """Finished points as one JSON line each, ``{"key": ..., "record": ...}``.

    Only the process that runs the sweep writes, one flushed line per point, so an interrupted
    sweep leaves at worst one torn last line, which loading skips.
    """

    def __init__(self, path: Union[str, os.PathLike]):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._records: dict[str, dict] = {}
        if self.path.exists():
            with open(self.path, "rb") as f:
                for line in f:
                    # A torn, non-UTF-8 or invalid line, or an entry that is not
                    # {"key": str, "record": {...}}, is a miss: the point is computed again.
                    try:
                        entry = json.loads(line.decode("utf-8"))
                    except ValueError:  # UnicodeDecodeError and JSONDecodeError
                        continue
                    if isinstance(entry, dict) and isinstance(entry.get("key"), str) \
                            and isinstance(entry.get("record"), dict):
                        self._records[entry["key"]] = entry["record"]
        self._file = None

    def __contains__(self, key: str) -> bool:
        return key in self._records

    def __len__(self) -> int:
        return len(self._records)

    def get(self, key: str) -> Optional[dict]:
        return self._records.get(key)

    def put(self, key: str, record: dict) -> None:
        self._records[key] = record
        if self._file is None:
            self._file = open(self.path, "a", encoding="utf-8")
            # A torn line from an earlier interruption must not swallow this one.
            if self._file.tell() > 0:
                with open(self.path, "rb") as f:
                    f.seek(-1, os.SEEK_END)
                    if f.read(1) != b"\n":
                        self._file.write("\n")
        self._file.write(json.dumps({"key": key, "record": record}) + "\n")
        self._file.flush()

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None
