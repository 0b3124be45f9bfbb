"""A disk that fills up (issue 23): a training run, `bentknee figures` and `bentknee video`
writing onto a tmpfs of a few MB, made here (it needs root, as CI has; elsewhere skipped). Each
ends with one line naming where it was writing, leaves nothing torn, and goes on once there is
space again."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import uuid
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
BENTKNEE = [sys.executable, "-m", "bentknee_gym"]


@pytest.fixture
def small_disk(tmp_path):
    """A 3 MB tmpfs at tmp_path/disk, unmounted afterwards."""
    if shutil.which("mount") is None or os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    d = tmp_path / "disk"
    d.mkdir()
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=3m", f"bk-{uuid.uuid4().hex[:8]}",
                        str(d)], capture_output=True, text=True)
    if p.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {p.stderr.strip()}")
    yield d
    subprocess.run(["umount", "-l", str(d)], check=False)


def fill(disk: Path, leave_kb: int) -> Path:
    """A file taking all but about leave_kb of the disk."""
    free = shutil.disk_usage(disk).free
    filler = disk / "filler"
    with open(filler, "wb") as f:
        f.write(b"\0" * max(0, free - leave_kb * 1024))
    return filler


def no_torn_files(folder: Path) -> None:
    torn = [p for p in folder.rglob("*") if ".tmp" in p.name]
    assert not torn, torn


def run(args, timeout=300):
    return subprocess.run(args, cwd=ROOT, env=ENV, capture_output=True, text=True,
                          timeout=timeout)


@pytest.mark.slow
def test_training_on_a_full_disk_ends_in_one_line_and_resumes(small_disk):
    pytest.importorskip("stable_baselines3")
    from bentknee_gym.runio import newest_intact_checkpoint

    d = small_disk / "run"
    tiny = ["--hyperparams-file", "hyperparams/ppo_prior.yml", "--n-envs", "2", "--eval-freq",
            "128", "--eval-episodes", "1", "--checkpoint-freq", "128", "--progress-bar",
            "false", "--no-benchmark"]
    p = run([sys.executable, "train.py", "--timesteps", "100000000", "--run-dir", str(d), *tiny,
             "--hyperparams", json.dumps({"n_steps": 64, "batch_size": 64, "n_epochs": 1})])
    assert p.returncode == 1, p.stderr[-2000:]
    err = p.stderr.strip().splitlines()
    assert len(err) == 1 and "No space left on device" in err[0] and str(d) in err[0], err
    assert "--resume" in err[0]
    no_torn_files(d)
    steps, model_zip, stats, _ = newest_intact_checkpoint(d / "checkpoints")
    assert steps > 0 and stats is not None
    subprocess.run(["mount", "-o", "remount,size=64m", str(small_disk)], check=True)
    p = run([sys.executable, "train.py", "--resume", str(d), "--timesteps", str(steps + 256)])
    assert p.returncode == 0, p.stderr[-2000:]
    assert f"from {model_zip.name}" in p.stdout
    assert json.loads((d / "state.json").read_text())["status"] == "finished"


def test_figures_on_a_full_disk_end_in_one_line_and_resume(small_disk):
    out = small_disk / "figs"
    filler = fill(small_disk, leave_kb=40)
    p = run([*BENTKNEE, "figures", "--quick", "--only", "fig4", "--out", str(out),
             "--workers", "1"])
    assert p.returncode == 1, p.stderr[-2000:]
    err = [line for line in p.stderr.strip().splitlines() if "pt/s" not in line]  # progress
    assert len(err) == 1 and "No space left on device" in err[0] and str(out) in err[0], err
    no_torn_files(out)
    filler.unlink()
    p = run([*BENTKNEE, "figures", "--quick", "--only", "fig4", "--out", str(out),
             "--workers", "1"])
    assert p.returncode == 0, p.stderr[-2000:]
    assert (out / "fig4_stick_figures.png").stat().st_size > 10_000


def test_video_on_a_full_disk_ends_in_one_line_and_leaves_no_partial_file(small_disk):
    pytest.importorskip("PIL")
    pytest.importorskip("pygame")
    out = small_disk / "walk.gif"
    filler = fill(small_disk, leave_kb=40)
    p = run([*BENTKNEE, "video", "--out", str(out), "--seconds", "2"])
    assert p.returncode == 1, p.stderr[-2000:]
    err = p.stderr.strip().splitlines()
    assert len(err) == 1 and "No space left on device" in err[0] and str(out) in err[0], err
    assert not out.exists()
    filler.unlink()
    p = run([*BENTKNEE, "video", "--out", str(out), "--seconds", "0.5"])
    assert p.returncode == 0 and out.stat().st_size > 1000, p.stderr[-2000:]
