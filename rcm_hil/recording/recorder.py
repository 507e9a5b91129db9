"""The recorder: every Zenoh sample of a run into one MCAP file, robust to being killed.

Threads: Zenoh's callbacks and the bus taps only stamp each payload with its send time and
append it to an inbox (never block: a full inbox drops and counts). One writer thread takes what
the inbox holds every 20 ms — no wake-up per payload, which cost more than the writing — splits
each payload into its samples (a telemetry batch at its newlines, a burst into one message per
CAN frame), reads each JSON sample's ``seq`` and ``t``, writes the sample's bytes unchanged,
and closes the open chunk every ``flush_interval`` so that a SIGKILL or a power cut loses at
most that much. ``close()`` drains the inbox, writes the loss report as a metadata record and
the summary.

Message times (:mod:`rcm_hil.recording.time_base`): ``log_time`` is the run's UTC start plus
the message's bench time ``t`` (a CAN frame's: its cycle's), never decreasing within a channel;
``publish_time`` the sender's wall clock when it sent the message (a telemetry batch's
:data:`~rcm_hil.telemetry.publisher.SENT_AT` attachment, a burst's sender time; the arrival here
for a sample without one). A ``/events`` message's ``foxglove.Log.timestamp`` is set to its
``log_time``: the one field the recorder changes, so that Foxglove shows the event at its date.
"""

import collections
import contextlib
import os
import signal
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime
from importlib.metadata import version
from pathlib import Path
from typing import Self

import orjson
import zenoh
from mcap.writer import LIBRARY_IDENTIFIER

from bench_common.config_fields import field_doc
from drivers.transport.burst_codec import BurstDecodeError
from drivers.transport.bus_tap import BusTap
from drivers.transport.zenoh_session import ZenohMode, open_session
from rcm_hil.provenance import provenance
from rcm_hil.recording.can_frames import CanChannel
from rcm_hil.recording.errors import RecordingError
from rcm_hil.recording.loss import SeqGapCounter, StreamCount, total_lost
from rcm_hil.recording.mcap_writer import McapWriter
from rcm_hil.recording.schemas import MESSAGE_ENCODING, SCHEMA_ENCODING, schema_bytes
from rcm_hil.recording.time_base import TimeBase
from rcm_hil.recording.topics import (
    END_METADATA,
    FAULTS_METADATA,
    LOSS_METADATA,
    LOST_METADATA,
    RECORDER_METADATA,
    RUN_METADATA,
    Route,
    can_stream,
    route,
)
from rcm_hil.telemetry import keys
from rcm_hil.telemetry.encoding import encode_event
from rcm_hil.telemetry.liveliness import (
    CONTROLLER_ROLE,
    RECORDER_ROLE,
    declare_alive,
    watch_alive,
)
from rcm_hil.telemetry.messages import Event
from rcm_hil.telemetry.publisher import SAMPLE_END, SENT_AT

ORPHAN_GRACE_S = 1.0  # s to tell a dying supervisor from an ordinary stop
# s the bus is still tapped once the controller is lost: the drives' reaction (their RPDO and
# heartbeat timeouts, 100 and 300 ms by default, docs/faults.md's first row) belongs in the file.
CONTROLLER_LOSS_TAIL_S = 1.0
_EVENTS = keys.EVENTS.channel
_CAN = keys.CAN.channel

_NS_PER_S = 1_000_000_000
# s between the writer's passes over the inbox. A wake-up per payload cost more than writing
# it; at 1 kHz a pass finds about 60 bursts and 4 batches (the inbox holds queue_size), and
# fewer, longer passes measured cheaper than 5 ms ones (benchmarks/recorder.py). The receivers
# never wait for the writer, so the interval only delays the file (flushed every flush_interval).
_DRAIN_INTERVAL = 0.02


@dataclass(frozen=True, slots=True)
class RecorderConfig:
    """How the recorder buffers and flushes."""

    flush_interval: float = field(
        default=0.25,
        metadata=field_doc(
            "time between forced chunk boundaries (and fsyncs), s: the most a kill loses",
            0.01,
            10.0,
        ),
    )
    queue_size: int = field(
        default=200_000,
        metadata=field_doc(
            "payloads (telemetry batches, CAN bursts) buffered between their "
            "receivers and the writer before dropping",
            1,
        ),
    )
    chunk_size: int = field(
        default=1 << 20,
        metadata=field_doc("uncompressed bytes after which a chunk is closed early, B", 1024),
    )


@dataclass(frozen=True, slots=True)
class RecorderStats:
    """What a recording holds and what it missed.

    streams: received and lost (by seq gaps) per topic, and per ``/can/frames/<channel>/<sender>``
    for CAN frames; queue_overflow: payloads dropped because the writer fell behind (their
    samples count as lost); malformed: samples that were not a JSON object and payloads that
    were not a burst, not written.
    """

    path: str
    messages: int
    streams: Mapping[str, StreamCount]
    queue_overflow: int
    malformed: int

    @property
    def lost(self) -> int:
        return total_lost(self.streams)


def _utc_now() -> str:
    return datetime.now(UTC).isoformat(timespec="milliseconds")


def _stamped(event: dict, log_time: int) -> bytes:
    """A ``foxglove.Log`` message whose ``timestamp`` is ``log_time`` (ns)."""
    event["timestamp"] = {"sec": log_time // _NS_PER_S, "nsec": log_time % _NS_PER_S}
    return orjson.dumps(event)


def _as_metadata(values: Mapping[str, object]) -> dict[str, str]:
    """An MCAP metadata map: strings as they are, anything else as JSON text."""
    return {
        str(key): value if isinstance(value, str) else orjson.dumps(value).decode()
        for key, value in values.items()
    }


class Recorder:
    """Record run ``run_id`` from ``session`` into the MCAP file ``path`` until :meth:`close`
    (``session`` None: only what :meth:`ingest` is given).

    :param can_keys: extra key expressions carrying virtual-bus bursts outside
        ``rcm/<run-id>/**`` (a bus with another key prefix); the channel name is the last chunk.
    :param metadata: extra entries for the recorder's own metadata record.
    :param on_end: called (on the writer thread) with the role of each process whose
        ``run/end`` message was written: everything that process published before it is in.
    :param time_base: the run's UTC start and period (the supervisor gives them to its
        recorder). Without it, the run's metadata gives them when it comes, and until then (or
        for a recording that is not of a bench run) the recorder's start, no period.
    """

    def __init__(
        self,
        session: zenoh.Session | None,
        run_id: str,
        path: str | os.PathLike[str],
        config: RecorderConfig = RecorderConfig(),
        *,
        can_keys: Iterable[str] = (),
        metadata: Mapping[str, object] | None = None,
        on_end: Callable[[str], None] | None = None,
        time_base: TimeBase | None = None,
    ) -> None:
        self.run_id = run_id
        self._on_end = on_end
        self.path = str(path)
        self._config = config
        # deque.append and popleft are atomic: the receivers' threads and the writer share it
        # without a lock or a condition to signal.
        # (key, payload, its send time in ns) per payload received
        self._inbox: collections.deque[tuple[str, bytes, int]] = collections.deque()
        self._stopping = threading.Event()
        self._overflow = 0
        self._overflow_lock = threading.Lock()
        self._gaps = SeqGapCounter()
        self._messages = 0
        self._malformed = 0
        self._failure: BaseException | None = None
        self._routes: dict[str, Route] = {}
        self._channels: dict[str, int] = {}
        self._schemas: dict[str, int] = {}
        self._last_seen: dict[str, tuple[int, float]] = {}  # topic → (seq, bench time)
        self._bench_run = False  # the run's metadata came: a bench run, with a controller
        self._ended: set[str] = set()  # roles whose end-of-run message was written
        self._last_log_time: dict[str, int] = {}
        self._time_base = time_base or TimeBase(time.time_ns())
        self._time_base_given = time_base is not None
        self._latest_t = 0.0  # the newest bench time of any sample, s
        self._can: dict[str, CanChannel] = {}
        self._file = open(self.path, "wb")  # noqa: SIM115 - open until close()
        self._writer = McapWriter(
            self._file,
            config.chunk_size,
            library=f"rcm-hil/{version('rcm-hil')} {LIBRARY_IDENTIFIER}",
        )
        key_exprs = (keys.all_keys(run_id), *can_keys)
        self._writer.add_metadata(
            RECORDER_METADATA,
            _as_metadata(
                {
                    "run_id": run_id,
                    **provenance(),
                    "pid": os.getpid(),
                    "started_utc": _utc_now(),
                    "key_exprs": list(key_exprs),
                    "flush_interval_s": config.flush_interval,
                    **(
                        {"time_base_ns": time_base.start_ns, "period_s": time_base.period}
                        if time_base is not None
                        else {}
                    ),
                    **(metadata or {}),
                }
            ),
        )
        self._writer.flush()
        self._thread = threading.Thread(target=self._write_loop, name="mcap-writer", daemon=True)
        self._thread.start()
        # No session: everything comes through ingest() (an in-process run's telemetry).
        self._subscribers = (
            []
            if session is None
            else [session.declare_subscriber(key_expr, self._on_sample) for key_expr in key_exprs]
        )
        self._closed = False

    # -- receivers' side: must never block --------------------------------------------------

    def _on_sample(self, sample: zenoh.Sample) -> None:
        attachment = sample.attachment
        sent = None
        if attachment is not None:
            stamp = attachment.to_bytes()
            if len(stamp) == SENT_AT.size:
                sent = SENT_AT.unpack(stamp)[0]
        self.ingest(str(sample.key_expr), sample.payload.to_bytes(), sent)

    def ingest(self, key: str, payload: bytes, sent_ns: int | None = None) -> None:
        """Record ``payload`` as if it had come on Zenoh key ``key`` (a bus tap's bursts),
        sent at ``sent_ns`` (wall clock, ns; None: now, as it arrives); never blocks, may be
        called from any thread."""
        if len(self._inbox) >= self._config.queue_size:
            with self._overflow_lock:
                self._overflow += 1
            return
        self._inbox.append((key, payload, time.time_ns() if sent_ns is None else sent_ns))

    # -- writer thread ----------------------------------------------------------------------

    def _write_loop(self) -> None:
        interval = self._config.flush_interval
        next_flush = time.monotonic() + interval
        inbox = self._inbox
        try:
            while True:
                stopping = self._stopping.wait(_DRAIN_INTERVAL)
                # What is there now, not until empty: the flush timer must get its turn.
                for _ in range(len(inbox)):
                    self._write_payload(*inbox.popleft())
                done = stopping and not inbox
                self._write_frames(final=done)
                if done:
                    return
                if time.monotonic() >= next_flush:
                    self._flush_to_disk()
                    next_flush = time.monotonic() + interval
        except BaseException as exc:  # kept for close(), which reports it with the file name
            self._failure = exc

    def _flush_to_disk(self) -> None:
        self._writer.flush()  # closes the open chunk: a complete, indexed chunk on disk
        os.fsync(self._file.fileno())

    def _route(self, key: str) -> Route:
        """The route of ``key``: a key of the run's, or one of ``can_keys`` (a CAN channel
        named by its last chunk)."""
        known = self._routes.get(key)
        if known is None:
            relative = keys.relative(self.run_id, key)
            if relative is None:
                relative = keys.CAN.relative(key.rpartition("/")[2])
            known = self._routes[key] = route(relative)
        return known

    def _channel(self, topic: str, schema: str | None) -> int:
        channel_id = self._channels.get(topic)
        if channel_id is None:
            schema_id = 0
            if schema is not None:
                schema_id = self._schemas.get(schema) or self._writer.register_schema(
                    schema, SCHEMA_ENCODING, schema_bytes(schema)
                )
                self._schemas[schema] = schema_id
            channel_id = self._writer.register_channel(topic, MESSAGE_ENCODING, schema_id)
            self._channels[topic] = channel_id
        return channel_id

    def _write_payload(self, key: str, payload: bytes, sent: int) -> None:
        target = self._route(key)
        if target.kind == "ignore":
            return
        if target.kind == "can" and target.part is not None:  # a CAN route names its channel
            self._write_burst(target.part, payload)
        elif payload.endswith(SAMPLE_END):  # a batch (rcm_hil.telemetry.publisher)
            for sample in payload[:-1].split(SAMPLE_END):
                self._write_sample(target, sample, sent)
        else:
            self._write_sample(target, payload, sent)

    def _log_time(self, topic: str, t: float) -> int:
        # Publishers send in bench order; one that did not (or two on a topic) must still not
        # make log_time go back within a channel, as readers expect.
        log_time = max(self._time_base.log_time(t), self._last_log_time.get(topic, 0))
        self._last_log_time[topic] = log_time
        return log_time

    def _write_sample(self, target: Route, payload: bytes, sent: int) -> None:
        try:
            message = orjson.loads(payload)
        except orjson.JSONDecodeError:
            message = None
        if not isinstance(message, dict):
            self._malformed += 1
            return
        seq, t = message.get("seq"), message.get("t")
        numbered = isinstance(seq, int) and seq >= 0 and isinstance(t, int | float)
        if numbered:
            self._gaps.add(target.topic, seq)
            self._last_seen[target.topic] = (seq, t)
            self._latest_t = max(self._latest_t, t)
        if target.kind == "end":
            self._end_of(message)
            return
        if target.kind == "metadata":
            content = message.get("metadata")
            if not isinstance(content, dict):
                self._malformed += 1
                return
            self._writer.add_metadata(RUN_METADATA, _as_metadata(content))
            self._bench_run = True
            self._learn_time_base(content)
            return
        # A message without a bench time of its own is put at the newest one seen.
        log_time = self._log_time(target.topic, t if numbered and t >= 0 else self._latest_t)
        if target.topic == _EVENTS:
            payload = _stamped(message, log_time)
        self._writer.add_message(
            self._channel(target.topic, target.schema),
            log_time,
            payload,
            publish_time=sent,
            sequence=seq & 0xFFFFFFFF if numbered else 0,
        )
        self._messages += 1

    def _learn_time_base(self, metadata: dict) -> None:
        """The run's start and period from its metadata, unless the recorder was given them."""
        if self._time_base_given:
            return
        start, config = metadata.get("start_ns"), metadata.get("config")
        clock = config.get("clock") if isinstance(config, dict) else None
        period = clock.get("period") if isinstance(clock, dict) else None
        if isinstance(start, int) and start > 0:
            known = isinstance(period, float) and period > 0
            self._time_base = TimeBase(start, period if known else None)

    def _end_of(self, message: dict) -> None:
        role, sent = message.get("role"), message.get("sent")
        if not isinstance(role, str) or not isinstance(sent, dict):
            self._malformed += 1
            return
        for topic, total in sent.items():
            if isinstance(total, int):
                self._gaps.expect(topic, total)
        self._writer.add_metadata(f"{END_METADATA}.{role}", _as_metadata(sent))
        faults = message.get("faults")
        if isinstance(faults, dict):
            self._writer.add_metadata(f"{FAULTS_METADATA}.{role}", _as_metadata(faults))
        self._ended.add(role)
        if self._on_end is not None:
            self._on_end(role)

    def _record_missing_end(self, cause: str) -> None:
        """The controller sent no end-of-run message: say so in ``/events`` and in a metadata
        record, with ``cause`` and the bench time it was last heard of."""
        last = max(
            (
                t
                for topic, (_, t) in self._last_seen.items()
                if topic in (keys.CONTROLLER_STATE.channel, _EVENTS)
            ),
            default=0.0,
        )
        text = (
            f"{cause}: the run ended without the controller's end-of-run record; the "
            f"controller was last heard of at bench time {last:.3f} s"
        )
        seq = self._last_seen.get(_EVENTS, (-1, 0.0))[0] + 1
        log_time = self._log_time(_EVENTS, last)
        event = orjson.loads(encode_event(seq, last, Event("error", cause, text)))
        self._writer.add_message(
            self._channel(_EVENTS, keys.EVENTS.schema),
            log_time,
            _stamped(event, log_time),
            publish_time=time.time_ns(),
            sequence=seq,
        )
        self._messages += 1
        self._writer.add_metadata(
            LOST_METADATA, _as_metadata({"cause": cause, "last_bench_time": last, "message": text})
        )

    def _write_burst(self, channel: str, payload: bytes) -> None:
        can = self._can.get(channel)
        if can is None:
            can = self._can[channel] = CanChannel(channel)
        try:
            burst = can.add(payload, self._time_base)
        except BurstDecodeError:
            self._malformed += 1
            return
        stream = can_stream(channel, burst.sender)
        self._gaps.join(stream, burst.first_seq)  # a member may have sent before we joined
        self._gaps.add(stream, burst.first_seq, burst.count)
        self._messages += burst.count

    def _write_frames(self, final: bool = False) -> None:
        """Write the CAN frames their channels release (:mod:`rcm_hil.recording.can_frames`)."""
        for can in self._can.values():
            frames = can.release(self._time_base, final)
            if not frames:
                continue
            channel_id = self._channel(_CAN, keys.CAN.schema)
            add_message, log_time = self._writer.add_message, self._log_time
            for t, sender_time, seq, message in frames:
                add_message(
                    channel_id,
                    log_time(_CAN, t),
                    message,
                    publish_time=round(sender_time * _NS_PER_S),
                    sequence=seq & 0xFFFFFFFF,
                )

    # -- life cycle -------------------------------------------------------------------------

    def ended(self, role: str) -> bool:
        """Whether process ``role``'s end-of-run message has been written."""
        return role in self._ended

    def stats(self) -> RecorderStats:
        """Counts so far (exact once :meth:`close` has returned)."""
        with self._overflow_lock:
            overflow = self._overflow
        return RecorderStats(
            self.path, self._messages, self._gaps.counts(), overflow, self._malformed
        )

    def close(self, cause: str = "recorder stopped") -> RecorderStats:
        """Stop subscribing, write what is in the inbox, the loss report and the summary.
        ``cause`` says why, should the run's controller not have sent its end-of-run message
        (its process lost, the recorder stopped early): recorded in ``/events`` and in the
        ``run.end.missing`` metadata record.

        Close the bus taps that feed :meth:`ingest` first: what they hand over later is not
        recorded.

        :raises RecordingError: when writing the file failed (the file is then cut at its last
            flushed chunk, which :func:`rcm_hil.recording.reader.read_run` recovers).
        """
        if self._closed:
            return self.stats()
        self._closed = True
        for subscriber in self._subscribers:
            subscriber.undeclare()
        self._stopping.set()
        self._thread.join()
        try:
            if self._failure is not None:
                raise RecordingError(self.path, f"writing failed: {self._failure!r}")
            if self._bench_run and CONTROLLER_ROLE not in self._ended:
                self._record_missing_end(cause)
            stats = self.stats()
            self._writer.add_metadata(
                LOSS_METADATA,
                _as_metadata(
                    {
                        "stopped_utc": _utc_now(),
                        "messages": stats.messages,
                        "lost": stats.lost,
                        "queue_overflow": stats.queue_overflow,
                        "malformed": stats.malformed,
                        "streams": {
                            name: {"received": count.received, "lost": count.lost}
                            for name, count in stats.streams.items()
                        },
                    }
                ),
            )
            self._writer.finish()
            self._file.flush()
            os.fsync(self._file.fileno())
        finally:
            self._file.close()
        return stats

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def run_recorder(
    endpoint: str,
    run_id: str,
    path: str | os.PathLike[str],
    stop: threading.Event | None = None,
    *,
    mode: ZenohMode = "client",
    config: RecorderConfig = RecorderConfig(),
    stop_when_lost: Iterable[str] = (),
    stop_at_end_of: Iterable[str] = (),
    can_bus: tuple[str, str] | None = None,
    time_base: TimeBase | None = None,
) -> RecorderStats:
    """Record run ``run_id`` into ``path`` until ``stop`` is set, SIGINT or SIGTERM arrives,
    one of the roles ``stop_when_lost`` (e.g. ``("supervisor",)``) loses its token, or the
    ``run/end`` message of one of the roles ``stop_at_end_of`` has been written.
    ``can_bus`` = (python-can interface, channel) also records every frame of that bus, which
    the recorder joins as a member (:class:`~drivers.transport.bus_tap.BusTap`): the run's
    virtual bus (``rcm_virtual``) as well as a real one. ``time_base``: the run's start and
    period (:class:`Recorder`).

    Opens its own session on ``endpoint`` (a client of the run's router by default), declares
    ``alive/recorder`` once subscribed and joined to the bus — the supervisor's readiness
    signal — and ends the file with a valid summary. Signal handlers are installed only when
    called from the main thread.

    :returns: the final counts, also written as the ``recorder.loss`` metadata record.
    """
    stop = stop or threading.Event()
    parent = os.getppid()
    previous = {}
    # A handler runs in the main thread between two bytecodes, maybe inside stop.wait() with
    # the event's lock held: Event.set() there deadlocks (seen: an orphaned recorder, its
    # SIGTERMs arriving in a row, hung for good). The handler only notes the signal; the wait
    # below looks at the note every 0.1 s.
    signalled: list[int] = []
    if threading.current_thread() is threading.main_thread():
        for signum in (signal.SIGINT, signal.SIGTERM):
            previous[signum] = signal.signal(signum, lambda number, _: signalled.append(number))
    # Released in reverse at the end (the handlers last, the session before them); what the
    # end below closes first, with its cause, the stack closes on an error path.
    with contextlib.ExitStack() as resources:
        for signum, handler in previous.items():
            resources.callback(signal.signal, signum, handler)
        session = resources.enter_context(
            open_session(connect=[endpoint], mode=mode)
            if mode == "client"
            else open_session(listen=[endpoint], mode=mode)
        )
        enders = frozenset(stop_at_end_of)
        recorder = Recorder(
            session,
            run_id,
            Path(path),
            config,
            on_end=lambda role: stop.set() if role in enders else None,
            time_base=time_base,
        )
        resources.enter_context(recorder)
        lost: list[str] = []

        def on_lost(role: str) -> None:
            lost.append(role)
            stop.set()

        resources.enter_context(watch_alive(session, run_id, stop_when_lost, on_lost))
        tap = None
        if can_bus is not None:
            interface, channel = can_bus
            key = keys.CAN.key(run_id, channel)
            tap = BusTap.open(interface, channel, lambda payload: recorder.ingest(key, payload))
            resources.enter_context(tap)
        token = declare_alive(session, run_id, RECORDER_ROLE)
        try:
            # A bounded wait keeps the main thread responsive to signals on every platform.
            while not signalled and not stop.wait(0.1):
                pass
        finally:
            # The controller runs in the supervisor's process: its token gone, or this process
            # orphaned (its SIGTERM came from PR_SET_PDEATHSIG), is the controller lost. A
            # signal can come while the dying supervisor's other threads still stand: wait a
            # moment for either before calling it an ordinary stop.
            deadline = time.monotonic() + ORPHAN_GRACE_S
            while (
                not (lost or recorder.ended(CONTROLLER_ROLE) or os.getppid() != parent)
                and time.monotonic() < deadline
            ):
                time.sleep(0.02)
            orphaned = os.getppid() != parent
            controller_lost = bool(lost) or orphaned
            if not controller_lost:  # tell the run at once that its recording ends
                token.undeclare()
            if tap is not None:
                if controller_lost:
                    time.sleep(CONTROLLER_LOSS_TAIL_S)
                tap.close()
            stats = recorder.close("controller lost" if controller_lost else "recorder stopped")
            if controller_lost:
                # Only now: with the run's router gone (a killed supervisor hosts it),
                # undeclaring may wait on the link, and the file must not wait with it.
                token.undeclare()
    return stats
