"""Hardware safety: a run on any interface but the bench's own virtual bus is refused without
--allow-hardware before a frame is sent; with it, a joint outside its limits is not enabled and
the drives get the profile's commissioning torque limit.

python-can's own `virtual` interface stands in for hardware: it does not cross processes, so the
emulator (plant_emulator.runner.Emulator) runs in a thread of this process, and a listener on the
same channel sees every frame the run sends.
"""

import dataclasses
import itertools
import threading
from collections.abc import Iterator

import can
import pytest

from drivers.cia402 import objects as od
from drivers.codec.pdo import rpdo_cob_id
from drivers.master.errors import BootError
from drivers.master.network import DriveNetwork
from drivers.transport.can_port import open_port
from drivers.transport.hardware import is_hardware
from plant_emulator.runner import Emulator
from rcm_hil.cli.main import main
from rcm_hil.config.bench import BenchConfig, load_bench_config
from rcm_hil.config.errors import ConfigError
from rcm_hil.hardware.commissioning import drive_configs, torque_limit
from rcm_hil.supervisor.run import run_bench

_channels = itertools.count()
ENABLE_OPERATION = 0x0F
PERIOD = 0.001  # s


def channel() -> str:
    """A fresh python-can virtual channel per test (they are process-wide)."""
    return f"rcm-hw-safety-{next(_channels)}"


def stand_in(ch: str, *more: str) -> BenchConfig:
    """The bench on python-can's `virtual` interface (hardware), no emulator process."""
    return load_bench_config(
        overrides=(
            "bus.interface=virtual",
            f"bus.channel={ch}",
            "bus.emulate=false",
            "duration=0.05",
            *more,
        )
    )


def frames_on(bus: can.BusABC) -> list[can.Message]:
    frames = []
    while (message := bus.recv(0.0)) is not None:
        frames.append(message)
    return frames


@pytest.fixture
def listener() -> Iterator[tuple[str, can.BusABC]]:
    ch = channel()
    bus = can.Bus(interface="virtual", channel=ch, receive_own_messages=False)
    yield ch, bus
    bus.shutdown()


class EmulatorThread:
    def __init__(self, config: BenchConfig) -> None:
        self.port = open_port("virtual", config.bus.channel)
        self.emulator = Emulator(
            self.port, config.emulator.drives, config.emulator.plant, "realtime", PERIOD
        )
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self.emulator.run, args=(self.stop,), daemon=True)

    def __enter__(self) -> Emulator:
        self.thread.start()
        return self.emulator

    def __exit__(self, *exc: object) -> None:
        self.stop.set()
        self.thread.join(timeout=10)
        self.port.close()


def test_every_interface_but_the_virtual_bus_is_hardware():
    assert not is_hardware("rcm_virtual")
    assert all(is_hardware(i) for i in ("socketcan", "virtual", "pcan", "kvaser", "slcan"))


def test_run_on_hardware_without_allow_hardware_is_refused_before_any_frame(listener):
    ch, bus = listener
    with pytest.raises(ConfigError, match="--allow-hardware") as refused:
        run_bench(stand_in(ch))
    assert "virtual channel" in str(refused.value) and "vcan included" in str(refused.value)
    assert frames_on(bus) == []


def test_the_cli_refuses_with_exit_2_and_one_line(listener, capsys):
    ch, bus = listener
    status = main(
        [
            "run",
            "--set",
            "bus.interface=virtual",
            "--set",
            f"bus.channel={ch}",
            "--set",
            "bus.emulate=false",
            "--duration",
            "0.05",
        ]
    )
    err = capsys.readouterr().err
    assert status == 2
    assert err.count("\n") == 1 and "--allow-hardware" in err and "Traceback" not in err
    assert frames_on(bus) == []


def test_on_hardware_the_commissioning_limit_caps_max_torque_unless_commissioned():
    config = stand_in("unused", "joints.1.commissioned=true")
    limits = [d.max_torque_permille for d in drive_configs(config, hardware=True)]
    assert limits == [100, 2000, 100]  # the profile's 100 ‰; joint 6 commissioned: its 2000 ‰
    assert [torque_limit(j, hardware=False) for j in config.joints] == [2000, 2000, 2000]
    assert all(d.position_window is None for d in drive_configs(config, hardware=False))


def boot(config: BenchConfig) -> DriveNetwork:
    """Boot the drives as a run does on hardware (rcm_hil.supervisor.run's open_system)."""
    port = open_port(config.bus.interface, config.bus.channel)
    network = DriveNetwork(port, drive_configs(config, hardware=True), PERIOD)
    try:
        network.boot()
    except BaseException:
        network.close()
        raise
    return network


def enable_operation_sent(frames: list[can.Message], config: BenchConfig) -> list[int]:
    """Nodes that got a controlword with enable operation (0x0F) in an RPDO1."""
    cob_ids = {rpdo_cob_id(1, j.drive.node): j.drive.node for j in config.joints}
    return [
        cob_ids[m.arbitration_id]
        for m in frames
        if m.arbitration_id in cob_ids
        and int.from_bytes(m.data[:2], "little") & ENABLE_OPERATION == ENABLE_OPERATION
    ]


def test_a_joint_outside_its_limits_at_boot_is_refused_and_nothing_enabled(listener):
    ch, bus = listener
    # Joint 5 at 1.4 rad: inside the plant's end stops (±π/2), outside safety's ±1.2 rad.
    config = stand_in(ch, "emulator.plant.q0=[1.4, 0.0, 0.1]")
    with EmulatorThread(config), pytest.raises(BootError) as refused:
        boot(config)
    error = refused.value
    assert error.node == 5 and error.obj == "0x6064:00"
    assert "expected within" in error.reason and "limits" in error.reason
    assert enable_operation_sent(frames_on(bus), config) == []


def test_the_whole_run_refuses_a_joint_outside_its_limits(listener, tmp_path):
    ch, bus = listener
    config = stand_in(ch, "emulator.plant.q0=[-1.3, 0.0, 0.1]")
    with EmulatorThread(config):
        report = run_bench(config, tmp_path / "refused.mcap", allow_hardware=True)
    assert report.exit_code == 1 and report.outcome is None, report
    assert "boot of node 5 failed at 0x6064:00" in report.failure
    assert enable_operation_sent(frames_on(bus), config) == []


def test_inside_its_limits_the_drives_boot_at_the_commissioning_torque_limit(listener):
    ch, bus = listener
    config = stand_in(ch)
    with EmulatorThread(config) as emulator:
        network = boot(config)
        try:
            assert all(d.enabled for d in network.drives)
            assert [d.od.get(od.MAX_TORQUE) for d in emulator.drives] == [100, 100, 100]
            assert [d.od.get(od.MODES_OF_OPERATION_DISPLAY) for d in emulator.drives] == [10] * 3
            network.disable_all(wait=1.0)
        finally:
            network.close()
    assert sorted(set(enable_operation_sent(frames_on(bus), config))) == [5, 6, 7]


def test_a_profile_whose_units_differ_from_the_transmission_is_bad_configuration():
    with pytest.raises(ConfigError, match="counts 1024 increments per revolution"):
        stand_in("unused", "joints.0.drive.profile.units.counts_per_rev=1024")
    config = stand_in("unused")
    assert dataclasses.replace(config.joints[0]).drive.profile.name.startswith("RCM-HIL")
