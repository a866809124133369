"""Grids on the command line: a sweep's ``--grid NAME=A:B:N`` or a list, and a map's axes ``A:B:N``."""

from __future__ import annotations

import argparse

import numpy as np

from .arguments import angle, integer, number, theta0_of

#: most points of one grid axis on the command line (a million points of one axis is already days of work)
AXIS_MAX = 10**6


def grid_values(name: str, text: str) -> list[float]:
    """The values of one ``--grid NAME=...``: A:B:N (N evenly spaced from A to B), or v1,v2,... (theta0 takes
    angles such as 25deg)."""
    read = {"theta0": lambda text: theta0_of(angle(text)), "plant_angle": angle}.get(name, number)
    rule = f"`--grid` {name} must be A:B:N (N points from A to B) or a comma-separated list, got {text!r}"
    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) != 3:
                raise ValueError(rule)
            lo, hi, count = float(read(parts[0])), float(read(parts[1])), integer(parts[2])
            if not isinstance(count, int) or count < 1:
                raise ValueError(f"`--grid` {name} needs a whole number N >= 1 of points, got {parts[2]!r}")
            if count > AXIS_MAX:  # the list would fill memory before the sweep can size its work
                raise ValueError(f"`--grid` {name} must have at most {AXIS_MAX} points, got {count}")
            return np.linspace(lo, hi, count).tolist()
        return [float(read(part)) for part in text.split(",")]
    except argparse.ArgumentTypeError:
        raise ValueError(rule) from None


def grid(items: list[str]) -> dict[str, list[float]]:
    """The full-factorial grid of the repeated ``--grid NAME=...`` options: name -> values."""
    out: dict[str, list[float]] = {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise ValueError(f"`--grid` must be NAME=A:B:N or NAME=v1,v2,..., got {item!r}")
        if name in out:
            raise ValueError(f"`--grid` names {name!r} twice")
        out[name] = grid_values(name, text.strip())
    return out


def grid_axis(text: str, parse, name: str) -> np.ndarray:
    """``A:B:N`` (N points from A to B) or a single value, each end read by ``parse``."""
    parts = text.split(":")
    rule = f"`{name}` must be A:B:N (N >= 1 points from A to B) or one value, got {text!r}"
    try:
        if len(parts) == 1:
            return np.array([parse(parts[0])])
        if len(parts) != 3:
            raise ValueError(rule)
        a, b, n = parse(parts[0]), parse(parts[1]), integer(parts[2])
    except argparse.ArgumentTypeError:
        raise ValueError(rule) from None
    if not isinstance(n, int) or n < 1:
        raise ValueError(rule)
    if n > AXIS_MAX:  # np.linspace would allocate it before the library can size the work
        raise ValueError(f"`{name}` must have at most {AXIS_MAX} points, got {n}")
    return np.linspace(a, b, n)
