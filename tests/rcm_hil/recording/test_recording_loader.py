"""load_run on synthetic recordings written with the mcap library: arrays per field, metadata,
what a cut or damaged file still gives and says is missing, and the files it refuses."""

import json

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import Writer

from rcm_hil.recording.errors import RecordingError
from rcm_hil.recording.loader import load_run
from tests.rcm_hil.analysis.synthetic_runs import (
    PERIOD,
    run_metadata,
    states,
    write_mcap,
)

N = 600


def _topics():
    t = np.arange(N) * PERIOD
    q_ref = np.column_stack([np.sin(t), np.cos(t), 0.1 + 0.01 * t])
    q = q_ref + 1e-3
    tau = np.column_stack([t, -t, 2 * t])
    latency = [None if k % 100 == 7 else 1e-4 * (k % 5) for k in range(N)]
    f_hat = None
    controller = states(t, q, q_ref, tau, latency=latency, f_hat=f_hat)
    truth = [
        {
            "seq": k,
            "t": float(t[k]),
            "q": q[k].tolist(),
            "dq": [0.0] * 3,
            "friction": [1.0, 2.0, 3.0],
            "motor_torque": tau[k].tolist(),
        }
        for k in range(N)
    ]
    frames = [
        {
            "seq": k,
            "t": float(t[k // 2]),
            "channel": "bench",
            "sender": 12761950183147485884,
            "id": 0x80 if k % 2 else 0x185,
            "extended": False,
            "remote": False,
            "error": False,
            "dlc": 0 if k % 2 else 8,
            "data": "" if k % 2 else "00" * 8,
        }
        for k in range(2 * N)
    ]
    return {"/controller/state": controller, "/plant/truth": truth, "/can/frames": frames}


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """A complete synthetic run in many small chunks, its messages and its chunk spans."""
    topics = _topics()
    path = write_mcap(
        tmp_path_factory.mktemp("loader") / "run.mcap",
        topics,
        run_metadata(controller="smc"),
        chunk_size=8192,
    )
    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    chunks = sorted((c.chunk_start_offset, c.chunk_length) for c in summary.chunk_indexes)
    assert len(chunks) > 10
    return path, topics, chunks


def test_every_field_of_every_topic_is_an_array_of_the_recorded_values(recording):
    path, topics, _ = recording
    run = load_run(path)
    assert set(run.topics) == set(topics)
    state = run["/controller/state"]
    assert len(state) == N
    np.testing.assert_array_equal(state["seq"], np.arange(N))
    np.testing.assert_array_equal(state["q"], [m["q"] for m in topics["/controller/state"]])
    assert state["tau"].shape == (N, 3) and state["t"].dtype == np.float64
    latency = [
        np.nan if m["latency"] is None else m["latency"] for m in topics["/controller/state"]
    ]
    np.testing.assert_array_equal(state["latency"], latency)
    assert np.isnan(state["f_hat"]).all()  # null under SMC
    frames = run["/can/frames"]
    assert frames["sender"].dtype == np.uint64
    np.testing.assert_array_equal(frames["id"], [m["id"] for m in topics["/can/frames"]])


def test_metadata_and_completeness_come_with_the_arrays(recording):
    path, _, _ = recording
    run = load_run(path)
    assert run.complete and run.loss is None and run.describe_loss() == []
    assert run.metadata["run"]["run_id"] == "synthetic-1"
    assert run.config["controller"] == {"type": "smc"}
    assert run.missing["/controller/state"].missing == 0
    assert run.missing["/controller/state"].sent == N


def test_only_the_topics_asked_for_are_loaded(recording):
    path, _, _ = recording
    run = load_run(path, topics=["/plant/truth"])
    assert list(run.topics) == ["/plant/truth"]
    np.testing.assert_array_equal(run["/plant/truth"]["friction"][-1], [1.0, 2.0, 3.0])


def test_a_cut_file_gives_its_complete_chunks_and_says_what_is_missing(recording, tmp_path):
    path, _, chunks = recording
    start, length = chunks[len(chunks) // 2]
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(path.read_bytes()[: start + length // 2])  # inside a chunk
    run = load_run(cut)
    assert not run.complete
    seq = run["/controller/state"]["seq"]
    assert 0 < len(seq) < N
    np.testing.assert_array_equal(seq, np.arange(len(seq)))  # a prefix, in order
    assert run.loss.damage[0].offset == start
    lines = run.describe_loss()
    assert any("runs past the end of the file" in line for line in lines)
    last_t = run["/controller/state"]["t"][-1]
    assert f"/controller/state: {len(seq)} messages to bench time {last_t:.3f} s" in "\n".join(
        lines
    )
    assert "configured for 2 s" in lines[-1]


def test_a_damaged_chunk_in_the_middle_is_counted_as_missing_messages(recording, tmp_path):
    path, _, chunks = recording
    data = bytearray(path.read_bytes())
    start, length = chunks[3]
    data[start + length - 30] ^= 0xFF  # inside the compressed records, framing intact
    damaged = tmp_path / "damaged.mcap"
    damaged.write_bytes(bytes(data))
    run = load_run(damaged)
    lost = run.missing["/controller/state"]
    assert not run.complete and lost.sent == N
    assert lost.missing == N - len(run["/controller/state"]) > 0
    assert f"/controller/state: {lost.missing} of {N} messages missing" in run.describe_loss()


@pytest.mark.parametrize(
    ("data", "reason"),
    [
        (b"", "MCAP magic"),
        (b"t,q5\n0,0\n", "MCAP magic"),
        (b"\x89MCAP0\r\n\x01", "cut before the header"),
    ],
)
def test_a_file_that_is_not_mcap_is_refused_naming_it(tmp_path, data, reason):
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(data)
    with pytest.raises(RecordingError, match=reason) as caught:
        load_run(bad)
    assert str(bad) in str(caught.value)


def test_an_mcap_file_of_another_tool_is_refused(tmp_path):
    other = tmp_path / "other.mcap"
    with open(other, "wb") as stream:
        writer = Writer(stream)
        writer.start()
        channel = writer.register_channel(topic="/chatter", message_encoding="json", schema_id=0)
        writer.add_message(
            channel_id=channel, log_time=1, data=json.dumps({"a": 1}).encode(), publish_time=1
        )
        writer.finish()
    with pytest.raises(RecordingError, match="not a recording of the bench"):
        load_run(other)
