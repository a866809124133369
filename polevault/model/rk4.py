"""Classical fixed-step RK4 on the generated systems, and event location inside a step.

The method is data: the Butcher tableau, from which derive prints one fused step kernel per system
(all stages in locals, nothing stored between them).  A step is a free function that knows nothing
about stopping; drivers (:mod:`polevault.model.integrate`) decide that.  Four systems, each with an integer
code:

* ``STATE`` (4 slots) -- ``kernels.step_state``, the RK4 step of ``kernels.rhs``
* ``SENS1`` (16 slots) -- ``kernels.step_sens1``: state and first-order sensitivities
* ``SENS2`` (40 slots) -- ``kernels.step_sens2``: and second-order sensitivities
* ``LIFT`` (5 slots) -- ``kernels.step_lifted``: the polynomial lifted form (x, y, x', y', w = 1/r), the
  scalar twin of ``kernels.step_block_lifted`` through which Monte Carlo runs blocks of samples; Monte
  Carlo locates a sample's release with it (:func:`locate_release_lifted`)

Every jitted function that steps a system exists once per system (:func:`specialise`), so compiling
one command compiles only the kernels of the systems it runs (the 40-slot step alone takes seconds),
and each copy reaches its kernels as module-level globals, which Numba caches across processes (a
kernel passed as an argument would be recompiled in every new process).  :func:`step`,
:func:`radial` and :func:`locate_release` take the system code and call the system's own function;
they are for Python callers.

Running RK4 on an augmented system is exactly differentiating the RK4 map of the state, so the
sensitivities are those of the discrete solution (docs/model.md, section 4).
"""

from __future__ import annotations

import types
from collections.abc import Callable
from typing import Literal

import numba
import numpy as np
from numba.core.errors import TypingError
from numba.extending import overload

from .kernels import RK4_A, RK4_B, RK4_C, RK4_ORDER, radial_lifted, step_lifted, step_sens1, step_sens2, step_state

# --- the method: classical RK4 tableau (derive is its source; the fused steps are printed from it) --
ORDER = RK4_ORDER
#: the tableau (a, b, c) the fused steps were printed from, for readers and tests of the method
TABLEAU = (RK4_A, RK4_B, RK4_C)

# --- systems ---------------------------------------------------------------------------------------
STATE = 0
SENS1 = 1
SENS2 = 2
LIFT = 3
#: suffix of each system's own functions (``locate_release_lifted``, ``integrate.run_sens2``, ...)
SYSTEM_NAMES = ("state", "sens1", "sens2", "lifted")

# --- event location ---------------------------------------------------------------------------------
EVENT_TOL = 1e-14  # |r - 1| at the located release
EVENT_MAX_ITER = 30


def specialise(
    template: Callable, system: int, inline: Literal["never", "always"] = "never", **kernels
) -> numba.core.dispatcher.Dispatcher:
    """A cached jitted copy of ``template`` for one system, named ``<template>_<system name>``.

    ``template`` calls its kernels through global names that it does not define (``_step``,
    ``_radial``, ...); ``kernels`` binds them for this copy.  The copy shares the template's code
    (and source file, from which Numba keys and invalidates its cache) under its own name, so every
    system gets its own cache entry.  Typing binds the kernels once: nothing is passed at run time.
    ``inline="always"`` inlines the copy into its jitted callers (at Numba IR level), which saves a
    separate compilation for a small function such as the event locator.
    """
    name = f"{template.__name__.lstrip('_')}_{SYSTEM_NAMES[system]}"
    namespace = dict(template.__globals__, **kernels)
    fn = types.FunctionType(template.__code__, namespace, name, template.__defaults__, template.__closure__)
    fn.__qualname__ = name
    fn.__doc__ = template.__doc__
    fn.__module__ = template.__module__
    return numba.njit(cache=True, nogil=True, inline=inline)(fn)


def by_system(table: tuple, name: str, doc: str) -> Callable:
    """``f(system, *args) = table[system](*args)`` for Python callers.

    Jitted code cannot pass the system as a constant through a call (Numba types it as a plain
    integer), so using ``f`` there fails at compile time with a message naming the per-system
    function to call instead.
    """

    def f(system, *args):
        return table[system](*args)

    f.__name__ = f.__qualname__ = name
    f.__doc__ = doc

    own = ", ".join(dict.fromkeys(g.py_func.__name__ for g in table))  # each function once, in system order

    @overload(f)
    def _in_jitted_code(system, *args):
        raise TypingError(
            f"rk4.{name}(system, ...) is for Python callers; jitted code calls the system's own function ({own})"
        )

    return f


@numba.njit(cache=True, nogil=True, inline="always")
def radial_polar(z, tmp):
    """(r, r') of a polar state (r and r' are its first two slots); ``tmp`` is unused."""
    return z[0], z[1]


@numba.njit(cache=True, nogil=True, inline="always")
def radial_lift(z, tmp):
    """(r, r') of a lifted state; ``tmp`` is scratch of length >= 2."""
    radial_lifted(z, tmp)
    return tmp[0], tmp[1]


#: per system: the generated fused RK4 step ``(h, z, p, out)`` and the radial pair ``(z, tmp) -> (r, r')``
STEPS = (step_state, step_sens1, step_sens2, step_lifted)
RADIALS = (radial_polar, radial_polar, radial_polar, radial_lift)

step = by_system(
    STEPS,
    "step",
    "step(system, h, z, p, out): one RK4 step of length ``h`` from ``z`` into "
    "``out`` (the generated fused step of the system).",
)
radial = by_system(
    RADIALS, "radial", "radial(system, z, tmp) -> (r, r') of a system state; ``tmp`` is scratch of length >= 2."
)


@numba.njit(cache=True, nogil=True, inline="always")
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


def _locate_release(h, z0, z1, p, out):
    """Partial step length in [0, h] at which r = 1 on the step z0 -> z1 (r0 < 1 <= r1).

    Brackets with the cubic Hermite interpolant of (r, r'), then lands on the event with RK4 steps of
    the exact partial length, refined by safeguarded Newton on g = r - 1 (dg/dh = r' at the end).
    ``out`` receives the system state at the event.  Returns the partial length.
    """
    tmp = np.empty(2)
    r0, v0 = _radial(z0, tmp)  # noqa: F821  (bound per system by specialise)
    r1, v1 = _radial(z1, tmp)  # noqa: F821
    lo, hi = 0.0, h
    hs = h * hermite_crossing(r0, v0, r1, v1, h)
    for _ in range(EVENT_MAX_ITER):
        _step(hs, z0, p, out)  # noqa: F821
        r, slope = _radial(out, tmp)  # noqa: F821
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


#: per system: ``locate_release_<system>(h, z0, z1, p, out)``, the jitted event location (see
#: :func:`_locate_release`)
LOCATES = tuple(specialise(_locate_release, s, "always", _step=STEPS[s], _radial=RADIALS[s]) for s in range(len(STEPS)))
locate_release_state, locate_release_sens1, locate_release_sens2, locate_release_lifted = LOCATES

locate_release = by_system(
    LOCATES,
    "locate_release",
    "locate_release(system, h, z0, z1, p, out) -> partial "
    "step length in [0, h] at which r = 1 on the step z0 -> z1 (r0 < 1 <= r1).\n\n"
    "``out`` receives the system state at the event (see ``locate_release_state``).",
)
