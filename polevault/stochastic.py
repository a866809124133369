"""The stochastic model (Section 4 of the paper, corrected): which parameters are random, how much.

beta_n = beta0_n (1 + sigma_n aleph_n) with independent standard normals aleph_n (the paper's
eq. (19) reuses aleph_1 for both: an erratum).  sigma is relative, one float for every random
parameter or a mapping per parameter.
"""
from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from . import integrate, kernels, validate
from .trajectory import MODES  # the same modes as a single trajectory

RANDOM_DEFAULT = ("eps", "vartheta0")
N_GRID = 101
SIGMA_MAX = 0.5
#: the model's domain of a sampled parameter (open intervals): what :func:`valid_mask` accepts.  Wider
#: than the nominal domain of :data:`validate.DOMAIN` at small eps, whose bound is about the cost of the
#: flight to the apex (a grid ~ 1/eps), not about the model: a sample is integrated on a fixed grid.
SAMPLE_DOMAIN = {"eps": (0.0, 1.0, "(0, 1)"), "vartheta0": (0.0, math.inf, "(0, inf)"),
                 "theta0": (0.0, math.pi / 2, "(0, pi/2)")}
#: one rule for every method (Monte Carlo, perturbation, collocation) when a Gaussian parameter can
#: leave SAMPLE_DOMAIN: above P_OUTSIDE_MAX of its probability outside, the methods would answer
#: different questions (Monte Carlo drops those samples, the perturbation method extrapolates the
#: Gaussian, collocation cannot place its nodes), so every method raises ValueError; above
#: P_OUTSIDE_WARN every method warns (RuntimeWarning).  A relative sigma < 0.5 keeps a parameter
#: bounded only below by 0 under 2.3 %, so the error bites where a bound is near: theta0 near 0 or
#: pi/2, eps near 1.
P_OUTSIDE_MAX = 0.05
P_OUTSIDE_WARN = 1e-6


@dataclass(frozen=True)
class Problem:
    """Everything the drivers share: nominal parameters, random ones, the output grid."""

    p0: np.ndarray  # (3,) nominal (eps, vartheta0, theta0)
    random: tuple[str, ...]
    index: tuple[int, ...]  # positions of the random parameters in p
    sigma: dict  # relative sigma per random parameter
    std: np.ndarray  # (3,) absolute std of every parameter (0 for fixed ones)
    mode: str
    t: np.ndarray  # output grid
    dt: float
    release_time: float | None = None  # nominal tau_f (sizes the estimate of the work)

    @property
    def variance(self) -> np.ndarray:
        return self.std**2

    def describe(self) -> dict:
        return {"eps": float(self.p0[0]), "vartheta0": float(self.p0[1]), "theta0": float(self.p0[2]),
                "random": list(self.random), "sigma": dict(self.sigma), "mode": self.mode, "dt": self.dt}


def _sigma(sigma, random: tuple[str, ...]) -> dict:
    if isinstance(sigma, Mapping):
        unknown = set(sigma) - set(random)
        if unknown:
            raise ValueError(f"`sigma` names parameters that are not random: {sorted(map(str, unknown))} "
                             f"(random: {list(random)})")
        missing = [n for n in random if n not in sigma]
        if missing:
            raise ValueError(f"`sigma` must give a value for every random parameter, missing {missing}")
        values = {n: sigma[n] for n in random}
    else:
        values = {n: sigma for n in random}
    out = {}
    for name, value in values.items():
        x = validate.finite("sigma", value)
        if not 0 <= x < SIGMA_MAX:
            raise ValueError(f"`sigma` must be in [0, {SIGMA_MAX}), got {x!r}"
                             + (f" for {name!r}" if isinstance(sigma, Mapping) else ""))
        out[name] = x
    return out


def _random(random) -> tuple[str, ...]:
    if isinstance(random, str):
        random = (random,)
    if not isinstance(random, Iterable) or isinstance(random, (bytes, bytearray)):
        raise ValueError(f"`random` must be a parameter name or a sequence of them "
                         f"({', '.join(map(repr, kernels.PARAM_NAMES))}), got {validate.show(random)}")
    random = tuple(random)
    if not random:
        raise ValueError("`random` must name at least one parameter, got ()")
    for name in random:
        validate.choice("random", name, kernels.PARAM_NAMES)
    if len(set(random)) != len(random):
        raise ValueError(f"`random` must not repeat a parameter, got {tuple(map(str, random))!r}")
    return tuple(sorted(random, key=kernels.PARAM_NAMES.index))


def _grid(t, horizon: float) -> np.ndarray:
    if t is None:
        return np.linspace(0.0, horizon, N_GRID)
    return validate.times(t)


def problem(sigma, *, eps: float, theta0: float, vartheta0: float | None, random: Sequence[str],
            t, mode: str, dt: float) -> Problem:
    """Validate the common arguments of every driver and build the :class:`Problem`.

    The nominal parameters must lie in their domain (``validate.DOMAIN``); a random parameter whose
    distribution leaves ``SAMPLE_DOMAIN`` with probability above P_OUTSIDE_MAX raises, above
    P_OUTSIDE_WARN warns (the rule of every method).  The grid ``t`` is copied.
    """
    validate.choice("mode", mode, MODES)
    random = _random(random)
    sig = _sigma(sigma, random)
    dt = validate.dt(dt)
    from .takeoff import ideal_release, release_state

    if vartheta0 is None:  # the takeoff solve has integrated the nominal release already
        rel = ideal_release(eps, theta0, dt=dt)
        p0 = np.array(rel.p)
        tau_f, ydot_f = rel.tau_f, rel.outcomes["ydot_f"]
    else:
        p0 = np.array(validate.params(eps, vartheta0, theta0))
        try:
            tau_f, q_f = release_state(p0, dt=dt)
        except integrate.IntegrationError as err:
            raise ValueError(f"the nominal vault does not release: {err}") from None
        ydot_f = q_f[3]
    horizon = tau_f if mode == "spring" else tau_f + max(ydot_f, 0.0) / p0[0]
    # the steps are aligned to the output times (each interval split into steps <= dt), so a grid
    # shorter than dt is integrated in shorter steps: there is nothing to check against dt
    grid = _grid(t, horizon)
    std = np.zeros(3)
    for name in random:
        j = kernels.PARAM_INDEX[name]
        std[j] = sig[name] * abs(p0[j])
    _check_domain(p0, std, random, sig)
    return Problem(p0=p0, random=random, index=tuple(kernels.PARAM_INDEX[n] for n in random), sigma=sig,
                   std=std, mode=mode, t=grid, dt=dt, release_time=float(tau_f))


def outside_probability(mean: float, std: float, lo: float, hi: float) -> float:
    """P(N(mean, std^2) outside (lo, hi))."""
    if std == 0:
        return 0.0 if lo < mean < hi else 1.0
    below = 0.5 * math.erfc((mean - lo) / (std * math.sqrt(2.0))) if math.isfinite(lo) else 0.0
    above = 0.5 * math.erfc((hi - mean) / (std * math.sqrt(2.0))) if math.isfinite(hi) else 0.0
    return below + above


def _check_domain(p0: np.ndarray, std: np.ndarray, random: tuple[str, ...], sig: dict) -> None:
    """The rule of P_OUTSIDE_MAX / P_OUTSIDE_WARN, the same for every method."""
    for name in random:
        j = kernels.PARAM_INDEX[name]
        lo, hi, text = SAMPLE_DOMAIN[name]
        prob = outside_probability(float(p0[j]), float(std[j]), lo, hi)
        msg = (f"`sigma` puts {prob:.2g} of `{name}` outside its domain {text} (sigma = {sig[name]:g} of "
               f"{name} = {p0[j]:.6g})")
        if prob > P_OUTSIDE_MAX:
            raise ValueError(f"{msg}, more than the {P_OUTSIDE_MAX:g} every method accepts; lower `sigma`")
        if prob > P_OUTSIDE_WARN:
            warnings.warn(f"{msg}: Monte Carlo excludes those samples, the perturbation method and "
                          "collocation extrapolate the Gaussian", RuntimeWarning, stacklevel=4)


def scaled(prob: Problem, z: np.ndarray) -> np.ndarray:
    """(m, 3) parameters beta = beta0 (1 + sigma z) from standard-normal coordinates z (m, n_random)."""
    out = np.tile(prob.p0, (len(z), 1))
    for col, j in enumerate(prob.index):
        out[:, j] = prob.p0[j] * (1.0 + prob.sigma[kernels.PARAM_NAMES[j]] * z[:, col])
    return out


def draw(prob: Problem, rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, 3) parameter samples; consecutive calls continue one stream (chunking-independent)."""
    return scaled(prob, rng.standard_normal((n, len(prob.index))))


def valid_mask(params: np.ndarray) -> np.ndarray:
    """Samples the model accepts (SAMPLE_DOMAIN): eps in (0, 1), vartheta0 > 0, theta0 in (0, pi/2)."""
    return ((params[:, 0] > 0) & (params[:, 0] < 1.0) & (params[:, 1] > 0) & (params[:, 2] > 0)
            & (params[:, 2] < math.pi / 2))
