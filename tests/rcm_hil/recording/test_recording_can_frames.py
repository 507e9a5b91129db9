"""Splitting virtual-bus bursts, against byte-literal bursts and the codec's own encoder."""

import can
import orjson
import pytest

from drivers.transport.burst_codec import BurstDecodeError, encode_burst
from rcm_hil.recording.can_frames import split_burst

# Version-2 burst: 2 frames from sender 0x2A, first seq 10, sender time 1.5 s, no cycle
# marker; SYNC (0x080, no data) and RPDO1 of node 5 (0x205: controlword 0x000F, torque 16 ‰).
BURST = bytes.fromhex(
    "ca02" "0200" "2a00000000000000" "0a00000000000000" "000000000000f83f" "00000000"
    "80000000" "00" "00" "0000000000000000"
    "05020000" "00" "04" "0f00100000000000")


def test_a_burst_becomes_one_json_message_per_frame():
    burst = split_burst("vcan0", BURST)
    assert (burst.sender, burst.first_seq, burst.sender_time) == (42, 10, 1.5)
    assert [orjson.loads(message) for message in burst.messages] == [
        {"seq": 10, "t": 1.5, "channel": "vcan0", "sender": 42, "id": 0x080, "extended": False,
         "remote": False, "error": False, "dlc": 0, "data": ""},
        {"seq": 11, "t": 1.5, "channel": "vcan0", "sender": 42, "id": 0x205, "extended": False,
         "remote": False, "error": False, "dlc": 4, "data": "0f001000"},
    ]


def test_layout_agrees_with_the_burst_codec():
    frames = [
        can.Message(arbitration_id=0x080, is_extended_id=False, dlc=0),
        can.Message(arbitration_id=0x205, is_extended_id=False, data=b"\x0f\x00\x10\x00"),
    ]
    assert encode_burst(42, 10, 1.5, frames) == BURST
    flagged = [
        can.Message(arbitration_id=0x18FF0005, is_extended_id=True, data=b"\x01"),
        can.Message(arbitration_id=0x605, is_extended_id=False, is_remote_frame=True, dlc=8),
        can.Message(arbitration_id=0x40, is_error_frame=True, data=bytes(8)),
    ]
    messages = [orjson.loads(m) for m in split_burst("c", encode_burst(1, 0, 0.0, flagged))
                .messages]
    assert [(m["id"], m["extended"], m["remote"], m["error"], m["dlc"], m["data"])
            for m in messages] == [
        (0x18FF0005, True, False, False, 1, "01"),
        (0x605, False, True, False, 8, ""),
        (0x40, True, False, True, 8, "00" * 8),
    ]


@pytest.mark.parametrize(("payload", "reason"), [
    (b"", "shorter than a header"),
    (b"\xcb" + BURST[1:], "magic 0xCB"),
    (BURST[:1] + b"\x01" + BURST[2:], "version 1"),
    (BURST[:-1], "2 frames need 60 bytes, payload has 59"),
])
def test_a_payload_that_is_not_a_burst_is_refused(payload, reason):
    with pytest.raises(BurstDecodeError, match=reason):
        split_burst("vcan0", payload)
