"""polevault: the pole-vault spring-mass model of "The Perturbation Method for Dynamic Analysis of
Pole Vaulting", as fast, tested software.

The equations and all their derivatives are derived symbolically by ``derive`` (build time) and
emitted as Numba kernels into :mod:`polevault.generated`; this package is the runtime on top.
"""

from __future__ import annotations

import importlib as _importlib
from typing import TYPE_CHECKING

from . import _moved
from .runtime import environment as _environment

_moved.install()  # the flat module paths of earlier versions import for one release, with a warning

__version__ = _environment.VERSION

if TYPE_CHECKING:  # what type checkers see of the lazy exports below (the same names, a test holds them equal)
    from .athlete.vaulter import NoRelease, Vault, Vaulter
    from .design.optimize import Optimum, optimize_takeoff
    from .design.sweeps import SweepResult, sweep
    from .maps.takeoff_map import TakeoffMap, takeoff_map
    from .model import kernels
    from .model.integrate import IntegrationError
    from .model.takeoff import AmbiguousTakeoff, NoTakeoff, Takeoff, TakeoffAccuracyWarning, solve_takeoff
    from .model.trajectory import Trajectory, simulate
    from .runtime.status import MapStatus, PointOutcome, Status
    from .uncertainty.clearance import Clearance, clearance_probability
    from .uncertainty.collocation import collocation
    from .uncertainty.distributions import LogNormal, Normal, TruncatedNormal, Uniform
    from .uncertainty.moments import Moments
    from .uncertainty.montecarlo import monte_carlo, release_samples
    from .uncertainty.perturbation import PerturbationRangeWarning, perturbation
    from .uncertainty.sobol import SobolResult, sobol
    from .uncertainty.study import Study

#: public name -> the module that defines it; loaded on first use (PEP 562), so ``import polevault`` loads
#: no Numba until a kernel is needed
_EXPORTS = {
    "Clearance": "uncertainty.clearance",
    "clearance_probability": "uncertainty.clearance",
    "LogNormal": "uncertainty.distributions",
    "Normal": "uncertainty.distributions",
    "TruncatedNormal": "uncertainty.distributions",
    "Uniform": "uncertainty.distributions",
    "IntegrationError": "model.integrate",
    "NoTakeoff": "model.takeoff",
    "AmbiguousTakeoff": "model.takeoff",
    "Status": "runtime.status",
    "MapStatus": "runtime.status",
    "PointOutcome": "runtime.status",
    "Moments": "uncertainty.moments",
    "monte_carlo": "uncertainty.montecarlo",
    "release_samples": "uncertainty.montecarlo",
    "Optimum": "design.optimize",
    "optimize_takeoff": "design.optimize",
    "PerturbationRangeWarning": "uncertainty.perturbation",
    "perturbation": "uncertainty.perturbation",
    "collocation": "uncertainty.collocation",
    "SobolResult": "uncertainty.sobol",
    "sobol": "uncertainty.sobol",
    "Study": "uncertainty.study",
    "SweepResult": "design.sweeps",
    "sweep": "design.sweeps",
    "Takeoff": "model.takeoff",
    "TakeoffAccuracyWarning": "model.takeoff",
    "solve_takeoff": "model.takeoff",
    "TakeoffMap": "maps.takeoff_map",
    "takeoff_map": "maps.takeoff_map",
    "Trajectory": "model.trajectory",
    "simulate": "model.trajectory",
    "NoRelease": "athlete.vaulter",
    "Vault": "athlete.vaulter",
    "Vaulter": "athlete.vaulter",
}
#: public modules reachable as attributes (``polevault.kernels``: the generated kernels' one door)
_MODULES = {"kernels": "model.kernels"}

_checked = False


def _check_environment() -> None:
    """The other NUMBA_* settings, once, before the first kernel module loads (one line for what Numba
    cannot read; reading them imports Numba's configuration)."""
    global _checked
    if not _checked:
        _environment.check_numba_settings()
        _checked = True


def __getattr__(name: str) -> object:
    where = _EXPORTS.get(name) or _MODULES.get(name)
    if where is None:
        raise AttributeError(f"module 'polevault' has no attribute {name!r}")
    _check_environment()
    module = _importlib.import_module(f"{__name__}.{where}")
    value = module if name in _MODULES else getattr(module, name)
    globals()[name] = value  # later lookups skip __getattr__
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_EXPORTS, *_MODULES})


if not _environment.started_as_command():
    _environment.check_threads()  # read from the text, no Numba import: a bad value fails the import at once
else:  # the command needs the kernels at once: check and load them here,
    with _environment.command_import():  # where Ctrl-C and a bad NUMBA_* setting are one line and a status
        _environment.check_threads()
        _check_environment()
        from .model import kernels  # noqa: F401

__all__ = [
    "AmbiguousTakeoff",
    "MapStatus",
    "NoTakeoff",
    "PointOutcome",
    "Status",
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
