"""Many short lockstep runs two at a time, each complete, against the same runs one at a time
made in the same invocation.

The race this soaks is at a run's start (a recorder that missed the first second of a run
started beside another): ``--runs`` runs of ``--duration`` s of `rcm-hil run --bus virtual
--clock lockstep`, first one at a time (the baseline), then two at a time. Every file must be
complete with every cycle's `/controller/state`; the figure is the wall time per run of each
way and their ratio (below 1 where two runs at once use the cores one run leaves idle). The
test suite runs a few such pairs (tests/integration/test_bench_parallel.py); this is the long
version. Run: .venv/bin/python benchmarks/parallel_runs.py [--runs 20] [--duration 1]
"""

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from lockstep_run import lockstep_run

from rcm_hil.recording.reader import read_run
from rcm_hil.telemetry import keys

PERIOD = 0.001  # s: configs/bench.yaml's clock.period


def start(out: Path, duration: float) -> subprocess.Popen:
    return subprocess.Popen(
        lockstep_run(out, duration),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        stdin=subprocess.DEVNULL,
    )


def runs(folder: Path, count: int, at_once: int, duration: float) -> float:
    """Wall time per run, s, of `count` runs `at_once` at a time; each file checked."""
    outs = [folder / f"run{at_once}-{i:03d}.mcap" for i in range(count)]
    begin = time.monotonic()
    for first in range(0, count, at_once):
        for run in [start(out, duration) for out in outs[first : first + at_once]]:
            stdout, stderr = run.communicate(timeout=600)
            if run.returncode != 0:
                sys.exit(f"a run failed (exit {run.returncode}):\n{stdout}{stderr}")
    wall = (time.monotonic() - begin) / count
    cycles = round(duration / PERIOD)
    for out in outs:
        log = read_run(out)
        seqs = [m["seq"] for m in log.channels.get(keys.CONTROLLER_STATE.channel, [])]
        if not log.complete or seqs != list(range(cycles)):
            sys.exit(f"{out}: incomplete ({len(seqs)} of {cycles} controller states)")
    return wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.partition("\n")[0])
    parser.add_argument("--runs", type=int, default=20, help="runs of each way (even)")
    parser.add_argument("--duration", type=float, default=1.0, help="bench time of a run, s")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        one = runs(Path(folder), args.runs, 1, args.duration)
        two = runs(Path(folder), args.runs, 2, args.duration)
    print(f"{args.runs} runs of {args.duration:g} s each way, every file complete")
    print(f"one at a time: {one:.2f} s wall per run (baseline)")
    print(f"two at a time: {two:.2f} s wall per run, ratio {two / one:.2f}")


if __name__ == "__main__":
    main()
