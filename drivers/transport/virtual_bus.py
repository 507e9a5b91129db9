"""The cross-process virtual CAN bus, python-can interface ``rcm_virtual``
(docs/architecture.md §4).

``can.Bus(interface="rcm_virtual", channel="bench")`` joins the channel: every bus on it
receives every frame the others send (never its own unless ``receive_own_messages``), in send
order per sender. Two carriers move the frames, behind one interface:

- ``local`` (the default): the kernel, between the processes of this machine
  (:mod:`drivers.transport.local_carrier`);
- ``zenoh``: Zenoh, where the bus must span machines or tools elsewhere must see it
  (:mod:`drivers.transport.zenoh_carrier`); chosen by ``carrier="zenoh"`` or by any of its
  arguments (``endpoint``, ``config_file``, ``session``).

A burst (:meth:`VirtualCanBus.send_burst`) travels as one payload: a cycle's RPDOs and SYNC
cost one write per member. The bench's own hot path moves raw frames
(:meth:`~VirtualCanBus.send_frames`, :meth:`~VirtualCanBus.recv_raw`) and builds no
``can.Message``; every other program uses python-can's API. The bus models the wire for
accounting — bits with worst-case stuffing, busy time at ``bitrate`` — but does not pace frames
to it, so lockstep runs go as fast as the machine allows. Faults
(:mod:`drivers.transport.faults`) are injected on the send side.
"""

import collections
import heapq
import itertools
import logging
import os
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import can

from drivers.transport import burst_codec
from drivers.transport.burst_codec import (
    FLAG_ERROR,
    FLAG_EXTENDED,
    FLAG_MARKER,
    FLAG_REMOTE,
    FRAME,
    HEADER,
    BurstHeader,
)
from drivers.transport.can_errors import CAN_ERR_BUSOFF, CAN_ERR_RESTARTED
from drivers.transport.delay_line import DelayLine
from drivers.transport.faults import (
    FaultCounts,
    FaultInjector,
    FaultPlan,
    InjectedFault,
    error_frame,
    parse_faults,
)
from drivers.transport.local_carrier import DEFAULT_SEND_TIMEOUT, DEFAULT_SPIN, LocalCarrier
from drivers.transport.wire import ERROR_FRAME_BITS, frame_bits

INTERFACE_NAME = "rcm_virtual"
CARRIERS = ("local", "zenoh")
LOG = logging.getLogger(__name__)
# python-can's generic bus arguments (its CLI tools always pass single_handle) that a
# classical virtual bus honours by ignoring them.
_GENERIC_KWARGS = frozenset({"fd", "data_bitrate", "timing", "single_handle"})
_MAX_STANDARD_ID = 0x7FF

# Wire bits per (extended, remote, dlc), worst-case stuffing, so the send path only indexes.
_BITS = [
    [[frame_bits(dlc, extended=ext, remote=rtr) for dlc in range(9)] for rtr in (False, True)]
    for ext in (False, True)
]
_DATA_BITS = _BITS[False][False]

RawFrame = tuple[int, int, bytes]
"""A received frame without a ``can.Message``: (arbitration id, burst_codec FLAG_* bits,
data bytes)."""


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
    frames missing from other senders' sequences (this bus did not read in time, or a Zenoh
    link dropped), ``reorders_seen`` the bursts that arrived behind a later one: both stay 0 on
    a healthy bus, since injected faults happen before sequence numbers are given.
    ``frames_undelivered`` counts frames this bus sent that a stalled member did not get (local
    carrier). ``bits_received`` are the wire bits (worst-case stuffing) of the frames received.
    ``faults`` counts the faults this bus injected.
    """

    frames_sent: int
    frames_received: int
    frames_filtered: int
    bits_sent: int
    busy_time: float
    drops_seen: int
    reorders_seen: int
    undecodable: int
    frames_undelivered: int
    bits_received: int
    faults: FaultCounts


def _as_bool(name: str, value: object) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, int) and value in (0, 1):
        return bool(value)
    if isinstance(value, str) and value.lower() in ("true", "false", "1", "0", "yes", "no"):
        return value.lower() in ("true", "1", "yes")
    raise ValueError(f"{name}: expected a boolean, got {value!r}")


def _as_positive(name: str, value: object, kind: type) -> Any:
    try:
        number = kind(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a {kind.__name__}, got {value!r}") from None
    if number <= 0:
        raise ValueError(f"{name}: must be positive, got {number}")
    return number


def _as_float(name: str, value: object) -> float:
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number, got {value!r}") from None


def _remaining(deadline: float | None) -> float | None:
    """s left until the monotonic ``deadline`` (never negative); None: no deadline."""
    return None if deadline is None else max(0.0, deadline - time.monotonic())


def _payload_bits(payload: bytes, count: int) -> int:
    """Wire bits of a payload's frames (worst-case stuffing), read off their records."""
    bits = 0
    for index in range(count):
        base = HEADER.size + index * FRAME.size
        flags, dlc = payload[base + 4], payload[base + 5]
        bits += (
            ERROR_FRAME_BITS
            if flags & FLAG_ERROR
            else _BITS[flags & FLAG_EXTENDED][bool(flags & FLAG_REMOTE)][min(dlc, 8)]
        )
    return bits


def _flags(msg: can.Message) -> int:
    return (
        (FLAG_EXTENDED if msg.is_extended_id else 0)
        | (FLAG_REMOTE if msg.is_remote_frame else 0)
        | (FLAG_ERROR if msg.is_error_frame else 0)
    )


class VirtualCanBus(can.BusABC):
    """python-can interface ``rcm_virtual``: a classical CAN bus shared across processes.

    :param channel: the bus name; buses with equal channel (and carrier settings) share it.
    :param can_filters: python-can filters, applied on arrival (frames that fail them are never
        queued). Error frames pass every filter, as SocketCAN delivers them by error mask.
    :param carrier: ``local`` or ``zenoh``; default ``zenoh`` when one of its arguments is
        given, else ``local``.
    :param directory: local carrier: the channel's directory instead of
        ``<socket dir>/can/<channel>`` (tests, benchmarks).
    :param send_timeout: local carrier: s a send waits for room at a member that does not
        read before its frames are dropped and counted.
    :param spin: local carrier: s a reader spins before it blocks while answers come that fast
        (a vCPU that halts wakes slowly); 0: never.
    :param endpoint: Zenoh endpoint of the bus; default a Unix socket named after the channel.
    :param mode: Zenoh: ``auto`` (connect as client if something listens on the endpoint,
        else listen as router), ``client`` or ``router``.
    :param key_prefix: Zenoh key prefix; the key is ``<key_prefix>/can/<channel>``.
    :param bitrate: bit/s, for the wire-time accounting.
    :param receive_own_messages: also receive the frames this bus sends (``is_rx`` False).
    :param faults: a :class:`FaultPlan`, its text form or ``None``.
    :param cycle_period: s; given, a burst's cycle marker is this bus's clock (a lockstep
        bench, docs/architecture.md §7): an injected delay counts cycles of this period instead of
        the monotonic clock (see :attr:`cycle_period`).
    :param config_file: a Zenoh configuration file (remote benches).
    :param allow_remote: accept Zenoh endpoints beyond loopback (remote benches).
    :param session: an open Zenoh session of this process to carry the bus (not closed by the
        bus).
    :param wait_before_drop: s the Zenoh carrier waits for room on a full link before it drops
        a burst (Zenoh's default 1 ms: a stalled member costs the others nothing); longer, a
        busy machine delays the frames rather than losing them (with a session of the bus's
        own).

    Every value may come as a string, as python-can's command-line tools pass them.
    """

    def __init__(
        self,
        channel: str = "bench",
        can_filters: can.typechecking.CanFilters | None = None,
        *,
        carrier: str | None = None,
        directory: str | None = None,
        send_timeout: float | str = DEFAULT_SEND_TIMEOUT,
        spin: float | str = DEFAULT_SPIN,
        endpoint: str | None = None,
        mode: str = "auto",
        key_prefix: str = "rcm/local",
        bitrate: int | str = 1_000_000,
        receive_own_messages: bool | str = False,
        faults: FaultPlan | str | None = None,
        cycle_period: float | str | None = None,
        config_file: str | None = None,
        allow_remote: bool | str = False,
        session: Any = None,
        wait_before_drop: float | str | None = None,
        **kwargs: Any,
    ) -> None:
        self._check_generic_kwargs(kwargs)
        channel = str(channel)
        zenoh_arguments = [
            name
            for name, value in (
                ("endpoint", endpoint),
                ("config_file", config_file),
                ("session", session),
                ("wait_before_drop", wait_before_drop),
                ("mode", None if mode == "auto" else mode),
            )
            if value is not None
        ]
        carrier = carrier or ("zenoh" if zenoh_arguments else "local")
        if carrier not in CARRIERS:
            raise ValueError(f"carrier: {carrier!r} is not one of {CARRIERS}")
        if carrier == "local" and zenoh_arguments:
            raise ValueError(f"{', '.join(zenoh_arguments)}: only for carrier zenoh")
        if carrier == "zenoh" and directory is not None:
            raise ValueError("directory: only for carrier local")
        self.bitrate = _as_positive("bitrate", bitrate, int)
        self.receive_own_messages = _as_bool("receive_own_messages", receive_own_messages)
        self.sender_id = int.from_bytes(os.urandom(8), "little")
        self._channel = channel
        self._own: collections.deque[ReceivedMessage] = collections.deque()
        self._pending: collections.deque[can.Message] = collections.deque()
        self._filters_compiled: tuple[tuple[int, int, bool | None], ...] | None = None
        self._send_lock = threading.Lock()
        self._recv_lock = threading.Lock()
        self._next_seq = 0
        self._bus_off = False
        self._injector: FaultInjector | None = None
        self.faults = parse_faults(faults)
        self._delay_line: DelayLine[tuple[float, can.Message]] = DelayLine(
            self._transmit_delayed, name=f"rcm_virtual-{channel}-delay"
        )
        # Delayed frames in bench time: (due marker, put order, frame).
        self._due: list[tuple[int, int, can.Message]] = []
        self._due_order = itertools.count()
        self._marker = 0  # the newest cycle marker this bus sent
        self.cycle_period = (
            None if cycle_period is None else _as_positive("cycle_period", cycle_period, float)
        )
        self._sent = self._bits = 0
        self._received = self._filtered = self._drops = self._reorders = 0
        self._undecodable = 0
        self._bits_received = 0
        self._expected_seq: dict[int, int] = {}
        super().__init__(channel, can_filters)
        try:
            if carrier == "local":
                self._carrier: Any = LocalCarrier(
                    channel,
                    directory=directory,
                    send_timeout=_as_positive("send_timeout", send_timeout, float),
                    spin=_as_float("spin", spin),
                )
                self.mode = "local"
            else:
                self._carrier = self._open_zenoh(
                    channel,
                    endpoint,
                    mode,
                    key_prefix,
                    config_file,
                    _as_bool("allow_remote", allow_remote),
                    session,
                    None
                    if wait_before_drop is None
                    else _as_positive("wait_before_drop", wait_before_drop, float),
                )
                self.mode = self._carrier.mode
        except OSError as exc:
            self._is_shutdown = True
            raise can.CanInitializationError(f"rcm_virtual channel {channel!r}: {exc}") from exc
        except BaseException:
            self._is_shutdown = True
            raise
        self.carrier = carrier
        self._max_frames = (self._carrier.max_payload - HEADER.size) // FRAME.size
        self.channel_info = f"rcm_virtual {channel!r}, {self._carrier.description}"

    @staticmethod
    def _open_zenoh(
        channel: str,
        endpoint: str | None,
        mode: str,
        key_prefix: str,
        config_file: str | None,
        allow_remote: bool,
        session: Any,
        wait_before_drop: float | None,
    ) -> Any:
        # Imported here: a local bus (every python-can tool's) does not load Zenoh at all.
        import zenoh

        from drivers.transport.zenoh_carrier import ZenohCarrier
        from drivers.transport.zenoh_session import ZenohOpenError

        try:
            return ZenohCarrier(
                channel,
                endpoint=endpoint,
                mode=mode,
                key_prefix=key_prefix,
                config_file=config_file,
                allow_remote=allow_remote,
                session=session,
                wait_before_drop=wait_before_drop,
            )
        except (zenoh.ZError, ZenohOpenError) as exc:
            raise can.CanInitializationError(
                f"rcm_virtual channel {channel!r} on Zenoh {endpoint or 'default'}: {exc}"
            ) from exc

    @staticmethod
    def _check_generic_kwargs(kwargs: dict[str, Any]) -> None:
        # python-can's tools pass arguments meant for other interfaces (can.player passes
        # single_handle): name them in the log, as a typo would otherwise go unnoticed.
        if kwargs.get("fd") or kwargs.get("data_bitrate"):
            raise ValueError("rcm_virtual carries classical CAN only (no CAN FD)")
        unknown = sorted(set(kwargs) - _GENERIC_KWARGS)
        if unknown:
            LOG.warning("rcm_virtual: ignoring argument(s) %s", ", ".join(unknown))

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

    @property
    def cycle_period(self) -> float | None:
        """None: injected delays count the monotonic clock. A period (s): the cycle markers of
        this bus's bursts count bench time (lockstep), and a frame delayed by ``delay`` s in
        the cycle of marker m goes out first in the burst of marker m + round(delay /
        period) (at least one cycle later), so that the same faults give the same run; its
        age is then in cycles, and it carries that burst's sender time."""
        return self._cycle_period

    @cycle_period.setter
    def cycle_period(self, period: float | None) -> None:
        if period is not None and not period > 0.0:
            raise ValueError(f"cycle_period: {period} s is not above 0")
        self._cycle_period = period

    def take_injected(self) -> list[InjectedFault]:
        """The faults injected since the previous call, in order; the first call starts the
        journal (a bus nobody asks keeps none)."""
        with self._send_lock:
            return self._injector.take_fired() if self._injector is not None else []

    def _apply_filters(self, filters: can.typechecking.CanFilters | None) -> None:
        # Filtering on arrival spares the Message objects of frames nobody asked for, as a
        # controller's acceptance filter does.
        self._filters_compiled = (
            None
            if not filters
            else tuple(
                (f["can_id"] & f["can_mask"], f["can_mask"], f.get("extended"))  # type: ignore[misc]
                for f in filters
            )
        )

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
        """Send one frame (a burst of one). ``timeout`` is not used: the local carrier waits
        at most ``send_timeout`` for a member that does not read, Zenoh drops after its wait
        before drop (1 ms); neither blocks for long.

        :raises can.CanOperationError: when the bus is off.
        """
        self.send_burst((msg,))

    def send_burst(self, msgs: Sequence[can.Message], marker: int = 0) -> None:
        """Send frames as one burst; receivers get them in this order. ``marker``: as for
        :meth:`send_frames`, carried even when faults leave no frame to send.

        :raises ValueError: a frame classical CAN cannot carry (nothing is sent).
        :raises can.CanOperationError: the bus is off, or went off during this burst (the
            frames before that one were sent).
        """
        self._check_open()
        for msg in msgs:
            burst_codec.check_frame(msg)
        with self._send_lock:
            self._check_bus_on()
            injector = self._injector
            if injector is None:
                self._transmit(msgs, time.time(), marker)
                return
            sender_time = time.time()
            period = self._cycle_period
            if period is not None and marker > self._marker:
                self._marker = marker
            now = self._take_due() if period is not None and marker else []
            for msg in msgs:
                verdict = injector.apply(msg)
                now.extend(verdict.now)
                for delay, late in verdict.later:
                    if period is None:
                        self._delay_line.put(delay, (sender_time, late))
                    else:
                        due = self._marker + max(1, round(delay / period))
                        heapq.heappush(self._due, (due, next(self._due_order), late))
                if verdict.bus_off:
                    self._transmit(now, sender_time)
                    self._enter_bus_off()
                    raise can.CanOperationError(f"{self.channel_info}: went bus-off (injected)")
            self._transmit(now, sender_time, marker)

    def _take_due(self) -> list[can.Message]:
        """The delayed frames due by the newest marker (bench time), in due order: they open
        that cycle's burst, and so arrive in it (and are recorded at its bench time)."""
        due: list[can.Message] = []
        while self._due and self._due[0][0] <= self._marker:
            due.append(heapq.heappop(self._due)[2])
        return due

    def send_frames(self, frames: Sequence[tuple[int, bytes]], marker: int = 0) -> None:
        """Send 11-bit data frames ``(can_id, data)`` as one burst, without ``can.Message``
        objects (the bench's hot path); otherwise as :meth:`send_burst`. ``marker`` (> 0)
        rides beside the frames: the cycle marker of a lockstep emulator (the number of SYNCs
        it has handled), which no fault touches.

        :raises ValueError: an id beyond 11 bits or more than 8 data bytes (nothing is sent).
        :raises can.CanOperationError: the bus is off.
        """
        if (
            self._injector is not None
            or self.receive_own_messages
            or len(frames) > self._max_frames
        ):
            self.send_burst(
                [
                    can.Message(arbitration_id=can_id, data=data, is_extended_id=False)
                    for can_id, data in frames
                ],
                marker,
            )
            return
        self._check_open()
        bits = 0
        for can_id, data in frames:
            if not 0 <= can_id <= _MAX_STANDARD_ID or len(data) > 8:
                raise ValueError(
                    f"frame 0x{can_id:X}#{bytes(data).hex()}: not an 11-bit "
                    f"classical CAN data frame"
                )
            bits += _DATA_BITS[len(data)]
        with self._send_lock:
            self._check_bus_on()
            seq = self._next_seq
            self._carrier.send(
                burst_codec.encode_data_frames(self.sender_id, seq, time.time(), frames, marker),
                len(frames),
            )
            self._next_seq = seq + len(frames)
            self._sent += len(frames)
            self._bits += bits

    def _check_bus_on(self) -> None:
        if self._bus_off:
            raise can.CanOperationError(
                f"{self.channel_info}: bus-off, restart with bus.state = can.BusState.ACTIVE"
            )

    def _transmit(self, frames: Sequence[can.Message], sender_time: float, marker: int = 0) -> None:
        """Put frames on the wire, ``marker`` with the last part (alone when there are no
        frames); the caller holds the send lock."""
        if not frames and marker:
            self._carrier.send(
                burst_codec.encode_burst(self.sender_id, self._next_seq, sender_time, (), marker), 0
            )
        for start in range(0, len(frames), self._max_frames):
            part = frames[start : start + self._max_frames]
            seq = self._next_seq
            last = start + self._max_frames >= len(frames)
            self._carrier.send(
                burst_codec.encode_burst(
                    self.sender_id, seq, sender_time, part, marker if last else 0
                ),
                len(part),
            )
            self._next_seq = seq + len(part)
            self._sent += len(part)
            bits = 0
            for msg in part:
                if msg.is_error_frame:
                    bits += ERROR_FRAME_BITS
                else:
                    bits += _BITS[msg.is_extended_id][msg.is_remote_frame][msg.dlc]
            self._bits += bits
            for offset, msg in enumerate(part):
                if self.receive_own_messages:
                    if self._accepts(msg.arbitration_id, _flags(msg)):
                        self._deliver_own(msg, False, sender_time, seq + offset)
                elif msg.is_error_frame:  # every node sees a bus error, its transmitter too
                    self._deliver_own(msg, True, sender_time, seq + offset)

    def _transmit_delayed(self, item: tuple[float, can.Message]) -> None:
        sender_time, msg = item
        with self._send_lock:
            if not self._bus_off and not self._is_shutdown:
                self._transmit((msg,), sender_time)

    def _deliver_own(self, msg: can.Message, is_rx: bool, sender_time: float, seq: int) -> None:
        """Queue a frame of this bus for its own reader, and wake the reader."""
        copy = ReceivedMessage(
            timestamp=time.time(),
            arbitration_id=msg.arbitration_id,
            is_extended_id=msg.is_extended_id,
            is_remote_frame=msg.is_remote_frame,
            is_error_frame=msg.is_error_frame,
            dlc=msg.dlc,
            data=msg.data,
            channel=self._channel,
            is_rx=is_rx,
        )
        copy.sender, copy.sender_timestamp, copy.sequence = self.sender_id, sender_time, seq
        self._own.append(copy)
        self._carrier.wake()

    # -- bus state -------------------------------------------------------------------------

    def _enter_bus_off(self) -> None:
        """Go silent and tell this node, as SocketCAN does, with a CAN_ERR_BUSOFF frame."""
        self._bus_off = True
        self._deliver_own(error_frame(CAN_ERR_BUSOFF), True, time.time(), self._next_seq)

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
                    self._deliver_own(
                        error_frame(CAN_ERR_RESTARTED), True, time.time(), self._next_seq
                    )
            elif new_state == can.BusState.ERROR:
                if not self._bus_off:
                    self._enter_bus_off()
            else:
                raise ValueError(f"rcm_virtual: state {new_state} is not supported")

    # -- receiving -------------------------------------------------------------------------

    def _next(self, timeout: float | None) -> ReceivedMessage | tuple[BurstHeader, bytes] | None:
        """This bus's own next frame, or the next payload of another bus with its header (its
        sequence numbers accounted), waiting up to ``timeout`` s; None when none came."""
        own, carrier = self._own, self._carrier
        deadline = None if timeout is None else time.monotonic() + timeout
        remaining = timeout
        while True:
            if own:
                return own.popleft()
            payload = carrier.recv(remaining)
            if payload is None:
                return None
            if payload:  # empty: woken for an own frame
                header = self._account(payload)
                if header is not None:
                    return header, payload
            if deadline is not None:
                remaining = deadline - time.monotonic()
                if remaining <= 0.0 and not own:
                    return None

    def _account(self, payload: bytes) -> BurstHeader | None:
        """Count a payload's frames and sequence gaps; its header, None if undecodable."""
        try:
            header = burst_codec.decode_header(payload)
        except burst_codec.BurstDecodeError:
            with self._recv_lock:
                self._undecodable += 1
            return None
        sender, first_seq, count = header.sender, header.first_seq, header.count
        with self._recv_lock:
            expected = self._expected_seq.get(sender)
            if expected is None or first_seq == expected:
                self._expected_seq[sender] = first_seq + count
            elif first_seq > expected:
                self._drops += first_seq - expected
                self._expected_seq[sender] = first_seq + count
                LOG.warning(
                    "%s: %d frames of sender %016x lost (not read in time)",
                    self.channel_info,
                    first_seq - expected,
                    sender,
                )
            else:
                self._reorders += 1
                self._expected_seq[sender] = max(expected, first_seq + count)
            self._received += count
            self._bits_received += _payload_bits(payload, count)
        return header

    def recv_raw(self, timeout: float | None = None) -> list[RawFrame] | None:
        """The frames of the next burst that pass the filters (possibly none), without
        ``can.Message`` objects: the bench's hot path; a burst's cycle marker comes last, as
        ``(marker, FLAG_MARKER, b"")``. None when nothing came within ``timeout`` s. Use either
        this or python-can's ``recv`` on one bus, not both."""
        item = self._next(timeout)
        if item is None:
            return None
        if isinstance(item, ReceivedMessage):
            return [(item.arbitration_id, _flags(item), bytes(item.data))]
        header, payload = item
        frames = [
            (arbitration_id, flags, b"" if flags & FLAG_REMOTE else data8[:dlc])
            for arbitration_id, flags, dlc, data8 in burst_codec.iter_frames(payload)
        ]
        if self._filters_compiled is not None:
            accepts = self._accepts
            kept = [f for f in frames if accepts(f[0], f[1])]
            with self._recv_lock:
                self._filtered += len(frames) - len(kept)
            frames = kept
        if header.marker:
            frames.append((header.marker, FLAG_MARKER, b""))
        return frames

    def recv_payload(self, timeout: float | None = None) -> bytes | None:
        """The next burst payload of another bus exactly as it came (the
        :mod:`~drivers.transport.burst_codec` format: sender id, sequence numbers, every
        frame, unfiltered), for taps that record the bus; None when none came in ``timeout`` s.
        This bus's own frames are skipped."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            item = self._next(_remaining(deadline))
            if item is None:
                return None
            if not isinstance(item, ReceivedMessage):
                return item[1]
            if deadline is not None and time.monotonic() >= deadline:
                return None

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        pending = self._pending
        if pending:
            return pending.popleft(), True
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            item = self._next(_remaining(deadline))
            if item is None:
                return None, True
            if isinstance(item, ReceivedMessage):
                return item, True
            self._queue_messages(*item)
            if pending:
                return pending.popleft(), True

    def _queue_messages(self, header: BurstHeader, payload: bytes) -> None:
        arrival = time.time()
        channel, pending, accepts = self._channel, self._pending, self._accepts
        filtered = 0
        for index, (arbitration_id, flags, dlc, data8) in enumerate(
            burst_codec.iter_frames(payload)
        ):
            if not accepts(arbitration_id, flags):
                filtered += 1
                continue
            msg = ReceivedMessage(
                timestamp=arrival,
                arbitration_id=arbitration_id,
                is_extended_id=bool(flags & FLAG_EXTENDED),
                is_remote_frame=bool(flags & FLAG_REMOTE),
                is_error_frame=bool(flags & FLAG_ERROR),
                dlc=dlc,
                data=b"" if flags & FLAG_REMOTE else data8[:dlc],
                channel=channel,
                is_rx=True,
            )
            msg.sender, msg.sender_timestamp = header.sender, header.sender_time
            msg.sequence = header.first_seq + index
            pending.append(msg)
        if filtered:
            with self._recv_lock:
                self._filtered += filtered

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
        faults = FaultCounts(
            **{
                name: getattr(base, name) + getattr(injected, name)
                for name in FaultCounts.__slots__
            }
        )
        return BusStats(
            frames_sent=sent,
            frames_received=received,
            frames_filtered=filtered,
            bits_sent=bits,
            busy_time=bits / self.bitrate,
            drops_seen=drops,
            reorders_seen=reorders,
            undecodable=undecodable,
            frames_undelivered=self._carrier.dropped,
            bits_received=self._bits_received,
            faults=faults,
        )

    def wait_for_receivers(self, timeout: float) -> bool:
        """Wait until another bus is on the channel, so that frames sent next reach it;
        ``True`` if one is within ``timeout`` seconds."""
        return self._carrier.wait_for_receivers(timeout)

    def _check_open(self) -> None:
        if self._is_shutdown:
            raise can.CanOperationError(f"{self.channel_info}: bus is shut down")

    def shutdown(self) -> None:
        """Leave the channel; pending delayed frames are discarded. Idempotent."""
        if self._is_shutdown:
            return
        super().shutdown()
        self._delay_line.close()
        self._carrier.close()
