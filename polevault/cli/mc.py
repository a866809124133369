"""``polevault mc``: Monte Carlo moments of x(t), y(t) (and of the release outcomes)."""

from __future__ import annotations

from ..uncertainty import montecarlo
from .arguments import declared, integer
from .execution import client_of, progress_of
from .moments import check_moments_plot, moment_files, report
from .options import add_execution, add_plot, add_seed, add_stochastic
from .study import stochastic_args

BAND = "the mean +- std of y(t) and its std (as the paper's Fig. 4)"

#: the defaults of the options, as the driver declares them
DEFAULTS = declared(montecarlo.monte_carlo, "n", "seed")


def register(add) -> None:
    p = add(
        "mc",
        help="Monte Carlo moments of x(t), y(t) (and release outcomes)",
        description="Mean and std of x(t), y(t) (and in release mode of the release outcomes) over n samples of "
        "the random parameters drawn from counter-based streams (bit-identical for any chunking or thread count), "
        "with standard errors; --scheduler runs them on Dask.",
    )
    add_stochastic(p)
    add_plot(p, BAND)
    n = DEFAULTS["n"]
    p.add_argument("--n", type=integer, default=n, help=f"number of samples (default {n})")
    add_seed(p, DEFAULTS["seed"])
    add_execution(p)
    p.set_defaults(func=_cmd_mc)


def _cmd_mc(args) -> int:
    moment_files(args.out, "mc")
    check_moments_plot(args)
    study, vaulter = stochastic_args(args)
    with client_of(args) as client:
        res = montecarlo.monte_carlo(
            n=args.n,
            seed=args.seed,
            client=client,
            worker_timeout=args.worker_timeout,
            progress=progress_of(args),
            **study,
        )
    report(args, res, vaulter)
    return 0
