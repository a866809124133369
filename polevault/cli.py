"""Command line: ``polevault <command>`` (also ``python -m polevault``).

Every failure is one line on stderr: ``polevault <command>: error: ...`` with exit status 2 for a
usage error (an argument or output path, found before anything is computed), ``... failed: ...``
with 1 for a failure while running (a run whose every point or sample failed included), ``... interrupted``
with 130 on Ctrl-C.  ``--debug`` (or ``POLEVAULT_DEBUG=1``) also shows the traceback, for bug reports,
without changing the exit status (an unexpected error's traceback is let through: exit 1).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import signal
import sys
import threading
import traceback
import warnings
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from . import __version__
from .runtime import outputs

EXIT_USAGE, EXIT_FAILED, EXIT_INTERRUPTED, EXIT_TERMINATED = 2, 1, 130, 143
DEBUG_ENV = "POLEVAULT_DEBUG"
#: a value that argparse would otherwise take for an option: -5deg, -1e-3, -.5, -inf
#: most points of one grid axis on the command line (a million points of one axis is already days of work)
AXIS_MAX = 10**6
_NEGATIVE_VALUE = re.compile(r"-(\d|\.\d|inf|nan)", re.IGNORECASE)


class Angle(float):
    """An angle in radians that remembers the text it was read from (for the degrees hint)."""

    text: str = ""
    plain: bool = False  # typed without a unit, so read as radians


def angle(text: str) -> float:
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


def _theta0(value: float) -> float:
    """The plant angle as a plain float; a plain number > pi/2 that is a valid angle in degrees gets a hint."""
    if getattr(value, "plain", False) and math.pi / 2 < value <= 90:
        from .model.parameters import SPACE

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


def _table(rows: list[tuple[str, str]]) -> str:
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"  {k:<{width}}  {v}" for k, v in rows)


def _print_takeoff(res, as_json: bool) -> None:
    if as_json:
        print(json.dumps(res.to_dict(), indent=2, default=float))
    else:
        rel = res.release
        print(f"ideal takeoff (x' = 0 at release), solved for {res.unknown}:")
        print(
            _table(
                [
                    ("eps", f"{res.eps:.6g}"),
                    ("theta0", f"{res.theta0:.6f} rad ({math.degrees(res.theta0):.4f} deg)"),
                    ("vartheta0", f"{res.vartheta0:.6f}"),
                    ("release time tau_f", f"{res.release_time:.6f}"),
                    ("release x, y", f"{rel['x']:.6f}, {rel['y']:.6f}"),
                    ("release x', y'", f"{rel['xdot']:.3e}, {rel['ydot']:.6f}"),
                    ("free-flight apex h", f"{res.apex_height:.6f} at tau = {res.apex_time:.4f}"),
                    ("spring peak (paper's h)", f"{res.spring_peak_height:.6f} at tau = {res.spring_peak_time:.4f}"),
                    ("Newton iterations", f"{res.iterations} (|x'_f|: {', '.join(f'{r:.1e}' for r in res.residuals)})"),
                ]
                + (
                    [(f"other {res.unknown} found", ", ".join(f"{u:.6g}" for u in res.other_roots))]
                    if res.other_roots
                    else []
                )
            )
        )


def _cmd_takeoff(args) -> int:
    from .model.takeoff import solve_takeoff

    _check_plot(args)
    vaulter = _vaulter(args)
    if vaulter is not None:
        res = vaulter.takeoff(dt=args.dt, t_max=args.t_max)
        _print_si_takeoff(res, vaulter, args.json)
    else:
        theta0 = None if args.theta0 is None else _theta0(args.theta0)
        unknown = args.unknown or "vartheta0"
        res = solve_takeoff(args.eps, theta0, unknown=unknown, vartheta0=args.vartheta0, dt=args.dt, t_max=args.t_max)
        _print_takeoff(res, args.json)
    if args.plot:
        from .plots.figures import save, trajectory_figure

        save(trajectory_figure(eps=res.eps, theta0=res.theta0, vartheta0=res.vartheta0, vaulter=vaulter), args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    return 0


#: the SI options of ``polevault takeoff`` (the Vaulter's fields), instead of the model's parameters
_SI_OPTIONS = ("mass", "pole_length", "speed", "plant_angle", "stiffness", "g", "preset", "solve_for")


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def _vaulter(args, swept: dict | None = None):
    """The Vaulter of the SI options (None when none is given); mixing them with --eps/--theta0/--vartheta0/
    --unknown, or leaving the athlete incomplete, is a one-line usage error naming the options.  ``swept``:
    the values of quantities a sweep's grid gives instead of their options."""
    swept = swept or {}
    si = [n for n in _SI_OPTIONS if getattr(args, n, None) is not None] + list(swept)
    if not si:
        return None
    from .model.parameters import SPACE

    nd = [n for n in (*SPACE.names, "unknown") if getattr(args, n, None) is not None]
    if nd:
        raise ValueError(
            f"{_flag(si[0])} (SI) cannot be mixed with {_flag(nd[0])} (nondimensional): give the vaulter as --mass "
            "--pole-length and two of --speed --plant-angle --stiffness, or as --eps --theta0 --vartheta0"
        )
    from .athlete.vaulter import PRESETS, Vaulter

    values = dict(PRESETS[args.preset]) if args.preset else dict.fromkeys(("mass", "pole_length", "speed"))
    values.setdefault("plant_angle", None)
    values.setdefault("stiffness", None)
    for name in ("mass", "pole_length", "speed", "plant_angle", "stiffness", "g"):
        given = getattr(args, name)
        if given is not None:
            values[name] = _plant_angle(given) if name == "plant_angle" else float(given)
        elif name in swept:
            values[name] = swept[name]
    if args.solve_for:
        name = args.solve_for.replace("-", "_")
        if getattr(args, name) is not None:
            raise ValueError(f"{_flag(name)} is given and is also the quantity to solve for (--solve-for): give one")
        values[name] = None
    for name in ("mass", "pole_length"):
        if values[name] is None:
            raise ValueError(f"{_flag(name)} is needed with the SI options (or --preset NAME)")
    missing = [n for n in ("speed", "plant_angle", "stiffness") if values[n] is None]
    if len(missing) > 1:
        raise ValueError(
            f"give two of --speed, --plant-angle, --stiffness (the third is solved for); missing: "
            f"{', '.join(_flag(n) for n in missing)}"
        )
    return Vaulter(**values)


def _plant_angle(value: float) -> float:
    """--plant-angle as a float; a plain number > pi/2 that is a valid angle in degrees gets a hint."""
    if getattr(value, "plain", False) and math.pi / 2 <= value <= 90:
        raise ValueError(
            f"`--plant-angle` must be in (0, pi/2) rad, got {float(value)!r}; a plain number is radians: "
            f"for degrees write {value.text}deg"
        )
    return float(value)


def _print_si_takeoff(res, vaulter, as_json: bool) -> None:
    d = res.to_physical(vaulter)
    if as_json:
        print(json.dumps({"physical": d, "nondimensional": res.to_dict()}, indent=2, default=float))
        return
    solved = d["solved"]
    print(f"ideal takeoff (x' = 0 at release){f', solved for {solved}' if solved else ''}:")
    rows = [
        *_athlete_rows(d, res, "  (solved)"),
        ("time scale sqrt(m/k)", f"{d['time_scale_s']:.6f} s"),
        ("release time", f"{d['release_time_s']:.4f} s"),
        ("release x, y", f"{d['release_x_m']:.4f} m, {d['release_y_m']:.4f} m"),
        ("release speed", f"{d['release_speed_mps']:.4f} m/s (x' = {d['release_xdot_mps']:.1e} m/s)"),
        *_flight_rows(d),
    ]
    print(_table(rows))


def _athlete_rows(d: dict, res, solved_mark: str) -> list[tuple[str, str]]:
    """The athlete's rows of an SI vault table (``d`` its ``to_physical()``), ``solved_mark`` beside the
    quantity its ideal takeoff solved."""
    mark = {n: solved_mark if n == d["solved"] else "" for n in ("speed", "plant_angle", "stiffness")}
    angle = d["plant_angle_rad"]
    return [
        ("mass", f"{d['mass_kg']:.6g} kg"),
        ("pole length R0", f"{d['pole_length_m']:.6g} m"),
        ("run-up speed", f"{d['speed_mps']:.4f} m/s{mark['speed']}"),
        ("plant angle", f"{angle:.6f} rad ({math.degrees(angle):.3f} deg){mark['plant_angle']}"),
        ("pole stiffness k", f"{d['stiffness_N_per_m']:.2f} N/m{mark['stiffness']}"),
        ("eps, vartheta0, theta0", f"{res.eps:.6g}, {res.vartheta0:.6g}, {res.theta0:.6g}"),
    ]


def _flight_rows(d: dict) -> list[tuple[str, str]]:
    """The apex and spring-peak rows of an SI vault table."""
    return [
        ("free-flight apex", f"{d['apex_height_m']:.4f} m at t = {d['apex_time_s']:.4f} s"),
        ("spring peak", f"{d['spring_peak_height_m']:.4f} m at t = {d['spring_peak_time_s']:.4f} s"),
    ]


def _cmd_vault(args) -> int:
    """``polevault vault``: the athlete's own vault (its pole, speed and angle, ideal or not) in SI."""
    _check_plot(args)
    if args.out:
        outputs.check_file(args.out, "--out")
    vaulter = _vaulter(args)
    if vaulter is None:
        raise ValueError(
            "give the athlete: --mass --pole-length --speed --plant-angle --stiffness (one may be left out: the "
            "ideal takeoff solves it), or --preset NAME"
        )
    res = vaulter.vault(dt=args.dt, t_max=args.t_max)
    d = res.to_physical()
    data = {"physical": d, "nondimensional": {k: v for k, v in res.to_dict().items() if k != "vaulter"}}
    if args.json:
        print(json.dumps(data, indent=2))
    else:
        outcome = {
            "ideal": "the ideal takeoff (x' = 0 at release)",
            "forward": "x' < 0 at release: the mass moves on over the box",
            "falls back": "x' > 0 at release: the mass moves back towards the run-up (the vault fails)",
        }[d["outcome"]]
        print(f"vault of the athlete: {outcome}")
        rows = [
            *_athlete_rows(d, res, "  (solved: the ideal takeoff)"),
            ("release time", f"{d['release_time_s']:.4f} s"),
            ("release x, y", f"{d['release_x_m']:.4f} m, {d['release_y_m']:.4f} m"),
            ("release speed", f"{d['release_speed_mps']:.4f} m/s"),
            ("release x', y'", f"{d['release_xdot_mps']:.4g} m/s, {d['release_ydot_mps']:.4f} m/s"),
            *_flight_rows(d),
        ]
        print(_table(rows))
    if args.plot:
        from .plots.figures import save, trajectory_figure

        save(trajectory_figure(res.trajectory(), vaulter=res.vaulter), args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    _write_json(args.out, data)
    return 0


def _cmd_reality(args) -> int:
    from .athlete.reality import reality, report

    res = reality(args.vaulter)
    if args.json:
        from .uncertainty.moments import plain

        print(json.dumps(plain(res), indent=2))
    else:
        print(report(res))
    return 0


def _sigma(text: str):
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


def _moment_files(out_dir: str | None, method: str) -> list[Path]:
    """The json and csv ``method`` writes into ``out_dir``, checked before computing ([] without --out)."""
    if not out_dir:
        return []
    return outputs.check_files(out_dir, (f"{method}.json", f"{method}.csv"), "--out")


#: the columns of the moments' CSV (and of their table on screen), the curves' kind is length
_MOMENT_COLUMNS = ("t", "mean_x", "std_x", "mean_y", "std_y")


def _moment_table(res, vaulter) -> tuple[list[str], list[np.ndarray], dict | None]:
    """(column names, columns, release outcomes {name: (mean, std)}) of a Moments: the model's numbers, or with
    a vaulter in SI (``Moments.to_physical``: names carrying the unit, t_s, mean_x_m, ..., apex_m)."""
    if vaulter is None:
        return list(_MOMENT_COLUMNS), [getattr(res, c) for c in _MOMENT_COLUMNS], res.release
    si = res.to_physical(vaulter)
    names = ["t_s", *(f"{c}_m" for c in _MOMENT_COLUMNS[1:])]
    return names, [si[n] for n in names], si["release"]


def _with_physical(res, physical) -> dict:
    """The JSON of a result: its ``to_dict()``, or with its SI values (``to_physical(vaulter)``, None without a
    vaulter) {"physical": SI, "nondimensional": to_dict()}."""
    from .uncertainty.moments import plain

    if physical is None:
        return res.to_dict()
    model = getattr(res, "to_model_dict", res.to_dict)  # an optimum's x answers in SI names: not here
    return {"physical": plain(physical), "nondimensional": model()}


def _write_moments(res, out_dir: str | None, vaulter=None) -> None:
    if not out_dir:
        return
    json_path, csv_path = Path(out_dir) / f"{res.method}.json", Path(out_dir) / f"{res.method}.csv"
    names, cols, _ = _moment_table(res, vaulter)
    if vaulter is not None:  # the model's numbers beside the SI ones
        names, cols = names + list(_MOMENT_COLUMNS), cols + [getattr(res, c) for c in _MOMENT_COLUMNS]
    data = _with_physical(res, None if vaulter is None else res.to_physical(vaulter))
    with outputs.staged() as stage:  # both files or neither
        stage.write_text(json_path, json.dumps(data, indent=2))
        with stage.open(csv_path) as fh:
            np.savetxt(fh, np.column_stack(cols), delimiter=",", header=",".join(names), comments="")
    print(f"wrote {json_path} and {csv_path}", file=sys.stderr)


def _print_moments(res, vaulter=None) -> None:
    print(
        f"{res.method}: {res.mode} mode, n = {res.n}, failed = {res.n_failed} {res.failures or ''}, "
        f"{res.elapsed_s * 1e3:.1f} ms"
    )
    names, cols, release = _moment_table(res, vaulter)
    if vaulter is not None:
        print(f"  {_athlete_line(vaulter, res.problem)}")
    heads = [n.replace("_", " ") if vaulter is None else _si_heading(n) for n in names]
    print("  " + " ".join(f"{h:>{8 if i == 0 else 10}}" for i, h in enumerate(heads)))
    for i in np.linspace(0, len(res.t) - 1, min(len(res.t), 11)).astype(int):
        print(f"  {cols[0][i]:8.4f} " + " ".join(f"{c[i]:10.6f}" for c in cols[1:]))
    if release:
        print(f"  {'release outcome':<16} {'mean':>10} {'std':>10}")
        for name, (mu, sd) in release.items():
            print(f"  {name:<16} {mu:10.6f} {sd:10.6f}")
    if res.shares:
        print("  variance shares at the last grid time" + (" / of the apex" if res.release else ""))
        for name, d in res.shares.items():
            extra = f", apex {d['apex']:.3f}" if "apex" in d else ""
            print(
                f"    {name:<12} x {float(np.atleast_1d(d['x'])[-1]):.3f}, y {float(np.atleast_1d(d['y'])[-1]):.3f}{extra}"
            )


#: the unit of an SI name's suffix, as printed
_UNIT_TEXT = {"m": "m", "s": "s", "mps": "m/s", "per_s": "rad/s", "rad": "rad", "J": "J"}


def _si_heading(name: str) -> str:
    """An SI column name as a table heading: "mean_x_m" -> "mean x (m)"."""
    base, _, unit = name.rpartition("_")
    return f"{base.replace('_', ' ')} ({_UNIT_TEXT[unit]})"


def _athlete_line(vaulter, problem: dict) -> str:
    """The athlete of a result's nominal vault (``problem``: its eps, vartheta0, theta0) in one line, the
    quantity the ideal takeoff solved for marked."""
    from .athlete.units import matching_vaulter

    done = matching_vaulter(vaulter, problem["eps"], problem["vartheta0"], problem["theta0"])
    solved = vaulter.unknown
    mark = {n: " (solved)" if n == solved else "" for n in ("speed", "plant_angle", "stiffness")}
    return (
        f"vaulter: {done.mass:g} kg, R0 {done.pole_length:g} m, {done.speed:.4f} m/s{mark['speed']}, "
        f"{math.degrees(done.plant_angle):.3f} deg{mark['plant_angle']}, {done.stiffness:.2f} N/m{mark['stiffness']} "
        f"(eps {done.eps:.6g}, vartheta0 {done.vartheta0:.6g}); lengths in m, times in s"
    )


def _random(text: str | None) -> tuple[str, ...] | None:
    """``--random eps,vartheta0`` as names of the model's parameters (None when not given)."""
    if text is None:
        return None
    from .model.parameters import SPACE

    names = tuple(name.strip() for name in text.split(","))
    for name in names:
        if name not in SPACE.names:
            raise ValueError(
                f"`--random` must name model parameters ({', '.join(SPACE.names)}), got {name!r} in {text!r}"
            )
    if len(set(names)) != len(names):
        raise ValueError(f"`--random` must not repeat a parameter, got {text!r}")
    return names


def _dists(entries: list[str] | None) -> dict | None:
    """``--dist NAME=FORM`` (repeatable) as ``uncertain``: name -> distribution (None without --dist)."""
    if not entries:
        return None
    from .model.parameters import SPACE
    from .uncertainty.distributions import parse

    out = {}
    for text in entries:
        name, eq, form = text.partition("=")
        name = name.strip()
        if not eq or not name or not form.strip():
            raise ValueError(f"`--dist` must be NAME=FORM such as eps=lognormal:0.1, got {text!r}")
        if name in out:
            raise ValueError(f"`--dist` names {name!r} twice, got {text!r}")
        if name not in SPACE.names:
            raise ValueError(
                f"`--dist` NAME must be a model parameter ({', '.join(SPACE.names)}), got {name!r} in {text!r}"
            )
        try:
            out[name] = parse(form)
        except ValueError as err:
            raise ValueError(f"`--dist` {text!r}: {err}") from None
    return out


def _correlation(entries: list[str] | None, random: tuple[str, ...]):
    """``--correlation A,B=RHO`` (repeatable) as the correlation matrix over ``random`` (their order in the
    parameter space); pairs not given are uncorrelated.  The matrix itself is checked by the library."""
    if not entries:
        return None
    from .model.parameters import SPACE

    names = sorted(random, key=SPACE.index)
    matrix = np.eye(len(names))
    seen: dict[frozenset, str] = {}
    for text in entries:
        rule = f"`--correlation` must be NAME,NAME=RHO such as eps,vartheta0=0.5, got {text!r}"
        pair, eq, value = text.partition("=")
        a, comma, b = (part.strip() for part in pair.partition(","))
        if not (eq and comma and a and b) or "," in b:
            raise ValueError(rule)
        for name in (a, b):
            if name not in names:
                raise ValueError(f"`--correlation` names {name!r}, which is not random (random: {', '.join(names)})")
        if a == b:
            raise ValueError(f"`--correlation` pairs {a!r} with itself (its correlation is 1), got {text!r}")
        key = frozenset((a, b))
        if key in seen:
            raise ValueError(f"`--correlation` gives {a},{b} twice, got {seen[key]!r} and {text!r}")
        seen[key] = text
        try:
            rho = float(value)
        except ValueError:
            raise ValueError(rule) from None
        i, j = names.index(a), names.index(b)
        matrix[i, j] = matrix[j, i] = rho
    return matrix


def _nominal_args(args) -> dict:
    """eps, theta0 and vartheta0 of the nondimensional options (eps and theta0 left out: the driver's
    default; vartheta0 None: the ideal takeoff)."""
    given = {"eps": args.eps, "theta0": None if args.theta0 is None else _theta0(args.theta0)}
    return {**{name: value for name, value in given.items() if value is not None}, "vartheta0": args.vartheta0}


def _nominal_and_vaulter(args) -> tuple[dict, object]:
    """(eps, theta0, vartheta0 of the nominal vault, the Vaulter of the SI options or None): with a vaulter,
    its parameters (the unknown solved for the ideal takeoff), else :func:`_nominal_args`."""
    vaulter = _vaulter(args)
    if vaulter is None:
        return _nominal_args(args), None
    from .athlete.units import athlete_nominal  # the nominal vault of every driver's vaulter=

    return athlete_nominal(vaulter)[1], vaulter


def _stochastic_args(args) -> tuple[dict, object]:
    """(the study keywords of the shared stochastic options, the Vaulter of the SI options or None): the
    nominal vault (:func:`_nominal_and_vaulter`), ``sigma`` (default 0.05 on ``random``) or ``uncertain``
    (--dist, whose names are the random parameters), and ``correlation``."""
    nominal, vaulter = _nominal_and_vaulter(args)
    return _spread_of(args, dict(**nominal, mode=args.mode, dt=args.dt)), vaulter


def _spread_of(args, out: dict) -> dict:
    """``out`` with the spread of the shared stochastic options."""
    uncertain = _dists(args.dist)
    given_random = _random(args.random)
    if uncertain is not None:
        if args.sigma is not None:
            raise ValueError("give `--sigma` or `--dist`, not both (`--dist NAME=normal:CV` is a Gaussian)")
        out["uncertain"] = uncertain
        random = tuple(uncertain)
        if given_random is not None and set(given_random) != set(random):
            raise ValueError(
                f"`--random` must name the --dist parameters ({', '.join(random)}) or be left out (the names of "
                f"--dist are the random parameters), got {args.random!r}"
            )
        if given_random is not None:
            out["random"] = given_random  # the same names: the library keeps their order
    else:
        out["sigma"] = _sigma("0.05" if args.sigma is None else args.sigma)
        random = out["random"] = given_random or ("eps", "vartheta0")
    if args.correlation:
        from .model.parameters import SPACE

        for name in random:  # an unknown name is the library's to report, with its message
            if name not in SPACE.names:
                return out
        out["correlation"] = _correlation(args.correlation, random)
    return out


@contextmanager
def _client(args):
    """The Dask client of ``--scheduler`` (a local cluster is started here and closed afterwards), or None."""
    if args.scheduler is None:
        yield None
        return
    from .uncertainty.distributed import check_worker_timeout, connect, parse_scheduler

    parse_scheduler(args.scheduler, "--scheduler")  # a usage error before anything starts
    timeout = check_worker_timeout(args.worker_timeout, "--worker-timeout")
    with connect(args.scheduler, name="--scheduler", worker_timeout=timeout, timeout_name="--worker-timeout") as client:
        yield client


def _progress(args) -> bool | None:
    """The ``progress`` argument of the drivers: never with ``--quiet``, else automatic."""
    return False if args.quiet else None


def _add_plot(p, what: str) -> None:
    p.add_argument(
        "--plot",
        metavar="FILE",
        help=f"also draw {what} into FILE; its extension (.png, .pdf, .svg, ...) sets the format",
    )


def _check_plot(args) -> None:
    """``--plot FILE``: an image extension, a regular file or a new one, checked before computing."""
    if args.plot:
        from .plots.figures import image_format

        image_format(args.plot, "--plot")
        outputs.check_file(args.plot, "--plot")


def _draw(args, figure) -> None:
    """Draw ``figure()`` into ``--plot FILE`` (nothing without --plot)."""
    if args.plot:
        from .plots.figures import save

        save(figure(), args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)


def _moments_plot(args) -> None:
    """The moments' --plot: checked before computing; it draws the model's numbers (tau, x/R0, y/R0)."""
    _check_plot(args)
    if args.plot and any(getattr(args, name, None) is not None for name in _SI_OPTIONS):
        raise ValueError(
            "`--plot` draws y(t) in the model's units (tau, y/R0), not with the SI options: give --eps --theta0 "
            "--vartheta0, or use --out for the SI columns"
        )


def _band(res):
    from .plots.figures import band_figure

    return band_figure({res.method: res}, "y")


def _cmd_mc(args) -> int:
    from .uncertainty.montecarlo import monte_carlo

    _moment_files(args.out, "mc")
    _moments_plot(args)
    study, vaulter = _stochastic_args(args)
    with _client(args) as client:
        res = monte_carlo(
            n=args.n,
            seed=args.seed,
            client=client,
            worker_timeout=args.worker_timeout,
            progress=_progress(args),
            **study,
        )
    _print_moments(res, vaulter)
    _write_moments(res, args.out, vaulter)
    _draw(args, lambda: _band(res))
    return 0


def _cmd_pm(args) -> int:
    from .uncertainty.perturbation import perturbation

    _moment_files(args.out, f"pm{args.order}")
    _moments_plot(args)
    study, vaulter = _stochastic_args(args)
    res = perturbation(order=args.order, **study)
    _print_moments(res, vaulter)
    _write_moments(res, args.out, vaulter)
    _draw(args, lambda: _band(res))
    return 0


def _cmd_collocation(args) -> int:
    from .uncertainty.collocation import collocation

    _moment_files(args.out, f"gh{args.q}")
    _moments_plot(args)
    study, vaulter = _stochastic_args(args)
    res = collocation(q=args.q, **study)
    _print_moments(res, vaulter)
    _write_moments(res, args.out, vaulter)
    _draw(args, lambda: _band(res))
    return 0


def _grid_values(name: str, text: str) -> list[float]:
    """The values of one ``--grid NAME=...``: A:B:N (N evenly spaced from A to B), or v1,v2,... (theta0 takes
    angles such as 25deg)."""
    read = {"theta0": lambda text: _theta0(angle(text)), "plant_angle": angle}.get(name, number)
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


def _grid(items: list[str]) -> dict[str, list[float]]:
    grid: dict[str, list[float]] = {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise ValueError(f"`--grid` must be NAME=A:B:N or NAME=v1,v2,..., got {item!r}")
        if name in grid:
            raise ValueError(f"`--grid` names {name!r} twice")
        grid[name] = _grid_values(name, text.strip())
    return grid


def _cmd_sweep(args) -> int:
    from .design.sweeps import sweep

    grid = _grid(args.grid)
    files = ["sweep.json", "sweep.csv"] + (["sweep.png"] if sum(len(v) > 1 for v in grid.values()) == 2 else [])
    paths = outputs.check_files(args.out, files, "--out") if args.out else []
    _check_plot(args)
    if args.plot and "sweep.png" not in files:
        varying = [name for name, values in grid.items() if len(values) > 1]
        raise ValueError(f"`--plot` draws a heat map over two swept parameters, got {len(varying)} that vary")
    vaulter = _sweep_vaulter(args, grid)
    given = {k: v for k, v in _nominal_args(args).items() if v is not None} if vaulter is None else {"vaulter": vaulter}
    if args.dt is not None:
        given["dt"] = args.dt
    if args.sigma is not None:
        given["sigma"] = _sigma(args.sigma)
    if args.random is not None:
        given["random"] = _random(args.random)
    with _client(args) as client:
        res = sweep(
            grid,
            method=args.method,
            outputs=tuple(o.strip() for o in args.outputs.split(",")),
            n=args.n,
            q=args.q,
            seed=args.seed,
            mode=args.mode,
            client=client,
            worker_timeout=args.worker_timeout,
            progress=_progress(args),
            **given,
        )
    columns, rows = (res.columns, res.rows) if vaulter is None else res.si_table(vaulter)
    _print_sweep(res, columns, rows, vaulter)
    _all_failed("every point of the sweep failed", len(res.failed), len(res.rows), (r["reason"] for r in res.failed))
    if paths:
        from .athlete.units import KIND_OF, si_name

        first = res.outputs[0]
        value = f"{first}_mean" if vaulter is None else si_name(f"{first}_mean", KIND_OF[first])
        physical = (
            None if vaulter is None else [{k: _json_number(v) for k, v in r.items()} for r in res.to_physical(vaulter)]
        )
        with outputs.staged() as stage:  # all files or none
            stage.write_text(paths[0], json.dumps(_with_physical(res, physical), indent=2))
            res.to_csv(paths[1], stage=stage, vaulter=vaulter)
            if len(paths) == 3:
                res.heatmap(value, paths[2], stage=stage, vaulter=vaulter)
        print(f"wrote {', '.join(map(str, paths))}", file=sys.stderr)
    if args.plot:
        from .athlete.units import KIND_OF, si_name

        first = f"{res.outputs[0]}_mean"
        res.heatmap(first if vaulter is None else si_name(first, KIND_OF[res.outputs[0]]), args.plot, vaulter=vaulter)
        print(f"wrote {args.plot}", file=sys.stderr)
    return 0


def _json_number(v):
    """NaN (a failed point's value) as None, as ``SweepResult.to_dict`` writes it."""
    return None if isinstance(v, float) and not math.isfinite(v) else v


def _sweep_vaulter(args, grid: dict):
    """The Vaulter of a sweep's SI options, or None: a quantity the grid sweeps is not also an option (its
    first grid value stands in for it); the unknown is the ideal takeoff of every point (a plant angle or
    stiffness is solved once when the grid sweeps none of the athlete's quantities)."""
    from .design.sweeps import AXES, SI_AXES

    swept = {name: grid[name][0] for name in SI_AXES if name in grid}
    for name in swept:
        if getattr(args, name) is not None:
            raise ValueError(f"{_flag(name)} is given and is also swept (--grid {name}=...): give one")
        for value in grid[name]:  # the sweep's own rule, before its first value stands in for the option
            AXES[name].check(value, {"_vaulter": None})
    vaulter = _vaulter(args, swept)
    if vaulter is None:
        return None
    from .model.parameters import SPACE

    model = [name for name in SPACE.names if name in grid]
    if model:
        raise ValueError(
            f"--grid {model[0]} (nondimensional) cannot be mixed with the SI options: with a vaulter the grid "
            "sweeps its quantities (mass, pole_length, speed, plant_angle, stiffness), sigma or cv"
        )
    if vaulter.unknown in (None, "speed") or swept:
        return vaulter
    return vaulter.solve()


def _print_sweep(res, columns, rows, vaulter) -> None:
    """The rows (in SI with a vaulter: then the SI columns, and of the model's only what was swept)."""
    from .design.sweeps import SI_AXES

    failed = len(res.failed)
    print(f"sweep: {res.method}, {res.mode} mode, {len(res.rows)} points ({failed} failed), {res.elapsed_s:.2f} s")
    hidden = ("reason", "n_failed")
    if vaulter is not None:  # the model's numbers are in the files
        hidden += tuple(c for c in res.columns if c != "status" and (c not in res.grid or c in SI_AXES))
    shown = [c for c in columns if c not in hidden]
    widths = [max(12, len(c)) for c in shown]
    print("  " + " ".join(f"{c:>{w}}" for c, w in zip(shown, widths)))
    for row in rows:
        cells = [f"{row[c]:{w}.6g}" if isinstance(row[c], float) else f"{row[c]:>{w}}" for c, w in zip(shown, widths)]
        print("  " + " ".join(cells) + (f"  {row['reason']}" if row["reason"] else ""))


def _sobol_files(out_dir: str | None, analysed: tuple[str, ...]) -> list[Path]:
    """The files ``polevault sobol`` writes into ``out_dir`` for the outputs ``analysed``, checked before computing:
    sobol.json, sobol.csv (the release outcomes' table) and sobol_t.csv (the indices of x(t), y(t))."""
    if not out_dir:
        return []
    names = ["sobol.json"]
    if any(o not in ("x", "y") for o in analysed):
        names.append("sobol.csv")
    if any(o in ("x", "y") for o in analysed):
        names.append("sobol_t.csv")
    return outputs.check_files(out_dir, names, "--out")


def _sobol_variance_si(name: str, si: dict) -> tuple[str, float]:
    """(the SI name of output ``name``, its variance in that unit squared) from ``SobolResult.to_physical``."""
    from .athlete.units import KIND_OF, si_name

    out = si_name(name, KIND_OF[name])
    return out, si[f"variance_{out}2"]


def _sobol_rows(res, si: dict | None) -> list[dict]:
    """The rows of sobol.csv: ``SobolResult.table()``, with a vaulter also each output's SI name and variance."""
    rows = res.table()
    if si is None:
        return rows
    return [{**row, **dict(zip(("output_si", "variance_si"), _sobol_variance_si(row["output"], si)))} for row in rows]


def _write_sobol(res, paths: list[Path], si: dict | None = None) -> None:
    if not paths:
        return
    by_name = {p.name: p for p in paths}
    with outputs.staged() as stage:  # every file or none
        stage.write_text(by_name["sobol.json"], json.dumps(_with_physical(res, si), indent=2))
        if "sobol.csv" in by_name:
            rows = _sobol_rows(res, si)
            with stage.open(by_name["sobol.csv"], newline="") as fh:
                fh.write(",".join(rows[0]) + "\n")
                for row in rows:
                    fh.write(",".join(v if isinstance(v, str) else repr(float(v)) for v in row.values()) + "\n")
        if "sobol_t.csv" in by_name:
            cols, header = [res.t], ["t"]
            if si is not None:
                cols, header = [si["t_s"], res.t], ["t_s", "t"]
            for out in (o for o in res.outputs if o in ("x", "y")):
                for kind in ("first", "total"):
                    for p in res.params:
                        cols.append(getattr(res, kind)[out][p])
                        header.append(f"{kind}_{out}_{p}")
            with stage.open(by_name["sobol_t.csv"]) as fh:
                np.savetxt(fh, np.column_stack(cols), delimiter=",", header=",".join(header), comments="")
    print(f"wrote {', '.join(str(p) for p in paths)}", file=sys.stderr)


def _print_sobol(res, vaulter=None, si: dict | None = None) -> None:
    what = f"q = {res.q}" if res.method == "collocation" else f"n = {res.n_base} base samples, {res.level:.0%} CI"
    print(
        f"sobol ({res.method}, {what}): {res.mode} mode, {res.n} model runs, "
        f"{res.elapsed_s * 1e3:.1f} ms"
        + (f", {res.n_failed} base samples dropped {res.failures}" if res.n_failed else "")
    )
    if vaulter is not None:
        print(f"  {_athlete_line(vaulter, res.problem)}")
    rows = res.table()
    ci = res.first_ci is not None
    if rows:
        print(
            f"  {'output':<8} {'param':<10} {'first':>8} {'total':>8}" + ("  first CI          total CI" if ci else "")
        )
        for r in rows:
            line = f"  {r['output']:<8} {r['param']:<10} {r['first']:8.4f} {r['total']:8.4f}"
            if ci:
                line += f"  [{r['first_low']:6.3f}, {r['first_high']:6.3f}]  [{r['total_low']:6.3f}, {r['total_high']:6.3f}]"
            print(line)
    for out in (o for o in res.outputs if o in ("x", "y")):
        t = f"{float(res.t[-1]):.4f}" if si is None else f"{float(si['t_s'][-1]):.4f} s"
        parts = [f"{p} {res.first[out][p][-1]:.4f}/{res.total[out][p][-1]:.4f}" for p in res.params]
        print(f"  {out}(t = {t}) first/total: " + ", ".join(parts))
    if si is not None:
        scalars = [o for o in res.outputs if o not in ("x", "y")]
        stds = []
        for o in scalars:
            name, variance = _sobol_variance_si(o, si)
            stds.append(f"{o} {math.sqrt(variance):.4f} {_UNIT_TEXT[name.rpartition('_')[2]]}")
        if stds:
            print("  std: " + ", ".join(stds))


def _cmd_sobol(args) -> int:
    from .uncertainty.sobol import _outputs, sobol

    paths = _sobol_files(args.out, _outputs(args.outputs, args.mode))
    _check_plot(args)
    if args.scheduler is not None and args.method != "mc":
        raise ValueError(f"`--scheduler` runs --method mc on a Dask cluster, got --method {args.method}")
    study, vaulter = _stochastic_args(args)
    with _client(args) as client:
        res = sobol(
            method=args.method,
            q=args.q,
            n=args.n,
            outputs=args.outputs,
            seed=args.seed,
            n_boot=args.n_boot,
            client=client,
            worker_timeout=args.worker_timeout,
            progress=_progress(args),
            **study,
        )
    si = None if vaulter is None else res.to_physical(vaulter)
    _print_sobol(res, vaulter, si)
    _write_sobol(res, paths, si)
    _draw(args, lambda: _sobol_figure(res))
    return 0


def _sobol_figure(res):
    """--plot of sobol: the release outcomes' bar chart, or without them the indices of x(t), y(t)."""
    from .plots.sobol import bar_figure, time_figure

    return bar_figure(res) if any(o not in ("x", "y") for o in res.outputs) else time_figure(res)


def _spread_args(args) -> dict:
    """The spread and nominal keywords of ``clearance`` and ``optimize`` (release mode is implied)."""
    return dict(
        sigma=_sigma(args.sigma),
        **_nominal_args(args),
        random=_random(args.random),
        dt=args.dt,
    )


def _spread_and_vaulter(args) -> tuple[dict, object]:
    """(the keywords of :func:`_spread_args`, the Vaulter of the SI options or None): with a vaulter, it
    replaces the nominal parameters (its quantities give them; heights and bounds are then in SI)."""
    spread = _spread_args(args)
    vaulter = _vaulter(args)
    if vaulter is not None:
        from .model.parameters import SPACE

        spread = {k: v for k, v in spread.items() if k not in SPACE.names}
        spread["vaulter"] = vaulter
    return spread, vaulter


def _write_json(path: str | None, data: dict) -> None:
    if path:
        with outputs.atomic(path) as fh:
            fh.write(json.dumps(data, indent=2))
        print(f"wrote {path}", file=sys.stderr)


def _cmd_clearance(args) -> int:
    from .uncertainty.clearance import clearance_probability

    if args.out:
        outputs.check_file(args.out, "--out")
    spread, vaulter = _spread_and_vaulter(args)
    res = clearance_probability(args.height, method=args.method, n=args.n, seed=args.seed, q=args.q, **spread)
    _all_failed("every sampled vault failed", res.n_failed, res.n, [])
    si = None if vaulter is None else res.to_physical()  # the result is in R0, as every result
    if args.json:
        print(json.dumps(_with_physical(res, si), indent=2))
    else:
        height, mean, std = (
            (res.height, res.mean, res.std) if si is None else (si["height_m"], si["apex_mean_m"], si["apex_std_m"])
        )
        unit, over = ("", "over R0") if si is None else (" m", "m")
        se = "" if res.se is None else f" +- {res.se:.2g} (1 SE)"
        print(f"P(apex > {height:g}{unit}) = {res.p:.4f}{se}  [{res.method}, n = {res.n}, failed = {res.n_failed}]")
        print(f"  apex mean {mean:.6f}, std {std:.6f} ({over}); {res.elapsed_s * 1e3:.1f} ms")
    _write_json(args.out, _with_physical(res, si))
    return 0


def _bounds_arg(text: str | None) -> dict | None:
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


def _cmd_optimize(args) -> int:
    from .design.optimize import optimize_takeoff

    _check_plot(args)
    if args.out:
        outputs.check_file(args.out, "--out")
    spread, vaulter = _spread_and_vaulter(args)
    design = args.design if args.design is not None else ("plant_angle" if vaulter is not None else "theta0")
    res = optimize_takeoff(
        design=tuple(name.strip() for name in design.split(",")),
        objective=args.objective,
        k=args.k,
        height=args.height,
        bounds=_bounds_arg(args.bounds),
        method=args.method,
        q=args.q,
        check_n=args.check_n,
        seed=args.seed,
        profile_points=41 if args.plot else 0,
        **spread,
    )
    si = None if vaulter is None else res.to_physical(vaulter)
    if vaulter is not None:
        _print_si_optimum(res, si, args.json)
    elif args.json:
        print(json.dumps(res.to_dict(), indent=2))
    else:
        what = f"E[h] - {res.k:g} std[h]" if res.objective_name == "mean-kstd" else f"P(h > {res.height:g})"
        print(f"robust takeoff: maximise {what} by {res.method} over {', '.join(res.design)}")
        rows = [(f"optimum {n}", _design_text(n, v)) for n, v in res.x.items()]
        rows += [(f"zero-spread optimum {n}", _design_text(n, v)) for n, v in res.deterministic_x.items()]
        rows.append(("objective (method)", f"{res.objective:.6f}"))
        if res.objective_mc is not None:
            rows.append((f"objective (MC, n = {res.n_mc})", f"{res.objective_mc:.6f} +- {res.objective_mc_se:.2g}"))
        rows.append(("apex mean, std", f"{res.mean:.6f}, {res.std:.6f}"))
        rows.append(("iterations, evaluations", f"{res.iterations}, {res.evaluations} ({res.elapsed_s:.2f} s)"))
        print(_table(rows))
    if args.plot:
        from .plots.figures import save
        from .plots.optimize import profile_figure

        save(profile_figure(res, vaulter), args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    _write_json(args.out, _with_physical(res, si))
    return 0


def _print_si_optimum(res, si: dict, as_json: bool) -> None:
    """The optimum in the vaulter's units (``si``: ``Optimum.to_physical``), or as JSON with the model's numbers."""
    if as_json:
        print(json.dumps(_with_physical(res, si), indent=2))
        return
    what = f"E[h] - {res.k:g} std[h]" if res.objective_name == "mean-kstd" else f"P(h > {si['height_m']:g} m)"
    print(f"robust takeoff: maximise {what} by {res.method}")
    rows = [(f"optimum {n}", f"{v:.6g}") for n, v in si["x"].items()]
    rows += [(f"zero-spread optimum {n}", f"{v:.6g}") for n, v in si["deterministic_x"].items()]
    if res.objective_name == "mean-kstd":
        rows.append(("objective (method)", f"{si['objective_m']:.4f} m"))
        if si["objective_mc_m"] is not None:
            rows.append(
                (f"objective (MC, n = {res.n_mc})", f"{si['objective_mc_m']:.4f} +- {si['objective_mc_se_m']:.2g} m")
            )
    else:
        rows.append(("objective (method)", f"{res.objective:.6f}"))
        if res.objective_mc is not None:
            rows.append((f"objective (MC, n = {res.n_mc})", f"{res.objective_mc:.6f} +- {res.objective_mc_se:.2g}"))
    rows.append(("apex mean, std", f"{si['apex_mean_m']:.4f} m, {si['apex_std_m']:.4f} m"))
    print(_table(rows))


def _design_text(name: str, value: float) -> str:
    return f"{value:.6f} rad ({math.degrees(value):.3f} deg)" if name == "theta0" else f"{value:.6g}"


#: what the spread options name under a vaulter (the model's parameters: their coefficients of variation are
#: those of the SI quantities, to first order for the stiffness)
_SI_SPREAD = (
    "; the random parameters (of {options}) keep the model's names: vartheta0 is the run-up "
    "speed at the given pole (the same coefficient of variation as the speed), eps = m g/(k R0) the pole (a cv "
    "of eps is, to first order, that of the stiffness), theta0 the plant angle"
)


def _add_si(
    p,
    output: str = "the output is in metres and seconds",
    spread: str | None = "--sigma, --random",
    instead: bool = True,
) -> None:
    """The vaulter in SI units (:func:`_vaulter` reads them); ``spread``: the command's spread options (None: none);
    ``instead``: the command also takes the model's --eps --theta0 --vartheta0, which these replace."""
    from .athlete.vaulter import PRESETS

    si = p.add_argument_group(
        "the vaulter in SI units",
        ("instead of --eps --theta0 --vartheta0; " if instead else "")
        + "the one of --speed, --plant-angle, --stiffness left out is solved for, and "
        + output
        + (_SI_SPREAD.format(options=spread) if spread else ""),
    )
    si.add_argument("--mass", type=number, default=None, help="the athlete's mass (kg)")
    si.add_argument("--pole-length", type=number, default=None, help="the spring's free length R0, about the grip (m)")
    si.add_argument("--speed", type=number, default=None, help="run-up speed (m/s)")
    si.add_argument("--plant-angle", type=angle, default=None, help="pole angle at the plant: radians, or 30deg")
    si.add_argument("--stiffness", type=number, default=None, help="the pole's chord stiffness (N/m)")
    si.add_argument("--g", type=number, default=None, help="gravitational acceleration (m/s^2, default 9.81)")
    si.add_argument("--preset", choices=tuple(PRESETS), default=None, help="a documented athlete; options override it")
    si.add_argument(
        "--solve-for", choices=("speed", "plant-angle", "stiffness"), default=None, help="the quantity to solve for"
    )


def _add_spread(p) -> None:
    p.add_argument(
        "--sigma",
        default="0.05",
        help="relative std of each random parameter, e.g. 0.05, or per parameter eps=0.05,vartheta0=0.1",
    )
    p.add_argument("--eps", type=number, default=None, help="nominal static deflection (default 0.1)")
    p.add_argument("--theta0", type=angle, default=None, help="nominal plant angle (default 30deg)")
    p.add_argument("--vartheta0", type=number, default=None, help="nominal run-up speed (default: the ideal takeoff)")
    p.add_argument(
        "--random", default="eps,vartheta0", help="comma-separated random parameters (default eps,vartheta0)"
    )
    p.add_argument("--dt", type=number, default=1e-3, help="RK4 step (default 1e-3)")
    p.add_argument("--seed", type=integer, default=0, help="random seed (default 0)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--out", metavar="FILE", help="also write the result as JSON into FILE")


def _cmd_reproduce(args) -> int:
    from .reproduce import FILES, reproduce

    outputs.check_files(args.out, FILES, "--out")

    def progress(msg: str) -> None:
        print(f"[reproduce] {msg}", file=sys.stderr, flush=True)

    summary = reproduce(args.out, n=args.n, seed=args.seed, progress=progress, vaulter=args.vaulter)
    print("table 2 (seconds):")
    for row in summary["table2"]:
        print(
            f"  {row['method']:<26} wall {row['wall_median_s']:.4f}  cpu {row['cpu_median_s']:.4f}  "
            f"first call {row['first_call_s']:.3f}"
        )
    return 0


def _map_athlete(args):
    """The athlete of an SI map (``--mass``, ``--pole-length``, ``--g`` with ``--stiffness`` and
    ``--plant-angle`` axes), or None for a nondimensional one; the two kinds of axes do not mix."""
    si = [name for name in ("stiffness", "plant_angle", "mass", "pole_length") if getattr(args, name) is not None]
    if not si:
        return None
    if args.eps is not None or args.theta0 is not None:
        raise ValueError("give either --eps/--theta0 axes or the athlete's --stiffness/--plant-angle axes, got both")
    missing = [name for name in ("stiffness", "plant_angle", "mass", "pole_length") if getattr(args, name) is None]
    if missing:
        shown = ", ".join("--" + name.replace("_", "-") for name in missing)
        raise ValueError(f"an SI map needs --stiffness, --plant-angle, --mass and --pole-length; missing {shown}")
    from types import SimpleNamespace

    return SimpleNamespace(mass=args.mass, pole_length=args.pole_length, g=args.g)  # what to_physical reads


def _grid_axis(text: str, parse, name: str) -> np.ndarray:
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


def _cmd_map(args) -> int:
    from .maps.takeoff_map import MESSAGES, takeoff_map
    from .plots.takeoff_map import FILES, write_map

    if args.out:
        outputs.check_files(args.out, FILES, "--out")
    _check_plot(args)
    athlete = _map_athlete(args)
    if athlete is None:
        eps = _grid_axis("0.05:0.2:16" if args.eps is None else args.eps, number, "--eps")
        theta0 = _grid_axis(
            "20deg:40deg:21" if args.theta0 is None else args.theta0, lambda text: _theta0(angle(text)), "--theta0"
        )
        res = takeoff_map(eps, theta0, dt=args.dt, t_max=args.t_max, search=args.search)
    else:
        stiffness = _grid_axis(args.stiffness, number, "--stiffness")
        plant_angle = _grid_axis(args.plant_angle, angle, "--plant-angle")
        res = takeoff_map(
            stiffness=stiffness,
            plant_angle=plant_angle,
            dt=args.dt,
            t_max=args.t_max,
            search=args.search,
            mass=athlete.mass,
            pole_length=athlete.pole_length,
            g=athlete.g,
        )
    axes = ("eps", "theta0") if athlete is None else ("stiffness", "plant angle")
    print(f"takeoff map: {res.shape[0]} {axes[0]} x {res.shape[1]} {axes[1]}, {res.elapsed_s:.2f} s")
    print(_table([(f"{n} point(s)", reason) for reason, n in res.reasons().items()]))
    ok = res.status == 0
    reasons = [r for c, r in MESSAGES.items() if c and r in res.reasons()]
    _all_failed("no point of the map has an ideal takeoff", int((~ok).sum()), ok.size, reasons)
    if ok.any() and athlete is None:
        print(
            f"  vartheta0 from {np.nanmin(res.vartheta0):.6g} to {np.nanmax(res.vartheta0):.6g}; "
            f"apex from {np.nanmin(res.apex_height):.6g} to {np.nanmax(res.apex_height):.6g}"
        )
    elif ok.any():
        si = res.to_physical()  # the map's own athlete
        print(
            f"  run-up speed from {np.nanmin(si['speed_mps']):.3f} to {np.nanmax(si['speed_mps']):.3f} m/s; "
            f"apex from {np.nanmin(si['apex_height_m']):.3f} to {np.nanmax(si['apex_height_m']):.3f} m"
        )
    if args.out:
        paths = write_map(res, args.out)  # an SI map writes its SI columns
        print(f"wrote {', '.join(map(str, paths))}", file=sys.stderr)
    from .plots.takeoff_map import takeoff_map_figure

    _draw(args, lambda: takeoff_map_figure(res))
    return 0


#: every command's --mode: one default (clearance and optimize, which have no --mode, are release mode)
MODE_DEFAULT = "release"
_MODE_HELP = (
    "release: each sample releases at its own tau_f and flies (the release outcomes, the apex among them); "
    "spring: each stays on the spring over [0, tau_f] of the nominal vault, as the paper's Figs. 3-5 "
    f"(default {MODE_DEFAULT}, in every command)"
)


def _add_mode(p) -> None:
    p.add_argument("--mode", choices=("release", "spring"), default=MODE_DEFAULT, help=_MODE_HELP)


def _add_stochastic(p, files: str = "<method>.json and <method>.csv") -> None:
    p.add_argument(
        "--sigma",
        default=None,
        help="relative std of each random parameter (Gaussian), e.g. 0.05 (the default), or per parameter "
        "eps=0.05,vartheta0=0.1",
    )
    p.add_argument(
        "--dist",
        action="append",
        metavar="NAME=FORM",
        help="the distribution of one random parameter instead of --sigma (repeatable; the names given are the "
        "random parameters), FORM one of normal:CV, lognormal:CV, uniform:CV, uniform:LOW:HIGH, "
        "truncnormal:CV:LOW:HIGH (mean = the nominal value), e.g. --dist eps=lognormal:0.1",
    )
    p.add_argument(
        "--correlation",
        action="append",
        metavar="A,B=RHO",
        help="correlation of two random parameters (a Gaussian copula; repeatable, pairs not given are "
        "uncorrelated), e.g. --correlation eps,vartheta0=0.5",
    )
    p.add_argument("--eps", type=number, default=None, help="nominal static deflection (default 0.1)")
    p.add_argument("--theta0", type=angle, default=None, help="nominal plant angle (default 30deg)")
    p.add_argument("--vartheta0", type=number, default=None, help="nominal run-up speed (default: the ideal takeoff)")
    p.add_argument(
        "--random", default=None, help="comma-separated random parameters of --sigma (default eps,vartheta0)"
    )
    _add_mode(p)
    p.add_argument("--dt", type=number, default=1e-3, help="RK4 step (default 1e-3)")
    p.add_argument("--out", metavar="DIR", help=f"write {files} into DIR (created if missing)")
    _add_si(p, "the output is in metres and seconds, the files carry both", spread="--sigma, --random, --dist")


def _add_execution(p) -> None:
    """``--scheduler`` and ``--quiet``: where a long ensemble runs, and whether it shows its progress."""
    p.add_argument(
        "--scheduler",
        metavar="local[:N]|tcp://HOST:PORT",
        help="run on Dask: 'local' starts a local cluster of N worker processes (default and at most: one per "
        "core) and stops them afterwards; an address uses a running `dask scheduler` (needs the distributed extra: make extras EXTRAS=distributed)",
    )
    p.add_argument(
        "--worker-timeout",
        metavar="SECONDS",
        type=number,
        default=60.0,
        help="with --scheduler: give up after this long without a worker (default 60; says so after 2 s)",
    )
    p.add_argument(
        "--quiet", action="store_true", help="no progress bar (otherwise shown on a terminal after about 2 s)"
    )


class _Parser(argparse.ArgumentParser):
    """argparse with its errors as one line (no usage block) and exit status 2."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


_DEBUG_HELP = (
    f"on an error, show the Python traceback (for bug reports; the exit status stays the same; also {DEBUG_ENV}=1)"
)
_EPILOG = (
    f"Exit status: 0 done, 1 failed while running (also when every point or sample of the run failed), 2 usage "
    f"error (found before computing), 130 interrupted (Ctrl-C), 143 terminated (SIGTERM); every error is one line "
    f"on stderr, and no output file is left half-written. --debug or {DEBUG_ENV}=1 also shows the traceback, "
    f"with the same exit status."
)


def build_parser() -> argparse.ArgumentParser:
    from .athlete.vaulter import PRESETS
    from .model.takeoff import UNKNOWNS

    parser = _Parser(
        prog="polevault",
        description="Pole-vault spring-mass model (Perturbation Method for Dynamic Analysis of Pole Vaulting): "
        "takeoff solver, Monte Carlo and perturbation uncertainty propagation.",
        epilog=_EPILOG,
    )
    parser.add_argument("--version", action="version", version=f"polevault {__version__}")
    parser.add_argument("--debug", dest="debug_all", action="store_true", help=_DEBUG_HELP)
    common = _Parser(add_help=False)
    common.add_argument("--debug", action="store_true", help=_DEBUG_HELP)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser(
        "takeoff",
        help="solve the ideal takeoff (x' = 0 at release) and print it",
        parents=[common],
        description="Solve the takeoff boundary-value problem by Newton shooting.",
        epilog=_EPILOG,
    )
    # eps and theta0 default to None here so that, for the unknown, only a value the user gave is a start
    p.add_argument("--eps", type=number, default=None, help="static deflection over free length (default 0.1)")
    p.add_argument(
        "--theta0",
        type=angle,
        default=None,
        help="plant angle from the horizontal: radians, or degrees as 30deg (default 30deg)",
    )
    p.add_argument("--vartheta0", type=number, default=None, help="run-up speed; needed when solving for theta0 or eps")
    p.add_argument(
        "--unknown",
        choices=UNKNOWNS,
        default=None,
        help="which parameter to solve for (default vartheta0); its own option, if given, is "
        "Newton's start, else the only takeoff in its search range is wanted",
    )
    p.add_argument("--dt", type=number, default=1e-3, help="RK4 step (default 1e-3)")
    p.add_argument(
        "--t-max", type=number, default=30.0, help="horizon within which the release must happen (default 30)"
    )
    _add_si(p, spread=None)
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument(
        "--plot",
        metavar="FILE",
        help="also draw the trajectory (the paper's Fig. 2) into FILE; its extension "
        "(.png, .pdf, .svg, ...) sets the format",
    )
    p.set_defaults(func=_cmd_takeoff)

    p = sub.add_parser(
        "vault",
        help="an athlete's own vault (its pole, speed and plant angle, ideal or not) in metres and seconds",
        parents=[common],
        description="The release-mode vault of one athlete: release time, position and speed, free-flight apex "
        "and spring peak in SI.  Unlike takeoff, the athlete need not take off ideally.",
        epilog=_EPILOG,
    )
    _add_si(p, spread=False, instead=False)
    p.add_argument("--dt", type=number, default=1e-3, help="RK4 step, in units of sqrt(m/k) (default 1e-3)")
    p.add_argument(
        "--t-max", type=number, default=30.0, help="horizon for the release, in units of sqrt(m/k) (default 30)"
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--out", metavar="FILE", help="also write the result as JSON into FILE, e.g. out/vault.json")
    p.add_argument("--plot", metavar="FILE", help="draw the trajectory in metres into FILE, e.g. out/vault.png")
    p.set_defaults(func=_cmd_vault)

    p = sub.add_parser(
        "mc",
        help="Monte Carlo moments of x(t), y(t) (and release outcomes)",
        description="Mean and std of x(t), y(t) (and in release mode of the release outcomes) over n samples of "
        "the random parameters drawn from counter-based streams (bit-identical for any chunking or thread count), "
        "with standard errors; --scheduler runs them on Dask.",
        parents=[common],
        epilog=_EPILOG,
    )
    _add_stochastic(p)
    _add_plot(p, "the mean +- std of y(t) and its std (as the paper's Fig. 4)")
    p.add_argument("--n", type=integer, default=3000, help="number of samples (default 3000)")
    p.add_argument("--seed", type=integer, default=0, help="random seed (default 0)")
    _add_execution(p)
    p.set_defaults(func=_cmd_mc)

    p = sub.add_parser(
        "pm",
        help="perturbation-method moments (order 1 or 2)",
        description="Mean and std of x(t), y(t) (and the release outcomes) from the Taylor expansion in the random "
        "parameters: one trajectory augmented with its first (and second) parameter derivatives, and the variance "
        "share of each parameter.",
        parents=[common],
        epilog=_EPILOG,
    )
    _add_stochastic(p)
    _add_plot(p, "the mean +- std of y(t) and its std (as the paper's Fig. 4)")
    p.add_argument("--order", type=integer, default=1, metavar="{1,2}", help="Taylor order (default 1)")
    p.set_defaults(func=_cmd_pm)

    p = sub.add_parser(
        "collocation",
        help="Gauss-Hermite stochastic collocation moments (q^d deterministic runs)",
        description="Mean and std of x(t), y(t) (and the release outcomes) by a tensor Gauss rule of q nodes per "
        "random parameter (Gauss-Hermite for Gaussians): q^d deterministic runs, the most accurate per run for "
        "two or three parameters.",
        parents=[common],
        epilog=_EPILOG,
    )
    _add_stochastic(p)
    _add_plot(p, "the mean +- std of y(t) and its std (as the paper's Fig. 4)")
    p.add_argument("--q", type=integer, default=5, help="nodes per random parameter (default 5)")
    p.set_defaults(func=_cmd_collocation)

    p = sub.add_parser(
        "sweep",
        help="uncertainty moments over a full-factorial grid of parameters (one row per point)",
        description="One study per point of a full-factorial --grid (eps, theta0, vartheta0, sigma, cv, or an "
        "athlete's SI quantities): its takeoff and the mean and std of each output by --method, one row per point; "
        "a point that fails keeps its row with the reason (the command fails if every point does).",
        parents=[common],
        epilog=_EPILOG,
    )
    p.add_argument(
        "--grid",
        action="append",
        required=True,
        metavar="NAME=A:B:N",
        help="a swept parameter (eps, vartheta0, theta0, sigma, cv; with the SI options the vaulter's mass, "
        "pole_length, speed, plant_angle, stiffness in kg, m, m/s, rad, N/m): N points from A to B, or v1,v2,...; "
        "repeat for a full-factorial grid (theta0 and plant_angle take 25deg)",
    )
    p.add_argument("--method", choices=("pm1", "pm2", "collocation", "mc"), default="pm1", help="default pm1")
    p.add_argument(
        "--outputs", default="apex", help="comma-separated: release outcomes (apex, tau_f, ...) or x, y (default apex)"
    )
    p.add_argument("--sigma", default=None, help="relative std of each random parameter (default 0.05)")
    p.add_argument("--eps", type=number, default=None, help="nominal static deflection when not swept (default 0.1)")
    p.add_argument("--theta0", type=angle, default=None, help="nominal plant angle when not swept (default 30deg)")
    p.add_argument("--vartheta0", type=number, default=None, help="nominal run-up speed (default: the ideal takeoff)")
    p.add_argument("--random", default=None, help="comma-separated random parameters (default eps,vartheta0)")
    _add_mode(p)
    p.add_argument("--dt", type=number, default=None, help="RK4 step (default 1e-3)")
    p.add_argument("--n", type=integer, default=3000, help="Monte Carlo samples per point (default 3000)")
    p.add_argument("--q", type=integer, default=5, help="collocation nodes per random parameter (default 5)")
    p.add_argument("--seed", type=integer, default=0, help="Monte Carlo seed (default 0)")
    p.add_argument(
        "--out", metavar="DIR", help="write sweep.json, sweep.csv (and sweep.png when two parameters vary) into DIR"
    )
    _add_plot(p, "the heat map of the first output's mean over the two swept parameters")
    _add_si(
        p,
        "each point is that athlete's vault, its unknown (speed, plant angle or stiffness) the ideal takeoff of each point; the output is in SI units",
    )
    _add_execution(p)
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser(
        "map",
        help="ideal takeoff speed and apex over a grid of eps x theta0 (CSV, JSON and a contour figure)",
        description="The ideal takeoff (x' = 0 at release) at every point of a grid of eps x theta0, or of one "
        "athlete's pole stiffness x plant angle: run-up speed, release time, apex and spring peak, and why a point "
        "has no takeoff (the command fails if no point has one).",
        parents=[common],
        epilog=_EPILOG,
    )
    p.add_argument("--eps", default=None, help="eps axis as A:B:N (default 0.05:0.2:16)")
    p.add_argument("--theta0", default=None, help="plant angles as A:B:N, e.g. 20deg:40deg:21 (the default)")
    si = p.add_argument_group(
        "one athlete in SI units",
        "instead of --eps/--theta0: the pole stiffness and plant angle axes of one athlete, e.g. --mass 80 "
        "--pole-length 5 --stiffness 1200:2400:25 --plant-angle 24deg:36deg:13; the output is in SI beside the "
        "model's numbers (eps = m g / (k R0))",
    )
    si.add_argument("--stiffness", default=None, metavar="A:B:N", help="pole stiffness axis k in N/m")
    si.add_argument("--plant-angle", default=None, metavar="A:B:N", help="plant angle axis, rad or e.g. 30deg")
    si.add_argument("--mass", type=number, default=None, help="the athlete's mass in kg")
    si.add_argument("--pole-length", type=number, default=None, help="the pole's (grip) length R0 in m")
    si.add_argument("--g", type=number, default=9.81, help="gravity in m/s^2 (default 9.81)")
    p.add_argument("--dt", type=number, default=1e-3, help="RK4 step (default 1e-3)")
    p.add_argument("--t-max", type=number, default=30.0, help="horizon of each release (default 30)")
    p.add_argument(
        "--search",
        choices=("scan", "continuation"),
        default="continuation",
        help="continuation (default): each grid column at once from the roots of the solved columns, "
        "the full search only where that fails; scan: solve_takeoff's full search at every point (it also "
        "finds a second takeoff appearing between neighbours; some 100 times slower)",
    )
    p.add_argument("--out", metavar="DIR", help="write takeoff_map.json, .csv and .png into DIR")
    _add_plot(p, "the contours of vartheta0 and the apex over the grid (the --out figure)")
    p.set_defaults(func=_cmd_map)

    p = sub.add_parser(
        "sobol",
        help="Sobol first-order and total indices (polynomial chaos on the collocation rule, or Monte Carlo)",
        description="Global sensitivity: the share of each output's variance a random parameter explains alone "
        "(first-order index) and with its interactions (total index), by polynomial chaos on the q^d collocation "
        "rule or by the Monte Carlo Saltelli design with bootstrap confidence intervals.",
        parents=[common],
        epilog=_EPILOG,
    )
    _add_stochastic(p, files="sobol.json, sobol.csv (release outcomes) and sobol_t.csv (x, y)")
    p.add_argument(
        "--method",
        choices=("collocation", "mc"),
        default="collocation",
        help="collocation: polynomial chaos on q^d Gauss nodes (default); mc: Saltelli design, n (d + 2) runs",
    )
    p.add_argument("--q", type=integer, default=7, help="collocation nodes per random parameter (default 7)")
    p.add_argument("--n", type=integer, default=2**14, help="Monte Carlo base samples (default 16384)")
    p.add_argument(
        "--outputs",
        default=None,
        help="comma-separated outputs: x, y and in release mode tau_f, x_f, y_f, xdot_f, ydot_f, apex (default all)",
    )
    p.add_argument("--seed", type=integer, default=0, help="random seed of mc and its bootstrap (default 0)")
    p.add_argument("--n-boot", type=integer, default=200, help="bootstrap replicates of mc (default 200)")
    _add_plot(p, "the indices: a bar chart of the release outcomes', or those of x(t), y(t) over time")
    _add_execution(p)
    p.set_defaults(func=_cmd_sobol)

    p = sub.add_parser(
        "clearance",
        help="how likely is a clearance: P(apex > HEIGHT) under the spread",
        description="P(free-flight apex > HEIGHT) by Monte Carlo, the perturbation method's normal "
        "approximation, or sampling the apex's polynomial chaos (collocation).",
        parents=[common],
        epilog=_EPILOG,
    )
    p.add_argument("height", type=number, help="the bar, over the pole length R0 (in metres with the SI options)")
    p.add_argument("--method", default="mc", help="mc, pm1, pm2 or collocation (default mc)")
    p.add_argument("--n", type=integer, default=100_000, help="MC samples or surrogate draws (default 100000)")
    p.add_argument("--q", type=integer, default=7, help="collocation nodes per random parameter (default 7)")
    _add_spread(p)
    _add_si(p, "HEIGHT is in metres")
    p.set_defaults(func=_cmd_clearance)

    p = sub.add_parser(
        "optimize",
        help="robust takeoff: the plant angle (and pole) maximising E[h] - k std[h] or P(h > H)",
        description="The design (plant angle, pole, ...) maximising E[h] - k std[h] of the free-flight apex h, "
        "or P(h > HEIGHT), under the spread, at the athlete's run-up speed; checked by Monte Carlo and set beside "
        "the optimum at zero spread.",
        parents=[common],
        epilog=_EPILOG,
    )
    p.add_argument(
        "--design",
        default=None,
        help="comma-separated design variables (default theta0; with the SI options plant_angle, stiffness or speed, "
        "default plant_angle)",
    )
    p.add_argument("--objective", default="mean-kstd", help="mean-kstd (default) or clearance")
    p.add_argument("--k", type=number, default=1.0, help="k of E[h] - k std[h] (default 1)")
    p.add_argument("--height", type=number, default=None, help="the bar of objective clearance (over R0)")
    p.add_argument("--bounds", default=None, help="name=low:high pairs, e.g. theta0=20deg:50deg,eps=0.05:0.3")
    p.add_argument("--method", default="pm1", help="pm1 (default), pm2 or collocation")
    p.add_argument("--q", type=integer, default=5, help="collocation nodes per random parameter (default 5)")
    p.add_argument(
        "--check-n", type=integer, default=100_000, help="Monte Carlo check samples (default 100000; 0: none)"
    )
    p.add_argument("--plot", metavar="FILE", help="draw the objective along each design variable into FILE")
    _add_spread(p)
    _add_si(p, "--bounds are in their SI units and --height in metres")
    p.set_defaults(func=_cmd_optimize)

    p = sub.add_parser(
        "reproduce",
        help="reproduce the paper: fig2.png ... fig8.png, table2.csv, summary.json, report.md",
        description="Reproduce the paper's takeoff, Figs. 2-5 and Table 2, plus the apex distribution (Fig. 6) "
        "and the Sobol indices (Figs. 7, 8): writes fig2.png ... fig8.png, table2.csv, summary.json and report.md.",
        parents=[common],
        epilog=_EPILOG,
    )
    p.add_argument("--out", default="out", help="output directory (default out/, created if missing)")
    p.add_argument("--n", type=integer, default=3000, help="Monte Carlo samples per run (default 3000, as the paper)")
    p.add_argument("--seed", type=integer, default=0, help="random seed (default 0)")
    p.add_argument(
        "--vaulter",
        choices=tuple(PRESETS),
        default=None,
        help="also put the results in metres and seconds for this athlete beside real vaults (report.md)",
    )
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser(
        "reality",
        help="the model in metres and seconds beside published measurements of real vaults",
        description="The paper's vault and a vaulter's ideal takeoff in SI, the model's dh/dV against Linthorne & "
        "Weetman (2012) and the world record; nothing is fitted.",
        parents=[common],
        epilog=_EPILOG,
    )
    p.add_argument("--vaulter", choices=tuple(PRESETS), default="elite-men", help="the athlete (default elite-men)")
    p.add_argument("--json", action="store_true", help="print the comparison as JSON")
    p.set_defaults(func=_cmd_reality)
    return parser


def _negative_values_attached(argv: list[str]) -> list[str]:
    """``--theta0 -5deg`` as ``--theta0=-5deg``: argparse takes a value starting with "-" for an option
    unless it is a plain negative number; any number must reach the library to be rejected by its rule."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        tok = argv[i]
        if tok == "--":
            return out + argv[i:]
        if tok.startswith("--") and "=" not in tok and i + 1 < len(argv) and _NEGATIVE_VALUE.match(argv[i + 1]):
            out.append(f"{tok}={argv[i + 1]}")
            i += 2
            continue
        out.append(tok)
        i += 1
    return out


@contextmanager
def _warnings_as_lines(prog: str):
    """Library warnings as one line each (``polevault mc: warning: ...``), not file:line plus source."""

    def show(message, category, filename, lineno, file=None, line=None):
        print(f"{prog}: warning: {_line(message)}", file=sys.stderr, flush=True)

    previous = warnings.showwarning
    warnings.showwarning = show
    try:
        yield
    finally:
        warnings.showwarning = previous


class _Terminated(BaseException):
    """SIGTERM as an exception, so the outputs in progress are discarded as on Ctrl-C."""


@contextmanager
def _sigterm_raises():
    if threading.current_thread() is not threading.main_thread():  # signal handlers live in the main thread
        yield
        return

    def terminate(signum, frame):
        raise _Terminated

    previous = signal.signal(signal.SIGTERM, terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _ignore_further_interrupts() -> None:
    """After the interrupt is reported, the process only exits: a second Ctrl-C (or SIGINT) arriving while
    the cluster's threads and processes wind down would raise KeyboardInterrupt outside ``main`` and end
    the process by SIGINT instead of status 130 (seen once in the suite as a returncode of -2)."""
    from .runtime.environment import (
        started_as_command,  # only the command's own process: a caller of main() keeps its Ctrl-C
    )

    if started_as_command() and threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _line(message, limit: int = 400) -> str:
    """``message`` on one line, cut at ``limit`` characters (a Numba typing error runs to pages)."""
    text = " ".join(part.strip() for part in str(message).splitlines() if part.strip())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _failure(err: BaseException) -> str:
    """One line for an exception that is not a usage error."""
    if isinstance(err, MemoryError):
        return f"out of memory{f' ({_line(err)})' if str(err) else ''}"
    # IntegrationError, Newton not converging; disk, permissions, a scheduler not answering; an optional
    # dependency not installed (the message names the extra)
    if isinstance(err, (RuntimeError, OSError, ImportError)):
        return _line(err) or type(err).__name__
    return f"internal error {type(err).__name__}: {_line(err)} (please report it; --debug shows the traceback)"


def _check_empty_values(args) -> None:
    """An empty value (``--out "$DIR"`` with DIR unset, ``--design ""``) is an error, not the option's default
    or "no output"."""
    for option in ("out", "plot"):
        value = getattr(args, option, None)
        if isinstance(value, str) and not value.strip():
            raise ValueError(f"`--{option}` must be a path, got {value!r}")
    for dest, value in vars(args).items():
        if dest in ("command", "func"):
            continue
        for v in value if isinstance(value, list) else [value]:
            if isinstance(v, str) and not v.strip():
                raise ValueError(f"`{_flag(dest)}` must not be empty, got {v!r} (leave the option out for its default)")


def _all_failed(message: str, failed: int, count: int, reasons) -> None:
    """A run whose every point or sample failed is a failure (exit 1, no file written), not a table of NaN."""
    if count and failed == count:
        first = next(iter(reasons), "")
        raise RuntimeError(f"{message} ({failed} of {count}){f'; first: {first}' if first else ''}")


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(_negative_values_attached(sys.argv[1:] if argv is None else list(argv)))
    prog = f"polevault {args.command}"
    debug = args.debug or args.debug_all or os.environ.get(DEBUG_ENV, "") not in ("", "0")
    with _warnings_as_lines(prog), _sigterm_raises():
        try:
            _check_empty_values(args)
            from .warm import compile_first_use  # the kernels `make reproduce` leaves to their first use

            compile_first_use(args.command, prog, getattr(args, "quiet", False), getattr(args, "method", None))
            return args.func(args)
        except ValueError as err:  # validation: the message names the parameter, the rule and the value
            if debug:  # the traceback too, but the same exit status: --debug must not change what a script sees
                traceback.print_exc()
            print(f"{prog}: error: {_line(err, 2000)}", file=sys.stderr)
            return EXIT_USAGE
        except KeyboardInterrupt:
            if debug:  # an uncaught KeyboardInterrupt would kill the process by SIGINT, not exit 130
                traceback.print_exc()
            print(f"{prog}: interrupted", file=sys.stderr)
            _ignore_further_interrupts()
            return EXIT_INTERRUPTED
        except _Terminated:
            print(f"{prog}: terminated", file=sys.stderr)
            return EXIT_TERMINATED
        except BrokenPipeError:  # stdout closed early (`polevault mc | head`): nothing left to say
            try:
                os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            except (OSError, ValueError):
                pass
            return EXIT_FAILED
        except Exception as err:
            if debug:
                raise
            print(f"{prog}: failed: {_failure(err)}", file=sys.stderr)
            return EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main())
