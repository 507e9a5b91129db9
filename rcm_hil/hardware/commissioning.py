"""What the master writes to and checks on each joint's drive, and the safety of hardware.

On the bench's virtual bus the joints' drive configuration applies as given. On hardware (every
other interface: drivers.transport.hardware) a first run is kept gentle: each drive's max torque
0x6072, and with it the loop's clamp, is at most its profile's commissioning limit unless the
joint is marked `commissioned`, and the master refuses to enable a drive whose joint is outside
safety.q_min/q_max (it reads the position actual over SDO before enabling anything).
"""

import dataclasses

from drivers.master.drive import DriveConfig
from drivers.transport.hardware import VIRTUAL_INTERFACE, is_hardware
from rcm_hil.config.bench import BenchConfig, JointConfig
from rcm_hil.config.errors import ConfigError
from rcm_hil.hardware.transmission import position_to_counts


def torque_limit(joint: JointConfig, hardware: bool) -> int:
    """The joint's max torque 0x6072, ‰ of rated: its drive's, on hardware at most the
    profile's commissioning limit unless the joint is commissioned."""
    configured = joint.drive.max_torque_permille
    if not hardware or joint.commissioned:
        return configured
    return min(configured, joint.drive.profile.commissioning_torque_permille)


def position_window(joint: JointConfig, q_min: float, q_max: float) -> tuple[int, int]:
    """Safety's [q_min, q_max] (rad or m) as position actual increments, lowest first."""
    ends = (
        position_to_counts(q_min, joint.transmission),
        position_to_counts(q_max, joint.transmission),
    )
    return min(ends), max(ends)


def drive_configs(config: BenchConfig, hardware: bool) -> tuple[DriveConfig, ...]:
    """Each joint's drive as the master boots it: the transmission's rated torque (checked
    against 0x6076), the joint's following-error window in increments, and on hardware the
    commissioning torque limit and the position window of safety's limits."""
    safety = config.safety
    return tuple(
        dataclasses.replace(
            joint.drive,
            rated_torque_mnm=round(joint.transmission.rated_torque * 1000.0),
            following_error_window=joint.following_error_counts,
            max_torque_permille=torque_limit(joint, hardware),
            position_window=position_window(joint, low, high) if hardware else None,
        )
        for joint, low, high in zip(config.joints, safety.q_min, safety.q_max, strict=True)
    )


def refuse_hardware(
    interface: str,
    channel: str,
    allow_hardware: bool,
    remedy: str = "run on it, at the drive profiles' commissioning torque limit",
    where: tuple[str, str] = ("configuration", "bus.interface"),
) -> None:
    """ConfigError (at `where`: source, key path; by default the option key bus.interface)
    unless the bus is the virtual one or hardware is allowed: called before the bus is opened,
    so that a refused command sends no frame. `remedy` says what --allow-hardware would let
    happen."""
    if is_hardware(interface) and not allow_hardware:
        raise ConfigError(
            *where,
            f"{interface} channel {channel!r} may reach real drives (every interface but "
            f"{VIRTUAL_INTERFACE} counts as hardware, vcan included): give --allow-hardware to "
            f"{remedy}",
        )
