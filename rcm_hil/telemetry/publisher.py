"""Publishing the bench's telemetry on Zenoh without ever holding up the control loop.

The per-cycle topics, ``/controller/state`` and ``/plant/truth``, are batched: each sample is
appended to its topic's batch, and the batch goes out as one Zenoh message once it spans
``batch_interval`` of bench time (the newest sample's ``t`` minus the oldest's), from the thread
that publishes — no thread of its own, so what goes out when is deterministic: one ``put`` per
batch instead of one per cycle, and no sample waits for more than ``batch_interval`` of bench
time. Each sample is encoded as a message of its own (:mod:`rcm_hil.telemetry.encoding`, the
same bytes as when each went out alone) when its batch goes out.

Batch wire format: the samples' JSON bytes in ``seq`` order, each followed by ``b"\\n"``
(orjson never writes a raw newline, so the split is unambiguous). A batch of one is a single
message plus its newline; the rare topics (events, drive status, run metadata and end) are
published at once as one JSON message each, without a newline. A subscriber splits a payload
that ends with ``b"\\n"`` at every newline and reads anything else as one message.

Every payload carries the wall clock it was sent at as its Zenoh attachment (:data:`SENT_AT`),
the recording's ``publish_time``: the samples themselves carry bench time only.
"""

import struct
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from typing import Protocol, Self

import zenoh

from rcm_hil.telemetry import keys
from rcm_hil.telemetry.encoding import (
    encode_controller_state,
    encode_drive_status,
    encode_event,
    encode_plant_truth,
    encode_run_end,
    encode_run_metadata,
)
from rcm_hil.telemetry.messages import ControllerState, DriveStatus, Event, PlantTruth

DEFAULT_NODES: tuple[int, ...] = (5, 6, 7)
#: Bench time one batch of a per-cycle topic spans by default, s (docs/architecture.md §5: a live
#: subscriber sees a sample within about 20 ms).
BATCH_INTERVAL = 0.010
SAMPLE_END = b"\n"
#: The attachment of every payload: ``time.time_ns()`` when it was put (i64, little endian).
SENT_AT = struct.Struct("<q")
# Bench times are multiples of the period computed in floating point: without a margin a batch
# that spans exactly the interval could be judged a rounding error short of it.
_SPAN_TOLERANCE = 1e-9  # s


def wait_matched(publishers: Mapping[str, zenoh.Publisher], timeout: float) -> list[str]:
    """Wait until each of ``publishers`` (name → publisher) has a subscriber that Zenoh routes
    to; the names of those still without one after ``timeout`` s (a hang check)."""
    deadline = time.monotonic() + timeout
    while (
        missing := [name for name, p in publishers.items() if not p.matching_status.matching]
    ) and time.monotonic() < deadline:
        time.sleep(0.005)
    return missing


def batch_deadline(t: float, interval: float) -> float:
    """The bench time (s) at which a batch whose first sample is at ``t`` (s) goes out, for a
    batch spanning ``interval`` (s): what a replay of a recording must follow too."""
    return t + interval - _SPAN_TOLERANCE


Encode = Callable[[int, float, object], bytes]

#: s a telemetry put waits for a full link in a lockstep run before it drops. A starved
#: recorder (two runs and another busy process on two cores) fell behind by a few hundred
#: ms and lost whole batches at Zenoh's 1 ms; in lockstep a slow recorder may slow the run,
#: which changes nothing in it, and the wait stays bounded, so that a stopped one cannot hold
#: it for long.
LOCKSTEP_WAIT_BEFORE_DROP = 0.1


def telemetry_wait(clock_mode: str) -> float | None:
    """The Zenoh ``wait_before_drop`` (s) of a process's session for ``clock_mode``: None
    (Zenoh's default) in realtime, where nothing may wait for a subscriber."""
    return LOCKSTEP_WAIT_BEFORE_DROP if clock_mode == "lockstep" else None


def _sent_now() -> bytes:
    return SENT_AT.pack(time.time_ns())


class Outlet(Protocol):
    """One topic's way out, as a :class:`zenoh.Publisher` is one."""

    def put(self, payload: bytes, *, attachment: bytes) -> object: ...

    def undeclare(self) -> object: ...


class Outlets(Protocol):
    """What the publisher declares its topics on: a :class:`zenoh.Session`, or a recorder's
    inbox (:mod:`rcm_hil.recording.direct_telemetry`, an in-process run)."""

    def declare_publisher(
        self,
        key_expr: str,
        *,
        encoding: zenoh.Encoding,
        congestion_control: zenoh.CongestionControl,
    ) -> Outlet: ...


class _Topic:
    """One declared outlet of a topic, its encoder and its sequence counter; one message per
    sample."""

    __slots__ = ("_encode", "_lock", "_publisher", "sent", "topic")

    def __init__(self, outlet: Outlet, channel: str, encode: Encode) -> None:
        self._publisher = outlet
        self._encode = encode
        self.topic = channel  # its MCAP channel name
        self.sent = 0  # samples published so far = the next seq
        # Events come from several threads: each must get a distinct, consecutive number.
        self._lock = threading.Lock()

    def put(self, t: float, value: object) -> int:
        """Publish sample ``value`` at bench time ``t`` (s); returns its seq."""
        with self._lock:
            seq = self.sent
            self.sent = seq + 1
        self._publisher.put(self._encode(seq, t, value), attachment=_sent_now())
        return seq

    def flush(self) -> None:
        """Nothing waits here: every sample went out as it came."""

    def undeclare(self) -> None:
        self._publisher.undeclare()

    @property
    def publisher(self) -> Outlet:
        return self._publisher


class _BatchedTopic(_Topic):
    """A per-cycle topic: samples wait in a batch until it spans ``interval`` (s) of bench
    time, then go out as one message (module docstring: the format).

    A sample is encoded when its batch goes out, all of the batch back to back: the cycles in
    between only append, and encoding warm costs less than once per cycle after its wake-up.
    """

    __slots__ = ("_deadline", "_interval", "_pending")

    def __init__(self, outlet: Outlet, channel: str, encode: Encode, interval: float) -> None:
        super().__init__(outlet, channel, encode)
        self._interval = interval
        self._pending: list[tuple[int, float, object]] = []  # (seq, t, value) per sample
        self._deadline = 0.0  # bench time (s) at which the pending batch is due

    def put(self, t: float, value: object) -> int:
        """Append sample ``value`` at bench time ``t`` (s) to the batch; returns its seq."""
        # The lock is uncontended on the control path (one producer); it lets flush() come
        # from another thread.
        with self._lock:
            seq = self.sent
            self.sent = seq + 1
            pending = self._pending
            if not pending:
                self._deadline = batch_deadline(t, self._interval)
            pending.append((seq, t, value))
            if t >= self._deadline:
                self._send()
        return seq

    def flush(self) -> None:
        with self._lock:
            if self._pending:
                self._send()

    def _send(self) -> None:
        encode = self._encode
        self._publisher.put(
            b"".join([encode(seq, t, value) + SAMPLE_END for seq, t, value in self._pending]),
            attachment=_sent_now(),
        )
        self._pending.clear()


def _declare(
    session: Outlets,
    run_id: str,
    topic: keys.Topic,
    encode: Encode,
    congestion: zenoh.CongestionControl,
    interval: float,
    part: int | str | None = None,
) -> _Topic:
    """``topic`` of run ``run_id`` (for ``part``) declared on ``session``: batched if the
    topic is (:attr:`keys.Topic.batched`), over ``interval`` (s)."""
    outlet = session.declare_publisher(
        topic.key(run_id, part),
        encoding=zenoh.Encoding.APPLICATION_JSON,
        congestion_control=congestion,
    )
    channel = topic.channel_of(part)
    if topic.batched:
        return _BatchedTopic(outlet, channel, encode, interval)
    return _Topic(outlet, channel, encode)


class TelemetryPublisher:
    """One declared publisher per telemetry topic of run ``run_id`` (their names:
    :mod:`rcm_hil.telemetry.keys`); ``seq`` counts samples from 0 on every topic.

    The control loop's topics use congestion control DROP: when the link to a subscriber is
    full, Zenoh drops the message (a whole batch) instead of waiting, and the recorder sees the
    gap in ``seq``. ``/run/metadata`` is published once by the supervisor before the loop starts
    and must not be lost, so it alone uses BLOCK.

    Every ``publish_*`` method takes the bench time ``t`` (s) and returns the sample's ``seq``.
    A batched sample is encoded later: pass values that are not changed afterwards (the frozen
    dataclasses of :mod:`rcm_hil.telemetry.messages` are not). Not thread-safe per topic except
    ``publish_event`` (callers on several threads are expected there) and :meth:`flush`; the
    other topics each have one producer.
    """

    def __init__(
        self,
        session: Outlets,
        run_id: str,
        nodes: Iterable[int] = DEFAULT_NODES,
        batch_interval: float = BATCH_INTERVAL,
    ) -> None:
        """:param session: a Zenoh session, or other :class:`Outlets`.
        :param nodes: CANopen node ids whose ``/drives/<node>/status`` topic is declared.
        :param batch_interval: bench time a batch of ``/controller/state`` or ``/plant/truth``
            spans before it is published, s; 0 publishes every sample at once (a batch of one).
        :raises ValueError: a negative ``batch_interval``.
        """
        if not batch_interval >= 0.0:
            raise ValueError(f"batch_interval {batch_interval} s: must be ≥ 0")
        drop, block = zenoh.CongestionControl.DROP, zenoh.CongestionControl.BLOCK

        def declare(
            topic: keys.Topic,
            encode: Encode,
            congestion: zenoh.CongestionControl = drop,
            part: int | None = None,
        ) -> _Topic:
            return _declare(session, run_id, topic, encode, congestion, batch_interval, part)

        self.run_id = run_id
        self._controller_state = declare(keys.CONTROLLER_STATE, encode_controller_state)
        self._plant_truth = declare(keys.PLANT_TRUTH, encode_plant_truth)
        self._events = declare(keys.EVENTS, encode_event)
        self._run_metadata = declare(keys.RUN_METADATA, encode_run_metadata, block)
        self._drives = {
            node: declare(keys.DRIVE_STATUS, encode_drive_status, part=node) for node in nodes
        }
        self._batch_interval = batch_interval
        self._session = session
        self._topics: tuple[_Topic, ...] = (
            self._controller_state,
            self._plant_truth,
            self._events,
            self._run_metadata,
            *self._drives.values(),
        )

    def wait_subscribed(self, timeout: float) -> list[str]:
        """Wait until every topic of this publisher has a subscriber (the recorder) that Zenoh
        routes to: a live token says a process is there, this says its subscription arrived,
        so that nothing published next is lost to start-up. The topics still without one
        after ``timeout`` s (a hang check). On a Zenoh session only: another
        :class:`Outlets` has no subscribers to wait for."""
        return wait_matched({t.topic: t.publisher for t in self._topics}, timeout)

    def publish_controller_state(self, t: float, state: ControllerState) -> int:
        return self._controller_state.put(t, state)

    def publish_plant_truth(self, t: float, truth: PlantTruth) -> int:
        return self._plant_truth.put(t, truth)

    def publish_drive_status(self, t: float, status: DriveStatus) -> int:
        """:raises KeyError: for a node that was not declared at construction."""
        topic = self._drives.get(status.node)
        if topic is None:
            raise KeyError(
                f"node {status.node}: no status topic declared (declared: {sorted(self._drives)})"
            )
        return topic.put(t, status)

    def publish_event(self, t: float, event: Event) -> int:
        return self._events.put(t, event)

    def publish_run_metadata(self, t: float, metadata: Mapping[str, object]) -> int:
        """Publish the run's metadata (resolved configuration, versions, host, PIDs …)."""
        return self._run_metadata.put(t, metadata)

    def flush(self) -> None:
        """Publish the pending batches now, whatever they span."""
        for topic in self._topics:
            topic.flush()

    def publish_run_end(
        self,
        t: float,
        role: str,
        faults: Mapping[str, int] | None = None,
        frames: Mapping[str, int] | None = None,
    ) -> None:
        """The last message of process ``role``: per topic, how many samples it published, so
        the recorder counts what was lost at the tail too and knows when it has everything;
        ``faults``, what its bus injected per kind, when it injected any; ``frames``, per CAN
        stream (``recording.topics.can_stream``), the frames its bus sent, so that frames a
        stalled recorder lost at the tail count too. The pending batches go out first, so that
        every sample counted was sent before it."""
        self.flush()
        sent = {
            topic.topic: topic.sent
            for topic in self._topics
            if topic.sent and topic is not self._run_metadata
        } | dict(frames or {})
        end = _declare(
            self._session,
            self.run_id,
            keys.RUN_END,
            encode_run_end,
            zenoh.CongestionControl.BLOCK,
            self._batch_interval,
            role,
        )
        end.put(t, (role, sent, faults))
        end.flush()
        end.undeclare()

    def close(self) -> None:
        """Publish the pending batches and undeclare every publisher (the session stays open:
        it belongs to the caller)."""
        self.flush()
        for topic in self._topics:
            topic.undeclare()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
