"""The heat-map figure of a sweep over two parameters (matplotlib, imported only when drawn)."""

from __future__ import annotations

import math

import numpy as np

from ..runtime import outputs, validate
from ..runtime.status import PointOutcome
from . import figures
from .figures import _pyplot

#: the grid names read as angles in radians (shown in degrees)
_ANGLES = ("theta0", "plant_angle")


def _label(name: str) -> str:
    """An axis label: the grid name as typed, a vaulter's quantity with its unit (angles in degrees)."""
    from ..design.sweeps import SI_AXES

    if name in _ANGLES:
        return f"{name.replace('_', ' ')} (deg)"
    return f"{name.replace('_', ' ')} ({SI_AXES[name]})" if name in SI_AXES else name


#: the name suffix of an SI column (``polevault.athlete.units.si_name``) and the unit it stands for, longest first
_SUFFIXES = (("_N_per_m", "N/m"), ("_per_s", "1/s"), ("_mps", "m/s"), ("_rad", "rad"), ("_m", "m"), ("_s", "s"))
#: the model's units of a sweep's columns, by the quantity they start with
_MODEL_UNITS = {"apex": "over $R_0$", "x": "over $R_0$", "y": "over $R_0$", "tau_f": r"in units of $\sqrt{m/k}$"}


def value_label(value: str) -> str:
    """A colorbar label for column ``value``: its words and unit ("apex_mean_m" -> "apex mean (m)",
    "stiffness_N_per_m" -> "stiffness (N/m)", "apex_std" -> "apex std (over $R_0$)")."""
    for suffix, unit in _SUFFIXES:
        if value.endswith(suffix):
            return f"{value[: -len(suffix)].replace('_', ' ')} ({unit})"
    base = value.rsplit("_", 1)[0] if value.endswith(("_mean", "_std")) else value
    model_unit = _MODEL_UNITS.get(base)
    return value.replace("_", " ") + (f" ({model_unit})" if model_unit else "")


def _shown(name: str, values: np.ndarray) -> np.ndarray:
    return np.degrees(values) if name in _ANGLES else values


def _edges(centres: np.ndarray) -> np.ndarray:
    """Cell edges halfway between sorted centres (a single centre gets a unit-free cell of +-5 %)."""
    if len(centres) == 1:
        half = 0.05 * abs(centres[0]) or 0.5
        return np.array([centres[0] - half, centres[0] + half])
    mid = 0.5 * (centres[1:] + centres[:-1])
    return np.concatenate([[2 * centres[0] - mid[0]], mid, [2 * centres[-1] - mid[-1]]])


def table(result, value: str, vaulter=None) -> tuple[str, str, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(x name, y name, x values, y values, value (ny, nx), failed (ny, nx)) of the two swept parameters;
    x is the first of them in the grid.  Values are sorted along each axis (a grid need not be).  With
    ``vaulter``, ``value`` may also be an SI column of ``result.si_table(vaulter)``."""
    swept = result.varying
    if len(swept) != 2:
        raise ValueError(
            f"a heat map needs exactly two swept parameters (with more than one value), got {len(swept)}: {list(swept)}"
        )
    rows, numeric = result.rows, result.numeric_columns
    if vaulter is not None:
        columns, si_rows = result.si_table(vaulter)
        numeric = tuple(dict.fromkeys((*(c for c in columns if c not in ("status", "reason")), *numeric)))
        rows = [{**r, **p} for r, p in zip(rows, si_rows)]
    validate.choice("value", value, numeric)
    xname, yname = swept
    xs, ys = np.unique(result.grid[xname]), np.unique(result.grid[yname])
    z = np.full((len(ys), len(xs)), math.nan)
    failed = np.zeros(z.shape, dtype=bool)
    for row in rows:
        i, j = np.searchsorted(ys, row[yname]), np.searchsorted(xs, row[xname])
        z[i, j] = row[value]
        failed[i, j] = row["status"] == PointOutcome.FAILED.value
    return xname, yname, xs, ys, z, failed


def heatmap_figure(result, value: str, vaulter=None):
    """Column ``value`` of a :class:`polevault.design.sweeps.SweepResult` over its two swept parameters: one cell
    per grid point, failed points crossed out (their reason is in the result's rows).  With ``vaulter``,
    ``value`` may be an SI column ("apex_mean_m"; see :func:`table`).  Returns the figure."""
    xname, yname, xs, ys, z, failed = table(result, value, vaulter)
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 5.0))
    xs_, ys_ = _shown(xname, xs), _shown(yname, ys)
    mesh = ax.pcolormesh(_edges(xs_), _edges(ys_), np.ma.masked_invalid(z), cmap="viridis", shading="flat")
    fig.colorbar(mesh, ax=ax, label=value_label(value))
    if failed.any():
        fy, fx = np.nonzero(failed)
        ax.plot(xs_[fx], ys_[fy], "x", color="C3", ms=9, mew=2, ls="none", label="failed")
        ax.legend(loc="upper right", fontsize=8)
    ax.set_xlabel(_label(xname))
    ax.set_ylabel(_label(yname))
    ax.set_title(f"{value_label(value)}: {result.method}, {result.mode} mode, {len(result.rows)} points")
    fig.tight_layout()
    return fig


def save_heatmap(result, value: str, path, *, stage: outputs.Stage | None = None, vaulter=None) -> None:
    """:func:`heatmap_figure` written to ``path`` (:meth:`~polevault.design.sweeps.SweepResult.heatmap`):
    the format and the target are checked before anything is drawn."""
    figures.image_format(path)
    outputs.check_regular(path, "path")  # before drawing
    figures.save(heatmap_figure(result, value, vaulter=vaulter), path, stage=stage)
