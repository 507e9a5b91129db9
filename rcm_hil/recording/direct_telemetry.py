"""The bench's telemetry publisher writing straight into a :class:`Recorder`, no Zenoh: the
MCAP of an in-process run (``rcm-hil campaign --in-process``).

:func:`direct_telemetry` is :class:`~rcm_hil.telemetry.publisher.TelemetryPublisher` itself
(its topics, encoders and counts) over outlets that hand each payload to
:meth:`Recorder.ingest` under the key it would have on Zenoh, with its send time, so that the
file has the channels, schemas, bytes, ``log_time`` and loss report of a bench run's and the
analysis reads both alike. One message per sample (a batch interval of 0: nothing travels).
:class:`DirectCanFrames` does the same for the CAN frames of an in-process run, as the
recorder's bus tap hands it a bus's bursts.
"""

import os
import time
from collections.abc import Iterable, Sequence

import zenoh

from drivers.codec.frame import Frame
from drivers.transport.burst_codec import encode_data_frames
from rcm_hil.recording.recorder import Recorder
from rcm_hil.recording.topics import can_stream
from rcm_hil.telemetry import keys
from rcm_hil.telemetry.publisher import DEFAULT_NODES, SENT_AT, TelemetryPublisher


class _Ingest:
    """One key's outlet into the recorder: what Zenoh would deliver to its subscriber."""

    __slots__ = ("_key", "_recorder")

    def __init__(self, recorder: Recorder, key: str) -> None:
        self._recorder, self._key = recorder, key

    def put(self, payload: bytes, *, attachment: bytes) -> None:
        self._recorder.ingest(self._key, payload, SENT_AT.unpack(attachment)[0])

    def undeclare(self) -> None:
        """Nothing was declared."""


class _RecorderOutlets:
    """:class:`~rcm_hil.telemetry.publisher.Outlets` into ``recorder``: every key's payloads
    arrive, none is dropped (the recorder's inbox counts its own overflow)."""

    def __init__(self, recorder: Recorder) -> None:
        self._recorder = recorder

    def declare_publisher(
        self,
        key_expr: str,
        *,
        encoding: zenoh.Encoding,
        congestion_control: zenoh.CongestionControl,
    ) -> _Ingest:
        return _Ingest(self._recorder, key_expr)


def direct_telemetry(
    recorder: Recorder, run_id: str, nodes: Iterable[int] = DEFAULT_NODES
) -> TelemetryPublisher:
    """The telemetry publisher of run ``run_id`` writing into ``recorder`` (which the caller
    closes after :meth:`~TelemetryPublisher.publish_run_end`)."""
    return TelemetryPublisher(_RecorderOutlets(recorder), run_id, nodes, batch_interval=0.0)


class DirectCanFrames:
    """Both sides' bursts of an in-process run into ``recorder`` on CAN channel ``channel``
    of run ``run_id``, each as the virtual bus would carry it (a burst with its sender's id,
    sequence numbers and cycle marker: :mod:`drivers.transport.burst_codec`), so that
    ``/can/frames`` and its loss count are a bench run's. Called as an
    :data:`rcm_hil.hardware.in_process.Tap` with (side, frames, marker)."""

    def __init__(self, recorder: Recorder, run_id: str, channel: str) -> None:
        self._recorder = recorder
        self._key = keys.CAN.key(run_id, channel)
        self.channel = channel
        # side → [sender id (random, as each bus member's), frames sent so far]
        self._senders = {
            side: [int.from_bytes(os.urandom(8), "little"), 0] for side in ("controller", "drives")
        }

    def __call__(self, side: str, frames: Sequence[Frame], marker: int) -> None:
        if not frames and not marker:
            return
        sender = self._senders[side]
        self._recorder.ingest(
            self._key, encode_data_frames(sender[0], sender[1], time.time(), frames, marker)
        )
        sender[1] += len(frames)

    def sent(self, side: str) -> dict[str, int]:
        """The end-of-run count of ``side``'s frames, by stream (as ``frames_sent``)."""
        sender, count = self._senders[side]
        return {can_stream(self.channel, sender): count}
