"""A run's bus is an ordinary `rcm_virtual` channel: python-can's logger watches it live, and
a run against a standalone emulator records every frame of it (real processes)."""

import collections
import os
import re
import subprocess
import sys
import time

import pytest

from drivers.transport.local_carrier import MasterLock
from rcm_hil.recording.reader import read_run
from tests.integration.bench_runs import rcm_hil, start_rcm_hil

pytestmark = pytest.mark.timeout(180)
START_LINE = re.compile(
    r"^run \S+: bus rcm_virtual '(?P<channel>[^']+)' \(watch: "
    r"python -m can.logger -i rcm_virtual -c (?P=channel)\)"
)


def test_a_logger_on_a_running_bench_channel_sees_its_syncs(tmp_path):
    run = start_rcm_hil(
        "run",
        "--bus",
        "virtual",
        "--clock",
        "lockstep",
        "--duration",
        "8",
        "--out",
        str(tmp_path / "watched.mcap"),
    )
    logger = None
    try:
        first = run.stdout.readline()
        match = START_LINE.match(first)
        assert match, first
        logger = subprocess.Popen(
            [sys.executable, "-m", "can.logger", "-i", "rcm_virtual", "-c", match["channel"]],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        syncs = 0
        deadline = time.monotonic() + 60  # a hang check
        while syncs < 10 and time.monotonic() < deadline:
            line = logger.stdout.readline()
            if not line:
                break
            syncs += bool(re.search(r"ID:\s+080\s", line))
        assert syncs >= 10, "the logger saw no SYNC on the run's channel"
        logger.terminate()
        logger.wait(10)
        stdout, stderr = run.communicate(timeout=120)
        assert run.returncode == 0, stdout + stderr  # the watcher cost the run nothing
        assert "faults: none" in stdout
    finally:
        for process in (logger, run):
            if process is not None and process.poll() is None:
                process.kill()
                process.wait()


def test_a_run_against_a_standalone_emulator_records_every_frame_on_the_bus(tmp_path):
    channel = f"alone{os.getpid()}"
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
        out = tmp_path / "alone.mcap"
        result = rcm_hil(
            "run",
            "--set",
            "bus.emulate=false",
            "--channel",
            channel,
            "--clock",
            "lockstep",
            "--duration",
            "1",
            "--out",
            str(out),
        )
        assert result.returncode == 0, result.stdout + result.stderr
        sent = int(re.search(r"this node sent (\d+) frames", result.stdout)[1])
        log = read_run(out)
        assert log.complete
        frames = log.channels["/can/frames"]
        by_sender = collections.Counter(f["sender"] for f in frames)
        master = next(f["sender"] for f in frames if f["id"] == 0x080)  # who sends SYNC
        assert by_sender[master] == sent  # every frame the master sent is in the file
        drives = [f for f in frames if f["sender"] != master]
        assert {f["id"] for f in drives} >= {0x185, 0x186, 0x187, 0x285, 0x585}
        assert len(log.channels["/controller/state"]) == 1000
        assert len([f for f in drives if f["id"] == 0x185]) >= 1000  # a TPDO1 per SYNC
    finally:
        emulator.terminate()
        emulator.wait(10)


def test_a_second_master_on_a_channel_is_refused_before_anything_starts(tmp_path):
    channel = f"taken{os.getpid()}"
    lock = MasterLock(channel)  # another run's master holds the channel
    try:
        result = rcm_hil(
            "run",
            "--set",
            "bus.emulate=false",
            "--channel",
            channel,
            "--duration",
            "1",
            "--out",
            str(tmp_path / "second.mcap"),
        )
    finally:
        lock.close()
    assert result.returncode == 1, result.stdout + result.stderr
    assert f"channel '{channel}' already has a master (pid {os.getpid()})" in result.stdout
    assert "Traceback" not in result.stderr
