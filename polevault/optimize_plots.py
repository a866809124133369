"""The figure of a robust takeoff optimisation: the objective along each design variable, optimum marked."""

from __future__ import annotations

import math

import numpy as np

from .plots import _pyplot

_LABELS = {"theta0": r"plant angle $\theta_0$ (deg)", "eps": r"$\varepsilon = m g / (k R_0)$"}  # others: the name


def profile_figure(optimum):
    """One panel per design variable: the method's objective along it through the optimum (the others at
    their optimum), the optimum, the Monte Carlo check (with 2 standard errors) and the zero-spread optimum.

    ``optimum`` is a :class:`polevault.optimize.Optimum` computed with ``profile_points`` > 0.
    """
    if not optimum.profiles:
        raise ValueError("`optimum` has no profiles: run optimize_takeoff with profile_points > 0")
    plt = _pyplot()
    names = list(optimum.design)
    fig, axes = plt.subplots(1, len(names), figsize=(5.2 * len(names), 4), squeeze=False)
    ylabel = (
        rf"$E[h] - {optimum.k:g}\,\mathrm{{std}}[h]$"
        if optimum.objective_name == "mean-kstd"
        else rf"$P(h > {optimum.height:g})$"
    )
    for ax, name in zip(axes[0], names):
        grid, values = optimum.profiles[name]
        show = (lambda v: np.degrees(v)) if name == "theta0" else (lambda v: v)
        ax.plot(show(grid), values, color="C0", lw=1.5, label=f"{optimum.method} objective")
        x = optimum.x[name]
        ax.plot([show(x)], [optimum.objective], "*", color="C3", ms=13, label=f"optimum {name} = {_text(name, x)}")
        if optimum.objective_mc is not None:
            ax.errorbar(
                [show(x)],
                [optimum.objective_mc],
                yerr=[2 * optimum.objective_mc_se],
                fmt="o",
                color="k",
                ms=4,
                capsize=3,
                label=f"Monte Carlo check (n = {optimum.n_mc}, 2 SE)",
            )
        d = optimum.deterministic_x[name]
        ax.axvline(show(d), color="0.5", ls="--", lw=1, label=f"zero-spread optimum {_text(name, d)}")
        ax.set_xlabel(_LABELS.get(name, name))
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"robust takeoff: {optimum.objective_name} by {optimum.method}")
    fig.tight_layout()
    return fig


def _text(name: str, value: float) -> str:
    return f"{math.degrees(value):.2f} deg" if name == "theta0" else f"{value:.4g}"
