"""Fixtures of the transport tests: private channels on each carrier, and buses that close."""

import shutil
import tempfile
from collections.abc import Callable, Iterator

import can
import pytest

from drivers.transport.virtual_bus import VirtualCanBus


@pytest.fixture
def endpoint() -> Iterator[str]:
    """A Unix-socket endpoint nobody else uses; under /tmp because pytest's tmp_path can
    exceed the 107-byte socket path limit."""
    directory = tempfile.mkdtemp(prefix="rcm-", dir="/tmp")
    yield f"unixsock-stream/{directory}/bus.sock"
    shutil.rmtree(directory, ignore_errors=True)


@pytest.fixture
def channel_dir() -> Iterator[str]:
    """A local channel's directory nobody else uses (short: socket paths are limited)."""
    directory = tempfile.mkdtemp(prefix="rcm-ch-", dir="/tmp")
    yield directory
    shutil.rmtree(directory, ignore_errors=True)


@pytest.fixture(params=["local", "zenoh"])
def carrier(request: pytest.FixtureRequest) -> str:
    """Each test that takes it runs on both carriers of the virtual bus."""
    return request.param


@pytest.fixture
def carrier_kwargs(carrier: str, endpoint: str, channel_dir: str) -> dict[str, str]:
    """What puts a bus on the test's private channel of `carrier`."""
    return {"endpoint": endpoint} if carrier == "zenoh" else {"directory": channel_dir}


def _bus_factory(defaults: dict[str, str]) -> Iterator[Callable[..., VirtualCanBus]]:
    buses: list[VirtualCanBus] = []

    def make(**kwargs: object) -> VirtualCanBus:
        for key, value in defaults.items():
            kwargs.setdefault(key, value)
        bus = can.Bus(interface="rcm_virtual", channel="test", **kwargs)
        buses.append(bus)
        return bus

    yield make
    for bus in buses:
        bus.shutdown()


@pytest.fixture
def make_bus(carrier_kwargs: dict[str, str]) -> Iterator[Callable[..., VirtualCanBus]]:
    """Open ``rcm_virtual`` buses on the test's channel (through python-can's entry point);
    all are shut down at the end of the test."""
    yield from _bus_factory(carrier_kwargs)


@pytest.fixture
def make_local_bus(channel_dir: str) -> Iterator[Callable[..., VirtualCanBus]]:
    """Buses on the local carrier only, on the test's private channel directory."""
    yield from _bus_factory({"directory": channel_dir})


@pytest.fixture
def make_zenoh_bus(endpoint: str) -> Iterator[Callable[..., VirtualCanBus]]:
    """Buses on the Zenoh carrier only, for what only it has (router and client roles)."""
    yield from _bus_factory({"endpoint": endpoint})


@pytest.fixture
def connected_pair(
    make_bus: Callable[..., VirtualCanBus],
) -> Callable[..., tuple[VirtualCanBus, VirtualCanBus]]:
    """Make a sender and a receiver (with the given kwargs) that see each other, so that the
    first frame sent is not lost to start-up."""

    def make(**receiver_kwargs: object) -> tuple[VirtualCanBus, VirtualCanBus]:
        sender = make_bus()
        receiver = make_bus(**receiver_kwargs)
        assert sender.wait_for_receivers(5.0) and receiver.wait_for_receivers(5.0)
        return sender, receiver

    return make
