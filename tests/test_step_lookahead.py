"""agents.controllers.step_lookahead: the two-step lookahead on the nominal step map."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture(scope="module")
def lookahead():
    from agents.controllers.step_lookahead import StepLookahead

    return StepLookahead()


def test_on_its_top_gait_the_lookahead_keeps_the_gaits_action(lookahead):
    """At the target gait's own state the cost is zero at the gait's action: the controller
    stays there (Gauss-Newton finds nothing better), and the step lands back on the gait."""
    from agents.controllers.gait_chain_lqr import step_map

    a = lookahead.action(lookahead.x_top)
    np.testing.assert_allclose(a, lookahead.a_top, atol=2e-3)
    x1, fell = step_map(lookahead.model, lookahead.x_top, a)
    assert not fell and np.max(np.abs(x1 - lookahead.x_top)) < 5e-3
    assert np.array_equal(lookahead.action(lookahead.x_top), a)  # deterministic


def test_it_walks_through_pushes_that_fell_the_linear_law(lookahead):
    """Pushes of 0.4 N s once a second (tuning episodes 20000-20002): the linear feedback
    along gaits falls in each, the lookahead, which starts from the same law's action, in none,
    and nominally it walks at its top's speed less the climb."""
    from agents.controllers.gait_chain_lqr import feedback_baseline
    from agents.evaluation import episodes as ev
    from agents.evaluation.conditions import condition, nominal

    push = condition("push", 0.4)
    law = ev.evaluate(feedback_baseline("common"), push, 3, 20000)["summary"]
    mine = ev.evaluate(lookahead, push, 3, 20000)["summary"]
    assert law["success_rate"] == 0.0 and mine["success_rate"] == 1.0
    nom = ev.evaluate(lookahead, nominal(), 2, 20000)["summary"]
    assert nom["success_rate"] == 1.0
    assert lookahead.top_speed - 0.06 < nom["speed_mean"] < lookahead.top_speed


def test_a_top_outside_the_chains_last_link_is_refused():
    from agents.controllers.step_lookahead import StepLookahead

    with pytest.raises(ValueError, match=r"top_lock must be in \[0\.88\d\d, 0\.9850\]"):
        StepLookahead(top_lock=0.5)


def test_the_clone_takes_the_lookahead_as_teacher_and_labels_each_state_once():
    """CloneFeedback's teacher option: bad names and a top_lock for the lookahead are refused;
    its labeller asks the teacher once per distinct observation, batch or single."""
    from agents.learning.clones import CloneFeedback, _Labelled

    with pytest.raises(ValueError, match="teacher must be one of feedback, lookahead"):
        CloneFeedback(teacher="mpc")
    with pytest.raises(ValueError, match="top_lock is the linear feedback's"):
        CloneFeedback(teacher="lookahead", top_lock=0.9)

    calls = []

    class Teacher:
        def action(self, x):
            calls.append(x.copy())
            return np.full(5, float(x.sum()))

    lab = _Labelled(Teacher())
    X = np.arange(21, dtype=np.float32).reshape(3, 7)
    first = lab.action(X[0])
    both = lab.action(X.astype(np.float64))
    assert len(calls) == 3 and np.array_equal(both[0], first)
    np.testing.assert_array_equal(both[:, 0], X.sum(axis=1))


def test_the_fronts_tops_are_faster_than_the_default_and_ordered_by_lock(lookahead):
    """The benchmark's robustness-only lookahead rows: each top a gait of the chain's last link
    faster than the default's (1.186 m/s), in the order of its lock angle, with the kick at the
    box's face (the fact their docstring states)."""
    from agents.controllers.step_lookahead import FRONT_TOPS, top_gait

    speeds = []
    for t in FRONT_TOPS:
        _, a, v = top_gait(lookahead.chain, t)
        assert a[1] == pytest.approx(t) and a[2] == pytest.approx(1.0)
        speeds.append(v)
    assert lookahead.top_speed < speeds[0] and np.all(np.diff(speeds) > 0)
    assert 1.19 < speeds[0] and speeds[-1] < 1.25
