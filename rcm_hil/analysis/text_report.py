"""The plain-text tables ``rcm-hil analyze`` and ``rcm-hil compare`` print."""

from collections.abc import Sequence

from rcm_hil.analysis.comparison import Comparison
from rcm_hil.analysis.metric_table import JOINT_NAMES, format_value, section_tables
from rcm_hil.analysis.run_analysis import RunAnalysis, RunInfo

_LABEL, _CELL = 44, 12


def describe_run(info: RunInfo) -> list[str]:
    """The lines that say which run a report is of, and what of it is missing."""
    dirty = " (dirty)" if info.git_dirty else ""
    lines = [
        f"{info.path}: {info.title}, {info.clock or 'unknown'} clock, "
        f"git {info.git_commit or 'unknown'}{dirty}",
        "  recording complete"
        if info.complete
        else "  RECOVERED PREFIX: the metrics are of what the file holds",
    ]
    lines += [f"  loss: {line}" for line in info.loss]
    return lines


def analysis_text(analysis: RunAnalysis) -> str:
    """The report of one run as text: which run, then the metrics by section."""
    lines = describe_run(analysis.info)
    approach = int(analysis.series.control.approach.sum())
    left_out = f", without the approach's {approach} cycles" if approach else ""
    lines.append(f"  tracking, tip and friction from bench time {analysis.info.skip:g} s{left_out}")
    for table in section_tables(analysis.metrics):
        lines.append("")
        lines.append(
            f"{table.heading:<{_LABEL + 2}}"
            + ("".join(f"{name:>{_CELL}}" for name in JOINT_NAMES) if table.per_joint else "")
        )
        for row in table.rows:
            cells = "".join(
                f"{'–' if m is None else format_value(m.value):>{_CELL}}" for m in row.metrics
            )
            lines.append(f"  {row.label:<{_LABEL}}{cells}  {row.unit}")
    events = analysis.events
    lines.append("")
    lines.append(
        f"events: {len(events)}"
        + "".join(
            f"\n  {e.t:9.3f} s  {e.level:<7} {e.source}: {e.message}"
            for e in events
            if e.level not in ("debug", "info")
        )
    )
    for side, kinds in analysis.faults_injected.items():
        said = ", ".join(f"{kind} {n}" for kind, n in kinds.items() if n) or "none"
        lines.append(f"faults injected by the {side}: {said}")
    return "\n".join(lines)


def comparison_text(comparison: Comparison, names: Sequence[str]) -> str:
    """Every metric of the runs side by side, with the ratio of each to the first run."""
    lines = []
    for run, name in zip(comparison.runs, names, strict=True):
        lines += [
            f"[{name}] {line}" if not j else line for j, line in enumerate(describe_run(run.info))
        ]
    head = f"{'metric':<28}" + "".join(
        f"{name:>{_CELL}}" + (f"{'ratio':>8}" if i else "") for i, name in enumerate(names)
    )
    lines += ["", head + "  unit"]
    for metric in comparison.metrics:
        cells = []
        for i in range(len(comparison.runs)):
            value = comparison.value(i, metric.key)
            cells.append(f"{'–' if value is None else format_value(value):>{_CELL}}")
            if i:
                r = comparison.ratio(i, metric.key)
                cells.append(f"{'–' if r is None else f'{r:.3g}':>8}")
        lines.append(f"{metric.key:<28}{''.join(cells)}  {metric.unit}")
    return "\n".join(lines)
