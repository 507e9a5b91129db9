"""The emulator process: three emulated drives and the plant behind one CAN port.

The receive loop hands every frame to the drives. On SYNC each drive applies its RPDOs, holds its
new torque and samples the plant's sensors, the TPDOs of all drives leave in ONE burst, and only
then does the plant advance — so the physics costs the next cycle's slack, not the SYNC → TPDO
latency. `lockstep` advances exactly one period per cycle (deterministic), and the drives' clock
is bench time (heartbeats, event timers and timeouts count cycles); `realtime` advances by the
monotonic time elapsed since the previous SYNC, in steps of at most 1.5 periods, on the monotonic
clock.

In lockstep a cycle is the master's: its cycle burst carries a cycle marker beside the RPDOs and
the SYNC (docs/architecture.md §7), and the emulator answers at that marker. A SYNC lost on the way
(a fault) then costs the drives their SYNC, not the bench its time: the plant advances one period,
the drives see no SYNC (no TPDO; their SYNC timeout counts on), and the emulator's marker closes the
cycle as ever. A master that sends no markers is answered at each SYNC.
"""

import argparse
import math
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from bench_common.clock import CLOCK_MODES, ClockMode
from drivers.cia402.objects import MAX_TORQUE
from drivers.codec.frame import FUNCTION_CODE_MASK, NODE_ID_MASK, Frame
from drivers.codec.sdo import SDO_RESPONSE_BASE
from drivers.codec.sync import SYNC_COB_ID
from drivers.transport.can_port import BusError, CanPort, CycleMarker, open_port
from plant_emulator.faults import DriveFault, obstacle
from plant_emulator.firmware.drive import AxisSensors, EmulatedDrive
from plant_emulator.firmware.params import DriveParams, default_drive_params
from plant_emulator.params import PlantParams, default_plant_params
from plant_emulator.physics.plant import initial_state, sense, step

POLL_INTERVAL_S = 0.002  # resolution of heartbeats, event timers and timeouts
MAX_CATCH_UP_PERIODS = 100  # realtime: a longer gap (a paused process) is not integrated
COAST_AFTER_PERIODS = 5  # realtime: no SYNC for this long and the plant moves on without one


@dataclass(frozen=True, slots=True)
class EmulatorStats:
    """Counters of one emulator run."""

    syncs: int
    """Cycles: SYNC frames handled, and in lockstep the cycles whose SYNC was lost, 1."""
    frames_in: int
    """Frames received (SYNC included), 1."""
    frames_out: int
    """Frames sent, 1."""
    bus_errors: int
    """Error frames received, 1."""
    handler_errors: int
    """Frames whose handling raised (reception went on), 1."""
    lost_syncs: int = 0
    """Lockstep: cycles whose SYNC never came (the master's marker did), 1."""


class StopFlag:
    """A stop request that a signal handler may raise. Not a `threading.Event`: its set()
    takes a lock, and a second signal arriving inside the first handler's set() would
    deadlock on it (handlers run in the main thread, between two bytecodes)."""

    def __init__(self) -> None:
        self._raised = False

    def set(self) -> None:
        self._raised = True

    def is_set(self) -> bool:
        return self._raised


class Emulator:
    """Three emulated drives and the plant on one CAN port."""

    def __init__(
        self,
        port: CanPort,
        drives: Sequence[DriveParams],
        plant: PlantParams,
        clock: ClockMode,
        period: float,
        faults: Sequence[DriveFault] = (),
    ) -> None:
        """`drives`: one per joint in joint order 5, 6, 7; `period`: SYNC period, s; `faults`:
        drive faults to inject (:mod:`plant_emulator.faults`), at the bench time of a cycle."""
        if len(drives) != 3:
            raise ValueError(f"the RCM has 3 joints, got {len(drives)} drives")
        if clock not in CLOCK_MODES:
            raise ValueError(f"clock must be lockstep or realtime, got {clock!r}")
        if not period > 0.0:
            raise ValueError(f"period must be positive, got {period}")
        self.port = port
        self.drives = tuple(EmulatedDrive(p) for p in drives)
        self._by_node = {d.node: d for d in self.drives}
        unknown = sorted({f.node for f in faults} - set(self._by_node))
        if unknown:
            raise ValueError(
                f"drive faults for node(s) {unknown}: the emulated drives are "
                f"nodes {sorted(self._by_node)}"
            )
        self._faults = tuple(faults)
        self._fired: set[int] = set()  # indices of the faults that have started
        # From power-on (plant_emulator.faults.FROM_POWER_ON): nodes that never send, nodes
        # that answer no SDO.
        self._dead = frozenset(f.node for f in faults if f.kind == "dead")
        self._sdo_mute = frozenset(f.node for f in faults if f.kind == "sdo_silent")
        self._silent: frozenset[int] = self._dead  # nodes whose frames never leave
        self._deaf: frozenset[int] = frozenset()  # nodes that see no SYNC
        self._frozen: dict[int, AxisSensors] = {}  # node → what its frozen encoder reads
        self._spikes: dict[int, int] = {}  # node → counts added to this cycle's sample
        # Called with each drive fault as it starts, and its bench time (s): /events.
        self.on_fault: Callable[[DriveFault, float], None] | None = None
        self.plant_params = plant
        self.clock = clock
        self.period = period
        self.state = initial_state(plant)
        self._sensors = self._axis_sensors()
        for drive, sensors in zip(self.drives, self._sensors, strict=True):
            # A drive's actual values are its encoder's from power-on, before any SYNC: a
            # master reads the position by SDO before it enables anything.
            drive.sense(sensors)
        self._last_sync: float | None = None
        # Called at each SYNC once the TPDOs are out (off the reply's critical path), with the
        # plant still at the sampled instant: telemetry of the truth.
        self.on_sampled: Callable[[], None] | None = None
        self._syncs = self._frames_in = self._frames_out = self._bus_errors = 0
        self._handler_errors = self._lost_syncs = 0
        self._master_marks = False  # the master closes its cycle bursts with a marker
        self._sync_waiting = False  # a SYNC came; answered at its burst's marker
        self._answered = False  # this cycle's SYNC was answered before the master marked any
        self._held: list[Frame] = []  # the drives' answers to this cycle's burst, so far

    @property
    def stats(self) -> EmulatorStats:
        return EmulatorStats(
            self._syncs,
            self._frames_in,
            self._frames_out,
            self._bus_errors,
            self._handler_errors,
            self._lost_syncs,
        )

    @property
    def sampled_at(self) -> float:
        """Bench time of the newest cycle's sample, s: (cycle number − 1) · period, the
        control loop's convention (docs/architecture.md §7)."""
        return max(self._syncs - 1, 0) * self.period

    def run(self, stop: StopFlag | threading.Event) -> None:
        """Serve the bus until `stop` is set."""
        port = self.port
        next_poll = time.monotonic()
        lockstep = self.clock == "lockstep"
        syncs_at_poll = -1
        while not stop.is_set():
            item = port.recv(max(0.0, next_poll - time.monotonic()))
            now = time.monotonic()
            try:
                self.on_item(item, self.bench_time if lockstep else now)
                if lockstep and item is not None and self._syncs == 0:
                    # Before the first SYNC bench time stands at 0: a poll after each item
                    # makes what the boot set up (a heartbeat switched on by an SDO write)
                    # start at 0, not at whichever cycle the wall-clock timer next fell in.
                    self.on_poll(0.0)
                # Within half an interval of due, time passes now: while SYNCs come every
                # period, the polls ride on them instead of waking the process on their own.
                # In lockstep each SYNC polls already (`on_sync`); this timer only serves while
                # none come (boot-ups before the first SYNC, after an NMT reset).
                if now >= next_poll - POLL_INTERVAL_S / 2:
                    if not lockstep or self._syncs == syncs_at_poll:
                        self.on_poll(self.bench_time if lockstep else now)
                    syncs_at_poll = self._syncs
                    next_poll = now + POLL_INTERVAL_S
            except Exception:  # reception goes on (docs/faults.md): counted, the first one logged
                self._handler_errors += 1
                if self._handler_errors == 1:
                    traceback.print_exc(file=sys.stderr)

    def on_item(self, item: Frame | BusError | CycleMarker | None, now: float) -> None:
        """A frame or bus error received at `now` (s); None when none came."""
        if isinstance(item, Frame):
            self._frames_in += 1
            if item.can_id == SYNC_COB_ID:
                if self._master_marks and self.clock == "lockstep":
                    self._sync_waiting = True
                else:
                    self.on_sync(now)
                    self._answered = True
            else:
                out = [f for drive in self.drives for f in drive.on_frame(item, now)]
                if self._master_marks and self.clock == "lockstep":
                    # A frame of the master's cycle burst: what it makes the drives send (an
                    # EMCY, a statusword) is answered with the cycle, at its bench time, not
                    # stamped with the cycle before.
                    self._held += out
                else:
                    self._send(out)
        elif isinstance(item, CycleMarker):
            if self.clock == "lockstep":
                self.on_cycle_marker()
        elif isinstance(item, BusError):
            self._bus_errors += 1  # the drives see no CAN controller: only counted

    def on_cycle_marker(self) -> None:
        """Lockstep: the master's cycle burst is complete. Answer its SYNC, or pass the cycle
        without one when it was lost."""
        if self._sync_waiting or not self._answered:
            self.on_sync(self.bench_time, seen=self._sync_waiting)
            self._sync_waiting = False
        self._answered = False
        self._master_marks = True

    def on_poll(self, now: float) -> None:
        """Heartbeats, event timers and timeouts at `now` (s). In realtime the plant also
        goes on moving without SYNC (a dead controller): it coasts under the drives' torques
        (zero once they stop) instead of freezing where the last SYNC left it."""
        held, self._held = self._held, []
        self._send(held + [f for drive in self.drives for f in drive.poll(now)])
        if (
            self.clock == "realtime"
            and self._last_sync is not None
            and now - self._last_sync > COAST_AFTER_PERIODS * self.period
        ):
            self.advance(min(now - self._last_sync, MAX_CATCH_UP_PERIODS * self.period), now)
            self._last_sync = now

    @property
    def bench_time(self) -> float:
        """Lockstep time, s: one period per cycle (SYNC handled or lost). The drives' clock in
        lockstep, so that their heartbeats, event timers and SYNC/RPDO timeouts count bench
        time (docs/architecture.md §7): a slow machine makes a run slower, never different."""
        return self._syncs * self.period

    def on_sync(self, now: float, seen: bool = True) -> None:
        """One SYNC at `now` (s): TPDOs of all drives in one burst, then the plant advances.
        In lockstep the burst carries the cycle marker (the answer to this SYNC is complete)
        and time then passes for the drives by one period. ``seen`` False: a lockstep cycle
        whose SYNC was lost, which no drive answers (the marker goes out alone)."""
        out, self._held = self._held, []
        if self._faults:
            out += self._inject(now)
        sensors = self._sensors
        if self._frozen or self._spikes:
            sensors = self._faulty(sensors)
        if seen:
            deaf = self._deaf
            out += [
                f
                for drive, s in zip(self.drives, sensors, strict=True)
                if drive.node not in deaf
                for f in drive.on_sync(now, s)
            ]
        else:
            self._lost_syncs += 1
        self._syncs += 1
        lockstep = self.clock == "lockstep"
        self._send(out, self._syncs if lockstep else 0)
        if self.on_sampled is not None:
            self.on_sampled()
        if lockstep:
            dt = self.period
            self.on_poll(self.bench_time)
        else:
            last, self._last_sync = self._last_sync, now
            dt = (
                self.period if last is None else min(now - last, MAX_CATCH_UP_PERIODS * self.period)
            )
        self.advance(dt, now)

    def _inject(self, now: float) -> list[Frame]:
        """Start the drive faults due at this cycle's bench time; the frames they send."""
        t = self._syncs * self.period  # the cycle's bench time: (SYNC number − 1) · period
        out: list[Frame] = []
        spikes: dict[int, int] = {}
        for index, fault in enumerate(self._faults):
            if index in self._fired or fault.at > t:
                continue
            self._fired.add(index)
            drive = self._by_node[fault.node]
            if fault.kind == "reboot":
                out += drive.reboot(now)
            elif fault.kind == "emcy":
                drive.device.fault(fault.code)
            elif fault.kind == "encoder_spike":
                spikes[fault.node] = fault.counts
            elif fault.kind == "torque_limit":  # the drive's own value, past the master's
                drive.od.set(MAX_TORQUE, 0, fault.permille)
            elif fault.kind == "locked":
                joint = self.drives.index(drive)
                self.plant_params = obstacle(
                    self.plant_params, joint, self.state.q[joint], self.state.dq[joint]
                )
            if self.on_fault is not None:
                self.on_fault(fault, t)
        self._spikes = spikes
        frozen = {f.node for f in self._faults if f.kind == "encoder_frozen" and f.active(t)}
        self._frozen = {node: self._frozen.get(node) or self._stuck(node) for node in frozen}
        self._silent = self._dead | frozenset(
            f.node for f in self._faults if f.kind == "silent" and f.active(t)
        )
        self._deaf = frozenset(
            f.node for f in self._faults if f.kind == "sync_lost" and f.active(t)
        )
        return out

    def _stuck(self, node: int) -> AxisSensors:
        """What the encoder of ``node`` reads from now on, frozen: this count, no motion."""
        now = self._sensors[self.drives.index(self._by_node[node])]
        return AxisSensors(now.encoder_counts, 0.0, now.motor_torque)

    def _faulty(self, sensors: tuple[AxisSensors, ...]) -> tuple[AxisSensors, ...]:
        """This cycle's samples as the faulty encoders give them."""
        out = []
        for drive, sample in zip(self.drives, sensors, strict=True):
            frozen = self._frozen.get(drive.node)
            if frozen is not None:
                sample = AxisSensors(frozen.encoder_counts, 0.0, sample.motor_torque)
            spike = self._spikes.get(drive.node)
            if spike:
                sample = AxisSensors(
                    sample.encoder_counts + spike, sample.motor_velocity, sample.motor_torque
                )
            out.append(sample)
        return tuple(out)

    def advance(self, dt: float, now: float) -> None:
        """Integrate the plant over dt (s) under the drives' held torques and the brakes they
        hold closed at `now` (s, the drives' time), in steps ≤ period."""
        if dt <= 0.0:
            return
        d5, d6, d7 = self.drives
        torque = (d5.torque_command, d6.torque_command, d7.torque_command)
        brakes = (d5.brake_closed(now), d6.brake_closed(now), d7.brake_closed(now))
        # Up to 1.5 periods in one step: a SYNC a little late must not double the physics'
        # cost (and make the next one later still).
        steps = max(1, math.ceil(dt / self.period - 0.5))
        h = dt / steps
        state = self.state
        for _ in range(steps):
            state = step(state, torque, h, self.plant_params, brakes=brakes)
        self.state = state
        self._sensors = self._axis_sensors()

    def _axis_sensors(self) -> tuple[AxisSensors, AxisSensors, AxisSensors]:
        s = sense(self.state, self.plant_params)
        return (
            AxisSensors(s.encoder_counts[0], s.motor_velocity[0], s.motor_torque[0]),
            AxisSensors(s.encoder_counts[1], s.motor_velocity[1], s.motor_torque[1]),
            AxisSensors(s.encoder_counts[2], s.motor_velocity[2], s.motor_torque[2]),
        )

    def _send(self, frames: list[Frame], marker: int | None = None) -> None:
        """Send ``frames``, with ``marker`` (> 0: the answer to that cycle is complete, sent
        even without frames). By default, in lockstep, frames carry the newest cycle's marker:
        the master's cycle closes on a new one only, and a recording puts each frame in its
        cycle whatever order it reads them in."""
        if self._silent:  # a silent node's frames never reach the wire
            frames = [f for f in frames if f.can_id & NODE_ID_MASK not in self._silent]
        if self._sdo_mute:  # nor the SDO answers of a node whose SDO server hangs
            frames = [
                f
                for f in frames
                if f.can_id & FUNCTION_CODE_MASK != SDO_RESPONSE_BASE
                or f.can_id & NODE_ID_MASK not in self._sdo_mute
            ]
        if marker is None:
            if not frames:
                return
            marker = self._syncs if self.clock == "lockstep" else 0
        if frames or marker:
            self.port.send_many(frames, marker)
            self._frames_out += len(frames)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m plant_emulator.runner",
        description="Emulated CiA 402 drives (nodes 5, 6, 7) and the RCM plant on a CAN bus, "
        "with the default drive and plant parameters.",
    )
    parser.add_argument("--interface", default="rcm_virtual", help="python-can interface")
    parser.add_argument("--channel", default="bench", help="CAN channel")
    parser.add_argument(
        "--endpoint",
        help="carry the virtual bus on Zenoh at this endpoint, "
        "e.g. unixsock-stream/PATH (default: the local carrier)",
    )
    parser.add_argument(
        "--mode",
        choices=("router", "client", "auto"),
        default="auto",
        help="Zenoh role with --endpoint (router listens)",
    )
    parser.add_argument("--clock", choices=CLOCK_MODES, default="lockstep")
    parser.add_argument("--period", type=float, default=0.001, help="SYNC period, s")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the emulator until SIGINT or SIGTERM; exit status 0."""
    args = _parser().parse_args(argv)
    kwargs: dict[str, object] = {}
    if args.interface == "rcm_virtual" and args.endpoint:
        kwargs |= {"endpoint": args.endpoint, "mode": args.mode}
    with open_port(args.interface, args.channel, **kwargs) as port:
        stop = StopFlag()
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, lambda *_: stop.set())
        emulator = Emulator(
            port, default_drive_params(), default_plant_params(), args.clock, args.period
        )
        print(f"emulator ready on {args.interface} {args.channel!r}", flush=True)
        emulator.run(stop)
    return 0


if __name__ == "__main__":
    sys.exit(main())
