"""Emergency messages (CiA 301 §7.2.7) and the meaning of their error codes."""

import struct
from dataclasses import dataclass

from drivers.codec.frame import Frame, FrameError

EMCY_BASE = 0x080
_EMCY = struct.Struct("<HB5s")

# Codes the bench raises or meets (cia402.md "EMCY codes"); EPOS4-specific ones marked there.
EMCY_CODES: dict[int, str] = {
    0x0000: "error reset or no error",
    0x1000: "generic error",
    0x2310: "over-current",
    0x3210: "over-voltage",
    0x3220: "under-voltage",
    0x4210: "power stage over-temperature",
    0x8110: "CAN overrun",
    0x8120: "CAN error passive",
    0x8130: "heartbeat or life guard error",
    0x8140: "recovered from bus-off",
    0x8150: "CAN-ID collision",
    0x81FD: "CAN bus-off",
    0x8210: "PDO not processed: length too short",
    0x8220: "PDO length exceeded",
    0x8240: "unexpected SYNC data length",
    0x8250: "RPDO timeout",
    0x8611: "following error",
    0x8A82: "software position limit",
}

_CLASSES = {
    0x1: "generic",
    0x2: "current",
    0x3: "voltage",
    0x4: "temperature",
    0x5: "device hardware",
    0x6: "device software",
    0x7: "additional modules",
    0x8: "monitoring",
    0x9: "external error",
    0xF: "additional functions",
}


def describe_emcy_code(code: int) -> str:
    """Human-readable meaning of an EMCY error code, by its class where not known exactly."""
    if code in EMCY_CODES:
        return EMCY_CODES[code]
    if code >> 8 == 0xFF:
        return f"device specific error 0x{code:04X}"
    return f"{_CLASSES.get(code >> 12, 'unknown')} error 0x{code:04X}"


@dataclass(frozen=True, slots=True)
class Emcy:
    """One emergency message: error code, error register (0x1001), 5 manufacturer bytes."""

    code: int
    register: int
    manufacturer: bytes = bytes(5)

    def describe(self) -> str:
        meaning = describe_emcy_code(self.code)
        return f"EMCY 0x{self.code:04X} ({meaning}), register 0x{self.register:02X}"


def encode_emcy(node: int, emcy: Emcy) -> Frame:
    """The EMCY frame of a node (COB-ID 0x080 + node)."""
    if len(emcy.manufacturer) != 5:
        raise ValueError("EMCY manufacturer field is 5 bytes")
    return Frame(EMCY_BASE + node, _EMCY.pack(emcy.code, emcy.register, emcy.manufacturer))


def decode_emcy(frame: Frame) -> tuple[int, Emcy]:
    """(node, message) of an EMCY frame."""
    if len(frame.data) != 8:
        raise FrameError(frame, "EMCY needs 8 bytes")
    code, register, manufacturer = _EMCY.unpack(frame.data)
    return frame.can_id - EMCY_BASE, Emcy(code, register, manufacturer)
