"""read_run on complete, cut and corrupted recordings: a prefix with a loss report or a clear
RecordingError, never a traceback, a hang or an allocation larger than the file."""

import random
import shutil
import struct
import tempfile
from pathlib import Path

import pytest
from mcap.reader import make_reader
from recording_waits import wait_for, wait_subscribed

from drivers.transport.zenoh_session import open_session
from rcm_hil.recording.errors import RecordingError
from rcm_hil.recording.reader import read_run
from rcm_hil.recording.recorder import Recorder, RecorderConfig
from rcm_hil.telemetry import keys
from rcm_hil.telemetry.messages import ControllerState
from rcm_hil.telemetry.publisher import TelemetryPublisher

MESSAGES = 400
V = (0.1, 0.2, 0.3)


@pytest.fixture(scope="module")
def recording():
    """A complete recording of ``MESSAGES`` controller states in many small chunks, and the
    (start, length) of each chunk record."""
    run_dir = Path(tempfile.mkdtemp(dir="/tmp", prefix="rcm-read-"))
    endpoint = f"unixsock-stream/{run_dir}/zenoh.sock"
    router = open_session(listen=[endpoint], mode="router")
    client = open_session(connect=[endpoint], mode="client")
    path = run_dir / "full.mcap"
    ended: list[str] = []
    recorder = Recorder(client, "r1", path, RecorderConfig(chunk_size=4096), on_end=ended.append)
    wait_subscribed(router, keys.CONTROLLER_STATE.key("r1"))
    publisher = TelemetryPublisher(router, "r1")
    publisher.publish_run_metadata(0.0, {"run_id": "r1"})
    for i in range(MESSAGES):
        publisher.publish_controller_state(
            i * 0.001,
            ControllerState(
                V, V, (i * 1e-3, 0.0, 0.0), V, V, V, V, V, None, None, 0.001, 0.0, 0.0, False
            ),
        )
    publisher.publish_run_end(MESSAGES * 0.001, "controller")  # the run's normal end
    assert wait_for(lambda: recorder.stats().messages == MESSAGES and ended == ["controller"])
    recorder.close()
    client.close()
    router.close()
    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    chunks = [(index.chunk_start_offset, index.chunk_length) for index in summary.chunk_indexes]
    assert len(chunks) >= 5
    yield path, chunks
    shutil.rmtree(run_dir, ignore_errors=True)


def variant(path: Path, name: str, data: bytes) -> Path:
    target = path.with_name(name)
    target.write_bytes(data)
    return target


def seqs(log):
    return [message["seq"] for message in log.channels.get("/controller/state", [])]


def test_a_complete_recording_reads_fully(recording):
    path, _ = recording
    log = read_run(path)
    assert log.complete and log.loss is None
    assert seqs(log) == list(range(MESSAGES))
    assert log.statistics.message_count == MESSAGES


def test_cut_after_a_chunk_keeps_every_chunk_before_the_cut(recording):
    path, chunks = recording
    data = path.read_bytes()
    start, length = chunks[2]
    end = start + length
    log = read_run(variant(path, "cut-boundary.mcap", data[:end]))
    assert not log.complete
    assert seqs(log) == list(range(len(seqs(log))))  # a prefix, in order
    assert 0 < len(seqs(log)) < MESSAGES
    assert "ends without a footer" in log.loss.describe()
    assert log.metadata["run"] == {"run_id": "r1"}


def test_cut_inside_a_chunk_drops_only_that_chunk(recording):
    path, chunks = recording
    data = path.read_bytes()
    start, length = chunks[3]
    at_boundary = read_run(variant(path, "b.mcap", data[:start]))
    inside = read_run(variant(path, "cut-chunk.mcap", data[: start + length // 2]))
    assert seqs(inside) == seqs(at_boundary) and len(seqs(inside)) > 0
    [damage] = inside.loss.damage
    assert damage.offset == start and damage.length == length // 2
    assert "runs past the end of the file" in damage.reason


def test_a_damaged_chunk_is_skipped_and_the_rest_is_read(recording):
    path, chunks = recording
    data = bytearray(path.read_bytes())
    start, length = chunks[1]
    data[start + length - 20] ^= 0xFF  # inside the compressed data, framing intact
    log = read_run(variant(path, "flipped.mcap", bytes(data)))
    assert not log.complete
    [damage] = log.loss.damage
    assert damage.offset == start and damage.length == length
    assert "chunk record" in damage.reason
    full = seqs(read_run(path))
    got = seqs(log)
    assert got == [seq for seq in full if seq not in set(full) - set(got)]
    assert len(got) < MESSAGES and got[-1] == MESSAGES - 1  # later chunks still read


def test_a_corrupted_record_length_is_checked_against_the_file_size(recording):
    path, chunks = recording
    data = bytearray(path.read_bytes())
    start, _ = chunks[2]
    data[start + 1 : start + 9] = struct.pack("<Q", 1 << 62)  # 4 EiB claimed
    log = read_run(variant(path, "huge.mcap", bytes(data)))
    assert len(seqs(log)) > 0 and log.loss.damage[0].offset == start
    assert "runs past the end of the file" in log.loss.damage[0].reason


@pytest.mark.parametrize(
    ("data", "reason"),
    [
        (b"", "MCAP magic"),
        (b"garbage, not an mcap file at all" * 10, "MCAP magic"),
        (b"\x89MCAP0\r\n", "cut before the header record"),
        (b"\x89MCAP0\r\n\x01\x30\x00", "cut before the header record"),
        (b"\x89MCAP0\r\n\x01\x30\x00\x00\x00\x00\x00\x00\x00\x00\x00", "cut inside the header"),
        (b"\x89MCAP0\r\n\x05" + bytes(8), "not a header"),
    ],
)
def test_files_without_a_readable_header_raise_a_clear_error(recording, data, reason):
    path, _ = recording
    bad = variant(path, "bad.mcap", data)
    with pytest.raises(RecordingError, match=reason) as caught:
        read_run(bad)
    assert str(bad) in str(caught.value)


def test_a_file_cut_in_its_header_names_the_file(recording):
    path, _ = recording
    cut = variant(path, "cut-header.mcap", path.read_bytes()[:20])
    with pytest.raises(RecordingError, match=r"cut-header\.mcap"):
        read_run(cut)


def test_a_missing_file_raises_a_clear_error(tmp_path):
    with pytest.raises(RecordingError, match="cannot read"):
        read_run(tmp_path / "nope.mcap")


def test_random_damage_never_escapes_as_anything_but_a_prefix_or_recording_error(recording):
    path, _ = recording
    original = path.read_bytes()
    full = seqs(read_run(path))
    rng = random.Random(4)
    for trial in range(150):
        data = bytearray(original)
        if trial % 3 == 0:
            data = data[: rng.randrange(len(data))]
        else:
            for _ in range(rng.randint(1, 8)):
                data[rng.randrange(len(data))] = rng.randrange(256)
        try:
            log = read_run(variant(path, "fuzz.mcap", bytes(data)))
        except RecordingError:
            continue
        got = seqs(log)
        assert set(got) <= set(full)
