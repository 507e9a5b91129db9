"""SDO abort codes (CiA 301 §7.2.4.3.17, Table 22) and their meanings: the one home of every
code, which the SDO codec, the master's client and the emulator's server all import (canopen's
`sdo/constants.py` is the model)."""

TOGGLE_NOT_ALTERNATED = 0x05030000
TIMED_OUT = 0x05040000
UNKNOWN_COMMAND = 0x05040001
INVALID_BLOCK_SIZE = 0x05040002
INVALID_SEQUENCE_NUMBER = 0x05040003
CRC_ERROR = 0x05040004
OUT_OF_MEMORY = 0x05040005
UNSUPPORTED_ACCESS = 0x06010000
WRITE_ONLY = 0x06010001
READ_ONLY = 0x06010002
NO_OBJECT = 0x06020000
NOT_MAPPABLE = 0x06040041
PDO_TOO_LONG = 0x06040042
PARAMETER_INCOMPATIBLE = 0x06040043
INTERNAL_INCOMPATIBLE = 0x06040047
HARDWARE_ERROR = 0x06060000
LENGTH_MISMATCH = 0x06070010
LENGTH_TOO_HIGH = 0x06070012
LENGTH_TOO_LOW = 0x06070013
NO_SUBINDEX = 0x06090011
INVALID_VALUE = 0x06090030
VALUE_TOO_HIGH = 0x06090031
VALUE_TOO_LOW = 0x06090032
MAX_BELOW_MIN = 0x06090036
NO_SDO_CONNECTION = 0x060A0023
GENERAL_ERROR = 0x08000000
CANNOT_STORE = 0x08000020
LOCAL_CONTROL = 0x08000021
DEVICE_STATE = 0x08000022
NO_DICTIONARY = 0x08000023
NO_DATA = 0x08000024

MEANINGS: dict[int, str] = {
    TOGGLE_NOT_ALTERNATED: "toggle bit not alternated",
    TIMED_OUT: "SDO protocol timed out",
    UNKNOWN_COMMAND: "client/server command specifier not valid or unknown",
    INVALID_BLOCK_SIZE: "invalid block size",
    INVALID_SEQUENCE_NUMBER: "invalid sequence number",
    CRC_ERROR: "CRC error",
    OUT_OF_MEMORY: "out of memory",
    UNSUPPORTED_ACCESS: "unsupported access to an object",
    WRITE_ONLY: "attempt to read a write only object",
    READ_ONLY: "attempt to write a read only object",
    NO_OBJECT: "object does not exist in the object dictionary",
    NOT_MAPPABLE: "object cannot be mapped to the PDO",
    PDO_TOO_LONG: "the number and length of the objects to be mapped would exceed PDO length",
    PARAMETER_INCOMPATIBLE: "general parameter incompatibility reason",
    INTERNAL_INCOMPATIBLE: "general internal incompatibility in the device",
    HARDWARE_ERROR: "access failed due to a hardware error",
    LENGTH_MISMATCH: "data type does not match, length of service parameter does not match",
    LENGTH_TOO_HIGH: "data type does not match, length of service parameter too high",
    LENGTH_TOO_LOW: "data type does not match, length of service parameter too low",
    NO_SUBINDEX: "sub-index does not exist",
    INVALID_VALUE: "invalid value for parameter (download only)",
    VALUE_TOO_HIGH: "value of parameter written too high (download only)",
    VALUE_TOO_LOW: "value of parameter written too low (download only)",
    MAX_BELOW_MIN: "maximum value is less than minimum value",
    NO_SDO_CONNECTION: "resource not available: SDO connection",
    GENERAL_ERROR: "general error",
    CANNOT_STORE: "data cannot be transferred or stored to the application",
    LOCAL_CONTROL: "data cannot be transferred or stored to the application because of local "
    "control",
    DEVICE_STATE: "data cannot be transferred or stored to the application because of the "
    "present device state",
    NO_DICTIONARY: "object dictionary dynamic generation fails or no object dictionary is present",
    NO_DATA: "no data available",
}


def describe(code: int) -> str:
    """Meaning of an SDO abort code (CiA 301 Table 22)."""
    return MEANINGS.get(code, "unknown abort code")
