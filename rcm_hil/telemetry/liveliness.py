"""Who is alive in a run: Zenoh liveliness tokens under ``rcm/<run-id>/alive/<role>``.

A token disappears when its process undeclares it, closes its session or dies (Zenoh notices
the closed link), which is how the supervisor learns that the recorder, the controller or the
emulator is gone — and how the recorder signals that it is subscribed and ready.
"""

import threading
from collections.abc import Callable, Iterable

import zenoh

from rcm_hil.telemetry import keys

#: The roles of a run's processes, the last part of their tokens' keys (and of the end-of-run
#: records: `run.end.<role>`).
SUPERVISOR_ROLE = "supervisor"
RECORDER_ROLE = "recorder"
CONTROLLER_ROLE = "controller"


def declare_alive(session: zenoh.Session, run_id: str, role: str) -> zenoh.LivelinessToken:
    """Declare ``role`` alive in run ``run_id`` for as long as the returned token is referenced.

    Zenoh undeclares a token that is garbage collected: keep it, and undeclare it (or exit) to
    go away.
    """
    return session.liveliness().declare_token(keys.ALIVE.key(run_id, role))


def _role_of(sample: zenoh.Sample, run_id: str) -> str | None:
    parsed = keys.parse(keys.relative(run_id, str(sample.key_expr)) or "")
    return parsed[1] if parsed is not None and parsed[0] is keys.ALIVE else None


def watch_alive(
    session: zenoh.Session, run_id: str, roles: Iterable[str], on_lost: Callable[[str], None]
) -> zenoh.Subscriber:
    """Call ``on_lost(role)`` when the token of one of ``roles`` disappears.

    ``on_lost`` runs on a Zenoh thread: it should only set a flag or enqueue. Keep the returned
    subscriber referenced (and undeclare it) for as long as watching is wanted.
    """
    watched = frozenset(keys.check_chunk(role, "role") for role in roles)

    def on_sample(sample: zenoh.Sample) -> None:
        role = _role_of(sample, run_id)
        if sample.kind == zenoh.SampleKind.DELETE and role in watched:
            on_lost(role)

    return session.liveliness().declare_subscriber(keys.ALIVE.key_expr(run_id), on_sample)


def wait_alive(session: zenoh.Session, run_id: str, roles: Iterable[str], timeout: float) -> None:
    """Return once every one of ``roles`` has a live token in run ``run_id``.

    :param timeout: longest wait, s.
    :raises TimeoutError: naming the roles still missing after ``timeout``.
    """
    missing = {keys.check_chunk(role, "role") for role in roles}
    lock = threading.Lock()
    all_there = threading.Event()

    def on_sample(sample: zenoh.Sample) -> None:
        role = _role_of(sample, run_id)
        with lock:
            if sample.kind == zenoh.SampleKind.PUT:
                missing.discard(role)
            if not missing:
                all_there.set()

    if not missing:
        return
    # history=True replays the tokens already declared, so a role that came up before this
    # call counts at once.
    subscriber = session.liveliness().declare_subscriber(
        keys.ALIVE.key_expr(run_id), on_sample, history=True
    )
    try:
        if not all_there.wait(timeout):
            with lock:
                still = sorted(missing)
            raise TimeoutError(
                f"run {run_id}: no liveliness token for {', '.join(still)} after {timeout:g} s"
            )
    finally:
        subscriber.undeclare()
