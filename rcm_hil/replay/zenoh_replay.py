"""A recording's messages back on Zenoh, as the run's processes published them: the run's
metadata first, then the schedule (:mod:`rcm_hil.replay.schedule`) on its recorded timeline,
then each process's end-of-run record, the controller's last.

The replay stands in for the run's supervisor: it declares the ``supervisor`` liveliness token
(a recorder started with ``rcm-hil record`` stops when it goes), sends nothing before each of
its topics has a subscriber (a recorder's or a live tool's subscription arrived, so the first
message is not lost to start-up), and once the controller's end-of-run record is out it waits
for a recorder it saw to leave, so that the recorder has everything before the replay's
session closes. A python-can program on the bench's virtual bus with the Zenoh carrier
(``key_prefix="rcm/<run-id>"`` and the replay's endpoint) sees the replayed frames live.
Every put blocks on a full link rather than drop (congestion control BLOCK): a replay has no
control loop to protect, and a copy that lost messages would not be complete.
"""

import threading
import time
from collections.abc import Callable

import zenoh

from drivers.transport.burst_codec import encode_records
from rcm_hil.replay.errors import ReplayError
from rcm_hil.replay.pacing import Pacer
from rcm_hil.replay.schedule import Burst, Schedule, end_counts, sent_counts
from rcm_hil.replay.source import Recording
from rcm_hil.telemetry import keys
from rcm_hil.telemetry.encoding import encode_run_end, encode_run_metadata
from rcm_hil.telemetry.liveliness import (
    CONTROLLER_ROLE,
    RECORDER_ROLE,
    SUPERVISOR_ROLE,
    declare_alive,
)
from rcm_hil.telemetry.publisher import SENT_AT, wait_matched

#: s a recorder has to write its file and leave after the controller's end-of-run record.
RECORDER_FINISH_S = 10.0


def _publisher(session: zenoh.Session, key: str) -> zenoh.Publisher:
    """A replay's publisher: BLOCK (never drop) and express. Batched (not express), BLOCK puts
    in a row lost a payload in about one replay of ten at ``--rate 0`` here (zenoh 1.10, a
    router and a client on a Unix socket; tests/integration/test_replay.py saw it), and the
    last batch when the session closed soon after; express, none in 70."""
    return session.declare_publisher(
        key,
        encoding=zenoh.Encoding.APPLICATION_JSON,
        congestion_control=zenoh.CongestionControl.BLOCK,
        express=True,
    )


class _Recorders:
    """Whether a recorder of the run is there, from its liveliness token."""

    def __init__(self, session: zenoh.Session, run_id: str) -> None:
        self._seen = False
        self._gone = threading.Event()
        self._subscriber = session.liveliness().declare_subscriber(
            keys.ALIVE.key(run_id, RECORDER_ROLE), self._on_sample, history=True
        )

    def _on_sample(self, sample: zenoh.Sample) -> None:
        if sample.kind == zenoh.SampleKind.PUT:
            self._seen = True
            self._gone.clear()
        else:
            self._gone.set()

    def wait_gone(self, timeout: float) -> bool:
        """Until a recorder that was seen has left (True at once if none was seen)."""
        return not self._seen or self._gone.wait(timeout)

    def close(self) -> None:
        self._subscriber.undeclare()


class ZenohReplay:
    """Replays ``schedule`` of ``recording`` on ``session`` as run ``run_id``."""

    def __init__(
        self, session: zenoh.Session, run_id: str, recording: Recording, schedule: Schedule
    ) -> None:
        self.run_id = run_id
        self._session = session
        self._recording = recording
        self._schedule = schedule
        self._publishers: dict[str, zenoh.Publisher] = {}
        targets = []  # each send's publisher, built here, off the timed path of `play`
        for send in schedule.sends:
            key = (
                keys.CAN.key(run_id, send.channel)
                if isinstance(send, Burst)
                else keys.key_of_channel(run_id, send.topic)
            )
            if key not in self._publishers:
                self._publishers[key] = _publisher(session, key)
            targets.append(self._publishers[key])
        self._targets = tuple(targets)
        self._metadata = _publisher(session, keys.RUN_METADATA.key(run_id))
        self._recorders = _Recorders(session, run_id)
        self._token = declare_alive(session, run_id, SUPERVISOR_ROLE)
        self.made = 0  # sends of the schedule made in the latest pass (all in an earlier one)
        self._controller_ended = False

    def wait_subscribed(self, timeout: float) -> None:
        """Until the publisher of every topic to replay has a subscriber Zenoh routes to (the
        metadata goes to whoever wants it: a recorder's subscription covers it with the rest,
        a live tool of one topic, a virtual bus on its ``can/<channel>`` key, has none).

        :raises ReplayError: some still have none after ``timeout`` s.
        """
        publishers = list(self._publishers.values()) or [self._metadata]
        missing = wait_matched({str(p.key_expr): p for p in publishers}, timeout)
        if missing:
            raise ReplayError(
                f"nobody subscribed to {', '.join(missing)} within {timeout:g} s "
                f"(start `rcm-hil record --run-id {self.run_id}` or a live tool "
                f"on the endpoint first)"
            )

    def publish_metadata(self) -> None:
        """The run's metadata as its supervisor published it (its UTC start among it)."""
        self._metadata.put(
            encode_run_metadata(0, 0.0, self._recording.metadata),
            attachment=SENT_AT.pack(time.time_ns()),
        )

    def play(
        self,
        pacer: Pacer,
        stopped: Callable[[], bool],
        on_send: Callable[[int, int, int], None] | None = None,
    ) -> int:
        """Send the schedule, each send at its due time on ``pacer``: the sends of its first
        instant at once, the timeline restarted once they are out (:mod:`pacing`).
        ``on_send(due, late, at)`` after each: ns into the timeline, ns it went after its
        time, and the pacer's clock when it went (ns, before the put: a put that blocked on a
        slow subscriber shows as the time from ``at`` to the call). Stops early when
        ``stopped()``. The number of sends made."""
        targets, made = self._targets, 0
        sends = self._schedule.sends
        first = sends[0].due if sends else 0
        for send, target in zip(sends, targets, strict=True):
            if made and send.due > first and sends[made - 1].due == first:
                pacer = pacer.restart(first)
            at = pacer.wait(send.due)
            if stopped():
                break
            if isinstance(send, Burst):
                target.put(
                    encode_records(
                        send.sender, send.first_seq, time.time(), send.frames, send.marker
                    ),
                    attachment=SENT_AT.pack(time.time_ns()),
                )
            else:
                target.put(send.payload, attachment=SENT_AT.pack(time.time_ns()))
            made += 1
            if on_send is not None:
                on_send(send.due, at - pacer.at(send.due), at)
        self.made = max(self.made, made)
        return made

    def publish_ends(self, t: float) -> list[str]:
        """Each recorded process's end-of-run record, at bench time ``t`` (s), with its counts
        of what this replay sent (all of the schedule once a pass has ended, else what the
        stopped pass made); the controller's last (a recorder stops at it). The roles whose
        record went out."""
        recording = self._recording
        counts = end_counts(recording.ends, sent_counts(self._schedule.sends[: self.made]))
        # a process none of whose topics was replayed has nothing to say (the controller's
        # record, which ends a recorder's file, always goes)
        roles = sorted(
            (role for role, sent in counts.items() if sent or role == CONTROLLER_ROLE),
            key=lambda role: role == CONTROLLER_ROLE,
        )
        for role in roles:
            faults = recording.faults.get(role)
            end = _publisher(self._session, keys.RUN_END.key(self.run_id, role))
            end.put(
                encode_run_end(0, t, (role, counts[role], faults)),
                attachment=SENT_AT.pack(time.time_ns()),
            )
            end.undeclare()
        self._controller_ended = CONTROLLER_ROLE in roles
        return roles

    def close(self, wait_recorder: float = RECORDER_FINISH_S) -> bool:
        """Wait up to ``wait_recorder`` s for a recorder that was seen to leave, then go (the
        supervisor's token last; first when no controller's end-of-run record went out, as a
        recorder waits for it or for the supervisor to go). Whether no recorder was left."""
        if not self._controller_ended:
            self._token.undeclare()
        finished = self._recorders.wait_gone(wait_recorder)
        self._recorders.close()
        for publisher in (*self._publishers.values(), self._metadata):
            publisher.undeclare()
        if self._controller_ended:
            self._token.undeclare()
        return finished
