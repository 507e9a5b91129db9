"""The one frame type the codecs speak: an 11-bit COB-ID and its data bytes."""

from typing import NamedTuple

# An 11-bit COB-ID of CiA 301's pre-defined connection set (§7.3.5) is a function code (bits
# 7..10: NMT, SYNC/EMCY, PDO, SDO, heartbeat …) plus the node id (bits 0..6).
FUNCTION_CODE_MASK = 0x780
NODE_ID_MASK = 0x7F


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
