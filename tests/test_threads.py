"""The commands that run a policy step by step put torch on one thread first (its default
pool made each call of a small MLP some 20x slower on a loaded 2-core machine: see
bentknee_gym.policies.single_thread), all through the one helper."""

from __future__ import annotations

from pathlib import Path

import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")

POLICIES = Path(__file__).resolve().parents[1] / "agents" / "policies"


@pytest.fixture
def two_threads():
    before = torch.get_num_threads()
    torch.set_num_threads(2)
    yield
    torch.set_num_threads(before)


def test_agents_video_runs_its_policy_on_one_thread(tmp_path, two_threads):
    from agents import video

    out = tmp_path / "w.gif"
    assert video.main(["--policy", str(POLICIES / "ppo_walker_v0_prior.zip"), "--out", str(out),
                       "--seconds", "0.3"]) == 0
    assert out.stat().st_size > 0 and torch.get_num_threads() == 1


def test_bentknee_video_runs_its_policy_on_one_thread(tmp_path, two_threads):
    from bentknee_gym.cli import main

    out = tmp_path / "w.gif"
    assert main(["video", "--out", str(out), "--policy", str(POLICIES / "sac_walker_continuous.zip"),
                 "--env-id", "BentKneeWalkerContinuous-v0", "--seconds", "0.1"]) == 0
    assert out.stat().st_size > 0 and torch.get_num_threads() == 1


def test_one_helper():
    from agents import benchmark
    from bentknee_gym import policies

    assert benchmark.single_thread is policies.single_thread
