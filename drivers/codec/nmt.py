"""NMT module control, boot-up and heartbeat (CiA 301 §7.2.8)."""

from enum import IntEnum

from drivers.codec.frame import Frame, FrameError

NMT_COB_ID = 0x000
HEARTBEAT_BASE = 0x700
# How late a heartbeat may come and still be in time, for the consumers on both sides of the
# wire: one due exactly at its timeout is in time, and lockstep times, sums of periods in
# floating point, land a hair either side of it.
HEARTBEAT_TOLERANCE = 1e-6  # s: far below a period, far above floating-point error


class NmtCommand(IntEnum):
    """NMT module-control command specifiers (CiA 301 §7.2.8.3.1)."""

    START = 0x01
    STOP = 0x02
    ENTER_PRE_OPERATIONAL = 0x80
    RESET_NODE = 0x81
    RESET_COMMUNICATION = 0x82


class NmtState(IntEnum):
    """NMT states as a heartbeat reports them (CiA 301 §7.2.8.3.2)."""

    BOOTUP = 0x00
    STOPPED = 0x04
    OPERATIONAL = 0x05
    PRE_OPERATIONAL = 0x7F


def encode_nmt(command: NmtCommand, node: int) -> Frame:
    """NMT command to one node, or to all with node 0."""
    if not 0 <= node <= 127:
        raise ValueError(f"NMT node id {node} outside 0..127")
    return Frame(NMT_COB_ID, bytes((command, node)))


def decode_nmt(frame: Frame) -> tuple[NmtCommand, int]:
    """(command, addressed node; 0 = all) of an NMT frame."""
    if len(frame.data) != 2:
        raise FrameError(frame, "NMT command needs 2 bytes")
    try:
        return NmtCommand(frame.data[0]), frame.data[1]
    except ValueError:
        raise FrameError(frame, f"unknown NMT command 0x{frame.data[0]:02X}") from None


def pack_consumer_heartbeat(node: int, time_ms: int) -> int:
    """The u32 of a consumer heartbeat entry (0x1016 sub 1..): producer node << 16 | its
    timeout in ms (CiA 301 §7.5.2.19; node or time 0: the entry is not used)."""
    return node << 16 | time_ms


def unpack_consumer_heartbeat(value: int) -> tuple[int, int]:
    """(producer node, timeout in ms) of a consumer heartbeat entry's u32."""
    return (value >> 16) & 0x7F, value & 0xFFFF


def encode_heartbeat(node: int, state: NmtState) -> Frame:
    """Heartbeat (or, with BOOTUP, the boot-up message) of a node."""
    return Frame(HEARTBEAT_BASE + node, bytes((state,)))


def decode_heartbeat(frame: Frame) -> tuple[int, NmtState]:
    """(node, state) of a heartbeat or boot-up frame; bit 7 (node guarding's toggle) ignored."""
    if len(frame.data) != 1:
        raise FrameError(frame, "heartbeat needs 1 byte")
    try:
        return frame.can_id - HEARTBEAT_BASE, NmtState(frame.data[0] & 0x7F)
    except ValueError:
        raise FrameError(frame, f"unknown NMT state 0x{frame.data[0]:02X}") from None
