"""The table printed at the end of a run (docs/architecture.md §10)."""

from drivers.transport.hardware import is_hardware
from rcm_hil.config.bench import BenchConfig
from rcm_hil.config.faults import describe_faults
from rcm_hil.hardware.commissioning import drive_configs
from rcm_hil.loop.control_loop import LoopOutcome
from rcm_hil.supervisor.run import RunReport

_UNITS = ("rad", "rad", "m")
#: A realtime run with more late cycles than this fraction did not keep its period.
REALTIME_LATE_LIMIT = 0.01


def _ms(seconds: float) -> str:
    return f"{seconds * 1e3:.3f}"


def _incomplete(missing: dict[str, int]) -> str:
    return "RECORDING INCOMPLETE: " + ", ".join(
        f"{lost} messages missing on {stream}" for stream, lost in missing.items()
    )


def verdict(report: RunReport) -> str:
    """How the run ended, in one line: "completed 10,000 cycles, no faults", "PROTECTIVE STOP
    at 0.756 s: velocity limit: …" or "FAILED: …"."""
    outcome = report.outcome
    missing = report.recording_missing
    if report.failure is None and outcome is not None and missing:
        return f"completed {outcome.cycles:,} cycles, no faults; {_incomplete(missing)}"
    if report.failure is None and outcome is not None and report.links_lost:
        gaps = ", ".join(
            f"the {role}'s telemetry stops at {at:.3f} s (its Zenoh link lost)"
            for role, at in report.links_lost.items()
        )
        return f"completed {outcome.cycles:,} cycles, no faults; RECORDING INCOMPLETE: {gaps}"
    if (
        report.failure is None
        and outcome is not None
        and (ended := report.recording_ended_early) is not None
    ):
        return (
            f"completed {outcome.cycles:,} cycles, no faults; RECORDING INCOMPLETE: the "
            f"recorder ended its file at bench time {ended:.3f} s, before the run's end"
        )
    if report.failure is None and outcome is not None and report.recording_cut:
        return (
            f"completed {outcome.cycles:,} cycles, no faults; RECORDING CUT: the file has "
            f"no summary (rcm-hil info recovers it)"
        )
    if report.failure is None and outcome is not None:
        return f"completed {outcome.cycles:,} cycles, no faults"
    if outcome is not None and outcome.stop is not None:
        at = outcome.bench_time if outcome.stopped_at is None else outcome.stopped_at
        return f"PROTECTIVE STOP at {at:.3f} s: {outcome.stop}"
    return f"FAILED: {(report.failure or 'run ended early').splitlines()[0]}"


def _reaction(outcome: LoopOutcome, config: BenchConfig) -> str:
    """What the bench did about the injected faults: carried on (they were counted), or a
    protective stop, timed from the latest drive fault that had started by then."""
    if outcome.stop is None:
        return "none needed: the faults were counted and recorded, no protective stop"
    at = outcome.bench_time if outcome.stopped_at is None else outcome.stopped_at
    started = [f for f in config.faults.drive_faults() if f.at <= at]
    if not started:
        return f"protective stop at {at:.3f} s ({outcome.stop.kind})"
    fault = max(started, key=lambda f: f.at)
    return (
        f"protective stop {(at - fault.at) * 1000:.0f} ms of bench time after "
        f"{fault.kind} on node {fault.node} ({outcome.stop.kind})"
    )


def _sync_line(report: RunReport, config: BenchConfig) -> str:
    """Which SYNC ran: the bus's own (with the period of the SYNC frames seen) or the loop's."""
    sync = report.sync
    if sync is None:
        paced = (
            "lockstep, at the emulator's pace"
            if config.clock.mode == "lockstep"
            else "paced on the monotonic clock"
        )
        return f"  SYNC: burst, sent by the control loop with its RPDOs, timed in Python ({paced})"
    period = sync.period
    kernel = " (the kernel's broadcast manager)" if config.bus.interface == "socketcan" else ""
    return (
        f"  SYNC: periodic, sent by the bus itself{kernel}; the loop synchronised on the "
        f"{sync.frames} SYNC frames it saw: period (ms) p50 {_ms(period.p50)}, p99 "
        f"{_ms(period.p99)}, max {_ms(period.max)}, min {_ms(sync.min)}, mean "
        f"{_ms(sync.mean)}"
    )


def _drives_line(config: BenchConfig) -> str:
    """On hardware: each joint's profile and the max torque its drive got (0x6072)."""
    drives = drive_configs(config, hardware=True)
    parts = [
        f"{j.name} {d.max_torque_permille} ‰ ({j.drive.profile.name}"
        + (")" if j.commissioned else ", commissioning limit)")
        for j, d in zip(config.joints, drives, strict=True)
    ]
    return f"  hardware: max torque 0x6072 {'; '.join(parts)}"


def format_summary(report: RunReport, config: BenchConfig) -> str:
    """A plain-text summary between two lines that say how the run ended: tracking error per
    joint, timing, CAN, faults, the MCAP path."""
    lines = [
        f"run {report.run_id}: {verdict(report)}",
        f"  {config.controller.TYPE} on {config.trajectory.TYPE}, {config.clock.mode} clock, "
        f"{config.bus.interface} {report.channel!r}",
    ]
    if is_hardware(config.bus.interface):
        lines.append(_drives_line(config))
    outcome = report.outcome
    if outcome is not None:
        loop_wall = outcome.wall_time
        looped = outcome.loop_time  # the loop's wall time ran both
        speed = looped / loop_wall if loop_wall > 0 else 0.0
        lines.append(
            f"  {outcome.cycles} cycles = {outcome.bench_time:.3f} s bench time in "
            f"{loop_wall:.2f} s wall ({speed:.2f}x real time); whole run {report.wall_time:.2f} s"
        )
        if outcome.approach_peak_speed is not None:
            peak = ", ".join(
                f"{v:.3g} {u}/s" for v, u in zip(outcome.approach_peak_speed, _UNITS, strict=True)
            )
            lines.append(
                f"  approach to the first point: {outcome.approach_cycles} cycles = "
                f"{outcome.approach_time:.3f} s before tracking (not in the duration or the "
                f"errors), peak measured speed {peak}"
            )
        lines.append("")
        lines.append(f"  {'joint':<8}{'RMS error':>14}{'max error':>14}")
        for joint, errors, unit in zip(config.joints, outcome.errors, _UNITS, strict=True):
            lines.append(
                f"  {joint.name:<8}{errors.rms:>10.3e} {unit:<3}{errors.max:>10.3e} {unit:<3}"
            )
        timing = outcome.timing
        lines.append("")
        lines.append(f"  {'timing (ms)':<22}{'p50':>9}{'p99':>9}{'max':>9}")
        for name, dist in (
            ("period", timing.period),
            ("period error", timing.period_error),
            ("latency SYNC→TPDO", timing.latency),
            ("compute", timing.compute),
        ):
            lines.append(f"  {name:<22}{_ms(dist.p50):>9}{_ms(dist.p99):>9}{_ms(dist.max):>9}")
        lines.append(
            f"  late cycles {timing.late}, missing TPDO samples {timing.missing_samples}, "
            f"clamped commands {outcome.clamped}, warnings {outcome.warnings}"
        )
        limited = ", ".join(
            f"{joint.name} {n}"
            for joint, n in zip(config.joints, outcome.torque_limited, strict=True)
        )
        lines.append(f"  drive torque limit (statusword bit 11), cycles: {limited}")
        # timing counts every cycle the loop ran, the approach's too
        if config.clock.mode == "realtime" and timing.late > REALTIME_LATE_LIMIT * timing.cycles:
            lines.append(
                f"  NOT REALTIME: {timing.late / max(timing.cycles, 1):.1%} of the cycles were "
                f"late (more than {REALTIME_LATE_LIMIT:.0%}): this machine did not keep the "
                f"{config.clock.period * 1e3:g} ms period, so these are not realtime figures "
                f"(a lockstep run gives the controller's own)"
            )
    lines.append("")
    lines.append(_sync_line(report, config))
    stats = report.bus_stats
    lines.append(
        f"  CAN: bus load {report.bus_load:.1%} of the period computed from the "
        f"configuration (worst-case stuffing)"
    )
    if stats is not None:
        if outcome is not None and outcome.bench_time > 0:
            measured = (stats.bits_sent + stats.bits_received) / (
                config.bus.bitrate * outcome.bench_time
            )
            lines.append(
                f"  CAN: bus load {measured:.1%} measured: the frames this node sent "
                f"and received over the run's bench time"
            )
        lines.append(
            f"  CAN: this node sent {stats.frames_sent} frames, received {stats.frames_received}"
            f", drops seen {stats.drops_seen}, undelivered to stalled members "
            f"{stats.frames_undelivered}"
        )
    recording = report.recording
    if recording:
        lines.append(
            f"  recorder: {recording.get('messages', '?')} messages, "
            f"lost {recording.get('lost', '?')}"
        )
        if report.recording_missing:
            lines.append(f"  recorder: {_incomplete(report.recording_missing)}")
    else:
        lines.append("  recorder: the file has no summary (cut); rcm-hil info recovers it")
    for direction, counts in report.faults_injected.items():
        said = "unknown (no end-of-run record)" if counts is None else describe_faults(counts)
        lines.append(f"  faults injected {direction}: {said}")
    if config.faults.active and outcome is not None:
        lines.append(f"  reaction: {_reaction(outcome, config)}")
    lines.append(f"  faults: {report.failure or 'none'}")
    lines.append(f"  MCAP: {report.mcap_path}")
    lines.append(verdict(report))
    return "\n".join(lines)
