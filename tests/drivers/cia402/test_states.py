"""Statusword decoding and the enable path against the codes of CiA 402-2."""

import pytest

from drivers.cia402.states import (
    STATE_CODES,
    Controlword,
    PowerState,
    command_towards_enabled,
    decode_controlword,
    decode_statusword,
)


@pytest.mark.parametrize(
    ("statusword", "state"),
    [
        (0x0000, PowerState.NOT_READY_TO_SWITCH_ON),
        (0x0250, PowerState.SWITCH_ON_DISABLED),  # EPOS4 after boot: 0x0240 + voltage bit
        (0x0221, PowerState.READY_TO_SWITCH_ON),
        (0x0233, PowerState.SWITCHED_ON),
        (0x1237, PowerState.OPERATION_ENABLED),
        (0x0217, PowerState.QUICK_STOP_ACTIVE),
        (0x021F, PowerState.FAULT_REACTION_ACTIVE),
        (0x0218, PowerState.FAULT),
        (0x0208, PowerState.FAULT),
    ],
)
def test_decode_statusword(statusword, state):
    assert decode_statusword(statusword) is state


def test_state_codes_decode_to_their_state():
    for state, code in STATE_CODES.items():
        assert decode_statusword(code) is state


def test_enable_path_is_0x06_0x07_0x0f():
    path = []
    state = PowerState.SWITCH_ON_DISABLED
    successor = {
        Controlword.SHUTDOWN: PowerState.READY_TO_SWITCH_ON,
        Controlword.SWITCH_ON: PowerState.SWITCHED_ON,
        Controlword.ENABLE_OPERATION: PowerState.OPERATION_ENABLED,
    }
    while state is not PowerState.OPERATION_ENABLED:
        command = command_towards_enabled(state)
        path.append(int(command))
        state = successor[command]
    assert path == [0x06, 0x07, 0x0F]


def test_no_automatic_way_out_of_fault():
    assert command_towards_enabled(PowerState.FAULT) is None
    assert command_towards_enabled(PowerState.FAULT_REACTION_ACTIVE) is None


@pytest.mark.parametrize(
    ("controlword", "command"),
    [
        # CiA 402-2 Table 27: bits 7, 3, 2, 1, 0 (x: any).
        (0x0006, Controlword.SHUTDOWN),  # 0xxx x110
        (0x000E, Controlword.SHUTDOWN),
        (0x0007, Controlword.SWITCH_ON),  # 0xxx 0111, also disable operation
        (0x000F, Controlword.ENABLE_OPERATION),  # 0xxx 1111
        (0x001F, Controlword.ENABLE_OPERATION),  # homing operation start (bit 4) beside it
        (0x0000, Controlword.DISABLE_VOLTAGE),  # 0xxx xx0x
        (0x000D, Controlword.DISABLE_VOLTAGE),
        (0x0002, Controlword.QUICK_STOP),  # 0xxx x01x
        (0x000B, Controlword.QUICK_STOP),
        (0x0080, None),  # fault reset: no other command
        (0x008F, None),
    ],
)
def test_decode_controlword(controlword, command):
    assert decode_controlword(controlword) is command


def test_every_command_decodes_to_itself():
    for command in Controlword:
        expected = None if command is Controlword.FAULT_RESET else command
        assert decode_controlword(command) is expected
