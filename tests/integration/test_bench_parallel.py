"""Runs two at a time never lose a message at the start and never call a file with a hole
complete (real processes; the race of a recorder that missed the first second). Three pairs
here; benchmarks/parallel_runs.py soaks twenty and more."""

import subprocess
import sys

import pytest

from rcm_hil.recording.reader import read_run

pytestmark = pytest.mark.timeout(600)
RUNS, AT_ONCE, DURATION = 6, 2, 1  # the race is at the start: 1 s runs show it


def test_lockstep_runs_two_at_a_time_are_each_complete(tmp_path):
    outs = [tmp_path / f"run{i:02d}.mcap" for i in range(RUNS)]
    for start in range(0, RUNS, AT_ONCE):
        group = [
            subprocess.Popen(
                [
                    sys.executable,
                    "-m",
                    "rcm_hil.cli.main",
                    "run",
                    "--bus",
                    "virtual",
                    "--clock",
                    "lockstep",
                    "--duration",
                    str(DURATION),
                    "--out",
                    str(out),
                ],
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                text=True,
                stdin=subprocess.DEVNULL,
            )
            for out in outs[start : start + AT_ONCE]
        ]
        for run in group:
            stdout, stderr = run.communicate(timeout=120)
            assert run.returncode == 0, stdout + stderr
    cycles = round(DURATION / 0.001)
    for out in outs:
        log = read_run(out)
        assert log.complete, out
        states = log.channels["/controller/state"]
        assert [m["seq"] for m in states] == list(range(cycles))
        ended = log.metadata["run.end.controller"]
        for topic in ("/controller/state", "/events"):
            assert int(ended[topic]) == len(log.channels[topic]), (out, topic)
        syncs = sum(1 for f in log.channels["/can/frames"] if f["id"] == 0x080)
        assert syncs >= cycles  # every cycle's SYNC (and the enable cycles')
        assert len(log.channels["/plant/truth"]) >= cycles
