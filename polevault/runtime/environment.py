"""The process polevault runs in: whether it is the ``polevault`` command, and the environment variables
that would otherwise stop Numba's import with a message naming none of them."""

from __future__ import annotations

import contextlib
import os
import re
import sys
import warnings
from collections.abc import Iterator

#: the package version (``polevault.__version__``; the distribution's version in pyproject.toml)
VERSION = "0.1.0"


def started_as_command() -> bool:
    """Whether this process is the ``polevault`` command's (the console script or ``python -m polevault``),
    which imports the package before :func:`polevault.cli.main` can catch anything."""
    argv = list(getattr(sys, "orig_argv", ()))
    as_module = any(a == "-m" and b == "polevault" for a, b in zip(argv, argv[1:]))
    return as_module or bool(sys.argv) and sys.argv[0].replace("\\", "/").rsplit("/", 1)[-1] == "polevault"


def check_environment() -> None:
    """ValueError in one line for a NUMBA_* setting Numba cannot read (Numba's own is an 8-line warning
    with a traceback, or a failed import); imports Numba's configuration."""
    check_threads()
    check_numba_settings()


def check_threads() -> None:
    """ValueError in one line for a NUMBA_NUM_THREADS Numba cannot use (read from the text: no Numba import)."""
    text = os.environ.get("NUMBA_NUM_THREADS")
    try:  # read as Numba reads it (int(text)); what it cannot read gets its 8-line warning and traceback
        threads = 1 if text is None else int(text)
    except ValueError:
        threads = 0
    if threads < 1:
        raise ValueError(f"the environment variable NUMBA_NUM_THREADS must be an integer >= 1, got {text!r}")


def check_numba_settings() -> None:
    """Any other NUMBA_* setting Numba cannot read: one line (Numba warns in 8, with a traceback, and ignores it)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        import numba.core.config  # noqa: F401  (reads the environment once, at its first import)
    for w in caught:
        found = re.match(
            r"Environment variable '(\w+)' is defined but its associated value '(.*)' could not", str(w.message)
        )
        if found:
            why = str(w.message).strip().splitlines()[-1].split(": ", 1)[-1]
            raise ValueError(
                f"the environment variable {found[1]} must be a value Numba reads ({why}), got {found[2]!r}"
            )
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)


@contextlib.contextmanager
def command_import() -> Iterator[None]:
    """Around the (seconds-long, cold) first import of the kernels: in the ``polevault`` command, Ctrl-C is
    one line and status 130, an unreadable NUMBA_* setting one line and status 2; elsewhere both raise."""
    try:
        yield
    except KeyboardInterrupt:
        if not started_as_command():
            raise
        print("polevault: interrupted", file=sys.stderr)
        raise SystemExit(130) from None
    except ValueError as err:
        if not started_as_command() or "the environment variable NUMBA_" not in str(err):
            raise
        print(f"polevault: error: {err}", file=sys.stderr)
        raise SystemExit(2) from None
