"""Publishing the bench's telemetry on Zenoh without ever holding up the control loop."""

import itertools
from collections.abc import Callable, Iterable, Mapping

import zenoh

from rcm_hil.telemetry import keys
from rcm_hil.telemetry.encoding import (
    encode_controller_state,
    encode_drive_status,
    encode_event,
    encode_plant_truth,
    encode_run_metadata,
)
from rcm_hil.telemetry.messages import ControllerState, DriveStatus, Event, PlantTruth

DEFAULT_NODES: tuple[int, ...] = (5, 6, 7)


class _Topic:
    """One declared Zenoh publisher and the sequence counter of its topic."""

    __slots__ = ("_counter", "_publisher")

    def __init__(self, session: zenoh.Session, key: str,
                 congestion: zenoh.CongestionControl) -> None:
        self._publisher = session.declare_publisher(
            key, encoding=zenoh.Encoding.APPLICATION_JSON, congestion_control=congestion)
        # itertools.count hands out numbers atomically under the GIL, so events published
        # from several threads still get distinct, consecutive numbers.
        self._counter = itertools.count()

    def put(self, encode: Callable[[int, float, object], bytes], t: float,
            value: object) -> int:
        seq = next(self._counter)
        self._publisher.put(encode(seq, t, value))
        return seq

    def undeclare(self) -> None:
        self._publisher.undeclare()


class TelemetryPublisher:
    """One declared publisher per telemetry topic of run ``run_id``; ``seq`` counts from 0.

    The control loop's topics use congestion control DROP: when the link to a subscriber is
    full, Zenoh drops the message instead of waiting, and the recorder sees the gap in ``seq``.
    ``/run/metadata`` is published once by the supervisor before the loop starts and must not be
    lost, so it alone uses BLOCK.

    Every ``publish_*`` method takes the bench time ``t`` (s) and returns the message's ``seq``.
    Not thread-safe per topic except ``publish_event`` (callers on several threads are expected
    there); the other topics each have one producer.
    """

    def __init__(self, session: zenoh.Session, run_id: str,
                 nodes: Iterable[int] = DEFAULT_NODES) -> None:
        """:param nodes: CANopen node ids whose ``/drives/<node>/status`` topic is declared."""
        drop, block = zenoh.CongestionControl.DROP, zenoh.CongestionControl.BLOCK
        self.run_id = run_id
        self._controller_state = _Topic(session, keys.controller_state(run_id), drop)
        self._plant_truth = _Topic(session, keys.plant_truth(run_id), drop)
        self._events = _Topic(session, keys.events(run_id), drop)
        self._run_metadata = _Topic(session, keys.run_metadata(run_id), block)
        self._drives = {node: _Topic(session, keys.drive_status(run_id, node), drop)
                        for node in nodes}

    def publish_controller_state(self, t: float, state: ControllerState) -> int:
        return self._controller_state.put(encode_controller_state, t, state)

    def publish_plant_truth(self, t: float, truth: PlantTruth) -> int:
        return self._plant_truth.put(encode_plant_truth, t, truth)

    def publish_drive_status(self, t: float, status: DriveStatus) -> int:
        """:raises KeyError: for a node that was not declared at construction."""
        topic = self._drives.get(status.node)
        if topic is None:
            raise KeyError(f"node {status.node}: no status topic declared "
                           f"(declared: {sorted(self._drives)})")
        return topic.put(encode_drive_status, t, status)

    def publish_event(self, t: float, event: Event) -> int:
        return self._events.put(encode_event, t, event)

    def publish_run_metadata(self, t: float, metadata: Mapping[str, object]) -> int:
        """Publish the run's metadata (resolved configuration, versions, host, PIDs …)."""
        return self._run_metadata.put(encode_run_metadata, t, metadata)

    def close(self) -> None:
        """Undeclare every publisher (the session stays open: it belongs to the caller)."""
        topics = [self._controller_state, self._plant_truth, self._events, self._run_metadata,
                  *self._drives.values()]
        for topic in topics:
            topic.undeclare()
