"""The scheduler: runs a forest of points on a backend, each once its parent has finished,
through the cache; :class:`Sweeper` shares a backend, a cache and the progress bar."""

from __future__ import annotations

import dataclasses
import heapq
import os
from typing import Any, Callable, Optional, Sequence, Union

from .._extras import require
from ..params import WalkerParams
from .backends import BACKENDS, SerialBackend, open_backend
from .cache import PointCache, point_key
from .tasks import WALK_SECONDS, gait_point, gait_tasks, walk_point, walk_points

@dataclasses.dataclass
class SweepStats:
    total: int = 0
    cached: int = 0
    computed: int = 0
    task_seconds: float = 0.0
    """Summed over the computed points, as measured inside the workers."""


def _subtree_sizes(parents: Sequence[Optional[int]]) -> list[int]:
    n = len(parents)
    depth = [0] * n
    for i in range(n):
        # Depth by walking up; forests here are shallow enough (grids of a few thousand).
        d, j = 0, parents[i]
        while j is not None:
            d += 1
            j = parents[j]
            if d > n:
                raise ValueError("parents contain a cycle")
        depth[i] = d
    size = [1] * n
    for i in sorted(range(n), key=lambda i: -depth[i]):
        if parents[i] is not None:
            size[parents[i]] += size[i]
    return size


def run_points(backend, fn: Callable, points: Sequence[dict],
               parents: Optional[Sequence[Optional[int]]] = None, *,
               cache: Optional[PointCache] = None, progress: bool = True,
               desc: Optional[str] = None, stats: Optional[SweepStats] = None) -> list[dict]:
    """Records of fn at every point, in order, on an open backend (see :class:`Sweeper`)."""
    n = len(points)
    parents = [None] * n if parents is None else list(parents)
    if len(parents) != n:
        raise ValueError(f"parents has {len(parents)} entries for {n} points")
    for i, p in enumerate(parents):
        if p is not None and not (0 <= p < n and p != i):
            raise ValueError(f"parents[{i}] = {p} is not another point's index")
    stats = stats if stats is not None else SweepStats()
    stats.total += n
    children: list[list[int]] = [[] for _ in range(n)]
    for i, p in enumerate(parents):
        if p is not None:
            children[p].append(i)
    size = _subtree_sizes(parents)
    keys = [point_key(fn, pt) for pt in points]
    results: list[Optional[dict]] = [None] * n
    # Largest subtree first: the spine of a comb unlocks whole rows.
    ready = [(-size[i], i) for i in range(n) if parents[i] is None]
    heapq.heapify(ready)
    running: dict[Any, int] = {}

    bar = None
    if progress:
        tqdm = require("tqdm.auto", "figures", "the progress bar").tqdm
        bar = tqdm(total=n, desc=desc, unit="pt", dynamic_ncols=True, leave=True)

    def finish(i: int, rec: dict) -> None:
        results[i] = rec
        for c in children[i]:
            heapq.heappush(ready, (-size[c], c))
        if bar is not None:
            bar.update(1)

    try:
        done_count = 0
        while done_count < n:
            while ready and len(running) < backend.capacity:
                _, i = heapq.heappop(ready)
                hit = cache.get(keys[i]) if cache is not None else None
                if hit is not None:
                    stats.cached += 1
                    done_count += 1
                    finish(i, hit)
                    continue
                parent = results[parents[i]] if parents[i] is not None else None
                h = backend.submit(fn, points[i], parent)
                running[h] = i
            if not running:
                continue
            for h in backend.wait(list(running)):
                i = running.pop(h)
                rec, seconds = backend.result(h)
                stats.task_seconds += seconds
                if cache is not None:
                    cache.put(keys[i], rec)
                stats.computed += 1
                done_count += 1
                finish(i, rec)
    except BaseException:
        backend.cancel(list(running))
        raise
    finally:
        if bar is not None:
            bar.close()
    return results  # type: ignore[return-value]


class Sweeper:
    """A backend, a cache and a progress bar shared by several sweeps.

    backend: "process" (a pool of ``workers`` processes, default all cores), "ray" (``address``
    of a cluster, or a local instance) or "serial". cache: a JSON-lines file of finished points,
    or None. The backend starts on first use and stops on close (or leaving a ``with`` block).
    """

    def __init__(self, backend: str = "process", workers: Optional[int] = None, *,
                 cache: Union[None, str, os.PathLike, PointCache] = None,
                 progress: bool = True, address: Optional[str] = None):
        if backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
        if workers is not None and (isinstance(workers, bool) or int(workers) < 1):
            raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
        self.backend_name, self.workers, self.address = backend, workers, address
        self.cache = cache if isinstance(cache, PointCache) or cache is None else PointCache(cache)
        self.progress = progress
        self.stats = SweepStats()
        self._backend = None

    def __enter__(self) -> "Sweeper":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def backend(self):
        if self._backend is None:
            self._backend = open_backend(self.backend_name, self.workers, self.address)
        return self._backend

    def close(self) -> None:
        if self._backend is not None:
            self._backend.close()
            self._backend = None
        if self.cache is not None:
            self.cache.close()

    def run(self, fn: Callable, points: Sequence[dict],
            parents: Optional[Sequence[Optional[int]]] = None, desc: Optional[str] = None
            ) -> list[dict]:
        if self.cache is not None and all(point_key(fn, p) in self.cache for p in points):
            # Fully cached: no need to start a pool (or a Ray instance) at all.
            return run_points(SerialBackend(), fn, points, parents, cache=self.cache,
                              progress=self.progress, desc=desc, stats=self.stats)
        return run_points(self.backend, fn, points, parents, cache=self.cache,
                          progress=self.progress, desc=desc, stats=self.stats)

    def gaits(self, params: Sequence[WalkerParams],
              parents: Optional[Sequence[Optional[int]]] = None, *, continuation: bool = True,
              desc: Optional[str] = None, **solver) -> list[dict]:
        """:func:`gait_point` records of every walker; with continuation each point starts from
        its parent's gait (parents=None or continuation=False: every point on its own)."""
        points, use = gait_tasks(params, parents, continuation=continuation, **solver)
        return self.run(gait_point, points, use, desc=desc)

    def walks(self, params: Sequence[WalkerParams], seconds: float = WALK_SECONDS, *,
              start=None, desc: Optional[str] = None, **solver) -> list[dict]:
        """:func:`walk_point` records of every walker (forward simulation from the standard
        start, see :func:`walk_points`; solver: method, dt)."""
        return self.run(walk_point, walk_points(params, seconds, start=start, **solver),
                        desc=desc)


def run(fn: Callable, points: Sequence[dict], parents=None, *, backend: str = "process",
        workers: Optional[int] = None, cache=None, progress: bool = True,
        address: Optional[str] = None, desc: Optional[str] = None) -> list[dict]:
    """One sweep with its own backend (see :class:`Sweeper`)."""
    with Sweeper(backend, workers, cache=cache, progress=progress, address=address) as sw:
        return sw.run(fn, points, parents, desc=desc)


def sweep_gaits(params: Sequence[WalkerParams], parents=None, *, continuation: bool = True,
                backend: str = "process", workers: Optional[int] = None, cache=None,
                progress: bool = True, address: Optional[str] = None,
                desc: Optional[str] = None, **solver) -> list[dict]:
    """Gaits of many walkers in parallel (see :meth:`Sweeper.gaits`)."""
    with Sweeper(backend, workers, cache=cache, progress=progress, address=address) as sw:
        return sw.gaits(params, parents, continuation=continuation, desc=desc, **solver)
