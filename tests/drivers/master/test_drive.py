"""One drive: configuration, the SDO boot set-up in docs/architecture.md §3's order, the controlword
walk."""

import dataclasses
import struct

import pytest
from fake_drives import FakeDrive, FakePort

from drivers.cia402.states import PowerState
from drivers.codec import sdo
from drivers.master.drive import Cia402Drive, DriveConfig, Target
from drivers.master.errors import BootError
from drivers.master.events import LeftOperation, PowerStateChanged
from drivers.master.profile import DriveProfile, HeartbeatOptions, MappedObject, PdoMapping
from drivers.master.sdo_client import SdoClient

# Statuswords (cia402.md): switch on disabled 0x0240, ready 0x0221, switched on 0x0223,
# operation enabled 0x0227, quick stop active 0x0207, fault 0x0208 (bit 9 remote set).
SOD, RTSO, SO, OE, QSA, FAULT = 0x0240, 0x0221, 0x0223, 0x0227, 0x0207, 0x0208


def test_config_fields_carry_docs_and_ranges():
    for f in dataclasses.fields(DriveConfig):
        assert f.metadata.get("doc"), f.name
    assert dataclasses.fields(DriveConfig)[0].metadata["max"] == 127


def test_profile_rejects_a_loss_timeout_within_the_heartbeat_period():
    with pytest.raises(ValueError, match="must exceed"):
        HeartbeatOptions(producer_ms=100, timeout_ms=100)


def test_enable_walks_06_07_0f_each_after_the_statusword_confirms():
    drive = Cia402Drive(DriveConfig(node=5))
    drive.on_statusword(SOD, 0.0)
    drive.request_enable()
    # Unconfirmed, the drive gets the same step again rather than the next one.
    assert [drive.next_controlword() for _ in range(2)] == [0x06, 0x06]
    drive.on_statusword(RTSO, 0.1)
    assert drive.next_controlword() == 0x07
    drive.on_statusword(SO, 0.2)
    assert drive.next_controlword() == 0x0F
    drive.on_statusword(OE, 0.3)
    assert drive.next_controlword() == 0x0F
    assert drive.enabled


def test_torque_is_zero_until_operation_enabled_is_confirmed():
    drive = Cia402Drive(DriveConfig(node=6))
    drive.on_statusword(SO, 0.0)
    drive.request_enable()
    # RPDO1 206: controlword 0x000F, torque 0 (not yet enabled).
    assert drive.rpdo(250) == (0x206, bytes.fromhex("0F000000"))
    drive.on_statusword(OE, 0.1)
    assert drive.rpdo(-250) == (0x206, struct.pack("<Hh", 0x0F, -250))


def test_unrequested_exit_from_operation_latches_quick_stop_and_never_reenables():
    drive = Cia402Drive(DriveConfig(node=5))
    drive.on_statusword(OE, 0.0)
    drive.request_enable()
    drive.on_statusword(OE, 0.0)
    events = drive.on_statusword(FAULT, 1.0)
    assert PowerStateChanged(5, PowerState.OPERATION_ENABLED, PowerState.FAULT, 1.0) in events
    assert LeftOperation(5, PowerState.FAULT, 1.0) in events
    assert drive.target is Target.QUICK_STOP
    assert drive.next_controlword() == 0x02
    # Reset from outside (docs/faults.md: no automatic re-enable): the drive stays down.
    drive.on_statusword(SOD, 2.0)
    assert [drive.next_controlword() for _ in range(3)] == [0x02, 0x02, 0x02]


def test_quick_stop_from_the_drive_itself_is_not_answered_by_enable():
    # e.g. the drive's heartbeat consumer timed out and 0x6007 = 3 quick-stopped it.
    drive = Cia402Drive(DriveConfig(node=7))
    drive.request_enable()
    drive.on_statusword(OE, 0.0)
    drive.on_statusword(QSA, 0.5)
    assert drive.next_controlword() == 0x02  # not 0x0F (transition 16)


def test_disable_and_quick_stop_requests():
    drive = Cia402Drive(DriveConfig(node=5))
    drive.request_enable()
    drive.on_statusword(OE, 0.0)
    drive.request_quick_stop()
    assert drive.next_controlword() == 0x02
    drive.request_disable()
    assert drive.next_controlword() == 0x00


def configured(fake: FakeDrive, **config: object) -> tuple[Cia402Drive, FakePort]:
    port = FakePort([fake])
    drive = Cia402Drive(
        DriveConfig(
            node=fake.node,
            profile=DriveProfile(
                heartbeat=HeartbeatOptions(producer_ms=50, timeout_ms=150, consumer_ms=250)
            ),
            max_torque_permille=800,
            **config,
        )
    )
    drive.configure(SdoClient(port, fake.node, lambda item: None, 0.05), master_node=1)
    return drive, port


def test_configure_writes_the_boot_objects_in_design_order():
    fake = FakeDrive(5)
    drive, port = configured(fake)
    writes = [
        (r.index, r.subindex, r.data)
        for r in (sdo.decode_request(f) for f in port.sent_to(0x605))
        if isinstance(r, sdo.InitiateDownload)
    ]
    rpdo1 = [
        (0x1400, 1, struct.pack("<I", 0x80000205)),  # COB-ID, bit 31: invalid while remapping
        (0x1400, 2, b"\x01"),  # transmission type 1: on every SYNC
        (0x1600, 0, b"\x00"),
        (0x1600, 1, struct.pack("<I", 0x60400010)),  # 0x6040 controlword, 16 bits
        (0x1600, 2, struct.pack("<I", 0x60710010)),  # 0x6071 target torque, 16 bits
        (0x1600, 0, b"\x02"),
        (0x1400, 1, struct.pack("<I", 0x205)),
    ]
    assert writes[:7] == rpdo1
    assert (0x1801, 2, b"\xff") in writes  # TPDO2 event driven
    assert (0x1801, 5, struct.pack("<H", 50)) in writes  # event timer 50 ms
    assert (0x1A00, 1, struct.pack("<I", 0x60640020)) in writes  # position actual, 32 bits
    assert writes[-6:] == [
        (0x6060, 0, b"\x0a"),  # CST
        (0x6072, 0, struct.pack("<H", 800)),
        (0x1017, 0, struct.pack("<H", 50)),
        (0x1016, 1, struct.pack("<I", 1 << 16 | 250)),  # master node 1, 250 ms
        (0x6007, 0, struct.pack("<h", 3)),
        (0x607C, 0, struct.pack("<i", 0)),  # home offset of an absolute encoder: none
    ]
    assert fake.store[(0x1A01, 0)] == b"\x02"
    assert drive.identity is not None and drive.identity.serial == 0x12345678


def test_configure_reads_the_mapping_back():
    _, port = configured(FakeDrive(5))
    reads = [
        (r.index, r.subindex)
        for r in (sdo.decode_request(f) for f in port.sent_to(0x605))
        if isinstance(r, sdo.InitiateUpload)
    ]
    assert reads[:5] == [(0x1000, 0), (0x1018, 1), (0x1018, 2), (0x1018, 3), (0x1018, 4)]
    for obj in [(0x1600, 0), (0x1600, 1), (0x1600, 2), (0x1400, 1), (0x1A01, 2), (0x1801, 3)]:
        assert obj in reads


def test_a_mapping_the_drive_does_not_keep_fails_boot_naming_the_object():
    fake = FakeDrive(6)
    fake.ignore_writes.add((0x1A00, 2))
    with pytest.raises(
        BootError, match=r"node 6.*0x1A00:02.*read back 0x0 after writing 0x606C0020"
    ):
        configured(fake)


def test_wrong_device_type_fails_boot():
    fake = FakeDrive(5)
    fake.store[(0x1000, 0)] = struct.pack("<I", 0x00000191)
    with pytest.raises(BootError, match=r"node 5 .*0x1000:00.*0x00000191, expected 0x00020192"):
        configured(fake)


def test_sdo_abort_fails_boot_naming_object_and_meaning():
    fake = FakeDrive(7)
    fake.aborts[(0x6060, 0)] = 0x06090030
    with pytest.raises(BootError) as caught:
        configured(fake)
    assert caught.value.node == 7 and caught.value.obj == "0x6060:00"
    assert "invalid value for parameter" in str(caught.value)


BRAKE = 0x4000  # statusword bit 14: the brake holds


def test_a_drive_with_a_brake_is_ready_once_the_brake_is_reported_open():
    drive = Cia402Drive(DriveConfig(node=5))  # the default: a brake
    drive.request_enable()
    drive.on_statusword(OE | BRAKE, 0.0)  # enabled, still held (its release delay)
    assert drive.enabled and not drive.ready
    drive.on_statusword(OE, 0.03)
    assert drive.ready
    unbraked = Cia402Drive(DriveConfig(node=6, profile=DriveProfile(brake=None)))
    unbraked.on_statusword(OE | BRAKE, 0.0)  # a bit it does not read without a brake
    assert unbraked.ready


def test_a_stopped_drive_is_braked_only_once_it_reports_its_brake_closed():
    drive = Cia402Drive(DriveConfig(node=5))
    assert drive.braked  # never heard of (a failed boot): nothing to wait for
    drive.request_enable()
    drive.on_statusword(OE, 0.0)
    drive.request_quick_stop()
    drive.on_statusword(QSA, 0.001)  # left operation enabled, the brake still closing
    assert not drive.braked
    drive.on_statusword(QSA | BRAKE, 0.021)
    assert drive.braked
    drive.on_statusword(OE | BRAKE, 0.022)  # held, yet still enabled: not stopped
    assert not drive.braked
    # Without a brake, as before: stopped once out of operation enabled and quick stop active.
    unbraked = Cia402Drive(DriveConfig(node=6, profile=DriveProfile(brake=None)))
    unbraked.on_statusword(QSA, 0.0)
    assert not unbraked.braked
    unbraked.on_statusword(SOD, 0.1)
    assert unbraked.braked


def test_homing_start_sets_bit_4_only_while_operation_is_enabled():
    drive = Cia402Drive(DriveConfig(node=5))
    drive.request_enable()
    drive.homing_start = True
    drive.on_statusword(SO, 0.0)
    assert drive.next_controlword() == 0x0F  # not yet enabled: no homing start
    drive.on_statusword(OE | 0x0400, 0.001)  # homing mode, not started (target reached)
    assert drive.next_controlword() == 0x1F
    drive.homing_start = False
    assert drive.next_controlword() == 0x0F


def test_a_mode_the_drive_does_not_take_fails_boot_naming_expected_and_found():
    fake = FakeDrive(5)
    fake.ignore_writes.add((0x6060, 0))  # acked, but 0x6061 stays 0
    with pytest.raises(BootError, match=r"node 5 failed at 0x6061:00: mode 0, expected 10"):
        configured(fake)


def test_a_max_torque_the_drive_caps_fails_boot():
    fake = FakeDrive(5)
    fake.ignore_writes.add((0x6072, 0))  # keeps its 1000 ‰
    with pytest.raises(BootError, match=r"0x6072:00: max torque 1000 ‰ read back, expected 800"):
        configured(fake)


def test_a_position_outside_the_window_fails_boot_before_anything_is_written():
    fake = FakeDrive(5)
    fake.position = 5000
    with pytest.raises(
        BootError,
        match=r"0x6064:00: position 5000 increments, expected within "
        r"\[-4000, 4000\]",
    ):
        configured(fake, position_window=(-4000, 4000))
    assert fake.store[(0x1400, 1)] == struct.pack("<I", 0x80000000)  # no PDO touched
    configured(FakeDrive(5), position_window=(-4000, 4000))  # at 0: inside


def test_the_profiles_heartbeats_and_abort_option_are_written():
    fake = FakeDrive(5)
    configured(fake)
    assert fake.store[(0x1017, 0)] == struct.pack("<H", 50)
    assert fake.store[(0x1016, 1)] == struct.pack("<I", 1 << 16 | 250)
    assert fake.store[(0x6007, 0)] == struct.pack("<h", 3)
    assert fake.store[(0x6061, 0)] == struct.pack("<b", 10)


def test_a_profile_may_not_map_other_objects_than_the_master_decodes():
    with pytest.raises(
        ValueError,
        match=r"tpdo1 maps 0x6064, 0x6078; the master decodes "
        r"0x6064, 0x606C from it",
    ):
        PdoMapping(tpdo1=(MappedObject(0x6064, 32, True), MappedObject(0x6078, 16, True)))
    with pytest.raises(ValueError, match="12 bits"):
        MappedObject(0x6071, 12, True)
