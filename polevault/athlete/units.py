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

from .si import KIND_OF, KINDS, convert, scale, si_name, to_si  # noqa: F401  (the converters' names, here too)
from .vaulter import CONSISTENCY_RTOL, Vaulter, checked_vaulter, matching_vaulter  # noqa: F401  (one check of every vaulter=)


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


def model_result_to_physical(result, vaulter) -> dict:
    """A model result (:class:`~polevault.Takeoff` or :class:`~polevault.Trajectory`) in SI for ``vaulter``."""
    from ..model.takeoff import Takeoff

    return (takeoff_to_physical if isinstance(result, Takeoff) else trajectory_to_physical)(result, vaulter)


def takeoff_to_physical(tk, vaulter) -> dict:
    """A :class:`~polevault.Takeoff` in SI: the vaulter (its solved unknown filled in), the release, the
    apexes and the speed at release (|(x', y')| at r = 1), names carrying the unit."""
    v = matching_vaulter(vaulter, eps=tk.eps, theta0=tk.theta0, vartheta0=tk.vartheta0)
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
    v = matching_vaulter(vaulter, eps=tr.eps, theta0=tr.theta0, vartheta0=tr.vartheta0)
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
    v = matching_vaulter(vaulter, eps=p["eps"], theta0=p["theta0"], vartheta0=p["vartheta0"])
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
    v = matching_vaulter(vaulter, eps=p["eps"], theta0=p["theta0"], vartheta0=p["vartheta0"])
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
