"""A chunked MCAP writer whose message path is two ``struct`` packs and two appends.

mcap's :class:`mcap.writer.Writer` spends about 4.5 µs of Python per message (a ``Message``
object, six packs and two seeks in a ``BytesIO``, an index tuple): at 1 kHz, eleven messages a
cycle, that was 70 % of the recorder's work. This writer builds the message records of the open
chunk and their message index entries directly in ``bytearray`` buffers (about 1 µs a message)
and leaves every other record to mcap's own record classes. Its output is byte for byte the
output of ``Writer(stream, chunk_size, CompressionType.ZSTD)`` with its other defaults (message,
chunk, attachment and metadata indexes, chunk and summary CRCs, statistics, repeated schemas and
channels, summary offsets) for the same calls — the tests check exactly that.
"""

import struct
import zlib
from typing import BinaryIO

import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)

MAGIC = b"\x89MCAP0\r\n"
# Message record: opcode, record length, channel id, sequence, log time, publish time, data.
_MESSAGE_HEAD = struct.Struct("<BQHIQQ")
_MESSAGE_FIXED = _MESSAGE_HEAD.size - 9  # content bytes before the data
_INDEX_ENTRY = struct.Struct("<QQ")  # log time, offset of the message in the chunk's records
_INDEX_HEAD = struct.Struct("<BQHI")  # opcode, record length, channel id, entries' length
_FOOTER_PREFIX = struct.Struct("<BQQQ")  # what the summary CRC covers of the footer


class McapWriter:
    """Write an MCAP file to ``stream`` (binary, positioned at its start): header at once, then
    zstd chunks of about ``chunk_size`` uncompressed bytes, then :meth:`finish`'s summary.

    Times are ns, ids as :meth:`register_schema` and :meth:`register_channel` return them.
    Not thread-safe: one writer thread.
    """

    def __init__(self, stream: BinaryIO, chunk_size: int, library: str) -> None:
        """:param chunk_size: uncompressed bytes after which the open chunk is closed, B.
        :param library: the header's ``library`` field (who wrote the file)."""
        self._stream = stream
        self._chunk_size = chunk_size
        self._records = RecordBuilder()  # records outside chunks, written out at once
        self._chunk = bytearray()  # records of the open chunk
        self._indexes: dict[int, bytearray] = {}  # channel id → index entries of the open chunk
        self._chunk_messages = 0
        self._chunk_start = self._chunk_end = 0  # log times of the open chunk, ns
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._message_counts: dict[int, int] = {}  # channel id → messages, in order first seen
        self._message_start = self._message_end = 0  # log times of the whole file, ns
        stream.write(MAGIC)
        Header(profile="", library=library).write(self._records)
        self._write_records()

    # -- data section -----------------------------------------------------------------------

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Add a schema (its record goes in the open chunk); returns its id, from 1."""
        schema = Schema(id=len(self._schemas) + 1, data=data, encoding=encoding, name=name)
        self._schemas.append(schema)
        self._add_to_chunk(schema)
        return schema.id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int) -> int:
        """Add a channel (its record goes in the open chunk); returns its id, from 1.

        :param schema_id: a registered schema's id, or 0 for none.
        """
        channel = Channel(
            id=len(self._channels) + 1,
            topic=topic,
            message_encoding=message_encoding,
            metadata={},
            schema_id=schema_id,
        )
        self._channels.append(channel)
        self._add_to_chunk(channel)
        return channel.id

    def _add_to_chunk(self, record: Schema | Channel) -> None:
        builder = RecordBuilder()
        record.write(builder)
        self._chunk += builder.end()
        self._close_full_chunk()

    def add_message(
        self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int
    ) -> None:
        """Add one message to the open chunk; closes the chunk once it is full.

        :param sequence: u32.
        """
        chunk = self._chunk
        index = self._indexes.get(channel_id)
        if index is None:
            index = self._indexes[channel_id] = bytearray()
        index += _INDEX_ENTRY.pack(log_time, len(chunk))
        chunk += _MESSAGE_HEAD.pack(
            Opcode.MESSAGE, _MESSAGE_FIXED + len(data), channel_id, sequence, log_time, publish_time
        )
        chunk += data
        if not self._chunk_messages:
            self._chunk_start = self._chunk_end = log_time
        elif log_time < self._chunk_start:
            self._chunk_start = log_time
        elif log_time > self._chunk_end:
            self._chunk_end = log_time
        self._chunk_messages += 1
        if len(chunk) > self._chunk_size:
            self._close_chunk()

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """Write a metadata record at once (outside the open chunk)."""
        offset = self._stream.tell()
        Metadata(name=name, metadata=data).write(self._records)
        self._metadata_indexes.append(
            MetadataIndex(offset=offset, length=self._records.count, name=name)
        )
        self._write_records()

    def flush(self) -> None:
        """Close the open chunk if it holds a message, and flush the stream (no fsync)."""
        self._close_chunk()
        self._stream.flush()

    def _close_full_chunk(self) -> None:
        if len(self._chunk) > self._chunk_size:
            self._close_chunk()

    def _close_chunk(self) -> None:
        """Write the open chunk and its message indexes, if it holds a message."""
        if not self._chunk_messages:
            return  # its schema and channel records stay for the next chunk
        data = bytes(self._chunk)
        compressed = zstandard.compress(data)
        start = self._stream.tell()
        Chunk(
            compression="zstd",
            data=compressed,
            message_start_time=self._chunk_start,
            message_end_time=self._chunk_end,
            uncompressed_crc=zlib.crc32(data),
            uncompressed_size=len(data),
        ).write(self._records)
        chunk_length = self._records.count
        self._write_records()
        index_start = start + chunk_length
        offsets: dict[int, int] = {}
        indexes = bytearray()
        counts = self._message_counts
        for channel_id, entries in self._indexes.items():
            offsets[channel_id] = index_start + len(indexes)
            indexes += _INDEX_HEAD.pack(
                Opcode.MESSAGE_INDEX, 6 + len(entries), channel_id, len(entries)
            )
            indexes += entries
            counts[channel_id] = counts.get(channel_id, 0) + len(entries) // _INDEX_ENTRY.size
        self._stream.write(indexes)
        self._chunk_indexes.append(
            ChunkIndex(
                message_start_time=self._chunk_start,
                message_end_time=self._chunk_end,
                chunk_start_offset=start,
                chunk_length=chunk_length,
                message_index_offsets=offsets,
                message_index_length=len(indexes),
                compression="zstd",
                compressed_size=len(compressed),
                uncompressed_size=len(data),
            )
        )
        if len(self._chunk_indexes) == 1:
            self._message_start, self._message_end = self._chunk_start, self._chunk_end
        else:
            self._message_start = min(self._message_start, self._chunk_start)
            self._message_end = max(self._message_end, self._chunk_end)
        self._chunk.clear()
        self._indexes.clear()
        self._chunk_messages = 0

    def _write_records(self) -> None:
        self._stream.write(self._records.end())

    # -- summary ----------------------------------------------------------------------------

    def finish(self) -> None:
        """Close the open chunk, write the data end, the summary and the footer (the stream
        stays open)."""
        self._close_chunk()
        DataEnd(data_section_crc=0).write(self._records)
        self._write_records()
        summary_start = self._stream.tell()
        summary = RecordBuilder()
        offsets: list[SummaryOffset] = []
        statistics = Statistics(
            attachment_count=0,
            channel_count=len(self._channels),
            channel_message_counts=self._message_counts,
            chunk_count=len(self._chunk_indexes),
            message_count=sum(self._message_counts.values()),
            message_start_time=self._message_start,
            message_end_time=self._message_end,
            metadata_count=len(self._metadata_indexes),
            schema_count=len(self._schemas),
        )
        # mcap's Writer writes every group, the attachment indexes' empty one included.
        groups = (
            (Opcode.SCHEMA, self._schemas),
            (Opcode.CHANNEL, self._channels),
            (Opcode.STATISTICS, [statistics]),
            (Opcode.CHUNK_INDEX, self._chunk_indexes),
            (Opcode.ATTACHMENT_INDEX, []),
            (Opcode.METADATA_INDEX, self._metadata_indexes),
        )
        for opcode, records in groups:
            group_start = summary.count
            for record in records:
                record.write(summary)
            offsets.append(
                SummaryOffset(
                    group_opcode=opcode,
                    group_start=summary_start + group_start,
                    group_length=summary.count - group_start,
                )
            )
        summary_offset_start = summary_start + summary.count
        for offset in offsets:
            offset.write(summary)
        data = summary.end()
        crc = zlib.crc32(
            _FOOTER_PREFIX.pack(Opcode.FOOTER, 8 + 8 + 4, summary_start, summary_offset_start),
            zlib.crc32(data),
        )
        self._stream.write(data)
        Footer(
            summary_start=summary_start, summary_offset_start=summary_offset_start, summary_crc=crc
        ).write(self._records)
        self._write_records()
        self._stream.write(MAGIC)
