"""Replay: a recording back onto Zenoh gives a second `rcm-hil record` the
same messages, and its master frames back onto the virtual bus drive a lockstep emulator
through the same plant truth (real processes, real Zenoh, real buses, real MCAP files); a
replay onto an interface that may reach hardware is refused before the bus is opened."""

import os
import signal
import subprocess

import can
import can.interfaces.virtual
import pytest
from mcap.reader import make_reader

from drivers.cia402.objects import RPDO1_MAPPING
from drivers.codec.frame import Frame
from drivers.codec.pdo import PdoCodec
from drivers.transport.zenoh_session import endpoint_is_live
from rcm_hil.cli.main import main as rcm_hil_main
from rcm_hil.recording.reader import read_run
from tests.integration.bench_runs import rcm_hil, start_rcm_hil, wait_for

pytestmark = pytest.mark.timeout(180)
RPDO1 = PdoCodec(RPDO1_MAPPING)


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """One 1 s lockstep run, replayed by every test here."""
    out = tmp_path_factory.mktemp("replay-run") / "run.mcap"
    result = rcm_hil(
        "run", "--bus", "virtual", "--clock", "lockstep", "--duration", "1", "--out", str(out)
    )
    assert result.returncode == 0, result.stdout + result.stderr
    return out


def messages_by_topic(path) -> dict[str, list[bytes]]:
    """Every message's bytes per channel, in file order (the mcap reader, no decoding)."""
    topics: dict[str, list[bytes]] = {}
    with open(path, "rb") as stream:
        for _, channel, message in make_reader(stream).iter_messages(log_time_order=False):
            topics.setdefault(channel.topic, []).append(message.data)
    return topics


def stop(process: subprocess.Popen, signum: int) -> tuple[str, str]:
    process.send_signal(signum)
    return process.communicate(timeout=30)


def test_a_second_recorder_gets_the_same_messages_per_channel_in_the_same_order(
    recording, tmp_path
):
    run_id = read_run(recording).metadata["run"]["run_id"]
    endpoint = f"unixsock-stream/{tmp_path}/replay.sock"
    copy = tmp_path / "copy.mcap"
    recorder = start_rcm_hil(
        "record", "--listen", "--endpoint", endpoint, "--run-id", run_id, "--out", str(copy)
    )
    try:
        wait_for(lambda: endpoint_is_live(endpoint), 20, "the recorder's endpoint")
        replay = rcm_hil("replay", str(recording), "--endpoint", endpoint, "--rate", "1")
        assert replay.returncode == 0, replay.stdout + replay.stderr
        # the controller's end-of-run record ends the recorder's file by itself
        stdout, stderr = recorder.communicate(timeout=30)
        assert recorder.returncode == 0, stdout + stderr
    finally:
        recorder.kill()
        recorder.wait()
    original, replayed = messages_by_topic(recording), messages_by_topic(copy)
    assert {t: len(m) for t, m in replayed.items()} == {t: len(m) for t, m in original.items()}
    for topic, payloads in original.items():
        differ = next(
            (n for n, (a, b) in enumerate(zip(payloads, replayed[topic], strict=True)) if a != b),
            None,
        )
        assert differ is None, (
            topic,
            differ,
            payloads[differ - 1 : differ + 2],
            replayed[topic][differ - 1 : differ + 2],
        )
    copied = read_run(copy)
    assert copied.complete and copied.loss is None, (copied.loss, copied.metadata)
    assert copied.metadata["run"] == read_run(recording).metadata["run"]


def test_a_python_can_program_on_the_zenoh_carrier_sees_the_replayed_frames_live(
    recording, tmp_path
):
    log = read_run(recording)
    frames = log.channels["/can/frames"]
    endpoint = f"unixsock-stream/{tmp_path}/live.sock"
    replay = start_rcm_hil(
        "replay",
        str(recording),
        "--endpoint",
        endpoint,
        "--listen",
        "--topics",
        "/can/frames",
        "--rate",
        "0",
    )
    try:
        wait_for(lambda: endpoint_is_live(endpoint), 20, "the replay's endpoint")
        bus = can.Bus(
            interface="rcm_virtual",
            channel=frames[0]["channel"],
            mode="client",
            key_prefix=f"rcm/{log.metadata['run']['run_id']}",
            endpoint=endpoint,
        )
        try:
            received = []
            while len(received) < len(frames) and (message := bus.recv(10.0)) is not None:
                received.append((message.arbitration_id, bytes(message.data).hex()))
        finally:
            bus.shutdown()
        stdout, stderr = replay.communicate(timeout=30)
        assert replay.returncode == 0, stdout + stderr
    finally:
        replay.kill()
        replay.wait()
    assert received == [(f["id"], f["data"]) for f in frames]


def test_replay_to_the_virtual_bus_drives_a_lockstep_emulator_through_the_same_truth(
    recording, tmp_path
):
    endpoint = f"unixsock-stream/{tmp_path}/truth.sock"
    channel = f"replay-{os.getpid()}"
    truth = tmp_path / "truth.mcap"
    recorder = start_rcm_hil(
        "record", "--listen", "--endpoint", endpoint, "--run-id", "replayed", "--out", str(truth)
    )
    emulator = None
    try:
        wait_for(lambda: endpoint_is_live(endpoint), 20, "the recorder's endpoint")
        emulator = start_rcm_hil(
            "emulate",
            "--bus",
            "virtual",
            "--channel",
            channel,
            "--clock",
            "lockstep",
            "--run-id",
            "replayed",
            "--endpoint",
            endpoint,
        )
        ready = emulator.stdout.readline()  # once its truth has a subscriber
        assert "emulator: nodes" in ready, ready + emulator.stderr.read()
        replay = rcm_hil("replay", str(recording), "--to-bus", "rcm_virtual", "--channel", channel)
        assert replay.returncode == 0, replay.stdout + replay.stderr
        assert "lockstep" in replay.stdout
        stdout, stderr = stop(emulator, signal.SIGTERM)
        assert emulator.returncode == 0, stdout + stderr
        stdout, stderr = stop(recorder, signal.SIGINT)
        assert recorder.returncode == 0, stdout + stderr
    finally:
        for process in (recorder, emulator):
            if process is not None:
                process.kill()
                process.wait()
    original = [m for m in read_run(recording).channels["/plant/truth"] if m["t"] <= 1.0]
    replayed = [m for m in read_run(truth).channels["/plant/truth"] if m["t"] <= 1.0]
    assert len(original) >= 1000
    assert replayed == original


def listener(channel: str) -> can.BusABC:
    """A python-can `virtual` bus in this process: what a replay onto that channel sends."""
    return can.Bus(interface="virtual", channel=channel, receive_own_messages=False)


def test_an_interface_that_may_reach_hardware_is_refused_before_the_bus_is_opened(
    recording, capsys
):
    channel = f"gate-{os.getpid()}"
    bus = listener(channel)
    try:
        status = rcm_hil_main(
            ["replay", str(recording), "--to-bus", "virtual", "--channel", channel]
        )
        assert status == 2
        lines = capsys.readouterr().err.splitlines()
        assert len(lines) == 1 and "--to-bus" in lines[0] and "--allow-hardware" in lines[0]
        assert bus.recv(0.2) is None
        assert len(can.interfaces.virtual.channels[channel]) == 1  # only ours: never opened
    finally:
        bus.shutdown()


def test_with_allow_hardware_every_rpdo1_torque_is_held_to_the_limit(recording, capsys):
    limit = 20  # ‰: below what the run commands at its start
    recorded = [
        m
        for m in read_run(recording).channels["/can/frames"]
        if 0x201 <= m["id"] <= 0x27F and len(m["data"]) == 8
    ]
    over = sum(
        abs(RPDO1.decode(Frame(m["id"], bytes.fromhex(m["data"])))[1]) > limit for m in recorded
    )
    assert over > 0
    channel = f"hardware-{os.getpid()}"
    bus = listener(channel)
    try:
        status = rcm_hil_main(
            [
                "replay",
                str(recording),
                "--to-bus",
                "virtual",
                "--channel",
                channel,
                "--allow-hardware",
                "--max-torque-permille",
                str(limit),
                "--rate",
                "0",
            ]
        )
        assert status == 0
        out = capsys.readouterr().out
        assert f"{over} RPDO1 torques held to ±{limit} ‰" in out, out
        received = []
        while (message := bus.recv(0.0)) is not None:
            received.append(message)
    finally:
        bus.shutdown()
    rpdo1 = [
        RPDO1.decode(Frame(m.arbitration_id, bytes(m.data)))
        for m in received
        if 0x201 <= m.arbitration_id <= 0x27F and m.dlc == 4
    ]
    assert len(rpdo1) == len(recorded)
    assert max(abs(torque) for _, torque in rpdo1) <= limit
    # the controlwords go as recorded: only the torques are held
    assert [cw for cw, _ in rpdo1] == [
        RPDO1.decode(Frame(m["id"], bytes.fromhex(m["data"])))[0] for m in recorded
    ]


def test_an_unknown_topic_is_refused_naming_it_and_the_recordings_topics(recording):
    result = rcm_hil(
        "replay",
        str(recording),
        "--endpoint",
        "unixsock-stream//tmp/x.sock",
        "--topics",
        "/controller/state",
        "/no/such",
    )
    assert result.returncode == 2
    [line] = result.stderr.splitlines()
    assert "--topics" in line and "/no/such" in line and "/plant/truth" in line
