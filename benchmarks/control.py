"""Cost of the control hot path: µs per controller update and per plant step, before/after the
closed-form model, and the building blocks in plain floats against numpy, all in the same run.

"Before" is the generic DH-chain model the controllers first used; it now lives in the tests
as the oracle of the closed form (tests/rcm_hil/model/dh_reference_model.py) and is imported
from there. Run: .venv/bin/python benchmarks/control.py
"""

from __future__ import annotations

import math
import sys
import timeit
from collections.abc import Callable
from pathlib import Path

import numpy as np

from plant_emulator.params import default_plant_params
from plant_emulator.physics.plant import initial_state, step
from rcm_hil.controllers.fsmcc import FsmccParams
from rcm_hil.controllers.fuzzy import fuzzy_basis
from rcm_hil.controllers.registry import CONTROLLER_TYPES, build_controller
from rcm_hil.joint_values import Measurement, Setpoint
from rcm_hil.model import ModelParams, NominalModel

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "rcm_hil" / "model"))
from dh_reference_model import (  # found through the path set just above
    DhReferenceModel,
    add,
    cross,
    matmul,
    matvec,
)

REPEATS = 5


def per_call_us(fn: Callable[[], object], number: int) -> float:
    """Best of REPEATS timings, µs per call (the minimum is the least disturbed by the OS)."""
    return min(timeit.repeat(fn, number=number, repeat=REPEATS)) / number * 1e6


def update_us(controller, number: int) -> float:
    """µs per `update` from the controller's initial state."""
    state = controller.initial_state()
    return per_call_us(lambda: controller.update(0.0, state, REF, MEAS, 1e-3), number)


REF = Setpoint(q=(0.2, -0.1, 0.1), dq=(0.3, 0.2, 0.01), ddq=(-0.5, 0.4, 0.0))
MEAS = Measurement(q=(0.21, -0.09, 0.1005), dq=(0.28, 0.22, 0.011))


def main() -> None:
    params = ModelParams()
    model, generic = NominalModel(params), DhReferenceModel(params)
    meas = MEAS

    print("per update / step (plain floats), µs: generic DH model | closed form | ratio")
    for name, params_type in CONTROLLER_TYPES.items():
        before = update_us(build_controller(params_type(), generic), 300)
        after = update_us(build_controller(params_type(), model), 5000)
        print(
            f"  {name:<6} update            {before:8.1f} | {after:8.1f} | {before / after:5.1f}×"
        )
    dq_r, ddq_r = (0.25, 0.21, 0.012), (-0.4, 0.3, 0.01)
    rows = [
        ("model  M, C, G", lambda m: m.dynamics(meas.q, meas.dq)),
        ("model  M q̈r + C q̇r + G", lambda m: m.reference_torque(meas.q, meas.dq, dq_r, ddq_r)),
    ]
    for label, call in rows:
        before = per_call_us(lambda call=call: call(generic), 300)
        after = per_call_us(lambda call=call: call(model), 20000)
        print(f"  {label:<25} {before:8.1f} | {after:8.1f} | {before / after:5.1f}×")
    plant = default_plant_params()
    plant_state = initial_state(plant)
    print(
        f"  plant  step (10 sub)      "
        f"{per_call_us(lambda: step(plant_state, (0.01, 0.01, 0.001), 1e-3, plant), 500):8.1f}"
    )

    m, c, g = model.dynamics(meas.q, meas.dq)
    v = (0.1, -0.2, 0.3)
    m_np, c_np, g_np, v_np = np.array(m), np.array(c), np.array(g), np.array(v)
    p = FsmccParams()
    centres_np = np.array(p.centres)

    def law_plain() -> tuple[float, ...]:
        tau = add(add(matvec(m, v), matvec(c, v)), g)
        return tuple(tau[i] - 20.0 * v[i] - 1.5 * max(-1.0, min(1.0, v[i] / 0.1)) for i in range(3))

    def law_numpy() -> np.ndarray:
        return m_np @ v_np + c_np @ v_np + g_np - 20.0 * v_np - 1.5 * np.clip(v_np / 0.1, -1, 1)

    def basis_numpy(x: float) -> np.ndarray:
        mu = np.exp(-(((x - centres_np) / p.width) ** 2))
        return mu / mu.sum()

    kernels = [
        ("matvec 3×3", lambda: matvec(m, v), lambda: m_np @ v_np),
        ("matmul 3×3", lambda: matmul(m, c), lambda: m_np @ c_np),
        ("cross", lambda: cross(v, g), lambda: np.cross(v_np, g_np)),
        ("fuzzy basis (5)", lambda: fuzzy_basis(0.2, p.centres, p.width), lambda: basis_numpy(0.2)),
        ("SMC law given M,C,G", law_plain, law_numpy),
        # the hot path holds tuples: a numpy matmul there pays for the conversions too
        ("matmul from tuples", lambda: matmul(m, c), lambda: (np.array(m) @ np.array(c)).tolist()),
        ("tuple → array → tuple", lambda: tuple(v), lambda: tuple(np.array(v).tolist())),
    ]
    print("building blocks, µs per call: plain | numpy | numpy/plain")
    numpy_wins = []
    for label, plain, vectorised in kernels:
        a, b = per_call_us(plain, 20000), per_call_us(vectorised, 20000)
        print(f"  {label:<22} {a:6.2f} | {b:6.2f} | {b / a:5.1f}×")
        if b < a:
            numpy_wins.append(label)
    if numpy_wins:
        print(
            f"verdict: numpy is faster only for {', '.join(numpy_wins)}; everything else on "
            "the 3-joint hot path is faster in plain floats (ratio > 1: numpy slower); "
            "matrices arrive as tuples, so the conversion row is the one that counts."
        )
    else:
        print("verdict: plain floats are faster for every 3-joint kernel measured.")
    assert math.isfinite(law_plain()[0])


if __name__ == "__main__":
    main()
