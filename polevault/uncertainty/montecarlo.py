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
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numba
import numpy as np

from ..model import integrate, kernels
from ..model.parameters import SPACE
from ..runtime import budget, validate
from ..runtime import progress as _progress
from . import moments, study
from .ensemble import (
    INVALID,
    compile_reduction,
    compiling_ahead,
    failures,
    integrate_blocks,
    reduce_blocks,
    run_samples,
    step_grid,
    warn_before_study,
    warn_work,
)
from .mc_blocks import check_chunk_memory, chunk_blocks, reduce_range
from .study import DT, EPS, MODE, NONE, RANDOM, SIGMA, THETA0

if TYPE_CHECKING:
    from ..athlete.vaulter import Vaulter

CHUNK = 1 << 15  # samples drawn and integrated per chunk (a multiple of moments.BLOCK)


def monte_carlo(
    sigma=SIGMA,
    n: int = 3000,
    *,
    uncertain=NONE,
    correlation=NONE,
    vaulter: Vaulter | None = NONE,
    eps: float = EPS,
    theta0: float = THETA0,
    vartheta0: float | None = NONE,
    random: Sequence[str] = RANDOM,
    t=NONE,
    mode: str = MODE,
    dt: float = DT,
    seed: int = 0,
    chunk: int = CHUNK,
    threads: int | None = None,
    client=None,
    progress: bool | None = None,
    worker_timeout: float = 60.0,
) -> moments.Moments:
    """Monte Carlo moments of x(t), y(t) (and of the release outcomes in release mode).

    Parameters
    ----------
    sigma : float, mapping or Study
        A :class:`polevault.Study` (``pv.monte_carlo(study, n=3000)``), which fixes every study keyword
        below (eps, theta0, vartheta0, random, t, mode, dt: giving one with it raises ``ValueError``);
        else the relative standard deviation of every random parameter, or name -> value; in [0, 0.5),
        and the keywords (defaults as :class:`polevault.Study`) describe the study.  The same
        rule holds in every method (Monte Carlo, perturbation, collocation): a parameter whose Gaussian
        puts more than ``stochastic.P_OUTSIDE_MAX`` (5 %) of its probability outside the model's domain
        (``stochastic.SAMPLE_DOMAIN``: eps in (0, 1), vartheta0 > 0, theta0 in (0, pi/2)) raises
        ``ValueError``; more than ``stochastic.P_OUTSIDE_WARN`` (1e-6) warns (``RuntimeWarning``).
        sigma = 0 gives exactly the nominal trajectory with std exactly 0.
    uncertain : mapping, optional
        Instead of ``sigma``: name -> distribution of each random parameter (``polevault.Normal(cv)``,
        ``LogNormal(cv)``, ``Uniform(cv)`` or ``Uniform(low=, high=)``, ``TruncatedNormal(cv, low, high)``,
        or a text form such as ``"lognormal:0.1"``; mean = the nominal value); its names are the random
        parameters (docs/distributions.md).
    correlation : array_like, optional
        Correlation matrix of the random parameters (in the order eps, vartheta0, theta0 of those that
        are random), a Gaussian copula; symmetric positive definite with a unit diagonal.
    vaulter : Vaulter, optional
        An athlete (:class:`polevault.Vaulter`; an unknown speed, plant angle or stiffness is solved first:
        the ideal takeoff) whose eps, theta0 and vartheta0 are the nominal vault, as the command line's
        ``--preset``/``--mass ...`` options give it; eps, theta0, vartheta0 must then be left out.  The
        result keeps it (``Moments.vaulter``): ``to_physical()`` converts for it.  Its numbers stay in the
        model's units, as every result's.
    n : int
        Number of samples (>= 2).  A run estimated to take more than a few minutes warns first
        (``RuntimeWarning`` with the estimate, see :mod:`polevault.runtime.budget`).
    eps, theta0, vartheta0 : float
        Nominal parameters, in their domain: eps in [1e-3, 1), vartheta0 in (0, 10], theta0 in
        (0, pi/2) (see :data:`polevault.model.parameters.SPACE`); ``vartheta0=None`` (the default) is the ideal
        takeoff speed; eps defaults to 0.1 and theta0 to pi/6.
    random : sequence of {"eps", "vartheta0", "theta0"}
        The random parameters (default eps and vartheta0, as in the paper).
    t : array_like, optional
        Output times (default 101 points on [0, T], T the nominal tau_f in spring mode and the nominal
        apex time in release mode).
    mode : {"spring", "release"}
        Default "spring".
    dt : float
        Largest RK4 step (default 1e-3); each output interval is split into equal steps.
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
    n = validate.integer("n", n, 2)
    chunk = validate.integer("chunk", chunk, 1)
    seed = validate.integer("seed", seed, 0)
    if threads is not None:
        threads = validate.integer("threads", threads, 1, numba.config.NUMBA_NUM_THREADS)
    progress = _progress.check(progress)
    if client is not None:
        from . import distributed

        distributed.check_client(client)
        worker_timeout = distributed.check_worker_timeout(worker_timeout)
    keywords = dict(
        uncertain=uncertain,
        correlation=correlation,
        vaulter=vaulter,
        eps=eps,
        theta0=theta0,
        vartheta0=vartheta0,
        random=random,
        t=t,
        mode=mode,
        dt=dt,
    )
    with compiling_ahead(reduce_blocks, compile_reduction):
        # at a fine step the nominal takeoff solve is part of the run: estimated (and warned) before it
        estimated = client is None and warn_before_study(sigma, keywords, n, f"mc with {n} samples", threads)
        prob = study.study_of(sigma, **keywords)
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


def _run(prob: study.Study, n: int, seed, chunk: int, threads: int | None = None, advance=None, estimated=False):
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


def release_samples(
    sigma=SIGMA,
    n: int = 3000,
    *,
    uncertain=NONE,
    correlation=NONE,
    eps: float = 0.1,
    theta0: float = math.pi / 6,
    vartheta0: float | None = NONE,
    random: Sequence[str] = RANDOM,
    dt: float = 1e-3,
    seed: int = 0,
) -> tuple[np.ndarray, dict]:
    """Per-sample release outcomes (n_ok, 6) in the order of ``kernels.RELEASE_NAMES``.

    The same draws as :func:`monte_carlo` with the same seed (and the same ``sigma`` or ``uncertain`` and
    ``correlation``).  Failed samples are left out and
    counted in the returned mapping reason -> count.
    """
    n = validate.integer("n", n, 2)
    seed = validate.integer("seed", seed, 0)
    with compiling_ahead(integrate_blocks):
        prob = study.Study(
            sigma,
            uncertain=uncertain,
            correlation=correlation,
            eps=eps,
            theta0=theta0,
            vartheta0=vartheta0,
            random=random,
            t=[0.0],
            mode="release",
            dt=dt,
        )
    times, index = step_grid(prob)
    budget.require_memory(
        n * (8 * (len(prob.index) + len(SPACE) + kernels.N_RELEASE) + 9) * 2,
        f"the release outcomes of {n} samples",
        "lower `n`",
    )
    warn_work(prob, index, n, f"release_samples with {n} samples")
    params = study.draw_range(prob, seed, 0, n)
    valid = study.valid_mask(params)
    values = np.zeros((n, moments.ValueLayout(0, True).width))  # no grid: the release outcomes only
    status = np.empty(n, dtype=np.int64)
    run_samples(params, valid, times, np.empty(0, dtype=np.int64), True, values, status)
    ok = status == integrate.RELEASED
    return values[ok], failures(np.bincount(status, minlength=INVALID + 1))
