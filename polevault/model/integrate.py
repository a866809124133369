"""Drivers: march RK4 over a time grid, stop at the release event, report failure as a status.

Jitted code never raises: :func:`run` returns a status code, which :func:`raise_for_status` (Python
side) turns into an exception with a message that says what happened.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..runtime.status import Status
from ..runtime.status import names as status_names
from . import rk4
from .kernels import flight, outputs

# --- status codes: int aliases of status.Status for jitted code (see polevault.runtime.status) -----------------
OK = int(Status.OK)
RELEASED = int(Status.RELEASED)
NO_RELEASE = int(Status.NO_RELEASE)
COLLAPSE = int(Status.COLLAPSE)
NONFINITE = int(Status.NONFINITE)
NO_PEAK = int(Status.NO_PEAK)

#: code -> message of the statuses one integration reports (a view of ``status.MESSAGES``)
STATUS_NAMES = status_names((OK, RELEASED, NO_RELEASE, COLLAPSE, NONFINITE, NO_PEAK))
#: smallest spring length (over its free length) the model accepts before calling it a collapse
R_MIN = 1e-3


class IntegrationError(RuntimeError):
    """The integration failed (no release, collapse, non-finite state); the message says which."""

    def __init__(self, message: str, status: int):
        super().__init__(message)
        self.status = status


def _run(z0, p, times, release, locate, states, event):
    """The driver of one system (see :func:`run`); copied per system by ``rk4.specialise``."""
    n = z0.shape[0]
    store = states.shape[0] > 0
    tmp = np.empty(2)
    a = z0.copy()
    b = np.empty(n)
    # element loops, not slice assignment: a slice copy brings in Numba's shape-mismatch error path,
    # whose string formatting costs more to compile than the rest of the driver
    if store:
        for i in range(n):
            states[0, i] = a[i]
    m = times.shape[0]
    ra = _radial(a, tmp)[0]  # noqa: F821  (bound per system by rk4.specialise)
    for k in range(m - 1):
        h = times[k + 1] - times[k]
        _step(h, a, p, b)  # noqa: F821
        bad = False
        for i in range(n):  # every slot: a NaN sensitivity must not pass as a result (branch-free)
            bad |= not math.isfinite(b[i])
        if bad:
            _copy(b, event)
            return NONFINITE, k + 1, times[k + 1]
        rb = _radial(b, tmp)[0]  # noqa: F821
        if rb < R_MIN:
            _copy(b, event)
            return COLLAPSE, k + 1, times[k + 1]
        if release and ra < 1.0 and rb >= 1.0:
            if locate:
                hs = _locate(h, a, b, p, event)  # noqa: F821
                return RELEASED, k + 1, times[k] + hs
            _copy(b, event)
            return RELEASED, k + 1, times[k + 1]
        # copy rather than swap the two buffers: swapping array references costs reference counting
        if store:
            for i in range(n):
                states[k + 1, i] = b[i]
        for i in range(n):
            a[i] = b[i]
        ra = rb
    _copy(a, event)
    return (NO_RELEASE if release else OK), m, times[m - 1]


@numba.njit(cache=True, nogil=True, inline="always")
def _copy(src, dst):
    for i in range(src.shape[0]):
        dst[i] = src[i]


#: per system: ``run_<system>(z0, p, times, release, locate, states, event)``, the jitted driver of
#: :func:`run` compiled with that system's kernels only
RUNS = tuple(
    rk4.specialise(_run, s, _step=rk4.STEPS[s], _radial=rk4.RADIALS[s], _locate=rk4.LOCATES[s])
    for s in range(len(rk4.STEPS))
)
run_state, run_sens1, run_sens2, run_lifted = RUNS


def run(system: int, z0, p, times, release, locate, states, event) -> tuple[int, int, float]:
    """March ``system`` from ``z0`` over ``times`` (times[0] is the start).

    Calls the system's own jitted driver ``run_<system>`` (:data:`RUNS`), which jitted callers call
    directly.

    Parameters
    ----------
    system : int
        ``rk4.STATE``, ``rk4.SENS1``, ``rk4.SENS2`` or ``rk4.LIFT``.
    z0 : (n,) float64 array
        Initial (augmented) state; slots 0..3 are (r, r', theta, theta') (LIFT: (x, y, x', y', w = 1/r)).
    p : (n_param,) float64 array
        Parameters in the order of ``parameters.SPACE`` (eps, vartheta0, theta0).
    times : (m,) float64 array
        Strictly increasing step times; step k has length times[k+1] - times[k].
    release : bool
        Stop at the first upward crossing of r = 1 after the compression.
    locate : bool
        Locate the crossing inside its step (RK4 order); False takes the first step past it (the
        coarse convention that explains the paper's tau_f = 3.337).
    states : (m, n) or (0, n) float64 array
        Written with the state at every time reached before the release; shape (0, n) stores nothing.
    event : (n,) float64 array
        Written with the state at the release (or at the last time reached).

    Returns
    -------
    status : int
    count : int
        Number of times reached (times[:count] are before the release).
    tau : float
        Release time, or the last time reached.
    """
    return RUNS[system](z0, p, times, release, locate, states, event)


@numba.njit(cache=True, nogil=True)
def outputs_of(states, p, q):
    """q[i] = Cartesian outputs (x, y, x', y') of the polar state states[i], for every row of q."""
    for i in range(q.shape[0]):
        outputs(states[i], p, q[i])


@numba.njit(cache=True, nogil=True)
def flight_of(t, tau, event, p, q):
    """q[i] = ballistic flight outputs at time t[i] after a release at tau in the polar state event."""
    for i in range(q.shape[0]):
        flight(t[i], tau, event, p, q[i])


def raise_for_status(status: int, tau: float, where: str, *, horizon: str | None = None) -> None:
    """Raise :class:`IntegrationError` for a failed run; ``where`` names the parameters.

    ``horizon`` names the caller's option that sets the end of the integration (e.g. ``"t_max"``); the
    no-release hint points at it when there is one, and names no option when the horizon is fixed.
    """
    if status in (OK, RELEASED):
        return
    if status == NO_RELEASE:
        hint = (
            f"a longer horizon (`{horizon}`) helps if the vault is merely slow"
            if horizon
            else ("the run-up is too slow or too fast for the spring to re-extend in that time")
        )
        msg = (
            f"the mass never released (no upward crossing of r = 1) by tau = {tau:.6g}, the end of the horizon "
            f"({where}); {hint}"
        )
    elif status == COLLAPSE:
        msg = f"the spring collapsed (r < {R_MIN}) at tau = {tau:.6g} ({where})"
    else:
        msg = f"the state became non-finite at tau = {tau:.6g} ({where})"
    raise IntegrationError(msg, status)


def uniform_times(t_end: float, dt: float, t0: float = 0.0) -> np.ndarray:
    """Times t0, t0 + h, ..., t_end with the largest h <= dt that lands on t_end."""
    n = max(1, math.ceil((t_end - t0) / dt - 1e-12))
    return np.linspace(t0, t_end, n + 1)


def grid_times(t_out: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Step times from 0 through every output time, each interval split into equal steps <= dt.

    Returns ``(times, index)`` with ``times[index[j]] == t_out[j]``.  Aligning steps to the output
    grid keeps every method (MC, PM, collocation) on the same discrete solution.  ``t_out`` must be
    finite, non-decreasing and >= 0 (the public drivers check it in ``stochastic``).
    """
    knots = np.concatenate(([0.0], np.asarray(t_out, dtype=float)))
    start, end = knots[:-1], knots[1:]
    # steps per interval, as uniform_times (none for a repeated output time); built in one pass
    m = np.where(end > start, np.maximum(1, np.ceil((end - start) / dt - 1e-12)), 0).astype(np.int64)
    index = np.cumsum(m)
    first = np.repeat(index - m, m)  # index of each step's interval start
    k = np.arange(1, index[-1] + 1 if len(index) else 1) - first  # 1..m within the interval
    owner = np.repeat(np.arange(len(m)), m)
    times = np.empty(len(k) + 1)
    times[0] = 0.0
    times[1:] = start[owner] + k * ((end - start)[owner] / m[owner])
    times[index[m > 0]] = end[m > 0]  # each interval lands exactly on its output time
    return times, index
