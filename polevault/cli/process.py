"""The process plumbing of ``polevault``: exit statuses, argparse errors and library warnings as one line,
SIGTERM and Ctrl-C, and the one-line message of a failure."""

from __future__ import annotations

import argparse
import re
import signal
import sys
import threading
import warnings
from contextlib import contextmanager

from .arguments import flag

EXIT_USAGE, EXIT_FAILED, EXIT_INTERRUPTED, EXIT_TERMINATED = 2, 1, 130, 143
DEBUG_ENV = "POLEVAULT_DEBUG"
#: a value that argparse would otherwise take for an option: -5deg, -1e-3, -.5, -inf
_NEGATIVE_VALUE = re.compile(r"-(\d|\.\d|inf|nan)", re.IGNORECASE)


class Parser(argparse.ArgumentParser):
    """argparse with its errors as one line (no usage block) and exit status 2."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def negative_values_attached(argv: list[str]) -> list[str]:
    """``--theta0 -5deg`` as ``--theta0=-5deg``: argparse takes a value starting with "-" for an option
    unless it is a plain negative number; any number must reach the library to be rejected by its rule."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        tok = argv[i]
        if tok == "--":
            return out + argv[i:]
        if tok.startswith("--") and "=" not in tok and i + 1 < len(argv) and _NEGATIVE_VALUE.match(argv[i + 1]):
            out.append(f"{tok}={argv[i + 1]}")
            i += 2
            continue
        out.append(tok)
        i += 1
    return out


@contextmanager
def warnings_as_lines(prog: str):
    """Library warnings as one line each (``polevault mc: warning: ...``), not file:line plus source."""

    def show(message, category, filename, lineno, file=None, line=None):
        print(f"{prog}: warning: {line_of(message)}", file=sys.stderr, flush=True)

    previous = warnings.showwarning
    warnings.showwarning = show
    try:
        yield
    finally:
        warnings.showwarning = previous


class Terminated(BaseException):
    """SIGTERM as an exception, so the outputs in progress are discarded as on Ctrl-C."""


@contextmanager
def sigterm_raises():
    if threading.current_thread() is not threading.main_thread():  # signal handlers live in the main thread
        yield
        return

    def terminate(signum, frame):
        raise Terminated

    previous = signal.signal(signal.SIGTERM, terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def ignore_further_interrupts() -> None:
    """After the interrupt is reported, the process only exits: a second Ctrl-C (or SIGINT) arriving while
    the cluster's threads and processes wind down would raise KeyboardInterrupt outside ``main`` and end
    the process by SIGINT instead of status 130 (seen once in the suite as a returncode of -2)."""
    from ..runtime.environment import started_as_command  # only the command's own process, not a caller of main()

    if started_as_command() and threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def line_of(message, limit: int = 400) -> str:
    """``message`` on one line, cut at ``limit`` characters (a Numba typing error runs to pages)."""
    text = " ".join(part.strip() for part in str(message).splitlines() if part.strip())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def failure(err: BaseException) -> str:
    """One line for an exception that is not a usage error."""
    if isinstance(err, MemoryError):
        return f"out of memory{f' ({line_of(err)})' if str(err) else ''}"
    # IntegrationError, Newton not converging; disk, permissions, a scheduler not answering; an optional
    # dependency not installed (the message names the extra)
    if isinstance(err, (RuntimeError, OSError, ImportError)):
        return line_of(err) or type(err).__name__
    return f"internal error {type(err).__name__}: {line_of(err)} (please report it; --debug shows the traceback)"


def check_empty_values(args) -> None:
    """An empty value (``--out "$DIR"`` with DIR unset, ``--design ""``) is an error, not the option's default
    or "no output"."""
    for option in ("out", "plot"):
        value = getattr(args, option, None)
        if isinstance(value, str) and not value.strip():
            raise ValueError(f"`--{option}` must be a path, got {value!r}")
    for dest, value in vars(args).items():
        if dest in ("command", "func"):
            continue
        for v in value if isinstance(value, list) else [value]:
            if isinstance(v, str) and not v.strip():
                raise ValueError(f"`{flag(dest)}` must not be empty, got {v!r} (leave the option out for its default)")


def all_failed(message: str, failed: int, count: int, reasons) -> None:
    """A run whose every point or sample failed is a failure (exit 1, no file written), not a table of NaN."""
    if count and failed == count:
        first = next(iter(reasons), "")
        raise RuntimeError(f"{message} ({failed} of {count}){f'; first: {first}' if first else ''}")
