"""A profile's quirk: the EPOS4 takes a fault reset after a communication fault (0x8130 heartbeat
lost) only after an NMT reset communication, so rcm_hil.drives.maintenance sends one first; the
generic profile does not. The emulator runs in this process on python-can's `virtual` bus.
"""

import dataclasses
import itertools
import threading
import time
from pathlib import Path

import can
import pytest

from drivers.cia402 import objects as od
from drivers.cia402.states import PowerState, decode_statusword
from drivers.codec.nmt import NmtCommand
from drivers.master.drive import DriveConfig
from drivers.master.network import DriveNetwork
from drivers.master.profile import DriveProfile
from drivers.transport.can_port import open_port
from plant_emulator.firmware.params import default_drive_params
from plant_emulator.params import default_plant_params
from plant_emulator.runner import Emulator
from rcm_hil.config.profile import load_drive_profile
from rcm_hil.drives.maintenance import fault_reset
from rcm_hil.drives.session import DriveBus
from tests.integration.bench_runs import wait_for

_channels = itertools.count()
NODES = (5, 6, 7)
HEARTBEAT_LOST = 0x8130


@pytest.fixture
def heartbeat_fault() -> tuple[str, can.BusABC]:
    """A channel whose drives faulted on losing the master's heartbeat (0x6007 = 1 fault; no
    RPDO deadline, so that the heartbeat is what they notice), and a listener on it."""
    channel = f"rcm-quirk-{next(_channels)}"
    drives = [dataclasses.replace(p, rpdo_timeout_ms=0) for p in default_drive_params()]
    port = open_port("virtual", channel)
    emulator = Emulator(port, drives, default_plant_params(), "realtime", 0.001)
    stop = threading.Event()
    thread = threading.Thread(target=emulator.run, args=(stop,), daemon=True)
    thread.start()
    listener = can.Bus(interface="virtual", channel=channel)
    try:
        faults_on_loss = DriveProfile(abort_connection_option=od.ABORT_FAULT)
        network = DriveNetwork(
            open_port("virtual", channel),
            [DriveConfig(node=n, profile=faults_on_loss) for n in NODES],
            0.001,
        )
        network.boot()
        # Long enough for heartbeats after the boot's 0x1016: a drive's consumer watches only
        # from the first one it hears.
        until = time.monotonic() + 0.5
        while time.monotonic() < until:
            network.cycle((0, 0, 0))
            time.sleep(0.001)
        network.close()  # the master's heartbeat stops
        yield channel, listener
    finally:
        listener.shutdown()
        stop.set()
        thread.join(timeout=10)
        port.close()


def test_the_epos4_profile_resets_communication_before_the_fault_reset(heartbeat_fault):
    channel, listener = heartbeat_fault
    with DriveBus("virtual", channel) as bus:

        def faulted() -> bool:
            return decode_statusword(bus.sdo(5).read_u16(od.STATUSWORD, 0)) is PowerState.FAULT

        wait_for(faulted, 10.0, "node 5 to fault on the lost heartbeat")
        while listener.recv(0.0) is not None:  # what came before the reset
            pass
        result = fault_reset(bus, 5, load_drive_profile(Path("maxon_epos4")))
    assert result.error_code == HEARTBEAT_LOST and result.reset_communication
    assert result.cleared and result.after == PowerState.SWITCH_ON_DISABLED.value
    sent = [m for m in iter(lambda: listener.recv(0.0), None)]
    nmt = [i for i, m in enumerate(sent) if m.arbitration_id == 0x000]
    writes = [
        i
        for i, m in enumerate(sent)
        if m.arbitration_id == 0x605
        and m.data[0] & 0xE0 == 0x20
        and int.from_bytes(m.data[1:3], "little") == od.CONTROLWORD
    ]
    assert [bytes(sent[i].data) for i in nmt] == [bytes([NmtCommand.RESET_COMMUNICATION, 5])]
    assert len(writes) == 2 and nmt[0] < writes[0]  # the reset came first


def test_the_generic_profile_resets_the_fault_without_nmt(heartbeat_fault):
    channel, listener = heartbeat_fault
    with DriveBus("virtual", channel) as bus:

        def faulted() -> bool:
            return decode_statusword(bus.sdo(6).read_u16(od.STATUSWORD, 0)) is PowerState.FAULT

        wait_for(faulted, 10.0, "node 6 to fault on the lost heartbeat")
        while listener.recv(0.0) is not None:
            pass
        result = fault_reset(bus, 6, DriveProfile())
    assert result.error_code == HEARTBEAT_LOST and not result.reset_communication
    assert result.cleared
    assert all(m.arbitration_id != 0x000 for m in iter(lambda: listener.recv(0.0), None))
