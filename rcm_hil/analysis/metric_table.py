"""A run's figures as named values, what ``analyze --json``, the report's tables, ``compare``
and its regression gate share.

A metric's key is its family, and for a per-joint metric the joint: ``rms_error.j5``,
``tip_rms_error``. Values are in the unit the metric names: SI, except the tip error in mm
(the figure a surgical team asks for) and counts.
"""

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

#: Joint order 5, 6, 7 (index 0, 1, 2): the key suffixes and the table's column heads.
JOINT_KEYS = ("j5", "j6", "j7")
JOINT_NAMES = ("joint 5", "joint 6", "joint 7")
POSITION = ("rad", "rad", "m")
VELOCITY = ("rad/s", "rad/s", "m/s")
TORQUE = ("N·m", "N·m", "N")
TORQUE_RATE = ("N·m/s", "N·m/s", "N/s")
#: Section of the report → its heading, in report order.
SECTIONS = {
    "tracking": "Tracking",
    "effort": "Control effort and chattering",
    "tip": "Instrument tip (forward kinematics)",
    "friction": "Friction estimate F̂ (FSMCC) against the true friction",
    "timing": "Cycle timing",
    "can": "CAN bus",
    "events": "Faults and events",
}


@dataclass(frozen=True, slots=True)
class Metric:
    """One figure of a run: key, section of the report, what it is, unit, value."""

    key: str
    section: str
    label: str
    unit: str
    value: float

    @property
    def family(self) -> str:
        """The key without its joint: what ``--max-ratio FAMILY=…`` names for every joint."""
        return self.key.partition(".")[0]

    @property
    def joint(self) -> int | None:
        """Index of the metric's joint, ``None`` for a metric of the whole run."""
        _, _, suffix = self.key.partition(".")
        return JOINT_KEYS.index(suffix) if suffix in JOINT_KEYS else None


def per_joint(
    section: str,
    family: str,
    label: str,
    units: Sequence[str],
    values: np.ndarray,
    joints: Iterable[int] = (0, 1, 2),
) -> list[Metric]:
    """One metric per joint index in ``joints``: ``values[i]`` in ``units[i]``."""
    return [
        Metric(f"{family}.{JOINT_KEYS[i]}", section, label, units[i], float(values[i]))
        for i in joints
    ]


@dataclass(frozen=True, slots=True)
class MetricRow:
    """One row of a report table: a family with its value per joint (``None`` where the
    joint has none), or one metric of the whole run (``metrics`` of one)."""

    family: str
    label: str
    per_joint: bool
    metrics: tuple[Metric | None, ...]

    @property
    def unit(self) -> str:
        """The unit, or the units of the joints in column order (``rad, rad, m``)."""
        units = [m.unit for m in self.metrics if m is not None]
        return units[0] if len(set(units)) == 1 else ", ".join(units)


def rows(metrics: Iterable[Metric]) -> list[MetricRow]:
    """The metrics as table rows, families in their first order, joints in columns."""
    families: dict[str, list[Metric]] = {}
    for metric in metrics:
        families.setdefault(metric.family, []).append(metric)
    out = []
    for family, members in families.items():
        if members[0].joint is None:
            out.extend(MetricRow(family, m.label, False, (m,)) for m in members)
            continue
        by_joint: list[Metric | None] = [None] * len(JOINT_KEYS)
        for member in members:
            by_joint[member.joint] = member
        out.append(MetricRow(family, members[0].label, True, tuple(by_joint)))
    return out


@dataclass(frozen=True, slots=True)
class SectionTable:
    """One section of a report as a table: its heading, its rows, and whether it has a column
    per joint (else one value per row)."""

    heading: str
    rows: tuple[MetricRow, ...]
    per_joint: bool


def section_tables(metrics: Iterable[Metric]) -> list[SectionTable]:
    """The metrics by report section, sections in their first order: what the text and the
    HTML report print."""
    by_section: dict[str, list[Metric]] = {}
    for metric in metrics:
        by_section.setdefault(metric.section, []).append(metric)
    tables = []
    for section, members in by_section.items():
        table = tuple(rows(members))
        tables.append(
            SectionTable(SECTIONS.get(section, section), table, any(r.per_joint for r in table))
        )
    return tables


def format_value(value: float) -> str:
    """A value as the tables print it: counts as integers, the rest to 4 significant digits."""
    if not np.isfinite(value):
        return str(value)
    if float(value).is_integer() and abs(value) < 1e15:
        return f"{int(value)}"
    return f"{value:.4g}"
