"""The drive network against fake drives: boot, cycle, and what it reports between cycles."""

import time

import pytest
from fake_drives import FakeDrive, FakePort

from drivers.cia402.states import PowerState
from drivers.codec.frame import Frame
from drivers.master.drive import DriveConfig
from drivers.master.errors import BootError
from drivers.master.events import (
    BadFrame,
    BootUp,
    BusErrorSeen,
    EmcyReceived,
    HeartbeatLost,
    LeftOperation,
)
from drivers.master.network import DriveNetwork, MasterConfig
from drivers.transport.can_port import BusError, BusErrorKind, CycleMarker

NODES = (5, 6, 7)


def network(
    nodes: tuple[int, ...] = NODES, fakes: tuple[int, ...] = NODES
) -> tuple[DriveNetwork, FakePort, dict[int, FakeDrive]]:
    drives = {n: FakeDrive(n) for n in fakes}
    port = FakePort(list(drives.values()))
    configs = [
        DriveConfig(node=n, boot_timeout_s=0.1, sdo_timeout_s=0.05, enable_timeout_s=0.2)
        for n in nodes
    ]
    net = DriveNetwork(port, configs, period=0.001, deadline=0.01, master=MasterConfig(node=1))
    return net, port, drives


@pytest.fixture
def booted():
    net, port, drives = network()
    net.boot()
    yield net, port, drives
    net.close()


def test_boot_resets_configures_starts_and_enables_every_drive(booted):
    net, port, drives = booted
    nmt = port.sent_to(0x000)
    assert nmt[:3] == [Frame(0, bytes((0x82, n))) for n in NODES]  # reset communication each
    assert nmt[3:6] == [Frame(0, bytes((0x01, n))) for n in NODES]  # then start each
    for fake in drives.values():
        # Each step confirmed by the statusword before the next: one SYNC per step.
        assert fake.applied == [0x06, 0x07, 0x0F]
        assert fake.state is PowerState.OPERATION_ENABLED
        assert fake.store[(0x6060, 0)] == b"\x0a"
    assert all(d.enabled for d in net.drives)
    assert [e.node for e in net.log if isinstance(e, BootUp)] == list(NODES)
    assert port.sent_to(0x701), "master heartbeat running"


def test_one_cycle_is_one_burst_of_rpdos_and_sync_and_reports_every_drive(booted):
    net, port, _ = booted
    before = len(port.sent)
    result = net.cycle((100, -200, 300))
    burst = [f for f in port.sent[before:] if f.can_id != 0x701]
    assert burst == [
        Frame(0x205, bytes.fromhex("0F006400")),
        Frame(0x206, bytes.fromhex("0F0038FF")),
        Frame(0x207, bytes.fromhex("0F002C01")),
        Frame(0x080, b""),
    ]
    assert result.missing == () and result.late == ()
    assert result.latency is not None and result.latency < 0.01
    assert [(s.node, s.position, s.velocity, s.fresh, s.misses) for s in result.samples] == [
        (5, 100, 200, True, 0),
        (6, -200, -400, True, 0),
        (7, 300, 600, True, 0),
    ]
    assert all(s.state is PowerState.OPERATION_ENABLED for s in result.samples)


def test_thousand_cycles_without_a_missing_sample(booted):
    net, _, _ = booted
    results = [net.cycle((1, 2, 3)) for _ in range(1000)]
    assert all(r.missing == () for r in results)
    assert [s.position for s in results[-1].samples] == [1000, 2000, 3000]
    assert [r.index for r in results] == list(range(results[0].index, results[0].index + 1000))


def test_a_silent_drive_is_missing_and_its_misses_count(booted):
    net, _, drives = booted
    drives[6].silent = True
    results = [net.cycle((0, 0, 0)) for _ in range(3)]
    assert [r.missing for r in results] == [(6,), (6,), (6,)]
    assert [r.samples[1].misses for r in results] == [1, 2, 3]
    assert results[-1].latency is None
    drives[6].silent = False
    assert net.cycle((0, 0, 0)).samples[1].misses == 0


def test_a_sample_after_the_deadline_is_late_and_the_latest_wins(booted):
    net, port, _ = booted
    port.queue.append(Frame(0x186, bytes.fromhex("E803000000000000")))  # position 1000
    port.queue.append(Frame(0x186, bytes.fromhex("D007000000000000")))  # then 2000
    result = net.cycle((0, 0, 0))
    assert result.late == (6,)
    # The drained late frames are overwritten by this cycle's sample, the newest.
    assert result.samples[1].position == 0


def test_late_samples_are_no_losses(booted):
    net, port, drives = booted
    drives[6].silent = True
    assert net.cycle((0, 0, 0)).samples[1].misses == 1
    # Node 6's TPDO1 of that SYNC arrives after the deadline, before the next burst.
    port.queue.append(Frame(0x186, bytes.fromhex("E803000000000000")))
    result = net.cycle((0, 0, 0))
    assert result.missing == (6,) and result.late == (6,)
    assert result.samples[1].misses == 0 and result.samples[1].position == 1000
    assert net.cycle((0, 0, 0)).samples[1].misses == 1


def test_emcy_bus_errors_and_bad_frames_become_events(booted):
    net, port, drives = booted
    port.queue.extend(drives[5].fault(0x2310))
    port.queue.append(BusError(BusErrorKind.ERROR_PASSIVE, 0x4, 0.0))
    port.queue.append(Frame(0x187, b"\x01\x02"))  # TPDO1 of 2 bytes instead of 8
    result = net.cycle((0, 0, 0))
    emcy = [e for e in result.events if isinstance(e, EmcyReceived)]
    assert len(emcy) == 1 and emcy[0].node == 5 and emcy[0].emcy.code == 0x2310
    assert "over-current" in emcy[0].describe()
    assert any(isinstance(e, BusErrorSeen) for e in result.events)
    assert [e.frame for e in result.events if isinstance(e, BadFrame)] == [
        Frame(0x187, b"\x01\x02")
    ]
    assert net.bad_frames == 1
    # The fault reached the master through TPDO2: quick stop latched, no re-enable.
    left = [e for e in result.events if isinstance(e, LeftOperation)]
    assert [(e.node, e.state) for e in left] == [(5, PowerState.FAULT)]
    assert net.cycle((0, 0, 0)).samples[0].controlword == 0x02


def test_heartbeat_loss_is_reported_once(booted):
    net, port, _ = booted
    port.queue.append(Frame(0x705, b"\x05"))
    net.cycle((0, 0, 0))
    time.sleep(0.32)  # the default loss timeout is 300 ms; only node 5 ever beat
    lost = [
        e
        for r in (net.cycle((0, 0, 0)) for _ in range(3))
        for e in r.events
        if isinstance(e, HeartbeatLost)
    ]
    assert [e.node for e in lost] == [5]


def test_a_drive_that_never_boots_fails_boot_naming_it_and_nothing_is_enabled():
    net, port, drives = network(nodes=(5, 6, 7, 9))
    with pytest.raises(BootError, match=r"node 9 failed: no boot-up within 0.1 s"):
        net.boot()
    assert not port.sent_to(0x205) and all(f.applied == [] for f in drives.values())
    net.close()


def test_an_sdo_abort_fails_boot_naming_the_object():
    net, port, drives = network()
    drives[6].aborts[(0x1A00, 1)] = 0x06040041
    with pytest.raises(BootError) as caught:
        net.boot()
    assert caught.value.node == 6 and caught.value.obj == "0x1A00:01"
    assert "cannot be mapped" in str(caught.value)
    assert not port.sent_to(0x000)[3:], "no NMT start after a failed boot"
    assert all(f.applied == [] for f in drives.values())
    net.close()


def test_a_drive_that_will_not_enable_fails_boot_and_the_others_are_disabled():
    net, _, drives = network()
    drives[7]._apply = lambda cw: None  # stuck in switch on disabled
    with pytest.raises(BootError, match=r"node 7 .*enable failed.*switch on disabled"):
        net.boot()
    assert drives[5].state is PowerState.SWITCH_ON_DISABLED
    assert drives[6].state is PowerState.SWITCH_ON_DISABLED
    net.close()


def test_disable_stop_and_close(booted):
    net, port, drives = booted
    assert net.disable_all(wait=0.1)
    assert all(f.state is PowerState.SWITCH_ON_DISABLED for f in drives.values())
    net.stop()
    assert port.sent_to(0x000)[-3:] == [Frame(0, bytes((0x02, n))) for n in NODES]
    net.close()
    assert port.closed and not net.heartbeat.running


def test_a_handler_that_raises_is_recorded_and_reception_goes_on(booted):
    # docs/faults.md: "a listener raising on a frame: reception goes on; the error is counted and
    # recorded". A broken EMCY decoder stands for any bug in a frame handler.
    net, port, drives = booted

    def broken(frame, now):
        raise RuntimeError("decoder bug")

    net._handlers[0x085] = broken
    port.queue.extend(drives[5].fault(0x2310))
    result = net.cycle((0, 0, 0))
    bad = [e for e in result.events if isinstance(e, BadFrame)]
    assert [e.frame.can_id for e in bad] == [0x085]
    assert "decoder bug" in bad[0].reason
    assert result.missing == ()  # the TPDOs of the same cycle were still taken in


class MarkingPort(FakePort):
    """Fake drives that close each SYNC's answer with a cycle marker, as the lockstep emulator
    does; ``waits`` counts the receives that found nothing and would have waited."""

    def __init__(self, drives: list[FakeDrive]) -> None:
        super().__init__(drives)
        self.syncs = 0
        self.waits = 0

    def send_many(self, frames: list[Frame], marker: int = 0) -> None:
        super().send_many(frames, marker)
        if any(f.can_id == 0x080 for f in frames):
            self.syncs += 1
            self.queue.append(CycleMarker(self.syncs))

    def recv(self, timeout: float | None = 0.0):
        if not self.queue and timeout:
            self.waits += 1
            return None
        return super().recv(0.0)


def test_with_cycle_markers_the_marker_closes_a_cycle_whatever_is_missing():
    drives = {n: FakeDrive(n) for n in NODES}
    port = MarkingPort(list(drives.values()))
    configs = [
        DriveConfig(node=n, boot_timeout_s=0.1, sdo_timeout_s=0.05, enable_timeout_s=0.2)
        for n in NODES
    ]
    # A deadline of an hour: a cycle that waited for the silent drive would hang the test.
    net = DriveNetwork(
        port, configs, period=0.001, deadline=3600.0, master=MasterConfig(node=1), bench_time=True
    )
    net.boot()
    try:
        drives[6].silent = True
        waits = port.waits
        results = [net.cycle((0, 0, 0)) for _ in range(3)]
        assert [r.missing for r in results] == [(6,), (6,), (6,)]
        assert port.waits == waits  # closed by each marker, never waiting for node 6
    finally:
        net.close()
