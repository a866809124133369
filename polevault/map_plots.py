"""Figures of a :class:`~polevault.takeoffmap.TakeoffMap` (matplotlib, imported when a figure is drawn)."""

from __future__ import annotations

import math

import numpy as np

from .plots import _pyplot

#: the paper's ideal takeoff (eps, theta0, vartheta0), marked on the maps
PAPER_POINT = (0.1, math.pi / 6, 0.432)


def takeoff_map_figure(tmap, *, mark_paper: bool = True):
    """Two panels over theta0 (degrees) x eps: contours of the required run-up speed vartheta0 and of
    the free-flight apex h; points without an ideal takeoff are crossed, the paper's point starred.

    A map with fewer than two points along an axis is drawn as points only (no contours).  Returns the figure.
    """
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), sharey=True)
    th, eps = np.degrees(np.asarray(tmap.theta0)), np.asarray(tmap.eps)
    T, E = np.meshgrid(th, eps)
    failed = np.asarray(tmap.status) != 0
    panels = (
        (tmap.vartheta0, r"required run-up speed $\vartheta_0$", "viridis"),
        (tmap.apex_height, "free-flight apex $h$ (over $R_0$)", "magma"),
    )
    for ax, (values, title, cmap) in zip(axes, panels):
        z = np.ma.masked_invalid(np.asarray(values, dtype=float))
        if len(th) > 1 and len(eps) > 1 and z.count() >= 4:
            # levels at quantiles of the values: the apex grows as 1/eps, so even levels would leave
            # most of the map in one band
            from matplotlib.colors import BoundaryNorm

            levels = np.unique(np.quantile(z.compressed(), np.linspace(0.0, 1.0, 13)).round(6))
            norm = BoundaryNorm(levels, 256) if len(levels) > 2 else None
            filled = ax.contourf(T, E, z, levels=levels if norm else 12, cmap=cmap, norm=norm)
            lines = ax.contour(T, E, z, levels=filled.levels[1:-1:2], colors="k", linewidths=0.5)
            ax.clabel(lines, fontsize=7, fmt="%.3g")
            fig.colorbar(filled, ax=ax, format="%.3g")
        else:
            ax.scatter(T[~failed], E[~failed], c=z[~failed], cmap=cmap)
        if failed.any():
            ax.plot(T[failed], E[failed], "x", color="0.35", ms=4, label=f"no ideal takeoff ({int(failed.sum())})")
        if mark_paper:
            e0, t0, v0 = PAPER_POINT
            ax.plot(math.degrees(t0), e0, "*", color="C3", ms=13, mec="w", label=rf"paper: $\vartheta_0$ = {v0}")
        ax.set_xlabel(r"plant angle $\theta_0$ (deg)")
        ax.set_title(title)
        ax.legend(fontsize=7, loc="upper right")
    axes[0].set_ylabel(r"static deflection $\varepsilon = m g / (k R_0)$")
    fig.tight_layout()
    return fig
