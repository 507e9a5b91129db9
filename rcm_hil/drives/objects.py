"""Object addresses and typed values for the maintenance commands: "0x6041:00" and "u16".

An object's data type comes from `--type`, else from the profile (the objects the master uses,
rcm_hil.drives.profile_check.needs_of) or the few the commands read themselves; an object of no
known type is read as raw bytes.
"""

import re
import struct
from dataclasses import dataclass

from canopen.objectdictionary import datatypes

from drivers.cia402 import objects as od
from drivers.master.errors import object_name
from drivers.master.profile import DriveProfile
from rcm_hil.config.errors import ConfigError
from rcm_hil.drives.profile_check import needs_of

_STRUCTS = {"u8": "<B", "i8": "<b", "u16": "<H", "i16": "<h", "u32": "<I", "i32": "<i"}
TYPES = (*_STRUCTS, "str", "bytes")
_BY_CODE = {
    datatypes.UNSIGNED8: "u8",
    datatypes.INTEGER8: "i8",
    datatypes.UNSIGNED16: "u16",
    datatypes.INTEGER16: "i16",
    datatypes.UNSIGNED32: "u32",
    datatypes.INTEGER32: "i32",
    datatypes.VISIBLE_STRING: "str",
}
# Objects the commands read themselves (CiA 301/402), beyond what the profile's master uses.
STANDARD_TYPES = {
    (od.ERROR_REGISTER, 0): "u8",
    (od.PREDEFINED_ERROR_FIELD, 0): "u8",
    (od.DEVICE_NAME, 0): "str",
    (0x1009, 0): "str",
    (0x100A, 0): "str",
    (od.ERROR_CODE, 0): "u16",
    (od.CONTROLWORD, 0): "u16",
    (od.SUPPORTED_DRIVE_MODES, 0): "u32",
    (od.QUICK_STOP_OPTION, 0): "i16",
    (od.FAULT_REACTION_OPTION, 0): "i16",
    (od.TORQUE_OFFSET, 0): "i16",
    (od.TARGET_POSITION, 0): "i32",
    **{(od.PREDEFINED_ERROR_FIELD, sub): "u32" for sub in range(1, 255)},
}
_ADDRESS = re.compile(r"^(?:0x)?([0-9a-fA-F]{1,4})(?:(?::|sub)(?:0x)?([0-9a-fA-F]{1,2}))?$")

Value = int | str | bytes


@dataclass(frozen=True, slots=True)
class Address:
    """index:subindex of an object."""

    index: int
    subindex: int = 0

    def __str__(self) -> str:
        return object_name(self.index, self.subindex)


def parse_address(text: str, option: str = "OBJECT") -> Address:
    """ "0x6041", "0x6041:00", "6041:0" (hex, as CiA 301 writes them); ConfigError otherwise."""
    match = _ADDRESS.match(text.strip())
    if match is None:
        raise ConfigError(option, "", f"{text!r} is no object address (0x6041 or 0x1018:01)")
    return Address(int(match[1], 16), int(match[2] or "0", 16))


def type_of(address: Address, profile: DriveProfile) -> str | None:
    """The object's type name (u16 …) by the profile or the standard, None when unknown."""
    for need in needs_of(profile):
        if (need.index, need.subindex) == (address.index, address.subindex):
            return _BY_CODE[need.data_type]
    return STANDARD_TYPES.get((address.index, address.subindex))


def decode(data: bytes, kind: str | None) -> Value:
    """The value `data` carries as `kind` (None: the bytes); ValueError on a wrong length."""
    if kind is None or kind == "bytes":
        return data
    if kind == "str":
        return data.decode("ascii", "replace").rstrip("\0")
    fmt = struct.Struct(_STRUCTS[kind])
    if len(data) != fmt.size:
        raise ValueError(f"{len(data)} bytes for a {kind}")
    return fmt.unpack(data)[0]


def encode(text: str, kind: str, option: str = "VALUE") -> bytes:
    """`text` (decimal or 0x hex for numbers, as is for str, hex digits for bytes) as `kind`."""
    try:
        if kind == "str":
            return text.encode("ascii")
        if kind == "bytes":
            return bytes.fromhex(text)
        return struct.pack(_STRUCTS[kind], int(text, 0))
    except (ValueError, struct.error, UnicodeEncodeError) as exc:
        raise ConfigError(option, "", f"{text!r} is no {kind}: {exc}") from None


def show(value: Value, kind: str | None) -> str:
    """A value as the commands print it: numbers in hex and decimal."""
    if isinstance(value, bytes):
        return value.hex(" ") or "(empty)"
    if isinstance(value, str):
        return repr(value)
    width = {"u8": 2, "i8": 2, "u16": 4, "i16": 4}.get(kind or "", 8)
    return f"0x{value & (1 << width * 4) - 1:0{width}X} ({value})"
