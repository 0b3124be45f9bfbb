"""agents.algorithms: issue 20's table from the runs' own files (planted here: no training)."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("scipy")


def plant_cell(folder: Path, speeds: dict[int, float], status="finished") -> None:
    folder.mkdir(parents=True)
    (folder / "seeds.json").write_text(json.dumps({"runs": {str(s): f"x__s{s}" for s in speeds}}))
    for s, v in speeds.items():
        d = folder / f"x__s{s}"
        d.mkdir()
        (d / "best_model.zip").write_bytes(f"model of seed {s}".encode())
        (d / "state.json").write_text(json.dumps({"status": status, "timesteps": 50000,
                                                  "wall_time_s": 100.0 + s}))
        with open(d / "evaluations.jsonl", "w") as f:
            for i, t in enumerate((10000, 30000, 50000)):
                f.write(json.dumps({"timesteps": t, "mean_return": v * i, "speed": v * i / 2,
                                    "success_rate": 1.0, "wall_time": 10.0 * (i + 1)}) + "\n")


def fake_walk(speeds_by_dir: dict[str, float], calls: list):
    def walk(model_path, env_id, episodes):
        calls.append(model_path.parent.name)
        v = speeds_by_dir[model_path.parent.name]
        return {"speed": v, "success_rate": 1.0 if v > 0.5 else 0.6}
    return walk


def test_the_table_is_the_iqm_of_each_seeds_final_walk_with_its_bootstrap_interval(tmp_path):
    from agents import algorithms as al
    from agents.evaluation.statistics import iqm

    speeds = {0: 0.2, 1: 0.9, 2: 1.0, 3: 1.1, 4: 3.0}
    plant_cell(tmp_path / "runs" / "v0_sac", speeds)
    calls = []
    walk = fake_walk({f"x__s{s}": v for s, v in speeds.items()}, calls)
    cells = al.build(tmp_path / "runs", tmp_path / "out", episodes=30, walk=walk,
                     make_plots=False)
    c = next(c for c in cells if c["cell"] == "v0_sac")
    assert c["status"] == "finished" and sorted(calls) == [f"x__s{s}" for s in speeds]
    assert c["iqm_speed"] == pytest.approx(1.0)  # the mean of 0.9, 1.0, 1.1
    assert c["worst_speed"] == 0.2 and c["success_rate"] == pytest.approx(0.92)
    # The bootstrap distribution of the IQM over the 5 seeds, enumerated exactly.
    vals = [iqm(np.array(r)) for r in itertools.product(speeds.values(), repeat=5)]
    lo, hi = np.percentile(vals, [2.5, 97.5])
    assert c["iqm_speed_ci"][0] == pytest.approx(lo, abs=0.03)
    assert c["iqm_speed_ci"][1] == pytest.approx(hi, abs=0.1)
    assert c["wall_time_s"] == 102.0 and c["timesteps"] == 50000
    others = [x for x in cells if x["cell"] != "v0_sac"]
    assert all(x["status"] == "not run" and "iqm_speed" not in x for x in others)
    table = (tmp_path / "out" / "table.md").read_text()
    assert "| SAC | 50000 | 1.000 [" in table
    assert "best fixed, on its own gait: 1.101 m/s" in table  # from benchmark.json
    assert "train.py --algo sac --env-id BentKneeWalker-v0 --seeds 0 1 2 3 4" in table
    assert json.loads((tmp_path / "out" / "table.json").read_text())["cells"] == cells


def test_the_final_walks_are_cached_per_model_and_redone_when_it_changes(tmp_path):
    from agents import algorithms as al

    speeds = {s: 1.0 for s in range(5)}
    plant_cell(tmp_path / "runs" / "v0_td3", speeds)
    calls = []
    walk = fake_walk({f"x__s{s}": 1.0 for s in speeds}, calls)
    al.build(tmp_path / "runs", tmp_path / "out", walk=walk, make_plots=False)
    al.build(tmp_path / "runs", tmp_path / "out", walk=walk, make_plots=False)
    assert len(calls) == 5  # the second build read final_evaluation.json
    (tmp_path / "runs" / "v0_td3" / "x__s3" / "best_model.zip").write_bytes(b"retrained")
    al.build(tmp_path / "runs", tmp_path / "out", walk=walk, make_plots=True)
    assert calls[5:] == ["x__s3"]
    if pytest.importorskip("matplotlib"):
        assert (tmp_path / "out" / "curves_v0.png").stat().st_size > 0
        assert (tmp_path / "out" / "profiles.png").stat().st_size > 0
        assert not (tmp_path / "out" / "curves_continuous.png").exists()  # no cell ran there


def test_a_cell_with_unfinished_seeds_is_listed_not_averaged(tmp_path):
    from agents import algorithms as al

    plant_cell(tmp_path / "runs" / "v0_tqc", {0: 1.0, 1: 1.0}, status="interrupted")
    c = next(c for c in al.build(tmp_path / "runs", tmp_path / "out",
                                 walk=fake_walk({}, []), make_plots=False)
             if c["cell"] == "v0_tqc")
    assert c["status"] == "0 of 5 seeds finished" and "iqm_speed" not in c
    assert "| TQC | | | | | | 0 of 5 seeds finished |" in (tmp_path / "out" / "table.md").read_text()


def test_every_cells_command_is_a_valid_train_py_run():
    """Each cell's command parses and validates as train.py would run it."""
    pytest.importorskip("stable_baselines3")
    import shlex

    import train
    from agents import algorithms as al

    for cell in al.CELLS:
        argv = shlex.split(cell.command.replace("RUNS/", "/tmp/never/"))[1:]
        opts, _, _ = train.resolve_options(argv)
        train.validate_choices(opts)
        hp = train.read_hyperparams(opts)
        train.validate(opts, hp)
        assert not hp.get("callback") and not hp.get("env_wrapper"), cell  # from scratch
        assert opts.seeds == [0, 1, 2, 3, 4]


def test_rliables_interval_agrees_with_the_seeds_summarys_scipy_estimator():
    """The table's interval (rliable's stratified bootstrap) and the seeds summary's
    (agents.evaluation.statistics, scipy) estimate one thing: on the same five speeds the IQMs
    are equal and the 95% intervals agree to the resampling's noise."""
    from agents import algorithms as al
    from agents.evaluation.statistics import bootstrap_interval, iqm

    v = [0.745, 0.691, 0.830, 0.863, 0.844]
    mid, lo, hi = al.iqm_interval(v)
    assert mid == pytest.approx(iqm(v), abs=1e-12)
    assert (lo, hi) == pytest.approx(bootstrap_interval(v), abs=0.01)
    assert lo < mid < hi


def test_without_rliable_the_table_says_which_extra(monkeypatch):
    import sys

    from agents import algorithms as al
    from bentknee_gym._extras import MissingExtra

    monkeypatch.setitem(sys.modules, "rliable.library", None)
    with pytest.raises(MissingExtra, match=r"bentknee-gym\[rliable\]"):
        al.iqm_interval([1.0, 2.0, 3.0])
