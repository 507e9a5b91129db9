"""Runs side by side: every metric of each, its ratio to the first run's, and the regression
gate (``compare --baseline GOLDEN --max-ratio METRIC=1.1``)."""

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from rcm_hil.analysis.metric_table import Metric
from rcm_hil.analysis.run_analysis import RunAnalysis


def ratio(value: float | None, reference: float | None) -> float | None:
    """``value / reference``; 1 when both are 0, infinite when only the reference is;
    ``None`` when either run lacks the metric."""
    if value is None or reference is None:
        return None
    if reference == 0:
        return 1.0 if value == 0 else math.copysign(math.inf, value)
    return value / reference


@dataclass(frozen=True, slots=True)
class Comparison:
    """The runs (the first is the reference) and their metrics in report order (each key
    once, in the order of the first run that has it)."""

    runs: tuple[RunAnalysis, ...]
    metrics: tuple[Metric, ...]

    def value(self, run: int, key: str) -> float | None:
        return self.runs[run].value(key)

    def ratio(self, run: int, key: str) -> float | None:
        """Run ``run``'s value of ``key`` over the first run's."""
        return ratio(self.value(run, key), self.value(0, key))


def compare(runs: Sequence[RunAnalysis]) -> Comparison:
    """The comparison of ``runs``, the first being the reference."""
    seen: dict[str, Metric] = {}
    for run in runs:
        for metric in run.metrics:
            seen.setdefault(metric.key, metric)
    return Comparison(tuple(runs), tuple(seen.values()))


def gated_keys(comparison: Comparison, name: str) -> list[str]:
    """The metric keys ``--max-ratio NAME=…`` limits: ``NAME`` itself, or every joint of the
    family ``NAME`` (``rms_error`` → ``rms_error.j5``, ``.j6``, ``.j7``)."""
    return [m.key for m in comparison.metrics if name in (m.key, m.family)]


@dataclass(frozen=True, slots=True)
class Regression:
    """A metric of a run that the gate refuses: its ratio to the baseline over the limit, or
    ``None`` when the run lacks a metric the baseline has."""

    path: str
    key: str
    ratio: float | None
    limit: float

    def describe(self) -> str:
        if self.ratio is None:
            return f"{self.key}: not in {self.path} (the baseline has it)"
        return f"{self.key}: {self.ratio:.3g}× the baseline (limit {self.limit:g}×) in {self.path}"


def regressions(comparison: Comparison, limits: Mapping[str, float]) -> list[Regression]:
    """Every metric of runs 1 … that got worse than ``limits`` allow (name → largest ratio to
    the first run); names are resolved by :func:`gated_keys`."""
    found = []
    for index, run in enumerate(comparison.runs[1:], start=1):
        for name, limit in limits.items():
            for key in gated_keys(comparison, name):
                if comparison.value(0, key) is None:
                    continue  # nothing to hold the run to
                value = comparison.ratio(index, key)
                if value is None or value > limit:
                    found.append(Regression(run.info.path, key, value, limit))
    return found
