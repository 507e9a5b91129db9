"""`rcm-hil campaign configs/campaigns/paper.yaml` in its four ways, wall times against the
full bench with one job measured in the same run (the machine is shared: only the ratios
mean much): full bench --jobs 1 (baseline) and --jobs 2, in process --jobs 1 and --jobs 2,
and the speed-up of --jobs 2 over --jobs 1 in process. Each way's table must be the
baseline's (lockstep: the same runs give the same values).
Run: .venv/bin/python benchmarks/campaign.py [--duration S]  (default: the file's)
"""

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PAPER = Path(__file__).resolve().parents[1] / "configs" / "campaigns" / "paper.yaml"
WAYS = {
    "full bench, 1 job": ["--jobs", "1"],
    "full bench, 2 jobs": ["--jobs", "2"],
    "in process, 1 job": ["--in-process", "--jobs", "1"],
    "in process, 2 jobs": ["--in-process", "--jobs", "2"],
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, help="bench time of every run, s")
    args = parser.parse_args()
    extra = [] if args.duration is None else ["--duration", repr(args.duration)]
    walls: dict[str, float] = {}
    tables: dict[str, str] = {}
    with tempfile.TemporaryDirectory(prefix="rcm-campaign-") as folder:
        for name, options in WAYS.items():
            out = Path(folder) / name.replace(" ", "_").replace(",", "")
            start = time.monotonic()
            done = subprocess.run(
                [
                    sys.executable,
                    "-m",
                    "rcm_hil.cli.main",
                    "campaign",
                    str(PAPER),
                    "--out",
                    str(out),
                    *options,
                    *extra,
                ],
                capture_output=True,
                text=True,
                stdin=subprocess.DEVNULL,
            )
            walls[name] = time.monotonic() - start
            if done.returncode != 0:
                sys.exit(f"{name}: exit {done.returncode}\n{done.stdout}{done.stderr}")
            tables[name] = (out / "report.txt").read_text()
    baseline = walls["full bench, 1 job"]
    for name, wall in walls.items():
        same = "same table" if tables[name] == tables["full bench, 1 job"] else "TABLE DIFFERS"
        print(
            f"{name:<20} {wall:7.1f} s wall   {baseline / wall:5.2f}× the full bench's "
            f"1 job   {same}"
        )
    speed_up = walls["in process, 1 job"] / walls["in process, 2 jobs"]
    print(f"in process: --jobs 2 is {speed_up:.2f}× --jobs 1")
    print()
    print(tables["full bench, 1 job"])


if __name__ == "__main__":
    main()
