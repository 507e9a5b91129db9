"""Heartbeats (CiA 301 §7.2.8.3.2): the master's producer thread and its consumer per drive.

The producer runs in its own thread on purpose: a control loop that stalls must still show a live
master, so that the drives detect the stall by their SYNC/RPDO timeout (EMCY 0x8250) and a dead
master process by their heartbeat consumer (EMCY 0x8130) — two different faults (docs/faults.md).
"""

import threading
import time
from enum import Enum

from drivers.codec.frame import Frame
from drivers.codec.nmt import HEARTBEAT_TOLERANCE, NmtState, encode_heartbeat
from drivers.master.events import BootTimeout, BootUp, HeartbeatEvent, HeartbeatLost, HeartbeatSeen
from drivers.transport.can_port import CanPort


class HeartbeatProducer:
    """Sends the master's heartbeat (`node`, state operational) every `period` s from a thread.

    The schedule is absolute (start + k·period), so a late wake-up does not drift the rate.
    """

    def __init__(self, port: CanPort, node: int = 1, period: float = 0.1) -> None:
        if period <= 0:
            raise ValueError(f"heartbeat period {period} s must be positive")
        self.port = port
        self.node = node
        self.period = period
        self.sent = 0
        self._frame = encode_heartbeat(node, NmtState.OPERATIONAL)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    @property
    def frame(self) -> Frame:
        """The heartbeat frame (for a caller that sends it on its own schedule)."""
        return self._frame

    @property
    def running(self) -> bool:
        return self._thread is not None

    def start(self) -> None:
        """Start beating (idempotent)."""
        if self.running:
            return
        self._stop.clear()
        self._thread = threading.Thread(
            target=self._run, name=f"heartbeat-{self.node}", daemon=True
        )
        self._thread.start()

    def stop(self) -> None:
        """Stop beating and join the thread (idempotent)."""
        if self._thread is None:
            return
        self._stop.set()
        self._thread.join()
        self._thread = None

    def _run(self) -> None:
        next_beat = time.monotonic()
        while True:
            self.port.send(self._frame)
            self.sent += 1
            next_beat += self.period
            if self._stop.wait(max(0.0, next_beat - time.monotonic())):
                return


class Liveness(Enum):
    """What the master knows of one drive's life (consumer side)."""

    IDLE = "not watched"
    AWAITING_BOOT = "awaiting boot-up"
    BOOTED = "booted, no heartbeat yet"
    ALIVE = "alive"
    LOST = "heartbeat lost"
    BOOT_TIMEOUT = "never booted"


class HeartbeatConsumer:
    """Watches one drive: a boot timeout after `expect_boot`, and a loss timeout that arms only
    with the first heartbeat (as CiA 301 consumers do, since a drive's producer heartbeat is only
    configured after its boot-up). Sans-IO: the caller passes the monotonic time `now` (s)."""

    def __init__(self, node: int, boot_timeout: float, loss_timeout: float) -> None:
        self.node = node
        self.boot_timeout = boot_timeout
        self.loss_timeout = loss_timeout
        self.liveness = Liveness.IDLE
        self.state: NmtState | None = None
        self._deadline = float("inf")  # of the boot-up or of the next heartbeat
        self._last_seen = 0.0

    def expect_boot(self, now: float) -> None:
        """A boot-up is due within the boot timeout from `now` (after NMT reset)."""
        self.liveness = Liveness.AWAITING_BOOT
        self.state = None
        self._deadline = now + self.boot_timeout

    def on_heartbeat(self, state: NmtState, now: float) -> HeartbeatEvent | None:
        """Account a heartbeat or boot-up; the event it is worth reporting, if any."""
        previous, self.state = self.state, state
        self._last_seen = now
        if state is NmtState.BOOTUP:
            self.liveness = Liveness.BOOTED
            self._deadline = float("inf")
            return BootUp(self.node, now)
        # A heartbeat after a loss re-arms watching; the latched loss stays the caller's to clear.
        if self.liveness is not Liveness.LOST:
            self.liveness = Liveness.ALIVE
        self._deadline = now + self.loss_timeout + HEARTBEAT_TOLERANCE
        return HeartbeatSeen(self.node, state, now) if state is not previous else None

    def check(self, now: float) -> HeartbeatEvent | None:
        """The timeout that expired by `now`, reported once."""
        if now <= self._deadline:
            return None
        self._deadline = float("inf")
        if self.liveness is Liveness.AWAITING_BOOT:
            self.liveness = Liveness.BOOT_TIMEOUT
            return BootTimeout(self.node, self.boot_timeout, now)
        if self.liveness is Liveness.ALIVE:
            self.liveness = Liveness.LOST
            return HeartbeatLost(self.node, now - self._last_seen, now)
        return None

    @property
    def booted(self) -> bool:
        """Whether a boot-up or heartbeat came since `expect_boot`."""
        return self.liveness in (Liveness.BOOTED, Liveness.ALIVE)
