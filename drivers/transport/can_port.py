"""The bench's one door to python-can: CANopen frames in and out of any python-can bus.

Everything above this module speaks `Frame` (11-bit COB-ID and bytes). 29-bit and RTR frames are
never interpreted as CANopen: they are counted and skipped. Error frames become `BusError`
values, so a bus-off or error-passive report reaches the master instead of vanishing.
"""

import time
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum

import can

from drivers.codec.frame import Frame

# SocketCAN error-frame classes (linux/can/error.h), as python-can reports them in the id.
_CAN_ERR_CRTL = 0x00000004
_CAN_ERR_BUSOFF = 0x00000040
_CAN_ERR_RESTARTED = 0x00000100
# data[1] of a controller-problem error frame
_CRTL_WARNING = 0x04 | 0x08
_CRTL_PASSIVE = 0x10 | 0x20


class BusErrorKind(Enum):
    """What an error frame reports."""

    BUS_OFF = "bus-off"
    ERROR_PASSIVE = "error passive"
    ERROR_WARNING = "error warning"
    RESTARTED = "restarted after bus-off"
    OTHER = "error frame"


@dataclass(frozen=True, slots=True)
class BusError:
    """A decoded error frame: its kind and the raw error class bits."""

    kind: BusErrorKind
    error_class: int
    timestamp: float


def classify_error_frame(msg: can.Message) -> BusError:
    """The kind of a python-can error frame (SocketCAN error classes)."""
    error_class = msg.arbitration_id
    if error_class & _CAN_ERR_BUSOFF:
        kind = BusErrorKind.BUS_OFF
    elif error_class & _CAN_ERR_RESTARTED:
        kind = BusErrorKind.RESTARTED
    elif error_class & _CAN_ERR_CRTL and len(msg.data) > 1 and msg.data[1] & _CRTL_PASSIVE:
        kind = BusErrorKind.ERROR_PASSIVE
    elif error_class & _CAN_ERR_CRTL and len(msg.data) > 1 and msg.data[1] & _CRTL_WARNING:
        kind = BusErrorKind.ERROR_WARNING
    else:
        kind = BusErrorKind.OTHER
    return BusError(kind, error_class, msg.timestamp)


class CanPort:
    """Sends and receives CANopen frames on a python-can bus it owns."""

    def __init__(self, bus: can.BusABC) -> None:
        self.bus = bus
        self.ignored = 0  # 29-bit or RTR frames seen and not interpreted
        # A burst (RPDOs + SYNC, one drive's TPDOs) travels as one message where the bus can.
        self._send_burst = getattr(bus, "send_burst", None)

    def send(self, frame: Frame) -> None:
        """Send one frame."""
        self.bus.send(
            can.Message(arbitration_id=frame.can_id, data=frame.data, is_extended_id=False)
        )

    def send_many(self, frames: Sequence[Frame]) -> None:
        """Send frames in order, as one burst on buses that support it."""
        msgs = [
            can.Message(arbitration_id=f.can_id, data=f.data, is_extended_id=False) for f in frames
        ]
        if self._send_burst is not None:
            self._send_burst(msgs)
        else:
            for msg in msgs:
                self.bus.send(msg)

    def recv(self, timeout: float | None = 0.0) -> Frame | BusError | None:
        """The next CANopen frame or bus error, None when none came within `timeout` (s)."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            msg = self.bus.recv(timeout)
            if msg is None:
                return None
            if msg.is_error_frame:
                return classify_error_frame(msg)
            if not (msg.is_extended_id or msg.is_remote_frame):
                return Frame(msg.arbitration_id, bytes(msg.data))
            self.ignored += 1
            if deadline is not None:
                timeout = max(0.0, deadline - time.monotonic())

    def close(self) -> None:
        """Shut the bus down (idempotent)."""
        self.bus.shutdown()


def open_port(interface: str, channel: str, **kwargs: object) -> CanPort:
    """A port on `can.Bus(interface=..., channel=..., **kwargs)`; e.g. ("rcm_virtual", "bench")
    for the bench's virtual bus or ("socketcan", "can0") for real drives."""
    return CanPort(can.Bus(interface=interface, channel=channel, **kwargs))
