"""CanPort: a send the bus refuses becomes a bus event, received next, not an exception."""

import can

from drivers.codec.frame import Frame
from drivers.transport.can_port import BusError, BusErrorKind, CanPort


class RefusingBus(can.BusABC):
    """python-can's contract for a bus that is off: send raises CanOperationError."""

    channel_info = "refusing stand-in"

    def __init__(self) -> None:
        super().__init__(channel="refusing")
        self.refusing = True
        self.sent: list[can.Message] = []

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        if self.refusing:
            raise can.CanOperationError("refusing: Network is down")
        self.sent.append(msg)

    def _recv_internal(self, timeout: float | None):
        return None, False


def test_a_refused_send_is_one_bus_event_per_run_of_failures():
    bus = RefusingBus()
    port = CanPort(bus)
    for _ in range(3):
        port.send(Frame(0x080, b""))  # never raises
    event = port.recv(0.0)
    assert isinstance(event, BusError) and event.kind is BusErrorKind.SEND_FAILED
    assert event.detail == "refusing: Network is down"
    assert port.recv(0.0) is None  # one event for the three
    assert port.send_failures == 3
    bus.refusing = False
    port.send(Frame(0x080, b""))
    bus.refusing = True
    port.send(Frame(0x080, b""))  # a new run of failures: a new event
    assert port.recv(0.0).kind is BusErrorKind.SEND_FAILED
    assert [m.arbitration_id for m in bus.sent] == [0x080]
    bus.shutdown()


def test_a_periodic_frame_is_sent_by_the_bus_and_echoed_to_its_sender_where_asked():
    from drivers.codec.sync import encode_sync
    from drivers.transport.can_port import open_port, periodic_echo_options

    channel = f"periodic-port-{id(object())}"
    master = open_port("virtual", channel, **periodic_echo_options("virtual"))
    drive = open_port("virtual", channel)
    try:
        master.send_periodic(encode_sync(), 0.002)
        seen = [drive.recv(5.0) for _ in range(5)]  # 5 s: a hang check
        echoed = [master.recv(5.0) for _ in range(5)]
        master.stop_periodic()
        master.stop_periodic()  # idempotent
        assert seen == [encode_sync()] * 5
        assert echoed == [encode_sync()] * 5
    finally:
        master.close()
        drive.close()


def test_periodic_sync_suits_every_interface_but_the_bench_virtual_bus():
    from drivers.transport.can_port import periodic_echo_options, periodic_sync_supported

    assert not periodic_sync_supported("rcm_virtual")
    assert periodic_sync_supported("socketcan") and periodic_sync_supported("virtual")
    # SocketCAN's broadcast manager reaches the raw socket by loopback; others must echo
    assert periodic_echo_options("socketcan") == {}
    assert periodic_echo_options("virtual") == {"receive_own_messages": True}
