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

The package, one job a module: :mod:`.cache` (the cache of finished points and their keys),
:mod:`.backends` (serial, a process pool, Ray), :mod:`.runner` (the scheduler and
:class:`Sweeper`), :mod:`.tasks` (the gait and walk tasks) and :mod:`.forests` (who continues
from whom). Every public name is importable from ``bentknee_gym.sweep`` itself.
"""

from __future__ import annotations

from .backends import (BACKENDS, PARENT_POLL_S, ProcessBackend, RayBackend, SerialBackend,
                       default_workers, open_backend)
from .cache import PointCache, code_fingerprint, point_key, task_name
from .forests import comb_parents, line_parents, nearest
from .runner import Sweeper, SweepStats, run, run_points, sweep_gaits
from .tasks import (FALLBACKS, GAIT_CLASSES, P2_MAX, SOLVER_DEFAULTS, WALK_SECONDS, WALK_TAIL,
                    equal_steps, gait_class, gait_point, gait_points, gait_record, gait_tasks,
                    params_dict, reposed_start, walk_point, walk_points)

__all__ = ["BACKENDS", "PARENT_POLL_S", "ProcessBackend", "RayBackend", "SerialBackend",
           "default_workers", "open_backend", "PointCache", "code_fingerprint", "point_key",
           "task_name", "comb_parents", "line_parents", "nearest", "Sweeper", "SweepStats", "run",
           "run_points", "sweep_gaits", "FALLBACKS", "GAIT_CLASSES", "P2_MAX", "SOLVER_DEFAULTS",
           "WALK_SECONDS", "WALK_TAIL", "equal_steps", "gait_class", "gait_point", "gait_points",
           "gait_record", "gait_tasks", "params_dict", "reposed_start", "walk_point",
           "walk_points"]
