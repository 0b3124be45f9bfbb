"""scripts/push_margin.py: falls in a push's own step, which no per-step decision can prevent
(docs/studies/2026-12-22-worst-condition.md)."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import load_script

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def pm():
    return load_script("push_margin")


@pytest.fixture(scope="module")
def chain(pm):
    from agents.evaluation import episodes as ev
    from agents.evaluation.conditions import nominal

    env = ev.env_for(nominal())
    return env, list(pm.chain_gaits(env))


def test_the_top_gait_falls_in_the_step_of_a_forward_push_a_slower_one_never(pm, chain):
    """The chain's top (1.30 m/s, its kick saturated) falls before the next heel strike after
    some forward pushes of up to 0.4 N s and after no backward one; gait 18 (1.11 m/s)
    survives every push of the grid in its own step."""
    env, gaits = chain
    top = pm.same_step_falls(env, gaits[-1][1], gaits[-1][2], times=6, impulses=2)
    slow = pm.same_step_falls(env, gaits[18][1], gaits[18][2], times=6, impulses=2)
    assert top["forward"] > 0.1 and top["backward"] == 0.0
    assert top["fall"] == pytest.approx((top["forward"] + top["backward"]) / 2)
    assert top["episode_bound"] < 0.5
    assert slow["fall"] == 0.0 and slow["episode_bound"] == 1.0
    assert gaits[-1][3] > 1.3 and gaits[18][3] == pytest.approx(1.106, abs=0.01)


def test_a_vanishing_push_is_no_push(pm, chain, monkeypatch):
    """Pushes of 1e-9 N s at the top gait: the step ends as the unpushed one, no fall."""
    env, gaits = chain
    monkeypatch.setattr(pm, "PUSH", 1e-9)
    r = pm.same_step_falls(env, gaits[-1][1], gaits[-1][2], times=4, impulses=1)
    assert r["fall"] == 0.0 and r["period"] > 0.4


def test_bad_counts_are_one_line_exit_2(pm, capsys):
    with pytest.raises(SystemExit) as e:
        pm.main(["--chain", "--times", "0"])
    assert e.value.code == 2
    assert "--times must be an integer in [1, 1000], got 0" in capsys.readouterr().err
