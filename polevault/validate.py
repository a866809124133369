"""Validation at the public boundary: messages name the parameter, the rule and the value received."""
from __future__ import annotations

import math
from collections.abc import Iterable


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


def dt(value, horizon: float | None = None) -> float:
    x = positive("dt", value)
    if horizon is not None and not x < horizon:
        raise ValueError(f"`dt` must be smaller than the horizon {horizon:.6g}, got {value!r}")
    return x


def choice(name: str, value, allowed: Iterable[str]) -> str:
    allowed = tuple(allowed)
    if value not in allowed:
        raise ValueError(f"`{name}` must be one of {', '.join(map(repr, allowed))}, got {value!r}")
    return value


def params(eps, vartheta0, theta0_) -> tuple[float, float, float]:
    """Validated (eps, vartheta0, theta0)."""
    return positive("eps", eps), positive("vartheta0", vartheta0), theta0(theta0_)
