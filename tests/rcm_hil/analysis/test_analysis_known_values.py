"""analyze_run on a synthetic recording whose every figure is known in closed form: a sine
error of known RMS, a switching torque of known total variation, a tip on a circle, a friction
estimate off by a known amount, counted late cycles, frames of known wire length, events."""

import math

import numpy as np
import pytest

from rcm_hil.analysis.run_analysis import analyze_run
from rcm_hil.recording.loader import load_run
from tests.rcm_hil.analysis.synthetic_runs import PERIOD, run_metadata, states, write_mcap

N = 2000  # 2 s at 1 kHz
SKIP = 0.2  # s: the transient below ends here
T = np.arange(N) * PERIOD
A, F_E = 0.01, 5.0  # error on joint 5: rad, Hz
E5 = A * np.sin(2 * np.pi * F_E * T)
TRANSIENT = 0.5  # rad, on joint 5 before SKIP
B = 3.0  # N·m, torque of joint 5 at F_E
K = 1.5  # N·m, torque of joint 6 switching every period
R = 0.1  # m: q7, and the tip's circle radius at q6 = π/2
LATE = (100, 400, 401, 900, 1500, 1700, 1999)
NO_TPDO = (10, 20, 30, 40)
SLOW = range(500, 520)  # 20 cycles of 3 ms
FRICTION_OFFSET = 0.5  # N·m, F̂ − F on joint 5
TRUTH_GAPS = range(0, N, 10)  # cycles the truth has no sample for
LOST_FRAMES = 5
ACTUAL_SHARE = np.array([0.9, 1.0, 0.5])  # the torque the drives report, of the command
BITRATE = 1_000_000


def _run_topics():
    q_ref = np.column_stack(
        [0.2 * np.sin(2 * np.pi * 0.5 * T), np.full(N, np.pi / 2), np.full(N, R)]
    )
    q = q_ref.copy()
    q[:, 0] += E5 + np.where(T < SKIP, TRANSIENT, 0.0)
    dq_ref = np.zeros((N, 3))
    dq = dq_ref.copy()
    dq[:, 1] = 0.05 * np.sin(2 * np.pi * F_E * T)
    tau = np.column_stack(
        [B * np.sin(2 * np.pi * F_E * T), K * (-1.0) ** np.arange(N), np.full(N, 7.0)]
    )
    friction = np.column_stack([6.0 + T, np.full(N, -4.0), np.zeros(N)])
    f_hat = friction + np.column_stack(
        [np.full(N, FRICTION_OFFSET), 0.3 * np.sin(2 * np.pi * F_E * T), np.zeros(N)]
    )
    period = [PERIOD] * N
    for k in SLOW:
        period[k] = 3 * PERIOD
    period[0] = 0.0
    controller = states(
        T,
        q,
        q_ref,
        tau,
        dq=dq,
        dq_ref=dq_ref,
        f_hat=f_hat,
        latency=[None if k in NO_TPDO else 2e-4 for k in range(N)],
        late=[k in LATE for k in range(N)],
        period=period,
        tau_actual=tau * ACTUAL_SHARE,
    )
    truth = [
        {
            "seq": k,
            "t": float(T[k]),
            "q": q[k].tolist(),
            "dq": dq[k].tolist(),
            "friction": friction[k].tolist(),
            "motor_torque": tau[k].tolist(),
        }
        for k in range(N)
        if k not in TRUTH_GAPS
    ]
    frames = []
    for k in range(N):  # a SYNC (no data) and an 8-byte TPDO per cycle, two senders
        frames.append(
            {
                "seq": k,
                "t": float(T[k]),
                "channel": "c",
                "sender": 1,
                "id": 0x80,
                "extended": False,
                "remote": False,
                "error": False,
                "dlc": 0,
                "data": "",
            }
        )
        frames.append(
            {
                "seq": k + (LOST_FRAMES if k >= 1000 else 0),
                "t": float(T[k]),
                "channel": "c",
                "sender": 2,
                "id": 0x185,
                "extended": False,
                "remote": False,
                "error": False,
                "dlc": 8,
                "data": "00" * 8,
            }
        )
    frames.append(
        {
            "seq": N,
            "t": 1.0,
            "channel": "c",
            "sender": 1,
            "id": 0x85,
            "extended": False,
            "remote": False,
            "error": False,
            "dlc": 8,
            "data": "1023" + "00" * 6,
        }
    )  # an EMCY
    frames += [
        {
            "seq": N + 1 + i,
            "t": 1.5,
            "channel": "c",
            "sender": 1,
            "id": 0,
            "extended": False,
            "remote": False,
            "error": True,
            "dlc": 0,
            "data": "",
        }
        for i in range(2)
    ]
    events = [
        {
            "seq": i,
            "t": t,
            "level": level,
            "name": name,
            "message": "m",
            "timestamp": {"sec": 0, "nsec": 0},
            "file": "",
            "line": 0,
        }
        for i, (t, level, name) in enumerate(
            [
                (0.0, 2, "boot-up"),
                (0.0, 2, "boot-up"),
                (1.2, 3, "lost frame"),
                (1.5, 4, "protective stop"),
            ]
        )
    ]
    return {
        "/controller/state": controller,
        "/plant/truth": truth,
        "/can/frames": frames,
        "/events": events,
    }


@pytest.fixture(scope="module")
def analysis(tmp_path_factory):
    topics = _run_topics()
    metadata = {
        **run_metadata(controller="fsmcc", bitrate=BITRATE),
        "faults.controller": {"drop": "4", "delay": "0"},
        "faults.emulator": {"drop": "3"},
    }
    path = write_mcap(tmp_path_factory.mktemp("known") / "known.mcap", topics, metadata)
    return analyze_run(load_run(path), skip=SKIP)


def value(analysis, key):
    found = analysis.value(key)
    assert found is not None, f"no metric {key}"
    return found


def test_a_sine_error_has_rms_amplitude_over_root_two_and_its_amplitude_as_max(analysis):
    assert value(analysis, "rms_error.j5") == pytest.approx(A / math.sqrt(2), rel=1e-9)
    assert value(analysis, "max_error.j5") == pytest.approx(A, rel=1e-9)
    assert value(analysis, "rms_error.j6") == 0.0 == value(analysis, "max_error.j7")
    assert value(analysis, "rms_velocity_error.j6") == pytest.approx(0.05 / math.sqrt(2), rel=1e-9)


def test_the_transient_before_skip_is_left_out_only_when_asked(analysis, tmp_path):
    assert value(analysis, "max_error.j5") < TRANSIENT
    whole = analyze_run(load_run(analysis.info.path), skip=0.0)
    assert whole.value("max_error.j5") == pytest.approx(
        TRANSIENT + A * np.sin(2 * np.pi * F_E * 0.05), rel=1e-6
    )  # the transient's peak, at the sine's at 0.05 s
    # timing counts the whole run whatever the skip
    assert whole.value("late_cycles") == value(analysis, "late_cycles")


def test_a_switching_torque_has_total_variation_2k_per_period(analysis):
    assert value(analysis, "chattering.j6") == pytest.approx(2 * K / PERIOD, rel=1e-9)
    assert value(analysis, "rms_torque.j6") == pytest.approx(K, rel=1e-12)
    assert value(analysis, "peak_torque.j6") == pytest.approx(K, rel=1e-12)


def test_a_sine_torque_has_total_variation_4af_and_rms_a_over_root_two(analysis):
    assert value(analysis, "chattering.j5") == pytest.approx(4 * B * F_E, rel=1e-3)
    assert value(analysis, "rms_torque.j5") == pytest.approx(B / math.sqrt(2), rel=1e-9)
    assert value(analysis, "peak_torque.j5") == pytest.approx(B, rel=1e-9)
    assert value(analysis, "chattering.j7") == 0.0 == value(analysis, "hp_torque_rms.j7")
    assert value(analysis, "rms_torque.j7") == pytest.approx(7.0)


def test_the_torque_the_drives_report_has_its_own_rms_and_peak(analysis):
    assert value(analysis, "rms_torque_actual.j5") == pytest.approx(
        0.9 * B / math.sqrt(2), rel=1e-9
    )
    assert value(analysis, "peak_torque_actual.j6") == pytest.approx(K, rel=1e-12)
    assert value(analysis, "peak_torque_actual.j7") == pytest.approx(3.5, rel=1e-12)
    assert value(analysis, "rms_torque_actual.j7") == pytest.approx(3.5, rel=1e-12)
    np.testing.assert_allclose(
        analysis.series.control.tau_actual[:, 0], 0.9 * analysis.series.control.tau[:, 0]
    )


def test_a_recording_without_torque_actual_has_no_such_metric(tmp_path):
    q = np.zeros((10, 3))
    path = write_mcap(
        tmp_path / "old.mcap",
        {"/controller/state": states(T[:10], q, q, np.ones((10, 3)))},
        run_metadata(),
    )
    old = analyze_run(load_run(path))
    assert old.series.control.tau_actual is None
    assert old.value("peak_torque_actual.j5") is None
    assert old.value("peak_torque.j5") == 1.0


def test_the_tip_error_is_the_chord_of_the_tip_circle_in_mm(analysis):
    # q6 = π/2: the tip circles the remote centre at radius q7 as q5 turns; an error e5 moves
    # it by the chord 2·R·sin(|e5|/2)
    chord_mm = 2e3 * R * np.abs(np.sin(E5[T >= SKIP] / 2))
    assert value(analysis, "tip_rms_error") == pytest.approx(
        math.sqrt(np.mean(chord_mm**2)), rel=1e-9
    )
    assert value(analysis, "tip_max_error") == pytest.approx(chord_mm.max(), rel=1e-9)


def test_the_friction_estimate_is_held_against_the_truth_where_the_truth_has_samples(analysis):
    there = (T >= SKIP) & ~np.isin(np.arange(N), TRUTH_GAPS)
    assert value(analysis, "friction_error_rms.j5") == pytest.approx(FRICTION_OFFSET, rel=1e-9)
    assert value(analysis, "friction_error_max.j5") == pytest.approx(FRICTION_OFFSET, rel=1e-9)
    assert value(analysis, "friction_error_rms.j6") == pytest.approx(
        0.3 * math.sqrt(np.mean(np.sin(2 * np.pi * F_E * T[there]) ** 2)), rel=1e-9
    )
    assert value(analysis, "friction_rms.j5") == pytest.approx(
        math.sqrt(np.mean((6.0 + T[there]) ** 2)), rel=1e-9
    )
    assert analysis.value("friction_error_rms.j7") is None  # not a compensated joint


def test_timing_counts_late_cycles_missing_tpdos_and_the_period_distribution(analysis):
    assert value(analysis, "cycles") == N
    assert value(analysis, "late_cycles") == len(LATE)
    assert value(analysis, "missing_tpdo_samples") == len(NO_TPDO)
    assert value(analysis, "missing_state_messages") == 0
    assert value(analysis, "period_p50") == pytest.approx(PERIOD)
    assert value(analysis, "period_max") == pytest.approx(3 * PERIOD)
    assert value(analysis, "latency_max") == pytest.approx(2e-4)


def test_can_figures_count_frames_and_their_wire_time(analysis):
    frames = 2 * N + 3
    assert value(analysis, "can_frames") == frames
    assert value(analysis, "can_sync_frames") == N
    assert value(analysis, "can_emcy_frames") == 1
    assert value(analysis, "can_error_frames") == 2
    assert value(analysis, "can_frames_lost") == LOST_FRAMES
    assert value(analysis, "can_frames_dropped") == 4 + 3
    # 11-bit frames with worst-case stuffing (cia402.md timing facts): SYNC 55 bits, 8 bytes
    # 135 bits; an error frame 12 + 8 + 3 bits; the frames span N periods of bench time
    bits = N * (55 + 135) + 135 + 2 * (12 + 8 + 3)
    assert value(analysis, "can_bus_load") == pytest.approx(bits / (BITRATE * N * PERIOD))


def test_events_are_counted_by_weight_and_the_stop_is_timed(analysis):
    assert value(analysis, "events") == 4
    assert value(analysis, "warnings") == 1
    assert value(analysis, "errors") == 1
    assert value(analysis, "protective_stop_time") == 1.5
    assert analysis.faults_injected == {
        "controller": {"drop": 4, "delay": 0},
        "emulator": {"drop": 3},
    }


def test_the_json_holds_every_metric_with_its_unit_and_the_run(analysis):
    out = analysis.to_json()
    assert out["metrics"]["tip_rms_error"]["unit"] == "mm"
    assert out["metrics"]["rms_error.j7"]["unit"] == "m"
    assert len(out["metrics"]) == len(analysis.metrics)
    assert out["run"]["controller"] == "fsmcc" and out["run"]["git_dirty"] is False
    assert out["complete"] is True  # the recorder lost nothing; the frames' own gap shows:
    assert (
        out["loss"][0] == f"/can/frames: {LOST_FRAMES} of {2 * N + 3 + LOST_FRAMES} "
        f"messages missing"
    )
