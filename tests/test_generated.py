"""Numerical tests of the emitted Numba kernels in ``generated/`` (imported as ``polevault.generated``).

Three kinds of independent reference, never golden text:

* SymPy: ``sympy.lambdify`` of the very expressions ``derive`` emitted (tests the printer / CSE);
* central finite differences of the next-lower-order generated kernel (tests the differentiation);
* SciPy ``solve_ivp`` (DOP853, rtol = atol = 1e-12) with a located release event, differentiated by
  central finite differences in the parameters (tests the event sensitivities).

Comparisons are slot-wise with the mixed criterion |a - b| <= tol * max(1, |b|), b the reference.
Finite differences are central, (F(x + h d) - F(x - h d)) / (2 h), with h = 1e-6 for kernels (error
~1e-10) and h = 1e-5 for whole integrations (measured error ~1e-8 first order, ~1e-7 second order).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from itertools import product
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from polevault.generated import cartesian as C
from polevault.generated import polar as P
from scipy.integrate import solve_ivp

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

#: finite-difference step for kernels, and the tolerances of the FD comparisons
H = 1e-6
TOL_FD = 1e-6
#: step and tolerances for finite differences of whole integrations (event tests)
H_EVENT = 1e-5
TOL_EVENT1 = 1e-6
TOL_EVENT2 = 1e-5
FD_SETTINGS = settings(max_examples=80, deadline=None)

N, NP = P.N_STATE, P.N_PARAM
MODULES = {"polar.py": P, "cartesian.py": C}


def test_hypothesis_is_derandomized_when_ci_is_set(root):
    """With CI set, conftest loads the derandomized profile before this module builds FD_SETTINGS, so the
    property tests draw the same examples in every CI run (a fresh process: the profile is chosen at import)."""
    code = (
        "import sys; sys.path[:0] = ['tests']\n"
        "import conftest, test_generated\n"
        "from hypothesis import settings\n"
        "print(conftest.HYPOTHESIS_PROFILE, settings.default.derandomize, test_generated.FD_SETTINGS.derandomize)"
    )
    base = {k: v for k, v in os.environ.items() if k != "CI"}
    for env, want in (({**base, "CI": "true"}, "ci True True"), (base, "dev False False")):
        proc = subprocess.run(
            [sys.executable, "-c", code], cwd=root, env=env, capture_output=True, text=True, timeout=120
        )
        assert proc.returncode == 0, proc.stderr
        assert proc.stdout.strip().splitlines()[-1] == want, (env.get("CI"), proc.stdout)


def unit(j: int, n: int = NP) -> np.ndarray:
    e = np.zeros(n)
    e[j] = 1.0
    return e


def pair(j: int, k: int) -> int:
    return P.PAIRS.index((min(j, k), max(j, k)))


# --- (a) generated kernels equal lambdify of derive's expressions ----------------------------------
@pytest.fixture(scope="module")
def catalog_modules():
    """derive's kernel specifications, file name -> (doc, kernels, metadata)."""
    from derive import catalog

    return catalog.modules()


def _arg_bounds(name, size, event, helpers):
    state = [list(b) for b in helpers.STATE_BOUNDS]
    if event:  # at a release r' > 0; keep away from r' = 0 where the event derivatives blow up
        state[1] = [0.1, 1.0]
    table = {
        "p": [list(b) for b in helpers.PARAM_BOUNDS],
        "s": state,
        "z": state + [[-1.0, 1.0]] * (size - N),
        "u": [[-1.0, 1.0], [0.5, 1.4], [-1.0, 1.0], [-1.0, 1.0]],
        "v": [[-1.0, 1.0], [0.5, 1.4], [-1.0, 1.0], [-1.0, 1.0], [0.7, 2.0]],  # lifted: w = 1/r off the manifold too
        "tau_f": [[2.5, 4.5]],
        "t": [[4.5, 6.5]],
    }
    if name not in table:
        raise KeyError(f"no sampling rule for kernel argument {name!r}: add one to _arg_bounds")
    b = np.array(table[name], dtype=float)
    assert b.shape == (size, 2), (name, size)
    return b


def _lambdify_reference(kernel, cols, n):
    """Evaluate a derive Kernel's outputs with sympy.lambdify (numpy), stage by stage."""
    symbols = [s for a in kernel.args for s in a.symbols]
    env = list(cols)
    for stage in kernel.stages:
        fun = sp.lambdify(symbols, [e for _, e in stage], "numpy", cse=True)
        env += [np.broadcast_to(np.asarray(v, dtype=float), (n,)) for v in fun(*env)]
        symbols += [s for s, _ in stage]
    fun = sp.lambdify(symbols, list(kernel.outputs), "numpy", cse=True)
    return np.stack([np.broadcast_to(np.asarray(v, dtype=float), (n,)) for v in fun(*env)], axis=1)


def _all_kernel_ids():
    """Expression kernels (the fused RK4 steps are checked by test_step_kernels_*)."""
    return [(f, name) for f, mod in MODULES.items() for name in mod.KERNELS if not name.startswith("step_")]


@pytest.mark.parametrize("fname,name", _all_kernel_ids(), ids=[n for _, n in _all_kernel_ids()])
def test_kernel_matches_lambdify(fname, name, catalog_modules, helpers, call, rng):
    """Every generated kernel equals sympy.lambdify of derive's expressions for it at 1000 random
    valid points, |a - b| <= 1e-12 max(1, |b|) in every slot (tests the printer and the CSE)."""
    n = 1000
    kernels = {k.name: k for k in catalog_modules[fname][1]}
    assert set(kernels) == set(MODULES[fname].KERNELS)
    assert not name.startswith("step_")
    spec = kernels[name]
    values = []
    for a in spec.args:
        b = _arg_bounds(a.name, len(a.symbols), bool(spec.stages), helpers)
        values.append(b[:, 0] + (b[:, 1] - b[:, 0]) * rng.random((n, len(a.symbols))))
    cols = [v[:, i] for v in values for i in range(v.shape[1])]
    want = _lambdify_reference(spec, cols, n)
    kern = getattr(MODULES[fname], name)
    got = np.array([call(kern, *[v[i, 0] if a.scalar else v[i] for v, a in zip(values, spec.args)]) for i in range(n)])
    assert got.shape == want.shape == (n, len(spec.outputs))
    err = np.abs(got - want) / np.maximum(1.0, np.abs(want))
    bad = np.flatnonzero(~(err <= 1e-12).all(axis=0))
    assert bad.size == 0, (
        f"{name}: slots {[spec.out_names[i] for i in bad]} disagree with lambdify "
        f"(worst relative error {err.max():.2e})"
    )


@pytest.mark.parametrize("form", ["polar", "cartesian"])
def test_rhs_matches_lambdify_of_the_derived_equations(form, sample, call):
    """Generated rhs (rhs_cartesian) equals lambdify(derive.nondim.polar_rhs() (cartesian_rhs())) at
    1000 random valid points, |a - b| < 1e-12 max(1, |b|)."""
    from derive import model as M
    from derive import nondim

    state, exprs, kernel, states = {
        "polar": (M.STATE, nondim.polar_rhs, P.rhs, sample.states),
        "cartesian": (M.CART_STATE, nondim.cartesian_rhs, C.rhs_cartesian, sample.cartesian),
    }[form]
    fun = sp.lambdify([state, M.PARAMS], list(exprs()), "math")
    points, params = states(1000), sample.params(1000)
    got = np.array([call(kernel, s, p) for s, p in zip(points, params)])
    want = np.array([fun(s, p) for s, p in zip(points, params)])
    np.testing.assert_array_less(np.abs(got - want), 1e-12 * np.maximum(1.0, np.abs(want)) + 1e-300)


# --- (b) derivatives vs finite differences of the lower-order kernel -------------------------------
@FD_SETTINGS
@given(data=st.data())
def test_jac_matches_fd_of_rhs(data, strategies, call, fd, assert_slots_close):
    """jac[4 i + j] = d rhs_i / d s_j by central FD of rhs."""
    s, p = data.draw(strategies.state()), data.draw(strategies.params())
    want = np.stack([fd(lambda t: call(P.rhs, s + t * unit(j, N), p), H) for j in range(N)], axis=1)
    names = [f"df{a}/d{b}" for a in P.STATE_NAMES for b in P.STATE_NAMES]
    assert_slots_close(call(P.jac, s, p), want.ravel(), TOL_FD, names=names, label="jac")


@FD_SETTINGS
@given(data=st.data())
def test_dfdp_matches_fd_of_rhs(data, strategies, call, fd, assert_slots_close):
    """dfdp[3 i + j] = d rhs_i / d p_j by central FD of rhs."""
    s, p = data.draw(strategies.state()), data.draw(strategies.params())
    want = np.stack([fd(lambda t: call(P.rhs, s, p + t * unit(j)), H) for j in range(NP)], axis=1)
    names = [f"df{a}/d{b}" for a in P.STATE_NAMES for b in P.PARAM_NAMES]
    assert_slots_close(call(P.dfdp, s, p), want.ravel(), TOL_FD, names=names, label="dfdp")


@FD_SETTINGS
@given(data=st.data())
def test_initial_sens1_matches_fd_of_initial_state(data, strategies, call, fd, assert_slots_close):
    """initial_sens1 = (s0, d s0/d p_j parameter-major), FD of initial_state in p."""
    p = data.draw(strategies.params())
    want = [call(P.initial_state, p)] + [fd(lambda t: call(P.initial_state, p + t * unit(j)), H) for j in range(NP)]
    assert_slots_close(
        call(P.initial_sens1, p), np.concatenate(want), TOL_FD, names=P.STATE_LAYOUT[: P.N_SENS1], label="initial_sens1"
    )


@FD_SETTINGS
@given(data=st.data())
def test_initial_sens2_matches_fd_of_initial_sens1(data, strategies, call, fd, assert_slots_close, helpers):
    """initial_sens2[:16] = initial_sens1 and its second-order slots are FD of the first-order slots
    (both orders (j, k) and (k, j) of every pair)."""
    p = data.draw(strategies.params())
    got = call(P.initial_sens2, p)
    assert_slots_close(got[: P.N_SENS1], call(P.initial_sens1, p), 1e-14, label="initial_sens2[:16]")
    for j, k in product(range(NP), repeat=2):
        d = fd(lambda t: call(P.initial_sens1, p + t * unit(k)), H)
        sl = slice(helpers.sens2_slot(0, j, k), helpers.sens2_slot(0, j, k) + N)
        assert_slots_close(
            got[sl],
            d[helpers.sens1_slot(0, j) : helpers.sens1_slot(0, j) + N],
            TOL_FD,
            names=P.STATE_LAYOUT[sl],
            label=f"initial_sens2 d/dp{k} of S_{j}",
        )


#: (order-1 kernel, order-2 kernel, its order-0 kernel, slot names): RHS and outputs share one layout
SENS_FAMILIES = {
    "rhs": ("rhs_sens1", "rhs_sens2", "rhs", "STATE_LAYOUT"),
    "outputs": ("outputs_sens1", "outputs_sens2", "outputs", "OUTPUT_LAYOUT"),
}


@pytest.mark.parametrize("family", list(SENS_FAMILIES))
@FD_SETTINGS
@given(data=st.data())
def test_sens1_matches_directional_fd_of_order0(family, data, strategies, call, fd, assert_slots_close, helpers):
    """Order 1 (rhs_sens1, outputs_sens1): slots 0:4 are the order-0 kernel at s; the slots of q^j are
    d/dh of the order-0 kernel at (s + h S_j, p + h e_j)."""
    k1, _, k0, layout = (getattr(P, n) for n in SENS_FAMILIES[family])
    z, p = data.draw(strategies.augmented(1)), data.draw(strategies.params())
    s = z[:N]
    got = call(k1, z, p)
    assert_slots_close(got[:N], call(k0, s, p), 1e-14, label=f"{family} order 1 [:4]")
    for j in range(NP):
        Sj = z[helpers.sens1_slot(0, j) : helpers.sens1_slot(0, j) + N]
        want = fd(lambda t: call(k0, s + t * Sj, p + t * unit(j)), H)
        sl = slice(helpers.sens1_slot(0, j), helpers.sens1_slot(0, j) + N)
        assert_slots_close(got[sl], want, TOL_FD, names=layout[sl], label=f"{family} order 1, parameter {j}")


@pytest.mark.parametrize("family", list(SENS_FAMILIES))
@FD_SETTINGS
@given(data=st.data())
def test_sens2_matches_directional_fd_of_sens1(family, data, strategies, call, fd, assert_slots_close, helpers):
    """Order 2 (rhs_sens2, outputs_sens2): slots 0:16 are the order-1 kernel at z[:16]; the slot of
    q^(jk) is the q^j slot of d/dh order-1 kernel at (z1 + h dz1/dp_k, p + h e_k), with s moving along
    S_k and S_j along S_(jk)."""
    k1, k2, _, layout = (getattr(P, n) for n in SENS_FAMILIES[family])
    z, p = data.draw(strategies.augmented(2)), data.draw(strategies.params())
    z1 = z[: P.N_SENS1]
    got = call(k2, z, p)
    assert_slots_close(got[: P.N_SENS1], call(k1, z1, p), 1e-14, label=f"{family} order 2 [:16]")
    for k in range(NP):
        dz1 = helpers.z1_direction(z, k)
        d = fd(lambda t: call(k1, z1 + t * dz1, p + t * unit(k)), H)
        for j in range(NP):
            sl = slice(helpers.sens2_slot(0, j, k), helpers.sens2_slot(0, j, k) + N)
            assert_slots_close(
                got[sl],
                d[helpers.sens1_slot(0, j) : helpers.sens1_slot(0, j) + N],
                TOL_FD,
                names=layout[sl],
                label=f"{family} order 2, pair ({j}, {k})",
            )


def cartesian_outputs(s):
    """(x, y, x', y') of polar states, written out with numpy."""
    r, rd, th, thd = s
    return np.array(
        [r * np.cos(th), r * np.sin(th), rd * np.cos(th) - r * thd * np.sin(th), rd * np.sin(th) + r * thd * np.cos(th)]
    )


@FD_SETTINGS
@given(data=st.data())
def test_outputs_is_the_cartesian_map(data, strategies, call, assert_slots_close):
    """outputs(s) = (r cos, r sin, r' cos - r theta' sin, r' sin + r theta' cos) (numpy)."""
    s, p = data.draw(strategies.state()), data.draw(strategies.params())
    assert_slots_close(call(P.outputs, s, p), cartesian_outputs(s), 1e-14, label="outputs")


def _scalar_reference(name, s, p):
    """Value of a scalar kernel, written out with numpy."""
    r, rd, th, thd = s
    eps = p[0]
    x, y, xd, yd = cartesian_outputs(s)
    return {
        "release_residual": r - 1.0,
        "horizontal_velocity": xd,
        "apex_height": y + yd**2 / (2 * eps),
        "energy": 0.5 * (rd**2 + r**2 * thd**2) + 0.5 * (1 - r) ** 2 + eps * r * np.sin(th),
    }[name]


@pytest.mark.parametrize("name", ["release_residual", "horizontal_velocity", "apex_height", "energy"])
@FD_SETTINGS
@given(data=st.data())
def test_gradient_kernels_match_fd_of_value(name, data, strategies, call, fd, assert_slots_close):
    """Scalar kernels (value, d/ds_0..3, d/dp_0..2): the value equals the numpy formula, the gradient
    slots equal central FD of the kernel's own value slot."""
    s, p = data.draw(strategies.state()), data.draw(strategies.params())
    kern = getattr(P, name)
    got = call(kern, s, p)
    assert got.shape == (len(P.GRADIENT_LAYOUT),)
    assert_slots_close(got[:1], [_scalar_reference(name, s, p)], 1e-13, label=f"{name} value")
    want = [fd(lambda t: call(kern, s + t * unit(i, N), p)[0], H) for i in range(N)]
    want += [fd(lambda t: call(kern, s, p + t * unit(j))[0], H) for j in range(NP)]
    assert_slots_close(got[1:], want, TOL_FD, names=P.GRADIENT_LAYOUT[1:], label=name)


def ballistic(t, tau, q, eps):
    """Closed-form free flight from Cartesian release values q = (x, y, x', y') at tau."""
    x, y, xd, yd = q
    dt = t - tau
    return np.array([x + xd * dt, y + yd * dt - 0.5 * eps * dt**2, xd, yd - eps * dt])


@FD_SETTINGS
@given(data=st.data())
def test_flight_is_ballistic(data, strategies, call, assert_slots_close):
    """flight(t, tau_f, s, p) is the closed-form ballistic motion from the Cartesian release state."""
    s, p = data.draw(strategies.state()), data.draw(strategies.params())
    tau = data.draw(strategies.floats(2.0, 5.0))
    t = tau + data.draw(strategies.floats(0.0, 3.0))
    assert_slots_close(
        call(P.flight, t, tau, s, p),
        ballistic(t, tau, cartesian_outputs(s), p[0]),
        1e-13,
        names=P.OUTPUT_NAMES,
        label="flight",
    )


@FD_SETTINGS
@given(data=st.data())
def test_cartesian_kernels_agree_with_polar(data, strategies, call, fd, assert_slots_close):
    """rhs_cartesian at the Cartesian image of s equals the time derivative of outputs along rhs
    (FD of outputs(s + h f(s))), and initial_state_cartesian = outputs(initial_state)."""
    s, p = data.draw(strategies.state()), data.draw(strategies.params())
    f = call(P.rhs, s, p)
    want = fd(lambda t: call(P.outputs, s + t * f, p), H)
    assert_slots_close(call(C.rhs_cartesian, call(P.outputs, s, p), p), want, TOL_FD, label="rhs_cartesian")
    assert_slots_close(
        call(C.initial_state_cartesian, p),
        call(P.outputs, call(P.initial_state, p), p),
        1e-14,
        label="initial_state_cartesian",
    )


# --- (c) event sensitivities vs finite differences of a located release ----------------------------
EVENT_POINTS = [
    pytest.param((0.1, 0.432, float(np.pi / 6)), id="nominal"),
    pytest.param((0.15, 0.5, 0.6), id="stiff"),
    pytest.param((0.07, 0.35, 0.8), id="soft"),
]
#: observation time after the release, for the flight kernels
FLIGHT_DELAY = 0.8


def integrate_to_release(kernel, z0, p):
    """Integrate dz/dtau = kernel(z, p) from z0 to the first upward crossing of r = z[0] = 1.

    r starts at 1 with r' < 0: direction = +1 ignores the start (a downward crossing).
    Returns (tau_f, z at tau_f).
    """
    buf = np.empty(len(z0))

    def fun(t, z):
        kernel(z, p, buf)
        return buf.copy()

    def event(t, z):
        return z[0] - 1.0

    event.terminal, event.direction = True, 1.0
    sol = solve_ivp(
        fun, (0.0, 20.0), np.asarray(z0, dtype=float), method="DOP853", rtol=1e-12, atol=1e-12, events=event
    )
    assert sol.status == 1 and sol.t_events[0].size == 1, f"no release for p = {p}: {sol.message}"
    tau = float(sol.t_events[0][0])
    assert tau > 0.5
    return tau, sol.y_events[0][0]


def release_reference(p):
    """(tau_f, x_f, y_f, x'_f, y'_f, apex) from a SciPy integration of rhs, outcomes in numpy."""
    p = np.asarray(p, dtype=float)
    s0 = np.empty(N)
    P.initial_state(p, s0)
    tau, s = integrate_to_release(P.rhs, s0, p)
    q = cartesian_outputs(s)
    return np.array([tau, *q, q[1] + q[3] ** 2 / (2 * p[0])])


def flight_reference(t, p):
    """Ballistic (x, y, x', y') at the fixed time t after the release of release_reference(p)."""
    o = release_reference(p)
    return ballistic(t, o[0], o[1:5], p[0])


def augmented_release(order, p):
    """(tau_f, z at tau_f) of the order-1 or order-2 augmented system from initial_sens<order>."""
    p = np.asarray(p, dtype=float)
    init, kern, n = {1: (P.initial_sens1, P.rhs_sens1, P.N_SENS1), 2: (P.initial_sens2, P.rhs_sens2, P.N_SENS2)}[order]
    z0 = np.empty(n)
    init(p, z0)
    return integrate_to_release(kern, z0, p)


def _release_sens(order, p, call):
    tau, z = augmented_release(order, p)
    return call({1: P.release_sens1, 2: P.release_sens2}[order], tau, z, p)


def _flight_sens(order, t, p, call):
    tau, z = augmented_release(order, p)
    return call({1: P.flight_sens1, 2: P.flight_sens2}[order], t, tau, z, p)


def _fd_params(fun, p, j, h=H_EVENT):
    p = np.asarray(p, dtype=float)
    return (fun(p + h * unit(j)) - fun(p - h * unit(j))) / (2 * h)


@pytest.mark.parametrize("p", EVENT_POINTS)
def test_release_sens1_matches_fd_of_release(p, call, assert_slots_close):
    """release_sens1 at the integrated augmented state: values equal the SciPy release, derivative
    slots equal central FD (h = 1e-5) of the release outcomes in p (tol 1e-6)."""
    n = len(P.RELEASE_NAMES)
    got = _release_sens(1, p, call)
    assert got.shape == (n * (1 + NP),)
    assert_slots_close(got[:n], release_reference(p), 1e-9, names=P.RELEASE_NAMES, label="release values")
    want = np.concatenate([_fd_params(release_reference, p, j) for j in range(NP)])
    assert_slots_close(
        got[n:], want, TOL_EVENT1, names=P.RELEASE_LAYOUT[n : n * (1 + NP)], label=f"release_sens1 at p = {p}"
    )


@pytest.mark.parametrize("p", EVENT_POINTS)
def test_release_sens2_matches_fd_of_release_sens1(p, call, assert_slots_close, helpers):
    """release_sens2: slots 0:24 equal release_sens1 at the same z[:16]; the second-order slots equal
    central FD in p_k of release_sens1's d/dp_j slots, for both orders of every pair (tol 1e-5)."""
    n = len(P.RELEASE_NAMES)
    n1 = n * (1 + NP)
    tau, z = augmented_release(2, p)
    got = call(P.release_sens2, tau, z, p)
    assert got.shape == (len(P.RELEASE_LAYOUT),)
    assert_slots_close(
        got[:n1],
        call(P.release_sens1, tau, z[: P.N_SENS1], p),
        1e-13,
        names=P.RELEASE_LAYOUT[:n1],
        label="release_sens2[:24]",
    )
    for k in range(NP):
        d = _fd_params(lambda q: _release_sens(1, q, call), p, k)
        for j in range(NP):
            target = [helpers.sens2_slot(q, j, k, n) for q in range(n)]
            source = slice(helpers.sens1_slot(0, j, n), helpers.sens1_slot(0, j, n) + n)
            assert_slots_close(
                got[target],
                d[source],
                TOL_EVENT2,
                names=[P.RELEASE_LAYOUT[i] for i in target],
                label=f"release_sens2 d/dp{k} of d/dp{j} at p = {p}",
            )


@pytest.mark.parametrize("p", EVENT_POINTS)
def test_flight_sens1_matches_fd_of_flight(p, call, assert_slots_close):
    """flight_sens1 at a fixed time t = tau_f(p) + 0.8 (t held fixed while p moves): values equal the
    ballistic flight from the SciPy release, derivative slots equal central FD in p (tol 1e-6)."""
    t = release_reference(p)[0] + FLIGHT_DELAY
    got = _flight_sens(1, t, p, call)
    assert_slots_close(got[:N], flight_reference(t, p), 1e-9, names=P.OUTPUT_NAMES, label="flight values")
    want = np.concatenate([_fd_params(lambda q: flight_reference(t, q), p, j) for j in range(NP)])
    assert_slots_close(
        got[N:], want, TOL_EVENT1, names=P.OUTPUT_LAYOUT[N : P.N_SENS1], label=f"flight_sens1 at p = {p}"
    )


@pytest.mark.parametrize("p", EVENT_POINTS)
def test_flight_sens2_matches_fd_of_flight_sens1(p, call, assert_slots_close, helpers):
    """flight_sens2: slots 0:16 equal flight_sens1; second-order slots equal central FD in p_k of
    flight_sens1's d/dp_j slots at the same fixed t (tol 1e-5)."""
    t = release_reference(p)[0] + FLIGHT_DELAY
    tau, z = augmented_release(2, p)
    got = call(P.flight_sens2, t, tau, z, p)
    assert_slots_close(
        got[: P.N_SENS1],
        call(P.flight_sens1, t, tau, z[: P.N_SENS1], p),
        1e-13,
        names=P.OUTPUT_LAYOUT[: P.N_SENS1],
        label="flight_sens2[:16]",
    )
    for k in range(NP):
        d = _fd_params(lambda q: _flight_sens(1, t, q, call), p, k)
        for j in range(NP):
            target = [helpers.sens2_slot(q, j, k) for q in range(N)]
            source = slice(helpers.sens1_slot(0, j), helpers.sens1_slot(0, j) + N)
            assert_slots_close(
                got[target],
                d[source],
                TOL_EVENT2,
                names=[P.OUTPUT_LAYOUT[i] for i in target],
                label=f"flight_sens2 d/dp{k} of d/dp{j} at p = {p}",
            )


def test_nominal_release_matches_the_scipy_reference(call, assert_slots_close):
    """At the paper's point the value slots of release_sens1/2 are the release of tests/reference.py (its
    own hand-written equations, DOP853 at 1e-12), and at the reference's ideal takeoff speed the release
    has x'_f = 0 and the energy apex vartheta0^2/(2 eps) + sin(theta0)."""
    names = ("tau_f", "x_f", "y_f", "xdot_f", "ydot_f", "apex")
    p = (0.1, 0.432, float(np.pi / 6))
    want = [ref.release_outcomes(*p)[k] for k in names]
    for order in (1, 2):
        assert_slots_close(_release_sens(order, p, call)[:6], want, 1e-9, names=names, label=f"release_sens{order}")
    v = ref.reference_takeoff(0.1, float(np.pi / 6))
    o = _release_sens(1, (0.1, v, float(np.pi / 6)), call)
    assert abs(o[3]) < 1e-9
    assert o[5] == pytest.approx(v**2 / 0.2 + 0.5, rel=0, abs=1e-9)


# --- (d) headers and metadata --------------------------------------------------------------------
GENERATED_DIR = Path(P.__file__).resolve().parent
GENERATED_FILES = sorted(path.name for path in GENERATED_DIR.glob("*.py"))


@pytest.mark.parametrize("fname", GENERATED_FILES)
def test_generated_file_header(fname):
    """Every generated file starts with: GENERATED FILE - DO NOT EDIT, Generator, SymPy version
    (the installed one) and a SHA-256 input hash; module files repeat the hash as INPUT_HASH."""
    path = GENERATED_DIR / fname
    lines = path.read_text().splitlines()
    assert lines[0] == "# GENERATED FILE - DO NOT EDIT."
    assert re.fullmatch(r"# Generator: \S.*", lines[1])
    assert lines[2] == f"# SymPy version: {sp.__version__}"
    match = re.fullmatch(r"# Input hash: ([0-9a-f]{64})", lines[3])
    assert match
    text = path.read_text()
    assert not re.search(r"\d{4}-\d{2}-\d{2}[ T]\d{2}:\d{2}", text), "generated files must carry no timestamp"
    if fname in MODULES:
        assert MODULES[fname].INPUT_HASH == match.group(1)


@pytest.mark.parametrize("fname", sorted(MODULES))
def test_generated_module_exports(fname):
    """Kernel modules export N_STATE, STATE_NAMES, PARAM_NAMES and KERNELS, and every kernel is a
    cached njit function with a docstring documenting its out slots."""
    mod = MODULES[fname]
    assert mod.N_STATE == len(mod.STATE_NAMES) == 4
    assert mod.PARAM_NAMES == ("eps", "vartheta0", "theta0")
    text = Path(mod.__file__).read_text()
    defs = re.findall(r"^def (\w+)\(", text, flags=re.M)
    assert tuple(defs) == mod.KERNELS
    assert text.count("@numba.njit(cache=True") == len(defs)
    for name in mod.KERNELS:
        kern = getattr(mod, name)
        assert hasattr(kern, "py_func"), f"{name} is not a Numba dispatcher"
        doc = kern.__doc__
        if "updated in place" in doc:  # structure-of-arrays step: no out, arrays updated in place
            assert "Parameters" in doc and "eps : float64 array" in doc, name
            continue
        size = int(re.search(r"out : float64 array, shape \((\d+),\)", doc).group(1))
        slots = re.search(r"out : .*\n\s+slots (.*)", doc).group(1).split(", ")
        assert [s.split(": ")[0] for s in slots] == [str(i) for i in range(size)], name


def test_polar_metadata_consistent(helpers):
    """Layouts and counts of polevault.generated.polar agree with each other and with PAIRS."""
    from derive import model

    assert P.STATE_NAMES == ("r", "rdot", "theta", "thetadot")
    # the specification is the reference: the metadata follows derive/model.py for any parameter count
    assert P.PARAM_NAMES == tuple(model.PARAM_NAMES) and P.N_PARAM == len(model.PARAMS)
    assert P.PAIRS == helpers.PAIRS
    npair = len(P.PAIRS)
    assert npair == NP * (NP + 1) // 2
    assert P.N_SENS1 == N * (1 + NP)
    assert P.N_SENS2 == len(P.STATE_LAYOUT) == N * (1 + NP + npair)
    assert P.SENS1_OFFSET == N and P.SENS2_OFFSET == P.N_SENS1
    assert len(P.OUTPUT_LAYOUT) == len(P.OUTPUT_NAMES) * (1 + NP + npair)
    assert len(P.RELEASE_LAYOUT) == len(P.RELEASE_NAMES) * (1 + NP + npair)
    assert P.GRADIENT_LAYOUT == ("value", *(f"d/d{n}" for n in P.STATE_NAMES), *(f"d/d{n}" for n in P.PARAM_NAMES))
    for layout, base in (
        (P.STATE_LAYOUT, P.STATE_NAMES),
        (P.OUTPUT_LAYOUT, P.OUTPUT_NAMES),
        (P.RELEASE_LAYOUT, P.RELEASE_NAMES),
    ):
        n = len(base)
        assert layout[:n] == base
        for i, j in product(range(n), range(NP)):
            assert layout[helpers.sens1_slot(i, j, n)] == f"d{base[i]}/d{P.PARAM_NAMES[j]}"
        for i, (j, k) in product(range(n), P.PAIRS):
            assert layout[helpers.sens2_slot(i, j, k, n)] == f"d2{base[i]}/d({P.PARAM_NAMES[j]},{P.PARAM_NAMES[k]})"


def test_kernel_out_sizes_match_layouts(helpers):
    """Each kernel's documented out size matches the layout it writes."""
    npair = len(P.PAIRS)
    sizes = {
        "rhs": N,
        "jac": N * N,
        "dfdp": N * NP,
        "initial_state": N,
        "rhs_sens1": P.N_SENS1,
        "initial_sens1": P.N_SENS1,
        "rhs_sens2": P.N_SENS2,
        "initial_sens2": P.N_SENS2,
        "outputs": 4,
        "outputs_sens1": 4 * (1 + NP),
        "outputs_sens2": 4 * (1 + NP + npair),
        "release_residual": 8,
        "horizontal_velocity": 8,
        "apex_height": 8,
        "energy": 8,
        "flight": 4,
        "release_sens1": 6 * (1 + NP),
        "flight_sens1": 4 * (1 + NP),
        "release_sens2": 6 * (1 + NP + npair),
        "flight_sens2": 4 * (1 + NP + npair),
    }
    assert set(sizes) <= set(P.KERNELS)
    for name, size in sizes.items():
        assert helpers.out_size(getattr(P, name)) == size, name
    assert helpers.out_size(C.rhs_cartesian) == helpers.out_size(C.initial_state_cartesian) == 4


def _rk4_reference(f, z, h):
    """Classical RK4 written out with its textbook coefficients (independent of derive.methods)."""
    k1 = f(z)
    k2 = f(z + h / 2 * k1)
    k3 = f(z + h / 2 * k2)
    k4 = f(z + h * k3)
    return z + h * (k1 + 2 * k2 + 2 * k3 + k4) / 6


@pytest.mark.parametrize(
    "fname,name",
    [(f, n) for f, mod in MODULES.items() for n in mod.KERNELS if n.startswith("step_") and "block" not in n],
)
def test_step_kernels_equal_rk4_of_lambdified_rhs(fname, name, catalog_modules, helpers, call, rng):
    """Each fused step equals an RK4 step of lambdify(the step's own RHS expressions) to 1e-12,
    at 200 random valid points and steps h in (0, 0.05]; ``out`` may alias ``z``."""
    spec = {k.name: k for k in catalog_modules[fname][1]}[name]
    n_state = len(spec.state)
    fun = sp.lambdify([spec.state, spec.params], list(spec.rhs), "numpy")
    arg = ("v" if n_state == 5 else "u") if fname == "cartesian.py" else ("s" if n_state == N else "z")
    zb = _arg_bounds(arg, n_state, False, helpers)
    pb = _arg_bounds("p", 3, False, helpers)
    kern = getattr(MODULES[fname], name)
    for _ in range(200):
        z = zb[:, 0] + (zb[:, 1] - zb[:, 0]) * rng.random(n_state)
        p = pb[:, 0] + (pb[:, 1] - pb[:, 0]) * rng.random(3)
        h = 0.05 * rng.random() + 1e-6
        want = _rk4_reference(lambda v: np.array(fun(v, p), dtype=float), z, h)
        got = call(kern, h, z, p)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
        inplace = z.copy()
        kern(h, inplace, p, inplace)
        np.testing.assert_array_equal(inplace, got)


def _lifted_block(n, rng, on_manifold=True):
    x, y = rng.uniform(-1, 1, n), rng.uniform(0.5, 1.4, n)
    xd, yd = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    w = 1 / np.hypot(x, y) if on_manifold else rng.uniform(0.7, 2.0, n)
    return rng.uniform(0.05, 0.2, n), np.array([x, y, xd, yd, w])


def test_block_step_is_rk4_of_the_lifted_rhs(catalog_modules, rng):
    """The structure-of-arrays step gives each sample (off the manifold w = 1/r too, and for a block
    length that is no multiple of the vector width) an RK4 step of lambdify(derive's lifted RHS)."""
    spec = {k.name: k for k in catalog_modules["cartesian.py"][1]}["step_block_lifted"]
    fun = sp.lambdify([spec.state, spec.params], list(spec.rhs), "numpy")
    n, h = 257, 1e-2
    eps, v = _lifted_block(n, rng, on_manifold=False)
    want = np.array(
        [_rk4_reference(lambda z: np.array(fun(z, (eps[i], 0.4, 0.5)), dtype=float), v[:, i], h) for i in range(n)]
    )
    C.step_block_lifted(h, eps, *v)  # updates the rows of v in place
    np.testing.assert_allclose(v.T, want, rtol=1e-14, atol=1e-15)


def test_lifted_step_agrees_with_the_cartesian_step_to_its_order(rng):
    """From w = 1/r, one lifted RK4 step and one Cartesian RK4 step approximate the same motion: they
    differ by O(h^5) (local truncation errors of two discretisations), and w r - 1 = O(h^5) after the
    step.  Halving h must shrink both by about 2^5 = 32."""
    n = 64
    eps, v0 = _lifted_block(n, rng)
    diffs, drifts = [], []
    for h in (4e-2, 2e-2):
        v = v0.copy()
        C.step_block_lifted(h, eps, *v)
        want = np.empty((n, 4))
        for i in range(n):
            C.step_cartesian(h, v0[:4, i].copy(), np.array([eps[i], 0.4, 0.5]), want[i])
        diffs.append(np.max(np.abs(v[:4].T - want)))
        drifts.append(np.max(np.abs(v[4] * np.hypot(v[0], v[1]) - 1)))
    assert diffs[0] < 1e-6 and drifts[0] < 1e-6
    assert diffs[0] / diffs[1] > 20 and drifts[0] / drifts[1] > 20, (diffs, drifts)
