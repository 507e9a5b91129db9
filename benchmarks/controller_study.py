"""Controller study on the in-process closed loop: PID, SMC, FSMCC under three plants, and the
smoothness settings the paper leaves open (SMC's K, Δ, sgn/sat; FSMCC's robust term).

Scenarios (10 s, default sinusoid, 1 kHz): nominal; model 20 % light (mass_scale 0.8);
plant friction doubled (Coulomb and viscous, every joint). Metrics over the whole run.
Run: .venv/bin/python benchmarks/controller_study.py
"""

from __future__ import annotations

import dataclasses
import time

from plant_emulator.params import PlantParams, default_plant_params
from rcm_hil.analysis.metrics import TrackingMetrics, tracking_metrics
from rcm_hil.controllers.fsmcc import FsmccParams
from rcm_hil.controllers.pid import PidParams
from rcm_hil.controllers.registry import ControllerParams, build_controller
from rcm_hil.controllers.smc import SmcParams
from rcm_hil.hardware.transmission import default_transmissions
from rcm_hil.model import ModelParams, NominalModel
from rcm_hil.sim.closed_loop import simulate
from rcm_hil.trajectories.sinusoid import Sinusoid, SinusoidParams

DURATION = 10.0


def doubled_friction(plant: PlantParams) -> PlantParams:
    """The plant with twice its Coulomb and viscous friction on every joint."""
    joints = tuple(
        dataclasses.replace(
            j, friction=dataclasses.replace(j.friction, coulomb=2 * j.friction.coulomb,
                                            viscous=2 * j.friction.viscous)
        )
        for j in plant.joints
    )
    return dataclasses.replace(plant, joints=joints)


def run(plant: PlantParams, model: ModelParams, params: ControllerParams) -> TrackingMetrics:
    controller = build_controller(params, NominalModel(model))
    r = simulate(plant, controller, Sinusoid(SinusoidParams()), default_transmissions(),
                 DURATION)
    return tracking_metrics(r.q, r.q_ref, r.dq, r.dq_ref, r.tau, r.dt)


HEADER = (f"{'scenario':<10} {'controller':<22} {'j':>1} {'rms e':>9} {'max e':>9} "
          f"{'rms ė':>9} {'TV/s':>9} {'hp rms':>8} {'peak τ':>8}")


def print_rows(scenario: str, label: str, m: TrackingMetrics) -> None:
    for j, joint in enumerate((5, 6, 7)):
        print(f"{scenario:<10} {label:<22} {joint:>1} {m.rms_error[j]:9.2e} "
              f"{m.max_error[j]:9.2e} {m.rms_velocity_error[j]:9.2e} {m.chattering[j]:9.1f} "
              f"{m.high_pass_torque_rms[j]:8.3f} {m.peak_torque[j]:8.2f}")


def main() -> None:
    started = time.perf_counter()
    plant = default_plant_params()
    scenarios = {
        "nominal": (plant, ModelParams()),
        "mass 80%": (plant, ModelParams(mass_scale=0.8)),
        "friction×2": (doubled_friction(plant), ModelParams()),
    }
    controllers: dict[str, ControllerParams] = {
        "pid": PidParams(), "smc": SmcParams(), "fsmcc": FsmccParams(),
    }
    print("units: e rad (5, 6) / m (7); ė rad/s / m/s; TV/s N·m/s / N/s (chattering index: "
          "total variation of τ per second); hp rms = RMS of τ above 20 Hz; τ N·m / N")
    print(HEADER)
    for scenario, (plant_params, model) in scenarios.items():
        for label, params in controllers.items():
            print_rows(scenario, label, run(plant_params, model, params))
    print()
    print("smoothness settings, nominal scenario")
    print(HEADER)
    variants: dict[str, ControllerParams] = {
        "smc K=1.5 sat Δ=0.1": SmcParams(),
        "smc K=1.5 sat Δ=0.01": SmcParams(boundary_layer=(0.01,) * 3),
        "smc K=1.5 sgn": SmcParams(switching="sgn"),
        "smc K=15 sat Δ=0.1": SmcParams(k=(15.0,) * 3),
        "smc K=15 sgn": SmcParams(k=(15.0,) * 3, switching="sgn"),
        "fsmcc W sgn": FsmccParams(),
        "fsmcc W sat Δ=0.1": FsmccParams(robust="sat"),
        "fsmcc W sat Δ=0.01": FsmccParams(robust="sat", robust_boundary_layer=(0.01,) * 3),
    }
    for label, params in variants.items():
        print_rows("nominal", label, run(plant, ModelParams(), params))
    print(f"\n{time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
