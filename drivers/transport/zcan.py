"""The cross-process virtual CAN bus: a python-can interface carried over Zenoh (DESIGN §4).

``can.Bus(interface="rcm_virtual", channel="bench")`` joins the channel's bus: every bus on a
channel receives every frame the others send (never its own unless ``receive_own_messages``),
in send order per sender, through the key ``<key_prefix>/can/<channel>``. The first bus on an
endpoint listens as the Zenoh router, the others connect to it as clients (``mode="auto"``);
gossip is off, so peers could not find each other through a third one.

A burst (:meth:`ZenohCanBus.send_burst`) is one Zenoh message: a cycle's SYNC and RPDOs cost
one message instead of four. The bus models the wire for accounting — bits with worst-case
stuffing, busy time at ``bitrate`` — but does not pace frames to it, so lockstep runs go as fast
as the machine allows. Faults (:mod:`drivers.transport.faults`) are injected on the send side.
"""

import collections
import logging
import os
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import can
import zenoh

from drivers.transport import burst_codec
from drivers.transport.burst_codec import FLAG_ERROR, FLAG_EXTENDED, FLAG_REMOTE
from drivers.transport.delay_line import DelayLine
from drivers.transport.faults import (
    CAN_ERR_BUSOFF,
    CAN_ERR_RESTARTED,
    FaultCounts,
    FaultInjector,
    FaultPlan,
    error_frame,
    parse_faults,
)
from drivers.transport.inbox import Inbox
from drivers.transport.wire import ERROR_FRAME_BITS, frame_bits
from drivers.transport.zenoh_session import (
    default_endpoint,
    endpoint_is_live,
    open_session,
)

INTERFACE_NAME = "rcm_virtual"
LOG = logging.getLogger(__name__)
BUS_MODES = ("auto", "client", "router")
# python-can's generic bus arguments (its CLI tools always pass single_handle) that a
# classical virtual bus honours by ignoring them.
_GENERIC_KWARGS = frozenset({"fd", "data_bitrate", "timing", "single_handle"})
# Attempts of auto mode: a listener found may vanish, or another bus may win the listen race.
_AUTO_ATTEMPTS = 3

# Wire bits per (extended, remote, dlc), worst-case stuffing, so the send path only indexes.
_BITS = [[[frame_bits(dlc, extended=ext, remote=rtr) for dlc in range(9)]
          for rtr in (False, True)] for ext in (False, True)]


class ReceivedMessage(can.Message):
    """A frame from the virtual bus: a ``can.Message`` stamped on arrival (``timestamp``,
    ``time.time()`` s), which also keeps what the sender put in the burst.

    ``sender_timestamp``: the sender's ``time.time()`` at send, s (a delayed frame keeps its
    original one, so its age can be checked); ``sender``: the sending bus's id;
    ``sequence``: the frame's sequence number at that sender.
    """

    __slots__ = ("sender", "sender_timestamp", "sequence")


@dataclass(frozen=True, slots=True)
class BusStats:
    """A snapshot of one bus's traffic since it opened.

    ``frames_sent`` / ``bits_sent`` / ``busy_time`` (s, at the bus's bitrate, worst-case
    stuffing) count what this bus put on the wire, injected error frames and duplicates
    included. ``frames_received`` counts frames that arrived from other buses,
    ``frames_filtered`` those of them the filters rejected. ``drops_seen`` is the number of
    frames missing from other senders' sequences, ``reorders_seen`` the bursts that arrived
    behind a later one: both stay 0 on a healthy transport, since injected faults happen before
    sequence numbers are given. ``faults`` counts the faults this bus injected.
    """

    frames_sent: int
    frames_received: int
    frames_filtered: int
    bits_sent: int
    busy_time: float
    drops_seen: int
    reorders_seen: int
    undecodable: int
    faults: FaultCounts


def _as_bool(name: str, value: object) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, int) and value in (0, 1):
        return bool(value)
    if isinstance(value, str) and value.lower() in ("true", "false", "1", "0", "yes", "no"):
        return value.lower() in ("true", "1", "yes")
    raise ValueError(f"{name}: expected a boolean, got {value!r}")


def _as_positive_int(name: str, value: object) -> int:
    try:
        number = int(value)  # type: ignore[call-overload]
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected an integer, got {value!r}") from None
    if number <= 0:
        raise ValueError(f"{name}: must be positive, got {number}")
    return number


class ZenohCanBus(can.BusABC):
    """python-can interface ``rcm_virtual``: a classical CAN bus shared across processes.

    :param channel: the bus name; buses with equal channel, endpoint and key prefix share it.
    :param can_filters: python-can filters, applied on arrival (frames that fail them are never
        queued). Error frames pass every filter, as SocketCAN delivers them by error mask.
    :param endpoint: Zenoh endpoint of the bus; default a Unix socket named after the channel
        (:func:`~drivers.transport.zenoh_session.default_endpoint`).
    :param mode: ``auto`` (connect as client if something listens on the endpoint, else listen
        as router), ``client`` or ``router``.
    :param key_prefix: Zenoh key prefix, ``rcm/<run-id>`` in a run; the key is
        ``<key_prefix>/can/<channel>``.
    :param bitrate: bit/s, for the wire-time accounting.
    :param receive_own_messages: also receive the frames this bus sends (``is_rx`` False).
    :param faults: a :class:`FaultPlan`, its text form or ``None``.
    :param config_file: a Zenoh configuration file (remote benches).
    :param allow_remote: accept endpoints beyond loopback (remote benches).
    :param session: an open Zenoh session of this process to carry the bus (the bench's
        processes keep one session each: a second one would add a hop to every frame); the bus
        does not close it. ``endpoint``, ``mode``, ``config_file`` and ``allow_remote`` are then
        the session's business.

    Every value may come as a string, as python-can's command-line tools pass them.
    """

    def __init__(self, channel: str = "bench", can_filters: can.typechecking.CanFilters |
                 None = None, *, endpoint: str | None = None, mode: str = "auto",
                 key_prefix: str = "rcm/local", bitrate: int | str = 1_000_000,
                 receive_own_messages: bool | str = False,
                 faults: FaultPlan | str | None = None, config_file: str | None = None,
                 allow_remote: bool | str = False, session: zenoh.Session | None = None,
                 **kwargs: Any) -> None:
        self._check_generic_kwargs(kwargs)
        channel = str(channel)
        if mode not in BUS_MODES:
            raise ValueError(f"mode: {mode!r} is not one of {BUS_MODES}")
        self.bitrate = _as_positive_int("bitrate", bitrate)
        self.receive_own_messages = _as_bool("receive_own_messages", receive_own_messages)
        self.endpoint = endpoint or default_endpoint(channel)
        self.key = f"{key_prefix.rstrip('/')}/can/{channel}"
        self.sender_id = int.from_bytes(os.urandom(8), "little")
        self._channel = channel
        # One queue item per burst: the reader wakes once per burst, not once per frame.
        self._inbox: Inbox[list[can.Message]] = Inbox()
        self._pending: collections.deque[can.Message] = collections.deque()
        self._filters_compiled: tuple[tuple[int, int, bool | None], ...] | None = None
        self._send_lock = threading.Lock()
        self._recv_lock = threading.Lock()
        self._next_seq = 0
        self._bus_off = False
        self._injector: FaultInjector | None = None
        self.faults = parse_faults(faults)
        self._delay_line: DelayLine[tuple[float, can.Message]] = DelayLine(
            self._transmit_delayed, name=f"rcm_virtual-{channel}-delay")
        self._sent = self._bits = 0
        self._received = self._filtered = self._drops = self._reorders = 0
        self._undecodable = 0
        self._expected_seq: dict[int, int] = {}
        super().__init__(channel, can_filters)
        try:
            self._owns_session = session is None
            if session is None:
                self._session, self.mode = self._open(mode, config_file,
                                                      _as_bool("allow_remote", allow_remote))
            else:
                self._session, self.mode = session, "shared session"
            # DROP, never BLOCK: a stalled receiver (a paused recorder) must cost that receiver
            # frames, which it sees as sequence gaps, not stall the sender's control loop (with
            # BLOCK it froze the bench for Zenoh's 5 s wait before closing the link).
            self._publisher = self._session.declare_publisher(
                self.key, congestion_control=zenoh.CongestionControl.DROP,
                reliability=zenoh.Reliability.RELIABLE, express=True,
                allowed_destination=zenoh.Locality.REMOTE)
            self._subscriber = self._session.declare_subscriber(
                self.key, self._on_sample, allowed_origin=zenoh.Locality.REMOTE)
        except zenoh.ZError as exc:
            self._is_shutdown = True
            raise can.CanInitializationError(
                f"rcm_virtual channel {channel!r} on {self.endpoint}: {exc}") from exc
        except BaseException:
            self._is_shutdown = True
            raise
        self.channel_info = f"rcm_virtual {channel!r} on {self.endpoint} as {self.mode}"

    @staticmethod
    def _check_generic_kwargs(kwargs: dict[str, Any]) -> None:
        # python-can's tools pass arguments meant for other interfaces (can.player passes
        # single_handle): name them in the log, as a typo would otherwise go unnoticed.
        if kwargs.get("fd") or kwargs.get("data_bitrate"):
            raise ValueError("rcm_virtual carries classical CAN only (no CAN FD)")
        unknown = sorted(set(kwargs) - _GENERIC_KWARGS)
        if unknown:
            LOG.warning("rcm_virtual: ignoring argument(s) %s", ", ".join(unknown))

    def _open(self, mode: str, config_file: str | None,
              allow_remote: bool) -> tuple[zenoh.Session, str]:
        """Open the session in the requested role; returns it and the role taken."""
        def as_client() -> zenoh.Session:
            return open_session(connect=[self.endpoint], mode="client",
                                config_file=config_file, allow_remote=allow_remote)

        def as_router() -> zenoh.Session:
            return open_session(listen=[self.endpoint], mode="router",
                                config_file=config_file, allow_remote=allow_remote)

        if mode == "client":
            return as_client(), "client"
        if mode == "router":
            return as_router(), "router"
        error: zenoh.ZError | None = None
        for _ in range(_AUTO_ATTEMPTS):
            try:
                if endpoint_is_live(self.endpoint):
                    return as_client(), "client"
                return as_router(), "router"
            except zenoh.ZError as exc:
                error = exc
        assert error is not None
        raise error

    # -- configuration ---------------------------------------------------------------------

    @property
    def faults(self) -> FaultPlan:
        """The fault plan injected on send; assigning one restarts its schedule and seed."""
        return self._fault_plan

    @faults.setter
    def faults(self, plan: FaultPlan | str | None) -> None:
        plan = parse_faults(plan)
        with self._send_lock:
            previous = self._injector.counts if self._injector else FaultCounts()
            self._fault_plan = plan
            self._injector = FaultInjector(plan) if plan.rules else None
            self._fault_base = previous

    def _apply_filters(self, filters: can.typechecking.CanFilters | None) -> None:
        # Filtering in the subscriber callback spares the queue and the Message objects of
        # frames nobody asked for, as a controller's acceptance filter does.
        self._filters_compiled = None if not filters else tuple(
            (f["can_id"] & f["can_mask"], f["can_mask"], f.get("extended"))  # type: ignore[misc]
            for f in filters)

    def _accepts(self, arbitration_id: int, flags: int) -> bool:
        filters = self._filters_compiled
        if filters is None or flags & FLAG_ERROR:
            return True
        extended = bool(flags & FLAG_EXTENDED)
        for can_id, mask, want_extended in filters:
            if want_extended is not None and want_extended != extended:
                continue
            if arbitration_id & mask == can_id:
                return True
        return False

    # -- sending ---------------------------------------------------------------------------

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        """Send one frame (a burst of one). ``timeout`` is not used: a link whose queue stays
        full (a stalled receiver) drops after Zenoh's wait before drop (1 ms), never blocks.

        :raises can.CanOperationError: when the bus is off.
        """
        self.send_burst((msg,))

    def send_burst(self, msgs: Sequence[can.Message]) -> None:
        """Send frames as one Zenoh message; receivers get them in this order.

        :raises ValueError: a frame classical CAN cannot carry (nothing is sent).
        :raises can.CanOperationError: the bus is off, or went off during this burst (the
            frames before that one were sent).
        """
        self._check_open()
        for msg in msgs:
            burst_codec.check_frame(msg)
        with self._send_lock:
            if self._bus_off:
                raise can.CanOperationError(f"{self.channel_info}: bus-off, restart with "
                                            f"bus.state = can.BusState.ACTIVE")
            injector = self._injector
            if injector is None:
                self._transmit(msgs, time.time())
                return
            now: list[can.Message] = []
            sender_time = time.time()
            for msg in msgs:
                verdict = injector.apply(msg)
                now.extend(verdict.now)
                for delay, late in verdict.later:
                    self._delay_line.put(delay, (sender_time, late))
                if verdict.bus_off:
                    self._transmit(now, sender_time)
                    self._enter_bus_off()
                    raise can.CanOperationError(f"{self.channel_info}: went bus-off (injected)")
            self._transmit(now, sender_time)

    def _transmit(self, frames: Sequence[can.Message], sender_time: float) -> None:
        """Put frames on the wire; the caller holds the send lock."""
        if not frames:
            return
        seq = self._next_seq
        self._publisher.put(burst_codec.encode_burst(self.sender_id, seq, sender_time, frames))
        self._next_seq = seq + len(frames)
        self._sent += len(frames)
        bits = 0
        for msg in frames:
            if msg.is_error_frame:
                bits += ERROR_FRAME_BITS
            else:
                bits += _BITS[msg.is_extended_id][msg.is_remote_frame][msg.dlc]
        self._bits += bits
        if self.receive_own_messages:
            for offset, msg in enumerate(frames):
                self._echo(msg, sender_time, seq + offset)
        else:
            # Every node sees a bus error, its transmitter included.
            for msg in frames:
                if msg.is_error_frame:
                    self._inbox.put([self._copy(msg, time.time(), True, sender_time, seq)])

    def _transmit_delayed(self, item: tuple[float, can.Message]) -> None:
        sender_time, msg = item
        with self._send_lock:
            if not self._bus_off and not self._is_shutdown:
                self._transmit((msg,), sender_time)

    def _echo(self, msg: can.Message, sender_time: float, seq: int) -> None:
        flags = (FLAG_ERROR if msg.is_error_frame else 0) | (
            FLAG_EXTENDED if msg.is_extended_id else 0)
        if self._accepts(msg.arbitration_id, flags):
            self._inbox.put([self._copy(msg, time.time(), False, sender_time, seq)])

    def _copy(self, msg: can.Message, timestamp: float, is_rx: bool, sender_time: float,
              seq: int) -> ReceivedMessage:
        copy = ReceivedMessage(
            timestamp=timestamp, arbitration_id=msg.arbitration_id,
            is_extended_id=msg.is_extended_id, is_remote_frame=msg.is_remote_frame,
            is_error_frame=msg.is_error_frame, dlc=msg.dlc, data=msg.data,
            channel=self._channel, is_rx=is_rx)
        copy.sender, copy.sender_timestamp, copy.sequence = self.sender_id, sender_time, seq
        return copy

    # -- bus state -------------------------------------------------------------------------

    def _enter_bus_off(self) -> None:
        """Go silent and tell this node, as SocketCAN does, with a CAN_ERR_BUSOFF frame."""
        self._bus_off = True
        self._inbox.put([self._copy(error_frame(CAN_ERR_BUSOFF), time.time(), True,
                                    time.time(), self._next_seq)])

    @property
    def state(self) -> can.BusState:
        """``ERROR`` while bus-off, else ``ACTIVE``."""
        return can.BusState.ERROR if self._bus_off else can.BusState.ACTIVE

    @state.setter
    def state(self, new_state: can.BusState) -> None:
        """``ACTIVE`` restarts a bus-off bus (like ``ip link set canX type can restart``, with a
        CAN_ERR_RESTARTED frame to this node); ``ERROR`` forces bus-off."""
        with self._send_lock:
            if new_state == can.BusState.ACTIVE:
                if self._bus_off:
                    self._bus_off = False
                    self._inbox.put([self._copy(error_frame(CAN_ERR_RESTARTED), time.time(),
                                                True, time.time(), self._next_seq)])
            elif new_state == can.BusState.ERROR:
                if not self._bus_off:
                    self._enter_bus_off()
            else:
                raise ValueError(f"rcm_virtual: state {new_state} is not supported")

    # -- receiving -------------------------------------------------------------------------

    def _on_sample(self, sample: zenoh.Sample) -> None:
        """Zenoh callback: decode a burst, count sequence gaps, queue what passes the filters."""
        payload = sample.payload.to_bytes()
        try:
            header = burst_codec.decode_header(payload)
        except burst_codec.BurstDecodeError:
            with self._recv_lock:
                self._undecodable += 1
            return
        arrival = time.time()
        accepted = []
        for arbitration_id, flags, dlc, data8 in burst_codec.iter_frames(payload):
            if self._accepts(arbitration_id, flags):
                accepted.append((arbitration_id, flags, dlc, data8))
        with self._recv_lock:
            expected = self._expected_seq.get(header.sender)
            if expected is not None:
                if header.first_seq > expected:
                    self._drops += header.first_seq - expected
                elif header.first_seq < expected:
                    self._reorders += 1
            end = header.first_seq + header.count
            self._expected_seq[header.sender] = end if expected is None else max(expected, end)
            self._received += header.count
            self._filtered += header.count - len(accepted)
        channel = self._channel
        batch = []
        for index, (arbitration_id, flags, dlc, data8) in enumerate(accepted):
            msg = ReceivedMessage(
                timestamp=arrival, arbitration_id=arbitration_id,
                is_extended_id=bool(flags & FLAG_EXTENDED),
                is_remote_frame=bool(flags & FLAG_REMOTE),
                is_error_frame=bool(flags & FLAG_ERROR), dlc=dlc,
                data=b"" if flags & FLAG_REMOTE else data8[:dlc], channel=channel, is_rx=True)
            msg.sender, msg.sender_timestamp = header.sender, header.sender_time
            msg.sequence = header.first_seq + index
            batch.append(msg)
        if batch:
            self._inbox.put(batch)

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        pending = self._pending
        while True:
            try:
                return pending.popleft(), True
            except IndexError:
                pass
            batch = self._inbox.get(timeout)
            if batch is None:
                return None, True
            pending.extend(batch)

    # -- accounting and life cycle -----------------------------------------------------------

    @property
    def stats(self) -> BusStats:
        """A snapshot of this bus's counters."""
        with self._send_lock:
            sent, bits = self._sent, self._bits
            injected = self._injector.counts if self._injector else FaultCounts()
            base = self._fault_base
        with self._recv_lock:
            received, filtered = self._received, self._filtered
            drops, reorders, undecodable = self._drops, self._reorders, self._undecodable
        faults = FaultCounts(**{name: getattr(base, name) + getattr(injected, name)
                                for name in FaultCounts.__slots__})
        return BusStats(frames_sent=sent, frames_received=received, frames_filtered=filtered,
                        bits_sent=bits, busy_time=bits / self.bitrate, drops_seen=drops,
                        reorders_seen=reorders, undecodable=undecodable, faults=faults)

    def wait_for_receivers(self, timeout: float) -> bool:
        """Wait until another bus on the channel subscribes, so that frames sent next reach
        it; ``True`` if one does within ``timeout`` seconds."""
        matched = threading.Event()

        def on_status(status: zenoh.MatchingStatus) -> None:
            if status.matching:
                matched.set()

        listener = self._publisher.declare_matching_listener(on_status)
        try:
            return self._publisher.matching_status.matching or matched.wait(timeout)
        finally:
            listener.undeclare()

    def _check_open(self) -> None:
        if self._is_shutdown:
            raise can.CanOperationError(f"{self.channel_info}: bus is shut down")

    def shutdown(self) -> None:
        """Close the Zenoh session; pending delayed frames are discarded. Idempotent."""
        if self._is_shutdown:
            return
        super().shutdown()
        self._delay_line.close()
        self._subscriber.undeclare()
        self._publisher.undeclare()
        if self._owns_session:
            self._session.close()
