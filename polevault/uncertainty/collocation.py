"""Stochastic collocation: a tensor Gauss quadrature over the random parameters.

The same sample kernel as Monte Carlo is evaluated at the q^d tensor nodes of a Gauss rule instead of
at random draws; moments are the quadrature sums.  Independent parameters take the rule of their own
distribution (``Marginal.rule``: Gauss-Hermite for a normal, Gauss-Hermite in the underlying normal for
a log-normal, Gauss-Legendre for a uniform, the Gauss rule of the density for a truncated normal), so an
output polynomial of degree <= 2q - 1 in each parameter (in log x for a log-normal) is integrated
exactly.  Correlated parameters (a Gaussian copula) take the Gauss-Hermite rule in the independent
normals e of z = L e, each node mapped through its marginal: exact in e, whatever the marginals.  With
two or three parameters this reaches Monte Carlo-200k accuracy in 9-25 deterministic runs.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..model.parameters import SPACE
from ..runtime import validate
from ..runtime.status import SUCCESS
from . import distributions, moments
from .ensemble import (
    FAILURE_NAMES,
    compiling_ahead,
    integrate_blocks,
    run_samples,
    step_grid,
    warn_before_study,
    warn_work,
)
from .study import DriverKeywords, Study, correlated, scaled, study_of, valid_mask
from .study_keywords import SIGMA, received, takes_study

if TYPE_CHECKING:
    from typing import Unpack  # Python 3.11 (type checkers only: the package runs on 3.10)


@dataclass(frozen=True)
class TensorRule:
    """The tensor rule of a study: ``params`` (q^d, n_param) and ``weights`` (q^d,) summing to 1, built
    from the one-dimensional rules ``rules[k] = (nodes, weights)`` of the ``spread`` parameters (those
    with a spread, in the order of ``study.random``).  ``variables`` says in which variable each
    one-dimensional rule is Gauss (``"x"``: the parameter itself, ``"log"``: log x of a log-normal,
    ``"e"``: the independent normal of a correlated study), for a polynomial chaos on the rule."""

    params: np.ndarray
    weights: np.ndarray
    spread: tuple[str, ...]
    rules: tuple[tuple[np.ndarray, np.ndarray], ...]
    variables: tuple[str, ...]
    index: np.ndarray  # (q^d, d) node index of each tensor point in each one-dimensional rule


def tensor_rule(prob: Study, q: int) -> TensorRule:
    """The q^d tensor rule over the d random parameters with a spread (a parameter with zero spread
    gets no dimension: it would repeat every node q times at one value, whose weights sum to 1 only up
    to rounding; with no spread at all the rule is the nominal point alone, weight 1)."""
    spread = tuple(name for name in prob.random if prob.marginals[name].std > 0)
    combos = np.array(list(itertools.product(range(q), repeat=len(spread))), dtype=np.int64)
    combos = combos.reshape(q ** len(spread), len(spread))
    if prob.copula is None:
        rules = tuple(prob.marginals[name].rule(q) for name in spread)
        params = np.tile(prob.p0, (len(combos), 1))
        for k, name in enumerate(spread):
            params[:, SPACE.index(name)] = rules[k][0][combos[:, k]]
        kinds = ("log" if prob.marginals[name].kind == "lognormal" else "x" for name in spread)
        variables = tuple(kinds)
    else:  # Gauss-Hermite in the independent normals of the copula, mapped by z = L e and the marginals
        x, w = distributions.gauss_hermite(q)
        rules = tuple((x, w) for _ in spread)
        e = np.zeros((len(combos), len(prob.random)))
        for k, name in enumerate(spread):
            e[:, prob.random.index(name)] = x[combos[:, k]]
        params = scaled(prob, correlated(prob, e))
        variables = ("e",) * len(spread)
    weights = np.ones(len(combos))
    for k in range(len(spread)):
        weights = weights * rules[k][1][combos[:, k]]
    return TensorRule(params, weights, spread, rules, variables, combos)


def nodes(prob: Study, q: int) -> tuple[np.ndarray, np.ndarray]:
    """(q^d, n_param) parameter nodes and their weights of :func:`tensor_rule`."""
    rule = tensor_rule(prob, q)
    return rule.params, rule.weights


@takes_study()
def collocation(
    sigma: float | Mapping[str, float] | Study = SIGMA, *, q: int = 5, **study: Unpack[DriverKeywords]
) -> moments.Moments:
    """Collocation moments (method ``"gh{q}"``: a q-point Gauss rule per parameter, Gauss-Hermite for the
    paper's Gaussians): a :class:`polevault.Study` as ``sigma``, or ``sigma`` and the study keywords (below,
    as in every driver; a ``vaulter``'s athlete is kept by the result for ``to_physical()``).  The rule of
    each parameter is that of its distribution (see the module docstring).

    A node outside the model's domain (possible for large sigma times the outer nodes) or a failing node
    raises ``ValueError``: a quadrature cannot drop a node without bias.  sigma = 0 gives exactly the
    nominal trajectory with std exactly 0.

    Parameters
    ----------
    q : int
        Nodes per random parameter with a spread, 2 to 20 (q^d model runs).
    """
    keywords = received(collocation, study)
    q = validate.integer("q", q, 2, distributions.Q_MAX)  # one node is the nominal point alone: std 0 for any sigma
    with compiling_ahead(integrate_blocks):  # a cold cache: the sample kernel compiles beside the takeoff
        # at a fine step the nominal takeoff solve is part of the run: estimated (and warned) before it
        estimated = warn_before_study(
            sigma, keywords, lambda coarse: len(nodes(coarse, q)[0]), "collocation", lower="`q`"
        )
        prob = study_of(sigma, **keywords)
    start = time.perf_counter()
    params, weights = nodes(prob, q)
    values = node_values(prob, params, hint=node_hint(prob, q), estimated=estimated)
    # shifted by the first node (the weights sum to 1 only up to rounding): identical values give
    # exactly that value and a variance of exactly 0
    mean = values[0] + weights @ (values - values[0])
    var = weights @ (values - mean) ** 2
    std = np.sqrt(np.maximum(var, 0.0))
    return moments.ValueLayout.of(prob).moments(
        mean,
        std,
        method=f"gh{q}",
        mode=prob.mode,
        t=prob.t,
        n=len(params),
        n_failed=0,
        elapsed_s=time.perf_counter() - start,
        problem=prob.describe(),
        vaulter=prob.vaulter,
    )


def node_hint(prob: Study, q: int, other: str = "") -> str:
    """What to change when a node of the q^d rule fails (appended to :func:`node_values`' message)."""
    return f" - lower `sigma` or `q` (got sigma={prob.sigma}, q={q}){other}"


def node_values(prob: Study, params: np.ndarray, hint: str = "", estimated: bool = False) -> np.ndarray:
    """Outputs at deterministic parameter points (n, n_param): x on the grid, y on the grid, then in release
    mode the release outcomes, through the Monte Carlo sample kernel.  A failed point raises
    ``ValueError`` naming it: a quadrature or a polynomial fit cannot drop a point without bias.
    ``estimated``: the run's duration was estimated already (``samples.warn_before_study``)."""
    release = prob.mode == "release"
    # a writable copy: the kernel is compiled for writable arrays, and a read-only one (a Study's p0 rows)
    # would compile a second specialisation of it
    params = np.array(params, dtype=float)
    times, index = step_grid(prob)
    if not estimated:
        warn_work(prob, index, len(params), f"{len(params)} model runs", lower="`q` or the random parameters")
    values = np.zeros((len(params), moments.ValueLayout.of(prob).width))
    status = np.empty(len(params), dtype=np.int64)
    run_samples(params, valid_mask(params), times, index, release, values, status)
    bad = ~np.isin(status, SUCCESS)
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(
            f"collocation node {i} ({SPACE.where(params[i])}) failed: "
            f"{FAILURE_NAMES[int(status[i])]}; {int(bad.sum())} "
            f"of {len(params)} nodes failed{hint}"
        )
    return values


def node_outputs(prob: Study, params: np.ndarray, hint: str = "") -> dict[str, np.ndarray]:
    """:func:`node_values` by name: ``"x"`` and ``"y"`` (n, G) on the problem's grid ``prob.t``, and in
    release mode each release outcome of ``kernels.RELEASE_NAMES`` (n,).  A failed point raises
    ``ValueError``, as in :func:`node_values` (``hint`` appended)."""
    return moments.ValueLayout.of(prob).split(node_values(prob, params, hint))
