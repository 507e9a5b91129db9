"""Faults injected from the command line into lockstep runs (issue 9): the same seed fires the
same faults and gives the same controller values, another seed other frames; a bus-off mid-run
stops all three drives. Reactions are read from the run's raw `/can/frames`."""

import re

import pytest

from drivers.cia402.states import PowerState, decode_statusword
from rcm_hil.recording.reader import read_run
from tests.integration.bench_runs import TIMING_FIELDS, rcm_hil

pytestmark = pytest.mark.timeout(180)

DROPS = "drop:probability=0.02"
RPDO1, TPDO2 = 0x200, 0x280
NODES = (5, 6, 7)


def injected(stdout: str) -> dict[str, int]:
    """'faults injected <direction>: drop 41' lines of the summary → {direction: drops}."""
    return {m[1]: int(m[2]) for m in re.finditer(r"faults injected (.+?): drop (\d+)", stdout)}


def lockstep_with_drops(out, seed: int):
    result = rcm_hil("run", "--bus", "virtual", "--clock", "lockstep", "--duration", "2",
                     "--inject", f"{DROPS};seed={seed}", "--out", str(out))
    assert result.returncode == 0, result.stdout + result.stderr
    log = read_run(out)
    assert log.complete
    values = [{k: v for k, v in m.items() if k not in TIMING_FIELDS}
              for m in log.channels["/controller/state"]]
    frames = sorted((f["t"], f["id"], f["data"]) for f in log.channels["/can/frames"])
    return injected(result.stdout), values, frames


def test_the_same_seed_fires_the_same_faults_and_another_seed_other_frames(tmp_path):
    first = lockstep_with_drops(tmp_path / "one.mcap", seed=7)
    second = lockstep_with_drops(tmp_path / "two.mcap", seed=7)
    other = lockstep_with_drops(tmp_path / "other.mcap", seed=8)
    counts, values, frames = first
    assert set(counts) == {"controller → drives", "drives → controller"}
    assert sum(counts.values()) >= 50, counts
    assert len(values) == 2000
    assert second == first  # the same drops, the same frames on the wire, the same values
    assert other[2] != frames and other[1] != values


def test_bus_off_mid_run_is_a_protective_stop_that_reaches_every_drive(tmp_path):
    out = tmp_path / "bus-off.mcap"
    result = rcm_hil("run", "--bus", "virtual", "--clock", "lockstep", "--duration", "2",
                     "--inject", "bus_off:after=1500,count=1,from=controller", "--out", str(out))
    assert result.returncode == 1, result.stdout + result.stderr
    first_line = result.stdout.splitlines()[1]  # after the start line
    assert "PROTECTIVE STOP at" in first_line and "went bus-off" in first_line, first_line
    assert "Traceback" not in result.stderr
    frames = read_run(out).channels["/can/frames"]
    for node in NODES:
        words = [int.from_bytes(bytes.fromhex(f["data"])[:2], "little")
                 for f in frames if f["id"] == TPDO2 + node]
        states = [decode_statusword(w) for w in words]
        enabled_at = max(i for i, s in enumerate(states) if s is PowerState.OPERATION_ENABLED)
        after = states[enabled_at + 1:]
        # The stop came through after the bus-off: quick stop, then disabled, nothing more.
        assert PowerState.QUICK_STOP_ACTIVE in after, (node, after)
        assert after[-1] is PowerState.SWITCH_ON_DISABLED, (node, after)
        controlwords = [int.from_bytes(bytes.fromhex(f["data"])[:2], "little")
                        for f in frames if f["id"] == RPDO1 + node]
        last_enable = max(i for i, cw in enumerate(controlwords) if cw & 0x0F == 0x0F)
        assert all(cw & 0x0F != 0x0F for cw in controlwords[last_enable + 1:])
        assert controlwords[last_enable + 1] & 0x04 == 0  # the next is a quick stop (bit 2 low)
