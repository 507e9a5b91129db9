"""Loading a run into numpy arrays against the bare mcap reader, on the same recording.

Records a 60 s lockstep run (``rcm-hil run --clock lockstep --duration 60``) unless ``--mcap``
names one, then over ``--rounds`` rounds, interleaved, each path in a fresh interpreter:

- *bare* (the baseline): ``make_reader(f).iter_messages(topics=["/controller/state"])``,
  counting the messages, decoding nothing: the floor of reading that topic with mcap;
- *loader*: ``load_run(path, topics=["/controller/state"])``, every field of every message
  decoded into arrays (t, seq, N×3 vectors …).

Each child times its reading only (after its imports) and reports messages/s. Nothing is
cached: the loader writes no file, and both read the same file from the same (warm) page cache
(an untimed first read warms it). Printed: both rates per round, their medians and the median of
the rounds' ratios loader/bare; target ≥ 0.5. As information, the whole file (every topic) too.

Run: ``.venv/bin/python benchmarks/load.py [--rounds 5] [--mcap RUN.mcap]``.
"""

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from lockstep_run import lockstep_run

from rcm_hil.telemetry import keys

TOPIC = keys.CONTROLLER_STATE.channel
TARGET = 0.5
CHILD_FLAG = "--child"
ROOT = Path(__file__).resolve().parents[1]


def child(path: str, how: str) -> None:
    """Read ``path`` the way ``how`` says and print the count and the seconds it took."""
    if how == "bare":
        from mcap.reader import make_reader

        start = time.perf_counter()
        with open(path, "rb") as stream:
            count = sum(1 for _ in make_reader(stream).iter_messages(topics=[TOPIC]))
    else:
        from rcm_hil.recording.loader import load_run

        start = time.perf_counter()
        run = load_run(path, topics=None if how == "whole" else [TOPIC])
        count = len(run[TOPIC]) if how == "loader" else sum(map(len, run.topics.values()))
    print(json.dumps({"messages": count, "seconds": time.perf_counter() - start}))


def measure(path: Path, how: str) -> dict:
    result = subprocess.run(
        [sys.executable, __file__, CHILD_FLAG, how, str(path)],
        capture_output=True,
        text=True,
        check=True,
        timeout=600,
    )
    return json.loads(result.stdout)


def record(directory: Path, seconds: float) -> Path:
    out = directory / "load.mcap"
    print(f"recording {seconds:g} s of lockstep bench time …", flush=True)
    subprocess.run(
        lockstep_run(out, seconds),
        check=True,
        capture_output=True,
        cwd=ROOT,
        timeout=1200,
    )
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--seconds", type=float, default=60.0, help="bench time to record, s")
    parser.add_argument("--mcap", type=Path, help="a recording to read instead of a new one")
    args = parser.parse_args()
    directory = Path(tempfile.mkdtemp(prefix="rcm-load-"))
    try:
        path = args.mcap or record(directory, args.seconds)
        size = path.stat().st_size
        path.read_bytes()  # the page cache, warm for both paths alike
        print(f"{path}: {size / 1e6:.1f} MB")
        rates: dict[str, list[float]] = {"bare": [], "loader": []}
        ratios = []
        for n in range(args.rounds):
            found = {
                how: measure(path, how)
                for how in (("bare", "loader") if n % 2 == 0 else ("loader", "bare"))
            }
            assert found["bare"]["messages"] == found["loader"]["messages"], found
            for how, result in found.items():
                rates[how].append(result["messages"] / result["seconds"])
            ratios.append(rates["loader"][-1] / rates["bare"][-1])
            print(
                f"round {n + 1}: {found['bare']['messages']} messages on {TOPIC}: bare "
                f"{rates['bare'][-1]:,.0f}/s, loader {rates['loader'][-1]:,.0f}/s, ratio "
                f"{ratios[-1]:.2f}",
                flush=True,
            )
        ratio = statistics.median(ratios)
        print(
            f"median: bare mcap iteration {statistics.median(rates['bare']):,.0f} messages/s, "
            f"loader into arrays {statistics.median(rates['loader']):,.0f} messages/s"
        )
        print(
            f"ratio loader / bare: {ratio:.2f} (target >= {TARGET}: "
            f"{'met' if ratio >= TARGET else 'NOT MET'})"
        )
        whole = measure(path, "whole")
        print(
            f"whole file, every topic into arrays: {whole['messages']:,} messages in "
            f"{whole['seconds']:.2f} s"
        )
    finally:
        shutil.rmtree(directory, ignore_errors=True)


if __name__ == "__main__":
    if sys.argv[1:2] == [CHILD_FLAG]:
        child(sys.argv[3], sys.argv[2])
    else:
        main()
