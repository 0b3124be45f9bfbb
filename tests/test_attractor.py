"""find_gait returns the gait the walker walks: the attractor-first search and Gait.gaits.

The classic compass gait (Goswami et al.: hip mass 10 kg, 5 kg legs of 1 m with their mass at
the middle, slope 3 deg) has two period-1 gaits: a stable one with the longer step and period
and an unstable short one. Newton from the plain start alone finds the unstable one."""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from bentknee_gym import Walker, WalkerParams, find_gait
from bentknee_gym.gait import StepMap, _select, initial_guess
from bentknee_gym.simulator import StepResult

COMPASS = dict(knees="locked", hip_mass=10.0, thigh_mass=0.0, shank_mass=5.0, thigh_length=0.5,
               shank_length=0.5, thigh_com=0.25, shank_com=0.0, thigh_inertia=0.0,
               shank_inertia=0.0, gravity=9.81, slope=3.0080, k=0.0, gamma3=0.0, alpha=0.0,
               foot_radius=0.0)


@pytest.fixture(scope="module")
def compass():
    p = WalkerParams(**COMPASS)
    return p, find_gait(p)


def test_both_compass_gaits_found_and_told_apart(compass):
    p, g = compass
    assert g.found and g.stable and g.floquet_max < 1.0
    assert len(g.gaits) == 2 and sum(e is g for e in g.gaits) == 1
    other = next(e for e in g.gaits if e is not g)
    assert not other.stable and 4.0 < other.floquet_max < 4.6   # the "about 4.3"
    assert g.period > other.period + 0.1 and g.step_length > other.step_length + 0.01
    assert np.max(np.abs(g.state - other.state)) > 0.05
    # Newton from the plain start alone gives the unstable one (what the issue saw) ...
    near = find_gait(p, select="nearest")
    assert near.found and not near.stable
    np.testing.assert_allclose(near.state, other.state, atol=1e-8)
    # ... and from the guess the stable one.
    pinned = find_gait(p, guess=[-0.27, -0.27, -0.27, 1.1, 0, 0])
    np.testing.assert_allclose(pinned.state, g.state, atol=1e-8)


def test_primary_is_where_an_independent_walk_settles(compass):
    """DOPRI5 (not the search's RK4 map) from the search's start walks onto the primary gait."""
    p, g = compass
    w = Walker(p, initial_guess(p), method="dopri5", tol=1e-11)
    for _ in range(80):
        r = w.step()
        assert r.fall is None
    np.testing.assert_allclose(r.state, g.state, atol=1e-6)


def test_unstable_multiplier_is_the_growth_of_a_perturbation(compass):
    """The unstable gait's largest multiplier, checked by walking a small perturbation along
    its eigenvector one step with the other integrator."""
    p, g = compass
    other = next(e for e in g.gaits if e is not g)
    smap = StepMap(p, method="dopri5", tol=1e-12)
    x = smap.to_x(other.state)
    J = np.empty((4, 4))
    for j in range(4):
        d = np.zeros(4)
        d[j] = 1e-6
        J[:, j] = (smap(x + d)[0] - smap(x - d)[0]) / 2e-6
    vals, vecs = np.linalg.eig(J)
    i = int(np.argmax(np.abs(vals)))
    v = np.real(vecs[:, i]) / np.linalg.norm(np.real(vecs[:, i]))
    growth = np.linalg.norm(smap(x + 1e-5 * v)[0] - x) / 1e-5
    assert growth == pytest.approx(other.floquet_max, rel=2e-3)


@pytest.mark.parametrize("alpha", [10.0, 0.0])
def test_paper_walkers_same_gait_either_way(alpha):
    p = WalkerParams(alpha=alpha)
    a, b = find_gait(p), find_gait(p, select="nearest")
    np.testing.assert_allclose(a.state, b.state, atol=1e-9)
    assert a.period_doubled == b.period_doubled


def _fake(speed, mult, state):
    s = StepResult(state=None, step_length=speed, period=1.0, speed=speed)
    from bentknee_gym.gait import Gait
    return Gait(params=WalkerParams(), found=True, state=np.array(state, float),
                floquet=np.array([mult + 0j]), stable=abs(mult) < 1, step=s)


def test_select_rule():
    """The fastest stable gait, else the unstable gait nearest the start."""
    gs = [_fake(0.3, 0.5, [0.0]), _fake(0.9, 2.0, [0.1]), _fake(0.5, 0.8, [0.2])]
    jac = {id(g): (g.state, None) for g in gs}
    assert _select(gs, jac, None, np.array([0.0]), period2=False) is gs[2]
    un = [_fake(0.3, 2.0, [0.0]), _fake(0.9, 3.0, [0.1])]
    jac = {id(g): (g.state, None) for g in un}
    assert _select(un, jac, None, np.array([0.09]), period2=False) is un[1]


def test_select_validated():
    with pytest.raises(ValueError, match="select must be one of"):
        find_gait(WalkerParams(), select="best")


def _cli(*args):
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy"}
    return subprocess.run([sys.executable, "-m", "bentknee_gym", *args], capture_output=True,
                          text=True, timeout=300, env=env)


def test_cli_primary_is_the_stable_compass_gait():
    args = ["gait", "--json"]
    for k, v in COMPASS.items():
        args += ["--" + k.replace("_", "-"), str(v)]
    r = _cli(*args)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["stable"] and d["floquet_max"] < 1.0
    assert len(d["gaits"]) == 2 and [e["primary"] for e in d["gaits"]].count(True) == 1
    other = next(e for e in d["gaits"] if not e["primary"])
    assert not other["stable"] and math.isclose(other["floquet_max"], 4.3, rel_tol=0.05)
    assert _cli("gait", "--select", "best").returncode == 2
