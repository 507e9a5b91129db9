"""The recorder in-process: what it writes, how it counts losses, what it refuses."""

import time

import can
import orjson
from mcap.reader import make_reader
from recording_waits import wait_for, wait_subscribed

from drivers.transport.burst_codec import encode_burst
from rcm_hil.recording.loss import StreamCount
from rcm_hil.recording.reader import read_run
from rcm_hil.recording.recorder import Recorder
from rcm_hil.recording.time_base import TimeBase
from rcm_hil.telemetry import keys
from rcm_hil.telemetry.encoding import encode_controller_state
from rcm_hil.telemetry.messages import ControllerState, DriveStatus, Emcy, Event, PlantTruth
from rcm_hil.telemetry.publisher import TelemetryPublisher

V = (0.1, 0.2, 0.3)
STATE = ControllerState(V, V, V, V, V, V, V, V, None, None, 0.001, 0.0002, 0.00005, False)


def test_what_is_published_is_what_is_read_back(router, client, run_dir):
    path = run_dir / "run.mcap"
    ended: list[str] = []
    recorder = Recorder(client, "r1", path, on_end=ended.append)
    wait_subscribed(router, keys.CONTROLLER_STATE.key("r1"))
    publisher = TelemetryPublisher(router, "r1")
    publisher.publish_run_metadata(0.0, {"run_id": "r1", "config": {"period": 0.001}})
    for i in range(50):
        publisher.publish_controller_state(i * 0.001, STATE)
    publisher.flush()
    publisher.publish_drive_status(
        0.05, DriveStatus(5, "fault", 0x0218, Emcy(0x2310, 3, "over-current"))
    )
    publisher.publish_event(0.05, Event("error", "controller", "protective stop"))
    bus = router.declare_publisher(keys.CAN.key("r1", "vcan0"))
    bus.put(
        encode_burst(
            9, 0, 100.0, [can.Message(arbitration_id=0x80, is_extended_id=False, dlc=0)] * 3
        )
    )
    publisher.publish_run_end(0.06, "controller")  # the run's normal end
    assert wait_for(lambda: recorder.stats().messages == 55 and ended == ["controller"])
    stats = recorder.close()

    assert stats.lost == 0 and stats.malformed == 0 and stats.queue_overflow == 0
    log = read_run(path)
    assert log.complete and log.loss is None
    states = log.channels["/controller/state"]
    assert [m["seq"] for m in states] == list(range(50))
    assert states[3] == orjson.loads(
        orjson.dumps(
            {
                "seq": 3,
                "t": 0.003,
                "q_ref": V,
                "dq_ref": V,
                "q": V,
                "dq": V,
                "e": V,
                "s": V,
                "tau": V,
                "tau_actual": V,
                "f_hat": None,
                "theta": None,
                "period": 0.001,
                "latency": 0.0002,
                "compute": 0.00005,
                "late": False,
                "approach": False,
            }
        )
    )
    assert log.channels["/drives/5/status"][0]["emcy"]["code"] == 0x2310
    assert log.channels["/events"][0]["message"] == "protective stop"
    assert [m["seq"] for m in log.channels["/can/frames"]] == [0, 1, 2]
    assert log.metadata["run"] == {"run_id": "r1", "config": '{"period":0.001}'}
    assert log.metadata["recorder"]["run_id"] == "r1"
    assert orjson.loads(log.metadata["recorder.loss"]["lost"]) == 0

    # mcap's own seeking reader accepts the summary and agrees on the counts.
    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None and summary.statistics.message_count == 55
    topics = {channel.topic: channel for channel in summary.channels.values()}
    assert summary.schemas[topics["/events"].schema_id].name == "foxglove.Log"
    assert topics["/controller/state"].message_encoding == "json"


START_NS = 1_765_000_000_000_000_000  # a UTC time in December 2025, ns
TIME_BASE = TimeBase(START_NS, 0.001)


def test_payloads_are_written_unchanged(router, client, run_dir):
    path = run_dir / "raw.mcap"
    recorder = Recorder(client, "r1", path, time_base=TIME_BASE)
    key = keys.CONTROLLER_STATE.key("r1")
    wait_subscribed(router, key)
    # Unusual but valid JSON spacing and key order: re-encoding would normalise it.
    payload = b'{ "t": 0.5,  "seq": 0, "extra": [1, 2] }'
    before = time.time_ns()
    router.put(key, payload)  # no attachment: published at its arrival
    assert wait_for(lambda: recorder.stats().messages == 1)
    recorder.close()
    with open(path, "rb") as stream:
        [(_, _, message)] = list(make_reader(stream).iter_messages())
    assert message.data == payload
    assert message.sequence == 0 and message.log_time == START_NS + 500_000_000
    assert before <= message.publish_time <= time.time_ns()


def test_times_are_the_runs_start_plus_bench_time_and_the_senders_wall_clock(
    router, client, run_dir
):
    path = run_dir / "times.mcap"
    ended: list[str] = []
    recorder = Recorder(client, "r1", path, time_base=TIME_BASE, on_end=ended.append)
    wait_subscribed(router, keys.RUN_END.key("r1", "controller"))
    publisher = TelemetryPublisher(router, "r1", nodes=())
    before = time.time_ns()
    for k in range(30):
        publisher.publish_controller_state(k * 0.001, STATE)
    publisher.publish_event(0.0295, Event("info", "bench", "half way"))
    bus = router.declare_publisher(keys.CAN.key("r1", "bench"))
    bus.put(
        encode_burst(
            9,
            0,
            1_700_000_000.25,
            [can.Message(arbitration_id=0x080, is_extended_id=False, dlc=0)] * 2,
        )
    )
    publisher.publish_run_end(0.03, "controller")
    assert wait_for(lambda: ended == ["controller"])
    recorder.close()
    after = time.time_ns()
    with open(path, "rb") as stream:
        written = [
            (channel.topic, orjson.loads(message.data), message)
            for _, channel, message in make_reader(stream).iter_messages()
        ]
    assert len(written) == 33
    for topic, data, message in written:
        assert message.log_time == START_NS + round(data["t"] * 1e9), topic
        if topic == "/can/frames":
            assert message.publish_time == round(1_700_000_000.25 * 1e9)  # its sender time
        else:
            assert before <= message.publish_time <= after, topic  # the batch's send time
    [(_, event, message)] = [w for w in written if w[0] == "/events"]
    stamp = event["timestamp"]
    assert stamp["sec"] * 1_000_000_000 + stamp["nsec"] == message.log_time
    assert [data["t"] for topic, data, _ in written if topic == "/can/frames"] == [0.0, 0.001]


def test_without_a_time_base_the_runs_metadata_gives_it(router, client, run_dir):
    path = run_dir / "metadata-clock.mcap"
    recorder = Recorder(client, "r1", path)
    wait_subscribed(router, keys.CONTROLLER_STATE.key("r1"))
    publisher = TelemetryPublisher(router, "r1", nodes=())
    publisher.publish_run_metadata(
        0.0, {"start_ns": START_NS, "config": {"clock": {"period": 0.002}}}
    )
    publisher.publish_controller_state(0.25, STATE)
    publisher.flush()
    bus = router.declare_publisher(keys.CAN.key("r1", "bench"))
    bus.put(
        encode_burst(
            9, 0, 1.0, [can.Message(arbitration_id=0x080, is_extended_id=False, dlc=0)] * 3
        )
    )
    assert wait_for(lambda: recorder.stats().messages == 4)
    recorder.close()
    with open(path, "rb") as stream:
        times = sorted(
            (channel.topic, message.log_time)
            for _, channel, message in make_reader(stream).iter_messages()
        )
    assert times == [
        *[("/can/frames", START_NS + k * 2_000_000) for k in range(3)],
        ("/controller/state", START_NS + 250_000_000),
        # "recorder stopped" (no end-of-run record), when the controller was last seen
        ("/events", START_NS + 250_000_000),
    ]


def test_sequence_gaps_are_counted_as_lost_per_topic(router, client, run_dir):
    path = run_dir / "gaps.mcap"
    recorder = Recorder(client, "r1", path)
    key = keys.CONTROLLER_STATE.key("r1")
    wait_subscribed(router, key)
    for seq in (0, 1, 2, 5, 6, 9):
        router.put(key, orjson.dumps({"seq": seq, "t": seq * 0.001}))
    bus = keys.CAN.key("r1", "can0")
    router.put(bus, encode_burst(1, 0, 0.0, [can.Message(arbitration_id=0x181)] * 2))
    router.put(bus, encode_burst(1, 4, 0.0, [can.Message(arbitration_id=0x181)]))
    assert wait_for(lambda: recorder.stats().messages == 9)
    stats = recorder.close()
    assert stats.streams["/controller/state"].lost == 4
    assert stats.streams["/can/frames/can0/1"].lost == 2
    loss = orjson.loads(read_run(path).metadata["recorder.loss"]["streams"])
    assert loss["/controller/state"] == {"received": 6, "lost": 4}


def test_malformed_payloads_are_counted_and_not_written(router, client, run_dir):
    path = run_dir / "bad.mcap"
    recorder = Recorder(client, "r1", path)
    wait_subscribed(router, keys.EVENTS.key("r1"))
    router.put(keys.EVENTS.key("r1"), b"not json")
    router.put(keys.EVENTS.key("r1"), b"[1, 2]")
    router.put(keys.CAN.key("r1", "can0"), b"\x00" * 10)
    router.put(keys.run_prefix("r1") + "/custom/probe", b'{"seq": 0, "t": 0.0, "x": 1}')
    assert wait_for(lambda: recorder.stats().malformed == 3 and recorder.stats().messages == 1)
    recorder.close()
    log = read_run(path)
    assert log.channels == {"/custom/probe": [{"seq": 0, "t": 0.0, "x": 1}]}


def test_bursts_on_an_extra_can_key_are_recorded_under_their_channel(router, client, run_dir):
    path = run_dir / "can.mcap"
    recorder = Recorder(client, "r1", path, can_keys=("bench7/can/can1",))
    wait_subscribed(router, "bench7/can/can1")
    router.put("bench7/can/can1", encode_burst(3, 0, 2.0, [can.Message(arbitration_id=0x701)]))
    assert wait_for(lambda: recorder.stats().messages == 1)
    recorder.close()
    [frame] = read_run(path).channels["/can/frames"]
    assert (frame["channel"], frame["sender"], frame["id"]) == ("can1", 3, 0x701)


def test_a_batch_is_written_as_one_message_per_sample_with_its_own_bytes(router, client, run_dir):
    path = run_dir / "batch.mcap"
    recorder = Recorder(client, "r1", path, time_base=TIME_BASE)
    key = keys.PLANT_TRUTH.key("r1")
    wait_subscribed(router, key)
    lines = [orjson.dumps({"seq": seq, "t": seq * 0.001, "q": V}) for seq in range(3)]
    router.put(key, b"".join(line + b"\n" for line in lines))
    router.put(key, lines[0].replace(b'"seq":0', b'"seq":3'))  # a lone message, no newline
    assert wait_for(lambda: recorder.stats().messages == 4)
    recorder.close()
    with open(path, "rb") as stream:
        written = [
            message
            for _, channel, message in make_reader(stream).iter_messages()
            if channel.topic == "/plant/truth"
        ]
    assert [message.data for message in written[:3]] == lines
    assert [message.sequence for message in written] == [0, 1, 2, 3]
    # Each sample at its bench time; one send: one publish time for the whole batch.
    assert [message.log_time - START_NS for message in written[:3]] == [0, 1_000_000, 2_000_000]
    assert len({message.publish_time for message in written[:3]}) == 1


def test_publisher_batches_arrive_complete_and_counted_at_the_run_end(router, client, run_dir):
    path = run_dir / "batched.mcap"
    ended: list[str] = []
    recorder = Recorder(client, "r1", path, on_end=ended.append)
    wait_subscribed(router, keys.RUN_END.key("r1", "controller"))
    publisher = TelemetryPublisher(router, "r1", nodes=())
    truth = PlantTruth(V, V, V, V)
    for k in range(123):
        publisher.publish_controller_state(k * 0.001, STATE)
        publisher.publish_plant_truth(k * 0.001, truth)
    publisher.publish_run_end(0.123, "controller")  # flushes the pending batches first
    assert wait_for(lambda: ended == ["controller"])
    stats = recorder.close()
    assert stats.streams["/controller/state"] == StreamCount(123, 0)
    assert stats.streams["/plant/truth"] == StreamCount(123, 0)
    with open(path, "rb") as stream:
        states = [
            message.data
            for _, channel, message in make_reader(stream).iter_messages()
            if channel.topic == "/controller/state"
        ]
    assert states == [encode_controller_state(k, k * 0.001, STATE) for k in range(123)]


def test_a_lost_batch_counts_each_of_its_samples(router, client, run_dir):
    path = run_dir / "lost-batch.mcap"
    recorder = Recorder(client, "r1", path)
    key = keys.CONTROLLER_STATE.key("r1")
    wait_subscribed(router, key)
    for first in (0, 6):  # the batch of seq 3 … 5 never came
        router.put(
            key,
            b"".join(
                orjson.dumps({"seq": seq, "t": seq * 0.001}) + b"\n"
                for seq in range(first, first + 3)
            ),
        )
    assert wait_for(lambda: recorder.stats().messages == 6)
    stats = recorder.close()
    assert stats.streams["/controller/state"] == StreamCount(received=6, lost=3)


def test_a_malformed_sample_of_a_batch_costs_only_itself(router, client, run_dir):
    path = run_dir / "bad-line.mcap"
    recorder = Recorder(client, "r1", path)
    key = keys.CONTROLLER_STATE.key("r1")
    wait_subscribed(router, key)
    router.put(key, b'{"seq":0,"t":0.0}\n{"seq":1,"t":\n{"seq":2,"t":0.002}\n')
    assert wait_for(lambda: recorder.stats().messages == 2)
    stats = recorder.close()
    assert stats.malformed == 1
    assert [m["seq"] for m in read_run(path).channels["/controller/state"]] == [0, 2]


def test_log_time_never_decreases_within_a_channel(client, run_dir):
    path = run_dir / "clock.mcap"
    recorder = Recorder(client, "r1", path, time_base=TimeBase(1_000_000, 0.001))
    # Bench times that step back, as from two publishers on one topic.
    for seq, t in enumerate((0.005, 0.003, 0.009)):
        recorder.ingest(keys.EVENTS.key("r1"), orjson.dumps({"seq": seq, "t": t}))
    assert wait_for(lambda: recorder.stats().messages == 3)
    recorder.close()
    with open(path, "rb") as stream:
        written = [message for _, _, message in make_reader(stream).iter_messages()]
    assert [message.sequence for message in written] == [0, 1, 2]
    assert [message.log_time for message in written] == [6_000_000, 6_000_000, 10_000_000]


def test_a_run_without_the_controllers_end_is_recorded_as_such(router, client, run_dir):
    path = run_dir / "lost.mcap"
    recorder = Recorder(client, "r1", path)
    wait_subscribed(router, keys.CONTROLLER_STATE.key("r1"))
    publisher = TelemetryPublisher(router, "r1")
    publisher.publish_run_metadata(0.0, {"run_id": "r1"})
    for i in range(20):
        publisher.publish_controller_state(i * 0.001, STATE)
    publisher.flush()
    assert wait_for(lambda: recorder.stats().messages == 20)
    recorder.close("controller lost")  # no end-of-run message ever came

    log = read_run(path)
    assert not log.complete and log.loss is None
    event = log.channels["/events"][-1]
    assert event["name"] == "controller lost" and "bench time 0.019 s" in event["message"]
    assert log.metadata["run.end.missing"]["cause"] == "controller lost"
