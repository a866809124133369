"""The option groups commands share: the vaulter in SI units, the nominal vault, the spread, the stochastic
options, --mode, the execution options and --plot.  Their defaults are the library's."""

from __future__ import annotations

from ..model.trajectory import MODES
from ..uncertainty import study_keywords as keywords
from ..uncertainty.distributed import WORKER_TIMEOUT
from .arguments import angle, declared, integer, number, shown, shown_angle

#: every command's --mode: one default (clearance and optimize, which have no --mode, are release mode),
#: although the library's ensembles default to the paper's spring mode
MODE_DEFAULT = "release"
_MODE_HELP = (
    "release: each sample releases at its own tau_f and flies (the release outcomes, the apex among them); "
    "spring: each stays on the spring over [0, tau_f] of the nominal vault, as the paper's Figs. 3-5 "
    f"(default {MODE_DEFAULT}, in every command)"
)
#: the defaults of the study keywords, as the drivers declare them
SIGMA, DT, RANDOM = (keywords.plain(keywords.KEYWORDS[name].default) for name in ("sigma", "dt", "random"))
EPS, THETA0 = (keywords.plain(keywords.KEYWORDS[name].default) for name in ("eps", "theta0"))

#: what the spread options name under a vaulter (the model's parameters: their coefficients of variation are
#: those of the SI quantities, to first order for the stiffness)
_SI_SPREAD = (
    "; the random parameters (of {options}) keep the model's names: vartheta0 is the run-up "
    "speed at the given pole (the same coefficient of variation as the speed), eps = m g/(k R0) the pole (a cv "
    "of eps is, to first order, that of the stiffness), theta0 the plant angle"
)


def add_si(
    p,
    output: str = "the output is in metres and seconds",
    spread: str | None = "--sigma, --random",
    instead: bool = True,
) -> None:
    """The vaulter in SI units (:func:`polevault.cli.athlete.vaulter_of` reads them); ``spread``: the command's
    spread options (None: none); ``instead``: the command also takes the model's --eps --theta0 --vartheta0,
    which these replace."""
    from ..athlete.vaulter import PRESETS, Vaulter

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
    g = shown(declared(Vaulter, "g")["g"])
    si.add_argument("--g", type=number, default=None, help=f"gravitational acceleration (m/s^2, default {g})")
    si.add_argument("--preset", choices=tuple(PRESETS), default=None, help="a documented athlete; options override it")
    si.add_argument(
        "--solve-for", choices=("speed", "plant-angle", "stiffness"), default=None, help="the quantity to solve for"
    )


def add_nominal(p, when: str = "") -> None:
    """--eps, --theta0, --vartheta0: the nominal vault (``when``: a note after the name, e.g. " when not swept");
    left out, the driver's own default (vartheta0: the ideal takeoff)."""
    p.add_argument("--eps", type=number, default=None, help=f"nominal static deflection{when} (default {shown(EPS)})")
    p.add_argument(
        "--theta0", type=angle, default=None, help=f"nominal plant angle{when} (default {shown_angle(THETA0)})"
    )
    p.add_argument("--vartheta0", type=number, default=None, help="nominal run-up speed (default: the ideal takeoff)")


def add_dt(p, default: float | None = DT) -> None:
    """--dt, the RK4 step (``default`` None: the driver's own, not passed)."""
    p.add_argument("--dt", type=number, default=default, help=f"RK4 step (default {shown(DT)})")


def add_seed(p, default: int, what: str = "random seed") -> None:
    """--seed, ``default`` the driver's."""
    p.add_argument("--seed", type=integer, default=default, help=f"{what} (default {default})")


def add_spread(p, seed: int) -> None:
    """The spread and nominal options of clearance and optimize (``seed``: the driver's default), and their
    outputs."""
    p.add_argument(
        "--sigma",
        default=shown(SIGMA),
        help=f"relative std of each random parameter, e.g. {shown(SIGMA)}, or per parameter eps=0.05,vartheta0=0.1",
    )
    add_nominal(p)
    p.add_argument(
        "--random", default=shown(RANDOM), help=f"comma-separated random parameters (default {shown(RANDOM)})"
    )
    add_dt(p)
    add_seed(p, seed)
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--out", metavar="FILE", help="also write the result as JSON into FILE")


def add_mode(p) -> None:
    p.add_argument("--mode", choices=MODES, default=MODE_DEFAULT, help=_MODE_HELP)


def add_stochastic(p, files: str = "<method>.json and <method>.csv") -> None:
    """The options of every ensemble method: the spread (--sigma or --dist, --correlation), the nominal vault,
    --random, --mode, --dt, --out DIR and the vaulter in SI units."""
    p.add_argument(
        "--sigma",
        default=None,
        help=f"relative std of each random parameter (Gaussian), e.g. {shown(SIGMA)} (the default), or per "
        "parameter eps=0.05,vartheta0=0.1",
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
    add_nominal(p)
    p.add_argument(
        "--random", default=None, help=f"comma-separated random parameters of --sigma (default {shown(RANDOM)})"
    )
    add_mode(p)
    add_dt(p)
    p.add_argument("--out", metavar="DIR", help=f"write {files} into DIR (created if missing)")
    add_si(p, "the output is in metres and seconds, the files carry both", spread="--sigma, --random, --dist")


def add_execution(p) -> None:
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
        default=WORKER_TIMEOUT,
        help=f"with --scheduler: give up after this long without a worker (default {shown(WORKER_TIMEOUT)}; says "
        "so after 2 s)",
    )
    p.add_argument(
        "--quiet", action="store_true", help="no progress bar (otherwise shown on a terminal after about 2 s)"
    )


def add_plot(p, what: str) -> None:
    p.add_argument(
        "--plot",
        metavar="FILE",
        help=f"also draw {what} into FILE; its extension (.png, .pdf, .svg, ...) sets the format",
    )
