"""The flat module paths of earlier versions, kept importable for one release (``import polevault.montecarlo``
gives :mod:`polevault.uncertainty.montecarlo` with a DeprecationWarning naming the new path).

``polevault.plots`` is a package now; its old names (``save``, ``trajectory_figure`` ...) are forwarded by
``polevault/plots/__init__.py``.  ``polevault.kernels`` stays public: the door to the generated kernels.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

#: old module (under polevault) -> its module now (under polevault)
MOVED = {
    "_cache": "runtime.cache",
    "_cache_records": "runtime.cache_records",
    "_tables": "runtime.tables",
    "budget": "runtime.budget",
    "clearance": "uncertainty.clearance",
    "distributed": "uncertainty.distributed",
    "distributions": "uncertainty.distributions",
    "extras": "runtime.extras",
    "integrate": "model.integrate",
    "map_batch": "maps.continuation",
    "map_plots": "plots.takeoff_map",
    "march": "model.march",
    "moments": "uncertainty.moments",
    "montecarlo": "uncertainty.montecarlo",
    "optimize": "design.optimize",
    "optimize_plots": "plots.optimize",
    "outputs": "runtime.outputs",
    "parameters": "model.parameters",
    "perturb": "uncertainty.perturbation",
    "progress": "runtime.progress",
    "quadrature": "uncertainty.collocation",
    "reality": "athlete.reality",
    "rk4": "model.rk4",
    "samples": "uncertainty.ensemble",
    "sobol_estimators": "uncertainty.sobol_estimators",
    "sobol_indices": "uncertainty.sobol",
    "sobol_plots": "plots.sobol",
    "spring_peaks": "maps.spring_peaks",
    "status": "runtime.status",
    "stochastic": "uncertainty.study",
    "stream_kernel": "uncertainty.stream_kernel",
    "streams": "uncertainty.streams",
    "sweep_plots": "plots.sweep",
    "sweeps": "design.sweeps",
    "takeoff": "model.takeoff",
    "takeoffmap": "maps.takeoff_map",
    "trajectory": "model.trajectory",
    "units": "athlete.units",
    "validate": "runtime.validate",
    "vaulter": "athlete.vaulter",
}
#: aliases that stay (no warning)
KEPT = {"kernels": "model.kernels"}


class MovedModules(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds ``polevault.<old>`` and loads it as the module it moved to (the same module object)."""

    def __init__(self) -> None:
        self._specs: dict = {}  # a moved module's name -> its own spec

    def find_spec(self, fullname, path=None, target=None):
        package, _, old = fullname.rpartition(".")
        if package == "polevault" and (old in MOVED or old in KEPT):
            return importlib.util.spec_from_loader(fullname, self)
        return None

    def create_module(self, spec):
        old = spec.name.rpartition(".")[2]
        new = f"polevault.{MOVED.get(old) or KEPT[old]}"
        if old in MOVED:
            warnings.warn(
                f"{spec.name} moved to {new}: import it from there (the old path goes in the next release)",
                DeprecationWarning,
                stacklevel=2,  # the import statement (warnings skips the import machinery's frames)
            )
        module = importlib.import_module(new)
        self._specs[module.__name__] = module.__spec__
        return module

    def exec_module(self, module) -> None:
        """The module it moved to is loaded already; the import machinery has just set its ``__spec__`` to
        the old name's: give it its own back (a relative import inside it checks __spec__.parent)."""
        module.__spec__ = self._specs[module.__name__]


def install() -> None:
    """Put the finder on ``sys.meta_path`` once (after the standard finders: a real module always wins)."""
    if not any(isinstance(f, MovedModules) for f in sys.meta_path):
        sys.meta_path.append(MovedModules())
