"""The bus tap: every frame of a python-can bus as a one-frame burst, in order."""

import time

import can

from drivers.transport.burst_codec import decode_burst
from drivers.transport.bus_tap import TAP_SENDER, BusTap


def test_every_frame_becomes_a_one_frame_burst_in_order() -> None:
    payloads: list[bytes] = []
    tap = BusTap("virtual", "tap-order", payloads.append)
    sender = can.Bus(interface="virtual", channel="tap-order")
    try:
        sender.send(can.Message(arbitration_id=0x080, is_extended_id=False, data=b""))
        sender.send(can.Message(arbitration_id=0x205, is_extended_id=False, data=b"\x0f\x00d\x00"))
        sender.send(can.Message(arbitration_id=0x1ABCDEF0, is_extended_id=True, data=b"\xaa"))
        sender.send(can.Message(arbitration_id=0x40, is_error_frame=True, data=bytes(8)))
        deadline = time.monotonic() + 2.0
        while len(payloads) < 4 and time.monotonic() < deadline:
            time.sleep(0.01)
    finally:
        sender.shutdown()
        tap.close()
    decoded = [decode_burst(p) for p in payloads]
    assert [h.count for h, _ in decoded] == [1, 1, 1, 1]
    assert [h.sender for h, _ in decoded] == [TAP_SENDER] * 4
    assert [h.first_seq for h, _ in decoded] == [0, 1, 2, 3]
    frames = [msgs[0] for _, msgs in decoded]
    assert [f.arbitration_id for f in frames] == [0x080, 0x205, 0x1ABCDEF0, 0x40]
    assert bytes(frames[1].data) == b"\x0f\x00d\x00"
    assert frames[2].is_extended_id and frames[3].is_error_frame


def test_can_fd_frames_are_counted_not_encoded() -> None:
    payloads: list[bytes] = []
    tap = BusTap("virtual", "tap-fd", payloads.append)
    sender = can.Bus(interface="virtual", channel="tap-fd")
    try:
        sender.send(can.Message(arbitration_id=0x123, is_extended_id=False, is_fd=True,
                                data=bytes(12)))
        sender.send(can.Message(arbitration_id=0x124, is_extended_id=False, data=b"\x01"))
        deadline = time.monotonic() + 2.0
        while not payloads and time.monotonic() < deadline:
            time.sleep(0.01)
    finally:
        sender.shutdown()
        tap.close()
    assert tap.skipped == 1
    assert [decode_burst(p)[1][0].arbitration_id for p in payloads] == [0x124]
