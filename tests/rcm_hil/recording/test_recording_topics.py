"""The recorder routes every topic of the names' home (rcm_hil.telemetry.keys) to its channel,
with its schema, or to its metadata record."""

import orjson
import pytest
from mcap.reader import make_reader

from drivers.transport.burst_codec import encode_data_frames
from rcm_hil.recording.reader import read_metadata
from rcm_hil.recording.recorder import Recorder
from rcm_hil.recording.schemas import SCHEMAS
from rcm_hil.recording.topics import Route, route
from rcm_hil.telemetry import keys

# A varying chunk for each topic that has one.
PARTS = {keys.DRIVE_STATUS: 5, keys.RUN_END: "controller", keys.CAN: "vcan0", keys.ALIVE: "x"}
KINDS = {keys.RUN_METADATA: "metadata", keys.RUN_END: "end", keys.CAN: "can", keys.STOP: "ignore"}


@pytest.mark.parametrize("topic", keys.TOPICS, ids=lambda topic: topic.pattern)
def test_every_topic_routes_to_its_channel_and_schema(topic):
    part = PARTS.get(topic)
    chunk = None if part is None else str(part)
    assert route(topic.relative(part)) == Route(
        KINDS.get(topic, "json"), topic.channel_of(part), topic.schema, chunk
    )


def test_a_key_of_no_topic_is_recorded_schemaless_on_slash_key():
    assert route("tools/probe") == Route("json", "/tools/probe", None)


def test_the_schemas_are_those_the_topics_name():
    assert set(SCHEMAS) == {topic.schema for topic in keys.TOPICS if topic.schema is not None}
    for name, schema in SCHEMAS.items():
        assert schema["title"] == name


def test_a_message_on_each_topic_lands_where_its_route_says(run_dir):
    path = run_dir / "topics.mcap"
    recorder = Recorder(None, "r1", path)
    sample = orjson.dumps({"seq": 0, "t": 0.0})
    for topic in keys.TOPICS:
        key = topic.key("r1", PARTS.get(topic))
        if topic is keys.CAN:
            recorder.ingest(key, encode_data_frames(7, 0, 0.0, [(0x80, b"")]))
        elif topic is keys.RUN_METADATA:
            recorder.ingest(key, orjson.dumps({"seq": 0, "t": 0.0, "metadata": {"a": 1}}))
        elif topic is keys.RUN_END:
            recorder.ingest(
                key, orjson.dumps({"seq": 0, "t": 0.0, "role": "controller", "sent": {}})
            )
        else:
            recorder.ingest(key, sample)
    recorder.close()

    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    schemas = {schema.id: schema.name for schema in summary.schemas.values()}
    channels = {
        channel.topic: schemas.get(channel.schema_id) for channel in summary.channels.values()
    }
    recorded = [t for t in keys.TOPICS if KINDS.get(t, "json") in ("json", "can")]
    assert channels == {t.channel_of(PARTS.get(t)): t.schema for t in recorded}
    metadata = read_metadata(path)
    assert metadata["run"] == {"a": "1"}
    assert "run.end.controller" in metadata
