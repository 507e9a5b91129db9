"""The bench's Zenoh key space, ``rcm/<run-id>/...`` (DESIGN §5), in one place.

Every producer and consumer builds its keys here, so that a topic renamed once is renamed
everywhere. Run ids become a single key chunk, hence the characters Zenoh reserves for key
expressions (``/ * $ ? #``) are refused.
"""

ROOT = "rcm"

_RESERVED = frozenset("/*$?#")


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


def run_prefix(run_id: str) -> str:
    """``rcm/<run-id>``: the prefix of every key of one run."""
    return f"{ROOT}/{check_chunk(run_id, 'run id')}"


def all_keys(run_id: str) -> str:
    """``rcm/<run-id>/**``: every key of one run (what the recorder subscribes to)."""
    return f"{run_prefix(run_id)}/**"


def controller_state(run_id: str) -> str:
    return f"{run_prefix(run_id)}/controller/state"


def plant_truth(run_id: str) -> str:
    return f"{run_prefix(run_id)}/plant/truth"


def drive_status(run_id: str, node: int) -> str:
    """``rcm/<run-id>/drives/<node>/status`` for CANopen node id ``node`` (1..127)."""
    if not 1 <= node <= 127:
        raise ValueError(f"node id {node}: CANopen node ids are 1..127")
    return f"{run_prefix(run_id)}/drives/{node}/status"


def events(run_id: str) -> str:
    return f"{run_prefix(run_id)}/events"


def run_metadata(run_id: str) -> str:
    return f"{run_prefix(run_id)}/run/metadata"


def run_end(run_id: str, role: str) -> str:
    """``rcm/<run-id>/run/end/<role>``: a process's last message, with how many it sent."""
    return f"{run_prefix(run_id)}/run/end/{check_chunk(role, 'role')}"


def can_channel(run_id: str, channel: str) -> str:
    """``rcm/<run-id>/can/<channel>``: the virtual bus's bursts for one CAN channel."""
    return f"{run_prefix(run_id)}/can/{check_chunk(channel, 'CAN channel')}"


def alive(run_id: str, role: str) -> str:
    """``rcm/<run-id>/alive/<role>``: the liveliness token of one process role."""
    return f"{run_prefix(run_id)}/alive/{check_chunk(role, 'role')}"


def all_alive(run_id: str) -> str:
    """``rcm/<run-id>/alive/*``: every liveliness token of one run."""
    return f"{run_prefix(run_id)}/alive/*"


def stop(run_id: str) -> str:
    """``rcm/<run-id>/stop``: a put here ends the run as a protective stop (``rcm-hil stop``);
    the payload, UTF-8 text, says who asks. A command, not telemetry: not recorded."""
    return f"{run_prefix(run_id)}/stop"


def every_run_alive(role: str) -> str:
    """``rcm/*/alive/<role>``: the liveliness tokens of ``role`` in every run."""
    return f"{ROOT}/*/alive/{check_chunk(role, 'role')}"


def run_id_of(key: str) -> str | None:
    """The run id of a key ``rcm/<run-id>/...``, ``None`` for a key outside the bench's."""
    root, _, rest = key.partition("/")
    run_id = rest.partition("/")[0]
    return run_id if root == ROOT and run_id else None


def relative(run_id: str, key: str) -> str | None:
    """The part of ``key`` after ``rcm/<run-id>/``, or ``None`` for a key of another run."""
    prefix = run_prefix(run_id) + "/"
    return key[len(prefix) :] if key.startswith(prefix) else None
