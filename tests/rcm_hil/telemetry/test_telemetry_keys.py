import pytest

from rcm_hil.telemetry import keys

# One key of each topic (its varying chunk, if any), as docs/architecture.md §5 spells them, and the
# MCAP channel it is recorded on: the names users, Foxglove and scripts read.
SPELLED = [
    (keys.CONTROLLER_STATE, None, "rcm/r1/controller/state", "/controller/state"),
    (keys.PLANT_TRUTH, None, "rcm/r1/plant/truth", "/plant/truth"),
    (keys.DRIVE_STATUS, 5, "rcm/r1/drives/5/status", "/drives/5/status"),
    (keys.EVENTS, None, "rcm/r1/events", "/events"),
    (keys.RUN_METADATA, None, "rcm/r1/run/metadata", "/run/metadata"),
    (keys.RUN_END, "controller", "rcm/r1/run/end/controller", "/run/end/controller"),
    (keys.CAN, "vcan0", "rcm/r1/can/vcan0", "/can/frames"),
    (keys.ALIVE, "recorder", "rcm/r1/alive/recorder", "/alive/recorder"),
    (keys.STOP, None, "rcm/r1/stop", "/stop"),
]


def test_every_topic_is_spelled_here():
    assert [topic for topic, *_ in SPELLED] == list(keys.TOPICS)


@pytest.mark.parametrize(("topic", "part", "key", "channel"), SPELLED)
def test_keys_and_channels_of_a_run_follow_the_design_key_space(topic, part, key, channel):
    assert topic.key("r1", part) == key
    assert topic.channel_of(part) == channel


@pytest.mark.parametrize(("topic", "part", "key", "channel"), SPELLED)
def test_key_and_channel_map_back_to_their_topic(topic, part, key, channel):
    relative = keys.relative("r1", key)
    chunk = None if part is None else str(part)
    assert keys.parse(relative) == (topic, chunk)
    assert keys.channel_of(relative) == channel
    if topic is keys.CAN:  # every CAN channel's frames share one channel: no way back
        assert keys.parse_channel(channel) == (topic, None)
        with pytest.raises(ValueError, match="/can/frames"):
            keys.key_of_channel("r1", channel)
    else:
        assert keys.parse_channel(channel) == (topic, chunk)
        assert keys.key_of_channel("r1", channel) == key


def test_the_channels_and_key_expressions_of_the_topics():
    assert [topic.channel for topic in keys.TOPICS] == [
        "/controller/state",
        "/plant/truth",
        "/drives/*/status",
        "/events",
        "/run/metadata",
        "/run/end/*",
        "/can/frames",
        "/alive/*",
        "/stop",
    ]
    assert keys.DRIVE_STATUS.key_expr("r1") == "rcm/r1/drives/*/status"
    assert keys.ALIVE.key_expr("r1") == "rcm/r1/alive/*"
    assert keys.every_run_alive("supervisor") == "rcm/*/alive/supervisor"
    assert keys.all_keys("r1") == "rcm/r1/**"


def test_only_the_per_cycle_topics_are_batched():
    assert [topic for topic in keys.TOPICS if topic.batched] == [
        keys.CONTROLLER_STATE,
        keys.PLANT_TRUTH,
    ]


def test_a_key_the_bench_does_not_know_is_recorded_on_slash_key_and_back():
    assert keys.parse("tools/probe") is None
    assert keys.channel_of("tools/probe") == "/tools/probe"
    assert keys.parse_channel("/tools/probe") is None
    assert keys.key_of_channel("r1", "/tools/probe") == "rcm/r1/tools/probe"
    with pytest.raises(ValueError, match="not recorded from one key"):
        keys.key_of_channel("r1", "tools/probe")


@pytest.mark.parametrize("relative", ["drives/05/status", "drives/0/status", "drives/x/status"])
def test_a_drive_key_whose_chunk_is_no_node_id_is_no_drive_status(relative):
    assert keys.parse(relative) is None
    assert keys.channel_of(relative) == f"/{relative}"


@pytest.mark.parametrize("run_id", ["", "a/b", "a*", "x$y", "q?", "h#", "sp ace"])
def test_run_ids_that_are_not_one_key_chunk_are_refused(run_id):
    with pytest.raises(ValueError, match="run id"):
        keys.run_prefix(run_id)


@pytest.mark.parametrize("node", [0, 128])
def test_node_ids_outside_canopen_range_are_refused(node):
    with pytest.raises(ValueError, match=r"1\.\.127"):
        keys.DRIVE_STATUS.key("r1", node)


@pytest.mark.parametrize(
    ("topic", "part", "what"),
    [(keys.RUN_END, "a/b", "role"), (keys.ALIVE, "", "role"), (keys.CAN, "c*", "CAN channel")],
)
def test_roles_and_can_channels_that_are_not_one_key_chunk_are_refused(topic, part, what):
    with pytest.raises(ValueError, match=what):
        topic.key("r1", part)


def test_a_varying_chunk_is_needed_exactly_where_the_topic_has_one():
    with pytest.raises(ValueError, match="which one"):
        keys.DRIVE_STATUS.relative()
    with pytest.raises(ValueError, match="no varying chunk"):
        keys.EVENTS.relative("5")


def test_relative_key_strips_the_run_prefix_and_ignores_other_runs():
    assert keys.relative("r1", "rcm/r1/drives/6/status") == "drives/6/status"
    assert keys.relative("r1", "rcm/r10/events") is None
    assert keys.run_id_of("rcm/r7/events") == "r7"
    assert keys.run_id_of("other/r7/events") is None
