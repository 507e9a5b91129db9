"""The default PID gains are the pole placement PidParams and configs/controllers/pid.yaml state,
recomputed here from the nominal model's numbers and Table II's λ."""

import math
from pathlib import Path

import pytest

from rcm_hil.config.bench import load_bench_config
from rcm_hil.controllers.fsmcc import FsmccParams
from rcm_hil.controllers.pid import PidParams
from rcm_hil.model import ModelParams, NominalModel

CONFIG = Path(__file__).parents[3] / "configs" / "bench.yaml"
START_POSE = (0.0, 0.0, 0.1)  # rad, rad, m: configs/plant/rcm_paper.yaml q0
SHIPPED_DIGITS = 1e-4  # the shipped numbers carry five significant digits


def _derived() -> dict[str, tuple[float, ...] | float]:
    m = NominalModel(ModelParams()).M(START_POSE)
    inertia = tuple(m[i][i] for i in range(3))
    lam = FsmccParams().lam
    assert lam == (10.0, 10.0, 10.0)  # Table II: one λ for every joint
    # −3 dB of 1/(1 + jω/p)³ at ω = λ: (1 + (λ/p)²)^(3/2) = √2
    p = lam[0] / math.sqrt(2.0 ** (1.0 / 3.0) - 1.0)
    return {
        "kp": tuple(3.0 * mi * p * p for mi in inertia),
        "ki": tuple(mi * p**3 for mi in inertia),
        "kd": tuple(3.0 * mi * p for mi in inertia),
        "derivative_filter": 1.0 / (10.0 * p),
    }


def test_the_pole_is_at_the_sliding_surface_bandwidth():
    derived = _derived()
    p = 1.0 / (10.0 * derived["derivative_filter"])
    assert abs(1.0 / complex(1.0, 10.0 / p) ** 3) == pytest.approx(1.0 / math.sqrt(2.0))
    assert abs(1.0 / complex(10.0, 10.0)) * 10.0 == pytest.approx(1.0 / math.sqrt(2.0))


def test_reflected_motor_inertia_is_in_the_inertia_the_gains_use():
    m = NominalModel(ModelParams()).M(START_POSE)
    without = NominalModel(ModelParams(reflected_inertia=(0.0, 0.0, 0.0))).M(START_POSE)
    reflected = ModelParams().reflected_inertia
    for i in range(3):
        assert m[i][i] - without[i][i] == pytest.approx(reflected[i])


@pytest.mark.parametrize("source", ["dataclass", "config"])
def test_shipped_defaults_are_the_derivation(source):
    if source == "dataclass":
        params = PidParams()
    else:
        params = load_bench_config(
            CONFIG, ("controller={include: controllers/pid.yaml}",)
        ).controller
        assert isinstance(params, PidParams)
    assert params.gravity_compensation is False
    for name, value in _derived().items():
        assert getattr(params, name) == pytest.approx(value, rel=SHIPPED_DIGITS), name


def test_the_closed_loop_has_a_triple_pole_at_p():
    params, derived = PidParams(), _derived()
    p = 1.0 / (10.0 * derived["derivative_filter"])
    inertia = NominalModel(ModelParams()).M(START_POSE)
    for i in range(3):
        m = inertia[i][i]
        # M s³ + K_d s² + K_p s + K_i at s = −p and its first two derivatives vanish
        poly = (m, params.kd[i], params.kp[i], params.ki[i])
        d0 = sum(c * (-p) ** (3 - k) for k, c in enumerate(poly))
        d1 = 3 * m * p * p - 2 * params.kd[i] * p + params.kp[i]
        d2 = -6 * m * p + 2 * params.kd[i]
        scale = params.ki[i]
        assert abs(d0) < 1e-3 * scale and abs(d1) < 1e-3 * params.kp[i]
        assert abs(d2) < 1e-3 * params.kd[i]
