"""Limiting the target torque of the master's RPDO1 frames (CiA 402 0x6071) to a safe value,
for a replay onto a bus where real drives may listen (pure: frames in, frames out).

RPDO1 carries the controlword (0x6040, u16) and the target torque (0x6071, i16, ‰ of the
motor's rated torque 0x6076) at COB-ID 0x200 + node, as the bench maps it
(:data:`drivers.cia402.objects.RPDO1_MAPPING`).
"""

from drivers.cia402.objects import RPDO1_MAPPING
from drivers.codec.frame import NODE_ID_MASK, Frame
from drivers.codec.pdo import RPDO_BASES, PdoCodec

_RPDO1 = PdoCodec(RPDO1_MAPPING)
_RPDO1_BASE = RPDO_BASES[0]


def is_rpdo1(frame: Frame) -> bool:
    """Whether ``frame`` is an RPDO1 of a node (COB-ID 0x201 … 0x27F) as the bench maps it."""
    return (
        _RPDO1_BASE < frame.can_id <= _RPDO1_BASE + NODE_ID_MASK
        and len(frame.data) == _RPDO1.length
    )


def limit_torque(frame: Frame, limit: int) -> tuple[Frame, bool]:
    """``frame`` with an RPDO1's target torque held to ±``limit`` ‰; whether it was changed.
    Any other frame is returned as it is."""
    if not is_rpdo1(frame):
        return frame, False
    controlword, torque = _RPDO1.decode(frame)
    held = max(-limit, min(limit, torque))
    if held == torque:
        return frame, False
    return _RPDO1.encode(frame.can_id, controlword, held), True
