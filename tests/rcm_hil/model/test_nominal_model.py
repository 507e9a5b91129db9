"""The controller's nominal model: agreement with the plant's truth and with a generic DH chain,
and its own invariants."""

import dataclasses
import math
import random

import numpy as np
import pytest
from dh_reference_model import DhReferenceModel

from plant_emulator.params import LinkParams, default_plant_params
from rcm_hil.model import LinkInertia, ModelParams, NominalModel
from tests.plant_emulator.physics.rigid_body_reference import (
    coriolis_matrix,
    gravity_vector,
    inertia_matrix,
)

RNG_SEED = 20240605


def _random_links(rng: random.Random) -> list[tuple[float, tuple, tuple]]:
    links = []
    for _ in range(3):
        a, b = rng.uniform(0.001, 0.2), rng.uniform(0.001, 0.2)
        # principal moments drawn so the triangle inequality holds (the plant checks it)
        inertia = (a, b, rng.uniform(abs(a - b), a + b))
        com = tuple(rng.uniform(-0.5, 0.5) for _ in range(3))
        links.append((rng.uniform(0.1, 5.0), com, inertia))
    return links


def _equal_pair(links, d5: float):
    """Plant parameters and model parameters built from the same numbers (no drive inertia:
    the plant's rigid-body functions return H without it)."""
    plant = dataclasses.replace(
        default_plant_params(),
        links=tuple(LinkParams(mass=m, com=c, inertia=i) for m, c, i in links),
        d5=d5,
    )
    model = ModelParams(
        d5=d5,
        link5=LinkInertia(*links[0]),
        link6=LinkInertia(*links[1]),
        link7=LinkInertia(*links[2]),
        gravity=plant.gravity,
        reflected_inertia=(0.0, 0.0, 0.0),
    )
    return plant, NominalModel(model)


def _configurations(rng: random.Random, n: int):
    for _ in range(n):
        q = (rng.uniform(-1.5, 1.5), rng.uniform(-1.0, 1.0), rng.uniform(0.0, 0.25))
        dq = (rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-0.05, 0.05))
        yield q, dq


@pytest.mark.parametrize("case", ["default links", "random links"])
def test_model_agrees_with_plant_truth_for_equal_parameters(case):
    rng = random.Random(RNG_SEED)
    if case == "default links":
        links = [(link.mass, link.com, link.inertia) for link in default_plant_params().links]
    else:
        links = _random_links(rng)
    plant, model = _equal_pair(links, 0.9715)
    for q, dq in _configurations(rng, 25):
        np.testing.assert_allclose(model.M(q), inertia_matrix(q, plant), rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(
            model.C(q, dq), coriolis_matrix(q, dq, plant), rtol=1e-10, atol=1e-12
        )
        np.testing.assert_allclose(model.G(q), gravity_vector(q, plant), rtol=1e-10, atol=1e-12)


def test_default_model_equals_default_plant_links():
    plant = default_plant_params()
    params = ModelParams()
    for model_link, plant_link in zip(params.links, plant.links, strict=True):
        assert model_link.mass == plant_link.mass
        assert tuple(model_link.com) == tuple(plant_link.com)
        assert tuple(model_link.inertia) == tuple(plant_link.inertia)
    assert params.d5 == plant.d5
    np.testing.assert_allclose(params.gravity, plant.gravity, rtol=1e-15)


def test_reflected_inertia_defaults_follow_table_i():
    n7 = 132.0 * 2.0 * math.pi / 0.1
    np.testing.assert_allclose(
        ModelParams().reflected_inertia,
        (350.0**2 * 7.87e-6, 370.0**2 * 3.33e-6, n7**2 * 1.38e-6),
        rtol=1e-12,
    )
    model = NominalModel(ModelParams())
    q = (0.2, -0.1, 0.1)
    bare = NominalModel(ModelParams(reflected_inertia=(0.0, 0.0, 0.0)))
    for i in range(3):
        assert model.M(q)[i][i] - bare.M(q)[i][i] == pytest.approx(
            ModelParams().reflected_inertia[i], rel=1e-12
        )


def test_inertia_is_symmetric_positive_definite():
    model = NominalModel(ModelParams())
    for q, _ in _configurations(random.Random(RNG_SEED), 20):
        m = np.array(model.M(q))
        np.testing.assert_allclose(m, m.T, atol=1e-15)
        assert np.linalg.eigvalsh(m).min() > 0.0


def test_mdot_minus_two_c_is_skew_symmetric():
    model = NominalModel(ModelParams())
    h = 1e-6
    for q, dq in _configurations(random.Random(RNG_SEED + 1), 20):
        q_plus = tuple(q[i] + h * dq[i] for i in range(3))
        q_minus = tuple(q[i] - h * dq[i] for i in range(3))
        m_dot = (np.array(model.M(q_plus)) - np.array(model.M(q_minus))) / (2.0 * h)
        n = m_dot - 2.0 * np.array(model.C(q, dq))
        np.testing.assert_allclose(n, -n.T, atol=1e-7)


def test_gravity_is_the_gradient_of_the_potential():
    params = ModelParams()
    model = NominalModel(params)
    potential = DhReferenceModel(params).potential
    h = 1e-6
    for q, _ in _configurations(random.Random(RNG_SEED + 2), 20):
        numeric = []
        for k in range(3):
            up = tuple(q[i] + (h if i == k else 0.0) for i in range(3))
            down = tuple(q[i] - (h if i == k else 0.0) for i in range(3))
            numeric.append((potential(up) - potential(down)) / (2.0 * h))
        np.testing.assert_allclose(model.G(q), numeric, atol=1e-7)


def _random_params(rng: random.Random) -> ModelParams:
    """Everything the closed form folds into constants, drawn at random (gravity any way)."""
    links = _random_links(rng)
    return ModelParams(
        d5=rng.uniform(0.3, 1.5),
        link5=LinkInertia(*links[0]),
        link6=LinkInertia(*links[1]),
        link7=LinkInertia(*links[2]),
        gravity=tuple(rng.uniform(-10.0, 10.0) for _ in range(3)),
        reflected_inertia=tuple(rng.uniform(0.0, 100.0) for _ in range(3)),
        viscous=tuple(rng.uniform(0.0, 20.0) for _ in range(3)),
        mass_scale=rng.uniform(0.5, 2.0),
    )


def _wide_configurations(rng: random.Random, n: int):
    """Angles over full turns and either sign of q₇: the closed form has no special region."""
    for _ in range(n):
        q = (rng.uniform(-math.pi, math.pi), rng.uniform(-math.pi, math.pi), rng.uniform(-0.3, 0.3))
        dq = (rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0), rng.uniform(-0.1, 0.1))
        yield q, dq


def test_closed_form_matches_the_generic_dh_chain():
    rng = random.Random(RNG_SEED + 3)
    for _ in range(30):
        params = _random_params(rng)
        model, oracle = NominalModel(params), DhReferenceModel(params)
        for q, dq in _wide_configurations(rng, 5):
            np.testing.assert_allclose(model.M(q), oracle.M(q), rtol=1e-10, atol=1e-12)
            np.testing.assert_allclose(model.C(q, dq), oracle.C(q, dq), rtol=1e-10, atol=1e-12)
            np.testing.assert_allclose(model.G(q), oracle.G(q), rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("gravity_at_setpoint", [False, True])
def test_reference_torque_is_the_matrix_form(gravity_at_setpoint):
    rng = random.Random(RNG_SEED + 4)
    for _ in range(30):
        params = _random_params(rng)
        model, oracle = NominalModel(params), DhReferenceModel(params)
        (q, dq), (q_d, dq_r) = _wide_configurations(rng, 2)
        ddq_r = tuple(rng.uniform(-5.0, 5.0) for _ in range(3))
        q_gravity = q_d if gravity_at_setpoint else None
        np.testing.assert_allclose(
            model.reference_torque(q, dq, dq_r, ddq_r, q_gravity),
            oracle.reference_torque(q, dq, dq_r, ddq_r, q_gravity),
            rtol=1e-10,
            atol=1e-12,
        )


def test_mass_scale_scales_links_but_not_drive_inertia():
    q, dq = (0.3, -0.4, 0.12), (0.5, -0.2, 0.01)
    light = NominalModel(ModelParams(mass_scale=0.8))
    true = NominalModel(ModelParams())
    reflected = np.diag(ModelParams().reflected_inertia)
    np.testing.assert_allclose(
        np.array(light.M(q)) - reflected,
        0.8 * (np.array(true.M(q)) - reflected),
        rtol=1e-12,
        atol=1e-15,
    )
    np.testing.assert_allclose(
        light.C(q, dq), 0.8 * np.array(true.C(q, dq)), rtol=1e-12, atol=1e-15
    )
    np.testing.assert_allclose(light.G(q), 0.8 * np.array(true.G(q)), rtol=1e-12)


def test_dynamics_shares_one_pass_and_can_take_gravity_at_the_set_point():
    model = NominalModel(ModelParams())
    q, dq, qd = (0.3, -0.4, 0.12), (0.5, -0.2, 0.01), (0.25, -0.35, 0.11)
    m, c, g = model.dynamics(q, dq)
    assert (m, c, g) == (model.M(q), model.C(q, dq), model.G(q))
    assert model.dynamics(q, dq, qd)[2] == model.G(qd)
