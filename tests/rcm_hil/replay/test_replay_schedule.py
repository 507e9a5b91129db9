"""What a replay sends when, from recorded messages (pure)."""

import orjson

from drivers.transport.burst_codec import FLAG_ERROR, decode_header, encode_records, iter_frames
from rcm_hil.recording.can_frames import CanChannel
from rcm_hil.recording.time_base import TimeBase
from rcm_hil.replay.schedule import (
    Burst,
    Put,
    build_schedule,
    cycle_marker,
    end_counts,
    live_event,
    sent_counts,
)
from rcm_hil.replay.source import Recorded

START = 1_797_000_000_000_000_000  # ns: the run's UTC start
MS = 1_000_000
PERIOD = 0.001


def state(seq: int, t: float) -> Recorded:
    data = orjson.dumps({"seq": seq, "t": t, "q": [0.0, 0.0, 0.0]})
    return Recorded("/controller/state", START + round(t * 1e9), 0, data)


def frame(
    seq: int, t: float, sender: int, can_id: int, data: str, sent: int, error: bool = False
) -> Recorded:
    message = {
        "seq": seq,
        "t": t,
        "channel": "bench-1",
        "sender": sender,
        "id": can_id,
        "extended": False,
        "remote": False,
        "error": error,
        "dlc": len(data) // 2,
        "data": data,
    }
    return Recorded("/can/frames", START + round(t * 1e9), sent, orjson.dumps(message))


def test_per_cycle_samples_go_in_batches_of_10_ms_at_their_last_samples_time():
    messages = [state(n, n * PERIOD) for n in range(25)]
    sends = build_schedule(messages, START, period=PERIOD).sends
    assert [s.due for s in sends] == [10 * MS, 21 * MS, 24 * MS]  # the rest at the end
    assert all(isinstance(s, Put) for s in sends)
    # the publisher's batch format: each sample's bytes unchanged, each followed by a newline
    assert sends[0].payload == b"".join(m.data + b"\n" for m in messages[:11])
    assert sent_counts(sends) == {"/controller/state": 25}


def test_an_event_goes_out_with_its_live_timestamp_its_bench_time():
    recorded = {
        "seq": 0,
        "t": 0.25,
        "timestamp": {"sec": 1_797_000_000, "nsec": 250_000_000},
        "level": 2,
        "name": "n",
        "message": "m",
        "file": "",
        "line": 0,
    }
    payload = live_event(orjson.dumps(recorded))
    assert payload == (
        b'{"seq":0,"t":0.25,"timestamp":{"sec":0,"nsec":250000000},"level":2,'
        b'"name":"n","message":"m","file":"","line":0}'
    )


def test_frames_of_one_recorded_burst_go_as_one_burst_with_their_cycles_marker():
    master, drive = 11, 22
    messages = [
        frame(40, 0.002, master, 0x205, "0f000a00", sent=7),
        frame(41, 0.002, master, 0x080, "", sent=7),
        frame(90, 0.002, drive, 0x185, "0100000000000000", sent=8),
        frame(91, 0.002, drive, 0x001, "0000000000000000", sent=8, error=True),
        frame(42, 0.003, master, 0x080, "", sent=9),
    ]
    sends = build_schedule(messages, START, period=PERIOD).sends
    assert [(s.sender, s.first_seq, len(s.frames), s.marker, s.due) for s in sends] == [
        (master, 40, 2, 3, 2 * MS),
        (drive, 90, 2, 3, 2 * MS),
        (master, 42, 1, 4, 3 * MS),
    ]
    assert sends[0].frames == (
        (0x205, 0, 4, bytes.fromhex("0f000a00") + bytes(4)),
        (0x080, 0, 0, bytes(8)),
    )
    assert sends[1].frames[1][1] == FLAG_ERROR
    assert sent_counts(sends) == {"/can/frames/bench-1/11": 43, "/can/frames/bench-1/22": 92}


def test_a_recorder_gives_each_replayed_frame_the_bench_time_and_bytes_it_had():
    messages = [
        frame(5, 0.0, 3, 0x605, "4000100000000000", sent=1),
        frame(6, 0.0, 3, 0x080, "", sent=2),
        frame(7, 0.041, 3, 0x205, "0f00f4ff", sent=3),
    ]
    channel = CanChannel("bench-1")
    clock = TimeBase(START, PERIOD)
    for send in build_schedule(messages, START, period=PERIOD).sends:
        assert isinstance(send, Burst)
        payload = encode_records(send.sender, send.first_seq, 1.0, send.frames, send.marker)
        assert decode_header(payload).marker == send.marker
        assert list(iter_frames(payload)) == list(send.frames)
        channel.add(payload, clock)
    assert [f.message for f in channel.release(clock, final=True)] == [m.data for m in messages]


def test_a_window_keeps_its_messages_and_counts_due_times_from_its_start():
    messages = [state(n, n * PERIOD) for n in range(100)]
    sends = build_schedule(messages, START, period=PERIOD, start=0.05, end=0.0705).sends
    assert sends[0].due == 10 * MS and sends[-1].due == 20 * MS
    samples = b"".join(s.payload for s in sends).splitlines()
    assert [orjson.loads(s)["seq"] for s in samples] == list(range(50, 71))


def test_topics_not_asked_for_are_left_out():
    messages = [state(0, 0.0), frame(0, 0.0, 3, 0x080, "", sent=1)]
    sends = build_schedule(messages, START, period=PERIOD, topics=frozenset(["/can/frames"]))
    assert [type(s) for s in sends.sends] == [Burst]


def test_end_counts_are_the_recorded_ones_capped_at_what_the_replay_sent():
    ends = {
        "controller": {"/controller/state": 1000, "/events": 3, "/can/frames/c/1": 4529},
        "emulator": {"/plant/truth": 1004},
    }
    sent = {"/controller/state": 500, "/events": 3, "/can/frames/c/1": 4529}
    assert end_counts(ends, sent) == {
        "controller": {"/controller/state": 500, "/events": 3, "/can/frames/c/1": 4529},
        "emulator": {},
    }


def test_the_marker_of_a_cycle_is_its_syncs_number():
    assert [cycle_marker(t, PERIOD) for t in (0.0, 0.001, 0.999)] == [1, 2, 1000]
    assert cycle_marker(0.5, None) == 0
