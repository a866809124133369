"""``polevault collocation``: Gauss-Hermite stochastic collocation moments (q^d deterministic runs)."""

from __future__ import annotations

from ..uncertainty import collocation
from .arguments import declared, integer
from .mc import BAND
from .moments import check_moments_plot, moment_files, report
from .options import add_plot, add_stochastic
from .study import stochastic_args

#: the defaults of the options, as the driver declares them
DEFAULTS = declared(collocation.collocation, "q")


def register(add) -> None:
    p = add(
        "collocation",
        help="Gauss-Hermite stochastic collocation moments (q^d deterministic runs)",
        description="Mean and std of x(t), y(t) (and the release outcomes) by a tensor Gauss rule of q nodes per "
        "random parameter (Gauss-Hermite for Gaussians): q^d deterministic runs, the most accurate per run for "
        "two or three parameters.",
    )
    add_stochastic(p)
    add_plot(p, BAND)
    q = DEFAULTS["q"]
    p.add_argument("--q", type=integer, default=q, help=f"nodes per random parameter (default {q})")
    p.set_defaults(func=_cmd_collocation)


def _cmd_collocation(args) -> int:
    moment_files(args.out, f"gh{args.q}")
    check_moments_plot(args)
    study, vaulter = stochastic_args(args)
    res = collocation.collocation(q=args.q, **study)
    report(args, res, vaulter)
    return 0
