"""A recording's master frames back onto a CAN bus, open loop: what the controller sent (NMT,
SDO, heartbeat, RPDOs, SYNC), burst by burst as it sent them, whatever the drives answer.

The master is the sender of the recording's NMT and SYNC frames (on a real bus, whose tap gives
every frame one sender, its frames are told by their COB-IDs); its frames are taken in its own
send order (their sequence numbers) and grouped into its bursts (one send time each). A
burst with RPDO1s or a SYNC is a cycle of the control loop. Two ways to pace them:

- lockstep (a lockstep recording onto the bench's virtual bus, where a lockstep emulator
  answers): each cycle goes out as one burst with its cycle marker, and the next only once the
  emulator's marker says it has answered it (``drivers.master.network.DriveNetwork.cycle``'s
  handshake), so that the emulator steps exactly as in the original run; the bursts between
  cycles (the boot's NMT and SDO) go out as they come, answered at once;
- timed (any other case): each burst at the time it was sent in the original run after the
  first one (its ``publish_time``), scaled by 1/rate, without markers.

On hardware every RPDO1's target torque is held to a safe limit
(:mod:`rcm_hil.replay.torque_limit`).
"""

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import orjson

from drivers.codec.frame import FUNCTION_CODE_MASK, NODE_ID_MASK, Frame
from drivers.codec.nmt import HEARTBEAT_BASE, NMT_COB_ID
from drivers.codec.pdo import RPDO_BASES
from drivers.codec.sdo import SDO_REQUEST_BASE
from drivers.codec.sync import SYNC_COB_ID
from drivers.master.network import MasterConfig
from drivers.transport.can_port import CanPort, CycleMarker
from rcm_hil.replay.errors import ReplayError
from rcm_hil.replay.pacing import Pacer
from rcm_hil.replay.source import Recorded
from rcm_hil.replay.torque_limit import is_rpdo1, limit_torque
from rcm_hil.telemetry import keys

_WAIT_SLICE = 0.1  # s: the longest single receive while a cycle waits for its marker


@dataclass(frozen=True, slots=True)
class MasterBurst:
    """One burst the master sent: ``due`` ns after the first one (its send time in the original
    run), its frames, and whether it is a control cycle."""

    due: int
    frames: tuple[Frame, ...]
    cycle: bool


@dataclass(frozen=True, slots=True)
class MasterFrames:
    """The master's bursts in a bench-time window, and the frames of its that a CAN port cannot
    send (29-bit, remote, error frames), left out."""

    bursts: tuple[MasterBurst, ...]
    skipped: int


def master_frames(
    messages: Iterable[Recorded], start: float = 0.0, end: float = float("inf")
) -> MasterFrames:
    """The master's bursts among the recorded messages, at bench times ``start`` … ``end`` (s).

    :raises ValueError: the recording holds no frame of a master (no NMT, no SYNC).
    """
    frames = [
        (message.publish_time, orjson.loads(message.data))
        for message in messages
        if message.topic == keys.CAN.channel
    ]
    master = next(
        (
            frame["sender"]
            for _, frame in frames
            if frame["id"] in (NMT_COB_ID, SYNC_COB_ID) and not frame["error"]
        ),
        None,
    )
    if master is None:
        raise ValueError("its /can/frames hold no master's frame (no NMT, no SYNC)")
    # On the virtual bus each member has its sender id; a real bus's tap gives every frame
    # its own (TAP_SENDER): there the COB-IDs tell the master's frames.
    tapped = any(
        frame["sender"] == master and not _sent_by_master(frame["id"])
        for _, frame in frames
        if not frame["error"]
    )
    mine = sorted(
        (
            (frame["seq"], sent, frame)
            for sent, frame in frames
            if frame["sender"] == master
            and start <= frame["t"] <= end
            and (not tapped or _sent_by_master(frame["id"]))
        ),
        key=lambda item: item[0],
    )
    bursts: list[MasterBurst] = []
    group: list[Frame] = []
    skipped = 0
    first = last_sent = None
    for _, sent, frame in mine:
        if sent != last_sent and group:
            bursts.append(_burst(last_sent - first, group))
            group = []
        if first is None:
            first = sent
        last_sent = sent
        if frame["extended"] or frame["remote"] or frame["error"]:
            skipped += 1
            continue
        group.append(Frame(frame["id"], bytes.fromhex(frame["data"])))
    if group:
        bursts.append(_burst(last_sent - first, group))
    return MasterFrames(tuple(bursts), skipped)


_MASTER_IDS = frozenset((NMT_COB_ID, SYNC_COB_ID, HEARTBEAT_BASE + MasterConfig().node))
# The function codes (id & 0x780) of what a master sends to a node: RPDO1–4, SDO requests.
# The drives' TPDOs sit between the RPDOs (0x281 TPDO2 …), so a range of ids would take them.
_MASTER_TO_NODE = frozenset((*RPDO_BASES, SDO_REQUEST_BASE))


def _sent_by_master(can_id: int) -> bool:
    """Whether a master sends on ``can_id`` (CiA 301's predefined connection set): NMT, SYNC,
    RPDOs, SDO requests and its own heartbeat (the default master node's)."""
    return can_id in _MASTER_IDS or (
        can_id & FUNCTION_CODE_MASK in _MASTER_TO_NODE and can_id & NODE_ID_MASK != 0
    )


def _burst(due: int, frames: list[Frame]) -> MasterBurst:
    cycle = any(f.can_id == SYNC_COB_ID or is_rpdo1(f) for f in frames)
    return MasterBurst(due, tuple(frames), cycle)


@dataclass(frozen=True, slots=True)
class BusReplayReport:
    """What a bus replay sent: frames, bursts, control cycles, RPDO1 frames whose torque was
    held to the limit, and whether it went to the end (not stopped)."""

    frames: int
    bursts: int
    cycles: int
    clamped: int
    finished: bool


class BusPlayer:
    """Sends master bursts on ``port``: with cycle markers and the emulator's answer awaited
    (``lockstep``), or on ``pacer``'s timeline; with ``torque_limit`` (‰), every RPDO1's
    target torque held to ± that. ``marker_timeout`` (s) is only a hang check."""

    def __init__(
        self,
        port: CanPort,
        *,
        lockstep: bool,
        torque_limit: int | None = None,
        marker_timeout: float = 5.0,
    ) -> None:
        self.port = port
        self.lockstep = lockstep
        self.torque_limit = torque_limit
        self.marker_timeout = marker_timeout
        self._marker = 0  # the newest marker received

    def play(
        self, bursts: Iterable[MasterBurst], pacer: Pacer, stopped: Callable[[], bool]
    ) -> BusReplayReport:
        """Send ``bursts`` in order until done or ``stopped()``.

        :raises ReplayError: lockstep, and no emulator's marker came within the hang check.
        """
        frames_sent = bursts_sent = cycles = clamped = 0
        finished = True
        limit = self.torque_limit
        for burst in bursts:
            if not self.lockstep:
                pacer.wait(burst.due)
            if stopped():
                finished = False
                break
            frames = burst.frames
            if limit is not None:
                held = [limit_torque(frame, limit) for frame in frames]
                frames = tuple(frame for frame, _ in held)
                clamped += sum(changed for _, changed in held)
            marker = 0
            if burst.cycle:
                cycles += 1
                marker = cycles if self.lockstep else 0
            self.port.send_many(frames, marker)
            frames_sent += len(frames)
            bursts_sent += 1
            if marker:
                self._await_marker(cycles)
            else:
                self._drain()
        return BusReplayReport(frames_sent, bursts_sent, cycles, clamped, finished)

    def _drain(self) -> None:
        """Take in what the bus holds (the drives' answers), so that nobody waits on us."""
        while self.port.recv(0.0) is not None:
            pass

    def _await_marker(self, cycle: int) -> None:
        deadline = time.monotonic() + self.marker_timeout
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise ReplayError(
                    f"no cycle marker answered cycle {cycle} within "
                    f"{self.marker_timeout:g} s: is a lockstep emulator "
                    f"(`rcm-hil emulate --clock lockstep`) on the channel?"
                )
            item = self.port.recv(min(remaining, _WAIT_SLICE))
            if isinstance(item, CycleMarker) and item.syncs > self._marker:
                self._marker = item.syncs
                return
