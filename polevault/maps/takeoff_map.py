"""Takeoff maps: the ideal takeoff (vartheta0 with x'_f = 0 at the release) over a grid of eps x theta0.

Every grid point runs, in one jitted kernel without the GIL, the search of :func:`takeoff.solve_takeoff`
for ``unknown="vartheta0"`` without a start: the scan of ``takeoff.SEARCH_RANGE`` at
``takeoff.SCAN_POINTS`` points (cells that may hide a pair of roots halved as there), Newton inside
each sign bracket (bisection when a step leaves it or stalls, a jump told from a root as there), and the
spring peak of the solved vault.  The arithmetic is that of the per-call solver (the same generated
first-order RK4 system, step grid and event location), so a point returns the root ``solve_takeoff``
returns with ``accuracy=None`` (the map keeps ``dt``, where solve_takeoff halves the step for vaults
passing close to the pivot), and a point where ``solve_takeoff`` raises gets a status that names the
reason instead of a number.  Worker threads share the points (``samples.share_blocks``).

``search="continuation"`` (the default) trades that guarantee for speed: the first column is solved
along eps by Newton from each point's solved neighbour, then each further column all at once from the
roots extrapolated along the rows (:mod:`polevault.maps.continuation`: the secant method on the vectorised
ensemble kernel, with a gate that re-solves in the polar form wherever RK4's error would let the two
forms differ by 1e-10), and only where that fails does a point run the full search.  A second takeoff
that appears between neighbours goes unnoticed there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import IntEnum
from types import MappingProxyType
from typing import TYPE_CHECKING

import numba
import numpy as np

from ..model import integrate, march, takeoff
from ..model.kernels import (
    N_PARAM,
    N_RELEASE,
    N_SENS1,
    PARAM_INDEX,
    RELEASE_NAMES,
    energy,
    initial_sens1,
    initial_state,
    outputs,
    release_sens1,
    step_state,
)
from ..model.parameters import SPACE
from ..runtime import budget, validate
from ..uncertainty import ensemble
from . import continuation, spring_peaks

if TYPE_CHECKING:
    from ..athlete.vaulter import Vaulter


class MapStatus(IntEnum):
    """Why a grid point has (or has not) an ideal takeoff."""

    OK = 0  # exactly one takeoff in the searched range
    NO_SIGN_CHANGE = 1  # x'_f keeps one sign over the searched range
    DISCONTINUOUS = 2  # x'_f changes sign only across jumps of the release map
    AMBIGUOUS = 3  # several takeoffs in the searched range
    NOT_CONVERGED = 4  # Newton's budget (max_iter) ran out inside the bracket
    INTEGRATION_FAILED = 5  # the vault fails (no release, collapse) at every scanned vartheta0
    NO_SPRING_PEAK = 6  # the solved vault has no peak on the spring within t_max


#: the one table of messages, per map status
MESSAGES = MappingProxyType(
    {
        int(MapStatus.OK): "ideal takeoff found",
        int(MapStatus.NO_SIGN_CHANGE): "no takeoff: x'_f does not change sign in the searched vartheta0 range",
        int(MapStatus.DISCONTINUOUS): "no takeoff: x'_f changes sign only across jumps of the release map",
        int(MapStatus.AMBIGUOUS): "several takeoffs in the searched vartheta0 range (ambiguous)",
        int(MapStatus.NOT_CONVERGED): "Newton's iteration budget ran out before |x'_f| <= tol",
        int(MapStatus.INTEGRATION_FAILED): "the integration fails at every scanned vartheta0",
        int(MapStatus.NO_SPRING_PEAK): "the solved vault has no peak on the spring within t_max",
    }
)

# --- constants of the kernel (globals: compile-time constants for Numba) -----------------------------
_U = PARAM_INDEX["vartheta0"]
_XDOT = RELEASE_NAMES.index("xdot_f")
_TAU = RELEASE_NAMES.index("tau_f")
_APEX = RELEASE_NAMES.index("apex")
_DXDOT = N_RELEASE + _U * N_RELEASE + _XDOT  # slot of dx'_f/dvartheta0 in release_sens1's output
_N_OUT = N_RELEASE * (1 + N_PARAM)
_SEGMENT = march.SEGMENT
_RELEASED, _NO_RELEASE, _R_MIN = integrate.RELEASED, integrate.NO_RELEASE, integrate.R_MIN
_SAFE_ENERGY = spring_peaks.SAFE_ENERGY  # below it the spring can never collapse
_HERMITE_T = np.linspace(0.0, 1.0, 17)[1:-1]  # takeoff._may_hide_roots's test points
_SUBDIVIDE, _SUBDIVIDE_POINTS = takeoff.SUBDIVIDE, takeoff.SUBDIVIDE_POINTS
_JUMP_WIDTH, _JUMP_MIN = takeoff.JUMP_WIDTH, takeoff.JUMP_MIN
_MAX_POINTS = takeoff.SCAN_POINTS + takeoff.SUBDIVIDE_POINTS + 1
_run_sens1 = integrate.run_sens1
_BATCH_JUMP = continuation.JUMP
# fields of one point's result row
_F_STATUS, _F_U, _F_TAU, _F_APEX, _F_PEAK_T, _F_PEAK_Y, _F_ROOTS, _F_ITER, _F_DUDE, _F_DUDT, _F_SCANNED = range(11)
_N_FIELDS = 11
_DXDOT_DE = N_RELEASE + PARAM_INDEX["eps"] * N_RELEASE + _XDOT
_DXDOT_DT = N_RELEASE + PARAM_INDEX["theta0"] * N_RELEASE + _XDOT
_DTAU_DU = N_RELEASE + _U * N_RELEASE + _TAU
_DAPEX_DU = N_RELEASE + _U * N_RELEASE + _APEX
#: continuation accepts a Newton iterate u when |x'_f / (dx'_f/du)| <= this: the last Newton step and the
#: first-order update of tau_f and the apex along it then err by ~(this)^2 (solve_takeoff's root is
#: itself only known to |x'_f| / |dx'_f/du| with |x'_f| <= tol)
CONTINUATION_STEP = 1e-7
#: Newton evaluations continuation may spend at one point before it falls back to the full scan
CONTINUATION_ITER = 4
#: most Newton iterations per point (the kernels count them in 64-bit integers; Newton converges in < 10)
MAX_ITER = 10_000
#: seconds one core spends per grid point at dt = 1e-3 (measured on a 2-core x86-64 machine under load,
#: 2026: the full search 0.05-0.2 s; batched continuation 0.1 ms where neighbours have takeoffs, 5 ms where
#: none has one), for the duration warning of large grids
POINT_SECONDS = {"scan": 0.2, "continuation": 0.005}
#: bytes per grid point: the rows, the meshgrid of the scan and the result's columns
POINT_BYTES = 8 * (2 * _N_FIELDS + 4)
_OK, _NO_SIGN_CHANGE, _DISCONTINUOUS, _AMBIGUOUS, _NOT_CONVERGED, _FAILED, _NO_PEAK = (int(s) for s in MapStatus)


@numba.njit(cache=True, nogil=True)
def _ulp(x):
    a = abs(x)
    return np.nextafter(a, np.inf) - a


@numba.njit(cache=True, nogil=True)
def _release(eps, u, theta0, n_steps, step, t_max, buf, out):
    """Status of the first-order march to the release at vartheta0 = u; ``out`` gets release_sens1.

    The step times are made one segment at a time, exactly as ``march.uniform_segments`` makes them,
    so the result is bit-identical to ``takeoff.release``.
    """
    p = np.empty(3)
    p[0], p[_U], p[2] = eps, u, theta0  # slot order of parameters.SPACE: (eps, vartheta0, theta0)
    z = np.empty(N_SENS1)
    initial_sens1(p, z)
    event = np.empty(N_SENS1)
    none = np.empty((0, N_SENS1))
    status, tau = _NO_RELEASE, 0.0
    for a in range(0, n_steps, _SEGMENT):
        b = min(n_steps, a + _SEGMENT)
        m = b - a + 1
        for k in range(m):
            buf[k] = (a + k) * step + 0.0
        if b == n_steps:
            buf[m - 1] = t_max
        status, _, tau = _run_sens1(z, p, buf[:m], True, True, none, event)
        if status != _NO_RELEASE:
            break
        for i in range(N_SENS1):
            z[i] = event[i]
    if status == _RELEASED:
        release_sens1(tau, event, p, out)
    return status


@numba.njit(cache=True, nogil=True)
def _may_hide_roots(fa, da, fb, db, h):
    """takeoff._may_hide_roots: the end tangents, or the cubic Hermite interpolant, cross zero inside."""
    if (da != 0 and 0 < -fa / da < h) or (db != 0 and 0 < fb / db < h):
        return True
    s = -np.sign(fa)
    for t in _HERMITE_T:
        cubic = (
            (2 * t**3 - 3 * t**2 + 1) * fa
            + (t**3 - 2 * t**2 + t) * h * da
            + (3 * t**2 - 2 * t**3) * fb
            + (t**3 - t**2) * h * db
        )
        if np.sign(cubic) == s:
            return True
    return False


@numba.njit(cache=True, nogil=True)
def _point(k, eps, theta0, n_steps, step, t_max, buf, out, pu, pf, pe, pd):
    """Scan point k (pu[k] set): x'_f, failure status (0: none) and dx'_f/du into pf, pe, pd."""
    status = _release(eps, pu[k], theta0, n_steps, step, t_max, buf, out)
    if status == _RELEASED:
        pf[k], pe[k], pd[k] = out[_XDOT], 0, out[_DXDOT]
    else:
        pf[k], pe[k], pd[k] = np.nan, status, np.nan


@numba.njit(cache=True, nogil=True)
def _scan(eps, theta0, grid, n_steps, step, t_max, tol, ahead, buf, out, pu, pf, pe, pd, br):
    """takeoff._sign_changes: brackets (lo, f_lo, hi, f_hi) into br; returns their number, or -1 when
    the integration fails at every scan point.  ``ahead``: pf, pe, pd already hold the scan points'
    values (evaluated in a batch), so only the halvings are evaluated here."""
    n = grid.shape[0]
    for k in range(n):
        pu[k] = grid[k]
        if not ahead:
            _point(k, eps, theta0, n_steps, step, t_max, buf, out, pu, pf, pe, pd)
    failed = 0
    for k in range(n):
        failed += pe[k] != 0
    if failed == n:
        return -1
    count, n_pts, budget = 0, n, _SUBDIVIDE_POINTS
    stack = np.empty((2 * _SUBDIVIDE + 4, 3), dtype=np.int64)  # (a, b, depth): depth-first, left first
    for c in range(n - 1):
        top = 0
        stack[0, 0], stack[0, 1], stack[0, 2] = c, c + 1, _SUBDIVIDE
        top = 1
        while top > 0:
            top -= 1
            a, b, depth = stack[top, 0], stack[top, 1], stack[top, 2]
            fa, fb = pf[a], pf[b]
            halve = False
            if pe[a] != 0 or pe[b] != 0:
                halve = (pe[a] == 0 or pe[b] == 0) and depth > 0 and budget > 0
            elif abs(fa) <= tol:
                br[count, 0], br[count, 1], br[count, 2], br[count, 3] = pu[a], fa, pu[a], fa
                count += 1
            elif (fa > 0) != (fb > 0):
                if abs(fb) > tol:
                    br[count, 0], br[count, 1], br[count, 2], br[count, 3] = pu[a], fa, pu[b], fb
                    count += 1
            elif depth > 0 and budget > 0 and _may_hide_roots(fa, pd[a], fb, pd[b], pu[b] - pu[a]):
                halve = True
            if halve:
                budget -= 1
                m = n_pts
                n_pts += 1
                pu[m] = 0.5 * (pu[a] + pu[b])
                _point(m, eps, theta0, n_steps, step, t_max, buf, out, pu, pf, pe, pd)
                stack[top, 0], stack[top, 1], stack[top, 2] = m, b, depth - 1
                stack[top + 1, 0], stack[top + 1, 1], stack[top + 1, 2] = a, m, depth - 1
                top += 2
    last = n - 1
    if pe[last] == 0 and abs(pf[last]) <= tol:
        br[count, 0], br[count, 1], br[count, 2], br[count, 3] = pu[last], pf[last], pu[last], pf[last]
        count += 1
    return count


@numba.njit(cache=True, nogil=True)
def _clean_side(eps, theta0, pos, f_pos, neg, f_neg, bad, n_steps, step, t_max, width, buf, out, side):
    """takeoff._clean_side: writes (pos, f_pos, neg, f_neg) into ``side``; False when there is none."""
    for which in range(2):
        e, f_e = (pos, f_pos) if which == 0 else (neg, f_neg)
        x = bad
        while abs(x - e) > width:
            m = 0.5 * (e + x)
            if _release(eps, m, theta0, n_steps, step, t_max, buf, out) != _RELEASED:
                x = m
                continue
            f = out[_XDOT]
            if (f > 0) == (f_e > 0):
                e, f_e = m, f
            else:
                if f_e > 0:
                    side[0], side[1], side[2], side[3] = e, f_e, m, f
                else:
                    side[0], side[1], side[2], side[3] = m, f, e, f_e
                return True
    return False


@numba.njit(cache=True, nogil=True)
def _refine(eps, theta0, lo, f_lo, hi, f_hi, span, n_steps, step, t_max, tol, max_iter, buf, out, res):
    """takeoff._refine without a start: res = (kind 0 root / 1 jump / 2 open, u, tau_f, apex, iterations,
    du/deps, du/dtheta0 along the root curve at u)."""
    pos, neg = (lo, hi) if f_lo > 0 else (hi, lo)
    f_pos, f_neg = max(f_lo, f_hi), min(f_lo, f_hi)
    u = lo if lo == hi else lo - f_lo * (hi - lo) / (f_hi - f_lo)
    last = np.inf
    iterations = 0
    side = np.empty(4)
    res[0], res[1], res[2], res[3] = 2.0, np.nan, np.nan, np.nan
    while iterations < max_iter:
        if _release(eps, u, theta0, n_steps, step, t_max, buf, out) != _RELEASED:
            if not _clean_side(
                eps, theta0, pos, f_pos, neg, f_neg, u, n_steps, step, t_max, _JUMP_WIDTH * span, buf, out, side
            ):
                res[0], res[1] = 1.0, u
                break
            pos, f_pos, neg, f_neg = side[0], side[1], side[2], side[3]
            u, last = pos - f_pos * (neg - pos) / (f_neg - f_pos), np.inf
            continue
        f, df = out[_XDOT], out[_DXDOT]
        iterations += 1
        res[1], res[2], res[3] = u, out[_TAU], out[_APEX]
        res[5], res[6] = -out[_DXDOT_DE] / df, -out[_DXDOT_DT] / df
        if abs(f) <= tol:
            res[0] = 0.0
            break
        if f > 0:
            pos, f_pos = u, f
        else:
            neg, f_neg = u, f
        a, c = min(pos, neg), max(pos, neg)
        if c - a <= _JUMP_WIDTH * span and min(f_pos, -f_neg) >= _JUMP_MIN:
            res[0], res[1] = 1.0, 0.5 * (a + c)
            break
        trial = u - f / df if df != 0 and math.isfinite(df) else np.nan
        if abs(f) < _JUMP_MIN and (abs(trial - u) <= 2 * _ulp(u) or c - a <= 4 * _ulp(c)):
            res[0] = 0.0
            break
        if not (a < trial < c) or abs(f) > 0.5 * last:
            trial = 0.5 * (a + c)
        last = abs(f)
        u = trial
    res[4] = iterations


@numba.njit(cache=True, nogil=True)
def _peak_in_step(z0, t0, h, p):
    """takeoff._peak_in_step: (time, y) where y' = 0 on the state RK4 step of length h from z0."""
    lo, hi = 0.0, h
    z, q = np.empty(4), np.empty(4)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if mid == lo or mid == hi:
            break
        step_state(mid, z0, p, z)
        outputs(z, p, q)
        if q[3] > 0:
            lo = mid
        else:
            hi = mid
    mid = 0.5 * (lo + hi)
    step_state(mid, z0, p, z)
    outputs(z, p, q)
    return t0 + mid, q[1]


@numba.njit(cache=True, nogil=True)
def _spring_peak(eps, u, theta0, n_steps, step, t_max):
    """takeoff.spring_peak: (ok, time, height).

    As there, a failure (collapse, non-finite state) later in the segment of ``march.SEGMENT`` steps where
    y' turns fails the peak, so that segment is run to its end, unless the energy rules a failure out.
    """
    p = np.empty(3)
    p[0], p[_U], p[2] = eps, u, theta0
    z, b, q, turn = np.empty(4), np.empty(4), np.empty(4), np.empty(4)
    initial_state(p, z)
    e = np.empty(1 + 4 + N_PARAM)
    energy(z, p, e)
    cannot_fail = e[0] < _SAFE_ENERGY
    previous = 0.0
    for a in range(0, n_steps, _SEGMENT):
        end = min(n_steps, a + _SEGMENT)
        found, t_turn, h_turn = False, 0.0, 0.0
        for k in range(a, end):
            t0 = k * step + 0.0
            t1 = t_max if k + 1 == n_steps else (k + 1) * step + 0.0
            h = t1 - t0
            step_state(h, z, p, b)
            bad = False
            for i in range(4):
                bad |= not math.isfinite(b[i])
            if bad or b[0] < _R_MIN:
                return False, np.nan, np.nan
            if not found:  # after the turn only a failure matters (it fails the whole segment there)
                outputs(b, p, q)
                if previous > 0 and q[3] <= 0:
                    found, t_turn, h_turn = True, t0, h
                    for i in range(4):
                        turn[i] = z[i]
                    if cannot_fail:
                        break
                previous = q[3]
            for i in range(4):
                z[i] = b[i]
        if found:
            t, y = _peak_in_step(turn, t_turn, h_turn, p)
            return True, t, y
    return False, np.nan, np.nan


@numba.njit(cache=True, nogil=True)
def _solve_one(
    e, th, grid, span, n_steps, step, t_max, tol, max_iter, peak, ahead, narrow, buf, out, pu, pf, pe, pd, br, res, row
):
    """One point by solve_takeoff's full search into ``row`` (fields _F_*); ``ahead`` as :func:`_scan`.

    ``narrow[c]`` (lo, f_lo, hi, f_hi, kind), where finite, is the bracket of scan cell c already narrowed
    (``map_batch.narrow_brackets``): a jump there, or Newton's bracket instead of the whole cell."""
    for j in range(_N_FIELDS):
        row[j] = np.nan
    row[_F_SCANNED] = 1
    count = _scan(e, th, grid, n_steps, step, t_max, tol, ahead, buf, out, pu, pf, pe, pd, br)
    if count < 0:
        row[_F_STATUS], row[_F_ROOTS] = _FAILED, 0
        return
    roots, open_, pick = 0, 0, np.empty(7)
    for b in range(count):
        if _narrowed(grid, narrow, br[b]) == _BATCH_JUMP:
            res[0] = 1.0  # a jump of the release map, told in the batch
        else:
            _refine(
                e, th, br[b, 0], br[b, 1], br[b, 2], br[b, 3], span, n_steps, step, t_max, tol, max_iter, buf, out, res
            )
        if res[0] != 1.0:  # a root, or open: a candidate
            if roots + open_ == 0:
                for k in range(7):
                    pick[k] = res[k]
            if res[0] == 0.0:
                roots += 1
            else:
                open_ += 1
    row[_F_ROOTS] = roots
    if roots + open_ == 0:
        row[_F_STATUS] = _DISCONTINUOUS if count > 0 else _NO_SIGN_CHANGE
    elif roots + open_ > 1:
        row[_F_STATUS] = _AMBIGUOUS
    elif pick[0] != 0.0:
        row[_F_STATUS] = _NOT_CONVERGED
    else:
        _finish(e, th, pick[1], pick[2], pick[3], pick[4], pick[5], pick[6], n_steps, step, t_max, peak, row)


@numba.njit(cache=True, nogil=True)
def _narrowed(grid, narrow, bracket):
    """Replace ``bracket`` (lo, f_lo, hi, f_hi) by its narrowed one when it is a whole scan cell that has
    one; returns that one's kind (``map_batch.NEWTON`` or ``JUMP``), or -1."""
    for c in range(narrow.shape[0]):
        if grid[c] == bracket[0] and grid[c + 1] == bracket[2] and math.isfinite(narrow[c, 0]):
            for k in range(4):
                bracket[k] = narrow[c, k]
            return narrow[c, 4]
    return -1.0


@numba.njit(cache=True, nogil=True)
def _finish(e, th, u, tau, apex, iterations, dude, dudt, n_steps, step, t_max, peak, row):
    """Store a solved point, with its spring peak when ``peak`` (status NO_SPRING_PEAK if it has none)."""
    if peak:
        ok, t_peak, y_peak = _spring_peak(e, u, th, n_steps, step, t_max)
        if not ok:
            row[_F_STATUS] = _NO_PEAK
            return
        row[_F_PEAK_T], row[_F_PEAK_Y] = t_peak, y_peak
    row[_F_STATUS] = _OK
    row[_F_U], row[_F_TAU], row[_F_APEX], row[_F_ITER] = u, tau, apex, iterations
    row[_F_DUDE], row[_F_DUDT] = dude, dudt


@numba.njit(cache=True, nogil=True)
def solve_points(
    eps, theta0, guess, ahead, narrow, grid, span, n_steps, step, t_max, tol, max_iter, peak, rows, i0, i1
):
    """Solve points i0 to i1 (eps[i], theta0[i]) into rows[i]: by Newton from guess[i] where that is
    finite and converges (:func:`_newton_from`), else by the full search; no GIL.

    ``ahead`` (n, 3, len(grid)) holds, where its first dimension is not 0, each point's x'_f, failure
    status and dx'_f/du at the scan points, evaluated in a batch: the full search then starts from them,
    and ``narrow`` (n, len(grid) - 1, 5) from the brackets narrowed there (:func:`_solve_one`).
    """
    buf = np.empty(_SEGMENT + 1)
    out = np.empty(_N_OUT)
    pu, pf, pd = np.empty(_MAX_POINTS), np.empty(_MAX_POINTS), np.empty(_MAX_POINTS)
    pe = np.zeros(_MAX_POINTS, dtype=np.int64)
    br = np.empty((_MAX_POINTS, 4))
    res = np.empty(7)
    lo, hi = grid[0], grid[grid.shape[0] - 1]
    given = ahead.shape[0] > 0
    none = np.full((grid.shape[0] - 1, 5), np.nan)
    for i in range(i0, i1):
        if math.isfinite(guess[i]):
            if _newton_from(eps[i], theta0[i], guess[i], lo, hi, n_steps, step, t_max, peak, buf, out, rows[i]):
                continue
        if given:
            for k in range(grid.shape[0]):
                pf[k], pe[k], pd[k] = ahead[i, 0, k], int(ahead[i, 1, k]), ahead[i, 2, k]
        _solve_one(
            eps[i],
            theta0[i],
            grid,
            span,
            n_steps,
            step,
            t_max,
            tol,
            max_iter,
            peak,
            given,
            narrow[i] if given else none,
            buf,
            out,
            pu,
            pf,
            pe,
            pd,
            br,
            res,
            rows[i],
        )


@numba.njit(cache=True, nogil=True)
def peak_points(eps, u, theta0, n_steps, step, t_max, t_peak, y_peak, found, i0, i1):
    """The polar spring peak (:func:`_spring_peak`) of points i0 to i1; no GIL."""
    for i in range(i0, i1):
        found[i], t_peak[i], y_peak[i] = _spring_peak(eps[i], u[i], theta0[i], n_steps, step, t_max)


@numba.njit(cache=True, nogil=True)
def _newton_from(e, th, u, lo, hi, n_steps, step, t_max, peak, buf, out, row):
    """Newton from the predicted root ``u``; True when it converged (``row`` filled), False to fall back."""
    for k in range(CONTINUATION_ITER):
        if not lo < u < hi or _release(e, u, th, n_steps, step, t_max, buf, out) != _RELEASED:
            return False
        f, df = out[_XDOT], out[_DXDOT]
        if df == 0 or not math.isfinite(df):
            return False
        du = -f / df
        if abs(du) <= CONTINUATION_STEP:
            for j in range(_N_FIELDS):
                row[j] = np.nan
            row[_F_ROOTS], row[_F_SCANNED] = 1, 0
            _finish(
                e,
                th,
                u + du,
                out[_TAU] + out[_DTAU_DU] * du,
                out[_APEX] + out[_DAPEX_DU] * du,
                k + 1,
                -out[_DXDOT_DE] / df,
                -out[_DXDOT_DT] / df,
                n_steps,
                step,
                t_max,
                peak,
                row,
            )
            return row[_F_STATUS] == _OK
        u += du
    return False


@numba.njit(cache=True, nogil=True)
def _predict(x, rows, k, slope):
    """The root at x[k] extrapolated from the solved points k-1 (and k-2: cubic Hermite) of the line."""
    x1, u1, s1 = x[k - 1], rows[k - 1, _F_U], rows[k - 1, slope]
    h = x[k] - x1
    if k < 2 or rows[k - 2, _F_STATUS] != _OK:
        return u1 + s1 * h
    x0, u0, s0 = x[k - 2], rows[k - 2, _F_U], rows[k - 2, slope]
    d = x1 - x0
    t = 1.0 + h / d  # the Hermite basis on [x0, x1] evaluated beyond x1
    t2, t3 = t * t, t * t * t
    return (2 * t3 - 3 * t2 + 1) * u0 + (t3 - 2 * t2 + t) * d * s0 + (3 * t2 - 2 * t3) * u1 + (t3 - t2) * d * s1


@numba.njit(cache=True, nogil=True)
def solve_line(eps, theta0, along_eps, grid, span, n_steps, step, t_max, tol, max_iter, peak, rows, start):
    """Points start.. of a line of the grid (eps[k], theta0[k]), each from its solved predecessor by
    Newton (:func:`_newton_from`), by the full search where that fails or the predecessor has none."""
    buf = np.empty(_SEGMENT + 1)
    out = np.empty(_N_OUT)
    pu, pf, pd = np.empty(_MAX_POINTS), np.empty(_MAX_POINTS), np.empty(_MAX_POINTS)
    pe = np.zeros(_MAX_POINTS, dtype=np.int64)
    br = np.empty((_MAX_POINTS, 4))
    res = np.empty(7)
    x = eps if along_eps else theta0
    slope = _F_DUDE if along_eps else _F_DUDT
    lo, hi = grid[0], grid[grid.shape[0] - 1]
    none = np.full((grid.shape[0] - 1, 5), np.nan)
    for k in range(start, eps.shape[0]):
        if k > 0 and rows[k - 1, _F_STATUS] == _OK:
            guess = _predict(x, rows, k, slope)
            if _newton_from(eps[k], theta0[k], guess, lo, hi, n_steps, step, t_max, peak, buf, out, rows[k]):
                continue
        _solve_one(
            eps[k],
            theta0[k],
            grid,
            span,
            n_steps,
            step,
            t_max,
            tol,
            max_iter,
            peak,
            False,
            none,
            buf,
            out,
            pu,
            pf,
            pe,
            pd,
            br,
            res,
            rows[k],
        )


# --- the public driver and its result -----------------------------------------------------------------
#: the grid's axes, and the fields every point has (NaN where its status is not 0)
AXES = ("eps", "theta0")
VALUES = ("vartheta0", "release_time", "apex_height", "spring_peak_height", "spring_peak_time")


def _read_only(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=a.dtype)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)  # array fields: equality is the arrays', not the object's
class TakeoffMap:
    """The ideal takeoff at every point of a grid eps x theta0 (arrays of shape (len(eps), len(theta0))).

    ``status`` is 0 where exactly one takeoff lies in the searched range (:data:`MESSAGES` names the
    other codes); the value fields are NaN where it is not 0.  ``apex_height`` is the free-flight apex,
    ``spring_peak_height`` the highest point with the mass kept on the spring (the paper's h).
    """

    eps: np.ndarray  # (n_eps,)
    theta0: np.ndarray  # (n_theta0,) rad
    vartheta0: np.ndarray
    release_time: np.ndarray
    apex_height: np.ndarray
    spring_peak_height: np.ndarray
    spring_peak_time: np.ndarray
    status: np.ndarray  # int8 codes of MapStatus
    roots: np.ndarray  # takeoffs found in the searched range at each point
    scanned: np.ndarray  # bool: the point ran the full search (else continuation solved it)
    dt: float
    t_max: float
    elapsed_s: float = field(default=float("nan"), compare=False)
    #: the athlete of a map computed in SI (``takeoff_map(stiffness=, ..., mass=, pole_length=)``): its mass
    #: (kg), pole_length (m) and g (m/s^2); None for a map over eps and theta0
    athlete: dict | None = None

    @property
    def shape(self) -> tuple[int, int]:
        return self.status.shape

    def __repr__(self) -> str:
        # a summary: the (len(eps), len(theta0)) arrays are in the fields and in to_pandas()
        from ..runtime.tables import span

        found = int(np.count_nonzero(self.status == 0))
        return (
            f"TakeoffMap({self.shape[0]} eps x {self.shape[1]} theta0, eps: {span(self.eps)}, "
            f"theta0: {span(self.theta0)} rad, {found} of {self.status.size} with an ideal takeoff, "
            f"vartheta0: {span(self.vartheta0)}, apex_height: {span(self.apex_height)}, dt={self.dt:g}, "
            f"t_max={self.t_max:g})"
        )

    def to_pandas(self):
        """The grid as a ``pandas.DataFrame`` (pandas is optional: ``make extras EXTRAS=tables`` in the checkout): one row
        per point (eps varying slowest), columns eps, theta0, vartheta0, release_time, apex_height,
        spring_peak_height, spring_peak_time (NaN where there is no takeoff), status, reason, roots, scanned."""
        from ..runtime.tables import pandas

        pd = pandas("TakeoffMap.to_pandas")
        eps, theta0 = np.meshgrid(self.eps, self.theta0, indexing="ij")
        data = {"eps": eps.ravel(), "theta0": theta0.ravel()}
        data.update({name: getattr(self, name).ravel() for name in VALUES})
        data["status"] = self.status.ravel()
        data["reason"] = [MESSAGES[int(c)] for c in self.status.ravel()]
        data["roots"] = self.roots.ravel()
        data["scanned"] = self.scanned.ravel()
        return pd.DataFrame(data)

    @property
    def n_failed(self) -> int:
        return int(np.count_nonzero(self.status))

    def reasons(self) -> dict[str, int]:
        """message -> number of points with that status (the statuses that occur, in code order)."""
        codes, counts = np.unique(self.status, return_counts=True)
        return {MESSAGES[int(c)]: int(n) for c, n in zip(codes, counts)}

    def reason(self, i: int, j: int) -> str:
        """The message of point (eps[i], theta0[j])."""
        return MESSAGES[int(self.status[i, j])]

    def to_dict(self) -> dict:
        """Plain lists and numbers for JSON (NaN where a point has no takeoff)."""
        out = {name: getattr(self, name).tolist() for name in (*AXES, *VALUES, "status", "roots", "scanned")}
        out.update(
            dt=self.dt, t_max=self.t_max, elapsed_s=self.elapsed_s, messages={str(k): v for k, v in MESSAGES.items()}
        )
        out["athlete"] = None if self.athlete is None else dict(self.athlete)
        return out

    def to_physical(self, vaulter: Vaulter | None = None) -> dict:
        """The map in SI units for one athlete: its mass (kg), pole length (m) and g (m/s^2) make stiffness
        k = m g / (eps R0), speed V0 = vartheta0 R0 sqrt(k/m), times in units of sqrt(m/k), heights in units
        of R0.  A map computed in SI converts for its own athlete (``vaulter`` None, or a
        :class:`polevault.Vaulter` with the same mass, pole length and g: ValueError naming both otherwise);
        a map over eps and theta0 for the ``vaulter`` given (its speed, plant angle and stiffness are not
        read: each point has its own)."""
        from ..athlete.units import checked_vaulter

        if vaulter is None:
            if self.athlete is None:
                raise ValueError(
                    "`vaulter` must be given: this map is over eps and theta0, without an athlete (pass the "
                    "polevault.Vaulter whose mass, pole length and g convert it, or compute it with "
                    "takeoff_map(stiffness=, plant_angle=, mass=, pole_length=))"
                )
            m, r0, g = (self.athlete[name] for name in ("mass", "pole_length", "g"))
        else:
            v = checked_vaulter(vaulter)
            m, r0, g = float(v.mass), float(v.pole_length), float(v.g)
            if self.athlete is not None:
                for name, x in (("mass", m), ("pole_length", r0), ("g", g)):
                    own = self.athlete[name]
                    if not math.isclose(x, own, rel_tol=1e-12):
                        raise ValueError(
                            f"`vaulter` (mass={m:g} kg, pole_length={r0:g} m, g={g:g} m/s**2) is not the athlete "
                            f"this map was computed for (mass={self.athlete['mass']:g} kg, pole_length="
                            f"{self.athlete['pole_length']:g} m, g={self.athlete['g']:g} m/s**2): its {name} "
                            "differs; call to_physical() without a vaulter, or compute the map for the other athlete"
                        )
        k = m * g / (self.eps * r0)  # (n_eps,)
        speed_unit = (r0 * np.sqrt(k / m))[:, None]
        time_unit = np.sqrt(m / k)[:, None]
        return {
            "stiffness_N_per_m": k,
            "plant_angle_rad": np.array(self.theta0),
            "speed_mps": self.vartheta0 * speed_unit,
            "release_time_s": self.release_time * time_unit,
            "apex_height_m": self.apex_height * r0,
            "spring_peak_height_m": self.spring_peak_height * r0,
            "status": np.array(self.status),
        }


def _axis(name: str, values, check) -> np.ndarray:
    """A non-empty 1-D array of finite values, each in the parameter's domain (``check`` raises)."""
    if isinstance(values, (str, bytes)):
        raise ValueError(f"`{name}` must be a non-empty 1-D sequence of numbers, got {values!r}")
    try:
        arr = np.asarray(values)
    except (TypeError, ValueError):  # ragged, or pint quantities of a unit it cannot make numbers of
        raise ValueError(f"`{name}` must be a non-empty 1-D sequence of numbers, got {validate.show(values)}") from None
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"`{name}` must be a non-empty 1-D sequence of numbers, got shape {arr.shape}")
    out = np.empty(arr.size)
    for i, v in enumerate(arr.tolist()):
        try:
            out[i] = check(v)
        except ValueError as err:
            raise ValueError(f"{err} (at {name}[{i}])") from None
    return out


def _physical_axes(stiffness, plant_angle, mass, pole_length, g) -> tuple[np.ndarray, np.ndarray, dict]:
    if mass is None or pole_length is None:
        raise ValueError("`mass` and `pole_length` must be given with `stiffness`, got None")
    from ..athlete.vaulter import UNITS, si_value  # a pint quantity as for a Vaulter (a wrong unit named)

    m = validate.positive("mass", si_value("mass", mass, UNITS["mass"]))
    r0 = validate.positive("pole_length", si_value("pole_length", pole_length, UNITS["pole_length"]))
    g = validate.positive("g", si_value("g", g, UNITS["g"]))
    k = _axis("stiffness", stiffness, lambda v: validate.positive("stiffness", v))
    eps = m * g / (k * r0)
    for i, e in enumerate(eps):
        if not SPACE["eps"].in_nominal(float(e)):
            raise ValueError(
                f"`stiffness` must give eps = m g / (k R0) in {SPACE['eps'].nominal_shown}, got "
                f"{float(k[i])!r} N/m (eps = {float(e):.6g}, at stiffness[{i}])"
            )
    th = _axis(
        "plant_angle", plant_angle, lambda v: validate.in_open("plant_angle", v, 0.0, math.pi / 2, "(0, pi/2) rad")
    )
    return eps, th, {"mass": m, "pole_length": r0, "g": g}


def _continuation(eps_axis: np.ndarray, th_axis: np.ndarray, common: tuple, dt: float, threads: int) -> np.ndarray:
    """Rows (n_eps, n_theta0, fields): the first column along eps in the polar form (:func:`solve_line`),
    then column after column all points together (:mod:`polevault.maps.continuation`), each from its row's
    extrapolated root; the points the batch does not take, in the polar form (:func:`solve_points`)."""
    n_e, n_t = eps_axis.size, th_axis.size
    grid, span, n_steps, step, t_max, tol = common[:6]
    polar = common[:-1] + (False,)  # the spring peaks come at the end, in one batch
    rows = np.full((n_e, n_t, _N_FIELDS), np.nan)
    first = np.empty((n_e, _N_FIELDS))
    solve_line(eps_axis, np.full(n_e, th_axis[0]), True, *polar, first, 0)
    rows[:, 0, :] = first
    batch = continuation.ReleaseBatch(t_max, dt, threads)
    lo, hi = grid[0], grid[grid.shape[0] - 1]
    for j in range(1, n_t):
        j0 = max(0, j - continuation.PREDICT_COLUMNS)  # the columns the prediction reads (not the whole grid)
        ok = rows[:, j0:j, _F_STATUS] == _OK
        guess = continuation.predict(th_axis[j0 : j + 1], rows[:, j0:j, _F_U], ok, rows[:, j - 1, _F_DUDT], j - j0)
        cand = np.flatnonzero(np.isfinite(guess))
        col = continuation.secant_column(batch, eps_axis[cand], float(th_axis[j]), guess[cand], lo, hi)
        keep = col["ok"] & (col["error"] <= continuation.GATE)
        took = cand[keep]
        rows[took, j, _F_STATUS], rows[took, j, _F_ROOTS], rows[took, j, _F_SCANNED] = _OK, 1, 0
        for field_, key in ((_F_U, "u"), (_F_TAU, "tau"), (_F_APEX, "apex")):
            rows[took, j, field_] = col[key][keep]
        # the rest in the polar form: Newton from the batch's root where it found one (the gated points),
        # else the full search, whose scan of the vartheta0 range is evaluated in one batch first
        start = np.full(n_e, np.nan)
        start[cand[col["ok"]]] = col["u"][col["ok"]]
        redo = np.setdiff1d(np.arange(n_e), took)
        newton, search = redo[np.isfinite(start[redo])], redo[~np.isfinite(start[redo])]
        th = np.full(n_e, th_axis[j])
        if newton.size:
            none = (np.empty((0, 3, grid.size)), np.empty((0, grid.size - 1, 5)))
            _solve_in_threads(eps_axis[newton], th[newton], start[newton], none, polar, threads, rows, newton, j)
        if search.size:
            ahead = continuation.scan_ahead(batch, eps_axis[search], float(th_axis[j]), grid)
            narrow = continuation.narrow_brackets(batch, eps_axis[search], float(th_axis[j]), grid, ahead, span, tol)
            _solve_in_threads(
                eps_axis[search], th[search], start[search], (ahead, narrow), polar, threads, rows, search, j
            )
    if common[-1]:
        _batch_peaks(eps_axis, th_axis, rows, dt, n_steps, step, t_max, threads)
    return rows


def _solve_in_threads(eps, theta0, guess, batched: tuple, common: tuple, threads: int, rows, i, j) -> None:
    """:func:`solve_points` for the points (eps[k], theta0[k]) in threads, into rows[i[k], j];
    ``batched`` is (ahead, narrow) as there."""
    out = np.empty((eps.size, _N_FIELDS))
    ensemble.share_blocks(
        eps.size, threads, lambda i0, i1: solve_points(eps, theta0, guess, *batched, *common, out, i0, i1)
    )
    rows[i, j] = out


def _batch_peaks(eps_axis, th_axis, rows, dt, n_steps, step, t_max, threads) -> None:
    """The spring peak of every solved point: in one batch where the gate keeps it, else in the polar form
    (status NO_SPRING_PEAK where it has none, as solve_takeoff raises there)."""
    i, j = np.nonzero(rows[:, :, _F_STATUS] == _OK)
    params = np.stack([eps_axis[i], rows[i, j, _F_U], th_axis[j]], axis=1)
    t, y, redo = continuation.peak_error_gate(params, dt, t_max, threads)
    k = np.flatnonzero(redo)
    if k.size:
        e, u, th = (np.ascontiguousarray(params[k, c]) for c in range(3))
        tk, yk, found = np.empty(k.size), np.empty(k.size), np.empty(k.size, dtype=np.bool_)
        ensemble.share_blocks(
            k.size, threads, lambda i0, i1: peak_points(e, u, th, n_steps, step, t_max, tk, yk, found, i0, i1)
        )
        t[k], y[k] = tk, yk
        lost = k[~found]
        for field_ in (_F_U, _F_TAU, _F_APEX, _F_ITER, _F_DUDE, _F_DUDT):  # as _finish leaves such a point
            rows[i[lost], j[lost], field_] = np.nan
        rows[i[lost], j[lost], _F_STATUS] = _NO_PEAK
    rows[i, j, _F_PEAK_T], rows[i, j, _F_PEAK_Y] = t, y


def takeoff_map(
    eps=None,
    theta0=None,
    *,
    stiffness=None,
    plant_angle=None,
    mass: float | None = None,
    pole_length: float | None = None,
    g: float = 9.81,
    dt: float = 1e-3,
    t_max: float = takeoff.T_MAX,
    tol: float = 1e-12,
    max_iter: int = 40,
    search: str = "continuation",
    spring_peak: bool = True,
    threads: int | None = None,
) -> TakeoffMap:
    """The ideal takeoff (vartheta0 with x'_f = 0 at the release) at every point of a grid.

    Parameters
    ----------
    eps, theta0 : sequences of float
        The grid's axes: static deflection and plant angle (rad, in (0, pi/2)).
    stiffness, plant_angle, mass, pole_length, g : optional
        The same for one athlete in SI units instead of ``eps``/``theta0``: pole stiffnesses k (N/m),
        plant angles (rad), mass (kg), pole length R0 (m); eps = m g / (k R0).  The result is
        nondimensional (``eps`` is the stiffness axis converted); ``TakeoffMap.to_physical`` gives SI.
    dt, t_max, tol, max_iter
        As :func:`polevault.solve_takeoff`, which every point reproduces.
    search : {"continuation", "scan"}
        "continuation" (default) solves the first column along eps by Newton from each solved neighbour,
        then every further column at once: each point's root extrapolated from its row's solved columns,
        refined by the secant method on the vectorised ensemble kernel, accepted when the secant's two
        points lie within :data:`map_batch.STEP` of it; where the lifted form's Richardson error estimate
        exceeds :data:`map_batch.GATE` the point is re-solved in the polar form, and where continuation
        fails or the neighbour has no takeoff it runs the full search.  Every value then equals
        solve_takeoff's (started at the map's root) to 1e-10, but a second takeoff that appears between
        neighbours goes unnoticed.  "scan" runs solve_takeoff's whole search at every point (its scan of
        the vartheta0 range decides whether the takeoff exists and is unique): the values and statuses
        of ``solve_takeoff(eps, theta0, accuracy=None)`` exactly, some 100 times slower.
    spring_peak : bool
        Also locate the spring peak of every solved vault (one more integration per point; a vault
        without one gets status NO_SPRING_PEAK, as solve_takeoff raises there).
    threads : int, optional
        Worker threads (default: Numba's thread count).

    Returns
    -------
    TakeoffMap
    """
    import time

    if stiffness is not None or plant_angle is not None:
        if eps is not None or theta0 is not None:
            raise ValueError("give either `eps` and `theta0` or `stiffness` and `plant_angle`, got both")
        if stiffness is None or plant_angle is None:
            raise ValueError("`stiffness` and `plant_angle` must be given together, got one of them")
        eps_axis, th_axis, athlete = _physical_axes(stiffness, plant_angle, mass, pole_length, g)
    else:
        athlete = None
        if eps is None or theta0 is None:
            raise ValueError("`eps` and `theta0` (or `stiffness` and `plant_angle`) must be given, got None")
        eps_axis = _axis("eps", eps, lambda v: SPACE.check("eps", v))
        th_axis = _axis("theta0", theta0, lambda v: SPACE.check("theta0", v))
    t_max = validate.positive("t_max", t_max)
    dt = validate.dt(dt, t_max)
    tol = takeoff.validate_tol(tol)
    max_iter = validate.integer("max_iter", max_iter, 1, MAX_ITER)
    search = validate.choice("search", search, ("scan", "continuation"))
    if not isinstance(spring_peak, (bool, np.bool_)):
        raise ValueError(f"`spring_peak` must be True or False, got {validate.show(spring_peak)}")
    threads = ensemble.default_threads() if threads is None else validate.integer("threads", threads, 1)
    n_steps = march.uniform_count(t_max, dt)
    step = t_max / n_steps  # as march.uniform_segments
    lo, hi = takeoff.SEARCH_RANGE["vartheta0"]
    grid = takeoff._scan_grid("vartheta0")
    shape = (eps_axis.size, th_axis.size)
    points = eps_axis.size * th_axis.size
    budget.require_memory(points * POINT_BYTES, f"a takeoff map of {points} points", "use fewer points")
    budget.warn_duration(
        points * POINT_SECONDS[search] * (1e-3 / dt) / threads,
        f"a takeoff map of {points} points ({search})",
        basis=f"at ~{POINT_SECONDS[search]:g} s per point per core at dt = 1e-3, on {threads} thread(s)",
        lower="the points of the axes",
    )
    common = (grid, hi - lo, n_steps, step, t_max, tol, max_iter, bool(spring_peak))
    start = time.perf_counter()
    if search == "scan":
        ee, tt = (np.ascontiguousarray(a.ravel()) for a in np.meshgrid(eps_axis, th_axis, indexing="ij"))
        rows = np.empty((ee.size, _N_FIELDS))
        guess = np.full(ee.size, np.nan)
        no_scan, no_narrow = np.empty((0, 3, grid.size)), np.empty((0, grid.size - 1, 5))
        ensemble.share_blocks(
            ee.size, threads, lambda i0, i1: solve_points(ee, tt, guess, no_scan, no_narrow, *common, rows, i0, i1)
        )
    else:
        rows = _continuation(eps_axis, th_axis, common, dt, threads).reshape(-1, _N_FIELDS)
    elapsed = time.perf_counter() - start

    def col(j: int) -> np.ndarray:
        return _read_only(rows[:, j].reshape(shape))

    return TakeoffMap(
        eps=_read_only(eps_axis),
        theta0=_read_only(th_axis),
        vartheta0=col(_F_U),
        release_time=col(_F_TAU),
        apex_height=col(_F_APEX),
        spring_peak_height=col(_F_PEAK_Y),
        spring_peak_time=col(_F_PEAK_T),
        status=_read_only(rows[:, _F_STATUS].reshape(shape).astype(np.int8)),
        roots=_read_only(rows[:, _F_ROOTS].reshape(shape).astype(np.int64)),
        scanned=_read_only(rows[:, _F_SCANNED].reshape(shape) == 1),
        dt=dt,
        t_max=t_max,
        elapsed_s=elapsed,
        athlete=athlete,
    )
