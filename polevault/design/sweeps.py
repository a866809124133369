"""Parameter sweeps: one uncertainty study per point of a full-factorial grid, one row per point.

``sweep({"eps": [0.08, 0.1, 0.12], "theta0": [0.45, 0.52]}, method="pm1", outputs=("apex",))`` builds the
:class:`polevault.Study` of every grid point (the study keywords, with the point's values set by its
axes), runs the method on it and keeps one row: the point's inputs, its takeoff (nominal parameters, with
vartheta0 solved when not given; release time; nominal apex), the mean and std of each requested output,
``status`` and ``reason``.  A point that fails (no ideal takeoff, a value outside the model's domain, a
spread the methods refuse) is kept, with ``status = "failed"`` and the error in ``reason``; a point whose
run warns keeps its values with ``status = "warning"`` and the warning in ``reason``.

Each grid name is an :class:`Axis`: how one value of it changes the study keywords.  :data:`AXES` has the
model's nominal parameters, ``sigma`` and ``cv``; :func:`register_axis` adds more (a quantity that is
not a Study keyword, e.g. a physical mass, sets the keywords it determines).  The points are independent
tasks (:func:`evaluate`, on a picklable :class:`Point`), run one after another or, with a
``dask.distributed`` client, one task per point.
"""

from __future__ import annotations

import csv
import dataclasses
import itertools
import math
import numbers
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np

from ..model import kernels
from ..model.parameters import SPACE
from ..runtime import budget, outputs, tables, validate
from ..runtime import progress as _progress
from ..runtime.status import PointOutcome
from ..uncertainty import distributions
from ..uncertainty import ensemble as samples
from ..uncertainty.study import MODES, RANDOM_DEFAULT, CoreKeywords, GridKeyword, SigmaKeyword, Study, check_fixed
from ..uncertainty.study_keywords import check_names, takes_study

if TYPE_CHECKING:
    from typing import Unpack  # Python 3.11 (type checkers only: the package runs on 3.10)

    from distributed import Client

    from ..athlete.vaulter import Vaulter
    from ..runtime.outputs import Stage  # by name: in SweepResult, `outputs` is its field

METHODS = ("pm1", "pm2", "collocation", "mc")
#: the summaries of x(t) and y(t) a sweep can report (mean and std at the last output time)
CURVES = ("x", "y")
STATUSES = tuple(outcome.value for outcome in PointOutcome)
#: seconds one point's takeoff search and perturbation trajectory take at dt = 1e-3 (measured ~0.09 s on a
#: 2-core x86-64 machine, 2026), for the duration warning of large sweeps
POINT_SECONDS = 0.1
#: the horizon of a point's release-mode samples (the paper's vault reaches its apex by tau ~ 6.4)
RELEASE_HORIZON = 7.0
#: bytes per point held during a sweep: its task and its row
POINT_BYTES = 4096
#: errors that fail one point (a bad value at that point); any other exception is a bug and propagates
POINT_ERRORS = (ValueError, ArithmeticError, RuntimeError)  # RuntimeError: IntegrationError, Newton


@dataclass(frozen=True)
class Axis:
    """One quantity a grid can sweep.

    ``apply(keywords, value)`` returns the study keywords (a dict of :class:`polevault.Study` arguments,
    never changed in place) with ``value`` set; it may raise ``ValueError`` for a value that fails only
    this point.  An axis that is not one Study keyword (a vaulter's mass in kg sets eps and vartheta0) may
    keep its own state in the keywords under a name starting with "_" (not passed to the Study), so that
    axes applied after it see it.  ``check(value, keywords)`` runs once per grid value before any point (default: a finite
    real number), for what is wrong at every point; ``conflicts`` are the study keywords that cannot be
    given beside the axis (the axis sets them).
    """

    name: str
    description: str
    apply: Callable[[dict, float], dict]
    conflicts: tuple[str, ...] = ()
    check: Callable[[float, Mapping], None] | None = None


@dataclass(frozen=True)
class _Setter:
    """``apply`` of an axis that is one Study keyword (a class, not a closure: a Point pickles)."""

    keyword: str

    def __call__(self, keywords: dict, value: float) -> dict:
        return {**keywords, self.keyword: value}


def _set_cv(keywords: dict, value: float) -> dict:
    """``cv``: the coefficient of variation of every random parameter, keeping each distribution's kind
    (``uncertain``); without ``uncertain``, the relative std of the Gaussians (``sigma``)."""
    given = keywords.get("uncertain")
    if given is None:
        return {**keywords, "sigma": value}
    spread = {}
    for name, dist in given.items():
        dist = distributions.parse(dist) if isinstance(dist, str) else dist
        spread[name] = dataclasses.replace(dist, cv=value)
    return {**keywords, "uncertain": spread}


def _check_cv(value: float, keywords: Mapping) -> None:
    for name, dist in (keywords.get("uncertain") or {}).items():
        dist = distributions.parse(dist) if isinstance(dist, str) else dist
        if getattr(dist, "cv", None) is None:
            raise ValueError(
                f"`grid` sweeps `cv`, but `uncertain[{name!r}]` = {dist} has no cv (absolute bounds): give it a cv"
            )


AXES: dict[str, Axis] = {
    **{name: Axis(name, SPACE[name].description, _Setter(name), (name,)) for name in SPACE},
    "sigma": Axis(
        "sigma", "relative std of every random parameter (Gaussian)", _Setter("sigma"), ("sigma", "uncertain")
    ),
    "cv": Axis(
        "cv",
        "coefficient of variation of every random parameter (each keeps its distribution's kind)",
        _set_cv,
        ("sigma",),
        _check_cv,
    ),
}


#: the vaulter's SI quantities a grid can sweep (with ``sweep(..., vaulter=)``), in the unit of each
SI_AXES = {
    "mass": "kg",
    "pole_length": "m",
    "speed": "m/s",
    "plant_angle": "rad",
    "stiffness": "N/m",
}


def athlete_parameters(athlete: Mapping) -> dict:
    """eps, vartheta0 and theta0 of an athlete's SI quantities (those of :class:`polevault.Vaulter`:
    vartheta0 None, the ideal takeoff, for an unknown speed).  The Vaulter checks the quantities and warns
    outside human ranges, which a sweep records in the point's row."""
    from ..athlete.vaulter import Vaulter

    v = Vaulter(**athlete)
    return {name: getattr(v, name) for name in SPACE.names}


@dataclass(frozen=True)
class _SISetter:
    """``apply`` of a vaulter quantity: the athlete (kept under "_vaulter") with it set, and the
    nondimensional parameters that follow from it."""

    quantity: str

    def __call__(self, keywords: dict, value: float) -> dict:
        athlete = {**keywords["_vaulter"], self.quantity: value}
        # a later axis sets the one that is None, or the point solves it (``"_solve"``)
        if athlete["stiffness"] is None or athlete["plant_angle"] is None:
            return {**keywords, "_vaulter": athlete}
        return {**keywords, "_vaulter": athlete, **athlete_parameters(athlete)}


@dataclass(frozen=True)
class _SICheck:
    quantity: str

    def __call__(self, value: float, keywords: Mapping) -> None:
        if "_vaulter" not in keywords:
            raise ValueError(f"`grid` sweeps the vaulter's {self.quantity!r}: give the athlete as `vaulter=`")
        if not value > 0 or (self.quantity == "plant_angle" and not value < math.pi / 2):
            rule = "in (0, pi/2) rad" if self.quantity == "plant_angle" else f"> 0 {SI_AXES[self.quantity]}"
            raise ValueError(f"`grid[{self.quantity!r}]` must be {rule}, got {value!r}")


for _name, _unit in SI_AXES.items():
    AXES[_name] = Axis(
        _name, f"the vaulter's {_name.replace('_', ' ')} ({_unit})", _SISetter(_name), (), _SICheck(_name)
    )


def _athlete(vaulter, grid: Mapping) -> tuple[dict, str | None]:
    """The vaulter's SI quantities, and its unknown stiffness or plant angle that the grid does not sweep
    (solved at every point by :meth:`polevault.Vaulter.solve`; an unknown speed is the ideal takeoff of every
    point's Study)."""
    from ..athlete.units import checked_vaulter

    checked_vaulter(vaulter)
    athlete = {name: getattr(vaulter, name) for name in (*SI_AXES, "g")}
    missing = [name for name in ("stiffness", "plant_angle") if athlete[name] is None and name not in grid]
    return athlete, (missing[0] if missing else None)


def _solved(keywords: dict, unknown: str) -> dict:
    """The keywords with the point's athlete completed by its ideal takeoff (its ``unknown`` solved) and the
    nondimensional parameters of that athlete."""
    from ..athlete.vaulter import Vaulter

    done = Vaulter(**keywords["_vaulter"]).solve()
    athlete = {**keywords["_vaulter"], unknown: getattr(done, unknown)}
    return {**keywords, "_vaulter": athlete, **{name: getattr(done, name) for name in SPACE.names}}


def register_axis(axis: Axis) -> None:
    """Make ``axis.name`` a grid name of :func:`sweep` (a name already taken raises ``ValueError``)."""
    if axis.name in AXES:
        raise ValueError(f"a sweep axis {axis.name!r} exists already")
    AXES[axis.name] = axis


@dataclass(frozen=True)
class Point:
    """One grid point as a task: everything :func:`evaluate` needs, picklable (sent to a Dask worker)."""

    values: dict  # grid name -> value at this point
    axes: tuple[Axis, ...]  # in the order of ``values``
    keywords: dict  # study keywords before the axes
    method: str
    outputs: tuple[str, ...]
    n: int
    q: int
    seed: int

    def resolved(self) -> dict:
        """The point's study keywords: each axis's value set, then a vaulter's unknown stiffness or plant angle
        (``"_solve"``) solved for the point's athlete (ValueError when it has no ideal takeoff)."""
        keywords = dict(self.keywords)
        for axis in self.axes:
            keywords = axis.apply(keywords, self.values[axis.name])
        if keywords.get("_solve") is not None:
            keywords = _solved(keywords, keywords["_solve"])
        return keywords

    def study(self) -> Study:
        """The point's :class:`polevault.Study` (the study keywords with each axis's value set)."""
        return _study(self.resolved())


def _study(keywords: Mapping) -> Study:
    return Study(**{k: v for k, v in keywords.items() if not k.startswith("_")})


def run_method(study: Study, method: str, *, n: int = 3000, q: int = 5, seed: int = 0):
    """The :class:`polevault.Moments` of ``method`` on ``study``, as one call of its driver."""
    from ..uncertainty.collocation import collocation
    from ..uncertainty.montecarlo import monte_carlo
    from ..uncertainty.perturbation import perturbation

    if method == "pm1":
        return perturbation(study, order=1)
    if method == "pm2":
        return perturbation(study, order=2)
    if method == "collocation":
        return collocation(study, q=q)
    return monte_carlo(study, n, seed=seed)


def columns(names: Sequence[str], outputs_: Sequence[str], solved: str | None = None) -> tuple[str, ...]:
    """The columns of a sweep's rows: the grid names, the vaulter's quantity ``solved`` at every point (in its
    SI unit) if any, the nominal parameters not swept, release_time and apex of the nominal vault,
    ``<output>_mean`` and ``<output>_std``, n_failed, status, reason."""
    stats = [f"{o}_{s}" for o in outputs_ for s in ("mean", "std")]
    nominal = [p for p in SPACE if p not in names]
    extra = () if solved is None else (solved,)
    return (*names, *extra, *nominal, "release_time", "apex", *stats, "n_failed", "status", "reason")


def evaluate(point: Point) -> dict:
    """The row of one grid point (see :func:`columns`); a point that fails has NaN values and the error
    in ``reason``, a point whose run warns the warnings in ``reason``."""
    solve = point.keywords.get("_solve")
    names = columns(list(point.values), point.outputs, solve)
    row = {**point.values, **dict.fromkeys(names[len(point.values) :], math.nan)}
    row.update(n_failed=0, status=PointOutcome.OK.value, reason="")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            keywords = point.resolved()
            if solve is not None:
                row[solve] = keywords["_vaulter"][solve]
            study = _study(keywords)
            row.update(_nominal(study))
            res = run_method(study, point.method, n=point.n, q=point.q, seed=point.seed)
        except POINT_ERRORS as err:
            row.update(status=PointOutcome.FAILED.value, reason=_one_line(f"{type(err).__name__}: {err}"))
            return row
    row.update(_statistics(res, point.outputs), n_failed=int(res.n_failed))
    if caught:
        row.update(
            status=PointOutcome.WARNING.value,
            reason=_one_line("; ".join(dict.fromkeys(str(w.message) for w in caught))),
        )
    return row


def _nominal(study: Study) -> dict:
    """The takeoff of a study: its nominal parameters, release time and free-flight apex."""
    from ..model.takeoff import release_state

    tau_f, q_f = release_state(np.array(study.p0), dt=study.dt)
    out = np.empty(kernels.N_RELEASE)
    kernels.release_cartesian(tau_f, q_f, np.array(study.p0), out)
    return {**study.nominal, "release_time": float(tau_f), "apex": float(out[kernels.RELEASE_NAMES.index("apex")])}


def _statistics(res, outputs_: Sequence[str]) -> dict:
    row = {}
    for name in outputs_:
        if name in CURVES:
            mean, std = float(getattr(res, f"mean_{name}")[-1]), float(getattr(res, f"std_{name}")[-1])
        else:
            mean, std = res.release[name]
        row[f"{name}_mean"], row[f"{name}_std"] = float(mean), float(std)
    return row


def _one_line(text: str, limit: int = 400) -> str:
    text = " ".join(part.strip() for part in text.splitlines() if part.strip())
    return text if len(text) <= limit else text[: limit - 3] + "..."


@dataclass(frozen=True)
class SweepResult:
    """The rows of a sweep, one per grid point in the order of the full-factorial product (the last grid
    name varying fastest).

    Attributes
    ----------
    rows : tuple of read-only mappings
        One per grid point, keyed by ``columns`` (values are floats, ``n_failed`` an int, ``status`` one of
        "ok", "warning", "failed", ``reason`` a string; what a failed point could not compute is NaN).
    columns : tuple of str
        See :func:`columns`.
    grid : dict
        name -> tuple of the values swept.
    method, mode, outputs, elapsed_s
        As given to :func:`sweep`, and its wall time.
    vaulter : Vaulter or None
        The athlete of ``vaulter=`` (its swept quantities vary from row to row), or None.
    """

    rows: tuple
    columns: tuple[str, ...]
    grid: dict
    method: str
    mode: str
    outputs: tuple[str, ...]
    elapsed_s: float = field(default=0.0, compare=False)
    vaulter: Vaulter | None = None

    def __post_init__(self):
        object.__setattr__(self, "rows", tuple(MappingProxyType(dict(r)) for r in self.rows))
        object.__setattr__(self, "grid", MappingProxyType({k: tuple(v) for k, v in self.grid.items()}))

    def __repr__(self) -> str:
        # a summary: the rows are in ``rows`` and in to_pandas()
        axes = ", ".join(
            f"{k}: {len(v)} in [{min(v):.6g}, {max(v):.6g}]" if len(v) > 1 else f"{k}={v[0]:.6g}"
            for k, v in self.grid.items()
        )
        return (
            f"SweepResult(method={self.method!r}, mode={self.mode!r}, outputs={self.outputs}, {len(self.rows)} "
            f"points ({len(self.failed)} failed), grid {axes})"
        )

    @property
    def varying(self) -> tuple[str, ...]:
        """The grid names with more than one value."""
        return tuple(name for name, values in self.grid.items() if len(values) > 1)

    @property
    def failed(self) -> tuple:
        """The rows of the points that failed."""
        return tuple(r for r in self.rows if r["status"] == PointOutcome.FAILED.value)

    def column(self, name: str) -> np.ndarray:
        """The values of one numeric column, in row order (a read-only float array)."""
        validate.choice("name", name, self.numeric_columns)
        out = np.array([r[name] for r in self.rows], dtype=float)
        out.flags.writeable = False
        return out

    @property
    def numeric_columns(self) -> tuple[str, ...]:
        return tuple(c for c in self.columns if c not in ("status", "reason"))

    def to_physical(self, vaulter: Vaulter | None = None) -> list[dict]:
        """The rows in SI for an athlete's mass, pole length and g: each point's stiffness, speed and plant
        angle, times in s, lengths in m, speeds in m/s (see :func:`polevault.athlete.units.sweep_row_to_physical`).
        For the athlete of ``vaulter=`` when ``vaulter`` is None; a ``vaulter`` given must be that athlete
        in what the grid does not sweep (ValueError naming both)."""
        from ..athlete.units import result_vaulter, sweep_row_to_physical

        vaulter = result_vaulter(self.vaulter, vaulter, skip=tuple(self.grid))
        m, r0, g = float(vaulter.mass), float(vaulter.pole_length), float(vaulter.g)
        # a swept mass or pole length is each row's own athlete's (its scales, its k = m g / (eps R0))
        return [sweep_row_to_physical(row, row.get("mass", m), row.get("pole_length", r0), g) for row in self.rows]

    def si_table(self, vaulter: Vaulter | None = None) -> tuple[tuple[str, ...], list[dict]]:
        """(columns, rows) in SI beside the model's numbers: the columns of :meth:`to_physical` (a failed
        point lacks some: NaN), then this result's columns other than the vaulter's quantities (those are in
        the SI columns, with their unit), status, reason and n_failed last."""
        si = self.to_physical(vaulter)
        tail = ("n_failed", "status", "reason")
        first = [c for c in dict.fromkeys(c for r in si for c in r) if c not in tail]
        rest = [c for c in self.columns if c not in SI_AXES]
        rows = [{**dict.fromkeys(first, math.nan), **p, **{c: r[c] for c in rest}} for r, p in zip(self.rows, si)]
        return (*first, *rest), rows

    def to_dict(self) -> dict:
        """Plain Python for JSON (NaN as None)."""
        return {
            "method": self.method,
            "mode": self.mode,
            "outputs": list(self.outputs),
            "grid": {k: list(v) for k, v in self.grid.items()},
            "columns": list(self.columns),
            "rows": [{k: _json_value(v) for k, v in r.items()} for r in self.rows],
            "elapsed_s": self.elapsed_s,
        }

    def to_pandas(self):
        """The rows as a ``pandas.DataFrame`` (pandas is optional: ``make extras EXTRAS=tables`` in the checkout)."""
        pd = tables.pandas("SweepResult.to_pandas")
        return pd.DataFrame([dict(r) for r in self.rows], columns=list(self.columns))

    def to_csv(self, path, *, stage: Stage | None = None, vaulter=None) -> None:
        """Write the rows as CSV (floats in full precision, NaN as ``nan``); the file appears complete or
        not at all (with ``stage``, when the stage commits).  With ``vaulter``, the SI columns of
        :meth:`si_table` first (names carrying the unit), then the model's."""
        columns, rows = (self.columns, self.rows) if vaulter is None else self.si_table(vaulter)
        with stage.open(path, newline="") if stage is not None else outputs.atomic(path, newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(columns)
            for r in rows:
                writer.writerow([_csv_value(r[c]) for c in columns])

    def heatmap(self, value: str, path, *, stage: Stage | None = None, vaulter=None) -> None:
        """Draw column ``value`` over the two swept parameters into ``path`` (its extension sets the
        format; see :func:`polevault.plots.sweep.heatmap_figure`; with ``vaulter``, ``value`` may be an SI
        column of :meth:`si_table`, such as "apex_mean_m")."""
        from ..plots import sweep as sweep_plots  # the one import up from design: a figure is a front end's

        sweep_plots.save_heatmap(self, value, path, stage=stage, vaulter=vaulter)


def _json_value(v):
    return None if isinstance(v, float) and not math.isfinite(v) else v


def _csv_value(v) -> str:
    return repr(v) if isinstance(v, float) else str(v)


def _check_grid(grid, keywords: Mapping) -> dict[str, tuple[float, ...]]:
    """``grid`` as name -> tuple of floats; ``ValueError`` naming `grid` for what is wrong at every point."""
    if not isinstance(grid, Mapping) or not grid:
        raise ValueError(
            f"`grid` must map parameter names to sequences of values, e.g. {{'eps': [0.08, 0.1]}}, got {validate.show(grid)}"
        )
    out = {}
    for name, values in grid.items():
        if name not in AXES:
            raise ValueError(f"`grid` names an unknown parameter {name!r} (known: {', '.join(map(repr, AXES))})")
        if (
            isinstance(values, (str, bytes))
            or not isinstance(values, (Sequence, np.ndarray))
            or np.ndim(values) == 0
            or len(values) == 0
        ):
            raise ValueError(f"`grid[{name!r}]` must be a non-empty sequence of numbers, got {validate.show(values)}")
        array = np.asarray(values, dtype=object)
        if array.ndim != 1:  # flattened, its rows would label no point
            raise ValueError(
                f"`grid[{name!r}]` must be a one-dimensional sequence of numbers, got "
                f"{validate.show(array.tolist())} (shape {array.shape})"
            )
        clash = [k for k in AXES[name].conflicts if keywords.get(k) is not None]
        if clash:
            raise ValueError(f"`grid` sweeps {name!r}, so `{clash[0]}` cannot be given too")
        # two axes setting the same keyword: the row would show one value and the point use the other's
        swept = [k for k in AXES[name].conflicts if k != name and k in grid]
        if swept:
            raise ValueError(f"`grid` sweeps {swept[0]!r} and {name!r}, which set the same `{swept[0]}`: sweep one")
        if "_vaulter" in keywords and name in SPACE.names:
            raise ValueError(
                f"`grid` sweeps {name!r}, but `vaulter` fixes eps, vartheta0 and theta0: sweep the vaulter's "
                f"{', '.join(SI_AXES)} instead"
            )
        checked = []
        for v in array:
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real) or not math.isfinite(float(v)):
                raise ValueError(f"`grid[{name!r}]` must hold finite real numbers, got {validate.show(v)}")
            if AXES[name].check is not None:
                AXES[name].check(float(v), keywords)  # type: ignore[misc]  # not None: the line above
            checked.append(float(v))
        out[name] = tuple(checked)
    return out


def _check_outputs(outputs_, mode: str) -> tuple[str, ...]:
    if isinstance(outputs_, str):
        outputs_ = (outputs_,)
    if not isinstance(outputs_, (Sequence, np.ndarray)):
        raise ValueError(f"`outputs` must be an output name or a sequence of them, got {validate.show(outputs_)}")
    outputs_ = tuple(outputs_)
    allowed = (*kernels.RELEASE_NAMES, *CURVES) if mode == "release" else CURVES
    if not outputs_:
        raise ValueError("`outputs` must name at least one output, got ()")
    for name in outputs_:
        if mode == "spring" and name in kernels.RELEASE_NAMES:
            raise ValueError(f"`outputs` {name!r} is a release outcome: it needs mode='release', got mode='spring'")
        validate.choice("outputs", name, allowed)
    if len(set(outputs_)) != len(outputs_):
        raise ValueError(f"`outputs` must not repeat a name, got {outputs_!r}")
    return outputs_


def points(grid: Mapping, *, method: str, outputs_: Sequence[str], keywords: Mapping, n: int, q: int, seed: int):
    """The :class:`Point` of every grid value combination, in row order."""
    names = list(grid)
    axes = tuple(AXES[name] for name in names)
    for combo in itertools.product(*(grid[name] for name in names)):
        yield Point(dict(zip(names, combo)), axes, dict(keywords), method, tuple(outputs_), n, q, seed)


class SweepKeywords(CoreKeywords, SigmaKeyword, GridKeyword, total=False):
    """The study keywords :func:`sweep` takes in ``**study`` (all but its own ``mode`` and ``vaulter``)."""


@takes_study(without=("mode", "vaulter"))  # its own: mode defaults to release, the vaulter's quantities are swept
def sweep(
    grid: Mapping[str, Sequence[float]],
    *,
    method: str = "pm1",
    outputs: Sequence[str] = ("apex",),
    client: Client | None = None,
    progress: bool | None = None,
    n: int = 3000,
    q: int = 5,
    seed: int = 0,
    mode: str = "release",
    vaulter: Vaulter | None = None,
    worker_timeout: float = 60.0,
    **study: Unpack[SweepKeywords],
) -> SweepResult:
    """Run ``method`` at every point of the full-factorial ``grid``; one row per point.

    The study keywords (below) are those of every driver, the same at every point (each left out is the
    Study's default); a name the grid sweeps cannot also be given.

    Parameters
    ----------
    grid : mapping
        name -> non-empty sequence of finite values; the names are :data:`AXES` ("eps", "vartheta0",
        "theta0" (rad), "sigma", "cv", and any :func:`register_axis` added).  A name swept cannot also be
        given as a study keyword.
    method : {"pm1", "pm2", "collocation", "mc"}
        The driver run on each point's Study (collocation with ``q`` nodes per parameter, Monte Carlo with
        ``n`` samples and ``seed``).
    outputs : sequence of str
        Release outcomes (tau_f, x_f, y_f, xdot_f, ydot_f, apex; release mode) and "x", "y" (mean and std
        at the last output time); each gives ``<name>_mean`` and ``<name>_std`` columns.
    client : dask.distributed.Client, optional
        Run one task per point on its cluster (``make extras EXTRAS=distributed`` in the checkout); the rows equal
        the local ones.  Warnings are recorded per point, so give the workers one thread each.
    progress : bool or None
        A progress bar of the points on stderr: None (default) shows one when stderr is a terminal and the
        sweep lasts more than about two seconds, True always, False never.
    mode : {"release", "spring"}
        Default "release" (the apex).
    vaulter : Vaulter, optional
        An athlete whose SI quantities the grid may sweep (:data:`SI_AXES`: mass, pole_length, speed,
        plant_angle, stiffness, in kg, m, m/s, rad, N/m); its quantities give eps, vartheta0 and theta0 at
        every point, so those cannot be given beside it.  Its unknown (None) is the ideal takeoff of each
        point: an unknown speed is solved by the point's Study, an unknown stiffness or plant angle the grid
        does not sweep by :meth:`polevault.Vaulter.solve` at each point (a pole re-chosen at each speed), and
        the rows then carry it (column ``stiffness`` in N/m, or ``plant_angle`` in rad).
        The result keeps it: ``SweepResult.to_physical()`` converts the rows.
    worker_timeout : float
        With ``client``: seconds to wait for a worker when its cluster has none, default 60 (as
        :func:`polevault.monte_carlo`).

    Returns
    -------
    SweepResult
    """
    start = time.perf_counter()
    validate.choice("method", method, METHODS)
    validate.choice("mode", mode, MODES)
    _progress.check(progress)
    if client is not None:
        from ..uncertainty import distributed

        distributed.check_client(client)
        worker_timeout = distributed.check_worker_timeout(worker_timeout)
    check_names(sweep, study)
    n = validate.integer("n", n, 2)
    q = validate.integer("q", q, 2, distributions.Q_MAX)  # every point's collocation would refuse more
    seed = validate.integer("seed", seed, 0)
    outputs_ = _check_outputs(outputs, mode)
    keywords: dict[str, Any] = {**study, "mode": mode}
    if vaulter is not None:
        given = [name for name in SPACE if study.get(name) is not None]
        if given:
            raise ValueError(f"give `vaulter` or `{given[0]}`, not both (the vaulter fixes the nominal parameters)")
        athlete, solve = _athlete(vaulter, grid if isinstance(grid, Mapping) else {})
        keywords["_vaulter"] = athlete
        if solve is not None:
            keywords["_solve"] = solve
        if athlete["stiffness"] is not None and athlete["plant_angle"] is not None:
            with warnings.catch_warnings():  # the vaulter has warned about its ranges (a point's row records them)
                warnings.simplefilter("ignore", RuntimeWarning)
                keywords.update(athlete_parameters(athlete))
    checked = _check_grid(grid, keywords)
    # a keyword wrong at every point is the caller's error, not a table of failed rows
    check_fixed(keywords, [*checked, *(SPACE.names if vaulter is not None else ())])
    count = math.prod(len(values) for values in checked.values())
    budget.require_memory(count * POINT_BYTES, f"a sweep of {count} points", "sweep fewer points")
    budget.warn_duration(
        _seconds(count, method, n, q, keywords),
        f"a sweep of {count} points by {method}",
        basis=f"at ~{POINT_SECONDS:g} s per point at dt = 1e-3 plus its ensemble at ~{budget.NS_PER_SAMPLE_STEP:g} ns "
        "per sample-step per core",
        lower="the points or `n`",
    )
    tasks = list(points(checked, method=method, outputs_=outputs_, keywords=keywords, n=n, q=q, seed=seed))
    with _progress.bar(len(tasks), desc="sweep", unit="point", progress=progress) as tick:
        rows = _run_local(tasks, tick) if client is None else _run_on(client, tasks, tick, worker_timeout)
    return SweepResult(
        tuple(rows),
        columns(list(checked), outputs_, keywords.get("_solve")),
        checked,
        method,
        mode,
        outputs_,
        elapsed_s=time.perf_counter() - start,
        vaulter=vaulter,
    )


def _seconds(count: int, method: str, n: int, q: int, keywords: Mapping) -> float:
    """Estimated duration of a local sweep of ``count`` points: each point's takeoff and trajectory
    (POINT_SECONDS) and its ensemble (n samples, or q^d collocation nodes) shared by the worker threads."""
    dt = keywords.get("dt") or 1e-3
    spread = keywords.get("uncertain") or keywords.get("random") or RANDOM_DEFAULT
    d = 1 if isinstance(spread, str) else len(spread)
    runs = n if method == "mc" else q**d if method == "collocation" else 0
    ensemble = runs * (RELEASE_HORIZON / dt) * budget.NS_PER_SAMPLE_STEP * 1e-9 / samples.default_threads()
    return count * (POINT_SECONDS * 1e-3 / dt + ensemble)


def _run_local(tasks: list[Point], tick: Callable[[int], None]) -> list[dict]:
    rows = []
    for task in tasks:
        rows.append(evaluate(task))
        tick(1)
    return rows


def evaluate_range(i0: int, i1: int, tasks: Sequence[Point]) -> list[dict]:
    """The rows of points ``i0`` to ``i1`` of ``tasks``: one task of a distributed sweep."""
    return [evaluate(task) for task in tasks[i0:i1]]


def _run_on(client, tasks: list[Point], tick: Callable[[int], None], worker_timeout: float = 60.0) -> list[dict]:
    """One task per point on a ``dask.distributed`` client (through :func:`polevault.uncertainty.distributed.map_block_ranges`:
    a window of tasks in flight on the client's own event loop, cancelled on an error or Ctrl-C); rows in
    task order."""
    from ..uncertainty import distributed

    # the points once, not with every task, under a key of this call's own (hash=False): a key hashed from
    # the contents is the next identical sweep's too, and releasing it here cancelled that sweep's tasks
    rows: list[dict] = []
    with distributed.guarded(client, worker_timeout) as vigil:  # a worker first: a scatter to none fails
        [shared] = client.scatter([tasks], broadcast=False, hash=False)
        try:
            distributed.map_block_ranges(
                client,
                evaluate_range,
                [(i, i + 1) for i in range(len(tasks))],
                lambda i0, i1, part: rows.extend(part),
                args=(shared,),
                name="polevault-sweep",
                completed=lambda i0, i1: tick(i1 - i0),
                vigil=vigil,
            )
        finally:
            client.cancel([shared])
    return rows
