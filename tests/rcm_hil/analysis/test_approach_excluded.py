"""The approach move's cycles (flagged ``approach``) count in no tracking, tip or effort metric,
as ``--skip`` would leave them out, while timing counts every cycle."""

import numpy as np

from rcm_hil.analysis.run_analysis import analyze_run
from rcm_hil.recording.loader import load_run
from tests.rcm_hil.analysis.synthetic_runs import PERIOD, run_metadata, states, write_mcap

APPROACH, TRACKING = 300, 1000  # cycles
A = 0.01  # rad: the tracking error's amplitude on joint 5


def test_approach_cycles_are_left_out_of_the_tracking_metrics(tmp_path):
    n = APPROACH + TRACKING
    t = np.arange(n) * PERIOD
    q_ref = np.zeros((n, 3))
    q_ref[:, 2] = 0.1
    q = q_ref.copy()
    q[:APPROACH, 0] += 0.2  # the approach: far from its path (it would dominate every metric)
    q[APPROACH:, 0] += A * np.sin(2 * np.pi * 5.0 * t[APPROACH:])
    tau = np.zeros((n, 3))
    tau[:APPROACH, 1] = 50.0
    flags = [k < APPROACH for k in range(n)]
    path = write_mcap(
        tmp_path / "approach.mcap",
        {"/controller/state": states(t, q, q_ref, tau, approach=flags)},
        run_metadata(),
    )
    analysis = analyze_run(load_run(path))
    assert np.isclose(analysis.value("rms_error.j5"), A / np.sqrt(2), rtol=1e-3)
    assert analysis.value("max_error.j5") <= A
    assert analysis.value("peak_torque.j6") == 0.0
    assert analysis.series.control.approach.sum() == APPROACH
    # the timing figures count the approach's cycles too (they ran on the bus)
    assert len(analysis.series.control) == n
