"""The vaulter of the SI options (``--mass --pole-length --speed --plant-angle --stiffness --g --preset
--solve-for``), its line above a result's table and its rows of an SI vault's table."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from .arguments import Angle, flag

if TYPE_CHECKING:
    from ..athlete.vaulter import Vaulter

#: the SI options of a command (the Vaulter's fields), instead of the model's parameters
SI_OPTIONS = ("mass", "pole_length", "speed", "plant_angle", "stiffness", "g", "preset", "solve_for")
_QUANTITIES = ("mass", "pole_length", "speed", "plant_angle", "stiffness", "g")
_SOLVABLE = ("speed", "plant_angle", "stiffness")


def vaulter_of(args, swept: dict | None = None) -> Vaulter | None:
    """The Vaulter of the SI options (None when none is given); mixing them with --eps/--theta0/--vartheta0/
    --unknown, or leaving the athlete incomplete, is a one-line usage error naming the options.  ``swept``:
    the values of quantities a sweep's grid gives instead of their options."""
    swept = swept or {}
    si = [n for n in SI_OPTIONS if getattr(args, n, None) is not None] + list(swept)
    if not si:
        return None
    from ..model.parameters import SPACE

    nd = [n for n in (*SPACE.names, "unknown") if getattr(args, n, None) is not None]
    if nd:
        raise ValueError(
            f"{flag(si[0])} (SI) cannot be mixed with {flag(nd[0])} (nondimensional): give the vaulter as --mass "
            "--pole-length and two of --speed --plant-angle --stiffness, or as --eps --theta0 --vartheta0"
        )
    from ..athlete.vaulter import Vaulter

    values = _given_values(args, swept)
    _check_complete(values)
    return Vaulter(**values)


def _given_values(args, swept: dict) -> dict:
    """The Vaulter's fields of the preset, the options and the swept values, the one to solve for None."""
    from ..athlete.vaulter import PRESETS

    values = dict(PRESETS[args.preset]) if args.preset else dict.fromkeys(("mass", "pole_length", "speed"))
    values.setdefault("plant_angle", None)
    values.setdefault("stiffness", None)
    for name in _QUANTITIES:
        given = getattr(args, name)
        if given is not None:
            values[name] = plant_angle_of(given) if name == "plant_angle" else float(given)
        elif name in swept:
            values[name] = swept[name]
    if args.solve_for:
        name = args.solve_for.replace("-", "_")
        if getattr(args, name) is not None:
            raise ValueError(f"{flag(name)} is given and is also the quantity to solve for (--solve-for): give one")
        values[name] = None
    return values


def _check_complete(values: dict) -> None:
    for name in ("mass", "pole_length"):
        if values[name] is None:
            raise ValueError(f"{flag(name)} is needed with the SI options (or --preset NAME)")
    missing = [n for n in _SOLVABLE if values[n] is None]
    if len(missing) > 1:
        raise ValueError(
            f"give two of --speed, --plant-angle, --stiffness (the third is solved for); missing: "
            f"{', '.join(flag(n) for n in missing)}"
        )


def plant_angle_of(value: float) -> float:
    """--plant-angle as a float; a plain number > pi/2 that is a valid angle in degrees gets a hint."""
    if isinstance(value, Angle) and value.plain and math.pi / 2 <= value <= 90:
        raise ValueError(
            f"`--plant-angle` must be in (0, pi/2) rad, got {float(value)!r}; a plain number is radians: "
            f"for degrees write {value.text}deg"
        )
    return float(value)


def si_given(args) -> bool:
    """Whether any SI option is given."""
    return any(getattr(args, name, None) is not None for name in SI_OPTIONS)


def athlete_line(vaulter: Vaulter, problem: dict) -> str:
    """The athlete of a result's nominal vault (``problem``: its eps, vartheta0, theta0) in one line, the
    quantity the ideal takeoff solved for marked."""
    from ..athlete.units import matching_vaulter

    done = matching_vaulter(vaulter, eps=problem["eps"], theta0=problem["theta0"], vartheta0=problem["vartheta0"])
    solved = vaulter.unknown
    mark = {n: " (solved)" if n == solved else "" for n in _SOLVABLE}
    eps, vartheta0, theta0 = done.model_parameters()
    return (
        f"vaulter: {done.mass:g} kg, R0 {done.pole_length:g} m, {done.speed:.4f} m/s{mark['speed']}, "
        f"{math.degrees(theta0):.3f} deg{mark['plant_angle']}, {done.stiffness:.2f} N/m{mark['stiffness']} "
        f"(eps {eps:.6g}, vartheta0 {vartheta0:.6g}); lengths in m, times in s"
    )


def athlete_rows(d: dict, res, solved_mark: str) -> list[tuple[str, str]]:
    """The athlete's rows of an SI vault table (``d`` its ``to_physical()``), ``solved_mark`` beside the
    quantity its ideal takeoff solved."""
    mark = {n: solved_mark if n == d["solved"] else "" for n in ("speed", "plant_angle", "stiffness")}
    plant = d["plant_angle_rad"]
    return [
        ("mass", f"{d['mass_kg']:.6g} kg"),
        ("pole length R0", f"{d['pole_length_m']:.6g} m"),
        ("run-up speed", f"{d['speed_mps']:.4f} m/s{mark['speed']}"),
        ("plant angle", f"{plant:.6f} rad ({math.degrees(plant):.3f} deg){mark['plant_angle']}"),
        ("pole stiffness k", f"{d['stiffness_N_per_m']:.2f} N/m{mark['stiffness']}"),
        ("eps, vartheta0, theta0", f"{res.eps:.6g}, {res.vartheta0:.6g}, {res.theta0:.6g}"),
    ]


def flight_rows(d: dict) -> list[tuple[str, str]]:
    """The apex and spring-peak rows of an SI vault table."""
    return [
        ("free-flight apex", f"{d['apex_height_m']:.4f} m at t = {d['apex_time_s']:.4f} s"),
        ("spring peak", f"{d['spring_peak_height_m']:.4f} m at t = {d['spring_peak_time_s']:.4f} s"),
    ]
