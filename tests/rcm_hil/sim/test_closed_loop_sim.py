"""In-process closed loop: wire-faithful timing and units, and the paper's acceptance scenario."""

import numpy as np
import pytest

from plant_emulator.params import default_plant_params
from rcm_hil.analysis.metrics import tracking_metrics
from rcm_hil.controllers.base import Internals
from rcm_hil.controllers.registry import CONTROLLER_TYPES, build_controller
from rcm_hil.hardware.transmission import (
    TransmissionParams,
    default_transmissions,
    motor_per_joint,
)
from rcm_hil.model import ModelParams, NominalModel
from rcm_hil.sim.closed_loop import simulate
from rcm_hil.trajectories.envelope import EnvelopeLimits, check_envelope
from rcm_hil.trajectories.quintic import Quintic, QuinticParams
from rcm_hil.trajectories.sinusoid import Sinusoid, SinusoidParams

PLANT = default_plant_params()
TRANSMISSIONS = default_transmissions()
HOLD = Quintic(QuinticParams(start=PLANT.q0, goal=PLANT.q0))


class _StepAt:
    """Stateless test controller: zero torque, then a constant torque from cycle k_on on."""

    def __init__(self, k_on: int, tau: tuple[float, float, float], dt: float) -> None:
        self.k_on, self.tau, self.dt = k_on, tau, dt

    def initial_state(self) -> None:
        return None

    def update(self, t, state, ref, meas, dt):
        on = round(t / self.dt) >= self.k_on
        return (self.tau if on else (0.0, 0.0, 0.0)), None, Internals(e=(0.0,) * 3, s=(0.0,) * 3)


def test_a_command_acts_one_period_after_the_sample_it_came_from():
    dt = 1e-3
    # large enough to break joint 5 loose of its 6 N·m Coulomb friction at once
    result = simulate(PLANT, _StepAt(5, (60.0, 0.0, 0.0), dt), HOLD, TRANSMISSIONS, 0.012, dt)
    moving = np.flatnonzero(np.abs(result.dq[:, 0]) > 0.0)
    # computed from the sample at SYNC 5, applied from SYNC 6: first motion seen at SYNC 7
    assert moving[0] == 7


def test_the_controller_sees_the_wire_quantisation():
    dt = 1e-3
    result = simulate(PLANT, _StepAt(0, (0.123, 0.0, 10.0), dt), HOLD, TRANSMISSIONS, 0.05, dt)
    quantum = np.array([tr.rated_torque / 1000 * motor_per_joint(tr) for tr in TRANSMISSIONS])
    np.testing.assert_allclose(result.tau_wire / quantum, np.round(result.tau_wire / quantum),
                               atol=1e-9)
    assert result.permille[-1, 0] == round(0.123 / quantum[0])
    count = 2 * np.pi / np.array([tr.counts_per_rev * motor_per_joint(tr) for tr in TRANSMISSIONS])
    assert np.all(np.abs(result.q_meas - result.q) <= count + 1e-12)


def test_reversed_transmissions_are_rejected():
    flipped = (TransmissionParams(4096, 350.0, 0.0, 0.2, sign=-1), *TRANSMISSIONS[1:])
    with pytest.raises(ValueError, match="sign"):
        simulate(PLANT, _StepAt(0, (0.0,) * 3, 1e-3), HOLD, flipped, 0.01)


def test_runs_are_deterministic():
    model = NominalModel(ModelParams())
    controller = build_controller(CONTROLLER_TYPES["fsmcc"](), model)
    first = simulate(PLANT, controller, Sinusoid(SinusoidParams()), TRANSMISSIONS, 0.3)
    second = simulate(PLANT, controller, Sinusoid(SinusoidParams()), TRANSMISSIONS, 0.3)
    np.testing.assert_array_equal(first.q, second.q)
    np.testing.assert_array_equal(first.tau, second.tau)


# --- acceptance: default scenario (10 s, paper parameters, nominal model) -------------------

DURATION = 10.0


def _default_run(name: str):
    trajectory = Sinusoid(SinusoidParams())
    check_envelope(trajectory, DURATION, EnvelopeLimits())
    controller = build_controller(CONTROLLER_TYPES[name](), NominalModel(ModelParams()))
    r = simulate(PLANT, controller, trajectory, TRANSMISSIONS, DURATION)
    return tracking_metrics(r.q, r.q_ref, r.dq, r.dq_ref, r.tau, r.dt)


@pytest.fixture(scope="module")
def smc_metrics():
    return _default_run("smc")


@pytest.fixture(scope="module")
def fsmcc_metrics():
    return _default_run("fsmcc")


@pytest.fixture(scope="module")
def pid_metrics():
    return _default_run("pid")


# Bounded: no controller lets the error grow to the size of the motion itself
# (0.3 rad on joints 5, 6; 15 mm on joint 7).
BOUND = np.array([0.3, 0.3, 0.015])


@pytest.mark.parametrize("metrics", ["pid_metrics", "smc_metrics", "fsmcc_metrics"])
def test_every_controller_keeps_the_error_bounded(metrics, request):
    m = request.getfixturevalue(metrics)
    assert np.all(np.isfinite(m.max_error))
    assert np.all(m.max_error < BOUND)


# runs after the bounded tests so each fixture's 10 s simulation is charged to its own test
def test_fsmcc_tracks_joints_5_and_6_better_than_smc(smc_metrics, fsmcc_metrics):
    assert fsmcc_metrics.rms_error[0] < smc_metrics.rms_error[0]
    assert fsmcc_metrics.rms_error[1] < smc_metrics.rms_error[1]
