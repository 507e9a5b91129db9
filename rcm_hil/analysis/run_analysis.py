"""One run's analysis: every metric of ``rcm-hil analyze``, the events, and the series the
figures draw, from a loaded recording (no I/O here)."""

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from rcm_hil.analysis.can_bus import can_metrics, frames_usable
from rcm_hil.analysis.events import RunEvent, event_metrics, faults_injected, run_events
from rcm_hil.analysis.friction import friction_metrics
from rcm_hil.analysis.metric_table import (
    POSITION,
    TORQUE,
    TORQUE_RATE,
    VELOCITY,
    Metric,
    per_joint,
)
from rcm_hil.analysis.metrics import max_abs, rms, tracking_metrics
from rcm_hil.analysis.series import ControlSeries, control_period, control_series, truth_at
from rcm_hil.analysis.timing import timing_metrics
from rcm_hil.analysis.tip import tip_error_mm, tip_metrics
from rcm_hil.controllers.fsmcc import COMPENSATED_JOINTS
from rcm_hil.model.params import ModelParams
from rcm_hil.recording.errors import RecordingError
from rcm_hil.recording.loader import RunData
from rcm_hil.recording.topics import RUN_METADATA
from rcm_hil.telemetry import keys

_STATE = keys.CONTROLLER_STATE.channel
_CAN = keys.CAN.channel


@dataclass(frozen=True, slots=True)
class RunInfo:
    """What run a recording is: its file, identity and provenance (``None`` where the file
    does not say), whether it is complete, what of it is lost, and the skip applied (s)."""

    path: str
    run_id: str | None
    controller: str | None
    trajectory: str | None
    clock: str | None
    git_commit: str | None
    git_dirty: bool | None
    complete: bool
    loss: tuple[str, ...]
    skip: float

    @property
    def title(self) -> str:
        """How the report names the run: controller on trajectory, run id."""
        what = " on ".join(x for x in (self.controller, self.trajectory) if x) or "run"
        return f"{what} ({self.run_id})" if self.run_id else what


@dataclass(frozen=True, slots=True)
class RunSeries:
    """What the figures draw: every control cycle, the tip error per cycle (mm), the true
    friction at each cycle (N·m, N·m, N; NaN where the truth has no sample; ``None`` without
    an estimate to compare it with), the control period (s) and the skip (s)."""

    control: ControlSeries
    tip_error_mm: np.ndarray
    friction: np.ndarray | None
    period: float
    skip: float


@dataclass(frozen=True, slots=True)
class RunAnalysis:
    """The metrics of one run (in report order), its events and injected faults, its series."""

    info: RunInfo
    metrics: tuple[Metric, ...]
    events: tuple[RunEvent, ...]
    faults_injected: Mapping[str, Mapping[str, int]]
    series: RunSeries

    def value(self, key: str) -> float | None:
        """The metric ``key``'s value, ``None`` when this run has no such metric."""
        return next((m.value for m in self.metrics if m.key == key), None)

    def to_json(self) -> dict[str, Any]:
        """What ``analyze --json`` prints: values in the units the metrics name."""
        info = self.info
        return {
            "file": info.path,
            "run": {
                "run_id": info.run_id,
                "controller": info.controller,
                "trajectory": info.trajectory,
                "clock": info.clock,
                "git_commit": info.git_commit,
                "git_dirty": info.git_dirty,
                "skip_s": info.skip,
            },
            "complete": info.complete,
            "loss": list(info.loss),
            "metrics": {
                m.key: {"value": m.value, "unit": m.unit, "label": m.label, "section": m.section}
                for m in self.metrics
            },
            "events": [
                {"t": e.t, "level": e.level, "source": e.source, "message": e.message}
                for e in self.events
            ],
            "faults_injected": {side: dict(kinds) for side, kinds in self.faults_injected.items()},
        }


def analyze_run(run: RunData, skip: float = 0.0) -> RunAnalysis:
    """Every metric of ``run``; the tracking, tip and friction metrics leave out the approach
    move's cycles and those before bench time ``skip`` (s: the start-up transient), timing, CAN
    and events count the whole run.

    :raises RecordingError: nothing to analyse (no control cycle), or ``skip`` leaves fewer
        than two cycles.
    """
    config = run.config
    control = control_series(run)
    period = control_period(run, control.t)
    after = (control.t >= skip) & ~control.approach
    kept = control.select(after)
    if len(kept) < 2:
        raise RecordingError(
            run.path,
            f"--skip {skip:g} s leaves {len(kept)} control cycles "
            f"(they end at bench time {control.t[-1]:.3f} s)",
        )
    if not kept.t[-1] > kept.t[0]:
        raise RecordingError(run.path, f"the bench time of {_STATE} does not advance")
    tip = tip_error_mm(control.q, control.q_ref, _d5(config))
    friction = truth_at(run, control.t, period, "friction") if control.f_hat is not None else None
    metrics = _tracking(kept)
    metrics += tip_metrics(tip[after])
    if friction is not None:
        metrics += friction_metrics(kept.f_hat, friction[after], COMPENSATED_JOINTS)
    missing = run.missing
    lost_states = missing[_STATE].missing if _STATE in missing else 0
    metrics += timing_metrics(control, period, lost_states)
    injected = faults_injected(run.metadata)
    if _CAN in run and frames_usable(run[_CAN]):
        bus = config.get("bus")
        bitrate = bus.get("bitrate") if isinstance(bus, dict) else None
        bitrate = float(bitrate) if isinstance(bitrate, int | float) and bitrate > 0 else None
        lost_frames = missing[_CAN].missing if _CAN in missing else 0
        metrics += can_metrics(run[_CAN], period, bitrate, lost_frames, injected)
    events = run_events(run)
    metrics += event_metrics(events)
    return RunAnalysis(
        _info(run, skip),
        tuple(metrics),
        events,
        injected,
        RunSeries(control, tip, friction, period, skip),
    )


def _tracking(series: ControlSeries) -> list[Metric]:
    # the mean step, so that a cycle missing from the recording leaves the duration right
    dt = float(series.t[-1] - series.t[0]) / (len(series) - 1)
    m = tracking_metrics(series.q, series.q_ref, series.dq, series.dq_ref, series.tau, dt)
    return [
        *per_joint("tracking", "rms_error", "RMS position error", POSITION, m.rms_error),
        *per_joint("tracking", "max_error", "max position error", POSITION, m.max_error),
        *per_joint(
            "tracking", "rms_velocity_error", "RMS velocity error", VELOCITY, m.rms_velocity_error
        ),
        *per_joint(
            "effort",
            "chattering",
            "chattering (total variation of τ per s)",
            TORQUE_RATE,
            m.chattering,
        ),
        *per_joint(
            "effort", "hp_torque_rms", "RMS of τ above 20 Hz", TORQUE, m.high_pass_torque_rms
        ),
        *per_joint("effort", "rms_torque", "RMS torque", TORQUE, m.rms_torque),
        *per_joint("effort", "peak_torque", "peak torque", TORQUE, m.peak_torque),
        *_actual_torque(series),
    ]


def _actual_torque(series: ControlSeries) -> list[Metric]:
    """What the drives report they produced (0x6077), beside what was commanded."""
    if series.tau_actual is None:
        return []
    actual = series.tau_actual
    return [
        *per_joint("effort", "rms_torque_actual", "RMS torque actual (drive)", TORQUE, rms(actual)),
        *per_joint(
            "effort", "peak_torque_actual", "peak torque actual (drive)", TORQUE, max_abs(actual)
        ),
    ]


def _d5(config: Mapping[str, Any]) -> float:
    model = config.get("model")
    d5 = model.get("d5") if isinstance(model, dict) else None
    return float(d5) if isinstance(d5, int | float) else ModelParams().d5


def _info(run: RunData, skip: float) -> RunInfo:
    config, meta = run.config, run.metadata.get(RUN_METADATA, {})

    def component(name: str) -> str | None:
        value = config.get(name)
        return value.get("type") if isinstance(value, dict) else None

    return RunInfo(
        path=run.path,
        run_id=meta.get("run_id"),
        controller=component("controller"),
        trajectory=component("trajectory"),
        clock=meta.get("clock"),
        git_commit=meta.get("git_commit"),
        git_dirty={"true": True, "false": False}.get(meta.get("git_dirty", "")),
        complete=run.complete,
        loss=tuple(run.describe_loss()),
        skip=skip,
    )
