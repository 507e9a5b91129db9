"""The control loop: owns timing, runs the pure controller against the hardware, enforces safety.

Per cycle k (trajectory time k·period): exchange the previous command for the sample of SYNC k,
check the network's events and the motion, compute the next command (clamped, never non-finite),
publish the cycle's state, wait for the next cycle. Telemetry carries bench time: (SYNC number − 1)
· period, counted from the run's first SYNC (boot and enable included) as the emulator counts it,
so controller and plant messages line up. Any fault latches a protective stop with its
cause; the loop never re-enables a drive.
"""

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from drivers.cia402.states import PowerState
from drivers.codec.emcy import Emcy as EmcyValue
from drivers.master.events import (
    BadFrame,
    BootUp,
    BusErrorSeen,
    EmcyReceived,
    FaultInjected,
    NetworkEvent,
    PowerStateChanged,
)
from rcm_hil.controllers.base import Controller
from rcm_hil.hardware.interface import Hardware
from rcm_hil.loop.pacer import Pacer
from rcm_hil.loop.safety import (
    SafetyLimits,
    StopCause,
    check_motion,
    clamp_command,
    stop_cause_of,
)
from rcm_hil.loop.stats import CycleStats, CycleSummary
from rcm_hil.telemetry.messages import (
    PROTECTIVE_STOP,
    ControllerState,
    DriveStatus,
    Emcy,
    Event,
    fault_injected,
)
from rcm_hil.telemetry.publisher import TelemetryPublisher
from rcm_hil.trajectories.approach import (
    Approach,
    ApproachError,
    ApproachLimits,
    needs_approach,
    plan_approach,
)
from rcm_hil.trajectories.base import Trajectory


@dataclass(frozen=True, slots=True)
class JointErrors:
    """Tracking error of one joint over the run: RMS and max |e| (rad or m)."""

    rms: float
    max: float


@dataclass(frozen=True, slots=True)
class LoopOutcome:
    """How the loop ended and what it measured."""

    stop: StopCause | None  # None: the run completed its duration
    cycles: int
    bench_time: float  # s
    wall_time: float  # s the loop ran, start-up and shut-down not included
    errors: tuple[JointErrors, JointErrors, JointErrors]
    timing: CycleSummary
    clamped: int  # cycles whose command was clamped to the torque limits
    warnings: int  # error-passive reports, bad frames
    events: int
    # Bench time of the cycle that latched the stop, s, on the recording's clock ((SYNC
    # number − 1) · period, which counts the enable cycles before tracking began too).
    stopped_at: float | None = None
    # The approach before tracking (none: the joints were at the first point): cycles run and
    # their bench time (s), in neither `cycles`, `bench_time` nor `errors`; the largest
    # measured |q̇| per joint during it (rad/s, rad/s, m/s).
    approach_cycles: int = 0
    approach_time: float = 0.0
    approach_peak_speed: tuple[float, float, float] | None = None
    # Per joint, the cycles whose sample had the drive limiting its torque (statusword bit 11).
    torque_limited: tuple[int, int, int] = (0, 0, 0)

    @property
    def loop_time(self) -> float:
        """Bench time the loop ran, s: the approach's and the tracking's."""
        return self.bench_time + self.approach_time


class StopSignal:
    """A latch another thread (process watcher, signal handler) sets to end the loop; the
    first cause wins. No lock: a signal handler runs between two bytecodes of the main thread,
    maybe inside set() itself (a second Ctrl-C), where a held lock would deadlock it; a list's
    append is atomic."""

    def __init__(self) -> None:
        self._causes: list[StopCause] = []

    def set(self, cause: StopCause) -> None:
        self._causes.append(cause)

    @property
    def cause(self) -> StopCause | None:
        causes = self._causes
        return causes[0] if causes else None


class ControlLoop:
    """Runs one controller against one `Hardware` (a `Cia402System`) for a duration."""

    def __init__(
        self,
        system: Hardware,
        controller: Controller,
        trajectory: Trajectory,
        limits: SafetyLimits,
        pacer: Pacer,
        period: float,
        duration: float,
        telemetry: TelemetryPublisher,
        progress: Callable[[float], None] | None = None,
        on_cycle: Callable[[float], None] | None = None,
        approach: ApproachLimits | None = None,
    ) -> None:
        """`on_cycle`: called at each cycle with its bench time (s) once its samples are in,
        before the controller runs (the run's process faults). `approach`: the limits of the
        move to the trajectory's first point before tracking (None: no approach)."""
        self.system = system
        self.controller = controller
        self.trajectory = trajectory
        self.limits = limits
        self.pacer = pacer
        self.period = period
        self.cycles = round(duration / period)
        self.telemetry = telemetry
        self.progress = progress
        self.on_cycle = on_cycle
        self.approach = approach
        self.events = 0
        self.warnings = 0

    def _event(self, t: float, level: str, name: str, message: str) -> None:
        self._publish(t, Event(level, name, message))

    def _publish(self, t: float, event: Event) -> None:
        self.events += 1
        self.telemetry.publish_event(t, event)

    def record_events(self, t: float, events: Sequence[NetworkEvent]) -> StopCause | None:
        """Record network events of a cycle; the first that demands a protective stop."""
        cause = None
        for event in events:
            found = stop_cause_of(event)
            if found is not None:
                cause = cause or found
                self._event(t, "error", found.kind, found.detail)
            self._record(t, event)
        return cause

    def record_network_log(self, t: float, events: Sequence[NetworkEvent]) -> None:
        """Record the events of the network's own cycles (boot, enable, stop: its `log`),
        where boot-ups and requested state changes are what is expected."""
        for event in events:
            if isinstance(event, BootUp):
                self._event(t, "info", "boot-up", event.describe())
            self._record(t, event)

    def _record(self, t: float, event: NetworkEvent) -> None:
        if isinstance(event, EmcyReceived):
            self._drive_status(t, event.node, None, event.emcy)
        elif isinstance(event, PowerStateChanged):
            self._drive_status(t, event.node, event.state, None)
        elif isinstance(event, FaultInjected):  # at its own cycle's bench time, also in a stop
            at = (event.cycle - 1) * self.period
            self._publish(at, fault_injected(event.describe(), at))
        elif isinstance(event, BadFrame | BusErrorSeen) and stop_cause_of(event) is None:
            # error passive / warning, a frame with a wrong DLC: counted and recorded
            self.warnings += 1
            self._event(t, "warning", type(event).__name__, event.describe())

    def _drive_status(
        self, t: float, node: int, state: PowerState | None, emcy: EmcyValue | None
    ) -> None:
        known, statusword = self.system.drive_state(node)
        state = state or known
        text = None if emcy is None else Emcy(emcy.code, emcy.register, emcy.describe())
        self.telemetry.publish_drive_status(
            t, DriveStatus(node, state.value if state else "unknown", statusword or 0, text)
        )

    def plan(self) -> Approach | StopCause | None:
        """The approach from where the joints are now (None: within its tolerance of the first
        point, or no approach configured; a StopCause when none fits the limits)."""
        if self.approach is None:
            return None
        here, first = self.system.measurement(), self.trajectory.sample(0.0)
        if not needs_approach(here.q, first, self.approach):
            return None
        try:
            return plan_approach(here.q, first, self.approach, self.period)
        except ApproachError as exc:
            return StopCause("approach", str(exc))

    def _torque_limit_changed(self, t: float, before: Sequence[bool], now: Sequence[bool]) -> None:
        """An event per drive that starts or stops limiting its torque (statusword bit 11)."""
        for node, was, limited in zip(self.system.nodes, before, now, strict=True):
            if limited and not was:
                self._event(
                    t,
                    "warning",
                    "torque limited",
                    f"node {node}: the drive "
                    "limits its torque (statusword bit 11, internal limit active)",
                )
            elif was and not limited:
                self._event(
                    t,
                    "info",
                    "torque limit cleared",
                    f"node {node}: internal limit no longer active",
                )

    def run(self, stop: StopSignal) -> LoopOutcome:
        """Cycle until the duration is done or a stop is latched; the drives are left as they
        were at the last cycle (the caller stops or shuts them down)."""
        period, limits = self.period, self.limits
        controller, trajectory, system = self.controller, self.trajectory, self.system
        nodes = system.nodes
        publish = self.telemetry.publish_controller_state
        stats = CycleStats(period)
        state = controller.initial_state()
        tau = (0.0, 0.0, 0.0)
        sum_e2 = [0.0, 0.0, 0.0]
        max_e = [0.0, 0.0, 0.0]
        clamped_cycles = 0
        limited, limited_cycles = (False, False, False), [0, 0, 0]
        cause: StopCause | None = None
        stopped_at: float | None = None
        previous_start: float | None = None
        late = False
        # The approach's cycles are k < 0: they follow its path (also the drives' position
        # demand), blend the controller's output in, and count in no tracking figure.
        plan = self.plan()
        if isinstance(plan, StopCause):
            cause, plan = plan, None
            stopped_at = max(system.cycles - 1, 0) * period
            self._event(stopped_at, "error", PROTECTIVE_STOP, str(cause))
        approach_cycles = plan.cycles if plan is not None else 0
        approach_speed = [0.0, 0.0, 0.0]
        k = -approach_cycles
        loop_start = time.monotonic()
        self.pacer.start()
        while k < self.cycles and cause is None:
            start = time.monotonic()
            t_ref = k * period
            approaching = k < 0
            # where the joints should be at this SYNC
            ref = plan.sample(t_ref + plan.duration) if approaching else trajectory.sample(t_ref)
            sample = system.exchange(tau, ref.q)
            t = (sample.cycle - 1) * period
            if self.on_cycle is not None:
                self.on_cycle(t)
            if sample.events:
                cause = self.record_events(t, sample.events)
            if sample.torque_limited != limited:
                self._torque_limit_changed(t, limited, sample.torque_limited)
                limited = sample.torque_limited
            if any(limited):
                limited_cycles = [n + d for n, d in zip(limited_cycles, limited, strict=True)]
            for node, misses in zip(nodes, sample.misses, strict=True):
                if misses >= limits.max_consecutive_missing:
                    cause = cause or StopCause(
                        "TPDO missing", f"node {node}: {misses} cycles in a row without TPDO1"
                    )
            meas = sample.measurement
            compute_start = time.monotonic()
            command, state, internals = controller.update(t_ref, state, ref, meas, period)
            if approaching:
                # The state sees the whole error from the start (it starts at 0: the path
                # begins where the joints are), only the output is weighed in.
                weight = plan.gain(t_ref + plan.duration)
                command = (weight * command[0], weight * command[1], weight * command[2])
                for j in range(3):
                    approach_speed[j] = max(approach_speed[j], abs(meas.dq[j]))
            checked = clamp_command(command, limits)
            compute = time.monotonic() - compute_start
            if isinstance(checked, StopCause):
                cause = cause or checked
                command = (0.0, 0.0, 0.0)
            else:
                command, was_clamped = checked
                clamped_cycles += was_clamped
            e = internals.e
            if not approaching:
                for j in range(3):
                    sum_e2[j] += e[j] * e[j]
                    max_e[j] = max(max_e[j], abs(e[j]))
            cause = cause or check_motion(meas.q, meas.dq, e, limits)
            cycle_period = None if previous_start is None else start - previous_start
            latency = sample.latency
            publish(
                t,
                ControllerState(
                    ref.q,
                    ref.dq,
                    meas.q,
                    meas.dq,
                    e,
                    internals.s,
                    command,
                    sample.tau_actual,
                    internals.f_hat,
                    internals.theta,
                    cycle_period or 0.0,
                    latency,
                    compute,
                    late,
                    approaching,
                ),
            )
            stats.add(cycle_period, latency, compute, late, sample.missing, sample.late)
            previous_start = start
            k += 1
            cause = cause or stop.cause
            if cause is not None:
                self._event(t, "error", PROTECTIVE_STOP, str(cause))
                stopped_at = t
                break
            tau = command
            if self.progress is not None and k > 0 and k % 100 == 0:
                self.progress(k * period)
            late = self.pacer.wait_next()
        tracked = max(k, 0)
        n = max(tracked, 1)
        errors = tuple(JointErrors(math.sqrt(sum_e2[j] / n), max_e[j]) for j in range(3))
        approached = min(k, 0) + approach_cycles
        return LoopOutcome(
            cause,
            tracked,
            tracked * period,
            time.monotonic() - loop_start,
            errors,
            stats.summary(),
            clamped_cycles,
            self.warnings,
            self.events,
            stopped_at,
            approached,
            approached * period,
            tuple(approach_speed) if plan is not None else None,  # type: ignore[arg-type]
            tuple(limited_cycles),  # type: ignore[arg-type]
        )
