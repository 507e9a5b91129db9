"""The local carrier of ``rcm_virtual`` (docs/architecture.md §4): members that join, leave, die or
stall, its channel directory, python-can's tools, the ``canopen`` library, and the master lock.

python-can semantics on both carriers are in test_transport_virtual_bus.py; here is what is
about the members of a local channel, most of them separate processes
(``carrier_member.py``). No test measures time: each wait has a generous bound that only
catches a hang.
"""

import json
import os
import queue
import re
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import can
import canopen
import pytest

from drivers.transport.local_carrier import ChannelError, MasterLock
from drivers.transport.virtual_bus import VirtualCanBus
from tests.canopen_setup import map_position_velocity_tpdo1

ROOT = Path(__file__).resolve().parents[3]
MEMBER = Path(__file__).with_name("carrier_member.py")
WAIT = 20.0  # s: bound of every wait for another process, a hang check only
PROBE_ID, STOP_ID = 0x200, 0x7FF


# -- helpers ---------------------------------------------------------------------------------


class Process:
    """A Python subprocess whose stdout lines a thread collects (so that it never blocks on a
    full pipe), with its stderr kept for failure messages."""

    def __init__(
        self, arguments: list[str], env: dict[str, str] | None = None, stdin: bool = False
    ) -> None:
        self.popen = subprocess.Popen(
            [sys.executable, *arguments],
            cwd=ROOT,
            text=True,
            env={**os.environ, "PYTHONUNBUFFERED": "1", **(env or {})},
            stdin=subprocess.PIPE if stdin else subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
        )
        self.pid = self.popen.pid
        self._lines: queue.Queue[str | None] = queue.Queue()
        self._stderr: list[str] = []
        threading.Thread(target=self._collect, daemon=True).start()
        threading.Thread(target=lambda: self._stderr.extend(self.popen.stderr), daemon=True).start()

    def _collect(self) -> None:
        for line in self.popen.stdout:
            self._lines.put(line.rstrip("\n"))
        self._lines.put(None)

    def line(self, timeout: float = WAIT) -> str:
        """The next line of its stdout; fails if none comes within ``timeout`` s."""
        try:
            line = self._lines.get(timeout=timeout)
        except queue.Empty:
            pytest.fail(
                f"pid {self.pid}: no output within {timeout} s; stderr: {''.join(self._stderr)}"
            )
        if line is None:
            self._lines.put(None)
            pytest.fail(
                f"pid {self.pid} ended (status {self.popen.wait()}); stderr: "
                f"{''.join(self._stderr)}"
            )
        return line

    def poll_line(self) -> str | None:
        """A line of its stdout if one is there now."""
        try:
            line = self._lines.get_nowait()
        except queue.Empty:
            return None
        if line is None:
            self._lines.put(None)
        return line

    def expect(self, prefix: str, timeout: float = WAIT) -> str:
        """The first line that starts with ``prefix`` (those before it are skipped)."""
        deadline = time.monotonic() + timeout
        while not (line := self.line(max(0.0, deadline - time.monotonic()))).startswith(prefix):
            pass
        return line

    def send(self, text: str) -> None:
        self.popen.stdin.write(text)
        self.popen.stdin.flush()

    def stop(self) -> None:
        if self.popen.poll() is None:
            self.popen.kill()  # SIGKILL ends a stopped process too
        self.popen.wait(WAIT)


class Member(Process):
    """``carrier_member.py member``: a member of channel ``test`` in a separate process."""

    def __init__(self, directory: str) -> None:
        super().__init__([str(MEMBER), "member", f"directory={directory}"])
        _, pid, path = self.line().split()
        assert int(pid) == self.pid
        self.path = Path(path)

    def summary(self) -> dict:
        """What it reports on the stop frame: frame data per id, its bus's stats."""
        return json.loads(self.expect("summary ").split(" ", 1)[1])


@pytest.fixture
def make_bus(make_local_bus: Callable[..., VirtualCanBus]) -> Callable[..., VirtualCanBus]:
    """This module is about the local carrier only: it overrides conftest's fixture of both
    carriers with the local one's."""

    def make(**kwargs: object) -> VirtualCanBus:
        bus = make_local_bus(**kwargs)
        assert bus.carrier == "local"
        return bus

    return make


@pytest.fixture
def spawn() -> Iterator[Callable[..., Process]]:
    """Start processes (``spawn(Member, channel_dir)``, ``spawn(Process, [...])``); all are
    killed at the end of the test."""
    started: list[Process] = []

    def start(kind: type[Process], *args: object, **kwargs: object) -> Process:
        process = kind(*args, **kwargs)
        started.append(process)
        return process

    yield start
    for process in started:
        process.stop()


@pytest.fixture
def runtime_dir(monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """A private ``XDG_RUNTIME_DIR`` (short: socket paths are limited), so that the default
    socket directory is not the user's real one."""
    directory = Path(tempfile.mkdtemp(prefix="rcm-xdg-", dir="/tmp"))
    monkeypatch.setenv("XDG_RUNTIME_DIR", str(directory))
    yield directory
    shutil.rmtree(directory, ignore_errors=True)


def wait_until(
    condition: Callable[[], bool],
    what: str,
    timeout: float = WAIT,
    step: Callable[[], None] | None = None,
    interval: float = 0.005,
) -> None:
    """Poll ``condition`` (doing ``step`` between polls, ``interval`` s apart) until it
    holds; a hang check."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            pytest.fail(f"not within {timeout} s: {what}")
        if step is not None:
            step()
        time.sleep(interval)


def process_state(pid: int) -> str:
    """The kernel's state letter of a process (``T``: stopped)."""
    text = Path(f"/proc/{pid}/stat").read_text()
    return text[text.rindex(")") + 2]


def sigstop(process: Process) -> None:
    """SIGSTOP ``process`` and wait until the kernel has stopped it."""
    os.kill(process.pid, signal.SIGSTOP)
    wait_until(lambda: process_state(process.pid) == "T", f"pid {process.pid} stopped")


def socket_files(directory: str | Path) -> set[Path]:
    return set(Path(directory).glob("*.sock"))


def peers(bus: VirtualCanBus) -> int:
    """Members connected to ``bus`` now."""
    return len(bus._carrier._send_list)


def std(can_id: int, data: bytes = b"") -> can.Message:
    return can.Message(arbitration_id=can_id, is_extended_id=False, data=data)


def counter(n: int) -> bytes:
    return n.to_bytes(4, "little")


def read_frames(
    bus: VirtualCanBus, done: Callable[[list[can.Message]], bool], timeout: float = WAIT
) -> list[can.Message]:
    """Frames read from ``bus`` until ``done(frames)``; fails on a hang."""
    frames: list[can.Message] = []
    deadline = time.monotonic() + timeout
    while not done(frames):
        msg = bus.recv(max(0.0, deadline - time.monotonic()))
        if msg is None:
            pytest.fail(f"nothing more within {timeout} s after {len(frames)} frames")
        frames.append(msg)
    return frames


# -- members joining and leaving -------------------------------------------------------------


@pytest.mark.timeout(60)
def test_a_member_joining_later_receives_every_frame_sent_after_it_joined_from_each_member(
    make_bus,
) -> None:
    first, second = make_bus(), make_bus()
    senders = (first, second)
    limit = 2_000  # frames per sender: fewer than a connection holds, so nothing stalls
    halt = threading.Event()

    def keep_sending(bus: VirtualCanBus) -> None:
        for n in range(limit):
            if halt.is_set():
                return
            bus.send_frames([(0x100, counter(n))])
            time.sleep(0.0002)  # spread the frames over the newcomer's join

    threads = [threading.Thread(target=keep_sending, args=(bus,)) for bus in senders]
    for thread in threads:
        thread.start()
    try:
        wait_until(
            lambda: all(bus.stats.frames_sent >= 100 for bus in senders), "both senders under way"
        )
        newcomer = make_bus()
        joined_at = {bus.sender_id: bus.stats.frames_sent for bus in senders}
        wait_until(
            lambda: all(
                bus.stats.frames_sent >= joined_at[bus.sender_id] + 300
                or bus.stats.frames_sent == limit
                for bus in senders
            ),
            "frames sent after the newcomer joined",
        )
    finally:
        halt.set()
        for thread in threads:
            thread.join(WAIT)
    sent = {bus.sender_id: bus.stats.frames_sent for bus in senders}
    assert all(sent[s] > joined_at[s] for s in sent), "the senders stopped before the join"

    got: dict[int, list[int]] = {s: [] for s in sent}

    def complete(frames: list[can.Message]) -> bool:
        if frames:
            got[frames[-1].sender].append(frames[-1].sequence)
            assert int.from_bytes(frames[-1].data, "little") == frames[-1].sequence
        return all(got[s] and got[s][-1] == sent[s] - 1 for s in sent)

    read_frames(newcomer, complete)
    for sender, sequences in got.items():
        # From its first frame on, each sender's frames came in order and none is missing,
        # and the first came no later than the first frame sent after the join.
        assert sequences == list(range(sequences[0], sent[sender]))
        assert sequences[0] <= joined_at[sender]
    assert newcomer.stats.drops_seen == 0 and newcomer.stats.reorders_seen == 0
    assert newcomer.recv(0.1) is None


def test_a_member_that_shuts_down_is_gone_for_the_others_and_its_socket_file_removed(
    make_bus, channel_dir: str
) -> None:
    first, second, leaving = make_bus(), make_bus(), make_bus()
    assert [peers(bus) for bus in (first, second, leaving)] == [2, 2, 2]
    staying = {first._carrier.path, second._carrier.path}
    assert socket_files(channel_dir) == staying | {leaving._carrier.path}

    leaving.shutdown()

    assert socket_files(channel_dir) == staying

    def send_both() -> None:
        first.send(std(0x101))
        second.send(std(0x102))

    send_both()  # sending goes on without an error
    wait_until(
        lambda: peers(first) == 1 and peers(second) == 1, "the others let it go", step=send_both
    )
    first.send(std(0x181, b"\x01"))
    second.send(std(0x182, b"\x02"))
    assert [
        m.arbitration_id
        for m in read_frames(second, lambda f: bool(f) and f[-1].arbitration_id == 0x181)
    ][-1] == 0x181
    assert [
        m.arbitration_id
        for m in read_frames(first, lambda f: bool(f) and f[-1].arbitration_id == 0x182)
    ][-1] == 0x182
    assert first.stats.frames_undelivered == 0 and second.stats.frames_undelivered == 0


def test_the_default_channel_directory_and_its_parents_have_mode_0700(runtime_dir: Path) -> None:
    bus = can.Bus(interface="rcm_virtual", channel="modes")
    try:
        channel = runtime_dir / "rcm-hil" / "can" / "modes"
        assert bus._carrier.path.parent == channel
        assert stat.S_ISSOCK(bus._carrier.path.stat().st_mode)
        for directory in (channel, channel.parent, channel.parent.parent):
            assert stat.S_IMODE(directory.stat().st_mode) == 0o700, directory
    finally:
        bus.shutdown()


def test_a_channel_directory_open_to_others_is_closed_to_mode_0700(runtime_dir: Path) -> None:
    channel = runtime_dir / "rcm-hil" / "can" / "loose"
    channel.mkdir(parents=True)
    for directory in (channel, channel.parent):
        directory.chmod(0o755)
    bus = can.Bus(interface="rcm_virtual", channel="loose")
    try:
        for directory in (channel, channel.parent):
            assert stat.S_IMODE(directory.stat().st_mode) == 0o700, directory
    finally:
        bus.shutdown()


def test_a_process_that_exits_without_shutting_down_its_bus_leaves_without_an_error(
    channel_dir: str,
) -> None:
    # python-can shuts such a bus down from BusABC.__del__, at interpreter exit.
    script = (
        "import can; bus = can.Bus(interface='rcm_virtual', channel='test', "
        f"directory={channel_dir!r}); print(bus._carrier.path)"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=WAIT
    )
    assert done.returncode == 0
    assert "Traceback" not in done.stderr, done.stderr
    assert not Path(done.stdout.strip()).exists()


def test_a_script_that_raises_with_a_bus_open_exits_with_its_traceback(channel_dir: str) -> None:
    # The carrier's threads are daemons: they never keep an interpreter alive (a hang check).
    script = (
        "import can; bus = can.Bus(interface='rcm_virtual', channel='test', "
        f"directory={channel_dir!r}); bus.send(can.Message(arbitration_id=0x123)); "
        "raise RuntimeError('the script failed')"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=WAIT
    )
    assert done.returncode == 1
    assert "RuntimeError: the script failed" in done.stderr
    assert done.stderr.count("Traceback") == 1, done.stderr


# -- a member that dies ----------------------------------------------------------------------


@pytest.mark.timeout(60)
def test_a_member_killed_with_sigkill_blocks_nobody_and_the_next_joiner_removes_its_file(
    make_bus, channel_dir: str, spawn
) -> None:
    first, second = make_bus(), make_bus()
    victim = spawn(Member, channel_dir)
    assert peers(first) == 2 and peers(second) == 2
    live = {first._carrier.path, second._carrier.path}

    os.kill(victim.pid, signal.SIGKILL)
    assert victim.popen.wait(WAIT) == -signal.SIGKILL
    assert socket_files(channel_dir) == live | {victim.path}  # left behind

    frames = 2_000  # fewer than a connection holds: the reader may read after the loop
    for n in range(frames):
        first.send_frames([(0x100, counter(n))])  # neither raises nor waits on the dead one
    second.send(std(0x102))
    assert first.stats.frames_sent == frames
    assert first.stats.frames_undelivered == 0  # let go, not counted as stalled
    assert peers(first) == 1
    got = read_frames(second, lambda f: len(f) == frames)
    assert [int.from_bytes(m.data, "little") for m in got] == list(range(frames))
    assert first.recv(WAIT).arbitration_id == 0x102
    wait_until(lambda: peers(second) == 1, "the other member lets it go")

    newcomer = make_bus()

    assert socket_files(channel_dir) == live | {newcomer._carrier.path}
    assert peers(newcomer) == 2
    first.send(std(0x181))
    assert newcomer.recv(WAIT).arbitration_id == 0x181


@pytest.mark.timeout(60)
def test_a_member_joining_while_another_is_stopped_reaches_it_once_it_resumes(
    make_bus, channel_dir: str, spawn
) -> None:
    sleeper = spawn(Member, channel_dir)
    sigstop(sleeper)

    newcomer = make_bus()

    assert sleeper.path in socket_files(channel_dir)  # a live member's file stays
    os.kill(sleeper.pid, signal.SIGCONT)
    # It reads again, and what the newcomer sends reaches it.
    wait_until(
        lambda: sleeper.poll_line() == "probe",
        "the resumed member hears the newcomer",
        timeout=10.0,
        step=lambda: newcomer.send(std(PROBE_ID)),
    )
    newcomer.send(std(STOP_ID))
    summary = sleeper.summary()
    assert summary["frames"][hex(PROBE_ID)] and summary["drops_seen"] == 0


@pytest.mark.timeout(60)
def test_members_joining_together_while_two_others_are_stopped_all_join(
    make_bus, channel_dir: str, spawn
) -> None:
    sleepers = [spawn(Member, channel_dir) for _ in range(2)]
    for sleeper in sleepers:
        sigstop(sleeper)
    joined: dict[int, object] = {}

    def join(index: int) -> None:
        try:
            joined[index] = make_bus()
        except Exception as exc:  # reported by the assertion below
            joined[index] = exc

    threads = [threading.Thread(target=join, args=(index,)) for index in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(WAIT)
    assert all(isinstance(bus, VirtualCanBus) for bus in joined.values()), joined
    assert [peers(bus) for bus in joined.values()] == [3, 3]


# -- a member that stalls --------------------------------------------------------------------


@pytest.mark.timeout(120)
def test_a_stalled_member_costs_only_its_own_frames_counted_on_both_sides(
    make_bus, channel_dir: str, spawn, caplog: pytest.LogCaptureFixture
) -> None:
    sender = make_bus()
    stalled, reader = spawn(Member, channel_dir), spawn(Member, channel_dir)
    assert peers(sender) == 2
    sigstop(stalled)
    bursts, after = 10_000, 200  # 20,000 frames: several times what a connection holds

    with caplog.at_level("WARNING", logger="drivers.transport.local_carrier"):
        for n in range(bursts):
            sender.send_frames([(0x100, counter(2 * n)), (0x100, counter(2 * n + 1))])
        assert sender.stats.frames_sent == 2 * bursts  # the sender's loop went through
        waits = [r.getMessage() for r in caplog.records if "has not read for" in r.getMessage()]
        # One bounded wait for the member that does not read, then no more; none for the
        # member that reads.
        assert len(waits) == 1 and f"pid {stalled.pid} " in waits[0]
        assert sender._carrier.stalled == (stalled.pid,)
        assert sender.stats.frames_undelivered > 0

        os.kill(stalled.pid, signal.SIGCONT)
        wait_until(
            lambda: stalled.poll_line() == "probe",
            "the resumed member reads",
            step=lambda: sender.send_frames([(PROBE_ID, b"")]),
        )
        assert sender._carrier.stalled == ()
        for n in range(after):
            sender.send_frames([(0x300, counter(n))])
        sender.send_frames([(STOP_ID, b"")])

    resumed, steady = stalled.summary(), reader.summary()
    assert steady["drops_seen"] == 0 and steady["reorders_seen"] == 0
    assert steady["frames"]["0x100"] == list(range(2 * bursts))
    assert steady["frames"]["0x300"] == list(range(after))
    kept = resumed["frames"]["0x100"]
    assert 0 < len(kept) < 2 * bursts and kept == list(range(len(kept)))
    assert resumed["drops_seen"] > 0  # it saw the gap
    assert resumed["drops_seen"] == sender.stats.frames_undelivered  # the same frames
    assert resumed["frames"]["0x300"] == list(range(after))


# -- python-can's tools and canopen ----------------------------------------------------------

_PRINTED = re.compile(  # python-can's Message.__str__, e.g. "... ID: 185 S Rx DL: 1 37 '7'"
    r"ID:\s*(?P<id>[0-9a-f]+)\s+(?P<format>[SX])\s+Rx\s+(?P<flags>.*?)DL:\s*(?P<dlc>\d+)"
    r"(?P<data>(?:\s+[0-9a-f]{2})*)(?:\s+'.*')?(?:\s+Channel: \S+)?\s*$"
)


def printed_frame(line: str) -> tuple[int, bool, bool, int, bytes]:
    """(id, extended, remote, dlc, data) of a frame as ``can.Printer`` prints it."""
    match = _PRINTED.search(line)
    assert match, line
    return (
        int(match["id"], 16),
        match["format"] == "X",
        "R" in match["flags"].split(),
        int(match["dlc"]),
        bytes.fromhex(match["data"]),
    )


def logger_command(channel_dir: str, *more: str) -> list[str]:
    return [
        "-m",
        "can.logger",
        "-i",
        "rcm_virtual",
        "-c",
        "test",
        "--bus-kwargs",
        f"directory={channel_dir}",
        *more,
    ]


@pytest.mark.timeout(60)
def test_can_logger_prints_the_frames_a_bus_sends(make_bus, channel_dir: str, spawn) -> None:
    logger = spawn(Process, logger_command(channel_dir))
    logger.expect("Connected to VirtualCanBus")  # printed once its bus has joined
    bus = make_bus()
    sent = [
        std(0x185, b"\x01\x02\x03\x04\x05\x06\x07\x08"),
        can.Message(arbitration_id=0x1ABCDEF0, is_extended_id=True, data=b"\xaa"),
        can.Message(arbitration_id=0x605, is_extended_id=False, is_remote_frame=True, dlc=8),
        std(0x080),
    ]
    for msg in sent:
        bus.send(msg)
    printed = [printed_frame(logger.expect("Timestamp:")) for _ in sent]
    assert printed == [
        (0x185, False, False, 8, b"\x01\x02\x03\x04\x05\x06\x07\x08"),
        (0x1ABCDEF0, True, False, 1, b"\xaa"),
        (0x605, False, True, 8, b""),
        (0x080, False, False, 0, b""),
    ]
    logger.popen.send_signal(signal.SIGINT)
    assert logger.popen.wait(WAIT) == 0


def replay_frames(count: int) -> list[can.Message]:
    """``count`` different data frames, standard and extended, every length."""
    frames = []
    for i in range(count):
        extended = i % 7 == 3
        frames.append(
            can.Message(
                timestamp=i * 1e-4,
                arbitration_id=(0x100000 + i) if extended else 0x100 + i % 0x600,
                is_extended_id=extended,
                data=i.to_bytes(8, "little")[: i % 9],
            )
        )
    return frames


@pytest.mark.timeout(300)
def test_can_player_of_a_30000_frame_log_at_full_speed_reaches_can_logger_whole(
    channel_dir: str, tmp_path: Path, spawn
) -> None:
    # 30,000 one-frame payloads: eleven times the ~2,700 a receiver's connection holds.
    frames = replay_frames(30_000)
    log = tmp_path / "replay.asc"
    with can.ASCWriter(log) as writer:
        for msg in frames:
            writer.on_message_received(msg)
    # The logger prints each frame to a regular file, unbuffered: what it has received can be
    # counted while it runs, and nothing downstream of it can hold it up.
    printed = tmp_path / "logger.out"
    with open(printed, "w") as out:
        logger = subprocess.Popen(
            [sys.executable, *logger_command(channel_dir)],
            cwd=ROOT,
            env={**os.environ, "PYTHONUNBUFFERED": "1"},
            stdout=out,
            stderr=subprocess.PIPE,
            text=True,
        )
    try:
        wait_until(lambda: "Connected to VirtualCanBus" in printed.read_text(), "the logger joined")
        player = subprocess.run(
            [
                sys.executable,
                "-m",
                "can.player",
                "-i",
                "rcm_virtual",
                "-c",
                "test",
                "--bus-kwargs",
                f"directory={channel_dir}",
                "--ignore-timestamps",
                "-g",
                "0",
                str(log),
            ],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=240,
        )
        assert player.returncode == 0, player.stderr

        def frame_lines() -> list[str]:
            return [
                line for line in printed.read_text().splitlines() if line.startswith("Timestamp:")
            ]

        wait_until(
            lambda: printed.read_text().count("Timestamp:") >= len(frames),
            "every frame printed",
            timeout=120.0,
            interval=0.25,
        )
        logger.send_signal(signal.SIGINT)
        assert logger.wait(WAIT) == 0, logger.stderr.read()
    finally:
        if logger.poll() is None:
            logger.kill()
            logger.wait()
    assert [printed_frame(line) for line in frame_lines()] == [
        (m.arbitration_id, m.is_extended_id, False, m.dlc, bytes(m.data)) for m in frames
    ]


NODE = 5


@pytest.mark.timeout(60)
def test_canopen_master_reads_starts_and_syncs_the_emulator_on_the_local_carrier(
    runtime_dir: Path, spawn
) -> None:
    # --mode auto and no endpoint: the emulator's bus is on the local carrier, in the default
    # directory of the (private) runtime directory.
    emulator = spawn(
        Process,
        [
            "-m",
            "plant_emulator.runner",
            "--channel",
            "acceptance",
            "--mode",
            "auto",
            "--clock",
            "realtime",
        ],
        env={"XDG_RUNTIME_DIR": str(runtime_dir)},
    )
    assert "emulator ready" in emulator.line()
    channel = runtime_dir / "rcm-hil" / "can" / "acceptance"
    assert [p.name.split("-")[0] for p in socket_files(channel)] == [str(emulator.pid)]

    network = canopen.Network()
    network.connect(interface="rcm_virtual", channel="acceptance")
    try:
        assert network.bus.carrier == "local"
        node = canopen.RemoteNode(NODE, canopen.ObjectDictionary())
        network.add_node(node)
        node.sdo.RESPONSE_TIMEOUT = 2.0
        # Joined when connect() returned: the first request is answered, no retry needed.
        assert int.from_bytes(node.sdo.upload(0x1000, 0), "little") == 0x00020192
        assert node.sdo.upload(0x1008, 0).decode() == "RCM-HIL emulated CiA 402 drive, joint 5"

        map_position_velocity_tpdo1(node)  # heartbeat every 20 ms too
        received: queue.Queue[bytes] = queue.Queue()
        network.subscribe(0x185, lambda _id, data, _ts: received.put(bytes(data)))

        node.nmt.state = "OPERATIONAL"
        node.nmt.wait_for_heartbeat(timeout=5.0)
        assert node.nmt.state == "OPERATIONAL"
        network.sync.transmit()
        tpdo = received.get(timeout=WAIT)
        assert len(tpdo) == 8 and int.from_bytes(tpdo[4:], "little", signed=True) == 0
    finally:
        network.disconnect()


# -- the master lock -------------------------------------------------------------------------


def lock_holder(channel_dir: str, spawn) -> Process:
    holder = spawn(Process, [str(MEMBER), "lock", channel_dir], stdin=True)
    assert holder.line() == f"locked {holder.pid}"
    return holder


def assert_this_process_can_take_the_lock(channel_dir: str) -> None:
    """The lock is free: this process takes it, a second master (here: itself) is refused
    naming this process, and it is released again."""
    lock = MasterLock("test", directory=channel_dir)
    try:
        with pytest.raises(ChannelError, match=rf"\(pid {os.getpid()}\)"):
            MasterLock("test", directory=channel_dir)
    finally:
        lock.close()


def test_a_second_master_on_a_channel_is_refused_naming_the_holders_pid(
    channel_dir: str, spawn
) -> None:
    holder = lock_holder(channel_dir, spawn)
    with pytest.raises(ChannelError, match=rf"'test' already has a master \(pid {holder.pid}\)"):
        MasterLock("test", directory=channel_dir)


def test_the_master_lock_is_released_by_close(channel_dir: str, spawn) -> None:
    holder = lock_holder(channel_dir, spawn)
    holder.send("close\n")
    assert holder.line() == "released"
    assert_this_process_can_take_the_lock(channel_dir)
    MasterLock("test", directory=channel_dir).close()


def test_the_master_lock_is_released_when_its_process_dies(channel_dir: str, spawn) -> None:
    holder = lock_holder(channel_dir, spawn)
    os.kill(holder.pid, signal.SIGKILL)
    assert holder.popen.wait(WAIT) == -signal.SIGKILL
    assert_this_process_can_take_the_lock(channel_dir)
