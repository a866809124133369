"""Nondimensionalisation: from the dimensional equations to the state RHS f(s, p).

tau = t sqrt(k/m), r = R/R0, eps = m g/(k R0), vartheta0 = V0/(R0 sqrt(k/m)) (docs/model.md, section 1).
Each ``*_rhs`` function derives the first-order system and checks it three ways: the dimensional
equations scaled by hand, the dimensionless Lagrangian's own equations, and (for the polar form) the
closed form docs/model.md states.  A mismatch raises, so a wrong derivation cannot be emitted.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp
from sympy.physics.mechanics import dynamicsymbols

from . import lagrange
from . import model as M


class DerivationError(RuntimeError):
    """A derived equation disagrees with an independent derivation of the same equation."""


def _to_state(expr: sp.Expr, coords, state, time) -> sp.Expr:
    """Replace dynamicsymbols q(t), q'(t) by plain state symbols (velocities first)."""
    subs = {}
    for q, (pos, vel) in zip(coords, state):
        subs[sp.diff(q, time)] = vel
    expr = expr.subs(subs)
    return expr.subs({q: pos for q, (pos, _) in zip(coords, state)})


@lru_cache(maxsize=None)
def dimensional_polar() -> tuple[sp.Expr, sp.Expr]:
    """(R'', theta'') from the dimensional Lagrangian, cross-checked by two methods."""
    L = M.lagrangian_polar()
    a = lagrange.via_mechanics(L, [M.R, M.theta])
    b = lagrange.via_euler_lagrange(L, [M.R, M.theta], M.t)
    if not lagrange.same_equations(a, b):
        raise DerivationError(f"LagrangesMethod {a} and Euler-Lagrange {b} disagree")
    return a


@lru_cache(maxsize=None)
def dimensional_cartesian() -> tuple[sp.Expr, sp.Expr]:
    """(X'', Y'') from the dimensional Cartesian Lagrangian, cross-checked by two methods."""
    L = M.lagrangian_cartesian()
    a = lagrange.via_mechanics(L, [M.X, M.Y])
    b = lagrange.via_euler_lagrange(L, [M.X, M.Y], M.t)
    if not lagrange.same_equations(a, b):
        raise DerivationError(f"LagrangesMethod {a} and Euler-Lagrange {b} disagree")
    return a


def _scale_polar(acc: tuple[sp.Expr, sp.Expr]) -> tuple[sp.Expr, sp.Expr]:
    """Scale dimensional (R'', theta'') to (r'', theta'') in tau."""
    omega = sp.sqrt(M.k / M.m)
    Rs, Rds, ths, thds = sp.symbols("R_s Rdot_s theta_s thetadot_s", real=True)
    state = [(Rs, Rds), (ths, thds)]
    Racc, thacc = (_to_state(e, [M.R, M.theta], state, M.t) for e in acc)
    subs = {Rs: M.R0 * M.r, Rds: M.R0 * omega * M.rd, ths: M.th, thds: omega * M.thd, **M.scaling()}
    return (
        sp.simplify(Racc.subs(subs) / (M.R0 * omega**2)),
        sp.simplify(thacc.subs(subs) / omega**2),
    )


def _scale_cartesian(acc: tuple[sp.Expr, sp.Expr]) -> tuple[sp.Expr, sp.Expr]:
    omega = sp.sqrt(M.k / M.m)
    Xs, Xds, Ys, Yds = sp.symbols("X_s Xdot_s Y_s Ydot_s", real=True)
    state = [(Xs, Xds), (Ys, Yds)]
    Xacc, Yacc = (_to_state(e, [M.X, M.Y], state, M.t) for e in acc)
    subs = {Xs: M.R0 * M.cx, Xds: M.R0 * omega * M.cxd, Ys: M.R0 * M.cy, Yds: M.R0 * omega * M.cyd, **M.scaling()}
    return (
        sp.simplify(Xacc.subs(subs) / (M.R0 * omega**2)),
        sp.simplify(Yacc.subs(subs) / (M.R0 * omega**2)),
    )


def _dimensionless_lagrangian_equations(cartesian: bool) -> tuple[sp.Expr, sp.Expr]:
    """Accelerations straight from the dimensionless Lagrangian (L divided by m R0^2 k/m)."""
    a, b = dynamicsymbols("a b", real=True)  # functions of tau (mechanics' time symbol)
    ad, bd = sp.diff(a, M.t), sp.diff(b, M.t)
    if cartesian:
        length = sp.sqrt(a**2 + b**2)
        L = (ad**2 + bd**2) / 2 - (length - 1) ** 2 / 2 - M.eps * b
        state = [(M.cx, M.cxd), (M.cy, M.cyd)]
    else:
        L = (ad**2 + a**2 * bd**2) / 2 - (a - 1) ** 2 / 2 - M.eps * a * sp.sin(b)
        state = [(M.r, M.rd), (M.th, M.thd)]
    acc = lagrange.via_euler_lagrange(L, [a, b], M.t)
    return tuple(sp.simplify(_to_state(e, [a, b], state, M.t)) for e in acc)


@lru_cache(maxsize=None)
def polar_rhs() -> tuple[sp.Expr, ...]:
    """State RHS f(s, p) = (r', r'', theta', theta'') of the polar form, checked."""
    racc, thacc = _scale_polar(dimensional_polar())
    f = (M.rd, racc, M.thd, thacc)
    racc_direct, thacc_direct = _dimensionless_lagrangian_equations(cartesian=False)
    direct = (M.rd, racc_direct, M.thd, thacc_direct)
    if not lagrange.same_equations(f, direct):
        raise DerivationError(f"scaled equations {f} differ from the dimensionless Lagrangian's {direct}")
    if not lagrange.same_equations(f, M.design_rhs()):
        raise DerivationError(f"derived equations {f} differ from the closed form {M.design_rhs()}")
    return f


@lru_cache(maxsize=None)
def cartesian_rhs() -> tuple[sp.Expr, ...]:
    """State RHS of the trig-free Cartesian form u = (x, y, x', y'), checked against the polar form."""
    xacc, yacc = _scale_cartesian(dimensional_cartesian())
    u = (M.cxd, M.cyd, xacc, yacc)
    direct = _dimensionless_lagrangian_equations(cartesian=True)
    if not lagrange.same_equations(u[2:], direct):
        raise DerivationError(f"scaled Cartesian equations {u[2:]} differ from the dimensionless Lagrangian's {direct}")
    if not cartesian_matches_polar(u):
        raise DerivationError("the Cartesian equations are not the polar equations in other coordinates")
    return u


def cartesian_matches_polar(u: tuple[sp.Expr, ...]) -> bool:
    """Check that the Cartesian accelerations equal the polar motion mapped to x = r cos, y = r sin.

    Along any motion of the polar equations, x'' = d^2/dtau^2 (r cos theta) computed with r'' and
    theta'' from ``polar_rhs`` must equal the Cartesian x'' evaluated at x = r cos theta, y = r sin theta
    (for r > 0), and likewise for y.
    """
    f = polar_rhs()
    r, rd, th, thd = M.STATE
    rpos = sp.Symbol("r_pos", positive=True)
    racc, thacc = f[1], f[3]
    x_acc_polar = racc * sp.cos(th) - 2 * rd * thd * sp.sin(th) - r * thacc * sp.sin(th) - r * thd**2 * sp.cos(th)
    y_acc_polar = racc * sp.sin(th) + 2 * rd * thd * sp.cos(th) + r * thacc * sp.cos(th) - r * thd**2 * sp.sin(th)
    xdot, ydot = M.outputs_polar()[2:]
    to_polar = {M.cx: r * sp.cos(th), M.cy: r * sp.sin(th), M.cxd: xdot, M.cyd: ydot}
    ok = True
    for cart, pol in ((u[2], x_acc_polar), (u[3], y_acc_polar)):
        diff = (cart.subs(to_polar) - pol).subs(r, rpos)
        ok &= sp.simplify(sp.trigsimp(sp.simplify(diff))) == 0
    return bool(ok)


def _lift(expr: sp.Expr) -> sp.Expr:
    """Write ``expr`` with w for 1/r = (x^2 + y^2)^(-1/2), collected over x and y."""
    x, y = M.cx, M.cy
    lifted = sp.expand(sp.powsimp(expr.subs(x**2 + y**2, 1 / M.cw**2), force=True))
    return sp.collect(sp.factor_terms(lifted), [x, y], func=sp.factor)


@lru_cache(maxsize=None)
def lifted_rhs() -> tuple[sp.Expr, ...]:
    """Polynomial form of the Cartesian equations: state (x, y, x', y', w) with w = 1/r.

    The Cartesian accelerations need 1/r, one square root and one division per evaluation.  Carrying
    w = 1/r as a fifth state (w' = d/dtau (1/r) = -(x x' + y y') w^3 along the motion) makes every
    component a polynomial in (x, y, x', y', w, eps): no root, no division.  This is exact on the
    manifold w r = 1, which the flow leaves invariant; a Runge-Kutta step leaves it only by its own
    truncation error.  Checked here: the components are polynomials; on w = 1/r they equal the
    Cartesian RHS; and w' equals the time derivative of 1/r along the Cartesian flow.
    """
    u = cartesian_rhs()
    inv_r = 1 / sp.sqrt(M.cx**2 + M.cy**2)
    w_dot = sum(sp.diff(inv_r, s) * ds for s, ds in zip(M.CART_STATE, u))
    lifted = tuple(_lift(e) for e in (*u, w_dot))
    if not all(e.is_polynomial(*M.LIFTED_STATE, M.eps) for e in lifted):
        raise DerivationError(f"the lifted equations {lifted} are not polynomial")
    if not lifted_matches_cartesian(lifted):
        raise DerivationError("the lifted equations are not the Cartesian equations on w = 1/r")
    return lifted


def lifted_matches_cartesian(lifted: tuple[sp.Expr, ...]) -> bool:
    """Check a lifted RHS against the Cartesian one on the invariant manifold w = 1/r.

    The first four components at w = 1/r must equal ``cartesian_rhs()``; the fifth must equal the time
    derivative of 1/r along the Cartesian flow, so that w - 1/r stays zero along every motion.
    """
    u = cartesian_rhs()
    inv_r = 1 / sp.sqrt(M.cx**2 + M.cy**2)
    on_manifold = [e.subs(M.cw, inv_r) for e in lifted]
    d_inv_r = sum(sp.diff(inv_r, s) * ds for s, ds in zip(M.CART_STATE, u))
    want = (*u, d_inv_r)
    return len(lifted) == 5 and all(sp.simplify(a - b) == 0 for a, b in zip(on_manifold, want))
