"""A replay on real Zenoh sessions into the bench's recorder (both in this process): the copy
holds the recording's messages and is complete, also when the replay is stopped early."""

import orjson
import pytest

from rcm_hil.recording.reader import read_run
from rcm_hil.recording.recorder import Recorder
from rcm_hil.replay.errors import ReplayError
from rcm_hil.replay.pacing import Pacer
from rcm_hil.replay.schedule import build_schedule
from rcm_hil.replay.source import Recorded, Recording
from rcm_hil.replay.zenoh_replay import ZenohReplay
from tests.rcm_hil.recording.recording_waits import wait_for

RUN = "replay-unit"
START = 1_797_000_000_000_000_000
CYCLES = 30


def recording() -> Recording:
    messages = []
    for k in range(CYCLES):
        t = k * 0.001
        log_time = START + round(t * 1e9)
        messages.append(
            Recorded(
                "/controller/state",
                log_time,
                0,
                orjson.dumps({"seq": k, "t": t, "tau": [k, 0.0, 0.0]}),
            )
        )
        for n, (can_id, data) in enumerate(((0x205, "0f000a00"), (0x080, ""))):
            messages.append(
                Recorded(
                    "/can/frames",
                    log_time,
                    1000 + k,
                    orjson.dumps(
                        {
                            "seq": 2 * k + n,
                            "t": t,
                            "channel": "c",
                            "sender": 7,
                            "id": can_id,
                            "extended": False,
                            "remote": False,
                            "error": False,
                            "dlc": len(data) // 2,
                            "data": data,
                        }
                    ),
                )
            )
    metadata = {
        "run_id": RUN,
        "start_ns": START,
        "clock": "lockstep",
        "config": {"clock": {"period": 0.001}},
    }
    ends = {"controller": {"/controller/state": CYCLES, "/can/frames/c/7": 2 * CYCLES}}
    return Recording(
        "unit.mcap", RUN, START, 0.001, "lockstep", metadata, ends, {}, tuple(messages), None
    )


def replay_into(router, client, path, stopped) -> ZenohReplay:
    source = recording()
    recorder = Recorder(router, RUN, path)
    replay = ZenohReplay(client, RUN, source, build_schedule(source.messages, START, period=0.001))
    replay.wait_subscribed(5.0)
    replay.publish_metadata()
    replay.play(Pacer(0, 0.0), stopped)
    replay.publish_ends(0.03)
    assert wait_for(lambda: recorder.ended("controller"))
    recorder.close()
    replay.close(0.0)
    return replay


def test_the_copy_holds_every_message_in_order_and_is_complete(router, client, run_dir):
    path = run_dir / "copy.mcap"
    replay_into(router, client, path, lambda: False)
    copy = read_run(path)
    source = recording()
    for topic in ("/controller/state", "/can/frames"):
        assert [orjson.dumps(m) for m in copy.channels[topic]] == [
            m.data for m in source.messages if m.topic == topic
        ]
    assert copy.complete
    assert copy.metadata["run"]["start_ns"] == str(START)
    assert copy.metadata["run.end.controller"] == {
        "/controller/state": str(CYCLES),
        "/can/frames/c/7": str(2 * CYCLES),
    }


def test_a_replay_stopped_early_counts_what_it_sent_so_the_copy_is_still_complete(
    router, client, run_dir
):
    path = run_dir / "part.mcap"
    sends = []
    replay_into(router, client, path, lambda: sends.append(1) or len(sends) > 20)
    copy = read_run(path)
    assert copy.complete
    frames = len(copy.channels["/can/frames"])
    assert 0 < frames < 2 * CYCLES
    assert copy.metadata["run.end.controller"]["/can/frames/c/7"] == str(frames)


def test_nothing_is_sent_before_a_subscriber_is_there(client):
    source = recording()
    replay = ZenohReplay(client, RUN, source, build_schedule(source.messages, START, period=0.001))
    with pytest.raises(ReplayError, match="nobody subscribed"):
        replay.wait_subscribed(0.2)
    replay.close(0.0)
