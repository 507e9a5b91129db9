"""What happened in a run besides the cycles: its ``/events``, the drives' state changes and
emergencies, and the faults injected on each side of the bus."""

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from rcm_hil.analysis.metric_table import Metric
from rcm_hil.recording.loader import RunData, TopicArrays
from rcm_hil.recording.topics import FAULTS_METADATA
from rcm_hil.telemetry import keys
from rcm_hil.telemetry.messages import LOG_LEVELS, PROTECTIVE_STOP

_LEVEL_NAMES = {number: name for name, number in LOG_LEVELS.items()}


@dataclass(frozen=True, slots=True)
class RunEvent:
    """One line of the run's log: bench time (s), level name, who, what."""

    t: float
    level: str
    source: str
    message: str


def run_events(run: RunData) -> tuple[RunEvent, ...]:
    """The run's events and its drives' state changes and EMCYs, in bench-time order."""
    events: list[RunEvent] = []
    if keys.EVENTS.channel in run:
        log = run[keys.EVENTS.channel]
        for t, level, name, message in zip(
            _field(log, "t", np.nan),
            _field(log, "level", 0),
            _field(log, "name", ""),
            _field(log, "message", ""),
            strict=True,
        ):
            events.append(RunEvent(float(t), _level_name(level), str(name), str(message)))
    for topic, table in run.topics.items():
        parsed = keys.parse_channel(topic)
        if parsed is not None and parsed[0] is keys.DRIVE_STATUS:
            events.extend(_drive_changes(f"drive {parsed[1]}", table))
    events.sort(key=lambda event: event.t)
    return tuple(events)


def _level_name(level: object) -> str:
    """foxglove.Log's numeric level by name ("unknown" for a level that is not one)."""
    try:
        return _LEVEL_NAMES.get(int(level), "unknown")
    except (TypeError, ValueError):  # NaN: a message without a level
        return "unknown"


def _field(table: TopicArrays, name: str, missing: object) -> np.ndarray | list:
    return table[name] if name in table else [missing] * len(table)


def _drive_changes(source: str, status: TopicArrays) -> list[RunEvent]:
    changes = []
    state = emcy = None
    for t, now, fault in zip(
        _field(status, "t", np.nan),
        _field(status, "state", ""),
        _field(status, "emcy", None),
        strict=True,
    ):
        if now != state:
            changes.append(RunEvent(float(t), "info", source, f"state: {now}"))
            state = now
        fault = fault if isinstance(fault, dict) else None  # NaN: a column of nulls
        if fault is not None and fault != emcy:
            changes.append(
                RunEvent(
                    float(t),
                    "error",
                    source,
                    f"EMCY 0x{int(fault.get('code', 0)):04X}: {fault.get('text', '')}",
                )
            )
        emcy = fault
    return changes


def faults_injected(metadata: Mapping[str, Mapping[str, str]]) -> dict[str, dict[str, int]]:
    """Side (``controller``, ``emulator``) → fault kind → how many its bus injected."""
    prefix = f"{FAULTS_METADATA}."
    return {
        name[len(prefix) :]: {kind: int(n) for kind, n in counts.items() if n.isdigit()}
        for name, counts in metadata.items()
        if name.startswith(prefix)
    }


def event_metrics(events: tuple[RunEvent, ...]) -> list[Metric]:
    """Counts of events by weight, and when the run was stopped, if it was."""
    levels = [event.level for event in events]
    metrics = [
        Metric(
            "events", "events", "events (log, drive states, EMCYs)", "events", float(len(events))
        ),
        Metric("warnings", "events", "warnings", "events", float(levels.count("warning"))),
        Metric(
            "errors",
            "events",
            "errors and fatal events",
            "events",
            float(levels.count("error") + levels.count("fatal")),
        ),
    ]
    stops = [event.t for event in events if event.source == PROTECTIVE_STOP]
    if stops:
        metrics.append(
            Metric(
                "protective_stop_time", "events", "bench time of the protective stop", "s", stops[0]
            )
        )
    return metrics
