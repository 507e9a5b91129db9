"""Trajectory types by their configuration name, and the factory the bench calls."""

from __future__ import annotations

from rcm_hil.trajectories.base import Trajectory
from rcm_hil.trajectories.csv_file import CsvParams, CsvTrajectory, read_csv_samples
from rcm_hil.trajectories.multisine import Multisine, MultisineParams
from rcm_hil.trajectories.quintic import Quintic, QuinticParams
from rcm_hil.trajectories.sinusoid import Sinusoid, SinusoidParams

TrajectoryParams = SinusoidParams | MultisineParams | QuinticParams | CsvParams

TRAJECTORY_TYPES: dict[str, type[TrajectoryParams]] = {
    SinusoidParams.TYPE: SinusoidParams,
    MultisineParams.TYPE: MultisineParams,
    QuinticParams.TYPE: QuinticParams,
    CsvParams.TYPE: CsvParams,
}


def build_trajectory(params: TrajectoryParams) -> Trajectory:
    """The trajectory that `params` configures (a CSV file is read here, once)."""
    if isinstance(params, SinusoidParams):
        return Sinusoid(params)
    if isinstance(params, MultisineParams):
        return Multisine(params)
    if isinstance(params, QuinticParams):
        return Quintic(params)
    if isinstance(params, CsvParams):
        return CsvTrajectory(read_csv_samples(params.path))
    raise TypeError(f"no trajectory for parameters of type {type(params).__name__}")
