"""The emulated drive's following-error check (0x6065 window, 0x6066 time out, EMCY 0x8611)
against the position demands of RPDO2."""

from firmware_helpers import (
    booted_drive,
    enable,
    nmt,
    remap_bench_pdos,
    write_u8,
    write_u16,
    write_u32,
)

from drivers.cia402.states import PowerState, decode_statusword
from drivers.codec.emcy import decode_emcy
from drivers.codec.frame import Frame
from drivers.codec.nmt import NmtCommand
from plant_emulator.firmware.drive import AxisSensors, EmulatedDrive

WINDOW, TIMEOUT_MS = 1000, 50  # counts, ms
EVERY = 0.01  # s between two demands (the master's rotation)


def drive_with_demands(window: int = WINDOW) -> EmulatedDrive:
    drive = booted_drive()
    remap_bench_pdos(drive)
    node = drive.node
    assert write_u32(drive, 0x1401, 1, 0x300 + node | 1 << 31) is None  # RPDO2: 0x607A
    assert write_u8(drive, 0x1601, 0, 0) is None
    assert write_u32(drive, 0x1601, 1, 0x607A0020) is None
    assert write_u8(drive, 0x1601, 0, 1) is None
    assert write_u8(drive, 0x1401, 2, 1) is None
    assert write_u32(drive, 0x1401, 1, 0x300 + node) is None
    assert write_u32(drive, 0x6065, 0, window) is None
    assert write_u16(drive, 0x6066, 0, TIMEOUT_MS) is None
    nmt(drive, NmtCommand.START)
    enable(drive)
    return drive


def demand_cycle(drive: EmulatedDrive, now: float, demand: int | None, position: int):
    """A SYNC at ``now`` (s) whose burst carried ``demand`` (counts, None: no RPDO2), with the
    joint at ``position`` (counts); the EMCY codes sent."""
    if demand is not None:
        drive.on_frame(Frame(0x300 + drive.node, demand.to_bytes(4, "little", signed=True)), now)
    frames = drive.on_sync(now, AxisSensors(position, 0.0, 0.0))
    return [decode_emcy(f)[1].code for f in frames if f.can_id == 0x080 + drive.node]


def test_the_drive_under_test_answers_each_sync_and_accepts_its_demands():
    drive = drive_with_demands()
    drive.on_frame(Frame(0x305, (-1_500).to_bytes(4, "little", signed=True)), 0.0)
    frames = drive.on_sync(0.0, AxisSensors(0, 0.0, 0.0))
    assert [f.can_id for f in frames][:1] == [0x185] and int(drive.od.get(0x607A)) == -1_500


def state(drive: EmulatedDrive) -> PowerState:
    return decode_statusword(int(drive.od.get(0x6041)))


def test_an_error_past_the_window_for_the_time_out_faults_the_drive_with_0x8611():
    drive = drive_with_demands()
    codes = []
    for k in range(5):  # past the window (1,500 counts) at 0, 10 … 40 ms: within the time out
        codes += demand_cycle(drive, k * EVERY, -1_500, 0)
    assert codes == [] and state(drive) is PowerState.OPERATION_ENABLED
    assert demand_cycle(drive, 5 * EVERY, -1_500, 0) == [0x8611]  # 50 ms past it
    assert state(drive) in (PowerState.FAULT_REACTION_ACTIVE, PowerState.FAULT)
    assert int(drive.od.get(0x603F)) == 0x8611


def test_an_error_back_inside_the_window_starts_the_time_out_again():
    drive = drive_with_demands()
    codes = []
    for k, error in enumerate((1_500, 1_500, 1_500, 1_500, 900, 1_500, 1_500, 1_500, 1_500)):
        codes += demand_cycle(drive, k * EVERY, 10_000 + error, 10_000)
    assert codes == [] and state(drive) is PowerState.OPERATION_ENABLED


def test_only_a_sync_that_brought_a_demand_is_checked():
    drive = drive_with_demands()
    codes = demand_cycle(drive, 0.0, 5_000, 0)  # past the window from 0 ms on
    for k in range(1, 200):  # 199 SYNCs without a demand: the old one is not re-checked
        codes += demand_cycle(drive, k * 0.001, None, 0)
    assert codes == [] and state(drive) is PowerState.OPERATION_ENABLED


def test_a_window_of_0_or_0xffffffff_switches_the_check_off():
    for window in (0, 0xFFFFFFFF):
        drive = drive_with_demands(window)
        codes = []
        for k in range(20):
            codes += demand_cycle(drive, k * EVERY, 1 << 30, 0)
        assert codes == [], window


def test_without_a_demand_mapped_the_drive_does_not_check():
    drive = booted_drive()
    remap_bench_pdos(drive)  # RPDO1 only: the window (default 2,000 counts) has nothing to check
    nmt(drive, NmtCommand.START)
    enable(drive)
    codes = []
    for k in range(100):
        codes += demand_cycle(drive, k * EVERY, None, 1 << 20)
    assert codes == [] and state(drive) is PowerState.OPERATION_ENABLED
