"""The CiA 402 power state machine as both sides of the wire see it (CiA 402-2)."""

from enum import Enum, IntEnum


class PowerState(Enum):
    """Power states of a CiA 402 drive."""

    NOT_READY_TO_SWITCH_ON = "not ready to switch on"
    SWITCH_ON_DISABLED = "switch on disabled"
    READY_TO_SWITCH_ON = "ready to switch on"
    SWITCHED_ON = "switched on"
    OPERATION_ENABLED = "operation enabled"
    QUICK_STOP_ACTIVE = "quick stop active"
    FAULT_REACTION_ACTIVE = "fault reaction active"
    FAULT = "fault"


class Controlword(IntEnum):
    """Device-control commands (controlword values with the other bits clear); FAULT_RESET is
    bit 7, whose rising edge resets a fault."""

    SHUTDOWN = 0x0006
    SWITCH_ON = 0x0007
    ENABLE_OPERATION = 0x000F
    DISABLE_VOLTAGE = 0x0000
    QUICK_STOP = 0x0002
    DISABLE_OPERATION = 0x0007  # the same bits as switch on (from operation enabled)
    FAULT_RESET = 0x0080


# Controlword bit 4 in homing mode: homing operation start (its rising edge starts the method).
HOMING_OPERATION_START = 1 << 4

# (mask, value) per command, checked in order (CiA 402 Table 27): bit 7 is in every mask, so a
# controlword with fault reset set is no other command.
_COMMANDS = (
    (0x82, 0x00, Controlword.DISABLE_VOLTAGE),
    (0x86, 0x02, Controlword.QUICK_STOP),
    (0x87, 0x06, Controlword.SHUTDOWN),
    (0x8F, 0x07, Controlword.SWITCH_ON),
    (0x8F, 0x0F, Controlword.ENABLE_OPERATION),
)


class Statusword(IntEnum):
    """Statusword bits beyond the state code."""

    VOLTAGE_ENABLED = 1 << 4
    QUICK_STOP = 1 << 5  # 0 = quick stop active
    WARNING = 1 << 7
    REMOTE = 1 << 9
    TARGET_REACHED = 1 << 10
    INTERNAL_LIMIT = 1 << 11
    FOLLOWS_COMMAND = 1 << 12  # CSP/CSV/CST: the drive follows the command value
    HOMING_ATTAINED = 1 << 12  # HM: homing completed (the same bit, mode specific)
    HOMING_ERROR = 1 << 13  # HM: homing failed
    # Manufacturer-specific bit 14: the holding brake holds (the bench's emulated drive; a
    # maxon EPOS4 shows its brake output only in 0x60FE:01 bit 0).
    BRAKE_CLOSED = 1 << 14


# (mask, value) per state, checked in order: the 0x6F states first.
_DECODE = (
    (0x6F, 0x21, PowerState.READY_TO_SWITCH_ON),
    (0x6F, 0x23, PowerState.SWITCHED_ON),
    (0x6F, 0x27, PowerState.OPERATION_ENABLED),
    (0x6F, 0x07, PowerState.QUICK_STOP_ACTIVE),
    (0x4F, 0x00, PowerState.NOT_READY_TO_SWITCH_ON),
    (0x4F, 0x40, PowerState.SWITCH_ON_DISABLED),
    (0x4F, 0x0F, PowerState.FAULT_REACTION_ACTIVE),
    (0x4F, 0x08, PowerState.FAULT),
)

# The state code a device puts in its statusword (bit 5 quick stop = 1 except in quick stop).
STATE_CODES: dict[PowerState, int] = {
    PowerState.NOT_READY_TO_SWITCH_ON: 0x00,
    PowerState.SWITCH_ON_DISABLED: 0x40,
    PowerState.READY_TO_SWITCH_ON: 0x21,
    PowerState.SWITCHED_ON: 0x23,
    PowerState.OPERATION_ENABLED: 0x27,
    PowerState.QUICK_STOP_ACTIVE: 0x07,
    PowerState.FAULT_REACTION_ACTIVE: 0x0F,
    PowerState.FAULT: 0x08,
}


def decode_controlword(controlword: int) -> Controlword | None:
    """The device-control command of a controlword (SWITCH_ON also stands for disable
    operation); None when bit 7 (fault reset) is set or no command fits."""
    for mask, value, command in _COMMANDS:
        if controlword & mask == value:
            return command
    return None


def decode_statusword(statusword: int) -> PowerState | None:
    """The power state a statusword reports, None for a code no state has."""
    for mask, value, state in _DECODE:
        if statusword & mask == value:
            return state
    return None


# The next controlword on the way to operation enabled, from each state (CiA 402 transitions).
_TOWARDS_ENABLED = {
    PowerState.SWITCH_ON_DISABLED: Controlword.SHUTDOWN,  # 2
    PowerState.READY_TO_SWITCH_ON: Controlword.SWITCH_ON,  # 3
    PowerState.SWITCHED_ON: Controlword.ENABLE_OPERATION,  # 4
    PowerState.QUICK_STOP_ACTIVE: Controlword.ENABLE_OPERATION,  # 16
    PowerState.OPERATION_ENABLED: Controlword.ENABLE_OPERATION,
}


def command_towards_enabled(state: PowerState) -> Controlword | None:
    """Controlword for the next step towards operation enabled; None where no command leads
    there without an operator's fault reset (fault, fault reaction, not ready)."""
    return _TOWARDS_ENABLED.get(state)
