"""Classical fixed-step RK4 on the generated systems, and event location inside a step.

The method is data: the Butcher tableau, from which derive prints one fused step kernel per system
(all stages in locals, nothing stored between them).  A step is a free function that knows nothing
about stopping; drivers (:mod:`polevault.integrate`) decide that.  The systems share one step through an
integer code, so every kernel is reached as a module-level global (Numba caches such functions
across processes; a kernel passed as an argument would be recompiled in every new process):

* ``STATE`` (4 slots) -- ``kernels.step_state``, the RK4 step of ``kernels.rhs``
* ``SENS1`` (16 slots) -- ``kernels.step_sens1``: state and first-order sensitivities
* ``SENS2`` (40 slots) -- ``kernels.step_sens2``: and second-order sensitivities
* ``LIFT`` (5 slots) -- ``kernels.step_lifted``: the polynomial lifted form (x, y, x', y', w = 1/r), the
  scalar twin of ``kernels.step_block_lifted`` through which Monte Carlo runs blocks of samples; Monte
  Carlo locates a sample's release with it

Running RK4 on an augmented system is exactly differentiating the RK4 map of the state, so the
sensitivities are those of the discrete solution (docs/model.md, section 4).
"""
from __future__ import annotations

import numba
import numpy as np

from .kernels import (
    RK4_A,
    RK4_B,
    RK4_C,
    RK4_ORDER,
    radial_lifted,
    step_lifted,
    step_sens1,
    step_sens2,
    step_state,
)

# --- the method: classical RK4 tableau (derive is its source; the fused steps are printed from it) --
ORDER = RK4_ORDER

# --- systems ---------------------------------------------------------------------------------------
STATE = 0
SENS1 = 1
SENS2 = 2
LIFT = 3

# --- event location ---------------------------------------------------------------------------------
EVENT_TOL = 1e-14  # |r - 1| at the located release
EVENT_MAX_ITER = 30


@numba.njit(cache=True, nogil=True)
def radial(system, z, tmp):
    """(r, r') of a system state; ``tmp`` is scratch of length >= 2."""
    if system == LIFT:
        radial_lifted(z, tmp)
        return tmp[0], tmp[1]
    return z[0], z[1]


@numba.njit(cache=True, nogil=True)
def step(system, h, z, p, out):
    """One RK4 step of length ``h`` from ``z`` into ``out`` (the generated fused step of the system)."""
    if system == STATE:
        step_state(h, z, p, out)
    elif system == SENS1:
        step_sens1(h, z, p, out)
    elif system == SENS2:
        step_sens2(h, z, p, out)
    else:
        step_lifted(h, z, p, out)


@numba.njit(cache=True, nogil=True)
def hermite_crossing(r0, v0, r1, v1, h):
    """Fraction theta in [0, 1] where the cubic Hermite interpolant of (r, r') on a step equals 1.

    The interpolant is increasing through 1 between the ends (r0 < 1 <= r1); bisection on the cubic
    brackets the root, which seeds the Newton refinement on the true RK4 partial step.
    """
    lo, hi = 0.0, 1.0
    for _ in range(60):
        th = 0.5 * (lo + hi)
        t2 = th * th
        t3 = t2 * th
        value = (2 * t3 - 3 * t2 + 1) * r0 + (t3 - 2 * t2 + th) * h * v0 + (-2 * t3 + 3 * t2) * r1 + (t3 - t2) * h * v1
        if value < 1.0:
            lo = th
        else:
            hi = th
    return 0.5 * (lo + hi)


@numba.njit(cache=True, nogil=True)
def locate_release(system, h, z0, z1, p, out):
    """Partial step length in [0, h] at which r = 1 on the step z0 -> z1 (r0 < 1 <= r1).

    Brackets with the cubic Hermite interpolant of (r, r'), then lands on the event with RK4 steps of
    the exact partial length, refined by safeguarded Newton on g = r - 1 (dg/dh = r' at the end).
    ``out`` receives the system state at the event.  Returns the partial length.
    """
    tmp = np.empty(2)
    r0, v0 = radial(system, z0, tmp)
    r1, v1 = radial(system, z1, tmp)
    lo, hi = 0.0, h
    hs = h * hermite_crossing(r0, v0, r1, v1, h)
    for _ in range(EVENT_MAX_ITER):
        step(system, hs, z0, p, out)
        r, slope = radial(system, out, tmp)
        g = r - 1.0
        if abs(g) <= EVENT_TOL:
            break
        if g < 0.0:
            lo = hs
        else:
            hi = hs
        trial = hs - g / slope if slope > 0.0 else -1.0
        if not (lo < trial < hi):
            trial = 0.5 * (lo + hi)
        if trial == hs:
            break
        hs = trial
    return hs
