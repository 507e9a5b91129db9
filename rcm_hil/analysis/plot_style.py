"""How the figures look and are made: the paper's colours (reference green, SMC blue, FSMCC
red), one figure of stacked axes, PNG bytes.

Figures are drawn on matplotlib's Agg canvas directly (``Figure`` + ``FigureCanvasAgg``), so
no GUI backend, display or global pyplot state is involved.
"""

from io import BytesIO

from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

REFERENCE = "#1a9641"  # green
TRUTH = REFERENCE  # the plant's true value is what an estimate is measured against
_CONTROLLERS = {"smc": "#2166ac", "fsmcc": "#d7191c", "pid": "#7b3294"}  # blue, red, purple
_OTHER = "#555555"
#: Runs of the same controller in one overlay are told apart by line style.
LINE_STYLES = ("-", "--", ":", "-.")
WIDTH_IN, DPI = 11.0, 100  # 1,100 px wide
TIME_LABEL = "bench time (s)"


def controller_colour(controller: str | None) -> str:
    """The colour of a controller's curves: SMC blue, FSMCC red, PID purple, others grey."""
    return _CONTROLLERS.get(controller or "", _OTHER)


def stacked(
    rows: int, title: str, row_height_in: float = 2.3, over_time: bool = True
) -> tuple[Figure, list[Axes]]:
    """A figure of ``rows`` axes above each other, sharing the bench-time axis when
    ``over_time``."""
    figure = Figure(figsize=(WIDTH_IN, 0.6 + row_height_in * rows), dpi=DPI, layout="constrained")
    FigureCanvasAgg(figure)
    axes = list(figure.subplots(rows, 1, sharex=over_time, squeeze=False)[:, 0])
    figure.suptitle(title)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    if over_time:
        axes[-1].set_xlabel(TIME_LABEL)
    return figure, axes


def mark_skip(axes: list[Axes], skip: float) -> None:
    """A dashed line where the metrics start (``--skip``, s), when they skip anything."""
    if skip > 0:
        for ax in axes:
            ax.axvline(skip, color="0.5", linestyle="--", linewidth=0.8)


def png(figure: Figure) -> bytes:
    """The figure as PNG bytes."""
    buffer = BytesIO()
    figure.savefig(buffer, format="png")
    return buffer.getvalue()
