"""Homing mode (0x6060 = 6) of the emulated drive, and an absolute encoder's home offset: what
the encoder reports changes, never the plant."""

from firmware_helpers import booted_drive, nmt, sdo_response, statusword

from drivers.cia402.drive_options import HomingParams
from drivers.codec import sdo
from drivers.codec.frame import Frame
from drivers.codec.nmt import NmtCommand
from plant_emulator.firmware.drive import AxisSensors


def _sample(counts: int) -> AxisSensors:
    return AxisSensors(encoder_counts=counts, motor_velocity=0.0, motor_torque=0.0)


def _download(drive, data: str, now: float = 0.0) -> None:
    """An expedited SDO download to node 5, given as its 8 bytes; it must be confirmed."""
    request = Frame(0x605, bytes.fromhex(data))
    response = sdo_response(drive, request, now)
    assert isinstance(response, sdo.DownloadAck), response


def _position(drive) -> int:
    """0x6064 uploaded over SDO: 40 64 60 00 → 43 64 60 00 <i32 LE>."""
    [answer] = drive.on_frame(Frame(0x605, bytes.fromhex("40 64 60 00 00 00 00 00")), 0.0)
    assert answer.data[:4] == bytes.fromhex("43 64 60 00")
    return int.from_bytes(answer.data[4:], "little", signed=True)


def _enable(drive) -> None:
    for word in ("06", "07", "0F"):
        _download(drive, f"2B 40 60 00 {word} 00 00 00")


def _homing_drive():
    drive = booted_drive(homing=HomingParams(method=37))
    _download(drive, "2F 98 60 00 25 00 00 00")  # 0x6098 homing method = 37
    _download(drive, "23 7C 60 00 E8 03 00 00")  # 0x607C home offset = 1000 increments
    _download(drive, "2F 60 60 00 06 00 00 00")  # 0x6060 modes of operation = 6 (homing)
    assert drive.od.get(0x6061) == 6
    return drive


def test_method_37_makes_the_current_position_read_the_home_offset() -> None:
    drive = _homing_drive()
    drive.on_sync(0.000, _sample(5000))
    assert _position(drive) == 5000  # incremental encoder, not referenced yet
    _enable(drive)
    assert statusword(drive) == 0x0637  # operation enabled, homing not started (bit 10)
    _download(drive, "2B 40 60 00 1F 00 00 00")  # bit 4: homing operation start
    assert statusword(drive) == 0x0237  # in progress: bits 10, 12, 13 clear
    drive.on_sync(0.001, _sample(5000))
    assert statusword(drive) == 0x1637  # homing attained (12), target reached (10)
    assert _position(drive) == 1000
    drive.on_sync(0.002, _sample(5123))
    assert _position(drive) == 1123  # the reference moves with the encoder
    # Back to CST as a master does: disable, mode 10; the reference stays.
    _download(drive, "2B 40 60 00 00 00 00 00")
    _download(drive, "2F 60 60 00 0A 00 00 00")
    drive.on_sync(0.003, _sample(5200))
    assert _position(drive) == 1200
    nmt(drive, NmtCommand.RESET_NODE)  # an incremental encoder forgets its reference
    drive.poll(0.004)
    drive.on_sync(0.005, _sample(5200))
    assert drive.od.get(0x6064) == 5200


def test_homing_needs_a_rising_bit_4_in_operation_enabled() -> None:
    drive = _homing_drive()
    _download(drive, "2B 40 60 00 16 00 00 00")  # shutdown with bit 4: not enabled, ignored
    _enable(drive)
    drive.on_sync(0.001, _sample(5000))
    assert statusword(drive) == 0x0637 and _position(drive) == 5000


def test_a_method_the_drive_cannot_run_is_a_homing_error_and_nothing_moves() -> None:
    drive = _homing_drive()
    _download(drive, "2F 98 60 00 01 00 00 00")  # method 1: limit switch, needs motion
    _enable(drive)
    _download(drive, "2B 40 60 00 1F 00 00 00")
    drive.on_sync(0.001, _sample(5000))
    assert statusword(drive) == 0x2637  # homing error (13), target reached: no motion
    assert _position(drive) == 5000


def test_an_absolute_encoder_reports_raw_plus_home_offset_without_homing() -> None:
    drive = booted_drive()  # homing: absolute, offset 0 (the emulated profile's default)
    drive.on_sync(0.000, _sample(5000))
    assert _position(drive) == 5000
    _download(drive, "23 7C 60 00 0C FE FF FF")  # 0x607C = −500
    drive.on_sync(0.001, _sample(5000))
    assert _position(drive) == 4500
    assert drive.od.get(0x6060) == 0  # no mode change, no motion
