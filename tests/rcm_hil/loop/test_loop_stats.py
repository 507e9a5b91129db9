"""Cycle statistics: nearest-rank percentiles, period error, late and missing counts."""

import pytest

from rcm_hil.loop.stats import CycleStats, Distribution, percentile


def test_percentile_of_nothing_is_zero():
    assert percentile([], 0.5) == 0.0


def test_percentile_of_one_value_is_that_value():
    assert [percentile([7.0], f) for f in (0.0, 0.5, 0.99, 1.0)] == [7.0] * 4


def test_percentiles_by_nearest_rank():
    values = [float(v) for v in range(1, 102)]  # 1 … 101: rank r of 0 … 100 is r + 1
    assert percentile(values, 0.0) == 1.0
    assert percentile(values, 0.5) == 51.0
    assert percentile(values, 0.99) == 100.0
    assert percentile(values, 1.0) == 101.0


@pytest.mark.parametrize("fraction", [-0.5, 1.5])
def test_percentile_fraction_outside_0_1_stays_within_the_values(fraction):
    values = [1.0, 2.0, 3.0]
    assert percentile(values, fraction) == (1.0 if fraction < 0 else 3.0)


def test_distribution_sorts_its_values():
    values = [float(v) for v in range(101, 0, -1)]
    assert Distribution.of(values) == Distribution(51.0, 100.0, 101.0)


def test_distribution_of_nothing_is_zero():
    assert Distribution.of([]) == Distribution(0.0, 0.0, 0.0)


def test_cycle_stats_summary():
    stats = CycleStats(nominal_period=0.25)
    # The first cycle has no period (no previous start).
    stats.add(None, latency=0.125, compute=0.0625, late=False, missing=0)
    stats.add(0.25, latency=0.125, compute=0.0625, late=False, missing=1)
    stats.add(0.5, latency=0.25, compute=0.125, late=True, missing=0)
    stats.add(0.125, latency=0.125, compute=0.0625, late=False, missing=3)
    summary = stats.summary()
    assert summary.cycles == 4
    assert summary.period == Distribution(0.25, 0.5, 0.5)
    # |period − nominal| = 0, 0.25, 0.125
    assert summary.period_error == Distribution(0.125, 0.25, 0.25)
    assert summary.latency == Distribution(0.125, 0.25, 0.25)
    assert summary.compute == Distribution(0.0625, 0.125, 0.125)
    assert summary.late == 1
    assert summary.missing_samples == 4


def test_cycle_stats_of_no_cycle():
    summary = CycleStats(0.001).summary()
    assert summary.cycles == 0 and summary.late == 0 and summary.missing_samples == 0
    assert summary.late_samples == 0
    assert summary.period == Distribution(0.0, 0.0, 0.0)


def test_a_cycle_without_latency_counts_but_stays_out_of_the_latency_distribution():
    stats = CycleStats(nominal_period=0.25)
    stats.add(None, latency=0.125, compute=0.0625, late=False, missing=0)
    stats.add(0.25, latency=None, compute=0.0625, late=False, missing=2)  # a TPDO missing
    stats.add(0.25, latency=0.25, compute=0.0625, late=False, missing=0)
    summary = stats.summary()
    assert summary.cycles == 3 and summary.missing_samples == 2
    assert summary.latency == Distribution(0.125, 0.25, 0.25)  # of 0.125, 0.25; no 0 or NaN
    assert stats.latencies == [0.125, 0.25]


def test_late_samples_are_counted_beside_the_missing_ones():
    stats = CycleStats(nominal_period=0.25)
    stats.add(None, latency=None, compute=0.0625, late=False, missing=2)  # 2 not in by deadline
    stats.add(0.25, latency=0.125, compute=0.0625, late=False, missing=0, late_samples=1)
    summary = stats.summary()
    assert summary.missing_samples == 2  # not there by the deadline: late or lost
    assert summary.late_samples == 1  # of which one came after its deadline


def test_percentile_is_nearest_rank():
    # the smallest value with at least that fraction of the values at or below it
    assert percentile([1.0, 2.0, 3.0, 4.0], 0.5) == 2.0
    assert percentile([1.0, 2.0], 0.5) == 1.0
    assert percentile([float(v) for v in range(1, 101)], 0.99) == 99.0
    assert percentile([1.0, 2.0, 3.0], 1.0) == 3.0


def test_the_sync_summary_measures_the_periods_between_the_syncs_seen():
    from rcm_hil.loop.stats import SyncSummary

    summary = SyncSummary.of([0.0, 0.001, 0.002, 0.0035, 0.0045])
    assert summary.frames == 5
    assert summary.period.p50 == pytest.approx(0.001)
    assert summary.period.max == pytest.approx(0.0015)
    assert summary.min == pytest.approx(0.001)
    assert summary.mean == pytest.approx(0.0045 / 4)
    assert SyncSummary.of([]).frames == 0 and SyncSummary.of([1.0]).mean == 0.0
