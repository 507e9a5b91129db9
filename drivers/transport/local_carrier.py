"""The local carrier of the virtual CAN bus: the kernel moves payloads between the processes of
one machine (docs/architecture.md §4).

A channel is a directory, ``<socket dir>/can/<channel>/`` (mode 0700). Each member listens on
its own ``AF_UNIX`` ``SOCK_SEQPACKET`` socket there (``<pid>-<id>.sock``); a member that joins
connects to every member present, and each connection carries payloads both ways. Joins take a
lock file of the channel in turn, so every pair of members is connected exactly once, and a
member's constructor returns only once each peer has confirmed the connection: from then on it
receives whatever any member sends.

A payload (one burst of frames) is written to each peer's connection in turn; the thread that
calls :meth:`LocalCarrier.recv` waits in the kernel (``epoll``) on its own connections, so a
payload costs one wake-up of the reader and no thread hand-off.

Why connections and not one datagram socket per member: an unconnected ``AF_UNIX`` datagram
socket queues at most ``net.unix.max_dgram_qlen`` datagrams (10 on the project's machines, three
cycles of the bench); a connection is bounded only by its sender's buffer (``SO_SNDBUF``, asked
for :data:`SEND_BUFFER`: thousands of payloads).

A member that does not read: its connections fill, a send to it waits at most ``send_timeout``
for room (as a full transmit queue holds a real controller), then the member counts as stalled
and what is sent to it is dropped and counted, without waiting, until it reads again; it sees
the loss as a gap in each sender's sequence numbers. A member that dies: the kernel closes its
connections and the others let it go at their next send or receive; the socket file it leaves
is removed by the next member that finds nobody listening on it.
"""

import collections
import contextlib
import fcntl
import logging
import os
import select
import socket
import struct
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Self

from drivers.transport.runtime_dir import RuntimeDirError, private_dir, socket_dir

LOG = logging.getLogger(__name__)

SEND_BUFFER = 1 << 20  # B asked per connection; the kernel doubles it, wmem_max caps it
MAX_PAYLOAD = 1 << 16  # B: the largest payload one recv takes whole (bursts are split below)
DEFAULT_SEND_TIMEOUT = 0.05  # s a send waits for room at a peer before counting it stalled
#: s a reader spins by default before it blocks, while its recent waits were shorter (`_wait`).
DEFAULT_SPIN = 100e-6
_WAIT_SMOOTHING = 0.1  # weight of the latest wait in the running mean
CONFIRM_TIMEOUT = 2.0  # s a joining member waits for the others' confirmations, all together
LOCK_TIMEOUT = 20.0  # s for the channel's lock: a hang check (a join holds it ~CONFIRM_TIMEOUT)
_MAX_UNIX_PATH = 107  # sun_path is 108 bytes on Linux, with its terminating NUL
_SOCKET_SUFFIX = ".sock"
_JOIN_LOCK = ".join.lock"
_MASTER_LOCK = "master.lock"

# Control messages of the connection handshake start with a 0 byte, which no payload may.
_HELLO = struct.Struct("<BBQI")  # 0, kind, member id, pid
_KIND_HELLO, _KIND_WELCOME = 1, 2
_NOSIGNAL = socket.MSG_NOSIGNAL
_DONTWAIT = socket.MSG_DONTWAIT


class ChannelError(RuntimeDirError):
    """A channel that cannot be joined; the message names the channel and why."""


def channel_problem(channel: str) -> str | None:
    """Why ``channel`` cannot name a local channel, or None: not a plain file name, or so long
    that its members' socket paths would not fit a Unix socket address."""
    if not channel or "/" in channel or channel in (".", "..") or "\0" in channel:
        return f"channel {channel!r}: must be a plain name (no '/')"
    # A member's socket: <pid, at most 7 digits>-<member id, 16 hex digits>.sock
    longest = socket_dir() / "can" / channel / f"{'9' * 7}-{'f' * 16}{_SOCKET_SUFFIX}"
    if len(os.fsencode(longest)) > _MAX_UNIX_PATH:
        return (
            f"channel {channel!r}: too long, its members' socket paths ({longest}) would "
            f"exceed {_MAX_UNIX_PATH} bytes"
        )
    return None


def channel_dir(channel: str) -> Path:
    """The directory of local channel ``channel``: ``<socket dir>/can/<channel>``, mode 0700.

    :raises ChannelError: see :func:`channel_problem`.
    """
    if (problem := channel_problem(channel)) is not None:
        raise ChannelError(problem)
    return private_dir(private_dir(socket_dir() / "can") / channel)


@contextlib.contextmanager
def _channel_lock(directory: Path, channel: str):
    """Hold the channel's join lock: members join, leave and clean up one at a time."""
    deadline = time.monotonic() + LOCK_TIMEOUT
    while True:
        private_dir(directory)  # again: the last member to leave may have removed it
        try:
            lock = open(directory / _JOIN_LOCK, "a")  # noqa: SIM115 - closed below
        except FileNotFoundError:
            continue
        try:
            while True:
                try:
                    fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
                    break
                except BlockingIOError:
                    if time.monotonic() > deadline:
                        raise ChannelError(
                            f"channel {channel!r}: another member held its join "
                            f"lock for more than {LOCK_TIMEOUT:g} s"
                        ) from None
                    time.sleep(0.002)
            try:  # still the channel's lock file, not one a leaving member just removed?
                current = os.stat(directory / _JOIN_LOCK).st_ino == os.fstat(lock.fileno()).st_ino
            except FileNotFoundError:
                current = False
            if current:
                yield
                return
        finally:
            lock.close()


def _clean_up(directory: Path, channel: str) -> None:
    """Remove a channel's directory when no member listens there and no master holds it."""
    try:
        with _channel_lock(directory, channel):
            _remove_if_unused(directory)
    except ChannelError:
        pass  # busy: whoever holds the lock uses the channel


def remove_if_unused(channel: str) -> bool:
    """Remove local channel ``channel``'s directory if nobody uses it any more (socket files
    of dead members go first); whether it is gone."""
    directory = socket_dir() / "can" / channel
    if directory.exists():
        _clean_up(directory, channel)
    return not directory.exists()


def _remove_if_unused(directory: Path) -> None:
    """What :func:`_clean_up` does; the caller holds the join lock. Socket files nobody listens
    on (members that died) go first."""
    for path in directory.glob(f"*{_SOCKET_SUFFIX}"):
        if _listened_on(path):
            return
        with contextlib.suppress(FileNotFoundError):
            path.unlink()
    master = directory / _MASTER_LOCK
    with contextlib.suppress(FileNotFoundError), open(master, "a") as held:
        try:
            fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return  # a master is still there
        master.unlink()
    with contextlib.suppress(FileNotFoundError):
        (directory / _JOIN_LOCK).unlink()
    with contextlib.suppress(OSError):  # not empty: something else lives there
        directory.rmdir()


def _listened_on(path: Path) -> bool:
    """Whether a member listens on socket file ``path`` (a refused connection: nobody)."""
    with socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET) as probe:
        probe.settimeout(CONFIRM_TIMEOUT)
        try:
            probe.connect(str(path))
        except (ConnectionRefusedError, FileNotFoundError):
            return False
        except OSError:
            return True  # a full backlog, a slow member: someone is there
        return True


@dataclass(slots=True)
class _Peer:
    """One connection to another member of the channel."""

    sock: socket.socket
    fd: int
    member: int
    pid: int
    stalled: bool = False
    dropped: int = 0  # frames not delivered to it (stalled)
    dropped_before: int = 0  # … when its present stall began
    talks: bool = False  # it has sent this member something


class LocalCarrier:
    """Membership of one local channel: payloads to every other member, theirs to this one.

    :param channel: the channel's name (a directory under the socket directory).
    :param directory: the channel's directory instead of the default (tests, benchmarks).
    :param send_timeout: s a send waits for room at a peer that does not read before it is
        counted stalled.
    :param spin: s a reader spins before it blocks while its recent waits were shorter; 0
        never (see :meth:`_wait`).
    :raises ChannelError: the channel cannot be joined (its path too long, its lock held).
    """

    max_payload = MAX_PAYLOAD

    def __init__(
        self,
        channel: str,
        *,
        directory: str | os.PathLike[str] | None = None,
        send_timeout: float = DEFAULT_SEND_TIMEOUT,
        spin: float = DEFAULT_SPIN,
    ) -> None:
        self.directory = private_dir(Path(directory)) if directory else channel_dir(channel)
        self.member = int.from_bytes(os.urandom(8), "little") or 1
        self.path = self.directory / f"{os.getpid()}-{self.member:016x}{_SOCKET_SUFFIX}"
        if len(os.fsencode(self.path)) > _MAX_UNIX_PATH:
            raise ChannelError(
                f"channel {channel!r}: socket path {self.path} is longer than "
                f"{_MAX_UNIX_PATH} bytes"
            )
        if not 0.0 < send_timeout < 60.0:
            raise ValueError(f"send_timeout: {send_timeout} s is not in (0, 60)")
        self.send_timeout = send_timeout
        seconds, fraction = divmod(send_timeout, 1.0)
        self._sndtimeo = struct.pack("ll", int(seconds), int(fraction * 1e6))
        self.description = f"local channel {channel!r} ({self.directory})"
        self._peers: dict[int, _Peer] = {}
        self._send_list: tuple[_Peer, ...] = ()
        self._lock = threading.Lock()
        self._joined = threading.Condition(self._lock)
        self._ready: collections.deque[int] = collections.deque()
        self._dropped_total = 0
        self._mean_wait = 0.0  # s, running mean of the waits for a payload
        if not 0.0 <= spin < 0.1:
            raise ValueError(f"spin: {spin} s is not in [0, 0.1)")
        # Spinning on one CPU would only keep the awaited process from running.
        self._spin = spin if len(os.sched_getaffinity(0)) > 1 else 0.0
        self._closed = False
        self._epoll = select.epoll()
        self._wake = os.eventfd(0, os.EFD_NONBLOCK | os.EFD_CLOEXEC)
        self._epoll.register(self._wake, select.EPOLLIN)
        self._listener = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        try:
            with _channel_lock(self.directory, channel):
                self._listener.bind(str(self.path))
                self._listener.listen(128)
                pending = [
                    conn
                    for other in sorted(self.directory.glob(f"*{_SOCKET_SUFFIX}"))
                    if other != self.path and (conn := self._connect(other)) is not None
                ]
                self._confirm(pending)
        except BaseException:
            self._release()
            raise
        self._acceptor = threading.Thread(
            target=self._accept_loop, daemon=True, name=f"rcm_virtual-{channel}-accept"
        )
        self._acceptor.start()

    # -- joining ---------------------------------------------------------------------------

    def _hello(self, kind: int) -> bytes:
        return _HELLO.pack(0, kind, self.member, os.getpid())

    def _connect(self, other: Path) -> tuple[socket.socket, Path] | None:
        """Connect to the member listening on ``other`` and greet it; the connection, None when
        nobody listens there (a dead member's file, removed) or it is gone."""
        conn = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        conn.settimeout(CONFIRM_TIMEOUT)
        try:
            conn.connect(str(other))
            conn.send(self._hello(_KIND_HELLO))
        except ConnectionRefusedError:  # nobody listens: left by a member that died
            conn.close()
            with contextlib.suppress(FileNotFoundError):
                other.unlink()
            return None
        except OSError as exc:  # gone meanwhile, or its backlog full for CONFIRM_TIMEOUT
            conn.close()
            LOG.warning(
                "%s: could not connect to member %s (%s)", self.description, other.name, exc
            )
            return None
        return conn, other

    def _confirm(self, pending: list[tuple[socket.socket, Path]]) -> None:
        """Wait for the confirmations of the members connected to, all within one
        CONFIRM_TIMEOUT, and take them in."""
        waiting = {conn.fileno(): (conn, other) for conn, other in pending}
        poller = select.poll()
        for fd in waiting:
            poller.register(fd, select.POLLIN)
        deadline = time.monotonic() + CONFIRM_TIMEOUT
        while waiting and (remaining := deadline - time.monotonic()) > 0:
            for fd, _ in poller.poll(remaining * 1000):
                conn, _other = waiting.pop(fd)
                poller.unregister(fd)
                peer = self._greeting(conn, _KIND_WELCOME, _DONTWAIT)
                if peer is not None:
                    with self._lock:
                        self._add(conn, *peer)
        for conn, other in waiting.values():
            # Connected, but it does not answer: a stopped process. Its connection stays, as a
            # stalled member's; it takes us in when it runs again (its confirmation then
            # arrives among the payloads and is passed over).
            LOG.warning(
                "%s: member %s did not confirm the connection within %g s; counted "
                "stalled until it reads",
                self.description,
                other.name,
                CONFIRM_TIMEOUT,
            )
            pid = int(other.name.partition("-")[0]) if other.name[0].isdigit() else 0
            with self._lock:
                self._add(conn, 0, pid).stalled = True

    def _accept_loop(self) -> None:
        while True:
            try:
                conn, _ = self._listener.accept()
            except OSError:
                return
            if self._closed:
                conn.close()
                return
            conn.settimeout(CONFIRM_TIMEOUT)
            peer = self._greeting(conn, _KIND_HELLO)
            if peer is None:
                continue
            with self._lock:
                if self._closed:
                    conn.close()
                    return
                # Added before the confirmation is sent, under the send lock: every payload
                # sent after it reaches the newcomer, and none comes before it.
                self._add(conn, *peer)
                try:
                    conn.send(self._hello(_KIND_WELCOME), _NOSIGNAL)
                except OSError:
                    self._remove(self._peers[conn.fileno()])

    @staticmethod
    def _greeting(conn: socket.socket, kind: int, flags: int = 0) -> tuple[int, int] | None:
        """The (member id, pid) of a greeting of ``kind`` read from ``conn``; None (and
        ``conn`` closed) when what came is none."""
        try:
            message = conn.recv(_HELLO.size, flags)
        except OSError:
            message = b""
        if len(message) == _HELLO.size:
            zero, got, member, pid = _HELLO.unpack(message)
            if zero == 0 and got == kind:
                return member, pid
        conn.close()
        return None

    def _add(self, conn: socket.socket, member: int, pid: int) -> _Peer:
        """Take ``conn`` into the send list and the receive set; the caller holds the lock."""
        conn.settimeout(None)  # blocking: SO_SNDTIMEO bounds a send, recv never waits
        conn.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, SEND_BUFFER)
        conn.setsockopt(socket.SOL_SOCKET, socket.SO_SNDTIMEO, self._sndtimeo)
        peer = _Peer(conn, conn.fileno(), member, pid)
        self._peers[peer.fd] = peer
        self._order()
        self._epoll.register(peer.fd, select.EPOLLIN)
        self._joined.notify_all()
        return peer

    def _talks(self, peer: _Peer) -> None:
        """``peer`` sends to this member: from now on it is written to before the members that
        only listen (loggers, the recorder), so their wake-ups do not delay its answer."""
        with self._lock:
            peer.talks = True
            self._order()

    def _order(self) -> None:
        """The send list, members that talk first; the caller holds the lock."""
        self._send_list = tuple(sorted(self._peers.values(), key=lambda p: not p.talks))

    def _remove(self, peer: _Peer) -> None:
        """Let a peer go; the caller holds the lock."""
        if self._peers.get(peer.fd) is not peer:
            return
        del self._peers[peer.fd]
        self._order()
        with contextlib.suppress(OSError):
            self._epoll.unregister(peer.fd)
        peer.sock.close()

    # -- the data path -----------------------------------------------------------------------

    def send(self, payload: bytes, frames: int) -> None:
        """Write ``payload`` (``frames`` frames, for the drop count) to every peer."""
        with self._lock:
            for peer in self._send_list:
                try:
                    peer.sock.send(payload, _DONTWAIT | _NOSIGNAL if peer.stalled else _NOSIGNAL)
                except BlockingIOError:
                    peer.dropped += frames
                    self._dropped_total += frames
                    if not peer.stalled:
                        peer.stalled = True
                        peer.dropped_before = peer.dropped - frames
                        LOG.warning(
                            "%s: member pid %d has not read for %g s; dropping what is "
                            "sent to it until it reads",
                            self.description,
                            peer.pid,
                            self.send_timeout,
                        )
                except OSError:  # it left or died
                    self._remove(peer)
                else:
                    if peer.stalled:
                        peer.stalled = False
                        if peer.dropped > peer.dropped_before:
                            LOG.warning(
                                "%s: member pid %d reads again after %d frames dropped",
                                self.description,
                                peer.pid,
                                peer.dropped - peer.dropped_before,
                            )

    def wake(self) -> None:
        """Make a reader waiting in :meth:`recv` return ``b""`` (the bus has something of its
        own for it: an echo, a bus error)."""
        with contextlib.suppress(OSError):
            os.eventfd_write(self._wake, 1)

    def recv(self, timeout: float | None) -> bytes | None:
        """The next payload from any peer (in send order per peer), waiting up to ``timeout``
        s (None: forever); ``b""`` when woken by :meth:`wake`, None when nothing came."""
        ready, peers = self._ready, self._peers
        deadline = None
        while True:
            while ready:
                fd = ready.popleft()
                peer = peers.get(fd)
                if peer is None:
                    if fd == self._wake:
                        with contextlib.suppress(OSError):
                            os.eventfd_read(fd)
                        return b""
                    continue
                try:
                    payload = peer.sock.recv(MAX_PAYLOAD, _DONTWAIT)
                except BlockingIOError:
                    continue
                except OSError:
                    payload = b""
                if not payload:  # the peer closed its end
                    with self._lock:
                        self._remove(peer)
                    continue
                if payload[0]:
                    if not peer.talks:
                        self._talks(peer)
                    return payload
            if timeout is None:
                remaining = -1.0
            elif deadline is None:
                remaining, deadline = timeout, time.monotonic() + timeout
            else:
                remaining = deadline - time.monotonic()
                if remaining <= 0.0:
                    return None
            try:
                events = self._wait(remaining)
            except (OSError, ValueError):  # closed under a reader
                return None
            if not events and remaining >= 0.0:
                return None
            ready.extend(fd for fd, _ in events)

    def _wait(self, timeout: float) -> list[tuple[int, int]]:
        """epoll's events within ``timeout`` s (negative: forever), spinning first while
        answers have lately come within the spin time (:data:`DEFAULT_SPIN`).

        Why spin: on a virtual machine a process that blocks lets its vCPU halt, and waking it
        costs tens of µs and cold caches (measured: a ping-pong that spins up to 20 µs before
        blocking ran 5–15× faster than one that blocks at once). A lockstep cycle's answer
        comes within a few tens of µs; a realtime wait for the next SYNC does not, and then
        this member does not spin (the running mean of its waits tells which).
        """
        poll = self._epoll.poll
        spin = self._spin
        if self._mean_wait >= spin or timeout == 0.0:
            start = time.perf_counter()
            events = poll(timeout)
        else:
            start = time.perf_counter()
            spin_end = start + (spin if timeout < 0.0 else min(spin, timeout))
            while not (events := poll(0)) and time.perf_counter() < spin_end:
                pass
            if not events:
                events = poll(
                    timeout if timeout < 0.0 else max(0.0, timeout - (time.perf_counter() - start))
                )
        if events:
            waited = time.perf_counter() - start
            self._mean_wait += (waited - self._mean_wait) * _WAIT_SMOOTHING
        elif timeout > 0.0:
            self._mean_wait += (timeout - self._mean_wait) * _WAIT_SMOOTHING
        return events

    # -- state and life cycle ----------------------------------------------------------------

    @property
    def dropped(self) -> int:
        """Frames not delivered to stalled members, since joining."""
        return self._dropped_total

    @property
    def stalled(self) -> tuple[int, ...]:
        """pids of the members that do not read now."""
        return tuple(p.pid for p in self._send_list if p.stalled)

    def wait_for_receivers(self, timeout: float) -> bool:
        """Whether another member is (or joins within ``timeout`` s) on the channel."""
        with self._joined:
            return self._joined.wait_for(lambda: self._peers, timeout)

    def close(self) -> None:
        """Leave the channel: connections closed, the socket file removed. Idempotent."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            for peer in self._send_list:
                self._remove(peer)
        # Wake the acceptor with a connection of our own; it sees _closed and ends.
        with (
            socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET) as waker,
            contextlib.suppress(OSError),
        ):
            waker.settimeout(0.5)
            waker.connect(str(self.path))
        self._acceptor.join(1.0)
        with contextlib.suppress(OSError):
            os.eventfd_write(self._wake, 1)  # a reader waiting in epoll returns
        self._release()
        if not sys.is_finalizing():  # a bus collected at exit: open() is gone; the dir stays
            _clean_up(self.directory, self.description)

    def _release(self) -> None:
        with contextlib.suppress(FileNotFoundError):
            self.path.unlink()
        self._listener.close()
        self._epoll.close()
        os.close(self._wake)


class MasterLock:
    """The one CANopen master of a local channel: held while open, released at :meth:`close`
    or when its process ends (``flock``), so two bench runs never command the same drives.

    :raises ChannelError: another process holds it; the message names that process.
    """

    def __init__(self, channel: str, *, directory: str | os.PathLike[str] | None = None) -> None:
        self._folder = folder = private_dir(Path(directory)) if directory else channel_dir(channel)
        self._channel = channel
        with _channel_lock(folder, channel):
            self._file = open(folder / _MASTER_LOCK, "a+")  # noqa: SIM115 - until close()
            try:
                fcntl.flock(self._file, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                self._file.seek(0)
                holder = self._file.read().strip() or "another process"
                self._file.close()
                raise ChannelError(
                    f"channel {channel!r} already has a master ({holder}); "
                    f"give this run another channel"
                ) from None
        self._file.truncate(0)
        self._file.write(f"pid {os.getpid()}")
        self._file.flush()

    def close(self) -> None:
        """Release the channel, and remove its directory when nobody else uses it
        (idempotent)."""
        if self._file.closed:
            return
        self._file.truncate(0)
        self._file.close()
        _clean_up(self._folder, self._channel)

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
