"""Where a sweep's tasks run: in this process, on a pool of worker processes that end with
their parent, or on a Ray cluster (with a watchdog for a local instance)."""

from __future__ import annotations

import multiprocessing
import os
import signal
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor
from concurrent.futures import wait as futures_wait
from typing import Any, Callable, Optional

from .. import _reaper
from .._extras import require
from .cache import _normalise

BACKENDS = ("serial", "process", "ray")


def _call(fn: Callable, point: dict, parent: Optional[dict]) -> tuple[dict, float]:
    # The time spent is reported beside the record, not in it: records must not depend on the
    # machine that computed them.
    t0 = time.perf_counter()
    rec = _normalise(fn(point, parent))
    return rec, time.perf_counter() - t0


PARENT_POLL_S = 0.2
"""How often a worker checks that the process that started it is alive [s]."""


def _worker_init(parent_pid: int) -> None:
    # Ctrl-C goes to the whole process group; only the parent should handle it, so that it can
    # cancel the pool cleanly and keep its cache consistent.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # A parent killed with SIGKILL (or SIGTERM, which it does not handle) cannot shut the pool
    # down; the worker is then reparented, and ends itself, so no orphan keeps computing and
    # holding the caller's output pipes.
    import threading

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover (not Linux)
        return os.cpu_count() or 1


class _Done:
    """A finished task's result, as a handle (dicts cannot be keys)."""

    __slots__ = ("value",)

    def __init__(self, value):
        self.value = value


class SerialBackend:
    """Runs each task in this process when it is submitted (debugging, profiling)."""

    capacity = 1

    def submit(self, fn, point, parent):
        return _Done(_call(fn, point, parent))

    def wait(self, handles):
        return list(handles)

    def result(self, handle):
        return handle.value

    def cancel(self, handles):
        pass

    def close(self):
        pass


class ProcessBackend:
    """A pool of worker processes on this machine."""

    def __init__(self, workers: Optional[int] = None):
        self.workers = int(workers) if workers else default_workers()
        if self.workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers!r}")
        # spawn, not fork: forking a parent that runs threads (tqdm's monitor, a Ray driver)
        # can deadlock the child.
        self._pool = ProcessPoolExecutor(max_workers=self.workers,
                                         mp_context=multiprocessing.get_context("spawn"),
                                         initializer=_worker_init, initargs=(os.getpid(),))
        self.capacity = 2 * self.workers

    def submit(self, fn, point, parent):
        return self._pool.submit(_call, fn, point, parent)

    def wait(self, handles):
        done, _ = futures_wait(handles, return_when=FIRST_COMPLETED)
        return list(done)

    def result(self, handle):
        return handle.result()

    def cancel(self, handles):
        for h in handles:
            h.cancel()

    def close(self):
        self._pool.shutdown(wait=True, cancel_futures=True)


class RayBackend:
    """Tasks on a Ray cluster: ``address`` of a running one (e.g. "auto" or "ray://host:10001"),
    or None for a local instance with ``workers`` CPUs. Uses an already initialised Ray as is.
    The cluster's workers must be able to import this same version of bentknee_gym."""

    def __init__(self, workers: Optional[int] = None, address: Optional[str] = None):
        ray = require("ray", "ray", "backend='ray'")
        import logging
        self._ray = ray
        self._owned = False
        if not ray.is_initialized():
            kwargs: dict[str, Any] = {"include_dashboard": False, "logging_level": logging.WARNING}
            if address:
                kwargs["address"] = address
            else:
                kwargs["num_cpus"] = int(workers) if workers else default_workers()
            ray.init(**kwargs)
            self._owned = True
        self._reaper = _reaper.start() if self._owned and not address else None
        self._remote = ray.remote(num_cpus=1)(_call)
        cpus = int(ray.cluster_resources().get("CPU", 1))
        self.capacity = 2 * max(1, cpus)

    def submit(self, fn, point, parent):
        return self._remote.remote(fn, point, parent)

    def wait(self, handles):
        done, _ = self._ray.wait(list(handles), num_returns=1)
        return done

    def result(self, handle):
        return self._ray.get(handle)

    def cancel(self, handles):
        for h in handles:
            self._ray.cancel(h, force=True)

    def close(self):
        if self._owned:
            self._ray.shutdown()
        _reaper.stop(self._reaper)
        self._reaper = None


def open_backend(backend: str = "process", workers: Optional[int] = None,
                 address: Optional[str] = None):
    if backend == "serial" or (backend == "process" and workers == 1):
        return SerialBackend()
    if backend == "process":
        return ProcessBackend(workers)
    if backend == "ray":
        return RayBackend(workers, address)
    raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
