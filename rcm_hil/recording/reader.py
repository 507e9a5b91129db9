"""Reading a run's MCAP file back into Python values, recovering what a cut file still holds.

``read_run(path)`` decodes every message with pluggable decoders (mcap's
:class:`~mcap.decoder.DecoderFactory` interface; the bench's JSON by default) and never
trusts the file: a recording cut by SIGKILL is read up to its last complete chunk, a damaged
chunk is skipped, and what was left out is listed in a :class:`LossReport`. A file that is not
an MCAP recording at all raises :class:`RecordingError` naming the file and the reason.
"""

import os
import struct
from collections import defaultdict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import orjson
from mcap.decoder import DecoderFactory
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Schema, Statistics

from rcm_hil.recording.errors import RecordingError
from rcm_hil.recording.file_records import LossReport, gather
from rcm_hil.recording.mcap_scan import Damage
from rcm_hil.recording.schemas import MESSAGE_ENCODING

__all__ = [
    "JsonDecoderFactory",
    "LossReport",
    "RecordingError",
    "RunLog",
    "read_metadata",
    "read_run",
]


class JsonDecoderFactory(DecoderFactory):
    """Decodes ``json`` channels with orjson, whatever their schema."""

    def decoder_for(
        self, message_encoding: str, schema: Schema | None
    ) -> Callable[[bytes], Any] | None:
        return orjson.loads if message_encoding == MESSAGE_ENCODING else None


@dataclass(frozen=True, slots=True)
class RunLog:
    """A recording's contents.

    channels: topic → decoded messages in file order; metadata: record name → key/value map
    (records of the same name merged, later values winning); statistics: the summary's message
    counts when the file has them; complete: the file ended with its footer, nothing was lost
    on the way to it or in it, and its run's controller ended with its end-of-run record;
    loss: what was dropped, ``None`` when nothing was; undecoded: topic → messages without a
    decoder for their encoding (not in ``channels``).
    """

    path: str
    channels: Mapping[str, list[Any]]
    metadata: Mapping[str, dict[str, str]]
    statistics: Statistics | None
    complete: bool
    loss: LossReport | None
    undecoded: Mapping[str, int]


def read_run(
    path: str | os.PathLike[str],
    decoder_factories: Sequence[DecoderFactory] = (JsonDecoderFactory(),),
) -> RunLog:
    """Read the recording at ``path``.

    :raises RecordingError: the file cannot be opened or is not an MCAP file (bad magic, cut or
        damaged before or inside its header record).
    """
    records = gather(path)
    # Messages are decoded last: a channel may be known only from the summary at the end.
    decoded: dict[str, list[Any]] = defaultdict(list)
    undecoded: dict[str, int] = defaultdict(int)
    decoders: dict[int, Callable[[bytes], Any] | None] = {}
    for message in records.messages:
        channel = records.place(message)
        if channel is None:
            continue
        if message.channel_id not in decoders:
            decoders[message.channel_id] = _decoder(
                channel, records.schemas.get(channel.schema_id), decoder_factories
            )
        decode = decoders[message.channel_id]
        if decode is None:
            undecoded[channel.topic] += 1
            continue
        try:
            decoded[channel.topic].append(decode(message.data))
        except ValueError as exc:  # orjson.JSONDecodeError and most decoders' errors
            records.damage.append(
                Damage(None, len(message.data), f"undecodable message on {channel.topic}: {exc}")
            )
    return RunLog(
        records.path,
        dict(decoded),
        records.metadata,
        records.statistics,
        complete=records.complete(),
        loss=records.loss(),
        undecoded=dict(undecoded),
    )


def _decoder(
    channel: Channel, schema: Schema | None, factories: Sequence[DecoderFactory]
) -> Callable[[bytes], Any] | None:
    for factory in factories:
        decode = factory.decoder_for(channel.message_encoding, schema)
        if decode is not None:
            return decode
    return None


def read_metadata(path: str | os.PathLike[str]) -> dict[str, dict[str, str]]:
    """The metadata records of a finished recording, found through its summary (no message is
    read); empty when the file has no summary (a cut file: `read_run` recovers it)."""
    try:
        with open(path, "rb") as stream:
            return {m.name: dict(m.metadata) for m in make_reader(stream).iter_metadata()}
    except (OSError, McapError, ValueError, struct.error):
        return {}
