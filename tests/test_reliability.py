"""Hostile inputs and broken files (issue 12): loaders that refuse to guess, policies loaded
without unpickling, one-line errors from every entry point, bounded memory, no orphans.

Every test here can fail: each one checks a behaviour that the code before issue 12 lacked
(a traceback, a silent guess, a leak), and most were seen failing before the fix.
"""

from __future__ import annotations

import json
import math
import os
import pickle
import shutil
import signal
import subprocess
import sys
import textwrap
import time
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import bentknee_gym  # noqa: F401  (registers the environments)
from bentknee_gym import policies
from bentknee_gym.params import WalkerParams
from bentknee_gym.runio import (RunLock, RunLockedError, atomic_write, checkpoint_problem,
                                newest_intact_checkpoint)

ROOT = Path(__file__).resolve().parents[1]
POLICIES = ROOT / "agents" / "policies"
COMMITTED = sorted(POLICIES.glob("**/*.zip"))
V0, CONT = "BentKneeWalker-v0", "BentKneeWalkerContinuous-v0"
ENV = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}

sb3 = pytest.importorskip("stable_baselines3")


def observations(env_id: str = V0, n: int = 300) -> np.ndarray:
    """Plausible observations: the space's samples shrunk towards the middle (the raw bounds
    are +-50 rad/s, far outside what the walker does)."""
    env = gym.make(env_id)
    env.observation_space.seed(0)
    lo, hi = env.observation_space.low, env.observation_space.high
    mid = (lo + hi) / 2
    return np.array([mid + 0.1 * (env.observation_space.sample() - mid) for _ in range(n)],
                    dtype=np.float32)


# ------------------------------------------------------------------------------------------
# A real, tiny train.py run
# ------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    """256 env steps of train.py (2 envs, an evaluation and a checkpoint every 128 steps)."""
    d = tmp_path_factory.mktemp("reliability") / "run"
    p = subprocess.run(
        [sys.executable, str(ROOT / "train.py"), "--hyperparams-file", "hyperparams/ppo_prior.yml", "--timesteps", "256",
         "--n-envs", "2",
         "--eval-freq", "128", "--eval-episodes", "1", "--checkpoint-freq", "128",
         "--progress-bar", "false", "--no-benchmark", "--run-dir", str(d), "--hyperparams",
         json.dumps({"n_steps": 64, "batch_size": 64, "n_epochs": 1})],
        cwd=ROOT, env=ENV, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-3000:]
    return d


@pytest.mark.slow
def test_every_model_name_of_a_run_finds_its_statistics(run_dir):
    cases = {run_dir / "best_model.zip": "best_vecnormalize.npz",
             run_dir / "last_model.zip": "last_vecnormalize.npz",
             run_dir: "best_vecnormalize.npz"}
    for ck in sorted((run_dir / "checkpoints").glob("model_*_steps.zip")):
        cases[ck] = ck.name.replace("model_", "model_vecnormalize_", 1)[:-4] + ".npz"
    assert len(cases) == 5
    for model, stats in cases.items():
        lp = policies.load(model, env_id=V0)
        assert lp.stats_path is not None and lp.stats_path.name == stats, model
        assert lp.meta_path == run_dir / "config.json"
        assert lp.stats.mean.shape == (7,)


@pytest.mark.slow
def test_a_run_without_npz_needs_trusted(run_dir, tmp_path):
    """A run folder from before train.py wrote .npz files: its .pkl is refused with the two
    ways on; trusted=True unpickles it, to the statistics the .npz holds."""
    old = tmp_path / "old"
    old.mkdir()
    for f in ("best_model.zip", "config.json", "best_vecnormalize.pkl"):
        shutil.copy(run_dir / f, old / f)
    with pytest.raises(policies.PolicyFileError) as e:
        policies.load(old / "best_model.zip", env_id=V0)
    msg = str(e.value)
    assert "\n" not in msg and str(old / "best_vecnormalize.pkl") in msg
    assert "agents.learning.export" in msg and "trusted=True" in msg and "--trusted" in msg
    lp = policies.load(old / "best_model.zip", env_id=V0, trusted=True)
    npz = policies.load_obs_stats(run_dir / "best_vecnormalize.npz")
    assert lp.stats_path.suffix == ".pkl"
    assert np.array_equal(lp.stats.mean, npz.mean) and np.array_equal(lp.stats.var, npz.var)


@pytest.mark.slow
def test_video_of_a_run_uses_its_statistics(run_dir, tmp_path, monkeypatch):
    """`bentknee video --policy RUN/best_model.zip` normalises as training did."""
    from bentknee_gym import cli

    seen = []
    real = policies.load

    def spy(*a, **k):
        lp = real(*a, **k)
        seen.append(lp.stats_path)
        return lp

    monkeypatch.setattr(policies, "load", spy)
    out = tmp_path / "run.gif"
    assert cli.main(["video", "--out", str(out), "--policy", str(run_dir / "best_model.zip"),
                     "--seconds", "0.5"]) == 0
    assert seen == [run_dir / "best_vecnormalize.npz"] and out.stat().st_size > 1000


@pytest.mark.slow
def test_missing_statistics_is_an_error_naming_the_file(run_dir, tmp_path):
    """The benchmark once evaluated such a model raw (0.045 m/s instead of 0.60, no word)."""
    bare = tmp_path / "bare"
    bare.mkdir()
    for f in ("best_model.zip", "config.json"):
        shutil.copy(run_dir / f, bare / f)
    with pytest.raises(policies.PolicyFileError, match="best_vecnormalize"):
        policies.load(bare / "best_model.zip", env_id=V0)
    # The same model recorded as trained without normalisation loads raw.
    cfg = json.loads((bare / "config.json").read_text())
    cfg["normalize"] = False  # what train.py records
    (bare / "config.json").write_text(json.dumps(cfg))
    assert policies.load(bare / "best_model.zip", env_id=V0).stats is None


@pytest.mark.slow
def test_export_writes_plain_statistics_with_identical_actions(run_dir, tmp_path):
    """agents.learning.export converts the run's pickle to an .npz; the policy acts exactly as the
    pickle path (SB3's own load and VecNormalize) does."""
    from stable_baselines3 import PPO

    from agents.learning.export import main as export_main

    assert export_main([str(run_dir), "tiny", "--dest", str(tmp_path)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "tiny.json", "tiny.zip", "tiny_vecnormalize.npz"]
    with np.load(tmp_path / "tiny_vecnormalize.npz", allow_pickle=False) as z:
        assert sorted(z.files) == sorted(policies.STATS_KEYS)
    obs = observations()
    with open(run_dir / "best_vecnormalize.pkl", "rb") as f:
        vn = pickle.load(f)
    ref, _ = PPO.load(run_dir / "best_model.zip", device="cpu").predict(
        vn.normalize_obs(obs), deterministic=True)
    got, _ = policies.load(tmp_path / "tiny.zip").predict(obs)
    assert np.array_equal(ref, got)


# ------------------------------------------------------------------------------------------
# Committed policies: no pickle runs
# ------------------------------------------------------------------------------------------
def test_committed_policies_have_no_pickles():
    assert COMMITTED
    assert not list(POLICIES.glob("**/*.pkl"))
    for z in COMMITTED:
        assert z.with_name(z.stem + "_vecnormalize.npz").is_file(), z


def test_committed_policies_load_without_unpickling(monkeypatch):
    """pickle and cloudpickle made to raise: the loader still loads every committed policy,
    and its actions equal those of SB3's own (unpickling) load with the same statistics."""
    import cloudpickle
    from stable_baselines3 import PPO, SAC, TD3

    algos = {"ppo": PPO, "sac": SAC, "td3": TD3}
    metas = {z: json.loads(z.with_suffix(".json").read_text()) for z in COMMITTED}
    # each in its own env (the continuous policy's observations have 9 entries)
    obs_of = {z: observations(m.get("env_id", V0)) for z, m in metas.items()}
    trusted = {z: algos[metas[z]["algo"]].load(z, device="cpu") for z in COMMITTED}

    def boom(*a, **k):
        raise AssertionError("unpickling while loading a committed policy")

    for mod, name in ((pickle, "loads"), (pickle, "load"), (cloudpickle, "loads"),
                      (cloudpickle, "load")):
        monkeypatch.setattr(mod, name, boom)
    with pytest.raises(AssertionError, match="unpickling"):  # the trap works
        PPO.load(COMMITTED[0], device="cpu")
    for z in COMMITTED:
        lp = policies.load(z)
        assert lp.stats_path.suffix == ".npz"
        obs = obs_of[z]
        ref, _ = trusted[z].predict(lp.stats.normalize_obs(obs), deterministic=True)
        got, _ = lp.predict(obs)
        assert np.array_equal(ref, got), z


# ------------------------------------------------------------------------------------------
# One-line errors from every entry point
# ------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def bad_files(tmp_path_factory) -> dict:
    """Copies of the committed policy, each damaged in one way."""
    d = tmp_path_factory.mktemp("bad")
    src = POLICIES / "ppo_walker_v0"
    out = {}
    for case in ("ok", "corrupt_npz", "corrupt_json", "list_json", "no_stats", "truncated_zip",
                 "other_env"):
        c = d / case
        c.mkdir()
        for suffix in (".zip", ".json", "_vecnormalize.npz"):
            shutil.copy(f"{src}{suffix}", c / f"p{suffix}")
        out[case] = c / "p.zip"
    (d / "corrupt_npz" / "p_vecnormalize.npz").write_bytes(b"PK\x03\x04 not really")
    (d / "corrupt_json" / "p.json").write_text('{"algo": "ppo", ')
    (d / "list_json" / "p.json").write_text("[1, 2]")
    (d / "no_stats" / "p_vecnormalize.npz").unlink()
    meta = json.loads((d / "other_env" / "p.json").read_text())
    (d / "other_env" / "p.json").write_text(json.dumps({**meta, "env_id": CONT}))
    z = d / "truncated_zip" / "p.zip"
    z.write_bytes(z.read_bytes()[:5000])
    out["in_the_way"] = d / "a_file"
    out["in_the_way"].write_text("x")
    out["dir"] = d
    return out


def _call(main, argv, capsys) -> tuple[int, str]:
    try:
        code = main(argv)
    except SystemExit as e:  # argparse's errors
        code = e.code
    return code, capsys.readouterr().err


def _entry_points(f: dict, tmp: Path):
    from agents.controllers import frontier as af
    from agents import benchmark as ab_bench
    from agents.learning import export as ab_export
    from agents import video as ab_video
    from bentknee_gym import cli

    gif = str(tmp / "v.gif")
    pol = lambda case: str(f[case])  # noqa: E731
    way = str(f["in_the_way"] / "sub" / "v.gif")
    return [
        (cli.main, ["gait", "--alpha", "99"], "alpha"),
        (cli.main, ["gait", "--dt", "0.5"], "dt"),
        (cli.main, ["simulate", "--method", "rk4", "--dt", "0.5"], "dt"),
        (cli.main, ["simulate", "--steps", "0"], "steps"),
        (cli.main, ["simulate", "--step-timeout", "1e9"], "step_timeout"),
        (cli.main, ["simulate", "--slope", "--json"], "slope"),
        (cli.main, ["figures", "--workers", "0", "--out", str(tmp / "f")], "workers"),
        (cli.main, ["figures", "--only", "fig99", "--out", str(tmp / "f")], "fig99"),
        (cli.main, ["video", "--out", str(tmp / "v.avi")], ".gif or .mp4"),
        (cli.main, ["video", "--out", gif, "--seconds", "0"], "seconds"),
        (cli.main, ["video", "--out", gif, "--env-id", "Nope-v0"], "--env-id"),
        (cli.main, ["video", "--out", gif, "--env-kwargs", "[1]"], "--env-kwargs"),
        (cli.main, ["video", "--out", gif, "--env-kwargs", "{bad"], "--env-kwargs"),
        (cli.main, ["video", "--out", gif, "--env-kwargs", '{"foo": 1}'], "foo"),
        (cli.main, ["video", "--out", way], "--out"),
        (cli.main, ["video", "--out", gif, "--policy", str(tmp / "none.zip")], "no policy"),
        (cli.main, ["video", "--out", gif, "--policy", pol("ok"), "--env-id", CONT],
         "not of BentKneeWalkerContinuous-v0"),
        (cli.main, ["video", "--out", gif, "--policy", pol("corrupt_npz")], "p_vecnormalize.npz"),
        (cli.main, ["video", "--out", gif, "--policy", pol("corrupt_json")], "p.json"),
        (cli.main, ["video", "--out", gif, "--policy", pol("list_json")], "p.json"),
        (cli.main, ["video", "--out", gif, "--policy", pol("no_stats")], "p_vecnormalize"),
        (cli.main, ["video", "--out", gif, "--policy", pol("truncated_zip")], "p.zip"),
        (ab_bench.main, ["--episodes", "0"], "--episodes"),
        (ab_bench.main, ["--out", str(f["in_the_way"] / "sub")], "--out"),
        (ab_bench.main, ["--policy", pol("corrupt_npz"), "--no-tradeoff", "--out", str(tmp)],
         "p_vecnormalize.npz"),
        (ab_bench.main, ["--policy", pol("no_stats"), "--no-tradeoff", "--out", str(tmp)],
         "p_vecnormalize"),
        (ab_bench.main, ["--trace", pol("corrupt_json")], "p.json"),
        (ab_bench.main, ["--policy", pol("other_env"), "--no-tradeoff", "--out", str(tmp)],
         "not of BentKneeWalker-v0"),
        (ab_bench.main, ["--policy", str(tmp / "none.zip"), "--out", str(tmp)], "no policy"),
        (ab_video.main, ["--policy", str(tmp / "none.zip"), "--out", gif], "no policy"),
        (ab_video.main, ["--policy", pol("ok"), "--seconds", "0", "--out", gif], "--seconds"),
        (ab_video.main, ["--policy", pol("ok"), "--out", str(tmp / "v.avi")], "--out"),
        (ab_video.main, ["--policy", pol("corrupt_npz"), "--out", gif], "p_vecnormalize.npz"),
        (ab_export.main, [str(tmp / "no_run"), "x", "--dest", str(tmp)], "no_run"),
        (ab_export.main, [str(f["dir"] / "ok"), "x", "--dest", str(tmp)], "best_model.zip"),
        (ab_export.main, [str(f["dir"]), "a/b", "--dest", str(tmp)], "name"),
        (af.main, ["--starts", "0"], "--starts"),
        (af.main, ["--out", str(f["in_the_way"] / "x" / "b.json")], "--out"),
        (af.main, ["--max-solves", "-1"], "--max-solves"),
    ]


def test_every_entry_point_gives_one_line_errors(bad_files, tmp_path, capsys):
    """A table of bad arguments: exit 2, the last line of stderr says what is wrong and names
    it, no traceback; nothing is written."""
    failures = []
    for main, argv, needle in _entry_points(bad_files, tmp_path):
        code, err = _call(main, argv, capsys)
        lines = [ln for ln in err.splitlines() if ln.strip()]
        where = f"{main.__module__} {' '.join(argv)}"
        if code != 2 or not lines or "Traceback" in err or needle not in lines[-1] \
                or "error:" not in lines[-1]:
            failures.append(f"{where}: exit {code}, stderr {err[-400:]!r}")
    assert not failures, "\n".join(failures)
    assert not (tmp_path / "v.gif").exists()


def test_negative_numbers_parse_as_values(capsys):
    from bentknee_gym import cli

    outs = []
    for argv in (["--slope", "-1e-3"], ["--slope=-1e-3"], ["--slope", "-0.001"]):
        assert cli.main(["gait", "--json", *argv]) == 0
        outs.append(json.loads(capsys.readouterr().out))
    assert outs[0] == outs[1] == outs[2] and outs[0]["found"]


def test_bentknee_cli_exits_2_in_a_real_process(bad_files, tmp_path):
    p = subprocess.run([sys.executable, "-m", "bentknee_gym", "video", "--out",
                        str(tmp_path / "v.gif"), "--policy", str(bad_files["corrupt_npz"])],
                       env=ENV, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and "p_vecnormalize.npz" in p.stderr


def test_figures_ctrl_c_exits_130_naming_the_cache(tmp_path, monkeypatch, capsys):
    from bentknee_gym import cli, figures

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(figures, "make_all", interrupted)
    try:
        code = cli.main(["figures", "--out", str(tmp_path / "figs"), "--quick"])
    except KeyboardInterrupt:
        pytest.fail("KeyboardInterrupt escaped bentknee figures")
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 130 and len(err) == 1 and str(tmp_path / "figs" / ".cache") in err[0]


def test_real_ctrl_c_on_figures(tmp_path):
    """SIGINT once the first points are cached: exit 130, the last line names the cache, no
    traceback; the cached points survive."""
    out = tmp_path / "figs"
    p = subprocess.Popen([sys.executable, "-m", "bentknee_gym", "figures", "--out", str(out),
                          "--only", "map_alpha_k", "--workers", "1"], env=ENV,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    cache = out / ".cache" / "points.jsonl"
    try:
        deadline = time.time() + 120
        while time.time() < deadline and not (cache.is_file() and cache.stat().st_size > 0):
            time.sleep(0.2)
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=60)
    finally:
        p.kill()
    assert p.returncode == 130 and "Traceback" not in err, err[-2000:]
    assert str(out / ".cache") in err.strip().splitlines()[-1]
    assert cache.read_text().count("\n") >= 1


# ------------------------------------------------------------------------------------------
# Run-folder files (the pieces train.py will use)
# ------------------------------------------------------------------------------------------
def test_atomic_write_keeps_the_old_file_on_failure(tmp_path):
    p = tmp_path / "evaluations.jsonl"
    p.write_text("old\n")
    with pytest.raises(RuntimeError):
        with atomic_write(p) as f:
            f.write("half a new fi")
            raise RuntimeError("killed mid-write")
    assert p.read_text() == "old\n" and os.listdir(tmp_path) == ["evaluations.jsonl"]
    with atomic_write(p) as f:
        f.write("new\n")
    assert p.read_text() == "new\n" and os.listdir(tmp_path) == ["evaluations.jsonl"]
    assert (p.stat().st_mode & 0o777) == (0o666 & ~_umask())


def _umask() -> int:
    m = os.umask(0)
    os.umask(m)
    return m


def test_run_lock_refuses_a_second_writer_and_dies_with_its_holder(tmp_path):
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; from bentknee_gym.runio import RunLock; "
         "l = RunLock(sys.argv[1]).acquire(); print('locked', flush=True); time.sleep(60)",
         str(tmp_path)], env=ENV, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(RunLockedError, match=f"pid {holder.pid}"):
            RunLock(tmp_path).acquire()
        holder.kill()  # kill -9: no cleanup runs, the kernel drops the lock
        holder.wait(10)
        with RunLock(tmp_path):
            pass
    finally:
        holder.kill()
        holder.wait(10)


@pytest.mark.slow
def test_resume_skips_a_truncated_checkpoint(run_dir, tmp_path):
    ck = tmp_path / "checkpoints"
    shutil.copytree(run_dir / "checkpoints", ck)
    steps, zip_path, stats, skipped = newest_intact_checkpoint(ck)
    assert steps == 256 and not skipped
    data = (ck / "model_256_steps.zip").read_bytes()
    (ck / "model_256_steps.zip").write_bytes(data[: len(data) // 2])
    steps, zip_path, stats, skipped = newest_intact_checkpoint(ck)
    assert steps == 128 and stats.name == "model_vecnormalize_128_steps.pkl"
    assert [p.name for p, _ in skipped] == ["model_256_steps.zip"]
    vn = ck / "model_vecnormalize_128_steps.pkl"
    vn.write_bytes(vn.read_bytes()[:-20])
    assert "truncated" in checkpoint_problem(ck / "model_128_steps.zip", vn)
    assert newest_intact_checkpoint(ck)[0] is None


# ------------------------------------------------------------------------------------------
# Bounded memory
# ------------------------------------------------------------------------------------------
def test_video_memory_does_not_grow_with_its_length(tmp_path):
    """Peak traced memory of a 6 s video against a 1.5 s one (4 times the frames): the old
    writer kept every frame (59 MB per second at 600x400) and this ratio was ~4."""
    import tracemalloc

    from bentknee_gym.video import record_video

    kw = {"render_width": 160, "render_height": 120}
    record_video(tmp_path / "warm.gif", seconds=0.5, env_kwargs=kw)  # imports, caches
    peaks = []
    for seconds in (1.5, 6.0):
        tracemalloc.start()
        n = record_video(tmp_path / f"v{seconds}.gif", seconds=seconds, env_kwargs=kw)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
        assert n == int(seconds * 50)
    frame = 160 * 120 * 3
    assert peaks[1] < peaks[0] + 20 * frame, peaks  # all 300 frames would add 225 frames


def test_render_buffer_grows_on_demand():
    """The render buffer starts small; a step with more rows than it holds grows it and is
    redone, giving the same step as without rendering."""
    from bentknee_gym.simulator import HS_T, TRAJ_ROWS0

    plain = gym.make(V0, method="rk4", dt=1e-4).unwrapped
    drawn = gym.make(V0, method="rk4", dt=1e-4, render_mode="rgb_array").unwrapped
    assert drawn._traj.shape[0] == TRAJ_ROWS0
    a = plain.baseline_action()
    o1, r1, *_ = (plain.reset(seed=3), plain.step(a))[1]
    o2, r2, *_ = (drawn.reset(seed=3), drawn.step(a))[1]
    assert np.array_equal(o1, o2) and r1 == r2
    rows = drawn._frames_rows
    assert rows.shape[0] > TRAJ_ROWS0 and drawn._traj.shape[0] >= rows.shape[0]
    assert np.all(np.diff(rows[:, 0]) >= 0)  # every row kept, in time order
    assert rows[-1, 0] == pytest.approx(float(drawn._hs[HS_T]), abs=1e-9)  # up to the strike
    assert len(drawn.render_step_frames()) >= 25


def test_walker_trajectory_grows_and_matches_the_plain_step():
    from bentknee_gym.gait import find_gait
    from bentknee_gym.simulator import TRAJ_ROWS0, Walker

    g = find_gait(WalkerParams())
    w1 = Walker(WalkerParams(), g.state, method="rk4", dt=1e-4)
    w2 = Walker(WalkerParams(), g.state, method="rk4", dt=1e-4)
    r1, r2 = w1.step(), w2.step(trajectory=True)
    assert np.array_equal(r1.state, r2.state) and r1.period == r2.period
    assert r2.trajectory.shape[0] > TRAJ_ROWS0
    assert r2.trajectory[-1, 0] == pytest.approx(r2.period, abs=1e-3)


def test_step_timeout_and_dt_have_sane_ranges():
    from bentknee_gym.simulator import Walker

    with pytest.raises(ValueError, match="step_timeout"):
        WalkerParams(step_timeout=1e9)
    WalkerParams(step_timeout=60.0)
    with pytest.raises(ValueError, match="dt"):
        Walker(WalkerParams(), [0.0] * 6, method="rk4", dt=0.5)
    with pytest.raises(ValueError, match="dt"):
        gym.make(V0, dt=0.5)


# ------------------------------------------------------------------------------------------
# No orphans
# ------------------------------------------------------------------------------------------
SWEEP_PARENT = textwrap.dedent("""
    import sys, time
    sys.path.insert(0, sys.argv[1])
    import slow_task
    from bentknee_gym.sweep import Sweeper
    if __name__ == "__main__":  # spawned workers import this file too
        with Sweeper(sys.argv[2], workers=2) as sw:
            sw.run(slow_task.nap, [{"i": i, "dir": sys.argv[1]} for i in range(8)])
""")
SLOW_TASK = textwrap.dedent("""
    import os, pathlib, time

    def nap(point, parent):
        pathlib.Path(point["dir"], f"busy_{os.getpid()}").touch()
        time.sleep(30)
        return {}
""")


def _children(pid: int) -> list[int]:
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                stat = Path(f"/proc/{d}/stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(d))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _descendants(pid: int) -> list[int]:
    out, todo = [], [pid]
    while todo:
        for c in _children(todo.pop()):
            out.append(c)
            todo.append(c)
    return out


@pytest.mark.parametrize("backend, sig", [("process", signal.SIGKILL),
                                          ("process", signal.SIGTERM), ("ray", signal.SIGKILL)])
def test_sweep_workers_die_with_their_parent(tmp_path, backend, sig):
    """The parent alone is killed while both workers are inside 30 s tasks; every process it
    started is gone within 5 s. (Ray: ~15 s here, most of it Ray starting; before the fix its
    dashboard and runtime-env agents stayed forever.)"""
    if backend == "ray":
        pytest.importorskip("ray")
    (tmp_path / "slow_task.py").write_text(SLOW_TASK)
    (tmp_path / "parent.py").write_text(SWEEP_PARENT)
    kids: list[int] = []
    parent = subprocess.Popen([sys.executable, str(tmp_path / "parent.py"), str(tmp_path),
                               backend], env=ENV, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.time() + 90
        while time.time() < deadline:  # both workers inside their 30 s tasks
            if len(list(tmp_path.glob("busy_*"))) == 2:
                break
            time.sleep(0.2)
        time.sleep(0.6)  # the reaper's first look at the Ray processes
        kids = _descendants(parent.pid)
        assert len(list(tmp_path.glob("busy_*"))) == 2, "the workers never started"
        if backend == "process":  # the two workers and the resource tracker
            assert len(kids) == 3, kids
        else:  # GCS, raylet, agents, two workers, the reaper...
            assert len(kids) >= 6, kids
        os.kill(parent.pid, sig)  # the parent alone, not its process group
        parent.wait(10)
        deadline = time.time() + 5
        while time.time() < deadline and any(_alive(k) for k in kids):
            time.sleep(0.1)
        assert not [k for k in kids if _alive(k)], "orphans left behind"
    finally:
        for k in kids + _children(parent.pid):
            if _alive(k):
                os.kill(k, signal.SIGKILL)
        parent.kill()


# ------------------------------------------------------------------------------------------
# Smaller gaps
# ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("dtype", [np.float16, ">f8", ">f4", np.longdouble, np.int8, bool])
def test_every_real_action_dtype_is_converted(dtype):
    for env_id, base in ((V0, lambda u: u.baseline_action()), (CONT, lambda u: np.zeros(2))):
        env = gym.make(env_id).unwrapped
        a = np.asarray(base(env), dtype=dtype)
        env.reset(seed=1)
        got = env.step(a)[0]
        env.reset(seed=1)
        ref = env.step(np.asarray(a, dtype=np.float64))[0]
        assert np.array_equal(got, ref), (env_id, dtype)
    with pytest.raises(ValueError, match="real"):
        gym.make(CONT).unwrapped.step(np.zeros(2, dtype=complex))


def test_sweep_cache_skips_non_utf8_lines_and_non_object_records(tmp_path):
    from bentknee_gym.sweep import PointCache

    p = tmp_path / "points.jsonl"
    good = json.dumps({"key": "a", "record": {"x": 1}})
    p.write_bytes(b"\n".join([good.encode(), b"\xff\xfe not utf-8 \x80",
                              json.dumps({"key": "b", "record": [1, 2]}).encode(),
                              json.dumps({"key": "c", "record": "text"}).encode(),
                              json.dumps([1, 2]).encode(), b'{"key": "d", "rec']))
    c = PointCache(p)
    assert len(c) == 1 and c.get("a") == {"x": 1} and "b" not in c and "c" not in c
    c.put("e", {"y": 2})
    c.close()
    assert PointCache(p).get("e") == {"y": 2}


def test_bad_pushes_are_refused():
    from bentknee_gym.gait import find_gait
    from bentknee_gym.simulator import Walker

    w = Walker(WalkerParams(), find_gait(WalkerParams()).state)
    for pushes, what in (([(0.1, math.nan)], "impulse"), ([(math.nan, 0.1)], "time"),
                         ([(-0.1, 0.1)], "time"), ([(0.1,)], "pair"), ([(0.1, math.inf)], "impulse")):
        with pytest.raises(ValueError, match=what):
            w.step(pushes=pushes)
    assert w.step(pushes=[(0.1, 0.05)]).fall is None


def test_reset_options_must_be_a_dict():
    for env_id in (V0, CONT):
        env = gym.make(env_id)
        with pytest.raises(ValueError, match="options must be a dict"):
            env.reset(options="x")
        env.reset(options={})


def test_a_stiff_damper_warns_once():
    """gamma3 = 1e5: one walking step takes ~4e5 integrator steps (the default walker a few
    hundred): one RuntimeWarning, however many steps."""
    from bentknee_gym.gait import find_gait
    from bentknee_gym.simulator import STIFF_STEPS, Walker

    state = find_gait(WalkerParams()).state
    with warnings.catch_warnings(record=True) as ws:
        warnings.simplefilter("always")
        w = Walker(WalkerParams(), state)
        for _ in range(3):
            w.step()
        assert not [x for x in ws if "stiff" in str(x.message)]
        w = Walker(WalkerParams(gamma3=1e5), state)
        for _ in range(2):
            w.reset(state)
            w.step()
    stiff = [x for x in ws if "stiff" in str(x.message)]
    assert len(stiff) == 1 and str(STIFF_STEPS) in str(stiff[0].message)


@pytest.mark.parametrize("algo", ["SAC", "TD3"])
def test_off_policy_models_load_without_unpickling(algo, tmp_path, monkeypatch):
    """SAC and TD3 zips (no metadata beside them: the algorithm is found by trying) load with
    pickle made to raise and act as SB3's own load does."""
    import cloudpickle

    cls = getattr(sb3, algo)
    env = gym.make(CONT)
    cls("MlpPolicy", env, buffer_size=100, device="cpu", seed=0,
        policy_kwargs={"net_arch": [8, 8]}).save(tmp_path / "m.zip")
    obs = observations(CONT, 50)
    ref, _ = cls.load(tmp_path / "m.zip", device="cpu").predict(obs, deterministic=True)

    def boom(*a, **k):
        raise AssertionError("unpickling")

    for mod, name in ((pickle, "loads"), (pickle, "load"), (cloudpickle, "loads")):
        monkeypatch.setattr(mod, name, boom)
    with pytest.warns(UserWarning, match="raw observations"):  # nothing says: it says so
        lp = policies.load(tmp_path / "m.zip", env_id=CONT)
    assert type(lp.model).__name__ == algo and lp.stats is None
    assert np.array_equal(lp.predict(obs)[0], ref)


def test_side_by_side_streams_and_holds_the_shorter_walk():
    from agents.video import side_by_side

    top = (np.full((2, 3, 3), i, np.uint8) for i in range(3))  # generators: consumed lazily
    bottom = (np.full((2, 3, 3), 10 + i, np.uint8) for i in range(5))
    out = list(side_by_side(top, bottom))
    assert len(out) == 5 and out[0].shape == (8, 3, 3)
    assert [int(f[0, 0, 0]) for f in out] == [0, 1, 2, 2, 2]  # the top's last frame held
    assert [int(f[-1, 0, 0]) for f in out] == [10, 11, 12, 13, 14]


def test_a_policy_json_cannot_name_a_module_to_import(tmp_path, monkeypatch):
    """Gymnasium imports the module of a "module:EnvId" id: a policy's metadata naming one is
    refused with one line before anything is imported (only the registered ids pass)."""
    (tmp_path / "planted_on_import.py").write_text(
        "import os\nos.environ['BENTKNEE_PLANTED_RAN'] = '1'\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delenv("BENTKNEE_PLANTED_RAN", raising=False)
    src = POLICIES / "ppo_walker_v0"
    for suffix in (".zip", "_vecnormalize.npz"):
        shutil.copy(f"{src}{suffix}", tmp_path / f"p{suffix}")
    meta = json.loads(Path(f"{src}.json").read_text())
    meta["env_id"] = "planted_on_import:BentKneeWalker-v0"
    (tmp_path / "p.json").write_text(json.dumps(meta))
    with pytest.raises(policies.PolicyFileError, match="env_id must be one of BentKneeWalker-v0"):
        policies.load(tmp_path / "p.zip")
    assert "BENTKNEE_PLANTED_RAN" not in os.environ
    assert "planted_on_import" not in sys.modules
