"""The in-process hardware: the real master and the real emulated drives and plant in one
process, joined by a port pair instead of a bus (ros2_control's mock hardware: the same
interface, `Cia402System` on top, nothing simulated twice).

`InProcessPort` is the master's side, with `CanPort`'s interface: a burst the master sends is
handed to the emulator (:class:`plant_emulator.runner.Emulator`, sans-IO: ``on_item``,
``on_poll``) frame by frame at once, with its cycle marker, exactly as the emulator process
feeds what it receives; what the drives send back is queued for the master's ``recv``. No
thread, no socket, no python-can: a lockstep run as fast as the code, and the same run as a
bench run in lockstep (docs/architecture.md §7), since every answer depends on bench time only.
"""

import collections
import time
from collections.abc import Callable, Sequence

from drivers.codec.frame import Frame
from drivers.transport.can_port import BusError, CycleMarker
from drivers.transport.faults import InjectedFault
from plant_emulator.runner import Emulator
from rcm_hil.config.bench import BenchConfig
from rcm_hil.config.errors import ConfigError
from rcm_hil.hardware.bench_system import bench_system
from rcm_hil.hardware.cia402_system import Cia402System

Item = Frame | BusError | CycleMarker
#: Sees every burst as it is sent: (side, frames, cycle marker), side "controller" (the
#: master's) or "drives" (the emulator's, also before the master is there): a recording's tap.
Tap = Callable[[str, Sequence[Frame], int], None]


class _DrivesPort:
    """The emulator's side: what the drives send goes into the master's queue."""

    def __init__(self, queue: collections.deque[Item], tap: Tap | None) -> None:
        self._queue = queue
        self._tap = tap
        self.connected = False  # the master is on the "bus": before, frames reach nobody

    def send(self, frame: Frame) -> None:
        self.send_many((frame,))

    def send_many(self, frames: Sequence[Frame], marker: int = 0) -> None:
        if self._tap is not None:
            self._tap("drives", frames, marker)
        if not self.connected:
            return
        self._queue.extend(frames)
        if marker:
            self._queue.append(CycleMarker(marker))

    def close(self) -> None:
        """Nothing to release."""


class InProcessPort:
    """The master's `CanPort` to an in-process lockstep emulator (see the module docstring).

    Create it, build the `Emulator` on :attr:`drives_port`, then :meth:`attach` it. ``tap``
    sees both sides' bursts, as a recorder on a bus would."""

    def __init__(self, tap: Tap | None = None) -> None:
        self._queue: collections.deque[Item] = collections.deque()
        self._tap = tap
        self.drives_port = _DrivesPort(self._queue, tap)
        self._emulator: Emulator | None = None
        self.send_failures = 0  # nothing refuses a frame here
        self.ignored = 0

    def attach(self, emulator: Emulator) -> None:
        """Power the drives on (their boot-up frames go out before the master is there, as
        the emulator process's do before a run's master joins the bus), then connect."""
        if emulator.clock != "lockstep":
            raise ValueError("the in-process hardware runs in lockstep only")
        self._emulator = emulator
        emulator.on_poll(0.0)
        self.drives_port.connected = True

    def send(self, frame: Frame) -> None:
        self.send_many((frame,))

    def send_many(self, frames: Sequence[Frame], marker: int = 0) -> None:
        """Hand ``frames`` to the emulator in order, then the cycle marker, as the emulator
        process handles what it receives (`Emulator.run`): at its bench time, and before the
        first SYNC with a poll after each frame (what the boot set up starts at bench time 0)."""
        if self._tap is not None:
            self._tap("controller", frames, marker)
        emulator = self._emulator
        for frame in frames:
            emulator.on_item(frame, emulator.bench_time)
            if emulator.bench_time == 0.0:  # no SYNC yet: bench time stands at 0
                emulator.on_poll(0.0)
        if marker:
            emulator.on_item(CycleMarker(marker), emulator.bench_time)

    def recv(self, timeout: float | None = 0.0) -> Item | None:
        """The next frame or marker the drives sent; with none queued, before the first
        SYNC, time passes for the drives as the emulator's own timer would let it (a poll at
        bench time 0; from the first SYNC on each SYNC polls, and a poll between two at the
        same bench time sends nothing), and when that brings nothing either, nothing will
        come: None after ``timeout`` s (wall clock), as a bus on which nobody answers."""
        queue = self._queue
        if not queue:
            emulator = self._emulator
            if emulator.bench_time == 0.0:
                emulator.on_poll(0.0)
            if not queue:
                if timeout:
                    time.sleep(timeout)
                return None
        return queue.popleft()

    def take_injected(self) -> list[InjectedFault]:
        """No bus, no bus faults."""
        return []

    def recover(self) -> bool:
        return True

    def close(self) -> None:
        """Nothing to release."""


def check_in_process(config: BenchConfig) -> None:
    """ConfigError unless the in-process hardware can run `config`: lockstep, the emulated
    drives, no bus or process faults (they need a bus and processes)."""
    if config.clock.mode != "lockstep":
        raise ConfigError(
            "configuration",
            "clock.mode",
            "in-process runs are lockstep runs (realtime needs the bench's processes)",
        )
    if not config.bus.emulate:
        raise ConfigError(
            "configuration", "bus.emulate", "false: the in-process hardware is the emulator's"
        )
    faults = config.faults
    if len(faults.inject) > len(faults.drive_faults()):
        raise ConfigError(
            "configuration",
            "faults",
            "bus and process faults need the full "
            "bench (rcm-hil run); in process only drive faults apply",
        )


def in_process_system(config: BenchConfig, tap: Tap | None = None) -> tuple[Cia402System, Emulator]:
    """The run's hardware in this process, lockstep: the configured emulated drives and plant
    (with the configuration's drive faults) behind the `Cia402System` a bench run builds
    (`bench_system`); ``tap`` sees every burst (`InProcessPort`).

    :raises ConfigError: what `check_in_process` refuses."""
    check_in_process(config)
    faults, clock = config.faults, config.clock
    port = InProcessPort(tap)
    emulator = Emulator(
        port.drives_port,
        config.emulator.drives,
        config.emulator.plant,
        "lockstep",
        clock.period,
        faults.drive_faults(),
    )
    port.attach(emulator)
    return bench_system(config, port, hardware=False), emulator
