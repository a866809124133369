"""The perturbation method (PM): moments from sensitivities of one augmented trajectory (module `perturb`;
the function is exported as :func:`polevault.perturbation`).

The state and its sensitivities S = ds/dbeta (and S_jk at order 2) are integrated together by the
same RK4 (docs/model.md, section 4).  With independent Gaussian parameters of variance v_n:

* order 1: E[q] = q0, Var[q] = sum_n (q^n)^2 v_n
* order 2: E[q] = q0 + 1/2 sum_n q^nn v_n, Var[q] = sum_n (q^n)^2 v_n + 1/2 sum_{n,m} (q^nm)^2 v_n v_m

In release mode the grid times after the release use the generated flight kernels, whose derivatives
include the moving release time, and the release outcomes use the event-sensitivity kernels.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

import numpy as np

from . import budget, integrate, kernels, march, moments, rk4, stochastic, validate
from .kernels import flight_sens1, flight_sens2, outputs_sens1, outputs_sens2
from .samples import T_MAX as T_RELEASE_MAX
from .stochastic import DEFAULT

ORDERS = (1, 2)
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


def _split(vec: np.ndarray, k: int, order: int):
    """(values (k,), first (n_param, k), second (n_pair, k) or None) from a kernel's layout."""
    value = vec[:k]
    first = vec[k : k + kernels.N_PARAM * k].reshape(kernels.N_PARAM, k)
    second = vec[k + kernels.N_PARAM * k :].reshape(kernels.N_PAIR, k) if order == 2 else None
    return value, first, second


def propagate(value, first, second, variance, random_index):
    """Mean, variance and per-parameter variance terms from derivatives.

    ``first`` (n_param, ...) and ``second`` (n_pair, ...) in the parameter and pair orders of
    :mod:`kernels`; ``variance`` (n_param,) absolute parameter variances (0 for fixed ones);
    ``random_index`` the indices of the random parameters (each gets a term, 0 when its sigma is 0).  Returns ``(mean, var, terms)``
    where ``terms`` maps a parameter index (or "interaction") to its part of ``var``.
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


def perturbation(
    sigma=DEFAULT,
    *,
    order: int = 1,
    uncertain=DEFAULT,
    correlation=DEFAULT,
    eps: float = DEFAULT,
    theta0: float = DEFAULT,
    vartheta0: float | None = DEFAULT,
    random: Sequence[str] = DEFAULT,
    t=DEFAULT,
    mode: str = DEFAULT,
    dt: float = DEFAULT,
) -> moments.Moments:
    """Perturbation-method moments of x(t), y(t) (and of the release outcomes in release mode).

    Arguments as :func:`polevault.monte_carlo` (a :class:`polevault.Study` as ``sigma``, or ``sigma`` and
    the study keywords); ``order`` is 1 or 2.  ``shares`` of the result gives,
    for each random parameter (and at order 2 the "interaction" of pairs), its share of the variance of
    x(t), y(t) and each release outcome.  ``elapsed_s`` times the augmented integration and the
    moments, not the set-up (takeoff solve, validation).
    """
    if isinstance(order, (bool, np.bool_)) or not isinstance(order, (int, np.integer)) or order not in ORDERS:
        raise ValueError(f"`order` must be 1 or 2, got {validate.show(order)}")
    prob = stochastic.study_of(
        sigma,
        uncertain=uncertain,
        correlation=correlation,
        eps=eps,
        theta0=theta0,
        vartheta0=vartheta0,
        random=random,
        t=t,
        mode=mode,
        dt=dt,
    )
    start = time.perf_counter()
    q, rel = augmented(prob, order)
    variance = prob.variance
    mean_q, var_q, terms_q = propagate(*_split_grid(q, order), variance, prob.index)
    std_q = np.sqrt(np.maximum(var_q, 0.0))
    release = None
    shares = {}
    names = [kernels.PARAM_NAMES[j] if j != "interaction" else j for j in terms_q]
    for key, name in zip(terms_q, names):
        part = terms_q[key]
        shares[name] = {"x": _ratio(part[0], var_q[0]), "y": _ratio(part[1], var_q[1])}
    if rel is not None:
        mean_r, var_r, terms_r = propagate(*_split(rel, kernels.N_RELEASE, order), variance, prob.index)
        release = {
            n: (float(mean_r[i]), float(math.sqrt(max(var_r[i], 0.0)))) for i, n in enumerate(kernels.RELEASE_NAMES)
        }
        for key, name in zip(terms_r, names):
            for i, n in enumerate(kernels.RELEASE_NAMES):
                shares[name][n] = float(_ratio(terms_r[key][i], var_r[i]))
    elapsed = time.perf_counter() - start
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
    )


def _ratio(part, total):
    part = np.asarray(part, dtype=float)
    total = np.asarray(total, dtype=float)
    out = np.divide(part, total, out=np.zeros_like(part), where=total > 0)
    return out if out.ndim else float(out)


def _split_grid(q: np.ndarray, order: int):
    """q (G, n_slots) in the output layout -> value (4, G), first (n_param, 4, G), second (n_pair, 4, G)."""
    k = kernels.N_OUTPUT
    value = q[:, :k].T
    first = q[:, k : k + kernels.N_PARAM * k].reshape(-1, kernels.N_PARAM, k).transpose(1, 2, 0)
    second = q[:, k + kernels.N_PARAM * k :].reshape(-1, kernels.N_PAIR, k).transpose(1, 2, 0) if order == 2 else None
    return value, first, second


def augmented(prob: stochastic.Study, order: int):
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
    budget.warn_duration(steps * budget.NS_PER_STEP[order] * 1e-9, f"pm{order} over {steps} steps", stacklevel=4)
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
