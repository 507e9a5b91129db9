"""Bad input raised in a worker process (a campaign's runs) comes back to the command line as
the same bad input: every error of `BadInputError` survives pickling, message and fields."""

import pickle

import pytest

from rcm_hil.config.errors import ConfigError
from rcm_hil.errors import BadInputError
from rcm_hil.recording.errors import RecordingError
from rcm_hil.trajectories.envelope import TrajectoryEnvelopeError


@pytest.mark.parametrize(
    "error",
    [
        ConfigError("bench.yaml", "clock.period", "must be positive"),
        RecordingError("run.mcap", "not an MCAP file"),
        TrajectoryEnvelopeError(5, "rotary speed", 0.25, 3.77, 1.047, "rad/s"),
    ],
    ids=type,
)
def test_a_bad_input_error_pickles_whole(error):
    back = pickle.loads(pickle.dumps(error))
    assert isinstance(back, BadInputError) and type(back) is type(error)
    assert str(back) == str(error) and vars(back) == vars(error)
