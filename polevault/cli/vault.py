"""``polevault vault``: the athlete's own vault (its pole, speed and angle, ideal or not) in SI."""

from __future__ import annotations

import json
import sys

from ..athlete.vaulter import Vaulter
from ..runtime import outputs
from .arguments import declared, number, shown
from .athlete import athlete_rows, flight_rows, vaulter_of
from .options import add_si
from .plotting import check_plot
from .writers import table, write_json

_OUTCOMES = {
    "ideal": "the ideal takeoff (x' = 0 at release)",
    "forward": "x' < 0 at release: the mass moves on over the box",
    "falls back": "x' > 0 at release: the mass moves back towards the run-up (the vault fails)",
}

#: the defaults of the options, as the vault declares them
DEFAULTS = declared(Vaulter.vault, "dt", "t_max")


def register(add) -> None:
    p = add(
        "vault",
        help="an athlete's own vault (its pole, speed and plant angle, ideal or not) in metres and seconds",
        description="The release-mode vault of one athlete: release time, position and speed, free-flight apex "
        "and spring peak in SI.  Unlike takeoff, the athlete need not take off ideally.",
    )
    add_si(p, spread=None, instead=False)
    dt, t_max = DEFAULTS.values()
    p.add_argument("--dt", type=number, default=dt, help=f"RK4 step, in units of sqrt(m/k) (default {shown(dt)})")
    p.add_argument(
        "--t-max",
        type=number,
        default=t_max,
        help=f"horizon for the release, in units of sqrt(m/k) (default {shown(t_max)})",
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--out", metavar="FILE", help="also write the result as JSON into FILE, e.g. out/vault.json")
    p.add_argument("--plot", metavar="FILE", help="draw the trajectory in metres into FILE, e.g. out/vault.png")
    p.set_defaults(func=_cmd_vault)


def _cmd_vault(args) -> int:
    check_plot(args)
    if args.out:
        outputs.check_file(args.out, "--out")
    vaulter = vaulter_of(args)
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
        _print_vault(d, res)
    if args.plot:
        from ..plots.figures import save, trajectory_figure

        save(trajectory_figure(res.trajectory(), vaulter=res.vaulter), args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    write_json(args.out, data)
    return 0


def _print_vault(d: dict, res) -> None:
    print(f"vault of the athlete: {_OUTCOMES[d['outcome']]}")
    rows = [
        *athlete_rows(d, res, "  (solved: the ideal takeoff)"),
        ("release time", f"{d['release_time_s']:.4f} s"),
        ("release x, y", f"{d['release_x_m']:.4f} m, {d['release_y_m']:.4f} m"),
        ("release speed", f"{d['release_speed_mps']:.4f} m/s"),
        ("release x', y'", f"{d['release_xdot_mps']:.4g} m/s, {d['release_ydot_mps']:.4f} m/s"),
        *flight_rows(d),
    ]
    print(table(rows))
