"""The in-process hardware (the master and the emulated drives and plant joined by a port
pair, under the real Cia402System): the bench's lockstep values exactly, one period of command
delay as on the wire, the wire's quantisation, determinism, and an MCAP of the bench's
channels. What tests/rcm_hil/sim asserted of the closed loop it replaces, against the bench's
own path now."""

import numpy as np
import pytest

from drivers.cia402.states import PowerState
from drivers.codec.frame import Frame
from drivers.codec.nmt import HEARTBEAT_BASE
from drivers.master.events import PowerStateChanged
from plant_emulator.runner import Emulator
from rcm_hil.campaign.in_process import run_in_process
from rcm_hil.config.bench import load_bench_config
from rcm_hil.config.errors import ConfigError
from rcm_hil.controllers.base import Internals
from rcm_hil.hardware.in_process import InProcessPort, in_process_system
from rcm_hil.hardware.interface import Hardware
from rcm_hil.hardware.transmission import motor_per_joint
from rcm_hil.loop.control_loop import ControlLoop, StopSignal
from rcm_hil.loop.pacer import LockstepPacer
from rcm_hil.recording.reader import read_run
from rcm_hil.telemetry.emulator_hooks import TruthPublisher
from rcm_hil.trajectories.quintic import Quintic, QuinticParams
from tests.integration.bench_runs import golden_values, state_values

PERIOD = 0.001


def lockstep(duration: float, *overrides: str):
    return load_bench_config(overrides=("clock.mode=lockstep", f"duration={duration}", *overrides))


class StepAt:
    """Zero torque, then a constant torque from loop cycle k_on on (stateless)."""

    def __init__(self, k_on: int, tau: tuple[float, float, float]) -> None:
        self.k_on, self.tau = k_on, tau

    def initial_state(self) -> None:
        return None

    def update(self, t, state, ref, meas, dt):
        on = round(t / PERIOD) >= self.k_on
        return (self.tau if on else (0.0, 0.0, 0.0)), None, Internals(e=(0.0,) * 3, s=(0.0,) * 3)


class Collect:
    """The telemetry publisher's methods, keeping what they are given."""

    def __init__(self) -> None:
        self.states, self.truth, self.events, self.status = [], [], [], []

    def publish_controller_state(self, t, state):
        self.states.append((t, state))

    def publish_plant_truth(self, t, truth):
        self.truth.append((t, truth))

    def publish_event(self, t, event):
        self.events.append((t, event))

    def publish_drive_status(self, t, status):
        self.status.append((t, status))


def step_run(controller: StepAt, cycles: int) -> Collect:
    config = lockstep(cycles * PERIOD)
    system, emulator = in_process_system(config)
    telemetry = Collect()
    emulator.on_sampled = TruthPublisher(emulator, telemetry)
    system.boot()
    hold = Quintic(QuinticParams(start=config.emulator.plant.q0, goal=config.emulator.plant.q0))
    loop = ControlLoop(
        system, controller, hold, config.safety, LockstepPacer(), PERIOD, config.duration, telemetry
    )
    outcome = loop.run(StopSignal())
    system.shut_down(0.5)
    system.close()
    assert outcome.stop is None and outcome.cycles == cycles
    return telemetry


def test_a_five_second_run_gives_the_bench_runs_controller_values_exactly(tmp_path):
    # the golden file is a full-bench lockstep run's (rcm-hil run --clock lockstep
    # --duration 5 --controller fsmcc), timing fields aside
    report = run_in_process(lockstep(5.0), tmp_path / "run.mcap")
    assert report.failure is None and report.lost == 0
    assert state_values(tmp_path / "run.mcap") == golden_values()


@pytest.mark.parametrize("k_on", [5, 9])
def test_a_command_acts_one_period_after_the_sample_it_came_from(k_on):
    # large enough to break joint 5 loose of its 6 N·m Coulomb friction at once
    telemetry = step_run(StepAt(k_on, (50.0, 0.0, 0.0)), 16)
    first_sample = telemetry.states[0][0]  # bench time of loop cycle 0's sample
    truth = {round((t - first_sample) / PERIOD): s for t, s in telemetry.truth}
    moving = sorted(k for k, s in truth.items() if k >= 0 and s.dq[0] != 0.0)
    # computed from the sample of loop cycle k, sent with cycle k + 1's SYNC and applied from
    # it: the first motion is in cycle k + 2's sample
    assert moving[0] == k_on + 2


def test_the_controller_sees_the_wire_quantisation():
    telemetry = step_run(StepAt(0, (0.123, 0.0, 10.0)), 50)
    config = lockstep(0.05)
    quantum = np.array(
        [
            j.transmission.rated_torque / 1000 * motor_per_joint(j.transmission)
            for j in config.joints
        ]
    )
    # the last ten samples of the tracking (the shut-down after it ends at zero torque)
    end = telemetry.states[-1][0]
    tracked = [s for t, s in telemetry.truth if t <= end]
    applied = np.array([s.motor_torque for s in tracked[-10:]])  # joint side
    np.testing.assert_allclose(applied / quantum, np.round(applied / quantum), atol=1e-6)
    assert round(applied[-1][0] / quantum[0]) == round(0.123 / quantum[0])
    counts = (
        2
        * np.pi
        / np.array(
            [j.transmission.counts_per_rev * motor_per_joint(j.transmission) for j in config.joints]
        )
    )
    truth = {round(t / PERIOD): s.q for t, s in telemetry.truth}
    for t, state in telemetry.states:
        assert np.all(np.abs(np.subtract(state.q, truth[round(t / PERIOD)])) <= counts + 1e-12)


def test_runs_are_deterministic(tmp_path):
    first = run_in_process(lockstep(0.3, "controller={type: smc}"), tmp_path / "a.mcap")
    second = run_in_process(lockstep(0.3, "controller={type: smc}"), tmp_path / "b.mcap")
    assert first.run_id != second.run_id
    assert state_values(tmp_path / "a.mcap") == state_values(tmp_path / "b.mcap")
    assert (
        read_run(tmp_path / "a.mcap").channels["/plant/truth"]
        == read_run(tmp_path / "b.mcap").channels["/plant/truth"]
    )


def test_an_in_process_run_records_the_bench_channels_completely(tmp_path):
    report = run_in_process(lockstep(0.2), tmp_path / "run.mcap")
    log = read_run(tmp_path / "run.mcap")
    assert log.complete
    assert {
        "/controller/state",
        "/plant/truth",
        "/events",
        "/drives/5/status",
        "/drives/6/status",
        "/drives/7/status",
        "/can/frames",
    } <= set(log.channels)
    syncs = [m for m in log.channels["/can/frames"] if m["id"] == 0x080]
    assert len(syncs) >= 200  # every cycle's SYNC, and the enable cycles'
    boot_ups = [m for m in log.channels["/can/frames"] if m["id"] == 0x705 and m["data"] == "00"]
    assert len(boot_ups) == 2  # at power-on, and after the master's NMT reset
    assert len(log.channels["/controller/state"]) == 200
    assert log.metadata["run"]["mode"] == "in-process"
    assert log.metadata["run"]["run_id"] == report.run_id
    enabled = [m for m in log.channels["/drives/5/status"] if m["state"] == "operation enabled"]
    assert enabled, log.channels["/drives/5/status"]


def test_the_drives_power_on_before_the_master_is_there():
    config = lockstep(0.1)
    port = InProcessPort()
    emulator = Emulator(
        port.drives_port, config.emulator.drives, config.emulator.plant, "lockstep", PERIOD
    )
    port.attach(emulator)
    assert port.recv(0.0) is None  # their boot-ups went out before: nobody heard them
    port.send(Frame(0x000, b"\x82\x05"))  # NMT reset communication of node 5
    assert port.recv(0.0).can_id == HEARTBEAT_BASE + 5  # node 5's boot-up answers the reset


def test_only_lockstep_runs_and_no_bus_or_process_faults(tmp_path):
    with pytest.raises(ConfigError, match=r"clock\.mode"):
        run_in_process(load_bench_config(overrides=("duration=0.1",)), tmp_path / "x.mcap")
    with pytest.raises(ConfigError, match="faults"):
        run_in_process(lockstep(0.1, "faults.inject=[drop:probability=0.1]"), tmp_path / "x.mcap")
    config = lockstep(0.1)
    realtime = Emulator(
        InProcessPort().drives_port,
        config.emulator.drives,
        config.emulator.plant,
        "realtime",
        PERIOD,
    )
    with pytest.raises(ValueError, match="lockstep"):
        InProcessPort().attach(realtime)
    assert not (tmp_path / "x.mcap").exists()


def test_the_system_is_the_loops_door_to_the_drives_state_and_log():
    system, _ = in_process_system(lockstep(0.1))
    assert isinstance(system, Hardware)
    assert system.drive_state(6) == (None, None)  # nothing heard yet
    system.boot()
    state, statusword = system.drive_state(6)
    assert state is PowerState.OPERATION_ENABLED
    assert statusword & 0x006F == 0x0027  # CiA 402: operation enabled
    log = system.take_log()
    assert any(
        isinstance(e, PowerStateChanged) and e.node == 6 and e.state is PowerState.OPERATION_ENABLED
        for e in log
    )
    assert system.take_log() == []  # taken
    with pytest.raises(KeyError, match="node 9"):
        system.drive_state(9)
    system.shut_down(0.5)
    assert system.drive_state(6)[0] is not PowerState.OPERATION_ENABLED
    system.close()


def test_a_drive_that_never_boots_fails_the_run_with_its_node(tmp_path):
    # the boot keeps its wall-clock timeouts (docs/architecture.md §7): a short one for the test
    config = lockstep(
        0.1, "faults={include: faults/drive_never_boots.yaml}", "joints.1.drive.boot_timeout_s=0.2"
    )
    report = run_in_process(config, tmp_path / "run.mcap")
    assert report.outcome is None
    assert "node 6" in report.failure, report.failure
    log = read_run(tmp_path / "run.mcap")
    assert any(m["name"] == "run failed" for m in log.channels["/events"])
