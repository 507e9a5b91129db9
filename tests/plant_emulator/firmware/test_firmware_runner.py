"""The emulator runner without a bus: one TPDO burst per SYNC, then the plant advances."""

import dataclasses

import pytest
from firmware_helpers import enable, nmt, remap_bench_pdos, rpdo1

from drivers.codec.frame import Frame
from drivers.codec.nmt import NmtCommand
from drivers.transport.can_port import CycleMarker
from plant_emulator.firmware.params import default_drive_params
from plant_emulator.params import default_plant_params
from plant_emulator.runner import Emulator


class RecordingPort:
    """Stands in for a CanPort: remembers each burst."""

    def __init__(self) -> None:
        self.bursts: list[list[Frame]] = []
        self.markers: list[int] = []

    def send_many(self, frames: list[Frame], marker: int = 0) -> None:
        self.bursts.append(list(frames))
        self.markers.append(marker)


def _emulator(clock: str) -> tuple[Emulator, RecordingPort]:
    port = RecordingPort()
    emulator = Emulator(port, default_drive_params(), default_plant_params(), clock, 0.001)
    for drive in emulator.drives:
        drive.poll(0.0)
        remap_bench_pdos(drive)
        enable(drive)
        nmt(drive, NmtCommand.START)
    return emulator, port


def test_one_burst_per_sync_with_every_drives_tpdos_then_one_period() -> None:
    emulator, port = _emulator("lockstep")
    emulator.on_sync(5.0)
    assert [f.can_id for f in port.bursts[-1]] == [0x185, 0x186, 0x187]
    assert emulator.state.t == pytest.approx(0.001)
    emulator.on_sync(9.0)  # lockstep: wall-clock gaps do not matter
    assert emulator.state.t == pytest.approx(0.002)


def test_torque_reaches_the_plant_from_the_sync_after_the_rpdo() -> None:
    emulator, _ = _emulator("lockstep")
    drive5 = emulator.drives[0]
    for k in range(50):
        drive5.on_frame(rpdo1(drive5, 0x0F, 2000), k * 0.001)
        emulator.on_sync(k * 0.001)
    assert drive5.torque_command == pytest.approx(0.4)
    assert emulator.state.dq[0] > 0.0
    assert emulator.drives[1].torque_command == 0.0


def test_realtime_advances_by_the_elapsed_time_in_substeps() -> None:
    emulator, _ = _emulator("realtime")
    emulator.on_sync(1.0)
    assert emulator.state.t == pytest.approx(0.001)  # first SYNC: one period
    emulator.on_sync(1.0035)
    assert emulator.state.t == pytest.approx(0.0045)


@pytest.mark.parametrize("brakes", [False, True])
def test_realtime_plant_coasts_when_syncs_stop(brakes: bool) -> None:
    # A dead controller sends no SYNC: the joints move on under the drives' torques (zero
    # here) instead of freezing; joint 7's gravity load exceeds its breakaway, so it slides,
    # unless its drive's brake (closed in every state but operation enabled) holds it.
    drives = [d if brakes else dataclasses.replace(d, brake=None) for d in default_drive_params()]
    emulator = Emulator(RecordingPort(), drives, default_plant_params(), "realtime", 0.001)
    emulator.on_sync(1.0)
    q7 = emulator.state.q[2]
    emulator.on_poll(1.002)  # within the coasting delay: nothing yet
    assert emulator.state.t == pytest.approx(0.001)
    emulator.on_poll(1.05)
    assert emulator.state.t == pytest.approx(0.001 + 0.05)  # first period, then 50 ms
    assert (emulator.state.q[2] == q7) is brakes


def test_lockstep_plant_never_moves_without_sync() -> None:
    emulator = Emulator(
        RecordingPort(), default_drive_params(), default_plant_params(), "lockstep", 0.001
    )
    emulator.on_sync(1.0)
    emulator.on_poll(2.0)
    assert emulator.state.t == pytest.approx(0.001)


SYNC = Frame(0x080, b"")


def test_lockstep_answers_at_the_masters_marker_and_passes_a_cycle_whose_sync_was_lost():
    emulator, port = _emulator("lockstep")
    emulator.on_item(SYNC, 0.0)  # before the master has marked a burst: answered at once
    assert port.markers[-1] == 1 and [f.can_id for f in port.bursts[-1]] == [0x185, 0x186, 0x187]
    emulator.on_item(CycleMarker(1), 0.0)  # the same cycle's marker: nothing more
    assert len(port.bursts) == 1
    emulator.on_item(SYNC, 0.0)
    assert len(port.bursts) == 1  # held until its burst's marker
    emulator.on_item(CycleMarker(2), 0.0)
    assert port.markers[-1] == 2 and len(port.bursts[-1]) == 3
    emulator.on_item(CycleMarker(3), 0.0)  # a cycle whose SYNC a fault dropped
    assert (port.bursts[-1], port.markers[-1]) == ([], 3)  # no TPDO, the cycle closed
    assert emulator.state.t == pytest.approx(0.003)  # the plant's time went on
    assert emulator.stats.lost_syncs == 1 and emulator.bench_time == pytest.approx(0.003)


def test_realtime_ignores_cycle_markers():
    emulator, port = _emulator("realtime")
    emulator.on_item(CycleMarker(1), 1.0)
    assert port.bursts == [] and emulator.state.t == 0.0


class ScriptedPort(RecordingPort):
    """Hands out scripted frames, then sets the stop event."""

    def __init__(self, frames: list[Frame], stop) -> None:
        super().__init__()
        self.frames = list(frames)
        self.stop = stop

    def recv(self, timeout: float) -> Frame | None:
        if not self.frames:
            self.stop.set()
            return None
        return self.frames.pop(0)


def test_a_frame_whose_handling_raises_is_counted_and_reception_goes_on() -> None:
    import threading

    stop = threading.Event()
    sync = Frame(0x080, b"")
    port = ScriptedPort([Frame(0x605, bytes(8)), sync], stop)
    emulator = Emulator(port, default_drive_params(), default_plant_params(), "lockstep", 0.001)

    def broken(frame, now):
        raise RuntimeError("firmware bug")

    emulator.drives[0].on_frame = broken
    emulator.run(stop)
    assert emulator.stats.handler_errors == 1
    assert emulator.stats.syncs == 1  # the SYNC after the failing frame was still served
