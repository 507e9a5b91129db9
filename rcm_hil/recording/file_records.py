"""A recording's records gathered by kind from the guarded walk, what the reader and the loader
share: opening the file, the loss report, and whether the recording is complete."""

import os
from collections import defaultdict
from collections.abc import Collection
from dataclasses import dataclass, field

from mcap.records import Channel, Footer, Message, Metadata, Schema, Statistics

from rcm_hil.recording.errors import RecordingError
from rcm_hil.recording.mcap_scan import Damage, NotMcapError, scan
from rcm_hil.recording.topics import LOSS_METADATA, LOST_METADATA


@dataclass(frozen=True, slots=True)
class LossReport:
    """What of a recording could not be read: (offset B, length B, reason) per damaged span."""

    path: str
    file_size: int
    damage: tuple[Damage, ...]

    def describe(self) -> str:
        """One line per damaged span, for an operator."""
        return "\n".join(
            f"{self.path}: {span.length} B"
            f"{'' if span.offset is None else f' at offset {span.offset}'} dropped: {span.reason}"
            for span in self.damage
        )


@dataclass(slots=True)
class FileRecords:
    """The records of one MCAP file by kind, in file order.

    metadata: record name → key/value map (records of the same name merged, later values
    winning); damage: what the walk could not use, to which the users add the messages they
    cannot place (:meth:`place`).
    """

    path: str
    size: int
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[Message] = field(default_factory=list)
    metadata: dict[str, dict[str, str]] = field(default_factory=lambda: defaultdict(dict))
    statistics: Statistics | None = None
    footer_seen: bool = False
    damage: list[Damage] = field(default_factory=list)

    def place(self, message: Message) -> Channel | None:
        """The channel of ``message``; ``None``, and a damage entry, when its record was lost."""
        channel = self.channels.get(message.channel_id)
        if channel is None:
            self.damage.append(
                Damage(
                    None,
                    len(message.data),
                    f"message of unknown channel id "
                    f"{message.channel_id} (its channel record was lost)",
                )
            )
        return channel

    def loss(self) -> LossReport | None:
        return LossReport(self.path, self.size, tuple(self.damage)) if self.damage else None

    def complete(self) -> bool:
        """The file ended with its footer, nothing was lost on the way to it or in it, and its
        run's controller ended with its end-of-run record."""
        # A run whose controller vanished sent what nobody counted, and one whose recorder lost
        # messages lacks them: neither is complete.
        lost = self.metadata.get(LOSS_METADATA, {}).get("lost", "0") != "0"
        return (
            self.footer_seen and not self.damage and not lost and LOST_METADATA not in self.metadata
        )


def gather(path: str | os.PathLike[str], topics: Collection[str] | None = None) -> FileRecords:
    """The records of the MCAP file at ``path``; with ``topics``, only their messages (and those
    of channels the walk could not place before the end).

    :raises RecordingError: the file cannot be opened or is not an MCAP file (bad magic, cut or
        damaged before or inside its header record).
    """
    name = os.fspath(path)
    try:
        with open(name, "rb") as stream:
            records = FileRecords(name, os.fstat(stream.fileno()).st_size)
            for item in scan(stream, records.size, topics):
                _sort(records, item)
    except NotMcapError as exc:
        raise RecordingError(name, f"not a readable MCAP file: {exc}") from None
    except OSError as exc:
        raise RecordingError(name, f"cannot read: {exc.strerror or exc}") from None
    records.metadata = dict(records.metadata)
    return records


def _sort(records: FileRecords, item: object) -> None:
    if isinstance(item, Message):
        records.messages.append(item)
    elif isinstance(item, Damage):
        records.damage.append(item)
    elif isinstance(item, Schema):
        records.schemas[item.id] = item
    elif isinstance(item, Channel):
        records.channels[item.id] = item
    elif isinstance(item, Metadata):
        records.metadata[item.name].update(item.metadata)
    elif isinstance(item, Statistics):
        records.statistics = item
    elif isinstance(item, Footer):
        records.footer_seen = True
