"""The stochastic model (Section 4 of the paper, corrected and extended): which parameters are random,
with which distribution, and how they are correlated.

With ``sigma`` (the paper's model): beta_n = beta0_n (1 + sigma_n aleph_n) with independent standard
normals aleph_n (the paper's eq. (19) reuses aleph_1 for both: an erratum); sigma is relative, one float
for every random parameter or a mapping per parameter.  With ``uncertain``: each random parameter has its
own distribution (:mod:`polevault.uncertainty.distributions`, mean = the nominal value), and an optional
``correlation`` couples them through a Gaussian copula: parameter n = F_n^-1(Phi(z_n)) with correlated
standard normals z = L e (L the Cholesky factor of the correlation, e independent standard normals).
"""

from __future__ import annotations

import sys
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from types import FrameType
from typing import TYPE_CHECKING, Any, TypedDict

import numpy as np
from numpy.typing import ArrayLike

from ..model import integrate
from ..model.parameters import SPACE
from ..model.trajectory import MODES  # the same modes as a single trajectory
from ..runtime import validate
from . import distributions, streams
from .study_keywords import (
    DEFAULT,
    MODE,
    RANDOM_DEFAULT,
    SIGMA,
    is_default,
    left_out,  # noqa: F401  (read as study.left_out where a driver's keywords are estimated before its Study)
    plain,
    received,
    takes_study,
)

if TYPE_CHECKING:
    from typing import Unpack  # Python 3.11 (type checkers only: the package runs on 3.10)

    from ..athlete.vaulter import Vaulter
    from .distributions import Distribution

N_GRID = 101
SIGMA_MAX = 0.5
#: the model's domain of a sampled parameter (open intervals, from ``parameters.SPACE``): what
#: :func:`valid_mask` accepts.  Wider than the nominal domain at small eps, whose bound is about the cost of the
#: flight to the apex (a grid ~ 1/eps), not about the model: a sample is integrated on a fixed grid.
SAMPLE_DOMAIN = {name: (*p.sample, p.sample_shown) for name, p in SPACE.items()}
#: one rule for every method (Monte Carlo, perturbation, collocation) when a Gaussian parameter can
#: leave SAMPLE_DOMAIN: above P_OUTSIDE_MAX of its probability outside, the methods would answer
#: different questions (Monte Carlo drops those samples, the perturbation method extrapolates the
#: Gaussian, collocation cannot place its nodes), so every method raises ValueError; above
#: P_OUTSIDE_WARN every method warns (RuntimeWarning).  A relative sigma < 0.5 keeps a parameter
#: bounded only below by 0 under 2.3 %, so the error bites where a bound is near: theta0 near 0 or
#: pi/2, eps near 1.
P_OUTSIDE_MAX = 0.05
P_OUTSIDE_WARN = 1e-6


# The study keywords for type checkers (PEP 692: ``**study: Unpack[...]``), the same names and annotations as
# ``study_keywords.KEYWORDS`` (a test holds them equal).  A driver takes all of them or leaves some out
# (``takes_study(without=...)``), and those its ``def`` lists itself (``sigma``) are not in its ``**study``:
# the pieces below combine into each driver's set.
class CoreKeywords(TypedDict, total=False):
    """The study keywords every driver takes in its ``**study``: the spread's shape, the nominal parameters
    and the step."""

    uncertain: Mapping[str, Distribution | str] | None
    correlation: ArrayLike | None
    eps: float
    vartheta0: float | None
    theta0: float
    random: str | Sequence[str]
    dt: float


class SigmaKeyword(TypedDict, total=False):
    sigma: float | Mapping[str, float] | Study


class VaulterKeyword(TypedDict, total=False):
    vaulter: Vaulter | None


class GridKeyword(TypedDict, total=False):
    t: ArrayLike | None


class ModeKeyword(TypedDict, total=False):
    mode: str


class DriverKeywords(CoreKeywords, VaulterKeyword, GridKeyword, ModeKeyword, total=False):
    """The ``**study`` of a driver whose ``def`` lists ``sigma`` first and takes every other keyword
    (:class:`Study`, ``monte_carlo``, ``perturbation``, ``collocation``, ``sobol``)."""


class StudyKeywords(DriverKeywords, SigmaKeyword, total=False):
    """Every study keyword (``study_keywords.KEYWORDS``)."""


@takes_study()
@dataclass(frozen=True, eq=False, init=False)
class Study:
    """One uncertainty study, described once and handed to every method.

    ``Study(sigma, **keywords)`` (the study keywords of every driver, under "Parameters") validates its
    arguments once (the messages of every driver), solves the nominal vault (``vartheta0=None``: the
    ideal takeoff) and fixes the output grid.  ``vaulter`` (a
    :class:`polevault.Vaulter`) gives the nominal vault instead of the nominal parameters (which must then
    be left out): the athlete's, an unknown solved first (the ideal takeoff), as the command line's
    ``--preset``/``--mass ...`` options give it; every result of the study keeps it, so its
    ``to_physical()`` needs no argument.  Pass the Study as the first argument of
    :func:`polevault.monte_carlo`, :func:`polevault.perturbation`, :func:`polevault.collocation` or
    :func:`polevault.sobol` instead of ``sigma`` (with no study keyword beside it).

    Attributes
    ----------
    p0 : (n_param,) read-only array
        Nominal parameters in the order of ``parameters.SPACE``.
    random : tuple of str
        The random parameters, in that order; ``index`` their slots in ``p0``.
    sigma : dict
        Coefficient of variation (std / mean) of each random parameter.
    marginals : dict
        name -> :class:`polevault.uncertainty.distributions.Marginal` of each random parameter (with ``sigma``:
        Normal), with ``from_normal(z)``, ``rule(q)``, ``central_moments()``.
    correlation : None or (d, d) read-only array
        Copula correlation of the random parameters, in the order of ``random`` (None: independent).
    copula : None or (d, d) read-only array
        Its lower Cholesky factor L: correlated standard normals are L e.
    std : (n_param,) read-only array
        Absolute standard deviation of every parameter (0 for fixed ones).
    covariance : (n_param, n_param) read-only array
        Covariance of the parameters (``distributions.covariance``: Pearson, under the copula).
    t : read-only array
        Output grid (default 101 points on [0, T], T the nominal tau_f in spring mode and the nominal
        apex time in release mode).
    mode, dt, release_time
        ``"spring"`` or ``"release"``, the largest RK4 step, and the nominal tau_f.
    vaulter : Vaulter or None
        The athlete of the nominal vault (complete: its unknown solved), or None.
    """

    p0: np.ndarray
    random: tuple[str, ...]
    index: tuple[int, ...]  # slots of the random parameters in p0
    sigma: dict
    marginals: dict
    correlation: np.ndarray | None
    copula: np.ndarray | None
    std: np.ndarray
    covariance: np.ndarray
    mode: str
    t: np.ndarray
    dt: float
    release_time: float
    vaulter: Vaulter | None

    def __init__(self, sigma: float | Mapping[str, float] | Study = SIGMA, **study: Unpack[DriverKeywords]) -> None:
        built = _build(sigma, **received(Study.__init__, study))
        for name, value in built.items():
            object.__setattr__(self, name, value)

    def __setstate__(self, state: dict) -> None:
        # unpickled (e.g. sent to another process) as frozen as it was built: arrays read-only again
        for name, value in state.items():
            object.__setattr__(self, name, _read_only(value) if isinstance(value, np.ndarray) else value)

    @property
    def variance(self) -> np.ndarray:
        return self.std**2

    @property
    def nominal(self) -> dict[str, float]:
        """name -> nominal value of every parameter."""
        return SPACE.by_name(self.p0)

    def describe(self) -> dict:
        """The study as results record it (``Moments.problem``)."""
        return {
            **self.nominal,
            "random": list(self.random),
            "sigma": dict(self.sigma),
            "distributions": {name: m.kind for name, m in self.marginals.items()},
            "correlation": None if self.correlation is None else self.correlation.tolist(),
            "mode": self.mode,
            "dt": self.dt,
        }

    def to_dict(self) -> dict:
        """Everything that defines the study, as plain Python (for JSON)."""
        return {
            **self.describe(),
            "t": self.t.tolist(),
            "release_time": self.release_time,
            "marginals": {n: m.to_dict() for n, m in self.marginals.items()},
            "vaulter": None if self.vaulter is None else self.vaulter.to_dict(),
        }


def _sigma(sigma: object, random: tuple[str, ...]) -> dict[str, float]:
    if isinstance(sigma, Mapping):
        unknown = set(sigma) - set(random)
        if unknown:
            raise ValueError(
                f"`sigma` names parameters that are not random: {sorted(map(str, unknown))} (random: {list(random)})"
            )
        missing = [n for n in random if n not in sigma]
        if missing:
            raise ValueError(f"`sigma` must give a value for every random parameter, missing {missing}")
        values = {n: sigma[n] for n in random}
    else:
        values = {n: sigma for n in random}
    out = {}
    for name, value in values.items():
        x = validate.finite("sigma", value)
        if 0 < x < distributions.CV_MIN:
            raise ValueError(
                f"`sigma` must be 0 or >= {distributions.CV_MIN:g} (a smaller spread rounds away), got {x!r}"
                + (f" for {name!r}" if isinstance(sigma, Mapping) else "")
            )
        if not 0 <= x < SIGMA_MAX:
            raise ValueError(
                f"`sigma` must be in [0, {SIGMA_MAX}), got {x!r}"
                + (f" for {name!r}" if isinstance(sigma, Mapping) else "")
            )
        out[name] = x
    return out


def _uncertain(uncertain: object) -> dict[str, distributions.Distribution]:
    """name -> Distribution from ``uncertain`` (distributions or their text forms)."""
    if not isinstance(uncertain, Mapping):
        raise ValueError(
            "`uncertain` must map parameter names to distributions, e.g. "
            f"{{'eps': polevault.LogNormal(cv=0.1)}}, got {validate.show(uncertain)}"
        )
    if not uncertain:
        raise ValueError("`uncertain` must name at least one parameter, got {}")
    out = {}
    for name, dist in uncertain.items():
        validate.choice("uncertain", name, SPACE.names)
        if isinstance(dist, str):
            try:
                dist = distributions.parse(dist)
            except ValueError as err:  # the form's own message, under the argument it came from
                raise ValueError(f"`uncertain[{name!r}]`: {err}") from None
        if not isinstance(dist, distributions.Distribution):
            raise ValueError(
                f"`uncertain[{name!r}]` must be a distribution (polevault.Normal, LogNormal, Uniform, "
                f"TruncatedNormal) or its text form such as 'lognormal:0.1', got {validate.show(dist)}"
            )
        out[name] = dist
    return out


def _random(random: object) -> tuple[str, ...]:
    if is_default(random):
        return RANDOM_DEFAULT
    if isinstance(random, str):
        random = (random,)
    if not isinstance(random, Iterable) or isinstance(random, (bytes, bytearray)):
        raise ValueError(
            f"`random` must be a parameter name or a sequence of them "
            f"({', '.join(map(repr, SPACE.names))}), got {validate.show(random)}"
        )
    random = tuple(random)
    if not random:
        raise ValueError("`random` must name at least one parameter, got ()")
    for name in random:
        validate.choice("random", name, SPACE.names)
    if len(set(random)) != len(random):
        raise ValueError(f"`random` must not repeat a parameter, got {tuple(map(str, random))!r}")
    return tuple(sorted(random, key=SPACE.index))


def _grid(t: ArrayLike | None, horizon: float | np.ndarray) -> np.ndarray:
    if t is None:
        return np.linspace(0.0, horizon, N_GRID)
    return validate.times(t)


def _build(  # the arguments as given (unchecked, defaults marked): this is where they are validated
    sigma: Any,
    *,
    uncertain: Any,
    correlation: Any,
    vaulter: Any,
    eps: Any,
    theta0: Any,
    vartheta0: Any,
    random: Any,
    t: Any,
    mode: Any,
    dt: Any,
) -> dict[str, Any]:
    """Validate the arguments of a :class:`Study` and compute its fields.

    The nominal parameters must lie in their nominal domain (``parameters.SPACE``); a random parameter
    whose distribution leaves its sampling domain with probability above P_OUTSIDE_MAX raises, above
    P_OUTSIDE_WARN warns (the rule of every method).  The grid ``t`` is copied.  A ``vaulter`` gives the
    nominal parameters (:func:`polevault.athlete.units.athlete_nominal`): eps, theta0, vartheta0 must be left out.
    """
    uncertain, correlation, vaulter, t, mode, dt = map(plain, (uncertain, correlation, vaulter, t, mode, dt))
    validate.choice("mode", mode, MODES)
    if vaulter is not None:
        from ..athlete.units import athlete_nominal

        clash = [n for n, v in (("eps", eps), ("theta0", theta0), ("vartheta0", vartheta0)) if not is_default(v)]
        if clash:
            raise ValueError(
                f"give `vaulter` or `{clash[0]}`, not both (the vaulter fixes the nominal parameters), "
                f"got {clash[0]}={validate.show(locals()[clash[0]])}"
            )
        vaulter, nominal = athlete_nominal(vaulter)
        eps, theta0, vartheta0 = nominal["eps"], nominal["theta0"], nominal["vartheta0"]
    eps, theta0, vartheta0 = plain(eps), plain(theta0), plain(vartheta0)
    if uncertain is not None:
        if not is_default(sigma):
            raise ValueError("give `sigma` or `uncertain`, not both (`sigma=s` is `uncertain` of Normal(cv=s))")
        given = _uncertain(uncertain)
        if not is_default(random) and set(_random(random)) != set(given):
            raise ValueError(
                f"`random` {list(_random(random))} must name the parameters of `uncertain` {sorted(given)}, "
                "or be left out (the names of `uncertain` are the random parameters)"
            )
        random = tuple(sorted(given, key=SPACE.index))
        spread = {name: given[name] for name in random}
    else:
        random = _random(random)
        spread = {
            name: distributions.Normal(cv)
            for name, cv in _sigma(plain(SIGMA if is_default(sigma) else sigma), random).items()
        }
    dt = validate.dt(dt)
    from ..model.takeoff import ideal_release, release_state

    if vartheta0 is None:  # the takeoff solve has integrated the nominal release already
        rel = ideal_release(eps, theta0, dt=dt)
        p0 = np.array(rel.p)
        tau_f, ydot_f = rel.tau_f, rel.outcomes["ydot_f"]
    else:
        p0 = SPACE.vector(
            {
                name: SPACE.check(name, value)
                for name, value in (("eps", eps), ("vartheta0", vartheta0), ("theta0", theta0))
            }
        )
        try:
            tau_f, q_f = release_state(p0, dt=dt)
        except integrate.IntegrationError as err:
            raise ValueError(f"the nominal vault does not release: {err}") from None
        ydot_f = q_f[3]
    horizon = tau_f if mode == "spring" else tau_f + max(ydot_f, 0.0) / SPACE.column(p0, "eps")
    # the steps are aligned to the output times (each interval split into steps <= dt), so a grid
    # shorter than dt is integrated in shorter steps: there is nothing to check against dt
    grid = _grid(t, horizon)
    marginals = {name: spread[name].bind(float(p0[SPACE.index(name)]), name) for name in random}
    copula = None
    if correlation is not None:
        copula = distributions.copula_factor(correlation, random)
        correlation = np.array(correlation, dtype=float)
        if np.array_equal(correlation, np.eye(len(random))):  # the identity: independent, exactly
            correlation = copula = None
    std = np.zeros(len(SPACE))
    for name in random:
        std[SPACE.index(name)] = marginals[name].std
    _check_domain(p0, marginals, "uncertain" if uncertain is not None else "sigma")
    index = tuple(SPACE.index(n) for n in random)
    cov = np.diag(std**2)
    cov[np.ix_(index, index)] = distributions.covariance([marginals[n] for n in random], correlation)
    return dict(
        p0=_read_only(p0),
        random=random,
        index=index,
        sigma={name: m.cv for name, m in marginals.items()},
        marginals=marginals,
        correlation=None if correlation is None else _read_only(correlation),
        copula=None if copula is None else _read_only(copula),
        std=_read_only(std),
        covariance=_read_only(cov),
        mode=mode,
        t=_read_only(grid),
        dt=dt,
        release_time=float(tau_f),
        vaulter=vaulter,
    )


def check_fixed(keywords: Mapping, swept: Iterable[str] = ()) -> None:
    """``ValueError`` (naming the argument, as :class:`Study` would) for the Study keywords in ``keywords``
    that are wrong whatever the values of the ``swept`` names: the spread's form (sigma, uncertain,
    random, correlation), dt, t, mode, and the nominal values that are not swept.  What depends on the
    nominal values (a takeoff, the domain rule of the distributions) is left to each Study."""
    swept = set(swept)
    get = keywords.get
    validate.choice("mode", get("mode", MODE), MODES)
    random, uncertain = get("random", DEFAULT), get("uncertain")
    if uncertain is not None:
        if get("sigma", DEFAULT) is not DEFAULT and "sigma" not in swept:
            raise ValueError("give `sigma` or `uncertain`, not both (`sigma=s` is `uncertain` of Normal(cv=s))")
        given = _uncertain(uncertain)
        if random is not DEFAULT and set(_random(random)) != set(given):
            raise ValueError(
                f"`random` {list(_random(random))} must name the parameters of `uncertain` {sorted(given)}"
            )
        random = tuple(sorted(given, key=SPACE.index))
    else:
        random = _random(random)
        if "sigma" not in swept and "cv" not in swept and get("sigma", DEFAULT) is not DEFAULT:
            _sigma(get("sigma"), random)
    if get("correlation") is not None:
        distributions.copula_factor(get("correlation"), random)
    if get("dt", DEFAULT) is not DEFAULT:
        validate.dt(get("dt"))
    if get("t") is not None:
        validate.times(get("t"))
    for name in SPACE.names:
        value = get(name)
        if name not in swept and value is not None and value is not DEFAULT:
            SPACE.check(name, value)


def _read_only(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def study_of(sigma: float | Mapping[str, float] | Study, **keywords: Any) -> Study:
    """The study a driver runs: ``sigma`` itself when it is a :class:`Study` (then no keyword may be
    given: the Study fixes them), else a Study of ``sigma`` and the keywords (their defaults marked, see
    :func:`default`, so a Study tells the given ones apart)."""
    if isinstance(sigma, Study):
        given = [name for name, value in keywords.items() if not is_default(value)]
        if given:
            name = given[0]
            raise ValueError(
                f"`{name}` cannot be given together with a Study, which fixes it; build the Study "
                f"with it instead (polevault.Study(..., {name}=...))"
            )
        return sigma
    return Study(sigma, **keywords)


def _check_domain(p0: np.ndarray, marginals: dict, argument: str) -> None:
    """The rule of P_OUTSIDE_MAX / P_OUTSIDE_WARN, the same for every method."""
    for name, marginal in marginals.items():
        lo, hi, text = SAMPLE_DOMAIN[name]
        prob = marginal.outside_probability(lo, hi)
        j = SPACE.index(name)
        msg = (
            f"`{argument}` puts {prob:.2g} of `{name}` outside its domain {text} ({marginal.kind} with cv = "
            f"{marginal.cv:g} of {name} = {p0[j]:.6g})"
        )
        if prob > P_OUTSIDE_MAX:
            raise ValueError(f"{msg}, more than the {P_OUTSIDE_MAX:g} every method accepts; lower the spread")
        if prob > P_OUTSIDE_WARN:
            warnings.warn(
                f"{msg}: Monte Carlo excludes those samples, the perturbation method and "
                "collocation extrapolate the distribution",
                RuntimeWarning,
                stacklevel=_caller_level(),
            )


def _caller_level() -> int:
    """The ``stacklevel`` of the first frame outside polevault (a Study is built directly or by a driver)."""
    frame: FrameType | None = sys._getframe(1)
    level = 1
    while frame is not None and frame.f_globals.get("__name__", "").startswith("polevault."):
        frame, level = frame.f_back, level + 1
    return level


def scaled(prob: Study, z: np.ndarray) -> np.ndarray:
    """(m, n_param) parameters from the copula's standard normals z (m, n_random), correlated as the
    study's ``correlation`` says, through each marginal (x = F^-1(Phi(z)))."""
    out = np.tile(prob.p0, (len(z), 1))
    for col, name in enumerate(prob.random):
        out[:, SPACE.index(name)] = prob.marginals[name].from_normal(z[:, col])
    return out


def draw_range(study: Study, seed: int, start: int, stop: int) -> np.ndarray:
    """(stop - start, n_param) parameters of samples start..stop-1 of ``seed``'s counter-based stream.

    Sample i depends only on (seed, i) and the study (:func:`polevault.uncertainty.streams.standard_normals`), so
    any split of the samples into ranges, in any order or process, draws the same parameters (the
    samples of Monte Carlo with that seed).
    """
    return scaled(study, correlated(study, streams.standard_normals(seed, start, stop, len(study.random))))


def correlated(study: Study, e: np.ndarray) -> np.ndarray:
    """The copula's standard normals z = L e (rows) from independent standard normals e (m, n_random)."""
    return e if study.copula is None else e @ study.copula.T


def valid_mask(params: np.ndarray) -> np.ndarray:
    """Samples the model accepts: each parameter inside its sampling domain (:data:`SAMPLE_DOMAIN`)."""
    return SPACE.valid_mask(params)
