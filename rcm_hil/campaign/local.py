"""A campaign's runs in worker processes of this machine (the default): each run is one call
of :func:`rcm_hil.campaign.runner.execute` in a worker, which sends back its
:class:`RunResult`; ``on_done`` is called here with each result as it comes."""

import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed

from rcm_hil.campaign.runner import RunResult, execute
from rcm_hil.campaign.spec import RunPlan

OnDone = Callable[[RunResult], None]


def run_local(runs: Sequence[RunPlan], out_dir: str, in_process: bool, jobs: int,
              on_done: OnDone) -> list[RunResult]:
    """The runs in ``jobs`` worker processes of this machine; the results in run order.

    Workers are spawned, not forked: a fork would inherit this process's threads and Zenoh
    runtime half-copied."""
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=min(jobs, len(runs)), mp_context=context) as pool:
        futures = [pool.submit(execute, run, out_dir, in_process) for run in runs]
        results = []
        try:
            for future in as_completed(futures):
                result = future.result()
                on_done(result)
                results.append(result)
        except KeyboardInterrupt:
            # Ctrl-C reached the workers too (one process group): their runs stop as a run
            # does on Ctrl-C; the runs not started yet are not started.
            for future in futures:
                future.cancel()
            raise
    return sorted(results, key=lambda r: r.index)
