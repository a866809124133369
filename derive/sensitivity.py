"""Sensitivity systems, output derivatives and event derivatives (order 1 and 2).

Notation (docs/model.md, section 4).  s = (r, r', theta, theta') the state, p = (eps, vartheta0, theta0)
the parameters, f(s, p) the state RHS.  S_j = ds/dp_j and S_jk = d^2 s/dp_j dp_k (j <= k) are held in
plain symbols so that every derivative below is an ordinary expression that can be emitted.

Two total-derivative operators do all the work:

* :func:`total_derivative` -- d/dp_k along a trajectory at a *fixed* time:
  D_k s_i = S_ik, D_k S_ij = S_i(jk), D_k p_m = delta_mk.  Then S_j' = D_j f, S_jk' = D_k D_j f, and any
  output q(s, p) has q^j = D_j q, q^jk = D_k D_j q.
* :func:`event_derivative` -- d/dp_k at the *event time* tau(p) defined by g(s(tau), p) = 0:
  additionally D_k tau = T_k, so D_k s_i = f_i T_k + S_ik and D_k S_ij = (S_j')_i T_k + S_i(jk).
  T_k and T_jk follow from D_k g = 0 and D_k D_j g = 0, which are linear in them.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from itertools import combinations_with_replacement

import sympy as sp

from . import model as M
from . import nondim

N_STATE = len(M.STATE)
N_PARAM = len(M.PARAMS)
#: parameter pairs (j, k), j <= k, in the order of the second-order slots
PAIRS: tuple[tuple[int, int], ...] = tuple(combinations_with_replacement(range(N_PARAM), 2))


def pair_index(j: int, k: int) -> int:
    """Slot of the unordered pair (j, k) in :data:`PAIRS`."""
    return PAIRS.index((min(j, k), max(j, k)))


#: S1[i][j] = d s_i / d p_j
S1 = tuple(
    tuple(sp.Symbol(f"S_{M.STATE_NAMES[i]}_{M.PARAM_NAMES[j]}", real=True) for j in range(N_PARAM))
    for i in range(N_STATE)
)
#: S2[i][m] = d^2 s_i / d p_j d p_k with (j, k) = PAIRS[m]
S2 = tuple(
    tuple(sp.Symbol(f"S_{M.STATE_NAMES[i]}_{M.PARAM_NAMES[a]}_{M.PARAM_NAMES[b]}", real=True) for (a, b) in PAIRS)
    for i in range(N_STATE)
)
#: T[j] = d tau / d p_j and T2[m] = d^2 tau / d p_j d p_k at the event
T1 = tuple(sp.Symbol(f"T_{M.PARAM_NAMES[j]}", real=True) for j in range(N_PARAM))
T2 = tuple(sp.Symbol(f"T_{M.PARAM_NAMES[a]}_{M.PARAM_NAMES[b]}", real=True) for (a, b) in PAIRS)
#: event time and a later observation time
TAU = sp.Symbol("tau_f", real=True)
TIME = sp.Symbol("t", real=True)


def sens1_symbols() -> tuple[sp.Symbol, ...]:
    """Slots 4..15 of the augmented state, parameter-major: z[4 + 4 j + i] = S_ij."""
    return tuple(S1[i][j] for j in range(N_PARAM) for i in range(N_STATE))


def sens2_symbols() -> tuple[sp.Symbol, ...]:
    """Slots 16..39 of the second-order augmented state: z[16 + 4 m + i] = S_i(PAIRS[m])."""
    return tuple(S2[i][m] for m in range(len(PAIRS)) for i in range(N_STATE))


def _d(expr: sp.Expr, sym: sp.Symbol) -> sp.Expr:
    return sp.diff(expr, sym) if expr.has(sym) else sp.Integer(0)


def total_derivative(expr: sp.Expr, k: int) -> sp.Expr:
    """d expr / d p_k at fixed time, expr a function of (s, S1, p)."""
    out = _d(expr, M.PARAMS[k])
    for i in range(N_STATE):
        out += _d(expr, M.STATE[i]) * S1[i][k]
        for j in range(N_PARAM):
            out += _d(expr, S1[i][j]) * S2[i][pair_index(j, k)]
    return out


@lru_cache(maxsize=None)
def sens1_rhs_matrix() -> tuple[tuple[sp.Expr, ...], ...]:
    """[j][i] -> (S_j')_i = D_j f_i."""
    f = nondim.polar_rhs()
    return tuple(tuple(total_derivative(f[i], j) for i in range(N_STATE)) for j in range(N_PARAM))


def event_derivative(expr: sp.Expr, k: int) -> sp.Expr:
    """d expr / d p_k at the event, expr a function of (s, S1, p, tau, T1)."""
    f = nondim.polar_rhs()
    sdot = sens1_rhs_matrix()
    out = _d(expr, M.PARAMS[k]) + _d(expr, TAU) * T1[k]
    for i in range(N_STATE):
        out += _d(expr, M.STATE[i]) * (f[i] * T1[k] + S1[i][k])
        for j in range(N_PARAM):
            out += _d(expr, S1[i][j]) * (sdot[j][i] * T1[k] + S2[i][pair_index(j, k)])
    for j in range(N_PARAM):
        out += _d(expr, T1[j]) * T2[pair_index(j, k)]
    return out


def _solve_linear(equation: sp.Expr, unknown: sp.Symbol) -> sp.Expr:
    a = sp.diff(equation, unknown)
    if a.has(unknown):
        raise ValueError(f"event equation is not linear in {unknown}")
    b = equation.subs(unknown, 0)
    return -b / a


@dataclass(frozen=True)
class EventSolution:
    """T_j and T_jk as expressions; T_jk refers to T_j by symbol (emitted as staged locals)."""

    first: tuple[sp.Expr, ...]
    second: tuple[sp.Expr, ...]


@lru_cache(maxsize=None)
def release_event() -> EventSolution:
    """d tau_f/dp and d^2 tau_f/dp dp for the release event g = r - 1 = 0."""
    g = M.release_residual()
    first = tuple(_solve_linear(event_derivative(g, j), T1[j]) for j in range(N_PARAM))
    second = []
    for j, k in PAIRS:
        equation = event_derivative(event_derivative(g, j), k)
        second.append(_solve_linear(equation, T2[pair_index(j, k)]))
    return EventSolution(first, tuple(second))


def gradient(q: sp.Expr) -> tuple[sp.Expr, ...]:
    """(dq/ds_0..3, dq/dp_0..2) of a scalar function of (s, p)."""
    return tuple(sp.diff(q, v) for v in (*M.STATE, *M.PARAMS))


def release_outcomes() -> tuple[sp.Expr, ...]:
    """(tau_f, x_f, y_f, xdot_f, ydot_f, apex) as functions of (tau, s, p)."""
    return (TAU, *M.outputs_polar(), M.apex_height())


RELEASE_NAMES = ("tau_f", "x_f", "y_f", "xdot_f", "ydot_f", "apex")


def flight_outputs() -> tuple[sp.Expr, ...]:
    """(x, y, x', y') at time t in the ballistic flight after a release at tau in state s."""
    x, y, xd, yd = M.outputs_polar()
    dt = TIME - TAU
    return (x + xd * dt, y + yd * dt - M.eps * dt**2 / 2, xd, yd - M.eps * dt)
