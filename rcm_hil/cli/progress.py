"""A progress bar on stderr while a run goes, only where stderr is a terminal."""

import sys
import time


class ProgressBar:
    """Callable with the bench time reached (s); redraws at most every 0.2 s."""

    WIDTH = 30

    def __init__(self, total: float, stream=sys.stderr) -> None:
        self.total = max(total, 1e-9)
        self.stream = stream
        self.enabled = stream.isatty()
        self._last = 0.0
        self._start = time.monotonic()

    def __enter__(self) -> "ProgressBar":
        return self

    def __call__(self, bench_time: float) -> None:
        now = time.monotonic()
        if not self.enabled or now - self._last < 0.2:
            return
        self._last = now
        done = min(1.0, bench_time / self.total)
        filled = round(done * self.WIDTH)
        speed = bench_time / max(now - self._start, 1e-9)
        self.stream.write(
            f"\r[{'#' * filled}{'.' * (self.WIDTH - filled)}] "
            f"{bench_time:6.2f}/{self.total:.2f} s bench  {speed:4.2f}x"
        )
        self.stream.flush()

    def __exit__(self, *exc: object) -> None:
        if self.enabled:
            self.stream.write("\r" + " " * (self.WIDTH + 40) + "\r")
            self.stream.flush()
