"""Joint friction models: the paper's Coulomb + viscous, Stribeck, and LuGre.

Sign convention as F_v in the paper's eq. (1): friction appears on the left-hand side, so a
positive value opposes positive motion. Units: N·m and rad/s for joints 5, 6; N and m/s for
joint 7.

Coulomb + viscous and Stribeck are split for the integrator into a linear viscous part (treated
implicitly) and a set-valued dry part: while sliding its magnitude is `dry_level(model, |q̇|)`,
at rest it is any value in ±dry_level(model, 0) — the breakaway level — that keeps the joint at
rest. The integrator resolves that inclusion exactly (see plant.py), which is what makes a joint
under a sub-breakaway torque stay at rest, without the chatter a sgn(q̇) evaluated at q̇ ≈ 0 gives.

LuGre has no set-valued part: its bristle state z (rad or m) carries the stiction, and its steady
state at constant velocity equals the Stribeck curve with the same levels.
"""

import math

from plant_emulator.params import (
    CoulombViscousFriction,
    FrictionParams,
    LuGreFriction,
    StribeckFriction,
)


def _stribeck_level(model: StribeckFriction | LuGreFriction, speed: float) -> float:
    """g(v) = F_c + (F_s − F_c)·exp(−|v/v_s|^δ) for speed = |v| ≥ 0."""
    return model.coulomb + (model.static - model.coulomb) * math.exp(
        -((speed / model.stribeck_velocity) ** model.shape)
    )


def dry_level(model: FrictionParams, speed: float) -> float:
    """Magnitude of the set-valued dry friction at speed |q̇| (0 for LuGre, whose dry part is z)."""
    if isinstance(model, CoulombViscousFriction):
        return model.coulomb
    if isinstance(model, StribeckFriction):
        return _stribeck_level(model, speed)
    return 0.0


def implicit_damping(model: FrictionParams) -> float:
    """Coefficient of the friction term linear in q̇⁺ that the integrator treats implicitly.

    For LuGre that is σ1 + σ2: σ1·ż = σ1·q̇ − σ1·σ0·|q̇|·z/g(q̇) contributes σ1·q̇.
    """
    if isinstance(model, LuGreFriction):
        return model.bristle_damping + model.viscous
    return model.viscous


def lugre_bristle_explicit(model: LuGreFriction, velocity: float, bristle: float) -> float:
    """The part of the LuGre force not linear in q̇: σ0·z − σ1·σ0·|q̇|·z/g(q̇)."""
    decay = model.bristle_stiffness * abs(velocity) / _stribeck_level(model, abs(velocity))
    return model.bristle_stiffness * bristle - model.bristle_damping * decay * bristle


def lugre_bristle_step(model: LuGreFriction, bristle: float, velocity: float, h: float) -> float:
    """Advance z over h seconds at constant velocity, solving ż = q̇ − σ0·|q̇|·z/g(q̇) exactly.

    The exact exponential keeps the stiff bristle equation stable for any step.
    """
    decay = model.bristle_stiffness * abs(velocity) / _stribeck_level(model, abs(velocity))
    if decay == 0.0:
        return bristle + velocity * h
    steady = velocity / decay
    return steady + (bristle - steady) * math.exp(-decay * h)
