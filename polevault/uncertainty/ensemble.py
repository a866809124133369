"""The sample-evaluation kernels every ensemble method shares (Monte Carlo, collocation, Sobol).

A jitted block kernel integrates samples together (structure of arrays) on the output-aligned step grid
of the perturbation method, in the polynomial lifted form of the same equations; worker threads share
the blocks; the step grid, the work estimate and the failure counts are the same for every method.
Samples with a parameter the model rejects, and samples whose integration fails, carry a status code.
"""

from __future__ import annotations

import contextlib
import math
import os
import threading
import warnings
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor, wait

import numba
import numpy as np

from ..model import integrate, kernels, rk4
from ..model.kernels import flight_cartesian, initial_state_lifted, release_cartesian, step_block_lifted
from ..model.takeoff import T_MAX as T_RELEASE_MAX
from ..runtime import budget, compile_ahead
from ..runtime.status import SAMPLE_FAILURES, Status
from ..runtime.status import names as status_names
from . import moments, study

INVALID = int(Status.INVALID)  # a drawn parameter outside the model's sampling domain (parameters.SPACE)
#: code -> reason of the ways a sample fails (a view of ``status.MESSAGES``)
FAILURE_NAMES = status_names(SAMPLE_FAILURES)
T_MAX = T_RELEASE_MAX  # horizon within which every sample must release (release mode)
_RUNNING = -1
_R2_MIN = integrate.R_MIN * integrate.R_MIN
_BIG = 1e300
# where a sample that is not (or no longer) integrated waits: the static equilibrium r = 1 - eps
# balanced straight above the pivot (eps = 0.1).  It is unstable in angle, but x'' = x (w - 1) keeps
# x = 0 exactly, so the state stays there (r^2 = 0.81) and the per-step scan never flags it
PARK_EPS = 0.1
PARK = (0.0, 1.0 - PARK_EPS, 0.0, 0.0, 1.0 / (1.0 - PARK_EPS))  # (x, y, x', y', w)
SHARE_BLOCKS = 8  # most blocks a worker thread takes at once (8 x 64 samples)


@numba.njit(cache=True, nogil=True)
def _park(i, eps, x, y, xd, yd, w):
    eps[i] = PARK_EPS
    x[i], y[i], xd[i], yd[i], w[i] = PARK


@numba.njit(cache=True, nogil=True)
def integrate_block(params, valid, times, grid_index, release, values, status, halt):
    """Integrate a block of samples together (structure of arrays) and write their outputs.

    ``halt`` (1,) int64: another thread sets ``halt[0]`` to stop the run (Ctrl-C); the block then
    returns at its next step, its values and statuses unfinished (the run's results are discarded).

    ``values`` (n, 2 G [+ 6]): per sample x at the G grid times, y at the grid times, then in release
    mode (tau_f, x_f, y_f, x'_f, y'_f, apex); ``grid_index[j]`` is the step index of grid time j in
    ``times``; grid times after a sample's release are in its ballistic flight.  All samples advance
    through the generated vectorisable block step ``step_block_lifted`` (the polynomial form with
    w = 1/r as a fifth state).  Per step, a branch-free pass flags non-finite states, collapses and
    (release mode) crossings of r = 1; only a flagged block takes the per-sample path, where
    ``rk4.locate_release`` places the release inside the step with partial RK4 steps of the same
    lifted form (``rk4.LIFT``).  ``status`` receives one code per sample.
    """
    n = params.shape[0]
    g = grid_index.shape[0]
    x = np.empty(n)
    y = np.empty(n)
    xd = np.empty(n)
    yd = np.empty(n)
    w = np.empty(n)
    eps = np.empty(n)
    live = np.zeros(n, dtype=np.int64)  # 1 while the sample is integrated and recorded
    before = np.empty((5, n))  # release mode: (x, y, x', y', w) before the step
    scratch = (np.empty(5), np.empty(5), np.empty(5), np.empty(4))  # a release's z0, z1, event and outputs
    n_live = _start_samples(params, valid, eps, x, y, xd, yd, w, live, status)
    j = 0
    while j < g and grid_index[j] == 0:
        for i in range(n):
            values[i, j] = x[i]
            values[i, g + j] = y[i]
        j += 1
    m = times.shape[0]
    for k in range(m - 1):
        if n_live == 0 or (j == g and not release):
            break
        if halt[0] != 0:  # one load per step of the block: an interrupt stops it within a step
            return
        h = times[k + 1] - times[k]
        if release:
            for i in range(n):
                before[0, i] = x[i]
                before[1, i] = y[i]
                before[2, i] = xd[i]
                before[3, i] = yd[i]
                before[4, i] = w[i]
        step_block_lifted(h, eps, x, y, xd, yd, w)
        if _flags(x, y, 1.0 if release else _BIG) > 0:
            n_live -= _end_flagged(
                k, h, j, params, times, grid_index, release, values, status, live, before, eps, x, y, xd, yd, w, scratch
            )
        while j < g and grid_index[j] == k + 1:
            for i in range(n):
                if live[i] != 0:
                    values[i, j] = x[i]
                    values[i, g + j] = y[i]
            j += 1
    for i in range(n):
        if status[i] == _RUNNING:
            status[i] = integrate.NO_RELEASE if release else integrate.OK


@numba.njit(cache=True, nogil=True)
def _start_samples(params, valid, eps, x, y, xd, yd, w, live, status):
    """Each valid sample's lifted initial state (live, running); the others parked with status INVALID.
    Returns the number of live samples."""
    u = np.empty(5)
    n_live = 0
    for i in range(params.shape[0]):
        if valid[i]:
            initial_state_lifted(params[i], u)
            eps[i] = params[i, 0]
            x[i], y[i], xd[i], yd[i], w[i] = u[0], u[1], u[2], u[3], u[4]
            live[i] = 1
            status[i] = _RUNNING
            n_live += 1
        else:  # parked: integrated but never recorded
            _park(i, eps, x, y, xd, yd, w)
            status[i] = INVALID
    return n_live


@numba.njit(cache=True, nogil=True)
def _flags(x, y, hi):
    """Branch-free scan (vectorisable): a NaN or inf anywhere reaches x, y within a step, so r^2 outside
    [R_MIN^2, BIG) (a NaN is outside every range) flags every failure; in release mode (``hi`` 1) r^2 >= 1
    flags the crossing (live samples are all still compressed, r < 1, before the step).  Parked samples
    sit at an equilibrium inside the range, so no mask is needed."""
    flags = 0  # an integer reduction vectorises; a float sum would not (no reassociation)
    for i in range(x.shape[0]):
        r2 = x[i] * x[i] + y[i] * y[i]
        flags += not (_R2_MIN <= r2 < hi)
    return flags


@numba.njit(cache=True, nogil=True)
def _end_flagged(
    k, h, j, params, times, grid_index, release, values, status, live, before, eps, x, y, xd, yd, w, scratch
):
    """The per-sample path of a flagged step k (of length h; grid times from j on still to record): each
    live sample that failed gets its status, each that crossed r = 1 its release and flight
    (:func:`_record_release`, in ``scratch``); they are parked.  Returns the number of samples ended."""
    ended = 0
    for i in range(x.shape[0]):
        if live[i] == 0:
            continue
        r2 = x[i] * x[i] + y[i] * y[i]
        if not (abs(x[i]) + abs(y[i]) + abs(xd[i]) + abs(yd[i]) + abs(w[i]) <= _BIG):
            status[i] = integrate.NONFINITE
        elif not (r2 >= _R2_MIN):
            status[i] = integrate.COLLAPSE
        elif release and r2 >= 1.0 and (before[0, i] * before[0, i] + before[1, i] * before[1, i]) < 1.0:
            _record_release(
                i, times[k], h, j, params[i], times, grid_index, before, x, y, xd, yd, w, values[i], scratch
            )
            status[i] = integrate.RELEASED
        else:
            continue
        live[i] = 0
        ended += 1
        _park(i, eps, x, y, xd, yd, w)
    return ended


@numba.njit(cache=True, nogil=True)
def _record_release(i, t0, h, j, p, times, grid_index, before, x, y, xd, yd, w, row, scratch):
    """Sample i crossed r = 1 in the step of length h from t0: ``rk4.locate_release`` places the release
    inside it (partial lifted RK4 steps); ``row`` gets the flight at grid times j on and the release."""
    g = grid_index.shape[0]
    z0, z1, ev, q = scratch
    z0[0], z0[1], z0[2], z0[3], z0[4] = before[0, i], before[1, i], before[2, i], before[3, i], before[4, i]
    z1[0], z1[1], z1[2], z1[3], z1[4] = x[i], y[i], xd[i], yd[i], w[i]
    hs = rk4.locate_release_lifted(h, z0, z1, p, ev)
    tau = t0 + hs
    release_cartesian(tau, ev[:4], p, row[2 * g :])
    for jj in range(j, g):
        flight_cartesian(times[grid_index[jj]], tau, ev[:4], p, q)
        row[jj] = q[0]
        row[g + jj] = q[1]


@numba.njit(cache=True, nogil=True)
def reduce_blocks(params, valid, times, grid_index, release, n_values, counts, means, m2s, status, b0, b1, halt):
    """Integrate blocks ``b0`` to ``b1`` (of ``moments.BLOCK`` samples) and reduce each to (count, mean,
    M2) in place, without the GIL.

    A serial loop: the threads of :func:`share_blocks` run ranges of blocks side by side (a Numba
    ``prange`` loop would cost about 2 s of parallel-loop compilation on every cold start).  One jitted
    level above :func:`integrate_block`: Numba re-optimises a caller's callees with it, so every level
    adds compile time.  ``halt``: as in :func:`integrate_block` (the remaining blocks return at once).
    """
    n = params.shape[0]
    for blk in range(b0, b1):
        i0 = blk * moments.BLOCK
        i1 = min(n, i0 + moments.BLOCK)
        values = np.zeros((i1 - i0, n_values))
        integrate_block(params[i0:i1], valid[i0:i1], times, grid_index, release, values, status[i0:i1], halt)
        ok = np.zeros(i1 - i0, dtype=np.bool_)
        for i in range(i1 - i0):
            ok[i] = status[i0 + i] == integrate.OK or status[i0 + i] == integrate.RELEASED
        moments.block_stats(values, ok, counts[blk : blk + 1], means[blk], m2s[blk])


@numba.njit(cache=True, nogil=True)
def integrate_blocks(params, valid, times, grid_index, release, values, status, b0, b1, halt):
    """:func:`integrate_block` over blocks ``b0`` to ``b1``, keeping every sample's values; no GIL."""
    n = params.shape[0]
    for blk in range(b0, b1):
        i0 = blk * moments.BLOCK
        i1 = min(n, i0 + moments.BLOCK)
        integrate_block(params[i0:i1], valid[i0:i1], times, grid_index, release, values[i0:i1], status[i0:i1], halt)


def default_threads() -> int:
    """Worker threads when ``threads`` is not given: Numba's ``NUMBA_NUM_THREADS`` setting (by default
    the machine's cores)."""
    return max(1, int(numba.config.NUMBA_NUM_THREADS))  # type: ignore[attr-defined]  # set at run time


#: the worker pool, kept for the process and grown to the largest thread count asked for: starting
#: threads for every call cost about 1 ms, 7 % of a Monte Carlo run of 3000 samples
_POOL: dict = {"executor": None, "size": 0}
os.register_at_fork(after_in_child=lambda: _POOL.update(executor=None, size=0))  # a child has no threads


def _pool(threads: int) -> ThreadPoolExecutor:
    if _POOL["executor"] is None or _POOL["size"] < threads:
        if _POOL["executor"] is not None:
            _POOL["executor"].shutdown(wait=False)  # its idle threads exit
        _POOL.update(executor=ThreadPoolExecutor(threads, thread_name_prefix="polevault-mc"), size=threads)
    return _POOL["executor"]


def halt_flag() -> np.ndarray:
    """A cleared ``halt`` flag for the ensemble kernels (:func:`integrate_block`), for :func:`share_blocks`."""
    return np.zeros(1, dtype=np.int64)


def share_blocks(n_blocks: int, threads: int, work: Callable[[int, int], None], halt: np.ndarray | None = None) -> None:
    """Call ``work(b0, b1)`` over the ranges that cover blocks 0 to ``n_blocks``, from ``threads`` threads.

    The threads take the next range of a few blocks from a shared counter (dynamic sharing: blocks
    whose samples release early, or fail, cost less).  ``work`` must release the GIL (a ``nogil``
    kernel) and write only into its own blocks, so the result does not depend on the thread count.
    An exception in the caller (Ctrl-C) or in a worker stops the others after their current range, and
    sets ``halt[0]`` (a :func:`halt_flag` that ``work`` passes to the kernels, which then return at their
    next step: a block at a small ``dt`` runs for seconds).  With a ``halt`` flag the caller only waits,
    also for one thread (Python handles a signal in the main thread only between two calls); without
    one, a single thread is the caller itself, in ranges.
    """
    threads = min(threads, n_blocks)
    if threads <= 1 and halt is None:
        for b0 in range(0, n_blocks, SHARE_BLOCKS):
            work(b0, min(n_blocks, b0 + SHARE_BLOCKS))
        return
    threads = max(threads, 1)
    size = max(1, min(SHARE_BLOCKS, n_blocks // (8 * threads)))  # ranges small against a thread's share
    lock = threading.Lock()
    taken = [0]
    stop = threading.Event()

    def worker() -> None:
        while not stop.is_set():
            with lock:
                b0 = taken[0]
                taken[0] = min(n_blocks, b0 + size)
            if b0 >= n_blocks:
                return
            work(b0, min(n_blocks, b0 + size))

    futures = [_pool(threads).submit(worker) for _ in range(threads)]
    try:
        for future in futures:
            future.result()
    except BaseException:
        stop.set()
        if halt is not None:
            halt[0] = 1
        wait(futures)  # each returns within a step of its block (without ``halt``: after its range)
        raise


def run_blocks(
    params,
    valid,
    times,
    grid_index,
    release: bool,
    n_values: int,
    counts,
    means,
    m2s,
    status,
    threads: int | None = None,
) -> None:
    """Integrate samples in blocks of ``moments.BLOCK`` on ``threads`` threads and reduce each block
    to ``counts[b]``, ``means[b]``, ``m2s[b]``; ``status`` receives one code per sample."""
    n_blocks = (params.shape[0] + moments.BLOCK - 1) // moments.BLOCK
    halt = halt_flag()
    share_blocks(
        n_blocks,
        threads or default_threads(),
        lambda b0, b1: reduce_blocks(
            params, valid, times, grid_index, release, n_values, counts, means, m2s, status, b0, b1, halt
        ),
        halt,
    )


def compile_ensemble_kernel(kernel) -> None:
    """Compile (and cache) ``kernel`` under the signature :func:`run_blocks` or :func:`run_samples` calls
    it with, on empty arrays (no block runs)."""
    f8, i8, none = np.zeros((0, kernels.N_PARAM)), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.bool_)
    halt = halt_flag()
    if kernel is reduce_blocks:
        kernel(
            f8, none, np.zeros(1), i8, False, 2, i8.copy(), np.zeros((0, 2)), np.zeros((0, 2)), i8.copy(), 0, 0, halt
        )
    else:
        kernel(f8, none, np.zeros(1), i8, False, np.zeros((0, 2)), i8.copy(), 0, 0, halt)


#: a compressed lifted state (x, y, x', y', w = 1/r) and the paper's parameters: any finite values do
_LIFTED = (0.3, 0.8, 0.2, -0.1, 1.0 / math.hypot(0.3, 0.8))
_PARAMS = (0.1, 0.432, math.pi / 6)


def compile_release_path() -> None:
    """Compile (or load) the callees that :func:`integrate_block` types last, those of a sample's release
    (the lifted step and its radial pair for the located release, the release and flight outputs),
    under the signatures it calls them with.

    :func:`compiling_ahead` runs it in the parent first: the child compiling the block kernel reaches
    these about a second (of CPU) later and loads them from the cache, which evens the two processes'
    compile time out (the child's was the longer, by about as much)."""
    p, z, out, q = np.array(_PARAMS), np.array(_LIFTED), np.empty(5), np.empty(4)
    flight_cartesian(1.0, 0.5, z[:4], p, q)
    release_cartesian(0.5, z[:4], p, np.empty(kernels.N_RELEASE))
    kernels.radial_lifted(z, np.empty(2))
    kernels.step_lifted(1e-3, z, p, out)


def compile_reduction(q: int = 2) -> None:
    """Compile (or load) the block statistics (the child compiling :func:`reduce_blocks` needs them after
    about 2 s, and loads them from the cache) and the parent's block-merging kernels."""
    moments.block_stats(
        np.zeros((0, q)), np.zeros(0, dtype=np.bool_), np.zeros(1, dtype=np.int64), np.zeros(q), np.zeros(q)
    )
    moments.Merger(q).push_blocks(np.zeros(0, dtype=np.int64), np.zeros((0, q)), np.zeros((0, q)))


@contextlib.contextmanager
def compiling_ahead(kernel, meanwhile: Callable[[], None] | None = None) -> Iterator[None]:
    """On a cold cache, compile the ensemble ``kernel`` (:func:`reduce_blocks` or :func:`integrate_blocks`)
    in a forked child while the body runs (the nominal problem: the takeoff and release drivers), then
    wait for it: the kernel is loaded from the cache it wrote (:func:`~polevault.runtime.compile_ahead.ahead`).
    Compilation is single-threaded, so this uses a second core for the longest compilation of a cold
    Monte Carlo or collocation run.

    Only when a child compiles, the parent first compiles the callees the child needs last
    (:func:`compile_release_path`), then runs ``meanwhile``, then the body: ``meanwhile`` compiles
    kernels the parent needs later, and callees of ``kernel`` that the child then finds in the cache
    instead of compiling them.
    """

    def before() -> None:
        compile_release_path()
        if meanwhile is not None:
            meanwhile()

    with compile_ahead.ahead(lambda: compile_ensemble_kernel(kernel), kernel, before=before):
        yield


def step_count(t_out: np.ndarray, dt: float) -> int:
    """Number of steps :func:`integrate.grid_times` makes for ``t_out`` (computed without making them)."""
    d = np.diff(np.concatenate(([0.0], np.asarray(t_out, dtype=float))))
    return int(np.sum(np.where(d > 0, np.maximum(1.0, np.ceil(d / dt - 1e-12)), 0.0)))


def step_grid(prob: study.Study, t_max: float = T_MAX) -> tuple[np.ndarray, np.ndarray]:
    """Output-aligned step times (extended to ``t_max`` in release mode) and grid indices.

    Raises ``ValueError`` before allocating when the grid cannot fit memory."""
    steps = step_count(prob.t, prob.dt)
    budget.require_memory(
        steps * budget.GRID_BYTES_PER_STEP,
        f"the step grid to t = {float(prob.t[-1]):.6g} at `dt` = {prob.dt:g} ({steps} steps)",
        "shorten `t` or raise `dt`",
    )
    times, index = integrate.grid_times(prob.t, prob.dt)
    if prob.mode == "release" and times[-1] < t_max:
        times = np.concatenate([times, integrate.uniform_times(t_max, prob.dt, times[-1])[1:]])
    return times, index


#: samples drawn and integrated per chunk of an ensemble (a multiple of moments.BLOCK): bounds the memory of
#: any n (Monte Carlo, clearance)
CHUNK = 1 << 15


#: what to lower when an ensemble cannot finish: its sample count, named in the API and on the command line
N_OPTION = "`n` (`--n` on the command line)"


def ensemble_steps(prob: study.Study, index: np.ndarray | None = None, dt: float | None = None) -> int:
    """Steps each sample of ``prob`` integrates: to its release in release mode, else the grid's steps
    (``index[-1]`` of :func:`step_grid`, or counted at ``dt`` without making the grid)."""
    dt = prob.dt if dt is None else dt
    if prob.mode == "release" and prob.release_time is not None:
        return math.ceil(prob.release_time / dt)
    if index is not None and dt == prob.dt:
        return int(index[-1]) if len(index) else 0
    return step_count(prob.t, dt)


def ensemble_seconds(steps: int, n_samples: int, cores: int) -> float:
    """Estimated seconds of ``n_samples`` samples of ``steps`` steps each on ``cores`` worker threads."""
    return n_samples * steps * budget.NS_PER_SAMPLE_STEP * 1e-9 / cores


def warn_work(
    prob: study.Study,
    index: np.ndarray,
    n_samples: int,
    what: str,
    cores: int | None = None,
    lower: str = N_OPTION,
) -> None:
    """Warn (budget.warn_duration) before an ensemble estimated to run for more than a few minutes:
    samples times the steps each integrates (to its release in release mode) at NS_PER_SAMPLE_STEP,
    shared by ``cores`` (default: this process's worker threads); refuse one that cannot finish,
    naming ``lower``."""
    steps = ensemble_steps(prob, index)
    cores = cores or default_threads()
    seconds = ensemble_seconds(steps, n_samples, cores)
    budget.warn_duration(seconds, f"{what} over {steps} steps on {cores} thread(s)", stacklevel=4, lower=lower)


#: model time one ideal-takeoff solve integrates (the first-order system over the scan of
#: ``takeoff.SCAN_POINTS`` release maps, its halvings and Newton): 104-111 for the paper's (eps, theta0)
#: and three others at dt = 1e-3 (a search that finds no takeoff integrates up to five times more)
TAKEOFF_TIME = 110.0
#: the step at which :func:`warn_before_study` builds a study to estimate a run at a finer step (a
#: takeoff solve at this step takes about 10 ms; at a finer step the nominal problem's cost counts)
COARSE_DT = 1e-3


def nominal_seconds(release_time: float, dt: float, solved: bool) -> float:
    """Estimated seconds of a Study's nominal problem at ``dt``: the takeoff solve when vartheta0 is
    solved for, else one integration of the state to the release."""
    if solved:
        return TAKEOFF_TIME / dt * budget.NS_PER_STEP[1] * 1e-9
    return release_time / dt * budget.NS_PER_STEP[0] * 1e-9


def warn_before_study(
    sigma,
    keywords: dict,
    n_samples: int | Callable[[study.Study], int],
    what: str,
    cores: int | None = None,
    lower: str = N_OPTION,
) -> bool:
    """Warn (or refuse, naming ``lower``) before a Study at a step finer than COARSE_DT is built, with
    the estimate of the whole run: its nominal problem (a takeoff solve of ~TAKEOFF_TIME / dt first-order
    steps, which the Study runs at its step) and the ensemble of ``n_samples`` (or of
    ``n_samples(study)``, counted on the coarse study: collocation's nodes).

    The estimate comes from the same study at COARSE_DT (a few milliseconds: its release time and grid
    differ from the fine ones by about a step).  Returns True when it has estimated the run (the
    caller then skips :func:`warn_work`), False when the caller's :func:`warn_work` is the estimate: a
    Study given (already built), a step of COARSE_DT or coarser (the nominal problem takes milliseconds),
    or arguments the coarse study rejects (the real one then reports them)."""
    dt = keywords.get("dt", study.DEFAULT)
    if isinstance(sigma, study.Study) or dt is study.DEFAULT:
        return False
    try:
        dt = float(dt)
        if not dt < COARSE_DT:
            return False
        with warnings.catch_warnings():  # the real study warns
            warnings.simplefilter("ignore")
            coarse = study.study_of(sigma, **{**keywords, "dt": COARSE_DT})
            if callable(n_samples):
                n_samples = n_samples(coarse)
    except Exception:  # noqa: BLE001  (the real study reports the error, at the step asked for)
        return False
    # the Study solves the ideal takeoff at `dt` when vartheta0 is left out and no athlete gives it (a vaulter's
    # unknown is solved at its own step); a marked default (stochastic.NONE) is not None: ask left_out
    solved = study.left_out(keywords.get("vartheta0")) and study.left_out(keywords.get("vaulter"))
    steps = ensemble_steps(coarse, dt=dt)
    cores = cores or default_threads()
    nominal = nominal_seconds(coarse.release_time, dt, solved)
    seconds = nominal + ensemble_seconds(steps, n_samples, cores)
    budget.warn_duration(
        seconds,
        f"{what} at `dt` = {dt:g} ({'the takeoff solve' if solved else 'the nominal release'} and "
        f"{n_samples} samples over {steps} steps on {cores} thread(s))",
        stacklevel=4,
        lower=f"{lower} or raise `dt`",
        basis=(
            f"at ~{budget.NS_PER_STEP[1 if solved else 0]:g} ns per step of the nominal problem, "
            f"~{budget.NS_PER_SAMPLE_STEP:g} ns per sample-step per core"
        ),
    )
    return True


def failures(status_counts: np.ndarray) -> dict:
    """Reason -> count of the failed samples, from counts per status code."""
    return {FAILURE_NAMES[c]: int(status_counts[c]) for c in FAILURE_NAMES if status_counts[c]}


def run_samples(params, valid, times, grid_index, release: bool, values, status, threads: int | None = None) -> None:
    """Like :func:`run_blocks` but keeps every sample's values (for histograms and collocation)."""
    n_blocks = (params.shape[0] + moments.BLOCK - 1) // moments.BLOCK
    halt = halt_flag()
    share_blocks(
        n_blocks,
        threads or default_threads(),
        lambda b0, b1: integrate_blocks(params, valid, times, grid_index, release, values, status, b0, b1, halt),
        halt,
    )
