"""SDO server of the emulated drive: byte-literal frames of CiA 301 §7.2.4.3 in and out."""

import pytest
from firmware_helpers import booted_drive, sdo_response, write_u8, write_u16, write_u32

from drivers.codec import sdo
from drivers.codec.frame import Frame
from drivers.codec.nmt import NmtCommand, encode_nmt


def _ask(drive, data: bytes) -> bytes:
    out = [f for f in drive.on_frame(Frame(0x605, data), 0.0) if f.can_id == 0x585]
    assert len(out) == 1
    return out[0].data


def test_expedited_upload_of_device_type() -> None:
    drive = booted_drive()
    assert _ask(drive, bytes.fromhex("4000100000000000")) == bytes.fromhex("4300100092010200")


def test_expedited_download_is_confirmed_and_stored() -> None:
    drive = booted_drive()
    # 0x1017 producer heartbeat = 100 ms, 2-byte expedited download (0x2B).
    assert _ask(drive, bytes.fromhex("2B17100064000000")) == bytes.fromhex("6017100000000000")
    assert drive.od.get(0x1017) == 100


def test_expedited_download_without_size_takes_the_object_size() -> None:
    drive = booted_drive()
    assert _ask(drive, bytes.fromhex("2217100032000000")) == bytes.fromhex("6017100000000000")
    assert drive.od.get(0x1017) == 50


def test_segmented_upload_of_device_name() -> None:
    drive = booted_drive()
    name = drive.params.name.encode()
    assert len(name) > 4
    first = _ask(drive, bytes.fromhex("4008100000000000"))
    assert first == bytes.fromhex("41081000") + len(name).to_bytes(4, "little")
    received, toggle = b"", 0
    while True:
        segment = sdo.decode_response(
            Frame(0x585, _ask(drive, bytes((0x60 | toggle << 4,)) + bytes(7)))
        )
        assert isinstance(segment, sdo.Segment) and segment.toggle == toggle
        received += segment.data
        toggle ^= 1
        if segment.last:
            break
    assert received == name


def test_segmented_download_then_read_back() -> None:
    drive = booted_drive()
    data = (0x60710010).to_bytes(4, "little")  # 4 bytes, sent segmented on purpose
    assert write_u32(drive, 0x1600, 1, 0) is not None  # RPDO1 valid: refused (see PDO tests)
    write_u32(drive, 0x1400, 1, 0x80000205)
    write_u8(drive, 0x1600, 0, 0)
    assert _ask(drive, bytes.fromhex("2100160104000000")) == bytes.fromhex("6000160100000000")
    assert _ask(drive, bytes((0x00 | (7 - 4) << 1 | 1,)) + data + bytes(3))[0] == 0x20
    assert drive.od.get(0x1600, 1) == 0x60710010


def test_segmented_download_length_mismatch_aborts() -> None:
    drive = booted_drive()
    _ask(drive, bytes.fromhex("2117100003000000"))  # announces 3 bytes for a u16
    reply = _ask(drive, bytes((0x00 | (7 - 3) << 1 | 1,)) + b"\x01\x02\x03" + bytes(4))
    assert reply == bytes.fromhex("8017100010000706")


def test_upload_toggle_error_aborts() -> None:
    drive = booted_drive()
    _ask(drive, bytes.fromhex("4008100000000000"))
    assert _ask(drive, bytes.fromhex("7000000000000000")) == bytes.fromhex("8008100000000305")


def test_block_transfer_is_refused() -> None:
    drive = booted_drive()
    # Initiate block download (ccs 6).
    assert _ask(drive, bytes.fromhex("C600100000000000")) == bytes.fromhex("8000000001000405")


@pytest.mark.parametrize(
    ("request_hex", "abort_hex"),
    [
        ("4000200000000000", "8000200000000206"),  # object does not exist
        ("4018100900000000", "8018100911000906"),  # subindex does not exist
        ("2300100001020000", "8000100002000106"),  # write to the const device type
        ("2341600001000000", "8041600002000106"),  # write to the read-only statusword
        ("2B18100100000000", "8018100102000106"),  # identity is read-only
        ("2340600001000000", "8040600010000706"),  # 4 bytes for the u16 controlword
    ],
)
def test_abort_codes(request_hex: str, abort_hex: str) -> None:
    assert _ask(booted_drive(), bytes.fromhex(request_hex)) == bytes.fromhex(abort_hex)


def test_value_range_aborts() -> None:
    drive = booted_drive()
    assert write_u16(drive, 0x6007, 0, 4) == 0x06090031  # above 3
    assert write_u16(drive, 0x6007, 0, -1) == 0x06090032  # below 0
    assert write_u8(drive, 0x6060, 0, 3) == 0x06090030  # PV: not an emulated mode


def test_mode_change_refused_while_operation_enabled() -> None:
    drive = booted_drive()
    assert write_u8(drive, 0x6060, 0, 10) is None
    for controlword in (0x06, 0x07, 0x0F):
        write_u16(drive, 0x6040, 0, controlword)
    assert write_u8(drive, 0x6060, 0, 10) == 0x08000022


def test_no_sdo_in_stopped() -> None:
    drive = booted_drive()
    drive.on_frame(encode_nmt(NmtCommand.STOP, 5), 0.0)
    assert drive.on_frame(sdo.upload_request(5, 0x1000, 0), 0.0) == []
    drive.on_frame(encode_nmt(NmtCommand.ENTER_PRE_OPERATIONAL, 5), 0.0)
    assert sdo_response(drive, sdo.upload_request(5, 0x1000, 0)) == sdo.UploadExpedited(
        0x1000, 0, bytes.fromhex("92010200")
    )
