"""Does the configured cycle fit on the bus? (docs/architecture.md §3: computed, and refused when it
cannot.)"""

from drivers.cia402.objects import RPDO1_MAPPING, RPDO2_MAPPING, TPDO1_MAPPING
from drivers.transport.wire import BusLoadError, FrameShape, bus_load
from rcm_hil.config.bench import BenchConfig

CIA_GUIDELINE = 0.7  # CiA's planning guideline for the busy fraction of a cycle


def _bytes(mapping) -> int:
    return sum(entry.bits for entry in mapping) // 8


def cyclic_frames(drives: int, demands: bool = False) -> list[FrameShape]:
    """Frames on the bus in the busiest cycle: SYNC, one RPDO1 and one TPDO1 per drive, and
    with `demands` one position demand (RPDO2: one drive a cycle, in rotation). TPDO2 and
    heartbeats are event driven or slow, and come on top at a small average rate."""
    return [
        FrameShape(0),
        *[FrameShape(_bytes(RPDO1_MAPPING)) for _ in range(drives)],
        *([FrameShape(_bytes(RPDO2_MAPPING))] if demands else []),
        *[FrameShape(_bytes(TPDO1_MAPPING)) for _ in range(drives)],
    ]


def check_bus_budget(config: BenchConfig) -> float:
    """The worst-case busy fraction of each cycle; BusLoadError when the frames cannot fit."""
    try:
        return bus_load(
            cyclic_frames(
                len(config.joints), any(j.following_error is not None for j in config.joints)
            ),
            config.bus.bitrate,
            config.clock.period,
            max_load=1.0,
        )
    except BusLoadError as too_much:
        raise BusLoadError(
            f"CAN bus load: SYNC, RPDO1 and TPDO1 of {len(config.joints)} drives (and a "
            f"position demand) do not fit "
            f"(bus.bitrate, clock.period): {too_much}"
        ) from None
