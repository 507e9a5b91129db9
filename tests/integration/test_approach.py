"""Two runs in a row against one standalone emulator (real processes): the second starts where
the first left the joints, farther from its trajectory's first point than the following-error
limits, approaches it on the approach's path within its speed and acceleration, and tracks
with no following-error stop; the approach's cycles are flagged and counted in no tracking
figure."""

import os
import re
import subprocess
import sys

import numpy as np
import pytest

from rcm_hil.analysis.run_analysis import analyze_run
from rcm_hil.config.bench import load_bench_config
from rcm_hil.hardware.transmission import counts_to_position
from rcm_hil.recording.loader import load_run
from tests.integration.bench_runs import rcm_hil

pytestmark = pytest.mark.timeout(180)
PERIOD = 0.001  # s
# The first run holds joints 5 and 6 at −0.25 rad: 0.25 rad from the default sinusoid's first
# point (0, 0, 0.1), beyond the safety's 0.2 rad following-error limit.
ELSEWHERE = (
    "--set",
    "trajectory.params.amplitude=[0,0,0]",
    "--set",
    "trajectory.params.offset=[-0.25,-0.25,0.1]",
)


def _run(channel: str, out, *args: str) -> subprocess.CompletedProcess:
    result = rcm_hil(
        "run",
        "--set",
        "bus.emulate=false",
        "--channel",
        channel,
        "--clock",
        "lockstep",
        *args,
        "--out",
        str(out),
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert "completed" in result.stdout and "faults: none" in result.stdout
    return result


def test_a_second_run_approaches_the_first_point_from_where_the_first_left_it(tmp_path):
    limits = load_bench_config().approach
    channel = f"approach{os.getpid()}"
    emulator = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "rcm_hil.cli.main",
            "emulate",
            "--bus",
            "virtual",
            "--channel",
            channel,
            "--clock",
            "lockstep",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        assert "emulator: nodes [5, 6, 7]" in emulator.stdout.readline()
        _run(channel, tmp_path / "first.mcap", "--duration", "0.2", *ELSEWHERE)
        second = _run(channel, tmp_path / "second.mcap", "--duration", "0.5")
    finally:
        emulator.terminate()
        emulator.wait(10)
    run = load_run(tmp_path / "second.mcap")
    state = run["/controller/state"]
    approach = state["approach"]
    n = int(approach.sum())
    assert n > 0 and approach[:n].all() and not approach[n:].any()  # the approach comes first
    assert len(approach) - n == 500  # the duration is the tracking's alone
    q, q_ref, dq, dq_ref = state["q"], state["q_ref"], state["dq"], state["dq_ref"]
    first_point = np.array([0.0, 0.0, 0.1])
    assert np.abs(q[0] - first_point).max() >= 0.05  # it started elsewhere
    assert np.abs(q[0, :2] - first_point[:2]).min() > 0.2  # beyond the following-error limit
    # the path: from where the joints were to the first point, at the trajectory's speed
    assert q_ref[0] == pytest.approx(q[0], abs=2e-3)
    assert q_ref[n] == pytest.approx(first_point, abs=1e-12)
    assert dq_ref[n - 1] == pytest.approx(dq_ref[n], abs=0.01)  # no velocity step (ramp-in)
    # within the approach's speed and acceleration: the path's, and the joints' measured
    # speed and acceleration (the velocity's change over 10 ms: one cycle's is encoder noise)
    window = 10
    for j in range(3):
        assert np.abs(dq_ref[:n, j]).max() <= limits.max_speed[j]
        assert np.abs(np.diff(dq_ref[: n + 1, j])).max() / PERIOD <= limits.max_acceleration[j]
        assert np.abs(dq[:n, j]).max() <= limits.max_speed[j]
        measured = np.abs(dq[window:n, j] - dq[: n - window, j]) / (window * PERIOD)
        assert measured.max() <= limits.max_acceleration[j], (j, measured.max())
    assert n * PERIOD < 1.0  # s: a short approach
    # the drives' position demand (RPDO2, 0x305 + …) follows the approach's path, so their
    # following-error check watches the path, not the trajectory
    config = load_bench_config()
    cycle_of = {round(t / PERIOD): k for k, t in enumerate(state["t"])}
    demands = 0
    frames = run["/can/frames"]
    for t, can_id, data in zip(frames["t"], frames["id"], frames["data"], strict=True):
        j = int(can_id) - 0x305
        k = cycle_of.get(round(t / PERIOD))
        if 0 <= j < 3 and k is not None and k < n:
            counts = int.from_bytes(bytes.fromhex(data)[:4], "little", signed=True)
            demanded = counts_to_position(counts, config.joints[j].transmission)
            assert demanded == pytest.approx(q_ref[k, j], abs=1e-3)
            demands += 1
    assert demands >= n // 10 - 3  # one drive's demand every 10 cycles, each of them checked
    duration = float(
        re.search(r"approach to the first point: \d+ cycles = ([\d.]+) s", second.stdout)[1]
    )
    assert duration == pytest.approx(n * PERIOD)
    # tracking figures leave the approach out: its error is the tracking's alone
    tracking = analyze_run(run)
    rms = np.sqrt(np.mean((q[n:, 0] - q_ref[n:, 0]) ** 2))
    assert tracking.value("rms_error.j5") == pytest.approx(rms, rel=1e-9)
