"""One emulated CiA 402 servo drive on the wire: frames in, frames out, torque to the plant.

`EmulatedDrive` ties the object dictionary, SDO server, NMT slave, heartbeat consumer, PDOs,
EMCY producer and the power state machine of one node together, sans-IO: every entry point
takes the monotonic time `now` in seconds and returns the frames to send. Wire units are the
drive's: position in encoder counts (i32, wrapping), velocity in `velocity_unit_rpm` of motor
rpm, torque in ‰ of 0x6076.

Position actual is the plant's encoder count plus a reference shift: for an absolute encoder
(`homing.method: absolute`) the home offset 0x607C at all times; for an incremental one 0 until
homing on the current position makes that position read 0x607C (kept until an NMT reset node).
Homing never moves the plant: only what the encoder reports of it.
"""

import math
from dataclasses import dataclass

from drivers.cia402 import objects as obj
from drivers.codec import emcy_codes
from drivers.codec.frame import FUNCTION_CODE_MASK, Frame, FrameError
from drivers.codec.nmt import HEARTBEAT_BASE, NMT_COB_ID, NmtState, decode_nmt
from drivers.codec.pdo import wrap_i32
from plant_emulator.firmware.cia402_device import Cia402Device
from plant_emulator.firmware.drive_objects import build_drive_dictionary
from plant_emulator.firmware.emcy import EmcyProducer
from plant_emulator.firmware.following_error import FollowingErrorCheck
from plant_emulator.firmware.heartbeat_consumer import HeartbeatConsumer
from plant_emulator.firmware.nmt_slave import NmtSlave, Reset
from plant_emulator.firmware.params import DriveParams
from plant_emulator.firmware.pdo import PdoSet
from plant_emulator.firmware.sdo_server import SdoServer
from plant_emulator.firmware.thermal import ThermalModel

_SDO_STATES = frozenset({NmtState.PRE_OPERATIONAL, NmtState.OPERATIONAL})
_I16_MIN, _I16_MAX = -0x8000, 0x7FFF
_I32_MIN, _I32_MAX = -0x80000000, 0x7FFFFFFF
_POSITION, _VELOCITY, _TORQUE, _HOME_OFFSET = (
    (obj.POSITION_ACTUAL, 0),
    (obj.VELOCITY_ACTUAL, 0),
    (obj.TORQUE_ACTUAL, 0),
    (obj.HOME_OFFSET, 0),
)


@dataclass(frozen=True, slots=True)
class AxisSensors:
    """What the drive of one axis measures at a SYNC (motor side)."""

    encoder_counts: int
    """Unwrapped encoder position, counts."""
    motor_velocity: float
    """Motor velocity, rad/s."""
    motor_torque: float
    """Torque actual of the current loop, motor N·m."""


def velocity_units_per_rad_s(velocity_unit_rpm: float) -> float:
    """Velocity actual 0x606C per motor rad/s, for a unit of `velocity_unit_rpm` motor rpm."""
    return 60.0 / (2.0 * math.pi) / velocity_unit_rpm


def velocity_actual(motor_rad_per_s: float, units_per_rad_s: float) -> int:
    """0x606C as the drive reports it: rounded to its unit, saturated to i32."""
    return min(max(round(motor_rad_per_s * units_per_rad_s), _I32_MIN), _I32_MAX)


class EmulatedDrive:
    """The firmware of one emulated drive (one CANopen node)."""

    def __init__(self, params: DriveParams) -> None:
        self.params = params
        self.node = params.node
        self.od = build_drive_dictionary(params)
        self.emcy = EmcyProducer(self.node, self.od)
        self.device = Cia402Device(self.od, self.emcy, params)
        self.nmt = NmtSlave(self.node, self.od)
        self.sdo = SdoServer(self.node, self.od)
        self.heartbeat = HeartbeatConsumer(self.od)
        self.pdos = PdoSet(self.od)
        self.following = FollowingErrorCheck(self.od)
        self.thermal = ThermalModel(params.thermal_time_constant_s, params.thermal_limit)
        self._last_sync: float | None = None
        self._absolute = not params.homing.homing_mode
        self._homed_shift: int | None = None  # counts added to the encoder's by homing
        self._sdo_cob_id = self.sdo.request_cob_id
        # rad/s → drive velocity units, N·m → ‰ and back, computed once.
        self._velocity_scale = velocity_units_per_rad_s(params.velocity_unit_rpm)
        self._permille_per_nm = 1e6 / params.rated_torque_mnm
        self._nm_per_permille = params.rated_torque_mnm / 1e6

    @property
    def torque_command(self) -> float:
        """The motor torque set-point the drive applies until the next SYNC, N·m."""
        return self.device.torque_permille * self._nm_per_permille

    def brake_closed(self, now: float) -> bool:
        """Whether the holding brake holds the motor at `now` (s): the plant's clamp."""
        return self.device.brake.closed(now)

    def on_frame(self, frame: Frame, now: float) -> list[Frame]:
        """Take one received frame (anything but SYNC) at `now` (s); the frames to send."""
        can_id = frame.can_id
        if can_id == self._sdo_cob_id:
            if self.nmt.state not in _SDO_STATES:
                return []
            self.device.update(now)
            response = self.sdo.on_request(frame)
            out = [] if response is None else [response]
            return out + self._outputs(now)
        rpdo = self.pdos.rpdo(can_id)
        if rpdo is not None:
            if self.nmt.state is not NmtState.OPERATIONAL:
                return []
            self.device.update(now)
            code = rpdo.receive_frame(frame, now)
            if code is not None:
                self.emcy.report(code, fault=False)
            return self._outputs(now)
        if can_id == NMT_COB_ID:
            return self._on_nmt(frame, now)
        if can_id & FUNCTION_CODE_MASK == HEARTBEAT_BASE:
            self.heartbeat.on_heartbeat(can_id, now)
        return []

    def on_sync(self, now: float, sensors: AxisSensors) -> list[Frame]:
        """A SYNC at `now` (s): apply the RPDOs, hold the new torque, sample `sensors` into the
        actual values; the TPDOs (and EMCY) to send."""
        operational = self.nmt.state is NmtState.OPERATIONAL
        device = self.device
        if operational:
            device.update(now)  # what the RPDOs change happens at this SYNC's time
            self.pdos.apply_pending()
        device.sample_torque(now)  # held until the next SYNC: `torque_command`
        actual = self.sense(sensors)
        position = self.od.values[_POSITION]
        last, self._last_sync = self._last_sync, now
        hot = self.thermal.step(actual / 1000.0, 0.0 if last is None else now - last)
        if not operational:
            return self._outputs(now)
        enabled = device.enabled_since is not None
        if self.following.exceeded(now, position, enabled):
            device.fault(emcy_codes.FOLLOWING_ERROR)
        elif hot and enabled:
            device.fault(emcy_codes.OVER_TEMPERATURE)
        frames = self.emcy.take() if self.emcy.pending else []
        frames += self.pdos.sync_frames(now)
        return frames

    def sense(self, sensors: AxisSensors) -> int:
        """Sample the axis into the actual values 0x6064, 0x606C, 0x6077; the torque actual
        before its clamp to i16, ‰ of 0x6076."""
        values = self.od.values
        raw = sensors.encoder_counts
        device = self.device
        if device.homing_due:  # homing on the current position: this sample reads 0x607C
            self._homed_shift = int(values[_HOME_OFFSET]) - raw
            device.homing_done()
        shift = self._homed_shift
        if shift is None:
            shift = int(values[_HOME_OFFSET]) if self._absolute else 0
        values[_POSITION] = wrap_i32(raw + shift)
        values[_VELOCITY] = velocity_actual(sensors.motor_velocity, self._velocity_scale)
        actual = round(sensors.motor_torque * self._permille_per_nm)
        values[_TORQUE] = min(max(actual, _I16_MIN), _I16_MAX)
        return actual

    def poll(self, now: float) -> list[Frame]:
        """Time passes to `now` (s): boot, heartbeat, event timers, timeouts; frames to send."""
        out: list[Frame] = []
        if self.nmt.initialising:
            out.append(self.nmt.boot(now))
        device = self.device
        device.update(now)
        for _node in self.heartbeat.expired(now):
            if not device.lose_connection(emcy_codes.HEARTBEAT):
                self.emcy.report(emcy_codes.HEARTBEAT, fault=False)  # reported even when idle
        enabled_since = device.enabled_since
        if enabled_since is not None and self.pdos.timed_out(now, enabled_since):
            device.fault(emcy_codes.RPDO_TIMEOUT)
        heartbeat = self.nmt.poll(now)
        if heartbeat is not None:
            out.append(heartbeat)
        return out + self._outputs(now)

    def reboot(self, now: float) -> list[Frame]:
        """The drive resets itself (a watchdog, a power dip) at `now` (s): as NMT reset node,
        but nobody asked; the frames to send (its boot-up)."""
        self.device.update(now)
        return self._reset(Reset.NODE, now)

    def _on_nmt(self, frame: Frame, now: float) -> list[Frame]:
        try:
            command, target = decode_nmt(frame)
        except FrameError:
            return []
        if target not in (0, self.node):
            return []
        self.device.update(now)
        was_operational = self.nmt.state is NmtState.OPERATIONAL
        reset = self.nmt.on_command(command)
        if reset is not None:
            return self._reset(reset, now)
        if self.nmt.state is NmtState.STOPPED:
            self.device.lose_connection(emcy_codes.COMMUNICATION)
        elif self.nmt.state is NmtState.OPERATIONAL and not was_operational:
            self.pdos.request_events()
        return self._outputs(now)

    def _reset(self, reset: Reset, now: float) -> list[Frame]:
        """NMT reset: restore the dictionary area, reload every component, boot again."""
        if reset is Reset.NODE:
            self.od.restore_defaults(0x0000, 0xFFFF)
            self.device.reset()
            self._homed_shift = None  # an incremental encoder forgets its reference
        else:
            self.od.restore_defaults(0x1000, 0x1FFF)
            self.device.lose_connection(emcy_codes.COMMUNICATION)
        self.pdos.reload()
        self.heartbeat.reload()
        self.following.reset()
        self.sdo.reset()
        # The boot-up message comes first (CiA 301); an EMCY of the reaction follows it.
        return [self.nmt.boot(now), *self.emcy.take()]

    def _outputs(self, now: float) -> list[Frame]:
        """Queued EMCY and due event-driven TPDOs, as far as the NMT state allows them."""
        state = self.nmt.state
        if state is NmtState.OPERATIONAL:
            frames = self.emcy.take() if self.emcy.pending else []
            return frames + self.pdos.event_frames(now)
        if state is NmtState.PRE_OPERATIONAL:
            return self.emcy.take()
        # Stopped (or initialising): CiA 301 allows no EMCY; what happened stays in 0x1001/0x603F.
        self.emcy.pending.clear()
        return []
