"""Every figure: a PNG that is not blank, and a CSV whose values a fresh solve reproduces."""

import contextlib
import csv
import io
import json

import numpy as np
import pytest
from matplotlib.image import imread

from bentknee_gym import WalkerParams
from bentknee_gym.figures import FIGURES, PARAM_COLUMNS, basin_point, make_all
from bentknee_gym.sweep import Sweeper

GAIT_FIGURES = [n for n in FIGURES if n != "basin"]


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    """All figures, quick, on one process pool (the pool starts once)."""
    out = tmp_path_factory.mktemp("figures")
    with Sweeper("process", 2, cache=out / ".cache" / "points.jsonl", progress=False) as sw:
        written = {name: fn(out, quick=True, sweeper=sw) for name, fn in FIGURES.items()}
    return out, written


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _params(row) -> WalkerParams:
    kw = {}
    for name in PARAM_COLUMNS:
        v = row[name]
        default = getattr(WalkerParams(), name)
        kw[name] = v if isinstance(default, str) else (v == "True" if isinstance(default, bool)
                                                       else float(v))
    return WalkerParams(**kw)


def _bentknee_gait(params: WalkerParams) -> dict:
    """The `bentknee gait --json` command's answer for these walker parameters."""
    from bentknee_gym.cli import main
    argv = ["gait", "--json"]
    for name in PARAM_COLUMNS:
        v = getattr(params, name)
        opt = "--" + name.replace("_", "-")
        if name == "hip_torque_after_lock":
            argv += [opt] if v else []
        else:
            argv += [opt, str(v)]
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(argv) == 0
    return json.loads(buf.getvalue())


@pytest.mark.parametrize("name", list(FIGURES))
def test_png_is_not_blank(outputs, name):
    _, written = outputs
    img = imread(written[name]["png"])[..., :3]
    assert img.shape[0] > 300 and img.shape[1] > 300
    assert img.std() > 0.05
    ink = np.mean(img.min(axis=-1) < 0.9)  # share of pixels that are not (nearly) white
    assert ink > 0.02
    packed = (img * 255).astype(np.int64) @ np.array([65536, 256, 1])
    assert len(np.unique(packed)) > 20  # more than black text on white: colours


@pytest.mark.parametrize("name", GAIT_FIGURES)
def test_csv_matches_bentknee_gait(outputs, name):
    _, written = outputs
    rows = _rows(written[name]["csv"])
    assert rows and set(PARAM_COLUMNS) <= set(rows[0])
    walking = [r for r in rows if r["class"] != "none"]
    assert walking, "no gait in the quick grid"
    # One sampled point: the last gait of the sweep, the farthest along its continuation.
    row = walking[-1]
    g = _bentknee_gait(_params(row))
    assert g["found"]
    for key in ("step_length", "period", "speed", "input_power", "specific_cost"):
        assert float(row[key]) == pytest.approx(g[key], rel=1e-6), key
    assert float(row["floquet_max"]) == pytest.approx(g["floquet_max"], rel=1e-4)
    assert (row["stable"] == "True") == g["stable"]
    if row["class"] == "period2":
        assert float(row["p2_speed"]) == pytest.approx(g["period2"]["speed"], rel=1e-6)


def test_basin_csv_matches_a_fresh_walk(outputs):
    _, written = outputs
    rows = _rows(written["basin"]["csv"])
    assert len(rows) == 16
    for row in (rows[0], rows[5], rows[-1]):
        state = [float(row[f"state{i}"]) for i in range(6)]
        ref = np.array(state)  # the gait: the state less its perturbation
        ref[3] -= float(row["d_dtheta1"])
        ref[5] -= float(row["d_dtheta3"])
        rec = basin_point({"params": {n: getattr(WalkerParams(), n) for n in PARAM_COLUMNS},
                           "state": state, "gait_state": list(ref), "n_steps": 20,
                           "tol": 1e-4}, None)
        assert rec["outcome"] == row["outcome"]
        assert rec["steps"] == int(row["steps"])


def test_make_all_quick_from_the_cache(outputs):
    out, written = outputs
    # Everything is cached by the fixture's run: make_all redraws without computing a point.
    again = make_all(out, workers=2, quick=True, progress=False)
    assert set(again) == set(FIGURES)
    for name in FIGURES:
        assert again[name]["png"].exists() and again[name]["csv"].exists()
        assert _rows(again[name]["csv"]) == _rows(written[name]["csv"])


def test_make_all_rejects_unknown_figures(tmp_path):
    with pytest.raises(ValueError, match="unknown figures"):
        make_all(tmp_path, only=["fig9"], progress=False)


def test_fig8_has_a_csv_per_foot_reading_matching_bentknee_gait(outputs):
    """Each reading's CSV holds that reading only, and its farthest gait is `bentknee gait`'s."""
    from bentknee_gym.figures import FOOT_READINGS
    _, written = outputs
    csvs = written["fig8"]["csvs"]
    assert set(csvs) == {r[0] for r in FOOT_READINGS}
    speeds = {}
    for tag, geometry, impact, _, _ in FOOT_READINGS:
        rows = _rows(csvs[tag])
        assert rows and {(r["foot_geometry"], r["foot_impact"]) for r in rows} == {(geometry,
                                                                                  impact)}
        row = [r for r in rows if r["class"] != "none"][-1]
        assert float(row["foot_radius"]) > 0
        g = _bentknee_gait(_params(row))
        assert g["found"]
        for key in ("step_length", "period", "speed"):
            assert float(row[key]) == pytest.approx(g[key], rel=1e-6), (tag, key)
        speeds[tag] = float(row["speed"])
    assert len(set(speeds.values())) == len(speeds)     # the readings are different walkers


def test_fig6_walk_columns_match_a_fresh_walk(outputs):
    from bentknee_gym.figures import ratio_start
    from bentknee_gym.sweep import walk_point, walk_points
    _, written = outputs
    rows = _rows(written["fig6"]["csv"])
    with Sweeper("serial", progress=False) as sw:       # the start found afresh, uncached
        start = ratio_start(sw)
    for row in (rows[0], rows[-1]):
        rec = walk_point(walk_points([_params(row)], start=start)[0])
        assert (row["walk_walks"] == "True") == rec["walks"]
        assert float(row["walk_t_walked"]) == pytest.approx(rec["t_walked"], rel=1e-9)
        if rec["walks"]:
            assert float(row["walk_speed"]) == pytest.approx(rec["speed"], rel=1e-9)
