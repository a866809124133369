"""Validation at the public boundary: messages name the parameter, the rule and the value received.

Numbers are shown as plain Python numbers (a numpy scalar is shown as its ``.item()``), booleans
and complex values are never accepted as numbers.  The model parameters' domains are in
:mod:`polevault.model.parameters` (``SPACE.check``).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable

import numpy as np


def show(value) -> str:
    """``repr`` of ``value`` with numpy scalars as plain Python numbers (never "np.float64(...)")."""
    if isinstance(value, np.generic):
        value = value.item()
    return repr(value)


def _is_bool(value) -> bool:
    return isinstance(value, (bool, np.bool_))


def finite(name: str, value) -> float:
    """A finite real number; bools, complex values and strings are rejected."""
    if _is_bool(value) or isinstance(value, (complex, np.complexfloating)) or not isinstance(value, numbers.Real):
        raise ValueError(f"`{name}` must be a real number, got {show(value)}")
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"`{name}` must be finite, got {x!r}")
    return x


def positive(name: str, value) -> float:
    """A finite number > 0 (a model parameter: ``parameters.SPACE.check``, which applies its domain)."""
    x = finite(name, value)
    if x <= 0:
        raise ValueError(f"`{name}` must be > 0, got {show(value)}")
    return x


def in_open(name: str, value, lo: float, hi: float, shown: str | None = None) -> float:
    x = finite(name, value)
    if not lo < x < hi:
        raise ValueError(f"`{name}` must be in {shown or f'({lo:g}, {hi:g})'}, got {show(value)}")
    return x


#: largest RK4 step accepted: the spring's period is 2 pi (nondimensional), and at dt = 0.1 RK4 is
#: already only ~1e-6 accurate; larger steps give plausible-looking nonsense (dt = 2 "solves" the
#: takeoff at vartheta0 = 0.386 instead of 0.432)
DT_MAX = 0.1
#: smallest RK4 step accepted: RK4's global error is ~1e-12 at dt = 1e-3 and ~dt^4 below, while the
#: rounding error accumulated over the 1/dt steps of a vault grows; below 1e-6 (3e7 steps to tau = 30)
#: a smaller step only makes the result slower and no more accurate
DT_MIN = 1e-6


#: most RK4 steps one horizon may hold: a vault releases by tau ~ 10, so a horizon of more steps only
#: delays the report of a vault that never releases (1e10 steps of one trajectory: some 20 minutes), and
#: beyond 2^63 steps the count overflows the kernels' integers
STEPS_MAX = 1e10


def dt(value, horizon: float | None = None, horizon_name: str = "t_max") -> float:
    x = positive("dt", value)
    if horizon is not None and not x < horizon:
        raise ValueError(f"`dt` must be smaller than the horizon {horizon:.6g}, got {show(value)}")
    if x > DT_MAX:
        raise ValueError(
            f"`dt` must be <= {DT_MAX} (the spring period is 2 pi; RK4 needs small steps), got {show(value)}"
        )
    if x < DT_MIN:
        raise ValueError(
            f"`dt` must be >= {DT_MIN:g} (smaller RK4 steps add rounding error, not accuracy), got {show(value)}"
        )
    if horizon is not None and horizon / x > STEPS_MAX:
        raise ValueError(
            f"`{horizon_name}` must be at most {STEPS_MAX:g} steps of `dt` = {x:g} (the release happens by "
            f"tau ~ 10), got {horizon:g} ({horizon / x:.3g} steps)"
        )
    return x


def integer(name: str, value, lo: int, hi: int | None = None) -> int:
    """An int (not a bool) in [lo, hi] (hi None: no upper bound)."""
    bounds = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
    if _is_bool(value) or not isinstance(value, (int, np.integer)) or value < lo or (hi is not None and value > hi):
        raise ValueError(f"`{name}` must be an integer {bounds}, got {show(value)}")
    return int(value)


def choice(name: str, value, allowed: Iterable[str]) -> str:
    allowed = tuple(allowed)
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"`{name}` must be one of {', '.join(map(repr, allowed))}, got {show(value)}")
    return value


def times(t) -> np.ndarray:
    """A copy of the output grid ``t`` as floats: non-empty, 1-D, real, finite, non-negative, strictly increasing."""
    what = "`t` must be a non-empty 1-D sequence of real times"
    if isinstance(t, (str, bytes)):
        raise ValueError(f"{what}, got {t!r}")
    try:
        raw = np.asarray(t)
    except (TypeError, ValueError):  # ragged nesting
        raise ValueError(f"{what}, got {t!r}") from None
    if raw.dtype.kind == "c":
        raise ValueError("`t` must be real times, got a complex value")
    items = raw.flat if isinstance(t, np.ndarray) else np.asarray(t, dtype=object).flat
    if raw.dtype.kind == "b" or any(isinstance(v, (bool, np.bool_)) for v in items):
        raise ValueError(f"{what}, got a boolean")
    if raw.dtype.kind not in "iuf":
        bad = next((v for v in raw.flat if not isinstance(v, numbers.Real)), None)
        raise ValueError(f"{what}, got {show(bad)}" if bad is not None else f"{what}, got {t!r}")
    arr = np.array(raw, dtype=float)  # a copy: a result must not share the caller's array
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"`t` must be a non-empty 1-D sequence of times, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("`t` must be finite, got a NaN or infinite time")
    if arr[0] < 0:
        raise ValueError(f"`t` must be non-negative, got t[0] = {float(arr[0])!r}")
    if arr.size > 1 and not np.all(np.diff(arr) > 0):
        k = int(np.argmax(np.diff(arr) <= 0))
        raise ValueError(
            f"`t` must be strictly increasing, got t[{k}] = {float(arr[k])!r} >= t[{k + 1}] = {float(arr[k + 1])!r}"
        )
    return arr
