"""Ensembles on a Dask cluster, bit-identical to the local run: tasks over ranges of sample blocks.

Samples come in blocks of ``moments.BLOCK`` by global index, and sample i is a pure function of
(seed, i) (:mod:`polevault.streams`), so a task needs only its range of blocks to draw and integrate
its samples on any worker.  A task returns its range reduced to a few nodes of the block-index tree
(:func:`polevault.moments.tree_nodes`); the client pushes them, in block-index order, onto the same
binary-counter tree as the local run (:meth:`polevault.moments.Merger.push_node`).  The moments are
therefore bit-identical (``np.array_equal``) to the local threaded run for any number of workers,
threads per worker and task size; a task that a lost worker never finished is recomputed by Dask
and merged once.

:func:`map_block_ranges` is the layer itself, for any per-range work and any in-order merge (Sobol's
Monte Carlo sums plug in as Monte Carlo's moments do); :func:`monte_carlo_moments` is Monte Carlo's
use of it, and :func:`connect` opens a client for ``local[:N]`` or a scheduler address (the CLI's
``--scheduler``).  Dask is optional (``make extras EXTRAS=distributed`` in the checkout); it is imported only here,
inside the functions.

A task integrates its samples on one thread: a Dask worker runs as many tasks at once as it has
threads (``dask worker --nthreads``, by default its cores), so each thread is one core.  The workers
of :func:`connect`'s local cluster get ``NUMBA_NUM_THREADS=1`` so that no Numba thread pool competes.
"""

from __future__ import annotations

import logging
import os
import re
import uuid
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager

import numpy as np

from . import moments, montecarlo, samples, stochastic
from .validate import show

INSTALL = __import__("polevault.extras").extras.install_line("distributed")  # a command that works as written
#: seconds to wait for a scheduler given by address before giving up
CONNECT_TIMEOUT = 10
#: seconds a local worker process busy in a task gets to stop after an interrupt before it is killed
STOP_TIMEOUT = 0.3
_LOCAL = re.compile(r"local(?::(\d+))?")
_SCHEDULER_RULE = "local, local:N (N >= 1 worker processes) or a scheduler address such as tcp://HOST:8786"


def _dask():
    try:
        import distributed
    except ImportError:
        raise ImportError(f"running on a Dask cluster needs dask.distributed: {INSTALL}") from None
    return distributed


def check_client(client) -> None:
    """``ValueError`` naming ``client`` unless it is a ``dask.distributed.Client`` (``ImportError`` with the
    install command when Dask is missing)."""
    distributed = _dask()
    if not isinstance(client, distributed.Client):
        raise ValueError(f"`client` must be a dask.distributed.Client, got {show(client)}")


class BlockRanges(Sequence):
    """Consecutive (b0, b1) ranges of ``task_blocks`` blocks covering blocks 0 to ``n_blocks``, computed on
    access: a huge run (its duration warned about) holds no list of every range."""

    def __init__(self, n_blocks: int, task_blocks: int):
        self._starts = range(0, n_blocks, task_blocks)
        self._n_blocks, self._task_blocks = n_blocks, task_blocks

    def __len__(self) -> int:
        return len(self._starts)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        b0 = self._starts[i]
        return (b0, min(self._n_blocks, b0 + self._task_blocks))


def block_ranges(n_blocks: int, task_blocks: int) -> BlockRanges:
    """Consecutive (b0, b1) ranges of ``task_blocks`` blocks covering blocks 0 to ``n_blocks``."""
    return BlockRanges(n_blocks, task_blocks)


def map_block_ranges(
    client,
    work: Callable,
    ranges: Sequence[tuple[int, int]],
    consume: Callable[[int, int, object], None],
    *,
    args: tuple = (),
    name: str = "polevault",
    completed: Callable[[int, int], None] | None = None,
    window: int | None = None,
) -> None:
    """Run ``work(b0, b1, *args)`` as one Dask task per range and hand each result, in range order, to
    ``consume(b0, b1, result)`` on the client.

    ``work`` must be a module-level function (workers import it) and a pure function of its arguments,
    so that a task recomputed after a lost worker returns the same result.  Results are consumed as
    soon as every range before them has been (the rest wait in memory), so ``consume`` sees the ranges
    in order whatever order the tasks finish in; ``completed(b0, b1)`` is called as each task finishes
    (a progress bar).  At most ``window`` tasks are in flight (default: two per worker thread, at least
    4, counted again after every ``window`` finished tasks, so workers that join are used), the next
    submitted as one finishes: the cluster holds a few tasks, not all of a long run, and an interrupt
    has little to cancel.  The task's exception, or an exception here (Ctrl-C), cancels the tasks in
    flight before it propagates.
    """
    distributed = _dask()
    run = uuid.uuid4().hex[:8]

    def width() -> int:
        return window or max(4, 2 * sum(client.nthreads().values()))

    flight = width()
    live: dict[str, tuple[int, object]] = {}  # key -> (range index, future) of the tasks in flight

    def submit(i: int):
        b0, b1 = ranges[i]
        future = client.submit(work, b0, b1, *args, key=f"{name}-{run}-{b0}-{b1}")
        live[future.key] = (i, future)
        return future

    submitted = min(flight, len(ranges))
    tasks = distributed.as_completed([submit(i) for i in range(submitted)], loop=client.loop, with_results=True)
    waiting: dict[int, object] = {}
    next_range = 0
    try:
        for finished, (future, result) in enumerate(tasks, 1):
            i, _ = live.pop(future.key)
            if future.status != "finished":  # cancelled elsewhere: its "result" is the error, never data
                raise (
                    result if isinstance(result, BaseException) else RuntimeError(f"task {future.key}: {future.status}")
                )
            waiting[i] = result
            if finished % flight == 0:
                flight = width()
            while submitted < len(ranges) and len(live) < flight:
                tasks.add(submit(submitted))
                submitted += 1
            if completed is not None:
                completed(*ranges[i])
            while next_range in waiting:
                consume(*ranges[next_range], waiting.pop(next_range))
                next_range += 1
    except BaseException:
        client.cancel([future for _, future in live.values()])
        raise


def warm_worker() -> int:
    """Compile, or load from the Numba cache, the Monte Carlo kernels in this process; returns its pid.

    Run on every worker by :func:`monte_carlo_moments` before the tasks, so each worker process loads
    the kernels once up front (Numba keeps them for the process) instead of in its first task.
    """
    samples.compile_ensemble_kernel(samples.reduce_blocks)
    samples.compile_reduction()
    return os.getpid()


def warm_sobol_worker() -> int:
    """Compile, or load from the Numba cache, the kernels of a Monte Carlo Sobol task in this process (the
    sample kernel and the Saltelli block sums); returns its pid."""
    from . import sobol_estimators

    samples.compile_ensemble_kernel(samples.integrate_blocks)
    sobol_estimators.saltelli_blocks(np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1, 1)))
    return os.getpid()


def warm_sobol(client) -> None:
    """Warm every worker of ``client`` for Sobol tasks, compiling here first on a cold cache (the workers on
    this machine then load what it wrote instead of compiling at once, each into the same files)."""
    from . import sobol_estimators

    if samples.cache_is_cold(samples.integrate_blocks) or samples.cache_is_cold(sobol_estimators._block_kernel):
        warm_sobol_worker()
    client.run(warm_sobol_worker)


def _mc_range(b0: int, b1: int, prob: stochastic.Study, seed: int, n: int):
    """A Monte Carlo task: blocks ``b0`` to ``b1`` reduced to tree nodes, and their status counts."""
    times, index = samples.step_grid(prob)  # milliseconds: cheaper than shipping the grid with the task
    counts, means, m2s, tally = montecarlo.reduce_range(prob, seed, n, times, index, b0, b1, threads=1)
    return moments.tree_nodes(counts, means, m2s, b0), tally


def monte_carlo_moments(client, prob: stochastic.Study, n: int, seed: int, chunk: int, advance=None):
    """(count, mean, M2, status counts) of ``n`` samples of ``seed`` on ``client``'s cluster, one task per
    chunk: what ``montecarlo._run`` computes locally, bit for bit.  ``advance(samples)`` follows the
    finished tasks."""
    times, index = samples.step_grid(prob)
    montecarlo.check_chunk_memory(prob, n, chunk)  # what one task allocates on its worker
    cores = sum(client.nthreads().values())
    samples.warn_work(prob, index, n, f"mc with {n} samples", cores=cores or None)
    if samples.cache_is_cold(samples.reduce_blocks):
        warm_worker()  # here first: compiled once into the cache that workers on this machine then load
    client.run(warm_worker)
    merger = moments.Merger(moments.ValueLayout.of(prob).width)
    status_counts = np.zeros(samples.INVALID + 1, dtype=np.int64)

    def consume(b0: int, b1: int, result) -> None:
        nonlocal status_counts
        nodes, tally = result
        for node in nodes:
            merger.push_node(*node)
        status_counts = status_counts + tally

    def completed(b0: int, b1: int) -> None:
        if advance is not None:
            advance(min(n, b1 * moments.BLOCK) - b0 * moments.BLOCK)

    n_blocks = (n + moments.BLOCK - 1) // moments.BLOCK
    ranges = block_ranges(n_blocks, montecarlo.chunk_blocks(chunk))
    map_block_ranges(client, _mc_range, ranges, consume, args=(prob, seed, n), name="polevault-mc", completed=completed)
    count, mean, m2 = merger.result()
    return count, mean, m2, status_counts


def parse_scheduler(text: str, name: str = "scheduler") -> tuple[str, int | None]:
    """("local", N) for "local" (N = the machine's cores) or "local:N", (address, None) for an address
    with a scheme ("tcp://HOST:PORT"); ``ValueError`` naming ``name`` otherwise."""
    text = str(text).strip()
    local = _LOCAL.fullmatch(text)
    if local:
        workers = int(local.group(1)) if local.group(1) else (os.cpu_count() or 1)
        if workers >= 1:
            return "local", workers
    elif re.fullmatch(r"[a-z][a-z0-9+.-]*://\S+", text):
        return text, None
    raise ValueError(f"`{name}` must be {_SCHEDULER_RULE}, got {text!r}")


def _check_listening(address: str, name: str) -> None:
    """``ConnectionError`` at once, naming ``name``, when a tcp:// address has no host or nothing listening
    (Dask retries a refused connection until its timeout); other schemes and slow networks are Dask's."""
    import socket
    from urllib.parse import urlsplit

    parts = urlsplit(address)
    if parts.scheme != "tcp" or not parts.hostname or parts.port is None:
        return
    try:
        socket.create_connection((parts.hostname, parts.port), timeout=CONNECT_TIMEOUT).close()
    except ConnectionRefusedError:
        raise ConnectionError(f"`{name}` {address}: nothing listens there (connection refused)") from None
    except socket.gaierror as err:
        raise ConnectionError(f"`{name}` {address}: unknown host ({err.strerror})") from None
    except OSError:  # a timeout or an unreachable network: Dask's own wait and message
        return


@contextmanager
def connect(scheduler: str, *, name: str = "scheduler") -> Iterator[object]:
    """A ``dask.distributed.Client`` for ``scheduler`` (see :func:`parse_scheduler`), closed afterwards.

    "local[:N]" starts a ``LocalCluster`` of N worker processes, one thread each, with
    ``NUMBA_NUM_THREADS=1`` and no dashboard, and closes it afterwards; an address connects to a running
    scheduler (``dask scheduler``), waiting at most :data:`CONNECT_TIMEOUT` seconds.
    """
    address, workers = parse_scheduler(scheduler, name)
    distributed = _dask()
    if address != "local":
        _check_listening(address, name)
        with distributed.Client(address, timeout=CONNECT_TIMEOUT) as client:
            yield client
        return
    # no workers at first: the scheduler starts in a moment, and an interrupt while the worker processes
    # start up (seconds) then reaches the block below, which closes them, instead of leaving them behind
    with (
        distributed.LocalCluster(
            n_workers=0,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            scheduler_kwargs={"dashboard_address": ":0"},  # its health and metrics pages: any free port
            silence_logs=logging.CRITICAL,  # a worker stopped by an interrupt is no error to show
            env={"NUMBA_NUM_THREADS": "1"},
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        try:
            cluster.scale(workers)
            client.wait_for_workers(workers)
            yield client
        except BaseException:  # Ctrl-C: the tasks still running are of no use, do not wait for them
            cluster.sync(_stop_workers, list(cluster.workers.values()))
            raise


async def _stop_workers(nannies: list) -> None:
    """Close the local cluster's worker processes, killing within :data:`STOP_TIMEOUT` those that are in a task."""
    import asyncio

    await asyncio.gather(*(nanny.close(timeout=STOP_TIMEOUT) for nanny in nannies), return_exceptions=True)
