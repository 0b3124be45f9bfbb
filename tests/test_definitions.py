"""Every reported metric against its definition, computed independently (tests/independent.py).

MODEL.md's definitions: step length = distance between successive contact points; period =
time between heel strikes; V = step length / period; eq. 6, P = (1/T) integral |dtheta2 T2| dt
with the torque actually applied; mechanical hip power (1/T) integral |T2 x relative hip rate|;
eq. 7, E = P / (m g V) with m the whole walker's mass; the knee damper dissipates
gamma3 (dtheta3 - dtheta2)^2. A gait is stable when every Floquet multiplier has |lambda| < 1.

The numbers compared here come from StepResult, Gait / Period2Gait and `bentknee gait --json`;
the references from a dense RK4 trajectory (dt = 0.1 ms) through positions and finite
differences, which agree with the simulator's integrated ODE states to about 1e-7 relative
(the trapezoidal rule and the differences, O(dt^2)). The tolerances leave a factor ~20 over that;
a 1% error in any definition is four orders of magnitude outside them.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from bentknee_gym import dynamics as dyn
from bentknee_gym.cli import main as cli_main
from bentknee_gym.gait import find_gait
from bentknee_gym.params import WalkerParams
from bentknee_gym.simulator import AnkleTorque, Walker

from independent import dense_step, energies, walker_mass, world_points

# A near-gait post-impact state of the default walker (alpha = 10 deg, k = 8).
S0 = np.array([-0.19108378, -0.10381731, -0.27835024, 1.24492509, -0.60304749, -1.56524785])
DENSE_DT = 1e-4
REL = 2e-6   # dense reference vs the integrated ODE states (measured ~1e-7, see module doc)


def _torque(profile: AnkleTorque):
    return lambda t: profile.values[int(np.searchsorted(profile.times, t, side="right")) - 1]


def _dense_walk(prm, state, ankle=None, n=1, **step):
    """n steps on the fine RK4 grid: [(StepResult, DenseStep)]."""
    w = Walker(prm, state, method="rk4", dt=DENSE_DT)
    prof = ankle or AnkleTorque()
    out = []
    for _ in range(n):
        r = w.step(ankle=ankle, trajectory=True, **step)
        assert r.fall is None
        out.append((r, dense_step(r.trajectory, prm, step.get("k", prm.k), _torque(prof))))
    return out


CASES = {
    "paper": (dict(), None),
    "round_foot_kick": (dict(foot_radius=0.2, gamma3=0.3), AnkleTorque.pulse(1.0, 0.1, 0.2)),
    "slope_hip_after_lock_ankle": (dict(hip_torque_after_lock=True, slope=2.0, hip_mass=1.0),
                                   AnkleTorque((0.0,), (0.4,))),
}


@pytest.fixture(scope="module", params=list(CASES))
def stepped(request):
    over, ankle = CASES[request.param]
    prm = WalkerParams(**over)
    (r, d), = _dense_walk(prm, S0, ankle)
    return prm, r, d


def test_step_length_period_speed(stepped):
    prm, r, d = stepped
    assert r.period == pytest.approx(d.period, rel=1e-12)
    assert r.step_length == pytest.approx(d.step_length, rel=1e-12)
    assert r.speed == pytest.approx(d.step_length / d.period, rel=1e-12)
    # The strike's contact point is where the next step's support contact starts.
    post = r.trajectory[-1]
    np.testing.assert_allclose(world_points(post, prm)[dyn.PT_CONTACT], d.contact_end,
                               atol=1e-12)
    along = np.array([math.cos(prm.slope_rad), -math.sin(prm.slope_rad)])
    assert r.contact_position == pytest.approx(d.contact_end @ along, abs=1e-12)
    assert r.hip_position == pytest.approx(world_points(r.trajectory[-2], prm)[dyn.PT_HIP] @ along,
                                           abs=1e-12)
    assert r.t_lock == pytest.approx(d.t_lock, abs=1e-12)


def test_min_clearance(stepped):
    """Located on the dense rows to O(dt^2): ~1e-8 m at dt = 0.1 ms."""
    prm, r, d = stepped
    assert d.min_clearance > 0.01
    assert r.min_clearance == pytest.approx(d.min_clearance, abs=1e-7)


def test_input_power_eq6_and_specific_cost_eq7(stepped):
    prm, r, d = stepped
    assert r.input_power == pytest.approx(d.input_power, rel=REL)
    assert r.mechanical_power == pytest.approx(d.mechanical_power, rel=REL)
    # The two powers differ by far more than the tolerance: swapping them cannot pass.
    assert abs(r.mechanical_power / r.input_power - 1.0) > 0.05
    mg = walker_mass(prm) * prm.gravity
    assert r.specific_cost == pytest.approx(d.input_power / (mg * d.speed), rel=REL)


def test_actuator_works(stepped):
    prm, r, d = stepped
    assert r.hip_work == pytest.approx(d.hip_work, rel=REL)
    assert r.hip_work_positive == pytest.approx(d.hip_work_positive, rel=REL)
    scale = max(d.ankle_work, 1e-3)
    assert r.ankle_work == pytest.approx(d.ankle_work, abs=REL * scale)
    assert r.ankle_work_net == pytest.approx(d.ankle_work_net, abs=REL * scale)


def test_knee_damper_loss_is_the_integral_of_gamma3_times_rate_squared(stepped):
    """The energy balance cannot see a wrong damper coefficient (the loss it books scales with
    the torque applied); this integral uses gamma3 from the walker's parameters."""
    prm, r, d = stepped
    assert d.knee_damper_loss > 0.1
    assert r.knee_damper_loss == pytest.approx(d.knee_damper_loss, rel=REL)


def test_impact_losses_from_independent_energies(stepped):
    """Heel strike: kinetic energy just before minus just after (from centre-of-mass speeds);
    knee lock: what the works leave unexplained of the energy change over the step."""
    prm, r, d = stepped
    tr = r.trajectory
    K0, V0 = energies(tr[0], prm)
    K1, V1 = energies(tr[-2], prm)
    K2, V2 = energies(tr[-1], prm)
    assert r.heel_strike_loss == pytest.approx(K1 - K2, rel=1e-7)
    assert V2 == pytest.approx(V1, abs=1e-9)   # positions do not jump at the strike
    works = d.hip_work + d.ankle_work_net - d.knee_damper_loss
    scale = abs(d.hip_work) + abs(d.ankle_work_net) + d.knee_damper_loss
    assert r.knee_lock_loss > 0.1
    assert r.knee_lock_loss == pytest.approx(works - ((K1 + V1) - (K0 + V0)), abs=REL * scale)


# ------------------------------------------------------------------------------------------
# The gait: `bentknee gait --json` and Gait
# ------------------------------------------------------------------------------------------

def test_gait_json_metrics_from_their_definitions(capsys):
    assert cli_main(["gait", "--json"]) == 0
    g = json.loads(capsys.readouterr().out)
    prm = WalkerParams()
    assert g["found"] and g["stable"] == (g["floquet_max"] < 1.0)
    assert g["speed"] == pytest.approx(g["step_length"] / g["period"], rel=1e-12)
    mg = walker_mass(prm) * prm.gravity
    assert g["specific_cost"] == pytest.approx(g["input_power"] / (mg * g["speed"]), rel=1e-12)
    # Walked on the dense grid from the reported state (the map used RK4 at 1 ms: ~1e-8).
    (r, d), = _dense_walk(prm, g["state"])
    for key in ("step_length", "period", "speed", "input_power", "mechanical_power",
                "specific_cost", "knee_damper_loss", "hip_work", "min_clearance", "t_lock"):
        assert g[key] == pytest.approx(getattr(d, key), rel=1e-5), key
    # A fixed point: the hip advances by one step length per step.
    assert d.hip_advance == pytest.approx(d.step_length, rel=1e-6)


def test_stable_means_every_multiplier_inside_the_unit_circle():
    """alpha = 12 deg: stable at k = 8.5 (|lambda|max ~0.937), flip-unstable at k = 8.56
    (lambda ~ -1.0375: just outside, where a loose threshold such as 1.05 would call it
    stable)."""
    for k, lam in ((8.5, 0.9369), (8.56, 1.0375)):
        g = find_gait(WalkerParams(alpha=12.0, k=k))
        assert g.found
        assert g.floquet_max == pytest.approx(lam, abs=2e-4)
        assert g.stable == bool(g.floquet_max < 1.0) == (k == 8.5)
        d = g.as_dict()
        assert d["stable"] == g.stable and d["floquet_max"] == g.floquet_max
        if k == 8.56:
            assert g.flip_unstable
            unstable = g
    # The multiplier seen in a forward walk: a perturbation of the fixed point is multiplied
    # by ~-1.0375 each step once the faster modes (|lambda| <= 0.39) have died out.
    prm = WalkerParams(alpha=12.0, k=8.56)
    w = Walker(prm, unstable.state + 1e-7, method="dopri5", tol=1e-12)
    dev = []
    for _ in range(14):
        dev.append(w.step().state - unstable.state)
    ratio = [float(dev[i + 1] @ dev[i] / (dev[i] @ dev[i])) for i in range(9, 13)]
    assert np.allclose(ratio, -unstable.floquet_max, atol=2e-3), ratio


@pytest.fixture(scope="module")
def straight_leg():
    """alpha = 0, k = 8: the period-1 gait is flip-unstable, the attractor is period-2."""
    g = find_gait(WalkerParams(alpha=0.0))
    assert g.period_doubled
    return g


def test_period2_speed_is_total_length_over_total_time(straight_leg):
    g2 = straight_leg.period2
    d = g2.as_dict()
    # The two steps differ, so any single step's period gives a different speed.
    assert abs(g2.periods[0] - g2.periods[1]) > 1e-3
    assert g2.speed == pytest.approx(sum(g2.step_lengths) / sum(g2.periods), rel=1e-12)
    assert d["speed"] == g2.speed
    assert d["stable"] == bool(d["floquet_max"] < 1.0)
    prm = WalkerParams(alpha=0.0)
    dense = _dense_walk(prm, g2.states[0], n=2)
    T = sum(x.period for _, x in dense)
    L = sum(x.step_length for _, x in dense)
    E_in = sum(x.input_power * x.period for _, x in dense)
    assert g2.speed == pytest.approx(L / T, rel=1e-5)
    assert g2.input_power == pytest.approx(E_in / T, rel=1e-5)
    mg = walker_mass(prm) * prm.gravity
    assert g2.specific_cost == pytest.approx(E_in / T / (mg * L / T), rel=1e-5)


def test_period2_speed_against_the_hip_of_a_forward_walk(straight_leg):
    prm = WalkerParams(alpha=0.0)
    w = Walker(prm, straight_leg.state + 1e-4)
    for _ in range(78):
        assert w.step().fall is None
    rows = [w.step(trajectory=True).trajectory for _ in range(2)]
    hip0 = world_points(rows[0][0], prm)[dyn.PT_HIP, 0]
    hip1 = world_points(rows[1][-2], prm)[dyn.PT_HIP, 0]
    elapsed = rows[1][-2, 0] - rows[0][0, 0]
    assert (hip1 - hip0) / elapsed == pytest.approx(straight_leg.period2.speed, rel=1e-6)


# ------------------------------------------------------------------------------------------
# Uneven ground: Walker.step(delta=...)
# ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("delta", [0.005, -0.01])
def test_step_onto_raised_or_lowered_ground(delta):
    """The foot lands at height delta, the next step stands there, the hip does not jump, the
    strike only removes kinetic energy (heel_strike_loss of it), and over the step the energy
    changes by the works."""
    prm = WalkerParams()
    w = Walker(prm, S0, method="rk4", dt=DENSE_DT)
    r = w.step(delta=delta, trajectory=True)
    flat = Walker(prm, S0, method="rk4", dt=DENSE_DT).step()
    assert r.fall is None
    # Landing higher ends the step sooner; lower, later.
    assert (r.period - flat.period) * delta < 0 and abs(r.period - flat.period) > 1e-3
    tr = r.trajectory
    pre, post = world_points(tr[-2], prm), world_points(tr[-1], prm)
    assert pre[dyn.PT_SW_LOW, 1] == pytest.approx(delta, abs=1e-12)
    assert post[dyn.PT_CONTACT, 1] == pytest.approx(delta, abs=1e-12)
    np.testing.assert_allclose(post[dyn.PT_HIP], pre[dyn.PT_HIP], atol=1e-12)
    # The new support leg is the old swing leg: its tip where the swing tip was.
    np.testing.assert_allclose(post[dyn.PT_SUP_TIP], pre[dyn.PT_SW_TIP], atol=1e-12)
    K1, V1 = energies(tr[-2], prm)
    K2, V2 = energies(tr[-1], prm)
    assert V2 == pytest.approx(V1, abs=1e-9)
    assert r.heel_strike_loss > 0.1
    assert r.heel_strike_loss == pytest.approx(K1 - K2, rel=1e-7)
    d = dense_step(tr, prm, prm.k)
    K0, V0 = energies(tr[0], prm)
    assert (K1 + V1) - (K0 + V0) == pytest.approx(
        d.hip_work - d.knee_damper_loss - r.knee_lock_loss, abs=1e-5)
    # The next step walks from the raised ground on (its frame stands at delta).
    r2 = w.step(trajectory=True)
    assert r2.fall is None
    assert world_points(r2.trajectory[0], prm)[dyn.PT_CONTACT, 1] == pytest.approx(delta,
                                                                                   abs=1e-12)
    assert world_points(r2.trajectory[-2], prm)[dyn.PT_SW_LOW, 1] == pytest.approx(delta,
                                                                                     abs=1e-12)
