"""The bench on a Linux vcan (docs/architecture.md §4): controller and emulator over real SocketCAN.

Needs the vcan kernel module and a `vcan0` that is up (`ip link add dev vcan0 type vcan && ip
link set up vcan0`); elsewhere it skips and says why.
"""

import socket

import pytest

from rcm_hil.recording.reader import read_run
from tests.integration.bench_runs import rcm_hil

CHANNEL = "vcan0"


def _vcan_missing() -> str | None:
    if not hasattr(socket, "AF_CAN"):
        return "this Python has no AF_CAN socket support"
    try:
        with socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW) as sock:
            sock.bind((CHANNEL,))
    except OSError as exc:
        return f"no SocketCAN interface {CHANNEL} on this machine ({exc.strerror or exc})"
    return None


@pytest.mark.skipif(_vcan_missing() is not None, reason=str(_vcan_missing()))
def test_lockstep_run_on_vcan(tmp_path):
    out = tmp_path / "vcan.mcap"
    # vcan counts as hardware: allowed, and the emulated drives taken as commissioned (the
    # commissioning torque limit is for a first run on real ones).
    commissioned = [f"joints.{j}.commissioned=true" for j in range(3)]
    result = rcm_hil(
        "run",
        "--bus",
        "socketcan",
        "--channel",
        CHANNEL,
        "--emulate",
        "--allow-hardware",
        *(a for c in commissioned for a in ("--set", c)),
        "--clock",
        "lockstep",
        "--duration",
        "1",
        "--out",
        str(out),
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert abs(len(read_run(out).channels["/controller/state"]) - 1000) <= 1
