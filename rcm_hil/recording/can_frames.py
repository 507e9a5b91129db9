"""Splitting virtual-bus bursts into one JSON message per CAN frame for ``/can/frames``, in
bench-time order.

The burst layout is `drivers.transport.burst_codec`'s; only the JSON form is made here. A frame's
bench time is its cycle's (:mod:`rcm_hil.recording.time_base`). The members' bursts come to the
recorder on separate connections, so an answer can be read before the frame it answers (a
lockstep emulator preempted between its sends to the master and to the recorder lets the master
run one more cycle meanwhile), and a recorder starved of CPU may read one connection's backlog
cycles after another's: a channel holds its frames back for :data:`HOLD_CYCLES` cycles behind
the sender that is furthest behind (one quiet for :data:`QUIET_CYCLES` no longer holds it up)
and hands them on sorted by bench time, so that ``log_time`` is both a frame's bench time and
monotonic.
"""

import bisect
from dataclasses import dataclass
from typing import NamedTuple

import orjson

from drivers.codec.sync import SYNC_COB_ID
from drivers.transport.burst_codec import (
    FLAG_ERROR,
    FLAG_EXTENDED,
    FLAG_REMOTE,
    decode_header,
    iter_frames,
)
from rcm_hil.recording.time_base import TimeBase

_NOT_DATA = FLAG_ERROR | FLAG_EXTENDED | FLAG_REMOTE
#: Cycles a frame is held for a frame of an earlier cycle read after it (lockstep: at most 1).
HOLD_CYCLES = 2
#: Without a period (not a bench run), bench time is send time: held this long instead, s.
HOLD_S = 0.02
#: A sender this far behind the newest frame is quiet (gone, or sending rarely): not waited for.
QUIET_CYCLES = 100
QUIET_S = 0.1


@dataclass(frozen=True, slots=True)
class CanBurst:
    """What a burst says of its sender: id, first frame's sequence number, frame count."""

    sender: int
    first_seq: int
    count: int


class CanFrame(NamedTuple):
    """One frame's ``/can/frames`` message: bench time (s), sender time (s since the epoch),
    sequence number and JSON bytes."""

    t: float
    sender_time: float
    seq: int
    message: bytes


class CanChannel:
    """The frames of one CAN channel as they come: its SYNCs counted for their bench time, and
    held until no frame of an earlier cycle can follow."""

    __slots__ = ("_latest", "_pending", "name", "syncs")

    def __init__(self, name: str) -> None:
        self.name = name
        self.syncs = 0  # SYNCs seen so far
        self._pending: list[CanFrame] = []
        self._latest: dict[int, float] = {}  # sender → bench time of its newest burst

    def add(self, payload: bytes, clock: TimeBase) -> CanBurst:
        """Decode ``payload`` received on this channel; its frames wait for :meth:`release`.

        :raises BurstDecodeError: wrong magic, version or length.
        """
        header = decode_header(payload)
        first_seq, sender, sender_time = header.first_seq, header.sender, header.sender_time
        syncs, marker = self.syncs, header.marker
        pending = self._pending
        for index, (arbitration_id, flags, dlc, data8) in enumerate(iter_frames(payload)):
            if arbitration_id == SYNC_COB_ID and not flags & _NOT_DATA:
                syncs += 1
            # A marker names the SYNC its burst answers, even when the answer is read first.
            t = clock.frame_time(marker or syncs, sender_time)
            seq = first_seq + index
            pending.append(
                CanFrame(
                    t,
                    sender_time,
                    seq,
                    orjson.dumps(
                        {
                            "seq": seq,
                            "t": t,
                            "channel": self.name,
                            "sender": sender,
                            "id": arbitration_id,
                            "extended": bool(flags & FLAG_EXTENDED),
                            "remote": bool(flags & FLAG_REMOTE),
                            "error": bool(flags & FLAG_ERROR),
                            "dlc": dlc,
                            "data": "" if flags & FLAG_REMOTE else data8[:dlc].hex(),
                        }
                    ),
                )
            )
        self.syncs = syncs
        # a marker alone says how far its sender has come too
        latest = clock.frame_time(marker or syncs, sender_time)
        if latest > self._latest.get(sender, float("-inf")):
            self._latest[sender] = latest
        return CanBurst(sender, first_seq, header.count)

    def release(self, clock: TimeBase, final: bool = False) -> list[CanFrame]:
        """The frames no later frame can precede (all of them when ``final``), in bench-time
        order (send order within a time)."""
        pending = self._pending
        if not pending:
            return []
        pending.sort(key=_order)  # nearly sorted already: linear
        if final:
            ready = pending[:]
            pending.clear()
            return ready
        period = clock.period
        hold = HOLD_S if period is None else HOLD_CYCLES * period
        newest = pending[-1].t
        quiet = newest - (QUIET_S if period is None else QUIET_CYCLES * period)
        behind = min((t for t in self._latest.values() if t >= quiet), default=newest)
        cut = bisect.bisect_right(pending, min(newest, behind) - hold, key=_time)
        ready = pending[:cut]
        del pending[:cut]
        return ready


def _order(frame: CanFrame) -> tuple[float, float]:
    return frame.t, frame.sender_time


def _time(frame: CanFrame) -> float:
    return frame.t
