"""Fault injection on the send side of the virtual bus: what a bad wire does to a frame.

A :class:`FaultPlan` is a list of :class:`FaultRule` and a seed; a :class:`FaultInjector` runs
a plan over the frames a bus sends and says, per frame, what goes on the wire now, what goes
later and whether the sender fell off the bus. The injector keeps only counters and seeded
``random.Random`` streams, one per rule and arbitration id, so the same plan over the same
frames injects the same faults, and frames of other ids (a heartbeat, a tool's frames) never
shift the draws for an id.

Kinds, modelled on what a real bus shows a receiver:

- ``drop``: the frame never arrives.
- ``delay``: the frame arrives ``delay`` seconds later, after frames sent meanwhile
  (reordering); it keeps its original sender time so its age can be checked. On a bus that
  counts bench time (lockstep, ``VirtualCanBus.cycle_period``) the delay counts cycles: the
  frame opens the sender's burst of the cycle it is due in.
- ``duplicate``: the frame arrives twice.
- ``corrupt``: one data bit is flipped (an error the CRC missed; frames with data only).
- ``truncate``: the frame arrives with only ``length`` data bytes (default one fewer): a
  wrong DLC, as from a misconfigured node (frames with data only).
- ``error_frame``: every node sees a bus error frame (SocketCAN style, ``CAN_ERR_PROT |
  CAN_ERR_BUSERROR``, stuff error), then the frame, as the transmitter's automatic
  retransmission delivers it.
- ``bus_off``: the sender goes bus-off; the frame is lost, its own receivers get a
  ``CAN_ERR_BUSOFF`` error frame and it sends nothing until restarted.

Rules are tried in order and the first that fires decides the frame's fate; a rule counts the
frames it is tried on (``after``, ``every``), so a rule behind one that fired does not see that
frame. Error frames a bus sends itself are never subject to faults.

Text form (for ``--faults=...`` on python-can command lines): rules separated by ``;``, each
``kind`` or ``kind:key=value,key=value`` with the :class:`FaultRule` field names; ids are
separated by ``/`` and may be hex; an item ``seed=N`` sets the seed. Example::

    drop:probability=0.05,ids=0x185/0x186;delay:delay=0.002,count=3;seed=7
"""

import random
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Literal, get_args

import can

from bench_common.config_fields import field_doc
from drivers.transport.can_errors import (
    CAN_ERR_BUSERROR,
    CAN_ERR_DLC,
    CAN_ERR_PROT,
    CAN_ERR_PROT_STUFF,
)

FaultKind = Literal["drop", "delay", "duplicate", "corrupt", "truncate", "error_frame", "bus_off"]
FAULT_KINDS: tuple[str, ...] = get_args(FaultKind)


class FaultPlanError(ValueError):
    """A fault rule or plan that cannot be injected; the message names the item."""


@dataclass(frozen=True, slots=True)
class FaultRule:
    """One kind of fault, the frames it hits and when."""

    kind: FaultKind = field(metadata=field_doc("what happens to a hit frame"))
    probability: float = field(
        default=1.0,
        metadata=field_doc("chance that a frame the schedule selects is hit", 0.0, 1.0),
    )
    ids: tuple[int, ...] = field(
        default=(), metadata=field_doc("arbitration ids the rule applies to; empty: every frame")
    )
    after: int = field(
        default=0, metadata=field_doc("frames the rule lets through before it may fire", 0)
    )
    every: int = field(
        default=1, metadata=field_doc("then only every n-th frame is a candidate", 1)
    )
    count: int | None = field(
        default=None, metadata=field_doc("at most this many hits; None: unlimited", 0)
    )
    delay: float = field(
        default=0.0, metadata=field_doc("kind delay: how late the frame arrives, s", 0.0)
    )
    bit: int | None = field(
        default=None,
        metadata=field_doc(
            "kind corrupt: data bit to flip (bit 0 = LSB of byte 0); "
            "None: a random bit of the frame's data",
            0,
            63,
        ),
    )
    length: int | None = field(
        default=None,
        metadata=field_doc("kind truncate: data bytes left; None: one fewer", 0, 7),
    )

    def __post_init__(self) -> None:
        if self.kind not in FAULT_KINDS:
            raise FaultPlanError(f"unknown fault kind {self.kind!r}; one of {FAULT_KINDS}")
        if not 0.0 <= self.probability <= 1.0:
            raise FaultPlanError(f"{self.kind}: probability {self.probability} outside 0..1")
        if self.after < 0 or self.every < 1 or (self.count is not None and self.count < 0):
            raise FaultPlanError(f"{self.kind}: need after >= 0, every >= 1, count >= 0")
        if (self.kind == "delay") != (self.delay > 0.0):
            raise FaultPlanError(
                f"{self.kind}: a positive delay (s) is required for kind "
                f"delay and meaningless otherwise, got {self.delay}"
            )
        if self.bit is not None and (self.kind != "corrupt" or not 0 <= self.bit <= 63):
            raise FaultPlanError(f"{self.kind}: bit {self.bit} needs kind corrupt and 0..63")
        if self.length is not None and (self.kind != "truncate" or not 0 <= self.length <= 7):
            raise FaultPlanError(f"{self.kind}: length {self.length} needs kind truncate and 0..7")


@dataclass(frozen=True, slots=True)
class FaultPlan:
    """The faults a bus injects on its send side; ``seed`` makes the random hits repeatable."""

    rules: tuple[FaultRule, ...] = ()
    seed: int = 0

    @classmethod
    def parse(cls, text: str) -> "FaultPlan":
        """Build a plan from its text form (see the module docstring).

        :raises FaultPlanError: naming the item that is wrong.
        """
        rules: list[FaultRule] = []
        seed = 0
        for item in (part.strip() for part in text.split(";")):
            if not item:
                continue
            if item.startswith("seed="):
                seed = _parse_int(item, item.removeprefix("seed="))
                continue
            try:
                kind, texts = split_rule(item, _PARSERS)
            except FaultPlanError as exc:
                raise FaultPlanError(f"fault {item!r}: {exc}") from None
            values = {key: _PARSERS[key](item, value) for key, value in texts.items()}
            try:
                rules.append(FaultRule(kind=kind.strip(), **values))  # type: ignore[arg-type]
            except FaultPlanError as exc:
                raise FaultPlanError(f"fault {item!r}: {exc}") from None
        return cls(rules=tuple(rules), seed=seed)


def split_rule(text: str, keys: Iterable[str]) -> tuple[str, dict[str, str]]:
    """The kind of a rule ``kind:key=value,…`` (the grammar of every fault of the bench: bus,
    drive and process) and its values by key, as text.

    :raises FaultPlanError: an item that is not ``key=value`` with one of ``keys``, naming it.
    """
    kind, _, params = text.partition(":")
    values: dict[str, str] = {}
    for pair in filter(None, (p.strip() for p in params.split(","))):
        key, sep, value = pair.partition("=")
        if not sep or key not in keys:
            raise FaultPlanError(f"{pair!r} is not one of {', '.join(k + '=' for k in keys)}")
        values[key] = value
    return kind.strip(), values


def _parse_int(item: str, value: str) -> int:
    try:
        return int(value, 0)
    except ValueError:
        raise FaultPlanError(f"fault {item!r}: {value!r} is not an integer") from None


def _parse_float(item: str, value: str) -> float:
    try:
        return float(value)
    except ValueError:
        raise FaultPlanError(f"fault {item!r}: {value!r} is not a number") from None


_PARSERS = {
    "probability": _parse_float,
    "ids": lambda item, value: tuple(_parse_int(item, v) for v in value.split("/") if v),
    "after": _parse_int,
    "every": _parse_int,
    "count": _parse_int,
    "delay": _parse_float,
    "bit": _parse_int,
    "length": _parse_int,
}


@dataclass(frozen=True, slots=True)
class FaultCounts:
    """Faults injected so far, per kind."""

    drop: int = 0
    delay: int = 0
    duplicate: int = 0
    corrupt: int = 0
    truncate: int = 0
    error_frame: int = 0
    bus_off: int = 0


@dataclass(frozen=True, slots=True)
class InjectedFault:
    """One fault as it fired: its kind and the arbitration id of the frame it hit."""

    kind: FaultKind
    can_id: int

    def describe(self) -> str:
        return f"{self.kind.replace('_', ' ')} of frame 0x{self.can_id:03X}"


@dataclass(frozen=True, slots=True)
class Verdict:
    """What the wire does with one frame.

    ``now``: frames to transmit at once, in order; ``later``: ``(delay s, frame)`` pairs;
    ``bus_off``: the sender went bus-off on this frame.
    """

    now: tuple[can.Message, ...]
    later: tuple[tuple[float, can.Message], ...] = ()
    bus_off: bool = False


def error_frame(error_class: int, data: bytes = bytes(CAN_ERR_DLC)) -> can.Message:
    """A python-can error frame of the given SocketCAN error class (``CAN_ERR_*``)."""
    return can.Message(
        arbitration_id=error_class,
        is_error_frame=True,
        is_extended_id=False,
        dlc=CAN_ERR_DLC,
        data=data,
    )


def _stuff_error_frame() -> can.Message:
    data = bytearray(CAN_ERR_DLC)
    data[2] = CAN_ERR_PROT_STUFF
    return error_frame(CAN_ERR_PROT | CAN_ERR_BUSERROR, bytes(data))


def _flip_bit(msg: can.Message, bit: int) -> can.Message:
    data = bytearray(msg.data)
    data[bit // 8] ^= 1 << (bit % 8)
    return can.Message(
        arbitration_id=msg.arbitration_id, is_extended_id=msg.is_extended_id, dlc=msg.dlc, data=data
    )


class FaultInjector:
    """Runs a :class:`FaultPlan` over the frames of one sender (not thread-safe: the bus
    calls it under its send lock)."""

    def __init__(self, plan: FaultPlan) -> None:
        self.plan = plan
        self._rngs: dict[tuple[int, int], random.Random] = {}  # (rule, id) → its stream
        self._ids = [frozenset(rule.ids) for rule in plan.rules]
        self._tried = [0] * len(plan.rules)
        self._hits = [0] * len(plan.rules)
        self._counts = dict.fromkeys(FAULT_KINDS, 0)
        # Each fault as it fires, for an owner that records them; kept from the first
        # take_fired() on, so that a bus nobody asks (a python-can tool's) keeps no journal.
        self._fired: list[InjectedFault] | None = None

    def take_fired(self) -> list[InjectedFault]:
        """The faults fired since the previous call, in order (the first call: none)."""
        fired, self._fired = self._fired or [], []
        return fired

    @property
    def counts(self) -> FaultCounts:
        """Snapshot of the faults injected so far."""
        return FaultCounts(**self._counts)

    def apply(self, msg: can.Message) -> Verdict:
        """The fate of ``msg`` on the wire."""
        if not msg.is_error_frame:
            for index, rule in enumerate(self.plan.rules):
                if self._fires(index, rule, msg):
                    self._counts[rule.kind] += 1
                    if self._fired is not None:
                        self._fired.append(InjectedFault(rule.kind, msg.arbitration_id))
                    return self._inject(index, rule, msg)
        return Verdict(now=(msg,))

    def _fires(self, index: int, rule: FaultRule, msg: can.Message) -> bool:
        ids = self._ids[index]
        if ids and msg.arbitration_id not in ids:
            return False
        if rule.kind in ("corrupt", "truncate") and (msg.is_remote_frame or not msg.data):
            return False
        if rule.kind == "truncate" and rule.length is not None and len(msg.data) <= rule.length:
            return False  # already that short
        self._tried[index] += 1
        position = self._tried[index] - rule.after - 1
        if position < 0 or position % rule.every:
            return False
        if rule.count is not None and self._hits[index] >= rule.count:
            return False
        if rule.probability < 1.0 and self._rng(index, msg).random() >= rule.probability:
            return False
        self._hits[index] += 1
        return True

    def _rng(self, index: int, msg: can.Message) -> random.Random:
        key = (index, msg.arbitration_id)
        rng = self._rngs.get(key)
        if rng is None:  # a str seed is hashed with SHA-512: the same stream in every process
            rng = self._rngs[key] = random.Random(f"{self.plan.seed}/{index}/{key[1]}")
        return rng

    def _inject(self, index: int, rule: FaultRule, msg: can.Message) -> Verdict:
        kind = rule.kind
        if kind == "drop":
            return Verdict(now=())
        if kind == "delay":
            return Verdict(now=(), later=((rule.delay, msg),))
        if kind == "duplicate":
            return Verdict(now=(msg, msg))
        if kind == "corrupt":
            bits = 8 * len(msg.data)
            bit = rule.bit if rule.bit is not None else self._rng(index, msg).randrange(bits)
            if bit >= bits:
                raise FaultPlanError(
                    f"corrupt: bit {bit} beyond the {bits} data bits of "
                    f"frame 0x{msg.arbitration_id:X}"
                )
            return Verdict(now=(_flip_bit(msg, bit),))
        if kind == "truncate":
            length = len(msg.data) - 1 if rule.length is None else rule.length
            return Verdict(
                now=(
                    can.Message(
                        arbitration_id=msg.arbitration_id,
                        is_extended_id=msg.is_extended_id,
                        dlc=length,
                        data=msg.data[:length],
                    ),
                )
            )
        if kind == "error_frame":
            return Verdict(now=(_stuff_error_frame(), msg))
        return Verdict(now=(), bus_off=True)


def parse_faults(value: "str | FaultPlan | Sequence[FaultRule] | None") -> FaultPlan:
    """A plan from what a bus accepts as ``faults``: text, a plan, rules, or nothing."""
    if value is None or value == "":
        return FaultPlan()
    if isinstance(value, FaultPlan):
        return value
    if isinstance(value, str):
        return FaultPlan.parse(value)
    return FaultPlan(rules=tuple(value))
