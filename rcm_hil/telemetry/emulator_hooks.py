"""What an emulator publishes of a run: the plant's truth at each cycle and the drive faults as
they start, the same whether it runs as its own process (`rcm-hil emulate`) or in the
controller's (the in-process hardware of `rcm-hil campaign --in-process`)."""

from typing import Protocol

from plant_emulator.faults import DriveFault
from plant_emulator.params import motor_to_joint_ratio
from plant_emulator.physics.plant import truth
from plant_emulator.runner import Emulator
from rcm_hil.telemetry.messages import Event, PlantTruth, fault_injected


class EmulatorTelemetry(Protocol):
    """The publisher's methods the emulator's hooks use."""

    def publish_plant_truth(self, t: float, truth: PlantTruth) -> int: ...

    def publish_event(self, t: float, event: Event) -> int: ...


class TruthPublisher:
    """Publishes the plant's true state sampled at each cycle (joint side, SI), at the cycle's
    bench time (s); the publisher batches the samples, so a cycle costs no Zenoh put."""

    def __init__(self, emulator: Emulator, telemetry: EmulatorTelemetry) -> None:
        self.emulator = emulator
        self.telemetry = telemetry
        self.ratios = tuple(motor_to_joint_ratio(j) for j in emulator.plant_params.joints)

    def __call__(self) -> None:
        sampled = truth(self.emulator.state)
        n = self.ratios
        self.telemetry.publish_plant_truth(
            self.emulator.sampled_at,
            PlantTruth(
                sampled.q,
                sampled.dq,
                sampled.friction,
                tuple(t * r for t, r in zip(sampled.motor_torque, n, strict=True)),
            ),
        )


class FaultEvents:
    """Each drive fault as it starts, in ``/events``: what, where, bench time."""

    def __init__(self, telemetry: EmulatorTelemetry) -> None:
        self.telemetry = telemetry

    def __call__(self, fault: DriveFault, t: float) -> None:
        what = f"{fault.kind} on node {fault.node}"
        if fault.kind == "emcy":
            what += f" (code 0x{fault.code:04X})"
        elif fault.kind == "encoder_spike":
            what += f" ({fault.counts:+d} counts)"
        if fault.duration is not None:
            what += f" for {fault.duration:g} s"
        self.telemetry.publish_event(t, fault_injected(what, t))
