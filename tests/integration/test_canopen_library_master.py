"""Acceptance: the independent `canopen` library as master against the emulator process.

The emulator runs as a separate process (`python -m plant_emulator.runner`) and listens as the
router of a private Unix-socket virtual bus; the canopen library connects to it as a client.
"""

import shutil
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import canopen
import pytest
from canopen.sdo.exceptions import SdoAbortedError

from tests.canopen_setup import map_position_velocity_tpdo1

ROOT = Path(__file__).resolve().parents[2]
NODE = 5


@pytest.fixture
def endpoint() -> Iterator[str]:
    directory = tempfile.mkdtemp(prefix="rcm-", dir="/tmp")  # short: socket paths ≤ 107 bytes
    yield f"unixsock-stream/{directory}/bus.sock"
    shutil.rmtree(directory, ignore_errors=True)


@pytest.fixture
def emulator(endpoint: str) -> Iterator[subprocess.Popen[str]]:
    # realtime: canopen is a realtime master, and a lockstep emulator's time (its heartbeats)
    # passes only with SYNCs.
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "plant_emulator.runner",
            "--channel",
            "acceptance",
            "--endpoint",
            endpoint,
            "--mode",
            "router",
            "--clock",
            "realtime",
        ],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert process.stdout is not None
        line = process.stdout.readline()
        assert "emulator ready" in line, process.stderr.read() if process.stderr else line
        yield process
    finally:
        process.terminate()
        try:
            process.wait(timeout=5)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


@pytest.fixture
def network(endpoint: str, emulator: subprocess.Popen[str]) -> Iterator[canopen.Network]:
    del emulator  # only its lifetime matters here
    net = canopen.Network()
    net.connect(interface="rcm_virtual", channel="acceptance", endpoint=endpoint, mode="client")
    try:
        yield net
    finally:
        net.disconnect()


def _remote_node(network: canopen.Network) -> canopen.RemoteNode:
    node = canopen.RemoteNode(NODE, canopen.ObjectDictionary())
    network.add_node(node)
    node.sdo.RESPONSE_TIMEOUT = 1.0
    deadline = time.monotonic() + 5.0
    while True:  # the client's subscription may need a moment to reach the router
        try:
            node.sdo.upload(0x1000, 0)
            return node
        except canopen.SdoCommunicationError:
            if time.monotonic() > deadline:
                raise


@pytest.mark.timeout(30)
def test_canopen_master_reads_starts_and_syncs(network: canopen.Network) -> None:
    node = _remote_node(network)
    assert int.from_bytes(node.sdo.upload(0x1000, 0), "little") == 0x00020192
    assert int.from_bytes(node.sdo.upload(0x1018, 4), "little") == NODE  # serial number
    assert node.sdo.upload(0x1018, 0) == b"\x04"
    name = node.sdo.upload(0x1008, 0).decode()
    assert name == "RCM-HIL emulated CiA 402 drive, joint 5" and len(name) > 4  # segmented

    with pytest.raises(SdoAbortedError) as refused:
        node.sdo.download(0x1000, 0, (0x1234).to_bytes(4, "little"))
    assert refused.value.code == 0x06010002

    # The bench's TPDO1 (position, velocity) on every SYNC, written as a master would.
    map_position_velocity_tpdo1(node)

    received: list[bytes] = []
    got_tpdo1 = threading.Event()

    def on_tpdo(_can_id: int, data: bytearray, _timestamp: float) -> None:
        received.append(bytes(data))
        got_tpdo1.set()

    network.subscribe(0x185, on_tpdo)

    node.nmt.state = "OPERATIONAL"
    node.nmt.wait_for_heartbeat(timeout=2.0)
    assert node.nmt.state == "OPERATIONAL"

    network.sync.transmit()
    assert got_tpdo1.wait(2.0)
    assert len(received[0]) == 8
    # Velocity actual at rest: the plant starts at rest and the drive is not enabled.
    assert int.from_bytes(received[0][4:], "little", signed=True) == 0
