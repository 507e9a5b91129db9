"""EMCY error codes (CiA 301 §7.2.7.1, Table 21) and their meanings: the one home of every code
the bench raises or meets (the EMCY code tables of CiA 301 and CiA 402-2; the EPOS4-specific ones
are marked there), which the master, its tools and the emulated drive all import."""

NO_ERROR = 0x0000  # error reset or no error
GENERIC = 0x1000  # also the lowest code of an error class
OVER_CURRENT = 0x2310
OVER_VOLTAGE = 0x3210
UNDER_VOLTAGE = 0x3220
OVER_TEMPERATURE = 0x4210  # power stage
COMMUNICATION = 0x8100  # generic: the emulated drive's connection loss by NMT stop or reset
CAN_OVERRUN = 0x8110
CAN_ERROR_PASSIVE = 0x8120
HEARTBEAT = 0x8130  # heartbeat or life guard error
BUS_OFF_RECOVERED = 0x8140
CAN_ID_COLLISION = 0x8150
BUS_OFF = 0x81FD
PDO_TOO_SHORT = 0x8210  # PDO not processed
PDO_TOO_LONG = 0x8220
SYNC_LENGTH = 0x8240
RPDO_TIMEOUT = 0x8250
FOLLOWING_ERROR = 0x8611
SOFTWARE_POSITION_LIMIT = 0x8A82

MEANINGS: dict[int, str] = {
    NO_ERROR: "error reset or no error",
    GENERIC: "generic error",
    OVER_CURRENT: "over-current",
    OVER_VOLTAGE: "over-voltage",
    UNDER_VOLTAGE: "under-voltage",
    OVER_TEMPERATURE: "power stage over-temperature",
    COMMUNICATION: "communication error",
    CAN_OVERRUN: "CAN overrun",
    CAN_ERROR_PASSIVE: "CAN error passive",
    HEARTBEAT: "heartbeat or life guard error",
    BUS_OFF_RECOVERED: "recovered from bus-off",
    CAN_ID_COLLISION: "CAN-ID collision",
    BUS_OFF: "CAN bus-off",
    PDO_TOO_SHORT: "PDO not processed: length too short",
    PDO_TOO_LONG: "PDO length exceeded",
    SYNC_LENGTH: "unexpected SYNC data length",
    RPDO_TIMEOUT: "RPDO timeout",
    FOLLOWING_ERROR: "following error",
    SOFTWARE_POSITION_LIMIT: "software position limit",
}

# The error class is a code's top nibble (CiA 301 Table 21).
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


def describe(code: int) -> str:
    """Human-readable meaning of an EMCY error code, by its class where not known exactly."""
    if code in MEANINGS:
        return MEANINGS[code]
    if code >> 8 == 0xFF:
        return f"device specific error 0x{code:04X}"
    return f"{_CLASSES.get(code >> 12, 'unknown')} error 0x{code:04X}"
