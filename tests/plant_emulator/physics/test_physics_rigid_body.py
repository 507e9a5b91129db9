"""Closed-form rigid body against an independent DH implementation, and its structure."""

import dataclasses
import math
import random

import dh_reference
import numpy as np
import pytest
import rigid_body_reference

from plant_emulator.params import LinkParams, PlantParams, default_plant_params


def random_links(rng: random.Random) -> tuple[LinkParams, LinkParams, LinkParams]:
    """Links with every centre-of-mass component non-zero, to exercise every term."""

    def link() -> LinkParams:
        a, b = rng.uniform(0.01, 0.1), rng.uniform(0.01, 0.1)
        return LinkParams(
            mass=rng.uniform(0.3, 4.0),
            com=tuple(rng.uniform(-0.4, 0.4) for _ in range(3)),
            inertia=(a, b, rng.uniform(abs(a - b), a + b)),
        )

    return (link(), link(), link())


def random_cases(count: int, seed: int = 7):
    rng = random.Random(seed)
    base = default_plant_params()
    for _ in range(count):
        params = dataclasses.replace(base, links=random_links(rng))
        q = (rng.uniform(-1.5, 1.5), rng.uniform(-1.0, 1.0), rng.uniform(0.0, 0.25))
        dq = (rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-0.05, 0.05))
        yield params, q, dq


def along(q, dq, eps: float):
    """q + eps·q̇, for derivatives along the motion."""
    return tuple(a + eps * b for a, b in zip(q, dq, strict=True))


def shifted(q, index: int, delta: float):
    return tuple(x + (delta if k == index else 0.0) for k, x in enumerate(q))


@pytest.mark.parametrize(("params", "q", "dq"), list(random_cases(8)))
def test_inertia_matrix_equals_generic_dh_jacobian_sum(params: PlantParams, q, dq) -> None:
    closed = np.array(rigid_body_reference.inertia_matrix(q, params))
    assert closed == pytest.approx(dh_reference.inertia_matrix(q, params), abs=1e-12)


@pytest.mark.parametrize(("params", "q", "dq"), list(random_cases(8)))
def test_inertia_matrix_is_symmetric_positive_definite(params: PlantParams, q, dq) -> None:
    h = np.array(rigid_body_reference.inertia_matrix(q, params))
    assert np.array_equal(h, h.T)
    assert np.linalg.eigvalsh(h).min() > 0.0


@pytest.mark.parametrize(("params", "q", "dq"), list(random_cases(8)))
def test_gravity_is_gradient_of_potential(params: PlantParams, q, dq) -> None:
    eps = 1e-6
    numeric = [
        (
            dh_reference.potential_energy(shifted(q, i, eps), params)
            - dh_reference.potential_energy(shifted(q, i, -eps), params)
        )
        / (2 * eps)
        for i in range(3)
    ]
    assert rigid_body_reference.gravity_vector(q, params) == pytest.approx(numeric, abs=1e-7)


@pytest.mark.parametrize(("params", "q", "dq"), list(random_cases(8)))
def test_h_dot_minus_two_c_is_skew_symmetric(params: PlantParams, q, dq) -> None:
    eps = 1e-6
    ahead = np.array(rigid_body_reference.inertia_matrix(along(q, dq, eps), params))
    behind = np.array(rigid_body_reference.inertia_matrix(along(q, dq, -eps), params))
    h_dot = (ahead - behind) / (2 * eps)
    n = h_dot - 2.0 * np.array(rigid_body_reference.coriolis_matrix(q, dq, params))
    assert n + n.T == pytest.approx(np.zeros((3, 3)), abs=1e-8)


@pytest.mark.parametrize(("params", "q", "dq"), list(random_cases(8)))
def test_coriolis_matches_lagrange_equations_numerically(params: PlantParams, q, dq) -> None:
    """C·q̇ = Ḣ·q̇ − ∂(½ q̇ᵀHq̇)/∂q, with both derivatives taken on the DH reference."""
    eps = 1e-6
    ahead = dh_reference.inertia_matrix(along(q, dq, eps), params)
    behind = dh_reference.inertia_matrix(along(q, dq, -eps), params)
    v = np.array(dq)
    h_dot_v = (ahead - behind) @ v / (2 * eps)
    grad_kinetic = [
        0.5
        * v
        @ (
            dh_reference.inertia_matrix(shifted(q, i, eps), params)
            - dh_reference.inertia_matrix(shifted(q, i, -eps), params)
        )
        @ v
        / (2 * eps)
        for i in range(3)
    ]
    expected = h_dot_v - np.array(grad_kinetic)
    c = np.array(rigid_body_reference.coriolis_matrix(q, dq, params))
    assert c @ v == pytest.approx(expected, abs=1e-7)


@pytest.mark.parametrize(("params", "q", "dq"), list(random_cases(4)))
def test_dynamics_terms_equal_the_separate_functions(params: PlantParams, q, dq) -> None:
    inertia, bias = rigid_body_reference.dynamics_terms(q, dq, params)
    c = np.array(rigid_body_reference.coriolis_matrix(q, dq, params))
    expected = c @ np.array(dq) + np.array(rigid_body_reference.gravity_vector(q, params))
    assert inertia == rigid_body_reference.inertia_matrix(q, params)
    assert bias == pytest.approx(expected, abs=1e-12)


def test_inertia_does_not_depend_on_joint_5() -> None:
    params = default_plant_params()
    assert np.array(rigid_body_reference.inertia_matrix((0.0, 0.3, 0.1), params)) == pytest.approx(
        np.array(rigid_body_reference.inertia_matrix((1.1, 0.3, 0.1), params)), abs=1e-15
    )


def test_gravity_on_the_slide_is_its_weight_along_the_instrument_axis() -> None:
    params = default_plant_params()
    q = (0.4, -0.3, 0.12)
    z2 = (math.cos(q[0]) * math.sin(q[1]), math.sin(q[0]) * math.sin(q[1]), math.cos(q[1]))
    g_along_axis = sum(g * z for g, z in zip(params.gravity, z2, strict=True))
    weight_along_axis = params.links[2].mass * g_along_axis
    assert rigid_body_reference.gravity_vector(q, params)[2] == pytest.approx(
        -weight_along_axis, abs=1e-12
    )
