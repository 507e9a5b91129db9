"""The device power state machine: the transition table, quick stop, faults, torque limits."""

import pytest
from firmware_helpers import (
    AT_REST,
    booted_drive,
    nmt,
    remap_bench_pdos,
    rpdo1,
    statusword,
    write_u8,
    write_u16,
)

from drivers.cia402.states import PowerState, decode_statusword
from drivers.codec import sdo
from drivers.codec.emcy import decode_emcy
from drivers.codec.nmt import NmtCommand

S = PowerState


def _state(drive) -> PowerState:
    return decode_statusword(statusword(drive))


def _drive_in(state: PowerState):
    drive = booted_drive()
    write_u8(drive, 0x6060, 0, 10)
    path = {
        S.SWITCH_ON_DISABLED: (),
        S.READY_TO_SWITCH_ON: (0x06,),
        S.SWITCHED_ON: (0x06, 0x07),
        S.OPERATION_ENABLED: (0x06, 0x07, 0x0F),
        S.QUICK_STOP_ACTIVE: (0x06, 0x07, 0x0F, 0x02),
    }[state]
    for controlword in path:
        write_u16(drive, 0x6040, 0, controlword)
    assert _state(drive) is state
    return drive


@pytest.mark.parametrize(
    ("start", "controlword", "end"),
    [
        (S.SWITCH_ON_DISABLED, 0x06, S.READY_TO_SWITCH_ON),  # 2
        (S.SWITCH_ON_DISABLED, 0x0F, S.SWITCH_ON_DISABLED),  # no transition
        (S.READY_TO_SWITCH_ON, 0x07, S.SWITCHED_ON),  # 3
        (S.READY_TO_SWITCH_ON, 0x0F, S.OPERATION_ENABLED),  # 3 + 4
        (S.READY_TO_SWITCH_ON, 0x00, S.SWITCH_ON_DISABLED),  # 7
        (S.READY_TO_SWITCH_ON, 0x02, S.SWITCH_ON_DISABLED),  # 7
        (S.SWITCHED_ON, 0x0F, S.OPERATION_ENABLED),  # 4
        (S.SWITCHED_ON, 0x06, S.READY_TO_SWITCH_ON),  # 6
        (S.SWITCHED_ON, 0x00, S.SWITCH_ON_DISABLED),  # 10
        (S.SWITCHED_ON, 0x02, S.SWITCH_ON_DISABLED),  # 10
        (S.OPERATION_ENABLED, 0x07, S.SWITCHED_ON),  # 5
        (S.OPERATION_ENABLED, 0x06, S.READY_TO_SWITCH_ON),  # 8
        (S.OPERATION_ENABLED, 0x00, S.SWITCH_ON_DISABLED),  # 9
        (S.OPERATION_ENABLED, 0x02, S.QUICK_STOP_ACTIVE),  # 11
        (S.QUICK_STOP_ACTIVE, 0x00, S.SWITCH_ON_DISABLED),  # 12
        (S.QUICK_STOP_ACTIVE, 0x0F, S.OPERATION_ENABLED),  # 16 (0x605A = 6)
    ],
)
def test_transition_table(start: PowerState, controlword: int, end: PowerState) -> None:
    drive = _drive_in(start)
    write_u16(drive, 0x6040, 0, controlword)
    assert _state(drive) is end


def test_quick_stop_option_2_ends_in_switch_on_disabled_after_the_ramp() -> None:
    drive = _drive_in(S.SWITCHED_ON)
    write_u16(drive, 0x605A, 0, 2)
    remap_bench_pdos(drive)
    nmt(drive, NmtCommand.START)
    drive.on_frame(rpdo1(drive, 0x0F, 1000), 0.0)
    drive.on_sync(0.0, AT_REST)
    assert drive.torque_command == pytest.approx(0.2)
    drive.on_frame(rpdo1(drive, 0x02, 1000), 0.001)
    drive.on_sync(0.001, AT_REST)
    assert _state(drive) is S.QUICK_STOP_ACTIVE
    drive.on_sync(0.006, AT_REST)  # 100 000 ‰/s: 500 ‰ ramped off in 5 ms
    assert drive.torque_command == pytest.approx(0.1)
    drive.poll(0.012)
    assert _state(drive) is S.SWITCH_ON_DISABLED
    assert drive.torque_command == 0.0


def test_torque_clamped_to_max_torque_sets_internal_limit() -> None:
    drive = _drive_in(S.OPERATION_ENABLED)
    write_u16(drive, 0x6072, 0, 1500)
    write_u16(drive, 0x6071, 0, 1400)
    write_u16(drive, 0x60B2, 0, 200)  # offset adds to the target
    drive.on_sync(0.0, AT_REST)
    assert drive.torque_command == pytest.approx(1500 * 200e-6)
    assert statusword(drive) & 0x0800
    write_u16(drive, 0x6071, 0, -1800)
    drive.on_sync(0.001, AT_REST)
    assert drive.torque_command == pytest.approx(-1500 * 200e-6)
    assert statusword(drive) & 0x0800
    write_u16(drive, 0x6071, 0, 100)
    drive.on_sync(0.002, AT_REST)
    assert drive.torque_command == pytest.approx(300 * 200e-6)
    assert not statusword(drive) & 0x0800
    assert statusword(drive) & 0x1000  # follows the command in CST


@pytest.mark.parametrize("state", [S.SWITCHED_ON, S.READY_TO_SWITCH_ON, S.SWITCH_ON_DISABLED])
def test_no_torque_outside_operation_enabled(state: PowerState) -> None:
    drive = _drive_in(state)
    write_u16(drive, 0x6071, 0, 500)
    drive.on_sync(0.0, AT_REST)
    assert drive.torque_command == 0.0


def test_no_torque_without_cst_mode() -> None:
    drive = booted_drive()
    for controlword in (0x06, 0x07, 0x0F):
        write_u16(drive, 0x6040, 0, controlword)
    write_u16(drive, 0x6071, 0, 500)
    drive.on_sync(0.0, AT_REST)
    assert drive.torque_command == 0.0
    assert not statusword(drive) & 0x1000


def _fault(drive) -> None:
    drive.device.fault(0x2310)
    drive.poll(1.0)
    assert _state(drive) is S.FAULT
    assert drive.od.get(0x603F) == 0x2310
    assert drive.od.get(0x1001) & 0x03 == 0x03  # generic + current


def test_fault_reset_only_on_a_rising_edge_of_bit_7() -> None:
    drive = _drive_in(S.OPERATION_ENABLED)
    write_u16(drive, 0x6040, 0, 0x80)  # bit 7 already high before the fault
    _fault(drive)
    for controlword in (0x80, 0x0F, 0x06):  # level, not edge; other commands are ignored
        write_u16(drive, 0x6040, 0, controlword)
        assert _state(drive) is S.FAULT
    write_u16(drive, 0x6040, 0, 0x86)  # rising edge
    assert _state(drive) is S.SWITCH_ON_DISABLED  # 15, never straight back to enabled
    assert drive.od.get(0x603F) == 0 and drive.od.get(0x1001) == 0


def test_fault_emits_emcy_and_error_reset() -> None:
    drive = _drive_in(S.OPERATION_ENABLED)
    drive.device.fault(0x2310)
    frames = drive.poll(1.0)
    assert [decode_emcy(f)[1].code for f in frames if f.can_id == 0x85] == [0x2310]
    frames = drive.on_frame(sdo.download_request(5, 0x6040, 0, b"\x80\x00"), 1.0)
    assert [decode_emcy(f)[1].code for f in frames if f.can_id == 0x85] == [0x0000]


def test_fault_reaction_ramps_torque_then_faults() -> None:
    drive = _drive_in(S.OPERATION_ENABLED)
    write_u16(drive, 0x6071, 0, 1000)
    drive.on_sync(0.0, AT_REST)
    drive.device.fault(0x4210)
    assert _state(drive) is S.FAULT_REACTION_ACTIVE
    drive.on_sync(0.005, AT_REST)
    assert drive.torque_command == pytest.approx(500 * 200e-6)
    drive.poll(0.011)
    assert _state(drive) is S.FAULT and drive.torque_command == 0.0
