"""Pacing of the control loop: realtime on the monotonic clock, or lockstep (no waiting)."""

import time
from typing import Protocol


class Pacer(Protocol):
    """Decides when the next cycle starts."""

    def start(self) -> None: ...

    def wait_next(self) -> bool:
        """Wait for the next cycle's start; True if this cycle was already late."""
        ...


class RealtimePacer:
    """Cycle k starts at t0 + k·period on `time.monotonic`; a late cycle is not caught up by
    running cycles back to back (that would hurt the plant twice), the schedule skips ahead."""

    def __init__(self, period: float, clock=time.monotonic, sleep=time.sleep) -> None:
        self.period = period
        self._clock = clock
        self._sleep = sleep
        self._next = 0.0

    def start(self) -> None:
        self._next = self._clock() + self.period

    def wait_next(self) -> bool:
        now = self._clock()
        if now > self._next:
            # Start now; the next start is the first grid point after now.
            self._next += (int((now - self._next) / self.period) + 1) * self.period
            return True
        self._sleep(self._next - now)
        self._next += self.period
        return False


class LockstepPacer:
    """As fast as the answers come: the emulator advances one period per SYNC."""

    def start(self) -> None:
        pass

    def wait_next(self) -> bool:
        return False


class SyncOverdue(Protocol):
    """Hardware on the periodic SYNC (`Cia402System` whose network has `periodic_sync`)."""

    def sync_overdue(self) -> bool: ...


class BusSyncPacer:
    """The bus sends the SYNC by itself and each cycle waits for the next it sees (inside the
    exchange): no sleep here; a cycle is late when a SYNC came before its RPDOs were sent."""

    def __init__(self, network: SyncOverdue) -> None:
        self._network = network

    def start(self) -> None:
        pass

    def wait_next(self) -> bool:
        return self._network.sync_overdue()
