"""Child processes of a run: started so that they can never outlive the supervisor."""

import ctypes
import os
import select
import signal
import subprocess
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Self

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


class AccountedPopen(subprocess.Popen):
    """A `Popen` that reaps its child with `os.wait4`, so the child's CPU time is kept.

    `Popen.poll` and `Popen.wait` reap with `waitpid`, which discards the resource usage: both
    are replaced here, and `send_signal` goes through `poll`, so every way of reaping keeps the
    account, also for code that holds only the process. Reap from one thread at a time.
    """

    def __init__(self, *args, **kwargs) -> None:
        self.cpu_seconds: float | None = None  # user + system over the child's life; None: running
        super().__init__(*args, **kwargs)

    def poll(self) -> int | None:
        if self.returncode is None:
            self._reap(os.WNOHANG)
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        """Wait for the child's exit, at most `timeout` s (`subprocess.TimeoutExpired`)."""
        if self.returncode is None and timeout is not None and not self.exits_within(timeout):
            raise subprocess.TimeoutExpired(self.args, timeout)
        if self.returncode is None:
            self._reap(0)
        return self.returncode

    def exits_within(self, timeout: float) -> bool:
        """Whether the child has exited or does within `timeout` s; it is not reaped, so any
        thread may ask."""
        if self.returncode is not None:
            return True
        # A pidfd turns readable when the child exits: a bounded wait without polling.
        pidfd = os.pidfd_open(self.pid)
        try:
            poller = select.poll()  # not select(): a busy process may hold fds beyond 1024
            poller.register(pidfd, select.POLLIN)
            return bool(poller.poll(max(timeout, 0.0) * 1e3))  # ms; negative: infinite
        finally:
            os.close(pidfd)

    def _reap(self, options: int) -> None:
        pid, status, usage = os.wait4(self.pid, options)
        if pid == self.pid:  # 0 with WNOHANG while the child runs
            self.returncode = os.waitstatus_to_exitcode(status)
            self.cpu_seconds = usage.ru_utime + usage.ru_stime


@dataclass
class Child:
    """A started child: its role, process and the file its output goes to."""

    role: str
    process: AccountedPopen
    log_path: Path

    @property
    def pid(self) -> int:
        return self.process.pid

    @property
    def cpu_seconds(self) -> float | None:
        """User + system CPU time the child used over its whole life, s; None until reaped
        (`alive` false, or after `stop`)."""
        return self.process.cpu_seconds

    def alive(self) -> bool:
        return self.process.poll() is None

    def last_words(self) -> str:
        """The last non-empty line of the child's log: its own error message when it failed
        (a one-line error, or the last line of a traceback), "" without a log."""
        try:
            text = self.log_path.read_text(encoding="utf-8", errors="replace")
        except OSError:
            return ""
        return next((line.strip() for line in reversed(text.splitlines()) if line.strip()), "")

    def failure(self, when: str) -> str:
        """One line: 'emulator process exited with status 2 <when>: <its last words> (log:
        PATH)'; a child killed by a signal said nothing about it, so nothing is quoted."""
        code = self.process.poll()
        said = self.last_words() if code is not None and code > 0 else ""
        quote = f": {said}" if said else ""
        log = f" (log: {self.log_path})" if self.log_path.exists() else ""
        return f"{self.role} process {describe_exit(code)} {when}{quote}{log}"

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

    def close(self) -> None:
        """SIGKILL the child if it still runs, and reap it (idempotent): a run that ends
        leaves no child behind, whatever stopped it."""
        self.stop(signal.SIGKILL, timeout=1.0)

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def spawn_rcm_hil(role: str, args: Sequence[str], log_path: Path, nice: int = 0) -> Child:
    """Start `rcm-hil <args>` with this interpreter as a child that dies with its parent,
    `nice` steps below the supervisor's CPU priority."""
    log_path.parent.mkdir(parents=True, exist_ok=True)

    def prepare() -> None:
        _die_with_parent()
        if nice:
            os.nice(nice)

    with log_path.open("wb") as log:
        process = AccountedPopen(
            [sys.executable, "-m", "rcm_hil.cli.main", *args],
            stdin=subprocess.DEVNULL,
            stdout=log,
            stderr=subprocess.STDOUT,
            preexec_fn=prepare,
            # Its own process group: a Ctrl-C at the terminal reaches the supervisor only, which
            # stops the drives first and then its children in order.
            process_group=0,
            env={**os.environ, "PYTHONUNBUFFERED": "1"},
        )
    return Child(role, process, log_path)
