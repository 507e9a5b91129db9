"""Recorder throughput and telemetry publish cost, measured in one run so the ratios are fair.

1. Encoding a ``/controller/state`` message: orjson (the bench's) vs the standard ``json``.
2. ``TelemetryPublisher.publish_controller_state`` end to end (encode + Zenoh put, DROP) with
   each encoder, while a recorder subscribes over the run's Unix socket.
3. Messages per second the recorder writes for a 1 kHz-like mix: per cycle one
   ``/controller/state`` and two CAN bursts (SYNC + 3 RPDOs, 3 TPDOs) = 8 messages.

Run: ``.venv/bin/python benchmarks/recorder.py`` (about 10 s, loopback only).
"""

import json
import shutil
import tempfile
import time
from pathlib import Path

import can

from drivers.transport.burst_codec import encode_burst
from drivers.transport.zenoh_session import open_session
from rcm_hil.recording.recorder import Recorder
from rcm_hil.telemetry import encoding, keys
from rcm_hil.telemetry.messages import ControllerState
from rcm_hil.telemetry.publisher import TelemetryPublisher

RUN = "bench"
V = (0.123456789, -0.987654321, 0.0421)
STATE = ControllerState(V, V, V, V, V, V, V, V, ((0.1,) * 7,) * 2, 0.001, 0.00021, 0.000047,
                        False)
SYNC_RPDOS = [can.Message(arbitration_id=0x080, is_extended_id=False, dlc=0)] + [
    can.Message(arbitration_id=0x200 + node, is_extended_id=False, data=b"\x0f\x00\x10\x00")
    for node in (5, 6, 7)]
TPDOS = [can.Message(arbitration_id=0x180 + node, is_extended_id=False, data=bytes(8))
         for node in (5, 6, 7)]


def json_encode(seq: int, t: float, state: ControllerState) -> bytes:
    """The standard library's equivalent of encoding.encode_controller_state."""
    return json.dumps({
        "seq": seq, "t": t, "q_ref": state.q_ref, "dq_ref": state.dq_ref, "q": state.q,
        "dq": state.dq, "e": state.e, "s": state.s, "tau": state.tau, "f_hat": state.f_hat,
        "theta": state.theta, "period": state.period, "latency": state.latency,
        "compute": state.compute, "late": state.late}, separators=(",", ":")).encode()


def per_call_us(function, count: int) -> float:
    start = time.perf_counter()
    for i in range(count):
        function(i)
    return (time.perf_counter() - start) / count * 1e6


def main() -> None:
    run_dir = Path(tempfile.mkdtemp(dir="/tmp", prefix="rcm-bench-"))
    endpoint = f"unixsock-stream/{run_dir}/zenoh.sock"
    router = open_session(listen=[endpoint], mode="router")
    client = open_session(connect=[endpoint], mode="client")
    try:
        size = len(encoding.encode_controller_state(0, 0.0, STATE))
        n = 50_000
        orjson_us = per_call_us(lambda i: encoding.encode_controller_state(i, i * 1e-3, STATE), n)
        json_us = per_call_us(lambda i: json_encode(i, i * 1e-3, STATE), n)
        print(f"/controller/state message: {size} B")
        print(f"encode   orjson {orjson_us:6.2f} us   json {json_us:6.2f} us   "
              f"ratio json/orjson {json_us / orjson_us:5.1f}")

        publisher = TelemetryPublisher(router, RUN)
        alone = per_call_us(lambda i: publisher.publish_controller_state(i * 1e-3, STATE),
                            20_000)
        print(f"publish  orjson {alone:6.2f} us   (nobody subscribed)")
        # The recorder shares this process (and the GIL): an upper bound of the cost.
        recorder = Recorder(client, RUN, run_dir / "bench.mcap")
        time.sleep(0.3)  # let the subscription reach the router
        pub_orjson = per_call_us(lambda i: publisher.publish_controller_state(i * 1e-3, STATE),
                                 20_000)
        raw = router.declare_publisher(keys.controller_state(RUN) + "_json")
        pub_json = per_call_us(lambda i: raw.put(json_encode(i, i * 1e-3, STATE)), 20_000)
        print(f"publish  orjson {pub_orjson:6.2f} us   json {pub_json:6.2f} us   "
              f"ratio json/orjson {pub_json / pub_orjson:5.1f}")
        recorder.close()

        recorder = Recorder(client, RUN + "2", run_dir / "rate.mcap")
        publisher = TelemetryPublisher(router, RUN + "2")
        bus = router.declare_publisher(keys.can_channel(RUN + "2", "vcan0"))
        time.sleep(0.3)
        cycles = 5_000
        start = time.perf_counter()
        for cycle in range(cycles):
            publisher.publish_controller_state(cycle * 1e-3, STATE)
            bus.put(encode_burst(1, cycle * 4, time.time(), SYNC_RPDOS))
            bus.put(encode_burst(2, cycle * 3, time.time(), TPDOS))
            if cycle % 10 == 9:
                time.sleep(0.001)  # bursts of 10 cycles: faster than 1 kHz, Zenoh keeps up
        sent = cycles * 8
        while recorder.stats().messages + recorder.stats().lost < sent and \
                time.perf_counter() - start < 30:
            time.sleep(0.005)
        elapsed = time.perf_counter() - start
        stats = recorder.close()
        print(f"recorder {stats.messages} of {sent} messages in {elapsed:.2f} s = "
              f"{stats.messages / elapsed:,.0f} msg/s ({cycles / elapsed:,.0f} cycles/s; "
              f"lost {stats.lost}, queue overflow {stats.queue_overflow})")
        print(f"file {(run_dir / 'rate.mcap').stat().st_size / sent:.1f} B per message (zstd)")
    finally:
        client.close()
        router.close()
        shutil.rmtree(run_dir, ignore_errors=True)


if __name__ == "__main__":
    main()
