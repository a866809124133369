"""``polevault takeoff``: the ideal takeoff (x' = 0 at release), of the model's parameters or of an athlete."""

from __future__ import annotations

import json
import math
import sys

from ..model import takeoff
from .arguments import angle, declared, number, shown, shown_angle, theta0_of
from .athlete import athlete_rows, flight_rows, vaulter_of
from .options import EPS, THETA0, add_si
from .plotting import check_plot
from .writers import table

#: the defaults of the options, as the solver declares them (--unknown stays None: only a value the user gave
#: is Newton's start)
DEFAULTS = declared(takeoff.solve_takeoff, "unknown", "dt")


def register(add) -> None:
    p = add(
        "takeoff",
        help="solve the ideal takeoff (x' = 0 at release) and print it",
        description="Solve the takeoff boundary-value problem by Newton shooting.",
    )
    # eps and theta0 default to None here so that, for the unknown, only a value the user gave is a start
    p.add_argument(
        "--eps", type=number, default=None, help=f"static deflection over free length (default {shown(EPS)})"
    )
    p.add_argument(
        "--theta0",
        type=angle,
        default=None,
        help=f"plant angle from the horizontal: radians, or degrees as 30deg (default {shown_angle(THETA0)})",
    )
    p.add_argument("--vartheta0", type=number, default=None, help="run-up speed; needed when solving for theta0 or eps")
    p.add_argument(
        "--unknown",
        choices=takeoff.UNKNOWNS,
        default=None,
        help=f"which parameter to solve for (default {DEFAULTS['unknown']}); its own option, "
        "if given, is Newton's start, else the only takeoff in its search range is wanted",
    )
    dt = DEFAULTS["dt"]
    p.add_argument("--dt", type=number, default=dt, help=f"RK4 step (default {shown(dt)})")
    p.add_argument(
        "--t-max",
        type=number,
        default=takeoff.T_MAX,
        help=f"horizon within which the release must happen (default {shown(takeoff.T_MAX)})",
    )
    add_si(p, spread=None)
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument(
        "--plot",
        metavar="FILE",
        help="also draw the trajectory (the paper's Fig. 2) into FILE; its extension "
        "(.png, .pdf, .svg, ...) sets the format",
    )
    p.set_defaults(func=_cmd_takeoff)


def _cmd_takeoff(args) -> int:
    check_plot(args)
    vaulter = vaulter_of(args)
    if vaulter is not None:
        res = vaulter.takeoff(dt=args.dt, t_max=args.t_max)
        _print_si_takeoff(res, vaulter, args.json)
    else:
        theta0 = None if args.theta0 is None else theta0_of(args.theta0)
        unknown = args.unknown or DEFAULTS["unknown"]
        res = takeoff.solve_takeoff(
            args.eps, theta0, unknown=unknown, vartheta0=args.vartheta0, dt=args.dt, t_max=args.t_max
        )
        _print_takeoff(res, args.json)
    if args.plot:
        from ..plots.figures import save, trajectory_figure

        save(trajectory_figure(eps=res.eps, theta0=res.theta0, vartheta0=res.vartheta0, vaulter=vaulter), args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    return 0


def _print_takeoff(res, as_json: bool) -> None:
    if as_json:
        print(json.dumps(res.to_dict(), indent=2, default=float))
        return
    rel = res.release
    print(f"ideal takeoff (x' = 0 at release), solved for {res.unknown}:")
    rows = [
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
    if res.other_roots:
        rows.append((f"other {res.unknown} found", ", ".join(f"{u:.6g}" for u in res.other_roots)))
    print(table(rows))


def _print_si_takeoff(res, vaulter, as_json: bool) -> None:
    d = res.to_physical(vaulter)
    if as_json:
        print(json.dumps({"physical": d, "nondimensional": res.to_dict()}, indent=2, default=float))
        return
    solved = d["solved"]
    print(f"ideal takeoff (x' = 0 at release){f', solved for {solved}' if solved else ''}:")
    rows = [
        *athlete_rows(d, res, "  (solved)"),
        ("time scale sqrt(m/k)", f"{d['time_scale_s']:.6f} s"),
        ("release time", f"{d['release_time_s']:.4f} s"),
        ("release x, y", f"{d['release_x_m']:.4f} m, {d['release_y_m']:.4f} m"),
        ("release speed", f"{d['release_speed_mps']:.4f} m/s (x' = {d['release_xdot_mps']:.1e} m/s)"),
        *flight_rows(d),
    ]
    print(table(rows))
