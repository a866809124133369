"""How likely is a clearance: P(apex > height) of the free-flight apex of a study.

Four estimates of one probability:

* ``"mc"``: Monte Carlo over the study's counter-based sample stream (the samples of
  :func:`polevault.monte_carlo` with the same seed), streamed in chunks; a sample that fails (never
  releases, collapses, or draws a parameter outside the model's domain) is a vault that does not clear:
  it is counted in ``n`` and ``n_failed``, never dropped.  Standard error sqrt(p (1 - p) / n).
* ``"pm1"``, ``"pm2"``: the normal approximation 1 - Phi((height - mean) / std) of the perturbation
  method's apex moments (no standard error: the error is the Gaussian assumption's).
* ``"collocation"``: the polynomial chaos of the apex on the tensor Gauss rule of
  :func:`polevault.uncertainty.collocation.tensor_rule` (q^d model runs), sampled ``n`` times with inputs from the same
  distributions and the same counter-based stream as Monte Carlo, so its tails follow the model, not a
  Gaussian guess.  Its standard error is that of the surrogate draws alone (the surrogate's own
  truncation error shrinks with ``q``).  The draws run in two kernels, the stream of
  :mod:`polevault.uncertainty.stream_kernel` and the Horner rule of :func:`surrogate_sums`, and are counted without
  keeping them (10^5 draws in a quarter of the time NumPy's generators and array passes took).
"""

from __future__ import annotations

import contextlib
import functools
import math
import time
from collections.abc import Iterator
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING

import numba
import numpy as np

from ..model import integrate, kernels
from ..runtime import budget, validate
from . import streams
from .ensemble import (
    CHUNK,
    compiling_ahead,
    default_threads,
    integrate_blocks,
    run_samples,
    share_blocks,
    step_grid,
    warn_work,
)
from .moments import plain
from .study import CoreKeywords, SigmaKeyword, Study, VaulterKeyword, draw_range, study_of, valid_mask
from .study_keywords import SIGMA, received, takes_study

if TYPE_CHECKING:
    from typing import Unpack  # Python 3.11 (type checkers only: the package runs on 3.10)

    from ..athlete.vaulter import Vaulter
    from .sobol_estimators import PCE

METHODS = ("mc", "pm1", "pm2", "collocation")


class ClearanceKeywords(CoreKeywords, SigmaKeyword, VaulterKeyword, total=False):
    """The study keywords :func:`clearance_probability` takes (all but ``t`` and ``mode``: release mode)."""


#: one draw of the apex surrogate (the jitted stream, the transform and the polynomial; measured 40-60 ns
#: on the 2-core development machine, under load; for the duration warning only)
NS_PER_DRAW = 100.0
Q_DEFAULT = 7  # nodes per random parameter of the collocation surrogate (a polynomial of degree 6 in each)
_APEX = kernels.RELEASE_NAMES.index("apex")


@dataclass(frozen=True)
class Clearance:
    """P(apex > height) by one method.

    Attributes
    ----------
    p : float
        The probability, in [0, 1].
    se : float or None
        Its standard error: binomial for Monte Carlo and for the collocation surrogate's draws; None
        for the perturbation method (a normal approximation has no sampling error).
    method : str
        "mc", "pm1", "pm2" or "collocation".
    n : int
        Monte Carlo samples or surrogate draws (1 for the perturbation method), failed ones included.
    n_failed : int
        Monte Carlo samples that failed (counted as not clearing); 0 for the other methods.
    height : float
        The bar over the pole length R0 (a bar asked in metres with ``vaulter=`` is converted).
    unit : str
        "R0": like every result, the fields are in the model's units whatever units the question was
        asked in; :meth:`to_physical` gives metres.
    mean, std : float
        The apex's mean and standard deviation by the method, over R0 (Monte Carlo and collocation: over
        the samples or draws that released).
    q : int or None
        Collocation nodes per random parameter (None for the other methods).
    elapsed_s : float
        Wall time of the estimate (the study's set-up excluded).
    problem : dict
        The study (``Study.describe()``: its nominal parameters, spread, mode).
    vaulter : Vaulter or None
        The athlete of ``vaulter=`` (complete: its unknown solved), or None.
    """

    p: float
    se: float | None
    method: str
    n: int
    n_failed: int
    height: float
    unit: str
    mean: float
    std: float
    q: int | None
    elapsed_s: float
    problem: dict = field(default_factory=dict)
    vaulter: Vaulter | None = None

    def to_dict(self) -> dict:
        """The fields as plain Python (for JSON; the vaulter as its ``to_dict()``, or None)."""
        return {f.name: plain(getattr(self, f.name)) for f in fields(self)}

    def to_physical(self, vaulter: Vaulter | None = None) -> dict:
        """The estimate in SI: the vaulter's fields, ``p``, ``se``, ``method``, ``n``, ``n_failed``, ``q``,
        ``height_m``, ``apex_mean_m``, ``apex_std_m``.  For the athlete of ``vaulter=`` when ``vaulter`` is
        None; a ``vaulter`` given must be that athlete (ValueError naming both), or, for an estimate computed
        without one, an athlete whose scales match the nominal vault."""
        from ..athlete.units import matching_vaulter, result_vaulter

        v = result_vaulter(self.vaulter, vaulter)
        p = self.problem
        v = matching_vaulter(v, eps=p["eps"], theta0=p["theta0"], vartheta0=p["vartheta0"])
        r0 = v.length_scale
        return {
            **v.to_dict(),
            **{name: getattr(self, name) for name in ("p", "se", "method", "n", "n_failed", "q")},
            "height_m": self.height * r0,
            "apex_mean_m": self.mean * r0,
            "apex_std_m": self.std * r0,
        }


@takes_study(without=("t", "mode"))
def clearance_probability(
    height: float,
    *,
    method: str = "mc",
    n: int = 100_000,
    seed: int = 0,
    q: int = Q_DEFAULT,
    **study: Unpack[ClearanceKeywords],
) -> Clearance:
    """P(apex > height): how likely the free-flight apex clears a bar at ``height``.

    The study keywords (below) are those of every driver in release mode (``sigma`` may be a release-mode
    :class:`polevault.Study`, which then fixes every study keyword).  With ``vaulter`` (an incomplete one
    is ``solve()``-d first) ``height`` is in metres; the result stays in the model's units (``height``,
    ``mean``, ``std`` over R0, as every result's) and keeps the athlete: ``Clearance.to_physical()``
    gives metres.

    Parameters
    ----------
    height : float
        The bar: over the pole length R0 (the model's unit), or in metres with ``vaulter``.  Finite.
    method : {"mc", "pm1", "pm2", "collocation"}
        See the module docstring.
    n : int
        Monte Carlo samples, or draws of the collocation surrogate (>= 2; ignored by PM).
    seed : int
        Seed of the counter-based stream (Monte Carlo and the surrogate's draws).
    q : int
        Collocation nodes per random parameter with a spread (2 to 20).

    Returns
    -------
    Clearance

    Raises
    ------
    ValueError
        A non-finite ``height``, an unknown ``method``, a bad ``n``, ``q``, ``seed`` or study argument,
        naming it.
    """
    keywords = received(clearance_probability, study)
    height = validate.finite("height", height)
    validate.choice("method", method, METHODS)
    # one sample has no spread: std NaN and a binomial SE of 0 (PM ignores n)
    n = validate.integer("n", n, 2 if method in ("mc", "collocation") else 1)
    q = validate.integer("q", q, 2, 20)
    seed = validate.integer("seed", seed, 0)
    with compiling_ahead(integrate_blocks) if method in ("mc", "collocation") else contextlib.nullcontext():
        prob = release_study(**keywords)
    h = height if prob.vaulter is None else height / prob.vaulter.length_scale
    start = time.perf_counter()
    if method == "mc":
        p, se, mean, std, count, failed = mc_exceedance(prob, h, n, seed)
    elif method == "collocation":
        p, se, mean, std = surrogate_exceedance(apex_surrogate(prob, q), h, n, seed)
        count, failed = n, 0
    else:
        from .perturbation import perturbation

        release = perturbation(prob, order=int(method[2])).release
        assert release is not None  # release mode
        mean, std = release["apex"]
        p, se, count, failed = normal_exceedance(h, mean, std), None, 1, 0
    return Clearance(
        p=float(p),
        se=None if se is None else float(se),
        method=method,
        n=int(count),
        n_failed=int(failed),
        height=h,
        unit="R0",
        mean=float(mean),
        std=float(std),
        q=q if method == "collocation" else None,
        elapsed_s=time.perf_counter() - start,
        problem=prob.describe(),
        vaulter=prob.vaulter,
    )


def release_study(sigma=SIGMA, *, vaulter: Vaulter | None = None, **keywords) -> Study:
    """The release-mode Study of the arguments (a ``vaulter`` gives its nominal vault, as in every driver).

    The grid is the single time 0: only the release outcomes are wanted.  A :class:`polevault.Study` as
    ``sigma`` must be in release mode and comes with no keyword and no vaulter."""
    if isinstance(sigma, Study):
        if sigma.mode != "release":
            raise ValueError(
                f"`sigma` must be a release-mode Study (the apex is a release outcome), got {sigma.mode!r}"
            )
        return study_of(sigma, vaulter=vaulter, **keywords)
    return Study(sigma, vaulter=vaulter, t=[0.0], mode="release", **keywords)


def normal_exceedance(h: float, mean: float, std: float) -> float:
    """1 - Phi((h - mean) / std), the step at h for std = 0."""
    if std <= 0:
        return 1.0 if mean > h else 0.0
    return 0.5 * math.erfc((h - mean) / (std * math.sqrt(2.0)))


# ------------------------------------------------------------------------------------------- Monte Carlo


def apex_chunks(study: Study, n: int, seed: int, chunk: int = CHUNK) -> Iterator[tuple[np.ndarray, int]]:
    """(apex of the samples that released, count of the failed ones) per chunk of samples 0..n-1 of
    ``seed``'s counter-based stream (the draws of Monte Carlo), integrated by the shared sample kernel."""
    times, _ = step_grid(study)
    warn_work(study, np.zeros(1, dtype=np.int64), n, f"{n} release samples")
    no_grid = np.empty(0, dtype=np.int64)  # release outcomes only
    for start in range(0, n, chunk):
        stop = min(n, start + chunk)
        params = draw_range(study, seed, start, stop)
        values = np.zeros((stop - start, kernels.N_RELEASE))
        status = np.empty(stop - start, dtype=np.int64)
        run_samples(params, valid_mask(params), times, no_grid, True, values, status)
        ok = status == integrate.RELEASED
        yield values[ok, _APEX], int((~ok).sum())


def mc_exceedance(study, h: float, n: int, seed: int) -> tuple[float, float, float, float, int, int]:
    """(p, its binomial SE, mean, std of the released, n, failed) over Monte Carlo samples 0..n-1 of ``seed``."""
    cleared = failed = released = 0
    shift = total = total2 = 0.0
    for apex, bad in apex_chunks(study, n, seed):
        cleared += int(np.count_nonzero(apex > h))
        failed += bad
        if released == 0 and len(apex):
            shift = float(apex[0])  # sums of deviations from a sample: no cancellation in the variance
        released += len(apex)
        total += float(np.sum(apex - shift))
        total2 += float(np.sum((apex - shift) ** 2))
    p = cleared / n
    mean = shift + total / released if released else math.nan
    var = (total2 - total * total / released) / (released - 1) if released > 1 else math.nan
    return p, math.sqrt(p * (1.0 - p) / n), mean, math.sqrt(max(var, 0.0)), n, failed


# -------------------------------------------------------------------------------------------- collocation


@dataclass(frozen=True)
class ApexSurrogate:
    """The polynomial chaos of the apex over the random parameters with a spread.

    ``pce`` is a :class:`polevault.uncertainty.sobol_estimators.PCE` in the variables of the tensor rule (the
    parameter itself, log x of a log-normal, or the copula's independent normal e); ``constant`` is the
    apex when nothing has a spread (then ``pce`` is None)."""

    study: Study
    spread: tuple[str, ...]
    variables: tuple[str, ...]
    pce: PCE | None
    constant: float
    power: np.ndarray | None = None  # power_coefficients(pce)

    def draws(self, seed: int, start: int, stop: int) -> np.ndarray:
        """Surrogate apexes of samples start..stop-1 of ``seed``'s stream (the inputs of Monte Carlo), by
        NumPy: the reference of the kernel :func:`surrogate_sums` that :func:`surrogate_exceedance` runs."""
        if self.pce is None:
            return np.full(stop - start, self.constant)
        source = self.source(streams.standard_normals(seed, start, stop, len(self.study.random)))
        columns, scale, offset = self.scaling()
        assert self.power is not None  # given with the pce
        t = []
        for col, a, b in zip(columns, scale, offset):
            scaled = np.multiply(source[:, col], a)  # one pass, contiguous
            scaled += b
            t.append(scaled)
        return _horner(self.power, t)

    def scaling(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(columns, scale, offset) (d,): the rule's variables t_k = (u_k - centre_k) / half_width_k, as the
        bases take them, are source[:, columns[k]] * scale[k] + offset[k] with ``source`` of
        :meth:`source`.  u_k is affine in the draws' standard normal for the copula's normal e, for log x
        of a log-normal and for a normal x (without a copula z = e: log x = mu + s z, x = mean + std z)."""
        st = self.study
        assert self.pce is not None  # only a surrogate with a spread is scaled
        columns = np.array([st.random.index(name) for name in self.spread], dtype=np.int64)
        scale, offset = np.empty(len(self.spread)), np.empty(len(self.spread))
        for k, (name, var, basis) in enumerate(zip(self.spread, self.variables, self.pce.bases)):
            marginal = st.marginals[name]
            a, b = 1.0, 0.0  # the copula's e, or an x mapped by source()
            if var == "log":
                a, b = marginal.parent[1], marginal.parent[0]
            elif var == "x" and marginal.kind == "normal":
                a, b = marginal.std, marginal.mean
            scale[k], offset[k] = a / basis.half_width, (b - basis.centre) / basis.half_width
        return columns, scale, offset

    def source(self, e: np.ndarray) -> np.ndarray:
        """The draws' independent standard normals ``e`` (m, n_random), each column of an x that is not
        affine in its normal (uniform, truncated normal) replaced by x itself (in a copy)."""
        st = self.study
        mapped = [
            name for name, var in zip(self.spread, self.variables) if var == "x" and st.marginals[name].kind != "normal"
        ]
        if not mapped:
            return e
        out = np.array(e)
        for name in mapped:
            col = st.random.index(name)
            out[:, col] = st.marginals[name].from_normal(e[:, col])
        return out


def apex_surrogate(study: Study, q: int) -> ApexSurrogate:
    """The apex's polynomial chaos on the q^d tensor rule of ``study`` (q^d model runs; a failed node raises)."""
    from . import collocation
    from .sobol_estimators import pce_coefficients

    rule = collocation.tensor_rule(study, q)
    hint = collocation.node_hint(study, q, ", or use method='mc' (which counts a failed vault as not clearing)")
    apex = collocation.node_outputs(study, rule.params, hint)["apex"]
    if not rule.spread:
        return ApexSurrogate(study, (), (), None, float(apex[0]))
    nodes = [np.log(x) if var == "log" else x for (x, _), var in zip(rule.rules, rule.variables)]
    pce = pce_coefficients(apex, [w for _, w in rule.rules], nodes)
    constant = float(pce.coefficients[0, 0])  # the mean on the rule
    return ApexSurrogate(study, rule.spread, rule.variables, pce, constant, power_coefficients(pce))


def power_coefficients(pce) -> np.ndarray:
    """The (single-output) tensor PCE as a tensor (q_1, ..., q_d) of power-series coefficients in each
    dimension's scaled variable t_k = (u_k - centre_k) / half_width_k (in [-1, 1] over the nodes): the
    Legendre-based orthonormal bases turned into monomials once, so that an evaluation is Horner's rule."""
    sizes = [b.r_inv.shape[0] for b in pce.bases]
    c = pce.coefficients[:, 0].reshape(sizes)
    for k, basis in enumerate(pce.bases):
        c = np.moveaxis(np.tensordot(_legendre_to_power(sizes[k]) @ basis.r_inv, c, axes=([1], [k])), 0, k)
    return c


@functools.cache
def _legendre_to_power(q: int) -> np.ndarray:
    """(q, q): column j holds the monomial coefficients of the Legendre polynomial P_j (made once per q)."""
    out = np.zeros((q, q))
    for j in range(q):
        out[: j + 1, j] = np.polynomial.legendre.leg2poly(np.eye(q)[j])[: j + 1]
    out.flags.writeable = False
    return out


def _horner(c: np.ndarray, t: list[np.ndarray]) -> np.ndarray:
    """sum over multi-indices of c[i_1, ..., i_d] t_1^i_1 ... t_d^i_d, by nested Horner (prod(q) vector
    multiply-adds; no (m, P) basis matrix)."""
    if c.ndim == 1:
        out = np.full(len(t[0]), c[-1])
        for a in c[-2::-1]:
            out *= t[0]
            out += a
        return out
    out = _horner(c[-1], t[1:])
    for i in range(c.shape[0] - 2, -1, -1):
        out *= t[0]
        out += _horner(c[i], t[1:])
    return out


def surrogate_exceedance(
    sur: ApexSurrogate, h: float, n: int, seed: int, threads: int | None = None
) -> tuple[float, float, float, float]:
    """(p, its binomial SE, mean, std) over n draws of the surrogate ``sur`` of ``seed``'s stream, streamed.

    The draws are those of :meth:`ApexSurrogate.draws`, bit for bit: the stream drawn by
    :mod:`polevault.uncertainty.stream_kernel`, the polynomial evaluated and counted by :func:`surrogate_sums` (no
    array of apexes is kept), chunks of SURROGATE_CHUNK draws shared by ``threads`` worker threads
    (default: the sample kernels' count from THREADED_DRAWS draws on, else the caller alone).  The
    per-chunk sums are added in chunk order, so the result does not depend on the thread count."""
    if sur.pce is None:
        return (1.0 if 0.0 > h - sur.constant else 0.0), 0.0, sur.constant, 0.0  # n draws of the constant
    budget.warn_duration(
        n * NS_PER_DRAW * 1e-9,
        f"{n} draws of the apex surrogate",
        stacklevel=4,
        basis=f"at ~{NS_PER_DRAW:g} ns per draw",
        lower="`n` (`--n` on the command line)",
    )
    assert sur.power is not None  # given with the pce
    normals = _jitted_normals()
    power = _padded(sur.power)
    pad = _SURROGATE_DIMS - sur.power.ndim  # leading dimensions of size 1: their variable is never used
    columns, scale, offset = (np.concatenate((np.zeros(pad, dtype=v.dtype), v)) for v in sur.scaling())
    width, shift, threshold = len(sur.study.random), sur.constant, h - sur.constant
    n_chunks = -(-n // SURROGATE_CHUNK)
    cleared = 0
    total = total2 = 0.0
    for g0 in range(0, n_chunks, _CHUNK_GROUP):  # bounded memory for any n
        g1 = min(n_chunks, g0 + _CHUNK_GROUP)
        counts = np.zeros(g1 - g0, dtype=np.int64)
        sums = np.zeros((g1 - g0, 2))

        def work(c0: int, c1: int) -> None:
            for c in range(c0, c1):
                start = (g0 + c) * SURROGATE_CHUNK
                e = normals(seed, start, min(n, start + SURROGATE_CHUNK), width)
                counts[c], sums[c, 0], sums[c, 1] = surrogate_sums(
                    power, sur.source(e), columns, scale, offset, shift, threshold
                )

        share_blocks(g1 - g0, threads or (default_threads() if n >= THREADED_DRAWS else 1), work)
        cleared += int(counts.sum())
        for s1, s2 in sums:  # in chunk order: the same sums for any thread count
            total += float(s1)
            total2 += float(s2)
    p = cleared / n
    var = (total2 - total * total / n) / (n - 1) if n > 1 else 0.0
    return p, math.sqrt(p * (1.0 - p) / n), sur.constant + total / n, math.sqrt(max(var, 0.0))


def _jitted_normals():
    """The stream's draws from the kernel, or NumPy's own where that cannot load: it takes the ziggurat
    tables from a private module of Numba, which a Numba release may move (the numbers are the same)."""
    try:
        from .stream_kernel import standard_normals
    except ImportError:
        return streams.standard_normals
    return standard_normals


SURROGATE_CHUNK = 1 << 14  # surrogate draws per task of a worker thread (10^5 draws: 7 tasks for 2 threads)
_CHUNK_GROUP = 256  # chunks whose sums are held at once
#: fewest draws shared by worker threads by default: 10^5 draws take about a millisecond in the caller,
#: where waking a worker costs 50 us and, on a busy machine, its wait for a core tripled the wall time
THREADED_DRAWS = 1 << 20
_SURROGATE_DIMS = 3  # the kernel's tensor rank: every random parameter of parameters.SPACE
_LANES = 256  # draws evaluated together: each Horner pass runs over short contiguous vectors held in L1


def _padded(power: np.ndarray) -> np.ndarray:
    """``power`` as a writable C-contiguous rank-3 tensor (leading axes of size 1): one kernel signature."""
    return np.array(power.reshape((1,) * (_SURROGATE_DIMS - power.ndim) + power.shape), order="C")


@numba.njit(cache=True, nogil=True)
def surrogate_sums(power, source, columns, scale, offset, shift, threshold):
    """(count of v - shift > threshold, sum of v - shift, sum of (v - shift)^2) over the rows of ``source``,
    v the tensor power series ``power`` (q0, q1, q2) at t_k = source[:, columns[k]] * scale[k] + offset[k].

    The nested Horner rule of :func:`_horner` with the same operations in the same order (so the same
    values), run over lanes of draws at a time; the sums are kept per lane group, then added."""
    m = source.shape[0]
    q0, q1, q2 = power.shape
    t = np.empty((_SURROGATE_DIMS, _LANES))
    inner = np.empty(_LANES)
    middle = np.empty(_LANES)
    outer = np.empty(_LANES)
    count = 0
    total = total2 = 0.0
    for r0 in range(0, m, _LANES):
        lanes = min(_LANES, m - r0)
        for k in range(_SURROGATE_DIMS):
            col, a, b = columns[k], scale[k], offset[k]
            for i in range(lanes):
                t[k, i] = source[r0 + i, col] * a + b
        for i0 in range(q0 - 1, -1, -1):
            for i1 in range(q1 - 1, -1, -1):
                c = power[i0, i1, q2 - 1]
                for i in range(lanes):
                    inner[i] = c
                for i2 in range(q2 - 2, -1, -1):
                    c = power[i0, i1, i2]
                    for i in range(lanes):
                        inner[i] = inner[i] * t[2, i] + c
                if i1 == q1 - 1:  # loops, not slices: array expressions cost compile time
                    for i in range(lanes):
                        middle[i] = inner[i]
                else:
                    for i in range(lanes):
                        middle[i] = middle[i] * t[1, i] + inner[i]
            if i0 == q0 - 1:
                for i in range(lanes):
                    outer[i] = middle[i]
            else:
                for i in range(lanes):
                    outer[i] = outer[i] * t[0, i] + middle[i]
        s1 = s2 = 0.0
        for i in range(lanes):
            d = outer[i] - shift
            if d > threshold:
                count += 1
            s1 += d
            s2 += d * d
        total += s1
        total2 += s2
    return count, total, total2
