"""The recorder's MCAP writer writes, byte for byte, what mcap's own Writer writes."""

import io
import random

import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from rcm_hil.recording.mcap_writer import McapWriter

LIBRARY = "rcm-hil/test"


def write_both(chunk_size: int, script) -> tuple[bytes, bytes]:
    """Run ``script(writer)`` on mcap's Writer and on McapWriter; both files' bytes."""
    theirs, ours = io.BytesIO(), io.BytesIO()
    reference = Writer(theirs, chunk_size=chunk_size, compression=CompressionType.ZSTD)
    reference.start(library=LIBRARY)
    script(reference)
    reference.finish()
    writer = McapWriter(ours, chunk_size, LIBRARY)
    script(writer)
    writer.finish()
    return theirs.getvalue(), ours.getvalue()


def a_recording(writer) -> None:
    """Schemas and channels registered between messages, metadata and flushes between
    chunks, log times that go back across channels, messages of every size."""
    rng = random.Random(7)
    writer.add_metadata("recorder", {"run_id": "r1", "host": "bench"})
    state = writer.register_channel(
        "/controller/state",
        "json",
        writer.register_schema("rcm_hil.ControllerState", "jsonschema", b'{"type":"object"}'),
    )
    frames = None
    for n in range(3000):
        log_time = 1_000_000_000 + n * 1000 - rng.randrange(5000)
        writer.add_message(state, log_time, b'{"seq":%d}' % n, publish_time=n * 10, sequence=n)
        if n == 500:
            frames = writer.register_channel("/can/frames", "json", 0)
        if frames is not None:
            writer.add_message(
                frames,
                log_time - 7,
                bytes(rng.randrange(40)),
                publish_time=0,
                sequence=n & 0xFFFFFFFF,
            )
        if n % 997 == 0:
            writer.flush()
        if n == 2000:
            writer.add_metadata("run", {"config": "{}"})
    writer.add_metadata("recorder.loss", {"lost": "0"})


@pytest.mark.parametrize("chunk_size", [1024, 1 << 20])
def test_same_bytes_as_mcaps_writer(chunk_size):
    theirs, ours = write_both(chunk_size, a_recording)
    assert ours == theirs
    summary = make_reader(io.BytesIO(ours), validate_crcs=True).get_summary()
    assert summary.statistics.message_count == 3000 + 2500


def test_same_bytes_without_any_message():
    theirs, ours = write_both(1024, lambda writer: writer.add_metadata("recorder", {"a": "b"}))
    assert ours == theirs


def test_messages_read_back_through_the_indexes():
    stream = io.BytesIO()
    writer = McapWriter(stream, 512, LIBRARY)
    channel = writer.register_channel("/x", "json", 0)
    for n in range(100):
        writer.add_message(channel, 5000 - n, b"%d" % n, publish_time=n, sequence=n)
    writer.finish()
    # The seeking reader finds the chunks and orders the messages by log time via the indexes.
    reader = make_reader(io.BytesIO(stream.getvalue()), validate_crcs=True)
    messages = [message for _, _, message in reader.iter_messages(log_time_order=True)]
    assert [message.sequence for message in messages] == list(range(99, -1, -1))
    assert [message.data for message in messages][-1] == b"0"
