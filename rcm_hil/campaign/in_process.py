"""One lockstep run in this process: the bench's `ControlLoop`, controller, master and emulated
drives and plant on the in-process hardware (:mod:`rcm_hil.hardware.in_process`), recorded
into an MCAP of the bench's channels (:mod:`rcm_hil.recording.direct_telemetry`).

The sequence is a bench run's (:func:`rcm_hil.supervisor.run.run_bench`): metadata, CANopen
boot and enable, the loop, a stop or a shut-down, the emulator's then the controller's
end-of-run counts; without the processes, Zenoh and the bus, so that its controller values are
those of a bench run of the same configuration in lockstep, cycle for cycle.
"""

import contextlib
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

from drivers.master.errors import BootError, SdoError
from rcm_hil.config.bench import BenchConfig
from rcm_hil.hardware.in_process import check_in_process, in_process_system
from rcm_hil.loop.control_loop import LoopOutcome, StopSignal
from rcm_hil.recording.direct_telemetry import DirectCanFrames, direct_telemetry
from rcm_hil.recording.output import check_output
from rcm_hil.recording.recorder import Recorder, RecorderConfig
from rcm_hil.recording.time_base import TimeBase
from rcm_hil.supervisor.run import checked_trajectory, drive_loop, new_run_id, run_metadata
from rcm_hil.telemetry.emulator_hooks import FaultEvents, TruthPublisher
from rcm_hil.telemetry.messages import Event

MODE = "in-process"
CHANNEL = "in-process"  # the CAN channel name of its frames in the recording


@dataclass(frozen=True, slots=True)
class InProcessReport:
    """What an in-process run did: as `RunReport`, for the parts that exist in one process."""

    run_id: str
    mcap_path: Path
    outcome: LoopOutcome | None  # None when the run stopped before the loop
    failure: str | None  # why the run failed, None for a run that completed
    wall_time: float  # s from start to the end of the loop
    pids: dict[str, int]
    lost: int  # messages the recording lost (0: complete)


def run_in_process(
    config: BenchConfig,
    mcap_path: Path,
    run_id: str | None = None,
    progress: Callable[[float], None] | None = None,
) -> InProcessReport:
    """Run ``config`` once in this process (lockstep only) into ``mcap_path``.

    :raises ConfigError: a configuration the in-process hardware cannot run
        (`check_in_process`), bad input of any run (`checked_trajectory`), an ``mcap_path``
        that cannot be written."""
    check_in_process(config)
    start_ns = time.time_ns()
    trajectory = checked_trajectory(config)
    run_id = run_id or new_run_id(datetime.fromtimestamp(start_ns / 1e9, UTC))
    check_output(mcap_path, "--out")
    period = config.clock.period
    pids = {"controller": os.getpid(), "emulator": os.getpid()}
    outcome: LoopOutcome | None = None
    failure: str | None = None
    # Released in reverse: the system closes, then the emulator's and the controller's
    # end-of-run counts go in, then the recorder ends the file.
    with contextlib.ExitStack() as resources:
        recorder = resources.enter_context(
            Recorder(
                None,
                run_id,
                mcap_path,
                RecorderConfig(flush_interval=config.recording.flush_interval),
                time_base=TimeBase(start_ns, period),
                metadata={"mode": MODE},
            )
        )
        frames = DirectCanFrames(recorder, run_id, CHANNEL)
        system, emulator = in_process_system(config, frames)
        nodes = [j.drive.node for j in config.joints]
        telemetry = direct_telemetry(recorder, run_id, nodes)  # the controller's, as in a run
        drives_telemetry = direct_telemetry(recorder, run_id, ())  # the emulator's
        # Called at the end, when the loop's end and the counts are known.
        resources.callback(
            lambda: telemetry.publish_run_end(
                outcome.loop_time if outcome is not None else 0.0,
                "controller",
                frames=frames.sent("controller"),
            )
        )
        resources.callback(
            lambda: drives_telemetry.publish_run_end(
                emulator.stats.syncs * period, "emulator", frames=frames.sent("drives")
            )
        )
        resources.enter_context(contextlib.closing(system))
        emulator.on_sampled = TruthPublisher(emulator, drives_telemetry)
        emulator.on_fault = FaultEvents(drives_telemetry)
        telemetry.publish_run_metadata(
            0.0, run_metadata(config, run_id, start_ns, pids) | {"mode": MODE}
        )
        start = time.monotonic()
        try:
            system.boot()
            outcome, failure = drive_loop(
                config, system, trajectory, telemetry, StopSignal(), progress
            )
        except (BootError, SdoError) as exc:  # no drive is left enabled (DriveNetwork.boot)
            failure = str(exc)
            telemetry.publish_event(0.0, Event("error", "run failed", failure))
        finally:
            wall = time.monotonic() - start
    lost = recorder.stats().lost  # exact: the recorder is closed
    return InProcessReport(run_id, mcap_path, outcome, failure, wall, pids, lost)
