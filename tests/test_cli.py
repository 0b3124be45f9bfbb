"""The bentknee command as a user runs it: a subprocess, stdout, exit status."""

import dataclasses
import json
import os
import subprocess
import sys

import pytest

from bentknee_gym import WalkerParams, find_gait


def run(*args):
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy"}
    return subprocess.run([sys.executable, "-m", "bentknee_gym", *args], capture_output=True,
                          text=True, timeout=300, env=env)


def test_gait_json_matches_find_gait():
    r = run("gait", "--alpha", "10", "--k", "8", "--foot-radius", "0", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    g = find_gait(WalkerParams(alpha=10, k=8))
    for key in ("found", "stable", "floquet_max", "period_doubled", "step_length", "period",
                "speed", "input_power", "mechanical_power", "specific_cost", "min_clearance"):
        assert key in d
    assert d["found"] and d["stable"] and not d["period_doubled"]
    assert d["speed"] == pytest.approx(g.speed, rel=1e-12)


def test_gait_period_doubled_at_alpha_0():
    d = json.loads(run("gait", "--alpha", "0", "--json").stdout)
    assert d["period_doubled"] and not d["stable"]
    assert d["period2"]["stable"] and len(d["period2"]["step_lengths"]) == 2


def test_gait_text_output():
    r = run("gait", "--alpha", "10")
    assert r.returncode == 0 and "speed [m/s]" in r.stdout and "stable" in r.stdout


def test_every_field_is_an_option():
    r = run("gait", "--help")
    for f in dataclasses.fields(WalkerParams):
        assert "--" + f.name.replace("_", "-") in r.stdout


def test_simulate_rows_and_json():
    r = run("simulate", "--steps", "4")
    assert r.returncode == 0, r.stderr
    assert len([ln for ln in r.stdout.splitlines() if ln.strip()]) == 5  # header + 4
    rows = json.loads(run("simulate", "--steps", "3", "--json").stdout)
    assert [row["step"] for row in rows] == [1, 2, 3]
    assert all(row["fall"] is None for row in rows)


@pytest.mark.parametrize("args,word", [
    (("gait", "--shank-mass", "-1"), "shank_mass"),
    (("gait", "--alpha", "nan"), "alpha"),
    (("gait", "--alpha", "45"), "alpha"),
    (("gait", "--knees", "bent"), "knees"),
    (("simulate", "--steps", "0"), "steps"),
    (("gait", "--thigh-length", "0"), "thigh_length"),
])
def test_bad_values_exit_nonzero_without_traceback(args, word):
    r = run(*args)
    assert r.returncode != 0
    assert word in r.stderr
    assert "Traceback" not in r.stderr


def test_video_writes_a_gif(tmp_path):
    out = tmp_path / "walk.gif"
    r = run("video", "--out", str(out), "--seconds", "1")
    assert r.returncode == 0, r.stderr
    import imageio.v3 as iio
    frames = iio.imread(out, index=None)
    assert frames.shape[0] >= 10 and frames.std() > 1.0


def test_figures_subcommand_writes_png_and_csv(tmp_path):
    r = run("figures", "--out", str(tmp_path), "--quick", "--only", "fig5", "--workers", "1")
    assert r.returncode == 0, r.stderr
    pngs, csvs = list(tmp_path.glob("fig5*.png")), list(tmp_path.glob("fig5*.csv"))
    assert pngs and pngs[0].stat().st_size > 1000 and csvs and csvs[0].stat().st_size > 100


@pytest.mark.parametrize("seconds", ["1e9", "3601", "0", "nan"])
def test_video_refuses_a_duration_past_its_bound(tmp_path, capsys, seconds):
    """bentknee video writes some 0.2 MB per simulated second: an hour at most, checked before
    anything is simulated or written (one line, exit 2)."""
    from bentknee_gym.cli import main

    out = tmp_path / "v.gif"
    assert main(["video", "--out", str(out), "--seconds", seconds]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("bentknee: error: --seconds must be in (0, 3600] s") and "\n" not in err
    assert not out.exists()


@pytest.mark.parametrize("module, argv, says", [
    ("bentknee_gym.cli", ["simulate", "--steps", "1000000"], "--steps must be an integer in [1, 100000]"),
    ("bentknee_gym.cli", ["figures", "--workers", "100000"], "--workers must be an integer in [1, 256]"),
    ("bentknee_gym.cli", ["video", "--out", "x.gif", "--seconds", "1e9"], "--seconds must be in (0, 3600]"),
    ("agents.benchmark", ["--episodes", "1001"], "--episodes must be an integer in [1, 1000]"),
    ("agents.video", ["--policy", "p.zip", "--seconds", "1e9"], "--seconds must be in (0, 3600]"),
    ("agents.controllers.frontier", ["--starts", "1000"], "--starts must be an integer in [1, 100]"),
    ("agents.controllers.frontier", ["--max-solves", "10000000"], "--max-solves must be an integer in [1, 100000]"),
    ("agents.controllers.kick_profile", ["--max-evals", "10000000"], "--max-evals must be an integer in [1, 100000]"),
    ("agents.controllers.profile_gaits", ["--iterations", "10000000"], "--iterations must be an integer in [0, 10000]"),
    ("agents.controllers.profile_lqr", ["--episodes", "5000"], "--episodes must be an integer in [0, 1000]"),
])
def test_every_count_and_duration_has_an_upper_bound(module, argv, says, capsys, tmp_path,
                                                     monkeypatch):
    """A few zeros too many are refused at once (exit 2, the range named), checked with the
    other arguments, before any work."""
    import importlib

    monkeypatch.chdir(tmp_path)
    main = importlib.import_module(module).main
    try:
        status = main(argv)
    except SystemExit as e:  # argparse's ap.error
        status = e.code
    assert status == 2
    assert says in capsys.readouterr().err.strip().splitlines()[-1]
    assert not list(tmp_path.iterdir())


def test_ctrl_c_in_a_guarded_command_is_one_line_and_130(capsys):
    """Every `python -m agents...` search and report runs under run_guarded."""
    from bentknee_gym.cli import run_guarded

    def search(_argv):
        raise KeyboardInterrupt

    assert run_guarded("python -m agents.controllers.frontier", search, []) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["python -m agents.controllers.frontier: interrupted; nothing written"]
