"""Codecs against byte-literal frames of the standard.

Sources: CiA 301 v4.2.0 (§7.2.2 PDO, §7.2.4.3 SDO protocols, §7.2.5 SYNC, §7.2.7 EMCY, §7.2.8.3
NMT and error control), CiA 402-2 for 0x6040/0x6071 and the statusword codes, and the maxon EPOS4
Firmware Specification / Communication Guide (object values, EMCY 0x2310). Frames are written as
candump does: COB-ID#data.
"""

import pytest

from drivers.cia402 import objects as od
from drivers.codec import emcy, emcy_codes, nmt, pdo, sdo, sdo_abort
from drivers.codec.frame import Frame, FrameError
from drivers.codec.sync import decode_sync, encode_sync


def frame(text: str) -> Frame:
    can_id, data = text.split("#")
    return Frame(int(can_id, 16), bytes.fromhex(data))


# --- NMT, SYNC, error control --------------------------------------------------------------


def test_nmt_start_node_5():
    # CiA 301 §7.2.8.3.1.1: COB-ID 0, byte 0 = command specifier 0x01 (start), byte 1 = node-ID.
    assert nmt.encode_nmt(nmt.NmtCommand.START, 5) == frame("000#0105")
    assert nmt.decode_nmt(frame("000#0105")) == (nmt.NmtCommand.START, 5)


def test_nmt_reset_communication_all_nodes():
    # CiA 301 §7.2.8.3.1.5: command specifier 0x82, node-ID 0 addresses every node.
    assert nmt.encode_nmt(nmt.NmtCommand.RESET_COMMUNICATION, 0) == frame("000#8200")


def test_sync_without_counter():
    # CiA 301 §7.2.5.3.1: SYNC on COB-ID 0x080 with DLC 0 (counter disabled, 0x1019 = 0).
    assert encode_sync() == frame("080#")
    assert decode_sync(frame("080#")) is None
    assert decode_sync(frame("080#07")) == 7


def test_heartbeat_operational_and_boot_up():
    # CiA 301 §7.2.8.3.2.2: heartbeat on 0x700 + node-ID, 1 byte state; 0x05 operational.
    assert nmt.encode_heartbeat(5, nmt.NmtState.OPERATIONAL) == frame("705#05")
    # CiA 301 §7.2.8.3.2.1: the boot-up message is a heartbeat with state 0x00.
    assert nmt.encode_heartbeat(6, nmt.NmtState.BOOTUP) == frame("706#00")
    assert nmt.decode_heartbeat(frame("77F#7F")) == (127, nmt.NmtState.PRE_OPERATIONAL)
    assert nmt.decode_heartbeat(frame("707#04")) == (7, nmt.NmtState.STOPPED)


def test_heartbeat_with_wrong_length_is_rejected():
    with pytest.raises(FrameError, match="705"):
        nmt.decode_heartbeat(frame("705#0500"))


# --- SDO ------------------------------------------------------------------------------------


def test_sdo_expedited_upload_of_device_type():
    # CiA 301 §7.2.4.3.3: initiate upload request ccs = 2 -> 0x40, index LE, subindex, reserved.
    assert sdo.upload_request(5, 0x1000, 0) == frame("605#4000100000000000")
    # Response scs = 2, e = 1, s = 1, n = 0 -> 0x43; 0x00020192 little-endian (CiA 402 servo).
    response = frame("585#4300100092010200")
    assert sdo.upload_expedited(5, 0x1000, 0, bytes.fromhex("92010200")) == response
    assert sdo.decode_response(response) == sdo.UploadExpedited(0x1000, 0, b"\x92\x01\x02\x00")


def test_sdo_expedited_upload_sizes():
    # n = number of bytes in 4..7 that carry no data: 0x4F 1 byte, 0x4B 2, 0x47 3, 0x43 4.
    assert sdo.upload_expedited(6, 0x6061, 0, b"\x0a") == frame("586#4F6160000A000000")
    assert sdo.upload_expedited(6, 0x6041, 0, b"\x37\x02") == frame("586#4B41600037020000")
    decoded = sdo.decode_response(frame("586#4B41600037020000"))
    assert decoded == sdo.UploadExpedited(0x6041, 0, b"\x37\x02")


def test_sdo_expedited_download_and_confirmation():
    # CiA 301 §7.2.4.3.2: ccs = 1, e = 1, s = 1; 1 byte -> 0x2F: modes of operation 0x6060 = 10.
    request = frame("605#2F6060000A000000")
    assert sdo.download_request(5, 0x6060, 0, b"\x0a") == request
    assert sdo.decode_request(request) == sdo.InitiateDownload(0x6060, 0, b"\x0a", None)
    # 2 bytes -> 0x2B: producer heartbeat 0x1017 = 100 ms; 4 bytes -> 0x23.
    assert sdo.download_request(5, 0x1017, 0, (100).to_bytes(2, "little")) == frame(
        "605#2B17100064000000"
    )
    assert sdo.download_request(7, 0x1016, 1, bytes.fromhex("C8000100")) == frame(
        "607#23161001C8000100"
    )
    # Response scs = 3 -> 0x60 with index and subindex echoed.
    assert sdo.download_ack(5, 0x6060, 0) == frame("585#6060600000000000")
    assert sdo.decode_response(frame("585#6060600000000000")) == sdo.DownloadAck(0x6060, 0)


def test_sdo_segmented_upload_of_device_name():
    # CiA 301 §7.2.4.3.4-5: initiate response scs = 2, e = 0, s = 1 -> 0x41 with the size in
    # bytes 4..7; segments alternate the toggle bit (0x60, 0x70 requests), n = unused bytes,
    # c = 1 on the last one.
    name = b"RCM drive 5"  # 11 bytes: one full segment of 7, then 4 with n = 3, c = 1
    assert sdo.upload_request(5, 0x1008, 0) == frame("605#4008100000000000")
    assert sdo.upload_segmented(5, 0x1008, 0, 11) == frame("585#410810000B000000")
    assert sdo.segment_request(5, 0) == frame("605#6000000000000000")
    assert sdo.upload_segment(5, 0, name[:7], last=False) == frame("585#00" + name[:7].hex())
    assert sdo.segment_request(5, 1) == frame("605#7000000000000000")
    last = frame("585#17" + name[7:].hex() + "000000")
    assert sdo.upload_segment(5, 1, name[7:], last=True) == last
    assert sdo.decode_response(last) == sdo.Segment(1, name[7:], True)
    assert sdo.decode_response(frame("585#410810000B000000")) == sdo.UploadSegmented(0x1008, 0, 11)


def test_sdo_segmented_download():
    # CiA 301 §7.2.4.3.3: initiate with e = 0, s = 1 -> 0x21 and size; segment ccs = 0.
    assert sdo.download_request(5, 0x1008, 0, b"ABCDEFGH") == frame("605#2108100008000000")
    assert sdo.download_segment(5, 0, b"ABCDEFG", last=False) == frame("605#0041424344454647")
    assert sdo.download_segment(5, 1, b"H", last=True) == frame("605#1D48000000000000")
    assert sdo.segment_ack(5, 1) == frame("585#3000000000000000")
    assert sdo.decode_request(frame("605#1D48000000000000")) == sdo.Segment(1, b"H", True)


def test_sdo_abort_write_to_read_only_object():
    # CiA 301 §7.2.4.3.17: cs = 4 -> 0x80, abort code u32 LE; 0x06010002 = write a read-only.
    aborted = frame("585#8000100002000106")
    assert sdo.abort(5, 0x1000, 0, 0x06010002) == aborted
    decoded = sdo.decode_response(aborted)
    assert decoded == sdo.Abort(0x1000, 0, 0x06010002)
    assert "read only" in decoded.describe()
    assert sdo_abort.describe(0x06020000) == "object does not exist in the object dictionary"


def test_sdo_block_request_is_recognised_not_misread():
    # ccs = 5 (block upload, 0xA0) is not spoken: the server must be able to say so.
    assert isinstance(sdo.decode_request(frame("605#A008100000000000")), sdo.BlockTransfer)


def test_sdo_frame_must_have_8_bytes():
    with pytest.raises(FrameError, match="8 bytes"):
        sdo.decode_response(frame("585#4300"))


# --- PDO ------------------------------------------------------------------------------------


def test_rpdo1_of_the_default_mapping():
    # docs/architecture.md §3: RPDO1 0x200 + id = controlword u16, target torque i16 (‰),
    # little-endian (CiA 301 §7.1.2). Enable operation 0x000F with 100 ‰, then -100 ‰.
    rpdo1 = pdo.PdoCodec(od.RPDO1_MAPPING)
    assert rpdo1.encode(pdo.rpdo_cob_id(1, 5), 0x000F, 100) == frame("205#0F006400")
    assert rpdo1.encode(pdo.rpdo_cob_id(1, 5), 0x000F, -100) == frame("205#0F009CFF")
    assert rpdo1.decode(frame("205#0F009CFF")) == (0x000F, -100)


def test_rpdo2_carries_the_position_demand():
    # RPDO2 0x300 + id = 0x607A target position i32 (counts), little-endian; the mapping entry
    # 0x607A0020. A demand of -2 counts, and one beyond i32 wraps as the encoder counter does.
    rpdo2 = pdo.PdoCodec(od.RPDO2_MAPPING)
    assert od.RPDO2_MAPPING[0].mapping_value() == 0x607A0020
    assert rpdo2.encode(pdo.rpdo_cob_id(2, 6), -2) == frame("306#FEFFFFFF")
    assert rpdo2.encode(pdo.rpdo_cob_id(2, 6), pdo.wrap_i32(0x80000000)) == frame("306#00000080")
    assert rpdo2.decode(frame("306#00000080")) == (-0x80000000,)


def test_tpdo1_and_tpdo2_of_the_default_mapping():
    # TPDO1 0x180 + id = position actual i32, velocity actual i32; TPDO2 0x280 + id =
    # statusword u16 (0x1237: operation enabled, remote, follows command), torque actual i16.
    tpdo1 = pdo.PdoCodec(od.TPDO1_MAPPING)
    assert tpdo1.encode(pdo.tpdo_cob_id(1, 6), 4096, -1) == frame("186#00100000FFFFFFFF")
    assert tpdo1.decode(frame("186#00100000FFFFFFFF")) == (4096, -1)
    tpdo2 = pdo.PdoCodec(od.TPDO2_MAPPING)
    assert tpdo2.encode(pdo.tpdo_cob_id(2, 7), 0x1237, -5) == frame("287#3712FBFF")


def test_pdo_mapping_entry_value():
    # CiA 301 §7.4.8.2 (object 0x1600): index << 16 | subindex << 8 | length in bits.
    assert od.RPDO1_MAPPING[1].mapping_value() == 0x60710010
    assert od.TPDO1_MAPPING[0].mapping_value() == 0x60640020
    assert pdo.unpack_mapping(0x606C0020) == (0x606C, 0, 32)
    assert pdo.pack_mapping(0x60FE, 1, 32) == 0x60FE0120
    assert pdo.unpack_mapping(0x60FE0120) == (0x60FE, 1, 32)


def test_short_pdo_is_not_interpreted_long_is():
    tpdo1 = pdo.PdoCodec(od.TPDO1_MAPPING)
    with pytest.raises(FrameError, match="too short"):
        tpdo1.decode(frame("185#0010"))
    rpdo1 = pdo.PdoCodec(od.RPDO1_MAPPING)
    assert rpdo1.decode(frame("205#0F00640000")) == (0x000F, 100)


# --- EMCY -----------------------------------------------------------------------------------


def test_emcy_over_current():
    # CiA 301 §7.2.7.3.1: 0x080 + id, error code u16 LE, error register (0x1001), 5 bytes
    # manufacturer specific. 0x2310 over-current (EPOS4), register bits 0 generic + 1 current.
    message = emcy.Emcy(0x2310, 0x03)
    assert emcy.encode_emcy(5, message) == frame("085#1023030000000000")
    node, decoded = emcy.decode_emcy(frame("085#1023030000000000"))
    assert (node, decoded) == (5, message)
    assert "over-current" in decoded.describe()


def test_emcy_heartbeat_and_error_reset():
    # 0x8130 heartbeat (communication register bit 4 + generic), 0x0000 error reset.
    assert emcy.encode_emcy(7, emcy.Emcy(0x8130, 0x11)) == frame("087#3081110000000000")
    assert emcy.decode_emcy(frame("086#0000000000000000"))[1].code == 0
    assert emcy_codes.describe(0x2399) == "current error 0x2399"


def test_consumer_heartbeat_entry():
    # CiA 301 §7.5.2.19 (0x1016 sub 1..): bits 16..23 producer node, bits 0..15 time in ms.
    assert nmt.pack_consumer_heartbeat(1, 300) == 0x0001012C
    assert nmt.unpack_consumer_heartbeat(0x0001012C) == (1, 300)
    assert nmt.unpack_consumer_heartbeat(0) == (0, 0)  # not used


def test_emcy_code_meanings():
    assert emcy_codes.describe(emcy_codes.HEARTBEAT) == "heartbeat or life guard error"
    assert emcy_codes.describe(0x8100) == "communication error"
    assert emcy_codes.describe(0xFF01) == "device specific error 0xFF01"
