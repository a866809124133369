"""``polevault sweep``: uncertainty moments over a full-factorial grid of parameters, one row per point."""

from __future__ import annotations

import json
import sys

from ..design import sweeps
from ..runtime import outputs
from .arguments import declared, flag, integer, shown, sigma
from .athlete import vaulter_of
from .execution import client_of, progress_of
from .grids import grid
from .options import RANDOM, SIGMA, add_dt, add_execution, add_mode, add_nominal, add_plot, add_seed, add_si
from .plotting import check_plot
from .process import all_failed
from .study import nominal_args, random_names
from .writers import json_number, with_physical

#: the defaults of the options, as the driver declares them
DEFAULTS = declared(sweeps.sweep, "method", "outputs", "n", "q", "seed")


def register(add) -> None:
    p = add(
        "sweep",
        help="uncertainty moments over a full-factorial grid of parameters (one row per point)",
        description="One study per point of a full-factorial --grid (eps, theta0, vartheta0, sigma, cv, or an "
        "athlete's SI quantities): its takeoff and the mean and std of each output by --method, one row per point; "
        "a point that fails keeps its row with the reason (the command fails if every point does).",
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
    method, outs, n, q, seed = DEFAULTS.values()
    p.add_argument("--method", choices=("pm1", "pm2", "collocation", "mc"), default=method, help=f"default {method}")
    p.add_argument(
        "--outputs",
        default=shown(outs),
        help=f"comma-separated: release outcomes (apex, tau_f, ...) or x, y (default {shown(outs)})",
    )
    p.add_argument("--sigma", default=None, help=f"relative std of each random parameter (default {shown(SIGMA)})")
    add_nominal(p, " when not swept")
    p.add_argument("--random", default=None, help=f"comma-separated random parameters (default {shown(RANDOM)})")
    add_mode(p)
    add_dt(p, default=None)
    p.add_argument("--n", type=integer, default=n, help=f"Monte Carlo samples per point (default {n})")
    p.add_argument("--q", type=integer, default=q, help=f"collocation nodes per random parameter (default {q})")
    add_seed(p, seed, "Monte Carlo seed")
    p.add_argument(
        "--out", metavar="DIR", help="write sweep.json, sweep.csv (and sweep.png when two parameters vary) into DIR"
    )
    add_plot(p, "the heat map of the first output's mean over the two swept parameters")
    add_si(
        p,
        "each point is that athlete's vault, its unknown (speed, plant angle or stiffness) the ideal takeoff of each point; the output is in SI units",
    )
    add_execution(p)
    p.set_defaults(func=_cmd_sweep)


def _cmd_sweep(args) -> int:
    points = grid(args.grid)
    files = ["sweep.json", "sweep.csv"] + (["sweep.png"] if sum(len(v) > 1 for v in points.values()) == 2 else [])
    paths = outputs.check_files(args.out, files, "--out") if args.out else []
    check_plot(args)
    if args.plot and "sweep.png" not in files:
        varying = [name for name, values in points.items() if len(values) > 1]
        raise ValueError(f"`--plot` draws a heat map over two swept parameters, got {len(varying)} that vary")
    vaulter = _sweep_vaulter(args, points)
    given = _given(args, vaulter)
    with client_of(args) as client:
        res = sweeps.sweep(
            points,
            method=args.method,
            outputs=tuple(o.strip() for o in args.outputs.split(",")),
            n=args.n,
            q=args.q,
            seed=args.seed,
            mode=args.mode,
            client=client,
            worker_timeout=args.worker_timeout,
            progress=progress_of(args),
            **given,
        )
    columns, rows = (res.columns, res.rows) if vaulter is None else res.si_table(vaulter)
    _print_sweep(res, columns, rows, vaulter)
    all_failed("every point of the sweep failed", len(res.failed), len(res.rows), (r["reason"] for r in res.failed))
    if paths:
        _write_sweep(res, paths, vaulter)
    if args.plot:
        res.heatmap(_heat_value(res, vaulter), args.plot, vaulter=vaulter)
        print(f"wrote {args.plot}", file=sys.stderr)
    return 0


def _given(args, vaulter) -> dict:
    """The study keywords the options give (the rest is the sweep's default)."""
    given = {k: v for k, v in nominal_args(args).items() if v is not None} if vaulter is None else {"vaulter": vaulter}
    if args.dt is not None:
        given["dt"] = args.dt
    if args.sigma is not None:
        given["sigma"] = sigma(args.sigma)
    if args.random is not None:
        given["random"] = random_names(args.random)
    return given


def _heat_value(res, vaulter) -> str:
    """The column of the heat map: the first output's mean (its SI name with a vaulter)."""
    from ..athlete.units import KIND_OF, si_name

    first = f"{res.outputs[0]}_mean"
    return first if vaulter is None else si_name(first, KIND_OF[res.outputs[0]])


def _write_sweep(res, paths: list, vaulter) -> None:
    """sweep.json, sweep.csv (and sweep.png), all or none."""
    physical = (
        None if vaulter is None else [{k: json_number(v) for k, v in r.items()} for r in res.to_physical(vaulter)]
    )
    with outputs.staged() as stage:  # all files or none
        stage.write_text(paths[0], json.dumps(with_physical(res, physical), indent=2))
        res.to_csv(paths[1], stage=stage, vaulter=vaulter)
        if len(paths) == 3:
            res.heatmap(_heat_value(res, vaulter), paths[2], stage=stage, vaulter=vaulter)
    print(f"wrote {', '.join(map(str, paths))}", file=sys.stderr)


def _sweep_vaulter(args, points: dict):
    """The Vaulter of a sweep's SI options, or None: a quantity the grid sweeps is not also an option (its
    first grid value stands in for it); the unknown is the ideal takeoff of every point (a plant angle or
    stiffness is solved once when the grid sweeps none of the athlete's quantities)."""
    swept = {name: points[name][0] for name in sweeps.SI_AXES if name in points}
    for name in swept:
        if getattr(args, name) is not None:
            raise ValueError(f"{flag(name)} is given and is also swept (--grid {name}=...): give one")
        for value in points[name]:  # the sweep's own rule, before its first value stands in for the option
            check = sweeps.AXES[name].check
            assert check is not None  # every SI axis checks its values
            check(value, {"_vaulter": None})
    vaulter = vaulter_of(args, swept)
    if vaulter is None:
        return None
    from ..model.parameters import SPACE

    model = [name for name in SPACE.names if name in points]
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
    failed = len(res.failed)
    print(f"sweep: {res.method}, {res.mode} mode, {len(res.rows)} points ({failed} failed), {res.elapsed_s:.2f} s")
    hidden = ("reason", "n_failed")
    if vaulter is not None:  # the model's numbers are in the files
        hidden += tuple(c for c in res.columns if c != "status" and (c not in res.grid or c in sweeps.SI_AXES))
    shown_columns = [c for c in columns if c not in hidden]
    widths = [max(12, len(c)) for c in shown_columns]
    print("  " + " ".join(f"{c:>{w}}" for c, w in zip(shown_columns, widths)))
    for row in rows:
        cells = [
            f"{row[c]:{w}.6g}" if isinstance(row[c], float) else f"{row[c]:>{w}}" for c, w in zip(shown_columns, widths)
        ]
        print("  " + " ".join(cells) + (f"  {row['reason']}" if row["reason"] else ""))
