"""TQC (sb3-contrib) through train.py on both environments, and its model through the
project's loader, the benchmark and the video command (issue 20's fourth algorithm)."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}

pytest.importorskip("sb3_contrib")
pytestmark = pytest.mark.slow


@pytest.mark.parametrize("env_id", ["BentKneeWalker-v0", "BentKneeWalkerContinuous-v0"])
def test_tqc_trains_and_its_model_works_in_the_projects_tools(env_id, tmp_path):
    from agents.benchmark import run_benchmark
    from agents.learning.policy import load_policy
    from bentknee_gym import cli, policies

    run = tmp_path / "run"
    p = subprocess.run(
        [sys.executable, str(ROOT / "train.py"), "--algo", "tqc", "--env-id", env_id,
         "--timesteps", "256", "--n-envs", "1", "--eval-freq", "128", "--eval-episodes", "1",
         "--checkpoint-freq", "128", "--progress-bar", "false", "--no-benchmark",
         "--run-dir", str(run), "--hyperparams",
         json.dumps({"learning_starts": 64, "batch_size": 32, "buffer_size": 1000})],
        cwd=ROOT, env=ENV, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    lp = policies.load(run)
    assert type(lp.model).__name__ == "TQC" and lp.env_id == env_id
    assert lp.stats_path.suffix == ".npz"
    bench = run_benchmark([load_policy(run, env_id=env_id)], n_episodes=1, families=[],
                          env_id=env_id, verbose=False)
    (row,) = bench["results"].values()
    assert math.isfinite(row["nominal"]["speed_mean"])
    assert cli.main(["video", "--out", str(tmp_path / "t.gif"), "--policy", str(run),
                     "--env-id", env_id, "--seconds", "0.2"]) == 0
