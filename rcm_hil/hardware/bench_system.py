"""The run's hardware from its configuration: the joints' drives behind a `DriveNetwork` on a
port, under a `Cia402System`. Every run builds it here, over a bus (the supervisor opens the
port) or in process (:mod:`rcm_hil.hardware.in_process`)."""

from drivers.master.network import DriveNetwork
from drivers.transport.can_port import CanPort
from rcm_hil.config.bench import BenchConfig, periodic_sync
from rcm_hil.hardware.cia402_system import Cia402System
from rcm_hil.hardware.commissioning import drive_configs


def bench_system(config: BenchConfig, port: CanPort, hardware: bool) -> Cia402System:
    """The configured joints' drives on `port` (which the system then owns and closes), as
    the master boots them (`drive_configs`: on `hardware`, within the commissioning limits).

    The network waits for each cycle's TPDO1s: in lockstep until the drives' cycle marker
    (`clock.lockstep_timeout` s is only a hang check) with heartbeats counted in cycles; in
    realtime `clock.realtime_deadline` periods. The bus sends the SYNC itself when the clock
    says so (`periodic_sync`)."""
    clock = config.clock
    lockstep = clock.mode == "lockstep"
    drives = drive_configs(config, hardware)
    network = DriveNetwork(
        port,
        drives,
        clock.period,
        deadline=clock.lockstep_timeout if lockstep else clock.realtime_deadline * clock.period,
        bench_time=lockstep,
        periodic_sync=periodic_sync(config),
    )
    return Cia402System(
        network,
        tuple(j.transmission for j in config.joints),
        tuple(d.max_torque_permille for d in drives),
    )
