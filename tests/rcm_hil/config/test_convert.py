"""Strict configuration: every kind of bad input names file, key path and reason."""

from dataclasses import dataclass, field
from typing import ClassVar, Literal

import pytest

from rcm_hil.config.convert import apply_override, from_data, to_data
from rcm_hil.config.errors import ConfigError
from rcm_hil.config.yaml_file import parse_yaml


@dataclass(frozen=True, slots=True)
class Gains:
    TYPE: ClassVar[str] = "gains"
    kp: float = field(default=1.0, metadata={"min": 0.0})
    mode: Literal["sat", "sgn"] = "sat"


@dataclass(frozen=True, slots=True)
class Other:
    TYPE: ClassVar[str] = "other"
    n: int = 3


@dataclass(frozen=True, slots=True)
class Root:
    name: str
    lam: tuple[float, float, float] = (10.0, 10.0, 10.0)
    enabled: bool = True
    law: Gains | Other = Gains()
    period: float = field(default=1e-3, metadata={"min": 1e-4, "max": 0.1})

    def __post_init__(self) -> None:
        if self.name == "bad":
            raise ValueError("name must not be 'bad'")


def load(text: str) -> Root:
    return from_data(Root, parse_yaml(text, "bench.yaml"), "bench.yaml")


def test_round_trip():
    root = load("name: x\nlam: [1, 2, 3]\nlaw: {type: other, params: {n: 5}}\n")
    assert root == Root("x", (1.0, 2.0, 3.0), True, Other(5))
    assert from_data(Root, to_data(root), "resolved") == root


@pytest.mark.parametrize(
    ("text", "key", "reason"),
    [
        ("name: x\nperiodd: 1\n", "periodd", "unknown key"),
        ("lam: [1, 2, 3]\n", "name", "missing required key"),
        ("name: x\nlam: [1, 2]\n", "lam", "expected 3 items"),
        ("name: x\nlam: [1, two, 3]\n", "lam[1]", "expected a number"),
        ("name: x\nenabled: 1\n", "enabled", "expected true or false"),
        ("name: x\nperiod: 5\n", "period", "above the maximum"),
        ("name: x\nperiod: .nan\n", "period", "not a finite number"),
        ("name: x\nlaw: {type: fuzzy}\n", "law.type", "is not one of gains, other"),
        ("name: x\nlaw: {type: gains, params: {kp: -1}}\n", "law.params.kp", "below the minimum"),
        ("name: x\nlaw: {type: gains, params: {mode: tanh}}\n", "law.params.mode", "not one of"),
        ("name: bad\n", "(top level)", "must not be 'bad'"),
    ],
)
def test_bad_values_name_key_and_reason(text, key, reason):
    with pytest.raises(ConfigError) as caught:
        load(text)
    assert caught.value.source == "bench.yaml"
    assert caught.value.key_path == key
    assert reason in caught.value.reason
    assert str(caught.value).startswith(f"bench.yaml: {key}: ")


def test_duplicate_key_is_an_error():
    with pytest.raises(ConfigError, match=r"bench.yaml: line 3.*duplicate key 'name'"):
        parse_yaml("name: a\nenabled: true\nname: b\n", "bench.yaml")


def test_python_tags_are_refused():
    with pytest.raises(ConfigError, match=r"bench\.yaml: line 1"):
        parse_yaml("name: !!python/object/apply:os.system ['true']\n", "bench.yaml")


def test_syntax_error_names_line():
    with pytest.raises(ConfigError, match=r"bench\.yaml: line 2"):
        parse_yaml("name: x\n  lam: [1, 2\n", "bench.yaml")


def test_override_sets_nested_value_and_rejects_missing_path():
    data = {"name": "x", "law": {"type": "gains", "params": {"kp": 1.0}}}
    apply_override(data, "law.params.kp=2.5", lambda t: parse_yaml(t, "--set"))
    assert from_data(Root, data, "bench.yaml").law == Gains(kp=2.5)
    with pytest.raises(ConfigError, match="--set: nope: no such key"):
        apply_override(data, "nope.kp=1", lambda t: parse_yaml(t, "--set"))
    with pytest.raises(ConfigError, match=r"expected key\.path=value"):
        apply_override(data, "law.params.kp", lambda t: parse_yaml(t, "--set"))


def test_include_with_set_changes_values_and_errors_name_the_included_file():
    files = {"law.yaml": {"type": "gains", "params": {"kp": 2.0}}}

    def include(name, including):
        return files[name], name

    data = {"name": "x", "law": {"include": "law.yaml", "set": {"params.mode": "sgn"}}}
    assert from_data(Root, data, "bench.yaml", include=include).law == Gains(kp=2.0, mode="sgn")
    files["law.yaml"] = {"type": "gains", "params": {"kq": 2.0}}
    with pytest.raises(ConfigError) as raised:
        from_data(Root, data, "bench.yaml", include=include)
    assert (raised.value.source, raised.value.key_path) == ("law.yaml", "law.params.kq")
    data["law"]["set"] = {"parms.mode": "sgn"}
    with pytest.raises(ConfigError, match=r"bench\.yaml: law\.set\.parms: no such key"):
        from_data(Root, data, "bench.yaml", include=include)


def test_override_indexes_lists():
    data = {"name": "x", "lam": [1.0, 2.0, 3.0]}
    apply_override(data, "lam.1=5", lambda t: parse_yaml(t, "--set"))
    assert from_data(Root, data, "bench.yaml").lam == (1.0, 5.0, 3.0)
    with pytest.raises(ConfigError, match=r"--set: lam\.3: no such key"):
        apply_override(data, "lam.3=5", lambda t: parse_yaml(t, "--set"))


@dataclass(frozen=True, slots=True)
class Method:
    method: int | Literal["absolute"] = field(default=37, metadata={"min": -128, "max": 127})


@pytest.mark.parametrize("value, expected", [(35, 35), ("absolute", "absolute"), (-1, -1)])
def test_a_union_of_a_number_and_a_word_takes_either(value, expected):
    assert from_data(Method, {"method": value}, "f.yaml").method == expected


@pytest.mark.parametrize(
    "value, reason",
    [
        (
            "relative",
            "expected an integer, got str 'relative'; or 'relative' is not one of 'absolute'",
        ),
        (300, "300 is above the maximum 127; or 300 is not one of 'absolute'"),
    ],
)
def test_a_union_of_a_number_and_a_word_names_both_refusals(value, reason):
    with pytest.raises(ConfigError) as refused:
        from_data(Method, {"method": value}, "f.yaml")
    assert str(refused.value) == f"f.yaml: method: {reason}"
