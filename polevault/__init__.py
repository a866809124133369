"""polevault: the pole-vault spring-mass model of "The Perturbation Method for Dynamic Analysis of
Pole Vaulting", as fast, tested software.

The equations and all their derivatives are derived symbolically by ``derive`` (build time) and
emitted as Numba kernels into :mod:`polevault.generated`; this package is the runtime on top.
"""

from __future__ import annotations

__version__ = "0.1.0"

import sys as _sys


def _started_as_command() -> bool:
    """Whether this import is the ``polevault`` command's (the console script or ``python -m polevault``),
    which imports the package before :func:`polevault.cli.main` can catch anything."""
    argv = list(getattr(_sys, "orig_argv", ()))
    as_module = any(a == "-m" and b == "polevault" for a, b in zip(argv, argv[1:]))
    return as_module or bool(_sys.argv) and _sys.argv[0].replace("\\", "/").rsplit("/", 1)[-1] == "polevault"


def _check_environment() -> None:
    """The environment variables that would otherwise stop Numba's import with a message naming none."""
    import os

    text = os.environ.get("NUMBA_NUM_THREADS")
    try:  # read as Numba reads it (int(text)); what it cannot read gets its 8-line warning and traceback
        threads = 1 if text is None else int(text)
    except ValueError:
        threads = 0
    if threads < 1:
        raise ValueError(f"the environment variable NUMBA_NUM_THREADS must be an integer >= 1, got {text!r}")
    _check_numba_settings()


def _check_numba_settings() -> None:
    """Any other NUMBA_* setting Numba cannot read: one line (Numba warns in 8, with a traceback, and ignores it)."""
    import re
    import warnings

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


try:
    _check_environment()
    from .athlete.vaulter import NoRelease, Vault, Vaulter
    from .design.optimize import Optimum, optimize_takeoff
    from .design.sweeps import SweepResult, sweep
    from .maps.takeoff_map import TakeoffMap, takeoff_map
    from .model import kernels  # noqa: F401  (checks the Numba cache against the generated kernels)
    from .model.integrate import IntegrationError
    from .model.takeoff import Takeoff, TakeoffAccuracyWarning, solve_takeoff
    from .model.trajectory import Trajectory, simulate
    from .uncertainty.clearance import Clearance, clearance_probability
    from .uncertainty.collocation import collocation
    from .uncertainty.distributions import LogNormal, Normal, TruncatedNormal, Uniform
    from .uncertainty.moments import Moments
    from .uncertainty.montecarlo import monte_carlo, release_samples
    from .uncertainty.perturbation import PerturbationRangeWarning, perturbation
    from .uncertainty.sobol import SobolResult, sobol
    from .uncertainty.study import Study
except KeyboardInterrupt:  # Ctrl-C during the (seconds-long, cold) import of the command: one line, 130
    if not _started_as_command():
        raise
    print("polevault: interrupted", file=_sys.stderr)
    raise SystemExit(130) from None
except ValueError as _err:  # the environment's: the command's one line and usage status
    if not _started_as_command() or "the environment variable NUMBA_" not in str(_err):
        raise
    print(f"polevault: error: {_err}", file=_sys.stderr)
    raise SystemExit(2) from None

__all__ = [
    "Clearance",
    "IntegrationError",
    "LogNormal",
    "Normal",
    "TruncatedNormal",
    "Uniform",
    "clearance_probability",
    "collocation",
    "Moments",
    "Takeoff",
    "TakeoffAccuracyWarning",
    "TakeoffMap",
    "Trajectory",
    "kernels",
    "monte_carlo",
    "Optimum",
    "optimize_takeoff",
    "perturbation",
    "PerturbationRangeWarning",
    "release_samples",
    "simulate",
    "sobol",
    "SobolResult",
    "solve_takeoff",
    "takeoff_map",
    "Study",
    "SweepResult",
    "sweep",
    "Vault",
    "Vaulter",
    "NoRelease",
]
