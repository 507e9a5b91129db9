"""A recording's clock: every message's ``log_time`` is the run's UTC start plus its bench time.

Foxglove then shows a run at its real date with a timeline in bench time, and two lockstep
runs line up message for message whatever the wall clock did. A CAN frame's bench time is its
cycle's, (SYNC number − 1) · period, the control loop's convention
(:mod:`rcm_hil.loop.control_loop`): the SYNCs seen on the channel so far counted (0 before the
first: the boot), or, for a burst with a lockstep emulator's cycle marker, the number of the SYNC
it answers. The wall clock each message was sent at goes into ``publish_time``.
"""

from dataclasses import dataclass

_NS_PER_S = 1_000_000_000


@dataclass(frozen=True, slots=True)
class TimeBase:
    """start_ns: UTC time of bench time 0, ns since the epoch (the run's ``start_ns``
    metadata); period: the control period, s, None when not known (a recording that is not of a
    bench run: a frame's bench time is then its send time since ``start_ns``)."""

    start_ns: int
    period: float | None = None

    def log_time(self, t: float) -> int:
        """``log_time`` of a message at bench time ``t`` (s), ns since the epoch."""
        return self.start_ns + round(t * _NS_PER_S)

    def frame_time(self, syncs: int, sender_time: float) -> float:
        """Bench time (s) of a CAN frame sent at ``sender_time`` (s since the epoch) after
        ``syncs`` SYNCs on its channel."""
        if self.period is None:
            return max(sender_time - self.start_ns / _NS_PER_S, 0.0)
        return max(syncs - 1, 0) * self.period
