"""Emergency messages (CiA 301 §7.2.7); their error codes and meanings: `emcy_codes`."""

import struct
from dataclasses import dataclass

from drivers.codec import emcy_codes
from drivers.codec.frame import Frame, FrameError

EMCY_BASE = 0x080
_EMCY = struct.Struct("<HB5s")

# Bits of the error register 0x1001 (CiA 301 §7.5.2.2), which every EMCY carries in byte 2.
REGISTER_GENERIC = 0x01
REGISTER_CURRENT = 0x02
REGISTER_VOLTAGE = 0x04
REGISTER_TEMPERATURE = 0x08
REGISTER_COMMUNICATION = 0x10
REGISTER_DEVICE_PROFILE = 0x20
REGISTER_RESERVED = 0x40
REGISTER_MANUFACTURER = 0x80
REGISTER_BIT_NAMES: dict[int, str] = {
    REGISTER_GENERIC: "generic",
    REGISTER_CURRENT: "current",
    REGISTER_VOLTAGE: "voltage",
    REGISTER_TEMPERATURE: "temperature",
    REGISTER_COMMUNICATION: "communication",
    REGISTER_DEVICE_PROFILE: "device profile",
    REGISTER_RESERVED: "reserved",
    REGISTER_MANUFACTURER: "manufacturer",
}


@dataclass(frozen=True, slots=True)
class Emcy:
    """One emergency message: error code, error register (0x1001), 5 manufacturer bytes."""

    code: int
    register: int
    manufacturer: bytes = bytes(5)

    def describe(self) -> str:
        meaning = emcy_codes.describe(self.code)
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
