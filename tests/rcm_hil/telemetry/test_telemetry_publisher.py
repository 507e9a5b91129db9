"""TelemetryPublisher and the liveliness helpers over real Zenoh sessions on a Unix socket."""

import threading
import time

import orjson
import pytest
import zenoh

from drivers.transport.zenoh_session import open_session
from rcm_hil.telemetry import keys
from rcm_hil.telemetry.liveliness import declare_alive, wait_alive, watch_alive
from rcm_hil.telemetry.messages import DriveStatus, Event, PlantTruth
from rcm_hil.telemetry.publisher import TelemetryPublisher

ZERO = (0.0, 0.0, 0.0)
SETTLE = 5.0  # s: upper bound for a sample to cross a local socket (never reached when passing)


def collect(session, key_expr):
    received: list[tuple[str, dict]] = []
    lock = threading.Lock()

    def on_sample(sample):
        with lock:
            received.append((str(sample.key_expr), orjson.loads(sample.payload.to_bytes())))

    return received, session.declare_subscriber(key_expr, on_sample)


def wait_for(predicate, timeout=SETTLE):
    deadline = time.monotonic() + timeout
    while not (done := predicate()) and time.monotonic() < deadline:
        time.sleep(0.01)
    return done


def test_each_topic_numbers_its_messages_from_zero(router, client):
    received, subscriber = collect(client, keys.all_keys("r1"))
    publisher = TelemetryPublisher(router, "r1", nodes=(5, 6))
    time.sleep(0.2)  # subscription propagation to the router
    truth = PlantTruth(ZERO, ZERO, ZERO, ZERO)
    seqs = [publisher.publish_plant_truth(i * 0.001, truth) for i in range(5)]
    seqs += [publisher.publish_drive_status(0.0, DriveStatus(6, "switch on disabled", 0x40,
                                                             None))]
    seqs += [publisher.publish_event(0.5, Event("info", "test", "hello")) for _ in range(2)]
    assert seqs == [0, 1, 2, 3, 4, 0, 0, 1]
    assert wait_for(lambda: len(received) == 8)
    by_key: dict[str, list[int]] = {}
    for key, message in received:
        by_key.setdefault(key, []).append(message["seq"])
    assert by_key == {"rcm/r1/plant/truth": [0, 1, 2, 3, 4], "rcm/r1/drives/6/status": [0],
                      "rcm/r1/events": [0, 1]}
    times = [message["t"] for key, message in received if key.endswith("plant/truth")]
    assert times == [0.0, 0.001, 0.002, 0.003, 0.004]
    publisher.close()
    subscriber.undeclare()


def test_event_numbers_stay_distinct_across_threads(router):
    publisher = TelemetryPublisher(router, "r1")
    numbers: list[int] = []

    def emit():
        numbers.extend(publisher.publish_event(0.0, Event("debug", "t", "m"))
                       for _ in range(500))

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
