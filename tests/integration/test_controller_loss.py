"""docs/faults.md, first rows: the controller process killed while the drives are enabled. Each
drive's RPDO timeout (100 ms, EMCY 0x8250, fault) fires first, then its heartbeat consumer
(0x1016, 300 ms) times out with EMCY 0x8130; the drive has left operation enabled and stays
out, and the joints come to rest. Real processes: emulator, `rcm-hil run`, and a listener on
the bus."""

import math
import os
import signal
import subprocess
import sys
import time

import pytest

from drivers.cia402.states import PowerState, decode_statusword
from drivers.codec.emcy import decode_emcy
from drivers.codec.frame import Frame
from drivers.transport.can_port import open_port
from rcm_hil.recording.reader import read_run
from tests.integration.bench_runs import start_rcm_hil, wait_for

pytestmark = pytest.mark.timeout(120)
NODES = (5, 6, 7)
# 0.2 rad of joint 6 in encoder counts (4096 × 370 / 2π per rad): its gravity torque there,
# 7.1 N·m, is well above its coulomb friction, 6 N·m (configs/plant/rcm_paper.yaml).
JOINT_6_SINKS = round(0.2 * 4096 * 370 / (2 * math.pi))


def _recorded_emcy(path) -> dict[int, list[int]] | None:
    """EMCY codes per node in the recording, once the recorder has ended it (None before)."""
    log = read_run(path) if path.exists() else None
    if log is None or "recorder.loss" not in log.metadata:
        return None
    codes: dict[int, list[int]] = {n: [] for n in NODES}
    for frame in log.channels.get("/can/frames", []):
        if 0x085 <= frame["id"] <= 0x087 and frame["dlc"] == 8:
            codes[frame["id"] - 0x080].append(int(frame["data"][:4][2:] + frame["data"][:2], 16))
    return codes


def test_killed_controller_makes_every_drive_react_to_heartbeat_loss(tmp_path):
    channel = f"loss{os.getpid()}"
    emulator = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "plant_emulator.runner",
            "--channel",
            channel,
            "--clock",
            "realtime",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    controller = None
    listener = None
    try:
        assert "emulator ready" in emulator.stdout.readline()
        listener = open_port("rcm_virtual", channel)
        controller = start_rcm_hil(
            "run",
            "--channel",
            channel,
            "--set",
            "bus.emulate=false",
            "--duration",
            "60",
            "--out",
            str(tmp_path / "c.mcap"),
        )
        # Every drive reports operation enabled, then the master's heartbeat comes once more:
        # the drives' consumers watch it only after a heartbeat that followed their 0x1016
        # set-up (CiA 301), and the RPDO timeout only in operation enabled.
        # And the loop has carried joint 6 past JOINT_6_SINKS, where gravity beats its
        # coulomb friction: killed nearer 0, the joint may stay where it stops.
        enabled: set[int] = set()
        heartbeat_after = False
        joint_6 = 0
        deadline = time.monotonic() + 30
        while not (heartbeat_after and joint_6 > JOINT_6_SINKS) and time.monotonic() < deadline:
            item = listener.recv(0.1)
            if not isinstance(item, Frame):
                continue
            if 0x285 <= item.can_id <= 0x287:
                state = decode_statusword(int.from_bytes(item.data[:2], "little"))
                if state is PowerState.OPERATION_ENABLED:
                    enabled.add(item.can_id - 0x280)
            elif item.can_id == 0x701 and enabled == set(NODES):
                heartbeat_after = True
            elif item.can_id == 0x186 and heartbeat_after:
                joint_6 = int.from_bytes(item.data[:4], "little", signed=True)
        assert heartbeat_after and joint_6 > JOINT_6_SINKS, (enabled, joint_6, controller.poll())
        controller.send_signal(signal.SIGKILL)
        controller.wait(10)
        emcy: dict[int, list[int]] = {n: [] for n in NODES}
        states: dict[int, PowerState | None] = {}
        faulted = (PowerState.FAULT_REACTION_ACTIVE, PowerState.FAULT)

        def reacted() -> bool:
            return all(0x8130 in emcy[n] and states.get(n) in faulted for n in NODES)

        deadline = time.monotonic() + 10.0  # a hang check: the timeouts are 100 and 300 ms
        while not reacted() and time.monotonic() < deadline:
            item = listener.recv(0.1)
            if not isinstance(item, Frame):
                continue
            if 0x085 <= item.can_id <= 0x087 and len(item.data) == 8:
                node, message = decode_emcy(item)
                emcy[node].append(message.code)
            elif 0x285 <= item.can_id <= 0x287:
                states[item.can_id - 0x280] = decode_statusword(
                    int.from_bytes(item.data[:2], "little")
                )
        assert emcy == {n: [0x8250, 0x8130] for n in NODES}
        assert all(states.get(n) in faulted for n in NODES), states
        # The drives stop following the last torque: after a second of coasting they answer a
        # tool's SYNCs with no torque (TPDO2), every joint at rest: joints 6 and 7 carry
        # gravity, and their brakes, closed since the drives left operation enabled, hold them
        # (docs/faults.md's brake row).
        time.sleep(1.0)
        samples: dict[int, list[tuple[int, int]]] = {n: [] for n in NODES}
        torques: dict[int, int] = {}
        for _ in range(20):
            listener.send(Frame(0x080, b""))
            end = time.monotonic() + 0.01
            while (left := end - time.monotonic()) > 0:
                item = listener.recv(left)
                if isinstance(item, Frame) and 0x185 <= item.can_id <= 0x187:
                    samples[item.can_id - 0x180].append(
                        (
                            int.from_bytes(item.data[:4], "little", signed=True),
                            int.from_bytes(item.data[4:], "little", signed=True),
                        )
                    )
                elif isinstance(item, Frame) and 0x285 <= item.can_id <= 0x287:
                    torques[item.can_id - 0x280] = int.from_bytes(
                        item.data[2:4], "little", signed=True
                    )
        assert torques == dict.fromkeys(NODES, 0)
        # The run's recorder, orphaned, goes on tapping the bus for a second before it ends its
        # file: the drives' reaction is in the run's MCAP too. On a busy machine the recorder
        # (which runs niced) may stall past the bus's send timeout and lose the later frames,
        # counted by the bus: the file then holds the reaction's beginning.
        recorded = wait_for(
            lambda: _recorded_emcy(tmp_path / "c.mcap"), 30.0, "the recorder to end its file"
        )
        for node in NODES:
            assert recorded[node] in ([0x8250], [0x8250, 0x8130]), (node, recorded)
        for node in NODES:
            last = samples[node][-5:]
            assert len(last) == 5, (node, samples[node])
            assert {p for p, _ in last} == {last[0][0]} and {v for _, v in last} == {0}, last
    finally:
        if controller is not None:
            controller.kill()
            controller.wait()
        if listener is not None:
            listener.close()
        emulator.terminate()
        try:
            assert emulator.wait(10) == 0  # SIGTERM ends it (see drivers/transport/inbox.py)
        finally:
            emulator.kill()
            emulator.wait()
