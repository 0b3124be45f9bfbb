"""bentknee_gym.progress.Ticker: the long searches' lines of progress (issue 24: no phase over
ten seconds without output)."""

from __future__ import annotations

import io

from bentknee_gym.progress import EVERY_S, Ticker


def test_a_line_once_every_interval_with_the_count_and_the_elapsed_time():
    times = iter([0.0, 5.0, 11.0, 15.0, 22.0, 23.0])
    out = io.StringIO()
    t = Ticker("starts", total=9, out=out, clock=lambda: next(times))  # t0 = 0
    for note in ("a", "b", "c", "d", "e"):
        t.tick(note=note)
    assert out.getvalue().splitlines() == ["starts: 2 of 9 (11 s), b", "starts: 4 of 9 (22 s), d"]
    assert EVERY_S == 10.0


def test_disabled_or_quick_phases_print_nothing():
    out = io.StringIO()
    t = Ticker("x", out=out, enabled=False, every=0.0)
    t.tick(5)
    quick = Ticker("y", out=out)  # the real clock: far less than ten seconds pass
    quick.tick()
    assert out.getvalue() == "" and t.done == 5


def test_the_frontier_search_counts_its_gait_solves_aloud(capsys):
    """GaitOracle(verbose=True), as agents.controllers.frontier.search makes it, reports its
    solves (each stage of the search runs for minutes of them); verbose=False stays quiet."""
    from agents.controllers import frontier as fr

    loud, quiet = fr.GaitOracle(verbose=True), fr.GaitOracle(env=None)
    loud.ticker.every = quiet.ticker.every = 0.0
    for o in (loud, quiet):
        o.solve(fr._action_of(o.env, 8.0, 10.0, 0.0, 0.15, 0.4))
    err = capsys.readouterr().err.splitlines()  # a cold cache's compile notice aside
    assert [x for x in err if "frontier" in x] == ["frontier: gait solves: 1 (0 s), 0 gaits found"]
