"""Gaits: the paper's stated results, a classic walker, Newton and its continuation.

Tolerances are what a careful model of the paper's walker can be held to: the paper reads its
numbers off plots, to two digits (docs/simulator.md compares them).
"""

import dataclasses
import math

import numpy as np
import pytest

from bentknee_gym import Walker, WalkerParams, find_gait
from bentknee_gym.gait import double_support_state


def _rel(a, b):
    return abs(a - b) / abs(b)


@pytest.fixture(scope="module")
def gaits(paper_gait):
    return {a: paper_gait if a == 10.0 else find_gait(WalkerParams(alpha=a))
            for a in (0.0, 5.0, 10.0, 15.0)}


def test_gait_is_a_fixed_point(gaits):
    g = gaits[10.0]
    assert g.found and g.residual < 1e-10
    # An independent check with the other integrator: walking from the gait stays on it.
    w = Walker(WalkerParams(), g.state, method="dopri5", tol=1e-11)
    for _ in range(3):
        r = w.step()
    np.testing.assert_allclose(r.state, g.state, atol=1e-7)


def test_paper_alpha_10(gaits):
    g = gaits[10.0]
    assert g.stable and g.floquet_max < 1
    assert _rel(g.step_length, 0.31) < 0.03
    assert _rel(g.speed, 0.50) < 0.03
    assert 0.58 < g.period < 0.64  # "a little below 0.64 s"


def test_paper_alpha_0_is_flip_unstable_with_a_period_2_attractor(gaits):
    g = gaits[0.0]
    assert _rel(g.step_length, 0.18) < 0.05
    assert _rel(g.period, 0.64) < 0.05
    assert _rel(g.speed, 0.28) < 0.05
    assert not g.stable and g.flip_unstable
    assert g.period_doubled and g.period2.stable
    assert abs(g.period2.step_lengths[0] - g.period2.step_lengths[1]) > 0.01
    # The attractor a forward simulation settles on is that period-2 gait.
    w = Walker(WalkerParams(alpha=0.0), g.state + 1e-4)
    lengths = [w.step().step_length for _ in range(80)][-2:]
    assert sorted(lengths) == pytest.approx(sorted(g.period2.step_lengths), abs=1e-6)


def test_paper_trends_over_alpha(gaits):
    """Fig. 5: as alpha grows the step grows, the period shrinks and P grows."""
    alphas = (0.0, 5.0, 10.0, 15.0)
    steps = [gaits[a].step_length for a in alphas]
    periods = [gaits[a].period for a in alphas]
    power = [gaits[a].input_power for a in alphas]
    assert all(np.diff(steps) > 0)
    assert all(np.diff(periods) < 0)
    assert all(np.diff(power) > 0)


def test_paper_gain_needed_at_alpha_12():
    """The paper: alpha = 12 deg needs k = 7; here it walks stably for about 7 <= k <= 8.5."""
    for k in (7.2, 8.0):
        assert find_gait(WalkerParams(alpha=12.0, k=k)).stable
    g = find_gait(WalkerParams(alpha=12.0, k=9.5))
    assert not (g.found and g.stable)


def _simplest_walker(beta):
    return WalkerParams(thigh_length=0.5, shank_length=0.5, thigh_mass=0.0, shank_mass=beta,
                        thigh_com=0.25, shank_com=0.5, thigh_inertia=0.0, shank_inertia=0.0,
                        hip_mass=1.0, gravity=1.0, slope=math.degrees(0.009), k=0.0,
                        gamma3=0.0, alpha=0.0, knees="locked")


@pytest.mark.parametrize("beta", [1e-5, 1e-6])
def test_garcia_simplest_walker(beta):
    """Garcia et al. 1998: rigid massless legs, point masses at hip and feet, g = l = 1,
    slope 0.009 rad. Angles there are from the slope normal: ours (from the vertical) minus the
    slope."""
    p = _simplest_walker(beta)
    gamma = 0.009
    guess = double_support_state(p, -0.2 + gamma, rates=(0.2, 0.0, 0.0))
    g = find_gait(p, guess=guess)
    assert g.found and g.stable
    assert -(g.state[0] - gamma) == pytest.approx(0.2003109, abs=1e-4 * (beta / 1e-5) + 2e-7)
    assert g.step_length == pytest.approx(2 * math.sin(0.2003109), abs=1e-4)
    assert g.period == pytest.approx(3.8825, abs=1e-4)
    # Garcia's dtheta = -0.1998325 at the start of the step (sign: his theta falls).
    assert g.state[3] == pytest.approx(0.1998325, abs=1e-5)
    pair = [z for z in g.floquet if abs(z.imag) > 1e-3]
    assert len(pair) == 2
    # Published -0.1912 +- 0.5563i (a finite-difference Jacobian); ours, converged under both
    # integrators and two difference steps, is -0.19010 +- 0.55760i (see README).
    z = pair[0]
    assert abs(z.real - (-0.1912)) < 2e-3 and abs(abs(z.imag) - 0.5563) < 2e-3
    assert abs(z.real - (-0.19010)) < 1e-4 and abs(abs(z.imag) - 0.55760) < 2e-4


def test_garcia_multipliers_converged():
    p = _simplest_walker(1e-6)
    guess = double_support_state(p, -0.2 + 0.009, rates=(0.2, 0.0, 0.0))
    a = find_gait(p, guess=guess, method="rk4", dt=1e-3)
    b = find_gait(p, guess=guess, method="dopri5", tol=1e-12)
    za = max(a.floquet, key=lambda z: z.imag)
    zb = max(b.floquet, key=lambda z: z.imag)
    assert abs(za - zb) < 1e-5


def test_continuation_reaches_a_far_walker():
    """A walker whose gait a plain start misses, reached by continuation from the default."""
    p = WalkerParams(hip_mass=4.0)
    assert not find_gait(p, continuation=False).found
    g = find_gait(p)
    assert g.found and g.continued
    w = Walker(p, g.state)
    r = w.step()
    np.testing.assert_allclose(r.state, g.state, atol=1e-6)


def test_gait_json_has_the_documented_keys(gaits):
    d = gaits[0.0].as_dict()
    for k in ("found", "stable", "floquet_max", "period_doubled", "step_length", "period",
              "speed", "input_power", "mechanical_power", "specific_cost", "min_clearance"):
        assert k in d
    assert d["period2"]["stable"] is True


def test_metrics_are_real_attributes_read_from_the_step(gaits):
    """Every metric key is declared on Gait (visible to readers and type checkers), reads the
    fixed point's step, is NaN without one, and nothing else is invented."""
    from bentknee_gym import StepResult
    from bentknee_gym.gait import METRIC_KEYS, Gait

    assert not hasattr(Gait, "__getattr__")
    assert len(METRIC_KEYS) == 19 and set(METRIC_KEYS) <= {
        f.name for f in dataclasses.fields(StepResult)}
    g = gaits[10.0]
    for k in METRIC_KEYS:
        assert k in dir(g)
        assert getattr(g, k) == getattr(g.step, k) or (math.isnan(getattr(g, k))
                                                       and math.isnan(getattr(g.step, k)))
    lost = dataclasses.replace(g, step=None)
    assert all(math.isnan(getattr(lost, k)) for k in METRIC_KEYS)
    with pytest.raises(AttributeError):
        g.sped  # noqa: B018  (a misspelt metric is an error, not a NaN)
