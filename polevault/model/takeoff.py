"""The takeoff two-point boundary-value problem (the paper's TPBVP) by shooting with Newton.

Unknown u (vartheta0 by default; theta0 or eps likewise) such that the horizontal velocity at the
release vanishes: x'(tau_f(u); u) = 0.  The release map u -> x'_f can have several roots in the searched
range, and jumps where the release switches branch (the spring's re-extension turns tangent and the
release moves to a later crossing).  So a scan of the range (x'_f and dx'_f/du at SCAN_POINTS points,
halving the cells that may hide a pair of roots) first collects every sign change; Newton, kept inside
each sign bracket, then tells a root (|x'_f| -> 0) from a jump (the bracket shrinks while |x'_f| does
not).  The derivative dx'_f/du comes from the generated event
sensitivities (the moving release time included), so Newton converges quadratically.  With a start the
root nearest it is returned; without one the root must be the only one.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from contextlib import AbstractContextManager
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..runtime import compile_ahead, validate
from . import integrate, kernels, march, physical, rk4
from .parameters import SPACE

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

UNKNOWNS = ("vartheta0", "theta0", "eps")
#: search ranges (open at the bounds) of each unknown
SEARCH_RANGE = {"vartheta0": (0.05, 3.0), "theta0": (math.radians(5.0), math.radians(85.0)), "eps": (0.005, 0.6)}
#: the horizon within which the release must happen: the one default of every solver, trajectory and
#: ensemble (nondimensional time; the paper's vaults release by tau of about 3)
T_MAX = 30.0
_XDOT = kernels.RELEASE_NAMES.index("xdot_f")  # row of x'_f in Release.gradient
#: default largest Richardson estimate of a takeoff's error (see :func:`solve_takeoff`'s ``accuracy``):
#: the paper's vault estimates 4e-14 at dt = 1e-3, a vault passing 0.001 of the pivot 6e-3
ACCURACY = 1e-9
#: most halvings of the step :func:`solve_takeoff` makes to reach ``accuracy`` (dt = 1e-3 -> 3.9e-6)
MAX_HALVINGS = 8
#: RK4 is of order 4: the value at 2 h minus the value at h is 15 times the error at h
_RICHARDSON = 15.0


class TakeoffAccuracyWarning(UserWarning):
    """A takeoff's estimated RK4 error still exceeds the accuracy asked for after the step's halvings."""


def validate_tol(value: object) -> float:
    """``tol``, |x'_f| at a root, in (0, JUMP_MIN): a jump of the release map keeps |x'_f| >= JUMP_MIN on
    both sides, so a larger tolerance takes points beside a jump (or every scanned point) for roots."""
    x = validate.finite("tol", value)
    if not 0 < x < JUMP_MIN:
        raise ValueError(
            f"`tol` must be in (0, {JUMP_MIN:g}) (|x'_f| at a root; at {JUMP_MIN:g} and above, points beside a "
            f"jump of the release map, or every scanned point, would count as roots), got {validate.show(value)}"
        )
    return x


@dataclass(frozen=True)
class Release:
    """Outcomes at the release of one parameter set, with first-order derivatives."""

    p: tuple[float, ...]  # in the order of parameters.SPACE
    tau_f: float
    state: tuple[float, float, float, float]
    outcomes: dict[str, float]  # name -> value, names kernels.RELEASE_NAMES
    gradient: np.ndarray  # (n_release, n_param): d outcome / d p


def _to_release(
    system: int,
    initial: Callable[[np.ndarray, np.ndarray], None],
    size: int,
    p: ArrayLike,
    dt: float,
    t_max: float,
    locate: bool = True,
) -> tuple[np.ndarray, float, np.ndarray]:
    """(p, tau_f, state at the release) of ``system`` started from ``initial(p)``; raises if it never releases."""
    t_max = validate.positive("t_max", t_max)
    dt = validate.dt(dt, t_max)
    p = np.asarray(p, dtype=float)
    z0 = np.empty(size)
    initial(p, z0)
    status, _, tau, event, _ = march.march(system, z0, p, march.uniform_segments(t_max, dt), True, locate=locate)
    integrate.raise_for_status(status, tau, _where(p), horizon="t_max")
    return p, tau, event


def _where(p: Sequence[float] | np.ndarray) -> str:
    return SPACE.where(p)


def release(p: ArrayLike, *, dt: float = 1e-3, t_max: float = T_MAX, locate: bool = True) -> Release:
    """Integrate the first-order augmented system to the release and evaluate the event kernels."""
    p, tau, event = _to_release(rk4.SENS1, kernels.initial_sens1, kernels.N_SENS1, p, dt, t_max, locate)
    out = np.empty(kernels.N_RELEASE * (1 + kernels.N_PARAM))
    kernels.release_sens1(tau, event, p, out)
    n = kernels.N_RELEASE
    grad = out[n:].reshape(kernels.N_PARAM, n).T.copy()
    return Release(tuple(p), tau, tuple(event[:4]), dict(zip(kernels.RELEASE_NAMES, out[:n])), grad)


def release_state(p: ArrayLike, *, dt: float = 1e-3, t_max: float = T_MAX) -> tuple[float, np.ndarray]:
    """Release time and Cartesian outputs (x, y, x', y') at the release, from the state alone.

    The same RK4 and event location as :func:`release` without the sensitivities (a quarter of the
    slots), for callers that need only where and when the nominal vault releases.
    """
    p, tau, event = _to_release(rk4.STATE, kernels.initial_state, kernels.N_STATE, p, dt, t_max)
    q = np.empty(kernels.N_OUTPUT)
    kernels.outputs(event, p, q)
    return tau, q


@dataclass(frozen=True)
class Takeoff:
    """The ideal takeoff: x' = 0 at the release.

    ``apex_height`` is the free-flight apex after the release (y_f + y'_f^2/(2 eps)); the paper's
    "maximum height h = 1.191" is ``spring_peak_height``, the highest point of y if the mass stays on
    the spring, reached at ``spring_peak_time``.  ``other_roots`` are the further takeoffs the scan of
    the searched range found (a start chose between them).
    """

    eps: float
    theta0: float
    vartheta0: float
    unknown: str
    release_time: float
    release: dict[str, float]  # x, y, xdot, ydot at the release
    apex_height: float
    apex_time: float
    spring_peak_height: float
    spring_peak_time: float
    iterations: int
    converged: bool
    residuals: tuple[float, ...]  # |x'_f| after each Newton iterate
    dt: float
    energy: float = field(default=float("nan"))
    other_roots: tuple[float, ...] = ()
    #: Richardson estimate of the largest error of the values above at ``dt`` (NaN: not estimated)
    error_estimate: float = float("nan")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def to_physical(self, vaulter: object) -> dict[str, Any]:  # a Vaulter, checked by the athlete layer above
        """This result in SI units for ``vaulter`` (a :class:`~polevault.Vaulter`), names carrying the unit;
        see :func:`polevault.athlete.units.takeoff_to_physical`."""
        return physical.to_physical(self, vaulter)


class NoTakeoff(ValueError):
    """No takeoff in the searched range; ``jumps`` holds (u, x'_f left of u, x'_f right of u) for each
    place where x'_f changes sign without passing through zero (the release switches branch there)."""

    def __init__(self, message: str, unknown: str, jumps: Sequence[tuple[float, float, float]] = ()) -> None:
        super().__init__(message)
        self.unknown = unknown
        self.jumps = tuple(jumps)


class AmbiguousTakeoff(ValueError):
    """Several takeoffs in the searched range and no start to choose between them (``roots``)."""

    def __init__(self, message: str, unknown: str, roots: Sequence[float]) -> None:
        super().__init__(message)
        self.unknown = unknown
        self.roots = tuple(roots)


#: points of the scan of the searched range (a root pair closer than its spacing shows no sign change)
SCAN_POINTS = 60
#: a sign bracket this narrow (relative to the searched range) with |x'_f| >= JUMP_MIN at both ends is a jump
JUMP_WIDTH = 1e-9
JUMP_MIN = 1e-6


@dataclass
class _Bracket:
    """One sign change of x'_f found by the scan, and what Newton made of it."""

    lo: float
    f_lo: float
    hi: float
    f_hi: float
    kind: str = "open"  # "root", "jump" (no zero inside: the release map is discontinuous), "open" (budget ran out)
    u: float = math.nan  # the root, the jump, or Newton's last iterate
    rel: Release | None = None
    residuals: list[float] = field(default_factory=list)
    failure: str = ""  # an integration failure met inside the bracket


def _residual(unknown: str, u: float, base: dict[str, float], dt: float, t_max: float) -> tuple[float, float, Release]:
    """x'_f, dx'_f/du and the release they came from, at ``unknown = u``."""
    values = dict(base, **{unknown: u})
    rel = release(SPACE.vector(values), dt=dt, t_max=t_max)
    j = kernels.PARAM_INDEX[unknown]
    return rel.outcomes["xdot_f"], rel.gradient[_XDOT, j], rel


def _known(eps: float | None, theta0: float | None, vartheta0: float | None, unknown: str) -> dict[str, Any]:
    """The validated known parameters (the unknown's entry is None)."""
    base: dict[str, Any] = dict.fromkeys(SPACE.names)
    if unknown != "eps":
        base["eps"] = SPACE.check("eps", SPACE["eps"].default if eps is None else eps)
    if unknown != "theta0":
        base["theta0"] = SPACE.check("theta0", SPACE["theta0"].default if theta0 is None else theta0)
    if unknown != "vartheta0":
        if vartheta0 is None:
            raise ValueError(f"`vartheta0` must be given when solving for {unknown!r}, got None")
        base["vartheta0"] = SPACE.check("vartheta0", vartheta0)
    return base


def _newton_start(unknown: str, start: float | None, given: float | None) -> float | None:
    """Newton's start (``start``, else the unknown's own argument), checked against the searched range."""
    label, value = ("start", start) if start is not None else (unknown, given)
    if value is None:
        return None
    x = validate.finite(label, value)
    lo, hi = SEARCH_RANGE[unknown]
    if not lo < x < hi:
        raise ValueError(
            f"`{label}` is Newton's start for {unknown} and must lie in its searched range "
            f"({lo:.6g}, {hi:.6g}), got {x!r}"
        )
    return x


def solve_takeoff(
    eps: float | None = None,
    theta0: float | None = None,
    *,
    unknown: str = "vartheta0",
    vartheta0: float | None = None,
    dt: float = 1e-3,
    tol: float = 1e-12,
    max_iter: int = 40,
    start: float | None = None,
    t_max: float = T_MAX,
    accuracy: float | None = ACCURACY,
) -> Takeoff:
    """Solve x'(tau_f) = 0 for ``unknown`` given the other two parameters.

    Parameters
    ----------
    eps, theta0, vartheta0 : float
        The known parameters; eps and theta0 default to the paper's 0.1 and pi/6 when known.  theta0 in
        radians, in (0, pi/2).  The unknown's own argument, if given and ``start`` is None, is Newton's
        start.
    unknown : {"vartheta0", "theta0", "eps"}
    dt : float
        RK4 step; the release is located inside its step.  Where the Richardson estimate of the step's
        error exceeds ``accuracy`` the step is halved (the result's ``dt`` is the step it used).
    tol : float
        Convergence when |x'_f| <= tol, in (0, JUMP_MIN): x'_f of a jump of the release map stays
        above JUMP_MIN on both sides, so a larger ``tol`` would take points beside a jump (or every
        scanned point) for roots.
    max_iter : int
        Newton iterations allowed per sign bracket.
    start : float, optional
        Newton's start, in ``SEARCH_RANGE[unknown]``: the root nearest it is returned.  Without a start
        the range's only root is returned, and several raise :class:`AmbiguousTakeoff` listing them.
    t_max : float
        Horizon within which the release must happen.
    accuracy : float or None
        Largest estimated error of the result kept: the root and every value at the step ``h`` are
        compared with those at ``2 h`` (RK4 is of order 4, so their difference over 15 estimates the
        error at ``h``: in the unknown, x'_f, the release time and state, the apex and the spring
        peak), and while the estimate exceeds ``accuracy`` the step is halved and the root polished by
        Newton at the new step, at most MAX_HALVINGS times (then :class:`TakeoffAccuracyWarning`).
        Vaults that pass within a few thousandths of the pivot need it; the paper's keeps ``dt``.
        None keeps ``dt`` without estimating.

    Warns
    -----
    TakeoffAccuracyWarning
        The estimate still exceeds ``accuracy`` after MAX_HALVINGS halvings (``error_estimate`` says
        how far).

    Raises
    ------
    NoTakeoff
        x'_f does not change sign in the searched range, or only by jumping (no root).
    AmbiguousTakeoff
        Several roots and no start.
    RuntimeError
        The iteration budget ran out before the chosen root was reached.
    """
    accuracy = None if accuracy is None else validate.positive("accuracy", accuracy)
    with _peak_compiling_ahead():
        pick, found, others = _solve(
            eps, theta0, vartheta0, unknown=unknown, dt=dt, tol=tol, max_iter=max_iter, start=start, t_max=t_max
        )
    rel, peak, step, error = _accurate(unknown, found, dt, t_max, tol, max_iter, accuracy)
    return _takeoff(unknown, rel, peak, step, error, len(pick.residuals), pick.residuals, others)


def _peak_compiling_ahead() -> AbstractContextManager[None]:
    """On a cold cache, compile the spring peak's state march in a forked child while the body (Newton on
    the first-order system) compiles its own kernels, then wait for it: :func:`spring_peak` then loads
    them from the cache it wrote (about 1.5 s of a cold ``polevault takeoff`` on a second core)."""
    return compile_ahead.ahead(
        lambda: spring_peak(np.array([0.1, 0.4318, math.pi / 6]), dt=0.1, t_max=T_MAX),  # few steps: the signatures
        integrate.run_state,
    )


def ideal_release(
    eps: float | None = None,
    theta0: float | None = None,
    *,
    unknown: str = "vartheta0",
    vartheta0: float | None = None,
    dt: float = 1e-3,
    t_max: float = T_MAX,
) -> Release:
    """The :class:`Release` of the ideal takeoff, as :func:`solve_takeoff` solves it, without the
    spring peak and the other reporting: for drivers that need only the solved parameters and where and
    when the nominal vault releases (a cold start then compiles no spring-peak kernels)."""
    return _solve(eps, theta0, vartheta0, unknown=unknown, dt=dt, tol=1e-12, max_iter=40, start=None, t_max=t_max)[1]


def _solve(
    eps: float | None,
    theta0: float | None,
    vartheta0: float | None,
    *,
    unknown: str,
    dt: float,
    tol: float,
    max_iter: int,
    start: float | None,
    t_max: float,
) -> tuple[_Bracket, Release, tuple[float, ...]]:
    """The chosen root's bracket, its release and the other roots found (validation, scan, Newton per
    bracket)."""
    validate.choice("unknown", unknown, UNKNOWNS)
    t_max = validate.positive("t_max", t_max)
    dt = validate.dt(dt, t_max)
    tol = validate_tol(tol)
    max_iter = validate.integer("max_iter", max_iter, 1)
    base = _known(eps, theta0, vartheta0, unknown)
    u0 = _newton_start(unknown, start, dict(eps=eps, theta0=theta0, vartheta0=vartheta0)[unknown])
    found, values = _sign_changes(unknown, base, dt, t_max, tol)
    brackets = [_refine(unknown, b, u0, base, dt, t_max, tol, max_iter) for b in found]
    candidates = [b for b in brackets if b.kind != "jump"]
    if not candidates:
        raise NoTakeoff(
            _no_root_message(unknown, base, brackets, values), unknown, [(b.u, b.f_lo, b.f_hi) for b in brackets]
        )
    if u0 is None and len(candidates) > 1:
        shown = ", ".join(f"{b.u:.10g}" for b in candidates)
        raise AmbiguousTakeoff(
            f"several takeoff solutions for `{unknown}` in the searched range {_range(unknown)}: {shown} "
            f"({_known_text(unknown, base)}); pass `{unknown}` near the one you want as Newton's start",
            unknown,
            [b.u for b in candidates],
        )
    pick = min(candidates, key=lambda b: abs(b.u - u0)) if u0 is not None else candidates[0]
    if pick.kind == "open":
        raise RuntimeError(
            f"the iteration budget ran out (max_iter = {max_iter}) before |x'_f| <= {tol:g}: "
            f"|x'_f| = {pick.residuals[-1]:.3g} at {unknown} = {pick.u:.10g}; x'_f changes sign in "
            f"({pick.lo:.10g}, {pick.hi:.10g}), so raise `max_iter` (or `tol`)"
        )
    others = tuple(float(b.u) for b in candidates if b is not pick and b.kind == "root")
    assert pick.rel is not None  # a root's bracket holds the release Newton converged to
    return pick, pick.rel, others


def _range(unknown: str) -> str:
    lo, hi = SEARCH_RANGE[unknown]
    return f"({lo:.6g}, {hi:.6g})"


def _known_text(unknown: str, base: dict) -> str:
    return ", ".join(f"{k}={v:.6g}" for k, v in base.items() if k != unknown)


def _sign_changes(unknown: str, base: dict, dt: float, t_max: float, tol: float) -> tuple[list[_Bracket], list]:
    """Brackets of every sign change of x'_f found by a scan of the range, and the scanned values (the
    IntegrationError where the integration failed).

    A point where the integration fails (no release, collapse) breaks the chain: no bracket spans it,
    and a cell with one failing end is halved towards the failing region's edge.  If it fails
    everywhere, that failure is raised (it is not about this unknown).  A cell whose ends have one sign
    may still hide a pair of roots (:func:`_may_hide_roots`, from x'_f and dx'_f/du at the ends): it is
    halved until the sign change shows, or SUBDIVIDE levels deep.
    """
    grid = _scan_grid(unknown)
    points = [_point(unknown, float(u), base, dt, t_max) for u in grid]
    values = [pt[1] if pt[2] is None else pt[2] for pt in points]  # x'_f, or the failure
    if all(pt[2] is not None for pt in points):
        err = points[0][2]
        raise integrate.IntegrationError(f"{err}; and so at every scanned {unknown} in {_range(unknown)}", err.status)
    out: list[_Bracket] = []
    budget = [SUBDIVIDE_POINTS]
    for a, b in zip(points[:-1], points[1:]):
        _cell(unknown, a, b, base, dt, t_max, tol, SUBDIVIDE, budget, out)
    last = points[-1]
    if last[2] is None and abs(last[1]) <= tol:
        out.append(_Bracket(last[0], last[1], last[0], last[1]))
    return out, values


def _scan_grid(unknown: str) -> np.ndarray:
    """SCAN_POINTS points spanning the open search range, its ends nudged inside (a root near an end is
    bracketed too)."""
    lo, hi = SEARCH_RANGE[unknown]
    grid = np.linspace(lo, hi, SCAN_POINTS)
    grid[[0, -1]] = lo + SCAN_END * (hi - lo), hi - SCAN_END * (hi - lo)
    return grid


#: how far inside the open search range the scan's first and last points are (relative to its width)
SCAN_END = 1e-6
#: halvings of a scan cell that looks as if it hides a pair of roots, and the points they may add in all
SUBDIVIDE = 6
SUBDIVIDE_POINTS = 60


def _point(unknown: str, u: float, base: dict, dt: float, t_max: float) -> tuple:
    """(u, x'_f, failure or None, dx'_f/du) at one scan point."""
    try:
        f, df, _ = _residual(unknown, u, base, dt, t_max)
    except integrate.IntegrationError as err:
        return u, math.nan, err, math.nan
    return u, float(f), None, float(df)


def _cell(
    unknown: str,
    a: tuple,
    b: tuple,
    base: dict,
    dt: float,
    t_max: float,
    tol: float,
    depth: int,
    budget: list,
    out: list,
) -> None:
    """Append the brackets of scan cell [a, b] (points from :func:`_point`) to ``out``; ``budget[0]`` is
    the number of points subdivision may still add."""
    (ua, fa, ea, da), (ub, fb, eb, db) = a, b
    if ea is not None or eb is not None:
        # the integration fails at one end: halve, so a root next to the failing region still shows
        if (ea is None or eb is None) and depth > 0 and budget[0] > 0:
            _halve(unknown, a, b, base, dt, t_max, tol, depth, budget, out)
        return
    if abs(fa) <= tol:  # a scan point on the root: a bracket of width 0 (Newton confirms it at once)
        out.append(_Bracket(ua, fa, ua, fa))
    elif (fa > 0) != (fb > 0):
        if abs(fb) > tol:
            out.append(_Bracket(ua, fa, ub, fb))
    elif depth > 0 and budget[0] > 0 and _may_hide_roots(fa, da, fb, db, ub - ua):
        _halve(unknown, a, b, base, dt, t_max, tol, depth, budget, out)


def _halve(
    unknown: str,
    a: tuple,
    b: tuple,
    base: dict,
    dt: float,
    t_max: float,
    tol: float,
    depth: int,
    budget: list,
    out: list,
) -> None:
    """:func:`_cell` on both halves of [a, b]."""
    budget[0] -= 1
    m = _point(unknown, 0.5 * (a[0] + b[0]), base, dt, t_max)
    _cell(unknown, a, m, base, dt, t_max, tol, depth - 1, budget, out)
    _cell(unknown, m, b, base, dt, t_max, tol, depth - 1, budget, out)


def _may_hide_roots(fa: float, da: float, fb: float, db: float, h: float) -> bool:
    """Whether f, of one sign at both ends of a cell of width h, may cross zero twice inside: the tangent
    at an end crosses zero inside the cell, or the cubic Hermite interpolant of (f, f') changes sign."""
    if (da and 0 < -fa / da < h) or (db and 0 < fb / db < h):
        return True
    t = np.linspace(0.0, 1.0, 17)[1:-1]
    cubic = (
        (2 * t**3 - 3 * t**2 + 1) * fa
        + (t**3 - 2 * t**2 + t) * h * da
        + (3 * t**2 - 2 * t**3) * fb
        + (t**3 - t**2) * h * db
    )
    return bool(np.any(np.sign(cubic) == -np.sign(fa)))


def _refine(
    unknown: str,
    b: _Bracket,
    u0: float | None,
    base: dict[str, float],
    dt: float,
    t_max: float,
    tol: float,
    max_iter: int,
) -> _Bracket:
    """Newton inside the bracket (bisection when a step leaves it or stalls): a root, a jump, or open."""
    pos, neg = (b.lo, b.hi) if b.f_lo > 0 else (b.hi, b.lo)
    f_pos, f_neg = max(b.f_lo, b.f_hi), min(b.f_lo, b.f_hi)
    if b.lo == b.hi:
        u = b.lo
    elif u0 is not None and b.lo < u0 < b.hi:
        u = u0
    else:  # regula falsi: where the chord through the bracket's ends crosses zero
        u = b.lo - b.f_lo * (b.hi - b.lo) / (b.f_hi - b.f_lo)
    span = SEARCH_RANGE[unknown][1] - SEARCH_RANGE[unknown][0]
    last = math.inf
    while len(b.residuals) < max_iter:
        try:
            f, df, rel = _residual(unknown, u, base, dt, t_max)
        except integrate.IntegrationError as err:
            # a failing point does not say on which side the root is: look for a sign change between it
            # and either end before calling the bracket a discontinuity
            clean = _clean_side(unknown, (pos, f_pos), (neg, f_neg), u, base, dt, t_max, JUMP_WIDTH * span)
            if clean is None:
                b.kind, b.u, b.failure = "jump", u, str(err)
                return b
            (pos, f_pos), (neg, f_neg) = clean
            u, last = pos - f_pos * (neg - pos) / (f_neg - f_pos), math.inf
            continue
        b.residuals.append(abs(f))
        b.u, b.rel = u, rel
        if abs(f) <= tol:
            b.kind = "root"
            return b
        if f > 0:
            pos, f_pos = u, f
        else:
            neg, f_neg = u, f
        a, c = min(pos, neg), max(pos, neg)
        if c - a <= JUMP_WIDTH * span and min(f_pos, -f_neg) >= JUMP_MIN:
            b.kind, b.u = "jump", 0.5 * (a + c)
            b.f_lo, b.f_hi = (f_pos, f_neg) if pos < neg else (f_neg, f_pos)
            return b
        trial = u - f / df if df != 0 and math.isfinite(df) else math.nan
        if abs(f) < JUMP_MIN and (abs(trial - u) <= 2 * math.ulp(u) or c - a <= 4 * math.ulp(c)):
            # u cannot resolve the root further (a steep x'_f: |f| above tol at adjacent floats): as close
            # as floating point gets, and continuous (a jump keeps |f| >= JUMP_MIN on both sides)
            b.kind = "root"
            return b
        if not (a < trial < c) or abs(f) > 0.5 * last:  # left the bracket, or Newton is not contracting
            trial = 0.5 * (a + c)
        last = abs(f)
        u = trial
    return b


def _clean_side(
    unknown: str,
    positive: tuple[float, float],
    negative: tuple[float, float],
    bad: float,
    base: dict[str, float],
    dt: float,
    t_max: float,
    width: float,
) -> tuple[tuple[float, float], tuple[float, float]] | None:
    """A sign bracket ((u, f > 0), (u, f < 0)) without failing points at its ends, between ``bad`` (a point
    where the release fails) and one of the known ends, found by bisection towards each end in turn;
    None when x'_f keeps the end's sign up to the failing region on both sides (no root beside it)."""
    for e, f_e in (positive, negative):
        x = bad
        while abs(x - e) > width:
            m = 0.5 * (e + x)
            try:
                f = _residual(unknown, m, base, dt, t_max)[0]
            except integrate.IntegrationError:
                x = m  # the failing region reaches m: keep bisecting towards the end
                continue
            if (f > 0) == (f_e > 0):
                e, f_e = m, f
            else:  # a sign change between the end's side and m, with both ends integrable
                return ((e, f_e), (m, f)) if f_e > 0 else ((m, f), (e, f_e))
    return None


def _no_root_message(unknown: str, base: dict, brackets: list[_Bracket], values: list) -> str:
    head = f"no takeoff solution for `{unknown}` in the searched range {_range(unknown)}"
    known = _known_text(unknown, base)
    if brackets:
        shown = "; ".join(
            f"near {unknown} = {b.u:.6g} from {b.f_lo:+.3g} to {b.f_hi:+.3g} across a point where {b.failure}"
            if b.failure
            else f"at {unknown} = {b.u:.6g} it jumps from {b.f_lo:+.3g} to {b.f_hi:+.3g}"
            for b in brackets
        )
        return (
            f"{head}: x'_f (the horizontal velocity at release) changes sign only across discontinuities "
            f"of the release map (the release switches branch), never through zero ({known}): {shown}"
        )
    finite = [v for v in values if not isinstance(v, Exception)]
    sign = "positive" if finite and finite[0] > 0 else "negative"
    failed = [v for v in values if isinstance(v, Exception)]
    tail = f"; it fails at {len(failed)} of them, e.g. {failed[0]}" if failed else ""
    return (
        f"{head}: the horizontal velocity at release does not change sign there (x'_f stays {sign} over "
        f"{len(values)} scanned points{tail}; {known})"
    )


def _accurate(
    unknown: str, rel: Release, dt: float, t_max: float, tol: float, max_iter: int, accuracy: float | None
) -> tuple[Release, tuple[float, float], float, float]:
    """(release, spring peak, step, error estimate) of the root ``rel`` found at ``dt``: the step halved
    (the root polished by Newton at each) while the Richardson estimate exceeds ``accuracy``."""
    peak = _peak_of(unknown, rel, dt, t_max)
    if accuracy is None:
        return rel, peak, dt, math.nan
    h = dt
    for halvings in range(MAX_HALVINGS + 1):
        error = _richardson(unknown, rel, peak, h, t_max)
        if error <= accuracy:
            return rel, peak, h, error
        finer = _polish(unknown, rel, 0.5 * h, t_max, tol, max_iter) if halvings < MAX_HALVINGS else None
        if finer is None:
            break
        (rel, peak), h = finer, 0.5 * h
    warnings.warn(
        TakeoffAccuracyWarning(
            f"the takeoff's estimated RK4 error is {error:.3g} at dt = {h:.6g}, above `accuracy` = {accuracy:g} "
            f"({_where(rel.p)}): the vault passes close to the pivot, where steps of this size are too coarse; "
            "pass a smaller `dt` or a larger `accuracy`"
        ),
        stacklevel=3,
    )
    return rel, peak, h, error


def _polish(
    unknown: str, rel: Release, h: float, t_max: float, tol: float, max_iter: int
) -> tuple[Release, tuple[float, float]] | None:
    """(release, spring peak) of the root polished by Newton at step ``h`` from ``rel``'s, or None where
    Newton does not converge, the step is out of range or the vault fails at that step."""
    try:
        h = validate.dt(h, t_max)
        base = SPACE.by_name(rel.p)
        u = base[unknown]
        best: tuple[float, Release] | None = None
        last = math.inf
        for _ in range(max_iter):
            f, df, polished = _residual(unknown, u, base, h, t_max)
            if best is None or abs(f) < abs(best[0]):
                best = f, polished
            # converged, or (a root steeper than tol resolves, as in _refine) |x'_f| stopped contracting
            if abs(f) <= tol or (abs(f) < JUMP_MIN and abs(f) > 0.5 * last):
                return best[1], spring_peak(best[1].p, dt=h, t_max=t_max)
            trial = u - f / df if df != 0 and math.isfinite(df) else math.nan
            if not math.isfinite(trial):
                return None
            u, last = SPACE.check(unknown, trial), abs(f)  # the model's domain (a root may sit on the scan's end)
    except (ValueError, integrate.IntegrationError):
        return None
    return None


def _richardson(unknown: str, rel: Release, peak: tuple[float, float], h: float, t_max: float) -> float:
    """Richardson estimate of the error at step ``h`` of the root ``rel`` and of every value reported at it:
    max |value at 2 h - value at h| / 15, at the same parameters, over x'_f (0 at h), the unknown (x'_f
    over its slope), the release time and state, the apex and the spring peak; inf where step 2 h is out
    of range or the vault fails at it."""
    try:
        coarse = release(rel.p, dt=2 * h, t_max=t_max)
        coarse_peak = spring_peak(rel.p, dt=2 * h, t_max=t_max)
    except (ValueError, integrate.IntegrationError):
        return math.inf
    j = kernels.PARAM_INDEX[unknown]
    dx = abs(coarse.outcomes["xdot_f"] - rel.outcomes["xdot_f"])
    slope = abs(rel.gradient[_XDOT, j])
    diffs = [dx, dx / slope if slope > 0 else math.inf, abs(coarse.tau_f - rel.tau_f)]
    diffs += [abs(coarse.outcomes[k] - rel.outcomes[k]) for k in ("x_f", "y_f", "ydot_f", "apex")]
    diffs += [abs(coarse_peak[0] - peak[0]), abs(coarse_peak[1] - peak[1])]
    return float(max(diffs)) / _RICHARDSON


def _peak_of(unknown: str, rel: Release, dt: float, t_max: float) -> tuple[float, float]:
    """:func:`spring_peak` of the solved vault; a failure says that the takeoff exists and what fails."""
    try:
        return spring_peak(rel.p, dt=dt, t_max=t_max)
    except integrate.IntegrationError as err:
        u = SPACE.by_name(rel.p)[unknown]
        raise integrate.IntegrationError(
            f"the takeoff exists ({unknown} = {u:.10g}, released at tau = {rel.tau_f:.6g}), but it has no spring "
            f"peak (the highest y with the mass kept on the spring past the release): on the spring, {err}",
            err.status,
        ) from None


def _takeoff(
    unknown: str,
    rel: Release,
    peak: tuple[float, float],
    dt: float,
    error: float,
    iterations: int,
    residuals: Sequence[float],
    others: tuple[float, ...] = (),
) -> Takeoff:
    """The result from the converged Newton iterate's release (no second integration)."""
    p = rel.p
    nominal = SPACE.by_name(p)
    o = rel.outcomes
    e = np.empty(8)
    kernels.energy(np.asarray(rel.state), np.asarray(p), e)
    peak_t, peak_y = peak
    return Takeoff(
        eps=nominal["eps"],
        theta0=nominal["theta0"],
        vartheta0=nominal["vartheta0"],
        unknown=unknown,
        release_time=float(rel.tau_f),
        release={k: float(o[k + "_f"]) for k in ("x", "y", "xdot", "ydot")},
        apex_height=float(o["apex"]),
        apex_time=float(rel.tau_f + o["ydot_f"] / nominal["eps"]),
        spring_peak_height=float(peak_y),
        spring_peak_time=float(peak_t),
        iterations=iterations,
        converged=True,
        residuals=tuple(float(r) for r in residuals),
        dt=dt,
        energy=float(e[0]),
        other_roots=tuple(others),
        error_estimate=float(error),
    )


def spring_peak(p: ArrayLike, *, dt: float = 1e-3, t_max: float = T_MAX) -> tuple[float, float]:
    """(time, height) of the first maximum of y(t) after the start when the mass stays on the spring.

    The start is not a maximum: y'(0) = 0 exactly (the mass arrives horizontally) and y''(0) = -eps, so
    its rounding (+2.8e-17 for some inputs) must not count as y' turning from + to -.  The peak is on the
    first later step where y' turns from + to -, refined by bisection on the RK4 partial step.  The
    march goes segment by segment and stops there (memory does not grow with ``t_max``).
    """
    t_max = validate.positive("t_max", t_max)
    dt = validate.dt(dt, t_max)
    p = np.asarray(p, dtype=float)
    z = np.empty(4)
    kernels.initial_state(p, z)
    end = np.empty(4)
    previous = 0.0  # y' at the segment's first time: exactly 0 at the start
    for times in march.uniform_segments(t_max, dt):
        states = np.empty((len(times), 4))
        status, _, tau = integrate.run(rk4.STATE, z, p, times, False, False, states, end)
        integrate.raise_for_status(status, tau, _where(p), horizon="t_max")
        q = np.empty((len(times), 4))
        integrate.outputs_of(states, p, q)
        ydot = q[:, 3]
        ydot[0] = previous
        turns = np.flatnonzero((ydot[:-1] > 0) & (ydot[1:] <= 0))
        if len(turns):
            k = int(turns[0])
            return _peak_in_step(states[k], float(times[k]), float(times[k + 1] - times[k]), p)
        previous = float(ydot[-1])
        z = states[-1].copy()
    raise integrate.IntegrationError(
        f"y(t) has no maximum on the spring by tau = {t_max:.6g} ({_where(p)}); a "
        f"longer horizon (`t_max`) may reach one",
        integrate.NO_PEAK,
    )


def _peak_in_step(z0: np.ndarray, t0: float, h: float, p: np.ndarray) -> tuple[float, float]:
    """(time, y) where y' = 0 on the RK4 step of length h from z0 at t0 (y' > 0 at its start, <= 0 at its end)."""
    lo, hi = 0.0, h
    z, out = np.empty(4), np.empty(4)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        rk4.step(rk4.STATE, mid, z0, p, z)
        kernels.outputs(z, p, out)
        lo, hi = (mid, hi) if out[3] > 0 else (lo, mid)
    mid = 0.5 * (lo + hi)
    rk4.step(rk4.STATE, mid, z0, p, z)
    kernels.outputs(z, p, out)
    return t0 + mid, float(out[1])
