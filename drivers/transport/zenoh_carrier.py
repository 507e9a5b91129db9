"""The Zenoh carrier of the virtual CAN bus, for a bus that spans machines or that tools
elsewhere must see (docs/architecture.md §4); the local carrier is the default.

Payloads travel on the key ``<key_prefix>/can/<channel>``. The first bus on an endpoint listens
as the Zenoh router, the others connect to it as clients (``mode="auto"``); gossip is off, so
peers could not find each other through a third one. Zenoh delivers on its own threads: each
payload is handed to the reader through an :class:`~drivers.transport.inbox.Inbox`.
"""

import threading

import zenoh

from drivers.transport.inbox import Inbox
from drivers.transport.zenoh_session import (
    ZenohOpenError,
    default_endpoint,
    endpoint_is_live,
    open_session,
)

CARRIER_MODES = ("auto", "client", "router")
# Attempts of auto mode: a listener found may vanish, or another bus may win the listen race.
_AUTO_ATTEMPTS = 3


class ZenohCarrier:
    """Payloads of one channel over Zenoh.

    :param endpoint: Zenoh endpoint; default a Unix socket named after the channel.
    :param mode: ``auto`` (client if something listens on the endpoint, else router),
        ``client`` or ``router``.
    :param key_prefix: the key is ``<key_prefix>/can/<channel>``.
    :param config_file: a Zenoh configuration file (remote benches).
    :param allow_remote: accept endpoints beyond loopback (remote benches).
    :param session: an open session of this process to ride on (not closed by the carrier);
        ``endpoint``, ``mode``, ``config_file`` and ``allow_remote`` are then its business.
    :raises ZenohOpenError: the session could not open.
    :raises zenoh.ZError: its declarations failed.
    """

    max_payload = 1 << 20  # B: Zenoh fragments large payloads itself
    dropped = 0  # Zenoh drops on its own; receivers see gaps in the sequence numbers

    def __init__(
        self,
        channel: str,
        *,
        endpoint: str | None,
        mode: str,
        key_prefix: str,
        config_file: str | None,
        allow_remote: bool,
        session: zenoh.Session | None,
        wait_before_drop: float | None = None,
    ) -> None:
        if mode not in CARRIER_MODES:
            raise ValueError(f"mode: {mode!r} is not one of {CARRIER_MODES}")
        self.endpoint = endpoint or default_endpoint(channel)
        self.key = f"{key_prefix.rstrip('/')}/can/{channel}"
        self._inbox: Inbox[bytes] = Inbox()
        self._owns_session = session is None
        if session is None:
            self._session, self.mode = self._open(mode, config_file, allow_remote, wait_before_drop)
        else:
            self._session, self.mode = session, "shared session"
        try:
            # DROP, never BLOCK: a stalled receiver (a paused recorder) must cost that receiver
            # frames, which it sees as sequence gaps, not stall the sender's control loop (with
            # BLOCK it froze the bench for Zenoh's 5 s wait before closing the link).
            self._publisher = self._session.declare_publisher(
                self.key,
                congestion_control=zenoh.CongestionControl.DROP,
                reliability=zenoh.Reliability.RELIABLE,
                express=True,
                allowed_destination=zenoh.Locality.REMOTE,
            )
            self._subscriber = self._session.declare_subscriber(
                self.key,
                lambda sample: self._inbox.put(sample.payload.to_bytes()),
                allowed_origin=zenoh.Locality.REMOTE,
            )
        except BaseException:
            if self._owns_session:
                self._session.close()
            raise
        self.description = f"Zenoh {self.key} on {self.endpoint} as {self.mode}"

    def _open(
        self, mode: str, config_file: str | None, allow_remote: bool, wait_before_drop: float | None
    ) -> tuple[zenoh.Session, str]:
        """Open the session in the requested role; returns it and the role taken."""

        def as_client() -> zenoh.Session:
            return open_session(
                connect=[self.endpoint],
                mode="client",
                config_file=config_file,
                allow_remote=allow_remote,
                wait_before_drop=wait_before_drop,
            )

        def as_router() -> zenoh.Session:
            return open_session(
                listen=[self.endpoint],
                mode="router",
                config_file=config_file,
                allow_remote=allow_remote,
                wait_before_drop=wait_before_drop,
            )

        if mode == "client":
            return as_client(), "client"
        if mode == "router":
            return as_router(), "router"
        error: ZenohOpenError | None = None
        for _ in range(_AUTO_ATTEMPTS):
            try:
                if endpoint_is_live(self.endpoint):
                    return as_client(), "client"
                return as_router(), "router"
            except ZenohOpenError as exc:  # the listener came or went meanwhile: look again
                error = exc
        assert error is not None
        raise error

    def send(self, payload: bytes, frames: int) -> None:
        """Publish one payload (``frames`` frames) to every other bus on the key."""
        self._publisher.put(payload)

    def wake(self) -> None:
        """Make a reader waiting in :meth:`recv` return ``b""`` (the bus has something of its
        own for it: an echo, a bus error)."""
        self._inbox.put(b"")

    def recv(self, timeout: float | None) -> bytes | None:
        """The next payload, waiting up to ``timeout`` s (None: forever); ``b""`` when woken
        by :meth:`wake`, None when nothing came."""
        return self._inbox.get(timeout)

    def wait_for_receivers(self, timeout: float) -> bool:
        """Whether another bus subscribes (or does within ``timeout`` s)."""
        matched = threading.Event()

        def on_status(status: zenoh.MatchingStatus) -> None:
            if status.matching:
                matched.set()

        listener = self._publisher.declare_matching_listener(on_status)
        try:
            return self._publisher.matching_status.matching or matched.wait(timeout)
        finally:
            listener.undeclare()

    def close(self) -> None:
        """Undeclare; close the session if it is the carrier's own."""
        self._subscriber.undeclare()
        self._publisher.undeclare()
        if self._owns_session:
            self._session.close()
