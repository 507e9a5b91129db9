"""A bench run's MCAP file as numpy arrays: each topic's fields as columns, with the run's
metadata and what of the run the file does not hold.

``load_run(path)["/controller/state"]["q"]`` is an (N, 3) array (rad, rad, m), ``["t"]`` the
bench times (s), ``["seq"]`` the sequence numbers; every field of
:mod:`rcm_hil.recording.schemas`, in its SI unit, converted as :mod:`columns` says. A file cut
by SIGKILL gives what its complete chunks hold, and :attr:`RunData.missing` and
:meth:`RunData.describe_loss` say what is not there; a file that is not MCAP, or not a
recording of the bench, raises :class:`RecordingError`.

Messages of one channel are decoded by one ``orjson`` call over all of them (about 10× fewer
calls than one per message), and topics not asked for are skipped unparsed
(:mod:`mcap_scan`): ``benchmarks/load.py`` measures the rate against the bare mcap reader.
"""

import os
from collections import defaultdict
from collections.abc import Collection, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import orjson

from rcm_hil.recording.columns import columns
from rcm_hil.recording.errors import RecordingError
from rcm_hil.recording.file_records import FileRecords, LossReport, gather
from rcm_hil.recording.mcap_scan import Damage
from rcm_hil.recording.schemas import MESSAGE_ENCODING, SCHEMAS
from rcm_hil.recording.topics import END_METADATA, RECORDER_METADATA, RUN_METADATA
from rcm_hil.telemetry import keys


@dataclass(frozen=True, slots=True)
class TopicArrays:
    """One topic: field name → array with one row per message, in file order."""

    topic: str
    fields: Mapping[str, np.ndarray]

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.fields[name]
        except KeyError:
            raise KeyError(
                f"{self.topic} has no field {name!r} (it has {', '.join(self.fields) or 'none'})"
            ) from None

    def __contains__(self, name: object) -> bool:
        return name in self.fields

    def __len__(self) -> int:
        return len(next(iter(self.fields.values()))) if self.fields else 0


@dataclass(frozen=True, slots=True)
class TopicLoss:
    """What one topic's sequence numbers say: messages in the file, messages missing from it
    (gaps, and the tail where the sender's own count is known), the sender's count (``None``
    when the file lacks its end-of-run record: a cut file) and the last bench time (s)."""

    received: int
    missing: int
    sent: int | None
    last_t: float


@dataclass(frozen=True, slots=True)
class RunData:
    """A run's recording as arrays.

    topics: topic → arrays; metadata: record name → key/value map (``run``: the resolved
    configuration as JSON text, versions, run id, clock mode, git commit …); complete: as
    :func:`rcm_hil.recording.reader.read_run` says it; loss: the damaged spans of the file,
    ``None`` when there are none; missing: per sequence-numbered topic, what is not in the
    file; undecoded: topic → messages in an encoding other than JSON (left out).
    """

    path: str
    topics: Mapping[str, TopicArrays]
    metadata: Mapping[str, Mapping[str, str]]
    complete: bool
    loss: LossReport | None
    missing: Mapping[str, TopicLoss]
    undecoded: Mapping[str, int]

    def __getitem__(self, topic: str) -> TopicArrays:
        try:
            return self.topics[topic]
        except KeyError:
            raise KeyError(
                f"{self.path}: no messages on {topic} (topics: "
                f"{', '.join(sorted(self.topics)) or 'none'})"
            ) from None

    def __contains__(self, topic: object) -> bool:
        return topic in self.topics

    @property
    def config(self) -> dict[str, Any]:
        """The run's resolved configuration, ``{}`` when the file does not hold it."""
        text = self.metadata.get(RUN_METADATA, {}).get("config")
        try:
            config = orjson.loads(text) if text else {}
        except orjson.JSONDecodeError:
            return {}
        return config if isinstance(config, dict) else {}

    def describe_loss(self) -> list[str]:
        """What of the run is not in the file, one line each; empty for a complete file."""
        lines = self.loss.describe().splitlines() if self.loss is not None else []
        for topic, loss in self.missing.items():
            if loss.missing:
                lines.append(
                    f"{topic}: {loss.missing} of {loss.received + loss.missing} messages missing"
                )
            elif loss.sent is None and not self.complete:
                lines.append(
                    f"{topic}: {loss.received} messages to bench time "
                    f"{loss.last_t:.3f} s; what followed is not in the file"
                )
        duration = self.config.get("duration")
        if lines and isinstance(duration, int | float):
            lines.append(f"the run was configured for {duration:g} s of bench time")
        return lines


def load_run(path: str | os.PathLike[str], topics: Collection[str] | None = None) -> RunData:
    """The bench recording at ``path`` as arrays; with ``topics``, only those topics.

    :raises RecordingError: the file cannot be read, is not an MCAP file, or is not a recording
        of the bench (no bench metadata and no bench channel).
    """
    records = gather(path, topics)
    if not _from_the_bench(records):
        raise RecordingError(
            records.path,
            "an MCAP file, but not a recording of the bench: "
            "no run or recorder metadata and no bench channel",
        )
    raw: dict[str, list[bytes]] = defaultdict(list)
    undecoded: dict[str, int] = defaultdict(int)
    for message in records.messages:
        channel = records.place(message)
        if channel is None or (topics is not None and channel.topic not in topics):
            continue
        if channel.message_encoding == MESSAGE_ENCODING:
            raw[channel.topic].append(message.data)
        else:
            undecoded[channel.topic] += 1
    arrays = {
        topic: TopicArrays(topic, columns(list(_decode(records, topic, data))))
        for topic, data in raw.items()
    }
    arrays = {topic: table for topic, table in arrays.items() if len(table)}
    return RunData(
        records.path,
        arrays,
        records.metadata,
        records.complete(),
        records.loss(),
        _missing(arrays, records.metadata),
        dict(undecoded),
    )


def _from_the_bench(records: FileRecords) -> bool:
    if RUN_METADATA in records.metadata or RECORDER_METADATA in records.metadata:
        return True
    named = {schema.id: schema.name for schema in records.schemas.values()}
    return any(named.get(channel.schema_id) in SCHEMAS for channel in records.channels.values())


def _decode(records: FileRecords, topic: str, data: list[bytes]) -> Iterator[Any]:
    """The decoded messages; one that does not parse is damage, the others are kept."""
    try:
        yield from orjson.loads(b"[" + b",".join(data) + b"]")
        return
    except orjson.JSONDecodeError:
        pass  # find the bad ones one by one
    for item in data:
        try:
            yield orjson.loads(item)
        except orjson.JSONDecodeError as exc:
            records.damage.append(Damage(None, len(item), f"undecodable message on {topic}: {exc}"))


def _sent_counts(metadata: Mapping[str, Mapping[str, str]]) -> dict[str, int]:
    """Topic → messages its publisher says it sent (the ``run.end.<role>`` records)."""
    sent = {}
    for name, counts in metadata.items():
        if name.startswith(f"{END_METADATA}."):
            for topic, count in counts.items():
                if count.isdigit():
                    sent[topic] = int(count)
    return sent


def _missing(
    arrays: Mapping[str, TopicArrays], metadata: Mapping[str, Mapping[str, str]]
) -> dict[str, TopicLoss]:
    sent = _sent_counts(metadata)
    losses = {}
    for topic, table in arrays.items():
        if "seq" not in table or table["seq"].dtype.kind not in "iu":
            continue
        last_t = float(table["t"][-1]) if "t" in table and table["t"].dtype.kind == "f" else 0.0
        if topic == keys.CAN.channel and "sender" in table:
            # a frame's seq is its sender's, counted from the first the recorder saw (it joins
            # the bus as one more member after the drives booted)
            missing = sum(
                _gaps(table["seq"][table["sender"] == sender])
                for sender in np.unique(table["sender"])
            )
            losses[topic] = TopicLoss(len(table), missing, None, last_t)
            continue
        seq = table["seq"]
        received = len(np.unique(seq))
        expected = int(seq.max()) + 1
        if topic in sent:
            expected = max(expected, sent[topic])
        losses[topic] = TopicLoss(len(table), expected - received, sent.get(topic), last_t)
    return losses


def _gaps(seq: np.ndarray) -> int:
    """Numbers absent from ``seq`` between its lowest and its highest."""
    return int(seq.max()) - int(seq.min()) + 1 - len(np.unique(seq))
