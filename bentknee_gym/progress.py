"""A line of progress on standard error, at most every few seconds, for loops that run for
minutes (the frontier's searches, the climb's jump search): a phase that prints nothing for a
minute looks hung.

    ticker = Ticker("starts", total=49)
    for ...:
        ...
        ticker.tick(note=f"{len(out)} gaits")   # "starts: 12 of 49 (31 s), 40 gaits"
"""

from __future__ import annotations

import sys
import time
from typing import Callable, Optional, TextIO

EVERY_S = 10.0  # issue 24: no phase over ten seconds without a line


class Ticker:
    """Counts the iterations of one phase; tick() prints "WHAT: DONE[ of TOTAL] (ELAPSED s)"
    when `every` seconds have passed since the phase began or since the last line."""

    def __init__(self, what: str, total: Optional[int] = None, *, every: float = EVERY_S,
                 enabled: bool = True, out: Optional[TextIO] = None,
                 clock: Callable[[], float] = time.monotonic):
        self.what, self.total, self.every, self.enabled = what, total, every, enabled
        self.out, self.clock = out, clock
        self.done = 0
        self.t0 = self.last = clock()

    def tick(self, n: int = 1, note: str = "") -> None:
        self.done += n
        now = self.clock()
        if self.enabled and now - self.last >= self.every:
            self.last = now
            of = "" if self.total is None else f" of {self.total}"
            print(f"{self.what}: {self.done}{of} ({now - self.t0:.0f} s)"
                  f"{', ' + note if note else ''}", file=self.out or sys.stderr, flush=True)
