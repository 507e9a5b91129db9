"""The one frame type the codecs speak: an 11-bit COB-ID and its data bytes."""

from typing import NamedTuple


class Frame(NamedTuple):
    """A classical CAN data frame as CANopen sees it (11-bit identifier, 0..8 data bytes).

    A NamedTuple, not a dataclass: frames are built and taken apart thousands of times a second.
    """

    can_id: int
    data: bytes


class FrameError(ValueError):
    """A frame that cannot be what its COB-ID says (wrong length, wrong command)."""

    def __init__(self, frame: Frame, reason: str) -> None:
        super().__init__(f"frame 0x{frame.can_id:03X}#{frame.data.hex().upper()}: {reason}")
        self.frame = frame
        self.reason = reason
