"""The recorder as its own process, stopped, killed and paused the way a bench run can do it."""

import os
import signal
import subprocess
import sys
import time

import orjson
import pytest
from mcap.reader import make_reader
from recording_waits import wait_for

from rcm_hil.recording.reader import read_run
from rcm_hil.telemetry.liveliness import wait_alive
from rcm_hil.telemetry.messages import ControllerState
from rcm_hil.telemetry.publisher import TelemetryPublisher

RUN = "proc"
V = (0.1, 0.2, 0.3)
STATE = ControllerState(V, V, V, V, V, V, V, V, None, None, 0.001, 0.0002, 0.00005, False)
RECORDER = (
    "import sys\nfrom rcm_hil.recording.recorder import run_recorder\n"
    "run_recorder(sys.argv[1], sys.argv[2], sys.argv[3])"
)


@pytest.fixture
def recorder_process(router, endpoint, run_dir):
    """Start the recorder as a client of the test's router; yield (process, mcap path)."""
    path = run_dir / "run.mcap"
    process = subprocess.Popen([sys.executable, "-c", RECORDER, endpoint, RUN, str(path)])
    try:
        wait_alive(router, RUN, ["recorder"], timeout=8.0)  # the supervisor's readiness signal
        yield process, path
    finally:
        if process.poll() is None:
            os.kill(process.pid, signal.SIGCONT)
            process.kill()
        process.wait(timeout=5)


def publish_paced(publisher: TelemetryPublisher, first: int, count: int) -> None:
    """Publish at about 1 kHz in bursts, a rate a healthy recorder keeps up with; the last
    batch goes out too."""
    for i in range(first, first + count):
        publisher.publish_controller_state(i * 0.001, STATE)
        if i % 20 == 19:
            time.sleep(0.02)
    publisher.flush()


def recorded_seqs(path) -> list[int]:
    """What a reader sees in the file now (the recorder flushes a chunk every 250 ms)."""
    return [m["seq"] for m in read_run(path).channels.get("/controller/state", [])]


def test_sigterm_ends_the_file_with_a_valid_summary_and_exact_counts(router, recorder_process):
    process, path = recorder_process
    publisher = TelemetryPublisher(router, RUN)
    publisher.publish_run_metadata(0.0, {"run_id": RUN, "pids": {"recorder": process.pid}})
    publish_paced(publisher, 0, 300)
    assert wait_for(lambda: len(recorded_seqs(path)) == 300)
    process.send_signal(signal.SIGTERM)
    assert process.wait(timeout=8) == 0

    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary.statistics.message_count == 301  # and the recorder's own event
    log = read_run(path)
    # Stopped before the controller's end-of-run message: all there, but not "complete".
    assert not log.complete and log.loss is None
    assert log.metadata["run.end.missing"]["cause"] == "recorder stopped"
    assert [m["seq"] for m in log.channels["/controller/state"]] == list(range(300))
    assert orjson.loads(log.metadata["run"]["pids"]) == {"recorder": process.pid}
    assert orjson.loads(log.metadata["recorder.loss"]["streams"])["/controller/state"] == {
        "received": 300,
        "lost": 0,
    }


def test_signals_in_a_row_end_the_file_and_the_recorder_for_good(router, recorder_process):
    # A handler that took a lock (Event.set) could deadlock when a second signal came inside
    # the first one's (an orphaned recorder hung for good, once). That window is too narrow to
    # hit on purpose; this checks that a burst of signals still ends the recorder and its file.
    process, path = recorder_process
    publisher = TelemetryPublisher(router, RUN)
    publisher.publish_run_metadata(0.0, {"run_id": RUN})
    publish_paced(publisher, 0, 100)
    assert wait_for(lambda: len(recorded_seqs(path)) == 100)
    for signum in [signal.SIGTERM, signal.SIGINT] * 10:
        process.send_signal(signum)
    assert process.wait(timeout=10) == 0  # a hang check
    with open(path, "rb") as stream:
        assert make_reader(stream).get_summary().statistics.message_count == 101


def test_sigkill_leaves_a_file_readable_up_to_its_last_chunk(router, recorder_process):
    process, path = recorder_process
    publisher = TelemetryPublisher(router, RUN)
    publisher.publish_run_metadata(0.0, {"run_id": RUN})
    publish_paced(publisher, 0, 200)
    assert wait_for(lambda: len(recorded_seqs(path)) == 200)  # flushed by the timer
    publish_paced(publisher, 200, 100)
    process.kill()
    process.wait(timeout=5)

    log = read_run(path)
    assert not log.complete and log.loss is not None
    got = [m["seq"] for m in log.channels["/controller/state"]]
    assert got == list(range(len(got))) and len(got) >= 200
    assert log.metadata["run"] == {"run_id": RUN}
    assert "recorder.loss" not in log.metadata


def test_a_paused_recorder_costs_the_recorder_data_not_the_publisher(router, recorder_process):
    process, path = recorder_process
    publisher = TelemetryPublisher(router, RUN)
    publish_paced(publisher, 0, 20)
    assert wait_for(lambda: len(recorded_seqs(path)) == 20)
    os.kill(process.pid, signal.SIGSTOP)
    # Far more than Zenoh's queues and the socket buffer hold: DROP must discard, not wait.
    burst = 60_000
    seqs = [publisher.publish_controller_state(i * 0.001, STATE) for i in range(20, 20 + burst)]
    assert seqs == list(range(20, 20 + burst))
    os.kill(process.pid, signal.SIGCONT)
    # Right after the pause the link is still draining and drops too; publish until the
    # newest message reaches the file.
    sent = 20 + burst

    def newest_arrived() -> bool:
        nonlocal sent
        publisher.publish_controller_state(sent * 0.001, STATE)
        publisher.flush()
        sent += 1
        time.sleep(0.05)
        return recorded_seqs(path)[-1:] == [sent - 1]

    # A hang check: a loaded machine drains the backlog slowly.
    assert wait_for(newest_arrived, timeout=60.0), (sent, recorded_seqs(path)[-1:])
    process.send_signal(signal.SIGTERM)
    assert process.wait(timeout=8) == 0

    log = read_run(path)
    counts = orjson.loads(log.metadata["recorder.loss"]["streams"])["/controller/state"]
    recorded = len(log.channels["/controller/state"])
    assert counts["received"] == recorded
    assert counts["received"] + counts["lost"] == sent
    assert counts["lost"] > 0, (counts, sent, recorded)
