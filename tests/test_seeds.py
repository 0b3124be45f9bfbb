"""train.py --seeds: the summary from the runs' own evaluation files, both backends, resume.

The backend test trains two tiny seeds twice (local processes, then a local Ray): some 40-90 s
on 2 cores, most of it process start-up and Ray's own; it is the only way to show that both
backends run the same runs, so it stays.
"""

from __future__ import annotations

import itertools
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]

pytest.importorskip("scipy")


def plant(run_dir: Path, evals: list[tuple[int, float, float]], status="finished"):
    """An evaluations.jsonl of (timesteps, mean_return, speed) and a state.json."""
    run_dir.mkdir(parents=True)
    with open(run_dir / "evaluations.jsonl", "w") as f:
        for i, (t, ret, v) in enumerate(evals):
            f.write(json.dumps({"timesteps": t, "mean_return": ret, "speed": v,
                                "success_rate": 1.0, "cost_of_transport": 0.2,
                                "wall_time": 10.0 * (i + 1)}) + "\n")
    (run_dir / "state.json").write_text(json.dumps({"status": status,
                                                    "timesteps": evals[-1][0]}))


def exact_percentile_interval(x, stat, q=(2.5, 97.5)):
    """The bootstrap distribution enumerated exactly (every resample with its multiplicity)."""
    vals = [stat(np.array(c)) for c in itertools.product(x, repeat=len(x))]
    return np.percentile(vals, q)


def test_summary_iqm_and_interval_from_planted_evaluations(tmp_path):
    from agents.learning import seeds

    # The best evaluation (highest return) is not the last one and not the fastest one:
    # the summary must take the speed of the model train.py keeps as best.
    best = {0: 1.0, 1: 1.1, 2: 1.2, 3: 1.3, 4: 5.0}
    dirs = {}
    for s, v in best.items():
        d = tmp_path / f"x__s{s}"
        plant(d, [(1000, 5.0, 9.0), (2000, 20.0, v), (3000, 10.0, 0.1)])
        dirs[s] = d
    out = seeds.summarise(dirs)
    assert [r["best_speed"] for r in out["seeds"]] == list(best.values())
    assert [r["last_speed"] for r in out["seeds"]] == [0.1] * 5
    assert out["iqm_speed"] == pytest.approx(1.2)  # the mean of 1.1, 1.2, 1.3 (not 1.92)
    assert out["worst_speed"] == 1.0
    lo, hi = out["iqm_speed_ci"]
    elo, ehi = exact_percentile_interval(list(best.values()), seeds.iqm)
    assert lo == pytest.approx(elo, abs=0.02) and hi == pytest.approx(ehi, abs=0.05)
    assert lo < 1.2 < hi
    s = seeds.write_summary(tmp_path, dirs)
    assert json.loads((tmp_path / "summary.json").read_text())["iqm_speed"] == s["iqm_speed"]
    assert "1.200 m/s" in (tmp_path / "summary.md").read_text()


def test_summary_takes_the_evaluation_with_the_best_score_not_the_best_mean(tmp_path):
    """With --select worst an evaluation's "score" (its worst condition) is what keeps the
    model: the summary follows it, and evaluations without one fall back to the mean return."""
    from agents.learning import seeds

    plant(tmp_path / "a", [(1000, 9.0, 1.3), (2000, 7.0, 1.2)])
    lines = (tmp_path / "a" / "evaluations.jsonl").read_text().splitlines()
    rows = [json.loads(x) for x in lines]
    rows[0]["score"], rows[1]["score"] = 2.0, 6.0  # fast, but falls in one condition
    (tmp_path / "a" / "evaluations.jsonl").write_text(
        "".join(json.dumps(r) + "\n" for r in rows))
    plant(tmp_path / "b", [(1000, 9.0, 1.3), (2000, 7.0, 1.2)])
    out = seeds.summarise({0: tmp_path / "a", 1: tmp_path / "b"})
    assert [r["best_timesteps"] for r in out["seeds"]] == [2000, 1000]


def test_summary_of_a_seed_without_evaluations_is_listed_not_averaged(tmp_path):
    from agents.learning import seeds

    plant(tmp_path / "a", [(10, 1.0, 0.7)])
    (tmp_path / "b").mkdir()
    out = seeds.summarise({0: tmp_path / "a", 1: tmp_path / "b"})
    assert out["n_seeds"] == 2 and out["n_evaluated"] == 1
    assert out["iqm_speed"] == 0.7 and out["seeds"][1]["status"] == "missing"


TINY = ["--hyperparams-file", "hyperparams/ppo_prior.yml", "--timesteps", "256", "--n-envs", "2", "--eval-freq", "128", "--eval-episodes", "1",
        "--checkpoint-freq", "0", "--no-benchmark", "--hyperparams",
        json.dumps({"n_steps": 64, "batch_size": 64, "n_epochs": 1})]


def train(args, timeout=400):
    p = subprocess.run([sys.executable, str(ROOT / "train.py"), *args], cwd=ROOT,
                       capture_output=True, text=True, timeout=timeout)
    assert p.returncode == 0, f"exit {p.returncode}\n{p.stdout[-2000:]}\n{p.stderr[-3000:]}"
    return p


@pytest.mark.slow
def test_two_seeds_local_and_ray_agree_and_resume_only_the_unfinished(tmp_path):
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("ray")
    local, ray_dir = tmp_path / "local", tmp_path / "ray"
    train(["--seeds", "3", "5", "--parallel", "2", "--run-dir", str(local), *TINY])
    train(["--seeds", "3", "5", "--backend", "ray", "--parallel", "2", "--run-dir",
           str(ray_dir), *TINY])
    a = json.loads((local / "summary.json").read_text())
    b = json.loads((ray_dir / "summary.json").read_text())
    for key in ("seed", "status", "timesteps", "best_timesteps", "best_speed", "best_return"):
        assert [r[key] for r in a["seeds"]] == [r[key] for r in b["seeds"]], key
    assert a["iqm_speed"] == b["iqm_speed"] and a["iqm_speed_ci"] == b["iqm_speed_ci"]
    # each seed is an ordinary run folder, named after the seeds folder
    for s in (3, 5):
        cfg = json.loads((local / f"local__s{s}" / "config.json").read_text())
        assert cfg["seed"] == s and cfg["timesteps"] == 256
    # the seeds differ (else the test could not tell one run from the other)
    assert a["seeds"][0]["best_return"] != a["seeds"][1]["best_return"]

    # A seed that did not finish is resumed alone; the finished one is left untouched.
    st = local / "local__s5" / "state.json"
    st.write_text(json.dumps({**json.loads(st.read_text()), "status": "interrupted"}))
    log3 = (local / "local__s3.log").read_text()
    p = train(["--resume", str(local)])
    assert "1 of 2 seeds to train" in p.stdout
    assert (local / "local__s3.log").read_text() == log3
    assert "--resume" in json.loads((local / "local__s5" / "config.json").read_text())[
        "resumed"][0]["command"]
    assert json.loads(st.read_text())["status"] == "finished"


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["local", "ray"])
def test_seeds_end_with_their_parent_and_resume(tmp_path, backend):
    """kill -9 of `train.py --seeds 0 1 --parallel 2`: within a few seconds no process it
    started is left (the seeds stop themselves; on Ray the watchdog ends the rest), and
    `--resume` of the seeds folder finishes every seed (their locks released, their
    checkpoints intact)."""
    import os
    import signal
    import time

    pytest.importorskip("stable_baselines3")
    if backend == "ray":
        pytest.importorskip("ray")
    from bentknee_gym._reaper import descendants

    d = tmp_path / "seeds"
    long = [a if a != "256" else "100000000" for a in TINY]
    long[long.index("--checkpoint-freq") + 1] = "128"
    parent = subprocess.Popen([sys.executable, str(ROOT / "train.py"), "--seeds", "0", "1",
                               "--parallel", "2", "--backend", backend, "--run-dir", str(d),
                               *long], cwd=ROOT, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    started = {}
    try:
        deadline = time.time() + 240
        ckpts = [d / f"seeds__s{s}" / "checkpoints" / "model_128_steps.zip" for s in (0, 1)]
        while not all(c.is_file() for c in ckpts):
            assert parent.poll() is None and time.time() < deadline, "seeds did not start"
            started.update(descendants(parent.pid))
            time.sleep(0.5)
        started.update(descendants(parent.pid))
    finally:
        parent.send_signal(signal.SIGKILL)
        parent.wait()

    def alive(pid, start):
        from bentknee_gym._reaper import _stat

        st = _stat(pid)
        return st is not None and st[1] == start

    deadline = time.time() + 30
    while any(alive(p, s) for p, s in started.items()) and time.time() < deadline:
        time.sleep(0.5)
    left = [p for p, s in started.items() if alive(p, s)]
    for p in left:
        os.kill(p, signal.SIGKILL)
    assert not left, f"{len(left)} of {len(started)} processes outlived their parent"
    assert len(started) >= 2
    p = train(["--resume", str(d), "--timesteps", "256"])
    assert "2 of 2 seeds to train" in p.stdout
    for s in (0, 1):
        state = json.loads((d / f"seeds__s{s}" / "state.json").read_text())
        assert state["status"] == "finished", state


@pytest.mark.parametrize("args, says", [
    (["--seeds", "1", "1"], "--seeds must be distinct"),
    (["--seeds", "0", "--parallel", "0"], "--parallel must be an integer in [1, 256]"),
    (["--seeds", "0", "--backend", "slurm"], "--backend must be local or ray"),
    (["--seeds", "0", "--address", "h:1"], "--address is for --backend ray"),
])
def test_bad_seed_options_are_one_line_exit_2(tmp_path, monkeypatch, capsys, args, says):
    pytest.importorskip("stable_baselines3")
    import train

    monkeypatch.chdir(tmp_path)
    assert train.main([*args, "--run-dir", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and says in err[0], err
    assert not (tmp_path / "x").exists()


def test_the_main_recipes_committed_seeds_summary_is_their_own_evaluations():
    """agents/results/main_seeds/summary.json (train.py --seeds' summary of the main command's
    five seeds) holds, per seed, the best evaluation its exported policy's JSON records (from
    the run's own evaluations), and its interquartile mean is theirs; the benchmark of the
    seeds, which the end-of-run report reads, has exactly those five learned rows."""
    from agents import benchmark as bm
    from agents.evaluation.statistics import iqm

    results = ROOT / "agents" / "results" / "main_seeds"
    summary = json.loads((results / "summary.json").read_text())
    best = []
    for row in summary["seeds"]:
        meta = json.loads((ROOT / "agents" / "policies" / "main_seeds" /
                           f"ppo_walker_v0_main_s{row['seed']}.json").read_text())
        assert meta["seed"] == row["seed"] and meta["run"] == row["run_dir"]
        assert meta["best_evaluation"]["timesteps"] == row["best_timesteps"]
        assert meta["best_evaluation"]["speed"] == row["best_speed"]
        best.append(meta["best_evaluation"]["speed"])
    assert len(best) == 5 and summary["iqm_speed"] == pytest.approx(iqm(best), abs=1e-12)
    assert summary["worst_speed"] == min(best)
    spread = bm.recipe_spread(results / "benchmark.json")
    assert spread["seeds"] == 5
    fixed = json.loads((results / "benchmark.json").read_text())["results"][
        "best fixed, on its own gait"]["nominal"]["speed_mean"]
    assert fixed < spread["nominal"]["speed"][0]  # every seed faster than the best fixed
