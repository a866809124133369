"""Takeoff-map continuation with every grid column solved at once.

The column of points at one theta0 is solved together: each point's root is extrapolated along its row
from the columns already solved, and refined by the secant method on x'_f, evaluated for the whole column
in one call of the ensemble block kernel (``samples.integrate_blocks``: the lifted polynomial form,
vectorised across points, about twenty times cheaper per point than the polar march with sensitivities).
The spring peaks follow in one batch (:mod:`polevault.maps.spring_peaks`).

The lifted and the polar forms (:func:`takeoff.solve_takeoff` marches the polar one) are the same
equations integrated by RK4 in other coordinates, so their results differ by RK4's discretisation error,
not by rounding.  The map keeps to ``solve_takeoff``'s numbers to :data:`AGREEMENT` by a gate: each
batched point is also evaluated at twice the step, and where that Richardson estimate of the lifted
form's own error exceeds :data:`GATE` (vaults that pass close to the pivot, soft poles), the point is
solved again in the polar form as ``solve_takeoff`` solves it.
"""

from __future__ import annotations

import numpy as np

from ..model import integrate, march
from ..uncertainty import ensemble
from . import spring_peaks

#: the first secant pair is the prediction u0 and u0 + DELTA
DELTA = 5e-8
#: a secant iterate u is accepted when both points it came from lie within this of it: the secant's
#: error is then ~ (f'' / 2 f') STEP^2 and the linear interpolation of tau_f and the apex errs as little
STEP = 1e-7
#: secant evaluations a point may spend after the first pair before it goes to the full search
ROUNDS = 6
#: RK4 is of order 4: the value at 2 dt minus the value at dt is 15 times the error at dt
_RICHARDSON = 15.0
#: largest Richardson estimate of the lifted form's error (in vartheta0, tau_f, the apex and the spring
#: peak) that the batch keeps; above it the point is solved in the polar form
GATE = 1e-12
#: what the gate gives, as measured over eps 0.001-0.95 x theta0 1-89 deg (the lifted-polar difference
#: stayed below 30 times the estimate): the map's values equal solve_takeoff's to this
AGREEMENT = 1e-10
_TAU, _XDOT, _APEX = 0, 3, 5  # columns of the release values (tau_f, x_f, y_f, x'_f, y'_f, apex)


def step_times(t_max: float, dt: float) -> np.ndarray:
    """The step times of ``march.uniform_segments`` (k * step, the last exactly t_max), in one array."""
    n_steps = march.uniform_count(t_max, dt)
    return next(march.uniform_segments(t_max, dt, size=n_steps))


class ReleaseBatch:
    """x'_f, tau_f and the apex of many vaults at once, at two step sizes (dt, and 2 dt for the gate)."""

    def __init__(self, t_max: float, dt: float, threads: int):
        self.times = step_times(t_max, dt)
        self.coarse = step_times(t_max, 2 * dt)
        self.threads = threads
        self._no_grid = np.zeros(0, dtype=np.int64)

    def values(self, eps, u, theta0, coarse: bool = False, status: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """(values (n, 6), released (n,)) at the points (eps[i], u[i], theta0[i]); with ``status``, the
        status codes (``integrate.RELEASED``, or why not) instead of ``released``."""
        params = np.ascontiguousarray(np.stack(np.broadcast_arrays(eps, u, theta0), axis=1), dtype=float)
        n = params.shape[0]
        values = np.zeros((n, 6))
        codes = np.empty(n, dtype=np.int64)
        valid = np.isfinite(params).all(axis=1)
        times = self.coarse if coarse else self.times
        ensemble.run_samples(params, valid, times, self._no_grid, True, values, codes, self.threads)
        return values, (codes if status else codes == integrate.RELEASED)


#: most solved columns the prediction of a root extrapolates from (a cubic)
PREDICT_COLUMNS = 4


def predict(x: np.ndarray, u: np.ndarray, ok: np.ndarray, slope: np.ndarray, j: int) -> np.ndarray:
    """The root of every row at column j, extrapolated by the Lagrange polynomial through the row's last
    solved columns (up to PREDICT_COLUMNS in a row, ending at j - 1); NaN where column j - 1 is not solved.

    ``x`` is the theta0 axis, ``u`` and ``ok`` (n_rows, >= j columns) the roots so far, ``slope`` (n_rows,)
    du/dtheta0 at column j - 1 where known (a single solved column then extrapolates along it).  Only the
    last PREDICT_COLUMNS columns before j are read: a caller may pass that window, with j counted in it.
    """
    n = u.shape[0]
    run = np.zeros(n, dtype=int)  # solved columns in a row ending at j - 1
    for back in range(1, min(PREDICT_COLUMNS, j) + 1):
        run += np.where(run == back - 1, ok[:, j - back], False)
    out = np.full(n, np.nan)
    for m in range(1, PREDICT_COLUMNS + 1):
        rows = run == m
        if not rows.any():
            continue
        nodes = x[j - m : j]
        weights = np.array([np.prod([(x[j] - b) / (a - b) for b in nodes if b != a]) for a in nodes])
        out[rows] = u[rows, j - m : j] @ weights
    one = (run == 1) & np.isfinite(slope)
    out[one] = u[one, j - 1] + slope[one] * (x[j] - x[j - 1])
    return out


def secant_column(batch: ReleaseBatch, eps, theta0: float, u0, lo: float, hi: float) -> dict:
    """The roots of x'_f at (eps[i], theta0) by the secant method from u0[i], all points together.

    Returns arrays: ``ok`` (accepted), ``u``, ``tau``, ``apex`` (NaN where not ok) and ``error``, the
    Richardson estimate of the lifted form's error at the root.
    """
    n = eps.shape[0]
    res = {key: np.full(n, np.nan) for key in ("u", "tau", "apex", "error")}
    res["ok"] = np.zeros(n, dtype=bool)
    if n == 0:
        return res
    both, released = batch.values(np.concatenate([eps, eps]), np.concatenate([u0, u0 + DELTA]), theta0)
    ua, ub = u0.copy(), u0 + DELTA
    va, vb = both[:n], both[n:]
    live = released[:n] & released[n:] & (lo < ua) & (ub < hi)
    for _ in range(ROUNDS + 1):
        idx = np.flatnonzero(live)
        if idx.size == 0:
            break
        fa, fb = va[idx, _XDOT], vb[idx, _XDOT]
        with np.errstate(divide="ignore", invalid="ignore"):
            un = ub[idx] - fb * (ub[idx] - ua[idx]) / (fb - fa)
        close = (np.abs(un - ua[idx]) <= STEP) & (np.abs(un - ub[idx]) <= STEP)
        done = idx[close]
        s = (un[close] - ub[done]) / (ub[done] - ua[done])  # linear interpolation weight beyond b
        res["ok"][done] = True
        res["u"][done] = un[close]
        for key, col in (("tau", _TAU), ("apex", _APEX)):
            res[key][done] = vb[done, col] + s * (vb[done, col] - va[done, col])
        live[done] = False
        go = idx[~close]
        un = un[~close]
        keep = np.isfinite(un) & (lo < un) & (un < hi)
        live[go[~keep]] = False
        go, un = go[keep], un[keep]
        if go.size == 0:
            continue
        vn, rel = batch.values(eps[go], un, theta0)
        ua[go], va[go] = ub[go], vb[go]
        ub[go], vb[go] = un, vn
        live[go[~rel]] = False
    done = np.flatnonzero(res["ok"])
    if done.size:
        res["error"][done] = _release_error(batch, eps[done], theta0, res, done, va[done], vb[done], ua[done], ub[done])
    return res


def _release_error(batch, eps, theta0, res, done, va, vb, ua, ub) -> np.ndarray:
    """Richardson estimate of the lifted form's error in vartheta0, tau_f and the apex at the roots."""
    coarse, released = batch.values(eps, res["u"][done], theta0, coarse=True)
    slope = (vb[:, _XDOT] - va[:, _XDOT]) / (ub - ua)
    with np.errstate(divide="ignore", invalid="ignore"):
        du = np.abs(coarse[:, _XDOT] / slope)
    err = np.maximum.reduce(
        [du, np.abs(coarse[:, _TAU] - res["tau"][done]), np.abs(coarse[:, _APEX] - res["apex"][done])]
    )
    return np.where(released, err / _RICHARDSON, np.inf)


def peak_error_gate(params: np.ndarray, dt: float, t_max: float, threads: int):
    """Spring peaks of the rows of ``params`` (eps, vartheta0, theta0) in the batch, with the rows the
    polar form must redo: (t, y, redo) where redo marks no peak found, or an estimate above GATE."""
    t, y, found = spring_peaks.spring_peaks(params, dt, t_max, threads)
    t2, y2, found2 = spring_peaks.spring_peaks(params, 2 * dt, t_max, threads)
    with np.errstate(invalid="ignore"):
        err = np.maximum(np.abs(t2 - t), np.abs(y2 - y)) / _RICHARDSON
    redo = ~(found & found2 & (err <= GATE))
    return t, y, redo


#: central-difference step of dx'_f/du at the scan points (the polar search has it exactly from the
#: sensitivities; it only decides whether a cell may hide a pair of roots)
_SCAN_H = 1e-6


def scan_ahead(batch: ReleaseBatch, eps: np.ndarray, theta0: float, grid: np.ndarray) -> np.ndarray:
    """x'_f, the failure status (0: released) and dx'_f/du of every point (eps[i], theta0) at every scan
    point of ``grid``, in one batch: (n, 3, len(grid)), for ``takeoffmap.solve_points``."""
    n, g = eps.shape[0], grid.shape[0]
    u = np.concatenate([np.tile(grid + d, n) for d in (0.0, -_SCAN_H, _SCAN_H)])
    values, codes = batch.values(np.tile(np.repeat(eps, g), 3), u, theta0, status=True)
    f = values[:, _XDOT].reshape(3, n, g)
    released = codes.reshape(3, n, g) == integrate.RELEASED
    ahead = np.empty((n, 3, g))
    ahead[:, 0] = np.where(released[0], f[0], np.nan)
    ahead[:, 1] = np.where(released[0], 0, codes.reshape(3, n, g)[0])
    with np.errstate(invalid="ignore"):
        ahead[:, 2] = np.where(released[1] & released[2], (f[2] - f[1]) / (2 * _SCAN_H), np.nan)
    return ahead


#: kinds of a narrowed bracket (the fifth column of :func:`narrow_brackets`)
NEWTON, JUMP = 0.0, 1.0
#: the narrowest bracket handed to Newton, in units of the jump test's width
HANDOFF = 1e4


def narrow_brackets(
    batch: ReleaseBatch, eps: np.ndarray, theta0: float, grid: np.ndarray, ahead: np.ndarray, span: float, tol: float
) -> np.ndarray:
    """The sign brackets between neighbouring scan points, narrowed in one batch per round:
    (n, len(grid) - 1, 5) of (lo, f_lo, hi, f_hi, kind), NaN for cells that are no bracket.

    The rules are those of the polar search's refinement (``takeoff._refine``, ``_clean_side``) without
    its Newton steps: bisect until x'_f at the midpoint is below ``takeoff.JUMP_MIN`` (a root is near:
    kind NEWTON, Newton finishes it in the polar form from the bracket left) or the bracket is as narrow
    as the jump test (``takeoff.JUMP_WIDTH`` of the range: kind JUMP where |x'_f| >= JUMP_MIN at both
    ends, else NEWTON).  A midpoint where the release fails (near a jump the release time grows past
    t_max) is cleaned up as there: bisect from each end in turn towards the failure until x'_f changes
    sign between integrable points (bisect on from there) or the end's side is within the width of the
    failing band on both sides (kind JUMP).  Each of those steps would cost the polar search one march,
    most of them to a late release or to t_max.
    """
    from ..model.takeoff import JUMP_WIDTH

    width = JUMP_WIDTH * span
    f, bad = ahead[:, 0], ahead[:, 1] != 0
    with np.errstate(invalid="ignore"):
        cell = ~bad[:, :-1] & ~bad[:, 1:] & ((f[:, :-1] > 0) != (f[:, 1:] > 0))
        cell &= (np.abs(f[:, :-1]) > tol) & (np.abs(f[:, 1:]) > tol)
    out = np.full((*cell.shape, 5), np.nan)
    i, c = np.nonzero(cell)
    if i.size == 0:
        return out
    s = _Brackets(grid[c].astype(float), f[i, c].copy(), grid[c + 1].astype(float), f[i, c + 1].copy())
    while True:
        _settle(s, width)
        live = np.flatnonzero(np.isnan(s.kind))
        if live.size == 0:
            break
        clean = s.cleaning[live]
        mid = np.where(clean, 0.5 * (s.e[live] + s.x[live]), 0.5 * (s.lo[live] + s.hi[live]))
        values, released = batch.values(eps[i[live]], mid, theta0)
        fm = values[:, _XDOT]
        _bisect(s, live[~clean], released[~clean], fm[~clean], mid[~clean], width)
        _clean(s, live[clean], released[clean], fm[clean], mid[clean])
    lo, f_lo, hi, f_hi, kind = s.lo, s.f_lo, s.hi, s.f_hi, s.kind
    _steep_roots(batch, eps[i], theta0, lo, f_lo, hi, f_hi, kind)
    back = (kind == NEWTON) & (hi - lo < HANDOFF * width)
    lo[back], f_lo[back], hi[back], f_hi[back] = s.handoff[:, back]
    _recheck_jumps(batch, eps[i], theta0, grid, c, f[i, c], f[i, c + 1], lo, f_lo, hi, f_hi, kind)
    out[i, c] = np.stack([lo, f_lo, hi, f_hi, kind], axis=1)
    return out


class _Brackets:
    """The state of :func:`narrow_brackets`, one entry per bracket: its ends (lo, f_lo, hi, f_hi), its
    decided kind (NaN while open), the last bracket at least HANDOFF wide, and the cleaning state."""

    def __init__(self, lo: np.ndarray, f_lo: np.ndarray, hi: np.ndarray, f_hi: np.ndarray):
        m = lo.size
        self.lo, self.f_lo, self.hi, self.f_hi = lo, f_lo, hi, f_hi
        self.kind = np.full(m, np.nan)
        # Newton gets the last bracket at least HANDOFF wide: narrower, the polar jump test could take a steep
        # root for a jump before Newton's steps reach it (as they do from the whole cell)
        self.handoff = np.stack([lo, f_lo, hi, f_hi])
        # cleaning state, as the polar search's: side 0 walks from the end where x'_f > 0, side 1 from the
        # other, from its end e (x'_f there f_e) towards the failing point x (first_bad: where it started)
        self.cleaning = np.zeros(m, dtype=bool)
        self.side = np.zeros(m, dtype=int)
        self.e, self.f_e, self.x, self.first_bad = np.empty(m), np.empty(m), np.empty(m), np.empty(m)


def _settle(s: _Brackets, width: float) -> None:
    """Decide the brackets that a round left decided: a bisected bracket as narrow as the jump test; a
    cleaning side within the width of the failure (then the other side, or a jump when both are)."""
    from ..model.takeoff import JUMP_MIN

    narrow = np.isnan(s.kind) & ~s.cleaning & (s.hi - s.lo <= width)
    s.kind[narrow] = np.where(np.minimum(np.abs(s.f_lo[narrow]), np.abs(s.f_hi[narrow])) >= JUMP_MIN, JUMP, NEWTON)
    done_side = s.cleaning & (np.abs(s.x - s.e) <= width)
    second = done_side & (s.side == 0)
    neg_lo = second & (s.f_lo < 0)
    s.side[second], s.x[second] = 1, s.first_bad[second]
    s.e[second] = np.where(neg_lo[second], s.lo[second], s.hi[second])
    s.f_e[second] = np.where(neg_lo[second], s.f_lo[second], s.f_hi[second])
    both = done_side & (s.side == 1) & ~second
    s.kind[both], s.cleaning[both] = JUMP, False


def _bisect(s: _Brackets, k: np.ndarray, ok: np.ndarray, fk: np.ndarray, mk: np.ndarray, width: float) -> None:
    """One bisection step of brackets ``k`` (x'_f ``fk`` at their midpoints ``mk``, released where ``ok``):
    a root near the midpoint is Newton's; a failing midpoint starts cleaning; else keep the half with the
    sign change."""
    from ..model.takeoff import JUMP_MIN

    near = ok & (np.abs(fk) < JUMP_MIN)
    s.kind[k[near]] = NEWTON
    failed = k[~ok]
    s.cleaning[failed], s.side[failed], s.x[failed], s.first_bad[failed] = True, 0, mk[~ok], mk[~ok]
    pos_lo = s.f_lo[failed] > 0
    s.e[failed] = np.where(pos_lo, s.lo[failed], s.hi[failed])
    s.f_e[failed] = np.where(pos_lo, s.f_lo[failed], s.f_hi[failed])
    go, fk, mk = k[ok & ~near], fk[ok & ~near], mk[ok & ~near]
    up = (fk > 0) == (s.f_lo[go] > 0)  # the sign change is in the upper half
    s.lo[go[up]], s.f_lo[go[up]] = mk[up], fk[up]
    s.hi[go[~up]], s.f_hi[go[~up]] = mk[~up], fk[~up]
    wide = go[s.hi[go] - s.lo[go] >= HANDOFF * width]
    s.handoff[:, wide] = s.lo[wide], s.f_lo[wide], s.hi[wide], s.f_hi[wide]


def _clean(s: _Brackets, k: np.ndarray, ok: np.ndarray, fk: np.ndarray, mk: np.ndarray) -> None:
    """One cleaning step of brackets ``k`` (midpoints between e and the failure x): a failing midpoint is
    the new x, one of e's sign the new e, one of the other sign a bracket to bisect again."""
    s.x[k[~ok]] = mk[~ok]
    same = ok & ((fk > 0) == (s.f_e[k] > 0))
    s.e[k[same]], s.f_e[k[same]] = mk[same], fk[same]
    found = k[ok & ~same]  # a sign change between e and the midpoint: bisect there
    fm_found, m_found = fk[ok & ~same], mk[ok & ~same]
    e_below = s.e[found] < m_found  # the new bracket, its ends in order
    s.lo[found] = np.where(e_below, s.e[found], m_found)
    s.f_lo[found] = np.where(e_below, s.f_e[found], fm_found)
    s.hi[found] = np.where(e_below, m_found, s.e[found])
    s.f_hi[found] = np.where(e_below, fm_found, s.f_e[found])
    s.cleaning[found] = False
    s.handoff[:, found] = s.lo[found], s.f_lo[found], s.hi[found], s.f_hi[found]


def _steep_roots(batch, eps, theta0, lo, f_lo, hi, f_hi, kind) -> None:
    """A root steeper than the jump test's width tells (|x'_f| >= JUMP_MIN at both ends of the narrowest
    bracket) is no jump: the secant point of the bracket lands on it (x'_f far below the ends'), where
    across a jump x'_f is one branch's value.  The polar search tells them apart by its Newton steps."""
    k = np.flatnonzero((kind == JUMP) & np.isfinite(f_lo) & np.isfinite(f_hi))
    if k.size == 0:
        return
    u = lo[k] - f_lo[k] * (hi[k] - lo[k]) / (f_hi[k] - f_lo[k])
    values, released = batch.values(eps[k], u, theta0)
    smooth = released & (np.abs(values[:, _XDOT]) < 0.01 * np.minimum(np.abs(f_lo[k]), np.abs(f_hi[k])))
    kind[k[smooth]] = NEWTON


#: interior points at which a scan cell told a jump is sampled again for other sign changes
_RECHECK_POINTS = 16


def _recheck_jumps(batch, eps, theta0, grid, c, f_a, f_b, lo, f_lo, hi, f_hi, kind) -> None:
    """Bisection follows one of the sign changes in a cell; where the cell told a jump has others too (a
    root beside the jump), give the polar search back the whole cell, whose Newton steps find the root."""
    k = np.flatnonzero(kind == JUMP)
    if k.size == 0:
        return
    t = np.linspace(0.0, 1.0, _RECHECK_POINTS + 2)[1:-1]
    u = grid[c[k], None] + (grid[c[k] + 1] - grid[c[k]])[:, None] * t[None, :]
    values, released = batch.values(np.repeat(eps[k], t.size), u.ravel(), theta0)
    fu = np.where(released, values[:, _XDOT], np.nan).reshape(k.size, t.size)
    path = np.concatenate([f_a[k, None], fu, f_b[k, None]], axis=1)
    changes = np.zeros(k.size, dtype=int)
    for row in range(k.size):
        signs = np.sign(path[row][np.isfinite(path[row])])
        changes[row] = np.count_nonzero(signs[1:] != signs[:-1])
    more = k[changes > 1]
    lo[more], f_lo[more], hi[more], f_hi[more] = grid[c[more]], f_a[more], grid[c[more] + 1], f_b[more]
    kind[more] = NEWTON
