"""Child processes of a run: started so that they can never outlive the supervisor."""

import ctypes
import os
import signal
import subprocess
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

_PR_SET_PDEATHSIG = 1
_libc = ctypes.CDLL(None, use_errno=True)


def _die_with_parent() -> None:
    # Linux: the kernel sends SIGTERM to the child when the supervisor dies, even by SIGKILL,
    # so no emulator or recorder is ever left orphaned.
    _libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)


def describe_exit(returncode: int | None) -> str:
    """'running', 'exited with status 3' or 'killed by SIGKILL'."""
    if returncode is None:
        return "running"
    if returncode < 0:
        try:
            return f"killed by {signal.Signals(-returncode).name}"
        except ValueError:
            return f"killed by signal {-returncode}"
    return f"exited with status {returncode}"


@dataclass
class Child:
    """A started child: its role, process and the file its output goes to."""

    role: str
    process: subprocess.Popen
    log_path: Path

    @property
    def pid(self) -> int:
        return self.process.pid

    def alive(self) -> bool:
        return self.process.poll() is None

    def log_tail(self, lines: int = 15) -> str:
        try:
            text = self.log_path.read_text(encoding="utf-8", errors="replace")
        except OSError:
            return ""
        return "\n".join(text.splitlines()[-lines:])

    def failure(self, when: str) -> str:
        """'emulator process killed by SIGKILL <when>' and the last lines of its log."""
        tail = self.log_tail()
        detail = f"\n--- last lines of {self.log_path} ---\n{tail}" if tail else ""
        return f"{self.role} process {describe_exit(self.process.poll())} {when}{detail}"

    def stop(self, sig: signal.Signals = signal.SIGTERM, timeout: float = 5.0) -> int:
        """Ask the child to stop with `sig`, SIGKILL it after `timeout` s; its return code."""
        if self.alive():
            self.process.send_signal(sig)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        return self.process.returncode


def spawn_rcm_hil(role: str, args: Sequence[str], log_path: Path) -> Child:
    """Start `rcm-hil <args>` with this interpreter as a child that dies with its parent."""
    log_path.parent.mkdir(parents=True, exist_ok=True)
    with log_path.open("wb") as log:
        process = subprocess.Popen(
            [sys.executable, "-m", "rcm_hil.cli.main", *args],
            stdin=subprocess.DEVNULL,
            stdout=log,
            stderr=subprocess.STDOUT,
            preexec_fn=_die_with_parent,
            # Its own process group: a Ctrl-C at the terminal reaches the supervisor only, which
            # stops the drives first and then its children in order.
            process_group=0,
            env={**os.environ, "PYTHONUNBUFFERED": "1"},
        )
    return Child(role, process, log_path)
