"""A guarded walk over the records of an MCAP file, for files that may be cut or corrupted.

mcap's own readers trust the file: the seeking reader needs the summary a killed recorder never
wrote, and the stream reader gives up (or allocates what a corrupted length says) at the first
bad byte. This walk frames the top-level records itself, checks every length against the bytes
left in the file before reading, and hands the contents to mcap's record parsers. A chunk whose
framing is intact but whose contents are damaged (CRC, compression) is skipped and the walk goes
on; damaged framing ends the walk, keeping everything before it.

A chunk is decompressed a step at a time, so that memory follows the bytes really there, never
the size a corrupted header claims, and its records are framed here as well: a message on a
topic the caller did not ask for costs two ``struct`` unpacks, not a record object (a bench run
has about nine CAN frames per controller state).
"""

import struct
import zlib
from collections.abc import Collection, Iterator
from dataclasses import dataclass
from io import BytesIO
from typing import BinaryIO

import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    DataEnd,
    Footer,
    Header,
    McapRecord,
    Message,
    Metadata,
    Schema,
    Statistics,
)

MAGIC = b"\x89MCAP0\r\n"
_RECORD_HEAD = struct.Struct("<BQ")
#: Largest chunk this reader decompresses, B. The recorder's chunks are about 1 MiB; a larger
#: claimed size is a corrupted field, and decompressing it could exhaust memory.
MAX_CHUNK_BYTES = 1 << 30
_COMPRESSIONS = ("", "zstd")
#: Bytes drawn from a zstd frame at a time, B.
_DECOMPRESS_STEP = 1 << 20
_MESSAGE_FIXED = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time

_PARSERS = {
    Opcode.HEADER: Header.read,
    Opcode.SCHEMA: Schema.read,
    Opcode.CHANNEL: Channel.read,
    Opcode.CHUNK: Chunk.read,
    Opcode.METADATA: Metadata.read,
    Opcode.STATISTICS: Statistics.read,
    Opcode.DATA_END: DataEnd.read,
    Opcode.FOOTER: Footer.read,
}
_PARSED = frozenset((*_PARSERS, Opcode.MESSAGE))
# Indexes and attachments are skipped by length: the walk rebuilds what it needs.
_KNOWN = frozenset(int(opcode) for opcode in Opcode)
# What mcap's parsers and zstandard raise on bytes that do not parse.
PARSE_ERRORS = (
    McapError,
    struct.error,
    UnicodeDecodeError,
    ValueError,
    OverflowError,
    zstandard.ZstdError,
)


class NotMcapError(ValueError):
    """The file does not start like an MCAP file: nothing can be recovered."""


@dataclass(frozen=True, slots=True)
class Damage:
    """Bytes the recording could not use: file offset (B; ``None`` for one message, whose place
    in its chunk is not tracked), length (B) and why."""

    offset: int | None
    length: int
    reason: str


ScanItem = McapRecord | Damage


def _parse(opcode: int, content: bytes) -> McapRecord:
    data = ReadDataStream(BytesIO(content))
    if opcode == Opcode.MESSAGE:
        return Message.read(data, len(content))
    return _PARSERS[opcode](data)


class _TopicFilter:
    """Which messages a walk keeps: all, or those of ``topics`` and those whose channel is not
    known yet (the summary at the end may name it)."""

    __slots__ = ("skipped", "topics")

    def __init__(self, topics: Collection[str] | None) -> None:
        self.topics = None if topics is None else frozenset(topics)
        self.skipped: set[int] = set()  # ids of channels not asked for

    def learn(self, channel: Channel) -> None:
        if self.topics is not None and channel.topic not in self.topics:
            self.skipped.add(channel.id)


def _unzstd(data: bytes, expected: int) -> bytes:
    """The first zstd frame in ``data``, decompressed up to just past ``expected`` bytes."""
    pieces: list[bytes] = []
    total = 0
    with zstandard.ZstdDecompressor().stream_reader(data) as reader:
        while total <= expected:
            piece = reader.read(_DECOMPRESS_STEP)
            if not piece:
                break
            pieces.append(piece)
            total += len(piece)
    return b"".join(pieces)


def _decompressed(chunk: Chunk) -> bytes:
    """The records of ``chunk`` as bytes, checked against its claimed size and CRC."""
    if chunk.compression not in _COMPRESSIONS:
        raise ValueError(f"unsupported chunk compression {chunk.compression!r}")
    if chunk.uncompressed_size > MAX_CHUNK_BYTES:
        raise ValueError(
            f"chunk claims {chunk.uncompressed_size} uncompressed bytes (limit {MAX_CHUNK_BYTES})"
        )
    if chunk.compression == "zstd":
        content_size = zstandard.frame_content_size(chunk.data)
        if content_size not in (-1, chunk.uncompressed_size):
            raise ValueError(
                f"zstd frame holds {content_size} bytes, chunk says {chunk.uncompressed_size}"
            )
        data = _unzstd(chunk.data, chunk.uncompressed_size)
    else:
        data = chunk.data
    if len(data) != chunk.uncompressed_size:
        raise ValueError(f"chunk of {len(data)} uncompressed bytes says {chunk.uncompressed_size}")
    if chunk.uncompressed_crc and zlib.crc32(data) != chunk.uncompressed_crc:
        raise ValueError("uncompressed chunk fails its CRC")
    return data


def _chunk_records(chunk: Chunk, wanted: _TopicFilter) -> list[McapRecord]:
    """The schemas, channels and wanted messages inside ``chunk``.

    :raises ValueError: (or another of :data:`PARSE_ERRORS`) damaged contents: the chunk as a
        whole is then unusable, nothing of it is returned.
    """
    data = _decompressed(chunk)
    records: list[McapRecord] = []
    head, fixed, skipped = _RECORD_HEAD, _MESSAGE_FIXED, wanted.skipped
    offset, end = 0, len(data)
    while offset < end:
        if end - offset < head.size:
            raise ValueError("chunk ends inside a record's opcode and length")
        opcode, length = head.unpack_from(data, offset)
        start = offset + head.size
        offset = start + length
        if offset > end:
            raise ValueError(f"record of {length} B runs past the end of its chunk")
        if opcode == Opcode.MESSAGE:
            if length < fixed.size:
                raise ValueError(f"message record of {length} B, shorter than its header")
            channel_id, sequence, log_time, publish_time = fixed.unpack_from(data, start)
            if channel_id not in skipped:
                records.append(
                    Message(
                        channel_id=channel_id,
                        log_time=log_time,
                        data=data[start + fixed.size : offset],
                        publish_time=publish_time,
                        sequence=sequence,
                    )
                )
        elif opcode in (Opcode.SCHEMA, Opcode.CHANNEL):
            record = _parse(opcode, data[start:offset])
            if isinstance(record, Channel):
                wanted.learn(record)
            records.append(record)
    return records


def scan(stream: BinaryIO, size: int, topics: Collection[str] | None = None) -> Iterator[ScanItem]:
    """Yield the records of the MCAP file in ``stream`` (``size`` bytes) and its damage, in order.

    Chunks are opened: their schemas, channels and messages are yielded in their place. The
    walk ends after the footer and its closing magic, or at the first damage it cannot step
    over (the yielded :class:`Damage` then covers the rest of the file). With ``topics``, the
    messages of channels known to be on other topics are left out.

    :raises NotMcapError: no MCAP magic or no header record at the start.
    """
    if stream.read(len(MAGIC)) != MAGIC:
        raise NotMcapError("does not start with the MCAP magic")
    offset = len(MAGIC)
    first = True
    wanted = _TopicFilter(topics)
    while True:
        left = size - offset
        head = stream.read(_RECORD_HEAD.size)
        if len(head) < _RECORD_HEAD.size:
            if first:
                raise NotMcapError("cut before the header record")
            yield Damage(
                offset,
                left,
                "file ends without a footer (recording cut)"
                if left == 0
                else "file cut inside a record's opcode and length",
            )
            return
        opcode, length = _RECORD_HEAD.unpack(head)
        if first and opcode != Opcode.HEADER:
            raise NotMcapError(f"first record has opcode 0x{opcode:02X}, not a header")
        if opcode not in _KNOWN:
            yield Damage(
                offset, left, f"unknown opcode 0x{opcode:02X} at offset {offset}: corrupted framing"
            )
            return
        name = Opcode(opcode).name.lower()
        if length > left - _RECORD_HEAD.size:
            if first:
                raise NotMcapError("cut inside the header record")
            yield Damage(
                offset,
                left,
                f"{name} record of {length} B at offset {offset} runs "
                f"past the end of the file (cut or corrupted length)",
            )
            return
        if opcode not in _PARSED:
            stream.seek(length, 1)
        else:
            content = stream.read(length)
            try:
                record = _parse(opcode, content)
                if opcode == Opcode.CHUNK:
                    records = _chunk_records(record, wanted)
                elif isinstance(record, Message) and record.channel_id in wanted.skipped:
                    records = []
                else:
                    records = [record]
                    if isinstance(record, Channel):
                        wanted.learn(record)
            # a chunk too large for the memory left is damage to the reader, not a crash
            except (*PARSE_ERRORS, MemoryError) as exc:
                if first:
                    raise NotMcapError(f"unreadable header record: {exc}") from None
                yield Damage(
                    offset,
                    _RECORD_HEAD.size + length,
                    f"{name} record at offset {offset} is damaged: {exc}",
                )
            else:
                yield from records
                if opcode == Opcode.FOOTER:
                    tail_at = offset + _RECORD_HEAD.size + length
                    if stream.read(len(MAGIC)) != MAGIC:
                        yield Damage(tail_at, size - tail_at, "no closing magic after footer")
                    return
        first = False
        offset += _RECORD_HEAD.size + length
