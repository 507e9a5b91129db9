"""The physical layer of classical CAN as arithmetic: bits per frame, wire time, bus load.

Pure functions on plain ints and floats. Bit counts include the 3-bit interframe space, so
that the sum over the frames of a cycle is the time the bus is really busy. Worst-case bit
stuffing follows the usual bound (Tindell, Davis et al.): of the ``g`` bits from SOF to the end
of the CRC, at most ``(g - 1) // 4`` stuff bits are inserted.

Checked against cia402.md "Timing facts": an 8-byte 11-bit frame is 111 bits without stuffing
and 135 with worst-case stuffing; a SYNC frame (0 bytes) is 47..55 bits.
"""

from collections.abc import Sequence
from dataclasses import dataclass, field

from bench_common.config_fields import field_doc

#: Bits of an 11-bit data frame outside the data field: SOF 1, id 11, RTR 1, IDE 1, r0 1,
#: DLC 4, CRC 15, CRC delimiter 1, ACK slot + delimiter 2, EOF 7, interframe space 3.
_BASE_BITS_STANDARD = 47
#: The 29-bit format adds SRR 1, the 18-bit id extension and r1 1.
_BASE_BITS_EXTENDED = 67
#: Bits exposed to stuffing (SOF .. end of CRC) outside the data field.
_STUFFABLE_BITS_STANDARD = 34
_STUFFABLE_BITS_EXTENDED = 54
#: An error frame as seen on the bus: superposed error flags (at most 12 bits), the 8-bit
#: error delimiter and the interframe space. Never stuffed.
ERROR_FRAME_BITS = 12 + 8 + 3

MAX_CLASSICAL_DLC = 8


class BusLoadError(ValueError):
    """The frames of one cycle do not fit into the cycle at the given bitrate."""


@dataclass(frozen=True, slots=True)
class FrameShape:
    """What the wire time of a classical CAN frame depends on.

    ``dlc`` is the data length in bytes (0..8); a remote frame carries no data field whatever
    its dlc says.
    """

    dlc: int = field(metadata=field_doc("data length code, bytes", 0, 8))
    extended: bool = field(default=False, metadata=field_doc("29-bit identifier"))
    remote: bool = field(default=False, metadata=field_doc("remote (RTR) frame: no data field"))

    def __post_init__(self) -> None:
        if not 0 <= self.dlc <= MAX_CLASSICAL_DLC:
            raise ValueError(f"dlc {self.dlc} outside 0..{MAX_CLASSICAL_DLC} (classical CAN)")


def frame_bits(
    dlc: int, *, extended: bool = False, remote: bool = False, worst_case_stuffing: bool = True
) -> int:
    """Bits a classical CAN data or remote frame occupies on the wire, interframe space included.

    :param dlc: data length code, bytes (0..8).
    :param extended: 29-bit identifier instead of 11-bit.
    :param remote: remote frame (no data field).
    :param worst_case_stuffing: add the maximum number of stuff bits; ``False`` gives the
        unstuffed length (the best case).
    :return: bits.
    """
    if not 0 <= dlc <= MAX_CLASSICAL_DLC:
        raise ValueError(f"dlc {dlc} outside 0..{MAX_CLASSICAL_DLC} (classical CAN)")
    data_bits = 0 if remote else 8 * dlc
    if extended:
        base, stuffable = _BASE_BITS_EXTENDED, _STUFFABLE_BITS_EXTENDED
    else:
        base, stuffable = _BASE_BITS_STANDARD, _STUFFABLE_BITS_STANDARD
    bits = base + data_bits
    if worst_case_stuffing:
        bits += (stuffable + data_bits - 1) // 4
    return bits


def shape_bits(shape: FrameShape, *, worst_case_stuffing: bool = True) -> int:
    """:func:`frame_bits` of a :class:`FrameShape`, in bits."""
    return frame_bits(
        shape.dlc,
        extended=shape.extended,
        remote=shape.remote,
        worst_case_stuffing=worst_case_stuffing,
    )


def wire_time(bits: int, bitrate: float) -> float:
    """Time ``bits`` take on a bus running at ``bitrate`` (bit/s), in seconds."""
    if bitrate <= 0:
        raise ValueError(f"bitrate must be positive, got {bitrate} bit/s")
    return bits / bitrate


def bus_load(
    frames_per_cycle: Sequence[FrameShape],
    bitrate: float,
    period: float,
    *,
    max_load: float = 1.0,
    worst_case_stuffing: bool = True,
) -> float:
    """Fraction of each cycle the bus is busy with the given frames (0..``max_load``).

    :param frames_per_cycle: every frame sent once per cycle, by any node.
    :param bitrate: bus bitrate, bit/s.
    :param period: cycle period, s.
    :param max_load: the highest acceptable load, a fraction (1.0 = the frames only just fit;
        CiA recommends planning for about 0.7).
    :param worst_case_stuffing: count the maximum number of stuff bits (the safe default).
    :return: the load, a fraction of the period.
    :raises BusLoadError: when the load exceeds ``max_load``; the message gives the numbers.
    """
    if period <= 0:
        raise ValueError(f"period must be positive, got {period} s")
    bits = sum(shape_bits(s, worst_case_stuffing=worst_case_stuffing) for s in frames_per_cycle)
    busy = wire_time(bits, bitrate)
    load = busy / period
    if load > max_load:
        raise BusLoadError(
            f"{len(frames_per_cycle)} frames per cycle need {bits} bits = {busy * 1e6:.0f} µs "
            f"at {bitrate:g} bit/s, {load:.0%} of the {period * 1e3:g} ms period "
            f"(limit {max_load:.0%})"
        )
    return load
