"""The continuous env's ceiling by SLSQP (agents.controllers.profile_optimum): its gait, its
optimality against its neighbours, and its command lines."""

import json

import numpy as np
import pytest

from agents.controllers import profile_gaits as pg
from agents.controllers import profile_optimum as po
from agents.controllers import profile_optimum_walk as pw
from agents.controllers.fixed import load_best_fixed


@pytest.fixture(scope="module")
def row():
    """The committed result at the benchmark's lock angle (10 deg)."""
    rows = json.loads(po.OUT.read_text())["locks"]
    return next(r for r in rows if r["alpha_lock"] == 10.0)


@pytest.fixture(scope="module")
def optimum(row):
    env = po.make(row["alpha_lock"])
    prob = po.Problem(env, row["intervals"], row["lock_margin"])
    z = np.array(row["optimum"]["state"] + row["optimum"]["profile"])
    return prob, z


def test_the_optimum_is_a_fixed_point_of_the_envs_step_and_walks_its_speed(row, optimum):
    prob, z = optimum
    env = prob.env
    x1, fell, m = pg.step_map(env, prob.knots, prob.x7(z), z[6:])
    assert not fell
    np.testing.assert_allclose(x1[:6], z[:6], atol=1e-6)
    assert m["speed"] == pytest.approx(row["optimum"]["speed"], abs=1e-9)
    # the env itself, started on the state, its actions the profile's (its first step's grid
    # is aligned with the strike at t = 0): the step it reports is the optimum's
    obs, _ = env.reset(options={"state": list(z[:6])})
    acts = prob.knots.actions(z[6:], 200)
    for j in range(200):
        obs, _, term, _, info = env.step(acts[j])
        assert not term
        if info["heel_strike"]:
            break
    assert info["speed"] == pytest.approx(row["optimum"]["speed"], abs=1e-9)
    f = prob.outputs(z)
    assert f[7] > 0.0  # the swing foot clears the ground
    # the knee locks before the strike, and the 1 ms margin holds to 1e-6 s: SLSQP keeps an
    # active inequality only to its own accuracy (the JSON's certificate records -1.7e-7 s)
    assert f[8] + prob.lock_margin > 0.0 and f[8] > -1e-6


def test_the_optimum_is_faster_than_the_constant_actions_gait_at_its_lock(row):
    assert row["optimum"]["speed"] > row["constant"]["speed"]
    if row["constant_on_grid"]:
        assert row["optimum"]["speed"] > row["constant_on_grid"]["speed"]


def test_from_the_v0_ceilings_kick_alone_slsqp_passes_its_gait():
    # The v0 ceiling (1.3256 m/s at 19.96 deg) as a constant kick on the 10 ms grid has no
    # periodic gait there (it scuffs before it repeats), so SLSQP starts off the manifold on
    # the v0 gait's state; after 25 iterations (not the full run's 200) its gait must beat
    # the v0 gait of the same constant action, which the grid gait could only match.
    e = load_best_fixed()["ceiling"]
    c = e["controls"]
    prob = po.Problem(po.make(c["alpha_lock"]))
    p = pg.kick_profile(prob.env, prob.knots, c["k"], c["kick_torque"], c["kick_onset"],
                        c["kick_duration"])
    assert pg.solve(prob.env, prob.knots, p, np.array([*e["state"], prob.alpha])) is None
    o = po.solve_from(prob, "ceiling's kick", np.concatenate([e["state"], p]), max_iter=25)
    assert o is not None
    assert o.speed > e["speed"]
    x1, fell, _ = pg.step_map(prob.env, prob.knots, o.gait.x, o.gait.p)
    assert not fell and np.max(np.abs(x1[:6] - o.gait.x[:6])) < 1e-8


@pytest.mark.parametrize("which, delta", [("k inside", 0.05), ("k inside", -0.05),
                                           ("torque on a face", 0.1)])
def test_moving_one_interval_of_the_optimum_costs_speed_or_a_constraint(row, optimum, which,
                                                                        delta):
    prob, z = optimum
    n = prob.n
    steps = int(row["optimum"]["period"] / prob.env.unwrapped.control_dt)
    p = z[6:]
    if which == "k inside":  # the first interval whose k is clear of the box's faces
        i = 6 + next(j for j in range(steps) if abs(p[j]) < 0.9)
    else:  # the first torque interval on a face, moved inwards
        i = 6 + n + next(j for j in range(steps) if abs(p[n + j]) > 1.0 - 1e-9)
        delta = -np.sign(z[i]) * delta
    q = z.copy()
    q[i] += delta
    assert np.all(np.abs(q[6:]) <= 1.0)
    g = prob.gait(q)
    if g is None:  # no gait near: periodicity violated (the step from the optimum's state
        x1, fell, _ = pg.step_map(prob.env, prob.knots, prob.x7(z), q[6:])  # does not repeat)
        assert fell or np.max(np.abs(x1[:6] - z[:6])) > 1e-6
        return
    f = prob.outputs(np.concatenate([g.x[:6], g.p]))
    # the optimum's own lock margin is kept to 1e-6 s (see the first test)
    assert g.speed < row["optimum"]["speed"] - 1e-9 or f[7] < 0.0 or f[8] < -1e-6


@pytest.mark.parametrize("mod, argv, word", [
    (po, ["--locks", "10,40"], "--locks"), (po, ["--intervals", "5"], "--intervals"),
    (po, ["--lock-margin", "-1"], "--lock-margin"), (pw, ["--seconds", "0"], "--seconds"),
    (pw, ["--lock", "15"], "--lock")])
def test_command_lines_refuse_bad_values(mod, argv, word, capsys):
    with pytest.raises(SystemExit) as e:
        mod.main(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert word in err and "Traceback" not in err


def test_the_optimum_held_by_the_profile_lqr_walks_on_the_strike_grid_only(row):
    # The env's default grid meets each step shifted: the LQR on the 10 deg optimum scuffs
    # within 3 s there, and holds it on grid="strike" (docs/studies/2026-12-22-continuous-ceiling.md)
    m = pw.measure(row, seconds=3.0)
    assert m["closed_loop_multiplier"] < 1.0 < m["open_loop_multiplier"]
    assert not m["step_map"]["fell"] and m["step_map"]["distance_to_gait"] < 1e-8
    assert m["env_grid_episode"]["fell"] is not None
    assert m["env_grid_strike"]["fell"] is None
    assert m["env_grid_strike"]["speed"] == pytest.approx(m["gait_speed"], abs=0.01)
