"""The transport's resources as context managers: the end of a ``with`` (an error raised
inside included) closes them, as their ``close`` does."""

import can
import pytest

from drivers.transport.bus_tap import BusTap
from drivers.transport.can_port import open_port
from drivers.transport.local_carrier import ChannelError, MasterLock


class _Injected(Exception):
    """The error a test raises inside a ``with``."""


def test_a_port_shuts_its_bus_down_at_the_end_of_its_with():
    with pytest.raises(_Injected), open_port("virtual", "life-cycle") as port:
        port.bus.send(can.Message(arbitration_id=0x80, is_extended_id=False))
        raise _Injected
    with pytest.raises(can.CanOperationError):
        port.bus.send(can.Message(arbitration_id=0x80, is_extended_id=False))


def test_the_master_lock_is_held_inside_its_with_and_free_after(channel_dir: str):
    with pytest.raises(_Injected), MasterLock("test", directory=channel_dir):
        with pytest.raises(ChannelError, match="already has a master"):
            MasterLock("test", directory=channel_dir)
        raise _Injected
    with MasterLock("test", directory=channel_dir):
        pass


def test_a_tap_hands_on_what_it_had_and_shuts_its_bus_down_at_the_end_of_its_with(
    make_local_bus,
):
    sender, member = make_local_bus(), make_local_bus()
    assert sender.wait_for_receivers(5.0)
    payloads: list[bytes] = []
    with BusTap(member, payloads.append):
        sender.send(can.Message(arbitration_id=0x181, data=b"\x01", is_extended_id=False))
    assert len(payloads) == 1  # sent before the end: handed on by close
    with pytest.raises(can.CanOperationError, match="shut down"):
        member.send(can.Message(arbitration_id=0x80, is_extended_id=False))
