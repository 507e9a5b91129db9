"""Every frame of a python-can bus, as the virtual bus's burst payloads.

The recorder joins each bus it records as one more member: the virtual bus (``rcm_virtual``)
and a real one (SocketCAN, PCAN …) alike. A bus that offers ``recv_payload(timeout)`` — the
virtual bus, whose carrier moves bursts — hands over each burst as it was sent, with its
sender's id and sequence numbers, and the tap passes it on unchanged: one call per burst, no
``can.Message`` built. Any other bus is read like any listener on the wire, and each frame is
passed on as a one-frame burst in the same encoding, so the recording path stays one.
"""

import threading
from collections.abc import Callable
from typing import Self

import can

from drivers.transport import burst_codec

TAP_SENDER = 0  # frames read one by one carry no sender id: the tap numbers them itself
# s between two reads of what the bus has received. Woken on a timer, not per payload: a 1 kHz
# cycle's 2–3 bursts cost one wake-up every 5 ms instead of three a millisecond (measured: a
# third of the tap's CPU), and the bus queues them meanwhile (a local member's connections hold
# thousands of payloads, a SocketCAN receive queue hundreds of frames).
POLL_INTERVAL = 0.005
_MAX_PER_READ = 1000  # payloads put in order at a time (a 1 kHz bench sends ~15 per read)


class BusTap:
    """Reads ``bus`` (already open, then owned by the tap) on a thread of its own, every
    :data:`POLL_INTERVAL`, and calls ``on_payload`` with every burst payload
    (:mod:`drivers.transport.burst_codec`), in the order received.

    Through ``bus.recv_payload`` when the bus has it: the payloads as received, unfiltered,
    what one read finds in the order they were sent (:func:`burst_codec.sender_time_of`): each
    sender's connection is in order, but an answer can be read before the frame it answers,
    which came on another.
    Otherwise through ``bus.recv``: a one-frame burst per frame (sender :data:`TAP_SENDER`,
    consecutive sequence numbers from 0, the frame's receive timestamp as sender time), error
    frames included; CAN FD frames, which bursts cannot carry, are counted in ``skipped``.
    ``on_payload`` runs on the tap's thread (and in :meth:`close`) and should only enqueue.
    """

    def __init__(self, bus: can.BusABC, on_payload: Callable[[bytes], None]) -> None:
        self.bus = bus
        self.skipped = 0
        self._on_payload = on_payload
        self._seq = 0
        self._stop = threading.Event()
        self._pump = self._pump_payload if hasattr(bus, "recv_payload") else self._pump_frame
        self._thread = threading.Thread(
            target=self._run, name=f"bus-tap-{bus.channel_info}", daemon=True
        )
        self._thread.start()

    @classmethod
    def open(
        cls, interface: str, channel: str, on_payload: Callable[[bytes], None], **kwargs: object
    ) -> "BusTap":
        """Join ``can.Bus(interface=interface, channel=channel, **kwargs)`` and tap it: once
        this returns, every frame sent on the bus reaches ``on_payload``."""
        return cls(can.Bus(interface=interface, channel=channel, **kwargs), on_payload)

    def _run(self) -> None:
        pump, stop = self._pump, self._stop
        while not stop.wait(POLL_INTERVAL):
            while pump() and not stop.is_set():
                pass

    def _pump_payload(self) -> bool:
        """Hand on what the bus holds, oldest first; False when it holds none."""
        recv, payloads = self.bus.recv_payload, []
        while len(payloads) < _MAX_PER_READ and (payload := recv(0.0)) is not None:
            payloads.append(payload)
        payloads.sort(key=burst_codec.sender_time_of)  # stable: a sender's order stays
        for payload in payloads:
            self._on_payload(payload)
        return bool(payloads)

    def _pump_frame(self) -> bool:
        """Hand on the next frame the bus holds as a burst; False when it holds none."""
        msg = self.bus.recv(0.0)
        if msg is None:
            return False
        if msg.is_fd:
            self.skipped += 1
        else:
            self._on_payload(burst_codec.encode_burst(TAP_SENDER, self._seq, msg.timestamp, [msg]))
            self._seq += 1
        return True

    def close(self) -> None:
        """Stop reading, hand on what the bus had already received, and shut the bus down
        (idempotent). Whatever was sent before this call reaches ``on_payload``: a process's
        last frames are not lost to the moment its end is noticed on another path."""
        if self._stop.is_set():
            return
        self._stop.set()
        self._thread.join()
        while self._pump():
            pass
        self.bus.shutdown()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
