"""The one place the project opens Zenoh sessions, with the bench's network policy built in.

Policy (docs/architecture.md §5, docs/faults.md): multicast scouting and gossip off; listen and
connect only on Unix sockets or loopback (127.0.0.0/8, ``[::1]``, ``localhost``). Anything else — an
endpoint on another interface, a configuration file that turns scouting on or listens on all
interfaces (Zenoh's own router default is ``tcp/[::]:7447``) — raises
:class:`ZenohConfigError`, unless the caller passes ``allow_remote=True``: the explicit opt-in
for a remote bench (see ``configs/zenoh/remote-example.json5``). Even then this module never
turns multicast or gossip on by itself; only a configuration file can.

Topology that works with gossip off: one session in ``router`` mode listens, the others
connect to it in ``client`` mode; peers do not discover each other through a third peer.
"""

import contextlib
import ipaddress
import json
import os
import socket
from collections.abc import Sequence
from typing import Any, Literal

import zenoh

from drivers.transport.runtime_dir import socket_dir

ZenohMode = Literal["peer", "client", "router"]
ZENOH_MODES: tuple[str, ...] = ("peer", "client", "router")

UNIX_SCHEME = "unixsock-stream"
_LOOPBACK_SCHEMES = ("tcp", "udp")
# sun_path is 108 bytes on Linux, including the terminating NUL.
MAX_UNIX_PATH = 107
_LIVENESS_TIMEOUT = 0.5  # s: a live local listener accepts at once
_ALLOWED = "unixsock-stream/<path>, or tcp/udp on 127.0.0.0/8, [::1] or localhost"


_DATA_QUEUE_SIZE = "transport/link/tx/queue/size/data"
_WAIT_BEFORE_DROP = "transport/link/tx/queue/congestion_control/drop/wait_before_drop"  # µs
_ZENOH_DEFAULT_DATA_QUEUE_BATCHES = 2
DATA_QUEUE_BATCHES = 16  # zenoh's maximum


class ZenohConfigError(ValueError):
    """A Zenoh configuration the bench refuses; the message names the key and the reason."""


class ZenohOpenError(ZenohConfigError):
    """Zenoh could not open a session: nothing listens where it should connect, or the place
    it should listen on is taken. The message names the endpoints and Zenoh's reason."""


def default_endpoint(channel: str) -> str:
    """The Unix-socket endpoint of a local channel: ``unixsock-stream/<dir>/<channel>.sock``
    with ``<dir>`` = :func:`socket_dir`."""
    if not channel or "/" in channel or channel in (".", ".."):
        raise ZenohConfigError(f"channel {channel!r}: must be a plain name (no '/')")
    return f"{UNIX_SCHEME}/{socket_dir() / channel}.sock"


def _split_endpoint(endpoint: str) -> tuple[str, str]:
    """``(scheme, address)`` of ``scheme/address[?metadata][#config]``."""
    scheme, sep, rest = endpoint.partition("/")
    if not sep:
        raise ZenohConfigError(f"endpoint {endpoint!r}: not of the form <protocol>/<address>")
    for mark in ("?", "#"):
        rest = rest.partition(mark)[0]
    return scheme, rest


def unix_socket_path(endpoint: str) -> str | None:
    """The socket path of a ``unixsock-stream`` endpoint, ``None`` for other protocols."""
    scheme, address = _split_endpoint(endpoint)
    return address if scheme == UNIX_SCHEME else None


def _host_of(address: str) -> str:
    if address.startswith("["):
        return address[1 : address.find("]")]
    return address.rpartition(":")[0]


def endpoint_problem(endpoint: str) -> str | None:
    """Why ``endpoint`` is not a local endpoint the default policy accepts, or ``None``."""
    try:
        scheme, address = _split_endpoint(endpoint)
    except ZenohConfigError as exc:
        return str(exc)
    if scheme == UNIX_SCHEME:
        if not address:
            return f"{endpoint!r} has no socket path"
        if len(address.encode()) > MAX_UNIX_PATH:
            return f"{endpoint!r}: socket path longer than {MAX_UNIX_PATH} bytes"
        return None
    if scheme in _LOOPBACK_SCHEMES:
        host = _host_of(address)
        if host == "localhost":
            return None
        with contextlib.suppress(ValueError):
            if ipaddress.ip_address(host).is_loopback:
                return None
    return f"{endpoint!r} is not a loopback endpoint (allowed: {_ALLOWED})"


def endpoint_is_live(endpoint: str) -> bool:
    """Whether something accepts connections on ``endpoint`` now (Unix socket or TCP)."""
    path = unix_socket_path(endpoint)
    if path is not None:
        family, target = socket.AF_UNIX, path
    else:
        scheme, address = _split_endpoint(endpoint)
        if scheme != "tcp":
            return False
        host, port = _host_of(address), int(address.rpartition(":")[2])
        family = socket.AF_INET6 if ":" in host else socket.AF_INET
        target = (host, port)
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        probe.settimeout(_LIVENESS_TIMEOUT)
        try:
            probe.connect(target)
        except OSError:
            return False
    return True


def _remove_stale_socket(endpoint: str) -> None:
    """Remove a Unix socket file (and Zenoh's ``.lock`` beside it) that nobody listens on."""
    path = unix_socket_path(endpoint)
    if path is None or not os.path.exists(path) or endpoint_is_live(endpoint):
        return
    for stale in (path, path + ".lock"):
        with contextlib.suppress(FileNotFoundError):
            os.unlink(stale)


def _read(config: zenoh.Config, key: str) -> Any:
    return json.loads(config.get_json(key))


def _endpoint_lists(value: Any) -> list[str]:
    """Endpoints of a ``listen``/``connect`` value: a list, or a per-mode dict of lists."""
    if value is None:
        return []
    if isinstance(value, dict):
        return [ep for per_mode in value.values() for ep in per_mode or ()]
    return list(value)


def effective_config_problems(config: zenoh.Config) -> list[str]:
    """Everything in a built configuration that breaks the local-only policy.

    Reads the configuration back (``config.get_json``), so Zenoh's defaults count: an unset
    multicast flag is on, an unset router listen list is ``tcp/[::]:7447``.

    :return: one message per problem, each starting with the configuration key.
    """
    problems = []
    for key in ("scouting/multicast/enabled", "scouting/gossip/enabled"):
        value = _read(config, key)
        if value is not False:
            problems.append(f"{key}: must be false (it is {json.dumps(value)}; unset means on)")
    for key in ("listen/endpoints", "connect/endpoints"):
        for endpoint in _endpoint_lists(_read(config, key)):
            problem = endpoint_problem(endpoint)
            if problem:
                problems.append(f"{key}: {problem}")
    return problems


def _insert_endpoints(
    config: zenoh.Config, key: str, endpoints: Sequence[str], allow_remote: bool
) -> None:
    problems = [f"{key}: {p}" for p in map(endpoint_problem, endpoints) if p]
    if problems and not allow_remote:
        raise ZenohConfigError("refusing Zenoh configuration: " + "; ".join(problems))
    try:
        config.insert_json5(key, json.dumps(list(endpoints)))
    except zenoh.ZError as exc:
        raise ZenohConfigError(f"{key}: {exc}") from None


def build_config(
    *,
    connect: Sequence[str] = (),
    listen: Sequence[str] = (),
    mode: ZenohMode = "peer",
    config_file: str | os.PathLike[str] | None = None,
    allow_remote: bool = False,
    wait_before_drop: float | None = None,
) -> zenoh.Config:
    """The configuration :func:`open_session` opens; see there for the arguments.

    :raises ZenohConfigError: for a configuration that breaks the policy.
    """
    if mode not in ZENOH_MODES:
        raise ZenohConfigError(f"mode: {mode!r} is not one of {ZENOH_MODES}")
    if mode == "client" and listen:
        raise ZenohConfigError("listen/endpoints: a client does not listen; use router mode")
    config = zenoh.Config.from_file(str(config_file)) if config_file else zenoh.Config()
    config.insert_json5("mode", json.dumps(mode))
    # Explicit endpoints win over the file's; without a file, empty lists replace Zenoh's
    # defaults (a router would otherwise listen on every interface).
    for key, endpoints in (("connect/endpoints", connect), ("listen/endpoints", listen)):
        if endpoints or not config_file:
            _insert_endpoints(config, key, endpoints, allow_remote)
    for key in ("scouting/multicast/enabled", "scouting/gossip/enabled"):
        if _read(config, key) is None:
            config.insert_json5(key, "false")
    if (
        _read(config, "scouting/multicast/enabled") is False
        and _read(config, "scouting/delay") is None
    ):
        # Zenoh otherwise waits 500 ms at open for scouting replies that cannot come.
        config.insert_json5("scouting/delay", "0")
    if wait_before_drop is not None:
        config.insert_json5(_WAIT_BEFORE_DROP, str(round(wait_before_drop * 1e6)))
    if _read(config, _DATA_QUEUE_SIZE) == _ZENOH_DEFAULT_DATA_QUEUE_BATCHES:
        # Every express message (a CAN burst) takes a batch of its own: with zenoh's default of
        # 2 a burst of frames sent in a row meets a full queue on a loaded machine, and a DROP
        # publisher (the bus, telemetry) would lose frames of a perfectly healthy link.
        config.insert_json5(_DATA_QUEUE_SIZE, str(DATA_QUEUE_BATCHES))
    problems = effective_config_problems(config)
    if problems and not allow_remote:
        source = f" (from {config_file})" if config_file else ""
        raise ZenohConfigError(
            f"refusing Zenoh configuration{source}: "
            + "; ".join(problems)
            + ". Pass allow_remote=True to opt into a remote bench."
        )
    return config


def open_session(
    *,
    connect: Sequence[str] = (),
    listen: Sequence[str] = (),
    mode: ZenohMode = "peer",
    config_file: str | os.PathLike[str] | None = None,
    allow_remote: bool = False,
    wait_before_drop: float | None = None,
) -> zenoh.Session:
    """Open a Zenoh session under the bench's network policy.

    :param connect: endpoints to connect to (``unixsock-stream/<path>``, ``tcp/127.0.0.1:<p>``).
    :param listen: endpoints to listen on; a stale Unix socket file nobody listens on is
        removed first.
    :param mode: Zenoh mode; a shared bus is one ``router`` that listens and ``client`` s.
    :param config_file: a Zenoh JSON5/YAML configuration file; explicit endpoints override it.
    :param allow_remote: accept endpoints and files beyond loopback (remote benches only).
    :param wait_before_drop: s a DROP publisher waits for room on a full link before it drops
        (Zenoh's default 1 ms); a lockstep run waits longer, as there a slow subscriber may
        slow the run but should not cost it data.
    :raises ZenohConfigError: for a configuration that breaks the policy.
    :raises ZenohOpenError: when Zenoh cannot open, e.g. a live process holds a listen socket
        or nothing listens on the client's connect endpoints.
    """
    config = build_config(
        connect=connect,
        listen=listen,
        mode=mode,
        config_file=config_file,
        allow_remote=allow_remote,
        wait_before_drop=wait_before_drop,
    )
    for endpoint in _endpoint_lists(_read(config, "listen/endpoints")):
        _remove_stale_socket(endpoint)
    try:
        return zenoh.open(config)
    except zenoh.ZError as exc:
        # Zenoh's message ends in the Rust source location it was raised at: not for a user.
        reason = str(exc).partition("  at /")[0].strip().rstrip("!")
        where = (
            ", ".join([*(f"connect to {e}" for e in connect), *(f"listen on {e}" for e in listen)])
            or "as configured"
        )
        raise ZenohOpenError(f"cannot open a Zenoh session ({where}): {reason}") from None
