"""Monte Carlo: seeded draws through the shared sample kernels (:mod:`polevault.uncertainty.ensemble`), streaming moments.

Every sample integrates RK4 on the same output-aligned step grid as the perturbation method, in the
polynomial lifted form of the same equations (the perturbation method runs the polar form; the two
discretisations differ by their truncation errors, ~dt^4).  Samples with a parameter the model rejects, and samples
whose integration fails, are excluded and counted by reason.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from ..model import integrate, kernels
from ..model.parameters import SPACE
from ..runtime import budget, validate
from ..runtime import progress as _progress
from . import moments
from .ensemble import (
    CHUNK,
    INVALID,
    compile_reduction,
    compiling_ahead,
    default_threads,
    failures,
    integrate_blocks,
    reduce_blocks,
    run_samples,
    step_grid,
    warn_before_study,
    warn_work,
)
from .mc_blocks import check_chunk_memory, chunk_blocks, reduce_range
from .study import CoreKeywords, DriverKeywords, Study, draw_range, study_of, valid_mask
from .study_keywords import SIGMA, received, takes_study

if TYPE_CHECKING:
    from typing import Unpack  # Python 3.11 (type checkers only: the package runs on 3.10)

    from distributed import Client


@takes_study()
def monte_carlo(
    sigma: float | Mapping[str, float] | Study = SIGMA,
    n: int = 3000,
    *,
    seed: int = 0,
    chunk: int = CHUNK,
    threads: int | None = None,
    client: Client | None = None,
    progress: bool | None = None,
    worker_timeout: float = 60.0,
    **study: Unpack[DriverKeywords],
) -> moments.Moments:
    """Monte Carlo moments of x(t), y(t) (and of the release outcomes in release mode).

    ``sigma`` may be a :class:`polevault.Study` (``pv.monte_carlo(study, n=3000)``), which fixes every
    study keyword; else ``sigma`` and the study keywords (below, as in every driver) describe the study.

    Parameters
    ----------
    n : int
        Number of samples (>= 2).  A run estimated to take more than a few minutes warns first
        (``RuntimeWarning`` with the estimate, see :mod:`polevault.runtime.budget`).
    seed : int
        Seed of the counter-based sample stream (:func:`polevault.uncertainty.streams.standard_normals`): sample i
        is a pure function of (seed, i), so the same seed gives identical moments for any ``chunk``
        (rounded to a multiple of 64), any thread count and in any process.  (Before the counter-based
        streams, a seed drew one sequential ``default_rng`` stream: the same seed now gives other samples.)
    chunk : int
        Samples drawn and integrated at once (rounded down to a multiple of 64, at least 64): the
        memory of a chunk, and on a cluster the samples of one task.
    threads : int, optional
        Worker threads, in [1, ``NUMBA_NUM_THREADS``] (default: Numba's ``NUMBA_NUM_THREADS`` setting,
        which defaults to the machine's cores).  Not used with ``client``.
    client : dask.distributed.Client, optional
        Run on a Dask cluster instead (``make extras EXTRAS=distributed`` in the checkout): one task per chunk,
        one core per Dask worker thread; the moments are bit-identical to the local run for any number
        of workers, threads per worker and ``chunk`` (see :mod:`polevault.uncertainty.distributed`).
    progress : bool, optional
        A progress bar on stderr: None (default) shows one when stderr is a terminal and the run lasts
        more than about two seconds, True always, False never (see :mod:`polevault.runtime.progress`).
    worker_timeout : float
        With ``client``: seconds to wait for a worker when its cluster has none (at the start, or after
        every worker died), default 60; it says so (``ClusterWarning``) after 2 s, then raises
        ``polevault.uncertainty.distributed.ClusterError``.  ``math.inf`` waits for ever.
    """
    keywords = received(monte_carlo, study)
    n = validate.integer("n", n, 2)
    chunk = validate.integer("chunk", chunk, 1)
    seed = validate.integer("seed", seed, 0)
    if threads is not None:
        threads = validate.integer("threads", threads, 1, default_threads())  # Numba's NUMBA_NUM_THREADS
    progress = _progress.check(progress)
    if client is not None:
        from . import distributed

        distributed.check_client(client)
        worker_timeout = distributed.check_worker_timeout(worker_timeout)
    with compiling_ahead(reduce_blocks, compile_reduction):
        # at a fine step the nominal takeoff solve is part of the run: estimated (and warned) before it
        estimated = client is None and warn_before_study(sigma, keywords, n, f"mc with {n} samples", threads)
        prob = study_of(sigma, **keywords)
    start = time.perf_counter()
    with _progress.bar(n, desc="mc", progress=progress) as advance:
        if client is None:
            count, mean, m2, status_counts = _run(prob, n, seed, chunk, threads, advance, estimated)
        else:
            count, mean, m2, status_counts = distributed.monte_carlo_moments(
                client, prob, n, seed, chunk, advance, worker_timeout
            )
    elapsed = time.perf_counter() - start
    return _result(prob, count, mean, m2, status_counts, elapsed, "mc", n)


def _run(prob: Study, n: int, seed, chunk: int, threads: int | None = None, advance=None, estimated=False):
    times, index = step_grid(prob)
    check_chunk_memory(prob, n, chunk)
    if not estimated:  # else warn_before_study has estimated the whole run, its nominal problem included
        warn_work(prob, index, n, f"mc with {n} samples", threads)
    merger = moments.Merger(moments.ValueLayout.of(prob).width)
    status_counts = np.zeros(INVALID + 1, dtype=np.int64)
    n_blocks = (n + moments.BLOCK - 1) // moments.BLOCK
    step = chunk_blocks(chunk)
    for b0 in range(0, n_blocks, step):
        b1 = min(n_blocks, b0 + step)
        counts, means, m2s, tally = reduce_range(prob, seed, n, times, index, b0, b1, threads)
        merger.push_blocks(counts, means, m2s)
        status_counts += tally
        if advance is not None:
            advance(min(n, b1 * moments.BLOCK) - b0 * moments.BLOCK)
    count, mean, m2 = merger.result()
    return count, mean, m2, status_counts


def _result(prob, count, mean, m2, status_counts, elapsed, method, n_requested) -> moments.Moments:
    reasons = failures(status_counts)
    n_failed = int(sum(reasons.values()))
    if n_failed:
        warnings.warn(
            f"{method}: {n_failed} of {n_requested} samples excluded ({reasons})", RuntimeWarning, stacklevel=3
        )
    if count < 2:
        raise ValueError(f"only {count} of {n_requested} samples succeeded ({reasons}); cannot form moments")
    var = m2 / (count - 1)
    std = np.sqrt(np.maximum(var, 0.0))
    se_mean = std / math.sqrt(count)
    se_std = std / math.sqrt(2.0 * (count - 1))
    return moments.ValueLayout.of(prob).moments(
        mean,
        std,
        se_mean=se_mean,
        se_std=se_std,
        method=method,
        mode=prob.mode,
        t=prob.t,
        n=int(count),
        n_failed=n_failed,
        elapsed_s=elapsed,
        problem=prob.describe(),
        failures=reasons,
        vaulter=prob.vaulter,
    )


@takes_study(without=("vaulter", "t", "mode"))
def release_samples(
    sigma: float | Mapping[str, float] = SIGMA, n: int = 3000, *, seed: int = 0, **study: Unpack[CoreKeywords]
) -> tuple[np.ndarray, dict]:
    """Per-sample release outcomes (n_ok, 6) in the order of ``kernels.RELEASE_NAMES``.

    The same draws as :func:`monte_carlo` with the same seed (and the same ``sigma`` or ``uncertain`` and
    ``correlation``).  Failed samples are left out and
    counted in the returned mapping reason -> count.  ``sigma`` is a spread here, not a Study.

    Parameters
    ----------
    n : int
        Number of samples (>= 2).
    seed : int
        Seed of the counter-based sample stream, as :func:`monte_carlo`'s.
    """
    keywords = received(release_samples, study)
    n = validate.integer("n", n, 2)
    seed = validate.integer("seed", seed, 0)
    with compiling_ahead(integrate_blocks):
        prob = Study(sigma, **keywords, t=[0.0], mode="release")
    times, index = step_grid(prob)
    budget.require_memory(
        n * (8 * (len(prob.index) + len(SPACE) + kernels.N_RELEASE) + 9) * 2,
        f"the release outcomes of {n} samples",
        "lower `n`",
    )
    warn_work(prob, index, n, f"release_samples with {n} samples")
    params = draw_range(prob, seed, 0, n)
    valid = valid_mask(params)
    values = np.zeros((n, moments.ValueLayout(0, True).width))  # no grid: the release outcomes only
    status = np.empty(n, dtype=np.int64)
    run_samples(params, valid, times, np.empty(0, dtype=np.int64), True, values, status)
    ok = status == integrate.RELEASED
    return values[ok], failures(np.bincount(status, minlength=INVALID + 1))
