"""Plant runs whose end states were recorded once, as regression references for `plant.step`.

Each scenario exercises a different branch of the integrator: held and sliding dry friction,
end stops, Stribeck and LuGre friction, reducer efficiency in both power directions, rotor
damping, an ideal and a lagging current loop, unfiltered velocity, other sub-step counts and
periods. `run_scenario` is what both the recording (once, from the code before it was optimised)
and the regression test execute.
"""

import dataclasses
import math
from collections.abc import Callable
from typing import NamedTuple

from physics_variants import lossless, weightless, with_friction, with_motor

from plant_emulator.params import (
    CoulombViscousFriction,
    LuGreFriction,
    PlantParams,
    StribeckFriction,
    Vec3,
    default_plant_params,
)
from plant_emulator.physics import plant

PERIODS = 500
STRIBECK = StribeckFriction(coulomb=6.0, static=8.0, stribeck_velocity=0.01, viscous=15.0)
LUGRE = LuGreFriction(
    coulomb=6.0,
    static=8.0,
    stribeck_velocity=0.01,
    viscous=15.0,
    bristle_stiffness=1.0e4,
    bristle_damping=100.0,
)
LUGRE_SLIDE = LuGreFriction(
    coulomb=0.5,
    static=0.8,
    stribeck_velocity=0.005,
    viscous=2.0,
    bristle_stiffness=2.0e3,
    bristle_damping=20.0,
    shape=1.5,
)


class Scenario(NamedTuple):
    params: PlantParams
    dt: float
    """Control period, s."""
    command: Callable[[int], Vec3]
    """Motor torque set-point in period k, motor N·m."""
    tau_ext: Vec3
    """External joint-side load, N·m, N·m, N."""
    start: plant.PlantState


def _free_range(params: PlantParams) -> PlantParams:
    joints = tuple(
        dataclasses.replace(j, q_min=-10.0, q_max=10.0) if i < 2 else j
        for i, j in enumerate(params.joints)
    )
    return dataclasses.replace(params, joints=joints)


def _paper() -> Scenario:
    params = default_plant_params()
    return Scenario(
        params,
        1.0e-3,
        lambda k: (0.2 * math.sin(k * 0.01), 0.1 * math.cos(k * 0.02), 0.05),
        (0.5, 0.0, 0.1),
        plant.initial_state(params),
    )


def _free_swing() -> Scenario:
    params = _free_range(lossless())
    start = dataclasses.replace(plant.initial_state(params, (0.3, 0.4, 0.1)), dq=(0.8, -0.6, 0.02))
    return Scenario(params, 1.0e-3, lambda k: (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), start)


def _stribeck_lugre_lossy() -> Scenario:
    params = with_friction(default_plant_params(), (STRIBECK, LUGRE, LUGRE_SLIDE))
    params = with_motor(params, viscous=2.0e-5)
    params = dataclasses.replace(
        params,
        joints=tuple(
            dataclasses.replace(j, reducer=dataclasses.replace(j.reducer, efficiency=0.8))
            for j in params.joints
        ),
    )
    ideal_slide = dataclasses.replace(
        params.joints[2],
        motor=dataclasses.replace(params.joints[2].motor, current_time_constant=0.0),
    )
    params = dataclasses.replace(
        params,
        joints=(*params.joints[:2], ideal_slide),
        substeps=7,
        velocity_filter_time_constant=0.0,
    )
    return Scenario(
        params,
        1.0e-3,
        lambda k: (
            0.04 * math.sin(k * 0.03),
            0.05 * math.sin(k * 0.017 + 1.0),
            0.01 * math.cos(k * 0.05),
        ),
        (1.0, -0.5, 0.2),
        plant.initial_state(params, (0.2, -0.3, 0.12)),
    )


def _stribeck_short_period() -> Scenario:
    params = with_friction(
        default_plant_params(),
        (STRIBECK, STRIBECK, CoulombViscousFriction(coulomb=0.5, viscous=2.0)),
    )
    params = dataclasses.replace(params, substeps=3)
    return Scenario(
        params,
        0.5e-3,
        lambda k: (0.03 * math.sin(k * 0.02), -0.03 * math.sin(k * 0.02), -0.02),
        (0.0, 0.0, 0.0),
        plant.initial_state(params, (-0.4, 0.5, 0.2)),
    )


def _end_stops() -> Scenario:
    params = weightless(lossless())
    peak = tuple(j.motor.peak_torque for j in params.joints)
    return Scenario(
        params,
        2.0e-3,
        lambda k: (
            -peak[0] if k < 250 else peak[0],
            0.3 * peak[1] * math.sin(k * 0.05),
            peak[2] if k < 300 else -peak[2],
        ),
        (0.0, 0.0, 0.0),
        plant.initial_state(params, (-1.2, 0.0, 0.2)),
    )


SCENARIOS: dict[str, Callable[[], Scenario]] = {
    "paper": _paper,
    "free_swing": _free_swing,
    "stribeck_lugre_lossy": _stribeck_lugre_lossy,
    "stribeck_short_period": _stribeck_short_period,
    "end_stops": _end_stops,
}


def run_scenario(name: str) -> plant.PlantState:
    """The plant state after PERIODS control periods of the named scenario."""
    scenario = SCENARIOS[name]()
    state = scenario.start
    for k in range(PERIODS):
        state = plant.step(
            state, scenario.command(k), scenario.dt, scenario.params, scenario.tau_ext
        )
    return state
