"""Plant parameters: documented fields, validation, and the YAML mirroring the defaults."""

import dataclasses
import math
import pathlib
import typing

import pytest

from plant_emulator import params as plant_params
from plant_emulator.params import (
    CoulombViscousFriction,
    LinkParams,
    PlantParams,
    StribeckFriction,
    default_plant_params,
)
from rcm_hil.config.convert import from_data
from rcm_hil.config.yaml_file import read_yaml

YAML_FILE = pathlib.Path(__file__).parents[3] / "configs" / "plant" / "rcm_paper.yaml"
FRICTION_TYPES = {cls.TYPE: cls for cls in typing.get_args(plant_params.FrictionParams)}


def all_dataclasses(cls, seen=None):
    seen = set() if seen is None else seen
    if cls in seen:
        return seen
    seen.add(cls)
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        for arg in (hints[f.name], *typing.get_args(hints[f.name])):
            if dataclasses.is_dataclass(arg):
                all_dataclasses(arg, seen)
    return seen


def test_every_field_is_documented() -> None:
    for cls in all_dataclasses(PlantParams):
        for f in dataclasses.fields(cls):
            assert f.metadata.get("doc"), f"{cls.__name__}.{f.name} has no doc"


def test_friction_union_is_selected_by_type_name() -> None:
    assert set(FRICTION_TYPES) == {"coulomb_viscous", "stribeck", "lugre"}


def assert_close(actual, expected, path="") -> None:
    if dataclasses.is_dataclass(expected):
        assert type(actual) is type(expected), path
        for f in dataclasses.fields(expected):
            assert_close(getattr(actual, f.name), getattr(expected, f.name), f"{path}.{f.name}")
    elif isinstance(expected, tuple):
        for index, (a, e) in enumerate(zip(actual, expected, strict=True)):
            assert_close(a, e, f"{path}[{index}]")
    else:
        assert actual == pytest.approx(expected, rel=1e-15, abs=0.0), path


def test_yaml_mirrors_the_defaults_field_by_field() -> None:
    """The shared strict loader reads the YAML into the defaults, equal in every field."""
    loaded = from_data(PlantParams, read_yaml(YAML_FILE), str(YAML_FILE))
    assert loaded == default_plant_params()


def test_paper_values() -> None:
    p = default_plant_params()
    assert [link.mass for link in p.links] == [3.0339, 2.9139, 0.6684]
    assert [j.motor.rotor_inertia for j in p.joints] == [7.87e-6, 3.33e-6, 1.38e-6]
    assert [j.reducer.ratio for j in p.joints] == [350.0, 370.0, 132.0]
    assert p.d5 == 0.9715
    assert p.gravity == pytest.approx(
        (-9.8 * math.cos(math.pi / 6), 0.0, 9.8 * math.sin(math.pi / 6)), rel=1e-15
    )
    assert p.joints[0].friction == CoulombViscousFriction(coulomb=6.0, viscous=15.0)


def test_invalid_values_are_rejected() -> None:
    with pytest.raises(ValueError, match="static"):
        StribeckFriction(coulomb=6.0, static=5.0, stribeck_velocity=0.01, viscous=0.0)
    with pytest.raises(ValueError, match="triangle"):
        LinkParams(mass=1.0, com=(0.0, 0.0, 0.0), inertia=(1.0, 0.1, 0.1))
    with pytest.raises(ValueError, match="outside"):
        dataclasses.replace(default_plant_params(), q0=(0.0, 0.0, 1.0))
