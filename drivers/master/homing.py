"""Referencing each joint before tracking, as its drive's homing parameters say.

`absolute`: an absolute encoder; the home offset 0x607C is written at boot and the drive adds
it to what it reads, no motion, no homing mode. A method number (0x6098, e.g. 37: homing on the
current position): CiA 402 homing mode. At boot 0x6098, 0x607C and 0x6060 = 6 are written; once
the drives are enabled, controlword bit 4 starts homing, the statusword reports homing attained
(bit 12) or a homing error (bit 13); then the drives are disabled and 0x6060 = 10 (CST) is
written back, before the bench enables them for tracking.
"""

from typing import TYPE_CHECKING

from drivers.cia402 import objects as od
from drivers.cia402.drive_options import HomingParams
from drivers.cia402.states import Statusword
from drivers.master.errors import BootError, object_name
from drivers.master.sdo_client import SdoClient

if TYPE_CHECKING:  # the network imports this module
    from drivers.master.drive import Cia402Drive
    from drivers.master.network import DriveNetwork


def select_cst(sdo: SdoClient, node: int) -> None:
    """0x6060 = 10 (cyclic synchronous torque), read back from 0x6061: a drive that keeps
    another mode takes the torques for something else. Written at boot and again after homing;
    BootError names the node, what was expected and what was found."""
    sdo.write_i8(od.MODES_OF_OPERATION, 0, od.MODE_CST)
    mode = sdo.read_i8(od.MODES_OF_OPERATION_DISPLAY, 0)
    if mode != od.MODE_CST:
        raise BootError(
            node,
            f"mode {mode}, expected {od.MODE_CST} (cyclic synchronous torque)",
            object_name(od.MODES_OF_OPERATION_DISPLAY, 0),
        )


def write_reference(sdo: SdoClient, params: HomingParams) -> None:
    """The boot's SDO part: 0x607C, and for homing mode 0x6098 and 0x6060 = 6."""
    sdo.write_i32(od.HOME_OFFSET, 0, params.offset_counts)
    if params.homing_mode:
        sdo.write_i8(od.HOMING_METHOD, 0, params.method)
        sdo.write_i8(od.MODES_OF_OPERATION, 0, od.MODE_HOMING)


def _outcome(drive: "Cia402Drive") -> bool | None:
    """True homing attained, False homing error, None not yet."""
    word = drive.statusword or 0
    if word & Statusword.HOMING_ERROR:
        return False
    if word & Statusword.HOMING_ATTAINED and word & Statusword.TARGET_REACHED:
        return True
    return None


def home_all(network: "DriveNetwork", wait: float) -> None:
    """Home every drive configured for homing mode (the others stay at zero torque), then
    leave all disabled with those back in CST. BootError (all disabled) names a drive whose
    homing failed or did not end within `wait` s of bench time."""
    homing = [d for d in network.drives if d.config.profile.homing.homing_mode]
    if not homing:
        return
    network.enable()
    for drive in homing:
        drive.homing_start = True
    try:
        for _ in range(max(1, round(wait / network.period))):
            if all(_outcome(d) is not None for d in homing):
                break
            network.idle(1)
        for drive in homing:
            outcome = _outcome(drive)
            if outcome is not True:
                why = "homing error" if outcome is False else f"not attained within {wait:g} s"
                method = drive.config.profile.homing.method
                raise BootError(
                    drive.node,
                    f"{why} (method {method}), statusword 0x{drive.statusword or 0:04X}",
                    object_name(od.HOMING_METHOD, 0),
                )
    except BootError:
        network.disable_all(wait)
        raise
    finally:
        for drive in homing:
            drive.homing_start = False
    network.disable_all(wait)
    for drive in homing:
        with drive.naming_failures():
            select_cst(network.sdo(drive), drive.node)
