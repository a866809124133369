"""The figure of a robust takeoff optimisation: the objective along each design variable, optimum marked."""

from __future__ import annotations

import math

import numpy as np

from ..model.parameters import SPACE
from .figures import _pyplot

#: a vaulter's design quantity (``optimize.SI_DESIGN``): (its SI name from ``optimize.si_design``, axis label,
#: legend format)
_SI = {
    "plant_angle": ("plant_angle_rad", "plant angle (deg)", "{:.2f} deg"),
    "stiffness": ("stiffness_N_per_m", "pole stiffness k (N/m)", "{:.0f} N/m"),
    "speed": ("speed_mps", "run-up speed (m/s)", "{:.3f} m/s"),
}


class _Axis:
    """How one design variable is shown: in the model's numbers, or in the vaulter's units (the plant angle in
    degrees, the stiffness in N/m, the speed in m/s, converted by :func:`polevault.design.optimize.si_design`)."""

    def __init__(self, name: str, vaulter=None):
        from ..design.optimize import SI_DESIGN

        self.name, self.vaulter = name, vaulter
        self.quantity = next((q for q, p in SI_DESIGN.items() if p == name), None)  # the vaulter's quantity

    def __call__(self, value):
        if np.ndim(value):
            return np.array([self(float(x)) for x in value])
        if self.vaulter is None:
            return math.degrees(value) if self.name == "theta0" else value
        from ..design.optimize import si_design

        shown = si_design({self.name: float(value)}, self.vaulter)[_SI[self._si_quantity()][0]]
        return math.degrees(shown) if self.quantity == "plant_angle" else shown

    def _si_quantity(self) -> str:
        """The vaulter's quantity this variable moves (shown in the vaulter's units)."""
        if self.quantity is None:
            raise ValueError(f"`{self.name}` is not a design quantity of a vaulter (those of optimize.SI_DESIGN)")
        return self.quantity

    @property
    def short(self) -> str:
        """The variable's name: the model's, or the vaulter's quantity (plant_angle, stiffness, speed)."""
        return self.name if self.vaulter is None else self._si_quantity()

    @property
    def label(self) -> str:
        return SPACE[self.name].label if self.vaulter is None else _SI[self._si_quantity()][1]

    def text(self, value: float) -> str:
        if self.vaulter is None:
            return _text(self.name, value)
        return _SI[self._si_quantity()][2].format(self(value))


def profile_figure(optimum, vaulter=None):
    """One panel per design variable: the method's objective along it through the optimum (the others at
    their optimum), the optimum, the Monte Carlo check (with 2 standard errors) and the zero-spread optimum.

    ``optimum`` is a :class:`polevault.design.optimize.Optimum` computed with ``profile_points`` > 0.  For an
    optimum computed with ``vaulter=`` (its own athlete, or ``vaulter`` that same athlete) or with a
    ``vaulter`` given, the design axes are in the athlete's units (plant angle in degrees, stiffness in N/m,
    speed in m/s) and a mean-kstd objective in metres.
    """
    if not optimum.profiles:
        raise ValueError("`optimum` has no profiles: run optimize_takeoff with profile_points > 0")
    if vaulter is not None or optimum.vaulter is not None:
        from ..athlete.units import athlete_nominal, result_vaulter

        vaulter, _ = athlete_nominal(result_vaulter(optimum.vaulter, vaulter))
    plt = _pyplot()
    names = list(optimum.design)
    fig, axes = plt.subplots(1, len(names), figsize=(5.2 * len(names), 4), squeeze=False)
    metres = vaulter is not None and optimum.objective_name == "mean-kstd"
    scale = float(vaulter.pole_length) if metres else 1.0  # h over R0 -> metres
    if optimum.objective_name == "mean-kstd":
        ylabel = rf"$E[h] - {optimum.k:g}\,\mathrm{{std}}[h]$" + (" (m)" if metres else "")
    elif vaulter is not None:
        ylabel = rf"$P(h > {optimum.height * float(vaulter.pole_length):g}$ m$)$"
    else:
        ylabel = rf"$P(h > {optimum.height:g})$"
    for ax, name in zip(axes[0], names):
        show = _Axis(name, vaulter)
        grid, values = optimum.profiles[name]
        ax.plot(show(grid), np.asarray(values) * scale, color="C0", lw=1.5, label=f"{optimum.method} objective")
        x = optimum.model_x[name]
        ax.plot(
            [show(x)],
            [optimum.objective * scale],
            "*",
            color="C3",
            ms=13,
            label=f"optimum {show.short} = {show.text(x)}",
        )
        if optimum.objective_mc is not None:
            ax.errorbar(
                [show(x)],
                [optimum.objective_mc * scale],
                yerr=[2 * optimum.objective_mc_se * scale],
                fmt="o",
                color="k",
                ms=4,
                capsize=3,
                label=f"Monte Carlo check (n = {optimum.n_mc}, 2 SE)",
            )
        d = optimum.model_deterministic_x[name]
        ax.axvline(show(d), color="0.5", ls="--", lw=1, label=f"zero-spread optimum {show.text(d)}")
        ax.set_xlabel(show.label)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"robust takeoff: {optimum.objective_name} by {optimum.method}")
    fig.tight_layout()
    return fig


def _text(name: str, value: float) -> str:
    return f"{math.degrees(value):.2f} deg" if name == "theta0" else f"{value:.4g}"
