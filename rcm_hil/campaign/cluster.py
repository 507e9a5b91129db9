"""A campaign's runs on the workers of a Dask ``distributed`` scheduler (``--cluster
ADDRESS``): each run is one task, a call of :func:`rcm_hil.campaign.runner.execute` in a
worker process, which sends back its :class:`RunResult` (metrics and analysis, not the MCAP:
it stays in the run's folder on the worker's machine); ``on_done`` is called here with each
result as it comes. distributed is imported only when a campaign goes to a cluster (the
``cluster`` extra)."""

import re
from collections.abc import Sequence

from rcm_hil.campaign.local import Interrupted, OnDone
from rcm_hil.campaign.runner import RunResult, execute
from rcm_hil.campaign.spec import RunPlan

#: What a Dask scheduler address looks like: a comm scheme, a host, a port.
_ADDRESS = re.compile(r"(tcp|tls|ws|wss|ucx)://[^\s/:]+:\d{1,5}")
CONNECT_TIMEOUT_S = 10.0  # for the scheduler to answer the client


def address_problem(address: str) -> str | None:
    """Why ``address`` cannot be a Dask scheduler's (e.g. ``tcp://127.0.0.1:8786``), or None."""
    if _ADDRESS.fullmatch(address) is None:
        return (
            f"{address!r} is not a scheduler address (SCHEME://HOST:PORT, e.g. "
            f"tcp://127.0.0.1:8786)"
        )
    return None


def run_cluster(
    runs: Sequence[RunPlan], out_dir: str, in_process: bool, address: str, on_done: OnDone
) -> list[RunResult]:
    """The runs on the workers of the Dask scheduler at ``address`` (e.g.
    ``tcp://127.0.0.1:8786``); the results in run order. Each task is one run, not retried
    elsewhere (``retries=0``), and not cached (``pure=False``: the same plan twice is two runs).

    :raises Interrupted: Ctrl-C: the runs not started are cancelled; one under way on a worker
        (not this terminal's process) runs to its end there, unreported."""
    from distributed import Client
    from distributed import as_completed as completed

    try:
        client = Client(address, timeout=CONNECT_TIMEOUT_S)
    except OSError as exc:  # nobody answers there (distributed's TimeoutError is an OSError)
        raise ConnectionError(
            f"no Dask scheduler answers at {address} within {CONNECT_TIMEOUT_S:g} s ({exc})"
        ) from None
    with client:
        futures = [
            client.submit(execute, run, out_dir, in_process, pure=False, retries=0) for run in runs
        ]
        results = []
        try:
            for future in completed(futures):
                result = future.result()
                on_done(result)
                results.append(result)
        except KeyboardInterrupt:
            client.cancel(futures)
            raise Interrupted(sorted(results, key=lambda r: r.index)) from None
    return sorted(results, key=lambda r: r.index)
