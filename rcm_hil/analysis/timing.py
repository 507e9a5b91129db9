"""Cycle timing of a run from its recorded control cycles: period, latency SYNC → last TPDO,
compute time, late cycles and missing samples."""

import numpy as np

from rcm_hil.analysis.metric_table import Metric
from rcm_hil.analysis.series import ControlSeries

_QUANTILES = (("p50", 50.0), ("p99", 99.0), ("max", 100.0))


def _distribution(name: str, label: str, values: np.ndarray) -> list[Metric]:
    values = values[np.isfinite(values)]
    if not len(values):
        return []
    return [
        Metric(f"{name}_{tag}", "timing", f"{label}, {tag}", "s", float(np.percentile(values, q)))
        for tag, q in _QUANTILES
    ]


def timing_metrics(series: ControlSeries, period: float, missing_states: int) -> list[Metric]:
    """Timing of every recorded cycle of ``series`` (the start included: a late cycle there
    counts too); ``period``: the control period (s); ``missing_states``: control cycles the
    recording lacks (its sequence numbers' gaps)."""
    n = len(series)
    return [
        Metric("cycles", "timing", "control cycles recorded", "cycles", float(n)),
        Metric("bench_time", "timing", "bench time of the cycles recorded", "s", n * period),
        # the first cycle has no previous one: its period is 0 by definition
        *_distribution("period", "cycle period (wall clock)", series.period[1:]),
        *_distribution("latency", "latency SYNC → last TPDO", series.latency),
        *_distribution("compute", "control law compute time", series.compute),
        Metric(
            "late_cycles",
            "timing",
            "late cycles (deadline missed)",
            "cycles",
            float(np.count_nonzero(series.late)),
        ),
        Metric(
            "missing_tpdo_samples",
            "timing",
            "cycles with a TPDO missing at the deadline",
            "cycles",
            float(np.count_nonzero(np.isnan(series.latency))),
        ),
        Metric(
            "missing_state_messages",
            "timing",
            "control cycles missing from the recording",
            "cycles",
            float(missing_states),
        ),
    ]
