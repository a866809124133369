"""Sobol indices of the model's outputs: first-order and total, by polynomial chaos or Monte Carlo.

Sobol indices decompose the variance of an output over **independent** inputs: the first-order index
of a parameter is the share of the variance its effect alone explains, the total index the share of
every effect it takes part in (alone or in interactions).  Two methods share one path
(:func:`indices`), through which the model (:class:`StudyModel`) and any Python function of
independent inputs (:class:`FunctionModel`, for checks against closed forms) go alike:

* ``"collocation"``: the outputs at the q^d nodes of each parameter's own Gauss rule
  (:func:`polevault.uncertainty.collocation.tensor_rule`) are projected onto the tensor basis orthonormal on the
  rule (a pseudo-spectral polynomial chaos, :func:`polevault.uncertainty.sobol_estimators.pce_coefficients`);
  the indices are sums of squared coefficients.  They are the exact indices of the discrete rule,
  which converge spectrally to the model's as q grows.
* ``"mc"``: the Saltelli design.  Base sample i has two independent points: A_i from the first d
  columns and B_i from the last d columns of row i of the counter-based stream of width 2 d
  (:func:`polevault.uncertainty.streams.standard_normals`, mapped through each parameter's marginal), so base
  sample i is a pure function of (seed, i); AB_i^(k) is A_i with parameter k from B_i.  The
  (d + 2) runs of each block of ``moments.BLOCK`` base samples are evaluated together by the shared
  sample kernel, reduced to the Saltelli/Jansen block sums (:mod:`polevault.uncertainty.sobol_estimators`) and
  merged in block-index order by a binary-counter tree, so the indices are bit-identical for any
  chunking, thread count, block order or process (:func:`mc_range` is one range of blocks: a task of
  a distributed run).  Bootstrap confidence intervals resample whole blocks (groups of blocks for
  long runs), from the block sums alone.

A base sample with a failed run (a drawn parameter outside the model's domain, a spring collapse) is
dropped with its d + 2 runs and counted.  A random parameter with zero spread has indices 0.
"""

from __future__ import annotations

import dataclasses
import math
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Any

import numpy as np

from ..model.kernels import RELEASE_NAMES
from ..model.parameters import SPACE
from ..runtime import budget, validate
from ..runtime import progress as _progress
from ..runtime.status import SUCCESS
from . import distributions, ensemble, moments, streams
from .ensemble import INVALID, compiling_ahead, failures, integrate_blocks, run_samples, step_grid, warn_work
from .study import DriverKeywords, Study, study_of, valid_mask
from .study_keywords import SIGMA, plain, received, takes_study

if TYPE_CHECKING:
    from typing import Unpack  # Python 3.11 (type checkers only: the package runs on 3.10)

    from distributed import Client

    from ..athlete.vaulter import Vaulter

# sobol_estimators (its dataclasses and kernels) is imported where it is used, so `import polevault` does not
# pay for it

METHODS = ("collocation", "mc")
GRID_OUTPUTS = ("x", "y")
#: base samples drawn and evaluated per chunk of the Monte Carlo design (a multiple of moments.BLOCK)
CHUNK = 4096
N_BOOT = 200
LEVEL = 0.95
#: fewest blocks of base samples whose bootstrap intervals mean something (fewer warn)
MIN_BOOT_BLOCKS = 20
#: most groups the bootstrap resamples: beyond 1024 blocks, aligned groups of 2^k blocks are merged
#: first (in tree order), so its memory stays bounded however long the run
BOOT_GROUPS = 1024


# ------------------------------------------------------------------------------------------- models


class FunctionModel:
    """A Python function of independent inputs, evaluated by :func:`indices` as the model is.

    Parameters
    ----------
    func : callable
        ``func(x)`` with x (m, d) in the order of ``marginals`` returns (m,) or (m, q_out) outputs; a
        row with a non-finite value counts as a failed run.
    marginals : sequence of Marginal
        The inputs' distributions (``polevault.Uniform(low=-pi, high=pi).bind(0.0, "x1")``).
    outputs : sequence of str, optional
        Names of the output columns (default "f" for one, else "f0", "f1", ...).
    """

    def __init__(self, func: Callable, marginals: Sequence, outputs: Sequence[str] | None = None):
        self.func = func
        self.marginals = tuple(marginals)
        self.names = tuple(m.name for m in self.marginals)
        self.params = self.names
        self._outputs = None if outputs is None else tuple(outputs)

    def columns(self, width: int) -> dict:
        names = self._outputs or (("f",) if width == 1 else tuple(f"f{j}" for j in range(width)))
        if len(names) != width:
            raise ValueError(f"`outputs` must name the {width} output columns, got {len(names)} names")
        return {name: j for j, name in enumerate(names)}

    def evaluate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, dict]:
        v = np.asarray(self.func(x), dtype=float)
        v = v[:, None] if v.ndim == 1 else v
        ok = np.isfinite(v).all(axis=1)
        return v, ok, ({"non-finite output": int((~ok).sum())} if not ok.all() else {})

    def rule(self, q: int) -> tuple[np.ndarray, list, list]:
        rules = [m.rule(q) for m in self.marginals]
        grids = np.meshgrid(*(x for x, _ in rules), indexing="ij")  # itertools.product order
        return np.stack([g.ravel() for g in grids], axis=1), [x for x, _ in rules], [w for _, w in rules]


_INDEPENDENT = (
    "`correlation` cannot be given to sobol: Sobol indices decompose the variance over independent inputs (the "
    "ANOVA decomposition), which correlated inputs do not have, so first-order and total indices would not be "
    "shares of the variance; run sobol without `correlation` (monte_carlo, perturbation and collocation take it)"
)


class StudyModel:
    """The pole-vault model of a :class:`polevault.Study` as a function of its random parameters with
    a spread (``names``), evaluated by the shared sample kernel on ``threads`` threads.

    ``outputs`` are those of :func:`sobol`; the kernel records x(t), y(t) on the grid only when one of
    them is asked for (the release outcomes alone skip the flight positions).
    """

    def __init__(self, study: Study, outputs: Sequence[str], threads: int | None = None):
        if study.copula is not None:
            raise ValueError(_INDEPENDENT)
        self.study = study
        self.params = study.random
        self.names = tuple(n for n in study.random if study.marginals[n].std > 0)
        self.marginals = tuple(study.marginals[n] for n in self.names)
        self.threads = threads
        self.outputs = tuple(outputs)
        grid = any(o in GRID_OUTPUTS for o in self.outputs)
        self.layout = moments.ValueLayout(len(study.t) if grid else 0, study.mode == "release")
        self.times, index = step_grid(study)
        self.index = index if grid else np.empty(0, dtype=np.int64)
        self._slots = [SPACE.index(n) for n in self.names]

    def columns(self, width: int) -> dict:
        split = self.layout.split(np.arange(width))
        return {name: split[name] for name in self.outputs}

    def evaluate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, dict]:
        params = np.tile(self.study.p0, (len(x), 1))  # a writable copy (the kernel's signature)
        params[:, self._slots] = x
        values = np.zeros((len(x), self.layout.width))
        status = np.empty(len(x), dtype=np.int64)
        valid = valid_mask(params)
        run_samples(params, valid, self.times, self.index, self.layout.release, values, status, self.threads)
        return values, np.isin(status, SUCCESS), failures(np.bincount(status, minlength=INVALID + 1))

    def rule(self, q: int) -> tuple[np.ndarray, list, list]:
        from .collocation import tensor_rule

        rule = tensor_rule(self.study, q)
        # the basis is built in the rule's variable (log x of a log-normal): better conditioned, same indices
        nodes = [np.log(x) if v == "log" else x for (x, _), v in zip(rule.rules, rule.variables)]
        return rule.params[:, self._slots], nodes, [w for _, w in rule.rules]


# ------------------------------------------------------------------------------------------- result


@dataclass(frozen=True)
class SobolResult:
    """First-order and total Sobol indices of each output, per random parameter.

    ``first[output][param]`` and ``total[output][param]`` are floats for the release outcomes (tau_f,
    x_f, y_f, xdot_f, ydot_f, apex) and read-only arrays on ``t`` for ``x`` and ``y``.  Monte Carlo
    fills ``first_ci`` and ``total_ci`` (same keys, (low, high) pairs or (G, 2) arrays, at confidence
    ``level``, bootstrap over blocks).  ``variance[output]`` is the output's variance the indices
    divide (0: indices 0).  ``n`` counts model runs; Monte Carlo's ``n_base`` the base samples kept,
    ``n_failed`` those dropped and ``failures`` their failed runs by reason.
    """

    method: str
    params: tuple
    outputs: tuple
    first: dict
    total: dict
    variance: dict
    n: int
    elapsed_s: float
    mode: str | None = None
    t: np.ndarray | None = None
    q: int | None = None
    n_base: int | None = None
    n_failed: int = 0
    failures: dict = field(default_factory=dict)
    first_ci: dict | None = None
    total_ci: dict | None = None
    level: float | None = None
    seed: int | None = None
    problem: dict = field(default_factory=dict)
    vaulter: Vaulter | None = None
    #: Monte Carlo estimates that break 0 <= first <= total <= 1 (outside [0, 1], or first above total
    #: beyond their intervals), one line each: too few samples for these indices
    flags: tuple = ()

    def __post_init__(self):
        for f in fields(self):
            object.__setattr__(self, f.name, moments.frozen(getattr(self, f.name)))

    def __repr__(self) -> str:
        # a summary: the indices of x(t), y(t) (101 points each) are in the fields and in to_pandas()
        from ..runtime.tables import span

        what = f"q={self.q}" if self.method == "collocation" else f"n_base={self.n_base}"
        parts = [f"method={self.method!r}", what, f"mode={self.mode!r}", f"n={self.n}", f"params={self.params}"]
        if self.t is not None:
            parts.append(f"t: {span(self.t)}")
        for out in self.outputs:
            first, total = self.first[out], self.total[out]
            last = "" if isinstance(next(iter(first.values()), 0.0), float) else " (last t)"
            pairs = ", ".join(
                f"{p} {float(np.atleast_1d(first[p])[-1]):.4f}/{float(np.atleast_1d(total[p])[-1]):.4f}"
                for p in self.params
            )
            parts.append(f"{out}{last} first/total: {pairs}")
        return f"SobolResult({', '.join(parts)})"

    def to_pandas(self):
        """The indices as a ``pandas.DataFrame`` (pandas is optional: ``make extras EXTRAS=tables`` in the checkout): one
        row per output, parameter and, for x and y, output time; columns output, param, t (NaN for a release
        outcome), first, total (and with Monte Carlo first_low, first_high, total_low, total_high)."""
        from ..runtime.tables import pandas

        pd = pandas("SobolResult.to_pandas")
        frames = []
        for out in self.outputs:
            for p in self.params:
                first, total = np.atleast_1d(self.first[out][p]), np.atleast_1d(self.total[out][p])
                scalar = np.ndim(self.first[out][p]) == 0
                data = {
                    "output": out,
                    "param": p,
                    "t": np.nan if scalar else np.asarray(self.t),
                    "first": first,
                    "total": total,
                }
                if self.first_ci is not None:
                    fci = np.reshape(self.first_ci[out][p], (-1, 2))
                    tci = np.reshape(self.total_ci[out][p], (-1, 2))
                    data.update(first_low=fci[:, 0], first_high=fci[:, 1], total_low=tci[:, 0], total_high=tci[:, 1])
                frames.append(pd.DataFrame(data))
        return pd.concat(frames, ignore_index=True)

    def to_dict(self) -> dict:
        """Every field as plain Python (for JSON)."""
        return {f.name: moments.plain(getattr(self, f.name)) for f in fields(self)}

    def to_physical(self, vaulter: Vaulter | None = None) -> dict:
        """In SI: times in s, variances in unit^2; the indices are unitless (see
        :func:`polevault.athlete.units.sobol_to_physical`).  For the athlete the result was computed with
        (``vaulter=``) when ``vaulter`` is None; a ``vaulter`` given must be that athlete (ValueError naming
        both), or, for a result computed without one, an athlete whose scales match the nominal vault."""
        from ..athlete.units import result_vaulter, sobol_to_physical

        return sobol_to_physical(self, result_vaulter(self.vaulter, vaulter))

    def table(self) -> list[dict]:
        """One row per scalar output and parameter: output, param, first, total (and with Monte Carlo
        first_low, first_high, total_low, total_high); empty without scalar outputs (spring mode)."""
        rows = []
        for out in self.outputs:
            for p in self.params:
                if not isinstance(self.first[out][p], float):
                    break  # a grid output
                row = {"output": out, "param": p, "first": self.first[out][p], "total": self.total[out][p]}
                if self.first_ci is not None and self.total_ci is not None:  # given together
                    (fl, fh), (tl, th) = self.first_ci[out][p], self.total_ci[out][p]
                    row.update(first_low=fl, first_high=fh, total_low=tl, total_high=th)
                rows.append(row)
        return rows


def _per_output(a: np.ndarray, columns: dict, names: tuple, params: tuple) -> dict:
    """output -> param -> entry of ``a`` (d, width, ...) over the parameters ``names``: a float (or a (low,
    high) pair) for a scalar output's column, an array for a grid output's columns; a parameter not in
    ``names`` (zero spread) gets zeros."""
    extra = a.shape[2:]
    out = {}
    for o, col in columns.items():
        scalar = np.ndim(col) == 0
        shape = extra if scalar else (len(col),) + extra
        row = {}
        for p in params:
            v = a[names.index(p)][col] if p in names else np.zeros(shape)
            if scalar:
                v = float(v) if np.ndim(v) == 0 else tuple(float(x) for x in v)
            row[p] = v
        out[o] = row
    return out


# ------------------------------------------------------------------------------------------ methods


def design(model, seed: int, start: int, stop: int) -> tuple[np.ndarray, np.ndarray]:
    """Base points A, B (stop - start, d) of base samples start..stop-1: the first and last d columns of
    rows start..stop-1 of ``seed``'s standard-normal stream of width 2 d, each mapped through its
    parameter's marginal (x = F^-1(Phi(z)))."""
    d = len(model.marginals)
    e = streams.standard_normals(seed, start, stop, 2 * d)
    a = np.empty((stop - start, d))
    b = np.empty((stop - start, d))
    for k, m in enumerate(model.marginals):
        a[:, k] = m.from_normal(e[:, k])
        b[:, k] = m.from_normal(e[:, d + k])
    return a, b


def _stacked(a: np.ndarray, b: np.ndarray, block: int) -> np.ndarray:
    """The runs of a range of base samples, block by block: per block of ``block`` base samples its
    rows of A, of B, then of each AB^(k), so each kernel block holds one matrix of one base block."""
    d = a.shape[1]
    parts = []
    for s in range(0, len(a), block):
        ab, bb = a[s : s + block], b[s : s + block]
        parts += [ab, bb]
        for k in range(d):
            m = ab.copy()
            m[:, k] = bb[:, k]
            parts.append(m)
    return np.concatenate(parts) if parts else np.empty((0, d))


@dataclass(frozen=True)
class RangeSums:
    """What :func:`mc_range` returns for base blocks ``b0`` to ``b1``: one :class:`BlockSums` per block (in
    order), the failed runs by reason and the base samples dropped."""

    b0: int
    b1: int
    blocks: tuple
    failures: dict
    dropped: int


def mc_range(b0: int, b1: int, model, seed: int, n: int) -> RangeSums:
    """The Saltelli block sums of base blocks ``b0`` to ``b1`` (of ``moments.BLOCK`` base samples) of the
    ``n`` base samples of ``seed``: a pure function of its arguments, one task of a distributed run
    (merge the ranges' blocks in block-index order, :class:`polevault.uncertainty.sobol_estimators.SaltelliMerger`)."""
    from . import sobol_estimators as se

    block = moments.BLOCK
    i0, i1 = b0 * block, min(n, b1 * block)
    a, b = design(model, seed, i0, i1)
    values, ok, reasons = model.evaluate(_stacked(a, b, block))
    d, width = a.shape[1], values.shape[1]
    blocks, dropped, r0 = [], 0, 0
    for s in range(i0, i1, block):
        r = min(block, i1 - s)
        rows = slice(r0, r0 + (d + 2) * r)
        v = values[rows].reshape(d + 2, r, width)
        keep = ok[rows].reshape(d + 2, r).all(axis=0)
        blocks.append(se.saltelli_blocks(v[0], v[1], v[2:], keep))
        dropped += int(r - keep.sum())
        r0 += (d + 2) * r
    return RangeSums(b0, b1, tuple(blocks), reasons, dropped)


class _BootGroups:
    """Block sums grouped for the bootstrap: aligned groups of ``size`` blocks (a power of two, so that
    at most BOOT_GROUPS groups remain), each merged in tree order as it completes."""

    def __init__(self, n_blocks: int):
        self.size = 1 << max(0, math.ceil(math.log2(max(1.0, n_blocks / BOOT_GROUPS))))
        self.groups: list = []
        self._pending: list = []

    def push(self, blocks) -> None:
        from . import sobol_estimators as se

        for blk in blocks:
            self._pending.append(blk)
            if len(self._pending) == self.size:
                self.groups.append(se.merge_blocks(self._pending))
                self._pending = []

    def result(self) -> list:
        from . import sobol_estimators as se

        return self.groups + ([se.merge_blocks(self._pending)] if self._pending else [])


def _add(total: dict, part: dict) -> dict:
    """Counts by reason of both (in the order the reasons first appear: the same in every run)."""
    out = dict(total)
    for k, v in part.items():
        out[k] = out.get(k, 0) + v
    return out


def _mc(
    model, n: int, seed: int, chunk: int, n_boot: int, level: float, advance, client=None, worker_timeout: float = 60.0
) -> dict:
    from . import distributed
    from . import sobol_estimators as se

    n_blocks = (n + moments.BLOCK - 1) // moments.BLOCK
    merger, boot = se.SaltelliMerger(), _BootGroups(n_blocks)
    tally: dict[str, Any] = {"reasons": {}, "dropped": 0}
    d = len(model.names)

    def consume(b0: int, b1: int, part: RangeSums) -> None:  # in block order, locally as on a cluster
        merger.push_blocks(part.blocks)
        boot.push(part.blocks)
        tally["reasons"] = _add(tally["reasons"], part.failures)
        tally["dropped"] += part.dropped

    def completed(b0: int, b1: int) -> None:
        advance((min(n, b1 * moments.BLOCK) - b0 * moments.BLOCK) * (d + 2))

    ranges = distributed.block_ranges(n_blocks, max(1, chunk // moments.BLOCK))
    if client is None:
        for b0, b1 in ranges:
            consume(b0, b1, mc_range(b0, b1, model, seed, n))
            completed(b0, b1)
    else:
        with distributed.guarded(client, worker_timeout) as vigil:
            distributed.warm_sobol(client)
            distributed.map_block_ranges(
                client,
                mc_range,
                ranges,
                consume,
                args=(model, seed, n),
                name="polevault-sobol",
                completed=completed,
                vigil=vigil,
            )
    reasons, dropped = tally["reasons"], tally["dropped"]
    sums = merger.result()
    if sums.n < 2:
        raise ValueError(f"only {sums.n} of {n} base samples succeeded ({reasons}); cannot form Sobol indices")
    first, total = se.indices(sums)
    first_reps, total_reps = se.bootstrap_replicates(boot.result(), n_boot=n_boot, seed=seed)
    first_ci, total_ci = se.percentile_interval(first_reps, level), se.percentile_interval(total_reps, level)
    return dict(
        implausible=se.implausible(first, total, first_ci, total_ci),
        first=first,
        total=total,
        variance=sums.m2 / (2 * sums.n),
        first_ci=first_ci,
        total_ci=total_ci,
        n=n * (d + 2),
        n_base=sums.n,
        n_failed=dropped,
        failures=reasons,
    )


def _collocation(model, q: int) -> dict:
    from . import sobol_estimators as se

    points, nodes, weights = model.rule(q)
    values, ok, reasons = model.evaluate(points)
    if not ok.all():
        i = int(np.argmin(ok))
        where = ", ".join(f"{name}={float(v):.6g}" for name, v in zip(model.names, points[i]))
        raise ValueError(
            f"collocation node {i} ({where}) failed ({reasons}); {int((~ok).sum())} of {len(ok)} nodes failed - "
            "a polynomial chaos cannot drop a node without bias: lower the spread or `q`, or use method='mc'"
        )
    pce = se.pce_coefficients(values, weights, nodes)
    first, total = se.indices_from_pce(pce)
    return dict(first=first, total=total, variance=(pce.coefficients[1:] ** 2).sum(axis=0), n=len(points))


def _checked(method, q, n, seed, n_boot, level, chunk, progress, client=None) -> tuple:
    """The method arguments validated (messages naming each), before any work."""
    from . import sobol_estimators as se

    _progress.check(progress)
    method = validate.choice("method", method, METHODS)
    if client is not None:
        from . import distributed

        distributed.check_client(client)
        if method != "mc":
            raise ValueError(
                f"`client` runs method='mc' on a Dask cluster (the collocation rule's runs are one local batch), "
                f"got method={method!r}: drop `client` or use method='mc'"
            )
    checked = (
        method,
        validate.integer("q", q, 2, distributions.Q_MAX),
        validate.integer("n", n, 2),
        validate.integer("seed", seed, 0),
        validate.integer("n_boot", n_boot, 1, se.BOOT_MAX),
        validate.in_open("level", level, 0.0, 1.0),
        validate.integer("chunk", chunk, 1),
    )
    return checked


def _warn_thin_intervals(n: int, n_boot: int, level: float) -> None:
    """Warn before a Monte Carlo design whose bootstrap intervals cannot hold: the bootstrap resamples whole
    blocks of ``moments.BLOCK`` base samples (one block gives a zero-width interval around any estimate), and
    a percentile interval needs replicates beyond each end."""
    blocks = -(-n // moments.BLOCK)
    if blocks < MIN_BOOT_BLOCKS:
        warnings.warn(
            f"`n` = {n} base samples make {blocks} block(s) of {moments.BLOCK}, and the confidence intervals "
            f"resample whole blocks: below {MIN_BOOT_BLOCKS} blocks (n >= {MIN_BOOT_BLOCKS * moments.BLOCK}) they "
            "are too narrow or empty and may exclude the index",
            RuntimeWarning,
            stacklevel=4,
        )
    need = math.ceil(2.0 / (1.0 - level))
    if n_boot < need:
        warnings.warn(
            f"`n_boot` = {n_boot} replicates cannot give {level:.0%} percentile intervals (at least {need} needed): "
            "the intervals are the extreme replicates",
            RuntimeWarning,
            stacklevel=4,
        )


def _method(
    model,
    method: str,
    q: int,
    n: int,
    seed: int,
    n_boot: int,
    level: float,
    chunk: int,
    advance,
    client,
    worker_timeout,
):
    """The arrays of the indices by ``method`` (see :func:`indices`); ``advance(runs)`` follows the runs done."""
    if not model.names:  # nothing varies: every index is 0 (one nominal run gives the outputs' layout)
        width = model.evaluate(np.zeros((1, 0)))[0].shape[1]
        zero = np.zeros((0, width))
        out = dict(first=zero, total=zero, variance=np.zeros(width), n=1)
        if method == "mc":
            out.update(first_ci=np.zeros((0, width, 2)), total_ci=np.zeros((0, width, 2)), n_base=n)
        advance(1)
        return out
    if method == "mc":
        return _mc(model, n, seed, chunk, n_boot, level, advance, client, worker_timeout)
    out = _collocation(model, q)
    advance(out["n"])  # the rule's runs are one batch
    return out


def indices(
    model,
    *,
    method: str = "collocation",
    q: int = 7,
    n: int = 2**14,
    seed: int = 0,
    n_boot: int = N_BOOT,
    level: float = LEVEL,
    chunk: int = CHUNK,
    progress: bool | None = None,
    client=None,
    worker_timeout: float = 60.0,
) -> SobolResult:
    """Sobol indices of a model (:class:`StudyModel` or :class:`FunctionModel`); arguments as :func:`sobol`.

    The one path of both methods for every model: a model gives its inputs' marginals, their tensor
    rule (``rule(q)``) and ``evaluate(x)`` of (m, d) points to (values, ok, failures by reason).
    """
    method, q, n, seed, n_boot, level, chunk = _checked(method, q, n, seed, n_boot, level, chunk, progress, client)
    if client is not None:
        from . import distributed

        worker_timeout = distributed.check_worker_timeout(worker_timeout)
    if method == "mc":  # here, not in _checked: sobol() checks its arguments twice
        _warn_thin_intervals(n, n_boot, level)
    start = time.perf_counter()
    d = len(model.names)
    runs = (n * (d + 2) if method == "mc" else q**d) if d else 1
    with _progress.bar(runs, desc="sobol", unit="run", progress=progress) as advance:
        out = _method(model, method, q, n, seed, n_boot, level, chunk, advance, client, worker_timeout)
    columns = model.columns(out["variance"].shape[0])
    names, params = model.names, model.params
    reasons = out.get("failures", {})
    if out.get("n_failed"):
        warnings.warn(
            f"sobol: {out['n_failed']} of {n} base samples dropped (failed runs: {reasons})",
            RuntimeWarning,
            stacklevel=3,
        )
    variance = {o: (float(out["variance"][c]) if np.ndim(c) == 0 else out["variance"][c]) for o, c in columns.items()}
    mc = method == "mc"
    flags = _flags(out, columns, names, model) if mc and names else ()
    if flags:
        warnings.warn(
            f"sobol: {len(flags)} Monte Carlo estimate(s) break 0 <= first <= total <= 1 by more than sampling error "
            f"explains ({'; '.join(flags[:4])}{'; ...' if len(flags) > 4 else ''}): the indices are "
            f"noise at n = {n}; raise `n` (SobolResult.flags lists them all)",
            RuntimeWarning,
            stacklevel=3,
        )
    return SobolResult(
        method=method,
        params=tuple(params),
        outputs=tuple(columns),
        first=_per_output(out["first"], columns, names, params),
        total=_per_output(out["total"], columns, names, params),
        variance=variance,
        n=int(out["n"]),
        elapsed_s=time.perf_counter() - start,
        q=None if mc else q,
        n_base=int(out["n_base"]) if mc else None,
        n_failed=int(out.get("n_failed", 0)),
        failures=reasons,
        first_ci=_per_output(out["first_ci"], columns, names, params) if mc else None,
        total_ci=_per_output(out["total_ci"], columns, names, params) if mc else None,
        level=level if mc else None,
        seed=seed if mc else None,
        flags=flags,
    )


def _flags(out: dict, columns: dict, names: tuple, model) -> tuple[str, ...]:
    """One line per (output, parameter) whose estimates :func:`sobol_estimators.implausible` marks."""
    from . import sobol_estimators as se

    mask, first, total = out["implausible"], out["first"], out["total"]
    lo_f, hi_f, lo_t, hi_t = (
        out["first_ci"][..., 0],
        out["first_ci"][..., 1],
        out["total_ci"][..., 0],
        out["total_ci"][..., 1],
    )
    lines = []
    for o, col in columns.items():
        for k, p in enumerate(names):
            m = mask[k][col]
            if np.ndim(col) == 0:
                c = int(col)
                f, t = (
                    f"first({p}) = {first[k, c]:.4g} [{lo_f[k, c]:.4g}, {hi_f[k, c]:.4g}]",
                    (f"total({p}) = {total[k, c]:.4g} [{lo_t[k, c]:.4g}, {hi_t[k, c]:.4g}]"),
                )
                if m & se.OUT_OF_RANGE:
                    lines.append(f"{o}: {f}, {t}: outside [0, 1]")
                if m & se.FIRST_ABOVE_TOTAL:
                    lines.append(f"{o}: {f} above {t}")
                continue
            for bit, what in ((se.OUT_OF_RANGE, "outside [0, 1]"), (se.FIRST_ABOVE_TOTAL, "first above total")):
                hit = np.flatnonzero(m & bit)
                if hit.size:
                    times = getattr(model, "study", None)
                    at = "" if times is None else f" from t = {float(times.t[hit[0]]):.4g}"
                    lines.append(f"{o}: {p}'s indices {what} at {hit.size} of {len(m)} times{at}")
    return tuple(lines)


def _outputs(outputs, mode: str) -> tuple[str, ...]:
    allowed = GRID_OUTPUTS + (RELEASE_NAMES if mode == "release" else ())
    if outputs is None:
        return allowed
    if isinstance(outputs, str):
        outputs = [part.strip() for part in outputs.split(",")]
    try:
        outputs = tuple(outputs)
    except TypeError:
        raise ValueError(
            f"`outputs` must be output names such as ('apex', 'tau_f'), got {validate.show(outputs)}"
        ) from None
    if not outputs:
        raise ValueError(f"`outputs` must name at least one output ({', '.join(allowed)}), got none")
    for name in outputs:
        if not isinstance(name, str) or name not in allowed:
            hint = " (a release outcome: only in mode='release')" if name in RELEASE_NAMES else ""
            raise ValueError(
                f"`outputs` must name outputs of {mode} mode ({', '.join(allowed)}), got {validate.show(name)}{hint}"
            )
    if len(set(outputs)) != len(outputs):
        raise ValueError(f"`outputs` must not repeat an output, got {list(outputs)}")
    return tuple(o for o in allowed if o in outputs)  # the layout's order


@takes_study(mode="release")  # the release outcomes are its quantities of interest
def sobol(
    sigma: float | Mapping[str, float] | Study = SIGMA,
    *,
    method: str = "collocation",
    q: int = 7,
    n: int = 2**14,
    outputs: Sequence[str] | None = None,
    seed: int = 0,
    n_boot: int = N_BOOT,
    level: float = LEVEL,
    chunk: int = CHUNK,
    threads: int | None = None,
    client: Client | None = None,
    progress: bool | None = None,
    worker_timeout: float = 60.0,
    **study: Unpack[DriverKeywords],
) -> SobolResult:
    """Sobol first-order and total indices of x(t), y(t) and the release outcomes.

    ``sigma`` may be a :class:`polevault.Study` (which fixes the study keywords), as in every driver.
    ``correlation`` is not supported: Sobol indices assume independent inputs, so a correlation (or a
    Study with one) raises ``ValueError`` naming `correlation`.  ``mode`` defaults to ``"release"`` (the
    release outcomes are the quantities of interest), unlike the other drivers; a Study's own mode
    otherwise.  With a ``vaulter`` the result keeps it (``SobolResult.vaulter``) and ``to_physical()``
    converts for it.

    Parameters
    ----------
    method : {"collocation", "mc"}
        Polynomial chaos on the q^d tensor Gauss rule (default), or Monte Carlo (Saltelli design of
        ``n`` base samples, n (d + 2) runs, with bootstrap confidence intervals).
    q : int
        Collocation nodes per random parameter, 2 to 20 (default 7: 343 runs for three parameters).
    n : int
        Monte Carlo base samples (>= 2, default 2**14).
    outputs : sequence of str, optional
        Outputs to analyse, of ``x``, ``y`` (indices on the grid ``t``) and in release mode ``tau_f``,
        ``x_f``, ``y_f``, ``xdot_f``, ``ydot_f``, ``apex``; default all of the mode's.  Asking for no grid
        output makes Monte Carlo skip the flight positions.
    seed : int
        Seed of the counter-based stream (Monte Carlo) and of the bootstrap.
    n_boot, level : int, float
        Bootstrap replicates (default 200) and confidence level (default 0.95) of the intervals.
    chunk : int
        Base samples drawn and evaluated at once (rounded down to a multiple of 64, at least 64): the
        memory of a chunk, never all n (d + 2) runs; the indices do not depend on it.
    threads : int, optional
        Worker threads of the sample kernel (default Numba's ``NUMBA_NUM_THREADS``).  Not used with ``client``.
    client : dask.distributed.Client, optional
        Run Monte Carlo on a Dask cluster (``make extras EXTRAS=distributed`` in the checkout): one task per chunk,
        one core per Dask worker thread; indices, intervals and variances are bit-identical to the local
        run for any number of workers and ``chunk`` (see :mod:`polevault.uncertainty.distributed`).  With
        ``method="collocation"`` it raises ``ValueError`` naming `client`.
    progress : bool, optional
        A progress bar of the model runs on stderr: None (default) shows one when stderr is a terminal
        and the run lasts more than about two seconds, True always, False never.
    worker_timeout : float
        With ``client``: seconds to wait for a worker when its cluster has none, default 60 (as
        :func:`polevault.monte_carlo`).

    Returns
    -------
    SobolResult

    Raises
    ------
    ValueError
        An argument out of its domain, naming it: an unknown ``method``, ``outputs`` not of the mode,
        a ``correlation``, the study's own errors (distributions, cv, bounds); a failed collocation node.
    """
    keywords = received(sobol, study)
    method, q, n, *_ = _checked(method, q, n, seed, n_boot, level, chunk, progress, client)
    if client is not None:
        from . import distributed

        distributed.check_worker_timeout(worker_timeout)
    if threads is not None:
        threads = validate.integer("threads", threads, 1, ensemble.default_threads())  # NUMBA_NUM_THREADS
    if plain(keywords["correlation"]) is not None and not isinstance(sigma, Study):
        raise ValueError(_INDEPENDENT)  # before the takeoff solve (a Study with one is refused by StudyModel)
    with compiling_ahead(integrate_blocks):  # a cold cache: the sample kernel compiles beside the takeoff
        prob = study_of(sigma, **keywords)
    model = StudyModel(prob, _outputs(outputs, prob.mode), 1 if client is not None else threads)  # a task: one core
    d = len(model.names)
    runs = n * (d + 2) if method == "mc" else q**d
    at_once = (
        min(runs, max(moments.BLOCK, chunk // moments.BLOCK * moments.BLOCK) * (d + 2)) if method == "mc" else runs
    )
    # per run: its values, parameters, design columns, mask and status
    budget.require_memory(
        at_once * (8 * (model.layout.width + len(SPACE) + 2 * d) + 10),
        f"{at_once} model runs at once",
        "lower `chunk`" if method == "mc" else "lower `q`",
    )
    warn_work(prob, model.index, runs, f"sobol ({method}) with {runs} model runs")
    res = indices(
        model,
        method=method,
        q=q,
        n=n,
        seed=seed,
        n_boot=n_boot,
        level=level,
        chunk=chunk,
        progress=progress,
        client=client,
        worker_timeout=worker_timeout,
    )
    return dataclasses.replace(res, mode=prob.mode, t=prob.t, problem=prob.describe(), vaulter=prob.vaulter)
