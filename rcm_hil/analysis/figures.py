"""The figures of one run's report, as PNG bytes: tracking per joint (position and velocity,
as the paper's Figs. 2–7 and 9–14), tracking and tip error, torque, FSMCC's adaptive
parameters θ and F̂ against the true friction, and the cycle timing."""

from collections.abc import Callable

import numpy as np
from matplotlib.axes import Axes

from rcm_hil.analysis import panels
from rcm_hil.analysis.metric_table import TORQUE
from rcm_hil.analysis.plot_style import (
    REFERENCE,
    TRUTH,
    controller_colour,
    mark_skip,
    png,
    stacked,
)
from rcm_hil.analysis.run_analysis import RunAnalysis
from rcm_hil.controllers.fsmcc import COMPENSATED_JOINTS

_MS = 1e3


def run_figures(analysis: RunAnalysis) -> dict[str, bytes]:
    """File name → PNG of every figure the run has data for, in report order."""
    figures = {f"tracking_{i + 5}.png": _tracking(analysis, i) for i in range(3)}
    figures["error.png"] = _error(analysis)
    figures["torque.png"] = _torque(analysis)
    if analysis.series.control.theta is not None or analysis.series.friction is not None:
        figures["adaptive.png"] = _adaptive(analysis)
    figures["timing.png"] = _timing(analysis)
    return figures


def _label(analysis: RunAnalysis) -> str:
    return analysis.info.controller or "measured"


def _curves(analysis: RunAnalysis, label: str) -> panels.Curves:
    """The run's curves in its controller's colour, labelled ``label``."""
    t, colour = analysis.series.control.t, controller_colour(analysis.info.controller)

    def draw(ax: Axes, values: Callable[[RunAnalysis], np.ndarray], **line: object) -> None:
        ax.plot(t, values(analysis), **{"color": colour, "label": label, **line})

    return draw


def _tracking(analysis: RunAnalysis, joint: int) -> bytes:
    figure, axes = panels.tracking(
        joint,
        f" — {analysis.info.title}",
        analysis.series.control,
        _curves(analysis, _label(analysis)),
    )
    axes[0].legend(loc="upper right")
    mark_skip(axes, analysis.series.skip)
    return png(figure)


def _error(analysis: RunAnalysis) -> bytes:
    figure, axes = panels.tracking_error(
        f" — {analysis.info.title}", _curves(analysis, _label(analysis))
    )
    mark_skip(axes, analysis.series.skip)
    return png(figure)


def _torque(analysis: RunAnalysis) -> bytes:
    series = analysis.series.control
    actual = series.tau_actual
    what = "commanded and actual (drive)" if actual is not None else "commanded"
    figure, axes = panels.torque(
        f"{what} torque and force — {analysis.info.title}", _curves(analysis, "command")
    )
    if actual is not None:
        for joint, ax in enumerate(axes):
            ax.plot(
                series.t,
                actual[:, joint],
                color=TRUTH,
                linewidth=0.6,
                linestyle="--",
                label="torque actual 0x6077",
            )
            ax.legend(loc="upper right", fontsize="small")
    mark_skip(axes, analysis.series.skip)
    return png(figure)


def _adaptive(analysis: RunAnalysis) -> bytes:
    series = analysis.series.control
    colour = controller_colour(analysis.info.controller)
    figure, axes = stacked(
        2 * len(COMPENSATED_JOINTS),
        f"adaptive fuzzy parameters θ and friction estimate F̂ — {analysis.info.title}",
    )
    for row, joint in enumerate(COMPENSATED_JOINTS):
        theta_ax, friction_ax = axes[2 * row], axes[2 * row + 1]
        if series.theta is not None:
            for rule in range(series.theta.shape[2]):
                theta_ax.plot(series.t, series.theta[:, row, rule], label=f"θ{rule + 1}")
            theta_ax.legend(loc="upper right", ncols=series.theta.shape[2], fontsize="small")
        theta_ax.set_ylabel(f"θ, joint {joint + 5}")
        if analysis.series.friction is not None:
            friction_ax.plot(
                series.t,
                analysis.series.friction[:, joint],
                color=TRUTH,
                label="true friction F (plant)",
            )
        if series.f_hat is not None:
            friction_ax.plot(series.t, series.f_hat[:, joint], color=colour, label="estimate F̂")
        friction_ax.set_ylabel(f"F{joint + 5} ({TORQUE[joint]})")
        friction_ax.legend(loc="upper right")
    mark_skip(axes, analysis.series.skip)
    return png(figure)


def _timing(analysis: RunAnalysis) -> bytes:
    series = analysis.series.control
    figure, axes = stacked(
        3, f"cycle timing — {analysis.info.title}", row_height_in=2.0, over_time=False
    )
    axes[0].axvline(analysis.series.period * _MS, color=REFERENCE, label="control period")
    axes[0].legend(loc="upper right")
    # the first cycle has no previous one: its period is 0 by definition
    for ax, values, name in (
        (axes[0], series.period[1:], "cycle period (wall clock)"),
        (axes[1], series.latency, "latency SYNC → last TPDO"),
        (axes[2], series.compute, "compute time"),
    ):
        finite = values[np.isfinite(values)] * _MS
        if len(finite):
            ax.hist(finite, bins=100, color=controller_colour(analysis.info.controller))
        ax.set_yscale("log")
        ax.set_ylabel("cycles")
        ax.set_xlabel(f"{name} (ms)")
    return png(figure)
