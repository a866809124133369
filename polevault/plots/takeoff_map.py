"""Figures and files of a :class:`~polevault.maps.takeoff_map.TakeoffMap` (matplotlib, imported when a figure is
drawn): the map's figure, and its JSON, CSV and figure written together."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..maps.takeoff_map import AXES, MESSAGES, VALUES
from ..model.parameters import PAPER
from ..runtime import outputs
from . import figures
from .figures import _pyplot

#: the paper's ideal takeoff (eps, theta0, vartheta0), marked on the maps
PAPER_POINT = (PAPER["eps"], PAPER["theta0"], 0.432)
#: filled contour bands of a panel (about: the levels are matplotlib's "nice" numbers)
BANDS = 12
#: a panel's bands end at this quantile of its values when the values above it span a long tail
TAIL_QUANTILE = 0.95


def _levels(z: np.ndarray) -> tuple[Sequence[float], str]:
    """Even band edges of a panel at "nice" values, and the colorbar's ``extend``.  Where the values have a
    long upper tail (the apex grows as 1/eps: a few soft-pole points reach ten times the rest), the bands
    end at the TAIL_QUANTILE quantile and the tail is one "more" band (``extend="max"``), so the even bands
    resolve the bulk of the map."""
    from matplotlib.ticker import MaxNLocator

    lo, hi = float(z.min()), float(z.max())
    top = float(np.quantile(z, TAIL_QUANTILE))
    tail = hi - top > 0.25 * (top - lo)
    levels = MaxNLocator(BANDS).tick_values(lo, top if tail else hi)
    return levels, "max" if tail and levels[-1] < hi else "neither"


def takeoff_map_figure(tmap, *, mark_paper: bool = True, vaulter=None):
    """Two panels over the plant angle (degrees) and the pole: contours of the required run-up speed and of
    the free-flight apex; points without an ideal takeoff are crossed, the paper's point starred.

    Without ``vaulter`` the axes are the model's (theta0, eps = m g / (k R0)) and the values nondimensional
    (vartheta0, h over R0).  With ``vaulter`` (an athlete's mass, pole_length, g: what
    :meth:`~polevault.maps.takeoff_map.TakeoffMap.to_physical` reads) the pole axis is its stiffness k in N/m, the
    speed in m/s and the apex in metres.  Bands are even steps (a long upper tail of the apex is one band
    above them, see :func:`_levels`); each colorbar is labelled with its quantity and unit.  A map with fewer than two points along an axis is drawn as
    points only (no contours).  Returns the figure.
    """
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), sharey=True)
    th = np.degrees(np.asarray(tmap.theta0))
    # a map computed in SI is drawn for its own athlete; one over eps and theta0 for the vaulter given
    nondimensional = vaulter is None and tmap.athlete is None
    if nondimensional:
        pole = np.asarray(tmap.eps)
        speed, apex = np.asarray(tmap.vartheta0, dtype=float), np.asarray(tmap.apex_height, dtype=float)
        panels = (
            (speed, r"required run-up speed $\vartheta_0$", r"$\vartheta_0 = V_0 / (R_0 \sqrt{k/m})$", "viridis"),
            (apex, "free-flight apex $h$ (over $R_0$)", "$h$ (over $R_0$)", "magma"),
        )
        pole_label = r"static deflection $\varepsilon = m g / (k R_0)$"
        paper = PAPER_POINT[0]
    else:
        si = tmap.to_physical(vaulter)  # None: the map's own athlete
        own = tmap.athlete if vaulter is None else {k: float(getattr(vaulter, k)) for k in ("mass", "pole_length", "g")}
        mass, r0, g = (float(own[k]) for k in ("mass", "pole_length", "g"))
        pole = np.asarray(si["stiffness_N_per_m"])
        panels = (
            (si["speed_mps"], "required run-up speed $V_0$ (m/s)", "run-up speed $V_0$ (m/s)", "viridis"),
            (si["apex_height_m"], "free-flight apex $h$ (m)", "apex $h$ (m)", "magma"),
        )
        pole_label = "pole stiffness $k$ (N/m)"
        paper = mass * g / (PAPER_POINT[0] * r0)
    T, P = np.meshgrid(th, pole)
    failed = np.asarray(tmap.status) != 0
    for ax, (values, title, bar, cmap) in zip(axes, panels):
        z = np.ma.masked_invalid(np.asarray(values, dtype=float))
        if len(th) > 1 and len(pole) > 1 and z.count() >= 4 and np.ptp(z.compressed()) > 0:
            levels, extend = _levels(z.compressed())
            filled = ax.contourf(T, P, z, levels=levels, cmap=cmap, extend=extend)
            lines = ax.contour(T, P, z, levels=levels[1:-1:2], colors="k", linewidths=0.5)
            ax.clabel(lines, fontsize=7, fmt="%.3g")
            fig.colorbar(filled, ax=ax, format="%.3g", label=bar)
        else:
            points = ax.scatter(T[~failed], P[~failed], c=z[~failed], cmap=cmap)
            fig.colorbar(points, ax=ax, format="%.3g", label=bar)
        if failed.any():
            ax.plot(T[failed], P[failed], "x", color="0.35", ms=4, label=f"no ideal takeoff ({int(failed.sum())})")
        inside = pole.min() <= paper <= pole.max() and th.min() <= 30.0 <= th.max()
        if mark_paper and (nondimensional or inside):
            e0, t0, v0 = PAPER_POINT
            what = rf"$\vartheta_0$ = {v0}" if nondimensional else rf"$\varepsilon$ = {e0:g}, k = {paper:.0f} N/m"
            ax.plot(math.degrees(t0), paper, "*", color="C3", ms=13, mec="w", label=f"paper: {what}")
        ax.set_xlabel(r"plant angle $\theta_0$ (deg)")
        ax.set_title(title)
        ax.legend(fontsize=7, loc="upper right")
    axes[0].set_ylabel(pole_label)
    if not nondimensional:
        fig.suptitle(f"ideal takeoffs of an athlete of {mass:g} kg, $R_0$ = {r0:g} m")
    fig.tight_layout()
    return fig


#: the files :func:`write_map` writes into its directory
FILES = ("takeoff_map.json", "takeoff_map.csv", "takeoff_map.png")
_CSV_COLUMNS = (*AXES, *VALUES, "status")


def write_map(tmap, directory, vaulter=None) -> list:
    """Write :data:`FILES` of a :class:`~polevault.maps.takeoff_map.TakeoffMap` (JSON of ``to_dict()``, one CSV row per point, the figure) into ``directory``:
    all of them or none (``outputs.staged``).  For a map computed in SI, or with a ``vaulter``
    (:meth:`TakeoffMap.to_physical`), the JSON gains ``physical`` and the CSV its unit-suffixed columns.
    Returns their paths."""
    import csv
    import json
    from pathlib import Path

    paths = outputs.check_files(directory, FILES, "directory")
    E, T = np.meshgrid(tmap.eps, tmap.theta0, indexing="ij")
    names, cols = list(_CSV_COLUMNS[:-1]), [E, T, *(getattr(tmap, name) for name in VALUES)]
    doc = tmap.to_dict()
    if vaulter is not None or tmap.athlete is not None:
        si = tmap.to_physical(vaulter)
        doc["physical"] = {k: np.asarray(v).tolist() for k, v in si.items() if k != "status"}
        k_grid = np.broadcast_to(si["stiffness_N_per_m"][:, None], E.shape)
        extra = {"stiffness_N_per_m": k_grid, "plant_angle_deg": np.degrees(T)}
        extra.update((k, si[k]) for k in ("speed_mps", "release_time_s", "apex_height_m", "spring_peak_height_m"))
        names += list(extra)
        cols += list(extra.values())
    cols.append(tmap.status)
    with outputs.staged() as stage:
        stage.write_text(paths[0], json.dumps(doc, indent=1))
        with stage.open(paths[1], newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow((*names, "status", "reason"))
            for *values, code in zip(*(np.ravel(c) for c in cols)):
                writer.writerow([repr(float(v)) for v in values] + [int(code), MESSAGES[int(code)]])
        figures.save(takeoff_map_figure(tmap, vaulter=vaulter), paths[2], stage=stage)
    return [Path(p) for p in paths]
