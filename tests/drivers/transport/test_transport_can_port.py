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
