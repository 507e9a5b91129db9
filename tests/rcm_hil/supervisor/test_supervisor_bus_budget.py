"""The bus budget of the configured cycle (docs/architecture.md §3, cia402.md timing facts)."""

import pytest

from drivers.transport.wire import BusLoadError, FrameShape
from rcm_hil.config.bench import load_bench_config
from rcm_hil.supervisor.bus_budget import check_bus_budget, cyclic_frames


def test_cyclic_frames_are_sync_and_one_rpdo1_and_tpdo1_per_drive():
    # SYNC has no data; RPDO1 = controlword + target torque (4 bytes); TPDO1 = position +
    # velocity actual (8 bytes).
    assert cyclic_frames(3) == [FrameShape(0), *[FrameShape(4)] * 3, *[FrameShape(8)] * 3]
    # with following-error windows, one position demand (RPDO2, 4 bytes) a cycle on top
    assert cyclic_frames(3, demands=True) == [
        FrameShape(0),
        *[FrameShape(4)] * 4,
        *[FrameShape(8)] * 3,
    ]


def test_default_configuration_uses_84_percent_of_its_busiest_cycle():
    # Worst-case stuffing, interframe space included: SYNC 55 bits, a 4-byte frame 95, an
    # 8-byte frame 135 → 55 + 4·95 + 3·135 = 840 bits = 840 µs of the 1 ms period at 1 Mbit/s.
    assert check_bus_budget(load_bench_config()) == pytest.approx(0.840, abs=1e-12)


def test_half_the_bitrate_does_not_fit_and_the_error_gives_the_numbers():
    config = load_bench_config(overrides=("bus.bitrate=500000",))
    with pytest.raises(BusLoadError) as raised:
        check_bus_budget(config)
    message = str(raised.value)
    for number in ("8 frames", "840 bits", "1680 µs", "500000 bit/s", "168%", "1 ms"):
        assert number in message


def test_half_the_bitrate_fits_at_half_the_rate():
    config = load_bench_config(overrides=("bus.bitrate=500000", "clock.period=0.002"))
    assert check_bus_budget(config) == pytest.approx(0.840, abs=1e-12)
