"""The figures of a comparison, as PNG bytes: every run's curves over the same axes, the
reference of the first run in green, SMC blue, FSMCC red (the paper's convention)."""

from collections.abc import Callable, Sequence

import numpy as np
from matplotlib.axes import Axes

from rcm_hil.analysis import panels
from rcm_hil.analysis.plot_style import LINE_STYLES, controller_colour, png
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


def _curves(runs: Sequence[RunAnalysis], names: Sequence[str]) -> panels.Curves:
    """Every run's curves, each in its style, labelled by its name (and its controller where
    the name does not say it); lines 1.2 wide unless told."""
    styles = _styles(runs)

    def draw(ax: Axes, values: Callable[[RunAnalysis], np.ndarray], **line: object) -> None:
        for run, name, style in zip(runs, names, styles, strict=True):
            controller = run.info.controller
            label = name if controller is None or controller in name else f"{name} ({controller})"
            ax.plot(
                run.series.control.t,
                values(run),
                **{"label": label, "linewidth": 1.2, **style, **line},
            )

    return draw


def _tracking(runs: Sequence[RunAnalysis], names: Sequence[str], joint: int) -> bytes:
    figure, axes = panels.tracking(
        joint,
        f", {len(runs)} runs",
        runs[0].series.control,
        _curves(runs, names),
        {"linewidth": 2.0},
    )
    axes[0].legend(loc="upper right", fontsize="small")
    return png(figure)


def _error(runs: Sequence[RunAnalysis], names: Sequence[str]) -> bytes:
    figure, axes = panels.tracking_error(f", {len(runs)} runs", _curves(runs, names))
    axes[0].legend(loc="upper right", fontsize="small")
    return png(figure)


def _torque(runs: Sequence[RunAnalysis], names: Sequence[str]) -> bytes:
    figure, axes = panels.torque(
        f"commanded torque and force, {len(runs)} runs", _curves(runs, names)
    )
    axes[0].legend(loc="upper right", fontsize="small")
    return png(figure)
