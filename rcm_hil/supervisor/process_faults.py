"""Faults of the bench's own processes, fired by the run at a bench time (docs/faults.md: a
controller loop that stalls while its heartbeat thread lives, a child killed, paused or
interrupted).

Text form, the grammar of the other faults: ``kind:key=value,…`` with keys ``process``,
``at`` (bench time, s) and ``duration`` (wall seconds: a paused lockstep process stops bench
time too, so only the wall clock can end its pause)::

    stall:process=controller,at=0.5,duration=0.3   the control loop stops (no SYNC, no RPDO)
                                                 while the master's heartbeat thread goes on
    pause:process=emulator,at=0.5,duration=0.8     SIGSTOP, then SIGCONT
    kill:process=recorder,at=0.5                   SIGKILL
    interrupt:process=recorder,at=0.5              SIGINT (as Ctrl-C in its own terminal;
                                                 to the controller: the operator's stop)
    disconnect:process=emulator,at=0.5             SIGUSR1: the emulator cuts its Zenoh link
                                                 (a peer that vanishes, its process alive)

The run cannot kill its own controller and watch what follows: that row of docs/faults.md is shown
by a test that kills ``rcm-hil run`` from outside.
"""

import contextlib
import os
import signal
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Literal, get_args

from drivers.transport.faults import split_rule

ProcessFaultKind = Literal["stall", "pause", "kill", "interrupt", "disconnect"]
PROCESS_FAULT_KINDS: tuple[str, ...] = get_args(ProcessFaultKind)
_TARGETS = {
    "stall": ("controller",),
    "pause": ("emulator", "recorder"),
    "kill": ("emulator", "recorder"),
    "interrupt": ("controller", "emulator", "recorder"),
    "disconnect": ("emulator",),
}
_LASTING = ("stall", "pause")
_SIGNALS = {"kill": signal.SIGKILL, "interrupt": signal.SIGINT, "disconnect": signal.SIGUSR1}


@dataclass(frozen=True, slots=True)
class ProcessFault:
    """One process fault: its kind, the process (controller, emulator, recorder), its bench
    time (s) and, for the kinds that last, how long (wall s)."""

    kind: ProcessFaultKind
    process: str
    at: float = 0.0
    duration: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in PROCESS_FAULT_KINDS:
            raise ValueError(f"unknown process fault {self.kind!r}; one of {PROCESS_FAULT_KINDS}")
        if self.process not in _TARGETS[self.kind]:
            raise ValueError(
                f"{self.kind}: process={self.process!r}; one of {', '.join(_TARGETS[self.kind])}"
            )
        if not self.at >= 0.0:
            raise ValueError(f"{self.kind}: at={self.at} s must be ≥ 0")
        lasting = self.kind in _LASTING
        if lasting != (self.duration is not None) or (lasting and not self.duration > 0):
            raise ValueError(
                f"{self.kind}: duration={self.duration}: "
                + (
                    "a value above 0 s is required"
                    if lasting
                    else "only for a kind that lasts (stall, pause)"
                )
            )

    def describe(self) -> str:
        lasting = f" for {self.duration:g} s" if self.duration is not None else ""
        return f"{self.kind} of the {self.process}{lasting}"

    @classmethod
    def parse(cls, text: str) -> "ProcessFault":
        """:raises ValueError: naming the rule and what is wrong with it."""
        try:
            kind, texts = split_rule(text, _PARSERS)
            values = {key: _PARSERS[key](value) for key, value in texts.items()}
            if "process" not in values:
                raise ValueError("process= is required")
            return cls(kind, **values)  # type: ignore[arg-type]
        except ValueError as exc:
            raise ValueError(f"fault {text!r}: {exc}") from None


_PARSERS: dict[str, Callable[[str], object]] = {"process": str, "at": float, "duration": float}


class ProcessFaults:
    """Fires process faults as the control loop reaches their bench time (its per-cycle
    hook, called with the cycle's bench time in s)."""

    def __init__(
        self,
        faults: Sequence[ProcessFault],
        pids: Mapping[str, int],
        on_fired: Callable[[ProcessFault, float], None],
    ) -> None:
        missing = sorted({f.process for f in faults} - set(pids))
        if missing:
            raise ValueError(
                f"process faults for {', '.join(missing)}: no such process in this run"
            )
        self._due = sorted(faults, key=lambda f: f.at)
        self._pids = pids
        self._on_fired = on_fired
        self._paused: dict[int, threading.Timer] = {}

    def __call__(self, t: float) -> None:
        while self._due and self._due[0].at <= t:
            fault = self._due.pop(0)
            self._on_fired(fault, t)
            pid = self._pids[fault.process]
            if fault.kind == "stall":
                time.sleep(fault.duration or 0.0)  # the loop's thread: the heartbeat's goes on
            elif fault.kind == "pause":
                os.kill(pid, signal.SIGSTOP)
                resume = threading.Timer(fault.duration or 0.0, self._resume, (pid,))
                resume.daemon = True
                self._paused[pid] = resume
                resume.start()
            else:
                with contextlib.suppress(ProcessLookupError):  # gone already: nothing to do
                    os.kill(pid, _SIGNALS[fault.kind])

    def _resume(self, pid: int) -> None:
        self._paused.pop(pid, None)
        with contextlib.suppress(ProcessLookupError):  # gone meanwhile
            os.kill(pid, signal.SIGCONT)

    def close(self) -> None:
        """Resume what is still paused: a stopped child would not end when asked to."""
        for pid, timer in list(self._paused.items()):
            timer.cancel()
            self._resume(pid)
