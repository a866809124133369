"""``polevault pm``: perturbation-method moments (order 1 or 2) of x(t), y(t) and the release outcomes."""

from __future__ import annotations

from ..uncertainty import perturbation
from .arguments import declared, integer
from .mc import BAND
from .moments import check_moments_plot, moment_files, report
from .options import add_plot, add_stochastic
from .study import stochastic_args

#: the defaults of the options, as the driver declares them
DEFAULTS = declared(perturbation.perturbation, "order")


def register(add) -> None:
    p = add(
        "pm",
        help="perturbation-method moments (order 1 or 2)",
        description="Mean and std of x(t), y(t) (and the release outcomes) from the Taylor expansion in the random "
        "parameters: one trajectory augmented with its first (and second) parameter derivatives, and the variance "
        "share of each parameter.",
    )
    add_stochastic(p)
    add_plot(p, BAND)
    order = DEFAULTS["order"]
    p.add_argument("--order", type=integer, default=order, metavar="{1,2}", help=f"Taylor order (default {order})")
    p.set_defaults(func=_cmd_pm)


def _cmd_pm(args) -> int:
    moment_files(args.out, f"pm{args.order}")
    check_moments_plot(args)
    study, vaulter = stochastic_args(args)
    res = perturbation.perturbation(order=args.order, **study)
    report(args, res, vaulter)
    return 0
