"""Regression: 200 updates of each controller reproduce outputs frozen from the first version.

The literals were printed by the generic-DH implementation before the hot path was rewritten in
closed form; the rewrite must compute the same control law, so every value has to agree within
1e-9 relative. The absolute floor of 1e-15 only serves components that are rounding residues of
an exact zero (joint 7's PID integral ends at −8e-20 rad·s): no relative bound exists there.
"""

import dataclasses
import math

import pytest

from rcm_hil.controllers.fsmcc import FsmccParams, FsmccState, FuzzySlidingModeController
from rcm_hil.controllers.pid import PidController, PidParams, PidState
from rcm_hil.controllers.smc import SlidingModeController, SmcParams
from rcm_hil.joint_values import Measurement, Setpoint
from rcm_hil.model import ModelParams, NominalModel

DT = 1e-3
STEPS = 200
SAMPLED = (0, 57, 123, 199)
REL, ABS = 1e-9, 1e-15


def _inputs(k: int) -> tuple[float, Setpoint, Measurement]:
    """A fixed, smooth reference and a measurement off it whose s changes sign on every joint."""
    t = k * DT
    w = 2.0 * math.pi * 2.0
    ref = Setpoint(
        q=(0.4 * math.sin(w * t), -0.3 * math.cos(0.7 * w * t), 0.1 + 0.05 * math.sin(1.3 * w * t)),
        dq=(
            0.4 * w * math.cos(w * t),
            0.21 * w * math.sin(0.7 * w * t),
            0.065 * w * math.cos(1.3 * w * t),
        ),
        ddq=(
            -0.4 * w * w * math.sin(w * t),
            0.147 * w * w * math.cos(0.7 * w * t),
            -0.0845 * w * w * math.sin(1.3 * w * t),
        ),
    )
    e = (
        0.02 * math.sin(3.1 * w * t + 0.3),
        -0.015 * math.cos(2.3 * w * t),
        0.004 * math.sin(5.0 * w * t),
    )
    de = (
        0.3 * math.cos(3.3 * w * t + 0.1),
        0.25 * math.sin(2.9 * w * t + 0.5),
        0.02 * math.cos(4.1 * w * t),
    )
    meas = Measurement(
        q=tuple(ref.q[i] + e[i] for i in range(3)), dq=tuple(ref.dq[i] + de[i] for i in range(3))
    )
    return t, ref, meas


NOMINAL = NominalModel(ModelParams())
# The gains the literals were printed with (the first version's defaults): this test pins the
# control law, not the defaults (test_pid_tuning.py checks those).
FROZEN_PID = PidParams(
    kp=(200.0, 200.0, 9600.0),
    ki=(400.0, 400.0, 19200.0),
    kd=(20.0, 20.0, 1200.0),
    derivative_filter=0.005,
)
MISMATCHED = NominalModel(ModelParams(mass_scale=0.8, viscous=(0.5, 0.4, 3.0)))


def _controller(case: str):
    return {
        "pid": lambda: PidController(FROZEN_PID, NOMINAL),
        "pid_gravity": lambda: PidController(
            dataclasses.replace(FROZEN_PID, gravity_compensation=True), MISMATCHED
        ),
        "smc": lambda: SlidingModeController(SmcParams(), NOMINAL),
        "smc_sgn_desired": lambda: SlidingModeController(
            SmcParams(switching="sgn", gravity_at="desired"), MISMATCHED
        ),
        "fsmcc": lambda: FuzzySlidingModeController(FsmccParams(), NOMINAL),
        "fsmcc_sat_measured_bounded": lambda: FuzzySlidingModeController(
            FsmccParams(
                robust="sat",
                gravity_at="measured",
                theta_bound=2.0,
                theta_initial=(0.5, -0.25, 0.0, 0.25, 1.0),
            ),
            MISMATCHED,
        ),
    }[case]()


_E = (0.01960840306858594, -0.012930280017263068, -0.000251162078117248)
_S_SLIDING = (0.052689927592591446, 0.11939962982780344, -0.01603680200061905)
_PID_STATE = PidState(
    integral=(0.0006042550602323805, 0.00024907710768959823, -8.24798332388875e-20),
    de_filtered=(-0.08500365753451829, 0.23551180465251922, -0.016124855571891146),
    started=True,
)

# case: (torques at the SAMPLED steps, final state, final (e, s, f_hat, theta))
REFERENCE = {
    "pid": (
        {
            0: (-7.15210581831352, 0.6028723069789876, -24.00000000000002),
            57: (1.0318780721875704, -3.3401937074366255, 34.75146592702849),
            123: (1.9471283027611435, 2.0583663208944234, -61.78193876463208),
            199: (-2.4554661258923396, -2.2289830446805157, 21.756160324295106),
        },
        _PID_STATE,
        (_E, _PID_STATE.de_filtered, None, None),
    ),
    "pid_gravity": (
        {
            0: (-8.827964619049377, -1.6053009212810876, -27.897191161178792),
            57: (-1.7507684990690606, -5.617831375853864, 31.089504294423506),
            123: (-0.9580857418674555, -0.9258225991981415, -64.9150347873694),
            199: (-4.742881335681951, -6.756185086304788, 19.316661800701418),
        },
        _PID_STATE,
        (_E, _PID_STATE.de_filtered, None, None),
    ),
    "smc": (
        {
            0: (-14.500232348299532, 21.338152855113698, -24.60497992882637),
            57: (-46.18680718112228, 10.845380248915552, -1007.9830202219526),
            123: (-73.38563993416682, 10.938528976859068, -1179.9610214602087),
            199: (-40.20368640288979, -12.78610168104697, 149.91021313833753),
        },
        None,
        (_E, _S_SLIDING, None, None),
    ),
    "smc_sgn_desired": (
        {
            0: (-11.394508224923118, 20.28300325041145, -22.31763582207296),
            57: (-41.845507038026255, 10.031079697662985, -1003.2097800301631),
            123: (-69.94186668722512, 11.670532644129695, -1179.349355306415),
            199: (-42.29662728001709, -10.631301051286233, 149.14001541548802),
        },
        None,
        (_E, _S_SLIDING, None, None),
    ),
    "fsmcc": (
        {
            0: (-14.465317473852334, 22.244031929346903, -25.73878117130682),
            57: (-69.97562145740365, -3.755516702464849, -1007.0418519627254),
            123: (-54.009688283863355, -3.2401729507284056, -1180.6262222152639),
            199: (-64.95286276891332, -32.98512193622329, 151.2439548858445),
        },
        FsmccState(
            theta=(
                (
                    -30.0,
                    -24.582316326862042,
                    -7.869258436561595,
                    -1.9955087265272304,
                    18.616607674107843,
                ),
                (
                    -8.287202200934201,
                    -11.428359635125927,
                    -15.227656466415707,
                    -19.7721779526958,
                    -25.252127893711855,
                ),
            )
        ),
        (
            _E,
            _S_SLIDING,
            (-24.118213742473852, -20.061422514684715, 0.0),
            (
                (
                    -30.0,
                    -24.446837214121985,
                    -7.811794285183755,
                    -1.972452184141765,
                    18.6253587991883,
                ),
                (
                    -8.238599268454621,
                    -11.331740567754636,
                    -15.045964494844812,
                    -19.448970651540847,
                    -24.70825286801054,
                ),
            ),
        ),
    ),
    "fsmcc_sat_measured_bounded": (
        {
            0: (-10.707001453778604, 19.63982078733827, -21.170594828088607),
            57: (-42.338810999433534, 8.03228791462457, -1004.1528754104176),
            123: (-68.68382540746448, 13.30707823105117, -1178.6961608931272),
            199: (-43.64992696395512, -12.376091898354534, 147.8211324234843),
        },
        FsmccState(
            theta=(
                (-2.0, -2.0, -2.0, -2.0, -2.0),
                (-0.503010214070689, -1.0806136992236788, -2.0, -2.0, -2.0),
            )
        ),
        (
            _E,
            _S_SLIDING,
            (-2.0, -1.8548690394615832, 0.0),
            (
                (-2.0, -2.0, -2.0, -2.0, -2.0),
                (-0.45440728159110866, -0.9839946318523882, -2.0, -2.0, -2.0),
            ),
        ),
    ),
}


def _assert_close(actual, expected, where: str) -> None:
    """Same nesting and types; floats within REL (ABS floor), everything else equal."""
    if isinstance(expected, float):
        assert isinstance(actual, float), where
        assert math.isclose(actual, expected, rel_tol=REL, abs_tol=ABS), (
            f"{where}: {actual!r} != {expected!r}"
        )
    elif isinstance(expected, tuple):
        assert isinstance(actual, tuple) and len(actual) == len(expected), where
        for i, (a, b) in enumerate(zip(actual, expected, strict=True)):
            _assert_close(a, b, f"{where}[{i}]")
    else:
        assert actual == expected, where


def _state_values(state):
    if isinstance(state, PidState):
        return (state.integral, state.de_filtered, state.started)
    if isinstance(state, FsmccState):
        return state.theta
    return state


@pytest.mark.parametrize("case", sorted(REFERENCE))
def test_200_updates_reproduce_the_frozen_reference(case):
    controller = _controller(case)
    torques_expected, state_expected, internals_expected = REFERENCE[case]
    state = controller.initial_state()
    for k in range(STEPS):
        t, ref, meas = _inputs(k)
        tau, state, internals = controller.update(t, state, ref, meas, DT)
        if k in torques_expected:
            _assert_close(tau, torques_expected[k], f"{case} τ at step {k}")
    assert type(state) is type(state_expected)
    _assert_close(_state_values(state), _state_values(state_expected), f"{case} final state")
    _assert_close(
        (internals.e, internals.s, internals.f_hat, internals.theta),
        internals_expected,
        f"{case} final internals",
    )
