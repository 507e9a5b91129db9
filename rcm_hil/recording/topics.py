"""How the recorder writes each topic of a run (their names, channels and schemas:
:mod:`rcm_hil.telemetry.keys`), and the names of the recording's metadata records and loss
streams."""

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Literal

from rcm_hil.telemetry import keys


def can_stream(channel: str, sender: int) -> str:
    """The loss-counting stream of one sender's frames on a CAN channel (its sequence numbers
    are the virtual bus's), as in the recorder's ``recorder.loss`` report."""
    return f"{keys.CAN.channel}/{channel}/{sender}"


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
    schemaless, so nothing published is lost). ``part``: the varying chunk of the key (the CAN
    channel of a burst), None for a topic without one.
    """

    kind: RouteKind
    topic: str
    schema: str | None
    part: str | None = None


#: How each topic that is not written as it comes is written.
_KINDS: Mapping[keys.Topic, RouteKind] = MappingProxyType(
    {
        keys.RUN_METADATA: "metadata",
        keys.RUN_END: "end",
        keys.CAN: "can",
        keys.STOP: "ignore",  # the run records the stop it causes in /events
    }
)


def route(relative_key: str) -> Route:
    """The route of a key relative to ``rcm/<run-id>/`` (e.g. ``drives/5/status``)."""
    parsed = keys.parse(relative_key)
    if parsed is None:
        return Route("json", keys.channel_of(relative_key), None)
    topic, part = parsed
    return Route(_KINDS.get(topic, "json"), topic.channel_of(part), topic.schema, part)
