"""``polevault map``: the ideal takeoff over a grid of eps x theta0, or of one athlete's pole stiffness x plant
angle (CSV, JSON and a contour figure)."""

from __future__ import annotations

import sys
from types import SimpleNamespace

import numpy as np

from ..maps import takeoff_map
from ..plots import takeoff_map as map_files
from ..runtime import outputs
from .arguments import angle, declared, flag, number, shown, theta0_of
from .execution import compile_first_use
from .grids import grid_axis
from .options import add_plot
from .plotting import check_plot, draw
from .process import all_failed
from .writers import table

#: the axes of a map given no --eps/--theta0 (the command line's own choice: the library wants its axes)
EPS_AXIS, THETA0_AXIS = "0.05:0.2:16", "20deg:40deg:21"
_SI_AXES = ("stiffness", "plant_angle", "mass", "pole_length")

#: the defaults of the options, as the driver declares them
DEFAULTS = declared(takeoff_map.takeoff_map, "g", "dt", "t_max", "search")


def register(add) -> None:
    p = add(
        "map",
        help="ideal takeoff speed and apex over a grid of eps x theta0 (CSV, JSON and a contour figure)",
        description="The ideal takeoff (x' = 0 at release) at every point of a grid of eps x theta0, or of one "
        "athlete's pole stiffness x plant angle: run-up speed, release time, apex and spring peak, and why a point "
        "has no takeoff (the command fails if no point has one).",
    )
    p.add_argument("--eps", default=None, help=f"eps axis as A:B:N (default {EPS_AXIS})")
    p.add_argument("--theta0", default=None, help=f"plant angles as A:B:N, e.g. {THETA0_AXIS} (the default)")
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
    g, dt, t_max, search = DEFAULTS.values()
    si.add_argument("--g", type=number, default=g, help=f"gravity in m/s^2 (default {shown(g)})")
    p.add_argument("--dt", type=number, default=dt, help=f"RK4 step (default {shown(dt)})")
    p.add_argument("--t-max", type=number, default=t_max, help=f"horizon of each release (default {shown(t_max)})")
    p.add_argument(
        "--search",
        choices=("scan", "continuation"),
        default=search,
        help=f"{search} (default): each grid column at once from the roots of the solved columns, "
        "the full search only where that fails; scan: solve_takeoff's full search at every point (it also "
        "finds a second takeoff appearing between neighbours; some 100 times slower)",
    )
    p.add_argument("--out", metavar="DIR", help="write takeoff_map.json, .csv and .png into DIR")
    add_plot(p, "the contours of vartheta0 and the apex over the grid (the --out figure)")
    p.set_defaults(func=_cmd_map)


def _cmd_map(args) -> int:
    if args.out:
        outputs.check_files(args.out, map_files.FILES, "--out")
    check_plot(args)
    athlete = _map_athlete(args)
    axes = _axes(args, athlete)
    compile_first_use(args)
    res = takeoff_map.takeoff_map(**axes, dt=args.dt, t_max=args.t_max, search=args.search)
    rows, columns = ("eps", "theta0") if athlete is None else ("stiffness", "plant angle")
    print(f"takeoff map: {res.shape[0]} {rows} x {res.shape[1]} {columns}, {res.elapsed_s:.2f} s")
    print(table([(f"{n} point(s)", reason) for reason, n in res.reasons().items()]))
    ok = res.status == 0
    reasons = [r for c, r in takeoff_map.MESSAGES.items() if c and r in res.reasons()]
    all_failed("no point of the map has an ideal takeoff", int((~ok).sum()), ok.size, reasons)
    if ok.any():
        _print_ranges(res, athlete)
    if args.out:
        paths = map_files.write_map(res, args.out)  # an SI map writes its SI columns
        print(f"wrote {', '.join(map(str, paths))}", file=sys.stderr)
    from ..plots.takeoff_map import takeoff_map_figure

    draw(args, lambda: takeoff_map_figure(res))
    return 0


def _map_athlete(args):
    """The athlete of an SI map (``--mass``, ``--pole-length``, ``--g`` with ``--stiffness`` and
    ``--plant-angle`` axes), or None for a nondimensional one; the two kinds of axes do not mix."""
    if all(getattr(args, name) is None for name in _SI_AXES):
        return None
    if args.eps is not None or args.theta0 is not None:
        raise ValueError("give either --eps/--theta0 axes or the athlete's --stiffness/--plant-angle axes, got both")
    missing = [name for name in _SI_AXES if getattr(args, name) is None]
    if missing:
        shown_missing = ", ".join(flag(name) for name in missing)
        raise ValueError(
            f"an SI map needs --stiffness, --plant-angle, --mass and --pole-length; missing {shown_missing}"
        )
    return SimpleNamespace(mass=args.mass, pole_length=args.pole_length, g=args.g)  # what to_physical reads


def _axes(args, athlete) -> dict:
    """The keywords of ``takeoff_map`` for the axes given (the model's or the athlete's), parsed before any
    kernel compiles or runs."""
    if athlete is None:
        eps = grid_axis(EPS_AXIS if args.eps is None else args.eps, number, "--eps")
        theta0 = grid_axis(
            THETA0_AXIS if args.theta0 is None else args.theta0, lambda text: theta0_of(angle(text)), "--theta0"
        )
        return {"eps": eps, "theta0": theta0}
    return {
        "stiffness": grid_axis(args.stiffness, number, "--stiffness"),
        "plant_angle": grid_axis(args.plant_angle, angle, "--plant-angle"),
        "mass": athlete.mass,
        "pole_length": athlete.pole_length,
        "g": athlete.g,
    }


def _print_ranges(res, athlete) -> None:
    """The range of the run-up speed and the apex over the points with a takeoff."""
    if athlete is None:
        print(
            f"  vartheta0 from {np.nanmin(res.vartheta0):.6g} to {np.nanmax(res.vartheta0):.6g}; "
            f"apex from {np.nanmin(res.apex_height):.6g} to {np.nanmax(res.apex_height):.6g}"
        )
        return
    si = res.to_physical()  # the map's own athlete
    print(
        f"  run-up speed from {np.nanmin(si['speed_mps']):.3f} to {np.nanmax(si['speed_mps']):.3f} m/s; "
        f"apex from {np.nanmin(si['apex_height_m']):.3f} to {np.nanmax(si['apex_height_m']):.3f} m"
    )
