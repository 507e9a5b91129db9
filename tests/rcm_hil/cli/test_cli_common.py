"""The argument helpers the subcommands share (rcm_hil.cli.common)."""

import argparse

import pytest

from rcm_hil.cli.common import check_bus, number
from rcm_hil.config.errors import ConfigError


def test_number_takes_a_finite_number_from_zero_or_above_zero() -> None:
    assert number()("0") == 0.0
    assert number(int)("7") == 7
    assert number(above_zero=True)("1e-9") == 1e-9


@pytest.mark.parametrize(
    ("parse", "text", "message"),
    [
        (number(), "-1", "'-1' must be a finite number ≥ 0"),
        (number(), "inf", "'inf' must be a finite number ≥ 0"),
        (number(what="≥ 0 s"), "nan", "'nan' must be ≥ 0 s"),
        (number(above_zero=True), "0", "'0' must be a finite number above 0"),
        (number(), "abc", "'abc' is not a number"),
        (number(int), "1.5", "'1.5' is not an integer"),
    ],
)
def test_number_says_what_it_wanted(parse, text: str, message: str) -> None:
    with pytest.raises(argparse.ArgumentTypeError) as refused:
        parse(text)
    assert str(refused.value) == message


def test_check_bus_names_the_option_that_gave_the_bad_value() -> None:
    check_bus("rcm_virtual", "bench")
    with pytest.raises(ConfigError, match=r"^--can-interface: ") as refused:
        check_bus("nosuch", "bench", ("--can-interface", "--can-channel"))
    assert "nosuch" in str(refused.value)
    with pytest.raises(ConfigError, match=r"^--to-bus: needs --channel$"):
        check_bus("rcm_virtual", None, ("--to-bus", "--channel"))
    with pytest.raises(ConfigError, match=r"^--channel: .*a/b"):
        check_bus("rcm_virtual", "a/b")
