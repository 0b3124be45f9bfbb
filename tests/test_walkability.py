"""Walkability by forward simulation (sweep.walk_point), the criterion the paper's Fig. 6 most
likely used, against the fixed-point criterion of the gait finder."""

from __future__ import annotations

import pytest

from bentknee_gym.figures import RATIO_REFERENCE, length_share_params, walkable_counts
from bentknee_gym.gait import find_gait
from bentknee_gym.params import WalkerParams
from bentknee_gym.sweep import WALK_SECONDS, walk_point, walk_points


def _walk(prm, seconds=WALK_SECONDS, start=None):
    return walk_point(walk_points([prm], seconds, start=start)[0])


def test_a_walker_started_on_its_stable_gait_walks_on_it():
    """Table 1 at alpha = 10 deg, k = 8: the standard start is its own gait, so it walks and
    its walk's means are the gait's."""
    prm = WalkerParams()
    g = find_gait(prm)
    assert g.found and g.stable
    rec = _walk(prm, 10.0)
    assert rec["walks"] and rec["fall"] is None and rec["t_walked"] >= 10.0
    assert rec["steps"] >= 10.0 / g.period - 1
    assert rec["speed"] == pytest.approx(g.speed, rel=1e-5)
    assert rec["step_length"] == pytest.approx(g.step_length, rel=1e-5)
    assert rec["step_length_spread"] < 1e-6


def test_a_walker_too_weak_to_walk_falls():
    """k = 3 at alpha = 15 deg, started from the k = 8 gait: the walk ends in a named fall
    within a few seconds."""
    prm = RATIO_REFERENCE.replace(k=3.0)
    start = (RATIO_REFERENCE, find_gait(RATIO_REFERENCE).state)
    rec = _walk(prm, start=start)
    assert not rec["walks"]
    assert rec["fall"] in ("scuff", "strike_behind", "backward", "hip_low", "timeout")
    assert 0.0 < rec["t_walked"] < WALK_SECONDS
    assert "speed" not in rec


def test_a_stable_gait_need_not_be_walkable_from_the_start():
    """The two criteria differ: the alpha = 15 deg walker has a stable gait at k = 8 but,
    started from the Table-1 walker's gait (alpha = 10 deg), falls within a second."""
    prm = RATIO_REFERENCE
    g = find_gait(prm)
    assert g.found and g.stable
    rec = _walk(prm, start=None)
    assert not rec["walks"] and rec["t_walked"] < 2.0
    assert _walk(prm, start=(prm, g.state))["walks"]


def test_invalid_walker_is_not_walkable():
    pt = walk_points([length_share_params(0.5)], 1.0)[0]
    pt["params"]["thigh_length"] = -1.0
    rec = walk_point(pt)
    assert rec["valid"] is False and rec["walks"] is False and "thigh_length" in rec["message"]


@pytest.mark.parametrize("bad", [0.0, -1.0, float("inf"), float("nan"), True, "10"])
def test_seconds_validated(bad):
    with pytest.raises(ValueError, match="seconds"):
        walk_points([WalkerParams()], bad)


def test_walkable_counts():
    ratios, ks = [0.3, 0.5], [7.0, 8.0, 9.0]
    recs = [{"found": True, "stable": True}, {"found": False}, {"found": True, "stable": False,
                                                                "p2_found": True,
                                                                "p2_stable": True},
            {"found": True, "stable": False}, {"found": True, "stable": True}, {"found": False}]
    extra = [{"walk_walks": w, "walk_table1_walks": w1}
             for w, w1 in zip((True, False, False, True, True, True),
                              (False, False, False, False, True, False))]
    assert walkable_counts(ratios, ks, recs, extra) == {"fixed point": [2, 1],
                                                        "forward walk": [1, 3],
                                                        "forward walk, Table-1 start": [0, 1]}
