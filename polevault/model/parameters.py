"""The model's parameter space: names and order from the generated metadata, domains and defaults here.

The order of the parameters (their slots in ``p``) is the generated ``kernels.PARAM_NAMES``; jitted code
indexes ``p`` positionally, Python code asks :data:`SPACE` by name (``SPACE.index("eps")``,
``SPACE.column(params, "eps")``, ``SPACE.vector(eps=0.1, ...)``).  Each parameter has

* a nominal domain: where a nominal value is accepted at the public API (:meth:`Parameter.check`);
* a sampling domain: where a drawn sample is integrated (:meth:`ParameterSpace.valid_mask`); wider than
  the nominal domain where the nominal bound is about cost, not about the model;
* a default nominal value (None: solved by the ideal takeoff) and a short description.

A parameter added to ``derive/model.py`` needs its entry in :data:`_SPEC`; importing this module
raises until it has one.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from ..runtime.validate import finite, show
from . import kernels


@dataclass(frozen=True)
class Parameter:
    """One model parameter: its slot, domains, default and meaning."""

    name: str
    index: int  # slot in p (kernels.PARAM_NAMES)
    description: str
    nominal: tuple[float, float, bool, bool]  # (lo, hi, lo_closed, hi_closed) of a nominal value
    nominal_shown: str  # the nominal domain as messages show it
    sample: tuple[float, float]  # open interval where a sample is integrated
    sample_shown: str
    default: float | None  # None: the ideal takeoff solves it
    positive: bool = True  # a value <= 0 is reported as "must be > 0" before the domain
    label: str = ""  # a figure's axis label (matplotlib mathtext); angles are drawn in degrees

    def in_nominal(self, x: float) -> bool:
        lo, hi, lo_closed, hi_closed = self.nominal
        return (lo <= x if lo_closed else lo < x) and (x <= hi if hi_closed else x < hi)

    def check(self, value) -> float:
        """``value`` as a float in the nominal domain; ValueError naming the parameter otherwise."""
        x = finite(self.name, value)
        if self.positive and x <= 0:
            raise ValueError(f"`{self.name}` must be > 0, got {show(value)}")
        if not self.in_nominal(x):
            raise ValueError(f"`{self.name}` must be in {self.nominal_shown}, got {show(value)}")
        return x

    def in_sample(self, values: np.ndarray) -> np.ndarray:
        """Mask of the values inside the sampling domain (an open interval; NaN is outside)."""
        lo, hi = self.sample
        return (values > lo) & (values < hi)


#: per parameter: description, nominal domain (lo, hi, lo_closed, hi_closed, shown), sampling domain
#: (lo, hi, shown), default, and whether a value <= 0 is reported as such.  Why the bounds:
#: * eps = m g / (k R0) is the static deflection over the free length: eps >= 1 means the mass's own
#:   weight would compress the spring beyond its length (the pole folds onto the pivot).  Below 1e-3 the
#:   flight to the apex lasts y'_f / eps > 1000 spring periods per unit of y'_f, so the trajectory grid
#:   grows as 1/eps (eps = 1e-12 asks for 1e15 steps) while the vault itself tends to that of a rigid
#:   pole; real vaults have eps ~ 0.05-0.3 (the paper: 0.1) and the inverse takeoff searches (0.005, 0.6).
#:   A sample is integrated on a fixed grid, so its domain is the model's, (0, 1).
#: * vartheta0 = V0 / (R0 sqrt(k/m)) is the run-up speed in units of the spring's speed: above 10 the
#:   run-up energy vartheta0^2 / 2 is 100 times the most the spring can store (1/2 at r = 0), so the
#:   mass swings over the pivot instead of vaulting, and one RK4 step of 1e-3 turns the spring by more
#:   than a hundredth of a radian; the paper's speed is 0.432 and the takeoff search range is (0.05, 3).
#: * theta0 is the plant angle of the pole (rad) from the horizontal, strictly between flat and upright.
_SPEC: dict[str, dict[str, Any]] = {
    "eps": dict(
        description="static deflection m g / (k R0) of the pole over its free length",
        nominal=(1e-3, 1.0, True, False, "[0.001, 1)"),
        sample=(0.0, 1.0, "(0, 1)"),
        default=0.1,
        label=r"$\varepsilon = m g / (k R_0)$",
    ),
    "vartheta0": dict(
        description="run-up speed V0 / (R0 sqrt(k/m)) in units of the spring's speed",
        nominal=(0.0, 10.0, False, True, "(0, 10]"),
        sample=(0.0, math.inf, "(0, inf)"),
        default=None,
        label=r"run-up speed $\vartheta_0 = V_0 / (R_0 \sqrt{k/m})$",
    ),
    "theta0": dict(
        description="plant angle of the pole from the horizontal (rad)",
        nominal=(0.0, math.pi / 2, False, False, "(0, pi/2) rad"),
        sample=(0.0, math.pi / 2, "(0, pi/2)"),
        default=math.pi / 6,
        positive=False,
        label=r"plant angle $\theta_0$ (deg)",
    ),
}


class ParameterSpace(Mapping[str, Parameter]):
    """The parameters in their slot order; a read-only mapping name -> :class:`Parameter`."""

    def __init__(self, names: Sequence[str], spec: Mapping[str, dict[str, Any]]) -> None:
        missing = [n for n in names if n not in spec]
        if missing:
            raise RuntimeError(
                f"the generated parameters {missing} have no entry in polevault.model.parameters._SPEC "
                "(domain, default, description): add one"
            )
        params = []
        for i, name in enumerate(names):
            s = spec[name]
            *nominal, nominal_shown = s["nominal"]
            *sample, sample_shown = s["sample"]
            params.append(
                Parameter(
                    name,
                    i,
                    s["description"],
                    tuple(nominal),
                    nominal_shown,
                    tuple(sample),
                    sample_shown,
                    s["default"],
                    s.get("positive", True),
                    s.get("label", name),
                )
            )
        self._params = {p.name: p for p in params}
        self.names = tuple(names)

    def __getitem__(self, name: str) -> Parameter:
        return self._params[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __len__(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        """Slot of ``name`` in p."""
        return self._params[name].index

    def check(self, name: str, value) -> float:
        """``value`` validated against the nominal domain of ``name``."""
        return self._params[name].check(value)

    def vector(self, values: Mapping[str, float] | None = None, **named: float) -> np.ndarray:
        """p as a float64 array in slot order from values by name (every parameter must be given)."""
        given = dict(values or {}, **named)
        unknown = set(given) - set(self.names)
        missing = [n for n in self.names if n not in given]
        if unknown or missing:
            raise ValueError(
                f"parameters must be exactly {list(self.names)}: unknown {sorted(unknown)}, missing {missing}"
            )
        return np.array([float(given[n]) for n in self.names])

    def by_name(self, p: Sequence[float] | np.ndarray) -> dict[str, float]:
        """name -> float of one parameter vector p (the inverse of :meth:`vector`; not ``values()``: this is a
        mapping name -> :class:`Parameter`)."""
        return {n: float(p[i]) for i, n in enumerate(self.names)}

    def column(self, params: np.ndarray, name: str) -> np.ndarray:
        """The values of ``name`` in parameter rows ``params`` (..., n_param)."""
        return params[..., self._params[name].index]

    def where(self, p) -> str:
        """ "eps=0.1, vartheta0=0.432, theta0=0.524": one parameter vector in messages."""
        return ", ".join(f"{n}={float(p[i]):.6g}" for i, n in enumerate(self.names))

    def valid_mask(self, params: np.ndarray) -> np.ndarray:
        """Rows of ``params`` (m, n_param) inside every parameter's sampling domain."""
        mask = np.ones(params.shape[0], dtype=bool)
        for p in self._params.values():
            mask &= p.in_sample(params[:, p.index])
        return mask


#: the model's parameter space, in the order of the generated kernels
SPACE = ParameterSpace(kernels.PARAM_NAMES, _SPEC)
#: the paper's nominal vault (Table 1): the defaults of the parameters that have one (eps 0.1, theta0 pi/6;
#: vartheta0 is solved by the ideal takeoff, 0.432)
PAPER = MappingProxyType({name: p.default for name, p in SPACE.items() if p.default is not None})
