"""Acceptance: `rcm-hil drives` as a user runs it, against a standalone `rcm-hil emulate` on the
bench's virtual bus (both real subprocesses; the test joins the channel to watch and, for the
fault reset, to be the master that goes quiet).
"""

import json
import os
import subprocess
import sys
import time
from collections.abc import Iterator

import pytest

from drivers.cia402 import objects as od
from drivers.cia402.states import PowerState, decode_statusword
from drivers.codec import sdo
from drivers.codec.frame import Frame
from drivers.master.drive import DriveConfig
from drivers.master.network import DriveNetwork
from drivers.transport.can_port import CanPort, open_port
from drivers.transport.local_carrier import MasterLock
from rcm_hil.drives.session import DriveBus
from tests.integration.bench_runs import rcm_hil, wait_for

NODES = (5, 6, 7)
BEAT_MS = 50  # the emulated drives' heartbeat here: the NMT state is heard, not guessed
READY_TIMEOUT_S = 30.0
FAULT_RESET = 0x80


@pytest.fixture
def channel() -> Iterator[str]:
    name = f"drives{os.getpid()}-{time.monotonic_ns() % 10**6}"
    beats = [
        a
        for n in range(3)
        for a in ("--set", f"emulator.drives.{n}.producer_heartbeat_ms={BEAT_MS}")
    ]
    emulator = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "rcm_hil.cli.main",
            "emulate",
            "--bus",
            "virtual",
            "--channel",
            name,
            "--clock",
            "realtime",
            *beats,
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        stdin=subprocess.DEVNULL,
    )
    try:
        assert "emulator: nodes [5, 6, 7]" in emulator.stdout.readline()
        yield name
    finally:
        emulator.terminate()
        try:
            emulator.wait(10)
        except subprocess.TimeoutExpired:
            emulator.kill()
            emulator.wait()


def drives(*args: str) -> subprocess.CompletedProcess:
    return rcm_hil("drives", *args, timeout=60)


def test_scan_lists_nodes_5_6_7_with_state_and_identity(channel):
    result = drives("scan", "--channel", channel)
    assert result.returncode == 0, result.stdout + result.stderr
    for node in NODES:
        assert (
            f"node {node}: device type 0x00020192, NMT pre-operational, switch on "
            f"disabled; vendor 0x00000000 (0), product 0x52434D07 (1380142343), revision "
            f"0x00010000 (65536), serial 0x{node:08X} ({node})"
        ) in result.stdout
    assert "3 node(s) answered on rcm_virtual" in result.stdout
    found = json.loads(drives("scan", "--channel", channel, "--json").stdout)
    assert [(f["node"], f["device_type"], f["nmt"], f["state"], f["serial"]) for f in found] == [
        (n, od.DEVICE_TYPE_SERVO, "pre-operational", "switch on disabled", n) for n in NODES
    ]


def test_status_gives_state_identity_and_error_objects_of_each_node(channel):
    result = drives("status", "--channel", channel, "--json")
    assert result.returncode == 0, result.stdout + result.stderr
    states = json.loads(result.stdout)
    assert [s["node"] for s in states] == list(NODES)
    for s in states:
        assert s["nmt"] == "pre-operational"
        assert s["state"] == PowerState.SWITCH_ON_DISABLED.value
        assert s["error_register"] == 0 and s["errors"] == [] and s["error_code"] == 0
        assert s["identity"]["serial"] == s["node"]  # configs/drives/emulated.yaml
        assert s["identity"]["name"] == f"RCM-HIL emulated CiA 402 drive, joint {s['node']}"
    plain = drives("status", "6", "--channel", channel).stdout
    assert "node 6: RCM-HIL emulated CiA 402 drive, joint 6" in plain
    assert "CiA 402 state:  switch on disabled (statusword 0x4240" in plain
    assert "serial 0x00000006 (6)" in plain


def test_sdo_read_gives_the_profiles_type_and_names_an_abort_codes_meaning(channel):
    result = drives("sdo-read", "5", "0x6041", "--channel", channel)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "node 5 0x6041:00 u16 = 0x4240 (16960)"
    missing = drives("sdo-read", "5", "0x2000:01", "--channel", channel)
    assert missing.returncode == 1
    assert (
        "SDO abort 0x06020000 (object does not exist in the object dictionary)" in missing.stderr
    ), missing.stderr


def test_sdo_write_then_read_back_with_the_profiles_type(channel):
    written = drives("sdo-write", "7", "0x6072", "250", "--channel", channel, "--json")
    assert written.returncode == 0, written.stderr
    assert json.loads(written.stdout) == {
        "node": 7,
        "object": "0x6072:00",
        "type": "u16",
        "value": 250,
    }
    read = json.loads(drives("sdo-read", "7", "0x6072", "--channel", channel, "--json").stdout)
    assert read["value"] == 250 and read["type"] == "u16"


def controlword_writes(port: CanPort, node: int) -> tuple[int | None, list[int]]:
    """(the controlword a read of 0x6040 answered, the values written to 0x6040) as seen."""
    read_back, written = None, []
    while (item := port.recv(0.0)) is not None:
        if not isinstance(item, Frame):
            continue
        if item.can_id == sdo.SDO_REQUEST_BASE + node:
            request = sdo.decode_request(item)
            if isinstance(request, sdo.InitiateDownload) and request.index == od.CONTROLWORD:
                written.append(int.from_bytes(request.data, "little"))
        elif item.can_id == sdo.SDO_RESPONSE_BASE + node:
            response = sdo.decode_response(item)
            if isinstance(response, sdo.UploadExpedited) and response.index == od.CONTROLWORD:
                read_back = int.from_bytes(response.data, "little")
    return read_back, written


def test_fault_reset_clears_an_rpdo_timeout_with_an_edge_on_bit_7_alone(channel):
    # A master boots and enables the drives, then goes quiet: each drive's RPDO deadline
    # (100 ms) passes while enabled, and it faults (EMCY 0x8250).
    network = DriveNetwork(
        open_port("rcm_virtual", channel), [DriveConfig(node=n) for n in NODES], 0.001
    )
    network.boot()
    for _ in range(20):
        network.cycle((0, 0, 0))
    network.close()
    with DriveBus("rcm_virtual", channel) as bus:

        def faulted() -> bool:
            word = bus.sdo(5).read_u16(od.STATUSWORD, 0)
            return decode_statusword(word) is PowerState.FAULT

        wait_for(faulted, 10.0, "node 5 to fault on its RPDO timeout")
        watch = open_port("rcm_virtual", channel)
        try:
            result = drives("fault-reset", "5", "--channel", channel, "--json")
            assert result.returncode == 0, result.stdout + result.stderr
            read_back, written = controlword_writes(watch, 5)
        finally:
            watch.close()
        [report] = json.loads(result.stdout)
        assert report["before"] == "fault" and report["after"] == "switch on disabled"
        assert report["error_code"] == 0x8250 and report["cleared"]
        assert not report["reset_communication"]  # the emulated profile has no such quirk
        # The controlword the drive had, then bit 7 up (the rising edge), then down again:
        # nothing else changed.
        assert read_back is not None
        assert written == report["controlwords"]
        assert written == [read_back | FAULT_RESET, read_back & ~FAULT_RESET]
        assert not read_back & FAULT_RESET
        assert (
            decode_statusword(bus.sdo(5).read_u16(od.STATUSWORD, 0))
            is PowerState.SWITCH_ON_DISABLED
        )
        # 0x1003 kept the errors (newest first), with 0x1001 clear after the reset.
        status = json.loads(drives("status", "5", "--channel", channel, "--json").stdout)[0]
        assert status["errors"][0] & 0xFFFF in (0x8250, 0x8130)
        assert 0x8250 in [e & 0xFFFF for e in status["errors"]]
        assert status["error_register"] == 0
    # A drive no longer in fault gets nothing.
    [again] = json.loads(drives("fault-reset", "5", "--channel", channel, "--json").stdout)
    assert again["before"] == "switch on disabled" and again["controlwords"] == []


def test_nmt_reset_communication_waits_for_the_boot_up(channel):
    result = drives("nmt", "reset-communication", "6", "--channel", channel)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "node 6: NMT reset-communication sent; boot-up seen"


def test_a_writing_command_is_refused_on_a_channel_a_run_commands(channel):
    lock = MasterLock(channel)  # as a run's master holds it
    try:
        result = drives("nmt", "start", "5", "--channel", channel)
        reading = drives("sdo-read", "5", "0x6041", "--channel", channel)
    finally:
        lock.close()
    assert result.returncode == 2 and "already has a master" in result.stderr, result.stderr
    assert reading.returncode == 0  # reading disturbs no run
