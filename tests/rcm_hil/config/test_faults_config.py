"""The faults of a run: rules per direction, strict checking, seeds per side, --inject specs."""

import pytest

from drivers.transport.faults import FaultRule
from rcm_hil.config.faults import FaultsConfig, describe_faults


def test_each_rule_goes_to_the_sides_it_names_with_a_seed_per_side():
    faults = FaultsConfig(
        (
            "drop:probability=0.02,from=drives",
            "bus_off:after=5,count=1,from=controller",
            "duplicate",
        ),
        seed=7,
    )
    controller, drives = faults.plan("controller"), faults.plan("drives")
    assert controller.rules == (FaultRule("bus_off", after=5, count=1), FaultRule("duplicate"))
    assert drives.rules == (FaultRule("drop", probability=0.02), FaultRule("duplicate"))
    assert (controller.seed, drives.seed) == (7, 8)


@pytest.mark.parametrize(
    ("rule", "reason"),
    [
        ("nonsense", "unknown fault kind 'nonsense'"),
        ("drop:x=1", "'x=1' is not one of"),
        ("drop:from=nowhere", "from='nowhere' is not one of controller, drives"),
        ("delay", "a positive delay"),
        ("drop:probability=2", "probability 2.0 outside 0..1"),
    ],
)
def test_a_rule_that_cannot_be_injected_is_refused_naming_it(rule, reason):
    with pytest.raises(ValueError, match=reason) as refused:
        FaultsConfig((rule,))
    assert repr(rule) in str(refused.value) or rule in str(refused.value)


def test_an_inject_spec_adds_rules_and_may_set_the_seed():
    faults = FaultsConfig(("duplicate",)).with_spec("drop:probability=0.1; seed=3")
    assert faults == FaultsConfig(("duplicate", "drop:probability=0.1"), seed=3)
    with pytest.raises(ValueError, match="not a whole number"):
        faults.with_spec("seed=-1")
    with pytest.raises(ValueError, match="no fault rule"):
        faults.with_spec(" ; ")


def test_counts_are_described_by_what_fired():
    assert describe_faults({"drop": 12, "delay": 0, "bus_off": 1}) == "drop 12, bus_off 1"
    assert describe_faults({"drop": 0}) == describe_faults(None) == "none"
