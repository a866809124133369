"""Nondimensional results in SI units, for a :class:`~polevault.athlete.vaulter.Vaulter`.

A nondimensional quantity of a given kind times the vaulter's scale of that kind is its SI value
(:func:`to_si`); SI names carry the unit (:func:`si_name`: ``apex_height`` -> ``apex_height_m``).
The result types' ``to_physical(vaulter=None)`` methods call the converters here; tables of other drivers
(sweeps, Sobol indices) convert their columns with :func:`to_si` by kind.  One rule for every result: its
fields are in the model's units, a result computed with ``vaulter=`` keeps the athlete, and
:func:`result_vaulter` picks the athlete its ``to_physical`` converts for (its own, or the same one given;
another is refused).  :func:`checked_vaulter` is the one check of every ``vaulter=``, :func:`athlete_nominal`
the one path from an athlete to its nominal vault.
"""

from __future__ import annotations

import math
import warnings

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


def checked_vaulter(vaulter, argument: str = "vaulter"):
    """``vaulter`` if it is a :class:`~polevault.Vaulter`, else TypeError naming ``argument``, what it must be
    and what was received: the one check of every ``vaulter=`` (drivers, Study, ``to_physical``)."""
    from .vaulter import PRESETS, Vaulter

    if isinstance(vaulter, Vaulter):
        return vaulter
    from ..runtime import validate

    shown = validate.show(vaulter)
    if len(shown) > 80:
        shown = shown[:77] + "..."
    hint = ""
    if isinstance(vaulter, str):
        hint = (
            f"; for the preset use polevault.Vaulter.preset({vaulter!r})"
            if vaulter in PRESETS
            else f"; the presets are {', '.join(PRESETS)} (polevault.Vaulter.preset(name))"
        )
    elif isinstance(vaulter, dict):
        hint = "; build it with polevault.Vaulter(**...)"
    raise TypeError(
        f"`{argument}` must be a polevault.Vaulter (e.g. polevault.Vaulter(mass=80, pole_length=5.0, speed=9.5, "
        f"plant_angle=math.radians(30), stiffness=None) or polevault.Vaulter.preset('elite-men')), "
        f"got {type(vaulter).__name__} {shown}{hint}"
    )


def athlete_nominal(vaulter) -> tuple:
    """(the complete vaulter, its nominal eps, theta0, vartheta0): the one path from an athlete to the nominal
    vault of every driver and of the command line's SI options (an unknown is solved first: the ideal takeoff)."""
    done = checked_vaulter(vaulter).solve()
    return done, done.nondimensional()


#: the athlete's quantities two vaulters must share to be the same athlete (relative CONSISTENCY_RTOL)
_ATHLETE = ("mass", "pole_length", "g", "speed", "plant_angle", "stiffness")


def same_athlete(kept, given, skip: tuple = ()) -> None:
    """ValueError naming both when ``given`` is not the athlete ``kept`` (a result's own vaulter): their mass,
    pole length and g, and each of speed, plant angle, stiffness that both give, must agree (``skip``: those
    a result varies, such as a swept quantity)."""
    from .vaulter import CONSISTENCY_RTOL

    for name in _ATHLETE:
        a, b = getattr(kept, name), getattr(given, name)
        if name in skip or a is None or b is None or math.isclose(a, b, rel_tol=CONSISTENCY_RTOL):
            continue
        raise ValueError(
            f"`vaulter` ({given._known_text()}) is not the athlete this result was computed for "
            f"({kept._known_text()}): its {name} differs; call to_physical() without a vaulter, or compute the "
            "result again with vaulter= for the other athlete"
        )


def result_vaulter(kept, given, skip: tuple = ()):
    """The vaulter a result's ``to_physical(vaulter=None)`` converts for: ``kept`` (the one it was computed
    with) when ``given`` is None, else ``given`` (a Vaulter: :func:`checked_vaulter`), which must be ``kept``'s
    athlete (:func:`same_athlete`) when the result has one."""
    if given is None:
        if kept is None:
            raise ValueError(
                "`vaulter` must be given: this result was computed in the model's units without one (pass the "
                "polevault.Vaulter to convert for, or compute the result with vaulter=)"
            )
        return kept
    given = checked_vaulter(given)
    if kept is not None:
        same_athlete(kept, given, skip)
    return given


def matching_vaulter(vaulter, eps: float, vartheta0: float | None, theta0: float):
    """The complete vaulter of a result with these nondimensional parameters, for ``vaulter``'s athlete.

    Its mass, pole length and g are ``vaulter``'s; its stiffness, speed and plant angle are the result's.
    Those ``vaulter`` gives must agree with the result's (relative :data:`~polevault.athlete.vaulter.CONSISTENCY_RTOL`):
    ValueError naming the first that does not (a result converted with another athlete's scales is wrong).
    """
    from .vaulter import CONSISTENCY_RTOL, UNITS, Vaulter, _quiet_replace

    checked_vaulter(vaulter)
    with warnings.catch_warnings():  # the vaulter itself has warned about its ranges already
        warnings.simplefilter("ignore", RuntimeWarning)
        full = Vaulter.from_nondimensional(
            eps, vartheta0, theta0, mass=vaulter.mass, pole_length=vaulter.pole_length, g=vaulter.g
        )
    for name in ("stiffness", "speed", "plant_angle"):
        given, own = getattr(vaulter, name), getattr(full, name)
        if given is not None and own is not None and not math.isclose(given, own, rel_tol=CONSISTENCY_RTOL):
            raise ValueError(
                f"`vaulter.{name}` = {given:.10g} {UNITS[name]} does not match the result's {own:.10g} {UNITS[name]} "
                f"(eps={eps:.6g}, vartheta0={vartheta0 if vartheta0 is None else f'{vartheta0:.6g}'}, "
                f"theta0={theta0:.6g}): convert with the vaulter the result was computed for"
            )
    # the vaulter's own values where it gives them (not their round trip), the result's for its unknown
    given = {n: getattr(vaulter, n) for n in ("stiffness", "speed", "plant_angle") if getattr(vaulter, n) is not None}
    return _quiet_replace(full, **given)


def takeoff_to_physical(tk, vaulter) -> dict:
    """A :class:`~polevault.Takeoff` in SI: the vaulter (its solved unknown filled in), the release, the
    apexes and the speed at release (|(x', y')| at r = 1), names carrying the unit."""
    v = matching_vaulter(vaulter, tk.eps, tk.vartheta0, tk.theta0)
    rel = tk.release
    out = {
        **v.to_dict(),
        "solved": vaulter.unknown,  # the quantity the ideal takeoff chose (None: the vaulter was complete)
        "release_time_s": to_si(tk.release_time, "time", v),
        **convert({f"release_{k}": rel[k] for k in ("x", "y", "xdot", "ydot")}, v, _release_kinds()),
        "release_speed_mps": to_si(math.hypot(rel["xdot"], rel["ydot"]), "speed", v),
        "apex_height_m": to_si(tk.apex_height, "length", v),
        "apex_time_s": to_si(tk.apex_time, "time", v),
        "spring_peak_height_m": to_si(tk.spring_peak_height, "length", v),
        "spring_peak_time_s": to_si(tk.spring_peak_time, "time", v),
        "energy_J": to_si(tk.energy, "energy", v),
        "time_scale_s": v.time_scale,
        "speed_scale_mps": v.speed_scale,
    }
    return out


def _release_kinds() -> dict:
    return {f"release_{k}": KIND_OF[k] for k in ("x", "y", "xdot", "ydot")}


def trajectory_to_physical(tr, vaulter) -> dict:
    """A :class:`~polevault.Trajectory` in SI: read-only arrays ``t_s``, ``x_m``, ``xdot_mps``, ``r_m``,
    ``theta_rad``, ``thetadot_per_s`` ..., the release and apex, and the vaulter."""
    v = matching_vaulter(vaulter, tr.eps, tr.vartheta0, tr.theta0)
    names = ("t", "r", "rdot", "theta", "thetadot", "x", "y", "xdot", "ydot")
    out = {**v.to_dict(), "mode": tr.mode, "n_pole": tr.n_pole, **convert({n: getattr(tr, n) for n in names}, v)}
    out["release_time_s"] = to_si(tr.release_time, "time", v)
    rel = tr.release
    out.update(
        convert({f"release_{k}": rel[k] for k in ("x", "y", "xdot", "ydot")}, v, _release_kinds())
        if rel is not None
        else {si_name(f"release_{k}", KIND_OF[k]): None for k in ("x", "y", "xdot", "ydot")}
    )
    out["apex_time_s"] = to_si(tr.apex_time, "time", v)
    out["apex_height_m"] = to_si(tr.apex_height, "length", v)
    return out


def moments_to_physical(mo, vaulter) -> dict:
    """A :class:`~polevault.Moments` in SI: ``t_s``, ``mean_x_m``, ``std_x_m``, ``mean_y_m``, ``std_y_m``,
    release outcomes as ``{si_name: (mean, std)}``, and their standard errors where the method has them.

    The scales are the nominal vault's (``Moments.problem``); a random eps or speed is a random
    stiffness or speed about that nominal, so its SI spread is the nondimensional spread times the scale.
    """
    p = mo.problem
    v = matching_vaulter(vaulter, p["eps"], p["vartheta0"], p["theta0"])
    out = {**v.to_dict(), "method": mo.method, "mode": mo.mode, "n": mo.n, "n_failed": mo.n_failed}
    out["t_s"] = to_si(mo.t, "time", v)
    for name in ("mean_x", "std_x", "mean_y", "std_y"):
        out[si_name(name, "length")] = to_si(getattr(mo, name), "length", v)
    out["release"] = _release_stats(mo.release, v)
    if mo.se is not None:
        se = {si_name(n, "length"): to_si(mo.se[n], "length", v) for n in ("mean_x", "std_x", "mean_y", "std_y")}
        se["release"] = _release_stats(mo.se.get("release"), v)
        out["se"] = se
    else:
        out["se"] = None
    return out


def _release_stats(release: dict | None, v) -> dict | None:
    if release is None:
        return None
    return {si_name(n, KIND_OF[n]): tuple(to_si(x, KIND_OF[n], v) for x in pair) for n, pair in release.items()}


def sobol_to_physical(res, vaulter) -> dict:
    """A :class:`~polevault.SobolResult` in SI: the indices are ratios of variances (unitless, as they
    are), the times ``t_s`` and each output's variance in its unit squared (``variance_apex_m2``, ...)."""
    p = res.problem
    v = matching_vaulter(vaulter, p["eps"], p["vartheta0"], p["theta0"])
    out = {**v.to_dict(), "method": res.method, "params": list(res.params), "first": res.first, "total": res.total}
    out["t_s"] = None if res.t is None else to_si(res.t, "time", v)
    for name, var in res.variance.items():
        kind = KIND_OF[name]
        factor = scale(v, kind) ** 2
        value = var * factor if isinstance(var, np.ndarray) else float(var) * factor
        out[f"variance_{name}_{KINDS[kind][0]}2"] = value
    return out


def sweep_row_to_physical(row: dict, mass: float, pole_length: float, g: float) -> dict:
    """One sweep row in SI for an athlete of ``mass`` and grip ``pole_length``: each point's own stiffness
    (k = m g / (eps R0)), speed and plant angle, and its times, lengths and speeds by kind.  A failed point
    (NaN parameters) keeps NaN values; status, reason and n_failed are copied."""
    from ..model.parameters import SPACE
    from .vaulter import Vaulter

    params = {name: row[name] for name in SPACE.names}
    out = {"status": row["status"], "reason": row["reason"], "n_failed": row["n_failed"]}
    if not all(math.isfinite(x) for x in params.values()):
        return {**out, "stiffness_N_per_m": math.nan, "speed_mps": math.nan, "plant_angle_rad": math.nan}
    with warnings.catch_warnings():  # a swept point may leave the human ranges: the row reports, not warns
        warnings.simplefilter("ignore", RuntimeWarning)
        v = Vaulter.from_nondimensional(**params, mass=mass, pole_length=pole_length, g=g)
    out.update(stiffness_N_per_m=v.stiffness, speed_mps=v.speed, plant_angle_rad=v.plant_angle)
    out["release_time_s"] = to_si(row["release_time"], "time", v)
    out["apex_height_m"] = to_si(row["apex"], "length", v)
    for key, value in row.items():
        base, _, stat = key.rpartition("_")
        if stat in ("mean", "std") and base in KIND_OF:
            out[si_name(f"{base}_{stat}", KIND_OF[base])] = to_si(value, KIND_OF[base], v)
    return out
