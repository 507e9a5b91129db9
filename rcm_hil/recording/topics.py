"""Which MCAP channel a Zenoh key of a run is recorded on, and how."""

from dataclasses import dataclass
from typing import Literal

from rcm_hil.recording.schemas import CAN_FRAME, CONTROLLER_STATE, DRIVE_STATUS, LOG, PLANT_TRUTH

CAN_TOPIC = "/can/frames"
CONTROLLER_TOPIC = "/controller/state"
TRUTH_TOPIC = "/plant/truth"
EVENTS_TOPIC = "/events"


def can_stream(channel: str, sender: int) -> str:
    """The loss-counting stream of one sender's frames on a CAN channel (its sequence numbers
    are the virtual bus's), as in the recorder's ``recorder.loss`` report."""
    return f"{CAN_TOPIC}/{channel}/{sender}"


def frames_sent(bus: object, channel: str) -> dict[str, int]:
    """A virtual bus's frames sent, by its stream: a process's end-of-run count of them (a bus
    without sequence numbers, a real one, has none)."""
    sender, stats = getattr(bus, "sender_id", None), getattr(bus, "stats", None)
    if sender is None or stats is None:
        return {}
    return {can_stream(channel, sender): stats.frames_sent}


#: Metadata record names: the run's own (published by the supervisor), the recorder's start
#: record, and ``run.end.<role>``: a process's end-of-run count of what it sent per topic.
RUN_METADATA = "run"
RECORDER_METADATA = "recorder"
END_METADATA = "run.end"
#: The metadata record of a run whose controller vanished without its end-of-run message.
LOST_METADATA = "run.end.missing"
#: The recorder's final report: messages written and lost per stream (JSON in "streams").
LOSS_METADATA = "recorder.loss"
#: ``faults.<role>``: the faults a process's bus injected, per kind (its end-of-run message).
FAULTS_METADATA = "faults"

RouteKind = Literal["json", "can", "metadata", "end", "ignore"]


@dataclass(frozen=True, slots=True)
class Route:
    """Where a key's samples go.

    kind ``json``: the payload is written unchanged on ``topic``; ``can``: a burst of the
    virtual bus, split into one ``topic`` message per frame; ``metadata``: a JSON object written
    as an MCAP metadata record; ``end``: a process's last message (how many it sent per
    topic); ``ignore``: a command to the run (its ``stop``), not telemetry. ``schema`` is a
    name of :data:`schemas.SCHEMAS`, or ``None`` for a key the bench does not know (recorded
    schemaless, so nothing published is lost).
    """

    kind: RouteKind
    topic: str
    schema: str | None


_FIXED: dict[str, Route] = {
    "controller/state": Route("json", CONTROLLER_TOPIC, CONTROLLER_STATE["title"]),
    "plant/truth": Route("json", TRUTH_TOPIC, PLANT_TRUTH["title"]),
    "events": Route("json", EVENTS_TOPIC, LOG["title"]),
    "run/metadata": Route("metadata", "/run/metadata", None),
    "stop": Route("ignore", "", None),  # the run records the stop it causes in /events
}


def route(relative_key: str) -> Route:
    """The route of a key relative to ``rcm/<run-id>/`` (e.g. ``drives/5/status``)."""
    fixed = _FIXED.get(relative_key)
    if fixed is not None:
        return fixed
    parts = relative_key.split("/")
    if len(parts) == 3 and parts[0] == "drives" and parts[2] == "status" and parts[1].isdigit():
        return Route("json", f"/{relative_key}", DRIVE_STATUS["title"])
    if len(parts) == 3 and parts[:2] == ["run", "end"]:
        return Route("end", f"/{relative_key}", None)
    if len(parts) == 2 and parts[0] == "can":
        return Route("can", CAN_TOPIC, CAN_FRAME["title"])
    return Route("json", f"/{relative_key}", None)
