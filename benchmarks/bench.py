"""The full bench against its realtime targets, every baseline measured in the same run.

The runs are real (`run_bench` in this process as the controller, emulator and recorder
processes, MCAP files in a temporary folder), all with the shipped configuration
(configs/bench.yaml: FSMCC, recording on, 1 kHz, `clock.realtime_deadline` 0.8) except for the
clock mode and the duration. Phases, in this order:

1. lockstep: three runs of ``--lockstep-duration`` bench seconds. Speed factor = bench time /
   wall time of the control loop (start-up and shut-down not included); the median of the
   three is checked (target >= 4, goal 8).
2. bare loop, before: a loop that only sleeps until its next deadline (`RealtimePacer`, as the
   bench paces SYNC) for ``--bare-duration`` s, no bench process alive.
3. realtime run of ``--duration`` s:
   - bench time / loop wall time (>= 0.999): below 1 when the pacer skipped periods;
   - late cycles: cycles that started after their deadline, % of the cycles (<= 1 %);
   - TPDO samples late or missing: samples not in by the deadline (0.8 period after SYNC), % of
     cycles x drives (<= 0.5 %); how many of them came late is printed beside;
   - SYNC period error p99: |cycle start-to-start − period| of the bench over that of the bare
     loop (<= 1.5). The bare p99 is the larger of the two bare phases (2. and 4.), so a machine
     that got noisier during the run is not held against the bench;
   - CPU per cycle of each process, µs: its user + system CPU time over its whole life
     (start-up and shut-down included, so slightly pessimistic) / the run's cycles; the sum
     as a fraction of one core at the run's period (<= 1); the recorder's CPU time over the
     run's wall time (<= 0.25 core).
4. bare loop, after: as 2.
5. lockstep reference of ``--duration`` s (the first lockstep run when the durations are equal):
   the realtime run's RMS tracking error of joints 5 and 6 over this run's (<= 1.5 each).

Every run's recorder must have lost nothing. Each figure is printed beside its target with PASS
or MISS. Run: .venv/bin/python benchmarks/bench.py [--duration 60] [--lockstep-duration 10]
"""

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from rcm_hil.config.bench import BenchConfig, load_bench_config
from rcm_hil.loop.control_loop import LoopOutcome
from rcm_hil.loop.pacer import RealtimePacer
from rcm_hil.loop.stats import Distribution
from rcm_hil.supervisor.run import RunReport, run_bench

LOCKSTEP_RUNS = 3
ROLES = ("controller", "emulator", "recorder")
TRACKED_JOINTS = (0, 1)  # joints 5 and 6: the rotary joints the paper's figures compare


class Verdicts:
    """Prints each figure beside its target and PASS/MISS; counts them."""

    def __init__(self) -> None:
        self.passed = 0
        self.total = 0

    def check(self, label: str, figure: str, passed: bool, target: str) -> None:
        self.passed += passed
        self.total += 1
        print(f"  {label:<46}{figure:>12}   {target:<16}{'PASS' if passed else 'MISS'}")


def bench_config(mode: str, duration: float) -> BenchConfig:
    """The shipped configuration with only the clock mode and the duration (s) changed."""
    return load_bench_config(overrides=(f"clock.mode={mode}", f"duration={duration}"))


def bench_run(config: BenchConfig, out: Path, label: str) -> RunReport:
    """One full run into `out`; a run that never reached the control loop ends the benchmark."""
    print(f"{label} ...", flush=True)
    report = run_bench(config, out)
    if report.outcome is None:
        raise SystemExit(f"{label} failed before the control loop: {report.failure}")
    if report.failure is not None:
        print(f"  {label} FAILED: {report.failure}")
    return report


def loop_speed(outcome: LoopOutcome) -> float:
    """Bench seconds per wall second of the control loop."""
    return outcome.bench_time / outcome.wall_time


def bare_loop_period_errors(period: float, seconds: float) -> Distribution:
    """|period − nominal| (s) of a loop that does nothing but sleep until its next deadline for
    `seconds`, paced as the bench paces SYNC."""
    pacer = RealtimePacer(period)
    errors = []
    pacer.start()
    previous = time.monotonic()
    for _ in range(round(seconds / period)):
        pacer.wait_next()
        now = time.monotonic()
        errors.append(abs(now - previous - period))
        previous = now
    return Distribution.of(errors)


def ms(d: Distribution) -> str:
    return f"p50 {d.p50 * 1e3:.3f}  p99 {d.p99 * 1e3:.3f}  max {d.max * 1e3:.3f} ms"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--duration",
        type=float,
        default=60.0,
        help="bench s of the realtime run and its lockstep reference",
    )
    parser.add_argument(
        "--lockstep-duration",
        type=float,
        default=10.0,
        help="bench s of each of the three lockstep speed runs",
    )
    parser.add_argument(
        "--bare-duration",
        type=float,
        default=10.0,
        help="s of each bare sleep-until-deadline phase (>= 10 for the record)",
    )
    args = parser.parse_args()
    verdicts = Verdicts()
    with tempfile.TemporaryDirectory(prefix="rcm-bench-") as folder:
        out = Path(folder)

        lockstep_config = bench_config("lockstep", args.lockstep_duration)
        lockstep = [
            bench_run(
                lockstep_config,
                out / f"lockstep{i}.mcap",
                f"lockstep run {i + 1}/{LOCKSTEP_RUNS}, {args.lockstep_duration:g} s",
            )
            for i in range(LOCKSTEP_RUNS)
        ]
        for i, report in enumerate(lockstep):
            print(
                f"  run {i + 1}: {report.outcome.bench_time:.1f} s bench in "
                f"{report.outcome.wall_time:.2f} s loop wall = {loop_speed(report.outcome):.2f}x"
                f" (whole run with start-up {report.wall_time:.2f} s)"
            )

        realtime_config = bench_config("realtime", args.duration)
        period = realtime_config.clock.period
        print(f"bare loop before, {args.bare_duration:g} s ...", flush=True)
        bare_before = bare_loop_period_errors(period, args.bare_duration)
        realtime = bench_run(
            realtime_config, out / "realtime.mcap", f"realtime run, {args.duration:g} s"
        )
        print(f"bare loop after, {args.bare_duration:g} s ...", flush=True)
        bare_after = bare_loop_period_errors(period, args.bare_duration)
        if args.duration == args.lockstep_duration:
            reference = lockstep[0]  # lockstep is deterministic: any of the three
        else:
            reference = bench_run(
                bench_config("lockstep", args.duration),
                out / "reference.mcap",
                f"lockstep reference, {args.duration:g} s",
            )

    runs = [*lockstep, realtime] + ([] if reference is lockstep[0] else [reference])
    print()
    print(f"  {'figure':<46}{'value':>12}   {'target':<16}verdict")
    completed = sum(r.failure is None for r in runs)
    verdicts.check(
        "runs that completed (no stop, no failure)",
        f"{completed}/{len(runs)}",
        completed == len(runs),
        "all",
    )
    speed = statistics.median(loop_speed(r.outcome) for r in lockstep)
    verdicts.check(
        f"lockstep speed factor, median of {LOCKSTEP_RUNS}",
        f"{speed:.2f}x",
        speed >= 4.0,
        ">= 4 (goal 8)",
    )

    rt, timing = realtime.outcome, realtime.outcome.timing
    print(f"  realtime run: {rt.cycles} of {round(args.duration / period)} cycles")
    ratio = loop_speed(rt)
    verdicts.check("realtime bench time / wall time", f"{ratio:.4f}", ratio >= 0.999, ">= 0.999")
    cycles = max(rt.cycles, 1)
    late = 100.0 * timing.late / cycles
    verdicts.check("late cycles", f"{late:.2f} %", late <= 1.0, "<= 1 %")
    samples = cycles * len(realtime_config.joints)
    missing = 100.0 * timing.missing_samples / samples
    verdicts.check(
        f"TPDO samples late or missing ({timing.late_samples} came late)",
        f"{missing:.2f} %",
        missing <= 0.5,
        "<= 0.5 %",
    )
    print(f"  SYNC period error, bench      : {ms(timing.period_error)}")
    print(f"  SYNC period error, bare before: {ms(bare_before)}")
    print(f"  SYNC period error, bare after : {ms(bare_after)}")
    bare_p99 = max(bare_before.p99, bare_after.p99)
    jitter = timing.period_error.p99 / max(bare_p99, 1e-9)
    verdicts.check(
        "SYNC period error p99 / bare p99 (larger bare)", f"{jitter:.2f}", jitter <= 1.5, "<= 1.5"
    )
    for j in TRACKED_JOINTS:
        rms_rt, rms_ls = rt.errors[j].rms, reference.outcome.errors[j].rms
        name = realtime_config.joints[j].name
        print(f"  {name} RMS error: realtime {rms_rt:.3e} rad, lockstep {rms_ls:.3e} rad")
        rms_ratio = rms_rt / max(rms_ls, 1e-12)
        verdicts.check(
            f"{name} RMS error realtime / lockstep", f"{rms_ratio:.2f}", rms_ratio <= 1.5, "<= 1.5"
        )

    cpu = realtime.cpu_seconds
    per_cycle = {role: cpu[role] / cycles * 1e6 for role in ROLES}
    for role, us in per_cycle.items():
        print(f"  CPU per cycle, {role:<10}: {us:8.1f} µs  ({cpu[role]:.2f} s over the run)")
    cores = sum(per_cycle.values()) * 1e-6 / period
    verdicts.check(
        "CPU of all processes, cores at the run's period", f"{cores:.2f}", cores <= 1.0, "<= 1 core"
    )
    recorder_cores = cpu["recorder"] / realtime.wall_time
    verdicts.check(
        "recorder CPU / run wall time",
        f"{recorder_cores:.2f}",
        recorder_cores <= 0.25,
        "<= 0.25 core",
    )

    lost = [r.recording.get("lost", "no summary") for r in runs]
    verdicts.check(
        "recorder lost messages, every run", ",".join(lost), all(n == "0" for n in lost), "0"
    )
    print(f"\n{verdicts.passed} of {verdicts.total} targets met")


if __name__ == "__main__":
    main()
