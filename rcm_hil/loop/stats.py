"""Cycle statistics measured every cycle (docs/architecture.md §7): period, latency, compute time,
misses."""

import itertools
import math
from dataclasses import dataclass


def percentile(sorted_values: list[float], fraction: float) -> float:
    """Nearest-rank percentile of already sorted values (0.0 for none)."""
    if not sorted_values:
        return 0.0
    # nearest rank: the smallest value with at least `fraction` of the values at or below it
    rank = min(len(sorted_values), max(1, math.ceil(fraction * len(sorted_values))))
    return sorted_values[rank - 1]


@dataclass(frozen=True, slots=True)
class Distribution:
    """p50, p99 and max of a timing, in seconds."""

    p50: float
    p99: float
    max: float

    @classmethod
    def of(cls, values: list[float]) -> "Distribution":
        ordered = sorted(values)
        return cls(
            percentile(ordered, 0.5), percentile(ordered, 0.99), ordered[-1] if ordered else 0.0
        )


@dataclass(frozen=True, slots=True)
class CycleSummary:
    """What the run's cycles looked like."""

    cycles: int
    period: Distribution
    period_error: Distribution  # |period − nominal|
    latency: Distribution  # SYNC sent → last TPDO in, over the cycles that had them all
    compute: Distribution  # measurement in → command ready
    late: int  # cycles that started after their deadline
    missing_samples: int  # TPDO samples not there by the deadline (late ones included)
    # TPDO samples that came after their deadline, counted in the cycle they came in: the part
    # of `missing_samples` that was late rather than lost
    late_samples: int = 0


class CycleStats:
    """Accumulates per-cycle timings (seconds) of one run."""

    def __init__(self, nominal_period: float) -> None:
        self.nominal_period = nominal_period
        self.periods: list[float] = []
        self.latencies: list[float] = []
        self.computes: list[float] = []
        self.late = 0
        self.missing_samples = 0
        self.late_samples = 0

    def add(
        self,
        period: float | None,
        latency: float | None,
        compute: float,
        late: bool,
        missing: int,
        late_samples: int = 0,
    ) -> None:
        """One cycle; period None for the first, latency None when a TPDO was missing;
        `missing` TPDO samples not in by this cycle's deadline, `late_samples` of earlier cycles
        that came after theirs."""
        if period is not None:
            self.periods.append(period)
        if latency is not None:
            self.latencies.append(latency)
        self.computes.append(compute)
        self.late += late
        self.missing_samples += missing
        self.late_samples += late_samples

    def summary(self) -> CycleSummary:
        errors = [abs(p - self.nominal_period) for p in self.periods]
        return CycleSummary(
            cycles=len(self.computes),
            period=Distribution.of(self.periods),
            period_error=Distribution.of(errors),
            latency=Distribution.of(self.latencies),
            compute=Distribution.of(self.computes),
            late=self.late,
            missing_samples=self.missing_samples,
            late_samples=self.late_samples,
        )


@dataclass(frozen=True, slots=True)
class SyncSummary:
    """The SYNC frames the master saw on the bus when the bus sent them by itself (periodic
    SYNC): how many, and their period measured between two seen (s)."""

    frames: int
    period: Distribution
    min: float  # s
    mean: float  # s

    @classmethod
    def of(cls, times: list[float]) -> "SyncSummary":
        """From the monotonic times (s) the SYNC frames were seen, in order."""
        periods = [b - a for a, b in itertools.pairwise(times)]
        return cls(
            len(times),
            Distribution.of(periods),
            min(periods, default=0.0),
            sum(periods) / len(periods) if periods else 0.0,
        )
