"""TelemetryPublisher and the liveliness helpers over real Zenoh sessions on a Unix socket;
how batches are made, against a stand-in session that keeps every put."""

import threading
import time

import orjson
import pytest
import zenoh

from drivers.transport.zenoh_session import open_session
from rcm_hil.telemetry import keys
from rcm_hil.telemetry.encoding import encode_controller_state, encode_plant_truth
from rcm_hil.telemetry.liveliness import declare_alive, wait_alive, watch_alive
from rcm_hil.telemetry.messages import ControllerState, DriveStatus, Event, PlantTruth
from rcm_hil.telemetry.publisher import SENT_AT, TelemetryPublisher

ZERO = (0.0, 0.0, 0.0)
TRUTH = PlantTruth(ZERO, ZERO, ZERO, ZERO)
STATE = ControllerState(
    ZERO, ZERO, ZERO, ZERO, ZERO, ZERO, ZERO, ZERO, None, None, 0.001, None, 0.0, False
)
SETTLE = 5.0  # s: upper bound for a sample to cross a local socket (never reached when passing)


class _PutLog:
    """A declared publisher of the stand-in session: keeps what is put, in order."""

    def __init__(self, puts: list[tuple[str, bytes]], key: str, sent: list[int]) -> None:
        self.puts, self.key, self.sent = puts, key, sent

    def put(self, payload: bytes, *, attachment: bytes) -> None:
        self.puts.append((self.key, bytes(payload)))
        self.sent.append(SENT_AT.unpack(attachment)[0])

    def undeclare(self) -> None:
        pass


class StandInSession:
    """Just what TelemetryPublisher asks of a Zenoh session; ``puts`` is every put, in order,
    ``sent`` the wall-clock time each was stamped with (ns)."""

    def __init__(self) -> None:
        self.puts: list[tuple[str, bytes]] = []
        self.sent: list[int] = []

    def declare_publisher(self, key: str, **_options: object) -> _PutLog:
        return _PutLog(self.puts, key, self.sent)

    def on(self, key: str) -> list[bytes]:
        return [payload for put_key, payload in self.puts if put_key == key]


def samples(payload: bytes) -> list[dict]:
    """The JSON samples of one payload: a batch's lines, or the payload itself."""
    lines = payload[:-1].split(b"\n") if payload.endswith(b"\n") else [payload]
    return [orjson.loads(line) for line in lines]


def collect(session, key_expr):
    received: list[tuple[str, dict]] = []
    lock = threading.Lock()

    def on_sample(sample):
        with lock:
            received.extend(
                (str(sample.key_expr), message) for message in samples(sample.payload.to_bytes())
            )

    return received, session.declare_subscriber(key_expr, on_sample)


def wait_for(predicate, timeout=SETTLE):
    deadline = time.monotonic() + timeout
    while not (done := predicate()) and time.monotonic() < deadline:
        time.sleep(0.01)
    return done


def test_each_topic_numbers_its_messages_from_zero(router, client):
    received, subscriber = collect(client, keys.all_keys("r1"))
    publisher = TelemetryPublisher(router, "r1", nodes=(5, 6))
    assert publisher.wait_subscribed(SETTLE) == []  # the subscription reached the router
    seqs = [publisher.publish_plant_truth(i * 0.001, TRUTH) for i in range(5)]
    seqs += [publisher.publish_drive_status(0.0, DriveStatus(6, "switch on disabled", 0x40, None))]
    seqs += [publisher.publish_event(0.5, Event("info", "test", "hello")) for _ in range(2)]
    assert seqs == [0, 1, 2, 3, 4, 0, 0, 1]
    publisher.flush()
    assert wait_for(lambda: len(received) == 8)
    by_key: dict[str, list[int]] = {}
    for key, message in received:
        by_key.setdefault(key, []).append(message["seq"])
    assert by_key == {
        "rcm/r1/plant/truth": [0, 1, 2, 3, 4],
        "rcm/r1/drives/6/status": [0],
        "rcm/r1/events": [0, 1],
    }
    times = [message["t"] for key, message in received if key.endswith("plant/truth")]
    assert times == [0.0, 0.001, 0.002, 0.003, 0.004]
    publisher.close()
    subscriber.undeclare()


def test_per_cycle_samples_go_out_in_batches_spanning_the_interval():
    session = StandInSession()
    publisher = TelemetryPublisher(session, "r1", batch_interval=0.010)
    seqs = [publisher.publish_controller_state(k * 0.001, STATE) for k in range(25)]
    assert seqs == list(range(25))
    # 0 … 10 ms, then 11 … 21 ms; 22 … 24 ms do not span 10 ms yet and wait.
    batches = session.on(keys.CONTROLLER_STATE.key("r1"))
    assert [len(samples(batch)) for batch in batches] == [11, 11]
    publisher.flush()
    batches = session.on(keys.CONTROLLER_STATE.key("r1"))
    assert [len(samples(batch)) for batch in batches] == [11, 11, 3]
    # Each sample's bytes are the encoder's, each followed by a newline.
    assert b"".join(batches) == b"".join(
        encode_controller_state(k, k * 0.001, STATE) + b"\n" for k in range(25)
    )
    publisher.flush()  # nothing pending: nothing sent
    assert len(session.on(keys.CONTROLLER_STATE.key("r1"))) == 3


def test_every_payload_carries_the_wall_clock_it_was_sent_at():
    session = StandInSession()
    publisher = TelemetryPublisher(session, "r1", nodes=(5,), batch_interval=0.002)
    before = time.time_ns()
    for k in range(6):
        publisher.publish_controller_state(k * 0.001, STATE)
    publisher.publish_event(0.006, Event("info", "test", "sent"))
    publisher.publish_run_end(0.006, "controller")
    after = time.time_ns()
    assert len(session.sent) == len(session.puts) == 4  # 2 batches, the event, the end
    assert before <= session.sent[0] <= session.sent[1] <= session.sent[2] <= after


def test_an_interval_of_zero_sends_every_sample_at_once():
    session = StandInSession()
    publisher = TelemetryPublisher(session, "r1", batch_interval=0.0)
    for k in range(3):
        publisher.publish_plant_truth(k * 0.001, TRUTH)
    assert session.on(keys.PLANT_TRUTH.key("r1")) == [
        encode_plant_truth(k, k * 0.001, TRUTH) + b"\n" for k in range(3)
    ]


def test_rare_topics_go_out_at_once_while_a_batch_waits():
    session = StandInSession()
    publisher = TelemetryPublisher(session, "r1", nodes=(5,))
    publisher.publish_controller_state(0.0, STATE)
    publisher.publish_event(0.0, Event("warning", "test", "now"))
    publisher.publish_drive_status(0.0, DriveStatus(5, "fault", 0x08, None))
    assert [key for key, _ in session.puts] == [
        keys.EVENTS.key("r1"),
        keys.DRIVE_STATUS.key("r1", 5),
    ]
    assert orjson.loads(session.puts[0][1])["message"] == "now"  # one message, no newline


def test_run_end_sends_the_pending_batches_first_and_counts_samples():
    session = StandInSession()
    publisher = TelemetryPublisher(session, "r1", nodes=())
    for k in range(4):
        publisher.publish_controller_state(k * 0.001, STATE)
        publisher.publish_plant_truth(k * 0.001, TRUTH)
    publisher.publish_run_end(0.004, "controller")
    assert [key for key, _ in session.puts] == [
        keys.CONTROLLER_STATE.key("r1"),
        keys.PLANT_TRUTH.key("r1"),
        keys.RUN_END.key("r1", "controller"),
    ]
    end = orjson.loads(session.puts[-1][1])
    assert end["sent"] == {"/controller/state": 4, "/plant/truth": 4}


def test_close_sends_what_is_pending():
    session = StandInSession()
    publisher = TelemetryPublisher(session, "r1")
    publisher.publish_plant_truth(0.0, TRUTH)
    publisher.close()
    assert [len(samples(batch)) for batch in session.on(keys.PLANT_TRUTH.key("r1"))] == [1]


def test_a_negative_batch_interval_is_refused():
    with pytest.raises(ValueError, match="batch_interval"):
        TelemetryPublisher(StandInSession(), "r1", batch_interval=-0.001)


def test_event_numbers_stay_distinct_across_threads(router):
    publisher = TelemetryPublisher(router, "r1")
    numbers: list[int] = []

    def emit():
        numbers.extend(publisher.publish_event(0.0, Event("debug", "t", "m")) for _ in range(500))

    threads = [threading.Thread(target=emit) for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert sorted(numbers) == list(range(2000))
    publisher.close()


def test_status_of_an_undeclared_node_is_refused(router):
    publisher = TelemetryPublisher(router, "r1", nodes=(5,))
    with pytest.raises(KeyError, match="node 7"):
        publisher.publish_drive_status(0.0, DriveStatus(7, "fault", 0x08, None))
    publisher.close()


def test_wait_alive_returns_once_every_role_is_up(router, client):
    tokens = [declare_alive(client, "r1", "recorder"), declare_alive(router, "r1", "emulator")]
    wait_alive(router, "r1", ["recorder", "emulator"], timeout=SETTLE)
    for token in tokens:
        token.undeclare()


def test_wait_alive_names_the_missing_roles_on_timeout(router, client):
    token = declare_alive(client, "r1", "recorder")
    with pytest.raises(TimeoutError, match="r1: no liveliness token for controller, emulator"):
        wait_alive(router, "r1", ["recorder", "emulator", "controller"], timeout=0.3)
    token.undeclare()


def test_tokens_of_another_run_do_not_count(router, client):
    token = declare_alive(client, "r2", "recorder")
    with pytest.raises(TimeoutError):
        wait_alive(router, "r1", ["recorder"], timeout=0.3)
    token.undeclare()


def test_watch_alive_reports_a_lost_role_once_its_session_closes(router, endpoint):
    other = open_session(connect=[endpoint], mode="client")
    # Referenced until the end of the test: a collected token would undeclare itself.
    tokens = [declare_alive(other, "r1", role) for role in ("controller", "ignored")]
    wait_alive(router, "r1", ["controller", "ignored"], timeout=SETTLE)
    lost: list[str] = []
    watcher = watch_alive(router, "r1", ["controller"], lost.append)
    other.close()  # the tokens vanish with the session, as with a killed process
    assert wait_for(lambda: lost == ["controller"])
    assert all(isinstance(token, zenoh.LivelinessToken) for token in tokens)
    watcher.undeclare()
