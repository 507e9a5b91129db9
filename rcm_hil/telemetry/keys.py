"""The bench's names, once: the Zenoh key space ``rcm/<run-id>/...`` (docs/architecture.md §5), its
topics and the MCAP channel each is recorded on (mcap's ``well_known`` is the model).

Every producer and consumer takes its names here — the publisher, the recorder's routing, the
in-process runs' telemetry, the replay, the analysis, the benchmarks — so that a topic renamed
once is renamed everywhere; the Foxglove layout and the documents that name topics are tested
against :data:`TOPICS`. A topic's MCAP channel is ``/`` + its key relative to the run's prefix
(``rcm/r1/drives/5/status`` is recorded on ``/drives/5/status``, a key the bench does not know
likewise), but for the virtual bus: the bursts of every CAN channel's ``can/<channel>`` are
recorded frame by frame on the one channel ``/can/frames``.

Run ids become a single key chunk, hence the characters Zenoh reserves for key expressions
(``/ * $ ? #``) are refused, in roles and CAN channels too.
"""

from collections.abc import Callable
from dataclasses import dataclass

ROOT = "rcm"

_RESERVED = frozenset("/*$?#")
#: The chunk of a topic's key pattern that varies, as in a Zenoh key expression.
_ANY = "*"


def check_chunk(value: str, what: str) -> str:
    """Return ``value`` if it can be one chunk of a key expression.

    :raises ValueError: empty, or containing one of ``/ * $ ? #`` or whitespace.
    """
    if not value or any(ch in _RESERVED or ch.isspace() for ch in value):
        raise ValueError(
            f"{what} {value!r}: must be a non-empty key chunk without "
            f"'/', '*', '$', '?', '#' or whitespace"
        )
    return value


def _node_id(node: int | str) -> str:
    """CANopen node id ``node`` (1..127) as its key chunk, in decimal."""
    number = node if isinstance(node, int) else int(node) if node.isdigit() else 0
    if not 1 <= number <= 127:
        raise ValueError(f"node id {node}: CANopen node ids are 1..127")
    return str(number)


def _role(role: str) -> str:
    return check_chunk(role, "role")


def _can_channel(channel: str) -> str:
    return check_chunk(channel, "CAN channel")


@dataclass(frozen=True, slots=True)
class Topic:
    """One topic of a run: what goes on the keys ``rcm/<run-id>/<pattern>``.

    pattern: the key relative to the run's prefix; a ``*`` chunk is the one that varies (a
    CANopen node id, a process role, a CAN channel), so that the run's prefix + the pattern is
    the key expression of all its keys. schema: the name of the JSON schema its messages follow
    (:data:`rcm_hil.recording.schemas.SCHEMAS`), None for none of its own (recorded as
    metadata, or not recorded). batched: the publisher sends its samples in batches (the
    per-cycle topics, one producer each). chunk: the varying chunk of a key from its value,
    checked (raises ValueError). one_channel: the MCAP channel of all its keys, where it is not
    ``/`` + the key.
    """

    pattern: str
    schema: str | None = None
    batched: bool = False
    chunk: Callable[..., str] | None = None
    one_channel: str | None = None

    def relative(self, part: int | str | None = None) -> str:
        """Its key relative to ``rcm/<run-id>/``, ``part`` the varying chunk (None for a topic
        without one).

        :raises ValueError: ``part`` missing, given to a topic without one, or no key chunk.
        """
        if self.chunk is None:
            if part is not None:
                raise ValueError(f"topic {self.pattern!r} has no varying chunk for {part!r}")
            return self.pattern
        if part is None:
            raise ValueError(f"topic {self.pattern!r}: which one? (its {_ANY} chunk)")
        return self.pattern.replace(_ANY, self.chunk(part))

    def key(self, run_id: str, part: int | str | None = None) -> str:
        """Its Zenoh key in run ``run_id`` (:meth:`relative` for ``part``)."""
        return f"{run_prefix(run_id)}/{self.relative(part)}"

    def key_expr(self, run_id: str) -> str:
        """The key expression of all its keys in run ``run_id``."""
        return f"{run_prefix(run_id)}/{self.pattern}"

    @property
    def channel(self) -> str:
        """Its MCAP channel name; for a topic with a varying chunk, the pattern of them."""
        return self.one_channel or f"/{self.pattern}"

    def channel_of(self, part: int | str | None = None) -> str:
        """The MCAP channel of its key for ``part`` (:meth:`relative`)."""
        return self.one_channel or f"/{self.relative(part)}"

    def match(self, relative_key: str) -> tuple[bool, str | None]:
        """Whether ``relative_key`` is one of its keys, and its varying chunk if it has one
        (a chunk that is not how :attr:`chunk` writes its value does not match)."""
        chunks, wanted = relative_key.split("/"), self.pattern.split("/")
        if len(chunks) != len(wanted):
            return False, None
        found = None
        for chunk, want in zip(chunks, wanted, strict=True):
            if want == _ANY:
                found = chunk
            elif chunk != want:
                return False, None
        if found is None or self.chunk is None:
            return found is None, found
        try:
            return self.chunk(found) == found, found
        except ValueError:
            return False, None


#: One control cycle of the controller (``rcm_hil.telemetry.messages.ControllerState``).
CONTROLLER_STATE = Topic("controller/state", "rcm_hil.ControllerState", batched=True)
#: The emulated plant's true state each cycle (``PlantTruth``).
PLANT_TRUTH = Topic("plant/truth", "rcm_hil.PlantTruth", batched=True)
#: One drive's CiA 402 state, by node id (``DriveStatus``).
DRIVE_STATUS = Topic("drives/*/status", "rcm_hil.DriveStatus", chunk=_node_id)
#: The run's log: events, faults, the protective stop (Foxglove's own log schema).
EVENTS = Topic("events", "foxglove.Log")
#: The run's metadata, published once by the supervisor; recorded as a metadata record.
RUN_METADATA = Topic("run/metadata")
#: A process's last message, by role: how many it sent per topic; recorded as metadata.
RUN_END = Topic("run/end/*", chunk=_role)
#: The virtual bus's bursts, by CAN channel; recorded one message per frame on ``/can/frames``.
CAN = Topic("can/*", "rcm_hil.CanFrame", chunk=_can_channel, one_channel="/can/frames")
#: Liveliness tokens, by process role (not recorded: tokens are no samples).
ALIVE = Topic("alive/*", chunk=_role)
#: A put here ends the run as a protective stop (``rcm-hil stop``); the payload, UTF-8 text,
#: says who asks. A command, not telemetry: not recorded.
STOP = Topic("stop")

#: Every topic of a run.
TOPICS: tuple[Topic, ...] = (
    CONTROLLER_STATE,
    PLANT_TRUTH,
    DRIVE_STATUS,
    EVENTS,
    RUN_METADATA,
    RUN_END,
    CAN,
    ALIVE,
    STOP,
)


def run_prefix(run_id: str) -> str:
    """``rcm/<run-id>``: the prefix of every key of one run."""
    return f"{ROOT}/{check_chunk(run_id, 'run id')}"


def all_keys(run_id: str) -> str:
    """``rcm/<run-id>/**``: every key of one run (what the recorder subscribes to)."""
    return f"{run_prefix(run_id)}/**"


def every_run_alive(role: str) -> str:
    """``rcm/*/alive/<role>``: the liveliness tokens of ``role`` in every run."""
    return f"{ROOT}/{_ANY}/{ALIVE.relative(role)}"


def run_id_of(key: str) -> str | None:
    """The run id of a key ``rcm/<run-id>/...``, ``None`` for a key outside the bench's."""
    root, _, rest = key.partition("/")
    run_id = rest.partition("/")[0]
    return run_id if root == ROOT and run_id else None


def relative(run_id: str, key: str) -> str | None:
    """The part of ``key`` after ``rcm/<run-id>/``, or ``None`` for a key of another run."""
    prefix = run_prefix(run_id) + "/"
    return key[len(prefix) :] if key.startswith(prefix) else None


def parse(relative_key: str) -> tuple[Topic, str | None] | None:
    """The topic of a key relative to ``rcm/<run-id>/`` and its varying chunk (None for a
    topic without one); None for a key the bench does not know."""
    for topic in TOPICS:
        matched, part = topic.match(relative_key)
        if matched:
            return topic, part
    return None


def channel_of(relative_key: str) -> str:
    """The MCAP channel the key ``relative_key`` (relative to ``rcm/<run-id>/``) is recorded on,
    a key the bench does not know too."""
    parsed = parse(relative_key)
    return parsed[0].channel_of(parsed[1]) if parsed is not None else f"/{relative_key}"


def parse_channel(channel: str) -> tuple[Topic, str | None] | None:
    """The topic recorded on MCAP channel ``channel`` and its varying chunk (None on
    ``/can/frames``, the frames of every CAN channel); None for a channel of no topic."""
    for topic in TOPICS:
        if topic.one_channel is not None and channel == topic.one_channel:
            return topic, None
    if not channel.startswith("/"):
        return None
    parsed = parse(channel[1:])
    return parsed if parsed is not None and parsed[0].one_channel is None else None


def key_of_channel(run_id: str, channel: str) -> str:
    """The Zenoh key in run ``run_id`` whose messages are recorded on MCAP channel
    ``channel``: the inverse of :func:`channel_of`.

    :raises ValueError: a channel that several keys share (``/can/frames``), or no ``/...``.
    """
    parsed = parse(channel[1:]) if channel.startswith("/") else None
    if not channel.startswith("/") or (parsed is not None and parsed[0].one_channel is not None):
        raise ValueError(f"MCAP channel {channel!r} is not recorded from one key")
    return run_prefix(run_id) + channel
