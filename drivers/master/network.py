"""The drives on one bus: boot them all, then run one SYNC/RPDO/TPDO exchange per cycle.

`cycle()` runs at 1 kHz, so it does no allocation it can avoid beyond the result: one burst of
the RPDOs and SYNC, then a receive loop that dispatches each frame by COB-ID through one dict
lookup until every TPDO1 is in or the deadline passes. Values stay in wire units (increments, ‰,
the drive's velocity unit); converting to SI is the bench's transmission module's job.
"""

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from bench_common.config_fields import field_doc
from drivers.cia402.states import PowerState
from drivers.codec.emcy import EMCY_BASE, decode_emcy
from drivers.codec.frame import Frame, FrameError
from drivers.codec.nmt import HEARTBEAT_BASE, decode_heartbeat
from drivers.codec.sync import SYNC_COB_ID, encode_sync
from drivers.master.drive import Cia402Drive, DriveConfig, Identity, Target
from drivers.master.errors import BootError
from drivers.master.events import (
    BadFrame,
    BootTimeout,
    BusErrorSeen,
    EmcyReceived,
    FaultInjected,
    NetworkEvent,
)
from drivers.master.heartbeat import HeartbeatConsumer, HeartbeatProducer
from drivers.master.homing import home_all
from drivers.master.nmt_master import NmtMaster
from drivers.master.sdo_client import SdoClient
from drivers.transport.can_port import BusError, CanPort, CycleMarker

_SYNC = encode_sync()

_WAIT_SLICE = 0.1  # s: the longest single receive while a cycle waits


@dataclass(frozen=True, slots=True)
class MasterConfig:
    """The master's own settings."""

    node: int = field(default=1, metadata=field_doc("master's node id in its heartbeat", 1, 127))
    heartbeat_period_ms: int = field(
        default=100, metadata=field_doc("master's heartbeat period, ms", 1, 65535)
    )


@dataclass(frozen=True, slots=True)
class DriveSample:
    """One drive after a cycle, in wire units; the latest value received per COB-ID.

    `fresh`: its TPDO1 of this cycle came by the deadline; `misses`: consecutive cycles in
    which no TPDO1 came at all (neither by the deadline nor late, for the previous SYNC).
    """

    node: int
    position: int  # increments (0x6064)
    velocity: int  # drive velocity unit (0x606C)
    torque: int  # ‰ of rated torque (0x6077)
    statusword: int | None  # 0x6041; None before the first
    state: PowerState | None
    controlword: int  # sent this cycle
    fresh: bool
    misses: int


@dataclass(frozen=True, slots=True)
class CycleResult:
    """What one cycle brought: per drive samples (configuration order), which nodes missed the
    deadline, which delivered the previous cycle's TPDO1 after it, and the events in between."""

    index: int  # 1 for the first cycle
    sync_time: float  # monotonic s the burst was sent
    latency: float | None  # s from the burst to the last TPDO1; None when one is missing
    samples: tuple[DriveSample, ...]
    missing: tuple[int, ...]
    late: tuple[int, ...]
    events: tuple[NetworkEvent, ...]


class _Node:
    """The mutable per-drive bookkeeping of the receive path."""

    __slots__ = ("consumer", "drive", "fresh", "late", "misses", "position", "torque", "velocity")

    def __init__(self, drive: Cia402Drive) -> None:
        cfg = drive.config
        self.drive = drive
        self.consumer = HeartbeatConsumer(
            drive.node, cfg.boot_timeout_s, cfg.profile.heartbeat.timeout_ms / 1e3
        )
        self.position = 0
        self.velocity = 0
        self.torque = 0
        self.fresh = False
        self.late = False
        self.misses = 0


POSITION_DEMAND_EVERY = 10  # cycles between two position demands (RPDO2) of one drive


class DriveNetwork:
    """The bench's drives on one port (which it owns and closes).

    `period` (s) is the cycle period; `deadline` (s after the burst) bounds the wait for the
    TPDO1s: a fraction of the period in realtime, a generous wall-clock bound in lockstep.

    Drives that close each cycle with a cycle marker (the bench's lockstep emulator,
    docs/architecture.md §7) are waited for until their marker, whatever the wall clock says
    (`deadline` is then only a hang check): a TPDO1 not in by the marker is missing, identically in
    every run.

    `bench_time` (lockstep): heartbeats count cycles, not seconds of wall time. The drives'
    heartbeats are watched against cycle count × period, and the master's own heartbeat goes
    with the cycle's burst every heartbeat period instead of from a thread: in lockstep no time
    passes between cycles. The boot keeps its wall-clock timeouts.

    `periodic_sync`: the bus sends the SYNC by itself every period (`CanPort.send_periodic`:
    the kernel's broadcast manager on SocketCAN), from the first cycle on, and the port hands
    the master the SYNC frames it sends (`periodic_echo_options`); a cycle sends its RPDOs and
    then waits for the next SYNC it sees, instead of sending one: the bus's clock paces the
    loop. `sync_times` holds the monotonic time each SYNC was seen.
    """

    def __init__(
        self,
        port: CanPort,
        configs: Sequence[DriveConfig],
        period: float,
        *,
        deadline: float | None = None,
        master: MasterConfig = MasterConfig(),
        bench_time: bool = False,
        periodic_sync: bool = False,
    ) -> None:
        nodes = [c.node for c in configs]
        if len(set(nodes)) != len(nodes) or master.node in nodes:
            raise ValueError(f"node ids must be distinct (drives {nodes}, master {master.node})")
        if period <= 0:
            raise ValueError(f"cycle period {period} s must be positive")
        self.port = port
        self.period = period
        self.deadline = 0.5 * period if deadline is None else deadline
        self.master = master
        self.drives = tuple(Cia402Drive(c) for c in configs)
        self.nmt = NmtMaster(port)
        self.heartbeat = HeartbeatProducer(port, master.node, master.heartbeat_period_ms / 1e3)
        self.bench_time = bench_time
        self.periodic_sync = periodic_sync
        self.sync_times: list[float] = []  # periodic SYNC: monotonic s each was seen
        self._sync_started = False
        self._synced = 0  # periodic SYNC: how many had been seen at the current cycle's
        self._beat_every = max(1, round(master.heartbeat_period_ms / 1e3 / period))
        # Events of the cycles the network runs itself (boot, enable, waiting stops).
        self.log: list[NetworkEvent] = []
        self.bad_frames = 0
        self.foreign_frames = 0  # frames on no COB-ID of ours, ignored
        self._nodes = tuple(_Node(d) for d in self.drives)
        self._events: list[NetworkEvent] = []
        self._collecting = False
        self._outstanding = 0
        self._index = 0
        self._marker = 0  # the newest cycle marker's SYNC count; 0: the drives send none
        self._gone = False  # give_up() was called
        self._closed = False  # the marker of the cycle being collected came
        self._handlers: dict[int, Callable[[Frame, float], None]] = {}
        for node in self._nodes:
            n = node.drive.node
            self._handlers[node.drive.tpdo1_cob_id] = self._tpdo1_handler(node)
            self._handlers[node.drive.tpdo2_cob_id] = self._tpdo2_handler(node)
            self._handlers[HEARTBEAT_BASE + n] = self._heartbeat_handler(node)
            self._handlers[EMCY_BASE + n] = self._on_emcy
        if periodic_sync:
            self._handlers[SYNC_COB_ID] = self._on_sync

    # --- boot ------------------------------------------------------------------------------

    def boot(self) -> tuple[Identity, ...]:
        """Boot every drive (docs/architecture.md §3) and enable them; the identities in
        configuration order.

        NMT reset communication → boot-ups (each within its boot timeout) → SDO set-up of each
        drive → NMT start → homing of the drives referenced in homing mode (homing.py) →
        0x06 → 0x07 → 0x0F confirmed by the statusword. A failure raises BootError naming
        node, object and reason; no drive is enabled then (a drive enabled before another
        failed to enable is disabled again)."""
        if not self.bench_time:
            self.heartbeat.start()
        now = time.monotonic()
        for node in self._nodes:
            node.consumer.expect_boot(now)
            self.nmt.reset_communication(node.drive.node)
        self._await_boot_ups()
        identities = []
        for drive in self.drives:
            identities.append(drive.configure(self.sdo(drive), self.master.node))
        for drive in self.drives:
            self.nmt.start(drive.node)
        for drive in self.drives:
            self._events.extend(drive.read_statusword(self.sdo(drive), self._now()))
        home_all(self, max(d.config.enable_timeout_s for d in self.drives))
        self.enable()
        return tuple(identities)

    def sdo(self, drive: Cia402Drive) -> SdoClient:
        """An SDO client of `drive` on this network's port (between cycles only)."""
        return SdoClient(self.port, drive.node, self._dispatch, drive.config.sdo_timeout_s)

    def _await_boot_ups(self) -> None:
        while not all(n.consumer.booted for n in self._nodes):
            item = self.port.recv(0.01)
            if item is not None:
                self._dispatch(item)
            now = time.monotonic()
            for node in self._nodes:
                event = node.consumer.check(now)
                if isinstance(event, BootTimeout):
                    self._events.append(event)
                    raise BootError(node.drive.node, f"no boot-up within {event.timeout:g} s")

    def enable(self) -> None:
        """Request operation enabled on every drive and cycle (zero torque, paced at the period)
        until the statusword of each confirms it, its brake (if any) open; BootError (all
        disabled) if one does not."""
        for drive in self.drives:
            drive.request_enable()
        zero = (0,) * len(self.drives)
        start = time.monotonic()
        cycles = 0
        while not all(d.ready for d in self.drives):
            self.log.extend(self.cycle(zero).events)
            cycles += 1
            elapsed = time.monotonic() - start
            for drive in self.drives:
                failed = drive.target is not Target.ENABLED
                if failed or (not drive.ready and elapsed > drive.config.enable_timeout_s):
                    self.disable_all(wait=max(d.config.enable_timeout_s for d in self.drives))
                    state = drive.state.value if drive.state else "unknown"
                    why = "fault" if failed else f"no confirmation within {elapsed:.2f} s"
                    if drive.enabled and not failed:
                        why += " (its brake still reported closed, statusword bit 14)"
                    raise BootError(
                        drive.node,
                        f"enable failed ({why}): state {state}, statusword "
                        f"0x{drive.statusword or 0:04X}, "
                        f"last controlword 0x{drive.controlword:04X}",
                    )
            self._pace(start, cycles)

    def _pace(self, start: float, cycles: int) -> None:
        # The network's own cycles (enable, settle) run at the cycle rate, as the bench's would
        # (on the periodic SYNC each waits for its SYNC already).
        if self.periodic_sync:
            return
        delay = start + cycles * self.period - time.monotonic()
        if delay > 0:
            time.sleep(delay)

    # --- the cycle -------------------------------------------------------------------------

    def _now(self) -> float:
        """The drives' time, s: cycles × period with `bench_time`, else the monotonic clock."""
        return self._index * self.period if self.bench_time else time.monotonic()

    def cycle(self, torques: Sequence[int], demands: Sequence[int] | None = None) -> CycleResult:
        """One exchange: the RPDOs (controlword, target torque ‰ per drive) and SYNC in one burst,
        then the TPDOs until every TPDO1 is in or the deadline passes.

        `demands`: where each joint should be at this SYNC, encoder counts (None: where it
        was, as in the network's own cycles). A drive with a following-error window gets its
        demand (RPDO2) every POSITION_DEMAND_EVERY cycles, one drive a cycle, so that no cycle
        carries more than one extra frame."""
        if len(torques) != len(self._nodes):
            raise ValueError(f"{len(torques)} torques for {len(self._nodes)} drives")
        self._index += 1
        nodes = self._nodes
        for node in nodes:
            node.late = False
        if not self._marker:  # with markers a cycle's frames are those before its marker
            self._drain()  # what came after the previous deadline: late samples, events
        frames = [node.drive.rpdo(t) for node, t in zip(nodes, torques, strict=True)]
        slot = self._index % POSITION_DEMAND_EVERY
        if slot < len(nodes) and nodes[slot].drive.config.following_error_window is not None:
            node = nodes[slot]
            frames.append(
                node.drive.position_demand(node.position if demands is None else demands[slot])
            )
        if self.bench_time and self._index % self._beat_every == 0:
            frames.insert(0, self.heartbeat.frame)
            self.heartbeat.sent += 1
        if not self.periodic_sync:
            frames.append(_SYNC)
        for node in nodes:
            node.fresh = False
        self._outstanding = len(nodes)
        sync_time = time.monotonic()
        refused = self.port.send_failures
        # In bench time the burst carries the cycle's marker: a lockstep emulator answers at
        # it, and passes the cycle even when a fault lost the SYNC (docs/architecture.md §7).
        self.port.send_many(frames, self._index if self.bench_time else 0)
        for fault in self.port.take_injected():
            self._events.append(FaultInjected(fault, self._index, sync_time))
        if self.periodic_sync:  # the drives apply the RPDOs at the next SYNC and answer it
            sync_time = self._await_sync()
        # A burst the bus refused (bus-off) was not sent: nothing will answer it; what is
        # queued (the bus's own error frame) is this cycle's.
        latency = None
        if self.port.send_failures == refused:
            latency = self._collect(sync_time)
        else:
            self._drain()
        now = self._now()
        samples = []
        for node in nodes:
            # A late TPDO1 (the previous SYNC's, taken in before this burst) is no loss: only
            # cycles in which none came at all count towards a stop.
            node.misses = 0 if node.fresh or node.late else node.misses + 1
            event = node.consumer.check(now)
            if event is not None:
                self._events.append(event)
            drive = node.drive
            samples.append(
                DriveSample(
                    drive.node,
                    node.position,
                    node.velocity,
                    node.torque,
                    drive.statusword,
                    drive.state,
                    drive.controlword,
                    node.fresh,
                    node.misses,
                )
            )
        events, self._events = tuple(self._events), []
        return CycleResult(
            self._index,
            sync_time,
            latency,
            tuple(samples),
            tuple(n.drive.node for n in nodes if not n.fresh),
            tuple(n.drive.node for n in nodes if n.late),
            events,
        )

    def _collect(self, sync_time: float) -> float | None:
        """Receive until every TPDO1 is in (then also what is already queued, e.g. the TPDO2s
        of the same bursts) or, with drives that send cycle markers, until the cycle's marker,
        or the deadline passes; the latency to the last TPDO1 or None. With markers what the
        drives send after the marker (what their timers do once the period has passed: a
        statusword once a brake has closed) is the next cycle's, read in its collection: never
        whichever of it happened to be in already, which would make a lockstep run depend on
        the machine's speed."""
        deadline = sync_time + self.deadline
        recv, dispatch = self.port.recv, self._dispatch
        marked = self._marker > 0
        latency = None
        self._collecting = True
        self._closed = False
        try:
            # With markers the marker alone closes the cycle: a TPDO1 not in by then is
            # missing (dropped, delayed), identically in every run.
            while not self._closed if marked else self._outstanding:
                remaining = deadline - time.monotonic()
                if remaining <= 0 or self._gone:
                    return latency
                # In slices: a long wait (lockstep's hang check) ends soon after `give_up`.
                item = recv(min(remaining, _WAIT_SLICE))
                if item is not None:
                    dispatch(item)
                if latency is None and not self._outstanding:
                    latency = time.monotonic() - sync_time
            if not marked:
                self._drain()
        finally:
            self._collecting = False
        return latency

    def _await_sync(self) -> float:
        """Periodic SYNC: the monotonic time of the next SYNC seen (the sending started on the
        first call); if none comes within a few periods (the bus lost its sender), now: the
        cycle then finds its TPDOs missing, which the loop's safety counts."""
        if not self._sync_started:
            self._sync_started = True
            self.port.send_periodic(_SYNC, self.period)
        seen = len(self.sync_times)
        deadline = time.monotonic() + 5 * self.period + self.deadline
        recv, dispatch = self.port.recv, self._dispatch
        while len(self.sync_times) == seen:
            remaining = deadline - time.monotonic()
            if remaining <= 0 or self._gone:
                return time.monotonic()
            item = recv(min(remaining, _WAIT_SLICE))
            if item is not None:
                dispatch(item)
        self._synced = len(self.sync_times)
        return self.sync_times[-1]

    def sync_overdue(self) -> bool:
        """Periodic SYNC: whether a SYNC has come since the current cycle's (its RPDOs for the
        next were not before it: the cycle is late)."""
        self._drain()
        return len(self.sync_times) > self._synced

    @property
    def cycles(self) -> int:
        """Cycles run so far: the number of the newest SYNC."""
        return self._index

    def latest(self) -> tuple[tuple[int, int], ...]:
        """(position increments, velocity) of each drive's newest TPDO1, in configuration
        order: where the joints are before the next cycle (after the enable cycles, say)."""
        return tuple((n.position, n.velocity) for n in self._nodes)

    def give_up(self) -> None:
        """The drives' side is gone (the emulator process lost): from now on a cycle waits
        for nothing, so that the stop that follows takes its own time, not the hang checks'.
        May be called from any thread."""
        self._gone = True

    def _drain(self) -> None:
        recv, dispatch = self.port.recv, self._dispatch
        item = recv(0.0)
        while item is not None:
            dispatch(item)
            item = recv(0.0)

    # --- dispatch --------------------------------------------------------------------------

    def _dispatch(self, item: Frame | BusError | CycleMarker) -> None:
        if isinstance(item, CycleMarker):
            if item.syncs > self._marker:
                self._marker = item.syncs
                self._closed = True
            return
        if isinstance(item, BusError):
            self._events.append(BusErrorSeen(item, self._now()))
            return
        handler = self._handlers.get(item.can_id)
        if handler is None:
            self.foreign_frames += 1
            return
        try:
            handler(item, self._now())
        except FrameError as bad:
            self.bad_frames += 1
            self._events.append(BadFrame(item, bad.reason, self._now()))
        except Exception as failed:  # reception goes on (docs/faults.md); counted and recorded
            self.bad_frames += 1
            self._events.append(BadFrame(item, f"handler failed: {failed!r}", self._now()))

    def _tpdo1_handler(self, node: _Node) -> Callable[[Frame, float], None]:
        decode = node.drive.tpdo1.decode

        def on_tpdo1(frame: Frame, now: float) -> None:
            node.position, node.velocity = decode(frame)
            if not self._collecting:
                node.late = True
            elif not node.fresh:
                node.fresh = True
                self._outstanding -= 1

        return on_tpdo1

    def _tpdo2_handler(self, node: _Node) -> Callable[[Frame, float], None]:
        decode, drive = node.drive.tpdo2.decode, node.drive

        def on_tpdo2(frame: Frame, now: float) -> None:
            statusword, node.torque = decode(frame)
            if statusword != drive.statusword:
                self._events.extend(drive.on_statusword(statusword, now))

        return on_tpdo2

    def _heartbeat_handler(self, node: _Node) -> Callable[[Frame, float], None]:
        def on_heartbeat(frame: Frame, now: float) -> None:
            _, state = decode_heartbeat(frame)
            event = node.consumer.on_heartbeat(state, now)
            if event is not None:
                self._events.append(event)

        return on_heartbeat

    def _on_sync(self, frame: Frame, now: float) -> None:
        self.sync_times.append(time.monotonic())

    def _on_emcy(self, frame: Frame, now: float) -> None:
        node, emcy = decode_emcy(frame)
        self._events.append(EmcyReceived(node, emcy, now))

    # --- stopping --------------------------------------------------------------------------

    def quick_stop_all(self, wait: float = 0.0) -> bool:
        """Request quick stop of every drive; with `wait` > 0 (s), cycle at zero torque until
        each has left operation enabled and a drive with a brake has reported it closed, at
        least its engage delay after the request (a drive without one: until it has left quick
        stop active too). Whether all confirmed."""
        for drive in self.drives:
            drive.request_quick_stop()
        engage = max(
            (d.config.profile.brake.engage_delay_ms for d in self.drives if d.config.profile.brake),
            default=0,
        )
        return self._settle(
            wait, lambda d: d.braked, math.ceil(engage / 1000.0 / self.period - 1e-9)
        )

    def disable_all(self, wait: float = 0.0) -> bool:
        """Request disable voltage on every drive; with `wait` > 0 (s), cycle at zero torque
        until none is in operation enabled or quick stop active. Whether all confirmed."""
        for drive in self.drives:
            drive.request_disable()
        return self._settle(wait)

    def _settle(
        self, wait: float, done: Callable[[Cia402Drive], bool] | None = None, min_cycles: int = 0
    ) -> bool:
        """Cycle at zero torque until every drive is `done` (default: out of operation enabled
        and quick stop active) after at least `min_cycles`, or `wait` s have passed: of bench
        time with `bench_time` (lockstep: a stop takes the same cycles however slow the
        machine), else of the monotonic clock."""
        self.port.recover()  # a stop must reach the drives, also after a bus-off
        powered = (PowerState.OPERATION_ENABLED, PowerState.QUICK_STOP_ACTIVE)
        start = time.monotonic()
        zero = (0,) * len(self.drives)
        cycles = 0
        most = math.ceil(wait / self.period - 1e-9)
        while cycles < min_cycles or not all(
            d.state not in powered if done is None else done(d) for d in self.drives
        ):
            if cycles >= most if self.bench_time else time.monotonic() - start >= wait:
                return False
            self.log.extend(self.cycle(zero).events)
            cycles += 1
            self._pace(start, cycles)
        return True

    def idle(self, cycles: int, wait: float = math.inf) -> list[CycleResult]:
        """Run up to `cycles` cycles at zero torque, paced at the period, for at most `wait` s
        of the monotonic clock (not with `bench_time`: lockstep runs them all) and no further
        once a cycle hears from no drive; their results (events also in `log`)."""
        zero = (0,) * len(self.drives)
        start = time.monotonic()
        results = []
        for n in range(1, cycles + 1):
            result = self.cycle(zero)
            self.log.extend(result.events)
            results.append(result)
            if len(result.missing) == len(self.drives) or (
                not self.bench_time and time.monotonic() - start >= wait
            ):
                break
            self._pace(start, n)
        return results

    def stop(self) -> None:
        """NMT stop to every drive (PDOs cease; heartbeats go on)."""
        for drive in self.drives:
            self.nmt.stop(drive.node)

    def close(self) -> None:
        """Stop the master's heartbeat and close the port (idempotent)."""
        self.heartbeat.stop()
        self.port.close()
