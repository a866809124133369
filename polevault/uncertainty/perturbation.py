"""The perturbation method (PM): moments from sensitivities of one augmented trajectory (module `perturb`;
the function is exported as :func:`polevault.perturbation`).

The state and its sensitivities S = ds/dbeta (and S_jk at order 2) are integrated together by the
same RK4 (docs/model.md, section 4).  An output is replaced by its Taylor polynomial about the nominal
parameters, q ~ q0 + sum_n J_n d_n + 1/2 sum_nm H_nm d_n d_m (d = beta - E beta), whose moments follow
from those of the parameters: covariance C (``Study.covariance``), and for independent parameters each
marginal's third central moment mu3_n and fourth mu4_n:

* order 1: E[q] = q0, Var[q] = J C J^T (independent: sum_n J_n^2 v_n)
* order 2, independent: E[q] = q0 + 1/2 sum_n H_nn v_n,
  Var[q] = sum_n J_n^2 v_n + sum_n J_n H_nn mu3_n + 1/4 sum_n H_nn^2 (mu4_n - v_n^2) + sum_{n<m} H_nm^2 v_n v_m
  (for Gaussians mu3 = 0 and mu4 = 3 v^2: the paper's 1/2 sum_{n,m} H_nm^2 v_n v_m)
* order 2, correlated: E[q] = q0 + 1/2 tr(H C); Gaussian marginals by Isserlis' theorem,
  Var[q] = J C J^T + 1/2 tr(H C H C); other marginals with the joint central moments M3, M4 of the
  parameters under the copula (a Gauss-Hermite quadrature in its normals, :func:`_joint_moments`),
  Var[q] = J C J^T + sum J_a H_bc M3_abc + 1/4 (sum H_ab H_cd M4_abcd - (sum H_ab M2_ab)^2).

What PM2 still neglects: the Taylor terms of third and higher order.  With a parameter spread s (d ~ s)
the variance is complete to order s^3 (J H mu3 is the s^3 term of a skewed input) but not at s^4: a
third derivative T adds 1/3 J T mu4 there (J T v^2 for a Gaussian), as large as the H^2 terms PM2 keeps.
The mean misses 1/6 T mu3 (order s^3 for a skewed input).  So PM2 improves on PM1 by an order in s for
inputs skewed by their shape (a truncated normal cut near its mean); for a log-normal, whose skewness is
about 3 cv, and for symmetric inputs its third- and fourth-moment terms are of the order of what it
neglects.  The joint moments of correlated non-Gaussian inputs are a quadrature (~1e-9 relative).

In release mode the grid times after the release use the generated flight kernels, whose derivatives
include the moving release time, and the release outcomes use the event-sensitivity kernels.
"""

from __future__ import annotations

import functools
import math
import time
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ..model import integrate, kernels, march, rk4
from ..model.kernels import flight_sens1, flight_sens2, outputs_sens1, outputs_sens2
from ..runtime import budget, validate
from . import distributions, moments
from .ensemble import T_MAX as T_RELEASE_MAX
from .study import DriverKeywords, Study, correlated, scaled, study_of
from .study_keywords import SIGMA, received, takes_study

if TYPE_CHECKING:
    from typing import Unpack  # Python 3.11 (type checkers only: the package runs on 3.10)

ORDERS = (1, 2)
#: largest estimated error of PM's moments, relative to the first-order std, taken as in the Taylor
#: expansion's range.  With r the ratio of the second-order terms (PM2's mean correction, and the square
#: root of what it adds to the variance) to the first-order std, successive terms of the expansion shrink
#: by about r: PM1, which stops at the first, errs by ~r of its std, PM2 by ~r^2.  So PM1 warns where
#: r > 1/2 and PM2 where r > 1/sqrt(2); beyond r = 1 the terms no longer shrink at all.  The paper's
#: vault (spring mode, t to the nominal release) stays below r = 0.15 at sigma = 10 %.
RANGE_ERROR = 0.5


class PerturbationRangeWarning(UserWarning):
    """The perturbation method's Taylor expansion has left its range at some output times: the ratio r of
    its second-order terms to the first-order std makes the method's estimated error r^order exceed
    RANGE_ERROR of the std there.  Collocation or Monte Carlo remain valid."""


_SYSTEM = {1: rk4.SENS1, 2: rk4.SENS2}
_SIZE = {1: kernels.N_SENS1, 2: kernels.N_SENS2}
_RELEASE = {1: kernels.release_sens1, 2: kernels.release_sens2}


def _grid_outputs(states, count, index, t, tau, event, p, q):
    """q[j] = outputs with derivatives at grid time t[j]: from the stored state before the release
    (step index index[j] < count), from the generated flight after it (one jitted loop: a Python
    loop over the grid costs a dispatch per point).  One copy per order (``_GRID_OUTPUTS``), so
    order 1 does not compile the order-2 kernels."""
    for j in range(index.shape[0]):
        i = index[j]
        if i < count:
            _outputs(states[i], p, q[j])  # noqa: F821  (bound per order by rk4.specialise)
        else:
            _flight(t[j], tau, event, p, q[j])  # noqa: F821


_GRID_OUTPUTS = {
    1: rk4.specialise(_grid_outputs, rk4.SENS1, _outputs=outputs_sens1, _flight=flight_sens1),
    2: rk4.specialise(_grid_outputs, rk4.SENS2, _outputs=outputs_sens2, _flight=flight_sens2),
}


def _split(vec: np.ndarray, k: int, order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """(values (k,), first (n_param, k), second (n_pair, k) or None) from a kernel's layout."""
    value = vec[:k]
    first = vec[k : k + kernels.N_PARAM * k].reshape(kernels.N_PARAM, k)
    second = vec[k + kernels.N_PARAM * k :].reshape(kernels.N_PAIR, k) if order == 2 else None
    return value, first, second


def propagate(value, first, second, variance, random_index):
    """Mean, variance and per-parameter variance terms from derivatives, for independent Gaussian
    parameters (the paper's formulas; :func:`moments_from_derivatives` for any study).

    ``first`` (n_param, ...) and ``second`` (n_pair, ...) in the parameter and pair orders of
    :mod:`kernels`; ``variance`` (n_param,) absolute parameter variances (0 for fixed ones);
    ``random_index`` the indices of the random parameters (each gets a term, 0 when its sigma is 0).
    Returns ``(mean, var, terms)`` where ``terms`` maps a parameter index (or "interaction") to its part of ``var``.
    """
    v = np.asarray(variance)
    terms = {j: first[j] ** 2 * v[j] for j in random_index}
    mean = np.array(value, dtype=float, copy=True)
    if second is not None:
        inter = np.zeros_like(mean)
        for m, (j, k) in enumerate(kernels.PAIRS):
            if j not in terms or k not in terms:
                continue
            if j == k:
                mean = mean + 0.5 * second[m] * v[j]
                terms[j] = terms[j] + 0.5 * second[m] ** 2 * v[j] ** 2
            else:
                inter = inter + second[m] ** 2 * v[j] * v[k]
        terms["interaction"] = inter
    var = sum(terms.values()) if terms else np.zeros_like(mean)
    return mean, var, terms


def moments_from_derivatives(
    value: ArrayLike, first: ArrayLike, second: ArrayLike | None, study: Study, inputs: InputMoments | None = None
) -> tuple[np.ndarray, np.ndarray, dict[int | str, np.ndarray]]:
    """Mean, variance and variance terms of outputs from their derivatives, for the study's
    distributions and correlation (the Taylor polynomial's moments, see the module docstring).

    Parameters
    ----------
    value : array_like, shape (...)
        The outputs at the nominal parameters.
    first : array_like, shape (n_param, ...)
        Their first derivatives, in the parameter order of :mod:`kernels`.
    second : array_like, shape (n_pair, ...), or None
        Their second derivatives in the pair order of :mod:`kernels` (None: first order).
    study : Study
        The random parameters, their marginals and correlation.
    inputs : InputMoments, optional
        ``InputMoments.of(study)``, to reuse between calls on the same study.

    Returns
    -------
    mean, var : ndarray, shape (...)
    terms : dict
        Parameter index (int) -> its own part of ``var``; ``"interaction"`` (order 2) the mixed second
        derivatives' part of independent parameters; ``"correlation"`` (correlated study only) the rest,
        which may be negative.  The terms sum to ``var``.
    """
    inputs = InputMoments.of(study) if inputs is None else inputs
    if inputs.independent:
        mean, var, terms = propagate(value, first, second, inputs.variance, study.index)
        if second is not None:
            _add_non_gaussian(first, second, inputs, terms)
            var = sum(terms.values())
        return mean, var, terms
    return _correlated(value, first, second, inputs)


def _add_non_gaussian(first, second, inputs: InputMoments, terms: dict) -> None:
    """The third- and fourth-moment terms of independent parameters, added to each one's own term:
    J_n H_nn mu3_n + 1/4 H_nn^2 kappa4_n (kappa4 = mu4 - 3 v^2, zero for a Gaussian: nothing is added,
    so Gaussian results keep the paper formula's rounding)."""
    for j, mu3, kappa4 in zip(inputs.index, inputs.mu3, inputs.kappa4):
        h = second[kernels.pair_slot(j, j)]
        if mu3 != 0:
            terms[j] = terms[j] + first[j] * h * mu3
        if kappa4 != 0:
            terms[j] = terms[j] + 0.25 * h**2 * kappa4


def _correlated(value, first, second, inputs: InputMoments):
    """Moments of the Taylor polynomial of correlated parameters (see the module docstring)."""
    idx = inputs.index
    d = len(idx)
    c = inputs.covariance
    jac = np.stack([np.asarray(first[j], dtype=float) for j in idx])  # (d, ...)
    terms: dict[int | str, np.ndarray] = {j: jac[a] ** 2 * c[a, a] for a, j in enumerate(idx)}  # as if alone
    var = np.einsum("a...,ab,b...->...", jac, c, jac)
    mean = np.array(value, dtype=float, copy=True)
    if second is not None:
        hess = np.stack([np.stack([np.asarray(second[kernels.pair_slot(j, k)], float) for k in idx]) for j in idx])
        mean = mean + 0.5 * np.einsum("ab...,ab->...", hess, c)
        inter = np.zeros_like(mean)
        for a in range(d):
            h = hess[a, a]
            terms[idx[a]] = terms[idx[a]] + 0.5 * h**2 * c[a, a] ** 2
            if inputs.mu3[a] != 0:
                terms[idx[a]] = terms[idx[a]] + jac[a] * h * inputs.mu3[a]
            if inputs.kappa4[a] != 0:
                terms[idx[a]] = terms[idx[a]] + 0.25 * h**2 * inputs.kappa4[a]
            for b in range(a + 1, d):
                inter = inter + hess[a, b] ** 2 * c[a, a] * c[b, b]
        terms["interaction"] = inter
        if inputs.joint is None:  # Gaussian marginals: Isserlis, 1/4 Var[d'Hd] = 1/2 tr(H C H C), no third moments
            hc = np.einsum("ab...,bc->ac...", hess, c)
            var = var + 0.5 * np.einsum("ab...,ba...->...", hc, hc)
        else:
            m2, m3, m4 = inputs.joint
            var = var + np.einsum("a...,bc...,abc->...", jac, hess, m3)
            quad_mean = np.einsum("ab...,ab->...", hess, m2)
            var = var + 0.25 * (np.einsum("ab...,cd...,abcd->...", hess, hess, m4) - quad_mean**2)
    terms["correlation"] = var - sum(terms.values())
    return mean, var, terms


#: Gauss-Hermite points per dimension of the copula quadrature of the joint third and fourth moments
_JOINT_Q = 24


@dataclass(frozen=True, eq=False)
class InputMoments:
    """The moments of the random parameters the perturbation formulas use (made by :meth:`of`).

    ``index`` the parameters' slots, ``variance`` (n_param,) std^2 (0 for fixed ones), ``covariance``
    (d, d) over the random ones, ``independent`` without a correlation; ``mu3``, ``kappa4`` and ``joint``
    (only order 2 needs them) are computed on first use.
    """

    index: tuple[int, ...]
    variance: np.ndarray
    covariance: np.ndarray
    independent: bool
    study: Study

    @classmethod
    def of(cls, study: Study) -> InputMoments:
        """The input moments of ``study``."""
        idx = tuple(study.index)
        cov = np.asarray(study.covariance)[np.ix_(idx, idx)]
        return cls(idx, np.asarray(study.variance), cov, study.copula is None, study)

    @functools.cached_property
    def _higher(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        mu3, kappa4 = [], []
        for name in self.study.random:
            marginal = self.study.marginals[name]
            if marginal.kind == "normal" or marginal.std == 0:  # exactly 0: no scipy, no rounding
                mu3.append(0.0)
                kappa4.append(0.0)
                continue
            v, m3, m4 = marginal.central_moments()  # scipy.stats: ~1 ms for a truncated normal
            mu3.append(m3)
            kappa4.append(m4 - 3.0 * v * v)
        return tuple(mu3), tuple(kappa4)

    @property
    def mu3(self) -> tuple[float, ...]:
        """Each random parameter's third central moment."""
        return self._higher[0]

    @property
    def kappa4(self) -> tuple[float, ...]:
        """Each random parameter's fourth cumulant mu4 - 3 v^2 (0 for a Gaussian)."""
        return self._higher[1]

    @functools.cached_property
    def joint(self) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(m2, m3, m4) central moment tensors under the copula for a correlated study with a non-Gaussian
        marginal (:func:`_joint_moments`, computed on first use: only PM2 needs them), else None."""
        if self.independent or all(self.study.marginals[n].kind == "normal" for n in self.study.random):
            return None
        return _joint_moments(self.study)


def _joint_moments(study: Study):
    """(d, d), (d, d, d), (d, d, d, d) central moment tensors of the random parameters under the copula,
    by a tensor Gauss-Hermite rule (_JOINT_Q points per dimension) in its independent normals e:
    x = F^-1(Phi(L e)); the integrands are smooth, and the tensors come out within ~1e-9 relative."""
    d = len(study.random)
    x, w = distributions.gauss_hermite(_JOINT_Q)
    grids = np.meshgrid(*([x] * d), indexing="ij")
    e = np.stack([g.ravel() for g in grids], axis=1)
    weight = np.prod(np.meshgrid(*([w] * d), indexing="ij"), axis=0).ravel()
    values = scaled(study, correlated(study, e))[:, list(study.index)]
    dev = values - weight @ values
    wd = dev * weight[:, None]
    m2 = wd.T @ dev
    pair = np.einsum("ia,ib->iab", dev, dev).reshape(len(dev), d * d)
    m3 = (wd.T @ pair).reshape(d, d, d)
    m4 = ((pair * weight[:, None]).T @ pair).reshape(d, d, d, d)
    return m2, m3, m4


@takes_study()
def perturbation(
    sigma: float | Mapping[str, float] | Study = SIGMA,
    *,
    order: int = 1,
    check_range: bool = True,
    **study: Unpack[DriverKeywords],
) -> moments.Moments:
    """Perturbation-method moments of x(t), y(t) (and of the release outcomes in release mode).

    A :class:`polevault.Study` as ``sigma``, or ``sigma`` and the study keywords (below, as in every
    driver; a ``vaulter``'s athlete is kept by the result for ``to_physical()``); ``order`` is 1 or 2.
    Order 1: Var = J C J^T with C the parameters' covariance (``Study.covariance``).  Order 2 adds the
    second derivatives H: the mean 1/2 tr(H C), and in the variance each distribution's third and fourth
    central moments (independent parameters), Isserlis' theorem (correlated Gaussians) or the joint
    moments under the copula (correlated non-Gaussians).

    PM2 still neglects the Taylor terms of third and higher order: its variance is complete to order
    s^3 in the spread s, not at s^4 (a third derivative T of the output adds 1/3 J T mu4, as large as
    the H^2 terms kept), and its mean misses 1/6 T mu3.  Its skewness term J H mu3 therefore pays off
    for inputs skewed by their shape (truncation near the mean); for log-normal inputs (skewness ~ 3 cv)
    and symmetric ones the third- and fourth-moment terms are of the order of what is neglected.

    ``shares`` of the result gives, for each random parameter, its share of the variance of x(t), y(t) and
    each release outcome: its own term (J_n^2 C_nn, at order 2 plus J_n H_nn mu3_n + 1/4 H_nn^2 (mu4_n
    - v_n^2)); at order 2 the "interaction" of pairs (sum_{n<m} H_nm^2 v_n v_m); with a correlation a
    "correlation" entry, everything the correlation adds (the cross terms 2 J_n J_m C_nm, ...; it can be
    negative, and then another share exceeds 1), so that the shares sum to 1.  With a correlation a
    per-parameter share is not unique; this split keeps each parameter's share as it would be alone.
    ``elapsed_s`` times the augmented integration and the moments, not the set-up (takeoff solve,
    validation) nor the range check.

    With ``check_range`` (default) the moments are checked against the Taylor expansion's range at
    every output time: where the second-order terms are r times the first-order std, PM's error is
    ~r^order of the std, and above RANGE_ERROR it warns (:class:`PerturbationRangeWarning`), naming
    collocation and Monte Carlo.  At order 1, which has no second derivatives, their diagonal comes from
    the state at one std either side of each random parameter (2 d state runs, no second-order kernel);
    ``check_range=False`` skips the check (to time the method alone).

    Parameters
    ----------
    order : int
        1 or 2: the order of the Taylor expansion.
    check_range : bool
        Check the moments against the Taylor expansion's range (default True, see above).
    """
    keywords = received(perturbation, study)
    if isinstance(order, (bool, np.bool_)) or not isinstance(order, (int, np.integer)) or order not in ORDERS:
        raise ValueError(f"`order` must be 1 or 2, got {validate.show(order)}")
    if not isinstance(check_range, (bool, np.bool_)):
        raise ValueError(f"`check_range` must be True or False, got {validate.show(check_range)}")
    prob = study_of(sigma, **keywords)
    start = time.perf_counter()
    q, rel = augmented(prob, order)
    inputs = InputMoments.of(prob)
    mean_q, var_q, terms_q = moments_from_derivatives(*_split_grid(q, order), prob, inputs)
    std_q = np.sqrt(np.maximum(var_q, 0.0))
    release = None
    shares = {}
    names = [j if isinstance(j, str) else kernels.PARAM_NAMES[j] for j in terms_q]
    for key, name in zip(terms_q, names):
        part = terms_q[key]
        shares[name] = {"x": _ratio(part[0], var_q[0]), "y": _ratio(part[1], var_q[1])}
    if rel is not None:
        mean_r, var_r, terms_r = moments_from_derivatives(*_split(rel, kernels.N_RELEASE, order), prob, inputs)
        release = {
            n: (float(mean_r[i]), float(math.sqrt(max(var_r[i], 0.0)))) for i, n in enumerate(kernels.RELEASE_NAMES)
        }
        for key, name in zip(terms_r, names):
            for i, n in enumerate(kernels.RELEASE_NAMES):
                shares[name][n] = float(_ratio(terms_r[key][i], var_r[i]))
    elapsed = time.perf_counter() - start
    if check_range:
        grid_d = _split_grid(q, order)
        rel_d = None if rel is None else _split(rel, kernels.N_RELEASE, order)
        if order == 2:
            ratios = range_ratio(*grid_d, prob, inputs), None if rel_d is None else range_ratio(*rel_d, prob, inputs)
        else:  # PM1 has no second derivatives: the linear model's miss of the state at +-1 std per parameter
            ratios = _probe_ratio(prob, inputs, grid_d, rel_d)
        _check_range(prob, order, *ratios)
    return moments.Moments(
        method=f"pm{order}",
        mode=prob.mode,
        t=prob.t,
        mean_x=mean_q[0],
        std_x=std_q[0],
        mean_y=mean_q[1],
        std_y=std_q[1],
        release=release,
        n=1,
        n_failed=0,
        elapsed_s=elapsed,
        problem=prob.describe(),
        shares=shares,
        vaulter=prob.vaulter,
    )


def _state_outputs(prob: Study, p: np.ndarray):
    """(x, y, x', y') on ``prob.t`` (4, G) and, in release mode, the release outcomes (6,) of the vault at
    parameters ``p``, from the state alone (the steps of :func:`augmented`)."""
    z0 = np.empty(kernels.N_STATE)
    kernels.initial_state(p, z0)
    release = prob.mode == "release"
    grid = march.AlignedGrid(prob.t, prob.dt, T_RELEASE_MAX if release else None)
    status, count, tau, event, kept = march.march(rk4.STATE, z0, p, grid.pieces(), release, keep=grid.index)
    integrate.raise_for_status(status, tau, f"p={tuple(map(float, p))}")
    t = np.asarray(prob.t, dtype=float)
    reached = int(np.searchsorted(grid.index, count, side="left"))  # grid times before the release
    q = np.empty((len(t), kernels.N_OUTPUT))
    integrate.outputs_of(kept[:reached], p, q[:reached])
    if reached < len(t):
        integrate.flight_of(t[reached:], tau, event, p, q[reached:])
    if not release:
        return q.T, None
    x, y, xd, yd = (float(v) for v in _cartesian(event, p))
    return q.T, np.array([tau, x, y, xd, yd, y + yd * yd / (2.0 * p[kernels.PARAM_INDEX["eps"]])])


def _cartesian(state: np.ndarray, p: np.ndarray) -> np.ndarray:
    out = np.empty(kernels.N_OUTPUT)
    kernels.outputs(state, p, out)
    return out


def _probe_ratio(
    prob: Study,
    inputs: InputMoments,
    grid_d: tuple[np.ndarray, np.ndarray, np.ndarray | None],
    rel_d: tuple[np.ndarray, np.ndarray, np.ndarray | None] | None,
) -> tuple[np.ndarray, np.ndarray | None]:
    """PM1's range ratio without second derivatives: r = sqrt(sum_n (miss_n+^2 + miss_n-^2) / 2) / std1, where
    miss_n+- = q(p0 +- s_n e_n) - q0 -+ J_n s_n is the linear model's miss at one std s_n of each random
    parameter, from 2 d runs of the state (no second-order kernel).  In the quadratic regime the miss is
    1/2 H_nn s_n^2, the second-order term :func:`range_ratio` measures; beyond it the miss carries every
    higher order along the axis.  Returns (4, G) and (6,) or None."""
    p0 = np.array(prob.p0)
    # the grid's channel and the release's (None outside release mode), side by side
    derivs: tuple[Any, Any] = (grid_d, rel_d)
    base: list[Any] = [None if d is None else np.asarray(d[0]) for d in derivs]  # the augmented run's values
    sq: list[Any] = [np.zeros(base[0].shape), None if base[1] is None else np.zeros(kernels.N_RELEASE)]
    for j in inputs.index:
        s = math.sqrt(inputs.variance[j])
        if s == 0:
            continue
        e = np.zeros_like(p0)
        e[j] = s
        for sign in (1.0, -1.0):
            moved = _state_outputs(prob, p0 + sign * e)
            for k in range(2):
                if sq[k] is not None:
                    miss = moved[k] - base[k] - sign * s * np.asarray(derivs[k][1][j])
                    sq[k] = sq[k] + 0.5 * miss * miss
    out: list[Any] = []  # the grid's ratios, the release's or None
    for k in range(2):
        if sq[k] is None:
            out.append(None)
            continue
        _, var1, _ = moments_from_derivatives(derivs[k][0], derivs[k][1], None, prob, inputs)
        std1, size = np.sqrt(np.maximum(var1, 0.0)), np.sqrt(sq[k])
        with np.errstate(divide="ignore", invalid="ignore"):
            out.append(np.where(std1 > 0, size / std1, np.where(size > 0, np.inf, 0.0)))
    return out[0], out[1]


def range_ratio(
    value: ArrayLike, first: ArrayLike, second: ArrayLike | None, study: Study, inputs: InputMoments | None = None
) -> np.ndarray:
    """The size of the second-order Taylor terms relative to the first-order std, per output (shape of
    ``value``): max(|PM2 mean - PM1 mean|, sqrt|PM2 var - PM1 var|) / PM1 std (0 where both are 0, inf
    where only the first-order std is 0); ``ratio ** order`` estimates PM's error relative to the std."""
    _, var1, _ = moments_from_derivatives(value, first, None, study, inputs)
    mean2, var2, _ = moments_from_derivatives(value, first, second, study, inputs)
    correction = np.maximum(np.abs(mean2 - np.asarray(value, dtype=float)), np.sqrt(np.abs(var2 - var1)))
    std1 = np.sqrt(np.maximum(var1, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(std1 > 0, correction / std1, np.where(correction > 0, np.inf, 0.0))


_WHAT_R = {
    1: "the linear model misses the vault at one std of each parameter by",
    2: "the second-order terms are",
}


def _check_range(prob: Study, order: int, ratio: np.ndarray, rel_ratio: np.ndarray | None) -> None:
    """Warn (:class:`PerturbationRangeWarning`) where the estimated error ratio**order exceeds RANGE_ERROR:
    from the first such output time of x and y (``ratio`` (4, G)), and at each such release outcome."""
    limit = RANGE_ERROR ** (1.0 / order)  # the ratio r at which r**order reaches RANGE_ERROR
    bad = []
    t = np.asarray(prob.t, dtype=float)
    for row, name in ((0, "x"), (1, "y")):
        over = np.flatnonzero(ratio[row] > limit)
        if over.size:
            worst = float(np.max(ratio[row]))
            bad.append(f"{name} from t = {t[over[0]]:.4g} ({over.size} of {t.size} times, r up to {worst:.3g})")
    if rel_ratio is not None:
        r = rel_ratio
        bad += [f"{n} (r = {float(r[i]):.3g})" for i, n in enumerate(kernels.RELEASE_NAMES) if r[i] > limit]
    if not bad:
        return
    warnings.warn(
        PerturbationRangeWarning(
            f"pm{order} has left the range of its Taylor expansion: {_WHAT_R[order]} r times the first-order "
            f"std, so its moments may be off by ~r^{order} of the std, above {RANGE_ERROR:g} for "
            f"{'; '.join(bad)}: use collocation (polevault.collocation) or Monte Carlo (polevault.monte_carlo)"
        ),
        stacklevel=3,
    )


def _ratio(part, total):
    part = np.asarray(part, dtype=float)
    total = np.asarray(total, dtype=float)
    out = np.divide(part, total, out=np.zeros_like(part), where=total > 0)
    return out if out.ndim else float(out)


def _split_grid(q: np.ndarray, order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """q (G, n_slots) in the output layout -> value (4, G), first (n_param, 4, G), second (n_pair, 4, G)."""
    k = kernels.N_OUTPUT
    value = q[:, :k].T
    first = q[:, k : k + kernels.N_PARAM * k].reshape(-1, kernels.N_PARAM, k).transpose(1, 2, 0)
    second = q[:, k + kernels.N_PARAM * k :].reshape(-1, kernels.N_PAIR, k).transpose(1, 2, 0) if order == 2 else None
    return value, first, second


def augmented(prob: Study, order: int, warn: bool = True):
    """Outputs with derivatives on the grid (G, slots) and, in release mode, the release vector.

    The augmented state is marched in bounded segments of the step grid of ``samples.step_grid``
    and kept only at the grid's step indices (before the release), so memory is O(grid), not O(steps)."""
    system, size = _SYSTEM[order], _SIZE[order]
    # writable copies: the jitted kernels are compiled for writable arrays, and a Study's read-only ones
    # would compile (and cache) a second specialisation of each
    p = np.array(prob.p0)
    z0 = np.empty(size)
    (kernels.initial_sens1 if order == 1 else kernels.initial_sens2)(p, z0)
    release = prob.mode == "release"
    # the same steps as samples.step_grid, made a segment at a time (never the whole grid)
    grid = march.AlignedGrid(prob.t, prob.dt, T_RELEASE_MAX if release else None)
    index = grid.index
    steps = math.ceil(prob.release_time / prob.dt) if release and prob.release_time else grid.count
    if warn:
        budget.warn_duration(
            steps * budget.NS_PER_STEP[order] * 1e-9, f"pm{order} over {steps} steps", stacklevel=4, lower="raise `dt`"
        )
    status, count, tau, event, kept = march.march(system, z0, p, grid.pieces(), release, keep=index)
    integrate.raise_for_status(status, tau, f"nominal p={tuple(map(float, p))}")
    n_terms = 1 + kernels.N_PARAM + (kernels.N_PAIR if order == 2 else 0)  # value, first, second
    q = np.empty((len(prob.t), kernels.N_OUTPUT * n_terms))
    # kept[j] is the state at grid time j: _grid_outputs reads row index[j] of its states argument
    rows = np.arange(len(index), dtype=np.int64)
    grid_count = int(np.searchsorted(index, count, side="left"))  # grid times reached before the release
    _GRID_OUTPUTS[order](kept, grid_count, rows, np.array(prob.t, dtype=float), tau, event, p, q)
    rel = None
    if release:
        rel = np.empty(kernels.N_RELEASE * n_terms)
        _RELEASE[order](tau, event, p, rel)
    return q, rel
