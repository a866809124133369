"""The mechanical model: symbols and Lagrangians of the spring-mass vault.

A point mass ``m`` rides a linear spring (stiffness ``k``, free length ``R0``) that pivots at the
origin.  ``R`` is the spring length and ``theta`` its angle from the horizontal x axis, so the mass
is at ``x = R cos(theta)``, ``y = R sin(theta)`` and ``y`` is height (docs/model.md, section 1).

Everything here is plain SymPy data; no equations are solved in this module.
"""

from __future__ import annotations

import sympy as sp
from sympy.physics.mechanics import dynamicsymbols

# --- dimensional model -------------------------------------------------------------------------
#: the time symbol sympy.physics.mechanics differentiates dynamicsymbols by
t = dynamicsymbols._t
m, k, R0, g = sp.symbols("m k R_0 g", positive=True)
V0 = sp.Symbol("V_0", positive=True)
R, theta = dynamicsymbols("R theta", real=True)
X, Y = dynamicsymbols("X Y", real=True)


def lagrangian_polar() -> sp.Expr:
    """Dimensional Lagrangian in polar coordinates (R, theta)."""
    Rd, thd = sp.diff(R, t), sp.diff(theta, t)
    kinetic = sp.Rational(1, 2) * m * (Rd**2 + R**2 * thd**2)
    potential = sp.Rational(1, 2) * k * (R - R0) ** 2 + m * g * R * sp.sin(theta)
    return kinetic - potential


def lagrangian_cartesian() -> sp.Expr:
    """Dimensional Lagrangian in Cartesian coordinates (X, Y) of the same system."""
    Xd, Yd = sp.diff(X, t), sp.diff(Y, t)
    length = sp.sqrt(X**2 + Y**2)
    kinetic = sp.Rational(1, 2) * m * (Xd**2 + Yd**2)
    potential = sp.Rational(1, 2) * k * (length - R0) ** 2 + m * g * Y
    return kinetic - potential


# --- nondimensional model ----------------------------------------------------------------------
#: state symbols, in the state order s = (r, r', theta, theta')
r, rd, th, thd = sp.symbols("r rdot theta thetadot", real=True)
STATE = (r, rd, th, thd)
STATE_NAMES = ("r", "rdot", "theta", "thetadot")
#: parameter symbols, in the parameter order p = (eps, vartheta0, theta0)
eps, v0, th0 = sp.symbols("epsilon vartheta_0 theta_0", real=True)
PARAMS = (eps, v0, th0)
PARAM_NAMES = ("eps", "vartheta0", "theta0")

#: Cartesian state u = (x, y, x', y') of the trig-free form
cx, cy, cxd, cyd = sp.symbols("x y xdot ydot", real=True)
CART_STATE = (cx, cy, cxd, cyd)
CART_STATE_NAMES = ("x", "y", "xdot", "ydot")

#: lifted state (x, y, x', y', w) of the polynomial form: w = 1/r carried as a fifth state
cw = sp.Symbol("w", positive=True)
LIFTED_STATE = (cx, cy, cxd, cyd, cw)
LIFTED_STATE_NAMES = ("x", "y", "xdot", "ydot", "w")


def scaling() -> dict:
    """Dimensional quantities in terms of the nondimensional ones.

    tau = t sqrt(k/m), r = R/R0, eps = m g/(k R0), vartheta0 = V0/(R0 sqrt(k/m)).
    Returns the substitutions that express ``g`` and ``V0`` through ``eps`` and ``vartheta0``.
    """
    omega = sp.sqrt(k / m)
    return {g: eps * k * R0 / m, V0: v0 * R0 * omega}


def initial_state() -> tuple[sp.Expr, ...]:
    """Nondimensional initial state s0(p): the mass arrives horizontally, towards -x."""
    return (sp.Integer(1), -v0 * sp.cos(th0), th0, v0 * sp.sin(th0))


def initial_state_cartesian() -> tuple[sp.Expr, ...]:
    """The same initial state in Cartesian coordinates u0(p)."""
    return (sp.cos(th0), sp.sin(th0), -v0, sp.Integer(0))


def initial_state_lifted() -> tuple[sp.Expr, ...]:
    """The same initial state in the lifted coordinates (x, y, x', y', w = 1/r)."""
    x0, y0, xd0, yd0 = initial_state_cartesian()
    return (x0, y0, xd0, yd0, sp.simplify(1 / sp.sqrt(x0**2 + y0**2)))


def outputs_polar() -> tuple[sp.Expr, ...]:
    """Cartesian outputs (x, y, x', y') as functions of the polar state."""
    x = r * sp.cos(th)
    y = r * sp.sin(th)
    xdot = rd * sp.cos(th) - r * thd * sp.sin(th)
    ydot = rd * sp.sin(th) + r * thd * sp.cos(th)
    return (x, y, xdot, ydot)


OUTPUT_NAMES = ("x", "y", "xdot", "ydot")


def energy_polar() -> sp.Expr:
    """Nondimensional energy E = (r'^2 + r^2 theta'^2)/2 + (1 - r)^2/2 + eps r sin(theta)."""
    return (rd**2 + r**2 * thd**2) / 2 + (1 - r) ** 2 / 2 + eps * r * sp.sin(th)


def release_residual() -> sp.Expr:
    """Release event function g = r - 1 (upward crossing after the compression)."""
    return r - 1


def apex_height() -> sp.Expr:
    """Free-flight apex after a release in state s: h = y + y'^2 / (2 eps)."""
    _, y, _, ydot = outputs_polar()
    return y + ydot**2 / (2 * eps)


#: the paper's printed (erroneous) nondimensional equations, eq. (4), kept for the errata tests
def paper_printed_rhs() -> tuple[sp.Expr, ...]:
    return (rd, r * thd**2 + (1 - r) - eps * sp.sin(th), thd, -2 * rd * thd / r - eps * sp.sin(th) / r)


#: the corrected form of docs/model.md (section 1), against which the derivation is checked
def design_rhs() -> tuple[sp.Expr, ...]:
    return (rd, r * thd**2 + (1 - r) - eps * sp.sin(th), thd, -2 * rd * thd / r - eps * sp.cos(th) / r)
