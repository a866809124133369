"""The catalogue of kernels to generate: which expressions go into which function and slot.

Layouts (all parameter-major, j the parameter index in p = (eps, vartheta0, theta0)):

* state s, 4 slots: (r, r', theta, theta')
* first-order augmented z1, 16 slots: z1[0:4] = s, z1[4 + 4 j + i] = d s_i / d p_j
* second-order augmented z2, 40 slots: z2[0:16] = z1, z2[16 + 4 m + i] = d^2 s_i / d p_j d p_k, (j, k) = PAIRS[m]
* outputs q = (x, y, x', y'): same layout with q in place of s (4, 16 or 40 slots)
* release outcomes O = (tau_f, x_f, y_f, x'_f, y'_f, apex): O[0:6], then 6 + 6 j + n, then 24 + 6 m + n
* scalar functions with gradient: (value, d/ds_0..3, d/dp_0..2), 8 slots
"""

from __future__ import annotations

import sympy as sp

from . import methods, nondim
from . import model as M
from . import sensitivity as S
from .emit import Arg, Kernel, Step

PAIR_NAMES = tuple(f"{M.PARAM_NAMES[a]},{M.PARAM_NAMES[b]}" for a, b in S.PAIRS)


def _layout(base: tuple[str, ...], order: int) -> tuple[str, ...]:
    names = list(base)
    if order >= 1:
        names += [f"d{b}/d{M.PARAM_NAMES[j]}" for j in range(S.N_PARAM) for b in base]
    if order >= 2:
        names += [f"d2{b}/d({pair})" for pair in PAIR_NAMES for b in base]
    return tuple(names)


STATE_LAYOUT = {n: _layout(M.STATE_NAMES, n) for n in (0, 1, 2)}
OUTPUT_LAYOUT = {n: _layout(M.OUTPUT_NAMES, n) for n in (0, 1, 2)}
RELEASE_LAYOUT = {n: _layout(S.RELEASE_NAMES, n) for n in (0, 1, 2)}
GRADIENT_LAYOUT = ("value", *(f"d/d{n}" for n in M.STATE_NAMES), *(f"d/d{n}" for n in M.PARAM_NAMES))


def _z_symbols(order: int) -> tuple[sp.Symbol, ...]:
    syms = tuple(M.STATE)
    if order >= 1:
        syms += S.sens1_symbols()
    if order >= 2:
        syms += S.sens2_symbols()
    return syms


def _p_arg() -> Arg:
    return Arg("p", tuple(M.PARAMS))


def _z_arg(order: int) -> Arg:
    return Arg("s" if order == 0 else "z", _z_symbols(order))


def _with_derivatives(q: tuple[sp.Expr, ...], order: int, deriv) -> tuple[sp.Expr, ...]:
    """q, then q^j (parameter-major), then q^jk (pair-major), as the layouts above."""
    out = list(q)
    firsts = [[deriv(e, j) for e in q] for j in range(S.N_PARAM)]
    if order >= 1:
        out += [e for row in firsts for e in row]
    if order >= 2:
        out += [deriv(firsts[j][n], k) for (j, k) in S.PAIRS for n in range(len(q))]
    return tuple(out)


def _initial_derivative(expr: sp.Expr, j: int) -> sp.Expr:
    return sp.diff(expr, M.PARAMS[j])


def polar_kernels() -> tuple[Kernel, ...]:
    f = nondim.polar_rhs()
    s0 = M.initial_state()
    q = M.outputs_polar()
    kernels = [
        Kernel(
            "rhs",
            (_z_arg(0), _p_arg()),
            f,
            STATE_LAYOUT[0],
            "State RHS ds/dtau = f(s, p) of the polar equations of motion.",
        ),
        Kernel(
            "jac",
            (_z_arg(0), _p_arg()),
            tuple(sp.diff(f[i], v) for i in range(S.N_STATE) for v in M.STATE),
            tuple(f"df{a}/d{b}" for a in M.STATE_NAMES for b in M.STATE_NAMES),
            "State Jacobian df/ds, row-major: out[4 i + j] = d f_i / d s_j.",
        ),
        Kernel(
            "dfdp",
            (_z_arg(0), _p_arg()),
            tuple(sp.diff(f[i], v) for i in range(S.N_STATE) for v in M.PARAMS),
            tuple(f"df{a}/d{b}" for a in M.STATE_NAMES for b in M.PARAM_NAMES),
            "Parameter derivative df/dp, row-major: out[3 i + j] = d f_i / d p_j.",
        ),
        Kernel(
            "initial_state",
            (_p_arg(),),
            s0,
            STATE_LAYOUT[0],
            "Initial state s0(p): r = 1, theta = theta0, moving horizontally towards -x at vartheta0.",
        ),
    ]
    for order in (1, 2):
        kernels.append(
            Kernel(
                f"rhs_sens{order}",
                (_z_arg(order), _p_arg()),
                _with_derivatives(f, order, S.total_derivative),
                STATE_LAYOUT[order],
                f"RHS of the order-{order} augmented system (state and its parameter sensitivities).",
            )
        )
        kernels.append(
            Kernel(
                f"initial_sens{order}",
                (_p_arg(),),
                _with_derivatives(s0, order, _initial_derivative),
                STATE_LAYOUT[order],
                f"Initial value of the order-{order} augmented system.",
            )
        )
    kernels.append(
        Kernel(
            "outputs", (_z_arg(0), _p_arg()), q, OUTPUT_LAYOUT[0], "Cartesian outputs (x, y, x', y') of a polar state."
        )
    )
    for order in (1, 2):
        kernels.append(
            Kernel(
                f"outputs_sens{order}",
                (_z_arg(order), _p_arg()),
                _with_derivatives(q, order, S.total_derivative),
                OUTPUT_LAYOUT[order],
                f"Outputs (x, y, x', y') and their order-{order} parameter derivatives.",
            )
        )
    scalars = (
        ("release_residual", M.release_residual(), "Release event function g = r - 1 with its gradient."),
        (
            "horizontal_velocity",
            M.outputs_polar()[2],
            "Horizontal velocity x' = r' cos(theta) - r theta' sin(theta) with its gradient.",
        ),
        (
            "apex_height",
            M.apex_height(),
            "Free-flight apex h = y + y'^2/(2 eps) after a release in s, with its gradient.",
        ),
        (
            "energy",
            M.energy_polar(),
            "Energy E = (r'^2 + r^2 theta'^2)/2 + (1 - r)^2/2 + eps r sin(theta) with its gradient.",
        ),
    )
    for name, expr, doc in scalars:
        kernels.append(Kernel(name, (_z_arg(0), _p_arg()), (expr, *S.gradient(expr)), GRADIENT_LAYOUT, doc))
    kernels.append(
        Kernel(
            "flight",
            (
                Arg("t", (S.TIME,), scalar=True, doc="observation time, t >= tau_f"),
                Arg("tau_f", (S.TAU,), scalar=True, doc="release time"),
                _z_arg(0),
                _p_arg(),
            ),
            S.flight_outputs(),
            OUTPUT_LAYOUT[0],
            "Ballistic flight (x, y, x', y') at time t after a release at tau_f in state s.",
        )
    )
    for order, name in ((0, "step_state"), (1, "step_sens1"), (2, "step_sens2")):
        rhs_exprs = f if order == 0 else _with_derivatives(f, order, S.total_derivative)
        kernels.append(
            _rk4_step(
                name,
                _z_symbols(order),
                rhs_exprs,
                f"One classical RK4 step of the {'state' if order == 0 else f'order-{order} augmented'} "
                "system, all stages fused.",
            )
        )
    event = S.release_event()
    for order in (1, 2):
        stages = [tuple(zip(S.T1, event.first))]
        if order == 2:
            stages.append(tuple(zip(S.T2, event.second)))
        time_args = (Arg("tau_f", (S.TAU,), scalar=True, doc="release time (r = 1 crossing)"),)
        kernels.append(
            Kernel(
                f"release_sens{order}",
                (*time_args, _z_arg(order), _p_arg()),
                _with_derivatives(S.release_outcomes(), order, S.event_derivative),
                RELEASE_LAYOUT[order],
                f"Release outcomes (tau_f, x_f, y_f, x'_f, y'_f, apex) and their order-{order} derivatives "
                "through the moving event time (z is the augmented state at the release).",
                stages=tuple(stages),
            )
        )
        flight_args = (Arg("t", (S.TIME,), scalar=True, doc="observation time, t >= tau_f"), *time_args)
        kernels.append(
            Kernel(
                f"flight_sens{order}",
                (*flight_args, _z_arg(order), _p_arg()),
                _with_derivatives(S.flight_outputs(), order, S.event_derivative),
                OUTPUT_LAYOUT[order],
                f"Flight outputs (x, y, x', y') at a fixed time t after the release, with their order-{order} "
                "derivatives (the release time moves with p).",
                stages=tuple(stages),
            )
        )
    return tuple(kernels)


def _rk4_step(name: str, state, rhs_exprs, summary: str, block: bool = False, state_names=(), fma: bool = True) -> Step:
    """Every step may fuse multiply-adds (FMA: one rounding where there were two; measured 1.4x on the
    vectorised block step, 1.1x on the perturbation run)."""
    return Step(
        name,
        tuple(state),
        tuple(M.PARAMS),
        tuple(rhs_exprs),
        methods.RK4_A,
        methods.RK4_B,
        summary,
        block=block,
        state_names=tuple(state_names),
        fma=fma,
    )


def polar_metadata() -> dict[str, object]:
    return {
        **methods.tableau_metadata(),
        "N_STATE": S.N_STATE,
        "N_PARAM": S.N_PARAM,
        "STATE_NAMES": M.STATE_NAMES,
        "PARAM_NAMES": M.PARAM_NAMES,
        "OUTPUT_NAMES": M.OUTPUT_NAMES,
        "RELEASE_NAMES": S.RELEASE_NAMES,
        "PAIRS": S.PAIRS,
        "N_SENS1": len(STATE_LAYOUT[1]),
        "N_SENS2": len(STATE_LAYOUT[2]),
        "SENS1_OFFSET": S.N_STATE,
        "SENS2_OFFSET": len(STATE_LAYOUT[1]),
        "STATE_LAYOUT": STATE_LAYOUT[2],
        "OUTPUT_LAYOUT": OUTPUT_LAYOUT[2],
        "RELEASE_LAYOUT": RELEASE_LAYOUT[2],
        "GRADIENT_LAYOUT": GRADIENT_LAYOUT,
    }


POLAR_DOC = (
    "Polar kernels of the pole-vault spring-mass model and their sensitivities.\n\n"
    "State s = (r, r', theta, theta'), parameters p = (eps, vartheta0, theta0); theta is measured from\n"
    "the horizontal, y = r sin(theta) is height.  f = (r', r theta'^2 + 1 - r - eps sin(theta), theta',\n"
    "-2 r' theta'/r - eps cos(theta)/r).  Layouts of every augmented vector: see STATE_LAYOUT,\n"
    "OUTPUT_LAYOUT, RELEASE_LAYOUT, GRADIENT_LAYOUT and the docstring of each kernel.\n"
)


def cartesian_kernels() -> tuple[Kernel, ...]:
    u = nondim.cartesian_rhs()
    u0 = M.initial_state_cartesian()
    state = Arg("u", tuple(M.CART_STATE))
    x, y, xd, yd = M.CART_STATE
    r = sp.sqrt(x**2 + y**2)
    dt = S.TIME - S.TAU
    flight = (x + xd * dt, y + yd * dt - M.eps * dt**2 / 2, xd, yd - M.eps * dt)
    tau_arg = Arg("tau_f", (S.TAU,), scalar=True, doc="release time")
    lifted = Arg("v", tuple(M.LIFTED_STATE))
    return (
        Kernel(
            "rhs_cartesian",
            (state, _p_arg()),
            u,
            M.CART_STATE_NAMES,
            "Trig-free RHS du/dtau of the same model in Cartesian coordinates u = (x, y, x', y').",
        ),
        Kernel(
            "initial_state_cartesian",
            (_p_arg(),),
            u0,
            M.CART_STATE_NAMES,
            "Initial Cartesian state u0(p) = (cos theta0, sin theta0, -vartheta0, 0).",
        ),
        Kernel(
            "flight_cartesian",
            (Arg("t", (S.TIME,), scalar=True, doc="observation time, t >= tau_f"), tau_arg, state, _p_arg()),
            flight,
            M.CART_STATE_NAMES,
            "Ballistic flight (x, y, x', y') at time t after a release at tau_f in Cartesian state u.",
        ),
        Kernel(
            "release_cartesian",
            (tau_arg, state, _p_arg()),
            (S.TAU, x, y, xd, yd, y + yd**2 / (2 * M.eps)),
            S.RELEASE_NAMES,
            "Release outcomes (tau_f, x_f, y_f, x'_f, y'_f, apex) of a Cartesian state.",
        ),
        _rk4_step(
            "step_cartesian",
            M.CART_STATE,
            u,
            "One classical RK4 step of the Cartesian form, all stages fused (the discretisation the lifted\n"
            "    step is checked against).",
        ),
        Kernel(
            "rhs_lifted",
            (lifted, _p_arg()),
            nondim.lifted_rhs(),
            M.LIFTED_STATE_NAMES,
            "Polynomial RHS dv/dtau of the lifted state v = (x, y, x', y', w = 1/r).",
        ),
        Kernel(
            "initial_state_lifted",
            (_p_arg(),),
            M.initial_state_lifted(),
            M.LIFTED_STATE_NAMES,
            "Initial lifted state (cos theta0, sin theta0, -vartheta0, 0, w = 1/r = 1).",
        ),
        Kernel(
            "radial_lifted",
            (lifted,),
            (r, (x * xd + y * yd) / r),
            ("r", "rdot"),
            "Spring length r and its rate r' of a lifted state (computed from x, y, x', y'; w is not used).",
        ),
        _rk4_step(
            "step_lifted",
            M.LIFTED_STATE,
            nondim.lifted_rhs(),
            "One classical RK4 step of the lifted form, all stages fused (the scalar twin of the block step).",
        ),
        _rk4_step(
            "step_block_lifted",
            M.LIFTED_STATE,
            nondim.lifted_rhs(),
            "RK4 step of many samples at once (structure of arrays) of the polynomial lifted form\n"
            "    (x, y, x', y', w = 1/r): no root, no division, vectorisable across samples; products and\n"
            "    sums may fuse into FMAs (fastmath 'contract' only).",
            block=True,
            state_names=M.LIFTED_STATE_NAMES,
            fma=True,
        ),
    )


def cartesian_metadata() -> dict[str, object]:
    return {
        "N_STATE": 4,
        "STATE_NAMES": M.CART_STATE_NAMES,
        "PARAM_NAMES": M.PARAM_NAMES,
        "N_LIFTED": 5,
        "LIFTED_STATE_NAMES": M.LIFTED_STATE_NAMES,
        **methods.tableau_metadata(),
    }


CARTESIAN_DOC = (
    "Trig-free Cartesian form of the pole-vault model and its polynomial lift.\n\n"
    "State u = (x, y, x', y'); parameters p = (eps, vartheta0, theta0).  derive proves these equations\n"
    "equal the polar ones under x = r cos(theta), y = r sin(theta) before emitting them (one square\n"
    "root, one division per RHS).  The lifted state (x, y, x', y', w) carries w = 1/r, which makes the\n"
    "RHS polynomial; derive proves it equals the Cartesian RHS on w = 1/r, a manifold the flow keeps.\n"
)


def modules() -> dict[str, tuple[str, tuple[Kernel, ...], dict[str, object]]]:
    """File name -> (module docstring, kernels, metadata)."""
    return {
        "polar.py": (POLAR_DOC, polar_kernels(), polar_metadata()),
        "cartesian.py": (CARTESIAN_DOC, cartesian_kernels(), cartesian_metadata()),
    }
