"""PDO mapping entries, COB-IDs and the packing of mapped values (CiA 301 §7.2.2, §7.4.8)."""

import struct
from dataclasses import dataclass

from drivers.codec.frame import Frame, FrameError

TPDO_BASES = (0x180, 0x280, 0x380, 0x480)
RPDO_BASES = (0x200, 0x300, 0x400, 0x500)
COB_ID_INVALID = 1 << 31  # PDO does not exist / is not valid (set while remapping)
COB_ID_NO_RTR = 1 << 30
COB_ID_EXTENDED = 1 << 29  # a 29-bit identifier (CAN extended frame)

# Communication parameter 0x1400+n (RPDO) / 0x1800+n (TPDO), mapping 0x1600+n / 0x1A00+n.
RPDO_COMM, RPDO_MAP, TPDO_COMM, TPDO_MAP = 0x1400, 0x1600, 0x1800, 0x1A00
SUB_COB_ID, SUB_TRANSMISSION_TYPE, SUB_INHIBIT_TIME, SUB_EVENT_TIMER = 1, 2, 3, 5

TRANSMISSION_ACYCLIC_SYNC = 0
TRANSMISSION_EVENT_MANUFACTURER = 254
TRANSMISSION_EVENT_PROFILE = 255

_FORMATS = {
    (8, True): "b",
    (8, False): "B",
    (16, True): "h",
    (16, False): "H",
    (32, True): "i",
    (32, False): "I",
}


def wrap_i32(value: int) -> int:
    """An unbounded count as the i32 the wire carries (wrapping like a hardware counter)."""
    return ((value + 0x80000000) & 0xFFFFFFFF) - 0x80000000


def tpdo_cob_id(number: int, node: int) -> int:
    """Default COB-ID of TPDO `number` (1..4) of a node."""
    return TPDO_BASES[number - 1] + node


def rpdo_cob_id(number: int, node: int) -> int:
    """Default COB-ID of RPDO `number` (1..4) of a node."""
    return RPDO_BASES[number - 1] + node


def is_synchronous(transmission_type: int) -> bool:
    """Types 0..240 answer SYNC; 254/255 are event driven."""
    return 0 <= transmission_type <= 240


def pack_mapping(index: int, subindex: int, bits: int) -> int:
    """The u32 of a mapping-object entry (0x1600+n / 0x1A00+n sub 1..): index << 16 |
    subindex << 8 | length in bits (CiA 301 §7.4.8.2)."""
    return index << 16 | subindex << 8 | bits


def unpack_mapping(value: int) -> tuple[int, int, int]:
    """(index, subindex, length in bits) of a mapping-object entry's u32."""
    return value >> 16, (value >> 8) & 0xFF, value & 0xFF


@dataclass(frozen=True, slots=True)
class PdoEntry:
    """One mapped object: index, subindex, length in bits and whether it is signed."""

    index: int
    subindex: int
    bits: int
    signed: bool

    def mapping_value(self) -> int:
        """The u32 written to the mapping object (`pack_mapping`)."""
        return pack_mapping(self.index, self.subindex, self.bits)


class PdoCodec:
    """Packs and unpacks the values of one PDO mapping, compiled once into a `struct`."""

    __slots__ = ("_struct", "entries", "length")

    def __init__(self, entries: tuple[PdoEntry, ...]) -> None:
        try:
            fmt = "<" + "".join(_FORMATS[(e.bits, e.signed)] for e in entries)
        except KeyError as missing:
            raise ValueError(f"PDO entry length not byte-aligned 8/16/32 bits: {missing}") from None
        self.entries = entries
        self._struct = struct.Struct(fmt)
        self.length = self._struct.size
        if self.length > 8:
            raise ValueError(f"PDO mapping of {self.length} bytes exceeds 8")

    def encode(self, cob_id: int, *values: int) -> Frame:
        """The PDO frame carrying `values` in mapping order (wire units)."""
        return Frame(cob_id, self._struct.pack(*values))

    def decode(self, frame: Frame) -> tuple[int, ...]:
        """The mapped values of a PDO frame; a frame shorter than the mapping is an error, a
        longer one is decoded from its first bytes (CiA 301: EMCY 0x8210 / 0x8220)."""
        if len(frame.data) < self.length:
            raise FrameError(frame, f"PDO too short: {len(frame.data)} < {self.length} bytes")
        return self._struct.unpack_from(frame.data)
