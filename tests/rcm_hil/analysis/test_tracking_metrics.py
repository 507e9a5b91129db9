"""Metrics: RMS and max error, chattering index, high-pass torque, peak torque."""

import math

import numpy as np
import pytest

from rcm_hil.analysis.metrics import (
    chattering_index,
    high_pass_rms,
    max_abs,
    rms,
    tracking_metrics,
)

DT = 1e-3
T = np.arange(0.0, 10.0 + DT / 2, DT)


def test_rms_and_max_of_a_sine():
    x = np.column_stack([0.3 * np.sin(2 * np.pi * 0.5 * T), -np.ones_like(T), 0 * T])
    np.testing.assert_allclose(rms(x), (0.3 / math.sqrt(2), 1.0, 0.0), rtol=1e-3)
    np.testing.assert_allclose(max_abs(x), (0.3, 1.0, 0.0), rtol=1e-6)


def test_chattering_of_smooth_and_switching_commands():
    smooth = 2.0 * np.sin(2 * np.pi * 0.5 * T)  # TV per second = 4·a·f = 4
    switching = 1.5 * (-1.0) ** np.arange(len(T))  # ±K every period: 2K/dt
    tau = np.column_stack([smooth, switching, np.full_like(T, 7.0)])
    np.testing.assert_allclose(chattering_index(tau, DT), (4.0, 3000.0, 0.0), rtol=1e-3)


def test_high_pass_separates_switching_from_the_trajectory_torque():
    slow = np.column_stack([5.0 * np.sin(2 * np.pi * 0.25 * T)] * 3)
    slow[:, 1] += 0.5 * (-1.0) ** np.arange(len(T))
    hp = high_pass_rms(slow, DT, cutoff_hz=20.0)
    # a first-order high-pass passes f/f_c of a slow tone: 5·(0.25/20)/√2 RMS
    assert hp[0] == pytest.approx(5.0 * 0.25 / 20.0 / math.sqrt(2), rel=0.02)
    assert hp[1] == pytest.approx(0.5, rel=0.1)


def test_tracking_metrics_skip_the_start():
    q_ref = np.zeros((len(T), 3))
    q = q_ref.copy()
    q[:100] = 1.0  # a transient during the first 0.1 s only
    q[100:, 0] = 0.01
    tau = np.ones((len(T), 3))
    m = tracking_metrics(q, q_ref, q, q_ref, tau, DT, skip=0.1)
    np.testing.assert_allclose(m.rms_error, (0.01, 0.0, 0.0))
    np.testing.assert_allclose(m.max_error, (0.01, 0.0, 0.0))
    np.testing.assert_allclose(m.peak_torque, (1.0, 1.0, 1.0))
    assert tracking_metrics(q, q_ref, q, q_ref, tau, DT).max_error[1] == 1.0
