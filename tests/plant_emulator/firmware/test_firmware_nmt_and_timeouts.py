"""NMT slave, heartbeat producer and consumer, RPDO deadline of the emulated drive."""

from firmware_helpers import (
    AT_REST,
    booted_drive,
    enable,
    nmt,
    remap_bench_pdos,
    rpdo1,
    statusword,
    write_u16,
    write_u32,
)

from drivers.cia402.states import PowerState, decode_statusword
from drivers.codec.emcy import decode_emcy
from drivers.codec.frame import Frame
from drivers.codec.nmt import NmtCommand, NmtState
from plant_emulator.firmware.drive import EmulatedDrive
from plant_emulator.firmware.params import DriveParams

MASTER_HEARTBEAT = Frame(0x701, bytes((0x05,)))


def _emcy_codes(frames: list[Frame]) -> list[int]:
    return [decode_emcy(f)[1].code for f in frames if f.can_id == 0x085]


def test_boot_up_then_pre_operational() -> None:
    drive = EmulatedDrive(DriveParams(node=5, rated_torque_mnm=200))
    assert drive.nmt.state is NmtState.BOOTUP
    assert drive.poll(0.0) == [Frame(0x705, b"\x00")]
    assert drive.nmt.state is NmtState.PRE_OPERATIONAL


def test_start_stop_and_broadcast() -> None:
    drive = booted_drive()
    nmt(drive, NmtCommand.START)
    assert drive.nmt.state is NmtState.OPERATIONAL
    drive.on_frame(Frame(0x000, bytes((0x02, 0x06))), 0.0)  # stop node 6: not us
    assert drive.nmt.state is NmtState.OPERATIONAL
    drive.on_frame(Frame(0x000, bytes((0x02, 0x00))), 0.0)  # stop all
    assert drive.nmt.state is NmtState.STOPPED


def test_heartbeat_producer_follows_0x1017() -> None:
    drive = booted_drive()
    assert drive.poll(1.0) == []  # EPOS4 default: off
    write_u16(drive, 0x1017, 0, 100)
    assert drive.poll(1.0) == []  # the first period starts at the next poll
    assert drive.poll(1.05) == []
    assert drive.poll(1.101) == [Frame(0x705, b"\x7f")]
    nmt(drive, NmtCommand.START)
    assert drive.poll(1.15) == []
    assert drive.poll(1.201) == [Frame(0x705, b"\x05")]


def test_reset_communication_restores_communication_objects_only() -> None:
    drive = booted_drive()
    write_u16(drive, 0x1017, 0, 100)
    write_u16(drive, 0x6072, 0, 1000)
    remap_bench_pdos(drive)
    assert nmt(drive, NmtCommand.RESET_COMMUNICATION, 2.0) == [Frame(0x705, b"\x00")]
    assert drive.nmt.state is NmtState.PRE_OPERATIONAL
    assert drive.od.get(0x1017) == 0
    assert drive.od.get(0x1A00, 1) == 0x60410010  # EPOS4 default mapping again
    assert drive.od.get(0x6072) == 1000


def test_reset_node_restores_everything_and_disables() -> None:
    drive = booted_drive()
    enable(drive)
    write_u16(drive, 0x6072, 0, 1000)
    assert nmt(drive, NmtCommand.RESET_NODE, 2.0)[0] == Frame(0x705, b"\x00")
    assert drive.od.get(0x6072) == 2000
    assert decode_statusword(statusword(drive)) is PowerState.SWITCH_ON_DISABLED


def _watched_enabled_drive(**params: object) -> EmulatedDrive:
    drive = booted_drive(**params)
    write_u32(drive, 0x1016, 1, 0x01 << 16 | 50)  # master node 1, 50 ms
    enable(drive)
    return drive


def test_heartbeat_consumer_waits_for_the_first_heartbeat() -> None:
    drive = _watched_enabled_drive()
    assert _emcy_codes(drive.poll(10.0)) == []
    assert decode_statusword(statusword(drive)) is PowerState.OPERATION_ENABLED


def test_heartbeat_timeout_quick_stops_by_default() -> None:
    drive = _watched_enabled_drive()
    drive.on_frame(MASTER_HEARTBEAT, 1.0)
    assert _emcy_codes(drive.poll(1.04)) == []
    drive.on_frame(MASTER_HEARTBEAT, 1.04)
    assert _emcy_codes(drive.poll(1.08)) == []
    assert _emcy_codes(drive.poll(1.091)) == [0x8130]
    assert decode_statusword(statusword(drive)) is PowerState.QUICK_STOP_ACTIVE
    assert _emcy_codes(drive.poll(2.0)) == []  # reported once


def test_heartbeat_timeout_reactions_by_0x6007() -> None:
    for option, end in ((1, PowerState.FAULT), (2, PowerState.SWITCH_ON_DISABLED)):
        drive = _watched_enabled_drive(abort_connection_option=option)
        drive.on_frame(MASTER_HEARTBEAT, 1.0)
        assert _emcy_codes(drive.poll(1.06)) == [0x8130]
        drive.poll(1.2)
        assert decode_statusword(statusword(drive)) is end
        if option == 1:
            assert drive.od.get(0x603F) == 0x8130


def test_rpdo_timeout_faults_and_latches() -> None:
    drive = booted_drive()
    remap_bench_pdos(drive)
    enable(drive)
    nmt(drive, NmtCommand.START)
    drive.on_frame(rpdo1(drive, 0x0F, 100), 1.0)
    drive.on_sync(1.0, AT_REST)
    assert _emcy_codes(drive.poll(1.09)) == []
    frames = drive.poll(1.101)  # 0x1400:5 default 100 ms
    assert _emcy_codes(frames) == [0x8250]
    drive.poll(1.2)
    assert decode_statusword(statusword(drive)) is PowerState.FAULT
    drive.on_frame(rpdo1(drive, 0x0F, 100), 1.3)  # the master comes back: still latched
    drive.on_sync(1.3, AT_REST)
    assert decode_statusword(statusword(drive)) is PowerState.FAULT
    assert drive.torque_command == 0.0


def test_nmt_stop_while_enabled_applies_0x6007() -> None:
    drive = booted_drive()
    enable(drive)
    nmt(drive, NmtCommand.START)
    nmt(drive, NmtCommand.STOP, 1.0)
    drive.poll(1.5)
    assert decode_statusword(statusword(drive)) is PowerState.QUICK_STOP_ACTIVE
