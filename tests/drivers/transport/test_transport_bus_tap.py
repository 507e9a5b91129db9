"""The bus tap: a bus's burst payloads handed on unchanged when it has `recv_payload`, else
every frame as a one-frame burst, in order; what was received before close() is handed on."""

import queue
import time

import can
from burst_decoding import decode_burst

from drivers.transport.burst_codec import encode_burst
from drivers.transport.bus_tap import TAP_SENDER, BusTap


class PayloadBus:
    """A stand-in for a bus whose carrier moves bursts: `recv_payload` and what a tap needs."""

    channel_info = "payload stand-in"

    def __init__(self) -> None:
        self.inbox: queue.Queue[bytes] = queue.Queue()
        self.shut = False

    def recv_payload(self, timeout: float | None) -> bytes | None:
        try:
            return self.inbox.get(timeout=timeout)
        except queue.Empty:
            return None

    def shutdown(self) -> None:
        self.shut = True


def wait_for(predicate, timeout: float = 2.0) -> bool:
    """Poll ``predicate`` until true or ``timeout`` s; the bound is never reached when passing."""
    deadline = time.monotonic() + timeout
    while not (done := predicate()) and time.monotonic() < deadline:
        time.sleep(0.01)
    return done


def test_payloads_of_a_burst_carrier_are_handed_on_unchanged() -> None:
    bus = PayloadBus()
    payloads: list[bytes] = []
    tap = BusTap(bus, payloads.append)
    # Two senders' bursts as received, their ids and sequence numbers kept.
    sent = [
        encode_burst(
            0x51, 7, 1.25, [can.Message(arbitration_id=0x080, dlc=0, is_extended_id=False)] * 4
        ),
        encode_burst(
            0x52,
            0,
            1.5,
            [can.Message(arbitration_id=0x185, data=bytes(8), is_extended_id=False)] * 3,
        ),
    ]
    for payload in sent:
        bus.inbox.put(payload)
    assert wait_for(lambda: len(payloads) == 2)
    bus.inbox.put(b"anything")  # the tap does not judge payloads: the recorder counts them
    tap.close()
    assert payloads == [*sent, b"anything"]
    assert bus.shut


def test_what_one_read_finds_is_handed_on_in_the_order_it_was_sent() -> None:
    bus = PayloadBus()
    sync = [can.Message(arbitration_id=0x080, dlc=0, is_extended_id=False)]
    answer = [can.Message(arbitration_id=0x185, data=bytes(8), is_extended_id=False)]
    # The drive's answer came in on its connection before the master's SYNC on another.
    master = [encode_burst(0x51, k, 10.0 + k, sync) for k in range(3)]
    drive = [encode_burst(0x52, k, 10.5 + k, answer) for k in range(3)]
    for payload in [*drive, *master]:
        bus.inbox.put(payload)
    payloads: list[bytes] = []
    tap = BusTap(bus, payloads.append)
    assert wait_for(lambda: len(payloads) == 6)
    tap.close()
    assert payloads == [master[0], drive[0], master[1], drive[1], master[2], drive[2]]


def test_every_frame_becomes_a_one_frame_burst_in_order() -> None:
    payloads: list[bytes] = []
    tap = BusTap.open("virtual", "tap-order", payloads.append)
    sender = can.Bus(interface="virtual", channel="tap-order")
    try:
        sender.send(can.Message(arbitration_id=0x080, is_extended_id=False, data=b""))
        sender.send(can.Message(arbitration_id=0x205, is_extended_id=False, data=b"\x0f\x00d\x00"))
        sender.send(can.Message(arbitration_id=0x1ABCDEF0, is_extended_id=True, data=b"\xaa"))
        sender.send(can.Message(arbitration_id=0x40, is_error_frame=True, data=bytes(8)))
        assert wait_for(lambda: len(payloads) == 4)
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


def test_frames_received_before_close_are_handed_on() -> None:
    payloads: list[bytes] = []
    tap = BusTap.open("virtual", "tap-close", payloads.append)
    sender = can.Bus(interface="virtual", channel="tap-close")
    try:
        for n in range(50):  # in the tap's receive queue once send returns
            sender.send(can.Message(arbitration_id=0x700 + n, is_extended_id=False, data=b"\x05"))
        tap.close()
    finally:
        sender.shutdown()
    assert [decode_burst(p)[1][0].arbitration_id for p in payloads] == [
        0x700 + n for n in range(50)
    ]
    tap.close()  # idempotent


def test_can_fd_frames_are_counted_not_encoded() -> None:
    payloads: list[bytes] = []
    tap = BusTap.open("virtual", "tap-fd", payloads.append)
    sender = can.Bus(interface="virtual", channel="tap-fd")
    try:
        sender.send(
            can.Message(arbitration_id=0x123, is_extended_id=False, is_fd=True, data=bytes(12))
        )
        sender.send(can.Message(arbitration_id=0x124, is_extended_id=False, data=b"\x01"))
        assert wait_for(lambda: payloads)
    finally:
        sender.shutdown()
        tap.close()
    assert tap.skipped == 1
    assert [decode_burst(p)[1][0].arbitration_id for p in payloads] == [0x124]
