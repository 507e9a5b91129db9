"""One bench run: recorder and emulator as child processes, the controller in this process.

Start order: the run's Zenoh router (this process, on a Unix socket in the run's directory) →
recorder → emulator → both ready (liveliness) → run metadata → CANopen boot → control loop.
Any child that dies, any protective stop, Ctrl-C: the drives are stopped, the children are
stopped (the recorder last, so the MCAP gets its summary) and the cause is reported.
"""

import contextlib
import dataclasses
import getpass
import json
import os
import secrets
import shutil
import signal
import subprocess
import threading
import time
from collections.abc import Callable
from contextlib import AbstractContextManager
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Self, TypeVar

import yaml

from drivers.master.errors import BootError, SdoError
from drivers.transport.can_port import (
    CanPort,
    channel_problem,
    interface_problem,
    open_port,
    periodic_echo_options,
)
from drivers.transport.hardware import is_hardware
from drivers.transport.local_carrier import ChannelError, MasterLock
from drivers.transport.virtual_bus import INTERFACE_NAME as VIRTUAL_INTERFACE
from drivers.transport.zenoh_session import open_session, socket_dir
from rcm_hil.config.bench import BenchConfig, periodic_sync
from rcm_hil.config.convert import to_data
from rcm_hil.config.errors import ConfigError
from rcm_hil.config.faults import injected
from rcm_hil.controllers.registry import build_controller
from rcm_hil.hardware.bench_system import bench_system
from rcm_hil.hardware.cia402_system import Cia402System
from rcm_hil.hardware.commissioning import refuse_hardware
from rcm_hil.hardware.interface import Hardware
from rcm_hil.loop.control_loop import ControlLoop, LoopOutcome, StopSignal
from rcm_hil.loop.pacer import BusSyncPacer, LockstepPacer, RealtimePacer
from rcm_hil.loop.safety import StopCause
from rcm_hil.loop.stats import SyncSummary
from rcm_hil.model.nominal import NominalModel
from rcm_hil.provenance import provenance
from rcm_hil.recording.output import check_output
from rcm_hil.recording.reader import read_metadata
from rcm_hil.recording.topics import FAULTS_METADATA, LOSS_METADATA, LOST_METADATA, frames_sent
from rcm_hil.supervisor.bus_budget import check_bus_budget
from rcm_hil.supervisor.operator_stop import ROUTER_SOCKET, listen_for_stop, stop_on_signals
from rcm_hil.supervisor.process_faults import ProcessFaults
from rcm_hil.supervisor.processes import Child, spawn_rcm_hil
from rcm_hil.telemetry.liveliness import SUPERVISOR_ROLE, declare_alive, wait_alive, watch_alive
from rcm_hil.telemetry.messages import Event, fault_injected
from rcm_hil.telemetry.publisher import TelemetryPublisher, telemetry_wait
from rcm_hil.trajectories.approach import ApproachError, ApproachLimits, check_reachable
from rcm_hil.trajectories.base import Trajectory
from rcm_hil.trajectories.envelope import check_envelope
from rcm_hil.trajectories.registry import build_trajectory

READY_TIMEOUT_S = 20.0
STOP_WAIT_S = 0.5  # per drive command when stopping
PROCESS_EXIT_WAIT_S = 0.5  # a child whose token went and that lives on after this has only
# lost its Zenoh link
RECORDER_FINISH_S = 10.0
# The recorder yields the CPU to the controller and the emulator whenever they want it: what it
# has to write waits in the kernel (its bus connections) and in Zenoh, never a cycle.
RECORDER_NICE = 10  # for the recorder to write what it has after the end-of-run message

T = TypeVar("T")


@dataclass(frozen=True, slots=True)
class RunReport:
    """What a run did, for the summary and the exit status."""

    run_id: str
    channel: str  # the CAN channel the run used (its own on the virtual bus)
    mcap_path: Path
    outcome: LoopOutcome | None  # None when the run stopped before the loop
    failure: str | None  # why the run failed, None for a run that completed
    wall_time: float  # s from start to the end of the loop
    bus_stats: object | None  # the virtual bus's statistics, None on real hardware
    bus_load: float  # fraction of the period the configured cycle's frames need
    pids: dict[str, int]
    recording: dict[str, str]  # the recorder's loss report, empty when the file has no summary
    # user + system CPU s per process over the run: "controller" (this process, every thread,
    # from the start of `run_bench`), and each child's over its whole life
    cpu_seconds: dict[str, float] = dataclasses.field(default_factory=dict)
    # faults injected per direction and kind (None: that side's count is not known, its
    # process gone without its end-of-run record); empty when none were configured
    faults_injected: dict[str, dict[str, int] | None] = dataclasses.field(default_factory=dict)
    # role → bench time (s) its Zenoh link was lost while its process lived: no telemetry after
    links_lost: dict[str, float] = dataclasses.field(default_factory=dict)
    # the recorder's run.end.missing record: it ended the file before the run's end
    recording_end_missing: dict[str, str] = dataclasses.field(default_factory=dict)
    # the SYNC frames seen when the bus sent them by itself; None: the loop's burst SYNC
    sync: SyncSummary | None = None

    @property
    def recording_missing(self) -> dict[str, int]:
        """Stream → messages its publisher sent that are not in the file (the recorder's own
        count against each publisher's): empty for a complete recording."""
        try:
            streams = json.loads(self.recording.get("streams", "{}"))
        except ValueError:
            return {}
        return {name: count["lost"] for name, count in streams.items() if count.get("lost")}

    @property
    def recording_cut(self) -> bool:
        """The file has no recorder's loss report: the recorder died before ending it."""
        return not self.recording

    @property
    def recording_ended_early(self) -> float | None:
        """Bench time (s) the recorder last heard the controller, when it ended its file
        before the controller's end-of-run record (it was stopped, or lost the run); None for
        a recording that saw the run to its end."""
        missing = self.recording_end_missing
        if not missing:
            return None
        try:
            return float(missing.get("last_bench_time", 0.0))
        except (TypeError, ValueError):
            return 0.0

    @property
    def exit_code(self) -> int:
        return (
            0
            if self.failure is None
            and not self.recording_missing
            and not self.recording_cut
            and not self.links_lost
            and self.recording_ended_early is None
            else 1
        )


def new_run_id(now: datetime) -> str:
    """A unique, key-expression-safe run id: UTC stamp and 6 random hex digits."""
    return f"{now:%Y%m%dT%H%M%SZ}-{secrets.token_hex(3)}"


def check_approach(trajectory: Trajectory, limits: ApproachLimits) -> None:
    """The approach can end at the trajectory's initial motion within its limits; else
    ConfigError naming `approach` (bad input, before anything starts)."""
    try:
        check_reachable(trajectory.sample(0.0), limits)
    except ApproachError as exc:
        raise ConfigError("configuration", "approach", str(exc)) from None


def checked_trajectory(config: BenchConfig) -> Trajectory:
    """The configured trajectory (a CSV file is read once, here), checked against the envelope,
    the safety limits and the approach's: bad input of any run, before anything starts."""
    trajectory = build_trajectory(config.trajectory)
    check_envelope(
        trajectory, config.duration, config.envelope, (config.safety.q_min, config.safety.q_max)
    )
    check_approach(trajectory, config.approach)
    return trajectory


def run_channel(config: BenchConfig, run_id: str) -> str:
    """The CAN channel of a run: on the virtual bus with the run's own emulator, a channel of
    the run's own (``<bus.channel>-<run id's random part>``), so that runs at the same time
    never share frames; else the configured one (real drives, a standalone emulator)."""
    bus = config.bus
    if bus.interface == VIRTUAL_INTERFACE and bus.emulate:
        return f"{bus.channel}-{run_id.rpartition('-')[2]}"
    return bus.channel


def default_mcap_path(config: BenchConfig, now: datetime) -> Path:
    """`<out_dir>/<UTC stamp>_<controller>_<trajectory>.mcap` (docs/architecture.md §6)."""
    name = f"{now:%Y%m%dT%H%M%SZ}_{config.controller.TYPE}_{config.trajectory.TYPE}.mcap"
    return Path(config.recording.out_dir) / name


_PROJECT_ROOT = Path(__file__).resolve().parents[2]


def _git_state() -> dict[str, object]:
    """The project's git commit and whether tracked files differ from it (as `git describe
    --dirty`): what a recording must carry to be reproduced or held back by a regression gate.
    "unknown" when this is not a git checkout of the project (an installed package)."""

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", "-C", str(_PROJECT_ROOT), *args],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.strip()

    try:
        if Path(git("rev-parse", "--show-toplevel")).resolve() == _PROJECT_ROOT:
            return {
                "git_commit": git("rev-parse", "HEAD"),
                "git_dirty": bool(git("status", "--porcelain", "--untracked-files=no")),
            }
    except (OSError, subprocess.SubprocessError):
        pass
    return {"git_commit": "unknown", "git_dirty": "unknown"}


def run_metadata(
    config: BenchConfig, run_id: str, start_ns: int, pids: dict[str, int]
) -> dict[str, object]:
    """The run's ``/run/metadata``: the resolved configuration, versions, git state, host,
    the processes' ids, and its UTC start (``start_ns``, ns: bench time 0)."""
    return {
        "run_id": run_id,
        "clock": config.clock.mode,
        "config": to_data(config),
        **provenance(),
        **_git_state(),
        "user": getpass.getuser(),
        "pids": pids,
        "started": datetime.fromtimestamp(start_ns / 1e9, UTC).isoformat(),
        "start_ns": start_ns,
    }


class _Run:
    """The resources of one run, each entered into the run's `ExitStack` as it is acquired:
    at the end of its ``with`` they are released in reverse order, whatever happens (the
    drives' system, the ordered stop of the children, every child still alive killed, the
    Zenoh side, the channel's master lock, the run's directory last)."""

    def __init__(self, config: BenchConfig, mcap_path: Path, run_id: str, start_ns: int) -> None:
        self.config = config
        self.mcap_path = mcap_path
        self.run_id = run_id
        self.start_ns = start_ns  # UTC time of bench time 0, ns: the recording's time base
        self.channel = run_channel(config, run_id)
        self._resources = contextlib.ExitStack()
        self.run_dir = socket_dir() / run_id
        self.endpoint = f"unixsock-stream/{self.run_dir / ROUTER_SOCKET}"
        self.children: dict[str, Child] = {}
        self.stop = StopSignal()
        self.session = None
        self.telemetry: TelemetryPublisher | None = None
        self.port: CanPort | None = None
        self.system: Cia402System | None = None
        self.pids: dict[str, int] = {}
        self.links_lost: dict[str, float] = {}  # role → bench time its Zenoh link went (s)
        # Set before the emulator is stopped: its token going then is no lost link (a loaded
        # machine can take longer than PROCESS_EXIT_WAIT_S to end the process).
        self.emulator_stopped = False
        # What the controller's end-of-run message says (`stop_children`), set by the run
        # once its loop is over: the loop's end, s of bench time, and what its bus injected.
        self.end_time = 0.0
        self.faults: dict[str, int] | None = None

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def close(self) -> None:
        """Release what the run holds, in the reverse order of acquisition (idempotent)."""
        self._resources.close()

    def enter(self, resource: AbstractContextManager[T]) -> T:
        """Hold ``resource`` (a context manager) until the run's end: what it entered as."""
        return self._resources.enter_context(resource)

    # --- start ----------------------------------------------------------------------------

    def start_children(self) -> None:
        self.run_dir.mkdir(mode=0o700, parents=True, exist_ok=True)
        # Removed last, once everything in it (the router's socket) is closed.
        self._resources.callback(shutil.rmtree, self.run_dir, ignore_errors=True)
        if self.config.bus.interface == VIRTUAL_INTERFACE:
            try:  # before anything joins the channel: a second master is refused at once
                self.enter(MasterLock(self.channel))
            except ChannelError as exc:
                raise _RunFailed(str(exc)) from None
        resolved = self.run_dir / "resolved.yaml"
        resolved.write_text(yaml.safe_dump(to_data(self.config), sort_keys=False))
        self.session = self.enter(
            open_session(
                listen=[self.endpoint],
                mode="router",
                wait_before_drop=telemetry_wait(self.config.clock.mode),
            )
        )
        self.telemetry = self.enter(
            TelemetryPublisher(
                self.session, self.run_id, [j.drive.node for j in self.config.joints]
            )
        )
        self.enter(declare_alive(self.session, self.run_id, SUPERVISOR_ROLE))
        # `rcm-hil stop` (a put on the run's stop key): the same latch as Ctrl-C
        self.enter(listen_for_stop(self.session, self.run_id, self.stop.set))
        logs = self.mcap_path.with_suffix("")
        common = ["--endpoint", self.endpoint, "--run-id", self.run_id]
        recorder = spawn_rcm_hil(
            "recorder",
            [
                "record",
                *common,
                "--out",
                str(self.mcap_path),
                "--flush-interval",
                str(self.config.recording.flush_interval),
                "--start-ns",
                str(self.start_ns),
                "--period",
                repr(self.config.clock.period),
                *self._can_tap_arguments(),
            ],
            Path(f"{logs}.recorder.log"),
            nice=RECORDER_NICE,
        )
        self.children["recorder"] = self.enter(recorder)  # each killed if still alive at the end
        roles = ["recorder"]
        if self.config.bus.emulate:
            emulator = spawn_rcm_hil(
                "emulator",
                [
                    "emulate",
                    "--config",
                    str(resolved),
                    *common,
                    "--bus",
                    self.config.bus.interface,
                    "--channel",
                    self.channel,
                ],
                Path(f"{logs}.emulator.log"),
            )
            self.children["emulator"] = self.enter(emulator)
            roles.append("emulator")
        # Before any child is killed, whatever ends the run: the children in order.
        self._resources.callback(self.stop_children)
        self._wait_ready(roles)
        self.enter(watch_alive(self.session, self.run_id, roles, self._lost))

    def _can_tap_arguments(self) -> list[str]:
        """The recorder joins the run's bus as a member and records every frame on it, the
        virtual bus (whose frames no longer travel on Zenoh) as a real one."""
        return ["--can-interface", self.config.bus.interface, "--can-channel", self.channel]

    def _wait_ready(self, roles: list[str]) -> None:
        deadline = time.monotonic() + READY_TIMEOUT_S
        while True:
            for child in self.children.values():
                if not child.alive():
                    raise _RunFailed(child.failure("before it was ready"))
            try:
                wait_alive(self.session, self.run_id, roles, timeout=0.2)
                return
            except TimeoutError as missing:
                if time.monotonic() > deadline:
                    raise _RunFailed(f"not ready within {READY_TIMEOUT_S:g} s: {missing}") from None

    def _lost(self, role: str) -> None:
        # Runs on a Zenoh thread. The recorder's token gone ends the run (its recording is the
        # run's). The emulator's: whether its process died (then stop, and wait no more for its
        # answers) or only its Zenoh link (motion is decided by CAN: the run goes on, the gap
        # recorded) takes a moment to tell, as a dying process drops its sockets before it
        # exits: judged on a thread of its own.
        if role == "emulator":
            if self.emulator_stopped:  # asked to stop: its token goes as it exits
                return
            at = (self.system.cycles - 1) * self.config.clock.period if self.system else 0.0
            threading.Thread(target=self._judge_emulator_loss, args=(at,), daemon=True).start()
            return
        self.stop.set(StopCause("process lost", f"the {role} process disappeared"))

    def _judge_emulator_loss(self, at: float) -> None:
        if not self.children["emulator"].process.exits_within(PROCESS_EXIT_WAIT_S):
            self.links_lost["emulator"] = at  # alive: its Zenoh link went, not its drives
            return
        self.stop.set(StopCause("process lost", "the emulator process disappeared"))
        if self.system is not None:
            self.system.give_up()

    def check_recording(self) -> None:
        """Nothing is published before the recorder is subscribed to every topic."""
        missing = self.telemetry.wait_subscribed(READY_TIMEOUT_S)
        if missing:
            raise _RunFailed(
                f"the recorder did not subscribe to {', '.join(missing)} within "
                f"{READY_TIMEOUT_S:g} s"
            )

    def publish_metadata(self) -> None:
        self.pids = {"controller": os.getpid(), **{r: c.pid for r, c in self.children.items()}}
        self.telemetry.publish_run_metadata(
            0.0, run_metadata(self.config, self.run_id, self.start_ns, self.pids)
        )

    def open_system(self) -> Cia402System:
        bus = self.config.bus
        echo = periodic_echo_options(bus.interface) if periodic_sync(self.config) else {}
        # Held by the run as well: released (again, idempotent) after the system that owns it,
        # and released if building the system fails.
        self.port = self.enter(open_port(bus.interface, self.channel, bitrate=bus.bitrate, **echo))
        self.system = bench_system(self.config, self.port, is_hardware(bus.interface))
        return self.system

    def event(self, level: str, name: str, message: str, t: float = 0.0) -> None:
        if self.telemetry is not None:
            self.telemetry.publish_event(t, Event(level, name, message))

    # --- stop -----------------------------------------------------------------------------

    def stop_children(self) -> None:
        """Emulator first; then this process's end-of-run message (`end_time`, `faults`),
        after which the recorder has everything, closes the MCAP and exits by itself (SIGTERM
        if it does not)."""
        emulator = self.children.get("emulator")
        if emulator is not None:
            self.emulator_stopped = True
            emulator.stop(signal.SIGTERM)
        frames = frames_sent(self.port.bus, self.channel) if self.port is not None else {}
        self.telemetry.publish_run_end(self.end_time, "controller", self.faults, frames)
        recorder = self.children["recorder"]
        try:
            recorder.process.wait(RECORDER_FINISH_S)
        except subprocess.TimeoutExpired:
            recorder.stop(signal.SIGTERM, timeout=10.0)


class _RunFailed(Exception):
    """The run cannot go on; the message says why."""


@dataclass(frozen=True, slots=True)
class RunStart:
    """What a run is about to use, announced before anything starts."""

    run_id: str
    interface: str
    channel: str
    mcap_path: Path


def drive_loop(
    config: BenchConfig,
    system: Hardware,
    trajectory: Trajectory,
    telemetry: TelemetryPublisher,
    stop: StopSignal,
    progress: Callable[[float], None] | None = None,
    on_cycle: Callable[[float], None] | None = None,
) -> tuple[LoopOutcome, str | None]:
    """Run the booted `system` under the configured controller along `trajectory` to the
    run's end (a `ControlLoop` of `config`, paced by the bus's SYNC, lockstep or the wall
    clock), and stop or shut down the drives: the outcome and the failure (a protective
    stop's cause, None when the run completed). Every run, over the bench or in process,
    runs its loop and ends its drives here. `on_cycle(t)`: the loop's per-cycle hook (bench
    time, s); the brake check after a protective stop goes to `telemetry`'s ``/events``."""
    period = config.clock.period
    if system.periodic_sync:  # the bus's SYNC paces the loop
        pacer = BusSyncPacer(system)
    elif config.clock.mode == "lockstep":
        pacer = LockstepPacer()
    else:
        pacer = RealtimePacer(period)
    loop = ControlLoop(
        system,
        build_controller(config.controller, NominalModel(config.model)),
        trajectory,
        config.safety,
        pacer,
        period,
        config.duration,
        telemetry,
        progress,
        on_cycle,
        config.approach,
    )
    loop.record_network_log(0.0, system.take_log())  # the state changes of boot, enable
    outcome = loop.run(stop)
    failure = None
    if outcome.stop is not None:
        failure = f"protective stop: {outcome.stop}"
        system.protective_stop(STOP_WAIT_S)
        if (drift := system.describe_stop_drift()) is not None:
            at = (system.cycles - 1) * period
            telemetry.publish_event(at, Event("info", "brake check", drift))
    else:
        system.shut_down(STOP_WAIT_S)
    # the stop's state changes, after the approach and the tracking
    loop.record_network_log(outcome.loop_time, system.take_log())
    return outcome, failure


def run_bench(
    config: BenchConfig,
    mcap_path: Path | None = None,
    progress: Callable[[float], None] | None = None,
    announce: Callable[[RunStart], None] | None = None,
    allow_hardware: bool = False,
) -> RunReport:
    """Run the bench once as configured; the report says how it went (exit code 0 or 1).
    ``announce`` is called once the run's id and channel are chosen, before anything starts.

    Bad input (trajectory outside the envelope, a bus budget that cannot fit, a hardware bus
    without ``allow_hardware``) raises before anything starts."""
    start_ns = time.time_ns()
    now = datetime.fromtimestamp(start_ns / 1e9, UTC)
    trajectory = checked_trajectory(config)
    load = check_bus_budget(config)
    bus = config.bus
    if (problem := interface_problem(bus.interface)) is not None:
        raise ConfigError("configuration", "bus.interface", problem)
    refuse_hardware(bus.interface, bus.channel, allow_hardware)  # before the bus is opened
    run_id = new_run_id(now)
    if (problem := channel_problem(bus.interface, run_channel(config, run_id))) is not None:
        raise ConfigError("configuration", "bus", problem)
    mcap_path = mcap_path or default_mcap_path(config, now)
    check_output(mcap_path, "--out")
    run = _Run(config, mcap_path, run_id, start_ns)
    if announce is not None:
        announce(RunStart(run.run_id, config.bus.interface, run.channel, mcap_path))
    start = time.monotonic()
    cpu_start = time.process_time()  # = getrusage(RUSAGE_SELF) user + system, all threads
    outcome: LoopOutcome | None = None
    failure: str | None = None
    system: Cia402System | None = None
    # The operator's signals stop the run until all it holds is released.
    with stop_on_signals(run.stop.set), run:
        try:
            run.start_children()
            run.check_recording()
            run.publish_metadata()
            system = run.enter(contextlib.closing(run.open_system()))  # released first
            try:
                system.boot()
            except (BootError, SdoError) as exc:
                raise _RunFailed(str(exc)) from None
            if config.faults.active:  # from bench time 0 on: a faulted boot is a fault of its own
                if config.clock.mode == "lockstep":  # a delay counts cycles, as the run does
                    run.port.bus.cycle_period = config.clock.period
                run.port.bus.faults = config.faults.plan("controller")
            process_faults = run.enter(
                contextlib.closing(
                    ProcessFaults(
                        config.faults.process_faults(),
                        run.pids,
                        lambda fault, t: run.telemetry.publish_event(
                            t, fault_injected(fault.describe(), t)
                        ),
                    )
                )
            )
            outcome, failure = drive_loop(
                config,
                system,
                trajectory,
                run.telemetry,
                run.stop,
                progress,
                process_faults if config.faults.process_faults() else None,
            )
            for role, at in run.links_lost.items():
                run.event(
                    "warning",
                    "link lost",
                    f"the {role}'s Zenoh link was lost at bench time {at:.3f} s, its process "
                    f"alive: motion went on, decided by CAN; its telemetry from then on is "
                    f"not recorded",
                    at,
                )
        except _RunFailed as exc:
            failure = str(exc)
            run.event("error", "run failed", failure)
            if system is not None:
                system.protective_stop(STOP_WAIT_S)
        finally:
            wall = time.monotonic() - start
            # Children that ended on their own before being asked are part of the cause.
            crashed = [c.failure("during the run") for c in run.children.values() if not c.alive()]
            if outcome is not None:
                run.end_time = outcome.loop_time
            if config.faults.active and run.port is not None:  # before the system closes
                run.faults = injected(run.port)
    # The run has closed its bus (the statistics are final) and reaped every child (each has
    # its CPU time).
    bus_stats = getattr(run.port.bus, "stats", None) if run.port is not None else None
    sync = (
        SyncSummary.of(system.sync_times) if system is not None and system.periodic_sync else None
    )
    if crashed:
        failure = "; ".join([failure or "run ended early", *crashed])
    cpu = {"controller": time.process_time() - cpu_start}
    cpu |= {role: c.cpu_seconds for role, c in run.children.items() if c.cpu_seconds is not None}
    metadata = read_metadata(mcap_path)
    injections = {}
    if config.faults.active:
        drives = metadata.get(f"{FAULTS_METADATA}.emulator")
        injections = {
            "controller → drives": run.faults or {},
            "drives → controller": None
            if drives is None
            else {kind: int(n) for kind, n in drives.items()},
        }
    return RunReport(
        run.run_id,
        run.channel,
        mcap_path,
        outcome,
        failure,
        wall,
        bus_stats,
        load,
        run.pids,
        metadata.get(LOSS_METADATA, {}),
        cpu,
        injections,
        dict(run.links_lost),
        metadata.get(LOST_METADATA, {}) if outcome is not None and failure is None else {},
        sync,
    )
