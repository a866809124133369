"""Resource checks before work starts: refuse what cannot fit memory or cannot finish, warn before long runs.

Estimates are sample-steps times a cost constant of measured order (one RK4 step of one sample or
one trajectory, per core).  The constants were measured on a 2-core x86-64 machine (2026) with the
paper's parameters at dt = 1e-3; they are right to a factor of a few on other machines, which is all
a warning about minutes against days needs.

Memory: a run is refused before it allocates when it would need more than :data:`MEMORY_SHARE` of the
memory available now (MemAvailable), or more than the limit set in the environment variable
:data:`MEMORY_LIMIT_ENV` (bytes, or a size such as ``4GiB``, ``500MB``).  Duration: a run estimated to
take more than :data:`WARN_SECONDS` warns first; one estimated to take more than :data:`REFUSE_SECONDS`
(a year: it cannot finish) is refused with ``ValueError`` naming what to lower.
"""

from __future__ import annotations

import math
import os
import re
import warnings

#: one RK4 step of one Monte Carlo or collocation sample in the 64-sample block kernel, per core
#: (measured 2.4-2.9 ns)
NS_PER_SAMPLE_STEP = 3.0
#: one RK4 step of a single trajectory: the state alone, first- and second-order sensitivities
#: (measured 94, 120 and 224 ns: the Python-free driver's per-step overhead dominates the state)
NS_PER_STEP = {0: 100.0, 1: 120.0, 2: 230.0}
#: runs estimated to take longer than this (seconds) warn first, with the estimate
WARN_SECONDS = 180.0
#: runs estimated to take longer than this (seconds: one year) are refused: they cannot finish
REFUSE_SECONDS = 365.25 * 86400.0
#: most of the available memory one run may ask for (the rest stays for the system and the other processes)
MEMORY_SHARE = 0.5
#: environment variable with an explicit memory limit per run, in bytes or with a unit ("4GiB", "500MB")
MEMORY_LIMIT_ENV = "POLEVAULT_MEMORY_LIMIT"
#: bytes the step grid of the aligned drivers needs per step (the times and ``grid_times``'s temporaries)
GRID_BYTES_PER_STEP = 64


def available_bytes() -> int | None:
    """Memory the system can give now (MemAvailable), or None where it cannot be read (no check then)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


_UNITS = {"": 1, "b": 1, "k": 10**3, "kb": 10**3, "kib": 2**10, "m": 10**6, "mb": 10**6, "mib": 2**20}
_UNITS.update({"g": 10**9, "gb": 10**9, "gib": 2**30, "t": 10**12, "tb": 10**12, "tib": 2**40})


def memory_limit() -> int | None:
    """The limit of :data:`MEMORY_LIMIT_ENV` in bytes, or None when it is not set (or empty).

    Raises ``ValueError`` naming the variable when it is set to something that is not a size."""
    text = os.environ.get(MEMORY_LIMIT_ENV, "").strip()
    if not text:
        return None
    match = re.fullmatch(r"([0-9]*\.?[0-9]+(?:[eE][+-]?[0-9]+)?)\s*([A-Za-z]*)", text)
    unit = _UNITS.get(match.group(2).lower()) if match else None
    if match is None or not unit or not math.isfinite(float(match.group(1))) or float(match.group(1)) <= 0:
        raise ValueError(
            f"`{MEMORY_LIMIT_ENV}` must be a positive size in bytes or with a unit (4GiB, 500MB), got {text!r}"
        )
    return int(float(match.group(1)) * unit)


def size_text(nbytes: float) -> str:
    """1536 -> "1.5 KiB"."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if nbytes < 1024 or unit == "PiB":
            return f"{nbytes:.3g} {unit}" if unit != "B" else f"{int(nbytes)} B"
        nbytes /= 1024
    raise AssertionError  # unreachable


def duration_text(seconds: float) -> str:
    """3700 -> "1.0 h"."""
    for unit, size in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= size:
            return f"{seconds / size:.3g} {unit}"
    return f"{seconds:.3g} s"


def require_memory(nbytes: float, what: str, hint: str = "") -> None:
    """Raise ``ValueError`` before allocating when ``what`` needs more memory than one run may have:
    the limit of :data:`MEMORY_LIMIT_ENV` when it is set, else :data:`MEMORY_SHARE` of the available."""
    limit = memory_limit()
    if limit is not None:
        allowed: float = limit
        of = f"the {size_text(limit)} allowed by {MEMORY_LIMIT_ENV}"
    else:
        avail = available_bytes()
        if avail is None:
            return
        allowed = MEMORY_SHARE * avail
        of = (
            f"the {size_text(allowed)} one run may use ({MEMORY_SHARE:.0%} of the {size_text(avail)} available; "
            f"{MEMORY_LIMIT_ENV} sets another limit)"
        )
    if not nbytes <= allowed:
        raise ValueError(
            f"{what} would need {size_text(nbytes)} of memory, more than {of}{'; ' + hint if hint else ''}"
        )


def warn_duration(
    seconds: float, what: str, stacklevel: int = 3, basis: str | None = None, lower: str | None = None
) -> None:
    """``RuntimeWarning`` with the estimate when ``what`` is estimated to take more than WARN_SECONDS;
    ``basis`` says what the estimate counts (default: the cost of RK4 steps).

    Above REFUSE_SECONDS (or an estimate that is not a finite number) ``ValueError`` instead, naming
    ``lower``, the arguments to lower ("`n`"): such a run cannot finish."""
    if not seconds <= WARN_SECONDS:
        basis = basis or (
            f"at ~{NS_PER_SAMPLE_STEP:g} ns per sample-step per core for ensembles, ~0.1-0.2 us per step for one "
            "trajectory"
        )
        if not seconds <= REFUSE_SECONDS:
            raise ValueError(
                f"{what} is estimated to take about {duration_text(seconds)} ({basis}), more than the "
                f"{duration_text(REFUSE_SECONDS)} beyond which a run is refused as one that cannot finish"
                f"{'; lower ' + lower if lower else ''}"
            )
        warnings.warn(
            f"{what} is estimated to take about {duration_text(seconds)} ({basis})",
            RuntimeWarning,
            stacklevel=stacklevel,
        )
