"""The figures of a comparison, as PNG bytes: every run's curves over the same axes, the
reference of the first run in green, SMC blue, FSMCC red (the paper's convention)."""

from collections.abc import Sequence

from matplotlib.axes import Axes

from rcm_hil.analysis.metric_table import JOINT_NAMES, POSITION, TORQUE, VELOCITY
from rcm_hil.analysis.plot_style import LINE_STYLES, REFERENCE, controller_colour, png, stacked
from rcm_hil.analysis.run_analysis import RunAnalysis


def overlay_figures(runs: Sequence[RunAnalysis], names: Sequence[str]) -> dict[str, bytes]:
    """File name → PNG for the comparison of ``runs`` (the first is the reference), each
    labelled in the legends by its entry of ``names``."""
    figures = {f"compare_tracking_{i + 5}.png": _tracking(runs, names, i) for i in range(3)}
    figures["compare_error.png"] = _error(runs, names)
    figures["compare_torque.png"] = _torque(runs, names)
    return figures


def _styles(runs: Sequence[RunAnalysis]) -> list[dict]:
    """Colour by controller; a second run of the same controller gets the next line style."""
    seen: dict[str | None, int] = {}
    styles = []
    for run in runs:
        controller = run.info.controller
        styles.append(
            {
                "color": controller_colour(controller),
                "linestyle": LINE_STYLES[seen.get(controller, 0) % len(LINE_STYLES)],
            }
        )
        seen[controller] = seen.get(controller, 0) + 1
    return styles


def _each(
    ax: Axes, runs: Sequence[RunAnalysis], names: Sequence[str], values, linewidth: float = 1.2
) -> None:
    """Plot ``values(run)`` of every run against its bench time."""
    for run, name, style in zip(runs, names, _styles(runs), strict=True):
        controller = run.info.controller
        label = name if controller is None or controller in name else f"{name} ({controller})"
        ax.plot(run.series.control.t, values(run), label=label, linewidth=linewidth, **style)


def _tracking(runs: Sequence[RunAnalysis], names: Sequence[str], joint: int) -> bytes:
    figure, (position, velocity) = stacked(
        2, f"{JOINT_NAMES[joint]}: position and velocity tracking, {len(runs)} runs"
    )
    first = runs[0].series.control
    position.plot(first.t, first.q_ref[:, joint], color=REFERENCE, label="reference", linewidth=2.0)
    _each(position, runs, names, lambda run: run.series.control.q[:, joint])
    position.set_ylabel(f"q{joint + 5} ({POSITION[joint]})")
    velocity.plot(
        first.t, first.dq_ref[:, joint], color=REFERENCE, label="reference", linewidth=2.0
    )
    _each(velocity, runs, names, lambda run: run.series.control.dq[:, joint])
    velocity.set_ylabel(f"q̇{joint + 5} ({VELOCITY[joint]})")
    position.legend(loc="upper right", fontsize="small")
    return png(figure)


def _error(runs: Sequence[RunAnalysis], names: Sequence[str]) -> bytes:
    figure, axes = stacked(4, f"tracking error q − q_ref and tip error, {len(runs)} runs")
    for joint, ax in enumerate(axes[:3]):
        _each(
            ax,
            runs,
            names,
            lambda run, j=joint: run.series.control.q[:, j] - run.series.control.q_ref[:, j],
        )
        ax.set_ylabel(f"e{joint + 5} ({POSITION[joint]})")
    _each(axes[3], runs, names, lambda run: run.series.tip_error_mm)
    axes[3].set_ylabel("tip error (mm)")
    axes[0].legend(loc="upper right", fontsize="small")
    return png(figure)


def _torque(runs: Sequence[RunAnalysis], names: Sequence[str]) -> bytes:
    figure, axes = stacked(3, f"commanded torque and force, {len(runs)} runs")
    for joint, ax in enumerate(axes):
        _each(ax, runs, names, lambda run, j=joint: run.series.control.tau[:, j], 0.6)
        ax.set_ylabel(f"τ{joint + 5} ({TORQUE[joint]})")
    axes[0].legend(loc="upper right", fontsize="small")
    return png(figure)
