"""`rcm-hil run` end to end, as the user runs it (real processes, real Zenoh, real MCAP files)."""

import json
import math
import os
import re
import signal
import time
from pathlib import Path

import orjson
import pytest
from mcap.reader import make_reader

from drivers.transport.runtime_dir import socket_dir
from rcm_hil.recording.reader import read_run
from tests.integration.bench_runs import (
    golden_values,
    gone,
    interfere_with_run,
    kill,
    rcm_hil,
    state_values,
)

pytestmark = pytest.mark.timeout(180)


@pytest.fixture(scope="module")
def lockstep_run(tmp_path_factory):
    """One 5 s lockstep FSMCC run, shared by the tests that read it."""
    out = tmp_path_factory.mktemp("lockstep") / "a.mcap"
    result = rcm_hil(
        "run",
        "--bus",
        "virtual",
        "--clock",
        "lockstep",
        "--duration",
        "5",
        "--controller",
        "fsmcc",
        "--out",
        str(out),
    )
    return out, result


def test_lockstep_run_records_every_cycle_frame_and_truth(lockstep_run):
    out, result = lockstep_run
    assert result.returncode == 0, result.stdout + result.stderr
    assert str(out) in result.stdout
    assert "RMS error" in result.stdout
    log = read_run(out)
    assert log.complete and log.loss is None
    states = log.channels["/controller/state"]
    assert abs(len(states) - 5000) <= 1
    seqs = [m["seq"] for m in states]
    assert seqs == list(range(seqs[0], seqs[0] + len(seqs)))
    for field in ("q_ref", "dq_ref", "q", "dq", "e", "s", "tau", "f_hat", "theta"):
        assert field in states[0], field
    assert len(states[-1]["q"]) == 3
    frames = log.channels["/can/frames"]
    assert len(frames) >= 7 * len(states)
    assert len(log.channels["/plant/truth"]) >= len(states)
    for node in (5, 6, 7):
        states_seen = [m["state"] for m in log.channels[f"/drives/{node}/status"]]
        assert "operation enabled" in states_seen
    run = log.metadata["run"]
    assert run["clock"] == "lockstep"
    pids = json.loads(run["pids"])
    assert set(pids) == {"controller", "emulator", "recorder"}
    assert len(set(pids.values())) == 3
    assert "config" in run and "versions" in run and run["run_id"]
    # The recording holds exactly what the controller says it sent.
    assert int(log.metadata["run.end.controller"]["/controller/state"]) == len(states)


def test_every_message_is_at_the_runs_start_plus_its_bench_time(lockstep_run):
    out, result = lockstep_run
    assert result.returncode == 0, result.stdout + result.stderr
    start_ns = int(read_run(out).metadata["run"]["start_ns"])
    started = os.stat(out).st_mtime_ns
    first: dict[str, int] = {}
    last: dict[str, int] = {}
    counts: dict[str, int] = {}
    with open(out, "rb") as stream:
        for _, channel, message in make_reader(stream).iter_messages(log_time_order=False):
            topic = channel.topic
            data = orjson.loads(message.data)
            assert message.log_time == start_ns + round(data["t"] * 1e9), (topic, data)
            assert message.log_time >= last.get(topic, 0), topic  # monotonic per channel
            last[topic] = message.log_time
            first.setdefault(topic, message.log_time)
            # The sender's wall clock: from the run's start to the file's last write.
            assert start_ns <= message.publish_time <= started, (topic, data)
            if topic == "/events":
                stamp = data["timestamp"]
                assert stamp["sec"] * 1_000_000_000 + stamp["nsec"] == message.log_time
            counts[topic] = counts.get(topic, 0) + 1
    assert {"/controller/state", "/plant/truth", "/can/frames", "/events"} <= set(counts)
    # 5,000 cycles of 1 ms: 4.999 s from the first to the last, whatever the wall clock did.
    assert last["/controller/state"] - first["/controller/state"] == 4_999_000_000


def test_lockstep_values_are_those_of_the_bench_before_the_local_carrier(lockstep_run):
    # Captured from main at ccf8bb1 (Zenoh carrier, one put per message) with the same
    # command, then with the holding brakes (bench_runs.GOLDEN): moving frames and telemetry
    # elsewhere must not change one controller value.
    # Equal to a fixed record, every lockstep run is equal to every other (determinism).
    out, result = lockstep_run
    assert result.returncode == 0, result.stdout + result.stderr
    golden = golden_values()
    values = state_values(out)
    assert len(values) == len(golden) == 5000
    first_difference = next(
        (i for i, (a, b) in enumerate(zip(values, golden, strict=True)) if a != b), None
    )
    assert first_difference is None, (
        first_difference,
        values[first_difference],
        golden[first_difference],
    )


def test_emulator_killed_mid_run_stops_safely(tmp_path):
    out = tmp_path / "killed.mcap"
    ended = interfere_with_run(out, 60, lambda run, children: kill(children["emulator"]))
    assert ended.returncode == 1, ended.stdout + ended.stderr
    assert "emulator" in ended.stdout and "killed by SIGKILL" in ended.stdout
    log = read_run(out)
    assert log.complete
    states = log.channels["/controller/state"]
    truth = log.channels["/plant/truth"]
    # The controller noticed within 100 ms of bench time after the plant's last sample.
    assert states[-1]["t"] - truth[-1]["t"] <= 0.1
    stop_events = [e for e in log.channels["/events"] if "protective stop" in str(e)]
    assert stop_events, log.channels["/events"][-5:]
    assert gone(ended.children["recorder"])


def test_recorder_killed_mid_run_stops_safely_and_file_recovers(tmp_path):
    out = tmp_path / "cut.mcap"
    ended = interfere_with_run(out, 60, lambda run, children: kill(children["recorder"]))
    assert ended.returncode == 1, ended.stdout + ended.stderr
    assert "recorder process killed by SIGKILL during the run" in ended.stdout, ended.stdout
    log = read_run(out)
    assert not log.complete
    assert log.loss is not None
    states = log.channels["/controller/state"]
    assert len(states) > 200
    assert all(math.isfinite(x) for x in states[-1]["q"])


def pause_for_two_seconds(pid: int) -> None:
    os.kill(pid, signal.SIGSTOP)
    time.sleep(2.0)
    os.kill(pid, signal.SIGCONT)


def test_a_paused_recorder_costs_the_recorder_data_not_the_run(tmp_path):
    out = tmp_path / "paused.mcap"
    ended = interfere_with_run(out, 8, lambda run, ch: pause_for_two_seconds(ch["recorder"]))
    # The control loop went on: no heartbeat loss, no protective stop, a finished file.
    assert "faults: none" in ended.stdout and "completed 8,000 cycles" in ended.stdout
    log = read_run(out)
    assert log.loss is None and log.statistics is not None
    sent = int(log.metadata["run.end.controller"]["/controller/state"])
    streams = json.loads(log.metadata["recorder.loss"]["streams"])
    counted = streams["/controller/state"]
    received = len(log.channels["/controller/state"])
    # Whatever did not reach the file is counted as lost, to the message.
    assert counted["received"] == received
    assert received + counted["lost"] == sent == 8000
    # and a recording that lacks anything says so, and the run's exit status with it.
    missing = {name: c["lost"] for name, c in streams.items() if c["lost"]}
    assert (ended.returncode == 1) == bool(missing) == (not log.complete)
    for name, lost in missing.items():
        assert f"{lost} messages missing on {name}" in ended.stdout


def test_ctrl_c_stops_the_drives_and_finishes_the_file(tmp_path):
    out = tmp_path / "ctrl-c.mcap"
    ended = interfere_with_run(out, 60, lambda run, children: run.send_signal(signal.SIGINT))
    assert ended.returncode == 1, ended.stdout + ended.stderr
    assert "operator stop: SIGINT" in ended.stdout
    assert "Traceback" not in ended.stderr
    log = read_run(out)
    assert log.complete
    for node in (5, 6, 7):
        last = log.channels[f"/drives/{node}/status"][-1]["state"]
        assert last in ("switch on disabled", "quick stop active"), (node, last)
    assert set(ended.children) == {"emulator", "recorder"}
    assert all(gone(pid) for pid in ended.children.values())


def pause(pid: int, seconds: float) -> None:
    os.kill(pid, signal.SIGSTOP)
    time.sleep(seconds)
    os.kill(pid, signal.SIGCONT)


@pytest.mark.parametrize("role", ["controller", "emulator"])
def test_a_paused_process_costs_a_lockstep_run_nothing(tmp_path, role):
    # docs/architecture.md §7: in lockstep, time is the bench's. A pause of more than twice the
    # heartbeat timeout (300 ms) of the controller or the emulator is no fault, and changes no
    # value.
    out = tmp_path / f"paused-{role}.mcap"
    ended = interfere_with_run(
        out,
        5,
        lambda run, children: pause(run.pid if role == "controller" else children["emulator"], 0.8),
    )
    assert "faults: none" in ended.stdout and "completed 5,000 cycles" in ended.stdout, (
        ended.stdout + ended.stderr
    )
    golden = golden_values()
    assert state_values(out) == golden
    # The supervisor hosts the run's Zenoh router: pausing it may cost telemetry (publishers
    # never block the loop), and then the run says so and exits 1; nothing else may fail it.
    incomplete = "RECORDING INCOMPLETE" in ended.stdout
    assert ended.returncode == (1 if incomplete else 0), ended.stdout + ended.stderr


def test_a_killed_controller_leaves_a_file_that_says_so_and_no_files_behind(tmp_path):
    out = tmp_path / "killed-controller.mcap"
    run_dir = channel_dir = None

    def kill_the_run(run, children):
        nonlocal run_dir, channel_dir
        match = re.match(r"run (\S+): bus rcm_virtual '([^']+)'", run.stdout.readline())
        assert match, "no start line"
        run_dir = socket_dir() / match[1]
        channel_dir = socket_dir() / "can" / match[2]
        assert run_dir.exists() and channel_dir.exists()
        kill(run.pid)

    ended = interfere_with_run(out, 60, kill_the_run)
    assert ended.returncode == -signal.SIGKILL
    assert all(gone(pid, timeout=10.0) for pid in ended.children.values())
    assert wait_until_gone(run_dir) and wait_until_gone(channel_dir), (
        ended.children,
        sorted(run_dir.glob("*")) if run_dir.exists() else "",
        sorted(channel_dir.glob("*")) if channel_dir.exists() else "",
    )
    log = read_run(out)
    assert not log.complete
    assert any(e["name"] == "controller lost" for e in log.channels["/events"])
    info = rcm_hil("info", str(out))
    assert info.returncode == 0 and "complete" not in info.stdout.splitlines()[0]
    assert "controller lost: the run ended without the controller's end-of-run record" in (
        info.stdout
    )


def wait_until_gone(path: Path, timeout: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout
    while path.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    return not path.exists()
