"""``polevault reality``: the model in metres and seconds beside published measurements of real vaults."""

from __future__ import annotations

import json

from ..athlete import reality
from ..athlete.vaulter import PRESETS
from .arguments import declared

#: the defaults of the options, as the driver declares them
DEFAULTS = declared(reality.reality, "vaulter")


def register(add) -> None:
    p = add(
        "reality",
        help="the model in metres and seconds beside published measurements of real vaults",
        description="The paper's vault and a vaulter's ideal takeoff in SI, the model's dh/dV against Linthorne & "
        "Weetman (2012) and the world record; nothing is fitted.",
    )
    vaulter = DEFAULTS["vaulter"]
    p.add_argument("--vaulter", choices=tuple(PRESETS), default=vaulter, help=f"the athlete (default {vaulter})")
    p.add_argument("--json", action="store_true", help="print the comparison as JSON")
    p.set_defaults(func=_cmd_reality)


def _cmd_reality(args) -> int:
    res = reality.reality(args.vaulter)
    if args.json:
        from ..uncertainty.moments import plain

        print(json.dumps(plain(res), indent=2))
    else:
        print(reality.report(res))
    return 0
