"""Trajectories: derivatives consistent with positions, end conditions, CSV input, envelope."""

import math
import re

import pytest

from rcm_hil.trajectories.csv_file import CsvParams, CsvTrajectory, TrajectorySamples
from rcm_hil.trajectories.envelope import EnvelopeLimits, TrajectoryEnvelopeError, check_envelope
from rcm_hil.trajectories.multisine import MultisineParams
from rcm_hil.trajectories.quintic import QuinticParams
from rcm_hil.trajectories.registry import TRAJECTORY_TYPES, build_trajectory
from rcm_hil.trajectories.sinusoid import SinusoidParams


@pytest.fixture
def csv_path(tmp_path):
    path = tmp_path / "reference.csv"
    rows = ["t,q5,q6,q7"]
    for k in range(41):
        t = 0.05 * k
        rows.append(f"{t},{0.2 * math.sin(t)},{-0.1 * t},{0.1 + 0.01 * math.sin(2 * t)}")
    path.write_text("\n".join(rows) + "\n")
    return path


def _all_trajectories(csv_path):
    return {
        "sinusoid": build_trajectory(SinusoidParams()),
        "multisine": build_trajectory(MultisineParams()),
        "quintic": build_trajectory(QuinticParams()),
        "csv": build_trajectory(CsvParams(path=str(csv_path))),
    }


def test_registry_covers_the_four_types():
    assert set(TRAJECTORY_TYPES) == {"sinusoid", "multisine", "quintic", "csv"}
    assert all(name == cls.TYPE for name, cls in TRAJECTORY_TYPES.items())


@pytest.mark.parametrize("name", ["sinusoid", "multisine", "quintic", "csv"])
def test_velocity_and_acceleration_are_the_derivatives(name, csv_path):
    traj = _all_trajectories(csv_path)[name]
    h = 1e-5
    for t in (0.11, 0.73, 1.234, 1.61):
        before, now, after = traj.sample(t - h), traj.sample(t), traj.sample(t + h)
        for j in range(3):
            assert now.dq[j] == pytest.approx((after.q[j] - before.q[j]) / (2 * h), abs=1e-6)
            assert now.ddq[j] == pytest.approx((after.dq[j] - before.dq[j]) / (2 * h), abs=1e-4)


def test_quintic_starts_and_ends_at_rest_with_the_known_peak_speed():
    p = QuinticParams(start=(0.0, 0.0, 0.1), goal=(0.4, -0.2, 0.12), duration=2.0, start_time=0.5)
    traj = build_trajectory(p)
    for t in (0.0, 0.5, 2.5, 9.0):
        s = traj.sample(t)
        assert s.dq == (0.0, 0.0, 0.0) and s.ddq == (0.0, 0.0, 0.0)
    assert traj.sample(9.0).q == pytest.approx(p.goal)
    assert traj.sample(1.5).dq == pytest.approx(
        (1.875 * 0.4 / 2, -1.875 * 0.2 / 2, 1.875 * 0.02 / 2)
    )


def test_csv_passes_through_its_samples(csv_path):
    traj = build_trajectory(CsvParams(path=str(csv_path)))
    assert traj.sample(0.5).q == pytest.approx(
        (0.2 * math.sin(0.5), -0.05, 0.1 + 0.01 * math.sin(1.0)), abs=1e-12
    )
    assert traj.sample(-1.0).dq == (0.0, 0.0, 0.0)
    assert traj.sample(10.0).q == pytest.approx(
        (0.2 * math.sin(2.0), -0.2, 0.1 + 0.01 * math.sin(4.0))
    )


def test_csv_uses_given_velocities():
    samples = TrajectorySamples(
        t=(0.0, 1.0), q=((0.0,) * 3, (1.0,) * 3), dq=((0.0,) * 3, (0.0,) * 3)
    )
    mid = CsvTrajectory(samples).sample(0.5)
    assert mid.q == pytest.approx((0.5,) * 3)
    assert mid.dq == pytest.approx((1.5,) * 3)  # Hermite with zero end slopes: 1.5·Δq/T


def test_csv_errors_name_the_problem(tmp_path):
    missing = tmp_path / "missing.csv"
    missing.write_text("t,q5,q6\n0,0,0\n")
    with pytest.raises(ValueError, match=r"missing column.*q7"):
        build_trajectory(CsvParams(path=str(missing)))
    bad = tmp_path / "bad.csv"
    bad.write_text("t,q5,q6,q7\n0,0,0,0\n1,x,0,0\n")
    with pytest.raises(ValueError, match=re.escape("bad.csv:3: not a number")):
        build_trajectory(CsvParams(path=str(bad)))
    backwards = tmp_path / "backwards.csv"
    backwards.write_text("t,q5,q6,q7\n0,0,0,0\n0,1,0,0\n")
    with pytest.raises(ValueError, match="increase strictly"):
        build_trajectory(CsvParams(path=str(backwards)))


def test_default_trajectories_are_inside_the_envelope(csv_path):
    for traj in _all_trajectories(csv_path).values():
        check_envelope(traj, 10.0, EnvelopeLimits())


def test_joint_7_too_fast_is_named_with_time_value_and_limit():
    # 20 mm at 0.25 Hz peaks at 2π·0.25·0.02 = 31.4 mm/s, at t = 0
    traj = build_trajectory(SinusoidParams(amplitude=(0.3, 0.3, 0.02)))
    with pytest.raises(TrajectoryEnvelopeError) as info:
        check_envelope(traj, 10.0, EnvelopeLimits())
    err = info.value
    assert (err.joint, err.quantity, err.time, err.limit) == (7, "translational speed", 0.0, 0.03)
    assert err.value == pytest.approx(2 * math.pi * 0.25 * 0.02)
    assert "joint 7" in str(err) and "m/s" in str(err) and "t = 0.0000 s" in str(err)
    assert isinstance(err, ValueError)


def test_rotary_speed_violation_reports_the_first_instant():
    # quintic peak 1.875·1.2/2 = 1.125 rad/s > π/3 on joint 6, first exceeded after mid-move
    traj = build_trajectory(
        QuinticParams(start=(0.0, 0.0, 0.1), goal=(0.0, 1.2, 0.1), duration=2.0, start_time=0.0)
    )
    with pytest.raises(TrajectoryEnvelopeError) as info:
        check_envelope(traj, 3.0, EnvelopeLimits())
    err = info.value
    assert err.joint == 6 and err.unit == "rad/s" and err.limit == pytest.approx(math.pi / 3)
    assert 0.0 < err.time < 1.0 and err.value > math.pi / 3
    assert abs(traj.sample(err.time - 1e-3).dq[1]) <= math.pi / 3


def test_frequency_above_3_hz_is_rejected():
    traj = build_trajectory(
        SinusoidParams(amplitude=(0.01, 0.0, 0.0), frequency_hz=(4.0, 0.25, 0.25))
    )
    with pytest.raises(TrajectoryEnvelopeError, match="joint 5: frequency 4 Hz"):
        check_envelope(traj, 1.0, EnvelopeLimits())


def test_a_reference_beyond_the_position_limits_is_refused_at_its_first_instant():
    # 0.5 rad of amplitude on joint 5 against a range of ±0.4 rad: above first, at
    # sin(2π·0.25·t) = 0.8, t = asin(0.8) / (π/2) = 0.5903 s
    traj = build_trajectory(
        SinusoidParams(amplitude=(0.5, 0.0, 0.0), frequency_hz=(0.25, 0.25, 0.25))
    )
    limits = ((-0.4, -1.0, -0.05), (0.4, 1.0, 0.25))
    with pytest.raises(TrajectoryEnvelopeError) as info:
        check_envelope(traj, 4.0, EnvelopeLimits(max_rotary_speed=1.0), limits)
    err = info.value
    assert (err.joint, err.quantity, err.unit, err.limit) == (5, "position", "rad", 0.4)
    assert err.time == pytest.approx(math.asin(0.8) / (math.pi / 2), abs=1e-3)
    below = ((-0.4, -1.0, 0.2), (0.6, 1.0, 0.25))  # joint 7 starts at 0.1 m, under 0.2 m
    with pytest.raises(TrajectoryEnvelopeError) as info:
        check_envelope(traj, 4.0, EnvelopeLimits(max_rotary_speed=1.0), below)
    assert (info.value.joint, info.value.limit, info.value.time) == (7, 0.2, 0.0)
    check_envelope(
        traj, 4.0, EnvelopeLimits(max_rotary_speed=1.0), ((-0.6, -1.0, 0.0), (0.6, 1.0, 0.25))
    )  # inside: no error
