"""The model against real vaults: the paper's results in metres and seconds beside published measurements.

Nothing here is fitted to the measurements: the model's numbers follow from a vaulter's mass, grip
(the spring's free length), run-up speed and plant angle alone, the pole chosen by the ideal takeoff.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..model import parameters
from ..runtime import validate
from .vaulter import PRESETS, Vaulter

#: Linthorne & Weetman (2012), J. Sports Sci. Med. 11:245-254 (abstract checked at jssm.org/jssm-11-245 and
#: PMC3737876): 17 vaults by one experienced male vaulter with run-ups of 2-16 steps; his peak height rose
#: linearly, 0.54 m per 1 m/s of run-up speed, over 4.5-8.5 m/s (competition run-up 8.4 m/s), one third of it
#: from a higher grip and two thirds from a higher push height.  A faster run-up lost more energy at the
#: takeoff, and the athlete gained energy during the pole support.
LINTHORNE_WEETMAN: dict[str, Any] = {
    "slope_m_per_mps": 0.54,
    "speed_range_mps": (4.5, 8.5),
    "competition_speed_mps": 8.4,
    "source": "Linthorne & Weetman (2012), J. Sports Sci. Med. 11:245",
}
#: the world records when this was written (they may since have risen): men, Armand Duplantis 6.31 m (Uppsala,
#: 12 March 2026, indoors; one record for indoors and outdoors since 2000; 6.30 m in Tokyo, 15 September 2025,
#: before it); women, Yelena Isinbayeva 5.06 m (Zurich, 28 August 2009)
WORLD_RECORD: dict[str, Any] = {
    "height_m": 6.31,
    "year": 2026,
    "date": "2026-03-12",
    "holder": "Armand Duplantis",
    "event": "men's",
}
WORLD_RECORD_WOMEN: dict[str, Any] = {
    "height_m": 5.06,
    "year": 2009,
    "date": "2009-08-28",
    "holder": "Yelena Isinbayeva",
    "event": "women's",
}
#: the paper's nominal vault (Table 1): eps = 0.1, theta0 = pi/6, vartheta0 solved (0.432)
PAPER = parameters.PAPER
#: run-up speeds (m/s) of the sweep set beside Linthorne & Weetman's
SWEEP_SPEEDS = tuple(np.round(np.arange(4.5, 8.51, 0.5), 2))


def _fixed_pole_apex(v: Vaulter) -> tuple[float, float] | None:
    """(apex height m, dh/dV m per m/s by the chain rule) of a complete vaulter whose takeoff need not be
    ideal; None when the vault does not release.  dh/dV = R0 d(apex)/d(vartheta0) / (R0 sqrt(k/m)), the
    derivative from the generated release sensitivities."""
    from ..model import integrate, kernels
    from ..model.parameters import SPACE
    from ..model.takeoff import release

    eps, vartheta0, theta0 = v.model_parameters()
    speed_scale = v.speed_scale
    assert speed_scale is not None  # a complete vaulter has its scales
    try:
        rel = release(SPACE.vector(eps=eps, vartheta0=vartheta0, theta0=theta0))
    except integrate.IntegrationError:
        return None
    d_apex = rel.gradient[kernels.RELEASE_NAMES.index("apex"), kernels.PARAM_INDEX["vartheta0"]]
    return float(v.length_scale * rel.outcomes["apex"]), float(v.length_scale * d_apex / speed_scale)


def _adapted_apex(v: Vaulter) -> float | None:
    """Apex (m) of the vaulter at its speed with the pole chosen for an ideal takeoff; None when none exists."""
    try:
        done = v.solve()
    except ValueError:
        return None
    apex: float = done.takeoff().to_physical(done)["apex_height_m"]
    return apex


def _slope(speeds: Sequence[float], heights: Sequence[float | None]) -> float | None:
    """Least-squares slope (m per m/s) over the speeds where the model has a height, as the measurement's fit."""
    pts = [(s, h) for s, h in zip(speeds, heights) if h is not None]
    if len(pts) < 2:
        return None
    s, h = np.array(pts).T
    return float(np.polyfit(s, h, 1)[0])


def _as_vaulter(vaulter: str | Vaulter) -> Vaulter:
    """The Vaulter of a preset name, or the Vaulter given (ValueError for anything else)."""
    if isinstance(vaulter, str):
        validate.choice("vaulter", vaulter, PRESETS)
    v = Vaulter.preset(vaulter) if isinstance(vaulter, str) else vaulter
    if not isinstance(v, Vaulter):
        raise ValueError(f"`vaulter` must be a preset name or a polevault.Vaulter, got {type(vaulter).__name__}")
    return v


def _rates_at_own_speed(v: Vaulter, done: Vaulter) -> tuple[float | None, float]:
    """dh/dV at the vaulter's own speed: the pole re-chosen (central difference through the stiffness solve;
    None where a neighbouring speed has no ideal takeoff) and the pole kept (chain rule through the generated
    sensitivities)."""
    speed = done.speed
    assert speed is not None  # solved: complete
    dv = 1e-3 * speed
    up, down = (
        _adapted_apex(Vaulter(v.mass, v.pole_length, speed + s, done.plant_angle, None, v.g)) for s in (dv, -dv)
    )
    adapted = None if up is None or down is None else (up - down) / (2 * dv)
    fixed = _fixed_pole_apex(done)
    assert fixed is not None  # its own ideal takeoff releases
    return adapted, fixed[1]


def _speed_sweep(v: Vaulter, done: Vaulter, speeds: Sequence[float]) -> dict[str, Any]:
    """The apex over the run-up ``speeds``, the pole re-chosen at each and the vaulter's own pole kept."""
    sweep: dict[str, list[Any]] = {
        "speed_mps": [float(s) for s in speeds],
        "adapted_pole_apex_m": [],
        "fixed_pole_apex_m": [],
    }
    for s in speeds:
        sweep["adapted_pole_apex_m"].append(
            _adapted_apex(Vaulter(v.mass, v.pole_length, float(s), done.plant_angle, None, v.g))
        )
        fixed = _fixed_pole_apex(Vaulter(v.mass, v.pole_length, float(s), done.plant_angle, done.stiffness, v.g))
        sweep["fixed_pole_apex_m"].append(None if fixed is None else fixed[0])
    return sweep


def reality(vaulter: str | Vaulter = "elite-men", *, speeds: Sequence[float] = SWEEP_SPEEDS) -> dict[str, Any]:
    """The model beside the measurements for ``vaulter`` (a preset name or a Vaulter with one unknown or none).

    Returns a dict: ``paper`` (the paper's nondimensional vault in SI for this athlete's mass and grip),
    ``vaulter`` (its own ideal takeoff in SI), ``dh_dv`` (the model's rate of rise of the apex with the
    run-up speed: with the pole re-chosen at each speed, with the pole kept, and energy conservation V/g),
    ``sweep`` (apex over ``speeds`` both ways, and least-squares slopes as Linthorne & Weetman fitted),
    ``world_record`` and the measurements (``linthorne_weetman``).
    """
    from ..model.takeoff import solve_takeoff

    v = _as_vaulter(vaulter)
    with warnings.catch_warnings():  # the intermediate vaulters' human-range warnings are noise here
        warnings.simplefilter("ignore", RuntimeWarning)
        done = v.solve()
        speed, plant_angle = done.speed, done.plant_angle
        assert speed is not None and plant_angle is not None  # solved: complete
        mine = done.takeoff().to_physical(v)
        paper_v = Vaulter.from_nondimensional(
            PAPER["eps"], None, PAPER["theta0"], mass=v.mass, pole_length=v.pole_length, g=v.g
        )
        paper = solve_takeoff(PAPER["eps"], PAPER["theta0"]).to_physical(paper_v)
        adapted, kept = _rates_at_own_speed(v, done)
        sweep = _speed_sweep(v, done, speeds)
    sweep["adapted_pole_slope"] = _slope(speeds, sweep["adapted_pole_apex_m"])
    sweep["fixed_pole_slope"] = _slope(speeds, sweep["fixed_pole_apex_m"])
    lo, hi = LINTHORNE_WEETMAN["speed_range_mps"]
    rest = v.pole_length * math.sin(plant_angle)
    record = WORLD_RECORD_WOMEN if isinstance(vaulter, str) and "women" in vaulter else WORLD_RECORD
    wr = record["height_m"]
    # the ideal-takeoff apex by energy conservation at every speed, also where no pole in the searched range has one
    sweep["energy_apex_m"] = [float(x) ** 2 / (2 * v.g) + rest for x in speeds]
    return {
        "vaulter": mine,
        "preset": vaulter if isinstance(vaulter, str) else None,
        "paper": paper,
        "dh_dv": {
            "speed_mps": speed,
            "energy_V_over_g": speed / v.g,
            "adapted_pole": adapted,
            "fixed_pole": kept,
            "energy_at_competition_speed": LINTHORNE_WEETMAN["competition_speed_mps"] / v.g,
            "energy_mean_over_range": (lo + hi) / (2 * v.g),  # the slope of V^2/(2g) between the range's ends
        },
        "sweep": sweep,
        "world_record": {
            **record,
            "model_apex_m": mine["apex_height_m"],
            "model_speed_for_record_mps": math.sqrt(2 * v.g * (wr - rest)) if wr > rest else None,
            "start_height_m": rest,
        },
        "linthorne_weetman": LINTHORNE_WEETMAN,
    }


def _m(x, digits: int = 2) -> str:
    return "-" if x is None else f"{x:.{digits}f}"


def report(r: dict) -> str:
    """The comparison as a Markdown section (``polevault reality``, and ``polevault reproduce --vaulter``)."""
    lines = _vault_table(r) + _rate_section(r) + _record_section(r)
    return "\n".join(lines)


def _vault_table(r: dict) -> list[str]:
    """The vaulter, and its ideal takeoff beside the paper's vault for its mass and grip."""
    v, p = r["vaulter"], r["paper"]
    name = f' "{r["preset"]}"' if r["preset"] else ""
    return [
        "## The model against real vaults",
        "",
        f"Vaulter{name}: {v['mass_kg']:g} kg, grip (spring free length) {v['pole_length_m']:g} m, run-up "
        f"{v['speed_mps']:g} m/s, plant angle {math.degrees(v['plant_angle_rad']):.1f} deg. Nothing is fitted to the "
        "measurements below.",
        "",
        "| quantity | the paper's vault (eps 0.1, 30 deg) | this vaulter's ideal takeoff |",
        "|---|---|---|",
        f"| pole stiffness k | {p['stiffness_N_per_m']:.0f} N/m | {v['stiffness_N_per_m']:.0f} N/m (solved) |",
        f"| run-up speed | {p['speed_mps']:.2f} m/s (solved) | {v['speed_mps']:.2f} m/s |",
        f"| time scale sqrt(m/k) | {p['time_scale_s']:.3f} s | {v['time_scale_s']:.3f} s |",
        f"| release time | {p['release_time_s']:.3f} s | {v['release_time_s']:.3f} s |",
        f"| release height | {p['release_y_m']:.2f} m | {v['release_y_m']:.2f} m |",
        f"| vertical speed at release | {p['release_ydot_mps']:.2f} m/s | {v['release_ydot_mps']:.2f} m/s |",
        f"| free-flight apex | {p['apex_height_m']:.2f} m | {v['apex_height_m']:.2f} m |",
        f"| spring peak (the paper's h = 1.191) | {p['spring_peak_height_m']:.2f} m | {v['spring_peak_height_m']:.2f} m |",
        "",
        "Heights are above the pivot (the box), taken at runway level.",
        "",
    ]


def _rate_section(r: dict) -> list[str]:
    """The model's rise of the peak height with the run-up speed beside the measured rate, and why they differ."""
    d, s, wr, lw = r["dh_dv"], r["sweep"], r["world_record"], r["linthorne_weetman"]
    return [
        "### Peak height against run-up speed",
        "",
        f"{lw['source']} measured the peak height of one experienced vaulter rising **{lw['slope_m_per_mps']} m per "
        f"1 m/s** of run-up speed, linearly over {lw['speed_range_mps'][0]}-{lw['speed_range_mps'][1]} m/s. The model:",
        "",
        "| dh/dV (m per m/s) | model |",
        "|---|---|",
        f"| energy conservation V/g at {d['speed_mps']:.2f} m/s | {d['energy_V_over_g']:.3f} |",
        f"| pole re-chosen for an ideal takeoff (central difference through the stiffness solve) | {_m(d['adapted_pole'], 3)} |",
        f"| pole kept (chain rule through the release sensitivities) | {_m(d['fixed_pole'], 3)} |",
        f"| V/g at the athlete's competition speed {lw['competition_speed_mps']} m/s | {d['energy_at_competition_speed']:.3f} |",
        f"| slope of V^2/(2g) across {lw['speed_range_mps'][0]}-{lw['speed_range_mps'][1]} m/s | {d['energy_mean_over_range']:.3f} |",
        "",
        "At the vaulter's own speed the three agree: x'_f = 0 there, so the horizontal kinetic energy a kept pole "
        "wastes at other speeds is stationary (its square has zero slope).",
        "",
        "| run-up (m/s) | " + " | ".join(f"{x:g}" for x in s["speed_mps"]) + " | slope |",
        "|---" * (len(s["speed_mps"]) + 2) + "|",
        "| apex, pole re-chosen (m) | "
        + " | ".join(_m(h) for h in s["adapted_pole_apex_m"])
        + f" | {_m(s['adapted_pole_slope'], 3)} |",
        "| V^2/(2g) + R0 sin(theta0) (m) | "
        + " | ".join(_m(h) for h in s["energy_apex_m"])
        + f" | {_m(d['energy_mean_over_range'], 3)} |",
        "| apex, this vaulter's pole (m) | "
        + " | ".join(_m(h) for h in s["fixed_pole_apex_m"])
        + f" | {_m(s['fixed_pole_slope'], 3)} |",
        "",
        '"-": no ideal takeoff with any pole in the searched range (re-chosen), or no release (kept).',
        "",
        "The model's rate is energy conservation: a lossless spring returns all the run-up energy, so at an ideal "
        "takeoff h = V^2/(2g) + R0 sin(theta0) and dh/dV = V/g, which grows with the speed (a parabola, not the "
        f"measured straight line) and is {d['energy_at_competition_speed'] / lw['slope_m_per_mps']:.1f} times the "
        "measured rate at the athlete's competition speed. Where and why it differs:",
        "",
        "- **Lossless spring**: the model loses no energy at the plant and takeoff; the measured vaulter lost more "
        "energy at the takeoff the faster he ran, which flattens the real curve at high speed.",
        "- **No muscle work**: the real athlete does work on the pole during the support (a net energy gain in "
        "every vault measured), which adds height the model cannot have; it matters most at slow run-ups.",
        "- **Fixed grip**: the athlete raised his grip with his speed (a third of his gain); the model holds R0 "
        "fixed, and at slow run-ups with an elite grip it often has no ideal takeoff at all.",
        "- **Point mass at the grip, straight spring**: the mass starts at R0 sin(theta0) "
        f"= {wr['start_height_m']:.2f} m, the height of the top hand, while a real centre of mass takes off about 1 m "
        "lower; the pole is a linear chord spring, not a bending, buckling pole with its own timing.",
        "",
    ]


def _record_section(r: dict) -> list[str]:
    """The world record against the model's apex for this vaulter."""
    v, wr = r["vaulter"], r["world_record"]
    return [
        "### The world record",
        "",
        f"The {wr['event']} world record is {wr['height_m']:.2f} m ({wr['holder']}, {wr['year']}; the record when this was "
        f"written, it may since have risen). The model's apex for this vaulter is {wr['model_apex_m']:.2f} m; "
        f"it would reach {wr['height_m']:.2f} m with a run-up of {_m(wr['model_speed_for_record_mps'])} m/s. Of "
        f"the model's apex, V^2/(2g) = {v['speed_mps'] ** 2 / (2 * v['g_mps2']):.2f} m is the height the run-up buys "
        f"and {wr['start_height_m']:.2f} m is the start at the top hand, about 1 m above a real take-off centre of "
        "mass; the real vault also loses energy at the takeoff and gains muscle work on the pole, which the model "
        "has neither of, and the bar is cleared somewhat below the centre of mass's peak. The agreement or "
        "disagreement in absolute height is therefore not a test of the model; the rate dh/dV above is.",
        "",
    ]
