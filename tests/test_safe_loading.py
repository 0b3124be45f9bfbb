"""A stranger's pickle never runs (issue 23): a `.pkl` planted beside a policy, which would
write a marker file when unpickled, on each of the five paths that load a policy. Without a
good `.npz` the load is refused with one line; with one beside it, the `.npz` is used even
where the `.pkl`'s name comes first in the loader's search."""

from __future__ import annotations

import pickle
import shutil
from pathlib import Path

import pytest

from bentknee_gym import policies

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "agents" / "policies" / "ppo_walker_v0"


class _Payload:
    """Unpickling this creates the marker file: proof that code from the file ran."""

    def __init__(self, marker: Path):
        self.marker = str(marker)

    def __reduce__(self):
        return (open, (self.marker, "w"))


def _plant(folder: Path, model: str, stats_pkl: str, good_npz: str | None) -> Path:
    folder.mkdir()
    shutil.copy(f"{SRC}.zip", folder / f"{model}.zip")
    shutil.copy(f"{SRC}.json", folder / f"{model}.json")
    marker = folder / "PWNED"
    (folder / stats_pkl).write_bytes(pickle.dumps(_Payload(marker)))
    if good_npz is not None:
        shutil.copy(f"{SRC}_vecnormalize.npz", folder / good_npz)
    return folder / f"{model}.zip"


@pytest.fixture
def hostile(tmp_path) -> dict:
    """'alone': only the hostile .pkl; 'beside': the .pkl under best_model's first-searched
    name (best_vecnormalize.pkl) and a good best_model_vecnormalize.npz, which the loader once
    passed over for the pickle."""
    return {"alone": _plant(tmp_path / "alone", "p", "p_vecnormalize.pkl", None),
            "beside": _plant(tmp_path / "beside", "best_model", "best_vecnormalize.pkl",
                             "best_model_vecnormalize.npz")}


def _load_via_policies(z, tmp):
    policies.load(z)


def _load_via_load_policy(z, tmp):
    from agents.learning.policy import load_policy

    load_policy(z)


def _bentknee_video(z, tmp):
    from bentknee_gym import cli

    return cli.main(["video", "--out", str(tmp / "w.gif"), "--policy", str(z),
                     "--seconds", "0.1"])


def _agents_video(z, tmp):
    from agents import video

    return video.main(["--policy", str(z), "--out", str(tmp / "w.gif"), "--seconds", "0.1"])


class _Loaded(Exception):
    """Raised in place of the benchmark's evaluation: the policy loaded."""


def _agents_benchmark(z, tmp):
    from agents import benchmark

    return benchmark.main(["--policy", str(z), "--no-committed", "--no-tradeoff",
                           "--no-robustness-front", "--episodes", "1", "--out", str(tmp)])


PATHS = {"policies.load": _load_via_policies, "load_policy": _load_via_load_policy,
         "bentknee video": _bentknee_video, "agents.video": _agents_video,
         "agents.benchmark": _agents_benchmark}


@pytest.fixture
def no_evaluation(monkeypatch):
    """The benchmark stops where it would start evaluating (its baselines take minutes)."""
    from agents import benchmark

    def stop(ctrls, **_kw):
        raise _Loaded([c.name for c in ctrls])

    monkeypatch.setattr(benchmark, "run_benchmark", stop)


@pytest.mark.parametrize("path", PATHS)
def test_a_lone_pickle_is_refused_and_never_runs(path, hostile, tmp_path, capsys,
                                                 no_evaluation):
    z = hostile["alone"]
    if path in ("policies.load", "load_policy"):
        with pytest.raises(policies.PolicyFileError, match="a pickle") as e:
            PATHS[path](z, tmp_path)
        assert "\n" not in str(e.value)
    else:
        assert PATHS[path](z, tmp_path) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1, err
        assert "p_vecnormalize.pkl" in err and "--trusted" in err and "export" in err
    assert not (z.parent / "PWNED").exists()


@pytest.mark.parametrize("path", PATHS)
def test_a_pickle_beside_plain_statistics_is_passed_over(path, hostile, tmp_path,
                                                         no_evaluation):
    z = hostile["beside"]
    if path == "agents.benchmark":
        with pytest.raises(_Loaded):
            PATHS[path](z, tmp_path)
    else:
        assert PATHS[path](z, tmp_path) in (None, 0)
    assert not (z.parent / "PWNED").exists()
    assert policies.load(z).stats_path.name == "best_model_vecnormalize.npz"


def test_trusted_is_what_unpickles(hostile):
    """The trap is real: with trusted=True the loader unpickles the .pkl (which runs the
    payload, then fails on what it returned)."""
    z = hostile["alone"]
    with pytest.raises(policies.PolicyFileError, match="VecNormalize pickle"):
        policies.load(z, trusted=True)
    assert (z.parent / "PWNED").exists()


def test_every_npz_comes_before_any_pkl():
    cands = policies.stats_candidates(Path("run/best_model.zip"))
    suffixes = [c.suffix for c in cands]
    assert suffixes == sorted(suffixes, key=[".npz", ".pkl"].index)
    assert {c.name for c in cands} >= {"best_vecnormalize.npz", "best_model_vecnormalize.npz",
                                       "vecnormalize.npz", "best_vecnormalize.pkl"}
