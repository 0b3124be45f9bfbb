"""Parallel sweeps: the same records on every backend, resuming from the cache, continuation."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from bentknee_gym import WalkerParams, find_gait
from bentknee_gym.sweep import (PointCache, ProcessBackend, Sweeper, comb_parents, equal_steps,
                                gait_class, gait_point, gait_points, gait_tasks, line_parents,
                                point_key, run, run_points, sweep_gaits)

# Four walkers around the default, continued from alpha = 10 both ways.
ALPHAS = (8.0, 9.0, 10.0, 11.0)
PARAMS = [WalkerParams(alpha=a) for a in ALPHAS]
PARENTS = line_parents(len(ALPHAS), 2)


@pytest.fixture(scope="module")
def pool():
    """One process pool for the module's tests (starting one costs seconds)."""
    backend = ProcessBackend(2)
    yield backend
    backend.close()


@pytest.fixture(scope="module")
def process_records(pool):
    points, parents = gait_tasks(PARAMS, PARENTS)
    return run_points(pool, gait_point, points, parents, progress=False)


def test_forests():
    assert line_parents(4, 2) == [1, 2, None, 2]
    assert line_parents(3, 0) == [None, 0, 1]
    # 2 x 3 comb rooted at (1, 1): spine (0,1) <- (1,1); rows run from the spine.
    assert comb_parents((2, 3), (1, 1)) == [1, 4, 1, 4, None, 4]
    assert line_parents(7, [0, 4]) == [None, 0, 1, 4, None, 4, 5]
    with pytest.raises(ValueError):
        line_parents(3, 3)
    # The secant predictor applies one equal step beyond a parent continued from its parent.
    assert equal_steps(PARENTS, PARAMS) == [True, False, False, False]
    assert equal_steps([None, 0, 1], [WalkerParams(alpha=a) for a in (8.0, 9.0, 11.0)]) \
        == [False, False, False]


def test_process_sweep_continues_from_neighbours(process_records):
    recs = process_records
    assert [r["start"] for r in recs] == ["neighbour", "neighbour", "independent", "neighbour"]
    assert all(gait_class(r) == "stable" for r in recs)
    assert recs[0]["prev_state"] == recs[1]["state"] and recs[1]["prev_state"] == recs[2]["state"]
    assert recs[2]["prev_state"] is None
    # Continuation lands on the same gaits as independent solves.
    for p, r in zip(PARAMS, recs):
        g = find_gait(p)
        assert r["speed"] == pytest.approx(g.speed, rel=1e-8)
        assert r["floquet_max"] == pytest.approx(g.floquet_max, rel=1e-5)


def test_serial_backend_gives_identical_records(process_records):
    assert sweep_gaits(PARAMS, PARENTS, backend="serial", progress=False) == process_records


def test_ray_backend_gives_identical_records(process_records):
    ray = pytest.importorskip("ray")
    owned = not ray.is_initialized()
    if owned:
        ray.init(num_cpus=2, include_dashboard=False, logging_level="WARNING")
    try:
        recs = sweep_gaits(PARAMS, PARENTS, backend="ray", progress=False)
    finally:
        if owned:
            ray.shutdown()
    assert recs == process_records


def test_cache_serves_a_finished_sweep_without_a_pool(tmp_path, process_records):
    cache = tmp_path / "c.jsonl"
    with Sweeper("serial", cache=cache, progress=False) as sw:
        first = sw.gaits(PARAMS, PARENTS)
        assert sw.stats.computed == len(PARAMS)
    assert first == process_records
    with Sweeper("process", 2, cache=cache, progress=False) as sw:
        again = sw.gaits(PARAMS, PARENTS)
        assert (sw.stats.computed, sw.stats.cached) == (0, len(PARAMS))
        assert sw._backend is None  # served from the cache: no pool was started
    assert again == first


def test_cache_keys():
    a, b = gait_points([WalkerParams(), WalkerParams(k=7.0)])
    assert point_key(gait_point, a) != point_key(gait_point, b)
    assert point_key(gait_point, a) == point_key(gait_point, dict(a))
    c, = gait_points([WalkerParams()], continuation=False)
    assert point_key(gait_point, a) != point_key(gait_point, c)


def test_cache_survives_a_torn_last_line(tmp_path):
    path = tmp_path / "c.jsonl"
    c = PointCache(path)
    c.put("a", {"x": 1})
    c.close()
    with open(path, "a") as f:
        f.write('{"key": "b", "rec')  # killed mid-write
    c = PointCache(path)
    assert len(c) == 1 and c.get("a") == {"x": 1}
    c.put("c", {"x": 3})
    c.close()
    c = PointCache(path)
    assert c.get("c") == {"x": 3} and "b" not in c


# An interrupted sweep: a driver process killed mid-sweep, then run again ---------------------
DRIVER = textwrap.dedent("""
    import json, os, sys, time
    from bentknee_gym.sweep import line_parents, run

    def slow_task(point, parent):
        # Log every call, so the test can count them.
        with open(point["log"], "a") as f:
            f.write(f"{point['i']}\\n")
        time.sleep(point["sleep"])
        return {"i": point["i"], "depth": 0 if parent is None else parent["depth"] + 1}

    if __name__ == "__main__":
        log, cache, out = sys.argv[1:4]
        n = 12
        points = [{"i": i, "log": log, "sleep": 0.2} for i in range(n)]
        recs = run(slow_task, points, line_parents(n, 4), backend="process", workers=2,
                   cache=cache, progress=False)
        with open(out, "w") as f:
            json.dump(recs, f)
""")


def _calls(log: Path) -> list[int]:
    return [int(s) for s in log.read_text().split()] if log.exists() else []


def test_interrupted_sweep_resumes_without_recomputing(tmp_path):
    driver = tmp_path / "driver.py"
    driver.write_text(DRIVER)
    log, cache, out = tmp_path / "calls.log", tmp_path / "cache.jsonl", tmp_path / "out.json"
    args = [sys.executable, str(driver), str(log), str(cache), str(out)]
    # Its own session, so that the kill takes the driver and its pool's workers, nothing else.
    proc = subprocess.Popen(args, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if cache.exists() and len(cache.read_text().splitlines()) >= 4:
                break
            assert proc.poll() is None, "the driver ended before it could be interrupted"
            time.sleep(0.05)
        else:
            pytest.fail("the sweep made no progress")
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    assert not out.exists()
    finished = PointCache(cache)
    n_done = len(finished)
    assert 4 <= n_done < 12
    calls_before = len(_calls(log))

    subprocess.run(args, check=True, timeout=120)
    recs = json.loads(out.read_text())
    resumed_calls = _calls(log)[calls_before:]
    # Exactly the unfinished points ran again, each once.
    assert len(resumed_calls) == 12 - n_done
    assert len(set(resumed_calls)) == len(resumed_calls)
    assert sorted(resumed_calls + [r["i"] for r in finished._records.values()]) == list(range(12))
    # The chain's records are those of an uninterrupted sweep (depth along line_parents(12, 4)).
    assert [r["i"] for r in recs] == list(range(12))
    assert [r["depth"] for r in recs] == [abs(i - 4) for i in range(12)]


def test_task_error_keeps_finished_points(tmp_path, pool):
    cache = PointCache(tmp_path / "c.jsonl")
    points = gait_points(PARAMS[:2])
    points.append({"params": {}})  # no solver options: gait_point raises (KeyError)
    # The bad point runs last, after both good ones, as the end of their chain.
    with pytest.raises(KeyError):
        run_points(pool, gait_point, points, [None, 0, 1], cache=cache, progress=False)
    cache.close()
    assert len(PointCache(tmp_path / "c.jsonl")) == 2


def test_invalid_walker_is_a_point_without_gait():
    point = gait_points([WalkerParams()])[0]
    point["params"]["alpha"] = 45.0
    rec = gait_point(point, None)
    assert rec["valid"] is False and rec["found"] is False and "alpha" in rec["message"]
    assert gait_class(rec) == "none"


def test_bad_arguments():
    with pytest.raises(ValueError):
        Sweeper("threads")
    with pytest.raises(ValueError):
        sweep_gaits(PARAMS[:1], backend="serial", progress=False, methd="rk4")
    with pytest.raises(ValueError):
        run(lambda p, q: {}, [{}, {}], [1, 0], backend="serial", progress=False)


def test_the_cache_fingerprint_hashes_every_module_a_gait_depends_on():
    """A cached gait or walk is stale when any source it was computed with changes: the
    fingerprint's files must cover what the gait finder and the simulator import, transitively
    (metrics, solver and _jit were once left out)."""
    from test_layers import ROOT, import_graph

    from bentknee_gym.sweep.cache import _CODE_MODULES

    graph = import_graph(ROOT)
    seen, todo = set(), ["bentknee_gym.gait", "bentknee_gym.simulator"]
    while todo:
        m = todo.pop()
        if m in seen or m == "bentknee_gym":
            continue
        seen.add(m)
        todo.extend(t for t in graph[m] if t.startswith("bentknee_gym"))
    needed = {m.split(".", 1)[1] for m in seen}
    assert needed <= set(_CODE_MODULES), f"not hashed: {sorted(needed - set(_CODE_MODULES))}"
