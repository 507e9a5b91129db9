"""`plant.step` reproduces end states recorded from the plant before it was optimised.

The literals below were printed by `reference_scenarios.run_scenario` with the original
(unoptimised) integrator; the optimised one must reach the same states up to floating-point
rounding. Encoder counts are integers and must match exactly.
"""

import dataclasses

import pytest
from reference_scenarios import PERIODS, SCENARIOS, run_scenario

from plant_emulator.physics import plant
from plant_emulator.physics.plant import PlantState

RECORDED = {
    "paper": PlantState(
        t=0.5000000000000003,
        q=(0.5453460278185813, 0.10211882469128564, 0.25),
        dq=(-3.1494590583293283, -1.1694164102516496, 0.0),
        motor_torque=(-0.19234260513391221, -0.08497838881432973, 0.05),
        bristle=(0.0, 0.0, 0.0),
        friction=(-53.241885874939925, -23.541246153774743, 0.5008723300323328),
        encoder_counts=(124428, 24631, 1351679),
        measured_motor_velocity=(-1098.9560525262561, -430.03723394259697, 7.69004908813154e-100),
    ),
    "free_swing": PlantState(
        t=0.5000000000000003,
        q=(0.868550422111848, 1.2511147591359892, 0.11066269837200032),
        dq=(0.9354214085735214, 4.024599010879099, 0.019141684363270236),
        motor_torque=(0.0, 0.0, 0.0),
        bristle=(0.0, 0.0, 0.0),
        friction=(0.0, 0.0, 0.0),
        encoder_counts=(198172, 301772, 598322),
        measured_motor_velocity=(329.00523998361126, 1486.0095015189431, 159.4539868136737),
    ),
    "stribeck_lugre_lossy": PlantState(
        t=0.5000000000000003,
        q=(0.2282992595666974, -0.2062208001095578, 0.12065198708049628),
        dq=(0.20243687625237453, 0.26327640757144505, 0.00588111523696549),
        motor_torque=(0.026911337813176516, -0.002909419018320135, 0.009833492359314603),
        bristle=(0.0, 0.0005999999999999996, -0.000143186815767939),
        friction=(9.036553143785618, 9.8139087636374, -0.10244676752620305),
        encoder_counts=(52089, -49741, 652331),
        measured_motor_velocity=(70.56311624273948, 99.70875121256667, 46.01942363656923),
    ),
    "stribeck_short_period": PlantState(
        t=0.25000000000000017,
        q=(-0.385574442235299, 0.5307462390156217, 0.14614768655216664),
        dq=(0.01070253818934385, 0.06622187619543154, -0.43045073459701383),
        motor_torque=(-0.01581047966552717, 0.01581047966552717, -0.02),
        bristle=(0.0, 0.0, 0.0),
        friction=(6.595653677016079, 6.993328142931473, -1.3609014691940278),
        encoder_counts=(-87975, 128017, 790179),
        measured_motor_velocity=(6.529802818340242, 21.847052929107324, -3557.0274958617806),
    ),
    "end_stops": PlantState(
        t=1.0000000000000007,
        q=(1.5707963267948966, 0.8021939379158943, 0.0),
        dq=(0.0, -4.706850373235149, 0.0),
        motor_torque=(0.5, -0.02725887571356086, -0.125),
        bristle=(0.0, 0.0, 0.0),
        friction=(0.0, 0.0, 0.0),
        encoder_counts=(358399, 193491, 0),
        measured_motor_velocity=(8.164904766426419e-129, -1735.706009336522, -2.96519195713526e-76),
    ),
}


def test_every_scenario_has_a_recording() -> None:
    assert set(RECORDED) == set(SCENARIOS)


@pytest.mark.parametrize("name", sorted(RECORDED))
def test_step_reproduces_the_recorded_trajectory(name: str) -> None:
    state = run_scenario(name)
    expected = RECORDED[name]
    assert state.encoder_counts == expected.encoder_counts
    for f in dataclasses.fields(PlantState):
        if f.name != "encoder_counts":
            assert getattr(state, f.name) == pytest.approx(
                getattr(expected, f.name), rel=1e-12, abs=1e-12
            ), f.name


def test_interleaved_plants_keep_their_own_constants() -> None:
    """Two parameter sets and periods stepped alternately (as two emulators in one process would)
    reach the states each reaches alone: the per-parameter constants are not mixed up."""
    names = ("paper", "end_stops")
    scenarios = [SCENARIOS[name]() for name in names]
    states = [scenario.start for scenario in scenarios]
    for k in range(PERIODS):
        for index, s in enumerate(scenarios):
            states[index] = plant.step(states[index], s.command(k), s.dt, s.params, s.tau_ext)
    for name, state in zip(names, states, strict=True):
        assert state == run_scenario(name)
