"""The control loop against a scripted drive network: cycle count, bench time, protective stops.

The hardware is a fake `Hardware` (`exchange`, `nodes`, `drive_state`, `measurement`); the
controller (PID), nominal model and trajectory are the real ones, paced in lockstep.
"""

import dataclasses
import math
from dataclasses import dataclass, field

import pytest

from drivers.cia402.states import PowerState
from drivers.codec.emcy import Emcy
from drivers.master.events import (
    BusErrorSeen,
    EmcyReceived,
    HeartbeatLost,
    NetworkEvent,
)
from drivers.transport.can_port import BusError, BusErrorKind
from rcm_hil.controllers.pid import PidParams
from rcm_hil.controllers.registry import build_controller
from rcm_hil.hardware.interface import HardwareSample
from rcm_hil.joint_values import Measurement
from rcm_hil.loop.control_loop import ControlLoop, LoopOutcome, StopSignal
from rcm_hil.loop.pacer import LockstepPacer
from rcm_hil.loop.safety import SafetyLimits, StopCause
from rcm_hil.model.nominal import NominalModel
from rcm_hil.model.params import ModelParams
from rcm_hil.trajectories.sinusoid import Sinusoid, SinusoidParams

PERIOD = 0.001  # s
NODES = (5, 6, 7)
BOOT_CYCLES = 37  # SYNCs the network ran before the loop (boot, enable)
TRAJECTORY = Sinusoid(SinusoidParams())
DEFAULT_LIMITS = SafetyLimits()


@dataclass
class FakeDrive:
    node: int
    state: PowerState | None = PowerState.OPERATION_ENABLED
    statusword: int | None = 0x0237


@dataclass
class Script:
    """What the fake network reports in loop cycle k (0-based)."""

    events: dict[int, tuple[NetworkEvent, ...]] = field(default_factory=dict)
    missing: dict[int, tuple[int, ...]] = field(default_factory=dict)  # nodes without TPDO1
    q_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)  # measured q − q_ref
    q_override: dict[int, tuple[float, float, float]] = field(default_factory=dict)
    on_exchange: dict[int, object] = field(default_factory=dict)  # k → callable()
    torque_actual: tuple[float, float, float] = (0.0, 0.0, 0.0)  # what the drives report
    torque_limited: dict[int, tuple[bool, bool, bool]] = field(default_factory=dict)


class FakeHardware:
    """Measures the reference of cycle k (plus a scripted offset): a plant that tracks
    perfectly unless told otherwise; records every command it is sent."""

    nodes = NODES

    def __init__(self, script: Script) -> None:
        self.script = script
        self.drives = {n: FakeDrive(n) for n in NODES}
        self.sent: list[tuple[float, float, float]] = []
        self.misses = dict.fromkeys(NODES, 0)

    def drive_state(self, node):
        drive = self.drives[node]
        return drive.state, drive.statusword

    def exchange(self, tau, q_demand=None):
        k = len(self.sent)
        self.sent.append(tau)
        script = self.script
        if k in script.on_exchange:
            script.on_exchange[k]()
        ref = TRAJECTORY.sample(k * PERIOD)
        q = script.q_override.get(
            k, tuple(r + o for r, o in zip(ref.q, script.q_offset, strict=True))
        )
        missing = script.missing.get(k, ())
        for node in NODES:
            self.misses[node] = self.misses[node] + 1 if node in missing else 0
        return HardwareSample(
            cycle=BOOT_CYCLES + k + 1,
            measurement=Measurement(q, ref.dq),
            tau_actual=script.torque_actual,
            torque_limited=script.torque_limited.get(k, (False, False, False)),
            misses=tuple(self.misses[n] for n in NODES),
            latency=None if missing else 2e-4,
            missing=len(missing),
            late=0,
            events=script.events.get(k, ()),
        )


class RecordingTelemetry:
    def __init__(self) -> None:
        self.states: list[tuple[float, object]] = []
        self.events: list[tuple[float, object]] = []
        self.drive_status: list[tuple[float, object]] = []

    def publish_controller_state(self, t, state):
        self.states.append((t, state))
        return len(self.states)

    def publish_event(self, t, event):
        self.events.append((t, event))
        return len(self.events)

    def publish_drive_status(self, t, status):
        self.drive_status.append((t, status))
        return len(self.drive_status)


class NanOnCycle:
    """The PID, except that its joint-6 command is NaN in cycle `k` (a diverging law)."""

    def __init__(self, inner, k: int) -> None:
        self.inner, self.k, self.calls = inner, k, 0

    def initial_state(self):
        return self.inner.initial_state()

    def update(self, t, state, ref, meas, dt):
        tau, state, internals = self.inner.update(t, state, ref, meas, dt)
        if self.calls == self.k:
            tau = (tau[0], math.nan, tau[2])
        self.calls += 1
        return tau, state, internals


def pid():
    return build_controller(PidParams(), NominalModel(ModelParams()))


def run_loop(
    script: Script | None = None,
    duration: float = 0.05,
    limits: SafetyLimits = DEFAULT_LIMITS,
    controller=None,
    stop: StopSignal | None = None,
) -> tuple[LoopOutcome, FakeHardware, RecordingTelemetry]:
    hardware = FakeHardware(script or Script())
    telemetry = RecordingTelemetry()
    loop = ControlLoop(
        hardware,
        controller or pid(),
        TRAJECTORY,
        limits,
        LockstepPacer(),
        PERIOD,
        duration,
        telemetry,
    )
    outcome = loop.run(stop or StopSignal())
    return outcome, hardware, telemetry


def test_runs_exactly_duration_over_period_cycles():
    outcome, hardware, telemetry = run_loop(duration=0.05)
    assert outcome.stop is None
    assert outcome.cycles == 50 == len(hardware.sent) == len(telemetry.states)
    assert outcome.bench_time == pytest.approx(0.05)
    assert outcome.timing.cycles == 50 and outcome.timing.late == 0
    assert outcome.timing.missing_samples == 0
    assert telemetry.events == []


def test_one_controller_state_per_cycle_on_consecutive_bench_time():
    _, _, telemetry = run_loop(duration=0.02)
    times = [t for t, _ in telemetry.states]
    # Bench time is (SYNC number − 1)·period, counted from the run's first SYNC (boot included).
    assert times == [(BOOT_CYCLES + k) * PERIOD for k in range(20)]


def test_each_cycle_sends_the_command_computed_in_the_previous_one():
    _, hardware, telemetry = run_loop(Script(q_offset=(0.01, -0.01, 0.001)), duration=0.01)
    published = [state.tau for _, state in telemetry.states]
    assert hardware.sent[0] == (0.0, 0.0, 0.0)
    assert hardware.sent[1:] == published[:-1]
    assert all(tau != (0.0, 0.0, 0.0) for tau in published)  # the offset is being corrected


def test_a_tracking_plant_gives_zero_error():
    outcome, _, _ = run_loop(duration=0.01)
    assert all(e.rms == 0.0 and e.max == 0.0 for e in outcome.errors)


def test_commands_beyond_the_torque_limit_are_clamped_and_counted():
    # q 0.05 rad above the reference on joint 5: the PID asks for ≈ −61 N·m, 2 N·m is allowed.
    limits = SafetyLimits(tau_max=(2.0, 60.0, 300.0))
    outcome, hardware, telemetry = run_loop(Script(q_offset=(0.05, 0.0, 0.0)), 0.01, limits)
    assert outcome.stop is None
    assert outcome.clamped == 10
    assert all(state.tau[0] == -2.0 for _, state in telemetry.states)
    assert all(tau[0] == -2.0 for tau in hardware.sent[1:])


def test_the_torque_the_drives_report_is_published_beside_the_command():
    _, _, telemetry = run_loop(Script(torque_actual=(1.5, -2.5, 30.0)), duration=0.003)
    assert [state.tau_actual for _, state in telemetry.states] == [(1.5, -2.5, 30.0)] * 3


def test_a_drive_limiting_its_torque_is_counted_and_recorded_on_each_transition():
    on = (False, True, False)
    outcome, _, telemetry = run_loop(
        Script(torque_limited={2: on, 3: on, 4: on, 7: on}), duration=0.01
    )
    assert outcome.stop is None
    assert outcome.torque_limited == (0, 4, 0)
    said = [
        (round(t / PERIOD) - BOOT_CYCLES, e.level, e.name, e.message) for t, e in telemetry.events
    ]
    limited = (
        "warning",
        "torque limited",
        "node 6: the drive limits its torque (statusword bit 11, internal limit active)",
    )
    cleared = ("info", "torque limit cleared", "node 6: internal limit no longer active")
    assert said == [(2, *limited), (5, *cleared), (7, *limited), (8, *cleared)]


def test_a_non_finite_command_stops_and_is_never_sent_or_published():
    outcome, hardware, telemetry = run_loop(controller=NanOnCycle(pid(), k=3))
    assert outcome.stop is not None and outcome.stop.kind == "non-finite command"
    assert "joint 6" in outcome.stop.detail
    assert outcome.cycles == 4 == len(telemetry.states)
    assert all(math.isfinite(x) for _, state in telemetry.states for x in state.tau)
    assert all(math.isfinite(x) for tau in hardware.sent for x in tau)
    assert len(hardware.sent) == 4  # no exchange after the stop
    assert telemetry.events[-1][1].name == "protective stop"
    assert "non-finite command" in telemetry.events[-1][1].message


def test_an_emcy_latches_a_protective_stop_naming_node_and_meaning():
    emcy = EmcyReceived(6, Emcy(0x2310, 0x02), 0.0)
    outcome, hardware, telemetry = run_loop(Script(events={5: (emcy,)}))
    assert outcome.stop is not None and outcome.stop.kind == "EMCY"
    assert "node 6" in outcome.stop.detail and "over-current" in outcome.stop.detail
    assert outcome.cycles == 6 and len(hardware.sent) == 6
    t = (BOOT_CYCLES + 5) * PERIOD
    assert [(t, e.name) for t, e in telemetry.events] == [(t, "EMCY"), (t, "protective stop")]
    [(status_t, status)] = telemetry.drive_status
    assert status_t == t and status.node == 6 and status.emcy.code == 0x2310
    assert status.state == "operation enabled"


def test_an_emcy_error_reset_is_recorded_without_a_stop():
    reset = EmcyReceived(5, Emcy(0x0000, 0x00), 0.0)
    outcome, _, telemetry = run_loop(Script(events={2: (reset,)}), duration=0.01)
    assert outcome.stop is None and outcome.cycles == 10
    assert [s.node for _, s in telemetry.drive_status] == [5]


def test_error_passive_is_a_warning_not_a_stop():
    passive = BusErrorSeen(BusError(BusErrorKind.ERROR_PASSIVE, 0x04, 0.0), 0.0)
    outcome, _, telemetry = run_loop(Script(events={2: (passive,)}), duration=0.01)
    assert outcome.stop is None and outcome.cycles == 10
    assert outcome.warnings == 1
    assert [e.level for _, e in telemetry.events] == ["warning"]


N_MISSING = 5


@pytest.mark.parametrize(("run_length", "stops"), [(N_MISSING, True), (N_MISSING - 1, False)])
def test_consecutive_missing_samples_stop_at_the_limit(run_length, stops):
    limits = SafetyLimits(max_consecutive_missing=N_MISSING)
    # Node 7's TPDO1 is missing in cycles 3 … 3 + run_length − 1, then back.
    script = Script(missing={k: (7,) for k in range(3, 3 + run_length)})
    outcome, _, telemetry = run_loop(script, duration=0.02, limits=limits)
    # A cycle with a sample missing has no latency: None in telemetry, not in the statistics.
    latencies = [state.latency for _, state in telemetry.states]
    assert latencies == [None if k in script.missing else 2e-4 for k in range(len(latencies))]
    assert outcome.timing.latency.max == 2e-4
    if stops:
        assert outcome.stop is not None and outcome.stop.kind == "TPDO missing"
        assert "node 7" in outcome.stop.detail and f"{N_MISSING} cycles" in outcome.stop.detail
        assert outcome.cycles == 3 + N_MISSING
    else:
        assert outcome.stop is None and outcome.cycles == 20
    assert outcome.timing.missing_samples == run_length


def test_isolated_missing_samples_never_add_up_to_a_stop():
    limits = SafetyLimits(max_consecutive_missing=2)
    script = Script(missing={k: (5,) for k in range(0, 20, 2)})  # every other cycle
    outcome, _, _ = run_loop(script, duration=0.02, limits=limits)
    assert outcome.stop is None and outcome.timing.missing_samples == 10


def test_a_stop_signal_set_from_outside_ends_the_loop_after_that_cycle():
    stop = StopSignal()
    cause = StopCause("stopped", "SIGINT")
    outcome, hardware, telemetry = run_loop(
        Script(on_exchange={10: lambda: stop.set(cause)}), duration=1.0, stop=stop
    )
    assert outcome.stop is cause
    assert outcome.cycles == 11 == len(hardware.sent) == len(telemetry.states)
    assert telemetry.events[-1][1].message == "stopped: SIGINT"


def test_a_stop_signal_keeps_its_first_cause():
    stop = StopSignal()
    first = StopCause("emulator died", "exited with status 1")
    stop.set(first)
    stop.set(StopCause("stopped", "SIGINT"))
    assert stop.cause is first


def test_the_first_stop_cause_of_a_cycle_wins_and_every_fault_is_recorded():
    stop = StopSignal()
    events = (HeartbeatLost(5, 0.3, 0.0), EmcyReceived(6, Emcy(0x2310, 0x02), 0.0))
    script = Script(
        events={4: events},
        q_override={4: (2.0, 0.0, 0.1)},  # beyond the position limit as well
        on_exchange={4: lambda: stop.set(StopCause("stopped", "SIGTERM"))},
    )
    outcome, _, telemetry = run_loop(script, stop=stop)
    assert outcome.stop is not None and outcome.stop.kind == "heartbeat lost"
    assert "node 5" in outcome.stop.detail
    assert outcome.cycles == 5
    assert [e.name for _, e in telemetry.events] == ["heartbeat lost", "EMCY", "protective stop"]
    assert telemetry.events[-1][1].message.startswith("heartbeat lost: node 5")


def test_a_motion_limit_stops_the_loop():
    outcome, _, _ = run_loop(Script(q_override={7: (0.0, 1.3, 0.1)}))
    assert outcome.stop is not None and outcome.stop.kind == "position limit"
    assert "joint 6" in outcome.stop.detail and outcome.cycles == 8


class FollowingHardware(FakeHardware):
    """Starts at `start` and measures, each cycle, the position it was told to be at (the
    drives' position demand): a plant that follows whatever reference the loop tracks."""

    def __init__(self, start) -> None:
        super().__init__(Script())
        self.start = start
        self.demands: list[tuple[float, float, float]] = []

    def measurement(self):
        return Measurement(self.start, (0.0, 0.0, 0.0))

    def exchange(self, tau, q_demand=None):
        self.demands.append(q_demand)
        sample = super().exchange(tau, q_demand)
        return dataclasses.replace(sample, measurement=Measurement(q_demand, (0.0, 0.0, 0.0)))


def run_with_approach(start, duration=0.05):
    from rcm_hil.trajectories.approach import ApproachLimits, plan_approach

    limits = ApproachLimits()
    hardware = FollowingHardware(start)
    telemetry = RecordingTelemetry()
    loop = ControlLoop(
        hardware,
        pid(),
        TRAJECTORY,
        DEFAULT_LIMITS,
        LockstepPacer(),
        PERIOD,
        duration,
        telemetry,
        approach=limits,
    )
    outcome = loop.run(StopSignal())
    plan = plan_approach(start, TRAJECTORY.sample(0.0), limits, PERIOD)
    return outcome, hardware, telemetry, plan


def test_an_approach_runs_before_tracking_flagged_and_outside_the_duration():
    outcome, hardware, telemetry, plan = run_with_approach((0.1, -0.08, 0.102))
    assert outcome.stop is None
    assert outcome.approach_cycles == plan.cycles > 0
    assert outcome.approach_time == pytest.approx(plan.cycles * PERIOD)
    assert outcome.cycles == 50 and outcome.bench_time == pytest.approx(0.05)
    flags = [state.approach for _, state in telemetry.states]
    assert flags == [True] * plan.cycles + [False] * 50
    # the drives' position demand follows the approach's path, then the trajectory
    assert hardware.demands[0] == pytest.approx((0.1, -0.08, 0.102))
    for i in (0, plan.cycles // 2, plan.cycles - 1):
        assert hardware.demands[i] == pytest.approx(plan.sample(i * PERIOD).q)
    assert hardware.demands[plan.cycles] == pytest.approx(TRAJECTORY.sample(0.0).q)
    # the approach's references are not tracking errors: this plant follows them exactly
    assert all(e.max == pytest.approx(0.0, abs=1e-12) for e in outcome.errors)


def test_the_controller_output_is_blended_in_from_zero():
    _, _, telemetry, plan = run_with_approach((0.1, -0.08, 0.102))
    ramp = round(plan.ramp / PERIOD)
    torques = [state.tau for _, state in telemetry.states]
    assert torques[0] == (0.0, 0.0, 0.0)  # weight 0 at the approach's start
    full = pid()
    state = full.initial_state()
    for i in range(ramp + 2):  # the same law unweighted: the weight is the only difference
        ref = plan.sample(i * PERIOD)
        tau, state, _ = full.update(
            (i - plan.cycles) * PERIOD, state, ref, Measurement(ref.q, (0.0, 0.0, 0.0)), PERIOD
        )
        weight = plan.gain(i * PERIOD)
        assert torques[i] == pytest.approx(tuple(weight * x for x in tau), abs=1e-12)


def test_joints_at_the_first_point_go_straight_to_tracking():
    outcome, _, telemetry, _ = run_with_approach((0.0, 0.0005, 0.1), duration=0.02)
    assert outcome.approach_cycles == 0 and outcome.approach_peak_speed is None
    assert len(telemetry.states) == 20
    assert not any(state.approach for _, state in telemetry.states)
