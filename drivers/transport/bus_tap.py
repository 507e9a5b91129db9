"""Every frame of a python-can bus, as the virtual bus's burst payloads.

The recorder logs the virtual bus by subscribing to its Zenoh key; a real bus (SocketCAN, PCAN
…) has no such key, so a tap reads it like any other listener on the wire and hands each frame
on in the same encoding, and the recording path stays one.
"""

import threading
from collections.abc import Callable

import can

from drivers.transport import burst_codec

TAP_SENDER = 0  # frames of a real bus carry no sender id


class BusTap:
    """Reads `can.Bus(interface=..., channel=..., **kwargs)` on a thread of its own and calls
    `on_payload` with a one-frame burst (sender `TAP_SENDER`, consecutive sequence numbers,
    the frame's receive timestamp) for every frame, error frames included."""

    def __init__(
        self, interface: str, channel: str, on_payload: Callable[[bytes], None], **kwargs: object
    ) -> None:
        self.bus = can.Bus(interface=interface, channel=channel, **kwargs)
        self.skipped = 0  # CAN FD frames: the burst encoding carries classical CAN only
        self._on_payload = on_payload
        self._seq = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f"bus-tap-{channel}", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            msg = self.bus.recv(0.1)
            if msg is None:
                continue
            if msg.is_fd:
                self.skipped += 1
                continue
            self._on_payload(burst_codec.encode_burst(TAP_SENDER, self._seq, msg.timestamp, [msg]))
            self._seq += 1

    def close(self) -> None:
        """Stop reading and shut the bus down (idempotent)."""
        self._stop.set()
        self._thread.join()
        self.bus.shutdown()
