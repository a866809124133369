"""Input distributions of the random parameters and their correlation (a Gaussian copula).

A :class:`Distribution` is what a user states (``LogNormal(cv=0.1)``): every kind has mean = the
parameter's nominal value and coefficient of variation ``cv`` (std / |mean|), so ``Normal(cv=s)`` is
the relative ``sigma = s`` of a Gaussian parameter.  :meth:`Distribution.bind` checks it against the
nominal value and returns a :class:`Marginal`, which maps standard normals to the parameter
(x = F^-1(Phi(z))) and gives its collocation rule and moments.  Correlation is a Gaussian copula:
correlated standard normals (:func:`copula_factor`) mapped through each marginal.
"""

from __future__ import annotations

import functools
import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ..runtime import validate

# scipy is imported where it is used: `import polevault` (and every Gaussian study) never needs it, and
# scipy.stats alone costs about half a second of import on the development machine

KINDS = ("normal", "lognormal", "uniform", "truncnormal")
#: the text forms :func:`parse` accepts (the CLI's ``--dist name=FORM``)
FORMS = ("normal:CV", "lognormal:CV", "uniform:CV", "uniform:LOW:HIGH", "truncnormal:CV:LOW:HIGH")
#: most nodes per parameter of :meth:`Marginal.rule` (the collocation limit)
Q_MAX = 20
#: Gauss-Legendre points discretising a truncated-normal density (moments, parent solve, rule)
_N_GRID = 400
#: the discretisation covers where the log-density is within _CUT of its maximum on the bounds:
#: 16 parent standard deviations, enough for polynomials of degree 2 Q_MAX - 1 (their tail beyond
#: is ~e^-70 of the integral)
_CUT = 128.0


@functools.cache
def _legendre() -> tuple[np.ndarray, np.ndarray]:
    """The _N_GRID-point Gauss-Legendre rule on [-1, 1] (computed once, on first use)."""
    return np.polynomial.legendre.leggauss(_N_GRID)


@functools.cache
def gauss_hermite(q: int) -> tuple[np.ndarray, np.ndarray]:
    """(nodes, weights summing to 1) (q,) of the q-point probabilists' Gauss-Hermite rule, read-only:
    computed once per q (an eigenvalue problem; every Gaussian study and surrogate asks for it again)."""
    x, w = np.polynomial.hermite_e.hermegauss(q)
    w = w / w.sum()
    x.flags.writeable = w.flags.writeable = False
    return x, w


#: Gauss-Hermite points per dimension of the bivariate-normal quadrature in :func:`covariance`
_COV_Q = 64
#: relative tolerance of "centred on the nominal" for absolute Uniform bounds
_CENTRE_TOL = 1e-9
#: smallest eigenvalue a correlation matrix must exceed (positive definite, not merely semi-definite)
_EIG_MIN = 1e-12
_SYM_TOL = 1e-12


# --- validation -------------------------------------------------------------------------------


def _real(what: str, value) -> float:
    """A finite real (bools, complex values and strings rejected); ``what`` names it in the message."""
    if isinstance(value, (bool, np.bool_, complex, np.complexfloating)) or not isinstance(value, numbers.Real):
        raise ValueError(f"{what} must be a real number, got {validate.show(value)}")
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"{what} must be finite, got {x!r}")
    return x


#: smallest nonzero coefficient of variation: below it the nodes and samples round to the mean itself
#: (cv = 1e-300 gave a collocation rule of q equal nodes), so the spread would exist only on paper
CV_MIN = 1e-12


def _cv(value, name: str) -> float:
    x = _real(f"`cv` of {name}", value)
    if x < 0:
        raise ValueError(f"`cv` of {name} must be >= 0, got {x!r}")
    if 0 < x < CV_MIN:
        raise ValueError(f"`cv` of {name} must be 0 or >= {CV_MIN:g} (a smaller spread rounds away), got {x!r}")
    return x


def _relative(kind: str, cv: float, nominal: float, name: str) -> None:
    if cv > 0 and nominal == 0:
        raise ValueError(
            f"`cv` of {name} is relative to its nominal value, which is 0: a {kind} with "
            f"cv = {cv!r} would have no spread"
        )


def _bounds(low, high, nominal: float, name: str) -> tuple[float, float]:
    lo, hi = _real(f"`low` of {name}", low), _real(f"`high` of {name}", high)
    if not lo < hi:
        raise ValueError(f"`low` of {name} must be < `high`, got low={lo!r}, high={hi!r}")
    if not lo < nominal < hi:
        raise ValueError(
            f"`low`, `high` of {name} must contain its nominal value {nominal!r} (the mean), got ({lo!r}, {hi!r})"
        )
    return lo, hi


# --- user-facing descriptions -------------------------------------------------------------------


@dataclass(frozen=True)
class Distribution:
    """A parameter's distribution as a user states it, before its nominal value is known.

    Arguments are checked by :meth:`bind`, so that messages name the parameter.
    """

    kind: ClassVar[str] = ""

    def bind(self, nominal: float, name: str) -> Marginal:
        """This distribution for the parameter ``name`` whose nominal value is ``nominal``.

        Parameters
        ----------
        nominal : float
            The parameter's nominal value: the mean of the result.
        name : str
            The parameter's name, used in error messages.

        Returns
        -------
        Marginal

        Raises
        ------
        ValueError
            Naming ``name``, the rule and the value: a cv that is not a finite real >= 0, bounds that are
            not finite or do not contain the nominal, a nominal the kind cannot have as its mean.
        """
        raise NotImplementedError


@dataclass(frozen=True)
class Normal(Distribution):
    """Gaussian: mean = nominal, std = cv |nominal| (the relative ``sigma`` of the drivers)."""

    cv: float
    kind: ClassVar[str] = "normal"

    def bind(self, nominal: float, name: str) -> Marginal:
        m = _real(f"the nominal value of {name}", nominal)
        cv = _cv(self.cv, name)
        _relative("Normal", cv, m, name)
        return Marginal(
            name=name,
            kind=self.kind,
            mean=m,
            std=cv * abs(m),
            cv=cv,
            support=(-math.inf, math.inf),
            parent=(m, cv * abs(m)),
        )

    def __str__(self) -> str:
        return f"normal:{validate.show(self.cv)}"


@dataclass(frozen=True)
class LogNormal(Distribution):
    """Log-normal: mean = nominal (> 0), std = cv nominal; log x ~ N(mu, s^2), s^2 = log(1 + cv^2)."""

    cv: float
    kind: ClassVar[str] = "lognormal"

    def bind(self, nominal: float, name: str) -> Marginal:
        m = _real(f"the nominal value of {name}", nominal)
        cv = _cv(self.cv, name)
        if not m > 0:
            raise ValueError(f"a LogNormal {name} needs a nominal value > 0 (its mean), got {m!r}")
        if not math.isfinite(cv * cv * m):  # the parent's sigma and the std overflow: NaN moments downstream
            raise ValueError(f"`cv` of {name} is too large for a LogNormal (cv^2 overflows a float), got {cv!r}")
        s = math.sqrt(math.log1p(cv * cv))
        return Marginal(
            name=name,
            kind=self.kind,
            mean=m,
            std=cv * m,
            cv=cv,
            support=(0.0, math.inf),
            parent=(math.log(m) - 0.5 * s * s, s),
        )

    def __str__(self) -> str:
        return f"lognormal:{validate.show(self.cv)}"


@dataclass(frozen=True)
class Uniform(Distribution):
    """Uniform on nominal -+ sqrt(3) cv |nominal| (std = cv |nominal|), or on absolute bounds
    ``low``, ``high`` centred on the nominal (the mean)."""

    cv: float | None = None
    low: float | None = field(default=None, kw_only=True)
    high: float | None = field(default=None, kw_only=True)
    kind: ClassVar[str] = "uniform"

    def bind(self, nominal: float, name: str) -> Marginal:
        m = _real(f"the nominal value of {name}", nominal)
        if (self.cv is None) == (self.low is None and self.high is None) or (self.low is None) != (self.high is None):
            raise ValueError(
                f"a Uniform {name} takes either `cv` or both `low` and `high`, got cv={self.cv!r}, "
                f"low={self.low!r}, high={self.high!r}"
            )
        if self.cv is not None:
            cv = _cv(self.cv, name)
            _relative("Uniform", cv, m, name)
            half = math.sqrt(3.0) * cv * abs(m)
            lo, hi = m - half, m + half
        else:
            lo, hi = _bounds(self.low, self.high, m, name)
            half = 0.5 * (hi - lo)
            centre = 0.5 * (lo + hi)
            if abs(centre - m) > _CENTRE_TOL * half + 4 * np.finfo(float).eps * max(abs(lo), abs(hi)):
                raise ValueError(
                    f"`low`, `high` of {name} must be centred on its nominal value {m!r} (a Uniform's "
                    f"mean is the nominal), got ({lo!r}, {hi!r}) centred on {centre:.10g}; for that width "
                    f"use ({m - half:.10g}, {m + half:.10g}) or give `cv`"
                )
            cv = half / math.sqrt(3.0) / abs(m) if m != 0 else math.inf
        std = half / math.sqrt(3.0)
        return Marginal(
            name=name, kind=self.kind, mean=m, std=std, cv=cv, support=(lo, hi), bounds=(lo, hi), parent=(lo, hi)
        )

    def __str__(self) -> str:
        if self.cv is not None:
            return f"uniform:{validate.show(self.cv)}"
        return f"uniform:{validate.show(self.low)}:{validate.show(self.high)}"


@dataclass(frozen=True)
class TruncatedNormal(Distribution):
    """A normal truncated to the absolute bounds (``low``, ``high``) with mean = nominal and
    std = cv |nominal|: the parent normal's (mu, sigma) are solved for those two moments."""

    cv: float
    low: float
    high: float
    kind: ClassVar[str] = "truncnormal"

    def bind(self, nominal: float, name: str) -> Marginal:
        m = _real(f"the nominal value of {name}", nominal)
        cv = _cv(self.cv, name)
        lo, hi = _bounds(self.low, self.high, m, name)
        _relative("TruncatedNormal", cv, m, name)
        s = cv * abs(m)
        if s == 0:
            return Marginal(
                name=name, kind=self.kind, mean=m, std=0.0, cv=cv, support=(m, m), bounds=(lo, hi), parent=(m, 0.0)
            )
        cv_max = math.sqrt(_exponential_variance((m - 0.5 * (lo + hi)) / (0.5 * (hi - lo)))) * 0.5 * (hi - lo) / abs(m)
        hint = (
            f"`cv` of {name} must be < {cv_max:.6g} for a TruncatedNormal on ({lo!r}, {hi!r}) with mean {m!r} "
            f"(the spread of the truncated exponential, the widest limit of truncated normals), got {cv!r}"
        )
        if not cv < cv_max:
            raise ValueError(hint)
        eta, ok = _match_moments((lo - m) / s, (hi - m) / s)
        if not ok:
            raise ValueError(hint + " (too close to the limit to solve)")
        sigma_u = math.sqrt(-0.5 / eta[1])
        mu_u = eta[0] * sigma_u**2
        return Marginal(
            name=name,
            kind=self.kind,
            mean=m,
            std=s,
            cv=cv,
            support=(lo, hi),
            bounds=(lo, hi),
            parent=(float(m + s * mu_u), float(s * sigma_u)),
        )

    def __str__(self) -> str:
        return f"truncnormal:{validate.show(self.cv)}:{validate.show(self.low)}:{validate.show(self.high)}"


# --- truncated normal: moments on a discretised density -----------------------------------------


def _exponential_variance(t: float) -> float:
    """Variance of the density ~ exp(lam u) on [-1, 1] whose mean is t (|t| < 1).

    Truncated normals with a fixed mean reach any variance below this one (sigma -> inf with mu/sigma^2
    fixed tends to that exponential), none above.  Mean and variance are the Langevin function
    coth(lam) - 1/lam and 1/lam^2 - 1/sinh(lam)^2, by series near lam = 0 where they cancel.
    """

    def mean(lam: float) -> float:
        return lam / 3 - lam**3 / 45 + 2 * lam**5 / 945 if lam < 1e-2 else 1 / math.tanh(lam) - 1 / lam

    a = abs(t)
    if a == 0:
        return 1.0 / 3.0
    # mean(lam) > 1 - 1/lam, so the root lies below 2/(1-a) + 1
    import scipy.optimize

    lam = scipy.optimize.brentq(lambda x: mean(x) - a, 0.0, 2.0 / (1.0 - a) + 1.0, xtol=1e-300, rtol=1e-15)
    if lam < 1e-2:
        return 1 / 3 - lam**2 / 15 + 2 * lam**4 / 189
    return 1 / lam**2 - (1 / math.sinh(lam) ** 2 if lam < 350 else 0.0)


def _density_grid(eta1: float, eta2: float, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    """(_N_GRID,) Gauss-Legendre nodes and normalised weights of the density ~ exp(eta1 u + eta2 u^2),
    eta2 < 0, on (lo, hi): on the part of (lo, hi) where its log is within _CUT of its maximum there."""
    sigma = math.sqrt(-0.5 / eta2)
    mu = eta1 * sigma * sigma
    peak = min(max(mu, lo), hi)
    reach = math.sqrt((peak - mu) ** 2 + 2.0 * _CUT * sigma * sigma)
    a, b = max(lo, mu - reach), min(hi, mu + reach)
    gl_x, gl_w = _legendre()
    u = 0.5 * (a + b) + 0.5 * (b - a) * gl_x
    log_f = eta1 * u + eta2 * u * u
    w = gl_w * np.exp(log_f - log_f.max())
    return u, w / w.sum()


def _moment_equations(eta: np.ndarray, lo: float, hi: float):
    """Residual (E u, E u^2 - 1) and its Jacobian Cov((u, u^2)) under exp(eta1 u + eta2 u^2) on (lo, hi)."""
    u, w = _density_grid(eta[0], eta[1], lo, hi)
    mean = w @ u
    dev = u - mean
    m2 = w @ (u * u)
    dev2 = u * u - m2
    cross = w @ (dev * dev2)
    jac = np.array([[w @ (dev * dev), cross], [cross, w @ (dev2 * dev2)]])
    return np.array([mean, m2 - 1.0]), jac


def _match_moments(lo: float, hi: float) -> tuple[np.ndarray, bool]:
    """Natural parameters (eta1, eta2 < 0) of the normal truncated to (lo, hi) with mean 0 and std 1.

    Damped Newton on the moment equations: they are the gradient of a strictly convex function
    (log-partition minus eta . (0, 1)), so Newton with backtracking converges from the untruncated
    start (0, -1/2) everywhere tested, up to 1 - 1e-6 of the largest variance, where
    scipy.optimize.root (hybr) in (mu, log sigma) or eta stalls.  Returns (eta, converged).
    """
    eta = np.array([0.0, -0.5])
    res, jac = _moment_equations(eta, lo, hi)
    for _ in range(100):
        norm = np.linalg.norm(res)
        if norm < 1e-14:
            return eta, True
        step = -np.linalg.solve(jac, res)
        alpha = 1.0
        while alpha > 1e-12:
            trial = eta + alpha * step
            if trial[1] < 0:
                res_t, jac_t = _moment_equations(trial, lo, hi)
                if np.linalg.norm(res_t) < norm:
                    break
            alpha *= 0.5
        else:
            break
        eta, res, jac = trial, res_t, jac_t
    return eta, bool(np.linalg.norm(res) < 1e-12)


def _gauss_rule(x: np.ndarray, w: np.ndarray, q: int) -> tuple[np.ndarray, np.ndarray]:
    """q-point Gauss rule of the discrete measure (x, w) (weights summing to 1): Stieltjes recurrence
    with orthonormal polynomials, then Golub-Welsch (eigen-decomposition of the Jacobi matrix)."""
    alpha, beta = np.zeros(q), np.zeros(max(q - 1, 0))
    p_prev, p, b_prev = np.zeros_like(x), np.ones_like(x), 0.0
    for k in range(q):
        alpha[k] = w @ (x * p * p)
        if k == q - 1:
            break
        r = (x - alpha[k]) * p - b_prev * p_prev
        beta[k] = math.sqrt(w @ (r * r))
        p_prev, p, b_prev = p, r / beta[k], beta[k]
    import scipy.linalg

    nodes, vectors = scipy.linalg.eigh_tridiagonal(alpha, beta)
    weights = vectors[0] ** 2
    return nodes, weights / weights.sum()


# --- a distribution bound to its nominal --------------------------------------------------------


@dataclass(frozen=True)
class Marginal:
    """A :class:`Distribution` bound to a parameter's nominal value (made by :meth:`Distribution.bind`).

    ``support`` is (lo, hi), (mean, mean) with zero spread; ``bounds`` the absolute bounds of a Uniform or
    TruncatedNormal; ``parent`` the kind's own parameters: (mean, std) of a Normal, (mu, s) of log x for a
    LogNormal, (low, high) of a Uniform, the parent normal's (mu, sigma) of a TruncatedNormal.
    """

    name: str
    kind: str
    mean: float
    std: float
    cv: float
    support: tuple[float, float]
    parent: tuple[float, float]
    bounds: tuple[float, float] | None = None
    _scipy: object = field(init=False, repr=False, compare=False, default=None)

    def __post_init__(self):
        if self.std == 0:
            object.__setattr__(self, "support", (self.mean, self.mean))

    def _frozen(self):
        """The scipy.stats distribution (made on first use: a Gaussian study never needs scipy)."""
        if self._scipy is None:
            import scipy.stats

            a, b = self.parent
            frozen = {
                "normal": lambda: scipy.stats.norm(a, b),
                "lognormal": lambda: scipy.stats.lognorm(b, scale=math.exp(a)),
                "uniform": lambda: scipy.stats.uniform(a, b - a),
                "truncnormal": lambda: scipy.stats.truncnorm(
                    (self.bounds[0] - a) / b, (self.bounds[1] - a) / b, loc=a, scale=b
                ),
            }[self.kind]()
            object.__setattr__(self, "_scipy", frozen)
        return self._scipy

    def from_normal(self, z) -> np.ndarray:
        """x = F^-1(Phi(z)) elementwise: the parameter values of standard-normal coordinates ``z`` (any
        shape, float64 result of that shape).  Normal: mean + std z; LogNormal: exp(mu + s z); Uniform and
        TruncatedNormal by their closed-form quantiles, from Phi(z) below the median and Phi(-z) above
        it (no loss of the upper tail to 1 - p rounding).

        Parameters
        ----------
        z : array_like, any shape
            Standard-normal coordinates.

        Returns
        -------
        ndarray, float64, the shape of ``z``
            The parameter values, inside :attr:`support`.
        """
        z = np.asarray(z, dtype=np.float64)
        if self.std == 0:
            return np.full(z.shape, self.mean)
        a, b = self.parent
        if self.kind == "normal":
            return self.mean + self.std * z
        if self.kind == "lognormal":
            return np.exp(a + b * z)
        import scipy.special

        if self.kind == "uniform":  # its quantile is affine: no need for scipy's (10x slower) ppf
            return np.where(z <= 0, a + (b - a) * scipy.special.ndtr(z), b - (b - a) * scipy.special.ndtr(-z))
        return self._truncated_quantile(z, scipy.special.ndtr, scipy.special.ndtri)

    def _absolute_bounds(self) -> tuple[float, float]:
        """The absolute bounds of a Uniform or TruncatedNormal (the kinds that use them)."""
        if self.bounds is None:
            raise ValueError(f"a {self.kind} distribution has no absolute bounds")
        return self.bounds

    def _truncated_quantile(self, z: np.ndarray, ndtr, ndtri) -> np.ndarray:
        """The truncated normal's quantile of Phi(z) in closed form (scipy's generic ``ppf`` costs about
        3 us a sample, as much as integrating the sample): the parent's quantile of p = Phi(lo) + Phi(z) D,
        D = Phi(hi) - Phi(lo) for the standardised bounds, or of the complement q = Phi(-hi) + Phi(-z) D
        where p > 1/2 (both probabilities formed without cancellation, so both tails keep their digits)."""
        mu, sd = self.parent
        lo, hi = ((c - mu) / sd for c in self._absolute_bounds())
        # D without cancellation: in the tail the bounds lie in
        mass = ndtr(hi) - ndtr(lo) if lo < 0 else ndtr(-lo) - ndtr(-hi)
        p = ndtr(lo) + ndtr(z) * mass
        q = ndtr(-hi) + ndtr(-z) * mass
        x = np.where(p <= 0.5, mu + sd * ndtri(np.minimum(p, 0.5)), mu - sd * ndtri(np.minimum(q, 0.5)))
        return np.clip(x, *self._absolute_bounds())

    def rule(self, q: int) -> tuple[np.ndarray, np.ndarray]:
        """(q,) nodes in x and (q,) weights summing to 1 of the q-point Gauss rule of the distribution.

        Exact for polynomials of degree 2q - 1 in the rule's variable: x for Normal (probabilists'
        Gauss-Hermite), Uniform (Gauss-Legendre) and TruncatedNormal (Gauss rule of its density, from a
        fine discretisation); log x for LogNormal (Gauss-Hermite in the underlying normal, mapped by exp).
        With zero spread every node is the mean.

        Parameters
        ----------
        q : int
            Number of nodes, 1 to :data:`Q_MAX`.

        Returns
        -------
        nodes : ndarray, shape (q,)
            Increasing, inside :attr:`support`.
        weights : ndarray, shape (q,)
            Positive, summing to 1.
        """
        q = validate.integer("q", q, 1, Q_MAX)
        if self.std == 0:
            return np.full(q, self.mean), np.full(q, 1.0 / q)
        a, b = self.parent
        if self.kind in ("normal", "lognormal"):
            x, w = gauss_hermite(q)
            return (self.mean + self.std * x if self.kind == "normal" else np.exp(a + b * x)), w.copy()
        if self.kind == "uniform":
            x, w = np.polynomial.legendre.leggauss(q)
            return 0.5 * (a + b) + 0.5 * (b - a) * x, w / w.sum()
        # truncated normal, standardised u = (x - mean) / std so the recurrence works on O(1) numbers
        mu_u, sigma_u = (a - self.mean) / self.std, b / self.std
        lo, hi = ((c - self.mean) / self.std for c in self._absolute_bounds())
        u, w = _density_grid(mu_u / sigma_u**2, -0.5 / sigma_u**2, lo, hi)
        nodes, weights = _gauss_rule(u, w, q)
        return np.clip(self.mean + self.std * nodes, *self._absolute_bounds()), weights

    def central_moments(self) -> tuple[float, float, float]:
        """(variance, third, fourth central moment), from scipy.stats."""
        if self.std == 0:
            return 0.0, 0.0, 0.0
        if self.kind == "normal":
            var = self.std**2
            return var, 0.0, 3.0 * var * var
        var, skew, kurt = (float(v) for v in self._frozen().stats(moments="vsk"))
        return var, skew * var**1.5, (kurt + 3.0) * var * var

    def cdf(self, x):
        """P(X <= x); a float for a scalar ``x``, else an array of its shape."""
        if self.std == 0:
            out = np.where(np.asarray(x, dtype=float) >= self.mean, 1.0, 0.0)
        else:
            out = self._frozen().cdf(x)
        return float(out) if np.ndim(out) == 0 else out

    def outside_probability(self, lo: float, hi: float) -> float:
        """P(X outside (lo, hi)); lo = -inf or hi = inf for a one-sided bound."""
        if self.std == 0:
            return 0.0 if lo < self.mean < hi else 1.0
        if self.kind == "normal":  # closed form: no scipy for the check every Gaussian study makes
            root2 = self.std * math.sqrt(2.0)
            below = 0.5 * math.erfc((self.mean - lo) / root2) if lo > -math.inf else 0.0
            above = 0.5 * math.erfc((hi - self.mean) / root2) if hi < math.inf else 0.0
            return below + above
        frozen = self._frozen()
        below = float(frozen.cdf(lo)) if lo > -math.inf else 0.0
        above = float(frozen.sf(hi)) if hi < math.inf else 0.0
        return below + above

    def to_dict(self) -> dict:
        """A plain JSON-able description: kind, cv (None when undefined), bounds, mean, std, parent."""
        return {
            "kind": self.kind,
            "cv": self.cv if math.isfinite(self.cv) else None,
            "bounds": list(self.bounds) if self.bounds is not None else None,
            "mean": self.mean,
            "std": self.std,
            "parent": list(self.parent),
        }


# --- correlation --------------------------------------------------------------------------------


def _entry(names: Sequence[str], i: int, j: int) -> str:
    return f"[{names[i]}, {names[j]}]"


def copula_factor(correlation, names: Sequence[str]) -> np.ndarray:
    """(d, d) lower Cholesky factor L of the copula's correlation matrix over ``names`` (d of them).

    ``correlation`` (array-like, d x d) must be real, finite, symmetric to 1e-12, with a unit diagonal
    and positive definite; otherwise ValueError naming `correlation`, the rule and the offending entry
    or eigenvalue.  Correlated standard normals are z = L e for independent standard normals e.

    Parameters
    ----------
    correlation : array_like, shape (d, d)
        Correlation matrix of the copula's standard normals, in the order of ``names``.
    names : sequence of str, length d
        The random parameters, used for the shape and in messages.

    Returns
    -------
    ndarray, shape (d, d)
        Lower-triangular L with L L^T = correlation.
    """
    names = [str(n) for n in names]
    d = len(names)
    shape_rule = f"`correlation` must be a {d} x {d} matrix over the random parameters {names}"
    if isinstance(correlation, (str, bytes)):
        raise ValueError(f"{shape_rule}, got {correlation!r}")
    try:
        raw = np.asarray(correlation)
    except (TypeError, ValueError):  # ragged nesting
        raise ValueError(f"{shape_rule}, got {correlation!r}") from None
    if raw.shape != (d, d):
        raise ValueError(f"{shape_rule}, got shape {raw.shape}")
    items = list(np.asarray(correlation, dtype=object).flat)  # the entries as given (asarray may convert)
    if raw.dtype.kind in "bc" or any(isinstance(v, (bool, np.bool_, complex, np.complexfloating)) for v in items):
        raise ValueError("`correlation` must be a matrix of real numbers, got a boolean or complex entry")
    if raw.dtype.kind not in "iuf":
        bad = next((v for v in items if not isinstance(v, numbers.Real)), None)
        raise ValueError(f"`correlation` must be a matrix of real numbers, got {validate.show(bad)}")
    c = raw.astype(float)
    for i, j in zip(*np.nonzero(~np.isfinite(c))):
        raise ValueError(f"`correlation` must be finite, got correlation{_entry(names, i, j)} = {float(c[i, j])!r}")
    for i in range(d):
        if abs(c[i, i] - 1.0) > _SYM_TOL:
            raise ValueError(
                f"`correlation` must have a unit diagonal, got correlation{_entry(names, i, i)} = {float(c[i, i])!r}"
            )
    for i, j in zip(*np.nonzero(np.abs(c - c.T) > _SYM_TOL)):
        raise ValueError(
            f"`correlation` must be symmetric (to {_SYM_TOL:g}), got correlation{_entry(names, i, j)} = "
            f"{float(c[i, j])!r} but correlation{_entry(names, j, i)} = {float(c[j, i])!r}"
        )
    smallest = float(np.linalg.eigvalsh(c)[0])
    if not smallest > _EIG_MIN:
        raise ValueError(
            f"`correlation` must be positive definite (smallest eigenvalue > {_EIG_MIN:g}), got smallest "
            f"eigenvalue {smallest:.6g}"
        )
    return np.linalg.cholesky(0.5 * (c + c.T))


def covariance(marginals: Sequence[Marginal], correlation=None) -> np.ndarray:
    """(d, d) Pearson covariance of the parameters under the Gaussian copula.

    Without ``correlation`` exactly diag(std^2).  With it, the diagonal is std^2 and each off-diagonal
    entry E[(X_i - E X_i)(X_j - E X_j)] is a 2-D Gauss-Hermite quadrature (64 x 64 points) of the
    bivariate normal with the copula correlation of (i, j) mapped through the two marginals.

    Parameters
    ----------
    marginals : sequence of Marginal, length d
    correlation : array_like, shape (d, d), optional
        The copula's correlation matrix (checked as by :func:`copula_factor`); None: independent.

    Returns
    -------
    ndarray, shape (d, d)
    """
    marginals = list(marginals)
    std = np.array([m.std for m in marginals], dtype=float)
    cov = np.diag(std**2)
    if correlation is None:
        return cov
    copula_factor(correlation, [m.name for m in marginals])  # validates
    c = np.asarray(correlation, dtype=float)
    x, w = gauss_hermite(_COV_Q)
    z1, z2 = (a.ravel() for a in np.meshgrid(x, x, indexing="ij"))
    w2 = np.outer(w, w).ravel()
    for i in range(len(marginals)):
        for j in range(i + 1, len(marginals)):
            rho = 0.5 * float(c[i, j] + c[j, i])
            if rho == 0 or std[i] == 0 or std[j] == 0:
                continue
            xi = marginals[i].from_normal(z1)
            xj = marginals[j].from_normal(rho * z1 + math.sqrt(1.0 - rho * rho) * z2)
            cov[i, j] = cov[j, i] = w2 @ ((xi - w2 @ xi) * (xj - w2 @ xj))
    return cov


# --- text form ----------------------------------------------------------------------------------


def parse(text: str) -> Distribution:
    """The distribution of a text form (the CLI's ``--dist NAME=FORM``): one of :data:`FORMS`, e.g.
    ``"lognormal:0.1"``, ``"uniform:0.09:0.11"`` or ``"truncnormal:0.1:0.05:0.2"`` (cv:low:high).
    Values are checked when the distribution is bound to its parameter.

    Parameters
    ----------
    text : str
        ``KIND:NUMBERS``, see :data:`FORMS`.

    Returns
    -------
    Distribution

    Raises
    ------
    ValueError
        For an unknown kind, a wrong number of fields or a field that is not a number, listing the
        accepted forms.
    """
    accepted = f"accepted forms: {', '.join(FORMS)}"
    if not isinstance(text, str):
        raise ValueError(f"a distribution must be text such as 'lognormal:0.1', got {validate.show(text)}; {accepted}")
    kind, *fields = text.strip().split(":")
    counts = {"normal": (1,), "lognormal": (1,), "uniform": (1, 2), "truncnormal": (3,)}
    if kind not in counts:
        raise ValueError(f"unknown distribution {kind!r} in {text!r} (kinds: {', '.join(KINDS)}); {accepted}")
    if len(fields) not in counts[kind]:
        raise ValueError(
            f"{kind} takes {' or '.join(map(str, counts[kind]))} number(s) after the kind, got "
            f"{len(fields)} in {text!r}; {accepted}"
        )
    values = []
    for f in fields:
        try:
            values.append(float(f))
        except ValueError:
            raise ValueError(f"{f!r} in {text!r} is not a number; {accepted}") from None
    if kind == "uniform" and len(values) == 2:
        return Uniform(low=values[0], high=values[1])
    return {"normal": Normal, "lognormal": LogNormal, "uniform": Uniform, "truncnormal": TruncatedNormal}[kind](*values)
