"""Takeoff maps: the ideal takeoff (vartheta0 with x'_f = 0 at the release) over a grid of eps x theta0.

``search="scan"`` runs at every grid point the full search of :func:`takeoff.solve_takeoff` (the jitted
kernels of :mod:`polevault.maps.point_search`), so a point returns the root ``solve_takeoff`` returns with
``accuracy=None`` (the map keeps ``dt``, where solve_takeoff halves the step for vaults passing close to
the pivot), and a point where ``solve_takeoff`` raises gets a status that names the reason instead of a
number.  Worker threads share the points (``ensemble.share_blocks``).

``search="continuation"`` (the default) trades that guarantee for speed: the first column is solved
along eps by Newton from each point's solved neighbour, then each further column all at once from the
roots extrapolated along the rows (:mod:`polevault.maps.continuation`: the secant method on the vectorised
ensemble kernel, with a gate that re-solves in the polar form wherever RK4's error would let the two
forms differ by 1e-10), and only where that fails does a point run the full search.  A second takeoff
that appears between neighbours goes unnoticed there.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..model import march, takeoff
from ..model.parameters import SPACE
from ..runtime import budget, validate
from ..uncertainty import ensemble
from . import continuation
from .point_search import (  # the kernels' names, also read from here (the CLI, warm-up markers)
    F_APEX,
    F_DUDE,
    F_DUDT,
    F_ITER,
    F_PEAK_T,
    F_PEAK_Y,
    F_ROOTS,
    F_SCANNED,
    F_STATUS,
    F_TAU,
    F_U,
    MAX_ITER,
    MESSAGES,
    N_FIELDS,
    MapStatus,
    peak_points,
    solve_line,
    solve_points,
)

if TYPE_CHECKING:
    from ..athlete.vaulter import Vaulter

__all__ = [
    "AXES",
    "MESSAGES",
    "VALUES",
    "MapStatus",
    "TakeoffMap",
    "peak_points",
    "solve_line",
    "solve_points",
    "takeoff_map",
]

_OK, _NO_PEAK = int(MapStatus.OK), int(MapStatus.NO_SPRING_PEAK)
#: seconds one core spends per grid point at dt = 1e-3 (measured on a 2-core x86-64 machine under load,
#: 2026: the full search 0.05-0.2 s; batched continuation 0.1 ms where neighbours have takeoffs, 5 ms where
#: none has one), for the duration warning of large grids
POINT_SECONDS = {"scan": 0.2, "continuation": 0.005}
#: bytes per grid point: the rows, the meshgrid of the scan and the result's columns
POINT_BYTES = 8 * (2 * N_FIELDS + 4)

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
    rows = np.full((n_e, n_t, N_FIELDS), np.nan)
    first = np.empty((n_e, N_FIELDS))
    # the ignores on the kernels' calls: Numba's typed call cannot count the common arguments' starred tuple
    solve_line(eps_axis, np.full(n_e, th_axis[0]), True, *polar, first, 0)  # type: ignore[call-arg]
    rows[:, 0, :] = first
    batch = continuation.ReleaseBatch(t_max, dt, threads)
    lo, hi = grid[0], grid[grid.shape[0] - 1]
    for j in range(1, n_t):
        j0 = max(0, j - continuation.PREDICT_COLUMNS)  # the columns the prediction reads (not the whole grid)
        ok = rows[:, j0:j, F_STATUS] == _OK
        guess = continuation.predict(th_axis[j0 : j + 1], rows[:, j0:j, F_U], ok, rows[:, j - 1, F_DUDT], j - j0)
        cand = np.flatnonzero(np.isfinite(guess))
        col = continuation.secant_column(batch, eps_axis[cand], float(th_axis[j]), guess[cand], lo, hi)
        keep = col["ok"] & (col["error"] <= continuation.GATE)
        took = cand[keep]
        rows[took, j, F_STATUS], rows[took, j, F_ROOTS], rows[took, j, F_SCANNED] = _OK, 1, 0
        for field_, key in ((F_U, "u"), (F_TAU, "tau"), (F_APEX, "apex")):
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
    out = np.empty((eps.size, N_FIELDS))
    ensemble.share_blocks(
        eps.size,
        threads,
        lambda i0, i1: solve_points(eps, theta0, guess, *batched, *common, out, i0, i1),  # type: ignore[call-arg]  # a starred tuple
    )
    rows[i, j] = out


def _batch_peaks(eps_axis, th_axis, rows, dt, n_steps, step, t_max, threads) -> None:
    """The spring peak of every solved point: in one batch where the gate keeps it, else in the polar form
    (status NO_SPRING_PEAK where it has none, as solve_takeoff raises there)."""
    i, j = np.nonzero(rows[:, :, F_STATUS] == _OK)
    params = np.stack([eps_axis[i], rows[i, j, F_U], th_axis[j]], axis=1)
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
        for field_ in (F_U, F_TAU, F_APEX, F_ITER, F_DUDE, F_DUDT):  # as _finish leaves such a point
            rows[i[lost], j[lost], field_] = np.nan
        rows[i[lost], j[lost], F_STATUS] = _NO_PEAK
    rows[i, j, F_PEAK_T], rows[i, j, F_PEAK_Y] = t, y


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
        points lie within :data:`continuation.STEP` of it; where the lifted form's Richardson error estimate
        exceeds :data:`continuation.GATE` the point is re-solved in the polar form, and where continuation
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
    eps_axis, th_axis, athlete = _grid_axes(eps, theta0, stiffness, plant_angle, mass, pole_length, g)
    t_max = validate.positive("t_max", t_max)
    dt = validate.dt(dt, t_max)
    tol = takeoff.validate_tol(tol)
    max_iter = validate.integer("max_iter", max_iter, 1, MAX_ITER)
    search = validate.choice("search", search, ("scan", "continuation"))
    if not isinstance(spring_peak, (bool, np.bool_)):
        raise ValueError(f"`spring_peak` must be True or False, got {validate.show(spring_peak)}")
    threads = ensemble.default_threads() if threads is None else validate.integer("threads", threads, 1)
    _check_budget(eps_axis.size * th_axis.size, search, dt, threads)
    n_steps = march.uniform_count(t_max, dt)
    step = t_max / n_steps  # as march.uniform_segments
    lo, hi = takeoff.SEARCH_RANGE["vartheta0"]
    grid = takeoff._scan_grid("vartheta0")
    common = (grid, hi - lo, n_steps, step, t_max, tol, max_iter, bool(spring_peak))
    start = time.perf_counter()
    if search == "scan":
        rows = _full_search(eps_axis, th_axis, common, threads)
    else:
        rows = _continuation(eps_axis, th_axis, common, dt, threads).reshape(-1, N_FIELDS)
    elapsed = time.perf_counter() - start
    return _as_map(rows, eps_axis, th_axis, dt=dt, t_max=t_max, elapsed_s=elapsed, athlete=athlete)


def _grid_axes(eps, theta0, stiffness, plant_angle, mass, pole_length, g) -> tuple[np.ndarray, np.ndarray, dict | None]:
    """The grid's eps and theta0 axes, given as such or as one athlete's SI axes (then with its athlete)."""
    if stiffness is not None or plant_angle is not None:
        if eps is not None or theta0 is not None:
            raise ValueError("give either `eps` and `theta0` or `stiffness` and `plant_angle`, got both")
        if stiffness is None or plant_angle is None:
            raise ValueError("`stiffness` and `plant_angle` must be given together, got one of them")
        return _physical_axes(stiffness, plant_angle, mass, pole_length, g)
    if eps is None or theta0 is None:
        raise ValueError("`eps` and `theta0` (or `stiffness` and `plant_angle`) must be given, got None")
    eps_axis = _axis("eps", eps, lambda v: SPACE.check("eps", v))
    th_axis = _axis("theta0", theta0, lambda v: SPACE.check("theta0", v))
    return eps_axis, th_axis, None


def _check_budget(points: int, search: str, dt: float, threads: int) -> None:
    """Refuse a map that would not fit in memory; warn of one that would run long."""
    budget.require_memory(points * POINT_BYTES, f"a takeoff map of {points} points", "use fewer points")
    budget.warn_duration(
        points * POINT_SECONDS[search] * (1e-3 / dt) / threads,
        f"a takeoff map of {points} points ({search})",
        basis=f"at ~{POINT_SECONDS[search]:g} s per point per core at dt = 1e-3, on {threads} thread(s)",
        lower="the points of the axes",
    )


def _full_search(eps_axis: np.ndarray, th_axis: np.ndarray, common: tuple, threads: int) -> np.ndarray:
    """Rows (n_eps * n_theta0, fields), eps varying slowest: solve_takeoff's whole search at every point."""
    grid = common[0]
    ee, tt = (np.ascontiguousarray(a.ravel()) for a in np.meshgrid(eps_axis, th_axis, indexing="ij"))
    rows = np.empty((ee.size, N_FIELDS))
    guess = np.full(ee.size, np.nan)
    no_scan, no_narrow = np.empty((0, 3, grid.size)), np.empty((0, grid.size - 1, 5))
    ensemble.share_blocks(
        ee.size,
        threads,
        lambda i0, i1: solve_points(ee, tt, guess, no_scan, no_narrow, *common, rows, i0, i1),  # type: ignore[call-arg]  # a starred tuple
    )
    return rows


def _as_map(rows: np.ndarray, eps_axis: np.ndarray, th_axis: np.ndarray, **scalars) -> TakeoffMap:
    """The TakeoffMap of the rows (one per point, eps varying slowest), its arrays read-only."""
    shape = (eps_axis.size, th_axis.size)

    def col(j: int) -> np.ndarray:
        return _read_only(rows[:, j].reshape(shape))

    return TakeoffMap(
        eps=_read_only(eps_axis),
        theta0=_read_only(th_axis),
        vartheta0=col(F_U),
        release_time=col(F_TAU),
        apex_height=col(F_APEX),
        spring_peak_height=col(F_PEAK_Y),
        spring_peak_time=col(F_PEAK_T),
        status=_read_only(rows[:, F_STATUS].reshape(shape).astype(np.int8)),
        roots=_read_only(rows[:, F_ROOTS].reshape(shape).astype(np.int64)),
        scanned=_read_only(rows[:, F_SCANNED].reshape(shape) == 1),
        **scalars,
    )
