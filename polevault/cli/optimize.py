"""``polevault optimize``: the robust takeoff, the design maximising E[h] - k std[h] or P(h > H) under the
spread."""

from __future__ import annotations

import json
import math
import sys

from ..design import optimize
from ..runtime import outputs
from .arguments import bounds, declared, integer, number, shown
from .options import add_si, add_spread
from .plotting import check_plot
from .study import spread_and_vaulter
from .writers import table, with_physical, write_json

#: the defaults of the options, as the driver declares them
DEFAULTS = declared(optimize.optimize_takeoff, "design", "objective", "k", "method", "q", "check_n", "seed")

#: points of each design variable's objective profile drawn by --plot
PROFILE_POINTS = 41
#: the default design with the SI options: the vaulter's names of the driver's default design variables
SI_DESIGN = tuple({model: si for si, model in optimize.SI_DESIGN.items()}[name] for name in DEFAULTS["design"])


def register(add) -> None:
    p = add(
        "optimize",
        help="robust takeoff: the plant angle (and pole) maximising E[h] - k std[h] or P(h > H)",
        description="The design (plant angle, pole, ...) maximising E[h] - k std[h] of the free-flight apex h, "
        "or P(h > HEIGHT), under the spread, at the athlete's run-up speed; checked by Monte Carlo and set beside "
        "the optimum at zero spread.",
    )
    design, objective, k, method, q, check_n, seed = DEFAULTS.values()
    p.add_argument(
        "--design",
        default=None,
        help=f"comma-separated design variables (default {shown(design)}; with the SI options plant_angle, "
        f"stiffness or speed, default {shown(SI_DESIGN)})",
    )
    p.add_argument("--objective", default=objective, help=f"{objective} (default) or clearance")
    p.add_argument("--k", type=number, default=k, help=f"k of E[h] - k std[h] (default {shown(k)})")
    p.add_argument("--height", type=number, default=None, help="the bar of objective clearance (over R0)")
    p.add_argument("--bounds", default=None, help="name=low:high pairs, e.g. theta0=20deg:50deg,eps=0.05:0.3")
    p.add_argument("--method", default=method, help=f"{method} (default), pm2 or collocation")
    p.add_argument("--q", type=integer, default=q, help=f"collocation nodes per random parameter (default {q})")
    p.add_argument(
        "--check-n", type=integer, default=check_n, help=f"Monte Carlo check samples (default {check_n}; 0: none)"
    )
    p.add_argument("--plot", metavar="FILE", help="draw the objective along each design variable into FILE")
    add_spread(p, seed)
    add_si(p, "--bounds are in their SI units and --height in metres")
    p.set_defaults(func=_cmd_optimize)


def _cmd_optimize(args) -> int:
    check_plot(args)
    if args.out:
        outputs.check_file(args.out, "--out")
    spread, vaulter = spread_and_vaulter(args)
    if args.design is not None:
        design = tuple(name.strip() for name in args.design.split(","))
    else:
        design = DEFAULTS["design"] if vaulter is None else SI_DESIGN
    res = optimize.optimize_takeoff(
        design=design,
        objective=args.objective,
        k=args.k,
        height=args.height,
        bounds=bounds(args.bounds),
        method=args.method,
        q=args.q,
        check_n=args.check_n,
        seed=args.seed,
        profile_points=PROFILE_POINTS if args.plot else 0,
        **spread,
    )
    si = None if vaulter is None else res.to_physical(vaulter)
    if si is not None:  # a vaulter's
        _print_si_optimum(res, si, args.json)
    elif args.json:
        print(json.dumps(res.to_dict(), indent=2))
    else:
        _print_optimum(res)
    if args.plot:
        from ..plots.figures import save
        from ..plots.optimize import profile_figure

        save(profile_figure(res, vaulter), args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    write_json(args.out, with_physical(res, si))
    return 0


def _print_optimum(res) -> None:
    """The optimum in the model's numbers."""
    what = f"E[h] - {res.k:g} std[h]" if res.objective_name == "mean-kstd" else f"P(h > {res.height:g})"
    print(f"robust takeoff: maximise {what} by {res.method} over {', '.join(res.design)}")
    rows = [(f"optimum {n}", _design_text(n, v)) for n, v in res.x.items()]
    rows += [(f"zero-spread optimum {n}", _design_text(n, v)) for n, v in res.deterministic_x.items()]
    rows.append(("objective (method)", f"{res.objective:.6f}"))
    if res.objective_mc is not None:
        rows.append((f"objective (MC, n = {res.n_mc})", f"{res.objective_mc:.6f} +- {res.objective_mc_se:.2g}"))
    rows.append(("apex mean, std", f"{res.mean:.6f}, {res.std:.6f}"))
    rows.append(("iterations, evaluations", f"{res.iterations}, {res.evaluations} ({res.elapsed_s:.2f} s)"))
    print(table(rows))


def _print_si_optimum(res, si: dict, as_json: bool) -> None:
    """The optimum in the vaulter's units (``si``: ``Optimum.to_physical``), or as JSON with the model's numbers."""
    if as_json:
        print(json.dumps(with_physical(res, si), indent=2))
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
    print(table(rows))


def _design_text(name: str, value: float) -> str:
    return f"{value:.6f} rad ({math.degrees(value):.3f} deg)" if name == "theta0" else f"{value:.6g}"
