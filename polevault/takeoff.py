"""The takeoff two-point boundary-value problem (the paper's TPBVP) by shooting with Newton.

Unknown u (vartheta0 by default; theta0 or eps likewise) such that the horizontal velocity at the
release vanishes: x'(tau_f(u); u) = 0.  The derivative dx'_f/du comes from the generated event
sensitivities (the moving release time included), so Newton converges quadratically; a bracket
kept from the signs seen so far stops it from wandering, and a coarse scan finds a bracket when
Newton's start is poor.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from . import integrate, kernels, rk4, validate

UNKNOWNS = ("vartheta0", "theta0", "eps")
#: search ranges (open at the bounds) of each unknown
SEARCH_RANGE = {"vartheta0": (0.05, 3.0), "theta0": (math.radians(5.0), math.radians(85.0)), "eps": (0.005, 0.6)}
#: default horizon within which the release must happen
T_MAX = 30.0
_XDOT = kernels.RELEASE_NAMES.index("xdot_f")  # row of x'_f in Release.gradient


@dataclass(frozen=True)
class Release:
    """Outcomes at the release of one parameter set, with first-order derivatives."""

    p: tuple[float, float, float]
    tau_f: float
    state: tuple[float, float, float, float]
    outcomes: dict  # name -> value, names kernels.RELEASE_NAMES
    gradient: np.ndarray  # (6, 3): d outcome / d p


def _to_release(system: int, initial, size: int, p, dt: float, t_max: float, locate: bool = True):
    """(p, tau_f, state at the release) of ``system`` started from ``initial(p)``; raises if it never releases."""
    t_max = validate.positive("t_max", t_max)
    dt = validate.dt(dt, t_max)
    p = np.asarray(p, dtype=float)
    z0 = np.empty(size)
    initial(p, z0)
    event = np.empty(size)
    status, _, tau = integrate.run(system, z0, p, integrate.uniform_times(t_max, dt), True, locate,
                                   np.empty((0, size)), event)
    integrate.raise_for_status(status, tau, f"eps={p[0]:.6g}, vartheta0={p[1]:.6g}, theta0={p[2]:.6g}")
    return p, tau, event


def release(p, *, dt: float = 1e-3, t_max: float = T_MAX, locate: bool = True) -> Release:
    """Integrate the first-order augmented system to the release and evaluate the event kernels."""
    p, tau, event = _to_release(rk4.SENS1, kernels.initial_sens1, kernels.N_SENS1, p, dt, t_max, locate)
    out = np.empty(kernels.N_RELEASE * (1 + kernels.N_PARAM))
    kernels.release_sens1(tau, event, p, out)
    n = kernels.N_RELEASE
    grad = out[n:].reshape(kernels.N_PARAM, n).T.copy()
    return Release(tuple(p), tau, tuple(event[:4]), dict(zip(kernels.RELEASE_NAMES, out[:n])), grad)


def release_state(p, *, dt: float = 1e-3, t_max: float = T_MAX) -> tuple[float, np.ndarray]:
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
    the spring, reached at ``spring_peak_time``.
    """

    eps: float
    theta0: float
    vartheta0: float
    unknown: str
    release_time: float
    release: dict  # x, y, xdot, ydot at the release
    apex_height: float
    apex_time: float
    spring_peak_height: float
    spring_peak_time: float
    iterations: int
    converged: bool
    residuals: tuple[float, ...]  # |x'_f| after each Newton iterate
    dt: float
    energy: float = field(default=float("nan"))

    def to_dict(self) -> dict:
        return asdict(self)


def _start(unknown: str, eps: float, theta0: float, vartheta0: float) -> float:
    """Newton's default start.

    For vartheta0: a fit of the solutions over eps in [0.05, 0.2], theta0 in [20, 45] deg,
    vartheta0 ~ 0.432 (eps/0.1)^0.25 exp(-1.9 (theta0 - pi/6)) (within 5 % there); the residual is
    monotone around the root, so Newton starts close and on the right branch.  For theta0 the same
    fit solved for theta0; for eps it solved for eps.
    """
    lo, hi = SEARCH_RANGE[unknown]
    if unknown == "vartheta0":
        guess = 0.432 * (eps / 0.1) ** 0.25 * math.exp(-1.9 * (theta0 - math.pi / 6))
    elif unknown == "theta0":
        guess = math.pi / 6 - math.log(vartheta0 / (0.432 * (eps / 0.1) ** 0.25)) / 1.9
    else:
        guess = 0.1 * (vartheta0 / 0.432 * math.exp(1.9 * (theta0 - math.pi / 6))) ** 4
    return min(max(guess, lo + 0.05 * (hi - lo)), hi - 0.05 * (hi - lo))


def _residual(unknown: str, u: float, base: dict, dt: float, t_max: float) -> tuple[float, float, Release]:
    """x'_f, dx'_f/du and the release they came from, at ``unknown = u``."""
    values = dict(base, **{unknown: u})
    rel = release((values["eps"], values["vartheta0"], values["theta0"]), dt=dt, t_max=t_max)
    j = kernels.PARAM_INDEX[unknown]
    return rel.outcomes["xdot_f"], rel.gradient[_XDOT, j], rel


def solve_takeoff(eps: float = 0.1, theta0: float = math.pi / 6, *, unknown: str = "vartheta0",
                  vartheta0: float | None = None, dt: float = 1e-3, tol: float = 1e-12,
                  max_iter: int = 40, start: float | None = None, t_max: float = T_MAX) -> Takeoff:
    """Solve x'(tau_f) = 0 for ``unknown`` given the other two parameters.

    Parameters
    ----------
    eps, theta0, vartheta0 : float
        The known parameters (the unknown's value, if given, is ignored unless ``start`` is None:
        then it is Newton's start).  theta0 in radians, in (0, pi/2).
    unknown : {"vartheta0", "theta0", "eps"}
    dt : float
        RK4 step; the release is located inside its step.
    tol : float
        Convergence when |x'_f| <= tol.
    """
    validate.choice("unknown", unknown, UNKNOWNS)
    t_max = validate.positive("t_max", t_max)
    dt = validate.dt(dt, t_max)
    tol = validate.positive("tol", tol)
    max_iter = validate.integer("max_iter", max_iter, 1)
    base = {"eps": eps, "theta0": theta0, "vartheta0": vartheta0}
    for name in UNKNOWNS:
        if name == unknown:
            continue
        if base[name] is None:
            raise ValueError(f"`{name}` must be given when solving for {unknown!r}, got None")
    base["eps"] = validate.positive("eps", base["eps"]) if unknown != "eps" else base["eps"]
    base["theta0"] = validate.theta0(base["theta0"]) if unknown != "theta0" else base["theta0"]
    if unknown != "vartheta0":
        base["vartheta0"] = validate.positive("vartheta0", base["vartheta0"])
    lo, hi = SEARCH_RANGE[unknown]
    guess = {"eps": eps, "theta0": theta0, "vartheta0": vartheta0}[unknown]
    label = "start"
    if start is None:
        if guess is not None:
            start, label = guess, unknown  # the unknown's given value is Newton's start
        else:
            start = _start(unknown, base["eps"] or 0.1, base["theta0"] or math.pi / 6, base["vartheta0"] or 0.4)
    u = validate.in_open(label, start, lo, hi, f"the search range ({lo:.6g}, {hi:.6g}) of {unknown}")

    # Newton with a sign bracket: f(a) > 0 > f(b) (a, b ordered along u as found)
    pos, neg = None, None  # u values where x'_f > 0 and < 0
    residuals: list[float] = []
    converged = False
    iterations = 0
    scanned = False
    while iterations < max_iter:
        f, df, rel = _residual(unknown, u, base, dt, t_max)
        iterations += 1
        residuals.append(abs(f))
        if abs(f) <= tol:
            converged = True
            break
        if f > 0:
            pos = u
        else:
            neg = u
        trial = u - f / df if df != 0 and math.isfinite(df) else math.nan
        if pos is not None and neg is not None:
            a, b = min(pos, neg), max(pos, neg)
            if not (a < trial < b):
                trial = 0.5 * (a + b)
        elif not (lo < trial < hi):
            if scanned:
                break
            bracket = _scan(unknown, base, dt, t_max)
            scanned = True
            if bracket is None:
                break
            pos, neg = bracket
            trial = 0.5 * (pos + neg)
        u = trial
    if not converged:
        if pos is None or neg is None:
            raise ValueError(
                f"no takeoff solution for `{unknown}` in the searched range ({lo:.6g}, {hi:.6g}): "
                f"the horizontal velocity at release does not change sign there "
                f"({', '.join(f'{k}={v:.6g}' for k, v in base.items() if k != unknown)})")
        raise RuntimeError(f"Newton did not reach |xdot_f| <= {tol:g} in {max_iter} iterations "
                           f"(last residual {residuals[-1]:.3g} at {unknown}={u!r})")
    return _takeoff(unknown, rel, dt, t_max, iterations, converged, residuals)


def _scan(unknown: str, base: dict, dt: float, t_max: float, n: int = 24):
    """(u with x'_f > 0, u with x'_f < 0), adjacent on a coarse scan of the range, or None."""
    lo, hi = SEARCH_RANGE[unknown]
    grid = np.linspace(lo, hi, n + 2)[1:-1]
    prev = None
    for u in grid:
        try:
            f, _, _ = _residual(unknown, u, base, dt, t_max)
        except integrate.IntegrationError:
            prev = None
            continue
        if prev is not None and (prev[1] > 0) != (f > 0):
            return (prev[0], u) if prev[1] > 0 else (u, prev[0])
        prev = (u, f)
    return None


def _takeoff(unknown, rel: Release, dt, t_max, iterations, converged, residuals) -> Takeoff:
    """The result from the converged Newton iterate's release (no second integration)."""
    p = rel.p
    o = rel.outcomes
    e = np.empty(8)
    kernels.energy(np.asarray(rel.state), np.asarray(p), e)
    peak_t, peak_y = spring_peak(p, dt=dt, t_max=t_max)
    return Takeoff(
        eps=float(p[0]), theta0=float(p[2]), vartheta0=float(p[1]), unknown=unknown, release_time=float(rel.tau_f),
        release={k: float(o[k + "_f"]) for k in ("x", "y", "xdot", "ydot")},
        apex_height=float(o["apex"]), apex_time=float(rel.tau_f + o["ydot_f"] / p[0]),
        spring_peak_height=float(peak_y), spring_peak_time=float(peak_t), iterations=iterations, converged=converged,
        residuals=tuple(float(r) for r in residuals), dt=dt, energy=float(e[0]))


def spring_peak(p, *, dt: float = 1e-3, t_max: float = T_MAX) -> tuple[float, float]:
    """(time, height) of the first maximum of y(t) when the mass stays on the spring.

    Found on the step where y' turns from + to -, refined by bisection on the RK4 partial step.
    """
    p = np.asarray(p, dtype=float)
    s = np.empty(4)
    kernels.initial_state(p, s)
    times = integrate.uniform_times(t_max, dt)
    states = np.empty((len(times), 4))
    status, count, tau = integrate.run(rk4.STATE, s, p, times, False, False, states, np.empty(4))
    integrate.raise_for_status(status, tau, f"p={tuple(p)}")
    q = np.empty((count, 4))
    integrate.outputs_of(states, p, q)
    ydot = q[:, 3]
    turns = np.flatnonzero((ydot[:-1] > 0) & (ydot[1:] <= 0))
    k = int(turns[0]) + 1 if len(turns) else None
    if k is None:
        raise integrate.IntegrationError(f"y(t) has no maximum on the spring before tau = {t_max}", integrate.NO_PEAK)
    lo, hi = 0.0, times[k] - times[k - 1]
    z, out = np.empty(4), np.empty(4)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        rk4.step(rk4.STATE, mid, states[k - 1], p, z)
        kernels.outputs(z, p, out)
        lo, hi = (mid, hi) if out[3] > 0 else (lo, mid)
    rk4.step(rk4.STATE, 0.5 * (lo + hi), states[k - 1], p, z)
    kernels.outputs(z, p, out)
    return times[k - 1] + 0.5 * (lo + hi), float(out[1])
