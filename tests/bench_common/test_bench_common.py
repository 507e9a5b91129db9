"""The bottom package's shared facts: a config field's metadata and the clock modes."""

import typing

import pytest

from bench_common.clock import CLOCK_MODES, ClockMode
from bench_common.config_fields import field_doc
from rcm_hil.config.bench import ClockConfig
from rcm_hil.config.convert import from_data
from rcm_hil.config.errors import ConfigError


def test_field_doc_gives_the_doc_and_only_the_bounds_given() -> None:
    assert field_doc("period, s") == {"doc": "period, s"}
    assert field_doc("node", 1, 127) == {"doc": "node", "min": 1, "max": 127}
    assert field_doc("gain", low=0.0) == {"doc": "gain", "min": 0.0}
    assert field_doc("fraction", high=1.0) == {"doc": "fraction", "max": 1.0}


def test_the_clock_modes_are_the_configurations() -> None:
    assert CLOCK_MODES == typing.get_args(ClockMode) == ("realtime", "lockstep")
    assert typing.get_type_hints(ClockConfig)["mode"] == ClockMode
    with pytest.raises(ConfigError, match="'realtime', 'lockstep'"):
        from_data(ClockConfig, {"mode": "sometimes"}, "bench.yaml")
