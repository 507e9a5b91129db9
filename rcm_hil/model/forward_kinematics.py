"""Forward kinematics of the RCM chain (paper Table I, docs/rcm_model.md), vectorised over
samples with numpy for the analysis of recordings (the control path imports none of it)."""

import numpy as np


def tip_position(q: np.ndarray, d5: float) -> np.ndarray:
    """Instrument tip, the origin of DH frame 3, in the base frame: (…, 3) m for joint
    positions ``q`` (…, 3) in rad, rad, m and the DH offset ``d5`` (m).

    With Table I's parameters every link turns about the remote centre o₁ = (0, 0, d5) and
    the tip slides from it by q₇ along z₂ = R₁ Rz(q₆) Rx(π/2) e_z, R₁ = Rz(q₅) Rx(−π/2):
    z₂ = (cos q₅ sin q₆, sin q₅ sin q₆, cos q₆).
    """
    q = np.asarray(q, dtype=float)
    q5, q6, q7 = q[..., 0], q[..., 1], q[..., 2]
    sin6 = np.sin(q6)
    return np.stack([q7 * np.cos(q5) * sin6, q7 * np.sin(q5) * sin6, d5 + q7 * np.cos(q6)], axis=-1)
