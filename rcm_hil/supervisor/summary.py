"""The table printed at the end of a run (DESIGN §10)."""

from rcm_hil.config.bench import BenchConfig
from rcm_hil.supervisor.run import RunReport

_UNITS = ("rad", "rad", "m")
#: A realtime run with more late cycles than this fraction did not keep its period.
REALTIME_LATE_LIMIT = 0.01


def _ms(seconds: float) -> str:
    return f"{seconds * 1e3:.3f}"


def format_summary(report: RunReport, config: BenchConfig) -> str:
    """A plain-text summary: tracking error per joint, timing, CAN, faults, the MCAP path."""
    lines = [
        f"run {report.run_id}: {config.controller.TYPE} on {config.trajectory.TYPE}, "
        f"{config.clock.mode} clock, {config.bus.interface} {report.channel!r}"
    ]
    outcome = report.outcome
    if outcome is not None:
        loop_wall = outcome.wall_time
        speed = outcome.bench_time / loop_wall if loop_wall > 0 else 0.0
        lines.append(
            f"  {outcome.cycles} cycles = {outcome.bench_time:.3f} s bench time in "
            f"{loop_wall:.2f} s wall ({speed:.2f}x real time); whole run {report.wall_time:.2f} s"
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
        if config.clock.mode == "realtime" and timing.late > REALTIME_LATE_LIMIT * outcome.cycles:
            lines.append(
                f"  NOT REALTIME: {timing.late / max(outcome.cycles, 1):.1%} of the cycles were "
                f"late (more than {REALTIME_LATE_LIMIT:.0%}): this machine did not keep the "
                f"{config.clock.period * 1e3:g} ms period, so these are not realtime figures "
                f"(a lockstep run gives the controller's own)"
            )
    lines.append("")
    stats = report.bus_stats
    can_line = f"  CAN: worst-case cycle load {report.bus_load:.1%} of the period"
    if stats is not None:
        can_line += (
            f"; this node sent {stats.frames_sent} frames, received {stats.frames_received}"
            f", drops seen {stats.drops_seen}, undelivered to stalled members "
            f"{stats.frames_undelivered}"
        )
    lines.append(can_line)
    recording = report.recording
    if recording:
        lines.append(f"  recorder: {recording.get('messages', '?')} messages, "
                     f"lost {recording.get('lost', '?')}")
    else:
        lines.append("  recorder: the file has no summary (cut); rcm-hil info recovers it")
    lines.append(f"  faults: {report.failure or 'none'}")
    lines.append(f"  MCAP: {report.mcap_path}")
    return "\n".join(lines)
