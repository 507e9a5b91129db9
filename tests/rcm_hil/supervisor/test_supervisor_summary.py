"""The end-of-run summary table."""

import dataclasses
from pathlib import Path

from drivers.transport.faults import FaultCounts
from drivers.transport.virtual_bus import BusStats
from rcm_hil.config.bench import load_bench_config
from rcm_hil.config.faults import FaultsConfig
from rcm_hil.loop.control_loop import JointErrors, LoopOutcome
from rcm_hil.loop.safety import StopCause
from rcm_hil.loop.stats import CycleSummary, Distribution
from rcm_hil.supervisor.run import RunReport
from rcm_hil.supervisor.summary import format_summary

CONFIG = load_bench_config()
TIMING = CycleSummary(
    cycles=2000,
    period=Distribution(1.0e-3, 1.25e-3, 2.0e-3),
    period_error=Distribution(0.0, 0.25e-3, 1.0e-3),
    latency=Distribution(0.2e-3, 0.3e-3, 0.5e-3),
    compute=Distribution(0.05e-3, 0.08e-3, 0.1e-3),
    late=3,
    missing_samples=4,
)
OUTCOME = LoopOutcome(
    stop=None,
    cycles=2000,
    bench_time=2.0,
    wall_time=0.5,
    errors=(JointErrors(1.5e-3, 4e-3), JointErrors(2.5e-3, 5e-3), JointErrors(1e-4, 3e-4)),
    timing=TIMING,
    clamped=7,
    warnings=2,
    events=9,
    torque_limited=(0, 12, 0),
)


def report(outcome=OUTCOME, failure=None, recording=None) -> RunReport:
    return RunReport(
        run_id="20250101T000000Z-abcdef",
        channel="bench-abcdef",
        mcap_path=Path("logs/run.mcap"),
        outcome=outcome,
        failure=failure,
        wall_time=3.0,
        bus_stats=None,
        bus_load=0.745,
        pids={},
        recording={"messages": "12345", "lost": "0"} if recording is None else recording,
    )


def test_summary_of_a_completed_run():
    text = format_summary(report(), CONFIG)
    assert text.splitlines()[0] == "run 20250101T000000Z-abcdef: completed 2,000 cycles, no faults"
    assert text.splitlines()[1] == (
        "  fsmcc on sinusoid, realtime clock, rcm_virtual 'bench-abcdef'"
    )
    # Speed is bench time over the loop's own wall time, not the whole run's.
    assert "2000 cycles = 2.000 s bench time in 0.50 s wall (4.00x real time)" in text
    assert "whole run 3.00 s" in text
    assert "  joint 5  1.500e-03 rad 4.000e-03 rad" in text
    assert "  joint 7  1.000e-04 m   3.000e-04 m" in text
    assert "  period error              0.000    0.250    1.000" in text.splitlines()  # ms
    assert "  latency SYNC→TPDO         0.200    0.300    0.500" in text.splitlines()
    assert ("late cycles 3, missing TPDO samples 4, clamped commands 7, warnings 2") in text
    assert (
        "  drive torque limit (statusword bit 11), cycles: joint 5 0, joint 6 12, joint 7 0"
        in text.splitlines()
    )
    assert "bus load 74.5% of the period computed from the configuration" in text
    assert "recorder: 12345 messages, lost 0" in text
    assert "faults: none" in text
    assert "NOT REALTIME" not in text  # 3 late cycles of 2000
    assert text.splitlines()[-2] == "  MCAP: logs/run.mcap"
    assert text.splitlines()[-1] == "completed 2,000 cycles, no faults"


def test_a_realtime_run_that_missed_its_period_says_so_in_words():
    late = LoopOutcome(
        None, 2000, 2.0, 2.5, OUTCOME.errors, dataclasses.replace(TIMING, late=21), 0, 0, 0
    )
    text = format_summary(report(late), CONFIG)
    assert "NOT REALTIME: 1.1% of the cycles were late (more than 1%)" in text
    assert "did not keep the 1 ms period, so these are not realtime figures" in text
    lockstep = dataclasses.replace(CONFIG, clock=dataclasses.replace(CONFIG.clock, mode="lockstep"))
    assert "NOT REALTIME" not in format_summary(report(late), lockstep)


def test_summary_of_a_run_that_failed_before_the_loop():
    text = format_summary(
        report(None, failure="emulator exited with status 2", recording={}), CONFIG
    )
    assert "cycles" not in text and "RMS error" not in text
    assert "faults: emulator exited with status 2" in text
    assert "the file has no summary (cut)" in text


def test_zero_loop_wall_time_gives_zero_speed_not_a_division_error():
    outcome = LoopOutcome(None, 0, 0.0, 0.0, OUTCOME.errors, TIMING, 0, 0, 0)
    assert "(0.00x real time)" in format_summary(report(outcome), CONFIG)


def test_a_protective_stop_is_the_first_and_the_last_line():
    stopped = dataclasses.replace(
        OUTCOME,
        stop=StopCause("velocity limit", "joint 6 speed 1.534 beyond 1.5"),
        bench_time=0.756,
        cycles=756,
    )
    text = format_summary(
        report(stopped, failure="protective stop: velocity limit: joint 6 speed 1.534 beyond 1.5"),
        CONFIG,
    )
    expected = "PROTECTIVE STOP at 0.756 s: velocity limit: joint 6 speed 1.534 beyond 1.5"
    assert text.splitlines()[0] == f"run 20250101T000000Z-abcdef: {expected}"
    assert text.splitlines()[-1] == expected


def test_the_stop_is_at_the_bench_time_of_the_cycle_that_latched_it():
    # The recording's clock counts the enable cycles before tracking too: 3 ms ahead here.
    stopped = dataclasses.replace(
        OUTCOME,
        stop=StopCause("EMCY", "node 6: EMCY 0x8611"),
        bench_time=0.437,
        cycles=437,
        stopped_at=0.44,
    )
    text = format_summary(report(stopped, failure="protective stop: EMCY: node 6"), CONFIG)
    assert text.splitlines()[-1] == "PROTECTIVE STOP at 0.440 s: EMCY: node 6: EMCY 0x8611"


def test_the_reaction_to_injected_faults_is_timed_from_the_drive_fault_before_it():
    faulted = dataclasses.replace(
        CONFIG,
        faults=FaultsConfig(
            inject=("drop:probability=0.02", "silent:node=6,at=0.3", "reboot:node=5,at=0.9")
        ),
    )
    stopped = dataclasses.replace(
        OUTCOME,
        stop=StopCause("heartbeat lost", "node 6"),
        bench_time=0.315,
        cycles=315,
        stopped_at=0.317,
    )
    text = format_summary(report(stopped, failure="protective stop: heartbeat lost"), faulted)
    assert (
        "  reaction: protective stop 17 ms of bench time after silent on node 6 (heartbeat lost)"
    ) in text.splitlines()
    completed = format_summary(report(OUTCOME), faulted)
    assert (
        "  reaction: none needed: the faults were counted and recorded, no protective stop"
    ) in completed.splitlines()
    assert "reaction" not in format_summary(report(OUTCOME), CONFIG)  # nothing injected


def test_a_run_that_failed_before_the_loop_says_so_first_and_last():
    text = format_summary(
        report(None, failure="emulator process exited with status 2\n--- last lines", recording={}),
        CONFIG,
    )
    assert text.splitlines()[0].endswith(": FAILED: emulator process exited with status 2")
    assert text.splitlines()[-1] == "FAILED: emulator process exited with status 2"


def test_the_measured_bus_load_counts_the_bits_sent_and_received():
    stats = BusStats(
        frames_sent=8000,
        frames_received=6000,
        frames_filtered=0,
        bits_sent=1_000_000,
        busy_time=1.0,
        drops_seen=0,
        reorders_seen=0,
        undecodable=0,
        frames_undelivered=0,
        bits_received=500_000,
        faults=FaultCounts(),
    )
    text = format_summary(dataclasses.replace(report(), bus_stats=stats), CONFIG)
    assert "bus load 75.0% measured" in text  # 1.5 Mbit over 2 s at 1 Mbit/s


def test_a_recording_that_lacks_messages_is_named_in_the_verdict_and_the_exit_status():
    streams = (
        '{"/controller/state": {"received": 1988, "lost": 12}, "/plant/truth": '
        '{"received": 2000, "lost": 0}}'
    )
    incomplete = report(recording={"messages": "3988", "lost": "12", "streams": streams})
    text = format_summary(incomplete, CONFIG)
    expected = (
        "completed 2,000 cycles, no faults; RECORDING INCOMPLETE: 12 messages missing "
        "on /controller/state"
    )
    assert text.splitlines()[0].endswith(expected) and text.splitlines()[-1] == expected
    assert incomplete.exit_code == 1 and report().exit_code == 0


def test_a_recording_cut_short_fails_the_run_even_when_the_loop_completed():
    # The recorder died (its loss report never came) but no one noticed in time: a lockstep
    # run can outrun the news of a lost process.
    cut = report(recording={})
    expected = (
        "completed 2,000 cycles, no faults; RECORDING CUT: the file has no summary "
        "(rcm-hil info recovers it)"
    )
    assert format_summary(cut, CONFIG).splitlines()[-1] == expected and cut.exit_code == 1


def test_a_lost_zenoh_link_is_no_stop_but_an_incomplete_recording():
    lost = dataclasses.replace(report(), links_lost={"emulator": 0.5})
    expected = (
        "completed 2,000 cycles, no faults; RECORDING INCOMPLETE: the emulator's "
        "telemetry stops at 0.500 s (its Zenoh link lost)"
    )
    assert format_summary(lost, CONFIG).splitlines()[-1] == expected and lost.exit_code == 1


def test_a_recording_ended_before_the_run_is_incomplete():
    early = dataclasses.replace(
        report(),
        recording_end_missing={
            "cause": "recorder stopped",
            "last_bench_time": "3.577",
            "message": "…",
        },
    )
    expected = (
        "completed 2,000 cycles, no faults; RECORDING INCOMPLETE: the recorder ended "
        "its file at bench time 3.577 s, before the run's end"
    )
    assert format_summary(early, CONFIG).splitlines()[-1] == expected and early.exit_code == 1


def test_the_approach_is_its_own_line_outside_the_duration():
    outcome = dataclasses.replace(
        OUTCOME, approach_cycles=412, approach_time=0.412, approach_peak_speed=(0.61, 0.6, 0.0257)
    )
    text = format_summary(report(outcome), CONFIG)
    assert "2000 cycles = 2.000 s bench time" in text
    assert (
        "  approach to the first point: 412 cycles = 0.412 s before tracking (not in the "
        "duration or the errors), peak measured speed 0.61 rad/s, 0.6 rad/s, 0.0257 m/s"
    ) in text.splitlines()
    assert "approach" not in format_summary(report(), CONFIG)


def test_the_summary_says_which_sync_ran():
    from rcm_hil.loop.stats import SyncSummary

    burst = format_summary(report(), CONFIG)
    assert (
        "  SYNC: burst, sent by the control loop with its RPDOs, timed in Python (paced on "
        "the monotonic clock)"
    ) in burst.splitlines()
    periodic = dataclasses.replace(report(), sync=SyncSummary.of([0.0, 0.001, 0.002, 0.0035]))
    config = load_bench_config(
        overrides=("bus.interface=socketcan", "bus.channel=can0", "bus.emulate=false")
    )
    assert (
        "  SYNC: periodic, sent by the bus itself (the kernel's broadcast manager); the loop "
        "synchronised on the 4 SYNC frames it saw: period (ms) p50 1.000, p99 1.500, max "
        "1.500, min 1.000, mean 1.167"
    ) in format_summary(periodic, config).splitlines()


def test_on_hardware_the_summary_gives_each_drives_torque_limit_and_profile():
    hardware = load_bench_config(
        overrides=(
            "bus.interface=socketcan",
            "bus.channel=can0",
            "bus.emulate=false",
            "joints.2.commissioned=true",
        )
    )
    [line] = [
        x for x in format_summary(report(), hardware).splitlines() if x.startswith("  hardware:")
    ]
    assert line == (
        "  hardware: max torque 0x6072 joint 5 100 ‰ (RCM-HIL emulated CiA 402 drive, "
        "commissioning limit); joint 6 100 ‰ (RCM-HIL emulated CiA 402 drive, commissioning "
        "limit); joint 7 2000 ‰ (RCM-HIL emulated CiA 402 drive)"
    )
    assert "hardware" not in format_summary(report(), CONFIG)
