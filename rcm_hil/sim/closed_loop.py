"""Closed loop of plant, controller and trajectory in one process, mirroring the bench's wire.

Per control period k (SYNC k at t_k = k·dt):
1. the drives sample their sensors; the controller sees them only through the wire units:
   encoder counts (0x6064) and the velocity actual as an integer in `velocity_unit_rpm`
   (0x606C), converted back to SI by the transmission;
2. the controller computes a joint torque, which the transmission turns into the integer ‰ of
   0x6071 (the wire's quantisation and the 0x6072 clamp);
3. the plant advances from t_k to t_k+1 under the ‰ received in the *previous* period: the
   drive applies the last RPDO on SYNC, so a command computed from the SYNC k sample acts from
   SYNC k+1 on (docs/rcm_model.md, Timing on the wire).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from plant_emulator.firmware.drive import velocity_actual, velocity_units_per_rad_s
from plant_emulator.params import PlantParams
from plant_emulator.physics.plant import initial_state, sense, step
from rcm_hil.controllers.base import Controller, Measurement
from rcm_hil.hardware.transmission import (
    TransmissionParams,
    counts_to_position,
    joint_torque_to_permille,
    permille_to_joint_torque,
    permille_to_motor_torque,
    wire_velocity_to_joint,
)
from rcm_hil.trajectories.base import Trajectory

DEFAULT_MAX_PERMILLE = (2000, 2000, 2000)
"""0x6072 max torque per drive, ‰ of rated (docs/rcm_model.md)."""


@dataclass(frozen=True, slots=True)
class SimResult:
    """Arrays with one row per control period (shape (n,) or (n, 3), joint order 5, 6, 7).

    t (s); q_ref, dq_ref: the set point; q, dq: the plant's true state at t; q_meas, dq_meas:
    what the controller saw; tau: the controller's joint torque command; tau_wire: the joint
    torque its ‰ stands for (what acts one period later); permille: the 0x6071 words; s: the
    sliding variable; f_hat: the friction estimate (NaN for controllers without one).
    Torques N·m, N·m, N; positions rad, rad, m.
    """

    dt: float
    t: np.ndarray
    q_ref: np.ndarray
    dq_ref: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    q_meas: np.ndarray
    dq_meas: np.ndarray
    tau: np.ndarray
    tau_wire: np.ndarray
    permille: np.ndarray
    s: np.ndarray
    f_hat: np.ndarray


def simulate(
    plant_params: PlantParams,
    controller: Controller[Any],
    trajectory: Trajectory,
    transmissions: tuple[TransmissionParams, TransmissionParams, TransmissionParams],
    duration: float,
    dt: float = 1e-3,
    max_permille: tuple[int, int, int] = DEFAULT_MAX_PERMILLE,
) -> SimResult:
    """Run the closed loop for `duration` s with control period `dt` s from the plant's q0.

    The emulated plant mounts every motor in the joint's direction, so each transmission must
    have sign +1 here.
    """
    if any(tr.sign != 1 for tr in transmissions):
        raise ValueError("the emulated plant has no reversed motors: use transmission sign +1")
    n = round(duration / dt)
    rows: dict[str, list[Any]] = {key: [] for key in (
        "t", "q_ref", "dq_ref", "q", "dq", "q_meas", "dq_meas", "tau", "tau_wire", "permille",
        "s", "f_hat")}
    plant = initial_state(plant_params)
    state = controller.initial_state()
    pending_motor_torque = (0.0, 0.0, 0.0)  # nothing received before the first SYNC
    nan3 = (math.nan, math.nan, math.nan)
    velocity_scales = [velocity_units_per_rad_s(p.velocity_unit_rpm) for p in transmissions]
    for k in range(n):
        t = k * dt
        sensors = sense(plant, plant_params)
        meas = Measurement(
            q=tuple(counts_to_position(sensors.encoder_counts[j], transmissions[j])
                    for j in range(3)),  # type: ignore[arg-type]
            dq=tuple(
                wire_velocity_to_joint(
                    velocity_actual(sensors.motor_velocity[j], velocity_scales[j]),
                    transmissions[j],
                )
                for j in range(3)
            ),  # type: ignore[arg-type]
        )
        ref = trajectory.sample(t)
        tau, state, internals = controller.update(t, state, ref, meas, dt)
        words = tuple(joint_torque_to_permille(tau[j], transmissions[j], max_permille[j])
                      for j in range(3))
        for key, value in (
            ("t", t), ("q_ref", ref.q), ("dq_ref", ref.dq), ("q", plant.q), ("dq", plant.dq),
            ("q_meas", meas.q), ("dq_meas", meas.dq), ("tau", tau),
            ("tau_wire", tuple(permille_to_joint_torque(words[j], transmissions[j])
                               for j in range(3))),
            ("permille", words), ("s", internals.s),
            ("f_hat", internals.f_hat if internals.f_hat is not None else nan3),
        ):
            rows[key].append(value)
        plant = step(plant, pending_motor_torque, dt, plant_params)
        pending_motor_torque = tuple(  # type: ignore[assignment]
            permille_to_motor_torque(words[j], transmissions[j]) for j in range(3)
        )
    arrays = {key: np.asarray(value, dtype=float) for key, value in rows.items()}
    return SimResult(dt=dt, **arrays)
