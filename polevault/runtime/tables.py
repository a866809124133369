"""pandas for the ``to_pandas()`` methods: an optional dependency, imported where used."""

from __future__ import annotations

from .extras import install_line

#: the command that installs the extra of ``to_pandas()`` (one that works as written where it is read)
INSTALL = install_line("tables")


def pandas(what: str):
    """The pandas module, or ``ImportError`` naming ``what`` needs it and the command that installs it."""
    try:
        import pandas as pd
    except ImportError:
        raise ImportError(f"{what} needs pandas: {INSTALL}") from None
    return pd


def span(a) -> str:
    """A short summary of an array for a repr: "101 values in [0, 6.3735]" (NaN left out of the range)."""
    import numpy as np

    a = np.asarray(a, dtype=float)
    finite = a[np.isfinite(a)]
    if finite.size == 0:
        return f"{a.size} values, none finite"
    shape = "x".join(map(str, a.shape)) if a.ndim > 1 else str(a.size)
    return f"{shape} values in [{finite.min():.6g}, {finite.max():.6g}]"
