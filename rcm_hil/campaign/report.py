"""The campaign's report: one table, controller × condition, of the figures the paper compares
(RMS position error and torque total variation per joint, peak torque, clamped cycles), in the
analysis' units and number format; each run's ratio of RMS error to the first controller's
under the same condition (the analysis comparison's ratio)."""

import json
from collections.abc import Sequence

from rcm_hil.analysis.comparison import compare, ratio
from rcm_hil.analysis.metric_table import JOINT_KEYS, format_value
from rcm_hil.analysis.text_report import comparison_text
from rcm_hil.campaign.runner import CLAMPED, RunResult

#: (metric family, column head) of the table, per joint where the family has joints.
COLUMNS = (("rms_error", "RMS e"), ("chattering", "TV/s τ"), ("peak_torque", "peak τ"))
_UNITS = (
    "RMS e: rad (j5, j6), m (j7); TV/s τ: total variation of the torque command per "
    "second, N·m/s (j5, j6), N/s (j7); peak τ: N·m (j5, j6), N (j7); clamped: cycles "
    "whose command was clamped to safety.tau_max; RMS e ratio: to the first controller's "
    "under the same condition (j5, j6)"
)


def _cell(value: float | None) -> str:
    return "–" if value is None else format_value(value)


def campaign_table(results: Sequence[RunResult]) -> str:
    """The table of ``results`` (in run order), one row per run; timing is left out, so that
    two campaigns of the same file give the same table in lockstep, wherever they ran."""
    heads = ["condition", "controller", "seed"]
    heads += [f"{head} {joint}" for _, head in COLUMNS for joint in JOINT_KEYS]
    heads += ["clamped", "ratio j5", "ratio j6", "status"]
    first: dict[str, RunResult] = {}
    for result in results:
        first.setdefault(result.condition, result)
    rows = []
    for r in results:
        reference = first[r.condition]
        cells = [r.condition, r.controller, str(r.seed)]
        cells += [
            _cell(r.value(f"{family}.{joint}")) for family, _ in COLUMNS for joint in JOINT_KEYS
        ]
        cells.append(_cell(r.value(CLAMPED)))
        for joint in JOINT_KEYS[:2]:
            key = f"rms_error.{joint}"
            x = ratio(r.value(key), reference.value(key))
            cells.append("–" if x is None else f"{x:.3g}")
        cells.append("ok" if r.failure is None else f"FAILED: {r.failure}")
        rows.append(cells)
    widths = [max(len(row[i]) for row in [heads, *rows]) for i in range(len(heads))]
    lines = [
        "  ".join(
            c.ljust(w) if i < 2 or i == len(heads) - 1 else c.rjust(w)
            for i, (c, w) in enumerate(zip(row, widths, strict=True))
        ).rstrip()
        for row in [heads, *rows]
    ]
    return "\n".join([*lines, "", _UNITS])


def results_json(results: Sequence[RunResult]) -> str:
    """Every run's identity, where it ran and all its metrics, as JSON (``results.json``)."""
    return json.dumps(
        [
            {
                "index": r.index,
                "controller": r.controller,
                "condition": r.condition,
                "seed": r.seed,
                "run_id": r.run_id,
                "mcap": r.mcap_path,
                "host": r.host,
                "pid": r.pid,
                "failure": r.failure,
                "wall_time_s": r.wall_time,
                "metrics": {m.key: {"value": m.value, "unit": m.unit} for m in r.metrics},
            }
            for r in results
        ],
        indent=1,
    )


def comparison_report(results: Sequence[RunResult]) -> str | None:
    """Every metric of every run that has one side by side with its ratio to the first run's,
    as ``rcm-hil compare`` prints it (``comparison.txt``; each run named by its index and
    controller, short enough for the columns: its file names the condition); None with fewer
    than two."""
    analysed = [r for r in results if r.analysis is not None]
    if len(analysed) < 2:
        return None
    return comparison_text(
        compare([r.analysis for r in analysed]), [f"{r.index}:{r.controller}" for r in analysed]
    )
