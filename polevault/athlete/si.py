"""SI names and scales: a nondimensional quantity of a given kind times the vaulter's scale of that kind is its
SI value (:func:`to_si`); SI names carry the unit (:func:`si_name`: ``apex_height`` -> ``apex_height_m``).
Any object with the scales of a :class:`~polevault.athlete.vaulter.Vaulter` converts (no import of it here)."""

from __future__ import annotations

import numpy as np

#: kind -> (name suffix, the vaulter's scale as a function of it)
KINDS = {
    "length": ("m", lambda v: v.length_scale),
    "time": ("s", lambda v: v.time_scale),
    "speed": ("mps", lambda v: v.speed_scale),
    "rate": ("per_s", lambda v: 1.0 / v.time_scale),  # angular velocity theta' (rad/s)
    "angle": ("rad", lambda v: 1.0),
    "energy": ("J", lambda v: v.energy_scale),
}
#: SI unit -> name suffix (``m/s`` cannot be part of a name)
_SUFFIX = {"kg": "kg", "m": "m", "s": "s", "m/s": "mps", "rad": "rad", "N/m": "N_per_m", "m/s**2": "mps2", "J": "J"}
#: the kind of each nondimensional output, state and release quantity
KIND_OF = {
    "t": "time",
    "x": "length",
    "y": "length",
    "r": "length",
    "xdot": "speed",
    "ydot": "speed",
    "rdot": "speed",
    "theta": "angle",
    "thetadot": "rate",
    "tau_f": "time",
    "x_f": "length",
    "y_f": "length",
    "xdot_f": "speed",
    "ydot_f": "speed",
    "apex": "length",
}


def si_name(name: str, unit_or_kind: str) -> str:
    """``name`` with the unit's suffix: ("apex_height", "length") -> "apex_height_m", ("stiffness", "N/m") ->
    "stiffness_N_per_m"."""
    suffix = KINDS[unit_or_kind][0] if unit_or_kind in KINDS else _SUFFIX[unit_or_kind]
    return f"{name}_{suffix}"


def scale(vaulter, kind: str) -> float:
    """The factor from nondimensional to SI for ``kind`` (:data:`KINDS`) of a complete vaulter."""
    from ..runtime import validate

    validate.choice("kind", kind, KINDS)
    if vaulter.stiffness is None:
        raise ValueError("`vaulter` must be complete (its stiffness known) to convert times and speeds: call solve()")
    return float(KINDS[kind][1](vaulter))


def to_si(value, kind: str, vaulter):
    """The SI value of a nondimensional ``value`` (a number, None, or an array: a read-only copy) of ``kind``."""
    factor = scale(vaulter, kind)
    if value is None:
        return None
    if isinstance(value, np.ndarray):
        out = value * factor
        out.flags.writeable = False
        return out
    return float(value) * factor


def convert(named: dict, vaulter, kinds: dict | None = None) -> dict:
    """{si_name: SI value} of nondimensional ``named`` values, their kinds from ``kinds`` or :data:`KIND_OF`."""
    kinds = kinds or KIND_OF
    return {si_name(n, kinds[n]): to_si(x, kinds[n], vaulter) for n, x in named.items()}
