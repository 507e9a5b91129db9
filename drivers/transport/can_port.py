"""The bench's one door to python-can: CANopen frames in and out of any python-can bus.

Everything above this module speaks `Frame` (11-bit COB-ID and bytes). 29-bit and RTR frames are
never interpreted as CANopen: they are counted and skipped. Error frames become `BusError`
values, so a bus-off or error-passive report reaches the master instead of vanishing.
"""

import collections
import socket
import time
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum
from typing import NamedTuple, Self

import can

from drivers.codec.frame import Frame
from drivers.transport import local_carrier
from drivers.transport.burst_codec import FLAG_ERROR, FLAG_MARKER
from drivers.transport.can_errors import (
    CAN_ERR_BUSOFF,
    CAN_ERR_CRTL,
    CAN_ERR_CRTL_RX_PASSIVE,
    CAN_ERR_CRTL_RX_WARNING,
    CAN_ERR_CRTL_TX_PASSIVE,
    CAN_ERR_CRTL_TX_WARNING,
    CAN_ERR_RESTARTED,
)
from drivers.transport.faults import InjectedFault
from drivers.transport.virtual_bus import INTERFACE_NAME as VIRTUAL_INTERFACE

_CRTL_WARNING = CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING
_CRTL_PASSIVE = CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE


class BusErrorKind(Enum):
    """What an error frame reports."""

    BUS_OFF = "bus-off"
    ERROR_PASSIVE = "error passive"
    ERROR_WARNING = "error warning"
    RESTARTED = "restarted after bus-off"
    OTHER = "error frame"
    SEND_FAILED = "send failed"  # no error frame: the bus refused a frame (bus-off, link down)


@dataclass(frozen=True, slots=True)
class BusError:
    """A decoded error frame (its kind and the raw error class bits), or a send the bus
    refused (``detail``: the bus's words)."""

    kind: BusErrorKind
    error_class: int
    timestamp: float
    detail: str = ""


def classify_error_frame(msg: can.Message) -> BusError:
    """The kind of a python-can error frame (SocketCAN error classes)."""
    error_class = msg.arbitration_id
    if error_class & CAN_ERR_BUSOFF:
        kind = BusErrorKind.BUS_OFF
    elif error_class & CAN_ERR_RESTARTED:
        kind = BusErrorKind.RESTARTED
    elif error_class & CAN_ERR_CRTL and len(msg.data) > 1 and msg.data[1] & _CRTL_PASSIVE:
        kind = BusErrorKind.ERROR_PASSIVE
    elif error_class & CAN_ERR_CRTL and len(msg.data) > 1 and msg.data[1] & _CRTL_WARNING:
        kind = BusErrorKind.ERROR_WARNING
    else:
        kind = BusErrorKind.OTHER
    return BusError(kind, error_class, msg.timestamp)


class CycleMarker(NamedTuple):
    """A lockstep emulator's word that it has answered SYNC number ``syncs`` (counted since it
    started): everything it sends for that SYNC came before (docs/architecture.md §7)."""

    syncs: int


class CanPort:
    """Sends and receives CANopen frames on a python-can bus it owns.

    On the virtual bus it moves raw frames (``send_frames`` / ``recv_raw``: a burst in one
    write, no ``can.Message``); on any other bus it goes through python-can's API.
    """

    def __init__(self, bus: can.BusABC) -> None:
        self.bus = bus
        self.ignored = 0  # 29-bit or RTR frames seen and not interpreted
        self.send_failures = 0  # sends the bus refused (see send_many)
        self._failing = False
        self._send_frames = getattr(bus, "send_frames", None)
        self._recv_raw = getattr(bus, "recv_raw", None)
        self._take_injected = getattr(bus, "take_injected", None)
        self._pending: collections.deque[Frame | BusError | CycleMarker] = collections.deque()
        self._periodic: can.broadcastmanager.CyclicSendTaskABC | None = None

    def send(self, frame: Frame) -> None:
        """Send one frame."""
        self.send_many((frame,))

    def send_many(self, frames: Sequence[Frame], marker: int = 0) -> None:
        """Send frames in order, as one burst on buses that support it, with the cycle marker
        ``marker`` (> 0) beside them where the bus can carry one (the virtual bus).

        A bus that refuses (python-can's ``CanOperationError``: bus-off, interface down) is a
        bus event, not an exception: a :class:`BusError` of kind ``SEND_FAILED`` is received
        next (once per run of failures), so that the loop stops the drives as for any other bus
        fault instead of unwinding past them; ``send_failures`` counts the refused sends."""
        try:
            if self._send_frames is not None:
                self._send_frames(frames, marker)
            else:
                for f in frames:
                    self.bus.send(
                        can.Message(arbitration_id=f.can_id, data=f.data, is_extended_id=False)
                    )
        except can.CanOperationError as refused:
            self.send_failures += 1
            if not self._failing:
                self._failing = True
                self._pending.append(
                    BusError(BusErrorKind.SEND_FAILED, 0, time.time(), str(refused))
                )
            return
        self._failing = False

    def send_periodic(self, frame: Frame, period: float) -> None:
        """Have the bus send ``frame`` every ``period`` s by itself until ``stop_periodic`` or
        ``close``: python-can's ``send_periodic``, the kernel's broadcast manager on SocketCAN
        (timed by the kernel, not by this process), a python-can thread on other buses."""
        self.stop_periodic()
        self._periodic = self.bus.send_periodic(
            can.Message(arbitration_id=frame.can_id, data=frame.data, is_extended_id=False),
            period,
            store_task=False,
        )

    def stop_periodic(self) -> None:
        """Stop the periodic sending (idempotent)."""
        task, self._periodic = self._periodic, None
        if task is not None:
            task.stop()

    def take_injected(self) -> list[InjectedFault]:
        """The faults the bus injected into this port's frames since the previous call (the
        virtual bus's fault plan; none on any other bus)."""
        return self._take_injected() if self._take_injected is not None else []

    def recover(self) -> bool:
        """After refused sends, restart the bus (a CAN controller's bus-off recovery, which
        SocketCAN does on its own with restart-ms) so that a protective stop reaches the
        drives; re-enabling them stays the operator's. Whether the bus takes frames again
        (True at once for a bus that never refused)."""
        if not self._failing:
            return True
        try:
            self.bus.state = can.BusState.ACTIVE
        except (NotImplementedError, can.CanError):
            return False
        self._failing = False
        return True

    def recv(self, timeout: float | None = 0.0) -> Frame | BusError | CycleMarker | None:
        """The next CANopen frame, bus error or cycle marker, None when none came within
        `timeout` (s)."""
        pending = self._pending
        if pending:
            return pending.popleft()
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            if self._recv_raw is not None:
                self._take_raw(timeout)
            else:
                self._take_message(timeout)
            if pending:
                return pending.popleft()
            if deadline is not None:
                timeout = deadline - time.monotonic()
                if timeout <= 0.0:
                    return None

    def _take_raw(self, timeout: float | None) -> None:
        frames = self._recv_raw(timeout)
        if not frames:
            return
        pending = self._pending
        for arbitration_id, flags, data in frames:
            if not flags:
                pending.append(Frame(arbitration_id, data))
            elif flags & FLAG_MARKER:
                pending.append(CycleMarker(arbitration_id))
            elif flags & FLAG_ERROR:
                pending.append(
                    classify_error_frame(
                        can.Message(
                            arbitration_id=arbitration_id,
                            is_error_frame=True,
                            data=data,
                            timestamp=time.time(),
                        )
                    )
                )
            else:
                self.ignored += 1

    def _take_message(self, timeout: float | None) -> None:
        msg = self.bus.recv(timeout)
        if msg is None:
            return
        if msg.is_error_frame:
            self._pending.append(classify_error_frame(msg))
        elif not (msg.is_extended_id or msg.is_remote_frame):
            self._pending.append(Frame(msg.arbitration_id, bytes(msg.data)))
        else:
            self.ignored += 1

    def close(self) -> None:
        """Stop the periodic sending and shut the bus down (idempotent)."""
        self.stop_periodic()
        self.bus.shutdown()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def periodic_sync_supported(interface: str) -> bool:
    """Whether a SYNC sent by the bus itself (``send_periodic``) suits ``interface``: every
    python-can interface but the bench's virtual bus, whose cycle burst carries the SYNC beside
    the RPDOs and the lockstep cycle marker (docs/architecture.md §7)."""
    return interface != VIRTUAL_INTERFACE


def periodic_echo_options(interface: str) -> dict[str, object]:
    """The bus options under which the master sees the SYNC its bus sends periodically: on
    SocketCAN the broadcast manager's frames reach the master's raw socket by the kernel's
    loopback (its own raw frames, not wanted, do not); elsewhere the bus must hand the
    master its own frames (``receive_own_messages``: python-can's ``virtual``, kvaser, …)."""
    return {} if interface == "socketcan" else {"receive_own_messages": True}


def interface_problem(interface: str) -> str | None:
    """Why python-can has no interface named ``interface`` (with the ones it has), or None."""
    known = can.interfaces.VALID_INTERFACES
    if interface in known:
        return None
    return f"no python-can interface {interface!r} (known: {', '.join(sorted(known))})"


def channel_problem(interface: str, channel: str) -> str | None:
    """Why ``channel`` cannot be opened on ``interface`` here, as far as that can be told
    without opening it (the virtual bus's channel names; SocketCAN's kernel support and network
    interfaces), or None. The message names the interface and the channel."""
    if interface == VIRTUAL_INTERFACE:
        problem = local_carrier.channel_problem(channel)
        return None if problem is None else f"{interface} {problem}"
    if interface == "socketcan":
        try:
            socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW).close()
        except (AttributeError, OSError) as exc:
            reason = getattr(exc, "strerror", None) or "no AF_CAN"
            return (
                f"socketcan channel {channel!r}: this machine's kernel has no SocketCAN "
                f"support ({reason})"
            )
        try:
            socket.if_nametoindex(channel)
        except OSError:
            return (
                f"socketcan channel {channel!r}: no such network interface here (a virtual "
                f"one: ip link add dev {channel} type vcan && ip link set up {channel})"
            )
    return None


def open_port(interface: str, channel: str, **kwargs: object) -> CanPort:
    """A port on `can.Bus(interface=..., channel=..., **kwargs)`; e.g. ("rcm_virtual", "bench")
    for the bench's virtual bus or ("socketcan", "can0") for real drives."""
    return CanPort(can.Bus(interface=interface, channel=channel, **kwargs))
