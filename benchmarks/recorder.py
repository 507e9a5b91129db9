"""Telemetry publish cost and the recorder's CPU at 1 kHz, each against a baseline of the same run.

This process plays the controller and the emulator: for ``--seconds`` at 1 kHz of wall time it
sends per cycle one ``/controller/state``, one ``/plant/truth`` and 9 CAN frames in 3 bursts
(SYNC + 3 RPDO1; 3 TPDO1; 2 TPDO2) to a recorder process of its own. Two paths, interleaved
over ``--rounds`` rounds:

- *batched* (the bench's): telemetry in 10 ms batches (``TelemetryPublisher``'s
  default); the bursts sent on an ``rcm_virtual`` channel (its local carrier), which the
  recorder joins through :class:`~drivers.transport.bus_tap.BusTap` (``recv_payload``);
- *per-message* (the baseline, the bench before): one Zenoh put per telemetry sample
  (``batch_interval=0``) and one per burst on the run's ``can/<channel>`` key.

Printed: (a) the wall time of a ``publish_*`` call per sample, batched vs one put per sample,
on the 1 kHz path (first thing after the cycle's sleep, as a realtime cycle wakes: this
machine's caches are cold then, which costs both alike) and back to back (warm), with the
round's recorder subscribed; (b) per path, the recorder's CPU time over wall time
(``time.process_time`` in its own process: every thread, Zenoh's included) from the first
cycle until it has written every message, and its counts (nothing may be lost); (c) as a
floor, mcap's own ``Writer`` alone writing the same messages, in core at 1 kHz. Figures are
medians of the rounds, ratios medians of the rounds' ratios. Target: the batched recorder
≤ 0.25 core. Also: encoding a ``/controller/state`` with orjson (the bench's) vs ``json``.

Run: ``.venv/bin/python benchmarks/recorder.py [--rounds 3] [--seconds 5]`` (loopback only).
"""

import argparse
import io
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import can
from mcap.writer import CompressionType, Writer

from drivers.codec.pdo import rpdo_cob_id, tpdo_cob_id
from drivers.codec.sync import SYNC_COB_ID
from drivers.transport.burst_codec import encode_burst
from drivers.transport.bus_tap import BusTap
from drivers.transport.zenoh_session import open_session
from rcm_hil.recording.can_frames import CanChannel
from rcm_hil.recording.recorder import Recorder
from rcm_hil.recording.time_base import TimeBase
from rcm_hil.telemetry import encoding, keys
from rcm_hil.telemetry.liveliness import declare_alive, wait_alive
from rcm_hil.telemetry.messages import ControllerState, PlantTruth
from rcm_hil.telemetry.publisher import BATCH_INTERVAL, TelemetryPublisher

CHANNEL = "bench"
PERIOD = 0.001  # s
TARGET = 0.25  # cores
V = (0.123456789, -0.987654321, 0.0421)
STATE = ControllerState(
    V, V, V, V, V, V, V, V, V, ((0.1,) * 7,) * 2, 0.001, 0.00021, 0.000047, False
)
TRUTH = PlantTruth(V, V, V, V)
SYNC_RPDOS = [can.Message(arbitration_id=SYNC_COB_ID, is_extended_id=False, dlc=0)] + [
    can.Message(arbitration_id=rpdo_cob_id(1, node), is_extended_id=False, data=b"\x0f\x00\x10\x00")
    for node in (5, 6, 7)
]
TPDO1 = [
    can.Message(arbitration_id=tpdo_cob_id(1, node), is_extended_id=False, data=bytes(8))
    for node in (5, 6, 7)
]
TPDO2 = [
    can.Message(arbitration_id=tpdo_cob_id(2, node), is_extended_id=False, data=bytes(6))
    for node in (5, 6)
]
BURSTS = (SYNC_RPDOS, TPDO1, TPDO2)  # one cycle's, in send order
MESSAGES_PER_CYCLE = 2 + sum(len(frames) for frames in BURSTS)
INTERFACE = "rcm_virtual"
SENDER = 1  # sender id of the bursts put on Zenoh
PATHS = ("batched", "per-message")
WARM_SAMPLES = 20_000
CHILD_FLAG = "--recorder-child"
READY_TIMEOUT = 20.0  # s for the recorder process to subscribe
DRAIN_TIMEOUT = 30.0  # s for it to write what was sent: only a broken recorder takes that long


def recorder_child(endpoint: str, run_id: str, path: str, bus_directory: str) -> None:
    """The recorder process: records ``run_id`` (and, unless ``bus_directory`` is empty, the
    local ``rcm_virtual`` channel in that directory); from this process's ``go`` until it has
    written ``end <count>`` messages, measures its own CPU time and prints it as JSON with its
    counts."""
    session = open_session(connect=[endpoint], mode="client")
    recorder = Recorder(session, run_id, path)
    key = keys.CAN.key(run_id, CHANNEL)
    tap = (
        None
        if not bus_directory
        else BusTap.open(
            INTERFACE,
            CHANNEL,
            lambda payload: recorder.ingest(key, payload),
            directory=bus_directory,
        )
    )
    token = declare_alive(session, run_id, "recorder")  # subscribed and joined: ready
    sys.stdin.readline()  # go
    wall0, cpu0 = time.perf_counter(), time.process_time()
    expected = int(sys.stdin.readline().split()[1])  # end <count>
    deadline = time.monotonic() + DRAIN_TIMEOUT
    while (
        recorder.stats().messages + recorder.stats().lost < expected and time.monotonic() < deadline
    ):
        time.sleep(0.01)
    wall1, cpu1 = time.perf_counter(), time.process_time()
    stats = recorder.stats()
    print(
        json.dumps(
            {
                "cpu": cpu1 - cpu0,
                "wall": wall1 - wall0,
                "messages": stats.messages,
                "lost": stats.lost,
                "overflow": stats.queue_overflow,
            }
        ),
        flush=True,
    )
    sys.stdin.readline()  # quit: until then it subscribes, for the warm publish figures
    token.undeclare()
    if tap is not None:
        tap.close()
    recorder.close()
    session.close()


def send_cycles(
    publisher: TelemetryPublisher, send_burst: Callable[[list[can.Message]], None], cycles: int
) -> float:
    """``cycles`` cycles at 1 kHz of wall time (sleeping to each deadline; late cycles catch
    up), bench time ``k × PERIOD``; returns the mean wall time of a ``publish_*`` call, µs."""
    start = time.perf_counter()
    publishing = 0.0
    for k in range(cycles):
        t = k * PERIOD
        before = time.perf_counter()
        publisher.publish_controller_state(t, STATE)
        publisher.publish_plant_truth(t, TRUTH)
        publishing += time.perf_counter() - before
        for burst in BURSTS:
            send_burst(burst)
        pause = start + (k + 1) * PERIOD - time.perf_counter()
        if pause > 0:
            time.sleep(pause)
    return publishing / (2 * cycles) * 1e6


def record_round(
    router, endpoint: str, run_dir: Path, run_id: str, path: str, cycles: int
) -> tuple[float, dict, dict[str, float]]:
    """One recorder process fed through ``path`` (one of :data:`PATHS`): the publish cost per
    sample on the 1 kHz path (µs), the recorder's figures, then the warm publish cost per
    sample of each path (µs) while it still subscribes."""
    bus_directory = str(run_dir / f"{run_id}.can") if path == "batched" else ""
    child = subprocess.Popen(
        [
            sys.executable,
            __file__,
            CHILD_FLAG,
            endpoint,
            run_id,
            str(run_dir / f"{run_id}.mcap"),
            bus_directory,
        ],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    bus = None
    try:
        wait_alive(router, run_id, ["recorder"], timeout=READY_TIMEOUT)
        if bus_directory:
            publisher = TelemetryPublisher(router, run_id)
            bus = can.Bus(interface=INTERFACE, channel=CHANNEL, directory=bus_directory)
            send_burst = bus.send_burst
        else:
            publisher = TelemetryPublisher(router, run_id, batch_interval=0.0)
            put = router.declare_publisher(keys.CAN.key(run_id, CHANNEL)).put
            sent = 0

            def send_burst(frames: list[can.Message]) -> None:
                nonlocal sent
                put(encode_burst(SENDER, sent, time.time(), frames))
                sent += len(frames)

        child.stdin.write("go\n")
        child.stdin.flush()
        publish_us = send_cycles(publisher, send_burst, cycles)
        publisher.close()  # sends the last batch
        child.stdin.write(f"end {cycles * MESSAGES_PER_CYCLE}\n")
        child.stdin.flush()
        figures = json.loads(child.stdout.readline())
        # On the round's key, to which the recorder subscribes (a put nobody subscribes to is
        # nearly free); its figures are in: what it records from now on does not count.
        warm = {}
        for name, interval in zip(PATHS, (BATCH_INTERVAL, 0.0), strict=True):
            warm_publisher = TelemetryPublisher(router, run_id, nodes=(), batch_interval=interval)
            warm[name] = per_call_us(
                lambda i, p=warm_publisher: p.publish_controller_state(i * PERIOD, STATE),
                WARM_SAMPLES,
            )
            warm_publisher.close()
        child.stdin.write("quit\n")
        child.stdin.flush()
        child.wait(timeout=DRAIN_TIMEOUT)
        return publish_us, figures, warm
    finally:
        if bus is not None:
            bus.shutdown()
        if child.poll() is None:
            child.kill()
            child.wait()


def bare_writer_core(cycles: int) -> float:
    """mcap's ``Writer`` alone writing ``cycles`` cycles' messages (already split, as the
    recorder writes them) into memory: its CPU time over the cycles' wall time, core."""
    state = encoding.encode_controller_state(0, 0.0, STATE)
    truth = encoding.encode_plant_truth(0, 0.0, TRUTH)
    channel, clock = CanChannel(CHANNEL), TimeBase(0, PERIOD)
    for burst in BURSTS:
        channel.add(encode_burst(SENDER, 0, 0.0, burst), clock)
    frames = [frame.message for frame in channel.release(clock, final=True)]
    writer = Writer(io.BytesIO(), compression=CompressionType.ZSTD)
    writer.start()
    ids = [writer.register_channel(topic, "json", 0) for topic in ("/state", "/truth", "/can")]
    start = time.process_time()
    for k in range(cycles):
        log_time = k * 1_000_000
        writer.add_message(ids[0], log_time, state, log_time, k)
        writer.add_message(ids[1], log_time, truth, log_time, k)
        for n, frame in enumerate(frames):
            writer.add_message(ids[2], log_time, frame, log_time, k + n)
    writer.finish()
    return (time.process_time() - start) / (cycles * PERIOD)


def json_encode(seq: int, t: float, state: ControllerState) -> bytes:
    """The standard library's equivalent of encoding.encode_controller_state."""
    return json.dumps(
        {
            "seq": seq,
            "t": t,
            "q_ref": state.q_ref,
            "dq_ref": state.dq_ref,
            "q": state.q,
            "dq": state.dq,
            "e": state.e,
            "s": state.s,
            "tau": state.tau,
            "f_hat": state.f_hat,
            "theta": state.theta,
            "period": state.period,
            "latency": state.latency,
            "compute": state.compute,
            "late": state.late,
        },
        separators=(",", ":"),
    ).encode()


def per_call_us(function, count: int) -> float:
    start = time.perf_counter()
    for i in range(count):
        function(i)
    return (time.perf_counter() - start) / count * 1e6


def ratio(values: dict[str, list[float]], top: str, bottom: str) -> float:
    return statistics.median(a / b for a, b in zip(values[top], values[bottom], strict=True))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.partition("\n")[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=5.0, help="per recording, s")
    args = parser.parse_args()
    cycles = round(args.seconds / PERIOD)

    size = len(encoding.encode_controller_state(0, 0.0, STATE))
    orjson_us = per_call_us(lambda i: encoding.encode_controller_state(i, i * 1e-3, STATE), 50_000)
    json_us = per_call_us(lambda i: json_encode(i, i * 1e-3, STATE), 50_000)
    print(f"{keys.CONTROLLER_STATE.channel} message: {size} B")
    print(
        f"encode   orjson {orjson_us:6.2f} us   json {json_us:6.2f} us   "
        f"ratio json/orjson {json_us / orjson_us:5.1f}"
    )

    run_dir = Path(tempfile.mkdtemp(dir="/tmp", prefix="rcm-bench-"))
    endpoint = f"unixsock-stream/{run_dir}/zenoh.sock"
    router = open_session(listen=[endpoint], mode="router")
    publish: dict[str, list[float]] = {path: [] for path in PATHS}
    warm: dict[str, list[float]] = {path: [] for path in PATHS}
    cores: dict[str, list[float]] = {path: [] for path in (*PATHS, "bare mcap Writer")}
    try:
        for n in range(args.rounds):
            for path in PATHS:
                publish_us, figures, warm_us = record_round(
                    router, endpoint, run_dir, f"r{n}-{path}", path, cycles
                )
                core = figures["cpu"] / figures["wall"]
                publish[path].append(publish_us)
                for name, value in warm_us.items():
                    warm[name].append(value)
                cores[path].append(core)
                print(
                    f"round {n} {path:11s}: publish {publish_us:5.2f} us/sample, recorder "
                    f"{core:5.3f} core ({figures['cpu']:.2f} s CPU over {figures['wall']:.2f} s)"
                    f", {figures['messages']} of {cycles * MESSAGES_PER_CYCLE} messages, "
                    f"lost {figures['lost']}, overflow {figures['overflow']}",
                    flush=True,
                )
            cores["bare mcap Writer"].append(bare_writer_core(cycles))
    finally:
        router.close()
        shutil.rmtree(run_dir, ignore_errors=True)

    def median(values: dict[str, list[float]], key: str) -> float:
        return statistics.median(values[key])

    for label, values in (("on the 1 kHz path", publish), ("warm, back to back", warm)):
        print(
            f"(a) publish per sample, {label}: batched ({BATCH_INTERVAL * 1e3:g} ms) "
            f"{median(values, 'batched'):5.2f} us, one put per sample "
            f"{median(values, 'per-message'):5.2f} us, ratio "
            f"{ratio(values, 'batched', 'per-message'):4.2f}"
        )
    print(f"    (encoding alone, warm: {orjson_us:.2f} us)")
    batched = median(cores, "batched")
    verdict = "met" if batched <= TARGET else "MISSED"
    print(
        f"(b) recorder at 1 kHz ({MESSAGES_PER_CYCLE} messages per cycle), median of "
        f"{args.rounds}: batched + tap {batched:5.3f} core, per-message "
        f"{median(cores, 'per-message'):5.3f} core, ratio "
        f"{ratio(cores, 'batched', 'per-message'):4.2f}; target ≤ {TARGET} core: {verdict}"
    )
    print(
        f"(c) bare mcap Writer, same messages: {median(cores, 'bare mcap Writer'):5.3f} core; "
        f"the batched recorder process is {ratio(cores, 'batched', 'bare mcap Writer'):4.2f}× "
        f"that"
    )


if __name__ == "__main__":
    if sys.argv[1:2] == [CHILD_FLAG]:
        recorder_child(*sys.argv[2:6])
    else:
        main()
