"""Equations of motion from a Lagrangian, two independent ways.

``via_mechanics`` uses :class:`sympy.physics.mechanics.LagrangesMethod`; ``via_euler_lagrange`` forms
d/dt(dL/dq') - dL/dq = 0 by hand and solves it for the accelerations.  Both return the accelerations
as a tuple of expressions in the coordinates and their first derivatives (as dynamicsymbols).
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp
from sympy.physics.mechanics import LagrangesMethod


def via_mechanics(lagrangian: sp.Expr, coords: Sequence[sp.Function]) -> tuple[sp.Expr, ...]:
    """Accelerations q'' from ``LagrangesMethod`` (its ``rhs()`` is (q', q''))."""
    method = LagrangesMethod(lagrangian, list(coords))
    method.form_lagranges_equations()
    rhs = method.rhs()
    n = len(coords)
    return tuple(sp.simplify(rhs[n + i]) for i in range(n))


def via_euler_lagrange(lagrangian: sp.Expr, coords: Sequence[sp.Function], time: sp.Symbol) -> tuple[sp.Expr, ...]:
    """Accelerations q'' from hand-rolled Euler-Lagrange equations."""
    velocities = [sp.diff(q, time) for q in coords]
    accelerations = [sp.diff(q, time, 2) for q in coords]
    equations = [sp.diff(sp.diff(lagrangian, qd), time) - sp.diff(lagrangian, q) for q, qd in zip(coords, velocities)]
    solution = sp.solve(equations, accelerations, dict=True)
    if len(solution) != 1:
        raise ValueError(f"Euler-Lagrange equations must have one solution for the accelerations, got {solution}")
    return tuple(sp.simplify(solution[0][a]) for a in accelerations)


def same_equations(a: Sequence[sp.Expr], b: Sequence[sp.Expr]) -> bool:
    """True when two tuples of expressions are equal after simplification."""
    return len(a) == len(b) and all(sp.simplify(x - y) == 0 for x, y in zip(a, b))
