"""Which exceptions are the user's bad input (exit status 2, message, no traceback)."""

from drivers.transport.wire import BusLoadError
from drivers.transport.zenoh_session import ZenohConfigError
from rcm_hil.config.errors import ConfigError
from rcm_hil.recording.reader import RecordingError
from rcm_hil.trajectories.csv_file import CsvTrajectoryError
from rcm_hil.trajectories.envelope import TrajectoryEnvelopeError

BadInputError = (
    ConfigError,
    BusLoadError,
    ZenohConfigError,
    RecordingError,
    TrajectoryEnvelopeError,
    CsvTrajectoryError,
)
