"""FSMCC's friction estimate F̂ against the plant's true friction (``/plant/truth``)."""

from collections.abc import Sequence

import numpy as np

from rcm_hil.analysis.metric_table import TORQUE, Metric, per_joint
from rcm_hil.analysis.metrics import rms


def friction_metrics(
    f_hat: np.ndarray, friction: np.ndarray, joints: Sequence[int]
) -> list[Metric]:
    """Per compensated joint (indices ``joints``): RMS of the true friction, RMS and largest
    estimate error F̂ − F (N·m, N·m, N), over the cycles where the truth has a sample
    (``friction`` NaN elsewhere); ``f_hat`` and ``friction`` (N, 3). Empty without any."""
    there = ~np.isnan(friction).any(axis=1)
    if not there.any():
        return []
    estimate, true = f_hat[there], friction[there]
    error = estimate - true
    return [
        *per_joint("friction", "friction_rms", "RMS true friction F", TORQUE, rms(true), joints),
        *per_joint(
            "friction",
            "friction_error_rms",
            "RMS friction estimate error F̂ − F",
            TORQUE,
            rms(error),
            joints,
        ),
        *per_joint(
            "friction",
            "friction_error_max",
            "max friction estimate error |F̂ − F|",
            TORQUE,
            np.max(np.abs(error), axis=0),
            joints,
        ),
    ]
