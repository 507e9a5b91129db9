"""The device side of the CiA 402 power state machine, in cyclic synchronous torque and homing.

Transitions (CiA 402-2, its numbering in the comments) follow the controlword,
whoever writes it (SDO or RPDO): the dictionary tells this class through an observer. Torque is
produced only in operation enabled with 0x6061 = 10 (CST): target torque 0x6071 plus torque
offset 0x60B2, clamped to ±0x6072 (statusword bit 11 while clamped). Quick stop active and fault
reaction active ramp the torque from its last value to zero at the drive's stop slope; every
other state produces zero torque, so the emulated joints come to rest. A fault is left only by a
rising edge of controlword bit 7 in the fault state.

Holding brake (brake.py), as an EPOS4 handles it: released on entering operation enabled (no
torque, bit 12 clear, until its release delay has passed), set on leaving it. Until the brake has
closed the drive keeps its torque: quick stop and fault reaction start their ramp only then, and
a transition to a state without torque (disable voltage, shutdown, disable operation, the end of
a ramp) waits for it in the state it leaves. Only a fault that cuts the torque at once (0x605E =
0) and quick stop option 0 do not wait. Statusword bit 14: the brake holds.

Homing mode (0x6060 = 6): in operation enabled a rising controlword bit 4 starts the method of
0x6098; 37 (and its old number 35) home on the current position, done by the drive at its next
sample (`homing_due`, `homing_done`): statusword bits 12 and 10. Another method is a homing
error (bit 13): the emulated drive cannot move on its own. No torque in homing mode.
"""

from drivers.cia402 import objects as obj
from drivers.cia402.states import (
    HOMING_OPERATION_START,
    STATE_CODES,
    Controlword,
    PowerState,
    Statusword,
    decode_controlword,
)
from drivers.codec import sdo_abort
from plant_emulator.firmware.brake import HoldingBrake
from plant_emulator.firmware.drive_objects import SUPPORTED_MODES
from plant_emulator.firmware.emcy import EmcyProducer
from plant_emulator.firmware.object_dictionary import (
    ObjectDictionary,
    SdoAbortError,
    Value,
)
from plant_emulator.firmware.params import DriveParams

_TARGET_TORQUE, _TORQUE_OFFSET, _MAX_TORQUE = (
    (obj.TARGET_TORQUE, 0),
    (obj.TORQUE_OFFSET, 0),
    (obj.MAX_TORQUE, 0),
)


_S = PowerState
_C = Controlword
# (state, command) → next state, for the transitions a command causes directly.
_TRANSITIONS: dict[tuple[PowerState, Controlword], PowerState] = {
    (_S.SWITCH_ON_DISABLED, _C.SHUTDOWN): _S.READY_TO_SWITCH_ON,  # 2
    (_S.READY_TO_SWITCH_ON, _C.SWITCH_ON): _S.SWITCHED_ON,  # 3
    (_S.READY_TO_SWITCH_ON, _C.ENABLE_OPERATION): _S.OPERATION_ENABLED,  # 3 + 4
    (_S.READY_TO_SWITCH_ON, _C.DISABLE_VOLTAGE): _S.SWITCH_ON_DISABLED,  # 7
    (_S.READY_TO_SWITCH_ON, _C.QUICK_STOP): _S.SWITCH_ON_DISABLED,  # 7
    (_S.SWITCHED_ON, _C.ENABLE_OPERATION): _S.OPERATION_ENABLED,  # 4
    (_S.SWITCHED_ON, _C.SHUTDOWN): _S.READY_TO_SWITCH_ON,  # 6
    (_S.SWITCHED_ON, _C.DISABLE_VOLTAGE): _S.SWITCH_ON_DISABLED,  # 10
    (_S.SWITCHED_ON, _C.QUICK_STOP): _S.SWITCH_ON_DISABLED,  # 10
    (_S.OPERATION_ENABLED, _C.DISABLE_OPERATION): _S.SWITCHED_ON,  # 5
    (_S.OPERATION_ENABLED, _C.SHUTDOWN): _S.READY_TO_SWITCH_ON,  # 8
    (_S.OPERATION_ENABLED, _C.DISABLE_VOLTAGE): _S.SWITCH_ON_DISABLED,  # 9
    (_S.OPERATION_ENABLED, _C.QUICK_STOP): _S.QUICK_STOP_ACTIVE,  # 11
    (_S.QUICK_STOP_ACTIVE, _C.DISABLE_VOLTAGE): _S.SWITCH_ON_DISABLED,  # 12
}
_POWERED = frozenset(
    {_S.SWITCHED_ON, _S.OPERATION_ENABLED, _S.QUICK_STOP_ACTIVE, _S.FAULT_REACTION_ACTIVE}
)
_ACTIVE = frozenset(
    {_S.READY_TO_SWITCH_ON, _S.SWITCHED_ON, _S.OPERATION_ENABLED, _S.QUICK_STOP_ACTIVE}
)
_RAMPING = frozenset({_S.QUICK_STOP_ACTIVE, _S.FAULT_REACTION_ACTIVE})
_TORQUE_STATES = _RAMPING | {_S.OPERATION_ENABLED}
_HOMING_METHODS = frozenset({obj.HOMING_ON_POSITION, obj.HOMING_ON_POSITION_OLD})
_SET_BRAKE = obj.SET_BRAKE
_STAY_IN_QUICK_STOP = frozenset({5, 6, 7, 8})  # 0x605A codes that do not leave quick stop


class Cia402Device:
    """Power state, torque demand and statusword of one drive."""

    def __init__(self, od: ObjectDictionary, emcy: EmcyProducer, params: DriveParams) -> None:
        self._od = od
        self._emcy = emcy
        self._slope = params.stop_torque_slope_permille_per_s
        self.state = PowerState.SWITCH_ON_DISABLED  # transitions 0 and 1 are immediate
        self.torque_permille = 0.0
        """The torque demand held since the last `sample_torque`, ‰ of 0x6076."""
        self.enabled_since: float | None = None
        """Monotonic time (s) operation enabled was entered; None outside it."""
        self._now = 0.0
        self._previous_controlword = 0
        self._internal_limit = False
        self._ramp_from = 0.0
        self._ramp_start = 0.0
        self.brake = HoldingBrake(params.brake)
        self._pending: PowerState | None = None  # a state without torque, once the brake holds
        self._brake_reported = True
        self.homing_due = False
        """A homing method 37 has started: the drive references its position at its next
        sample, then calls `homing_done`."""
        # Statusword bits 10, 12, 13 of homing mode: target reached = not started.
        self._homing: int = Statusword.TARGET_REACHED
        od.watch(obj.CONTROLWORD, observer=self._on_controlword)
        od.watch(obj.MODES_OF_OPERATION, guard=self._check_mode, observer=self._on_mode)
        self._publish()

    def reset(self) -> None:
        """Back to the power-on state (NMT reset node), the dictionary already at defaults."""
        self.state = PowerState.SWITCH_ON_DISABLED
        self.torque_permille = 0.0
        self.enabled_since = None
        self._previous_controlword = 0
        self._internal_limit = False
        self.brake.reset()
        self._pending = None
        self.homing_due = False
        self._homing = Statusword.TARGET_REACHED
        self._publish()

    # --- time ----------------------------------------------------------------------------

    def update(self, now: float) -> None:
        """Advance to `now` (s, monotonic): end a finished quick stop or fault reaction, or a
        transition that waited for the brake."""
        self._now = now
        brake = self.brake
        if self._pending is not None and not brake.engaging(now):
            self._enter(self._pending)
        elif self.state in _RAMPING and self._pending is None and self._ramp_value(now) == 0.0:
            if self.state is PowerState.FAULT_REACTION_ACTIVE:
                self._enter(PowerState.FAULT)  # 14
            elif int(self._od.get(obj.QUICK_STOP_OPTION)) not in _STAY_IN_QUICK_STOP:
                self._enter(PowerState.SWITCH_ON_DISABLED)  # 12
            else:
                self._publish()  # target reached: the quick stop has come to rest
        if brake.closed(now) != self._brake_reported:
            self._publish()

    def sample_torque(self, now: float) -> float:
        """Compute and hold the torque demand for the next period (at SYNC), ‰ of 0x6076."""
        self.update(now)
        limited = False
        if self._pending is not None or self.state in _RAMPING:
            demand = self._ramp_value(now)
        elif (
            self.state is PowerState.OPERATION_ENABLED
            and self._follows_command()
            and not self.brake.releasing(now)
        ):
            values = self._od.values
            demand = float(values[_TARGET_TORQUE] + values[_TORQUE_OFFSET])
            limit = float(values[_MAX_TORQUE])
            if demand > limit:
                demand, limited = limit, True
            elif demand < -limit:
                demand, limited = -limit, True
        else:
            demand = 0.0
        self.torque_permille = demand
        if limited != self._internal_limit:
            self._internal_limit = limited
            self._publish()
        return demand

    def _ramp_value(self, now: float) -> float:
        if now < self._ramp_start:
            return self._ramp_from  # the brake is closing: the torque is kept
        magnitude = abs(self._ramp_from) - self._slope * (now - self._ramp_start)
        if magnitude <= 0.0:
            return 0.0
        return magnitude if self._ramp_from > 0.0 else -magnitude

    # --- events --------------------------------------------------------------------------

    def fault(self, code: int) -> None:
        """An error that stops the drive (transition 13): EMCY, fault reaction, then fault."""
        self._emcy.report(code, fault=True)
        if self.state in (PowerState.FAULT, PowerState.FAULT_REACTION_ACTIVE):
            return
        if int(self._od.get(obj.FAULT_REACTION_OPTION)) == 0:
            self._enter(PowerState.FAULT, at_once=True)  # torque off at once
            return
        self._start_ramp()
        self._enter(PowerState.FAULT_REACTION_ACTIVE)
        self.update(self._now)

    def lose_connection(self, code: int) -> bool:
        """Communication loss (heartbeat, NMT stop or reset): the 0x6007 reaction (CiA 402),
        with EMCY `code`, in the states a master has switched on; whether it reacted.

        In switch on disabled (and in fault) the drive does nothing it could stop, and an
        idle drive that faults on every NMT reset would need a fault reset at each boot.
        """
        if self.state not in _ACTIVE:
            return False
        option = int(self._od.get(obj.ABORT_CONNECTION_OPTION))
        if option == obj.ABORT_FAULT:
            self.fault(code)
            return True
        self._emcy.report(code, fault=False)
        if option == obj.ABORT_DISABLE_VOLTAGE:
            self._command(Controlword.DISABLE_VOLTAGE)
        elif option == obj.ABORT_QUICK_STOP:
            self._command(Controlword.QUICK_STOP)
        return True

    def _on_controlword(self, _subindex: int, value: Value) -> None:
        controlword = int(value)
        rising = controlword & ~self._previous_controlword
        self._previous_controlword = controlword
        if self.state is PowerState.FAULT:
            if rising & Controlword.FAULT_RESET:
                self._emcy.reset()
                self._enter(PowerState.SWITCH_ON_DISABLED)  # 15
            return
        command = decode_controlword(controlword)
        if command is not None:
            self._command(command)
        if rising & HOMING_OPERATION_START and self._homing_mode() and self._operating():
            self._start_homing()

    def _start_homing(self) -> None:
        if int(self._od.get(obj.HOMING_METHOD)) in _HOMING_METHODS:
            self.homing_due, self._homing = True, 0  # in progress: bits 10, 12, 13 clear
        else:
            self._homing = Statusword.HOMING_ERROR | Statusword.TARGET_REACHED
        self._publish()

    def homing_done(self) -> None:
        """The drive has referenced its position: homing attained, target reached."""
        self.homing_due = False
        self._homing = Statusword.HOMING_ATTAINED | Statusword.TARGET_REACHED
        self._publish()

    def _command(self, command: Controlword) -> None:
        if self.state is PowerState.QUICK_STOP_ACTIVE and command is Controlword.ENABLE_OPERATION:
            if int(self._od.get(obj.QUICK_STOP_OPTION)) in _STAY_IN_QUICK_STOP:
                self._enter(PowerState.OPERATION_ENABLED)  # 16
            return
        target = _TRANSITIONS.get((self.state, command))
        if target is None:
            return
        if target is PowerState.QUICK_STOP_ACTIVE:
            if int(self._od.get(obj.QUICK_STOP_OPTION)) == 0:
                # option 0: disable the drive function at once
                self._enter(PowerState.SWITCH_ON_DISABLED, at_once=True)
                return
            self._start_ramp()
        self._enter(target)
        if target is PowerState.QUICK_STOP_ACTIVE:
            self.update(self._now)

    def _check_mode(self, _subindex: int, value: Value) -> None:
        if self.state is PowerState.OPERATION_ENABLED:
            raise SdoAbortError(sdo_abort.DEVICE_STATE, "mode change while operation enabled")
        if value not in SUPPORTED_MODES:
            raise SdoAbortError(sdo_abort.INVALID_VALUE, f"mode {value} not supported")

    def _on_mode(self, _subindex: int, value: Value) -> None:
        self._od.set(obj.MODES_OF_OPERATION_DISPLAY, 0, value)
        self.homing_due, self._homing = False, Statusword.TARGET_REACHED  # not started
        self._publish()

    # --- state and statusword ------------------------------------------------------------

    def _start_ramp(self) -> None:
        """Ramp from the torque held now, once the brake (set now) has closed."""
        self.brake.engage(self._now)
        self._ramp_from = self.torque_permille
        self._ramp_start = self.brake.closes_at(self._now)

    def _enter(self, state: PowerState, at_once: bool = False) -> None:
        """Go to `state`; one without torque waits, while the brake closes, in the state with
        torque it leaves (unless `at_once`: the power stage is cut)."""
        now = self._now
        if state is PowerState.OPERATION_ENABLED:
            self.brake.release(now)
        else:
            self.brake.engage(now)
            if (
                not at_once
                and state not in _TORQUE_STATES
                and self.state in _TORQUE_STATES
                and self.brake.engaging(now)
            ):
                if self._pending is None and self.state is PowerState.OPERATION_ENABLED:
                    self._start_ramp()  # the torque held now is kept until the brake holds
                self._pending = state
                self._publish()
                return
        self._pending = None
        if state is PowerState.OPERATION_ENABLED and self.state is not state:
            self.enabled_since = self._now
        elif state is not PowerState.OPERATION_ENABLED:
            self.enabled_since = None
        if state not in _RAMPING and state is not PowerState.OPERATION_ENABLED:
            self.torque_permille = 0.0
        self.state = state
        if state is not PowerState.OPERATION_ENABLED:
            self._internal_limit = False
        self._publish()

    def _follows_command(self) -> bool:
        return self._od.get(obj.MODES_OF_OPERATION_DISPLAY) == obj.MODE_CST

    def _homing_mode(self) -> bool:
        return self._od.get(obj.MODES_OF_OPERATION_DISPLAY) == obj.MODE_HOMING

    def _operating(self) -> bool:
        """Operation enabled and staying there (no transition waiting for the brake)."""
        return self.state is PowerState.OPERATION_ENABLED and self._pending is None

    def _publish(self) -> None:
        state, now = self.state, self._now
        word = STATE_CODES[state] | Statusword.REMOTE
        if state in _POWERED:
            word |= Statusword.VOLTAGE_ENABLED
        if self._operating():
            if self._follows_command() and not self.brake.releasing(now):
                word |= Statusword.FOLLOWS_COMMAND
                if self._internal_limit:
                    word |= Statusword.INTERNAL_LIMIT
            elif self._homing_mode():
                word |= self._homing
        if state is PowerState.QUICK_STOP_ACTIVE and self._ramp_value(now) == 0.0:
            word |= Statusword.TARGET_REACHED
        closed = self._brake_reported = self.brake.closed(now)
        if closed:
            word |= Statusword.BRAKE_CLOSED
        self._od.set(obj.STATUSWORD, 0, int(word))
        self._od.set(obj.DIGITAL_OUTPUTS, 1, _SET_BRAKE if self.brake.output else 0)
