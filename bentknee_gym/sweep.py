"""Parallel parameter sweeps with an on-disk cache and continuation from neighbouring points.

A sweep is a list of points, each a JSON-ready dict, and a task ``fn(point, parent) -> record``
(a JSON-ready dict), a top-level function so that worker processes can import it. ``parents``
makes the points a forest: a point runs once its parent has finished and receives the parent's
record. :func:`gait_point` uses that to start Newton's method from the neighbour's gait
(continuation), which is faster than a search from the default walker and stays on the same
branch of gaits. :func:`line_parents` and :func:`comb_parents` build such forests for lines and
grids.

The forest, not the order in which workers happen to finish, decides every point's start, so a
sweep gives bit-identical records on every backend ("serial", "process", "ray") and when it is
resumed from its cache.

    with Sweeper(backend="process", cache="figures/.cache/points.jsonl") as sw:
        records = sw.gaits([WalkerParams(alpha=a) for a in alphas], line_parents(n, root))
"""

from __future__ import annotations

import dataclasses
import hashlib
import heapq
import json
import multiprocessing
import os
import signal
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor
from concurrent.futures import wait as futures_wait
from pathlib import Path
from typing import Any, Callable, Optional, Sequence, Union

from ._extras import require
from .params import WalkerParams
from .solver import GAIT

BACKENDS = ("serial", "process", "ray")
SOLVER_DEFAULTS = {**GAIT.kwargs(), "period2": True}
"""find_gait's options of a sweep's gait points (solver.GAIT and the period-2 search)."""
WALK_SECONDS = 30.0
"""How long a walker must walk from the standard start, without a fall, to count as walkable
by forward simulation [s] (about 50 steps of the paper's gaits). Measured on the Fig. 6 grids
walked for 120 s (docs/walkability.md): every fall came within the first 30 s, so 30 s
separates the walkers that fall from those that keep walking."""

# The modules whose source decides a gait, and the task's own module: the cache is keyed on
# them so that a changed simulator never serves stale points.
_CODE_MODULES = ("params", "dynamics", "impacts", "integrate", "events", "simulator", "gait")
_fingerprints: dict[str, str] = {}


def _file_hash(*paths: Path) -> str:
    h = hashlib.sha1()
    for path in paths:
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def code_fingerprint(module: Optional[str] = None) -> str:
    """Hash of the simulator's source files and, if given, of a task's module."""
    if module not in _fingerprints:
        here = Path(__file__).parent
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


def _call(fn: Callable, point: dict, parent: Optional[dict]) -> tuple[dict, float]:
    # The time spent is reported beside the record, not in it: records must not depend on the
    # machine that computed them.
    t0 = time.perf_counter()
    rec = _normalise(fn(point, parent))
    return rec, time.perf_counter() - t0


# Backends ----------------------------------------------------------------------------------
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
        self._reaper = _start_reaper() if self._owned and not address else None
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
        if self._reaper is not None:
            self._reaper.terminate()
            self._reaper.wait()
            self._reaper = None


def _start_reaper():
    """A watchdog process (bentknee_gym/_reaper.py) that kills this process's descendants if it
    dies without closing the backend; None where there is no /proc."""
    import subprocess

    if not os.path.isdir("/proc"):  # pragma: no cover (not Linux)
        return None
    # Its own session: a signal to our process group does not reach it, so it can clean up.
    return subprocess.Popen([sys.executable, str(Path(__file__).with_name("_reaper.py")),
                             str(os.getpid())], stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def open_backend(backend: str = "process", workers: Optional[int] = None,
                 address: Optional[str] = None):
    if backend == "serial" or (backend == "process" and workers == 1):
        return SerialBackend()
    if backend == "process":
        return ProcessBackend(workers)
    if backend == "ray":
        return RayBackend(workers, address)
    raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")


# Scheduling --------------------------------------------------------------------------------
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


# The gait task -----------------------------------------------------------------------------
P2_MAX = 2.5
"""Search a period-2 gait only when the period-1 gait's flip multiplier is at most this large in
modulus: the search costs 1-5 s, and over the ~800 flip-unstable gaits of make_all's grids every
stable period-2 gait sat next to a period-1 gait with |lambda| <= 1.67 (the 2-cycle born at
lambda = -1 loses its own stability soon after; unstable ones were found up to 2.5). None:
always search, as find_gait does."""
FALLBACKS = ("boundary", "always")


def params_dict(params: WalkerParams) -> dict:
    return {f.name: getattr(params, f.name) for f in dataclasses.fields(WalkerParams)}


def gait_points(params: Sequence[WalkerParams], *, continuation: bool = True,
                p2_max: Optional[float] = P2_MAX, fallback: str = "boundary",
                predict: Optional[Sequence[bool]] = None, **solver) -> list[dict]:
    """The points of :func:`gait_point` for these walkers. solver: find_gait's method, dt, tol,
    period2; p2_max: see :data:`P2_MAX`; fallback and predict: see :func:`gait_point`."""
    unknown = set(solver) - set(SOLVER_DEFAULTS)
    if unknown:
        raise ValueError(f"unknown solver options {sorted(unknown)}; "
                         f"valid: {sorted(SOLVER_DEFAULTS)}")
    if fallback not in FALLBACKS:
        raise ValueError(f"fallback must be one of {FALLBACKS}, got {fallback!r}")
    opts = {**SOLVER_DEFAULTS, **solver}
    predict = [False] * len(params) if predict is None else list(predict)
    return [{"params": params_dict(p), "solver": opts, "continuation": bool(continuation),
             "p2_max": None if p2_max is None else float(p2_max), "fallback": fallback,
             "predict": bool(predict[i])}
            for i, p in enumerate(params)]


def gait_tasks(params: Sequence[WalkerParams], parents: Optional[Sequence[Optional[int]]] = None,
               *, continuation: bool = True, **options) -> tuple[list[dict], Optional[list]]:
    """The points and the forest that :meth:`Sweeper.gaits` runs (continuation=False drops the
    forest: every point on its own)."""
    use = list(parents) if (continuation and parents is not None) else None
    predict = equal_steps(use, params) if use is not None else None
    return gait_points(params, continuation=continuation, predict=predict, **options), use


def equal_steps(parents: Sequence[Optional[int]], params: Sequence[WalkerParams]) -> list[bool]:
    """For each point, whether it lies one equal step beyond its parent on the straight line
    from its grandparent: there a secant predictor extrapolates the grandparent's and parent's
    gaits to a better first guess."""
    dicts = [params_dict(p) for p in params]
    out = []
    for i, p in enumerate(parents):
        q = parents[p] if p is not None else None
        ok = q is not None
        if ok:
            a, b, c = dicts[q], dicts[p], dicts[i]
            for name, v in c.items():
                if isinstance(v, (bool, str)):
                    ok = ok and a[name] == b[name] == v
                else:
                    ok = ok and abs((v - b[name]) - (b[name] - a[name])) \
                        <= 1e-9 * max(1.0, abs(v))
        out.append(ok)
    return out


def gait_point(point: dict, parent: Optional[dict]) -> dict:
    """find_gait at point["params"], started from the parent's gait when there is one.

    Without a seed the point gets find_gait's own search (from the default walker, with its
    continuation). With one, Newton starts from it, and first, when point["predict"] is set and
    the parent was itself continued from its parent, from the secant prediction
    2 x_parent - x_grandparent (one Newton iteration fewer). If neither converges the search
    runs too when point["fallback"] is "always", or (the default, "boundary") only when the
    parent itself found a gait: a chain that has just left the walkable region checks that no
    other gait is there, but does not pay the 2-4 s of a failing search at every point beyond.
    ``seed_state`` of the record is the gait it found or, failing that, the seed it was given,
    so a chain keeps its last gait as the guess across a gap; ``prev_state`` is the parent's
    gait it was continued from.
    """
    from .gait import find_gait
    solver = dict(point["solver"])
    want_p2 = bool(solver.pop("period2", True))
    p2_max = point.get("p2_max", P2_MAX)
    seed = parent.get("seed_state") if (parent and point.get("continuation", True)) else None
    try:
        prm = WalkerParams(**point["params"])
    except ValueError as e:  # a grid corner outside the valid parameters: no walker there
        return {**_no_gait(str(e)), "valid": False, "start": "invalid", "seed_state": seed,
                "prev_state": None}
    g = None
    start = "independent"
    if seed is not None:
        guesses = [seed]
        if point.get("predict") and parent.get("found") and parent.get("prev_state"):
            guesses.insert(0, [2.0 * x - y for x, y in zip(parent["state"], parent["prev_state"])])
        for guess in guesses:
            g = find_gait(prm, guess=guess, period2=False, **solver)
            if g.found:
                break
        start = "neighbour"
        if not g.found:
            g = None
            search = point.get("fallback") == "always" or bool(parent.get("found"))
            start = "independent after neighbour" if search else "neighbour failed"
    if g is None and start != "neighbour failed":
        g = find_gait(prm, period2=False, **solver)
    if g is not None and want_p2 and g.found and g.flip_unstable \
            and (p2_max is None or g.floquet_max <= p2_max):
        # From its own fixed point Newton converges at once; only the 2-cycle search is paid.
        g2 = find_gait(prm, guess=g.state, period2=True, **solver)
        if g2.found:
            g = g2
    rec = gait_record(g) if g is not None else _no_gait("Newton's method did not converge "
                                                         "from the neighbour's gait")
    rec["start"] = start
    rec["seed_state"] = rec.get("state") if rec["found"] else seed
    rec["prev_state"] = parent.get("state") if (start == "neighbour" and parent.get("found")) \
        else None
    return rec


_METRICS = ("step_length", "period", "speed", "input_power", "mechanical_power",
            "specific_cost", "min_clearance", "t_lock")


def gait_record(g) -> dict:
    """A flat, JSON-ready summary of a Gait (period-2 values prefixed p2_)."""
    d = g.as_dict()
    rec = {"valid": True, "found": d["found"], "stable": d["stable"],
           "flip_unstable": d["flip_unstable"], "period_doubled": d["period_doubled"],
           "floquet_max": d["floquet_max"]}
    for k in _METRICS:
        rec[k] = d.get(k)
    rec.update(state=d["state"], floquet=d["floquet"], iterations=d["iterations"],
               continued=d["continued"], message=d["message"])
    p2 = d.get("period2")
    rec["p2_found"] = p2 is not None
    if p2 is not None:
        rec.update(p2_stable=p2["stable"], p2_floquet_max=p2["floquet_max"],
                   p2_speed=p2["speed"], p2_input_power=p2["input_power"],
                   p2_specific_cost=p2["specific_cost"], p2_min_clearance=p2["min_clearance"],
                   p2_step_length=p2["step_length"], p2_period=p2["period"],
                   p2_step_length_a=p2["step_lengths"][0], p2_step_length_b=p2["step_lengths"][1],
                   p2_period_a=p2["periods"][0], p2_period_b=p2["periods"][1],
                   p2_state=p2["states"][0])
    return rec


def _no_gait(message: str) -> dict:
    rec = {"valid": True, "found": False, "stable": False, "flip_unstable": False,
           "period_doubled": False, "floquet_max": None}
    rec.update({k: None for k in _METRICS})
    rec.update(state=None, floquet=[], iterations=0, continued=False, message=message,
               p2_found=False)
    return rec


GAIT_CLASSES = ("stable", "period2", "unstable", "none")


def gait_class(rec: dict) -> str:
    """'stable' (period-1), 'period2' (period-1 flip-unstable, period-2 stable), 'unstable'
    (a gait exists but no stable one was found) or 'none'."""
    if not rec.get("found"):
        return "none"
    if rec.get("stable"):
        return "stable"
    if rec.get("p2_found") and rec.get("p2_stable"):
        return "period2"
    return "unstable"


# The walk task: walkability as forward simulation --------------------------------------
WALK_TAIL = 0.25
"""The metrics of a walk are the means over this last share of its steps (after the transient
from the start)."""


def walk_points(params: Sequence[WalkerParams], seconds: float = WALK_SECONDS, *,
                start: Optional[tuple[WalkerParams, Sequence[float]]] = None,
                method: str = GAIT.method, dt: float = GAIT.dt) -> list[dict]:
    """The points of :func:`walk_point` for these walkers. start: (reference walker, its
    post-impact state) that every walker starts from, re-posed (:func:`reposed_start`);
    None: gait.initial_guess, the Table-1 walker's gait at alpha = 10 deg, k = 8."""
    if not (isinstance(seconds, (int, float)) and not isinstance(seconds, bool)
            and 0.0 < seconds < float("inf")):
        raise ValueError(f"seconds must be a finite number > 0, got {seconds!r}")
    ref = None if start is None else {"params": params_dict(start[0]),
                                      "state": [float(v) for v in start[1]]}
    return [{"params": params_dict(p), "seconds": float(seconds), "start": ref,
             "method": method, "dt": float(dt)} for p in params]


def reposed_start(params: WalkerParams, ref_params: WalkerParams,
                  ref_state: Sequence[float]):
    """The reference walker's post-impact state for this walker: the same support-leg angle and
    rates scaled by sqrt(g / leg length), the swing foot put on the ground behind (as
    gait.initial_guess does with the Table-1 gait); the reference state itself if this walker
    has no such posture."""
    import numpy as np
    from .gait import double_support_state
    scale = ((params.gravity / params.leg_length)
             / (ref_params.gravity / ref_params.leg_length)) ** 0.5
    rates = np.asarray(ref_state[3:], float) * scale
    try:
        return double_support_state(params, float(ref_state[0]), rates)
    except ValueError:
        return np.asarray(ref_state, float)


def walk_point(point: dict, parent: Optional[dict] = None) -> dict:
    """Walk from the standard start (point["start"], see :func:`walk_points`) for
    point["seconds"] of simulated time. ``walks``: no fall in that time; then
    the means over the last WALK_TAIL of the steps (speed = distance / time) and
    ``step_length_spread``, max - min step length over them (0 for a settled period-1 gait,
    > 0 for a period-2 or irregular one). Otherwise the fall's name and when it came."""
    from .gait import initial_guess
    from .simulator import Walker
    try:
        prm = WalkerParams(**point["params"])
    except ValueError as e:
        return {"valid": False, "walks": False, "fall": None, "t_walked": 0.0, "steps": 0,
                "message": str(e)}
    ref = point.get("start")
    s0 = initial_guess(prm) if ref is None else \
        reposed_start(prm, WalkerParams(**ref["params"]), ref["state"])
    w = Walker(prm, s0, method=point.get("method", GAIT.method), dt=point.get("dt", GAIT.dt))
    seconds = float(point["seconds"])
    steps = []
    while w.time < seconds:
        r = w.step()
        if r.fall is not None:
            return {"valid": True, "walks": False, "fall": r.fall, "t_walked": w.time,
                    "steps": len(steps)}
        steps.append(r)
    tail = steps[-max(1, int(round(WALK_TAIL * len(steps)))):]
    T = sum(r.period for r in tail)
    dist = sum(r.step_length for r in tail)
    speed = dist / T
    power = sum(r.input_power * r.period for r in tail) / T
    lengths = [r.step_length for r in tail]
    return {"valid": True, "walks": True, "fall": None, "t_walked": w.time, "steps": len(steps),
            "speed": speed, "step_length": dist / len(tail), "period": T / len(tail),
            "input_power": power,
            "specific_cost": power / (prm.total_mass * prm.gravity * speed),
            "step_length_spread": max(lengths) - min(lengths)}


# Forests of continuation -------------------------------------------------------------------
def nearest(values: Sequence[float], target: float) -> int:
    return min(range(len(values)), key=lambda i: abs(values[i] - target))


def line_parents(n: int, root: Union[int, Sequence[int]]) -> list[Optional[int]]:
    """Chains running outwards along a line of n points from ``root``, or from each of several
    roots (each point continues from the side of its nearest root): more roots, more chains to
    run in parallel, at the price of one search without a guess per root."""
    roots = sorted({root} if isinstance(root, int) else set(root))
    if not roots or any(not 0 <= r < n for r in roots):
        raise ValueError(f"roots {root} outside 0..{n - 1}")
    parents: list[Optional[int]] = []
    for i in range(n):
        r = min(roots, key=lambda r: (abs(i - r), r))
        parents.append(None if i == r else (i - 1 if i > r else i + 1))
    return parents


def comb_parents(shape: tuple[int, int], root: tuple[int, int]) -> list[Optional[int]]:
    """A comb over a 2-D grid flattened in C order (index i * shape[1] + j): a spine along axis 0
    through ``root``, and from each spine point chains running both ways along axis 1."""
    n0, n1 = shape
    r0, r1 = root
    if not (0 <= r0 < n0 and 0 <= r1 < n1):
        raise ValueError(f"root {root} outside the grid {shape}")
    spine = line_parents(n0, r0)
    row = line_parents(n1, r1)
    parents: list[Optional[int]] = []
    for i in range(n0):
        for j in range(n1):
            if j == r1:
                parents.append(None if spine[i] is None else spine[i] * n1 + r1)
            else:
                parents.append(i * n1 + row[j])
    return parents
