"""Lockstep speed of the virtual CAN bus against bare Zenoh, between two processes.

Measures, each for a fixed time:

(a) bare Zenoh ping-pong, one message per direction, router (this process) + client (a child);
(b) the CST cycle over ``rcm_virtual``: SYNC 0x080 + RPDO1 0x205..0x207 (controlword u16 +
    target torque i16, 4 bytes) as one burst, answered by TPDO1 0x185..0x187 (8 bytes) as one
    burst from a responder process; also with one Zenoh message per frame, for comparison;
(c) python-can's in-process ``virtual`` interface with a responder thread, as a reference.

Prints cycles/s and the ratio (b)/(a); the target is >= 0.5. Run: ``python benchmarks/bus.py``.
"""

import argparse
import queue
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable

import can

from drivers.transport.zenoh_session import open_session

PHASE_SECONDS = 3.0
READY_TIMEOUT = 10.0  # s
PING_KEY, PONG_KEY = "bench/ping", "bench/pong"
CHANNEL = "bench-speed"
NODES = (5, 6, 7)

SYNC = can.Message(arbitration_id=0x080, is_extended_id=False, data=b"")
RPDOS = [can.Message(arbitration_id=0x200 + n, is_extended_id=False,
                     data=bytes.fromhex("0F00E803")) for n in NODES]
TPDOS = [can.Message(arbitration_id=0x180 + n, is_extended_id=False, data=bytes(8))
         for n in NODES]
CYCLE_REQUEST = [SYNC, *RPDOS]


# -- children ---------------------------------------------------------------------------------

def zenoh_pong(endpoint: str) -> None:
    """Child of (a): answer every ping with a pong until stdin closes."""
    session = open_session(connect=[endpoint], mode="client")
    publisher = session.declare_publisher(PONG_KEY, express=True)
    subscriber = session.declare_subscriber(PING_KEY,
                                            lambda sample: publisher.put(sample.payload))
    print("ready", flush=True)
    sys.stdin.read()
    subscriber.undeclare()
    session.close()


def bus_responder(endpoint: str, burst: bool) -> None:
    """Child of (b): answer each SYNC + 3 RPDO with 3 TPDO, until idle for a second."""
    with can.Bus(interface="rcm_virtual", channel=CHANNEL, endpoint=endpoint,
                 mode="client") as bus:
        print("ready", flush=True)
        while True:
            for _ in CYCLE_REQUEST:
                if bus.recv(1.0) is None:
                    return
            if burst:
                bus.send_burst(TPDOS)
            else:
                for msg in TPDOS:
                    bus.send(msg)


# -- measurements -----------------------------------------------------------------------------

def timed_cycles(cycle: Callable[[], None]) -> float:
    """Run ``cycle`` for PHASE_SECONDS, return cycles/s."""
    cycles = 0
    start = time.perf_counter()
    deadline = start + PHASE_SECONDS
    while time.perf_counter() < deadline:
        cycle()
        cycles += 1
    return cycles / (time.perf_counter() - start)


def spawn(*args: str) -> subprocess.Popen[str]:
    child = subprocess.Popen([sys.executable, __file__, *args], stdin=subprocess.PIPE,
                             stdout=subprocess.PIPE, text=True)
    if child.stdout.readline().strip() != "ready":
        child.kill()
        raise RuntimeError(f"child {args} did not start")
    return child


def measure_zenoh(endpoint: str) -> float:
    session = open_session(listen=[endpoint], mode="router")
    pongs: queue.SimpleQueue[bytes] = queue.SimpleQueue()
    subscriber = session.declare_subscriber(PONG_KEY,
                                            lambda s: pongs.put(s.payload.to_bytes()))
    publisher = session.declare_publisher(PING_KEY, express=True)
    child = spawn("--zenoh-pong", endpoint)
    try:
        deadline = time.monotonic() + READY_TIMEOUT
        while not publisher.matching_status.matching:
            if time.monotonic() > deadline:
                raise RuntimeError("pong child never subscribed")
            time.sleep(0.01)
        payload = bytes(64)

        def cycle() -> None:
            publisher.put(payload)
            pongs.get(timeout=READY_TIMEOUT)

        return timed_cycles(cycle)
    finally:
        child.stdin.close()
        child.wait(READY_TIMEOUT)
        subscriber.undeclare()
        session.close()


def measure_bus(endpoint: str, burst: bool) -> float:
    with can.Bus(interface="rcm_virtual", channel=CHANNEL, endpoint=endpoint,
                 mode="router") as bus:
        args = ["--bus-responder", endpoint] + ([] if burst else ["--per-frame"])
        child = spawn(*args)
        try:
            if not bus.wait_for_receivers(READY_TIMEOUT):
                raise RuntimeError("responder never subscribed")

            def cycle() -> None:
                if burst:
                    bus.send_burst(CYCLE_REQUEST)
                else:
                    for msg in CYCLE_REQUEST:
                        bus.send(msg)
                for _ in TPDOS:
                    if bus.recv(READY_TIMEOUT) is None:
                        raise RuntimeError("responder stopped answering")

            rate = timed_cycles(cycle)
            stats = bus.stats
        finally:
            child.wait(READY_TIMEOUT + 5)
    print(f"    ({stats.frames_sent} frames sent, {stats.busy_time:.2f} s of wire time at "
          f"1 Mbit/s, drops seen {stats.drops_seen})")
    return rate


def measure_python_can_virtual() -> float:
    controller = can.Bus(interface="virtual", channel="bench-ref")
    drive = can.Bus(interface="virtual", channel="bench-ref")
    stop = threading.Event()

    def respond() -> None:
        while not stop.is_set():
            for _ in CYCLE_REQUEST:
                if drive.recv(0.1) is None:
                    break
            else:
                for msg in TPDOS:
                    drive.send(msg)

    responder = threading.Thread(target=respond)
    responder.start()
    try:
        def cycle() -> None:
            for msg in CYCLE_REQUEST:
                controller.send(msg)
            for _ in TPDOS:
                controller.recv(READY_TIMEOUT)

        return timed_cycles(cycle)
    finally:
        stop.set()
        responder.join()
        controller.shutdown()
        drive.shutdown()


def main() -> None:
    directory = tempfile.mkdtemp(prefix="rcm-bench-", dir="/tmp")
    try:
        print(f"each phase {PHASE_SECONDS:g} s, router in this process, client in a child")
        zenoh_rate = measure_zenoh(f"unixsock-stream/{directory}/zenoh.sock")
        print(f"(a) bare Zenoh ping-pong:                 {zenoh_rate:8.0f} cycles/s")
        print("(b) rcm_virtual SYNC+3 RPDO / 3 TPDO, one burst each way:")
        burst_rate = measure_bus(f"unixsock-stream/{directory}/bus.sock", burst=True)
        print(f"                                          {burst_rate:8.0f} cycles/s")
        print("    same, one Zenoh message per frame:")
        frame_rate = measure_bus(f"unixsock-stream/{directory}/bus1.sock", burst=False)
        print(f"                                          {frame_rate:8.0f} cycles/s")
        reference = measure_python_can_virtual()
        print(f"(c) python-can virtual, one process:      {reference:8.0f} cycles/s")
        print(f"ratio (b)/(a) = {burst_rate / zenoh_rate:.2f} (target >= 0.5); "
              f"burst / per-frame = {burst_rate / frame_rate:.2f}")
    finally:
        shutil.rmtree(directory, ignore_errors=True)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--zenoh-pong", metavar="ENDPOINT", help=argparse.SUPPRESS)
    parser.add_argument("--bus-responder", metavar="ENDPOINT", help=argparse.SUPPRESS)
    parser.add_argument("--per-frame", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.zenoh_pong:
        zenoh_pong(args.zenoh_pong)
    elif args.bus_responder:
        bus_responder(args.bus_responder, burst=not args.per_frame)
    else:
        main()
