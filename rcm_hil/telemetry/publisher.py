"""Publishing the bench's telemetry on Zenoh without ever holding up the control loop."""

import threading
from collections.abc import Callable, Iterable, Mapping

import zenoh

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

DEFAULT_NODES: tuple[int, ...] = (5, 6, 7)


class _Topic:
    """One declared Zenoh publisher and the sequence counter of its topic."""

    __slots__ = ("_lock", "_publisher", "sent", "topic")

    def __init__(self, session: zenoh.Session, key: str, topic: str,
                 congestion: zenoh.CongestionControl) -> None:
        self._publisher = session.declare_publisher(
            key, encoding=zenoh.Encoding.APPLICATION_JSON, congestion_control=congestion)
        self.topic = topic  # its MCAP channel name
        self.sent = 0  # messages published so far = the next seq
        # Events come from several threads: each must get a distinct, consecutive number.
        self._lock = threading.Lock()

    def put(self, encode: Callable[[int, float, object], bytes], t: float,
            value: object) -> int:
        with self._lock:
            seq = self.sent
            self.sent = seq + 1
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
        self._controller_state = _Topic(session, keys.controller_state(run_id),
                                        "/controller/state", drop)
        self._plant_truth = _Topic(session, keys.plant_truth(run_id), "/plant/truth", drop)
        self._events = _Topic(session, keys.events(run_id), "/events", drop)
        self._run_metadata = _Topic(session, keys.run_metadata(run_id), "/run/metadata", block)
        self._drives = {node: _Topic(session, keys.drive_status(run_id, node),
                                     f"/drives/{node}/status", drop)
                        for node in nodes}
        self._session = session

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

    def publish_run_end(self, t: float, role: str) -> None:
        """The last message of process ``role``: per topic, how many messages it published, so
        the recorder counts what was lost at the tail too and knows when it has everything."""
        topics = [self._controller_state, self._plant_truth, self._events, *self._drives.values()]
        sent = {topic.topic: topic.sent for topic in topics if topic.sent}
        end = _Topic(self._session, keys.run_end(self.run_id, role), f"/run/end/{role}",
                     zenoh.CongestionControl.BLOCK)
        end.put(encode_run_end, t, (role, sent))
        end.undeclare()

    def close(self) -> None:
        """Undeclare every publisher (the session stays open: it belongs to the caller)."""
        topics = [self._controller_state, self._plant_truth, self._events, self._run_metadata,
                  *self._drives.values()]
        for topic in topics:
            topic.undeclare()
