"""The operator stop's two ends over real Zenoh sessions: the run's listener on its stop key,
and the client that finds live runs by their supervisor token and puts the stop."""

import socket
import threading

from rcm_hil.loop.control_loop import StopSignal
from rcm_hil.loop.safety import StopCause
from rcm_hil.supervisor.operator_stop import (
    listen_for_stop,
    local_endpoints,
    requester,
    runs_alive,
    stop_cause,
    stop_runs,
)
from rcm_hil.telemetry import keys
from rcm_hil.telemetry.liveliness import declare_alive
from tests.rcm_hil.telemetry.test_telemetry_publisher import wait_for


def test_the_payload_says_who_stops_and_an_empty_one_names_the_key():
    assert stop_cause(b"alice at the console\n", "rcm/r1/stop") == StopCause(
        "operator stop", "alice at the console"
    )
    assert stop_cause(b"", "rcm/r1/stop") == StopCause("operator stop", "a put on rcm/r1/stop")
    assert stop_cause(b"\xffbad\x07" + b"x" * 500, "k").detail == "\ufffdbad " + "x" * 195


def test_a_plain_put_on_the_stop_key_latches_the_run_stop(router, client):
    stop = StopSignal()
    listener = listen_for_stop(router, "r1", stop.set)
    client.put(keys.STOP.key("r2"), b"another run's")  # not this run's key
    client.put(keys.STOP.key("r1"), b"z_put by bob")
    assert wait_for(lambda: stop.cause is not None)
    assert stop.cause == StopCause("operator stop", "z_put by bob")
    listener.undeclare()


def test_the_client_finds_live_runs_by_their_supervisor_token(router, client):
    tokens = [declare_alive(router, "r1", "supervisor"), declare_alive(router, "r2", "recorder")]
    assert runs_alive(client) == ["r1"]
    assert [token is not None for token in tokens] == [True, True]


def test_stop_runs_puts_until_the_run_is_gone(router, endpoint):
    token = declare_alive(router, "r1", "supervisor")
    stop = StopSignal()

    def end_the_run(cause: StopCause) -> None:  # as the run does: latch, later leave
        if stop.cause is None:  # the stop comes again until the run is gone
            threading.Timer(0.3, token.undeclare).start()
        stop.set(cause)

    listener = listen_for_stop(router, "r1", end_the_run)
    said: list[str] = []
    found, alive = stop_runs([endpoint], None, requester(), 20.0, said.append)
    assert [run.run_id for run in found] == ["r1"] and alive == []
    assert stop.cause.kind == "operator stop"
    assert stop.cause.detail.startswith("rcm-hil stop by ") and "(pid " in stop.cause.detail
    assert said == [f"run r1: operator stop sent ({endpoint})", "run r1: ended"]
    listener.undeclare()


def test_a_stale_socket_or_another_run_id_finds_nothing(router, endpoint, run_dir):
    token = declare_alive(router, "r1", "supervisor")
    assert stop_runs([endpoint], "r9", requester(), 1.0, print) == ([], [])
    stale = run_dir / "stale.sock"
    stale.touch()
    assert stop_runs([f"unixsock-stream/{stale}"], None, requester(), 1.0, print) == ([], [])
    token.undeclare()


def test_local_endpoints_are_the_router_sockets_of_the_runtime_dir(tmp_path, monkeypatch):
    runtime = tmp_path / "rt"
    monkeypatch.setenv("XDG_RUNTIME_DIR", str(runtime))
    sockets = []
    for run_id in ("b-run", "a-run"):
        (runtime / "rcm-hil" / run_id).mkdir(parents=True)
        listener = socket.socket(socket.AF_UNIX)
        listener.bind(str(runtime / "rcm-hil" / run_id / "zenoh.sock"))
        sockets.append(listener)
    (runtime / "rcm-hil" / "not-a-run").mkdir()
    base = runtime / "rcm-hil"
    assert local_endpoints() == [
        f"unixsock-stream/{base}/a-run/zenoh.sock",
        f"unixsock-stream/{base}/b-run/zenoh.sock",
    ]
    assert local_endpoints("b-run") == [f"unixsock-stream/{base}/b-run/zenoh.sock"]
    assert local_endpoints("c-run") == []
    for listener in sockets:
        listener.close()
