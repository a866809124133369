"""Validation at the public boundary: messages name the parameter, the rule and the value received."""
from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np


def finite(name: str, value) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"`{name}` must be a real number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"`{name}` must be finite, got {x!r}")
    return x


def positive(name: str, value) -> float:
    x = finite(name, value)
    if x <= 0:
        raise ValueError(f"`{name}` must be > 0, got {value!r}")
    return x


def in_open(name: str, value, lo: float, hi: float, shown: str | None = None) -> float:
    x = finite(name, value)
    if not lo < x < hi:
        raise ValueError(f"`{name}` must be in {shown or f'({lo}, {hi})'}, got {value!r}")
    return x


def theta0(value) -> float:
    return in_open("theta0", value, 0.0, math.pi / 2, "(0, pi/2) rad")


#: largest RK4 step accepted: the spring's period is 2 pi (nondimensional), and at dt = 0.1 RK4 is
#: already only ~1e-6 accurate; larger steps give plausible-looking nonsense (dt = 2 "solves" the
#: takeoff at vartheta0 = 0.386 instead of 0.432)
DT_MAX = 0.1


def dt(value, horizon: float | None = None) -> float:
    x = positive("dt", value)
    if horizon is not None and not x < horizon:
        raise ValueError(f"`dt` must be smaller than the horizon {horizon:.6g}, got {value!r}")
    if x > DT_MAX:
        raise ValueError(f"`dt` must be <= {DT_MAX} (the spring period is 2 pi; RK4 needs small steps), got {value!r}")
    return x


def integer(name: str, value, lo: int, hi: int | None = None) -> int:
    """An int (not a bool) in [lo, hi] (hi None: no upper bound)."""
    shown = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
    if (isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < lo
            or (hi is not None and value > hi)):
        raise ValueError(f"`{name}` must be an integer {shown}, got {value!r}")
    return int(value)


def choice(name: str, value, allowed: Iterable[str]) -> str:
    allowed = tuple(allowed)
    if value not in allowed:
        raise ValueError(f"`{name}` must be one of {', '.join(map(repr, allowed))}, got {value!r}")
    return value


def params(eps, vartheta0, theta0_) -> tuple[float, float, float]:
    """Validated (eps, vartheta0, theta0)."""
    return positive("eps", eps), positive("vartheta0", vartheta0), theta0(theta0_)


def times(value) -> np.ndarray:
    """A non-empty, finite, non-negative, strictly increasing 1-D grid of output times ``t``."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"`t` must be a sequence of real times, got {value!r}") from None
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"`t` must be a non-empty 1-D sequence of times, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("`t` must be finite, got a NaN or infinite time")
    if arr[0] < 0:
        raise ValueError(f"`t` must be non-negative, got t[0] = {float(arr[0])!r}")
    if arr.size > 1 and not np.all(np.diff(arr) > 0):
        k = int(np.argmax(np.diff(arr) <= 0))
        raise ValueError(f"`t` must be strictly increasing, got t[{k}] = {float(arr[k])!r} >= "
                         f"t[{k + 1}] = {float(arr[k + 1])!r}")
    return arr
