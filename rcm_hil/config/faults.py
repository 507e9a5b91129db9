"""The faults a run injects (``faults:`` of the bench configuration, ``rcm-hil run --inject``).

One grammar, ``kind:key=value,…``, for two families:

- bus faults of the virtual bus (:mod:`drivers.transport.faults`: drop, delay, duplicate,
  corrupt, error_frame, bus_off), each rule with an optional ``from=controller`` or
  ``from=drives``: whose frames it hits (the controller's bus sends controller → drives, the
  emulator's drives → controller); without it, both. Each side draws from its own seeded
  streams (the controller's with ``seed``, the drives' with ``seed + 1``), one per rule and
  arbitration id, so the same configuration fires the same faults in lockstep;
- drive faults of the emulator (:mod:`plant_emulator.faults`: silent, reboot, emcy,
  sync_lost, locked, encoder_frozen, encoder_spike), at a bench time, on one node;
- process faults the run fires (:mod:`rcm_hil.supervisor.process_faults`: stall, pause, kill,
  interrupt), at a bench time, on one process.
"""

import dataclasses
from dataclasses import dataclass, field, replace
from typing import Literal

from bench_common.config_fields import field_doc
from drivers.transport.can_port import CanPort
from drivers.transport.faults import FaultPlan
from plant_emulator.faults import DRIVE_FAULT_KINDS, DriveFault
from rcm_hil.supervisor.process_faults import PROCESS_FAULT_KINDS, ProcessFault

FaultSide = Literal["controller", "drives"]
SIDES: tuple[FaultSide, ...] = ("controller", "drives")
_FROM = "from="


def _kind(rule: str) -> str:
    return rule.partition(":")[0].strip()


def _is_drive_fault(rule: str) -> bool:
    return _kind(rule) in DRIVE_FAULT_KINDS


def _is_process_fault(rule: str) -> bool:
    return _kind(rule) in PROCESS_FAULT_KINDS


def _side_of(rule: str) -> tuple[str, tuple[str, ...]]:
    """A rule without its ``from=`` item, and the sides it applies to.

    :raises ValueError: an unknown side.
    """
    kind, _, params = rule.partition(":")
    kept, sides = [], SIDES
    for pair in filter(None, (p.strip() for p in params.split(","))):
        if pair.startswith(_FROM):
            side = pair.removeprefix(_FROM)
            if side not in SIDES:
                raise ValueError(f"fault {rule!r}: from={side!r} is not one of {', '.join(SIDES)}")
            sides = (side,)
        else:
            kept.append(pair)
    return f"{kind.strip()}:{','.join(kept)}" if kept else kind.strip(), sides


@dataclass(frozen=True, slots=True)
class FaultsConfig:
    """Faults injected into the run's virtual bus."""

    inject: tuple[str, ...] = field(
        default=(),
        metadata=field_doc(
            "fault rules, e.g. 'drop:probability=0.02,from=drives' (kinds drop, delay, "
            "duplicate, corrupt, error_frame, bus_off; keys probability, ids, after, every, "
            "count, delay, bit, from)"
        ),
    )
    seed: int = field(
        default=0,
        metadata=field_doc("seed of the random draws: the same seed, the same faults", 0),
    )

    def __post_init__(self) -> None:
        for side in SIDES:
            self.plan(side)  # raises naming the rule that is wrong
        self.drive_faults()
        self.process_faults()

    def plan(self, side: FaultSide) -> FaultPlan:
        """The plan of the bus of ``side``.

        :raises ValueError: a rule that cannot be injected (FaultPlanError names it).
        """
        rules = []
        for rule in self.inject:
            if _is_drive_fault(rule) or _is_process_fault(rule):
                continue
            text, sides = _side_of(rule)
            if side in sides:
                rules.extend(FaultPlan.parse(text).rules)
        return FaultPlan(tuple(rules), self.seed + SIDES.index(side))

    def drive_faults(self) -> tuple[DriveFault, ...]:
        """The emulator's drive faults.

        :raises ValueError: one that cannot be injected, naming it.
        """
        return tuple(DriveFault.parse(rule) for rule in self.inject if _is_drive_fault(rule))

    def process_faults(self) -> tuple[ProcessFault, ...]:
        """The faults the run fires on its own processes.

        :raises ValueError: one that cannot be injected, naming it.
        """
        return tuple(ProcessFault.parse(r) for r in self.inject if _is_process_fault(r))

    def with_spec(self, spec: str) -> "FaultsConfig":
        """These faults and those of ``spec`` (``rule;rule;seed=N``, as ``--inject`` takes).

        :raises ValueError: a rule that cannot be injected, a seed that is not a number ≥ 0.
        """
        rules, seed = list(self.inject), self.seed
        items = [part.strip() for part in spec.split(";") if part.strip()]
        if not items:
            raise ValueError(f"{spec!r}: no fault rule in it")
        for item in items:
            if item.startswith("seed="):
                text = item.removeprefix("seed=")
                if not text.isdigit():
                    raise ValueError(f"seed {text!r}: not a whole number ≥ 0")
                seed = int(text)
            else:
                rules.append(item)
        return replace(self, inject=tuple(rules), seed=seed)

    @property
    def active(self) -> bool:
        return bool(self.inject)


def injected(port: CanPort) -> dict[str, int]:
    """What the virtual bus of ``port`` has injected so far, per fault kind."""
    return dataclasses.asdict(port.bus.stats.faults)


def describe_faults(counts: dict[str, int] | None) -> str:
    """'drop 12, bus_off 1', or 'none'."""
    fired = [f"{kind} {n}" for kind, n in (counts or {}).items() if n]
    return ", ".join(fired) or "none"
