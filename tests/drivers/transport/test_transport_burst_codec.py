"""The burst encoding against byte literals of its documented layout, and round trips."""

import can
import pytest
from burst_decoding import decode_burst

from drivers.transport.burst_codec import (
    BurstDecodeError,
    BurstHeader,
    check_frame,
    decode_header,
    encode_burst,
    encode_data_frames,
    encode_records,
    iter_frames,
)

SYNC = can.Message(arbitration_id=0x080, is_extended_id=False, data=b"")
# RPDO1 of node 5: controlword 0x000F (enable operation), target torque 1000 ‰.
RPDO1_NODE5 = can.Message(
    arbitration_id=0x205, is_extended_id=False, data=bytes.fromhex("0F00E803")
)

GOLDEN = bytes.fromhex(
    "CA 02 0200"  # magic, version, 2 frames
    "0807060504030201"  # sender id 0x0102030405060708
    "0500000000000000"  # first sequence number 5
    "000000000000F83F"  # sender time 1.5 s (f64)
    "00000000"  # no cycle marker
    "80000000 00 00 0000000000000000"  # SYNC 0x080, standard, dlc 0
    "05020000 00 04 0F00E80300000000"  # RPDO1 0x205, dlc 4
)


def test_encoding_matches_the_documented_layout() -> None:
    assert encode_burst(0x0102030405060708, 5, 1.5, [SYNC, RPDO1_NODE5]) == GOLDEN


def test_decoding_the_golden_payload() -> None:
    header, frames = decode_burst(GOLDEN)
    assert header == BurstHeader(sender=0x0102030405060708, first_seq=5, count=2, sender_time=1.5)
    assert [(f.arbitration_id, f.is_extended_id, f.dlc, bytes(f.data)) for f in frames] == [
        (0x080, False, 0, b""),
        (0x205, False, 4, bytes.fromhex("0F00E803")),
    ]
    assert all(f.timestamp == 1.5 for f in frames)


def test_flags_round_trip() -> None:
    frames = [
        can.Message(arbitration_id=0x1ABCDEF0, is_extended_id=True, data=b"\x01" * 8),
        can.Message(arbitration_id=0x605, is_extended_id=False, is_remote_frame=True, dlc=8),
        can.Message(arbitration_id=0x40, is_extended_id=False, is_error_frame=True, data=bytes(8)),
    ]
    _, decoded = decode_burst(encode_burst(1, 0, 0.0, frames))
    for original, copy in zip(frames, decoded, strict=True):
        assert copy.equals(original, timestamp_delta=None)


def test_a_cycle_marker_rides_in_the_header_and_needs_no_frame() -> None:
    payload = encode_data_frames(0x0102030405060708, 9, 1.5, [], marker=366)
    assert payload == bytes.fromhex(
        "CA 02 0000 0807060504030201 0900000000000000000000000000F83F 6E010000"
    )
    assert decode_header(payload).marker == 366 and decode_header(GOLDEN).marker == 0


def test_flag_bits_on_the_wire() -> None:
    payload = encode_burst(
        1,
        0,
        0.0,
        [
            can.Message(arbitration_id=0x1ABCDEF0, is_extended_id=True, data=b""),
            can.Message(arbitration_id=0x605, is_extended_id=False, is_remote_frame=True, dlc=8),
        ],
    )
    assert payload[32:38] == bytes.fromhex("F0DEBC1A 01 00")
    assert payload[46:52] == bytes.fromhex("05060000 02 08")


@pytest.mark.parametrize(
    "payload, reason",
    [
        (GOLDEN[:27], "shorter than a header"),
        (b"\x00" + GOLDEN[1:], "magic"),
        (GOLDEN[:1] + b"\x01" + GOLDEN[2:], "version"),
        (GOLDEN[:-1], "payload has"),
    ],
)
def test_malformed_payloads_are_refused(payload: bytes, reason: str) -> None:
    with pytest.raises(BurstDecodeError, match=reason):
        decode_header(payload)


@pytest.mark.parametrize(
    "msg, reason",
    [
        (can.Message(arbitration_id=0x800, is_extended_id=False), "11-bit"),
        (can.Message(arbitration_id=0x20000000, is_extended_id=True), "29-bit"),
        (can.Message(arbitration_id=0x1, is_fd=True, data=bytes(12)), "CAN FD"),
        (can.Message(arbitration_id=0x1, is_extended_id=False, dlc=9), "0..8"),
    ],
)
def test_frames_classical_can_cannot_carry_are_refused(msg: can.Message, reason: str) -> None:
    with pytest.raises(ValueError, match=reason):
        check_frame(msg)


def test_frame_records_as_iter_frames_gives_them_encode_to_the_documented_layout():
    records = [(0x080, 0, 0, bytes(8)), (0x205, 0, 4, bytes.fromhex("0F00E80300000000"))]
    payload = encode_records(0x0102030405060708, 5, 1.5, records)
    assert payload == GOLDEN
    assert list(iter_frames(payload)) == records
