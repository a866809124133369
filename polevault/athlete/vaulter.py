"""The athlete and the pole in SI units, and the nondimensional parameters they make.

The model is a point mass ``mass`` (kg) on a linear spring of stiffness ``stiffness`` (N/m) and free
length ``pole_length`` (m) that pivots in the box, arriving at ``speed`` (m/s) with the spring at
``plant_angle`` (rad) from the horizontal.  With ``omega = sqrt(k/m)``:

* ``eps = m g / (k R0)``: the pole's static deflection under the athlete's weight over its length;
* ``vartheta0 = V0 / (R0 omega)``: the run-up speed in units of the spring's speed;
* ``theta0``: the plant angle;

and the scales back to SI: length ``R0`` (m), time ``1/omega`` (s), speed ``R0 omega`` (m/s).  One of
speed, plant angle and stiffness may be None: :meth:`Vaulter.solve` fills it in so the takeoff is
ideal (x' = 0 at release), so ``stiffness=None`` answers "which pole suits this athlete".
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass, fields, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from ..model.integrate import IntegrationError
from ..model.takeoff import T_MAX
from ..runtime import validate
from .si import convert, si_name, to_si

if TYPE_CHECKING:
    from ..model.takeoff import Takeoff
    from ..model.trajectory import Trajectory

#: the three quantities of which one may be unknown, and the nondimensional parameter each one sets
UNKNOWNS = ("speed", "plant_angle", "stiffness")
#: SI unit of every field (what a pint quantity is converted to; also the suffix of SI result names)
UNITS = {"mass": "kg", "pole_length": "m", "speed": "m/s", "plant_angle": "rad", "stiffness": "N/m", "g": "m/s**2"}
#: pint spelling of each SI unit
_PINT_UNITS = {"kg": "kg", "m": "m", "m/s": "m/s", "rad": "radian", "N/m": "N/m", "m/s**2": "m/s**2"}

#: Outside these ranges a value is accepted with a RuntimeWarning naming the quantity (a typo in units is the
#: likely cause: 95 for 9.5 m/s, 5000 mm read as m).  Why the bounds (sources: docs/vaulters.md):
#: * speed: the fastest run-up on record is about 10 m/s (Bubka's best vaults, 9.9 m/s just before take-off,
#:   Petrov 2004, New Studies in Athletics 19(3):23); 11 m/s is beyond any vaulter carrying a pole.
#: * mass: world-class vaulters weigh about 48-90 kg (the lightest woman and heaviest man among the World
#:   Championship qualifiers of one season, Jalava's lists); 40-120 kg leaves a wide margin.
#: * pole_length (the spring's free length, about the grip height): poles are made from 3.05 m to 5.30 m, and
#:   elite men's poles are 5.00-5.20 m long (European Athletics); elite grips reach about 5.1 m, and about 2.5 m
#:   for a beginner is an estimate.
#: * stiffness: no published chord stiffness (N/m) of a vaulting pole was found; a linear chord spring that
#:   stores the run-up energy of an elite vault with a chord shortening of about a quarter of the pole has k of
#:   order 1-2 kN/m (the ideal takeoff of the "elite-men" preset needs about 1.7 kN/m); 300-6000 N/m leaves a
#:   factor of about four either side.  An estimate, not a measurement.
#: * plant_angle: the pole chord of real takeoffs is at about 28-33 degrees from the horizontal (derived from
#:   the take-off distance of 4.20-4.40 m and a 5 m grip, below); 15-50 degrees leaves a wide margin.
HUMAN_RANGE = {
    "speed": (0.0, 11.0),
    "mass": (40.0, 120.0),
    "pole_length": (2.0, 5.5),
    "stiffness": (300.0, 6000.0),
    "plant_angle": (math.radians(15.0), math.radians(50.0)),
}
#: relative difference above which a result's nondimensional parameters do not belong to a vaulter
CONSISTENCY_RTOL = 1e-6
#: |x'_f| (nondimensional) at which the stiffness search calls a takeoff ideal
STIFFNESS_TOL = 1e-12
#: points of the scan over eps that brackets the stiffness's ideal takeoffs (log-spaced over the search range)
STIFFNESS_SCAN = 25

#: Presets: published figures where a source was found, estimates (said so) where none was; the sources with
#: their addresses are listed in docs/vaulters.md.  For examples and the comparison with real vaults, not a fit.
#: ``stiffness`` is None: the ideal takeoff chooses the pole (no published chord stiffness was found).
#: pole_length is the spring's free length from the box to the mass, taken as the grip height (the point mass
#: sits at the top hand).  plant_angle is the chord angle at the plant, acos(take-off distance / grip) when the
#: top hand is above the take-off foot at a "free" take-off (the coaching model).
PRESETS = {
    "elite-men": dict(
        # measured (self-reported in the world lists): mean of the world top-20 men of the 2005 season
        # (5.75-6.00 m; range 68-86 kg), Jalava's lists compiled on the polevaultpower.com forum (2006)
        mass=78.9,
        # estimate, derived: elite men's poles are 5.00-5.20 m long (European Athletics), gripped below the top;
        # Kendricks and Morgunov cleared 6.00 m gripping below 4.90 m (stabhoch.ch); no measured mean grip found
        pole_length=5.0,
        # estimate within the published figures: "in excess of 9.5 m/s" over the last steps for elite men, and
        # Bubka's best vaults 9.5-9.9 m/s over the last four strides (Petrov 2004, New Stud. Athl. 19(3):23)
        speed=9.5,
        # derived: take-off 4.20-4.40 m from the back of the box for top vaulters (Petrov 2004), top hand above
        # the take-off foot: acos(4.30 / 5.0) = 30.7 deg (28.4-32.9 deg over that range)
        plant_angle=math.acos(4.30 / 5.0),
        stiffness=None,
    ),
    "elite-women": dict(
        # measured (self-reported): mean of the world top-20 women of the 2005 season (4.41-5.01 m; range
        # 51-67 kg), Jalava's lists compiled on the polevaultpower.com forum (2006)
        mass=59.25,
        # estimate, derived: elite women's poles are 4.30-4.50 m long (European Athletics), gripped below the top;
        # no measured mean grip found
        pole_length=4.25,
        # measured, rounded: "in excess of 8.2 m/s" over the last steps for elite women; Isinbayeva 8.28 m/s
        # (qualification, 2009 World Championships biomechanics report); McGinnis (ISBS 2008) evaluates his
        # women's height-velocity regression at 8.25 m/s
        speed=8.2,
        # estimate, no source for the women's take-off distance at this grip found: asin(2.2 / 4.25)
        plant_angle=math.radians(31.0),
        stiffness=None,
    ),
    "club-men": dict(
        # measured (self-reported): mean of the men ranked 201-220 in the world in 2005 (5.20-5.25 m; range
        # 62-89 kg), same compilation as "elite-men"
        mass=74.25,
        # estimate, derived from a coaching rule (the top hand >= 0.70 m below the cleared bar plus the 0.20 m box,
        # stabhoch.ch): about 4.5 m for a 5.20 m vaulter; no measured grip found
        pole_length=4.5,
        # measured: the competition run-up of the experienced vaulter of Linthorne & Weetman (2012), J. Sports Sci.
        # Med. 11:245
        speed=8.4,
        # estimate, no source found: the paper's pi/6, close to asin(2.25 / 4.5)
        plant_angle=math.radians(30.0),
        stiffness=None,
    ),
}


def _looks_like_quantity(value: object) -> bool:
    """A pint Quantity (duck-typed: pint is never imported here)."""
    return all(hasattr(value, a) for a in ("magnitude", "units", "to"))


def si_value(name: str, value: Any, unit: str) -> Any:
    """``value`` as a plain float in ``unit`` (a pint quantity is converted; None stays None)."""
    if value is None:
        return None
    if _looks_like_quantity(value):
        try:
            value = value.to(_PINT_UNITS[unit]).magnitude
        except Exception as err:  # pint's DimensionalityError, an undefined unit
            raise ValueError(f"`{name}` must be a quantity in {unit} (or a plain number in {unit}), got {value}: {err}")
    return validate.finite(name, value)


def _check(name: str, x: float) -> float:
    """Validation of one SI field: positive, and the plant angle strictly between flat and upright."""
    if name == "plant_angle":
        if not 0 < x < math.pi / 2:
            hint = f"; a plain number is radians: for degrees use math.radians({x!r})" if 0 < x <= 90 else ""
            raise ValueError(f"`plant_angle` must be in (0, pi/2) rad, got {x!r}{hint}")
        return x
    if x <= 0:
        raise ValueError(f"`{name}` must be > 0 ({UNITS[name]}), got {x!r}")
    return x


def _warn_range(name: str, x: float, stacklevel: int = 4) -> None:
    lo, hi = HUMAN_RANGE[name]
    if not lo <= x <= hi:
        shown = (
            f"[{math.degrees(lo):g}, {math.degrees(hi):g}] deg"
            if name == "plant_angle"
            else f"[{lo:g}, {hi:g}] {UNITS[name]}"
        )
        value = f"{math.degrees(x):.6g} deg" if name == "plant_angle" else f"{x:.6g} {UNITS[name]}"
        warnings.warn(
            f"`{name}` = {value} is outside the human range {shown}; check its units", RuntimeWarning, stacklevel
        )


#: the model parameters an athlete's SI values give, their formula, and the quantities they come from
_DERIVED = (
    ("eps", "eps = m g / (k R0)", ("mass", "g", "stiffness", "pole_length")),
    ("vartheta0", "vartheta0 = V0 / (R0 sqrt(k/m))", ("speed", "pole_length", "stiffness", "mass")),
    ("froude", "V0^2 / (g R0) = vartheta0^2 / eps", ("speed", "pole_length", "g")),
)
#: largest V0^2 / (g R0) = vartheta0^2 / eps for which a stiffness gives vartheta0 and eps in their domains
#: (vartheta0 <= 10, eps >= 0.001)
FROUDE_MAX = 10.0**2 / 1e-3


@dataclass(frozen=True)
class Vaulter:
    """An athlete on a pole, in SI units; at most one of speed, plant_angle, stiffness is None.

    Parameters
    ----------
    mass : float
        The athlete's mass (kg).
    pole_length : float
        The spring's free length R0 (m): from the pivot in the box to the mass (about the grip height).
    speed : float or None
        Run-up speed V0 at the plant (m/s).
    plant_angle : float or None
        Angle of the pole from the horizontal at the plant (rad, in (0, pi/2)).
    stiffness : float or None
        The pole's linear chord stiffness k (N/m).
    g : float
        Gravitational acceleration (m/s^2).

    Each may be a pint quantity (``80 * ureg.kg``, ``30 * ureg.deg``): it is converted to SI.  Values
    outside human ranges (:data:`HUMAN_RANGE`) warn (RuntimeWarning naming the quantity).
    """

    mass: float
    pole_length: float
    speed: float | None
    plant_angle: float | None
    stiffness: float | None
    g: float = 9.81

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(self, f.name, si_value(f.name, getattr(self, f.name), UNITS[f.name]))
        for f in fields(self):
            x = getattr(self, f.name)
            if x is None and f.name not in UNKNOWNS:
                raise ValueError(f"`{f.name}` must be given ({UNITS[f.name]}), got None")
            if x is not None:
                _check(f.name, x)
        missing = [n for n in UNKNOWNS if getattr(self, n) is None]
        if len(missing) > 1:
            raise ValueError(
                f"at most one of `speed`, `plant_angle`, `stiffness` may be None (the one the ideal takeoff "
                f"solves for), got None for {', '.join(f'`{n}`' for n in missing)}"
            )
        for name in HUMAN_RANGE:
            if getattr(self, name) is not None:
                _warn_range(name, getattr(self, name))
        self._check_model_domain(finite_only=True)

    def _check_model_domain(self, finite_only: bool = False) -> None:
        """The model's eps and vartheta0 of these SI values (those known) lie in its nominal domain, and a
        speed leaves some stiffness that does: ValueError naming the SI quantities otherwise (a stiffness of
        1e-308 N/m divided by zero, a speed of 1e308 m/s overflowed).  ``finite_only``: only that they are
        finite numbers (a Vaulter may lie outside the model until it is solved or simulated)."""
        from ..model.parameters import SPACE

        try:
            values = {"eps": self.eps, "vartheta0": self.vartheta0, "froude": self.froude}
        except (ArithmeticError, ValueError):  # an overflow or a division by an underflowed scale
            values = {"eps": math.inf if self.stiffness is not None else None, "vartheta0": None, "froude": math.inf}
        for name, formula, quantities in _DERIVED:
            x = values[name]
            if x is None or (finite_only and math.isfinite(x)):
                continue
            try:
                if name == "froude":
                    if not x <= FROUDE_MAX:
                        raise ValueError(f"V0^2 / (g R0) must be <= {FROUDE_MAX:g}, got {x:.6g}")
                else:
                    SPACE.check(name, x)
            except ValueError as err:
                raise ValueError(
                    f"{', '.join(f'`{q}`' for q in quantities)} ({self._known_text()}) give {formula} outside the "
                    f"model: {err}"
                ) from None

    # --- the unknown and the nondimensional parameters ---------------------------------------------
    @property
    def unknown(self) -> str | None:
        """The quantity that is None ("speed", "plant_angle" or "stiffness"), or None when complete."""
        return next((n for n in UNKNOWNS if getattr(self, n) is None), None)

    @property
    def froude(self) -> float | None:
        """V0^2 / (g R0) = vartheta0^2 / eps: independent of the stiffness (None without a speed)."""
        return None if self.speed is None else self.speed**2 / (self.g * self.pole_length)

    @property
    def eps(self) -> float | None:
        """m g / (k R0), the static deflection over the free length (None without a stiffness)."""
        return None if self.stiffness is None else self.mass * self.g / (self.stiffness * self.pole_length)

    @property
    def vartheta0(self) -> float | None:
        """V0 / (R0 sqrt(k/m)), the nondimensional run-up speed (None without speed or stiffness)."""
        s = self.speed_scale
        return None if s is None or self.speed is None else self.speed / s

    @property
    def theta0(self) -> float | None:
        """The plant angle (rad), the model's theta0."""
        return self.plant_angle

    # --- scales: nondimensional value * scale = SI value ------------------------------------------
    @property
    def length_scale(self) -> float:
        """R0 (m): x, y, r are in units of the pole's free length."""
        return self.pole_length

    @property
    def time_scale(self) -> float | None:
        """sqrt(m/k) (s): tau = t sqrt(k/m) (None without a stiffness)."""
        return None if self.stiffness is None else math.sqrt(self.mass / self.stiffness)

    @property
    def speed_scale(self) -> float | None:
        """R0 sqrt(k/m) (m/s): x', y' are in units of the spring's speed (None without a stiffness)."""
        t = self.time_scale
        return None if t is None else self.pole_length / t

    @property
    def energy_scale(self) -> float | None:
        """k R0^2 (J): the model's energy E is in these units (None without a stiffness)."""
        return None if self.stiffness is None else self.stiffness * self.pole_length**2

    # --- conversions -------------------------------------------------------------------------------
    @classmethod
    def from_nondimensional(
        cls,
        eps: float,
        vartheta0: float | None,
        theta0: float | None,
        *,
        mass: float,
        pole_length: float,
        g: float = 9.81,
    ) -> Vaulter:
        """The vaulter of (eps, vartheta0, theta0) with this mass and pole length: k = m g / (eps R0) and
        V0 = vartheta0 R0 sqrt(k/m).  One of vartheta0, theta0 may be None (that quantity stays unknown)."""
        from ..model.parameters import SPACE

        if vartheta0 is None and theta0 is None:
            raise ValueError(
                "at most one of `vartheta0`, `theta0` may be None (the one the ideal takeoff solves for: the "
                "speed or the plant angle), got None for both"
            )
        eps = SPACE.check("eps", eps)
        if vartheta0 is not None:
            vartheta0 = SPACE.check("vartheta0", vartheta0)
        if theta0 is not None:
            theta0 = SPACE.check("theta0", theta0)
        mass, pole_length, g = (
            si_value(n, v, UNITS[n]) for n, v in (("mass", mass), ("pole_length", pole_length), ("g", g))
        )
        for name, x in (("mass", mass), ("pole_length", pole_length), ("g", g)):
            if x is None:
                raise ValueError(f"`{name}` must be given ({UNITS[name]}), got None")
        for name, x in (("mass", mass), ("pole_length", pole_length), ("g", g)):
            _check(name, x)
        k = mass * g / (eps * pole_length)
        speed = None if vartheta0 is None else vartheta0 * pole_length * math.sqrt(k / mass)
        return cls(mass, pole_length, speed, theta0, k, g)

    def nondimensional(self) -> dict[str, float | None]:
        """The model's parameters by name (None for those the unknown leaves open)."""
        from ..model.parameters import SPACE

        return {name: getattr(self, name) for name in SPACE.names}

    def to_dict(self) -> dict:
        """The vaulter with SI names carrying the unit (``mass_kg``, ``stiffness_N_per_m``, ...)."""

        return {si_name(f.name, UNITS[f.name]): getattr(self, f.name) for f in fields(self)}

    # --- presets -----------------------------------------------------------------------------------
    @classmethod
    def preset(cls, name: str, **changes: Any) -> Vaulter:
        """A documented athlete (:data:`PRESETS`; published figures and marked estimates), with ``changes``
        overriding its fields (``Vaulter.preset("elite-men", speed=9.0)``)."""
        validate.choice("name", name, PRESETS)
        return cls(**{**PRESETS[name], **changes})

    @staticmethod
    def presets() -> tuple[str, ...]:
        """The names :meth:`preset` accepts."""
        return tuple(PRESETS)

    # --- the ideal takeoff -------------------------------------------------------------------------
    def solve(self) -> "Vaulter":
        """A complete Vaulter whose takeoff is ideal (x' = 0 at release), the unknown filled in (self when
        complete).  ValueError (naming the unknown) when no ideal takeoff exists or several do."""
        self._check_model_domain()
        unknown = self.unknown
        if unknown is None:
            return self
        if unknown == "stiffness":
            value = _solve_stiffness(self)
        else:
            from ..model.takeoff import solve_takeoff

            nd = "vartheta0" if unknown == "speed" else "theta0"
            try:
                tk = solve_takeoff(self.eps, self.theta0, unknown=nd, vartheta0=self.vartheta0)
            except ValueError as err:
                raise ValueError(f"no single ideal takeoff for `{unknown}` ({self._known_text()}): {err}") from err
            value = tk.vartheta0 * _known(self.speed_scale, "speed_scale") if unknown == "speed" else tk.theta0
        solved = _quiet_replace(self, **{unknown: value})
        _warn_range(unknown, value, stacklevel=3)
        return solved

    def takeoff(self, *, dt: float = 1e-3, t_max: float = T_MAX) -> Takeoff:
        """The :class:`~polevault.Takeoff` of the completed vaulter (nondimensional; ``.to_physical(self)``
        gives SI).  A complete vaulter must already be ideal: ValueError otherwise, naming the speed."""
        from ..model.takeoff import SEARCH_RANGE, solve_takeoff

        done = self.solve()
        eps, vartheta0, theta0 = done.model_parameters()
        lo, hi = SEARCH_RANGE["vartheta0"]
        start = vartheta0 if lo < vartheta0 < hi else None
        tk = solve_takeoff(eps, theta0, unknown="vartheta0", vartheta0=start, dt=dt, t_max=t_max)
        if abs(tk.vartheta0 - vartheta0) > CONSISTENCY_RTOL * vartheta0:
            ideal = tk.vartheta0 * _known(done.speed_scale, "speed_scale")
            raise ValueError(
                f"`speed` = {done.speed:.6g} m/s does not give an ideal takeoff (x' = 0 at release) with this pole "
                f"and plant angle ({done._known_text('speed')}): the ideal speed is {ideal:.6g} m/s; vault() "
                "(`polevault vault`) gives this athlete's own vault, or pass None for the quantity to solve for"
            )
        return tk

    def vault(self, *, dt: float = 1e-3, t_max: float = T_MAX) -> Vault:
        """This athlete's own vault: the release-mode trajectory of its speed, plant angle and pole, ideal
        or not (an unknown is solved first, as :meth:`solve`).

        Parameters
        ----------
        dt : float
            RK4 step (nondimensional, in units of sqrt(m/k)); the release is located inside its step.
        t_max : float
            Horizon (nondimensional) within which the release must happen.

        Returns
        -------
        Vault
            The release (time, position, velocity), the free-flight apex and the spring peak, nondimensional;
            ``.to_physical()`` gives them in SI.

        Raises
        ------
        NoRelease
            The mass never lets go of the pole (no upward crossing of r = 1 by ``t_max``, or the spring
            collapses): there is no release and no flight to report.
        """
        from ..model.parameters import SPACE
        from ..model.takeoff import release_state, spring_peak

        done = self.solve()
        eps, vartheta0, theta0 = done.model_parameters()
        t_max = validate.positive("t_max", t_max)
        dt = validate.dt(dt, t_max)
        p = SPACE.vector(eps=eps, vartheta0=vartheta0, theta0=theta0)
        try:
            tau, q = release_state(p, dt=dt, t_max=t_max)
        except IntegrationError as err:
            horizon = f"t_max = {t_max:.6g} ({t_max * _known(done.time_scale, 'time_scale'):.4g} s)"
            raise NoRelease(
                f"this athlete's vault has no release ({done._known_text()}; {horizon}): {err}", err.status
            ) from None
        from ..model import kernels

        out = np.empty(kernels.N_RELEASE)
        kernels.release_cartesian(tau, q, p, out)
        peak_t, peak_y = spring_peak(p, dt=dt, t_max=t_max)
        release = dict(zip(("x", "y", "xdot", "ydot"), map(float, q)))
        return Vault(
            vaulter=done,
            eps=eps,
            theta0=theta0,
            vartheta0=vartheta0,
            release_time=float(tau),
            release=release,
            apex_height=float(out[kernels.RELEASE_NAMES.index("apex")]),
            apex_time=float(tau + release["ydot"] / eps),
            spring_peak_height=float(peak_y),
            spring_peak_time=float(peak_t),
            outcome=_outcome(release["xdot"]),
            dt=dt,
            t_max=t_max,
            solved=self.unknown,
        )

    def model_parameters(self) -> tuple[float, float, float]:
        """(eps, vartheta0, theta0) of a complete vaulter (as :meth:`solve` returns it); ValueError naming the
        unknown otherwise."""
        return (
            _known(self.eps, "eps", self.unknown),
            _known(self.vartheta0, "vartheta0", self.unknown),
            _known(self.theta0, "theta0", self.unknown),
        )

    def _known_text(self, skip: str | None = None) -> str:
        shown = []
        for f in fields(self):
            x = getattr(self, f.name)
            if x is None or f.name == skip:
                continue
            shown.append(
                f"plant_angle={math.degrees(x):.6g} deg"
                if f.name == "plant_angle"
                else f"{f.name}={x:.6g} {UNITS[f.name]}"
            )
        return ", ".join(shown)


class NoRelease(IntegrationError):
    """A vault in which the mass never lets go of the pole (an :class:`~polevault.IntegrationError`;
    ``status``: the integration's status code)."""


#: what :attr:`Vault.outcome` may be: x' < 0 at release carries the mass on over the box (towards the bar),
#: x' > 0 sends it back towards the run-up, |x'| <= IDEAL_XDOT is the ideal takeoff
OUTCOMES = ("forward", "ideal", "falls back")
#: |x'_f| (nondimensional) up to which a vault's release counts as the ideal takeoff: the stiffness search's
#: tolerance is 1e-12 at its own step, and the RK4 and event-location error of another step is about 1e-10
IDEAL_XDOT = 1e-9


@dataclass(frozen=True)
class Vault:
    """One athlete's vault (:meth:`Vaulter.vault`), nondimensional; :meth:`to_physical` gives it in SI.

    Attributes
    ----------
    vaulter : Vaulter
        The complete athlete (an unknown it had is solved).
    eps, theta0, vartheta0 : float
        The model's parameters of that athlete.
    release_time : float
        tau_f, the first upward crossing of r = 1 (the spring back at its free length).
    release : dict
        x, y, x', y' at the release (x' = 0 is the ideal takeoff).
    apex_height, apex_time : float
        The vertex of the flight parabola, y_f + y'_f^2 / (2 eps) at tau_f + y'_f / eps (before the release
        when the mass falls at release, y'_f < 0).
    spring_peak_height, spring_peak_time : float
        The highest point of y if the mass stays on the spring.
    outcome : {"forward", "ideal", "falls back"}
        "falls back" when x' > 0 at release: the mass moves back towards the run-up (the vault fails);
        "forward" when x' < 0 (it moves on over the box); "ideal" when |x'| <= :data:`IDEAL_XDOT`.
    dt, t_max : float
        The RK4 step and the horizon.
    solved : str or None
        The quantity the ideal takeoff filled in ("speed", "plant_angle", "stiffness"; None: the athlete was
        complete).
    """

    vaulter: Vaulter
    eps: float
    theta0: float
    vartheta0: float
    release_time: float
    release: dict
    apex_height: float
    apex_time: float
    spring_peak_height: float
    spring_peak_time: float
    outcome: str
    dt: float
    t_max: float
    solved: str | None = None

    def to_dict(self) -> dict:
        """Plain Python (the vaulter under SI names, as :meth:`Vaulter.to_dict`)."""
        out = asdict(self)
        out["vaulter"] = self.vaulter.to_dict()
        return out

    def to_physical(self, vaulter: Vaulter | None = None) -> dict:
        """This vault in SI, names carrying the unit: the athlete, ``release_time_s``, ``release_x_m``,
        ``release_y_m``, ``release_xdot_mps``, ``release_ydot_mps``, ``release_speed_mps`` (|(x', y')|),
        ``apex_height_m``, ``apex_time_s``, ``spring_peak_height_m``, ``spring_peak_time_s``, ``outcome`` and
        the scales.  ``vaulter`` defaults to the vault's own; another athlete is refused (ValueError)."""
        v = matching_vaulter(
            self.vaulter if vaulter is None else vaulter, eps=self.eps, theta0=self.theta0, vartheta0=self.vartheta0
        )
        rel = self.release
        kinds = {"release_x": "length", "release_y": "length", "release_xdot": "speed", "release_ydot": "speed"}
        return {
            **v.to_dict(),
            "solved": self.solved,
            "release_time_s": to_si(self.release_time, "time", v),
            **convert({f"release_{k}": rel[k] for k in ("x", "y", "xdot", "ydot")}, v, kinds),
            "release_speed_mps": to_si(math.hypot(rel["xdot"], rel["ydot"]), "speed", v),
            "apex_height_m": to_si(self.apex_height, "length", v),
            "apex_time_s": to_si(self.apex_time, "time", v),
            "spring_peak_height_m": to_si(self.spring_peak_height, "length", v),
            "spring_peak_time_s": to_si(self.spring_peak_time, "time", v),
            "outcome": self.outcome,
            "time_scale_s": v.time_scale,
            "speed_scale_mps": v.speed_scale,
        }

    def trajectory(self, *, dt: float | None = None) -> Trajectory:
        """The release-mode :class:`~polevault.Trajectory` of this vault (pole phase, then the flight to the
        apex), at the vault's ``dt`` unless given."""
        from ..model.trajectory import simulate

        return simulate(
            self.eps, self.theta0, self.vartheta0, mode="release", dt=self.dt if dt is None else dt, t_max=self.t_max
        )


def _known(value: float | None, name: str, unknown: str | None = None) -> float:
    """``value`` of a quantity a complete vaulter has (None only while ``unknown`` is unknown)."""
    if value is None:
        raise ValueError(f"`{name}` is not known while `{unknown}` is unknown: solve() the vaulter first")
    return value


def _outcome(xdot: float) -> str:
    return "ideal" if abs(xdot) <= IDEAL_XDOT else "falls back" if xdot > 0 else "forward"


def _quiet_replace(v: Vaulter, **changes: Any) -> Vaulter:
    """``dataclasses.replace`` without the range warnings (the caller warns for what changed)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return replace(v, **changes)


def xdot_at_release(*, eps: float, theta0: float, vartheta0: float, dt: float = 1e-3) -> float:
    """x'_f, the horizontal velocity at release (nondimensional) of one vault."""
    from ..model.parameters import SPACE
    from ..model.takeoff import release

    return float(release(SPACE.vector(eps=eps, vartheta0=vartheta0, theta0=theta0), dt=dt).outcomes["xdot_f"])


def _solve_stiffness(v: Vaulter) -> float:
    """The k of the ideal takeoff at the given speed and plant angle.

    k enters both eps = m g/(k R0) and vartheta0 = V0/(R0 sqrt(k/m)), but vartheta0^2/eps = V0^2/(g R0) (the
    Froude number F) does not depend on it: the takeoff is a 1-D root of x'_f(eps, sqrt(F eps), theta0) in
    eps, bracketed by a log-spaced scan of the eps search range and refined by Brent's method.
    """
    import numpy as np
    from scipy.optimize import brentq

    from ..model import integrate
    from ..model.takeoff import SEARCH_RANGE

    froude, theta0 = _known(v.froude, "froude", "stiffness"), _known(v.plant_angle, "plant_angle", "stiffness")

    def f(eps: float) -> float:
        return xdot_at_release(eps=eps, theta0=theta0, vartheta0=math.sqrt(froude * eps))

    lo, hi = SEARCH_RANGE["eps"]
    grid = np.geomspace(lo * (1 + 1e-6), hi * (1 - 1e-6), STIFFNESS_SCAN)
    values = []
    for e in grid:
        try:
            values.append(f(float(e)))
        except integrate.IntegrationError:
            values.append(math.nan)
    roots: list[float] = []
    for (a, fa), (b, fb) in zip(zip(grid, values), zip(grid[1:], values[1:])):
        if math.isfinite(fa) and math.isfinite(fb) and (fa > 0) != (fb > 0):
            try:
                e = brentq(f, float(a), float(b), xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
            except integrate.IntegrationError:
                continue
            if abs(f(e)) <= STIFFNESS_TOL:  # else a jump of the release map, not a root
                roots.append(e)
    k_of = [v.mass * v.g / (e * v.pole_length) for e in roots]
    if not roots:
        k_lo, k_hi = (v.mass * v.g / (e * v.pole_length) for e in (hi, lo))
        raise ValueError(
            f"no ideal takeoff (x' = 0 at release) for `stiffness` in [{k_lo:.4g}, {k_hi:.4g}] N/m "
            f"({v._known_text()}): the horizontal velocity at release does not pass through zero; a faster run-up, "
            "a shorter grip or a steeper plant angle may have one"
        )
    if len(roots) > 1:
        raise ValueError(
            f"several ideal takeoffs for `stiffness`: {', '.join(f'{k:.6g}' for k in k_of)} N/m ({v._known_text()}); "
            "give the stiffness and solve for another quantity"
        )
    return k_of[0]


def checked_vaulter(vaulter: object, argument: str = "vaulter") -> Vaulter:
    """``vaulter`` if it is a :class:`~polevault.Vaulter`, else TypeError naming ``argument``, what it must be
    and what was received: the one check of every ``vaulter=`` (drivers, Study, ``to_physical``)."""
    if isinstance(vaulter, Vaulter):
        return vaulter
    shown = validate.show(vaulter)
    if len(shown) > 80:
        shown = shown[:77] + "..."
    hint = ""
    if isinstance(vaulter, str):
        hint = (
            f"; for the preset use polevault.Vaulter.preset({vaulter!r})"
            if vaulter in PRESETS
            else f"; the presets are {', '.join(PRESETS)} (polevault.Vaulter.preset(name))"
        )
    elif isinstance(vaulter, dict):
        hint = "; build it with polevault.Vaulter(**...)"
    raise TypeError(
        f"`{argument}` must be a polevault.Vaulter (e.g. polevault.Vaulter(mass=80, pole_length=5.0, speed=9.5, "
        f"plant_angle=math.radians(30), stiffness=None) or polevault.Vaulter.preset('elite-men')), "
        f"got {type(vaulter).__name__} {shown}{hint}"
    )


def matching_vaulter(vaulter: Vaulter, *, eps: float, theta0: float, vartheta0: float | None) -> Vaulter:
    """The complete vaulter of a result with these nondimensional parameters, for ``vaulter``'s athlete.

    Its mass, pole length and g are ``vaulter``'s; its stiffness, speed and plant angle are the result's.
    Those ``vaulter`` gives must agree with the result's (relative :data:`~polevault.athlete.vaulter.CONSISTENCY_RTOL`):
    ValueError naming the first that does not (a result converted with another athlete's scales is wrong).
    """
    checked_vaulter(vaulter)
    with warnings.catch_warnings():  # the vaulter itself has warned about its ranges already
        warnings.simplefilter("ignore", RuntimeWarning)
        full = Vaulter.from_nondimensional(
            eps, vartheta0, theta0, mass=vaulter.mass, pole_length=vaulter.pole_length, g=vaulter.g
        )
    for name in ("stiffness", "speed", "plant_angle"):
        given, own = getattr(vaulter, name), getattr(full, name)
        if given is not None and own is not None and not math.isclose(given, own, rel_tol=CONSISTENCY_RTOL):
            raise ValueError(
                f"`vaulter.{name}` = {given:.10g} {UNITS[name]} does not match the result's {own:.10g} {UNITS[name]} "
                f"(eps={eps:.6g}, vartheta0={vartheta0 if vartheta0 is None else f'{vartheta0:.6g}'}, "
                f"theta0={theta0:.6g}): convert with the vaulter the result was computed for"
            )
    # the vaulter's own values where it gives them (not their round trip), the result's for its unknown
    given = {n: getattr(vaulter, n) for n in ("stiffness", "speed", "plant_angle") if getattr(vaulter, n) is not None}
    return _quiet_replace(full, **given)
