"""The arrays the analysis reads, taken from a loaded run and checked: the control cycles of
``/controller/state`` and the plant's truth at the same bench times."""

from dataclasses import dataclass, fields, replace

import numpy as np

from rcm_hil.recording.errors import RecordingError
from rcm_hil.recording.loader import RunData, TopicArrays
from rcm_hil.recording.topics import RECORDER_METADATA
from rcm_hil.telemetry import keys

_STATE = keys.CONTROLLER_STATE.channel
_TRUTH = keys.PLANT_TRUTH.channel

_VECTORS = ("q", "q_ref", "dq", "dq_ref", "tau")


@dataclass(frozen=True, slots=True)
class ControlSeries:
    """One row per control cycle, in bench-time order.

    t: bench time (s); q, q_ref (rad, rad, m), dq, dq_ref (rad/s, rad/s, m/s), tau (N·m,
    N·m, N): (N, 3); tau_actual: the torque the drives report at each cycle's SYNC (N, 3),
    ``None`` in a recording from before the bench recorded it; f_hat: FSMCC's friction
    estimate (N, 3) N·m, N·m, N, and theta its adaptive consequents (N, joints, rules),
    ``None`` under other controllers; period, latency (NaN: a TPDO missing at the deadline),
    compute: s; late: bool; approach: bool, the cycles of the approach move before tracking
    (all False in a recording without it).
    """

    t: np.ndarray
    q: np.ndarray
    q_ref: np.ndarray
    dq: np.ndarray
    dq_ref: np.ndarray
    tau: np.ndarray
    tau_actual: np.ndarray | None
    f_hat: np.ndarray | None
    theta: np.ndarray | None
    period: np.ndarray
    latency: np.ndarray
    compute: np.ndarray
    late: np.ndarray
    approach: np.ndarray

    def __len__(self) -> int:
        return len(self.t)

    def select(self, rows: np.ndarray) -> "ControlSeries":
        """The cycles ``rows`` (a boolean mask or indices) selects."""
        return replace(
            self,
            **{
                f.name: None if getattr(self, f.name) is None else getattr(self, f.name)[rows]
                for f in fields(self)
            },
        )


def control_series(run: RunData) -> ControlSeries:
    """The control cycles of ``run``.

    :raises RecordingError: the file holds no control cycle, or one without a field the
        analysis needs (not a bench controller's state).
    """
    if _STATE not in run or len(run[_STATE]) == 0:
        raise RecordingError(run.path, f"no {_STATE} messages: no control cycle to analyse")
    state = run[_STATE]
    for name in ("t", *_VECTORS):
        values = state.fields.get(name)
        shape = (len(state),) if name == "t" else (len(state), 3)
        if values is None or values.dtype.kind != "f" or values.shape != shape:
            raise RecordingError(
                run.path,
                f"{_STATE} has no numeric field {name!r}{'' if name == 't' else ' of 3-vectors'}",
            )
    late, approach = state.fields.get("late"), state.fields.get("approach")
    series = ControlSeries(
        t=state["t"],
        **{name: state[name] for name in _VECTORS},
        tau_actual=_optional(state, "tau_actual", 2),
        f_hat=_optional(state, "f_hat", 2),
        theta=_optional(state, "theta", 3),
        period=_scalars(state, "period"),
        latency=_scalars(state, "latency"),
        compute=_scalars(state, "compute"),
        late=late if late is not None and late.dtype == bool else np.zeros(len(state), bool),
        approach=approach
        if approach is not None and approach.dtype == bool
        else np.zeros(len(state), bool),
    )
    # the recorder writes in bench order; another writer's file might not be
    return series.select(np.argsort(state["t"], kind="stable"))


def _scalars(state: TopicArrays, name: str) -> np.ndarray:
    """A numeric per-cycle field as float (NaN where null); all NaN when absent or not numbers."""
    values = state.fields.get(name)
    if values is None or values.dtype.kind not in "fiu" or values.ndim != 1:
        return np.full(len(state), np.nan)
    return values.astype(float)


def _optional(state: TopicArrays, name: str, ndim: int) -> np.ndarray | None:
    """A field only some controllers (FSMCC's) or recordings fill: ``None`` when absent or
    ``null``."""
    if name not in state:
        return None
    values = state[name]
    if values.dtype.kind != "f" or values.ndim != ndim or np.isnan(values).all():
        return None
    return values


def control_period(run: RunData, t: np.ndarray) -> float:
    """The run's control period (s): its configuration's, else the recorder's, else the median
    step of ``t`` (bench times, s)."""
    clock = run.config.get("clock")
    candidates = [
        clock.get("period") if isinstance(clock, dict) else None,
        run.metadata.get(RECORDER_METADATA, {}).get("period_s"),
    ]
    for candidate in candidates:
        try:
            period = float(candidate)
        except (TypeError, ValueError):
            continue
        if 0 < period < float("inf"):
            return period
    steps = np.diff(t)
    steps = steps[steps > 0]
    return float(np.median(steps)) if len(steps) else 1.0


def truth_at(run: RunData, t: np.ndarray, period: float, name: str) -> np.ndarray | None:
    """The plant's true ``name`` (an (N, 3) field of ``/plant/truth``) at the bench times
    ``t`` (s), matched by cycle (``period``, s); NaN where the truth has no sample;
    ``None`` when the file holds none."""
    if _TRUTH not in run or name not in run[_TRUTH]:
        return None
    truth = run[_TRUTH]
    values = truth[name]
    if values.dtype.kind != "f" or values.ndim != 2 or "t" not in truth:
        return None
    out = np.full((len(t), values.shape[1]), np.nan)
    _, at, there = np.intersect1d(
        np.rint(t / period).astype(np.int64),
        np.rint(truth["t"] / period).astype(np.int64),
        return_indices=True,
    )
    out[at] = values[there]
    return out
