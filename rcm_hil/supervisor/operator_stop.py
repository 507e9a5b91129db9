"""The operator's stop from outside the run: a put on ``rcm/<run-id>/stop`` (``rcm-hil stop``).

The run subscribes to its stop key and latches a protective stop, as Ctrl-C in its own
terminal does; the payload (UTF-8 text) says who asked and becomes the stop's cause. A client
finds the runs to stop without being told where: every run's Zenoh router listens on
``<runtime dir>/<run-id>/zenoh.sock`` (drivers.transport.runtime_dir, removed when the run ends),
and a live run holds the liveliness token ``rcm/<run-id>/alive/supervisor`` there, which tells
a running run from the stale socket of one that was killed.
"""

import contextlib
import getpass
import os
import signal
import socket
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import zenoh

from drivers.transport.zenoh_session import ZenohOpenError, open_session, socket_dir
from rcm_hil.loop.safety import StopCause
from rcm_hil.telemetry import keys
from rcm_hil.telemetry.liveliness import SUPERVISOR_ROLE

ROUTER_SOCKET = "zenoh.sock"  # in the run's directory: the run's router listens there
_DETAIL_MAX = 200  # characters of a put's payload kept in the cause
QUERY_TIMEOUT_S = 2.0  # a liveliness query on a local socket answers in milliseconds
RESEND_S = 0.25  # the stop is put again until the run is gone: a put is not acknowledged


def stop_cause(payload: bytes, key: str) -> StopCause:
    """The protective stop a put of ``payload`` on ``key`` asks for."""
    text = payload.decode("utf-8", "replace").strip()
    text = "".join(ch if ch.isprintable() else " " for ch in text)[:_DETAIL_MAX]
    return StopCause("operator stop", text or f"a put on {key}")


def listen_for_stop(
    session: zenoh.Session, run_id: str, on_stop: Callable[[StopCause], None]
) -> zenoh.Subscriber:
    """Call ``on_stop(cause)`` (on a Zenoh thread: it should only latch) for every put on the
    run's stop key. Keep the subscriber referenced for as long as the run listens."""
    key = keys.STOP.key(run_id)
    return session.declare_subscriber(
        key, lambda sample: on_stop(stop_cause(sample.payload.to_bytes(), key))
    )


@contextlib.contextmanager
def stop_on_signals(on_stop: Callable[[StopCause], None]) -> Iterator[None]:
    """Within the ``with``, SIGINT and SIGTERM (Ctrl-C in the run's terminal, a ``kill``) call
    ``on_stop(StopCause("operator stop", <signal name>))``; the previous handlers come back at
    its end. Only the main thread may install handlers: in another thread (a Dask worker's
    task) the process's own stay."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, _frame: object) -> None:
        on_stop(StopCause("operator stop", signal.Signals(signum).name))

    previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for signum, old in previous.items():
            signal.signal(signum, old)


def requester() -> str:
    """Who stops: this command, user, host and pid, as the run's stop cause will say."""
    return f"rcm-hil stop by {getpass.getuser()}@{socket.gethostname()} (pid {os.getpid()})"


@dataclass(frozen=True, slots=True)
class FoundRun:
    """A running run: its id and the endpoint its router listens on."""

    run_id: str
    endpoint: str


def local_endpoints(run_id: str | None = None) -> list[str]:
    """The routers of the runs of this user on this machine (all, or run ``run_id``'s)."""
    base = socket_dir()
    paths = [base / run_id / ROUTER_SOCKET] if run_id else sorted(base.glob(f"*/{ROUTER_SOCKET}"))
    return [f"unixsock-stream/{p}" for p in paths if p.is_socket()]


def runs_alive(session: zenoh.Session) -> list[str]:
    """The ids of the runs whose supervisor token this session sees."""
    replies = session.liveliness().get(
        keys.every_run_alive(SUPERVISOR_ROLE), timeout=QUERY_TIMEOUT_S
    )
    found = {keys.run_id_of(str(r.ok.key_expr)) for r in replies if r.ok is not None}
    return sorted(run for run in found if run)


def _client(endpoint: str) -> zenoh.Session | None:
    try:
        return open_session(connect=[endpoint], mode="client")
    except ZenohOpenError:  # a stale socket: its run was killed and left it behind
        return None


def stop_runs(
    endpoints: Sequence[str],
    run_id: str | None,
    who: str,
    wait: float,
    report: Callable[[str], None],
) -> tuple[list[FoundRun], list[FoundRun]]:
    """Put a stop (text ``who``) to every live run behind ``endpoints`` (only ``run_id`` when
    given) until its supervisor token is gone, for at most ``wait`` s per endpoint;
    ``report`` is told of each run stopping and gone. (runs found, runs still alive)."""
    found: list[FoundRun] = []
    alive: list[FoundRun] = []
    for endpoint in endpoints:
        session = _client(endpoint)
        if session is None:
            continue
        with session:
            runs = [r for r in runs_alive(session) if run_id is None or r == run_id]
            found += [FoundRun(r, endpoint) for r in runs]
            for run in runs:
                report(f"run {run}: operator stop sent ({endpoint})")
            deadline = time.monotonic() + wait
            while runs:
                for run in runs:
                    session.put(keys.STOP.key(run), who.encode())
                time.sleep(RESEND_S)
                still = set(runs_alive(session))
                for run in runs:
                    if run not in still:
                        report(f"run {run}: ended")
                runs = [r for r in runs if r in still]
                if time.monotonic() > deadline:
                    alive += [FoundRun(r, endpoint) for r in runs]
                    break
    return found, alive


def search_place(run_id: str | None, endpoint: str | None) -> str:
    """Where `stop_runs` looks, for the "no run found" message."""
    return endpoint or str(socket_dir() / (run_id or "*") / ROUTER_SOCKET)
