"""Single-input fuzzy basis of the FSMCC friction estimator (paper §III.B).

Gaussian memberships μ_l(x) = exp(−((x − x̄_l)/σ)²), singleton fuzzification, product
inference and centre-average defuzzification give F̂(x) = θᵀ ξ(x) with the normalised
firing strengths ξ_l(x) = μ_l(x) / Σ_l μ_l(x).
"""

from __future__ import annotations

import math


def fuzzy_basis(x: float, centres: tuple[float, ...], width: float) -> tuple[float, ...]:
    """ξ(x) for input x (rad/s) with membership centres (rad/s) and width σ (rad/s).

    The components are positive and sum to 1 for every finite x.
    """
    # Shift exponents by their maximum so that far inputs do not underflow every μ to 0.
    exponents = [-(((x - c) / width) ** 2) for c in centres]
    top = max(exponents)
    exp = math.exp  # a local name: looked up once, not once per centre
    mu = [exp(z - top) for z in exponents]
    total = sum(mu)
    return tuple([m / total for m in mu])
