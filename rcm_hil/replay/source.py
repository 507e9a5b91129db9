"""A bench recording read for a replay: the run's metadata as it was published, its processes'
end-of-run counts, and every JSON message with its times, in bench-time order.

The file is read by the recording's guarded walk (:func:`rcm_hil.recording.file_records.gather`):
a file cut by SIGKILL gives what its complete chunks hold (``loss`` says what is not there).
"""

import os
from collections.abc import Mapping
from dataclasses import dataclass

import orjson

from rcm_hil.recording.errors import RecordingError
from rcm_hil.recording.file_records import LossReport, gather
from rcm_hil.recording.schemas import MESSAGE_ENCODING
from rcm_hil.recording.topics import (
    END_METADATA,
    FAULTS_METADATA,
    LOST_METADATA,
    RECORDER_METADATA,
    RUN_METADATA,
)


@dataclass(frozen=True, slots=True)
class Recorded:
    """One recorded message: its MCAP topic, ``log_time`` and ``publish_time`` (ns since the
    epoch) and its bytes as the file holds them."""

    topic: str
    log_time: int
    publish_time: int
    data: bytes


@dataclass(frozen=True, slots=True)
class Recording:
    """What a replay needs of a recording.

    metadata: the run's metadata record with each value as its publisher sent it (the
    recorder wrote non-strings as JSON text); start_ns: the run's UTC start (bench time 0), ns;
    period: its control period (s), None when the file does not say; clock: ``lockstep`` or
    ``realtime`` (None: not said); ends: role → per topic (or CAN stream) the messages that
    process said it sent (its ``run.end.<role>`` record); faults: role → faults its bus injected
    per kind; messages: in ``log_time`` order (a topic's in file order); loss: the damaged or
    missing spans of a cut file, None for a whole one.
    """

    path: str
    run_id: str
    start_ns: int
    period: float | None
    clock: str | None
    metadata: Mapping[str, object]
    ends: Mapping[str, Mapping[str, int]]
    faults: Mapping[str, Mapping[str, int]]
    messages: tuple[Recorded, ...]
    loss: LossReport | None

    @property
    def topics(self) -> list[str]:
        """The topics that hold messages, sorted."""
        return sorted({message.topic for message in self.messages})


def published_value(text: str) -> object:
    """A metadata value as its publisher sent it: the recorder wrote strings as they were and
    anything else as orjson's JSON text, so text that orjson gives back unchanged was JSON."""
    try:
        value = orjson.loads(text)
    except orjson.JSONDecodeError:
        return text
    return value if not isinstance(value, str) and orjson.dumps(value).decode() == text else text


def _counts(record: Mapping[str, str]) -> dict[str, int]:
    return {key: int(value) for key, value in record.items() if value.isdigit()}


def read_recording(path: str | os.PathLike[str]) -> Recording:
    """The recording at ``path``, for a replay.

    :raises RecordingError: the file cannot be read, is not an MCAP file, or is not the
        recording of a bench run (no run metadata).
    """
    records = gather(path)
    run = records.metadata.get(RUN_METADATA)
    if run is None:
        raise RecordingError(
            records.path,
            "not the recording of a bench run: it has no run "
            "metadata (what a replay republishes first)",
        )
    metadata = {key: published_value(value) for key, value in run.items()}
    recorder = records.metadata.get(RECORDER_METADATA, {})
    messages = []
    for message in records.messages:
        channel = records.place(message)
        if channel is not None and channel.message_encoding == MESSAGE_ENCODING:
            messages.append(
                Recorded(channel.topic, message.log_time, message.publish_time, message.data)
            )
    messages.sort(key=_log_time)  # stable: a topic's messages stay in file order
    start_ns = metadata.get("start_ns")
    if not isinstance(start_ns, int):
        start_ns = published_value(recorder.get("time_base_ns", ""))
    if not isinstance(start_ns, int):
        start_ns = messages[0].log_time if messages else 0
    config = metadata.get("config")
    clock = config.get("clock") if isinstance(config, dict) else None
    period = clock.get("period") if isinstance(clock, dict) else None
    if not isinstance(period, float):
        period = published_value(recorder.get("period_s", ""))
    run_id = metadata.get("run_id") or recorder.get("run_id")
    if not isinstance(run_id, str) or not run_id:
        raise RecordingError(records.path, "its run metadata names no run id")
    mode = metadata.get("clock")
    end_prefix, faults_prefix = f"{END_METADATA}.", f"{FAULTS_METADATA}."
    return Recording(
        records.path,
        run_id,
        start_ns,
        period if isinstance(period, float) and period > 0 else None,
        mode if isinstance(mode, str) else None,
        metadata,
        {
            name[len(end_prefix) :]: _counts(record)
            for name, record in records.metadata.items()
            if name.startswith(end_prefix) and name != LOST_METADATA
        },
        {
            name[len(faults_prefix) :]: _counts(record)
            for name, record in records.metadata.items()
            if name.startswith(faults_prefix)
        },
        tuple(messages),
        records.loss(),
    )


def _log_time(message: Recorded) -> int:
    return message.log_time
