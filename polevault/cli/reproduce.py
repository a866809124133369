"""``polevault reproduce``: the paper's figures and Table 2, with the apex distribution and Sobol indices."""

from __future__ import annotations

import sys

from .. import reproduce
from ..athlete.vaulter import PRESETS
from ..runtime import outputs
from .arguments import declared, integer

#: the defaults of the options, as the driver declares them
DEFAULTS = declared(reproduce.reproduce, "out", "n", "seed")


def register(add) -> None:
    p = add(
        "reproduce",
        help="reproduce the paper: fig2.png ... fig8.png, table2.csv, summary.json, report.md",
        description="Reproduce the paper's takeoff, Figs. 2-5 and Table 2, plus the apex distribution (Fig. 6) "
        "and the Sobol indices (Figs. 7, 8): writes fig2.png ... fig8.png, table2.csv, summary.json and report.md.",
    )
    out, n, seed = DEFAULTS.values()
    p.add_argument("--out", default=out, help=f"output directory (default {out}/, created if missing)")
    p.add_argument("--n", type=integer, default=n, help=f"Monte Carlo samples per run (default {n}, as the paper)")
    p.add_argument("--seed", type=integer, default=seed, help=f"random seed (default {seed})")
    p.add_argument(
        "--vaulter",
        choices=tuple(PRESETS),
        default=None,
        help="also put the results in metres and seconds for this athlete beside real vaults (report.md)",
    )
    p.set_defaults(func=_cmd_reproduce)


def _cmd_reproduce(args) -> int:
    outputs.check_files(args.out, reproduce.FILES, "--out")

    def progress(msg: str) -> None:
        print(f"[reproduce] {msg}", file=sys.stderr, flush=True)

    summary = reproduce.reproduce(args.out, n=args.n, seed=args.seed, progress=progress, vaulter=args.vaulter)
    print("table 2 (seconds):")
    for row in summary["table2"]:
        print(
            f"  {row['method']:<26} wall {row['wall_median_s']:.4f}  cpu {row['cpu_median_s']:.4f}  "
            f"first call {row['first_call_s']:.3f}"
        )
    return 0
