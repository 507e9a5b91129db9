"""The emulated drive's holding brake: closed at power-on, opened on enable after its release
delay, set on leaving operation enabled with the torque kept until it has closed."""

import pytest
from firmware_helpers import (
    AT_REST,
    booted_drive,
    sdo_response,
    statusword,
    write_u8,
    write_u16,
)

from drivers.cia402.drive_options import BrakeParams
from drivers.cia402.states import PowerState, decode_statusword
from drivers.codec import sdo
from drivers.codec.frame import Frame

RELEASE, ENGAGE = 0.030, 0.020  # s
BRAKE_CLOSED = 0x4000  # statusword bit 14
FOLLOWS = 0x1000  # bit 12 in CST
TORQUE = 500  # ‰ target


def _drive():
    return booted_drive(brake=BrakeParams(release_delay_ms=30, engage_delay_ms=20))


def _controlword(drive, word: int, now: float) -> None:
    """SDO download of 0x6040 at `now` (s): 2B 40 60 00 <word LE> 00 00."""
    request = Frame(0x605, bytes([0x2B, 0x40, 0x60, 0x00, word & 0xFF, word >> 8, 0, 0]))
    assert sdo_response(drive, request, now) == sdo.DownloadAck(0x6040, 0)


def _enabled(drive, now: float = 0.0):
    assert write_u8(drive, 0x6060, 0, 10) is None
    write_u16(drive, 0x6071, 0, TORQUE)
    for word in (0x06, 0x07, 0x0F):
        _controlword(drive, word, now)
    return drive


def _state(drive) -> PowerState:
    return decode_statusword(statusword(drive))


def test_the_brake_is_closed_at_power_on_and_its_output_is_set() -> None:
    drive = _drive()
    assert statusword(drive) == 0x4240  # switch on disabled, remote, brake closed
    upload = Frame(0x605, bytes.fromhex("40 FE 60 01 00 00 00 00"))  # 0x60FE:01
    response = drive.on_frame(upload, 0.0)
    assert response[0] == Frame(0x585, bytes.fromhex("43 FE 60 01 01 00 00 00"))  # set brake


def test_enable_opens_the_brake_and_torque_acts_only_after_its_release_delay() -> None:
    drive = _enabled(_drive(), now=1.0)
    assert _state(drive) is PowerState.OPERATION_ENABLED
    drive.on_sync(1.0, AT_REST)
    assert drive.torque_command == 0.0
    assert statusword(drive) & (BRAKE_CLOSED | FOLLOWS) == BRAKE_CLOSED
    assert not drive.od.get(0x60FE, 1)  # the output is cleared at once
    drive.on_sync(1.0 + RELEASE - 0.001, AT_REST)
    assert drive.torque_command == 0.0 and drive.brake_closed(1.0 + RELEASE - 0.001)
    drive.on_sync(1.0 + RELEASE, AT_REST)
    assert drive.torque_command == pytest.approx(TORQUE * 200e-6)
    assert statusword(drive) & (BRAKE_CLOSED | FOLLOWS) == FOLLOWS
    assert not drive.brake_closed(1.0 + RELEASE)


def _released(start: float = 1.0):
    drive = _enabled(_drive(), now=start)
    drive.on_sync(start + RELEASE, AT_REST)
    assert drive.torque_command > 0.0
    return drive


def test_quick_stop_keeps_the_torque_until_the_brake_has_closed_then_ramps() -> None:
    drive = _released()
    _controlword(drive, 0x02, 2.0)
    assert _state(drive) is PowerState.QUICK_STOP_ACTIVE  # at once
    assert drive.od.get(0x60FE, 1) == 1 and not statusword(drive) & BRAKE_CLOSED
    drive.on_sync(2.0 + ENGAGE - 0.001, AT_REST)
    assert drive.torque_command == pytest.approx(TORQUE * 200e-6)  # kept while it closes
    drive.on_sync(2.0 + ENGAGE, AT_REST)
    assert statusword(drive) & BRAKE_CLOSED and drive.brake_closed(2.0 + ENGAGE)
    drive.on_sync(2.0 + ENGAGE + 0.002, AT_REST)  # 100,000 ‰/s: 200 ‰ less
    assert drive.torque_command == pytest.approx(300 * 200e-6)
    drive.on_sync(2.0 + ENGAGE + 0.010, AT_REST)
    assert drive.torque_command == 0.0
    assert statusword(drive) & 0x0400  # target reached: at rest in quick stop active (0x605A 6)
    _controlword(drive, 0x00, 2.1)  # the brake holds: disable voltage at once
    assert statusword(drive) == 0x4240


@pytest.mark.parametrize(
    ("word", "end"),
    [
        (0x00, PowerState.SWITCH_ON_DISABLED),
        (0x06, PowerState.READY_TO_SWITCH_ON),
        (0x07, PowerState.SWITCHED_ON),
    ],
)
def test_leaving_operation_enabled_waits_there_with_its_torque_until_the_brake_holds(
    word: int, end: PowerState
) -> None:
    drive = _released()
    _controlword(drive, word, 2.0)
    assert _state(drive) is PowerState.OPERATION_ENABLED
    assert not statusword(drive) & FOLLOWS  # no longer follows the command
    write_u16(drive, 0x6071, 0, -TORQUE)  # ignored: the drive keeps its torque
    drive.on_sync(2.0 + ENGAGE - 0.001, AT_REST)
    assert drive.torque_command == pytest.approx(TORQUE * 200e-6)
    assert _state(drive) is PowerState.OPERATION_ENABLED
    drive.on_sync(2.0 + ENGAGE, AT_REST)
    assert _state(drive) is end and statusword(drive) & BRAKE_CLOSED
    assert drive.torque_command == 0.0


def test_a_fault_keeps_the_torque_until_the_brake_holds_unless_it_cuts_it_at_once() -> None:
    drive = _released()
    at = 1.0 + RELEASE  # the drive's time: its last SYNC
    drive.device.fault(0x2310)  # 0x605E = 2: fault reaction ramps, after the brake closed
    assert _state(drive) is PowerState.FAULT_REACTION_ACTIVE
    drive.on_sync(at + ENGAGE - 0.001, AT_REST)
    assert drive.torque_command == pytest.approx(TORQUE * 200e-6)
    drive.on_sync(at + ENGAGE + 0.010, AT_REST)
    assert _state(drive) is PowerState.FAULT and statusword(drive) & BRAKE_CLOSED
    cut = _released()
    write_u16(cut, 0x605E, 0, 0)
    cut.device.fault(0x2310)
    assert _state(cut) is PowerState.FAULT
    cut.on_sync(1.0 + RELEASE + 0.001, AT_REST)
    assert cut.torque_command == 0.0  # the power stage is off: the brake closes unassisted
    assert cut.brake_closed(1.0 + RELEASE + ENGAGE)


def test_a_drive_without_a_brake_reports_none_and_stops_as_before() -> None:
    drive = _enabled(booted_drive(), now=1.0)
    drive.on_sync(1.0, AT_REST)
    assert drive.torque_command == pytest.approx(TORQUE * 200e-6)
    _controlword(drive, 0x00, 1.5)
    assert statusword(drive) == 0x0240 and not drive.brake_closed(10.0)
