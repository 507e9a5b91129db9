"""Self-contained HTML pages of a run's report and of a comparison: the metric tables, the
events, and the figures embedded as base64 PNG (one file to mail, archive or attach to a
review; nothing is fetched when it is opened).

Every metric's cell carries its key (``data-metric``; in a comparison also ``data-run``, and
``data-ratio`` for the ratio cells), and shows :func:`format_value` of the number
``analyze --json`` gives.
"""

import base64
from collections.abc import Iterable, Mapping
from html import escape

from rcm_hil.analysis.comparison import Comparison
from rcm_hil.analysis.events import RunEvent
from rcm_hil.analysis.metric_table import (
    JOINT_NAMES,
    Metric,
    format_value,
    section_tables,
)
from rcm_hil.analysis.run_analysis import RunAnalysis, RunInfo

#: Events listed on the page; a run with more says how many it leaves out.
MAX_EVENTS = 200

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1200px; color: #222; }
h1 { font-size: 1.6em; } h2 { margin-top: 1.6em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.6em 0 1.2em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; }
td.number { text-align: right; font-variant-numeric: tabular-nums; }
th { background: #f0f0f0; }
.warn { color: #a00; font-weight: bold; }
figure { margin: 1.2em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { color: #555; font-size: 0.9em; }
"""


def _page(title: str, body: Iterable[str]) -> str:
    return (
        f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{escape(title)}</title>\n<style>{_STYLE}</style>\n</head>\n<body>\n"
        f"<h1>{escape(title)}</h1>\n" + "\n".join(body) + "\n</body>\n</html>\n"
    )


def _run_facts(info: RunInfo) -> str:
    dirty = " (working tree dirty)" if info.git_dirty else ""
    facts = [
        ("file", info.path),
        ("run", info.run_id or "unknown"),
        ("controller", info.controller or "unknown"),
        ("trajectory", info.trajectory or "unknown"),
        ("clock", info.clock or "unknown"),
        ("git commit", f"{info.git_commit or 'unknown'}{dirty}"),
        ("metrics from bench time", f"{info.skip:g} s (tracking, tip, friction)"),
    ]
    items = "".join(f"<tr><th>{escape(k)}</th><td>{escape(v)}</td></tr>" for k, v in facts)
    status = (
        "<p>Recording complete.</p>"
        if info.complete
        else '<p class="warn">Recording incomplete: these figures are of what the file holds.</p>'
    )
    loss = "".join(f"<li>{escape(line)}</li>" for line in info.loss)
    return f"<table>{items}</table>\n{status}" + (f"<ul>{loss}</ul>" if loss else "")


def _number(metric: Metric | None, extra: str = "") -> str:
    if metric is None:
        return '<td class="number">–</td>'
    return (
        f'<td class="number" data-metric="{escape(metric.key)}"{extra}>'
        f"{escape(format_value(metric.value))}</td>"
    )


def _metric_tables(metrics: Iterable[Metric]) -> list[str]:
    out = []
    for table in section_tables(metrics):
        joints = table.per_joint
        head = ["metric", *JOINT_NAMES, "unit"] if joints else ["metric", "value", "unit"]
        body = []
        for row in table.rows:
            cells = row.metrics if row.per_joint or not joints else (*row.metrics, None, None)
            body.append(
                f"<tr><th>{escape(row.label)}</th>"
                + "".join(_number(m) for m in cells)
                + f"<td>{escape(row.unit)}</td></tr>"
            )
        out.append(
            f"<h3>{escape(table.heading)}</h3>\n<table>"
            "<tr>"
            + "".join(f"<th>{escape(h)}</th>" for h in head)
            + "</tr>"
            + "".join(body)
            + "</table>"
        )
    return out


def _events(events: tuple[RunEvent, ...], injected: Mapping[str, Mapping[str, int]]) -> str:
    lines = [
        f"<tr><td>{e.t:.3f}</td><td>{escape(e.level)}</td><td>{escape(e.source)}</td>"
        f"<td>{escape(e.message)}</td></tr>"
        for e in events[:MAX_EVENTS]
    ]
    more = (
        f"<p>… and {len(events) - MAX_EVENTS} more (analyze --json lists them all).</p>"
        if len(events) > MAX_EVENTS
        else ""
    )
    table = (
        "<table><tr><th>bench time (s)</th><th>level</th><th>source</th>"
        "<th>message</th></tr>" + "".join(lines) + "</table>"
        if lines
        else "<p>No events.</p>"
    )
    faults = "".join(
        f'<tr><th>{escape(side)}</th><td>{escape(kind)}</td><td class="number">{count}</td></tr>'
        for side, kinds in injected.items()
        for kind, count in kinds.items()
    )
    faults_table = (
        "<h3>Faults injected</h3><table><tr><th>side</th><th>kind</th>"
        f"<th>count</th></tr>{faults}</table>"
        if faults
        else ""
    )
    return f"<h2>Events</h2>\n{table}{more}\n{faults_table}"


def _figures(figures: Mapping[str, bytes]) -> str:
    return "<h2>Figures</h2>\n" + "\n".join(
        f'<figure><img alt="{escape(name)}" src="data:image/png;base64,'
        f'{base64.b64encode(data).decode("ascii")}"><figcaption>{escape(name)}</figcaption>'
        f"</figure>"
        for name, data in figures.items()
    )


def run_page(analysis: RunAnalysis, figures: Mapping[str, bytes]) -> str:
    """The report of one run: facts, metric tables, events, figures."""
    return _page(
        f"rcm-hil run report: {analysis.info.title}",
        [
            _run_facts(analysis.info),
            "<h2>Metrics</h2>",
            *_metric_tables(analysis.metrics),
            _events(analysis.events, analysis.faults_injected),
            _figures(figures),
        ],
    )


def compare_page(comparison: Comparison, names: list[str], figures: Mapping[str, bytes]) -> str:
    """The comparison of runs: who they are, every metric side by side with its ratio to the
    first run, the overlay figures."""
    runs = comparison.runs
    who = "".join(
        f"<tr><td>{i + 1}</td><td>{escape(name)}</td><td>{escape(r.info.path)}</td>"
        f"<td>{escape(r.info.controller or 'unknown')}</td>"
        f"<td>{escape(r.info.git_commit or 'unknown')}"
        f"{' (dirty)' if r.info.git_dirty else ''}</td>"
        f"<td>{'complete' if r.info.complete else 'INCOMPLETE'}</td></tr>"
        for i, (r, name) in enumerate(zip(runs, names, strict=True))
    )
    head = "".join(
        f"<th>{escape(name)}</th>" + ("<th>ratio</th>" if i else "") for i, name in enumerate(names)
    )
    body = []
    for metric in comparison.metrics:
        cells = []
        for i, run in enumerate(runs):
            mine = next((m for m in run.metrics if m.key == metric.key), None)
            cells.append(_number(mine, f' data-run="{i}"'))
            if i:
                value = comparison.ratio(i, metric.key)
                cells.append(
                    '<td class="number">–</td>'
                    if value is None
                    else f'<td class="number" data-metric="{escape(metric.key)}" '
                    f'data-run="{i}" data-ratio="1">{escape(format_value(value))}</td>'
                )
        joint = f", {JOINT_NAMES[metric.joint]}" if metric.joint is not None else ""
        body.append(
            f"<tr><th>{escape(metric.label + joint)}</th>{''.join(cells)}"
            f"<td>{escape(metric.unit)}</td></tr>"
        )
    return _page(
        f"rcm-hil comparison of {len(runs)} runs",
        [
            "<table><tr><th>#</th><th>run</th><th>file</th><th>controller</th><th>git commit</th>"
            f"<th>recording</th></tr>{who}</table>",
            "<p>Ratios are to the first run.</p>",
            f"<h2>Metrics</h2>\n<table><tr><th>metric</th>{head}<th>unit</th></tr>"
            + "".join(body)
            + "</table>",
            _figures(figures),
        ],
    )
