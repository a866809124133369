"""The jitted search for the ideal takeoff at one point of a takeoff map, and its vocabulary.

Every grid point runs, in one jitted kernel without the GIL, the search of :func:`takeoff.solve_takeoff`
for ``unknown="vartheta0"`` without a start: the scan of ``takeoff.SEARCH_RANGE`` at
``takeoff.SCAN_POINTS`` points (cells that may hide a pair of roots halved as there), Newton inside
each sign bracket (bisection when a step leaves it or stalls, a jump told from a root as there), and the
spring peak of the solved vault.  The arithmetic is that of the per-call solver (the same generated
first-order RK4 system, step grid and event location), so a point returns the root ``solve_takeoff``
returns with ``accuracy=None``, and a point where ``solve_takeoff`` raises gets a :class:`MapStatus`
that names the reason instead of a number.  A point with a predicted root (continuation) first tries
Newton from it (:func:`solve_line`, :func:`solve_points`).

Each point's result is one row of :data:`N_FIELDS` floats, indexed by the ``F_*`` constants.
"""

from __future__ import annotations

import math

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
from ..runtime.status import MAP_MESSAGES, MapStatus
from . import continuation, spring_peaks

#: code -> message of a map point's status (:class:`~polevault.runtime.status.MapStatus`)
MESSAGES = MAP_MESSAGES

_OK, _NO_SIGN_CHANGE, _DISCONTINUOUS, _AMBIGUOUS, _NOT_CONVERGED, _FAILED, _NO_PEAK = (int(s) for s in MapStatus)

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
F_STATUS, F_U, F_TAU, F_APEX, F_PEAK_T, F_PEAK_Y, F_ROOTS, F_ITER, F_DUDE, F_DUDT, F_SCANNED = range(11)
N_FIELDS = 11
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
    (``continuation.narrow_brackets``): a jump there, or Newton's bracket instead of the whole cell."""
    for j in range(N_FIELDS):
        row[j] = np.nan
    row[F_SCANNED] = 1
    count = _scan(e, th, grid, n_steps, step, t_max, tol, ahead, buf, out, pu, pf, pe, pd, br)
    if count < 0:
        row[F_STATUS], row[F_ROOTS] = _FAILED, 0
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
    row[F_ROOTS] = roots
    if roots + open_ == 0:
        row[F_STATUS] = _DISCONTINUOUS if count > 0 else _NO_SIGN_CHANGE
    elif roots + open_ > 1:
        row[F_STATUS] = _AMBIGUOUS
    elif pick[0] != 0.0:
        row[F_STATUS] = _NOT_CONVERGED
    else:
        _finish(e, th, pick[1], pick[2], pick[3], pick[4], pick[5], pick[6], n_steps, step, t_max, peak, row)


@numba.njit(cache=True, nogil=True)
def _narrowed(grid, narrow, bracket):
    """Replace ``bracket`` (lo, f_lo, hi, f_hi) by its narrowed one when it is a whole scan cell that has
    one; returns that one's kind (``continuation.NEWTON`` or ``JUMP``), or -1."""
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
            row[F_STATUS] = _NO_PEAK
            return
        row[F_PEAK_T], row[F_PEAK_Y] = t_peak, y_peak
    row[F_STATUS] = _OK
    row[F_U], row[F_TAU], row[F_APEX], row[F_ITER] = u, tau, apex, iterations
    row[F_DUDE], row[F_DUDT] = dude, dudt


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
            for j in range(N_FIELDS):
                row[j] = np.nan
            row[F_ROOTS], row[F_SCANNED] = 1, 0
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
            return row[F_STATUS] == _OK
        u += du
    return False


@numba.njit(cache=True, nogil=True)
def _predict(x, rows, k, slope):
    """The root at x[k] extrapolated from the solved points k-1 (and k-2: cubic Hermite) of the line."""
    x1, u1, s1 = x[k - 1], rows[k - 1, F_U], rows[k - 1, slope]
    h = x[k] - x1
    if k < 2 or rows[k - 2, F_STATUS] != _OK:
        return u1 + s1 * h
    x0, u0, s0 = x[k - 2], rows[k - 2, F_U], rows[k - 2, slope]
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
    slope = F_DUDE if along_eps else F_DUDT
    lo, hi = grid[0], grid[grid.shape[0] - 1]
    none = np.full((grid.shape[0] - 1, 5), np.nan)
    for k in range(start, eps.shape[0]):
        if k > 0 and rows[k - 1, F_STATUS] == _OK:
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
