"""The generated kernels, the only door from the runtime into ``polevault.generated``.

State order s = (r, r', theta, theta'), parameter order p = (eps, vartheta0, theta0).  Every kernel
takes scalars and 1-D float64 arrays, writes into a caller-owned ``out`` and returns None, e.g.::

    import numpy as np
    from polevault import kernels
    s = np.empty(4); kernels.initial_state(np.array([0.1, 0.432, np.pi / 6]), s)
    ds = np.empty(4); kernels.rhs(s, np.array([0.1, 0.432, np.pi / 6]), ds)

Layouts of the augmented vectors are in :data:`STATE_LAYOUT`, :data:`OUTPUT_LAYOUT`,
:data:`RELEASE_LAYOUT` and :data:`GRADIENT_LAYOUT` (slot i holds the i-th name); each kernel's
docstring lists its slots.  See ``docs/kernels.md`` for the full table.
"""

from __future__ import annotations

from pathlib import Path

import polevault.generated as generated  # by its full name: type checkers take the missing module as Any

from ..runtime import cache

# before any generated module is imported: Numba chooses each function's cache when it decorates it
# every folder of the package with jitted code (one cache key covers them all), and the generated kernels'
_GENERATED = Path(generated.__file__).parent
cache.prepare(
    generated.INPUT_HASH, (*cache.jitted_folders(Path(__file__).parents[1]), _GENERATED), self_contained=(_GENERATED,)
)

from ..generated.cartesian import (  # noqa: E402
    flight_cartesian,
    initial_state_cartesian,
    initial_state_lifted,
    radial_lifted,
    release_cartesian,
    rhs_cartesian,
    rhs_lifted,
    step_block_lifted,
    step_cartesian,
    step_lifted,
)
from ..generated.polar import (  # noqa: E402
    GRADIENT_LAYOUT,
    N_PARAM,
    N_SENS1,
    N_SENS2,
    N_STATE,
    OUTPUT_LAYOUT,
    OUTPUT_NAMES,
    PAIRS,
    PARAM_NAMES,
    RELEASE_LAYOUT,
    RELEASE_NAMES,
    RK4_A,
    RK4_B,
    RK4_C,
    RK4_ORDER,
    SENS1_OFFSET,
    SENS2_OFFSET,
    STATE_LAYOUT,
    STATE_NAMES,
    apex_height,
    dfdp,
    energy,
    flight,
    flight_sens1,
    flight_sens2,
    horizontal_velocity,
    initial_sens1,
    initial_sens2,
    initial_state,
    jac,
    outputs,
    outputs_sens1,
    outputs_sens2,
    release_residual,
    release_sens1,
    release_sens2,
    rhs,
    rhs_sens1,
    rhs_sens2,
    step_sens1,
    step_sens2,
    step_state,
)

#: hash of the full text of every generated module (it changes with the specifications and with the
#: emitter), part of the key against which the runtime's Numba caches are checked
GENERATED_HASH = generated.INPUT_HASH

N_OUTPUT = len(OUTPUT_NAMES)
N_RELEASE = len(RELEASE_NAMES)
N_PAIR = len(PAIRS)
#: parameter name -> index in p
PARAM_INDEX = {name: i for i, name in enumerate(PARAM_NAMES)}


def pair_slot(j: int, k: int) -> int:
    """Index m of the unordered parameter pair (j, k) in :data:`PAIRS`."""
    return PAIRS.index((min(j, k), max(j, k)))


__all__ = [name for name in dir() if not name.startswith("_")]
