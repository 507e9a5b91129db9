"""The approach move: a quintic per joint from where the joints are to the trajectory's first
point, at its initial velocity and acceleration, within the approach's speed and acceleration,
a whole number of periods long; the controller's output weighed in smoothly."""

import pytest

from rcm_hil.trajectories.approach import (
    ApproachError,
    ApproachLimits,
    check_reachable,
    needs_approach,
    plan_approach,
)
from rcm_hil.trajectories.quintic import Quintic, QuinticParams, QuinticSegment
from rcm_hil.trajectories.sinusoid import Sinusoid, SinusoidParams

PERIOD = 0.001  # s
FIRST = Sinusoid(SinusoidParams()).sample(0.0)  # (0, 0, 0.1), moving at 0.47 rad/s
LIMITS = ApproachLimits()


def test_a_segment_meets_its_six_boundary_conditions():
    segment = QuinticSegment.between((0.1, -0.2, 0.3), (0.5, 0.47, -1.0), 0.7)
    assert segment.at(0.0) == pytest.approx((0.1, -0.2, 0.3), abs=1e-12)
    assert segment.at(0.7) == pytest.approx((0.5, 0.47, -1.0), abs=1e-12)


def test_a_rest_to_rest_segment_is_the_quintic_trajectory():
    move = Quintic(
        QuinticParams(start=(0.0, 0.0, 0.1), goal=(0.3, -0.3, 0.12), duration=2.0, start_time=0.0)
    )
    segment = QuinticSegment.between((0.0, 0.0, 0.0), (0.3, 0.0, 0.0), 2.0)
    for t in (0.1, 0.7, 1.0, 1.9):
        assert segment.at(t) == pytest.approx(
            (move.sample(t).q[0], move.sample(t).dq[0], move.sample(t).ddq[0]), abs=1e-12
        )


@pytest.mark.parametrize("start", [(0.135, 0.135, 0.1068), (-0.3, 0.2, 0.09), (0.0, -0.15, 0.1)])
def test_the_plan_ends_on_the_first_point_within_the_limits(start):
    plan = plan_approach(start, FIRST, LIMITS, PERIOD)
    assert plan.duration == pytest.approx(plan.cycles * PERIOD)
    begin, end = plan.sample(0.0), plan.sample(plan.duration)
    assert begin.q == pytest.approx(start, abs=1e-12)
    assert begin.dq == (0.0, 0.0, 0.0)
    # the path holds still while the controller's output is weighed in
    assert plan.ramp == pytest.approx(LIMITS.gain_ramp)
    assert plan.sample(plan.ramp) == begin
    assert end.q == pytest.approx(FIRST.q, abs=1e-12)
    assert end.dq == pytest.approx(FIRST.dq, abs=1e-12)  # the ramp-in: tracking's own speed
    assert end.ddq == pytest.approx(FIRST.ddq, abs=1e-9)
    for i in range(plan.cycles * 10 + 1):  # ten times finer than the cycles
        point = plan.sample(i * PERIOD / 10)
        for j in range(3):
            assert abs(point.dq[j]) <= LIMITS.max_speed[j]
            assert abs(point.ddq[j]) <= LIMITS.max_acceleration[j]


def test_the_plan_is_the_shortest_whole_number_of_periods_within_the_limits():
    plan = plan_approach((0.135, 0.135, 0.1068), FIRST, LIMITS, PERIOD)
    tighter = ApproachLimits(max_speed=(0.6, 0.6, 0.025), max_acceleration=(2.0, 2.0, 0.1))
    slower = plan_approach((0.135, 0.135, 0.1068), FIRST, tighter, PERIOD)
    assert slower.cycles > plan.cycles
    assert plan.duration < 1.0  # s: short enough for the bench's tests


def test_joints_within_the_tolerance_need_no_approach():
    assert not needs_approach((0.0005, -0.0005, 0.10005), FIRST, LIMITS)
    assert needs_approach((0.0, 0.002, 0.1), FIRST, LIMITS)
    assert needs_approach((0.0, 0.0, 0.1002), FIRST, LIMITS)


def test_an_initial_speed_beyond_the_approach_speed_is_refused_naming_the_joint():
    with pytest.raises(ApproachError, match=r"joint 5: .*0\.4712 rad/s.*max_speed 0\.3"):
        check_reachable(FIRST, ApproachLimits(max_speed=(0.3, 0.8, 0.03)))


def test_limits_must_be_positive_three_vectors():
    with pytest.raises(ValueError, match="max_speed"):
        ApproachLimits(max_speed=(0.8, 0.0, 0.03))
    with pytest.raises(ValueError, match="3 components"):
        ApproachLimits(max_acceleration=(1.0, 1.0))


def test_the_gain_rises_smoothly_from_zero_to_one_over_the_ramp():
    plan = plan_approach((0.135, 0.135, 0.1068), FIRST, LIMITS, PERIOD)
    ramp = LIMITS.gain_ramp
    assert plan.gain(0.0) == 0.0
    assert plan.gain(ramp / 2) == pytest.approx(0.5)
    assert plan.gain(ramp) == 1.0 and plan.gain(plan.duration) == 1.0
    weights = [plan.gain(i * PERIOD) for i in range(round(ramp / PERIOD) + 1)]
    assert weights == sorted(weights)
    assert weights[1] < 0.01  # no step at the start
