"""The parser of ``polevault``: the top level (--version, --debug, the exit statuses) and one sub-parser per
command, each registered by its own module."""

from __future__ import annotations

import argparse
from functools import partial

from ..runtime.environment import VERSION
from . import (
    clearance,
    collocation,
    map,
    mc,
    optimize,
    pm,
    reality,
    reproduce,
    sobol,
    sweep,
    takeoff,
    vault,
)
from .process import DEBUG_ENV, Parser

#: the commands in the order ``polevault --help`` lists them
COMMANDS = (takeoff, vault, mc, pm, collocation, sweep, map, sobol, clearance, optimize, reproduce, reality)

_DEBUG_HELP = (
    f"on an error, show the Python traceback (for bug reports; the exit status stays the same; also {DEBUG_ENV}=1)"
)
EPILOG = (
    f"Exit status: 0 done, 1 failed while running (also when every point or sample of the run failed), 2 usage "
    f"error (found before computing), 130 interrupted (Ctrl-C), 143 terminated (SIGTERM); every error is one line "
    f"on stderr, and no output file is left half-written. --debug or {DEBUG_ENV}=1 also shows the traceback, "
    f"with the same exit status."
)


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="polevault",
        description="Pole-vault spring-mass model (Perturbation Method for Dynamic Analysis of Pole Vaulting): "
        "takeoff solver, Monte Carlo and perturbation uncertainty propagation.",
        epilog=EPILOG,
    )
    parser.add_argument("--version", action="version", version=f"polevault {VERSION}")
    parser.add_argument("--debug", dest="debug_all", action="store_true", help=_DEBUG_HELP)
    common = Parser(add_help=False)
    common.add_argument("--debug", action="store_true", help=_DEBUG_HELP)
    sub = parser.add_subparsers(dest="command", required=True)
    add = partial(_add_command, sub, common)
    for command in COMMANDS:
        command.register(add)
    return parser


def _add_command(sub, common, name: str, *, help: str, description: str) -> argparse.ArgumentParser:
    """The sub-parser of command ``name``, with the shared --debug and the exit statuses."""
    return sub.add_parser(name, help=help, description=description, parents=[common], epilog=EPILOG)
