"""Tracking and effort metrics of a run, per joint (arrays of shape (n, 3), SI units).

Chattering index: the total variation of the torque command per second,
Σ_k |τ_{k+1} − τ_k| / T (N·m/s, N/s). A smooth command of amplitude a at frequency f scores
4·a·f; switching between ±K every period scores 2K/dt. A second view, the RMS of the part of the
command above a cut-off frequency, separates switching from the trajectory's own torque.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def rms(x: np.ndarray) -> np.ndarray:
    """Root mean square over time, per column."""
    return np.sqrt(np.mean(np.square(x), axis=0))


def max_abs(x: np.ndarray) -> np.ndarray:
    """Largest magnitude over time, per column."""
    return np.max(np.abs(x), axis=0)


def chattering_index(tau: np.ndarray, dt: float) -> np.ndarray:
    """Total variation of the command per second, per joint (N·m/s, N/s); dt in s."""
    duration = dt * (len(tau) - 1)
    return np.sum(np.abs(np.diff(tau, axis=0)), axis=0) / duration


def high_pass_rms(tau: np.ndarray, dt: float, cutoff_hz: float = 20.0) -> np.ndarray:
    """RMS of tau above cutoff_hz (first-order high-pass, zero initial state), per joint."""
    rc = 1.0 / (2.0 * math.pi * cutoff_hz)
    alpha = rc / (rc + dt)
    out = np.zeros_like(tau)
    for k in range(1, len(tau)):
        out[k] = alpha * (out[k - 1] + tau[k] - tau[k - 1])
    return rms(out)


@dataclass(frozen=True, slots=True)
class TrackingMetrics:
    """Per-joint metrics (arrays of 3): position errors (rad, m), velocity error (rad/s, m/s),
    chattering (N·m/s, N/s), high-pass torque RMS, RMS and peak torque (N·m, N)."""

    rms_error: np.ndarray
    max_error: np.ndarray
    rms_velocity_error: np.ndarray
    chattering: np.ndarray
    high_pass_torque_rms: np.ndarray
    rms_torque: np.ndarray
    peak_torque: np.ndarray


def tracking_metrics(
    q: np.ndarray,
    q_ref: np.ndarray,
    dq: np.ndarray,
    dq_ref: np.ndarray,
    tau: np.ndarray,
    dt: float,
    skip: float = 0.0,
) -> TrackingMetrics:
    """Metrics of a run sampled every dt (s), ignoring the first `skip` seconds."""
    k0 = round(skip / dt)
    e, de, u = q[k0:] - q_ref[k0:], dq[k0:] - dq_ref[k0:], tau[k0:]
    return TrackingMetrics(
        rms_error=rms(e),
        max_error=max_abs(e),
        rms_velocity_error=rms(de),
        chattering=chattering_index(u, dt),
        high_pass_torque_rms=high_pass_rms(u, dt),
        rms_torque=rms(u),
        peak_torque=max_abs(u),
    )
