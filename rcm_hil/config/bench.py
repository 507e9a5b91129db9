"""The bench's configuration: one typed tree, loaded strictly from `configs/bench.yaml`."""

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from bench_common.clock import ClockMode
from bench_common.config_fields import field_doc
from drivers.cia402.objects import FOLLOWING_ERROR_OFF
from drivers.master.drive import DriveConfig
from drivers.master.profile import DriveProfile
from drivers.transport.can_port import periodic_sync_supported
from drivers.transport.virtual_bus import INTERFACE_NAME as VIRTUAL_INTERFACE
from plant_emulator.firmware.params import DriveParams
from plant_emulator.params import PlantParams
from rcm_hil.config.convert import apply_override, from_data
from rcm_hil.config.errors import ConfigError
from rcm_hil.config.faults import FaultsConfig
from rcm_hil.config.yaml_file import parse_yaml, read_yaml
from rcm_hil.controllers.registry import ControllerParams
from rcm_hil.hardware.transmission import TransmissionParams, position_to_counts
from rcm_hil.loop.safety import SafetyLimits
from rcm_hil.model.params import ModelParams
from rcm_hil.trajectories.approach import ApproachLimits
from rcm_hil.trajectories.envelope import EnvelopeLimits
from rcm_hil.trajectories.registry import TrajectoryParams

DEFAULT_CONFIG = Path(__file__).resolve().parents[2] / "configs" / "bench.yaml"
SyncSource = Literal["auto", "burst", "periodic"]


@dataclass(frozen=True, slots=True)
class BusConfig:
    """Which CAN bus the controller talks on."""

    interface: str = field(
        default="rcm_virtual",
        metadata=field_doc(
            "python-can interface: rcm_virtual (the bench's virtual bus), socketcan, pcan, …"
        ),
    )
    channel: str = field(default="bench", metadata=field_doc("python-can channel (vcan0, can0 …)"))
    bitrate: int = field(
        default=1_000_000, metadata=field_doc("CAN bitrate, bit/s", 10_000, 1_000_000)
    )
    emulate: bool = field(
        default=True,
        metadata=field_doc("start the plant emulator (false when real drives are on the bus)"),
    )


@dataclass(frozen=True, slots=True)
class ClockConfig:
    """How cycles are paced (docs/architecture.md §7)."""

    mode: ClockMode = field(
        default="realtime",
        metadata=field_doc(
            "realtime: SYNC paced on the monotonic clock; lockstep: the emulator "
            "advances one period per SYNC, as fast as the machine allows"
        ),
    )
    period: float = field(default=1e-3, metadata=field_doc("control and SYNC period, s", 1e-4, 0.1))
    realtime_deadline: float = field(
        default=0.8,
        metadata=field_doc(
            "realtime: TPDOs must be in within this fraction of the period", 0.05, 1.0
        ),
    )
    sync: SyncSource = field(
        default="auto",
        metadata=field_doc(
            "who times the SYNC: burst: the loop sends it in each cycle's burst, timed "
            "in Python (the bench's virtual bus, lockstep); periodic: the bus sends it by "
            "itself (python-can send_periodic: the kernel's broadcast manager on socketcan) "
            "and the loop synchronises on the SYNC it sees; auto: periodic in realtime on "
            "every interface but rcm_virtual, else burst"
        ),
    )
    lockstep_timeout: float = field(
        default=5.0,
        metadata=field_doc(
            "lockstep: a hang check, s of wall time: the emulator closes each cycle "
            "with its cycle marker, so this bounds only the wait for one that answers nothing",
            1e-3,
            60.0,
        ),
    )


@dataclass(frozen=True, slots=True)
class JointConfig:
    """One joint as the controller side sees it: its drive and its transmission."""

    name: str = field(metadata=field_doc("joint name for messages (joint 5 …)"))
    drive: DriveConfig = field(metadata=field_doc("what the master writes to the drive at boot"))
    transmission: TransmissionParams = field(metadata=field_doc("SI ↔ wire units"))
    following_error: float | None = field(
        default=None,
        metadata=field_doc(
            "the drive's following error window 0x6065, rad or m: past it for "
            "drive.following_error_timeout_ms the drive faults (EMCY 0x8611); an outer "
            "bound beyond safety.tracking_error_max; None: the drive does not check",
            0.0,
        ),
    )
    commissioned: bool = field(
        default=False,
        metadata=field_doc(
            "on hardware: drive.max_torque_permille applies; false: at most the profile's "
            "commissioning_torque_permille (a first run on real drives at low torque)"
        ),
    )

    def __post_init__(self) -> None:
        check_profile_fits(self.drive.profile, self.transmission)
        counts = self.following_error_counts
        if counts is not None and not 0 < counts < FOLLOWING_ERROR_OFF[1]:
            raise ValueError(
                f"following_error {self.following_error} is {counts} encoder counts: 0 or "
                f"0xFFFFFFFF and beyond would switch the drive's check off"
            )

    @property
    def following_error_counts(self) -> int | None:
        """The window in encoder counts, as 0x6065 takes it."""
        if self.following_error is None:
            return None
        return abs(position_to_counts(self.following_error, self.transmission))


def check_profile_fits(profile: DriveProfile, transmission: TransmissionParams) -> None:
    """The drive profile's units and rated torque are the transmission's (ValueError)."""
    units = profile.units
    if units.counts_per_rev != transmission.counts_per_rev:
        raise ValueError(
            f"profile {profile.name!r} counts {units.counts_per_rev} increments per "
            f"revolution, transmission.counts_per_rev {transmission.counts_per_rev}"
        )
    if units.velocity_unit_rpm != transmission.velocity_unit_rpm:
        raise ValueError(
            f"profile {profile.name!r} has a velocity unit of "
            f"{units.velocity_unit_rpm:g} rpm, transmission.velocity_unit_rpm "
            f"{transmission.velocity_unit_rpm:g}"
        )
    rated = round(transmission.rated_torque * 1000.0)
    if profile.rated_torque_mnm and profile.rated_torque_mnm != rated:
        raise ValueError(
            f"profile {profile.name!r} has a rated torque of "
            f"{profile.rated_torque_mnm} mN·m, transmission.rated_torque {rated} mN·m"
        )


@dataclass(frozen=True, slots=True)
class EmulatorConfig:
    """The emulated drives and plant (the truth the controller does not know)."""

    plant: PlantParams = field(metadata=field_doc("RCM mechanics, motors, reducers, friction"))
    drives: tuple[DriveParams, DriveParams, DriveParams] = field(
        metadata=field_doc("the emulated drives of joints 5, 6, 7")
    )


@dataclass(frozen=True, slots=True)
class RecordingConfig:
    """Where and how the run is recorded."""

    out_dir: str = field(default="logs", metadata=field_doc("folder of the MCAP files"))
    flush_interval: float = field(
        default=0.25,
        metadata=field_doc(
            "a chunk is closed at least this often, s (what a SIGKILL can lose)", 0.01, 60.0
        ),
    )


@dataclass(frozen=True, slots=True)
class BenchConfig:
    """Everything one run needs."""

    duration: float = field(
        metadata=field_doc("length of the run, s (at least a millisecond)", 1e-3)
    )
    bus: BusConfig = field(metadata=field_doc("CAN bus"))
    clock: ClockConfig = field(metadata=field_doc("pacing"))
    controller: ControllerParams = field(metadata=field_doc("the controller under test"))
    trajectory: TrajectoryParams = field(metadata=field_doc("the reference motion"))
    model: ModelParams = field(metadata=field_doc("the controller's nominal dynamics"))
    joints: tuple[JointConfig, JointConfig, JointConfig] = field(
        metadata=field_doc("joints 5, 6, 7")
    )
    safety: SafetyLimits = field(metadata=field_doc("protective-stop limits"))
    emulator: EmulatorConfig = field(metadata=field_doc("emulated drives and plant"))
    recording: RecordingConfig = field(metadata=field_doc("MCAP output"))
    envelope: EnvelopeLimits = field(
        default=EnvelopeLimits(), metadata=field_doc("the paper's motion envelope, checked first")
    )
    faults: FaultsConfig = field(
        default=FaultsConfig(), metadata=field_doc("faults injected into the virtual bus")
    )
    approach: ApproachLimits = field(
        default=ApproachLimits(),
        metadata=field_doc("the move to the trajectory's first point before tracking starts"),
    )

    def __post_init__(self) -> None:
        nodes = [j.drive.node for j in self.joints]
        if len(set(nodes)) != 3:
            raise ValueError(f"joints need three distinct node ids, got {nodes}")
        if self.bus.emulate and [d.node for d in self.emulator.drives] != nodes:
            emulated = [d.node for d in self.emulator.drives]
            raise ValueError(f"emulated drive nodes {emulated} differ from the joints' {nodes}")
        emulated = [d.node for d in self.emulator.drives]
        for fault in self.faults.drive_faults():
            if not self.bus.emulate or fault.node not in emulated:
                raise ValueError(
                    f"faults: {fault.kind} on node {fault.node}: drive faults need "
                    f"the run's emulator, whose drives are nodes {emulated}"
                )
        for process_fault in self.faults.process_faults():
            if process_fault.process == "emulator" and not self.bus.emulate:
                raise ValueError(
                    f"faults: {process_fault.describe()}: this run starts no "
                    f"emulator (bus.emulate is false)"
                )
        for j, (speed, limit) in enumerate(
            zip(self.approach.max_speed, self.safety.dq_max, strict=True)
        ):
            if speed > limit:
                raise ValueError(
                    f"approach.max_speed[{j}] = {speed:g} is beyond "
                    f"safety.dq_max[{j}] = {limit:g}: the approach would stop"
                )
        if self.clock.sync == "periodic" and (
            self.clock.mode == "lockstep" or self.bus.interface == VIRTUAL_INTERFACE
        ):
            raise ValueError(
                f"clock.sync: periodic needs the realtime clock on an interface "
                f"other than {VIRTUAL_INTERFACE} (whose burst carries the SYNC "
                f"beside the lockstep cycle marker)"
            )
        if self.faults.active and self.bus.interface != VIRTUAL_INTERFACE:
            raise ValueError(
                f"faults: only the bench's virtual bus ({VIRTUAL_INTERFACE}) can "
                f"inject them, not {self.bus.interface}"
            )


def periodic_sync(config: BenchConfig) -> bool:
    """Whether the run's SYNC is sent by the bus itself (`ClockConfig.sync`)."""
    clock = config.clock
    if clock.sync == "auto":
        return clock.mode == "realtime" and periodic_sync_supported(config.bus.interface)
    return clock.sync == "periodic"


def include_relative(name: str, including: str) -> tuple[Any, str]:
    """The data of `{include: name}` in the file `including`: `name` is relative to it."""
    path = Path(including).parent / name
    return read_yaml(path), str(path)


def load_bench_config(path: Path = DEFAULT_CONFIG, overrides: tuple[str, ...] = ()) -> BenchConfig:
    """The configuration in `path` with `key.path=value` overrides applied (strict)."""
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise ConfigError(str(path), "", "expected a mapping at the top level")
    for assignment in overrides:
        apply_override(data, assignment, lambda text: parse_yaml(text, "--set"))
    return from_data(BenchConfig, data, str(path), include=include_relative)
