"""The telemetry publisher's interface written straight into a :class:`Recorder`, no Zenoh: the
MCAP of an in-process run (``rcm-hil campaign --in-process``).

Each sample is encoded by :mod:`rcm_hil.telemetry.encoding`, as the publisher encodes it, and
handed to :meth:`Recorder.ingest` under the key it would have on Zenoh, so that the file has the
channels, schemas, bytes, ``log_time`` and loss report of a bench run's and the analysis reads
both alike. One message per sample (no batches: nothing travels). :class:`DirectCanFrames`
does the same for the CAN frames of an in-process run, as the recorder's bus tap hands it a
bus's bursts.
"""

import itertools
import os
import time
from collections.abc import Iterable, Mapping, Sequence

from drivers.codec.frame import Frame
from drivers.transport.burst_codec import encode_data_frames
from rcm_hil.recording.recorder import Recorder
from rcm_hil.recording.topics import can_stream
from rcm_hil.telemetry import keys
from rcm_hil.telemetry.encoding import (
    encode_controller_state,
    encode_drive_status,
    encode_event,
    encode_plant_truth,
    encode_run_end,
    encode_run_metadata,
)
from rcm_hil.telemetry.messages import ControllerState, DriveStatus, Event, PlantTruth
from rcm_hil.telemetry.publisher import DEFAULT_NODES, Encode


class _Stream:
    """One topic: its key, its MCAP channel name and its seq counter (thread-safe: `next` of
    an itertools.count is atomic)."""

    __slots__ = ("_seq", "key", "sent", "topic")

    def __init__(self, key: str, topic: str) -> None:
        self.key, self.topic = key, topic
        self._seq = itertools.count()
        self.sent = 0

    def put(self, recorder: Recorder, encode: Encode, t: float, value: object) -> int:
        seq = next(self._seq)
        self.sent = seq + 1
        recorder.ingest(self.key, encode(seq, t, value))
        return seq


class DirectTelemetry:
    """:class:`~rcm_hil.telemetry.publisher.TelemetryPublisher`'s methods for run ``run_id``,
    writing into ``recorder`` (which the caller closes after :meth:`publish_run_end`)."""

    def __init__(
        self, recorder: Recorder, run_id: str, nodes: Iterable[int] = DEFAULT_NODES
    ) -> None:
        self.run_id = run_id
        self._recorder = recorder
        self._controller_state = _Stream(keys.controller_state(run_id), "/controller/state")
        self._plant_truth = _Stream(keys.plant_truth(run_id), "/plant/truth")
        self._events = _Stream(keys.events(run_id), "/events")
        self._run_metadata = _Stream(keys.run_metadata(run_id), "/run/metadata")
        self._drives = {
            node: _Stream(keys.drive_status(run_id, node), f"/drives/{node}/status")
            for node in nodes
        }
        self._streams = (
            self._controller_state,
            self._plant_truth,
            self._events,
            *self._drives.values(),
        )

    def publish_controller_state(self, t: float, state: ControllerState) -> int:
        return self._controller_state.put(self._recorder, encode_controller_state, t, state)

    def publish_plant_truth(self, t: float, truth: PlantTruth) -> int:
        return self._plant_truth.put(self._recorder, encode_plant_truth, t, truth)

    def publish_drive_status(self, t: float, status: DriveStatus) -> int:
        """:raises KeyError: for a node that was not declared at construction."""
        return self._drives[status.node].put(self._recorder, encode_drive_status, t, status)

    def publish_event(self, t: float, event: Event) -> int:
        return self._events.put(self._recorder, encode_event, t, event)

    def publish_run_metadata(self, t: float, metadata: Mapping[str, object]) -> int:
        return self._run_metadata.put(self._recorder, encode_run_metadata, t, metadata)

    def flush(self) -> None:
        """Nothing waits here: every sample went to the recorder as it came."""

    def publish_run_end(
        self,
        t: float,
        role: str,
        faults: Mapping[str, int] | None = None,
        frames: Mapping[str, int] | None = None,
    ) -> None:
        """Process ``role``'s end-of-run count per topic, as the publisher's."""
        sent = {s.topic: s.sent for s in self._streams if s.sent} | dict(frames or {})
        _Stream(keys.run_end(self.run_id, role), f"/run/end/{role}").put(
            self._recorder, encode_run_end, t, (role, sent, faults)
        )


class DirectCanFrames:
    """Both sides' bursts of an in-process run into ``recorder`` on CAN channel ``channel``
    of run ``run_id``, each as the virtual bus would carry it (a burst with its sender's id,
    sequence numbers and cycle marker: :mod:`drivers.transport.burst_codec`), so that
    ``/can/frames`` and its loss count are a bench run's. Called as an
    :data:`rcm_hil.hardware.in_process.Tap` with (side, frames, marker)."""

    def __init__(self, recorder: Recorder, run_id: str, channel: str) -> None:
        self._recorder = recorder
        self._key = keys.can_channel(run_id, channel)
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
