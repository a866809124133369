"""The spring peak (the paper's h: the first maximum of y with the mass kept on the spring) of many
vaults at once.

:func:`takeoff.spring_peak` marches one vault in the polar form, whose steps each take four sines and
cosines.  Here blocks of vaults advance together through the generated block step of the polynomial
lifted form (``step_block_lifted``, vectorised across vaults, as the Monte Carlo kernel does), and each
vault's peak is refined inside its step by bisection on the lifted partial step.  The rule is
``spring_peak``'s: the start is not a peak (y'(0) = 0 exactly), the peak is on the first later step
where y' turns from + to -, and a failure (collapse, non-finite state) later in the segment of
``march.SEGMENT`` steps where y' turns fails the peak, unless the energy rules a failure out.  The
two forms are the same equations integrated by RK4 in other coordinates: their peaks agree to
RK4's discretisation difference (about 1e-13 at dt = 1e-3), not bit for bit.
"""

from __future__ import annotations

import numba
import numpy as np

from ..model import integrate, march
from ..model.kernels import energy, initial_state, initial_state_lifted, step_block_lifted, step_lifted
from ..uncertainty import ensemble, moments
from ..uncertainty.ensemble import PARK, PARK_EPS  # where a vault that is done waits (it never flags a turn)

_SEGMENT = march.SEGMENT
_R2_MIN = integrate.R_MIN * integrate.R_MIN
_BIG = 1e300
#: below this energy the spring can never collapse (r < R_MIN): energy conservation gives
#: (1 - r)^2 / 2 <= E - eps r sin(theta) <= E + R_MIN there (eps < 1), so no later step can fail; the
#: last 1e-3 covers RK4's energy drift (~1e-11 over a segment at dt = 1e-3) many times over
SAFE_ENERGY = 0.5 * (1.0 - integrate.R_MIN) ** 2 - integrate.R_MIN - 1e-3
_SEARCHING, _TURNED, _FOUND, _FAILED = 0, 1, 2, 3


@numba.njit(cache=True, nogil=True)
def _peak_in_step(z0, t0, h, p, z):
    """(time, y) where y' = 0 on the lifted RK4 step of length h from z0 at t0 (y' > 0 at its start)."""
    lo, hi = 0.0, h
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if mid == lo or mid == hi:
            break
        step_lifted(mid, z0, p, z)
        if z[3] > 0:
            lo = mid
        else:
            hi = mid
    mid = 0.5 * (lo + hi)
    step_lifted(mid, z0, p, z)
    return t0 + mid, z[1]


@numba.njit(cache=True, nogil=True)
def _step_span(k, n_steps, step, t_max):
    """(start, length) of step k: from ``k * step`` to ``(k + 1) * step``, the last ending at ``t_max``."""
    t0 = k * step + 0.0
    return t0, (t_max if k + 1 == n_steps else (k + 1) * step + 0.0) - t0


@numba.njit(cache=True, nogil=True)
def _start(params, x, y, xd, yd, w, eps, safe, found, t_peak, y_peak):
    """Each vault's lifted initial state, whether its energy rules a failure out, and no peak yet."""
    u, polar, e = np.empty(5), np.empty(4), np.empty(8)
    for i in range(params.shape[0]):
        initial_state_lifted(params[i], u)
        x[i], y[i], xd[i], yd[i], w[i] = u[0], u[1], u[2], u[3], u[4]
        eps[i] = params[i, 0]
        initial_state(params[i], polar)
        energy(polar, params[i], e)
        safe[i] = e[0] < SAFE_ENERGY
        found[i] = False
        t_peak[i] = np.nan
        y_peak[i] = np.nan


@numba.njit(cache=True, nogil=True)
def _flags(x, y, yd, pyd, searching):
    """Branch-free scan (vectorisable), as samples.integrate_block's: a NaN or inf reaches x, y within a
    step, so r^2 outside [R_MIN^2, BIG) flags every failure; y' turning from + to - flags a turn (parked
    vaults sit at rest with y' = 0, so they never flag)."""
    flags = 0
    for i in range(x.shape[0]):
        r2 = x[i] * x[i] + y[i] * y[i]
        flags += not (_R2_MIN <= r2 < _BIG)
        flags += searching[i] & (pyd[i] > 0) & (yd[i] <= 0)
    return flags


@numba.njit(cache=True, nogil=True)
def _advance(k, n_steps, x, y, xd, yd, w, px, py, pxd, pyd, pw, eps, state, searching, safe, until, turn, turn_k):
    """After step k: each vault fails, turns (its state before the step, ``px`` to ``pw``, kept for the
    refinement) or is done; done ones are parked.  Returns (vaults done now, first step after which a
    turned vault may be done)."""
    done, due = 0, n_steps + 1
    for i in range(x.shape[0]):
        s = state[i]
        if s >= _FOUND:
            continue
        r2 = x[i] * x[i] + y[i] * y[i]
        healthy = _R2_MIN <= r2 and abs(x[i]) + abs(y[i]) + abs(xd[i]) + abs(yd[i]) + abs(w[i]) <= _BIG
        if not healthy:
            state[i] = _FAILED
        elif s == _SEARCHING and pyd[i] > 0 and yd[i] <= 0:
            turn[i, 0], turn[i, 1], turn[i, 2], turn[i, 3], turn[i, 4] = px[i], py[i], pxd[i], pyd[i], pw[i]
            turn_k[i] = k
            until[i] = 1 if safe[i] else min(n_steps, (k // _SEGMENT + 1) * _SEGMENT)
            state[i] = _TURNED
            searching[i] = False
        if state[i] == _TURNED and k + 1 >= until[i]:
            state[i] = _FOUND
        if state[i] >= _FOUND:  # done: park it at a state that stays put (x = 0 is kept exactly)
            done += 1
            searching[i] = False
            eps[i] = PARK_EPS
            x[i], y[i], xd[i], yd[i], w[i] = PARK
        elif state[i] == _TURNED:
            due = min(due, until[i])
    return done, due


@numba.njit(cache=True, nogil=True)
def peak_block(params, n_steps, step, t_max, t_peak, y_peak, found):
    """The spring peaks of a block of vaults (rows of ``params``) into ``t_peak``, ``y_peak`` and
    ``found`` (False where the vault has none: no turn by ``t_max``, or a failure before it counts).

    Step k runs from ``k * step`` to ``(k + 1) * step`` (the last ends at ``t_max``), as
    ``march.uniform_segments`` makes the times.
    """
    n = params.shape[0]
    x, y, xd, yd, w, eps = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    px, py, pxd, pyd, pw = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n)  # before the step
    state = np.zeros(n, dtype=np.int64)
    searching = np.ones(n, dtype=np.bool_)  # no turn yet (the vectorised scan's mask)
    safe = np.zeros(n, dtype=np.bool_)
    until = np.zeros(n, dtype=np.int64)  # a turned vault must not fail before this step
    turn = np.empty((n, 5))
    turn_k = np.zeros(n, dtype=np.int64)
    _start(params, x, y, xd, yd, w, eps, safe, found, t_peak, y_peak)
    busy = n
    due = n_steps + 1  # the first step after which a turned vault may be done
    for k in range(n_steps):
        if busy == 0:
            break
        t0, h = _step_span(k, n_steps, step, t_max)
        for i in range(n):
            px[i], py[i], pxd[i], pyd[i], pw[i] = x[i], y[i], xd[i], yd[i], w[i]
        step_block_lifted(h, eps, x, y, xd, yd, w)
        if _flags(x, y, yd, pyd, searching) == 0 and k + 1 < due:
            continue
        done, due = _advance(
            k, n_steps, x, y, xd, yd, w, px, py, pxd, pyd, pw, eps, state, searching, safe, until, turn, turn_k
        )
        busy -= done
    u, z = np.empty(5), np.empty(5)
    for i in range(n):
        if state[i] == _FOUND:
            t0, h = _step_span(turn_k[i], n_steps, step, t_max)
            for j in range(5):
                u[j] = turn[i, j]
            t_peak[i], y_peak[i] = _peak_in_step(u, t0, h, params[i], z)
            found[i] = True


@numba.njit(cache=True, nogil=True)
def peak_blocks(params, n_steps, step, t_max, t_peak, y_peak, found, b0, b1):
    """:func:`peak_block` over blocks ``b0`` to ``b1`` of ``moments.BLOCK`` vaults; no GIL."""
    n = params.shape[0]
    for blk in range(b0, b1):
        i0 = blk * moments.BLOCK
        i1 = min(n, i0 + moments.BLOCK)
        peak_block(params[i0:i1], n_steps, step, t_max, t_peak[i0:i1], y_peak[i0:i1], found[i0:i1])


def spring_peaks(params: np.ndarray, dt: float, t_max: float, threads: int | None = None):
    """(time, height, found) of the spring peak of every row (eps, vartheta0, theta0) of ``params``.

    ``dt`` and ``t_max`` as :func:`takeoff.spring_peak` (the steps of ``march.uniform_segments``);
    time and height are NaN where ``found`` is False.  Worker threads share the blocks.
    """
    params = np.ascontiguousarray(params, dtype=float)
    n = params.shape[0]
    n_steps = march.uniform_count(t_max, dt)
    step = t_max / n_steps
    t_peak, y_peak, found = np.empty(n), np.empty(n), np.empty(n, dtype=np.bool_)
    n_blocks = (n + moments.BLOCK - 1) // moments.BLOCK
    ensemble.share_blocks(
        n_blocks,
        threads or ensemble.default_threads(),
        lambda b0, b1: peak_blocks(params, n_steps, step, t_max, t_peak, y_peak, found, b0, b1),
    )
    return t_peak, y_peak, found
