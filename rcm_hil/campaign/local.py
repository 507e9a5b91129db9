"""A campaign's runs in worker processes of this machine (the default): each run is one call
of :func:`rcm_hil.campaign.runner.execute` in a worker, which sends back its
:class:`RunResult`; ``on_done`` is called here with each result as it comes.

Ctrl-C (SIGINT to the whole process group) starts no further run: the workers ignore it
between runs, a full-bench run stops at once as `rcm-hil run` does on Ctrl-C (its own
handler), an in-process run (seconds) finishes; then :class:`Interrupted` carries what was
done."""

import multiprocessing
import signal
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait

from rcm_hil.campaign.runner import RunResult, execute
from rcm_hil.campaign.spec import RunPlan

OnDone = Callable[[RunResult], None]


class Interrupted(Exception):
    """Ctrl-C stopped the campaign; ``results``: the runs that were done, in run order."""

    def __init__(self, results: list[RunResult]) -> None:
        super().__init__(f"interrupted after {len(results)} runs")
        self.results = results


def _ignore_interrupt() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def run_local(
    runs: Sequence[RunPlan], out_dir: str, in_process: bool, jobs: int, on_done: OnDone
) -> list[RunResult]:
    """The runs in ``jobs`` worker processes of this machine; the results in run order.

    Workers are spawned, not forked: a fork would inherit this process's threads and Zenoh
    runtime half-copied. A run is handed to a worker only when one is free, so that nothing
    waits in the pool's queue that Ctrl-C would still start.

    :raises Interrupted: Ctrl-C, once the runs under way have ended."""
    context = multiprocessing.get_context("spawn")
    workers = min(jobs, len(runs))
    results: list[RunResult] = []
    with ProcessPoolExecutor(
        max_workers=workers, mp_context=context, initializer=_ignore_interrupt
    ) as pool:
        waiting: Iterator[RunPlan] = iter(runs)
        running: set[Future[RunResult]] = set()

        def start_next() -> None:
            run = next(waiting, None)
            if run is not None:
                running.add(pool.submit(execute, run, out_dir, in_process))

        try:
            for _ in range(workers):
                start_next()
            while running:
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                for future in done:
                    running.discard(future)
                    result = future.result()
                    on_done(result)
                    results.append(result)
                    start_next()
        except KeyboardInterrupt:
            for future in list(running):
                try:
                    results.append(future.result())
                except KeyboardInterrupt:
                    continue  # a second Ctrl-C: leave the rest to the pool's shutdown
            raise Interrupted(sorted(results, key=lambda r: r.index)) from None
    return sorted(results, key=lambda r: r.index)
