"""Executors: where the batches of a campaign run, behind one interface.

:class:`Executor` yields the rows of each batch as it finishes (any order). Serial (this process,
the reference), a local process pool (the default; ``threads`` for a thread pool, the simulator
releases the GIL), Dask distributed and Ray (optional extras ``activeseat[dask]``,
``activeseat[ray]``). The task sent to the workers is the module-level
:func:`activeseat.campaign.runs.run_batch`, which pickles by reference.
"""

from __future__ import annotations

import os
from collections.abc import Iterator

from activeseat.campaign.runs import run_batch


class Executor:
    """Runs batches and yields their results as they finish (any order)."""

    name = "executor"

    def map_unordered(self, study: dict, batches: list[list[dict]]) -> Iterator[list[dict]]:
        raise NotImplementedError

    def close(self) -> None:
        pass


class SerialExecutor(Executor):
    """In this process, one batch after the other (the reference for bit-for-bit checks)."""

    name = "serial"

    def map_unordered(self, study, batches):
        for b in batches:
            yield run_batch(study, b)


class LocalExecutor(Executor):
    """A local process pool (``threads=True``: a thread pool; the simulator releases the GIL)."""

    def __init__(self, workers: int | None = None, threads: bool = False):
        from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

        self.workers = workers or os.cpu_count() or 1
        self.name = "threads" if threads else "local"
        if threads:
            self._pool = ThreadPoolExecutor(self.workers)
        else:
            import multiprocessing as mp

            self._pool = ProcessPoolExecutor(self.workers, mp_context=mp.get_context("spawn"))

    def map_unordered(self, study, batches):
        from concurrent.futures import as_completed

        futures = [self._pool.submit(run_batch, study, b) for b in batches]
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            for fut in futures:
                fut.cancel()

    def close(self):
        self._pool.shutdown(cancel_futures=True)


class DaskExecutor(Executor):
    """Dask distributed: a scheduler at ``address``, or a LocalCluster started here."""

    name = "dask"

    def __init__(self, address: str | None = None, workers: int | None = None):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise ValueError(
                "executor 'dask' needs dask distributed: pip install activeseat[dask]"
            ) from None
        self._cluster = None
        if address:
            self._client = Client(address)
        else:
            self._cluster = LocalCluster(
                n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True
            )
            self._client = Client(self._cluster)

    def map_unordered(self, study, batches):
        from distributed import as_completed

        futures = [self._client.submit(run_batch, study, b, pure=False) for b in batches]
        for fut in as_completed(futures):
            yield fut.result()

    def close(self):
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


class RayExecutor(Executor):
    """Ray: a cluster at ``address``, or a local ``ray.init`` started here."""

    name = "ray"

    def __init__(self, address: str | None = None, workers: int | None = None):
        try:
            import ray
        except ImportError:
            raise ValueError("executor 'ray' needs ray: pip install activeseat[ray]") from None
        self._ray = ray
        self._started = False
        if not ray.is_initialized():
            kw = {"address": address} if address else {"num_cpus": workers or os.cpu_count()}
            ray.init(include_dashboard=False, log_to_driver=False, **kw)
            self._started = True
        self._task = ray.remote(run_batch)

    def map_unordered(self, study, batches):
        pending = [self._task.remote(study, b) for b in batches]
        while pending:
            done, pending = self._ray.wait(pending, num_returns=1)
            yield self._ray.get(done[0])

    def close(self):
        if self._started:
            self._ray.shutdown()


def make_executor(name: str, address: str | None = None, workers: int | None = None) -> Executor:
    """``"serial"``, ``"local"`` (process pool), ``"threads"``, ``"dask"`` or ``"ray"``."""
    if name == "serial":
        return SerialExecutor()
    if name in ("local", "threads"):
        return LocalExecutor(workers, threads=name == "threads")
    if name == "dask":
        return DaskExecutor(address, workers)
    if name == "ray":
        return RayExecutor(address, workers)
    raise ValueError(f"executor '{name}' (must be serial, local, threads, dask or ray)")
