"""The recorder and the telemetry publisher as context managers: the end of a ``with`` (an
error raised inside included) closes them, as their ``close`` does."""

import pytest
import zenoh

from rcm_hil.recording.reader import read_metadata, read_run
from rcm_hil.recording.recorder import Recorder
from rcm_hil.recording.topics import LOSS_METADATA
from rcm_hil.telemetry import keys
from rcm_hil.telemetry.encoding import encode_event
from rcm_hil.telemetry.messages import Event
from rcm_hil.telemetry.publisher import TelemetryPublisher


class _Injected(Exception):
    """The error a test raises inside a ``with``."""


def test_an_error_inside_the_recorders_with_still_ends_its_file(tmp_path):
    path = tmp_path / "cut.mcap"
    with pytest.raises(_Injected), Recorder(None, "r1", path) as recorder:
        recorder.ingest(keys.EVENTS.key("r1"), encode_event(0, 0.0, Event("info", "x", "before")))
        raise _Injected
    assert LOSS_METADATA in read_metadata(path)  # the summary: a finished file
    assert [m["message"] for m in read_run(path).channels["/events"]] == ["before"]


def test_the_publisher_undeclares_its_topics_at_the_end_of_its_with(router):
    with pytest.raises(_Injected), TelemetryPublisher(router, "r1", nodes=()) as telemetry:
        telemetry.publish_event(0.0, Event("info", "x", "published"))
        raise _Injected
    with pytest.raises(zenoh.ZError, match="Undeclared"):
        telemetry.publish_event(0.0, Event("info", "x", "too late"))
    assert not router.is_closed()  # the session is the caller's
