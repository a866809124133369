"""Figures (matplotlib, imported only when a figure is drawn).

The names of the former module ``polevault.plots`` (``save``, ``trajectory_figure`` ...) are in
:mod:`polevault.plots.figures`; here they are forwarded for one release, with a DeprecationWarning.
"""

from __future__ import annotations

_FORMER = ("save", "image_format", "image_formats", "trajectory_figure", "band_figure", "std_figure", "apex_figure")


def __getattr__(name: str):
    if name not in _FORMER:
        raise AttributeError(f"module 'polevault.plots' has no attribute {name!r}")
    import warnings

    from . import figures

    warnings.warn(
        f"polevault.plots.{name} moved to polevault.plots.figures.{name}: import it from there "
        "(the old path goes in the next release)",
        DeprecationWarning,
        stacklevel=2,
    )
    return getattr(figures, name)
