"""How far a replay's timeline drifts from the recorded one, at ``--rate 1``, on a recording
with gaps, against two baselines measured in the same run.

Records a 2 s lockstep run (``rcm-hil run --clock lockstep --duration 2``) unless ``--mcap``
names one, and cuts stretches out of its messages (bench time 0.4–0.7 s, 1.0–1.02 s and
1.3–1.5 s: a recording with gaps, where a replay sleeps long and must still land on time).
Each round replays it over Zenoh to a real ``rcm-hil record`` started as a user starts one
(nice 0; the recording protocol in full: handshake, metadata, batches, CAN bursts, end-of-run
records), once per pacing, interleaved (each first in turn):

- *precise* (``rcm_hil.replay.pacing.Pacer``, what ``rcm-hil replay`` uses): each send due at
  its time after the start, sleep until 50 µs before, then spin on the monotonic clock;
- *sleep-only* (baseline): the same due times after the start, ``time.sleep`` to each, no spin;
- *relative* (baseline): each send a sleep of its delta after the previous one (what drifts).

For every send: the cumulative difference (its send time − the replay's start) − (its
recorded ``log_time`` − the window's start). The recording's first instant (bench time 0: the
run's boot, about 400 bursts that took the run tens of ms, all at 0) goes out as fast as it
can and the timeline starts once it is out (``rcm_hil.replay.pacing``): printed apart, as the
time it took. Printed: per round p50, p99 and max of the difference over the sends after it,
in ms; the time the replay's puts spent blocked on the recorder (Zenoh congestion control
BLOCK: a replay waits for a slow subscriber rather than lose its messages, and the sends after
such a wait are late by it); the medians over the rounds; the ratios of the precise p99 to
each baseline's. Target: the precise p99 ≤ 2 ms.

Run: ``.venv/bin/python benchmarks/replay.py [--rounds 3] [--mcap RUN.mcap]`` (loopback only).
"""

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from lockstep_run import lockstep_run

from drivers.transport.zenoh_session import endpoint_is_live, open_session
from rcm_hil.replay.pacing import Pacer
from rcm_hil.replay.schedule import build_schedule
from rcm_hil.replay.source import Recording, read_recording
from rcm_hil.replay.zenoh_replay import ZenohReplay

ROOT = Path(__file__).resolve().parents[1]
GAPS = ((0.4, 0.7), (1.0, 1.02), (1.3, 1.5))  # s of bench time without a message
TARGET_P99_MS = 2.0
PATHS = ("precise", "sleep-only", "relative")
BLOCKED_NS = 1_000_000  # a put that took longer waited for the subscriber (BLOCK)
_NS_PER_S = 1_000_000_000


class RelativePacer:
    """The baseline that drifts: each wait sleeps the delta to the previous due time."""

    def __init__(self, start: int) -> None:
        self.start = start
        self._previous = 0

    def restart(self, due: int) -> "RelativePacer":
        self.start, self._previous = time.monotonic_ns() - due, due
        return self

    def at(self, due: int) -> int:
        return self.start + due

    def wait(self, due: int) -> int:
        delta = due - self._previous
        self._previous = due
        if delta > 0:
            time.sleep(delta / _NS_PER_S)
        return time.monotonic_ns()


def pacer_for(path: str) -> Callable[[], object]:
    if path == "precise":
        return lambda: Pacer(time.monotonic_ns(), 1.0)
    if path == "sleep-only":
        return lambda: Pacer(time.monotonic_ns(), 1.0, spin=0)
    return lambda: RelativePacer(time.monotonic_ns())


def record_run(directory: Path) -> Path:
    out = directory / "replay.mcap"
    print("recording 2 s of lockstep bench time …", flush=True)
    subprocess.run(
        lockstep_run(out, 2),
        check=True,
        capture_output=True,
        cwd=ROOT,
        timeout=600,
    )
    return out


def with_gaps(recording: Recording) -> list:
    def in_gap(bench: float) -> bool:
        return any(low <= bench < high for low, high in GAPS)

    return [
        m for m in recording.messages if not in_gap((m.log_time - recording.start_ns) / _NS_PER_S)
    ]


def replay_round(
    recording: Recording, messages: list, path: str, directory: Path, name: str
) -> tuple[np.ndarray, str]:
    """One replay to a fresh recorder: every send's drift (ns), and the recorder's last line."""
    endpoint = f"unixsock-stream/{directory}/{name}.sock"
    recorder = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "rcm_hil.cli.main",
            "record",
            "--listen",
            "--endpoint",
            endpoint,
            "--run-id",
            recording.run_id,
            "--out",
            str(directory / f"{name}.mcap"),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        stdin=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 20
        while not endpoint_is_live(endpoint):
            if time.monotonic() > deadline or recorder.poll() is not None:
                raise RuntimeError(f"recorder did not listen: {recorder.communicate()}")
            time.sleep(0.05)
        schedule = build_schedule(messages, recording.start_ns, period=recording.period)
        session = open_session(connect=[endpoint], mode="client")
        drifts: list[tuple[int, int, int]] = []
        try:
            replay = ZenohReplay(session, recording.run_id, recording, schedule)
            replay.wait_subscribed(20.0)
            replay.publish_metadata()
            pacer = pacer_for(path)()
            replay.play(
                pacer,
                lambda: False,
                lambda due, late, at: drifts.append((due, late, time.monotonic_ns() - at)),
            )
            replay.publish_ends(schedule.duration / _NS_PER_S)
            replay.close()
        finally:
            session.close()
        stdout, stderr = recorder.communicate(timeout=30)
    finally:
        recorder.kill()
        recorder.wait()
    return np.array(drifts, dtype=float), (stdout.strip().splitlines() or [stderr])[-1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.partition("\n")[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--mcap", type=Path, help="a recording to replay instead of a new one")
    args = parser.parse_args()
    directory = Path(tempfile.mkdtemp(dir="/tmp", prefix="rcm-replay-"))
    p50: dict[str, list[float]] = {path: [] for path in PATHS}
    p99: dict[str, list[float]] = {path: [] for path in PATHS}
    worst: dict[str, list[float]] = {path: [] for path in PATHS}
    boot: dict[str, list[float]] = {path: [] for path in PATHS}
    blocked: dict[str, list[float]] = {path: [] for path in PATHS}
    try:
        recording = read_recording(args.mcap or record_run(directory))
        messages = with_gaps(recording)
        gaps = ", ".join(f"{low:g}–{high:g} s" for low, high in GAPS)
        print(
            f"{recording.path}: {len(messages)} of {len(recording.messages)} messages kept "
            f"(gaps {gaps})",
            flush=True,
        )
        for n in range(args.rounds):
            # each path first in turn: the first replay after the previous round's recorder
            # (still writing its file) measured worse whichever path it was
            for path in PATHS[n % len(PATHS) :] + PATHS[: n % len(PATHS)]:
                drift, recorded = replay_round(recording, messages, path, directory, f"r{n}-{path}")
                instant = drift[:, 0] == drift[0, 0]
                ms = drift[~instant, 1] / 1e6
                p50[path].append(float(np.percentile(ms, 50)))
                p99[path].append(float(np.percentile(ms, 99)))
                worst[path].append(float(ms.max()))
                boot[path].append(float(drift[instant, 1].max() / 1e6))
                puts = drift[:, 2]
                blocked[path].append(float(puts[puts > BLOCKED_NS].sum() / 1e6))
                print(
                    f"round {n} {path:10s}: first instant {int(instant.sum())} sends out in "
                    f"{boot[path][-1]:6.2f} ms; then {len(ms)} sends, drift p50 "
                    f"{p50[path][-1]:7.3f} ms, p99 {p99[path][-1]:7.3f} ms, max "
                    f"{worst[path][-1]:7.3f} ms; puts blocked {blocked[path][-1]:6.1f} ms; "
                    f"{recorded}",
                    flush=True,
                )
    finally:
        shutil.rmtree(directory, ignore_errors=True)
    median = statistics.median
    print(
        f"\n{'pacing':<12}{'p50 ms':>9}{'p99 ms':>9}{'max ms':>9}{'boot ms':>9}"
        f"{'blocked ms':>12}   (medians of {args.rounds} rounds)"
    )
    for path in PATHS:
        print(
            f"{path:<12}{median(p50[path]):>9.3f}{median(p99[path]):>9.3f}"
            f"{median(worst[path]):>9.3f}{median(boot[path]):>9.2f}"
            f"{median(blocked[path]):>12.1f}"
        )
    for baseline in PATHS[1:]:
        ratio = median(a / b for a, b in zip(p99["precise"], p99[baseline], strict=True))
        print(f"ratio p99 precise / {baseline}: {ratio:.3f}")
    print(
        f"load average (1 min) at the end: {os.getloadavg()[0]:.1f} on {os.cpu_count()} "
        f"cores (the machine is shared: a stall of the replay's process is a late send)"
    )
    verdict = "met" if median(p99["precise"]) <= TARGET_P99_MS else "MISSED"
    print(f"target: precise p99 ≤ {TARGET_P99_MS:g} ms: {median(p99['precise']):.3f} ms {verdict}")


if __name__ == "__main__":
    main()
