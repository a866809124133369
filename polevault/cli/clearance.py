"""``polevault clearance``: how likely is a clearance, P(apex > HEIGHT) under the spread."""

from __future__ import annotations

import json

from ..runtime import outputs
from ..uncertainty import clearance
from .arguments import declared, integer, number
from .execution import compile_first_use
from .options import add_si, add_spread
from .process import all_failed
from .study import spread_and_vaulter
from .writers import with_physical, write_json

#: the defaults of the options, as the driver declares them
DEFAULTS = declared(clearance.clearance_probability, "method", "n", "q", "seed")


def register(add) -> None:
    p = add(
        "clearance",
        help="how likely is a clearance: P(apex > HEIGHT) under the spread",
        description="P(free-flight apex > HEIGHT) by Monte Carlo, the perturbation method's normal "
        "approximation, or sampling the apex's polynomial chaos (collocation).",
    )
    method, n, q = DEFAULTS["method"], DEFAULTS["n"], DEFAULTS["q"]
    p.add_argument("height", type=number, help="the bar, over the pole length R0 (in metres with the SI options)")
    p.add_argument("--method", default=method, help=f"mc, pm1, pm2 or collocation (default {method})")
    p.add_argument("--n", type=integer, default=n, help=f"MC samples or surrogate draws (default {n})")
    p.add_argument("--q", type=integer, default=q, help=f"collocation nodes per random parameter (default {q})")
    add_spread(p, DEFAULTS["seed"])
    add_si(p, "HEIGHT is in metres")
    p.set_defaults(func=_cmd_clearance)


def _cmd_clearance(args) -> int:
    if args.out:
        outputs.check_file(args.out, "--out")
    spread, vaulter = spread_and_vaulter(args)
    compile_first_use(args)
    res = clearance.clearance_probability(args.height, method=args.method, n=args.n, seed=args.seed, q=args.q, **spread)
    all_failed("every sampled vault failed", res.n_failed, res.n, [])
    si = None if vaulter is None else res.to_physical()  # the result is in R0, as every result
    if args.json:
        print(json.dumps(with_physical(res, si), indent=2))
    else:
        _print_clearance(res, si)
    write_json(args.out, with_physical(res, si))
    return 0


def _print_clearance(res, si: dict | None) -> None:
    height, mean, std = (
        (res.height, res.mean, res.std) if si is None else (si["height_m"], si["apex_mean_m"], si["apex_std_m"])
    )
    unit, over = ("", "over R0") if si is None else (" m", "m")
    se = "" if res.se is None else f" +- {res.se:.2g} (1 SE)"
    print(f"P(apex > {height:g}{unit}) = {res.p:.4f}{se}  [{res.method}, n = {res.n}, failed = {res.n_failed}]")
    print(f"  apex mean {mean:.6f}, std {std:.6f} ({over}); {res.elapsed_s * 1e3:.1f} ms")
