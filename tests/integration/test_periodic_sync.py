"""SYNC sent by the bus itself (python-can's send_periodic), the loop synchronised on the SYNC it
sees. python-can's own `virtual` interface stands in for hardware: it does not cross processes,
so the emulator runs on it in a thread of this process and the run goes through the library's
entry point (`run_bench`, with the recorder as its own process as ever). A SocketCAN vcan0
(the kernel's broadcast manager) is used where one exists."""

import os
import threading

import pytest

from drivers.transport.can_port import open_port
from plant_emulator.runner import Emulator
from rcm_hil.config.bench import load_bench_config
from rcm_hil.supervisor.run import run_bench
from rcm_hil.supervisor.summary import format_summary
from tests.integration.test_socketcan_vcan import CHANNEL as VCAN
from tests.integration.test_socketcan_vcan import _vcan_missing

pytestmark = pytest.mark.timeout(120)
# 200 Hz: a controller and an emulator sharing one interpreter (and two cores with the other
# tests) keep that period; the bench's 1 kHz is what the kernel's broadcast manager is for.
PERIOD = 0.005  # s


def _run_on(interface: str, channel: str, tmp_path):
    config = load_bench_config(
        overrides=(
            f"bus.interface={interface}",
            f"bus.channel={channel}",
            "bus.emulate=false",
            "clock.mode=realtime",
            f"clock.period={PERIOD}",
            "duration=0.5",
            # python-can's `virtual` counts as hardware: allowed, and commissioned (the full torque
            # limits of the emulated drives), as a bench on real drives would be once commissioned
            *(f"joints.{j}.commissioned=true" for j in range(3)),
        )
    )
    port = open_port(interface, channel)
    emulator = Emulator(port, config.emulator.drives, config.emulator.plant, "realtime", PERIOD)
    stop = threading.Event()
    thread = threading.Thread(target=emulator.run, args=(stop,), daemon=True)
    thread.start()
    try:
        report = run_bench(config, tmp_path / "periodic.mcap", allow_hardware=True)
    finally:
        stop.set()
        thread.join(10)
        port.close()
    return config, report, emulator


def _check(config, report, emulator):
    summary = format_summary(report, config)
    assert report.failure is None, summary
    outcome = report.outcome
    assert outcome.cycles == 100
    sync = report.sync
    assert sync is not None, summary  # the periodic SYNC ran
    # every cycle (boot's enable cycles and the stop's included) synchronised on a SYNC it saw
    assert sync.frames >= outcome.cycles + outcome.approach_cycles
    # the emulator answered the SYNCs the bus sent (nobody else sends one)
    assert emulator.stats.syncs >= sync.frames - 5
    # a sender that keeps its schedule and never runs ahead of it (catching up at worst)
    assert sync.mean >= 0.99 * PERIOD
    assert 0.0 <= sync.min <= sync.period.p50 <= sync.period.p99 <= sync.period.max
    line = next(line for line in summary.splitlines() if line.startswith("  SYNC:"))
    assert line.startswith("  SYNC: periodic, sent by the bus itself"), line
    assert f"the {sync.frames} SYNC frames it saw: period (ms) p50 " in line, line
    return line


def test_a_run_on_python_cans_virtual_bus_synchronises_on_the_periodic_sync(tmp_path):
    config, report, emulator = _run_on("virtual", f"periodic{os.getpid()}", tmp_path)
    _check(config, report, emulator)


@pytest.mark.skipif(_vcan_missing() is not None, reason=str(_vcan_missing()))
def test_a_run_on_vcan_synchronises_on_the_kernels_periodic_sync(tmp_path):
    config, report, emulator = _run_on("socketcan", VCAN, tmp_path)
    assert "(the kernel's broadcast manager)" in _check(config, report, emulator)


def test_the_bench_virtual_bus_keeps_the_burst_sync(tmp_path):
    config = load_bench_config(overrides=("clock.mode=lockstep", "duration=0.05"))
    report = run_bench(config, tmp_path / "burst.mcap")
    assert report.exit_code == 0 and report.sync is None
    assert "  SYNC: burst, sent by the control loop" in format_summary(report, config)
