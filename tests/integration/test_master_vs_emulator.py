"""Acceptance: the CANopen master in this process against the emulated drives in another one.

The emulator runs as `python -m plant_emulator.runner` (nodes 5, 6, 7, lockstep clock) on the
virtual bus over a Unix socket of its own per test; the master connects as a client. No mock:
every frame crosses the process boundary through Zenoh.
"""

import select
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TextIO

import pytest

from drivers.cia402 import objects as od
from drivers.cia402.states import PowerState, decode_statusword
from drivers.codec.frame import Frame
from drivers.codec.nmt import NmtState, decode_heartbeat
from drivers.codec.sync import encode_sync
from drivers.master.drive import DriveConfig
from drivers.master.errors import BootError
from drivers.master.events import PowerStateChanged
from drivers.master.network import DriveNetwork
from drivers.master.profile import DriveProfile
from drivers.master.sdo_client import SdoClient
from drivers.transport.can_port import CanPort, open_port

NODES = (5, 6, 7)
PERIOD = 0.001  # s
LOCKSTEP_DEADLINE = 0.5  # s: lockstep waits for the answers; only a dead emulator takes this
READY_TIMEOUT = 20.0  # s for the emulator process to start (cold imports on a loaded machine)


@dataclass
class Bench:
    endpoint: str
    process: subprocess.Popen

    def port(self) -> CanPort:
        return open_port("rcm_virtual", "accept", endpoint=self.endpoint, mode="client")


@pytest.fixture
def bench() -> Iterator[Bench]:
    directory = tempfile.mkdtemp(dir="/tmp")
    endpoint = f"unixsock-stream/{directory}/bus.sock"
    command = [
        sys.executable,
        "-m",
        "plant_emulator.runner",
        "--channel",
        "accept",
        "--endpoint",
        endpoint,
        "--mode",
        "router",
        "--clock",
        "lockstep",
        "--period",
        str(PERIOD),
    ]
    with open(f"{directory}/stderr.txt", "w+") as stderr:
        process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=stderr, text=True)
        try:
            _await_ready(process, stderr)
            yield Bench(endpoint, process)
        finally:
            process.kill()
            process.wait(timeout=5)
            shutil.rmtree(directory, ignore_errors=True)


def _await_ready(process: subprocess.Popen, stderr: TextIO) -> None:
    """Wait (bounded) for the line the runner prints once its port is open."""
    assert process.stdout is not None
    readable, _, _ = select.select([process.stdout], [], [], READY_TIMEOUT)
    line = process.stdout.readline() if readable else ""
    if "ready" not in line:
        process.kill()
        process.wait(timeout=5)
        stderr.seek(0)
        pytest.fail(f"emulator did not start: {line!r}\n{stderr.read()[-2000:]}")


def configs(overrides: dict[int, dict[str, object]] | None = None) -> list[DriveConfig]:
    """The bench's three drives, defaults but for `overrides` by node."""
    overrides = overrides or {}
    return [DriveConfig(node=n, **overrides.get(n, {})) for n in NODES]


def statusword_over_sdo(port: CanPort, node: int) -> int:
    return SdoClient(port, node, lambda item: None).read_u16(od.STATUSWORD, 0)


def test_boot_enable_cycle_disable_stop(bench: Bench):
    port = bench.port()
    # In bench time, as the bench drives a lockstep emulator: its drives count heartbeats in
    # cycles, so a master beating on the wall clock every 100 ms would be 300 cycles late
    # whenever 1,000 cycles took less than a second.
    net = DriveNetwork(port, configs(), PERIOD, deadline=LOCKSTEP_DEADLINE, bench_time=True)
    try:
        identities = net.boot()
        assert [i.serial for i in identities] == list(NODES)
        # Enable: 0x06 → 0x07 → 0x0F, each step confirmed by the statusword (TPDO2).
        for node in NODES:
            path = [e.state for e in net.log if isinstance(e, PowerStateChanged) and e.node == node]
            assert path == [
                PowerState.SWITCH_ON_DISABLED,
                PowerState.READY_TO_SWITCH_ON,
                PowerState.SWITCHED_ON,
                PowerState.OPERATION_ENABLED,
            ]
        # The remap was read back by boot(); read it once more, as a third party would.
        sdo = SdoClient(port, 6, lambda item: None)  # cycles stopped: nothing to lose
        assert sdo.read_u8(0x1A00, 0) == 2
        assert sdo.read_u32(0x1A00, 1) == 0x60640020  # position actual, i32
        assert sdo.read_u32(0x1A01, 1) == 0x60410010  # statusword, u16
        assert sdo.read_u32(0x1600, 2) == 0x60710010  # target torque, i16
        assert sdo.read_i8(od.MODES_OF_OPERATION, 0) == od.MODE_CST

        results = [net.cycle((0, 0, 0)) for _ in range(1000)]
        assert [r.missing for r in results if r.missing] == []
        assert all(s.state is PowerState.OPERATION_ENABLED for r in results for s in r.samples)
        assert all(r.latency is not None and r.latency < LOCKSTEP_DEADLINE for r in results)

        assert net.disable_all(wait=0.5)
        assert all(d.state is PowerState.SWITCH_ON_DISABLED for d in net.drives)
        net.stop()
        assert _heartbeat_states(port, syncs=300) == {n: NmtState.STOPPED for n in NODES}
    finally:
        net.close()


def _heartbeat_states(port: CanPort, syncs: int) -> dict[int, NmtState]:
    """The last heartbeat state of each drive heard over `syncs` cycles (producer period
    100 ms): the lockstep emulator's time passes one period per cycle, and only then. Each
    SYNC goes with a cycle marker, as a bench-time master sends it."""
    states: dict[int, NmtState] = {}
    for k in range(syncs):
        port.send_many([encode_sync()], marker=k + 1)
        while (item := port.recv(0.005)) is not None:
            if isinstance(item, Frame) and item.can_id - 0x700 in NODES:
                node, state = decode_heartbeat(item)
                states[node] = state
    return states


def failed_boot(bench: Bench, drives: list[DriveConfig]) -> BootError:
    """The error of a boot that must fail, after checking that no drive was left enabled."""
    port = bench.port()
    net = DriveNetwork(port, drives, PERIOD, deadline=LOCKSTEP_DEADLINE)
    try:
        with pytest.raises(BootError) as caught:
            net.boot()
        for node in NODES:
            state = decode_statusword(statusword_over_sdo(port, node))
            assert state is PowerState.SWITCH_ON_DISABLED
    finally:
        net.close()
    return caught.value


def test_a_drive_that_never_boots_is_named_and_nothing_is_enabled(bench: Bench):
    error = failed_boot(bench, [*configs(), DriveConfig(node=9, boot_timeout_s=0.5)])
    assert str(error) == "boot of node 9 failed: no boot-up within 0.5 s"


def test_an_sdo_abort_during_boot_names_the_object(bench: Bench):
    # The emulated drive accepts 0x6007 values 0..3 only: writing 7 is aborted.
    error = failed_boot(bench, configs({6: {"profile": DriveProfile(abort_connection_option=7)}}))
    assert error.node == 6 and error.obj == "0x6007:00"
    assert "0x06090031" in str(error) and "too high" in str(error)


def test_a_drive_whose_rated_torque_differs_from_the_configuration_fails_boot(bench: Bench):
    # 0x6076 is the unit of every torque on the wire: a mismatch would scale every command.
    error = failed_boot(bench, configs({7: {"rated_torque_mnm": 100}}))
    assert error.node == 7 and error.obj == "0x6076:00"
    assert "rated torque 50 mN·m, configured 100 mN·m" in str(error)


def test_the_configured_rated_torque_passes_when_it_matches(bench: Bench):
    net = DriveNetwork(
        bench.port(),
        configs({n: {"rated_torque_mnm": r} for n, r in zip(NODES, (200, 200, 50), strict=True)}),
        PERIOD,
        deadline=LOCKSTEP_DEADLINE,
    )
    try:
        assert [i.serial for i in net.boot()] == list(NODES)
    finally:
        net.close()
