"""Sending on a recorded timeline: each send at its due time after the replay's start, scaled
by 1/rate, on the monotonic clock.

Every due time is counted from the start, never from the previous send, so that a late send
(a busy machine, a subscriber that makes a put wait) costs that send its time, not every
later one: the replayed timeline does not drift. A recording's first instant is a stretch
collapsed to one bench time (a run's boot, hundreds of SDO exchanges, is all at bench time
0): a replay sends it as fast as it can, then restarts the timeline from there
(:meth:`Pacer.restart`). A wait sleeps until ``spin`` before its due time (a sleep overshoots
by tens of µs on a loaded virtual machine), then spins on the clock.
"""

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass

_NS_PER_S = 1_000_000_000
#: How long before its due time a wait stops sleeping and spins, ns: short, as a spin takes CPU
#: that a subscriber on the same 2-core machine (a recorder) needs to keep up, and a put then
#: waits for it (benchmarks/replay.py: drift p50 0.06 ms, p99 1.4 ms at 50 µs).
DEFAULT_SPIN_NS = 50_000
#: The longest single sleep, s: a stop request is noticed within it during a long gap.
_SLEEP_SLICE = 0.1


@dataclass(frozen=True, slots=True)
class Pacer:
    """Waits for due times on ``clock`` (ns, monotonic) after ``start`` (ns on that clock).

    rate: timeline speed, 1 = as recorded, 2 = twice as fast, 0 = as fast as possible (no
    wait at all); spin: ns before a due time spent spinning instead of sleeping; stopped:
    whether to give up a wait (Ctrl-C), asked at least every 0.1 s of it.
    """

    start: int
    rate: float = 1.0
    spin: int = DEFAULT_SPIN_NS
    clock: Callable[[], int] = time.monotonic_ns
    sleep: Callable[[float], None] = time.sleep
    stopped: Callable[[], bool] = lambda: False

    def __post_init__(self) -> None:
        if not (self.rate >= 0.0 and self.rate != float("inf")):
            raise ValueError(f"rate {self.rate}: must be a finite number ≥ 0")

    def restart(self, due: int) -> "Pacer":
        """This pacer with its timeline moved so that ``due`` (ns into it) is now."""
        return dataclasses.replace(
            self, start=self.clock() - (0 if self.rate == 0.0 else round(due / self.rate))
        )

    def at(self, due: int) -> int:
        """The clock time (ns) of the send due ``due`` ns into the recorded timeline."""
        return self.start if self.rate == 0.0 else self.start + round(due / self.rate)

    def wait(self, due: int) -> int:
        """Return at the clock time of ``due`` (ns into the timeline), at once when that has
        passed, or early when ``stopped()``; returns the clock time (ns) at return."""
        target = self.at(due)
        clock = self.clock
        while (left := target - clock() - self.spin) > 0:
            if self.stopped():
                return clock()
            self.sleep(min(left / _NS_PER_S, _SLEEP_SLICE))
        while (now := clock()) < target:
            pass
        return now
