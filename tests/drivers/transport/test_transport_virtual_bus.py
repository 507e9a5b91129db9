"""The virtual bus with python-can semantics, on both carriers: buses of one process on a
private channel."""

import time

import can
import pytest

from drivers.transport.can_errors import (
    CAN_ERR_BUSERROR,
    CAN_ERR_BUSOFF,
    CAN_ERR_PROT,
    CAN_ERR_RESTARTED,
)
from drivers.transport.faults import (
    FaultCounts,
    FaultPlan,
    FaultRule,
    InjectedFault,
)
from drivers.transport.virtual_bus import ReceivedMessage, VirtualCanBus
from drivers.transport.wire import frame_bits


def std(can_id: int, data: bytes = b"") -> can.Message:
    return can.Message(arbitration_id=can_id, is_extended_id=False, data=data)


def drain(bus: VirtualCanBus, count: int, settle: float = 0.05) -> list[can.Message]:
    """The ``count`` frames a test expects, each waited for at most 10 s (a hang check: a busy
    machine may hold a carrier's delivery back for long), then any extra one that follows
    within ``settle`` s (there should be none: the test compares the list)."""
    frames = []
    while len(frames) < count and (msg := bus.recv(10.0)) is not None:
        frames.append(msg)
    while (msg := bus.recv(settle)) is not None:
        frames.append(msg)
    return frames


def test_first_zenoh_bus_routes_and_second_connects(make_zenoh_bus) -> None:
    first, second = make_zenoh_bus(), make_zenoh_bus()
    assert (first.mode, second.mode) == ("router", "client")
    assert isinstance(first, VirtualCanBus) and first.carrier == "zenoh"


def test_the_local_carrier_is_the_default(make_bus, carrier) -> None:
    assert make_bus().carrier == carrier
    bus = can.Bus(interface="rcm_virtual", channel="rcm-test-default")
    try:
        assert (bus.carrier, bus.mode) == ("local", "local")
    finally:
        bus.shutdown()


def test_frame_round_trip_with_receiver_and_sender_timestamps(connected_pair) -> None:
    sender, receiver = connected_pair()
    before = time.time()
    sender.send(std(0x185, b"\x01\x02\x03\x04\x05\x06\x07\x08"))
    msg = receiver.recv(2.0)
    assert isinstance(msg, ReceivedMessage)
    assert (msg.arbitration_id, msg.is_extended_id, msg.dlc, bytes(msg.data)) == (
        0x185,
        False,
        8,
        b"\x01\x02\x03\x04\x05\x06\x07\x08",
    )
    assert msg.is_rx and msg.channel == "test"
    assert before <= msg.sender_timestamp <= msg.timestamp <= time.time()
    assert msg.sender == sender.sender_id and msg.sequence == 0


def test_extended_remote_and_error_frames_keep_their_flags(connected_pair) -> None:
    sender, receiver = connected_pair()
    sender.send_burst(
        [
            can.Message(arbitration_id=0x1ABCDEF0, is_extended_id=True, data=b"\xaa"),
            can.Message(arbitration_id=0x605, is_extended_id=False, is_remote_frame=True, dlc=8),
            can.Message(arbitration_id=CAN_ERR_BUSOFF, is_error_frame=True, data=bytes(8)),
        ]
    )
    ext, rtr, err = (receiver.recv(2.0) for _ in range(3))
    assert ext.is_extended_id and ext.arbitration_id == 0x1ABCDEF0 and bytes(ext.data) == b"\xaa"
    assert rtr.is_remote_frame and rtr.dlc == 8 and bytes(rtr.data) == b""
    assert err.is_error_frame and err.arbitration_id == CAN_ERR_BUSOFF


def test_burst_and_single_frames_arrive_in_send_order(make_bus, carrier_kwargs) -> None:
    # Zenoh's carrier drops a burst that finds its link full for 1 ms (by design: a stalled
    # member must not hold the others up); 54 sends in a row on a busy machine do find it
    # so: here it waits for room instead, and the test is of order and completeness.
    wait = {"wait_before_drop": "0.5"} if "endpoint" in carrier_kwargs else {}
    sender, receiver = make_bus(**wait), make_bus(**wait)
    assert sender.wait_for_receivers(5.0) and receiver.wait_for_receivers(5.0)
    sender.send_burst([std(0x080)] + [std(0x200 + n, bytes(4)) for n in (5, 6, 7)])
    for i in range(50):
        sender.send(std(0x300, i.to_bytes(1, "little")))
    frames = drain(receiver, 54)
    assert [f.arbitration_id for f in frames[:4]] == [0x080, 0x205, 0x206, 0x207]
    assert [f.data[0] for f in frames[4:]] == list(range(50))
    assert [f.sequence for f in frames] == list(range(54))
    assert receiver.stats.drops_seen == 0 and receiver.stats.reorders_seen == 0


def test_own_frames_are_not_echoed_by_default(connected_pair) -> None:
    sender, receiver = connected_pair()
    sender.send(std(0x123))
    assert receiver.recv(2.0) is not None
    assert sender.recv(0.2) is None


def test_own_frames_are_echoed_when_asked(connected_pair) -> None:
    sender, receiver = connected_pair(receive_own_messages="True")
    receiver.send(std(0x124, b"\x01"))
    echo = receiver.recv(1.0)
    assert echo.arbitration_id == 0x124 and not echo.is_rx
    assert sender.recv(2.0).arbitration_id == 0x124


def test_every_other_bus_receives_every_frame(make_bus) -> None:
    sender, first, second = make_bus(), make_bus(), make_bus()
    for bus in (first, second):
        assert bus.wait_for_receivers(5.0)
    time.sleep(0.05)  # the sender's router learns both subscriptions
    sender.send_burst([std(0x701, b"\x05"), std(0x702, b"\x05")])
    for bus in (first, second):
        assert [f.arbitration_id for f in drain(bus, 2)] == [0x701, 0x702]


def test_filters_select_by_id_mask_and_format(connected_pair) -> None:
    filters = [
        {"can_id": 0x180, "can_mask": 0x780, "extended": False},
        {"can_id": 0x1000, "can_mask": 0x1FFFFFFF, "extended": True},
    ]
    sender, receiver = connected_pair(can_filters=filters)
    sender.send_burst(
        [
            std(0x185),
            std(0x205),
            std(0x187),
            can.Message(arbitration_id=0x185, is_extended_id=True),
            can.Message(arbitration_id=0x1000, is_extended_id=True),
            can.Message(
                arbitration_id=CAN_ERR_BUSOFF,
                is_error_frame=True,
                is_extended_id=False,
                data=bytes(8),
            ),
        ]
    )
    got = [(f.arbitration_id, f.is_extended_id, f.is_error_frame) for f in drain(receiver, 4)]
    assert got == [
        (0x185, False, False),
        (0x187, False, False),
        (0x1000, True, False),
        (CAN_ERR_BUSOFF, False, True),
    ]
    assert receiver.stats.frames_received == 6 and receiver.stats.frames_filtered == 2
    receiver.set_filters(None)
    sender.send(std(0x205))
    assert receiver.recv(2.0).arbitration_id == 0x205


def test_stats_count_frames_and_worst_case_bits(connected_pair) -> None:
    sender, receiver = connected_pair(bitrate="500000")
    sender.send_burst([std(0x080), std(0x205, bytes(4)), std(0x185, bytes(8))])
    drain(receiver, 3)
    stats = sender.stats
    bits = frame_bits(0) + frame_bits(4) + frame_bits(8)
    assert (stats.frames_sent, stats.bits_sent) == (3, bits)
    assert stats.busy_time == pytest.approx(bits / 1_000_000)
    assert receiver.stats.frames_received == 3 and receiver.bitrate == 500_000


def test_drop_fault_through_the_bus(connected_pair) -> None:
    sender, receiver = connected_pair()
    sender.faults = FaultPlan((FaultRule("drop", ids=(0x186,)),))
    sender.send_burst([std(0x185), std(0x186), std(0x187)])
    assert [f.arbitration_id for f in drain(receiver, 2)] == [0x185, 0x187]
    assert sender.stats.faults == FaultCounts(drop=1)
    # Injected before sequence numbers are given: the transport itself lost nothing.
    assert receiver.stats.drops_seen == 0


def test_delay_fault_reorders_and_keeps_the_sender_time(connected_pair) -> None:
    sender, receiver = connected_pair()
    sender.faults = "delay:delay=0.1,ids=0x185"
    sent_at = time.time()
    sender.send_burst([std(0x185, b"\x01"), std(0x186, b"\x02")])
    first, late = receiver.recv(2.0), receiver.recv(2.0)
    assert (first.arbitration_id, late.arbitration_id) == (0x186, 0x185)
    assert late.timestamp - late.sender_timestamp >= 0.09
    assert late.sender_timestamp == pytest.approx(sent_at, abs=0.05)
    assert sender.stats.faults.delay == 1


def test_in_bench_time_a_delay_counts_cycle_markers_not_the_clock(connected_pair) -> None:
    sender, receiver = connected_pair()
    sender.cycle_period = 0.001
    sender.faults = "delay:delay=0.002,ids=0x185"
    sender.send_burst([std(0x185, b"\x01"), std(0x186, b"\x01")], marker=10)
    receiver.recv(2.0)
    time.sleep(0.05)  # 25 delays of wall time: nothing comes until bench time reaches it
    sender.send_burst([std(0x186, b"\x02")], marker=11)
    sender.send_burst([std(0x186, b"\x03")], marker=12)
    got = drain(receiver, 3)
    # due at marker 12: it opens that cycle's burst
    assert [(f.arbitration_id, bytes(f.data)) for f in got] == [
        (0x186, b"\x02"),
        (0x185, b"\x01"),
        (0x186, b"\x03"),
    ]
    assert got[1].sender_timestamp == got[2].sender_timestamp > got[0].sender_timestamp
    assert sender.stats.faults.delay == 1


def test_the_bus_journals_each_injected_fault_once_asked(connected_pair) -> None:
    sender, _ = connected_pair()
    sender.faults = "drop:ids=0x185;duplicate:ids=0x186"
    sender.send_burst([std(0x185), std(0x186)])
    assert sender.take_injected() == []  # the journal starts with the first question
    sender.send_burst([std(0x186), std(0x185), std(0x187)])
    assert sender.take_injected() == [
        InjectedFault("duplicate", 0x186),
        InjectedFault("drop", 0x185),
    ]
    assert sender.take_injected() == []
    assert InjectedFault("bus_off", 0x206).describe() == "bus off of frame 0x206"


def test_duplicate_and_corrupt_faults(connected_pair) -> None:
    sender, receiver = connected_pair()
    sender.faults = "duplicate:ids=0x185;corrupt:ids=0x186,bit=0"
    sender.send_burst([std(0x185, b"\x10"), std(0x186, b"\x10")])
    got = [(f.arbitration_id, bytes(f.data)) for f in drain(receiver, 3)]
    assert got == [(0x185, b"\x10"), (0x185, b"\x10"), (0x186, b"\x11")]
    assert sender.stats.faults == FaultCounts(duplicate=1, corrupt=1)


def test_error_frame_fault_is_seen_by_all_then_the_frame(connected_pair) -> None:
    sender, receiver = connected_pair()
    sender.faults = "error_frame:count=1"
    sender.send(std(0x185, b"\x01"))
    error, msg = receiver.recv(2.0), receiver.recv(2.0)
    assert error.is_error_frame and error.arbitration_id == CAN_ERR_PROT | CAN_ERR_BUSERROR
    assert msg.arbitration_id == 0x185
    own = sender.recv(1.0)
    assert own.is_error_frame and own.arbitration_id == CAN_ERR_PROT | CAN_ERR_BUSERROR


def test_bus_off_fault_silences_the_sender_until_restart(connected_pair) -> None:
    sender, receiver = connected_pair()
    sender.faults = "bus_off:ids=0x186,count=1"
    with pytest.raises(can.CanOperationError, match="bus-off"):
        sender.send_burst([std(0x185), std(0x186), std(0x187)])
    assert sender.state == can.BusState.ERROR
    notice = sender.recv(1.0)
    assert notice.is_error_frame and notice.arbitration_id & CAN_ERR_BUSOFF
    with pytest.raises(can.CanOperationError, match="bus-off"):
        sender.send(std(0x188))
    assert [f.arbitration_id for f in drain(receiver, 1)] == [0x185]
    sender.state = can.BusState.ACTIVE
    assert sender.recv(1.0).arbitration_id == CAN_ERR_RESTARTED
    sender.send(std(0x189))
    assert receiver.recv(2.0).arbitration_id == 0x189
    assert sender.stats.faults.bus_off == 1


def test_frames_classical_can_cannot_carry_are_refused(make_bus) -> None:
    bus = make_bus()
    with pytest.raises(ValueError, match="11-bit"):
        bus.send(std(0x800))
    assert bus.stats.frames_sent == 0


@pytest.mark.parametrize(
    "kwargs, error",
    [
        ({"mode": "peer"}, ValueError),
        ({"bitrate": "fast"}, ValueError),
        ({"receive_own_messages": "maybe"}, ValueError),
        ({"fd": True}, ValueError),
        ({"endpoint": "tcp/192.168.0.1:7447"}, ValueError),
        ({"carrier": "pigeon"}, ValueError),
    ],
)
def test_bad_arguments_are_refused(make_zenoh_bus, kwargs: dict, error: type) -> None:
    with pytest.raises(error):
        make_zenoh_bus(**kwargs)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"carrier": "local", "endpoint": "unixsock-stream//tmp/x.sock"}, "only for carrier zenoh"),
        ({"carrier": "local", "mode": "client"}, "only for carrier zenoh"),
        ({"send_timeout": "0"}, "positive"),
        ({"send_timeout": "soon"}, "send_timeout"),
    ],
)
def test_bad_local_arguments_are_refused(channel_dir: str, kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        can.Bus(interface="rcm_virtual", channel="test", directory=channel_dir, **kwargs)


def test_unknown_arguments_are_named_in_the_log(make_bus, caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level("WARNING"):
        make_bus(endpont="typo", single_handle=True)
    # single_handle is python-can's own (its CLI tools always pass it): not worth a warning.
    assert "ignoring argument(s) endpont\n" in caplog.text


def test_client_mode_without_a_router_fails_to_initialise(make_zenoh_bus) -> None:
    with pytest.raises(can.CanInitializationError):
        make_zenoh_bus(mode="client")


def test_shutdown_is_idempotent_and_final(make_bus) -> None:
    bus = make_bus()
    bus.shutdown()
    bus.shutdown()
    with pytest.raises(can.CanOperationError):
        bus.send(std(0x1))


def test_wait_before_drop_is_for_the_zenoh_carrier_and_positive(
    make_local_bus, make_zenoh_bus
) -> None:
    with pytest.raises(ValueError, match="wait_before_drop: only for carrier zenoh"):
        make_local_bus(carrier="local", wait_before_drop="0.1")
    with pytest.raises(ValueError, match="wait_before_drop"):
        make_zenoh_bus(wait_before_drop="-1")
