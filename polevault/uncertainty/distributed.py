"""Ensembles on a Dask cluster, bit-identical to the local run: tasks over ranges of sample blocks.

Samples come in blocks of ``moments.BLOCK`` by global index, and sample i is a pure function of
(seed, i) (:mod:`polevault.uncertainty.streams`), so a task needs only its range of blocks to draw and integrate
its samples on any worker.  A task returns its range reduced to a few nodes of the block-index tree
(:func:`polevault.uncertainty.moments.tree_nodes`); the client pushes them, in block-index order, onto the same
binary-counter tree as the local run (:meth:`polevault.uncertainty.moments.Merger.push_node`).  The moments are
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
import math
import os
import re
import threading
import time
import uuid
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager, nullcontext
from typing import TypeVar

import numpy as np

from ..runtime import compile_ahead, environment, extras
from ..runtime.validate import show
from . import ensemble, mc_blocks, moments, study

#: what one range's work returns, handed to its consumer
_Part = TypeVar("_Part")

INSTALL = extras.install_line("distributed")  # a command that works as written
#: seconds to wait for a scheduler given by address before giving up
CONNECT_TIMEOUT = 10
#: seconds a local worker process busy in a task gets to stop after an interrupt before it is killed
STOP_TIMEOUT = 0.3
#: seconds the local cluster's scheduler and client get to close once its worker processes are stopped
CLOSE_TIMEOUT = 5
#: default seconds a run waits for a worker when its cluster has none (``worker_timeout``, ``--worker-timeout``)
WORKER_TIMEOUT = 60.0
#: seconds without a worker before a run says that it is waiting for one
NO_WORKER_NOTICE = 2.0
#: seconds between two looks at the cluster's workers while a run waits for its tasks
WATCH_INTERVAL = 0.5
#: the address schemes a scheduler is reached by (Dask's tcp and tls)
SCHEMES = ("tcp", "tls")
_LOCAL = re.compile(r"local(?::(\d+))?")
_WORKER_PROCESS = "Dask Worker process"  # the name a nanny gives its worker's multiprocessing.Process


def _scheduler_rule() -> str:
    return (
        f"local, local:N (1 <= N <= {_cores()} worker processes, the cores of this machine) or a scheduler "
        "address tcp://HOST:PORT or tls://HOST:PORT"
    )


def _cores() -> int:
    """The bound of ``local:N``: this machine's cores (a worker process per core runs one task at a time)."""
    return os.cpu_count() or 1


class ClusterError(RuntimeError):
    """A run on a Dask cluster could not finish: no workers, workers that died, a lost scheduler, workers
    without polevault.  Its message is one line naming the cause."""


class ClusterWarning(RuntimeWarning):
    """A run on a Dask cluster is waiting: the cluster has no workers."""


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
    work: Callable[..., _Part],
    ranges: Sequence[tuple[int, int]],
    consume: Callable[[int, int, _Part], None],
    *,
    args: tuple = (),
    name: str = "polevault",
    completed: Callable[[int, int], None] | None = None,
    window: int | None = None,
    vigil: Vigil | None = None,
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
    flight before it propagates.  ``vigil`` (:func:`guarded`) watches the workers meanwhile: a cluster
    left without workers for its ``worker_timeout`` cancels the tasks, and :func:`guarded` says why.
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
    waiting: dict[int, _Part] = {}
    next_range = 0

    def cancel() -> None:
        client.cancel([future for _, future in list(live.values())])

    try:
        with vigil.watching(cancel) if vigil is not None else nullcontext():
            for finished, (future, result) in enumerate(tasks, 1):
                i, _ = live.pop(future.key)
                if future.status != "finished":  # cancelled elsewhere: its "result" is the error, never data
                    raise (
                        result
                        if isinstance(result, BaseException)
                        else RuntimeError(f"task {future.key}: {future.status}")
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
        cancel()
        raise


@contextmanager
def guarded(client, worker_timeout: float = WORKER_TIMEOUT) -> Iterator[Vigil]:
    """A run on ``client``'s cluster: first waits for a worker (saying so after :data:`NO_WORKER_NOTICE`
    seconds, giving up after ``worker_timeout``), then yields the :class:`Vigil` to hand to
    :func:`map_block_ranges`; an error of the cluster's leaves as a one-line :class:`ClusterError`."""
    import asyncio

    vigil = Vigil(client, worker_timeout)
    try:
        vigil.wait()
        yield vigil
    except (Exception, asyncio.CancelledError) as err:  # not an interrupt: Ctrl-C stays Ctrl-C
        explained = vigil.explain(err)
        if explained is err:
            raise
        raise explained from None


def warm_worker() -> int:
    """Compile, or load from the Numba cache, the Monte Carlo kernels in this process; returns its pid.

    Run on every worker by :func:`monte_carlo_moments` before the tasks, so each worker process loads
    the kernels once up front (Numba keeps them for the process) instead of in its first task.
    """
    ensemble.compile_ensemble_kernel(ensemble.reduce_blocks)
    ensemble.compile_reduction()
    return os.getpid()


def warm_sobol_worker() -> int:
    """Compile, or load from the Numba cache, the kernels of a Monte Carlo Sobol task in this process (the
    sample kernel and the Saltelli block sums); returns its pid."""
    from . import sobol_estimators

    ensemble.compile_ensemble_kernel(ensemble.integrate_blocks)
    sobol_estimators.saltelli_blocks(np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1, 1)))
    return os.getpid()


def warm_sobol(client) -> None:
    """Warm every worker of ``client`` for Sobol tasks, compiling here first on a cold cache (the workers on
    this machine then load what it wrote instead of compiling at once, each into the same files)."""
    from . import sobol_estimators

    if compile_ahead.cache_is_cold(ensemble.integrate_blocks) or compile_ahead.cache_is_cold(
        sobol_estimators._block_kernel
    ):
        warm_sobol_worker()
    client.run(warm_sobol_worker)


def _mc_range(b0: int, b1: int, prob: study.Study, seed: int, n: int):
    """A Monte Carlo task: blocks ``b0`` to ``b1`` reduced to tree nodes, and their status counts."""
    times, index = ensemble.step_grid(prob)  # milliseconds: cheaper than shipping the grid with the task
    counts, means, m2s, tally = mc_blocks.reduce_range(prob, seed, n, times, index, b0, b1, threads=1)
    return moments.tree_nodes(counts, means, m2s, b0), tally


def monte_carlo_moments(
    client, prob: study.Study, n: int, seed: int, chunk: int, advance=None, worker_timeout: float = WORKER_TIMEOUT
):
    """(count, mean, M2, status counts) of ``n`` samples of ``seed`` on ``client``'s cluster, one task per
    chunk: what ``montecarlo._run`` computes locally, bit for bit.  ``advance(samples)`` follows the
    finished tasks; ``worker_timeout`` as :func:`guarded`."""
    with guarded(client, worker_timeout) as vigil:
        return _monte_carlo_moments(client, prob, n, seed, chunk, advance, vigil)


def _monte_carlo_moments(client, prob: study.Study, n: int, seed: int, chunk: int, advance, vigil: Vigil):
    times, index = ensemble.step_grid(prob)
    mc_blocks.check_chunk_memory(prob, n, chunk)  # what one task allocates on its worker
    cores = sum(client.nthreads().values())
    ensemble.warn_work(prob, index, n, f"mc with {n} samples", cores=cores or None)
    if compile_ahead.cache_is_cold(ensemble.reduce_blocks):
        warm_worker()  # here first: compiled once into the cache that workers on this machine then load
    client.run(warm_worker)
    merger = moments.Merger(moments.ValueLayout.of(prob).width)
    status_counts = np.zeros(ensemble.INVALID + 1, dtype=np.int64)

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
    ranges = block_ranges(n_blocks, mc_blocks.chunk_blocks(chunk))
    map_block_ranges(
        client, _mc_range, ranges, consume, args=(prob, seed, n), name="polevault-mc", completed=completed, vigil=vigil
    )
    count, mean, m2 = merger.result()
    return count, mean, m2, status_counts


def parse_scheduler(text: str, name: str = "scheduler") -> tuple[str, int | None]:
    """("local", N) for "local" (N = the machine's cores) or "local:N", (address, None) for an address
    "tcp://HOST:PORT" or "tls://HOST:PORT"; ``ValueError`` naming ``name`` otherwise.

    ``local:N`` starts N worker processes of one thread each, so N is at most the machine's cores
    (``os.cpu_count()``): more processes than cores only compete for them (and, started by the
    hundred, take the machine down).  To use more workers, start ``dask worker`` processes and give
    the scheduler's address.
    """
    from urllib.parse import urlsplit

    text = str(text).strip()
    local = _LOCAL.fullmatch(text)
    if local:
        workers = int(local.group(1)) if local.group(1) else _cores()
        if workers > _cores():
            raise ValueError(
                f"`{name}` local:N starts at most {_cores()} worker processes (one per core of this machine), "
                f"got {text!r}: for more workers start `dask worker` processes and give their scheduler's address"
            )
        if workers >= 1:
            return "local", workers
        raise ValueError(f"`{name}` must be {_scheduler_rule()}, got {text!r}")
    scheme = text.split("://", 1)[0] if "://" in text else None
    if scheme not in SCHEMES:
        raise ValueError(f"`{name}` must be {_scheduler_rule()}, got {text!r}")
    parts = urlsplit(text)
    try:
        port = parts.port  # ValueError: not a number, or outside 0-65535
    except ValueError:
        port = None
    if not parts.hostname or not port or parts.path or parts.query or parts.fragment or "@" in parts.netloc:
        raise ValueError(
            f"`{name}` must be an address {scheme}://HOST:PORT (a host and a port in 1-65535, nothing after "
            f"them), got {text!r}"
        )
    return text, None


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


def _check_tls(address: str, name: str) -> None:
    """``ValueError`` naming ``name`` when a tls:// address has no TLS certificates in Dask's configuration
    (Dask would fail with a TypeError about an ``ssl_context``)."""
    if not address.startswith("tls://"):
        return
    security = _dask().Security()
    if security.get_connection_args("client").get("ssl_context") is None:
        raise ValueError(
            f"`{name}` {address} is a TLS address, but Dask's configuration has no TLS certificates: set "
            "distributed.comm.tls.ca-file, .client.cert and .client.key (e.g. DASK_DISTRIBUTED__COMM__TLS__CA_FILE), "
            "or give the Python API a Client(address, security=...)"
        )


@contextmanager
def _quiet_logs() -> Iterator[None]:
    """Dask's own log records (a lost scheduler's reconnect attempts, with tracebacks) silenced: the run
    reports the cause in one line (:class:`ClusterError`)."""
    names = ["distributed"] + [n for n in logging.root.manager.loggerDict if n.startswith("distributed.")]
    loggers = [logging.getLogger(n) for n in names]  # Dask's configuration gives some their own levels
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for logger, level in zip(loggers, levels):
            logger.setLevel(level)


@contextmanager
def connect(
    scheduler: str,
    *,
    name: str = "scheduler",
    worker_timeout: float = WORKER_TIMEOUT,
    timeout_name: str = "worker_timeout",
) -> Iterator[object]:
    """A ``dask.distributed.Client`` for ``scheduler`` (see :func:`parse_scheduler`), closed afterwards.

    "local[:N]" starts a ``LocalCluster`` of N worker processes (N at most the machine's cores), one
    thread each, with ``NUMBA_NUM_THREADS=1`` and no dashboard, waits at most ``worker_timeout`` seconds
    for them to start (:class:`ClusterError` after), and stops them on every way out: the end of the
    block, an error, Ctrl-C or SIGTERM (busy worker processes are killed, not waited for).  An address
    connects to a running scheduler (``dask scheduler``), waiting at most :data:`CONNECT_TIMEOUT`
    seconds; Dask's log records are silenced meanwhile (errors reach the caller as one-line
    :class:`ClusterError`).
    """
    address, workers = parse_scheduler(scheduler, name)
    worker_timeout = check_worker_timeout(worker_timeout, timeout_name)
    distributed = _dask()
    if address != "local":
        _check_tls(address, name)
        _check_listening(address, name)
        with _quiet_logs(), distributed.Client(address, timeout=CONNECT_TIMEOUT) as client:
            yield client
        return
    import multiprocessing

    assert workers is not None  # parse_scheduler counts the workers of "local"
    before = {child.pid for child in multiprocessing.active_children() if child.pid is not None}  # started: all
    # no workers at first: the scheduler starts in a moment, then the worker processes start while this
    # thread polls (an interrupt is seen within a tenth of a second), and every way out stops them
    cluster = distributed.LocalCluster(
        n_workers=0,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        scheduler_kwargs={"dashboard_address": ":0"},  # its health and metrics pages: any free port
        silence_logs=logging.CRITICAL,  # a worker stopped by an interrupt is no error to show
        env={"NUMBA_NUM_THREADS": "1"},
    )
    client = None
    try:
        client = distributed.Client(cluster)
        cluster.scale(workers)
        Vigil(client, worker_timeout, timeout_name).wait(
            workers, f"the local cluster's {workers} worker processes", notice=False
        )
        yield client
    except BaseException:  # Ctrl-C, SIGTERM, an error: the tasks still running are of no use, do not wait for them
        _halt(cluster, before)
        raise
    finally:
        try:
            if client is not None:
                client.close(timeout=CLOSE_TIMEOUT)
            cluster.close(timeout=CLOSE_TIMEOUT)
        except Exception:  # noqa: S110 - a close that times out: the processes are stopped below
            pass
        finally:
            _kill_children(before)


def _halt(cluster, before: set[int]) -> None:
    """Stop the local cluster's worker processes now: its nannies told to close (no restart of a worker that
    exits), then every worker process started since ``before`` killed, started or still starting."""
    try:
        cluster.sync(_begin_closing, list(cluster.workers.values()), callback_timeout=STOP_TIMEOUT)
    except Exception:  # noqa: S110 - the processes are killed next in any case
        pass
    _kill_children(before, grace=STOP_TIMEOUT)


def _kill_children(before: set[int], grace: float = 0.0) -> None:
    """Kill the Dask worker processes that this process started since ``before`` (by pid; a nanny's
    ``multiprocessing`` child, not another of the caller's), after ``grace`` seconds for them to exit by
    themselves, and reap them."""
    import multiprocessing

    children = [
        child
        for child in multiprocessing.active_children()
        if child.pid not in before and child.name.startswith(_WORKER_PROCESS)
    ]
    deadline = time.monotonic() + grace
    for child in children:
        child.join(max(0.0, deadline - time.monotonic()))
    for child in children:
        if child.is_alive():
            child.kill()
    for child in children:
        child.join(CLOSE_TIMEOUT)


async def _begin_closing(nannies: list) -> None:
    """Start closing the local cluster's nannies (each first marks itself closing, so that none restarts its
    worker process when it is killed), waiting at most :data:`STOP_TIMEOUT` for them."""
    import asyncio

    closing = [asyncio.ensure_future(nanny.close(timeout=STOP_TIMEOUT)) for nanny in nannies]
    if closing:
        await asyncio.wait(closing, timeout=STOP_TIMEOUT)


def check_worker_timeout(value, name: str = "worker_timeout") -> float:
    """``value`` as seconds > 0 (``math.inf``: wait for a worker for ever); ``ValueError`` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"`{name}` must be a number of seconds > 0, got {show(value)}")
    seconds = float(value)
    if not seconds > 0:  # NaN too
        raise ValueError(f"`{name}` must be a number of seconds > 0, got {show(value)}")
    return seconds


def _address(client) -> str:
    try:
        return str(client.scheduler.address)
    except Exception:
        return "?"


class Vigil:
    """Watches a client's workers for a run: says when the cluster has no workers and is waiting for one
    (:class:`ClusterWarning` after :data:`NO_WORKER_NOTICE` seconds), gives up after ``worker_timeout``
    seconds without one (:class:`ClusterError`), and names the cause of a cluster's failure in one line
    (:meth:`explain`)."""

    def __init__(self, client, worker_timeout: float = WORKER_TIMEOUT, name: str = "worker_timeout"):
        self.client, self.timeout = client, check_worker_timeout(worker_timeout, name)
        self.name = "`worker_timeout` or `--worker-timeout`" if name == "worker_timeout" else f"`{name}`"
        self.error: ClusterError | None = None
        self._since: float | None = None  # when the cluster was first seen without enough workers
        self._warned = False

    def _look(self, needed: int, what: str, notice: bool = True) -> bool:
        """True when the cluster has ``needed`` workers; else the warning, or the error, when it is time."""
        try:
            have = len(self.client.nthreads())
        except Exception as err:  # the scheduler went away
            raise self.explain(err) from None
        if have >= needed:
            self._since = None
            return True
        now = time.monotonic()
        self._since = self._since if self._since is not None else now
        waited, where = now - self._since, _address(self.client)
        state = "no workers" if have == 0 and needed == 1 else f"{have} of {what}"
        if waited >= self.timeout:
            raise ClusterError(
                f"the Dask cluster at {where} has had {state} for {waited:.0f} s: gave up (start workers with "
                f"`dask worker {where}`, or wait longer: {self.name}, now {self.timeout:g} s)"
            )
        if notice and waited >= min(NO_WORKER_NOTICE, self.timeout / 2) and not self._warned:
            self._warned = True
            limit = f"at most {self.timeout:g} s" if math.isfinite(self.timeout) else "with no time limit"
            warnings.warn(
                f"the Dask cluster at {where} has {state}: waiting for {'one' if needed == 1 else 'them'}, {limit} "
                f"({self.name})",
                ClusterWarning,
                stacklevel=2,
            )
        return False

    def wait(self, needed: int = 1, what: str = "one worker", notice: bool = True) -> None:
        """Return once the cluster has ``needed`` workers, polling in this thread (an interrupt is seen at
        once); :class:`ClusterError` after ``worker_timeout`` seconds without them.  ``notice``: warn after
        :data:`NO_WORKER_NOTICE` seconds (not for worker processes that are starting here)."""
        while not self._look(needed, what, notice):
            time.sleep(0.1)

    @contextmanager
    def watching(self, cancel: Callable[[], None]) -> Iterator[None]:
        """Watch the workers from a thread while the block runs: after ``worker_timeout`` seconds without a
        worker, record the error and call ``cancel()`` (which makes the block's wait for its tasks end)."""
        stop = threading.Event()

        def watch() -> None:
            while not stop.wait(WATCH_INTERVAL):
                try:
                    self._look(1, "one worker")
                except ClusterError as err:
                    self.error = err
                    cancel()
                    return

        thread = threading.Thread(target=watch, name="polevault-vigil", daemon=True)
        thread.start()
        try:
            yield
        finally:
            stop.set()
            thread.join(CLOSE_TIMEOUT)  # a daemon: a look held up by a lost scheduler does not hold the run

    def explain(self, err: BaseException) -> BaseException:
        """A :class:`ClusterError` naming the cause of ``err`` when it is the cluster's (a task whose workers
        died, a lost scheduler, a worker without polevault, the give-up of :meth:`watching`), else ``err``."""
        distributed = _dask()
        if self.error is not None:
            return self.error
        if isinstance(err, ClusterError):
            return err
        if isinstance(err, distributed.KilledWorker):
            last = getattr(getattr(err, "last_worker", None), "address", None) or "?"
            deaths = int(getattr(err, "allowed_failures", 0)) + 1
            return ClusterError(
                f"the workers running task {err.task} died {deaths} time{'s' if deaths > 1 else ''} (the last: "
                f"{last}), so Dask gave up on it; a worker dies when it runs out of memory or is killed (see the "
                "workers' logs)"
            )
        if "No module named 'polevault" in str(err) or 'No module named "polevault' in str(err):
            return ClusterError(
                f"a worker of the Dask cluster at {_address(self.client)} cannot import polevault: install "
                f"polevault {_version()} on every worker (in the Python environment `dask worker` runs in)"
            )
        if getattr(self.client, "status", "running") in ("connecting", "closing", "closed"):
            return ClusterError(f"lost the Dask scheduler {_address(self.client)}: it went away during the run")
        return err


def _version() -> str:
    return environment.VERSION
