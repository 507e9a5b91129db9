"""What a replay sends on Zenoh and when: a recording's messages as the run's publishers sent
them, each at its bench time after the replay's start (pure: no I/O).

The protocol is the one :mod:`rcm_hil.telemetry.publisher` speaks and
:mod:`rcm_hil.recording.recorder` expects:

- the per-cycle topics (``/controller/state``, ``/plant/truth``) go out in batches: a batch
  goes out with the first sample that is at least ``batch_interval`` of bench time after its
  first one, the samples' bytes each followed by ``\\n``, as the publisher does;
- the rare topics go out one message each; ``/events`` with its live ``timestamp`` (its bench
  time: the recorder sets it to the message's ``log_time`` on writing, again);
- ``/can/frames`` goes out as the virtual bus's bursts (:mod:`drivers.transport.burst_codec`)
  on the run's key ``can/<channel>``, the recorder's Zenoh route for a bus: the frames of one
  recorded burst (same sender, send time and cycle) with their sender id and sequence numbers,
  and the cycle marker of their cycle, so that a recorder gives each frame the bench time it
  had (:meth:`rcm_hil.recording.time_base.TimeBase.frame_time`).

Each send is due at the ``log_time`` of its (last) message minus the run's start and the
window's, ns; :func:`sent_counts` says per topic (and per CAN stream) what the replay's
end-of-run records must count for the sends made: the highest sequence number sent + 1.
"""

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import orjson

from drivers.transport.burst_codec import FLAG_ERROR, FLAG_EXTENDED, FLAG_REMOTE
from rcm_hil.recording.topics import can_stream
from rcm_hil.replay.source import Recorded
from rcm_hil.telemetry import keys
from rcm_hil.telemetry.publisher import BATCH_INTERVAL, SAMPLE_END, batch_deadline

_NS_PER_S = 1_000_000_000
#: The channels of the topics the publisher batches (one producer each, every cycle).
BATCHED_TOPICS = frozenset(topic.channel for topic in keys.TOPICS if topic.batched)

FrameRecord = tuple[int, int, int, bytes]  # arbitration id, flags, dlc, data (8 bytes)


@dataclass(frozen=True, slots=True)
class Put:
    """One Zenoh payload on ``topic``'s key (a batch, or one message), due ``due`` ns after
    the replay's start; ``next_seq``: its last message's seq + 1 (None: not numbered)."""

    due: int
    topic: str
    payload: bytes
    next_seq: int | None = None

    @property
    def stream(self) -> str:
        return self.topic


@dataclass(frozen=True, slots=True)
class Burst:
    """One burst of the virtual bus on channel ``channel``'s key, due ``due`` ns after the
    replay's start: the recorded sender id, the first frame's sequence number, the frames and
    the cycle marker (the number of the SYNC of their cycle; 0 without a period)."""

    due: int
    channel: str
    sender: int
    first_seq: int
    frames: tuple[FrameRecord, ...]
    marker: int

    @property
    def stream(self) -> str:
        return can_stream(self.channel, self.sender)

    @property
    def next_seq(self) -> int:
        return self.first_seq + len(self.frames)


Send = Put | Burst


def sent_counts(sends: Iterable[Send]) -> dict[str, int]:
    """Per topic or CAN stream, the highest seq ``sends`` carry + 1."""
    sent: dict[str, int] = {}
    for send in sends:
        if send.next_seq is not None:
            sent[send.stream] = max(sent.get(send.stream, 0), send.next_seq)
    return sent


@dataclass(frozen=True, slots=True)
class Schedule:
    """The sends in due order."""

    sends: tuple[Send, ...]

    @property
    def duration(self) -> int:
        """ns from the replay's start to its last send."""
        return self.sends[-1].due if self.sends else 0

    @property
    def messages(self) -> int:
        """Messages (samples, CAN frames) the sends carry."""
        return sum(
            len(send.frames) if isinstance(send, Burst) else max(1, send.payload.count(SAMPLE_END))
            for send in self.sends
        )


def live_event(payload: bytes) -> bytes:
    """A recorded ``/events`` message as its publisher sent it: ``timestamp`` = its bench
    time ``t`` (the recording holds its ``log_time`` there)."""
    event = orjson.loads(payload)
    ns = round(event["t"] * _NS_PER_S)
    event["timestamp"] = {"sec": ns // _NS_PER_S, "nsec": ns % _NS_PER_S}
    return orjson.dumps(event)


def frame_record(frame: Mapping[str, object]) -> FrameRecord:
    """A ``/can/frames`` message's frame as a burst's record."""
    flags = (
        (FLAG_EXTENDED if frame["extended"] else 0)
        | (FLAG_REMOTE if frame["remote"] else 0)
        | (FLAG_ERROR if frame["error"] else 0)
    )
    return frame["id"], flags, frame["dlc"], bytes.fromhex(frame["data"]).ljust(8, b"\0")


def cycle_marker(t: float, period: float | None) -> int:
    """The number of the SYNC whose cycle is at bench time ``t`` (s), (t / period) + 1: the
    marker a lockstep sender puts beside that cycle's frames; 0 without a period."""
    return 0 if period is None else round(t / period) + 1


class _Batch:
    """The pending samples of one batched topic, as the publisher holds them."""

    __slots__ = ("deadline", "next_seq", "samples")

    def __init__(self) -> None:
        self.samples: list[bytes] = []
        self.deadline = 0.0
        self.next_seq: int | None = None  # the newest sample's seq + 1

    def add(self, t: float, data: bytes, interval: float, next_seq: int | None) -> bool:
        """Append a sample at bench time ``t`` (s); whether the batch is now due."""
        if not self.samples:
            self.deadline = batch_deadline(t, interval)
        self.samples.append(data)
        if next_seq is not None:
            self.next_seq = max(self.next_seq or 0, next_seq)
        return t >= self.deadline

    def take(self) -> bytes:
        payload = b"".join(sample + SAMPLE_END for sample in self.samples)
        self.samples.clear()
        return payload


def build_schedule(
    messages: Iterable[Recorded],
    start_ns: int,
    *,
    period: float | None,
    topics: frozenset[str] | None = None,
    start: float = 0.0,
    end: float = float("inf"),
    batch_interval: float = BATCH_INTERVAL,
) -> Schedule:
    """The sends of ``messages`` (in ``log_time`` order) of a run that started at ``start_ns``
    (ns since the epoch) with control period ``period`` (s; None: unknown, CAN frames then get
    no marker), limited to ``topics`` (None: all) and to bench times ``start`` … ``end`` (s);
    due times count from ``start``."""
    origin = start_ns + round(start * _NS_PER_S)
    sends: list[Send] = []
    batches: dict[str, _Batch] = {}
    burst: list[FrameRecord] = []
    burst_key: tuple[str, int, int, float] | None = None  # channel, sender, publish time, t
    burst_due = burst_seq = last_due = 0

    def close_burst() -> None:
        nonlocal burst_key
        if burst_key is not None:
            channel, sender, _, t = burst_key
            sends.append(
                Burst(burst_due, channel, sender, burst_seq, tuple(burst), cycle_marker(t, period))
            )
            burst.clear()
            burst_key = None

    for message in messages:
        topic = message.topic
        if topics is not None and topic not in topics:
            continue
        bench = (message.log_time - start_ns) / _NS_PER_S
        if not start <= bench <= end:
            continue
        due = last_due = message.log_time - origin
        sample = orjson.loads(message.data)
        seq, t = sample.get("seq"), sample.get("t")
        if topic == keys.CAN.channel:
            channel, sender = sample["channel"], sample["sender"]
            key = (channel, sender, message.publish_time, t)
            if key != burst_key or seq != burst_seq + len(burst):
                close_burst()
                burst_key, burst_due, burst_seq = key, due, seq
            burst.append(frame_record(sample))
            continue
        close_burst()  # a burst stays before what comes after it
        next_seq = seq + 1 if isinstance(seq, int) else None
        if topic in BATCHED_TOPICS and isinstance(t, int | float):
            batch = batches.setdefault(topic, _Batch())
            if batch.add(t, message.data, batch_interval, next_seq):
                sends.append(Put(due, topic, batch.take(), batch.next_seq))
            continue
        payload = live_event(message.data) if topic == keys.EVENTS.channel else message.data
        sends.append(Put(due, topic, payload, next_seq))
    close_burst()
    # what is pending goes out at the end, as the publisher flushes before its end of run
    sends.extend(
        Put(last_due, topic, batch.take(), batch.next_seq)
        for topic, batch in batches.items()
        if batch.samples
    )
    return Schedule(tuple(sends))


def end_counts(
    ends: Mapping[str, Mapping[str, int]], sent: Mapping[str, int]
) -> dict[str, dict[str, int]]:
    """Each process's end-of-run counts for a replay that sent ``sent`` (per topic or stream,
    highest seq + 1): its recorded count of each topic the replay sent, capped at what the
    replay sent (a window's tail is not lost); topics the replay did not send left out."""
    return {
        role: {topic: min(count, sent[topic]) for topic, count in counts.items() if topic in sent}
        for role, counts in ends.items()
    }
