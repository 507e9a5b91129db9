"""The figures a run's report and a comparison both draw: tracking per joint, tracking and tip
error, torque. Each run's curves come from a :class:`Curves` (one run's, or every run's of an
overlay); the caller adds its legend, marks and extra curves and makes the PNG."""

from collections.abc import Callable, Mapping
from typing import Protocol

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from rcm_hil.analysis.metric_table import JOINT_NAMES, POSITION, TORQUE, VELOCITY
from rcm_hil.analysis.plot_style import REFERENCE, stacked
from rcm_hil.analysis.run_analysis import RunAnalysis
from rcm_hil.analysis.series import ControlSeries


class Curves(Protocol):
    """Plots ``values(run)`` of each run it stands for against that run's bench time on
    ``ax``, with matplotlib's ``line`` properties (over its own where both give one)."""

    def __call__(
        self, ax: Axes, values: Callable[[RunAnalysis], np.ndarray], **line: object
    ) -> None: ...


def tracking(
    joint: int,
    title_tail: str,
    reference: ControlSeries,
    curves: Curves,
    reference_line: Mapping[str, object] | None = None,
) -> tuple[Figure, list[Axes]]:
    """Position and velocity of joint index ``joint`` against ``reference``'s (in green)."""
    figure, (position, velocity) = stacked(
        2, f"{JOINT_NAMES[joint]}: position and velocity tracking{title_tail}"
    )
    line = dict(reference_line or {})
    position.plot(
        reference.t, reference.q_ref[:, joint], color=REFERENCE, label="reference", **line
    )
    curves(position, lambda run: run.series.control.q[:, joint])
    position.set_ylabel(f"q{joint + 5} ({POSITION[joint]})")
    velocity.plot(
        reference.t, reference.dq_ref[:, joint], color=REFERENCE, label="reference", **line
    )
    curves(velocity, lambda run: run.series.control.dq[:, joint])
    velocity.set_ylabel(f"q̇{joint + 5} ({VELOCITY[joint]})")
    return figure, [position, velocity]


def tracking_error(title_tail: str, curves: Curves) -> tuple[Figure, list[Axes]]:
    """The tracking error q − q_ref of each joint and the tip error, mm."""
    figure, axes = stacked(4, f"tracking error q − q_ref and tip error{title_tail}")
    for joint, ax in enumerate(axes[:3]):
        curves(ax, lambda run, j=joint: run.series.control.q[:, j] - run.series.control.q_ref[:, j])
        ax.set_ylabel(f"e{joint + 5} ({POSITION[joint]})")
    curves(axes[3], lambda run: run.series.tip_error_mm)
    axes[3].set_ylabel("tip error (mm)")
    return figure, axes


def torque(title: str, curves: Curves) -> tuple[Figure, list[Axes]]:
    """The commanded torque (force for joint 7) of each joint, thin lines."""
    figure, axes = stacked(3, title)
    for joint, ax in enumerate(axes):
        curves(ax, lambda run, j=joint: run.series.control.tau[:, j], linewidth=0.6)
        ax.set_ylabel(f"τ{joint + 5} ({TORQUE[joint]})")
    return figure, axes
