"""The CST cycle over the virtual CAN bus against a bare Unix-socket round trip.

Phases, each a ping-pong between this process and a child process:

(a) baseline: a 16-byte payload there and back over an ``AF_UNIX`` ``SOCK_SEQPACKET`` socket
    pair, blocking, nothing else in the loop;
(b) the CST cycle over ``rcm_virtual``'s local carrier on the bench's hot path: RPDO1
    0x205..0x207 (controlword u16 + target torque i16, 4 bytes) and SYNC 0x080 in one
    ``send_frames``, answered by the responder with TPDO1 0x185..0x187 (8 bytes) in one
    ``send_frames``; both sides receive with ``recv_raw``;
(c) the same cycle through python-can's plain API on the local carrier: ``can.Message``
    objects, one ``send`` per frame and one ``recv`` per frame, on both sides;
(d) (b)'s burst cycle over the Zenoh carrier (``send_burst`` / ``recv``, ``can.Message``);
(e) (b) with the carrier's spin before blocking turned off (``spin=0``): what waking a halted
    vCPU costs each hop.

The responders answer each SYNC, as a drive does. Every child is started once and its pair is
warmed up before any timing; then the phases run for ``--phase-seconds`` each, interleaved
over ``--rounds`` rounds (a b e c d a b e c d ...), so that each sees the same machine: its
figure is the median of its rounds' cycles/s, its ratio the median over the rounds of
phase / (a) of the same round (this machine's ping-pong alone varies 4x within an hour).
Acceptance: (b) / (a) >= 0.5. Everything stays on Unix sockets in a private temporary folder.
Run: ``.venv/bin/python benchmarks/bus.py [--rounds 5] [--phase-seconds 1]``
"""

import argparse
import contextlib
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import can

from drivers.codec.pdo import rpdo_cob_id, tpdo_cob_id
from drivers.codec.sync import SYNC_COB_ID
from drivers.transport.local_carrier import DEFAULT_SPIN

INTERFACE = "rcm_virtual"
READY_TIMEOUT = 20.0  # s for a child to start and join, and for a warm-up answer
REPLY_TIMEOUT = 5.0  # s for one answer once warm: only a dead responder takes that long
IDLE_TIMEOUT = 1.0  # s a responder blocks per receive while other phases run
STOP_TIMEOUT = 5.0  # s for a child to exit on SIGTERM before it is killed
WARM_UP_CYCLES = 200
TARGET = 0.5  # (b) / (a)

PAYLOAD = bytes(16)
NODES = (5, 6, 7)
RPDO_DATA = bytes.fromhex("0F00E803")  # controlword 0x000F (operation enabled), 100.0 % torque
# RPDOs before SYNC, as the bench sends them: a drive applies the last RPDO on SYNC.
REQUEST_FRAMES = [*((rpdo_cob_id(1, n), RPDO_DATA) for n in NODES), (SYNC_COB_ID, b"")]
TPDO_FRAMES = [(tpdo_cob_id(1, n), bytes(8)) for n in NODES]


def as_messages(frames: list[tuple[int, bytes]]) -> list[can.Message]:
    return [can.Message(arbitration_id=i, is_extended_id=False, data=d) for i, d in frames]


REQUEST_MESSAGES = as_messages(REQUEST_FRAMES)
TPDO_MESSAGES = as_messages(TPDO_FRAMES)

RAW_PHASES = ("b", "e")  # the bench's hot path: raw frames, no can.Message
PHASES = {
    "a": "seqpacket ping-pong, 16 B",
    "b": "local, send_frames / recv_raw",
    "e": "local, the same, never spinning",
    "c": "local, Message send / recv per frame",
    "d": "Zenoh, send_burst / recv",
}


# -- children ---------------------------------------------------------------------------------


def pong(fd: int) -> None:
    """Child of (a): echo every datagram until the parent closes its end."""
    with socket.socket(fileno=fd) as sock:
        data = sock.recv(len(PAYLOAD))
        while data:
            sock.send(data)
            data = sock.recv(len(PAYLOAD))


def open_bus(phase: str, directory: Path) -> can.BusABC:
    """The bus of a bus phase, the same call in this process and in its responder."""
    if phase == "d":
        endpoint = f"unixsock-stream/{directory / 'zenoh.sock'}"  # the first bus listens
        return can.Bus(interface=INTERFACE, channel="zenoh", carrier="zenoh", endpoint=endpoint)
    # The directory is the channel: one per phase, so that (b)'s and (c)'s frames never meet.
    channel = f"phase-{phase}"
    spin = {"spin": 0.0} if phase == "e" else {}
    return can.Bus(interface=INTERFACE, channel=channel, directory=str(directory / channel), **spin)


def respond(phase: str, directory: Path) -> None:
    """Child of a bus phase: answer each SYNC with the 3 TPDO1s until SIGTERM."""
    # SystemExit out of the blocking receive: the bus leaves its channel properly.
    signal.signal(signal.SIGTERM, lambda _signum, _frame: sys.exit(0))
    with open_bus(phase, directory) as bus:
        print("ready", flush=True)
        if phase in RAW_PHASES:
            while True:
                for can_id, _flags, _data in bus.recv_raw(IDLE_TIMEOUT) or ():
                    if can_id == SYNC_COB_ID:
                        bus.send_frames(TPDO_FRAMES)

        def send_each(msgs: list[can.Message]) -> None:
            for msg in msgs:
                bus.send(msg)

        answer = send_each if phase == "c" else bus.send_burst
        while True:
            msg = bus.recv(IDLE_TIMEOUT)
            if msg is not None and msg.arbitration_id == SYNC_COB_ID:
                answer(TPDO_MESSAGES)


# -- this process's side ----------------------------------------------------------------------


def stop_child(child: subprocess.Popen) -> None:
    if child.poll() is None:
        child.terminate()
    try:
        child.wait(STOP_TIMEOUT)
    except subprocess.TimeoutExpired:
        child.kill()
        child.wait()


def start_baseline(stack: contextlib.ExitStack) -> Callable[[], None]:
    """Phase (a): the pong child on the other end of a socket pair; its cycle."""
    ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    with theirs:
        child = subprocess.Popen(
            [sys.executable, __file__, "--pong", str(theirs.fileno())], pass_fds=[theirs.fileno()]
        )
    stack.callback(stop_child, child)
    stack.enter_context(ours)  # closed first: the child's receive returns b"", it exits
    send, recv, size = ours.send, ours.recv, len(PAYLOAD)

    def cycle() -> None:
        send(PAYLOAD)
        recv(size)

    # A timeout only while warming up (the child may not have started): then plain blocking.
    ours.settimeout(READY_TIMEOUT)
    for _ in range(WARM_UP_CYCLES):
        cycle()
    ours.settimeout(None)
    return cycle


def start_bus_phase(stack: contextlib.ExitStack, phase: str, directory: Path) -> Callable[[], None]:
    """Phases (b) to (d): this process's bus, the responder child; its cycle."""
    bus = stack.enter_context(open_bus(phase, directory))
    child = subprocess.Popen(
        [sys.executable, __file__, "--respond", phase, str(directory)],
        stdout=subprocess.PIPE,
        text=True,
    )
    stack.callback(child.stdout.close)
    stack.callback(stop_child, child)  # before this bus closes (the Zenoh listener is ours)
    if child.stdout.readline().strip() != "ready":
        raise RuntimeError(f"the responder of phase ({phase}) did not start")
    if not bus.wait_for_receivers(READY_TIMEOUT):
        raise RuntimeError(f"the responder of phase ({phase}) never joined the channel")

    cycle = cst_cycle(bus, phase)
    for _ in range(WARM_UP_CYCLES):
        cycle(READY_TIMEOUT)
    return cycle


def cst_cycle(bus: can.BusABC, phase: str) -> Callable[..., None]:
    """One CST cycle of a bus phase: the request, then the 3 TPDO1s, each within `timeout` s."""

    def stopped() -> RuntimeError:
        return RuntimeError(f"the responder of phase ({phase}) stopped answering")

    if phase in RAW_PHASES:

        def raw_cycle(timeout: float = REPLY_TIMEOUT) -> None:
            bus.send_frames(REQUEST_FRAMES)
            received = 0
            while received < len(TPDO_FRAMES):
                frames = bus.recv_raw(timeout)
                if frames is None:
                    raise stopped()
                received += len(frames)

        return raw_cycle

    def send_each() -> None:
        for msg in REQUEST_MESSAGES:
            bus.send(msg)

    send = send_each if phase == "c" else lambda: bus.send_burst(REQUEST_MESSAGES)

    def message_cycle(timeout: float = REPLY_TIMEOUT) -> None:
        send()
        for _ in TPDO_MESSAGES:
            if bus.recv(timeout) is None:
                raise stopped()

    return message_cycle


def cycles_per_second(cycle: Callable[[], None], seconds: float) -> float:
    """Run `cycle` for `seconds` (s) of wall time; cycles/s."""
    count = 0
    start = time.perf_counter()
    end = start + seconds
    now = start
    while now < end:
        cycle()
        count += 1
        now = time.perf_counter()
    return count / (now - start)


def main(rounds: int, phase_seconds: float) -> None:
    rates: dict[str, list[float]] = {phase: [] for phase in PHASES}
    with (
        tempfile.TemporaryDirectory(prefix="rcm-bench-bus-", dir="/tmp") as folder,
        contextlib.ExitStack() as stack,
    ):
        directory = Path(folder)
        cycles = {"a": start_baseline(stack)}
        for phase in list(PHASES)[1:]:
            cycles[phase] = start_bus_phase(stack, phase, directory)
        print(f"{rounds} rounds of {' '.join(PHASES)}, {phase_seconds:g} s per phase", flush=True)
        for _ in range(rounds):
            for phase, cycle in cycles.items():
                rates[phase].append(cycles_per_second(cycle, phase_seconds))
    baseline = rates["a"]
    print(f"\n{'phase':<42}{'cycles/s':>10}{'/ (a)':>8}   rounds (cycles/s)")
    for phase, label in PHASES.items():
        ratio = statistics.median(r / a for r, a in zip(rates[phase], baseline, strict=True))
        rounds_text = " ".join(f"{r:.0f}" for r in rates[phase])
        print(
            f"({phase}) {label:<38}{statistics.median(rates[phase]):>10.0f}{ratio:>8.3f}   "
            f"{rounds_text}"
        )
        if phase == "b":
            verdict = "PASS" if ratio >= TARGET else "MISS"
            print(
                f"    acceptance: (b) / (a) >= {TARGET}: {ratio:.3f} {verdict} (the baseline "
                f"blocks at once; (b) spins up to {DEFAULT_SPIN * 1e6:.0f} µs first, (e) not)"
            )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5, help="interleaved rounds")
    parser.add_argument(
        "--phase-seconds", type=float, default=1.0, help="s each phase runs per round"
    )
    parser.add_argument("--pong", type=int, metavar="FD", help=argparse.SUPPRESS)
    parser.add_argument("--respond", nargs=2, metavar=("PHASE", "DIR"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.pong is not None:
        pong(args.pong)
    elif args.respond:
        respond(args.respond[0], Path(args.respond[1]))
    else:
        main(args.rounds, args.phase_seconds)
