"""The instrument tip's position error: where the tip is against where the reference puts it,
through the RCM's forward kinematics (docs/rcm_model.md)."""

import numpy as np

from rcm_hil.analysis.metric_table import Metric
from rcm_hil.analysis.metrics import rms
from rcm_hil.model.forward_kinematics import tip_position

_MM_PER_M = 1e3


def tip_error_mm(q: np.ndarray, q_ref: np.ndarray, d5: float) -> np.ndarray:
    """Distance (mm) between the tip at joint positions ``q`` and at ``q_ref`` ((N, 3): rad,
    rad, m), for the DH offset ``d5`` (m). Every link turns about the remote centre, so the
    distance does not depend on ``d5``; it is passed for the positions themselves."""
    gap = tip_position(q, d5) - tip_position(q_ref, d5)
    return _MM_PER_M * np.linalg.norm(gap, axis=-1)


def tip_metrics(error_mm: np.ndarray) -> list[Metric]:
    """RMS and largest tip error over the samples given (mm)."""
    return [
        Metric("tip_rms_error", "tip", "RMS tip position error", "mm", float(rms(error_mm))),
        Metric("tip_max_error", "tip", "max tip position error", "mm", float(np.max(error_mm))),
    ]
