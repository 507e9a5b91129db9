"""Protective-stop decisions: torque clamp, non-finite commands, motion limits, network events."""

import math

import pytest

from drivers.cia402.states import PowerState
from drivers.codec.emcy import Emcy
from drivers.codec.frame import Frame
from drivers.codec.nmt import NmtState
from drivers.master.events import (
    BadFrame,
    BootTimeout,
    BootUp,
    BusErrorSeen,
    EmcyReceived,
    HeartbeatLost,
    HeartbeatSeen,
    LeftOperation,
    PowerStateChanged,
)
from drivers.transport.can_port import BusError, BusErrorKind
from rcm_hil.loop.safety import SafetyLimits, StopCause, check_motion, clamp_command, stop_cause_of

LIMITS = SafetyLimits(
    q_min=(-1.0, -0.5, 0.0),
    q_max=(1.0, 0.5, 0.2),
    dq_max=(1.5, 1.25, 0.08),
    tau_max=(60.0, 40.0, 300.0),
    tracking_error_max=(0.2, 0.1, 0.02),
)
ZERO = (0.0, 0.0, 0.0)
INSIDE = (0.0, 0.0, 0.1)  # joint 7 is inside [0, 0.2] m


def test_command_within_limits_passes_unchanged():
    assert clamp_command((59.5, -40.0, 0.0), LIMITS) == ((59.5, -40.0, 0.0), False)


def test_command_beyond_limits_is_clamped_per_joint_and_flagged():
    assert clamp_command((61.0, -41.0, 12.0), LIMITS) == ((60.0, -40.0, 12.0), True)
    assert clamp_command((0.0, 0.0, -1e6), LIMITS) == ((0.0, 0.0, -300.0), True)


@pytest.mark.parametrize(
    ("tau", "joint", "value"),
    [
        ((math.nan, 0.0, 0.0), "joint 5", "nan"),
        ((0.0, math.inf, 0.0), "joint 6", "inf"),
        ((0.0, 0.0, -math.inf), "joint 7", "-inf"),
    ],
)
def test_non_finite_command_is_a_stop_naming_the_joint(tau, joint, value):
    cause = clamp_command(tau, LIMITS)
    assert isinstance(cause, StopCause)
    assert cause.kind == "non-finite command"
    assert joint in cause.detail and value in cause.detail
    assert str(cause) == f"non-finite command: {cause.detail}"


def test_motion_inside_every_limit_is_fine():
    assert check_motion(INSIDE, (1.4, -1.2, 0.07), (0.19, -0.09, 0.019), LIMITS) is None


@pytest.mark.parametrize(
    ("q", "dq", "e", "kind", "names"),
    [
        ((1.25, 0.0, 0.1), ZERO, ZERO, "position limit", ("joint 5", "1.25", "[-1.0, 1.0]")),
        ((0.0, 0.0, -0.01), ZERO, ZERO, "position limit", ("joint 7", "-0.01", "[0.0, 0.2]")),
        (INSIDE, (0.0, -1.5, 0.0), ZERO, "velocity limit", ("joint 6", "-1.5", "1.25")),
        (INSIDE, (0.0, 0.0, 0.09), ZERO, "velocity limit", ("joint 7", "0.09", "0.08")),
        (INSIDE, ZERO, (0.0, 0.125, 0.0), "following error", ("joint 6", "0.125", "0.1")),
        (INSIDE, ZERO, (-0.25, 0.0, 0.0), "following error", ("joint 5", "-0.25", "0.2")),
    ],
)
def test_motion_beyond_a_limit_names_joint_and_value(q, dq, e, kind, names):
    cause = check_motion(q, dq, e, LIMITS)
    assert cause is not None and cause.kind == kind
    for text in names:
        assert text in cause.detail


def test_a_nan_position_is_a_stop_naming_the_joint():
    cause = check_motion((0.0, math.nan, 0.1), ZERO, ZERO, LIMITS)
    assert cause is not None and cause.kind == "non-finite value"
    assert cause.detail == "joint 6 position is nan"


@pytest.mark.parametrize("q_min", [(1.2, -1.2, -0.05), (-1.2, -1.2, 0.3)])
def test_limits_reject_a_position_range_that_is_empty(q_min):
    with pytest.raises(ValueError, match=r"q_min\[\d\]"):
        SafetyLimits(q_min=q_min)


def test_emcy_error_reset_is_not_a_stop():
    assert stop_cause_of(EmcyReceived(5, Emcy(0x0000, 0x00), 1.0)) is None


def test_emcy_is_a_stop_naming_node_code_and_meaning():
    cause = stop_cause_of(EmcyReceived(6, Emcy(0x2310, 0x02), 1.0))
    assert cause is not None and cause.kind == "EMCY"
    assert "node 6" in cause.detail
    assert "0x2310" in cause.detail and "over-current" in cause.detail


@pytest.mark.parametrize(
    ("event", "kind", "node"),
    [
        (HeartbeatLost(7, 0.25, 1.0), "heartbeat lost", "node 7"),
        (BootTimeout(5, 2.0, 1.0), "heartbeat lost", "node 5"),
        (BootUp(6, 1.0), "drive rebooted", "node 6"),
        (LeftOperation(5, PowerState.FAULT, 1.0), "drive left operation", "node 5"),
    ],
)
def test_drive_events_that_end_trust_in_motion_are_stops(event, kind, node):
    cause = stop_cause_of(event)
    assert cause is not None and cause.kind == kind and node in cause.detail


def test_bus_off_is_a_stop_error_passive_is_not():
    bus_off = stop_cause_of(BusErrorSeen(BusError(BusErrorKind.BUS_OFF, 0x40, 1.0), 1.0))
    assert bus_off is not None and bus_off.kind == "bus-off"
    assert "bus-off" in bus_off.detail
    passive = BusErrorSeen(BusError(BusErrorKind.ERROR_PASSIVE, 0x04, 1.0), 1.0)
    assert stop_cause_of(passive) is None


def test_a_send_the_bus_refused_is_a_stop_with_the_bus_words():
    refused = BusError(BusErrorKind.SEND_FAILED, 0, 1.0, "can0: Network is down")
    cause = stop_cause_of(BusErrorSeen(refused, 1.0))
    assert cause is not None and cause.kind == "bus fault"
    assert cause.detail == "CAN send failed: can0: Network is down"


@pytest.mark.parametrize(
    "event",
    [
        HeartbeatSeen(5, NmtState.OPERATIONAL, 1.0),
        PowerStateChanged(6, PowerState.SWITCHED_ON, PowerState.OPERATION_ENABLED, 1.0),
        BadFrame(Frame(0x185, b"\x01"), "TPDO1 needs 8 bytes", 1.0),
        BusErrorSeen(BusError(BusErrorKind.ERROR_WARNING, 0x04, 1.0), 1.0),
    ],
)
def test_events_that_are_only_recorded_are_not_stops(event):
    assert stop_cause_of(event) is None


@pytest.mark.parametrize(
    ("dq", "e", "named"),
    [
        ((math.nan, 0.0, 0.0), ZERO, "joint 5 speed is nan"),
        (ZERO, (0.0, 0.0, math.inf), "joint 7 tracking error is inf"),
    ],
)
def test_a_nan_speed_or_tracking_error_is_a_stop(dq, e, named):
    cause = check_motion(INSIDE, dq, e, LIMITS)
    assert cause is not None and cause.kind == "non-finite value" and cause.detail == named
