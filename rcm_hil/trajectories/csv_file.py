"""Trajectory from a CSV file of samples, interpolated with cubic Hermite segments.

Columns (header row required): ``t, q5, q6, q7`` and optionally ``dq5, dq6, dq7``; SI units
(s, rad, rad, m, rad/s, rad/s, m/s). Without velocity columns the slopes are finite
differences (central inside, one-sided at the ends), so q̇_d is continuous and q̈_d piecewise
linear. Outside the sampled interval the first or last position is held at rest.

Reading the file (`read_csv_samples`) is the only I/O in the trajectories package; it happens
once, when the trajectory is built, never in `sample`.
"""

from __future__ import annotations

import bisect
import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

from bench_common.config_fields import field_doc
from rcm_hil.joint_values import Setpoint, Vec3

_POSITION_COLUMNS = ("q5", "q6", "q7")
_VELOCITY_COLUMNS = ("dq5", "dq6", "dq7")


@dataclass(frozen=True, slots=True)
class CsvParams:
    """A trajectory sampled in a CSV file."""

    TYPE: ClassVar[str] = "csv"

    path: str = field(metadata=field_doc("CSV file with columns t, q5, q6, q7[, dq5, dq6, dq7]"))


@dataclass(frozen=True, slots=True)
class TrajectorySamples:
    """Strictly increasing times t (s), positions q and optional velocities dq (SI)."""

    t: tuple[float, ...]
    q: tuple[Vec3, ...]
    dq: tuple[Vec3, ...] | None = None

    def __post_init__(self) -> None:
        if len(self.t) < 2 or len(self.q) != len(self.t):
            raise ValueError("a sampled trajectory needs at least 2 samples of t and q")
        if self.dq is not None and len(self.dq) != len(self.t):
            raise ValueError("dq needs one sample per time")
        for k in range(1, len(self.t)):
            if not self.t[k] > self.t[k - 1]:
                raise ValueError(f"times must increase strictly (sample {k}: t = {self.t[k]})")


class CsvTrajectoryError(ValueError):
    """A trajectory CSV file that cannot be used; the message names the file (and line) and
    the reason."""


def read_csv_samples(path: str | Path) -> TrajectorySamples:
    """Parse a trajectory CSV.

    :raises CsvTrajectoryError: unreadable, a missing column, a bad number (its line), times
        that do not increase.
    """
    try:
        with open(path, newline="", encoding="utf-8") as handle:
            reader = csv.DictReader(handle)
            columns = set(reader.fieldnames or ())
            missing = {"t", *_POSITION_COLUMNS} - columns
            if missing:
                raise CsvTrajectoryError(f"{path}: missing column(s) {', '.join(sorted(missing))}")
            with_velocity = set(_VELOCITY_COLUMNS) <= columns
            t: list[float] = []
            q: list[Vec3] = []
            dq: list[Vec3] = []
            for line, row in enumerate(reader, start=2):
                try:
                    t.append(float(row["t"]))
                    q.append(tuple(float(row[c]) for c in _POSITION_COLUMNS))  # type: ignore[arg-type]
                    if with_velocity:
                        dq.append(tuple(float(row[c]) for c in _VELOCITY_COLUMNS))  # type: ignore[arg-type]
                except (TypeError, ValueError) as exc:
                    raise CsvTrajectoryError(f"{path}:{line}: not a number ({exc})") from None
    except OSError as exc:
        raise CsvTrajectoryError(f"{path}: cannot read: {exc.strerror}") from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise CsvTrajectoryError(f"{path}: not a UTF-8 CSV file ({exc})") from None
    try:
        return TrajectorySamples(tuple(t), tuple(q), tuple(dq) if with_velocity else None)
    except ValueError as exc:
        raise CsvTrajectoryError(f"{path}: {exc}") from None


def _finite_difference_slopes(t: tuple[float, ...], q: tuple[Vec3, ...]) -> tuple[Vec3, ...]:
    n = len(t)
    slopes: list[Vec3] = []
    for k in range(n):
        lo, hi = max(0, k - 1), min(n - 1, k + 1)
        span = t[hi] - t[lo]
        slopes.append(tuple((q[hi][j] - q[lo][j]) / span for j in range(3)))  # type: ignore[arg-type]
    return tuple(slopes)


class CsvTrajectory:
    """Cubic Hermite interpolation through `TrajectorySamples`."""

    __slots__ = ("_dq", "_q", "_t")

    def __init__(self, samples: TrajectorySamples) -> None:
        self._t = samples.t
        self._q = samples.q
        self._dq = samples.dq or _finite_difference_slopes(samples.t, samples.q)

    def sample(self, t: float) -> Setpoint:
        """The set point at time t (s)."""
        times = self._t
        if t <= times[0] or t >= times[-1]:
            held = self._q[0] if t <= times[0] else self._q[-1]
            return Setpoint(held, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        k = bisect.bisect_right(times, t) - 1
        h = times[k + 1] - times[k]
        u = (t - times[k]) / h
        # Hermite basis and its first two derivatives in u
        h00, h10, h01, h11 = (
            2 * u**3 - 3 * u**2 + 1,
            u**3 - 2 * u**2 + u,
            -2 * u**3 + 3 * u**2,
            u**3 - u**2,
        )
        d00, d10, d01, d11 = (
            6 * u**2 - 6 * u,
            3 * u**2 - 4 * u + 1,
            -6 * u**2 + 6 * u,
            3 * u**2 - 2 * u,
        )
        s00, s10, s01, s11 = 12 * u - 6, 6 * u - 4, -12 * u + 6, 6 * u - 2
        q0, q1, m0, m1 = self._q[k], self._q[k + 1], self._dq[k], self._dq[k + 1]
        q = tuple(h00 * q0[j] + h10 * h * m0[j] + h01 * q1[j] + h11 * h * m1[j] for j in range(3))
        dq = tuple((d00 * q0[j] + d01 * q1[j]) / h + d10 * m0[j] + d11 * m1[j] for j in range(3))
        ddq = tuple(
            (s00 * q0[j] + s01 * q1[j]) / h**2 + (s10 * m0[j] + s11 * m1[j]) / h for j in range(3)
        )
        return Setpoint(q, dq, ddq)  # type: ignore[arg-type]

    def max_frequency_hz(self) -> tuple[float | None, float | None, float | None]:
        """Sampled data carries no closed-form tone: checked on speed only."""
        return (None, None, None)
