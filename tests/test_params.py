"""WalkerParams: validation with messages that name the field, the paper's defaults, frozen."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from bentknee_gym import params as P
from bentknee_gym.params import WalkerParams

NUMERIC = ["thigh_length", "shank_length", "thigh_mass", "shank_mass", "thigh_com", "shank_com",
           "thigh_inertia", "shank_inertia", "hip_mass", "gravity", "slope", "k", "gamma3",
           "alpha", "foot_radius", "hip_min_height", "step_timeout", "backward_limit", "friction"]


def test_every_field_is_covered():
    assert set(WalkerParams.field_names()) == set(NUMERIC) | {"hip_torque_after_lock", "knees",
                                                            "foot_geometry", "foot_impact", "contact"}


@pytest.mark.parametrize("name", NUMERIC)
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_rejected(name, bad):
    with pytest.raises(ValueError, match=name):
        WalkerParams(**{name: bad})


@pytest.mark.parametrize("name", NUMERIC)
@pytest.mark.parametrize("bad", ["0.4", None, True, [0.4]])
def test_non_numbers_rejected(name, bad):
    # One line naming the field and its valid range, as for a number out of range.
    with pytest.raises(ValueError, match=rf"^{name} must be a finite number in [\[(].*, got "):
        WalkerParams(**{name: bad})


def test_walker_fields_and_env_arguments_share_one_validator():
    """An environment's argument and a walker field out of range read the same way, and
    gym.make passes a walker field's error through unchanged."""
    import gymnasium as gym

    import bentknee_gym  # noqa: F401  (registers the environments)

    with pytest.raises(ValueError) as field:
        WalkerParams(alpha=31.0)
    assert str(field.value) == "alpha must be a finite number in [0, 30] degrees, got 31.0"
    with pytest.raises(ValueError) as via_env:
        gym.make("BentKneeWalker-v0", alpha=31.0)
    assert str(via_env.value) == str(field.value)
    with pytest.raises(ValueError) as arg:
        gym.make("BentKneeWalker-v0", reset_noise_scale=0.6)
    assert str(arg.value) == "reset_noise_scale must be a finite number in [0, 0.5], got 0.6"


@pytest.mark.parametrize("name", ["thigh_mass", "shank_mass", "thigh_inertia", "shank_inertia",
                                  "hip_mass", "gamma3"])
def test_negative_mass_inertia_damping_rejected(name):
    with pytest.raises(ValueError, match=name):
        WalkerParams(**{name: -1e-9})
    with pytest.raises(ValueError, match=name):
        WalkerParams(**{name: -1.0})


@pytest.mark.parametrize("name", ["thigh_length", "shank_length"])
@pytest.mark.parametrize("bad", [0.0, -0.1])
def test_non_positive_length_rejected(name, bad):
    with pytest.raises(ValueError, match=name):
        WalkerParams(**{name: bad})


@pytest.mark.parametrize("bad", [-1e-9, -5.0, 30.000001, 45.0])
def test_alpha_outside_0_30_rejected(bad):
    with pytest.raises(ValueError, match="alpha"):
        WalkerParams(alpha=bad)


@pytest.mark.parametrize("ok", [0.0, 17.0, 30.0])
def test_alpha_range_inclusive(ok):
    assert WalkerParams(alpha=ok).alpha_rad == pytest.approx(math.radians(ok))


def test_negative_foot_radius_rejected():
    with pytest.raises(ValueError, match="foot_radius"):
        WalkerParams(foot_radius=-0.01)
    assert WalkerParams(foot_radius=0.0).foot_radius == 0.0


@pytest.mark.parametrize("name, length", [("thigh_com", "thigh_length"),
                                          ("shank_com", "shank_length")])
def test_com_outside_link_rejected(name, length):
    with pytest.raises(ValueError, match=name):
        WalkerParams(**{name: -0.01})
    with pytest.raises(ValueError, match=name):
        WalkerParams(**{name: 0.4000001})
    # Relative to the field's own length, and both ends allowed.
    with pytest.raises(ValueError, match=name):
        WalkerParams(**{length: 0.3, name: 0.31})
    WalkerParams(**{length: 0.3, name: 0.3})
    WalkerParams(**{name: 0.0})


@pytest.mark.parametrize("bad", ["bent", "Free", "", None, 1])
def test_unknown_knee_mode_rejected(bad):
    with pytest.raises(ValueError, match="knees"):
        WalkerParams(knees=bad)


def test_hip_torque_after_lock_must_be_bool():
    with pytest.raises(ValueError, match="hip_torque_after_lock"):
        WalkerParams(hip_torque_after_lock="yes")
    with pytest.raises(ValueError, match="hip_torque_after_lock"):
        WalkerParams(hip_torque_after_lock=1)


def test_free_knee_needs_shank_mass_or_inertia():
    with pytest.raises(ValueError, match="shank_mass"):
        WalkerParams(shank_mass=0.0, shank_inertia=0.0)
    with pytest.raises(ValueError, match="shank_inertia"):
        WalkerParams(shank_mass=0.0, shank_inertia=0.0)
    # Either alone is enough, and a rigid (locked-knee) leg needs neither.
    WalkerParams(shank_mass=0.0)
    WalkerParams(shank_inertia=0.0)
    WalkerParams(shank_mass=0.0, shank_inertia=0.0, knees="locked")


def test_massless_walker_rejected():
    with pytest.raises(ValueError, match="mass"):
        WalkerParams(thigh_mass=0.0, shank_mass=0.0, hip_mass=0.0, knees="locked")


def test_defaults_are_table_1():
    p = WalkerParams()
    assert (p.thigh_length, p.shank_length) == (0.4, 0.4)
    assert (p.thigh_mass, p.shank_mass) == (2.0, 2.0)
    assert (p.thigh_com, p.shank_com) == (0.2, 0.2)
    assert (p.thigh_inertia, p.shank_inertia) == (0.027, 0.027)
    assert p.gravity == 9.81
    assert p.gamma3 == 0.15
    assert p.k == 8.0 and p.alpha == 10.0
    assert p.foot_radius == 0.0 and p.slope == 0.0 and p.hip_mass == 0.0
    assert p.hip_torque_after_lock is False and p.knees == "free"
    assert p.total_mass == 8.0 and p.leg_length == pytest.approx(0.8)


def test_frozen():
    p = WalkerParams()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.k = 4.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.knees = "locked"
    assert p.k == 8.0


def test_replace_revalidates():
    p = WalkerParams()
    q = p.replace(k=4.6, alpha=12.0)
    assert (q.k, q.alpha, q.thigh_mass) == (4.6, 12.0, 2.0)
    assert p.k == 8.0                                        # the original is untouched
    with pytest.raises(ValueError, match="thigh_mass"):
        p.replace(thigh_mass=-1.0)
    with pytest.raises(ValueError, match="alpha"):
        p.replace(alpha=31.0)
    with pytest.raises(ValueError, match="thigh_com"):      # a cross-field check
        p.replace(thigh_length=0.1)
    with pytest.raises(ValueError, match="knees"):
        p.replace(knees="rigid")
    with pytest.raises(ValueError, match="shank_mass"):
        p.replace(shank_mass=0.0, shank_inertia=0.0)


def test_to_array_layout():
    p = WalkerParams(thigh_length=0.45, shank_length=0.35, thigh_mass=2.5, shank_mass=1.5,
                     thigh_com=0.2, shank_com=0.1, thigh_inertia=0.03, shank_inertia=0.02,
                     hip_mass=1.2, gravity=9.8, slope=3.0, foot_radius=0.25, gamma3=0.2,
                     hip_torque_after_lock=True, knees="locked", hip_min_height=0.4,
                     step_timeout=3.0, backward_limit=0.3, contact="unilateral", friction=0.7)
    a = p.to_array()
    assert a.shape == (P.N_PARAMS,) and a.dtype == np.float64
    expect = {P.P_LT: 0.45, P.P_LS: 0.35, P.P_MT: 2.5, P.P_MS: 1.5, P.P_AT: 0.2, P.P_AS: 0.1,
              P.P_IT: 0.03, P.P_IS: 0.02, P.P_MH: 1.2, P.P_G: 9.8, P.P_SLOPE: math.radians(3.0),
              P.P_R: 0.25, P.P_GAMMA3: 0.2, P.P_HIP_AFTER_LOCK: 1.0, P.P_KNEES_LOCKED: 1.0,
              P.P_HIP_MIN: 0.4 * 0.8, P.P_STEP_TIMEOUT: 3.0, P.P_BACKWARD: 0.3 * 0.8,
              P.P_FOOT_PAR: 0.35 - 0.25, P.P_FOOT_PERP: 0.0, P.P_IMPACT_TIP: 0.0,
              P.P_UNILATERAL: 1.0, P.P_FRICTION: 0.7}
    assert sorted(expect) == list(range(P.N_PARAMS))
    for i, v in expect.items():
        assert a[i] == pytest.approx(v, rel=1e-15), i
