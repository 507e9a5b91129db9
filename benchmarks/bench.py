"""The full bench, measured in one run (issue 4):

1. lockstep speed factor: bench seconds per wall second of `rcm-hil run --clock lockstep`
   (target ≥ 3);
2. realtime 1 kHz period error p50/p99/max of the bench beside a bare Python
   sleep-until-deadline loop measured in the same run (target: bench p99 ≤ 1.5 × bare p99);
3. the recorder's lost-message count (target 0).

The runs are real: emulator and recorder processes, Zenoh, MCAP files (in a temporary folder).
Run: .venv/bin/python benchmarks/bench.py [--duration S]
"""

import argparse
import tempfile
import time
from pathlib import Path

from rcm_hil.config.bench import load_bench_config
from rcm_hil.loop.pacer import RealtimePacer
from rcm_hil.loop.stats import Distribution
from rcm_hil.recording.reader import read_run
from rcm_hil.supervisor.run import RunReport, run_bench


def bare_loop_period_errors(period: float, cycles: int) -> Distribution:
    """|period − nominal| of a loop that does nothing but sleep until its next deadline, the
    same way the bench's pacer does."""
    pacer = RealtimePacer(period)
    pacer.start()
    errors = []
    previous = time.monotonic()
    for _ in range(cycles):
        pacer.wait_next()
        now = time.monotonic()
        errors.append(abs(now - previous - period))
        previous = now
    return Distribution.of(errors)


def lost_messages(path: Path) -> int:
    loss = read_run(path).metadata.get("recorder.loss", {})
    return int(loss.get("lost", "0"))


def bench_run(mode: str, duration: float, out: Path) -> RunReport:
    config = load_bench_config(overrides=(f"clock.mode={mode}", f"duration={duration}"))
    report = run_bench(config, out)
    if report.failure is not None:
        raise SystemExit(f"{mode} run failed: {report.failure}")
    return report


def ms(d: Distribution) -> str:
    return f"p50 {d.p50 * 1e3:.3f}  p99 {d.p99 * 1e3:.3f}  max {d.max * 1e3:.3f} ms"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="bench seconds per run")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        lockstep = bench_run("lockstep", args.duration, Path(folder) / "lockstep.mcap")
        speed = lockstep.outcome.bench_time / lockstep.outcome.wall_time
        print(f"lockstep: {lockstep.outcome.bench_time:.1f} s bench in "
              f"{lockstep.outcome.wall_time:.2f} s wall of the control loop = speed factor "
              f"{speed:.2f} (target >= 3); whole run with start-up {lockstep.wall_time:.2f} s")
        realtime = bench_run("realtime", args.duration, Path(folder) / "realtime.mcap")
        bench_err = realtime.outcome.timing.period_error
        bare_err = bare_loop_period_errors(0.001, realtime.outcome.cycles)
        print(f"realtime period error, bench: {ms(bench_err)}")
        print(f"realtime period error, bare : {ms(bare_err)}")
        print(f"bench p99 / bare p99 = {bench_err.p99 / max(bare_err.p99, 1e-9):.2f} "
              f"(target <= 1.5); late cycles {realtime.outcome.timing.late}")
        lost = [lost_messages(r.mcap_path) for r in (lockstep, realtime)]
        print(f"recorder lost messages: lockstep {lost[0]}, realtime {lost[1]} (target 0)")


if __name__ == "__main__":
    main()
