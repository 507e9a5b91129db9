"""One CiA 402 drive as the master sees it: its configuration, its SDO boot-time set-up, and the
controlword it gets each cycle from the state it reports.

State changes are requests, never blocking calls: `request_enable()` and friends set a target, and
each cycle `next_controlword()` picks the one command that moves the drive from the power state
its last statusword (TPDO2) confirmed one step towards that target. A drive that leaves operation
enabled without being asked is latched to quick stop and never re-enabled without a new request.
"""

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from enum import Enum

from bench_common.config_fields import field_doc
from drivers.cia402 import objects as od
from drivers.cia402.states import (
    HOMING_OPERATION_START,
    Controlword,
    PowerState,
    command_towards_enabled,
    decode_statusword,
)
from drivers.codec.frame import Frame
from drivers.codec.nmt import pack_consumer_heartbeat
from drivers.codec.pdo import (
    RPDO_COMM,
    RPDO_MAP,
    TPDO_COMM,
    TPDO_MAP,
    TRANSMISSION_EVENT_PROFILE,
    PdoCodec,
    rpdo_cob_id,
    tpdo_cob_id,
    wrap_i32,
)
from drivers.master.brake import brake_closed
from drivers.master.errors import BootError, SdoError, object_name
from drivers.master.events import LeftOperation, NetworkEvent, PowerStateChanged
from drivers.master.homing import select_cst, write_reference
from drivers.master.profile import DriveProfile
from drivers.master.remap import PdoSetup, RemapMismatch, verify_pdo, write_pdo
from drivers.master.sdo_client import SdoClient

# PDO transmission type 1: RPDO applied at, TPDO sampled at, every SYNC (docs/architecture.md §3).
TRANSMISSION_EVERY_SYNC = 1


@dataclass(frozen=True, slots=True)
class DriveConfig:
    """What the master writes to and expects from one drive at boot."""

    node: int = field(metadata=field_doc("CANopen node id", 1, 127))
    profile: DriveProfile = field(
        default=DriveProfile(),
        metadata=field_doc(
            "the drive model's profile: mapping, heartbeats, 0x6007, quirks "
            "(configs/drives/profiles/)"
        ),
    )
    rated_torque_mnm: int = field(
        default=0,
        metadata=field_doc(
            "expected 0x6076 motor rated torque, the unit of every torque on the wire, "
            "mN·m; read and checked at boot; 0 = not checked",
            0,
            0xFFFFFFFF,
        ),
    )
    max_torque_permille: int = field(
        default=1000, metadata=field_doc("0x6072 max torque, ‰ of rated torque 0x6076", 0, 65535)
    )
    following_error_window: int | None = field(
        default=None,
        metadata=field_doc(
            "0x6065 following error window, encoder counts; given, the position "
            "demand goes to the drive in RPDO2 and it faults (EMCY 0x8611) past the "
            "window; None: neither (the bench sets it from joints[].following_error)",
            1,
            0xFFFFFFFE,
        ),
    )
    position_window: tuple[int, int] | None = field(
        default=None,
        metadata=field_doc(
            "where the position actual 0x6064 must be before the drive is enabled, "
            "(lowest, highest) increments; None: not checked (the bench sets it from "
            "safety.q_min/q_max on hardware)"
        ),
    )
    following_error_timeout_ms: int = field(
        default=50,
        metadata=field_doc(
            "0x6066 following error time out: how long the error may exceed the window, ms",
            0,
            65535,
        ),
    )
    tpdo2_event_timer_ms: int = field(
        default=50, metadata=field_doc("TPDO2 (statusword, torque) event timer, ms", 0, 65535)
    )
    tpdo2_inhibit_100us: int = field(
        default=10, metadata=field_doc("TPDO2 inhibit time, 100 µs units", 0, 65535)
    )
    boot_timeout_s: float = field(
        default=2.0,
        metadata=field_doc("wait for the boot-up after NMT reset communication, s", 0.0),
    )
    sdo_timeout_s: float = field(
        default=0.5, metadata=field_doc("wait for each SDO response, s", 0.0)
    )
    enable_timeout_s: float = field(
        default=1.0, metadata=field_doc("wait for operation enabled once requested, s", 0.0)
    )

    def __post_init__(self) -> None:
        if not 1 <= self.node <= 127:
            raise ValueError(f"node id {self.node} outside 1..127")
        if self.position_window is not None and self.position_window[0] > self.position_window[1]:
            raise ValueError(f"node {self.node}: position window {self.position_window} is empty")
        if self.following_error_window in od.FOLLOWING_ERROR_OFF:
            raise ValueError(
                f"node {self.node}: following error window {self.following_error_window} "
                f"would switch the drive's check off; give 1..0xFFFFFFFE counts"
            )


@dataclass(frozen=True, slots=True)
class Identity:
    """The drive's 0x1018 identity record."""

    vendor_id: int
    product_code: int
    revision: int
    serial: int


class Target(Enum):
    """Where the master wants the drive's power state machine."""

    DISABLED = "disabled"  # switch on disabled (disable voltage)
    ENABLED = "enabled"  # operation enabled
    QUICK_STOP = "quick stop"  # quick stop, then switch on disabled


class Cia402Drive:
    """One drive: boot-time SDO set-up, power-state tracking and the controlword of each cycle."""

    def __init__(self, config: DriveConfig) -> None:
        self.config = config
        self.node = config.node
        self.rpdo1_cob_id = rpdo_cob_id(1, self.node)
        self.tpdo1_cob_id = tpdo_cob_id(1, self.node)
        self.tpdo2_cob_id = tpdo_cob_id(2, self.node)
        self.rpdo2_cob_id = rpdo_cob_id(2, self.node)
        mapping = config.profile.pdo
        self.rpdo1 = PdoCodec(mapping.entries("rpdo1"))
        self.rpdo2 = PdoCodec(mapping.entries("rpdo2"))
        self.tpdo1 = PdoCodec(mapping.entries("tpdo1"))
        self.tpdo2 = PdoCodec(mapping.entries("tpdo2"))
        self.identity: Identity | None = None
        self.target = Target.DISABLED
        self.statusword: int | None = None
        self.state: PowerState | None = None
        self.controlword = int(Controlword.DISABLE_VOLTAGE)  # the last one sent
        self._operating = False  # reached operation enabled since the last enable request
        self.homing_start = False
        """Set controlword bit 4 (homing operation start) while operation is enabled."""

    # --- boot ------------------------------------------------------------------------------

    def pdo_setups(self) -> tuple[PdoSetup, ...]:
        """RPDO1, TPDO1 and TPDO2 as docs/architecture.md §3 maps them; RPDO2 (the position demand)
        with a following-error window."""
        cfg = self.config
        demand = (
            ()
            if cfg.following_error_window is None
            else (
                PdoSetup(
                    RPDO_COMM + 1,
                    RPDO_MAP + 1,
                    self.rpdo2_cob_id,
                    self.rpdo2.entries,
                    TRANSMISSION_EVERY_SYNC,
                ),
            )
        )
        return (
            PdoSetup(
                RPDO_COMM, RPDO_MAP, self.rpdo1_cob_id, self.rpdo1.entries, TRANSMISSION_EVERY_SYNC
            ),
            PdoSetup(
                TPDO_COMM, TPDO_MAP, self.tpdo1_cob_id, self.tpdo1.entries, TRANSMISSION_EVERY_SYNC
            ),
            PdoSetup(
                TPDO_COMM + 1,
                TPDO_MAP + 1,
                self.tpdo2_cob_id,
                self.tpdo2.entries,
                TRANSMISSION_EVENT_PROFILE,
                inhibit_100us=cfg.tpdo2_inhibit_100us,
                event_timer_ms=cfg.tpdo2_event_timer_ms,
            ),
            *demand,
        )

    def configure(self, sdo: SdoClient, master_node: int) -> Identity:
        """The SDO part of the boot (docs/architecture.md §3), in order: device type (checked),
        identity (recorded), rated torque 0x6076 (checked when configured), position actual 0x6064
        (within the position window when one is given), PDO mapping (written and read back),
        CST mode (read back from 0x6061), max torque (read back), following-error window,
        producer heartbeat, consumer heartbeat of `master_node`, abort connection option: the
        profile's mapping, heartbeats and 0x6007; then the reference (homing.py). Raises
        BootError naming the node and the object, what was expected and what was found."""
        cfg = self.config
        profile = cfg.profile
        with self.naming_failures():
            device_type = sdo.read_u32(od.DEVICE_TYPE, 0)
            if device_type != profile.device_type:
                raise BootError(
                    self.node,
                    f"device type 0x{device_type:08X}, expected 0x{profile.device_type:08X} "
                    f"({profile.name})",
                    object_name(od.DEVICE_TYPE, 0),
                )
            self.identity = Identity(*(sdo.read_u32(od.IDENTITY, sub) for sub in (1, 2, 3, 4)))
            rated = sdo.read_u32(od.MOTOR_RATED_TORQUE, 0) if cfg.rated_torque_mnm else 0
            if rated != cfg.rated_torque_mnm:
                # Every ‰ on the wire is of this torque: a mismatch scales every command.
                raise BootError(
                    self.node,
                    f"rated torque {rated} mN·m, configured {cfg.rated_torque_mnm} mN·m",
                    object_name(od.MOTOR_RATED_TORQUE, 0),
                )
            if cfg.position_window is not None:
                self._check_position(sdo.read_i32(od.POSITION_ACTUAL, 0))
            for setup in self.pdo_setups():
                write_pdo(sdo, setup)
                verify_pdo(sdo, setup)
            select_cst(sdo, self.node)
            sdo.write_u16(od.MAX_TORQUE, 0, cfg.max_torque_permille)
            limit = sdo.read_u16(od.MAX_TORQUE, 0)
            if limit != cfg.max_torque_permille:
                raise BootError(
                    self.node,
                    f"max torque {limit} ‰ read back, expected {cfg.max_torque_permille} ‰",
                    object_name(od.MAX_TORQUE, 0),
                )
            if cfg.following_error_window is not None:
                sdo.write_u32(od.FOLLOWING_ERROR_WINDOW, 0, cfg.following_error_window)
                sdo.write_u16(od.FOLLOWING_ERROR_TIMEOUT, 0, cfg.following_error_timeout_ms)
            beat = profile.heartbeat
            sdo.write_u16(od.PRODUCER_HEARTBEAT, 0, beat.producer_ms)
            sdo.write_u32(
                od.CONSUMER_HEARTBEAT, 1, pack_consumer_heartbeat(master_node, beat.consumer_ms)
            )
            sdo.write_i16(od.ABORT_CONNECTION_OPTION, 0, profile.abort_connection_option)
            write_reference(sdo, profile.homing)
        return self.identity

    def _check_position(self, counts: int) -> None:
        low, high = self.config.position_window
        if not low <= counts <= high:
            # Enabled there, the first cycle's control would fight the limit it is beyond.
            raise BootError(
                self.node,
                f"position {counts} increments, expected within [{low}, {high}] (the joint's "
                f"limits): move the joint inside them before enabling",
                object_name(od.POSITION_ACTUAL, 0),
            )

    def read_statusword(self, sdo: SdoClient, now: float) -> list[NetworkEvent]:
        """Seed the power state from 0x6041 over SDO (the event-driven TPDO2 may be quiet)."""
        with self.naming_failures():
            return self.on_statusword(sdo.read_u16(od.STATUSWORD, 0), now)

    @contextmanager
    def naming_failures(self) -> Iterator[None]:
        """SDO failures and PDO mapping mismatches as a BootError naming this drive."""
        try:
            yield
        except SdoError as error:
            raise BootError(
                self.node, error.reason, object_name(error.index, error.subindex)
            ) from error
        except RemapMismatch as mismatch:
            raise BootError(self.node, str(mismatch), mismatch.obj) from None

    # --- requests --------------------------------------------------------------------------

    def request_enable(self) -> None:
        """Go to operation enabled (0x06 → 0x07 → 0x0F, each after the statusword confirms)."""
        self.target = Target.ENABLED
        self._operating = False

    def request_quick_stop(self) -> None:
        """Quick stop (0x02): the drive ramps down and ends in switch on disabled."""
        self.target = Target.QUICK_STOP

    def request_disable(self) -> None:
        """Disable voltage (0x00): straight to switch on disabled, the bench's resting state."""
        self.target = Target.DISABLED

    # --- each cycle ------------------------------------------------------------------------

    @property
    def enabled(self) -> bool:
        """Whether the last statusword reports operation enabled."""
        return self.state is PowerState.OPERATION_ENABLED

    @property
    def ready(self) -> bool:
        """Operation enabled with the brake (if any) reported open: torque acts."""
        return self.enabled and not (self.config.profile.brake and brake_closed(self.statusword))

    @property
    def braked(self) -> bool:
        """Out of operation enabled and, with a brake, the brake reported closed; without one,
        out of operation enabled and quick stop active (as the bench's stops always were). A
        drive that never reported its state (a failed boot) has nothing to wait for."""
        if self.config.profile.brake is None or self.state is None:
            return self.state not in (PowerState.OPERATION_ENABLED, PowerState.QUICK_STOP_ACTIVE)
        return not self.enabled and brake_closed(self.statusword)

    def on_statusword(self, statusword: int, now: float) -> list[NetworkEvent]:
        """Account a statusword (TPDO2 or SDO); the events it causes."""
        self.statusword = statusword
        previous, self.state = self.state, decode_statusword(statusword)
        if self.state is previous:
            return []
        events: list[NetworkEvent] = [PowerStateChanged(self.node, previous, self.state, now)]
        if self.target is Target.ENABLED:
            if self.enabled:
                self._operating = True
            elif self._operating or self.state in (
                PowerState.FAULT,
                PowerState.FAULT_REACTION_ACTIVE,
            ):
                # Never follow the drive back up on our own: latch a quick stop.
                self.target = Target.QUICK_STOP
                self._operating = False
                events.append(LeftOperation(self.node, self.state, now))
        return events

    def next_controlword(self) -> int:
        """The controlword for this cycle, towards the requested target (also kept as the last
        one sent)."""
        if self.target is Target.ENABLED:
            step = command_towards_enabled(self.state) if self.state else None
            command = step if step is not None else Controlword.DISABLE_VOLTAGE
            if self.homing_start and command is Controlword.ENABLE_OPERATION and self.enabled:
                self.controlword = int(command) | HOMING_OPERATION_START
                return self.controlword
        elif self.target is Target.QUICK_STOP:
            command = Controlword.QUICK_STOP
        else:
            command = Controlword.DISABLE_VOLTAGE
        self.controlword = int(command)
        return self.controlword

    def rpdo(self, torque_permille: int) -> Frame:
        """RPDO1 of this cycle: the next controlword and the target torque (‰ of 0x6076),
        forced to 0 unless the drive is asked to and confirmed in operation enabled."""
        controlword = self.next_controlword()
        torque = torque_permille if self.target is Target.ENABLED and self.enabled else 0
        return self.rpdo1.encode(self.rpdo1_cob_id, controlword, torque)

    def position_demand(self, counts: int) -> Frame:
        """RPDO2: the position the drive should be at by this cycle's SYNC, encoder counts
        (wrapped to i32 as the encoder counter wraps)."""
        return self.rpdo2.encode(self.rpdo2_cob_id, wrap_i32(counts))
