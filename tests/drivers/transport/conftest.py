"""Fixtures of the transport tests: a private Unix-socket endpoint and buses that close."""

import shutil
import tempfile
from collections.abc import Callable, Iterator

import can
import pytest

from drivers.transport.zcan import ZenohCanBus


@pytest.fixture
def endpoint() -> Iterator[str]:
    """A Unix-socket endpoint nobody else uses; under /tmp because pytest's tmp_path can
    exceed the 107-byte socket path limit."""
    directory = tempfile.mkdtemp(prefix="rcm-", dir="/tmp")
    yield f"unixsock-stream/{directory}/bus.sock"
    shutil.rmtree(directory, ignore_errors=True)


@pytest.fixture
def make_bus(endpoint: str) -> Iterator[Callable[..., ZenohCanBus]]:
    """Open ``rcm_virtual`` buses on the test's endpoint (through python-can's entry point);
    all are shut down at the end of the test."""
    buses: list[ZenohCanBus] = []

    def make(**kwargs: object) -> ZenohCanBus:
        kwargs.setdefault("endpoint", endpoint)
        bus = can.Bus(interface="rcm_virtual", channel="test", **kwargs)
        buses.append(bus)
        return bus

    yield make
    for bus in buses:
        bus.shutdown()


@pytest.fixture
def connected_pair(make_bus: Callable[..., ZenohCanBus]
                   ) -> Callable[..., tuple[ZenohCanBus, ZenohCanBus]]:
    """Make a sender and a receiver (with the given kwargs) that see each other's
    subscriptions, so that the first frame sent is not lost to start-up."""
    def make(**receiver_kwargs: object) -> tuple[ZenohCanBus, ZenohCanBus]:
        sender = make_bus()
        receiver = make_bus(**receiver_kwargs)
        assert sender.wait_for_receivers(5.0) and receiver.wait_for_receivers(5.0)
        return sender, receiver

    return make
