"""PDOs of the emulated drive: remapping rules, RPDO on SYNC, TPDO types, length errors."""

from firmware_helpers import (
    AT_REST,
    booted_drive,
    enable,
    nmt,
    remap_bench_pdos,
    rpdo1,
    write_u8,
    write_u16,
    write_u32,
)

from drivers.codec.emcy import decode_emcy
from drivers.codec.frame import Frame
from drivers.codec.nmt import NmtCommand
from plant_emulator.firmware.drive import AxisSensors


def _emcy_codes(frames: list[Frame]) -> list[int]:
    return [decode_emcy(f)[1].code for f in frames if f.can_id == 0x085]


def test_mapping_of_a_valid_pdo_is_refused() -> None:
    drive = booted_drive()
    assert write_u8(drive, 0x1600, 0, 0) == 0x08000022
    assert write_u32(drive, 0x1600, 1, 0x60710010) == 0x08000022
    assert write_u32(drive, 0x1400, 1, 0x305) == 0x08000022  # new COB-ID while valid
    assert write_u16(drive, 0x1800, 3, 0) == 0x08000022  # inhibit time while valid


def test_entries_need_sub0_zero_first() -> None:
    drive = booted_drive()
    assert write_u32(drive, 0x1400, 1, 0x80000205) is None
    assert write_u32(drive, 0x1600, 1, 0x60710010) == 0x08000022
    assert write_u8(drive, 0x1600, 0, 0) is None
    assert write_u32(drive, 0x1600, 1, 0x60710010) is None


def test_entries_must_be_mappable_and_of_the_right_length() -> None:
    drive = booted_drive()
    write_u32(drive, 0x1400, 1, 0x80000205)
    write_u8(drive, 0x1600, 0, 0)
    assert write_u32(drive, 0x1600, 1, 0x10170010) == 0x06040041  # heartbeat: not mappable
    assert write_u32(drive, 0x1600, 1, 0x60710020) == 0x06040041  # i16 mapped as 32 bits
    assert write_u32(drive, 0x1600, 1, 0x60410010) == 0x06040041  # statusword is read-only
    assert write_u32(drive, 0x1600, 1, 0x20000010) == 0x06040041  # no such object
    write_u32(drive, 0x1800, 1, 0xC0000185)
    write_u8(drive, 0x1A00, 0, 0)
    assert write_u32(drive, 0x1A00, 1, 0x60410010) is None  # a TPDO may map it


def test_mapping_longer_than_64_bits_is_refused() -> None:
    drive = booted_drive()
    write_u32(drive, 0x1800, 1, 0xC0000185)
    write_u8(drive, 0x1A00, 0, 0)
    for sub, entry in enumerate((0x60640020, 0x606C0020, 0x60410010), start=1):
        assert write_u32(drive, 0x1A00, sub, entry) is None
    assert write_u8(drive, 0x1A00, 0, 3) == 0x06040042
    assert write_u8(drive, 0x1A00, 0, 2) is None
    assert write_u8(drive, 0x1A00, 0, 9) == 0x06090031


def test_restricted_cob_id_and_transmission_type_are_refused() -> None:
    drive = booted_drive()
    write_u32(drive, 0x1400, 1, 0x80000205)
    assert write_u32(drive, 0x1400, 1, 0x705) == 0x06090030  # heartbeat identifier
    assert write_u32(drive, 0x1400, 1, 0x20000205) == 0x06090030  # 29-bit
    assert write_u8(drive, 0x1400, 2, 252) == 0x06090030  # RTR-only: not supported


def test_rpdo_applied_on_sync_and_tpdos_answer() -> None:
    drive = booted_drive()
    remap_bench_pdos(drive)
    enable(drive)
    # TPDO2 is event driven: sent on entering operational, then only on change.
    started = nmt(drive, NmtCommand.START)
    assert started == [Frame(0x285, bytes.fromhex("3712") + bytes(2))]  # enabled, follows CST
    assert drive.on_frame(rpdo1(drive, 0x0F, 250), 0.0) == []
    assert drive.torque_command == 0.0  # not before the SYNC
    frames = drive.on_sync(0.001, AT_REST)
    assert drive.torque_command == 250 * 200e-6
    assert frames == [Frame(0x185, bytes(8))]
    sensed = AxisSensors(encoder_counts=-5, motor_velocity=0.0, motor_torque=0.05)
    frames = drive.on_sync(0.002, sensed)
    assert frames == [
        Frame(0x185, bytes.fromhex("FBFFFFFF00000000")),
        Frame(0x285, bytes.fromhex("3712FA00")),
    ]  # torque actual 250 ‰


def test_a_command_clamped_to_max_torque_sets_bit_11_in_the_tpdo2_it_answers() -> None:
    drive = booted_drive()
    remap_bench_pdos(drive)
    enable(drive)
    assert write_u16(drive, 0x6072, 0, 1500) is None
    nmt(drive, NmtCommand.START)
    drive.on_frame(rpdo1(drive, 0x0F, 1800), 0.0)  # 0x0708 ‰, beyond 0x6072 = 0x05DC
    assert drive.on_sync(0.001, AT_REST) == [
        Frame(0x185, bytes(8)),
        Frame(0x285, bytes.fromhex("371A0000")),
    ]  # 0x1A37: bit 11, internal limit active
    assert drive.torque_command == 1500 * 200e-6
    drive.on_frame(rpdo1(drive, 0x0F, -1400), 0.001)  # within the limit: the bit clears
    sensed = AxisSensors(encoder_counts=0, motor_velocity=0.0, motor_torque=1500 * 200e-6)
    assert drive.on_sync(0.002, sensed) == [
        Frame(0x185, bytes(8)),
        Frame(0x285, bytes.fromhex("3712DC05")),
    ]  # torque actual 1500 ‰ of the last period
    assert drive.torque_command == -1400 * 200e-6


def test_no_pdo_outside_operational() -> None:
    drive = booted_drive()
    remap_bench_pdos(drive)
    enable(drive)
    drive.on_frame(rpdo1(drive, 0x0F, 250), 0.0)
    assert drive.on_sync(0.001, AT_REST) == []
    assert drive.od.get(0x6071) == 0


def test_short_rpdo_is_not_processed_long_one_is() -> None:
    drive = booted_drive()
    remap_bench_pdos(drive)
    enable(drive)
    nmt(drive, NmtCommand.START)
    short = Frame(0x205, bytes.fromhex("0F00FA"))
    assert _emcy_codes(drive.on_frame(short, 0.0)) == [0x8210]
    assert _emcy_codes(drive.on_frame(short, 0.0)) == []  # reported once
    drive.on_sync(0.001, AT_REST)
    assert drive.od.get(0x6071) == 0
    long = Frame(0x205, bytes.fromhex("0F00FA0000"))
    assert _emcy_codes(drive.on_frame(long, 0.001)) == [0x8220]
    drive.on_sync(0.002, AT_REST)
    assert drive.od.get(0x6071) == 250


def test_sync_tpdo_every_nth_sync() -> None:
    drive = booted_drive()
    remap_bench_pdos(drive)
    write_u32(drive, 0x1800, 1, 0x80000185)
    write_u8(drive, 0x1800, 2, 3)
    write_u32(drive, 0x1800, 1, 0x185)
    nmt(drive, NmtCommand.START)
    sent = [any(f.can_id == 0x185 for f in drive.on_sync(k * 0.001, AT_REST)) for k in range(1, 7)]
    assert sent == [False, False, True, False, False, True]


def test_event_tpdo_on_change_with_inhibit_and_event_timer() -> None:
    drive = booted_drive()
    remap_bench_pdos(drive)
    write_u32(drive, 0x1801, 1, 0x80000285)
    write_u16(drive, 0x1801, 3, 20)  # inhibit 2 ms
    write_u16(drive, 0x1801, 5, 50)  # event timer 50 ms
    write_u32(drive, 0x1801, 1, 0x285)

    def tpdo2(frames: list[Frame]) -> list[bytes]:
        return [f.data for f in frames if f.can_id == 0x285]

    assert len(tpdo2(nmt(drive, NmtCommand.START, 0.010))) == 1  # on entering operational
    assert tpdo2(drive.on_sync(0.011, AT_REST)) == []  # unchanged
    write_u16(drive, 0x6040, 0, 0x06)  # statusword changes within the inhibit time …
    assert tpdo2(drive.poll(0.0115)) == []
    assert tpdo2(drive.poll(0.0121)) == [bytes.fromhex("2102") + bytes(2)]  # … sent after it
    assert tpdo2(drive.poll(0.0500)) == []
    assert len(tpdo2(drive.poll(0.0622))) == 1  # event timer
