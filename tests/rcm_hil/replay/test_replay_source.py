"""A recording's metadata values back as their publisher sent them."""

import pytest

from rcm_hil.recording.recorder import _as_metadata
from rcm_hil.replay.source import published_value

SENT = [
    "lockstep",
    "20261216T151927Z-c55909",
    "",
    " 12",
    "1.0e3",
    1797461024332753368,
    0.001,
    True,
    None,
    {"clock": {"period": 0.001}},
    [1, "a"],
]
# A string that is itself JSON text as orjson writes it: the record cannot tell it from the
# value it spells, and either writes the same record.
AMBIGUOUS = {"1234": 1234, "true": True, "[1]": [1]}


@pytest.mark.parametrize("value", SENT)
def test_what_the_recorder_wrote_comes_back_as_it_was_sent(value):
    [text] = _as_metadata({"k": value}).values()
    assert published_value(text) == value


@pytest.mark.parametrize("value", [*SENT, *AMBIGUOUS])
def test_a_recorder_writes_the_value_back_as_the_same_record(value):
    record = _as_metadata({"k": value})
    assert _as_metadata({"k": published_value(record["k"])}) == record


@pytest.mark.parametrize(("text", "value"), AMBIGUOUS.items())
def test_a_string_that_is_json_text_comes_back_as_what_it_spells(text, value):
    assert published_value(text) == value
