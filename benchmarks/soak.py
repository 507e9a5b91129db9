"""A soak under faults, each figure against a clean run of the same configuration made
in the same invocation.

Runs, all `rcm-hil run --bus virtual --clock lockstep` with the shipped configuration (FSMCC,
sinusoid, recording on), ``--minutes`` of bench time each:

1. clean: no fault;
2. soak: 2 % of every frame dropped and 1 % delayed by 2 ms, both directions, seeded: no
   protective stop, RMS tracking error of joints 5 and 6 within 2 × the clean run's; the drops
   each side reports (summary) against those `/events` records one by one, and, per COB-ID of
   the frames sent once a cycle, against the frames missing in `/can/frames` counted
   independently: one per cycle for SYNC and RPDO1, one per cycle with a SYNC on the wire for
   TPDO1 (a delayed frame still arrives: not missing). Event-driven frames (TPDO2, heartbeats, SDO)
   have no schedule to count against: their drops are listed from `/events` alone;
3. the soak with node 6 silenced at half time: a protective stop naming node 6 within the
   heartbeat budget (0.3 s of bench time).

Each run's recorder must have lost nothing. Run: .venv/bin/python benchmarks/soak.py
[--minutes 10]
"""

import argparse
import collections
import re
import subprocess
import tempfile
import time
from pathlib import Path

from lockstep_run import lockstep_run

from drivers.codec.pdo import rpdo_cob_id, tpdo_cob_id
from drivers.codec.sync import SYNC_COB_ID
from rcm_hil.recording.reader import read_run
from rcm_hil.telemetry import keys

FAULTS = "drop:probability=0.02;delay:delay=0.002,probability=0.01;seed=11"
PERIOD = 0.001  # s: configs/bench.yaml's clock.period
HEARTBEAT_BUDGET = 0.3  # s of bench time: the master's consumer time for a drive
NODES = (5, 6, 7)
MASTER_IDS = [SYNC_COB_ID, *(rpdo_cob_id(1, n) for n in NODES)]  # SYNC, RPDO1 per drive
DRIVE_IDS = [tpdo_cob_id(1, n) for n in NODES]  # TPDO1 per drive


def run(out: Path, minutes: float, *inject: str) -> tuple[str, float, int]:
    args = [arg for spec in inject for arg in ("--inject", spec)]
    start = time.monotonic()
    result = subprocess.run(
        lockstep_run(out, minutes * 60, *args),
        capture_output=True,
        text=True,
        timeout=minutes * 60 * 10 + 120,
    )
    return result.stdout, time.monotonic() - start, result.returncode


def rms(stdout: str) -> dict[int, float]:
    return {int(m[1]): float(m[2]) for m in re.finditer(r"joint (\d)\s+([0-9.e+-]+) ", stdout)}


def injected(stdout: str) -> dict[str, int]:
    return {m[1]: int(m[2]) for m in re.finditer(r"faults injected (.+?): drop (\d+)", stdout)}


def verdict(stdout: str) -> str:
    return stdout.strip().splitlines()[-1]


def recorded_drops(path: Path) -> collections.Counter:
    """(direction, COB-ID) → drops in the run's `/events`."""
    drops: collections.Counter = collections.Counter()
    for event in read_run(path).channels.get(keys.EVENTS.channel, []):
        what = re.fullmatch(
            r"drop of frame 0x(\w+), (.+) at bench time [0-9.]+ s", event["message"]
        )
        if event["name"] == "fault injected" and what:
            drops[what[2], int(what[1], 16)] += 1
    return drops


def missing_per_id(path: Path, period: float) -> dict[int, int]:
    """Frames of each once-per-cycle COB-ID that are not in the recording: SYNC and RPDO1 once
    per cycle of the run (cycles counted from the frames' bench times), TPDO1 once per cycle
    with a SYNC on the wire."""
    frames = [f for f in read_run(path).channels[keys.CAN.channel] if not f["error"]]
    seen = collections.Counter(f["id"] for f in frames)
    cycles = round(max(f["t"] for f in frames) / period) + 1
    # A drive answers each cycle in which a SYNC reached it; a SYNC delayed into a later
    # cycle shares that cycle's answer (and its own cycle has none).
    synced = len({round(f["t"] / period) for f in frames if f["id"] == SYNC_COB_ID})
    expected = {can_id: cycles for can_id in MASTER_IDS} | dict.fromkeys(DRIVE_IDS, synced)
    return {can_id: expected[can_id] - seen[can_id] for can_id in MASTER_IDS + DRIVE_IDS}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.partition("\n")[0])
    parser.add_argument("--minutes", type=float, default=10.0, help="bench time per run")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="rcm-soak-") as folder:
        base = Path(folder)
        clean, clean_wall, clean_rc = run(base / "clean.mcap", args.minutes)
        soak, soak_wall, soak_rc = run(base / "soak.mcap", args.minutes, FAULTS)
        half = args.minutes * 30
        silent, _, silent_rc = run(
            base / "silent.mcap", args.minutes, FAULTS, f"silent:node=6,at={half}"
        )
        print(f"clean: {verdict(clean)} (exit {clean_rc}, {clean_wall:.0f} s wall)")
        print(f"soak:  {verdict(soak)} (exit {soak_rc}, {soak_wall:.0f} s wall)")
        for joint in (5, 6):
            ratio = rms(soak)[joint] / rms(clean)[joint]
            print(
                f"  RMS joint {joint}: soak {rms(soak)[joint]:.3e}, clean "
                f"{rms(clean)[joint]:.3e}, ratio {ratio:.2f} (target <= 2): "
                f"{'PASS' if ratio <= 2 else 'MISS'}"
            )
        counts = injected(soak)
        drops = recorded_drops(base / "soak.mcap")
        missing = missing_per_id(base / "soak.mcap", PERIOD)
        for direction, ids in (
            ("controller → drives", MASTER_IDS),
            ("drives → controller", DRIVE_IDS),
        ):
            recorded = sum(n for (side, _), n in drops.items() if side == direction)
            print(
                f"  {direction}: summary {counts.get(direction)}, /events {recorded}: "
                f"{'EQUAL' if counts.get(direction) == recorded else 'DIFFER'}"
            )
            for can_id in ids:
                got = drops[direction, can_id]
                print(
                    f"    0x{can_id:03X}: missing in /can/frames {missing[can_id]}, dropped "
                    f"{got}: {'EQUAL' if missing[can_id] == got else 'DIFFER'}"
                )
            others = sorted(
                (i, n) for (side, i), n in drops.items() if side == direction and i not in ids
            )
            print("    event-driven: " + ", ".join(f"0x{i:03X} {n}" for i, n in others))
        print(f"silent node 6 at {half:g} s: {verdict(silent)} (exit {silent_rc})")
        match = re.search(r"PROTECTIVE STOP at ([0-9.]+) s", silent)
        if match:
            after = float(match[1]) - half
            print(
                f"  stop {after * 1000:.0f} ms of bench time after the silence (budget "
                f"{HEARTBEAT_BUDGET * 1000:.0f} ms): "
                f"{'PASS' if after <= HEARTBEAT_BUDGET and 'node 6' in silent else 'MISS'}"
            )


if __name__ == "__main__":
    main()
