"""Robust takeoff optimisation: the design (plant angle, pole) that maximises a robust measure of the apex.

The free-flight apex h of a vault with random parameters (a :class:`polevault.Study`) is maximised over
design variables, the nominal values of some parameters (``theta0``, ``eps``), within bounds:

* ``"mean-kstd"``: E[h] - k std[h] (a height the vaulter reaches in most jumps for k ~ 1-2);
* ``"clearance"``: P(h > height).

The run-up speed is the athlete's: ``vartheta0`` is held at its nominal value while the plant angle moves
(with ``vartheta0=None`` it is the ideal-takeoff speed of the nominal design, solved once), and follows a
moving ``eps`` at the athlete's fixed V0^2 / (g R0) = vartheta0^2 / eps (a stiffer pole makes the same run-up
slower in the spring's units), so a design other than the nominal one need not have an ideal takeoff.  The spread keeps its form as the design moves (a
relative ``sigma`` stays relative to the moving nominal value).

The methods: ``"pm1"`` (first-order perturbation: mean h0, variance g' C g with g = dh/dp and C the
parameters' covariance) gives the objective's exact gradient from the generated second-order release
sensitivities (d std / d design needs d g / d design); ``"pm2"`` (through :func:`polevault.perturbation`)
and ``"collocation"`` (tensor Gauss rule; its clearance by sampling the apex's polynomial chaos, as
:func:`polevault.clearance_probability`) take central finite differences, except the collocation
clearance, piecewise constant in the design under common draws, which takes Powell's derivative-free
search.  Every method starts from the best of the nominal design and a coarse scan of the bounds (the
objective can have several local maxima), then refines with L-BFGS-B (scipy, imported when used).  The
optimum is checked by Monte Carlo over the study's counter-based stream.
"""

from __future__ import annotations

import itertools
import math
import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..athlete import units
from ..athlete.vaulter import UNITS
from ..model import integrate, kernels, march, rk4
from ..model.parameters import SPACE
from ..model.takeoff import SEARCH_RANGE, T_MAX
from ..runtime import budget, validate
from ..uncertainty import clearance, ensemble
from ..uncertainty.study import CoreKeywords, SigmaKeyword, Study
from ..uncertainty.study_keywords import SIGMA, is_default, left_out, received, takes_study

if TYPE_CHECKING:
    from typing import Unpack  # Python 3.11 (type checkers only: the package runs on 3.10)

    from ..athlete.vaulter import Vaulter

OBJECTIVES = ("mean-kstd", "clearance")
METHODS = ("pm1", "pm2", "collocation")
#: scan points per design variable (before the local search), by the number of design variables
SCAN = {1: 9, 2: 7, 3: 5}
#: what the minimiser sees at a design with no feasible vault (no release, a spread outside the domain)
_INFEASIBLE = 1e3
_FD_STEP = 1e-5  # central differences, in the unit-scaled design (the bounds mapped onto [0, 1])
_APEX = kernels.RELEASE_NAMES.index("apex")


#: most points of a profile (each one objective evaluation per design variable)
PROFILE_MAX = 10_001
#: about where a sample releases (the paper's vault: tau_f = 3.32), for the Monte Carlo check's estimate
RELEASE_TIME = 3.5


@dataclass(frozen=True)
class Optimum:
    """The robust design and its check.

    Attributes
    ----------
    x : dict
        Design variable -> value at the optimum, in the terms of the question: with ``vaulter=`` the SI
        names and units of :meth:`to_physical` (``plant_angle_rad``, ``stiffness_N_per_m``, ``speed_mps``),
        else the model's (``theta0``, ``eps``, ``vartheta0``).  ``model_x`` is always the model's.
    objective : float
        The objective there by the method (E[h] - k std[h], or P(h > height)).
    objective_mc, objective_mc_se : float or None
        The same by Monte Carlo (``check_n`` samples; None when ``check_n`` = 0) and its standard error
        (delta method for mean - k std, binomial for the clearance).
    iterations : int
        Iterations of the local search.
    deterministic_x : dict
        The optimum at zero spread: the design of the highest nominal apex (the zero-spread limit of both
        objectives; a bar below it is then cleared with certainty).  Named as ``x`` (``model_deterministic_x``: the
        model's names).
    mean, std : float
        E[h] and std[h] at the optimum by the method.
    design, method, objective_name, k, height, bounds, evaluations, n_mc, n_failed_mc, elapsed_s
        The settings, the number of objective evaluations, the Monte Carlo samples and failures (failed
        samples are excluded from the moments and count as not clearing), and the wall time.
    profiles : dict
        Design variable -> (grid, objective) along that variable through the optimum, the others fixed
        (read-only arrays; empty unless ``profile_points`` was given), for the figure.
    vaulter : Vaulter or None
        The athlete of ``vaulter=`` (complete: its unknown solved), or None.
    model_x, model_deterministic_x : dict
        ``x`` and ``deterministic_x`` by the model's names and numbers (theta0, eps, vartheta0).

    Like every result, the other fields are in the model's names and units (``bounds`` and ``profiles``
    by theta0, eps, vartheta0; heights over R0) whatever units the question was asked in; the design itself
    answers in the question's names, whose unit suffixes say the units; :meth:`to_physical` answers
    everything in SI.
    """

    x: dict
    objective: float
    objective_mc: float | None
    objective_mc_se: float | None
    iterations: int
    deterministic_x: dict
    mean: float
    std: float
    design: tuple[str, ...]
    method: str
    objective_name: str
    k: float | None
    height: float | None
    bounds: dict
    evaluations: int
    n_mc: int
    n_failed_mc: int
    elapsed_s: float
    profiles: dict = field(default_factory=dict)
    vaulter: Vaulter | None = None
    model_x: dict = field(default_factory=dict)
    model_deterministic_x: dict = field(default_factory=dict)

    def to_physical(self, vaulter: Vaulter | None = None) -> dict:
        """The optimum in SI: the design and the zero-spread design as plant_angle_rad, stiffness_N_per_m,
        speed_mps (whichever moved), the apex mean and std and a mean-kstd objective in metres (a clearance
        objective is a probability).  For the athlete of ``vaulter=`` when ``vaulter`` is None; a ``vaulter``
        given must be that athlete (ValueError naming both); an optimum computed without one converts for
        any athlete (its mass, pole length and g, and its nominal speed, plant angle, stiffness for the
        parameters that did not move)."""
        from ..athlete.units import athlete_nominal, result_vaulter

        v, _ = athlete_nominal(result_vaulter(self.vaulter, vaulter))
        r0 = float(v.pole_length)
        out = {
            "x": si_design(self.model_x, v),
            "deterministic_x": si_design(self.model_deterministic_x, v),
            "apex_mean_m": self.mean * r0,
            "apex_std_m": self.std * r0,
            "height_m": None if self.height is None else self.height * r0,
        }
        if self.objective_name == "mean-kstd":
            out["objective_m"] = self.objective * r0
            out["objective_mc_m"] = None if self.objective_mc is None else self.objective_mc * r0
            out["objective_mc_se_m"] = None if self.objective_mc_se is None else self.objective_mc_se * r0
        else:
            out.update(objective=self.objective, objective_mc=self.objective_mc, objective_mc_se=self.objective_mc_se)
        return out

    def to_dict(self) -> dict:
        """The result as plain Python (for JSON)."""
        out = {name: getattr(self, name) for name in self.__dataclass_fields__ if name != "profiles"}
        out["vaulter"] = None if self.vaulter is None else self.vaulter.to_dict()
        out["design"] = list(self.design)
        out["bounds"] = {n: list(b) for n, b in self.bounds.items()}
        out["profiles"] = {n: {"grid": g.tolist(), "objective": f.tolist()} for n, (g, f) in self.profiles.items()}
        return out

    def to_model_dict(self) -> dict:
        """:meth:`to_dict` in the model's names throughout (``x`` and ``deterministic_x`` as ``model_x``...)."""
        out = self.to_dict()
        out["x"], out["deterministic_x"] = dict(self.model_x), dict(self.model_deterministic_x)
        return out


class OptimizeKeywords(CoreKeywords, SigmaKeyword, total=False):
    """The study keywords :func:`optimize_takeoff` takes in ``**study`` (all but ``t``, ``mode`` and its own
    ``vaulter``)."""


@takes_study(without=("t", "mode", "vaulter"))  # its vaulter asks the question in SI
def optimize_takeoff(
    *,
    design: Sequence[str] | str = ("theta0",),
    objective: str = "mean-kstd",
    k: float = 1.0,
    height: float | None = None,
    bounds: Mapping | None = None,
    method: str = "pm1",
    q: int = 5,
    n: int = 100_000,
    check_n: int = 100_000,
    seed: int = 0,
    profile_points: int = 0,
    vaulter: Vaulter | None = None,
    **study: Unpack[OptimizeKeywords],
) -> Optimum:
    """Maximise E[h] - k std[h] or P(h > height) of the free-flight apex h over the design variables.

    The study keywords (below) are those of every driver: the spread (``sigma`` or ``uncertain``,
    ``correlation``, ``random``; ``sigma`` is a spread here, not a Study), the nominal parameters and
    ``dt``.  The design starts from its nominal values (clipped to the bounds); ``vartheta0`` stays fixed
    (None: the ideal-takeoff speed of the nominal design).

    Parameters
    ----------
    design : str or sequence of str
        The design variables: nominal parameters that move (``"theta0"``, ``"eps"``, ``"vartheta0"``).
    objective : {"mean-kstd", "clearance"}
        ``"mean-kstd"`` with ``k`` (>= 0, default 1), or ``"clearance"`` with ``height`` (over the pole
        length R0, finite).
    bounds : mapping, optional
        Design variable -> (low, high), inside the parameter's domain; a variable left out searches the
        takeoff solver's range (``takeoff.SEARCH_RANGE``).
    method : {"pm1", "pm2", "collocation"}
        How the objective is estimated (see the module docstring); ``q`` collocation nodes per random
        parameter (2 to 20) and ``n`` draws of its surrogate for the clearance.
    check_n : int
        Monte Carlo samples of the check at the optimum (0: no check), with ``seed``.
    profile_points : int
        Points of the objective profile along each design variable (0: none; else >= 3).
    vaulter : Vaulter, optional
        Ask in SI: ``design`` then names the vaulter's quantities ``"plant_angle"`` (rad), ``"stiffness"``
        (N/m) or ``"speed"`` (m/s; not together with stiffness, whose speed scale it is), ``bounds`` are in
        those units, ``height`` is in metres, and the nominal parameters are the vaulter's (one unknown
        is solved first; no eps/theta0/vartheta0 beside it).  A moving stiffness keeps the athlete's
        speed.  The result keeps the athlete; it is in the model's names and units as every result, and
        ``Optimum.to_physical()`` gives the answer in SI.

    Warns
    -----
    RuntimeWarning
        The optimum lies on a bound of a design variable (named, with the bound, in SI with ``vaulter``):
        the best design may lie beyond it.

    Returns
    -------
    Optimum

    Raises
    ------
    ValueError
        A bad argument, naming it; ``bounds`` in which no design has a feasible vault.
    """
    keywords = received(optimize_takeoff, study)
    from scipy import optimize as so

    start_time = time.perf_counter()
    if vaulter is not None:
        given = dict(eps=keywords["eps"], theta0=keywords["theta0"], vartheta0=keywords["vartheta0"])
        vaulter, design, bounds, height, nominal = si_question(vaulter, design, bounds, height, given)
        keywords.update({name: nominal[name] for name in given})
    problem = Problem.build(
        design=design,
        objective=objective,
        k=k,
        height=height,
        bounds=bounds,
        method=method,
        q=q,
        n=n,
        seed=seed,
        **keywords,
    )
    check_n = validate.integer("check_n", check_n, 0)
    profile_points = validate.integer("profile_points", profile_points, 0, PROFILE_MAX)
    if 0 < profile_points < 3:
        raise ValueError(f"`profile_points` must be 0 or >= 3, got {profile_points}")
    if check_n:  # the check runs after the optimisation: its duration is told before that starts
        steps = math.ceil(RELEASE_TIME / problem.dt)
        seconds = check_n * steps * budget.NS_PER_SAMPLE_STEP * 1e-9 / ensemble.default_threads()
        budget.warn_duration(seconds, f"the Monte Carlo check of {check_n} samples (`check_n`)", lower="`check_n`")
    starts = problem.starts()
    u_best, nit = problem.maximise(so, starts["robust"], problem.minus_objective, problem.gradient_kind)
    u_det, _ = problem.maximise(so, starts["apex"], problem.minus_apex, "exact")
    value, mean, std = problem.value(problem.x_of(u_best))
    obj_mc = se_mc = None
    n_failed = 0
    x_best = problem.x_of(u_best)
    _warn_on_bound(problem, u_best, vaulter)
    if check_n:
        obj_mc, se_mc, n_failed = problem.monte_carlo(x_best, check_n)
    profiles = problem.profiles(u_best, profile_points) if profile_points else {}
    model_x, model_det = problem.named(x_best), problem.named(problem.x_of(u_det))
    return Optimum(
        x=model_x if vaulter is None else si_design(model_x, vaulter),
        objective=float(value),
        objective_mc=obj_mc,
        objective_mc_se=se_mc,
        iterations=int(nit),
        deterministic_x=model_det if vaulter is None else si_design(model_det, vaulter),
        mean=float(mean),
        std=float(std),
        design=problem.design,
        method=problem.method,
        objective_name=problem.objective,
        k=problem.k if problem.objective == "mean-kstd" else None,
        height=problem.height,
        bounds={n: (float(lo), float(hi)) for n, lo, hi in zip(problem.design, problem.lo, problem.hi)},
        evaluations=problem.evaluations,
        n_mc=check_n,
        n_failed_mc=n_failed,
        elapsed_s=time.perf_counter() - start_time,
        profiles=profiles,
        vaulter=vaulter,
        model_x=model_x,
        model_deterministic_x=model_det,
    )


#: how close to a bound (in the unit-scaled design, the bounds mapped onto [0, 1]) an optimum lies on it
ON_BOUND = 1e-6


def _warn_on_bound(problem: Problem, u: np.ndarray, vaulter) -> None:
    """RuntimeWarning for each design variable whose optimum lies on a bound, naming it and the bound (in
    the question's units: SI with a vaulter)."""
    for j, name in enumerate(problem.design):
        side = "low" if u[j] <= ON_BOUND else "high" if u[j] >= 1.0 - ON_BOUND else None
        if side is None:
            continue
        lo, hi = float(problem.lo[j]), float(problem.hi[j])
        if vaulter is None:
            shown, bound, pair = name, f"{lo if side == 'low' else hi:.6g}", f"({lo:.6g}, {hi:.6g})"
        else:
            si_name = next(si for si, nd in SI_DESIGN.items() if nd == name)
            ends = sorted(si_design({name: e}, vaulter)[units.si_name(si_name, UNITS[si_name])] for e in (lo, hi))
            at = si_design({name: lo if side == "low" else hi}, vaulter)[units.si_name(si_name, UNITS[si_name])]
            unit = UNITS[si_name]
            shown, bound, pair = si_name, f"{at:.6g} {unit}", f"({ends[0]:.6g}, {ends[1]:.6g}) {unit}"
            side = "low" if math.isclose(at, ends[0]) else "high"
        warnings.warn(
            f"the optimum of `{shown}` lies on its {side} bound {bound} (`bounds` {pair}): the best design may "
            "lie beyond it; widen `bounds` to search further",
            RuntimeWarning,
            stacklevel=3,
        )


#: the vaulter's design quantities (SI) and the nondimensional parameter each one moves
SI_DESIGN = {"plant_angle": "theta0", "stiffness": "eps", "speed": "vartheta0"}


def si_question(vaulter, design, bounds, height, nominal_given: dict):
    """(design, bounds, height, nominal parameters) of an SI question in the model's numbers.

    eps = m g / (k R0) falls as the stiffness k rises, so stiffness bounds (k_lo, k_hi) become eps bounds
    (m g / (k_hi R0), m g / (k_lo R0)); a speed V is vartheta0 = V / (R0 sqrt(k / m)) at the vaulter's
    stiffness; a height in metres is height / R0."""
    given = [name for name, value in nominal_given.items() if not is_default(value)]
    if given:
        raise ValueError(
            f"give `vaulter` or `{given[0]}`, not both (the vaulter fixes the nominal parameters), "
            f"got {given[0]}={validate.show(nominal_given[given[0]])}"
        )
    v, nominal = units.athlete_nominal(vaulter)
    names = (design,) if isinstance(design, str) else tuple(design)
    for name in names:
        validate.choice("design", name, tuple(SI_DESIGN))
    if {"speed", "stiffness"} <= set(names):
        raise ValueError("`design` cannot move both speed and stiffness (the speed's scale is the stiffness)")
    r0, m, g, k = (float(x) for x in (v.pole_length, v.mass, v.g, v.stiffness))
    si_bounds = {} if bounds is None else bounds
    if not isinstance(si_bounds, Mapping):
        raise ValueError(f"`bounds` must map design variables to (low, high), got {validate.show(si_bounds)}")
    out = {}
    for name, pair in si_bounds.items():
        if name not in names:
            raise ValueError(f"`bounds` names {name!r}, which is not a design variable (design: {list(names)})")
        a, b = _pair(name, pair, f" in {UNITS[name]}")
        a, b = (validate.positive(f"bounds[{name!r}]", x) for x in (a, b))
        if not a < b:
            raise ValueError(f"`bounds[{name!r}]` must have low < high, got ({a!r}, {b!r})")
        if name == "stiffness":
            out["eps"] = (m * g / (b * r0), m * g / (a * r0))
        elif name == "speed":
            out["vartheta0"] = (a / (r0 * math.sqrt(k / m)), b / (r0 * math.sqrt(k / m)))
        else:
            out["theta0"] = (a, b)
    nd_height = None if height is None else validate.finite("height", height) / r0
    return v, tuple(SI_DESIGN[name] for name in names), out, nd_height, nominal


def _pair(name: str, pair, unit: str = "") -> tuple:
    """(low, high) of ``bounds[name]``: ValueError naming the key, the rule and the value otherwise."""
    if isinstance(pair, (str, bytes, Mapping)) or not hasattr(pair, "__len__") or len(pair) != 2:
        raise ValueError(f"`bounds[{name!r}]` must be a pair (low, high){unit}, got {validate.show(pair)}")
    return tuple(pair)


def si_design(x: dict, vaulter) -> dict:
    """Nondimensional design values (theta0, eps, vartheta0) as the vaulter's SI quantities: the athlete of
    those values (``Vaulter.from_nondimensional``, the vaulter's own for the parameters not in ``x``)."""
    from ..athlete.vaulter import Vaulter

    nominal = {name: getattr(vaulter, name) for name in SPACE.names}
    with warnings.catch_warnings():  # a design at its bound may leave the human ranges: the caller reports it
        warnings.simplefilter("ignore", RuntimeWarning)
        v = Vaulter.from_nondimensional(
            **{**nominal, **x}, mass=vaulter.mass, pole_length=vaulter.pole_length, g=vaulter.g
        )
    names = {"theta0": ("plant_angle_rad", v.plant_angle), "eps": ("stiffness_N_per_m", v.stiffness)}
    names["vartheta0"] = ("speed_mps", v.speed)
    return dict(names[name] for name in x)


def _design(design) -> tuple[str, ...]:
    if isinstance(design, str):
        design = (design,)
    try:
        design = tuple(design)
    except TypeError:
        raise ValueError(
            f"`design` must be a parameter name or a sequence of them, got {validate.show(design)}"
        ) from None
    if not design:
        raise ValueError("`design` must name at least one parameter, got ()")
    for name in design:
        validate.choice("design", name, SPACE.names)
    if len(set(design)) != len(design):
        raise ValueError(f"`design` must not repeat a parameter, got {design!r}")
    return design


def _bounds(bounds, design: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    bounds = {} if bounds is None else bounds
    if not isinstance(bounds, Mapping):
        raise ValueError(f"`bounds` must map design variables to (low, high), got {validate.show(bounds)}")
    unknown = [name for name in bounds if name not in design]
    if unknown:
        raise ValueError(f"`bounds` names {unknown[0]!r}, which is not a design variable (design: {list(design)})")
    lo, hi = [], []
    for name in design:
        a, b = _pair(name, bounds.get(name, SEARCH_RANGE[name]))
        a, b = validate.finite(f"bounds[{name!r}]", a), validate.finite(f"bounds[{name!r}]", b)
        if not a < b:
            raise ValueError(f"`bounds[{name!r}]` must have low < high, got ({a!r}, {b!r})")
        for end in (a, b):
            if not SPACE[name].in_nominal(end):
                raise ValueError(f"`bounds[{name!r}]` must lie in {SPACE[name].nominal_shown}, got ({a!r}, {b!r})")
        lo.append(a)
        hi.append(b)
    return np.array(lo), np.array(hi)


def apex_derivatives(p: np.ndarray, dt: float) -> tuple[float, np.ndarray, np.ndarray]:
    """(h, dh/dp (n_param,), d2h/dp2 (n_param, n_param)) of the free-flight apex at parameters ``p``, from
    the second-order augmented system integrated to the release and the generated event sensitivities
    (the moving release time included).  Raises ``IntegrationError`` when the vault does not release."""
    p = np.array(p, dtype=float)
    z0 = np.empty(kernels.N_SENS2)
    kernels.initial_sens2(p, z0)
    status, _, tau, event, _ = march.march(rk4.SENS2, z0, p, march.uniform_segments(T_MAX, dt), True)
    integrate.raise_for_status(status, tau, SPACE.where(p))
    out = np.empty(kernels.N_RELEASE * (1 + kernels.N_PARAM + kernels.N_PAIR))
    kernels.release_sens2(tau, event, p, out)
    n = kernels.N_RELEASE
    first = out[n : n + kernels.N_PARAM * n].reshape(kernels.N_PARAM, n)[:, _APEX]
    pairs = out[n + kernels.N_PARAM * n :].reshape(kernels.N_PAIR, n)[:, _APEX]
    hess = np.empty((kernels.N_PARAM, kernels.N_PARAM))
    for m, (i, j) in enumerate(kernels.PAIRS):
        hess[i, j] = hess[j, i] = pairs[m]
    return float(out[_APEX]), first, hess


class _Infeasible(ValueError):
    """No feasible vault at a design (no release, or a spread the study refuses)."""


@dataclass
class Problem:
    """The objective over the unit-scaled design u in [0, 1]^d (x = lo + u (hi - lo))."""

    design: tuple[str, ...]
    objective: str
    k: float
    height: float | None
    method: str
    q: int
    n: int
    seed: int
    spread: dict  # the study keywords of the spread (sigma or uncertain, correlation, random)
    random: tuple[str, ...]  # the random parameters
    p0: np.ndarray  # nominal parameters (vartheta0 solved when it was None)
    dt: float
    lo: np.ndarray
    hi: np.ndarray
    evaluations: int = 0

    @classmethod
    def build(cls, *, design, objective, k, height, bounds, method, q, n, seed, **study):
        """The problem of :func:`optimize_takeoff`'s arguments: ``study`` its study keywords."""
        design = _design(design)
        validate.choice("objective", objective, OBJECTIVES)
        validate.choice("method", method, METHODS)
        k = validate.finite("k", k)
        if k < 0:
            raise ValueError(f"`k` must be >= 0, got {k!r}")
        if objective == "clearance":
            if height is None:
                raise ValueError('`height` must be given with objective="clearance" (the bar, over R0)')
            height = validate.finite("height", height)
        elif height is not None:
            raise ValueError('`height` is for objective="clearance"; "mean-kstd" takes `k`')
        q = validate.integer("q", q, 2, 20)
        n = validate.integer("n", n, 1)
        seed = validate.integer("seed", seed, 0)
        lo, hi = _bounds(bounds, design)
        # the spread stays with the problem (each design's Study); the nominal vault and dt are the design's
        fixed = (*SPACE.names, "dt")
        spread = {key: v for key, v in study.items() if key not in fixed and not left_out(v)}
        nominal = {key: v for key, v in study.items() if key in fixed and not is_default(v)}
        base = clearance.release_study(**spread, **nominal)  # validates the study once
        p0 = np.array(base.p0)
        return cls(design, objective, k, height, method, q, n, seed, spread, base.random, p0, base.dt, lo, hi)

    # --- the design ---------------------------------------------------------------------------------
    def x_of(self, u) -> np.ndarray:
        return self.lo + np.clip(np.asarray(u, dtype=float), 0.0, 1.0) * (self.hi - self.lo)

    def named(self, x) -> dict:
        return {name: float(v) for name, v in zip(self.design, x)}

    @property
    def _same_speed(self) -> bool:
        """A moving eps keeps the athlete's run-up speed: vartheta0 follows at a fixed V0^2 / (g R0)."""
        return "eps" in self.design and "vartheta0" not in self.design

    def params(self, x) -> np.ndarray:
        p = self.p0.copy()
        for name, v in zip(self.design, x):
            p[SPACE.index(name)] = v
        if self._same_speed:  # vartheta0^2 / eps = V0^2 / (g R0), the athlete's, independent of the pole
            e, v = SPACE.index("eps"), SPACE.index("vartheta0")
            p[v] = self.p0[v] * math.sqrt(p[e] / self.p0[e])
        return p

    def jacobian(self, x) -> np.ndarray:
        """d p / d x (n_param, d): the design's own slots, and vartheta0's dependence on a moving eps."""
        p = self.params(x)
        jac = np.zeros((len(SPACE), len(self.design)))
        for j, name in enumerate(self.design):
            jac[SPACE.index(name), j] = 1.0
        if self._same_speed:
            e, v = SPACE.index("eps"), SPACE.index("vartheta0")
            jac[v, self.design.index("eps")] = p[v] / (2.0 * p[e])
        return jac

    def study(self, x) -> Study:
        p: dict[str, Any] = SPACE.by_name(self.params(x))
        sigma = self.spread.get("sigma", SIGMA)
        rest = {key: v for key, v in self.spread.items() if key != "sigma"}
        try:
            return Study(sigma, **rest, **p, t=[0.0], mode="release", dt=self.dt)
        except ValueError as err:
            raise _Infeasible(str(err)) from None

    # --- the objective ------------------------------------------------------------------------------
    @property
    def gradient_kind(self) -> str:
        if self.method == "pm1":
            return "exact"
        return "none" if self.method == "collocation" and self.objective == "clearance" else "fd"

    @property
    def bar(self) -> float:
        """The height the clearance objective asks about (``build`` requires it there)."""
        if self.height is None:
            raise ValueError("the clearance objective needs a `height`")
        return self.height

    def _score(self, mean: float, std: float) -> float:
        if self.objective == "mean-kstd":
            return mean - self.k * std
        return clearance.normal_exceedance(self.bar, mean, std)

    def value(self, x) -> tuple[float, float, float]:
        """(objective, E[h], std[h]) at design x by the method; raises _Infeasible."""
        self.evaluations += 1
        st = self.study(x)
        try:
            if self.method == "pm1":
                h, g, _ = apex_derivatives(st.p0, st.dt)
                mean, std = h, math.sqrt(max(float(g @ st.covariance @ g), 0.0))
            elif self.method == "pm2":
                from ..uncertainty.perturbation import perturbation

                release = perturbation(st, order=2).release
                assert release is not None  # release mode
                mean, std = release["apex"]
            else:
                return self._collocation(st)
        except (integrate.IntegrationError, ValueError) as err:
            raise _Infeasible(str(err)) from None
        return self._score(mean, std), mean, std

    def _collocation(self, st) -> tuple[float, float, float]:
        # the surrogate's mean and variance are the rule's (its constant and discrete Parseval)
        sur = clearance.apex_surrogate(st, self.q)
        mean = sur.constant
        std = 0.0 if sur.pce is None else math.sqrt(float(np.sum(sur.pce.coefficients[1:, 0] ** 2)))
        if self.objective == "mean-kstd":
            return mean - self.k * std, mean, std
        p, *_ = clearance.surrogate_exceedance(sur, self.bar, self.n, self.seed)
        return p, mean, std

    def pm1_gradient(self, x) -> tuple[float, np.ndarray]:
        """(objective, d objective / dx) by PM1: d mean = g_j, d var = 2 g' C H_j + g' dC_j g."""
        self.evaluations += 1
        st = self.study(x)
        try:
            h, g, hess = apex_derivatives(st.p0, st.dt)
        except integrate.IntegrationError as err:
            raise _Infeasible(str(err)) from None
        cov = np.array(st.covariance)
        var = float(g @ cov @ g)
        std = math.sqrt(max(var, 0.0))
        jac = self.jacobian(x)
        grad_mean = g @ jac
        grad_var = np.empty(len(self.design))
        for j in range(len(self.design)):
            grad_var[j] = 2.0 * g @ cov @ (hess @ jac[:, j]) + g @ self._dcov(x, j, jac) @ g
        grad_std = grad_var / (2.0 * std) if std > 0 else np.zeros_like(grad_var)
        if self.objective == "mean-kstd":
            return h - self.k * std, grad_mean - self.k * grad_std
        if std == 0:
            return clearance.normal_exceedance(self.bar, h, std), np.zeros_like(grad_mean)
        z = (h - self.bar) / std
        density = math.exp(-0.5 * z * z) / math.sqrt(2 * math.pi)
        return clearance.normal_exceedance(self.bar, h, std), density * (grad_mean / std - z * grad_std / std)

    def _dcov(self, x, j: int, jac: np.ndarray) -> np.ndarray:
        """d covariance / d x_j (zero unless x_j moves a random parameter): central differences of the
        studies' covariances, exact for a spread whose variance is quadratic in the nominal value."""
        if not any(jac[SPACE.index(name), j] for name in self.random):
            return np.zeros((len(SPACE), len(SPACE)))
        step = 1e-6 * max(abs(x[j]), 1e-3)
        up, down = np.array(x, dtype=float), np.array(x, dtype=float)
        up[j] += step
        down[j] -= step
        return (np.array(self.study(up).covariance) - np.array(self.study(down).covariance)) / (2 * step)

    def minus_objective(self, u, want_gradient: bool = False):
        """-objective (and its gradient in u) for the minimiser; the infeasible get a constant penalty."""
        x = self.x_of(u)
        try:
            if not want_gradient:
                return -self.value(x)[0]
            f, g = self.pm1_gradient(x)
        except _Infeasible:
            return _INFEASIBLE if not want_gradient else (_INFEASIBLE, np.zeros(len(u)))
        return -f, -g * (self.hi - self.lo)

    def minus_apex(self, u, want_gradient: bool = False):
        """-h at zero spread (and its gradient in u), from the first-order release sensitivities."""
        from ..model.takeoff import release

        self.evaluations += 1
        try:
            rel = release(self.params(self.x_of(u)), dt=self.dt)
        except integrate.IntegrationError:
            return _INFEASIBLE if not want_gradient else (_INFEASIBLE, np.zeros(len(u)))
        h = rel.outcomes["apex"]
        if not want_gradient:
            return -h
        g = rel.gradient[_APEX] @ self.jacobian(self.x_of(u))
        return -h, -g * (self.hi - self.lo)

    # --- the search ---------------------------------------------------------------------------------
    def starts(self) -> dict:
        """The best start of the robust objective and of the nominal apex: the nominal design (clipped to the
        bounds) or the best point of a coarse scan; ``ValueError`` naming ``bounds`` when none is feasible."""
        d = len(self.design)
        nominal = np.array([self.p0[SPACE.index(name)] for name in self.design])
        u0 = np.clip((nominal - self.lo) / (self.hi - self.lo), 0.0, 1.0)
        axis = np.linspace(0.0, 1.0, SCAN.get(d, 4))
        points = [u0] + [np.array(c) for c in itertools.product(axis, repeat=d)]
        robust = [self.minus_objective(u) for u in points]
        apex = [self.minus_apex(u) for u in points]
        if min(robust) >= _INFEASIBLE:
            shown = ", ".join(f"{n}: ({lo:.6g}, {hi:.6g})" for n, lo, hi in zip(self.design, self.lo, self.hi))
            raise ValueError(
                f"`bounds` contain no design with a feasible vault (none of {len(points)} designs scanned over "
                f"{shown} releases within the spread); widen or move them"
            )
        return {"robust": points[int(np.argmin(robust))], "apex": points[int(np.argmin(apex))]}

    def maximise(self, so, u0: np.ndarray, minus, kind: str) -> tuple[np.ndarray, int]:
        """The local search from u0 in [0, 1]^d: (u at the optimum, iterations)."""
        box = [(0.0, 1.0)] * len(u0)
        if kind == "none":
            res = so.minimize(lambda u: minus(u), u0, method="Powell", bounds=box, options={"xtol": 1e-4})
        else:
            fun = (lambda u: minus(u, True)) if kind == "exact" else (lambda u: self._fd(minus, u))
            res = so.minimize(fun, u0, jac=True, method="L-BFGS-B", bounds=box, options={"ftol": 1e-12, "gtol": 1e-9})
        u = np.clip(res.x, 0.0, 1.0)
        if minus(u) > minus(u0):  # the search never leaves the start worse off
            u = u0
        return u, int(getattr(res, "nit", 0))

    def _fd(self, minus, u) -> tuple[float, np.ndarray]:
        f = minus(u)
        g = np.zeros(len(u))
        for j in range(len(u)):
            up, down = np.array(u, dtype=float), np.array(u, dtype=float)
            h = _FD_STEP
            up[j], down[j] = min(1.0, u[j] + h), max(0.0, u[j] - h)
            g[j] = (minus(up) - minus(down)) / (up[j] - down[j])
        return f, g

    # --- the check and the profiles -----------------------------------------------------------------
    def monte_carlo(self, x, n: int) -> tuple[float, float, int]:
        """(objective, its standard error, failed samples) by Monte Carlo at design x."""
        st = self.study(x)
        if self.objective == "clearance":
            p, se, *_rest, failed = clearance.mc_exceedance(st, self.bar, n, self.seed)
            return float(p), float(se), int(failed)
        shift = 0.0
        sums = np.zeros(5)  # count, then sums of d, d^2, d^3, d^4 with d = h - shift
        failed = 0
        for apex, bad in clearance.apex_chunks(st, n, self.seed):
            if sums[0] == 0 and len(apex):
                shift = float(apex[0])
            d = apex - shift
            d2 = d * d  # elementwise, not BLAS (whose idle threads spin against the caller)
            sums += [len(d), d.sum(), d2.sum(), (d2 * d).sum(), (d2 * d2).sum()]
            failed += bad
        c = sums[0]
        if c < 2:
            raise ValueError(f"the Monte Carlo check at the optimum kept {int(c)} of {n} samples; raise `check_n`")
        m1 = sums[1] / c
        mu2 = sums[2] / c - m1**2
        mu3 = sums[3] / c - 3 * m1 * sums[2] / c + 2 * m1**3
        mu4 = sums[4] / c - 4 * m1 * sums[3] / c + 6 * m1**2 * sums[2] / c - 3 * m1**4
        var = mu2 * c / (c - 1)
        std = math.sqrt(max(var, 0.0))
        # delta method: Var(mean) = mu2/n, Var(std) ~ (mu4 - mu2^2)/(4 mu2 n), Cov ~ mu3/(2 std n)
        v = mu2 / c
        if std > 0:
            v += self.k**2 * (mu4 - mu2**2) / (4 * mu2 * c) - self.k * mu3 / (std * c)
        return float(shift + m1 - self.k * std), float(math.sqrt(max(v, 0.0))), int(failed)

    def profiles(self, u_best: np.ndarray, points: int) -> dict:
        """Design variable -> (grid, objective) through the optimum along that variable (NaN where infeasible)."""
        out = {}
        for j, name in enumerate(self.design):
            grid = np.linspace(0.0, 1.0, points)
            values = np.empty(points)
            for i, s in enumerate(grid):
                u = np.array(u_best, dtype=float)
                u[j] = s
                f = self.minus_objective(u)
                values[i] = math.nan if f >= _INFEASIBLE else -f
            x = self.lo[j] + grid * (self.hi[j] - self.lo[j])
            x.flags.writeable = False
            values.flags.writeable = False
            out[name] = (x, values)
        return out
