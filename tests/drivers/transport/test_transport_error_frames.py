"""Error frames as SocketCAN hands them to python-can (<linux/can/error.h>: the class in the id,
controller details in data[1]) become the bus errors the master reacts to."""

import can
import pytest

from drivers.transport.can_port import BusErrorKind, classify_error_frame


def error_frame(error_class: int, data: str = "0000000000000000") -> can.Message:
    return can.Message(
        arbitration_id=error_class, is_error_frame=True, data=bytes.fromhex(data), timestamp=1.5
    )


@pytest.mark.parametrize(
    ("error_class", "data", "kind"),
    [
        (0x040, "0000000000000000", BusErrorKind.BUS_OFF),  # CAN_ERR_BUSOFF
        (0x044, "0020000000000000", BusErrorKind.BUS_OFF),  # bus-off wins over a detail
        (0x100, "0000000000000000", BusErrorKind.RESTARTED),  # CAN_ERR_RESTARTED
        (0x004, "0010000000000000", BusErrorKind.ERROR_PASSIVE),  # CRTL, RX passive
        (0x004, "0020000000000000", BusErrorKind.ERROR_PASSIVE),  # CRTL, TX passive
        (0x004, "0004000000000000", BusErrorKind.ERROR_WARNING),  # CRTL, RX warning
        (0x004, "0008000000000000", BusErrorKind.ERROR_WARNING),  # CRTL, TX warning
        (0x004, "00", BusErrorKind.OTHER),  # CRTL without its detail byte
        (0x088, "0000040000000000", BusErrorKind.OTHER),  # PROT | BUSERROR, stuff error
    ],
)
def test_error_frame_classes(error_class, data, kind):
    error = classify_error_frame(error_frame(error_class, data))
    assert (error.kind, error.error_class, error.timestamp) == (kind, error_class, 1.5)
