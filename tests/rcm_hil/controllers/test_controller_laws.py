"""The control laws: eq. 6 / 9 (SMC), eqs. 10–12 (FSMCC), the PID baseline, the registry."""

import dataclasses
import math
import typing

import pytest

from rcm_hil.controllers.base import Internals
from rcm_hil.controllers.fsmcc import FsmccParams, FsmccState, FuzzySlidingModeController
from rcm_hil.controllers.fuzzy import fuzzy_basis
from rcm_hil.controllers.pid import PidController, PidParams
from rcm_hil.controllers.registry import CONTROLLER_TYPES, build_controller
from rcm_hil.controllers.smc import SlidingModeController, SmcParams
from rcm_hil.joint_values import Measurement, Setpoint
from rcm_hil.model import ModelParams, NominalModel

MODEL = NominalModel(ModelParams())
DT = 1e-3
REF = Setpoint(q=(0.2, -0.1, 0.1), dq=(0.3, 0.2, 0.01), ddq=(-0.5, 0.4, 0.0))


def _on_reference() -> Measurement:
    return Measurement(q=REF.q, dq=REF.dq)


def _offset(de: tuple, e: tuple = (0.0, 0.0, 0.0)) -> Measurement:
    return Measurement(
        q=tuple(REF.q[i] + e[i] for i in range(3)), dq=tuple(REF.dq[i] + de[i] for i in range(3))
    )


def _matvec_plus(m, a, c, v, g):
    """m·a + c·v + g, written out independently of the model's fused form."""
    return tuple(sum(m[i][j] * a[j] + c[i][j] * v[j] for j in range(3)) + g[i] for i in range(3))


def _inverse_dynamics(q, dq, ddq):
    m, c, g = MODEL.dynamics(q, dq)
    return _matvec_plus(m, ddq, c, dq, g)


@pytest.mark.parametrize("name", ["pid", "smc", "fsmcc"])
def test_update_is_pure(name):
    controller = build_controller(CONTROLLER_TYPES[name](), MODEL)
    state = controller.initial_state()
    meas = _offset((0.01, -0.02, 0.001), (0.003, 0.001, -0.0005))
    first = controller.update(0.0, state, REF, meas, DT)
    again = controller.update(0.0, state, REF, meas, DT)
    assert first == again
    assert isinstance(first[2], Internals)


def test_registry_names_and_defaults_follow_table_ii():
    assert set(CONTROLLER_TYPES) == {"pid", "smc", "fsmcc"}
    for name, params_type in CONTROLLER_TYPES.items():
        assert name == params_type.TYPE
        for f in dataclasses.fields(params_type):
            assert f.metadata.get("doc"), f"{name}.{f.name} lacks a doc"
    fsmcc = FsmccParams()
    assert (fsmcc.lam, fsmcc.a, fsmcc.w, fsmcc.gamma) == (
        (10.0, 10.0, 10.0),
        (20.0, 20.0, 20.0),
        (1.5, 1.5, 1.5),
        1e-4,
    )
    assert fsmcc.centres == pytest.approx(
        (-math.pi / 6, -math.pi / 12, 0.0, math.pi / 12, math.pi / 6)
    )
    assert fsmcc.width == pytest.approx(math.pi / 2)
    assert (SmcParams().lam, SmcParams().a) == ((10.0, 10.0, 10.0), (20.0, 20.0, 20.0))
    assert isinstance(build_controller(SmcParams(), MODEL), SlidingModeController)
    assert isinstance(build_controller(FsmccParams(), MODEL), FuzzySlidingModeController)
    assert isinstance(build_controller(PidParams(), MODEL), PidController)


def test_wrong_vector_length_is_rejected():
    with pytest.raises(ValueError, match="lam must have 3 components"):
        SmcParams(lam=(10.0, 10.0))


def test_smc_on_the_reference_is_inverse_dynamics():
    tau, _, internals = SlidingModeController(SmcParams(), MODEL).update(
        0.0, None, REF, _on_reference(), DT
    )
    assert internals.s == (0.0, 0.0, 0.0)
    assert tau == pytest.approx(_inverse_dynamics(REF.q, REF.dq, REF.ddq), rel=1e-12)


@pytest.mark.parametrize("switching", ["sat", "sgn"])
def test_smc_switching_term_inside_the_boundary_layer(switching):
    params = SmcParams(
        switching=switching, a=(0.0, 0.0, 0.0), boundary_layer=(0.1, 0.1, 0.1), lam=(0.0, 0.0, 0.0)
    )
    controller = SlidingModeController(params, MODEL)
    # a velocity error only and λ = 0: s = ė, and q̇_r, q̈_r equal the set point's
    de = (0.02, -0.05, 0.0)
    tau, _, internals = controller.update(0.0, None, REF, _offset(de), DT)
    assert internals.s == pytest.approx(de)
    model_part = _model_part(_offset(de))
    expected = {"sat": (1.5 * 0.2, -1.5 * 0.5, 0.0), "sgn": (1.5, -1.5, 0.0)}[switching]
    for i in range(3):
        assert model_part[i] - tau[i] == pytest.approx(expected[i], rel=1e-9, abs=1e-12)


def _model_part(meas: Measurement, q_gravity=None):
    m, c, g = MODEL.dynamics(meas.q, meas.dq, q_gravity)
    return _matvec_plus(m, REF.ddq, c, REF.dq, g)


def test_smc_gain_on_s_outside_the_boundary_layer():
    controller = SlidingModeController(SmcParams(lam=(0.0, 0.0, 0.0)), MODEL)
    de = (0.5, -0.5, 0.2)  # |s| > Δ = 0.1: the switching term is K·sgn(s)
    tau, _, _ = controller.update(0.0, None, REF, _offset(de), DT)
    model_part = _model_part(_offset(de))
    for i in range(3):
        assert model_part[i] - tau[i] == pytest.approx(20.0 * de[i] + math.copysign(1.5, de[i]))


def test_fuzzy_basis_is_a_partition_of_unity():
    centres, width = FsmccParams().centres, FsmccParams().width
    for x in (-50.0, -1.0, -0.3, 0.0, 0.1, 0.5, 3.0, 50.0):
        xi = fuzzy_basis(x, centres, width)
        assert sum(xi) == pytest.approx(1.0, abs=1e-15)
        assert min(xi) > 0.0
        assert xi.index(max(xi)) == min(range(5), key=lambda k: abs(x - centres[k]))
    assert fuzzy_basis(0.2, centres, width) == pytest.approx(
        tuple(reversed(fuzzy_basis(-0.2, centres, width)))
    )


def test_fsmcc_adds_the_friction_estimate_on_joints_5_and_6_only():
    params = FsmccParams(w=(0.0, 0.0, 0.0))
    controller = FuzzySlidingModeController(params, MODEL)
    meas = _on_reference()
    base, _, _ = controller.update(0.0, controller.initial_state(), REF, meas, DT)
    # equal consequents c give F̂ = c for every q̇, since ξ sums to 1
    state = FsmccState(theta=((4.0,) * 5, (-2.0,) * 5))
    tau, _, internals = controller.update(0.0, state, REF, meas, DT)
    assert internals.f_hat == pytest.approx((4.0, -2.0, 0.0))
    assert tau[0] - base[0] == pytest.approx(4.0)
    assert tau[1] - base[1] == pytest.approx(-2.0)
    assert tau[2] == base[2]


def test_fsmcc_uses_gravity_at_the_set_point_as_in_eq_12():
    controller = FuzzySlidingModeController(
        FsmccParams(w=(0.0, 0.0, 0.0), a=(0.0, 0.0, 0.0), lam=(0.0, 0.0, 0.0)), MODEL
    )
    meas = Measurement(q=(0.25, -0.05, 0.12), dq=REF.dq)
    tau, _, _ = controller.update(0.0, controller.initial_state(), REF, meas, DT)
    assert tau == pytest.approx(_model_part(meas, q_gravity=REF.q), rel=1e-12)


def test_fsmcc_adaptive_law_is_eq_11():
    params = FsmccParams()
    controller = FuzzySlidingModeController(params, MODEL)
    state = controller.initial_state()
    de = (0.02, -0.01, 0.0)
    _, new_state, internals = controller.update(0.0, state, REF, _offset(de), DT)
    for joint, theta in enumerate(new_state.theta):
        xi = fuzzy_basis(REF.dq[joint] + de[joint], params.centres, params.width)
        expected = tuple(-DT / params.gamma * internals.s[joint] * x for x in xi)
        assert theta == pytest.approx(expected, rel=1e-12)
    # joint 5 runs ahead (s > 0): its forward push shrinks; joint 6 lags: its push grows
    assert all(th < 0.0 for th in new_state.theta[0])
    assert all(th > 0.0 for th in new_state.theta[1])
    assert internals.theta == state.theta


def test_fsmcc_parameters_stay_within_their_bound():
    params = FsmccParams(theta_bound=5.0)
    controller = FuzzySlidingModeController(params, MODEL)
    state = controller.initial_state()
    for _ in range(200):
        _, state, _ = controller.update(0.0, state, REF, _offset((-0.5, 0.5, 0.0)), DT)
    assert max(abs(th) for row in state.theta for th in row) == pytest.approx(5.0)


def test_pid_filtered_derivative_is_a_first_order_lag():
    params = PidParams(kp=(0.0,) * 3, ki=(0.0,) * 3, kd=(1.0,) * 3, derivative_filter=0.009)
    controller = PidController(params, MODEL)
    state = controller.initial_state()
    _, state, _ = controller.update(0.0, state, REF, _on_reference(), DT)
    tau, state, _ = controller.update(DT, state, REF, _offset((1.0, 1.0, 1.0)), DT)
    # backward Euler: ė_f = ė·dt/(T_f + dt) = 0.1 after one period of a unit step
    assert tau == pytest.approx((-0.1, -0.1, -0.1))


def test_pid_integrator_does_not_wind_up_in_saturation():
    params = PidParams(kp=(10.0,) * 3, ki=(100.0,) * 3, kd=(0.0,) * 3, tau_max=(1.0, 1.0, 1.0))
    controller = PidController(params, MODEL)
    state = controller.initial_state()
    error = _offset((0.0, 0.0, 0.0), (0.5, 0.5, 0.5))  # P alone asks −5, beyond the −1 limit
    for _ in range(1000):
        tau, state, _ = controller.update(0.0, state, REF, error, DT)
    assert tau == (-1.0, -1.0, -1.0)
    assert state.integral == (0.0, 0.0, 0.0)
    # once the error reverses, the output leaves saturation at once (nothing to unwind)
    tau, _, _ = controller.update(0.0, state, REF, _offset((0.0,) * 3, (-0.05,) * 3), DT)
    assert tau == pytest.approx((0.5, 0.5, 0.5))


def test_pid_integrates_below_saturation():
    params = PidParams(kp=(0.0,) * 3, ki=(100.0,) * 3, kd=(0.0,) * 3)
    controller = PidController(params, MODEL)
    state = controller.initial_state()
    for _ in range(10):
        tau, state, _ = controller.update(0.0, state, REF, _offset((0.0,) * 3, (0.01,) * 3), DT)
    assert state.integral == pytest.approx((1e-4, 1e-4, 1e-4))
    assert tau == pytest.approx((-0.009, -0.009, -0.009))  # uses the integral before this step


def test_controller_protocol_signature():
    hints = typing.get_type_hints(SlidingModeController.update)
    assert set(hints) >= {"t", "state", "ref", "meas", "dt", "return"}
