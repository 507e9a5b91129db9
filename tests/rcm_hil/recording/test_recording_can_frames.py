"""Splitting virtual-bus bursts, against byte-literal bursts and the codec's own encoder; each
frame's bench time, and the order frames are handed on in."""

import can
import orjson
import pytest

from drivers.transport.burst_codec import BurstDecodeError, encode_burst
from rcm_hil.recording.can_frames import HOLD_CYCLES, CanChannel
from rcm_hil.recording.time_base import TimeBase

# Version-2 burst: 2 frames from sender 0x2A, first seq 10, sender time 1.5 s, no cycle
# marker; SYNC (0x080, no data) and RPDO1 of node 5 (0x205: controlword 0x000F, torque 16 ‰).
BURST = bytes.fromhex(
    "ca02"
    "0200"
    "2a00000000000000"
    "0a00000000000000"
    "000000000000f83f"
    "00000000"
    "80000000"
    "00"
    "00"
    "0000000000000000"
    "05020000"
    "00"
    "04"
    "0f00100000000000"
)
CLOCK = TimeBase(1_000_000_000, 0.001)  # bench time 0 at 1 s after the epoch, 1 kHz


def split(channel: CanChannel, *payloads: bytes, clock: TimeBase = CLOCK) -> list:
    """The frames of ``payloads`` as the channel hands them on at the end."""
    for payload in payloads:
        channel.add(payload, clock)
    return channel.release(clock, final=True)


def frame(can_id: int, **kwargs) -> can.Message:
    return can.Message(arbitration_id=can_id, is_extended_id=False, **kwargs)


def test_a_burst_becomes_one_json_message_per_frame():
    channel = CanChannel("vcan0")
    burst = channel.add(BURST, CLOCK)
    assert (burst.sender, burst.first_seq, burst.count) == (42, 10, 2)
    frames = channel.release(CLOCK, final=True)
    assert [(f.t, f.sender_time, f.seq) for f in frames] == [(0.0, 1.5, 10), (0.0, 1.5, 11)]
    assert [orjson.loads(f.message) for f in frames] == [
        {
            "seq": 10,
            "t": 0.0,
            "channel": "vcan0",
            "sender": 42,
            "id": 0x080,
            "extended": False,
            "remote": False,
            "error": False,
            "dlc": 0,
            "data": "",
        },
        {
            "seq": 11,
            "t": 0.0,
            "channel": "vcan0",
            "sender": 42,
            "id": 0x205,
            "extended": False,
            "remote": False,
            "error": False,
            "dlc": 4,
            "data": "0f001000",
        },
    ]


def test_layout_agrees_with_the_burst_codec():
    assert (
        encode_burst(42, 10, 1.5, [frame(0x080, dlc=0), frame(0x205, data=b"\x0f\x00\x10\x00")])
        == BURST
    )
    flagged = [
        can.Message(arbitration_id=0x18FF0005, is_extended_id=True, data=b"\x01"),
        frame(0x605, is_remote_frame=True, dlc=8),
        can.Message(arbitration_id=0x40, is_error_frame=True, data=bytes(8)),
    ]
    messages = [
        orjson.loads(f.message) for f in split(CanChannel("c"), encode_burst(1, 0, 0.0, flagged))
    ]
    assert [
        (m["id"], m["extended"], m["remote"], m["error"], m["dlc"], m["data"]) for m in messages
    ] == [
        (0x18FF0005, True, False, False, 1, "01"),
        (0x605, False, True, False, 8, ""),
        (0x40, True, False, True, 8, "00" * 8),
    ]


def test_a_frames_bench_time_is_its_cycles_counted_in_syncs():
    boot = [encode_burst(1, 0, 5.0, [frame(0x605, data=bytes(8))])]
    cycles = [
        encode_burst(1, 1 + 2 * k, 5.0 + k, [frame(0x205, data=b"\0"), frame(0x080)])
        for k in range(3)
    ]
    # An error frame or a remote frame with the SYNC's id is no SYNC.
    odd = [
        encode_burst(
            1,
            7,
            9.0,
            [
                frame(0x080, is_remote_frame=True),
                can.Message(arbitration_id=0x080, is_error_frame=True),
            ],
        )
    ]
    frames = split(CanChannel("bench"), *boot, *cycles, *odd)
    assert [(f.seq, f.t) for f in frames] == [
        (0, 0.0),  # before the first SYNC: the boot, at 0
        (1, 0.0),
        (2, 0.0),
        (3, 0.0),
        (4, 0.001),
        (5, 0.001),
        (6, 0.002),
        (7, 0.002),
        (8, 0.002),
    ]


def test_a_cycle_marker_names_the_cycle_of_its_burst():
    sync = [encode_burst(1, k, 5.0 + k, [frame(0x080)]) for k in range(4)]
    # The emulator's answer to SYNC 4 read before the master's SYNC 4.
    answer = encode_burst(2, 0, 8.5, [frame(0x185, data=bytes(8))], marker=4)
    frames = split(CanChannel("bench"), *sync[:3], answer, sync[3])
    assert [(f.sender_time, f.t) for f in frames] == [
        (5.0, 0.0),
        (6.0, 0.001),
        (7.0, 0.002),
        (8.0, 0.003),
        (8.5, 0.003),
    ]


def test_frames_are_handed_on_in_bench_order_once_no_earlier_one_can_follow():
    channel = CanChannel("bench")
    syncs = [encode_burst(1, k, 5.0 + k, [frame(0x080)]) for k in range(6)]
    for payload in syncs[:5]:
        channel.add(payload, CLOCK)
    released = channel.release(CLOCK)
    # Cycles 0 … 4 seen: 0 … 2 are out; 3 and 4 wait for a late frame of theirs.
    assert HOLD_CYCLES == 2 and [f.t for f in released] == [0.0, 0.001, 0.002]
    channel.add(encode_burst(2, 0, 8.5, [frame(0x185, data=bytes(8))], marker=4), CLOCK)
    channel.add(syncs[5], CLOCK)
    assert [(f.sender_time, f.t) for f in channel.release(CLOCK, final=True)] == [
        (8.0, 0.003),
        (8.5, 0.003),
        (9.0, 0.004),
        (10.0, 0.005),
    ]


def test_a_sender_read_cycles_behind_holds_the_others_back_until_it_is_quiet():
    # A starved recorder read the master's (sender 1) bursts of cycles 1 … 10 before the
    # emulator's (sender 2) answers to them, which then came out behind their own cycles.
    channel = CanChannel("bench")
    channel.add(encode_burst(2, 0, 5.0, [frame(0x185, data=bytes(8))], marker=1), CLOCK)
    for k in range(10):
        channel.add(encode_burst(1, k, 5.0 + k, [frame(0x080)]), CLOCK)
    assert [f.t for f in channel.release(CLOCK)] == []  # sender 2 is at cycle 1 only
    for k in range(2, 11):  # its answers to cycles 2 … 10, read late
        channel.add(encode_burst(2, k, 5.5 + k, [frame(0x185, data=bytes(8))], marker=k), CLOCK)
    released = channel.release(CLOCK) + channel.release(CLOCK, final=True)
    times = [f.t for f in released]
    assert times == sorted(times) and len(times) == 20
    # A sender quiet for QUIET_CYCLES holds nobody up: 150 cycles of the master alone.
    for k in range(10, 160):
        channel.add(encode_burst(1, k, 20.0 + k, [frame(0x080)]), CLOCK)
    assert max(f.t for f in channel.release(CLOCK)) == pytest.approx(0.157)


def test_without_a_period_a_frames_bench_time_is_its_send_time_since_the_start():
    frames = split(
        CanChannel("can0"), encode_burst(1, 0, 3.25, [frame(0x080)]), clock=TimeBase(1_000_000_000)
    )
    assert [f.t for f in frames] == [2.25]


@pytest.mark.parametrize(
    ("payload", "reason"),
    [
        (b"", "shorter than a header"),
        (b"\xcb" + BURST[1:], "magic 0xCB"),
        (BURST[:1] + b"\x01" + BURST[2:], "version 1"),
        (BURST[:-1], "2 frames need 60 bytes, payload has 59"),
    ],
)
def test_a_payload_that_is_not_a_burst_is_refused(payload, reason):
    with pytest.raises(BurstDecodeError, match=reason):
        CanChannel("vcan0").add(payload, CLOCK)
