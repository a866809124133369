"""Integration methods as data: the classical RK4 tableau the fused step kernels are printed from.

The runtime reads these coefficients back from the generated metadata (``RK4_A``, ``RK4_B``,
``RK4_C``), so derive is their single source.
"""

from __future__ import annotations

import sympy as sp

#: Butcher tableau of the classical fourth-order Runge-Kutta method (explicit, 4 stages)
RK4_A = ((), (sp.Rational(1, 2),), (0, sp.Rational(1, 2)), (0, 0, 1))
RK4_B = (sp.Rational(1, 6), sp.Rational(1, 3), sp.Rational(1, 3), sp.Rational(1, 6))
RK4_C = (0, sp.Rational(1, 2), sp.Rational(1, 2), 1)
RK4_ORDER = 4


def tableau_metadata() -> dict[str, object]:
    return {
        "RK4_A": tuple(tuple(float(a) for a in row) for row in RK4_A),
        "RK4_B": tuple(float(b) for b in RK4_B),
        "RK4_C": tuple(float(c) for c in RK4_C),
        "RK4_ORDER": RK4_ORDER,
    }
