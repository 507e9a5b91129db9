"""One run of a campaign, in whatever worker process executes it: the run (full bench or in
process), then its metrics from its MCAP, the way ``rcm-hil analyze`` reads any recording."""

import os
import socket
import time
from dataclasses import dataclass
from pathlib import Path

from rcm_hil.analysis.metric_table import Metric
from rcm_hil.analysis.run_analysis import RunAnalysis, analyze_run
from rcm_hil.campaign.in_process import run_in_process
from rcm_hil.campaign.spec import RunPlan
from rcm_hil.recording.errors import RecordingError
from rcm_hil.recording.loader import load_run
from rcm_hil.supervisor.run import RunReport, run_bench

#: The metric a campaign adds to the analysis': the loop's own count (rcm_hil.loop.safety).
CLAMPED = "clamped_cycles"


@dataclass(frozen=True, slots=True)
class RunResult:
    """What one run gave back to the campaign: its identity, where it ran (host, process id:
    the controller's), how it ended, its wall time (s) and its metrics (the analysis', plus
    :data:`CLAMPED`) and its whole analysis (what ``rcm-hil compare`` compares); no metrics
    and no analysis for a run that did not reach its loop."""

    index: int
    controller: str
    condition: str
    seed: int
    run_id: str
    mcap_path: str
    host: str
    pid: int
    failure: str | None
    wall_time: float
    metrics: tuple[Metric, ...]
    analysis: RunAnalysis | None

    def value(self, key: str) -> float | None:
        return next((m.value for m in self.metrics if m.key == key), None)


def _incomplete(report: RunReport) -> str:
    """What a full-bench run's recording lacks, in words."""
    parts = [f"{n} messages missing on {topic}" for topic, n in report.recording_missing.items()]
    if report.recording_cut:
        parts.append("the file has no recorder's report (cut)")
    if (ended := report.recording_ended_early) is not None:
        parts.append(f"the recorder ended it at bench time {ended:.3f} s")
    parts += [
        f"the {role}'s Zenoh link was lost at bench time {at:.3f} s"
        for role, at in report.links_lost.items()
    ]
    return "; ".join(parts) or "see rcm-hil info"


def execute(plan: RunPlan, out_dir: str, in_process: bool) -> RunResult:
    """Run ``plan`` (lockstep) into ``out_dir``/its MCAP, in this process (``in_process``) or
    over the full bench (recorder and emulator processes, the virtual bus, Zenoh); analyse it."""
    mcap = Path(out_dir) / plan.mcap_name
    start = time.monotonic()
    if in_process:
        report = run_in_process(plan.config, mcap)
        failure, outcome, run_id = report.failure, report.outcome, report.run_id
        if failure is None and report.lost:
            failure = f"recording incomplete: {report.lost} messages lost"
    else:
        bench = run_bench(plan.config, mcap)
        failure, outcome, run_id = bench.failure, bench.outcome, bench.run_id
        if failure is None and bench.exit_code:
            failure = "recording incomplete: " + _incomplete(bench)
    wall = time.monotonic() - start
    metrics: tuple[Metric, ...] = ()
    analysis = None
    if outcome is not None:
        try:
            analysis = analyze_run(load_run(mcap))
        except RecordingError as exc:
            failure = failure or str(exc)
        else:
            metrics = (
                *analysis.metrics,
                Metric(
                    CLAMPED, "effort", "cycles with a clamped command", "", float(outcome.clamped)
                ),
            )
    return RunResult(
        plan.index,
        plan.controller,
        plan.condition,
        plan.seed,
        run_id,
        str(mcap),
        socket.gethostname(),
        os.getpid(),
        failure,
        wall,
        metrics,
        analysis,
    )
