"""The command line's value types: angles, numbers, integers, the spread of ``--sigma``, ``--bounds``; and
how a default is shown in a help text."""

from __future__ import annotations

import argparse
import inspect
import math


class Angle(float):
    """An angle in radians that remembers the text it was read from (for the degrees hint)."""

    text: str = ""
    plain: bool = False  # typed without a unit, so read as radians


def angle(text: str) -> Angle:
    """An angle in radians, or in degrees with a ``deg`` suffix ("30deg"); any number is accepted here
    (the range is the library's to check, with its message)."""
    t = text.strip().lower()
    unit = next((u for u in ("deg", "°") if t.endswith(u)), "")
    try:
        value = float(t[: len(t) - len(unit)])
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an angle such as 30deg or 0.5236 (rad), got {text!r}") from None
    result = Angle(math.radians(value) if unit else value)
    result.text, result.plain = text.strip(), not unit
    return result


def theta0_of(value: float) -> float:
    """The plant angle as a plain float; a plain number > pi/2 that is a valid angle in degrees gets a hint."""
    if isinstance(value, Angle) and value.plain and math.pi / 2 < value <= 90:
        from ..model.parameters import SPACE

        try:
            SPACE.check("theta0", float(value))
        except ValueError as err:
            raise ValueError(f"{err}; a plain number is radians: for degrees write {value.text}deg") from None
    return float(value)


def number(text: str) -> float:
    """Any real number ("0.1", "-1e-3", "inf"); the range is the library's to check."""
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None


def integer(text: str) -> int | float:
    """An integer in any notation ("3000", "3e3", "4.0"); any other number is passed on for the library to
    reject with its message ("`n` must be an integer >= 2, got 2.5")."""
    try:
        return int(text)
    except ValueError:
        x = number(text)
    return int(x) if x.is_integer() and abs(x) < 2**53 else x


def flag(name: str) -> str:
    """The option of a keyword: "pole_length" -> "--pole-length"."""
    return "--" + name.replace("_", "-")


def sigma(text: str):
    """0.05, or per parameter: eps=0.05,vartheta0=0.1 (each name once)."""
    rule = f"`--sigma` must be a number or name=value pairs such as eps=0.05,vartheta0=0.1, got {text!r}"

    def value_of(part: str) -> float:
        try:
            return float(part)
        except ValueError:
            raise ValueError(rule) from None

    if "=" not in text:
        return value_of(text)
    out = {}
    for part in text.split(","):
        name, _, value = part.partition("=")
        name = name.strip()
        if not name:
            raise ValueError(rule)
        if name in out:  # a dict would keep the last one silently
            raise ValueError(f"`--sigma` names {name!r} twice, got {text!r}")
        out[name] = value_of(value)
    return out


def bounds(text: str | None) -> dict | None:
    """theta0=0.3:1.0,eps=0.05:0.3 (angles also as 20deg:50deg)."""
    if not text:
        return None
    rule = f"`--bounds` must be name=low:high pairs such as theta0=20deg:50deg,eps=0.05:0.3, got {text!r}"
    out = {}
    for part in text.split(","):
        name, _, pair = part.partition("=")
        low, sep, high = pair.partition(":")
        if not name.strip() or not sep:
            raise ValueError(rule)
        try:
            out[name.strip()] = (float(angle(low)), float(angle(high)))
        except argparse.ArgumentTypeError:
            raise ValueError(rule) from None
    return out


def declared(function, *keywords: str) -> dict:
    """The defaults ``function`` declares for ``keywords`` (read from its signature, without the study's mark
    of a default left out): the command line's defaults are the library's.  A command reads them when its
    module is imported, so that a driver replaced later (a test's stand-in) leaves its options as they were."""
    from ..uncertainty.study import plain

    parameters = inspect.signature(function).parameters
    return {name: plain(parameters[name].default) for name in keywords}


def shown(value) -> str:
    """A default as a help text writes it: 1e-3, 30, 0.05, 16384, eps,vartheta0."""
    if isinstance(value, (tuple, list)):
        return ",".join(map(str, value))
    if isinstance(value, float) and value and abs(value) < 1e-2:
        mantissa, exponent = f"{value:e}".split("e")
        return f"{float(mantissa):g}e{int(exponent)}"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def shown_angle(value: float) -> str:
    """An angle's default in degrees, as the options take it: 30deg."""
    return f"{math.degrees(value):g}deg"
