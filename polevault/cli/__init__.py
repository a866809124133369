"""Command line: ``polevault <command>`` (also ``python -m polevault``).

Every failure is one line on stderr: ``polevault <command>: error: ...`` with exit status 2 for a
usage error (an argument or output path, found before anything is computed), ``... failed: ...``
with 1 for a failure while running (a run whose every point or sample failed included), ``... interrupted``
with 130 on Ctrl-C.  ``--debug`` (or ``POLEVAULT_DEBUG=1``) also shows the traceback, for bug reports,
without changing the exit status (an unexpected error's traceback is let through: exit 1).

One module per command (:mod:`.takeoff`, :mod:`.mc`, ...) registers its sub-parser and runs it; the option
groups they share are in :mod:`.options`, the value types in :mod:`.arguments`, the process plumbing in
:mod:`.process`.
"""

from __future__ import annotations

import os
import sys
import traceback

from .parser import build_parser
from .process import (
    DEBUG_ENV,
    EXIT_FAILED,
    EXIT_INTERRUPTED,
    EXIT_TERMINATED,
    EXIT_USAGE,
    Terminated,
    check_empty_values,
    failure,
    ignore_further_interrupts,
    line_of,
    negative_values_attached,
    sigterm_raises,
    warnings_as_lines,
)

__all__ = ["EXIT_FAILED", "EXIT_INTERRUPTED", "EXIT_TERMINATED", "EXIT_USAGE", "build_parser", "main"]


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(negative_values_attached(sys.argv[1:] if argv is None else list(argv)))
    prog = f"polevault {args.command}"
    debug = args.debug or args.debug_all or os.environ.get(DEBUG_ENV, "") not in ("", "0")
    with warnings_as_lines(prog), sigterm_raises():
        try:
            check_empty_values(args)
            return args.func(args)
        except ValueError as err:  # validation: the message names the parameter, the rule and the value
            if debug:  # the traceback too, but the same exit status: --debug must not change what a script sees
                traceback.print_exc()
            print(f"{prog}: error: {line_of(err, 2000)}", file=sys.stderr)
            return EXIT_USAGE
        except KeyboardInterrupt:
            if debug:  # an uncaught KeyboardInterrupt would kill the process by SIGINT, not exit 130
                traceback.print_exc()
            print(f"{prog}: interrupted", file=sys.stderr)
            ignore_further_interrupts()
            return EXIT_INTERRUPTED
        except Terminated:
            print(f"{prog}: terminated", file=sys.stderr)
            return EXIT_TERMINATED
        except BrokenPipeError:  # stdout closed early (`polevault mc | head`): nothing left to say
            _silence_stdout()
            return EXIT_FAILED
        except Exception as err:
            if debug:
                raise
            print(f"{prog}: failed: {failure(err)}", file=sys.stderr)
            return EXIT_FAILED


def _silence_stdout() -> None:
    """Point stdout at /dev/null, so that Python's flush at exit does not fail on the closed pipe again."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError):
        pass
