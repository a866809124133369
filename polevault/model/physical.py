"""The model's one door up: its results in SI units (``Takeoff.to_physical``, ``Trajectory.to_physical``).

The athlete layer (units, the Vaulter) imports the model, so the model reaches it only here, lazily, when a
result is converted: a documented delegation, not a circle of imports.
"""

from __future__ import annotations

from typing import Any


def to_physical(result: object, vaulter: object) -> dict[str, Any]:
    """``result`` (a Takeoff or a Trajectory) in SI units for ``vaulter``
    (:func:`polevault.athlete.units.model_result_to_physical`)."""
    from ..athlete import units

    return units.model_result_to_physical(result, vaulter)
