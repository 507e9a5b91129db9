"""Faults injected from the command line into lockstep runs: the same seed fires the
same faults and gives the same controller values, another seed other frames (read from the
run's raw `/can/frames`). The reactions to each fault: test_fault_campaign.py."""

import re

import pytest

from rcm_hil.recording.reader import read_run
from tests.integration.bench_runs import TIMING_FIELDS, rcm_hil

pytestmark = pytest.mark.timeout(180)

FAULTS = "drop:probability=0.02;delay:delay=0.002,probability=0.01"  # the soak's


def injected(stdout: str) -> dict[str, int]:
    """'faults injected <direction>: drop 41' lines of the summary → {direction: drops}."""
    return {m[1]: int(m[2]) for m in re.finditer(r"faults injected (.+?): drop (\d+)", stdout)}


def lockstep_with_faults(out, seed: int):
    result = rcm_hil(
        "run",
        "--bus",
        "virtual",
        "--clock",
        "lockstep",
        "--duration",
        "1",
        "--inject",
        f"{FAULTS};seed={seed}",
        "--out",
        str(out),
    )
    assert result.returncode == 0, result.stdout + result.stderr
    log = read_run(out)
    assert log.complete
    values = [
        {k: v for k, v in m.items() if k not in TIMING_FIELDS}
        for m in log.channels["/controller/state"]
    ]
    frames = sorted((f["t"], f["id"], f["data"]) for f in log.channels["/can/frames"])
    fired = sorted(e["message"] for e in log.channels["/events"] if e["name"] == "fault injected")
    return injected(result.stdout), values, frames, fired


def test_the_same_seed_fires_the_same_faults_and_another_seed_other_frames(tmp_path):
    first = lockstep_with_faults(tmp_path / "one.mcap", seed=7)
    second = lockstep_with_faults(tmp_path / "two.mcap", seed=7)
    other = lockstep_with_faults(tmp_path / "other.mcap", seed=8)
    counts, values, frames, fired = first
    assert set(counts) == {"controller → drives", "drives → controller"}
    assert sum(counts.values()) >= 50, counts
    assert any(m.startswith("delay of") for m in fired)
    assert len(values) == 1000
    # the same drops and delays at the same frames and bench times, the same frames on the
    # wire, the same values
    assert second == first
    assert other[2] != frames and other[1] != values
