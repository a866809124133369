"""Tests of the symbolic stage ``derive`` (SymPy): equations, errata, sensitivities, emission.

Reference expressions are written out by hand here (from docs/model.md, section 1), never taken from the
module under test; numerical checks integrate lambdified expressions with SciPy.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from derive import lagrange, nondim, write
from derive import model as M
from derive import sensitivity as S

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

r, rd, th, thd = M.STATE
eps, v0, th0 = M.PARAMS
x, y, xd, yd = M.CART_STATE


def is_zero(expr: sp.Expr) -> bool:
    """True when ``expr`` simplifies to 0 (r is taken positive, as on the pole)."""
    rpos = sp.Symbol("r_positive", positive=True)
    expr = sp.sympify(expr).subs(r, rpos)
    return sp.simplify(sp.trigsimp(sp.simplify(expr))) == 0


def hand_polar_rhs(gravity=sp.cos):
    """The nondimensional polar RHS of docs/model.md, typed in by hand (``gravity`` in the theta equation)."""
    return (rd, r * thd**2 + (1 - r) - eps * sp.sin(th), thd, -2 * rd * thd / r - eps * gravity(th) / r)


# --- (a) Lagrange's method vs hand-rolled Euler-Lagrange ------------------------------------------
def test_lagranges_method_matches_euler_lagrange_polar():
    """LagrangesMethod and hand-rolled Euler-Lagrange give the same (R'', theta''), and both equal the
    textbook polar equations R'' = R theta'^2 - (k/m)(R - R0) - g sin(theta),
    theta'' = -2 R' theta'/R - g cos(theta)/R."""
    L = M.lagrangian_polar()
    a = lagrange.via_mechanics(L, [M.R, M.theta])
    b = lagrange.via_euler_lagrange(L, [M.R, M.theta], M.t)
    Rd, thetad = sp.diff(M.R, M.t), sp.diff(M.theta, M.t)
    expected = (
        M.R * thetad**2 - M.k / M.m * (M.R - M.R0) - M.g * sp.sin(M.theta),
        -2 * Rd * thetad / M.R - M.g * sp.cos(M.theta) / M.R,
    )
    for ai, bi, ei in zip(a, b, expected, strict=True):
        assert sp.simplify(ai - bi) == 0
        assert sp.simplify(ai - ei) == 0


def test_lagranges_method_matches_euler_lagrange_cartesian():
    """Both methods agree in Cartesian coordinates and give X'' = -(k/m)(1 - R0/rho) X,
    Y'' = -(k/m)(1 - R0/rho) Y - g with rho = sqrt(X^2 + Y^2)."""
    L = M.lagrangian_cartesian()
    a = lagrange.via_mechanics(L, [M.X, M.Y])
    b = lagrange.via_euler_lagrange(L, [M.X, M.Y], M.t)
    rho = sp.sqrt(M.X**2 + M.Y**2)
    spring = -M.k / M.m * (1 - M.R0 / rho)
    expected = (spring * M.X, spring * M.Y - M.g)
    for ai, bi, ei in zip(a, b, expected, strict=True):
        assert sp.simplify(ai - bi) == 0
        assert sp.simplify(ai - ei) == 0


def test_dimensional_polar_is_the_checked_derivation():
    """nondim.dimensional_polar returns the (cross-checked) LagrangesMethod accelerations."""
    Rd, thetad = sp.diff(M.R, M.t), sp.diff(M.theta, M.t)
    expected = (
        M.R * thetad**2 - M.k / M.m * (M.R - M.R0) - M.g * sp.sin(M.theta),
        -2 * Rd * thetad / M.R - M.g * sp.cos(M.theta) / M.R,
    )
    got = nondim.dimensional_polar()
    assert len(got) == 2
    assert all(sp.simplify(a - e) == 0 for a, e in zip(got, expected))


def test_same_equations_detects_a_difference():
    """lagrange.same_equations accepts equal-after-simplification tuples and rejects different ones."""
    assert lagrange.same_equations((sp.sin(th) ** 2 + sp.cos(th) ** 2, r), (sp.Integer(1), r))
    assert not lagrange.same_equations((sp.sin(th), r), (sp.cos(th), r))
    assert not lagrange.same_equations((r,), (r, r))


# --- (b) nondimensional polar form and the eq. (4) erratum ----------------------------------------
def test_polar_rhs_equals_design_form():
    """nondim.polar_rhs() equals the docs/model.md form typed in here, slot by slot."""
    f = nondim.polar_rhs()
    assert len(f) == 4
    for got, want in zip(f, hand_polar_rhs(), strict=True):
        assert is_zero(got - want), (got, want)


def test_theta_equation_gravity_term_is_cosine():
    """The theta equation's gravity term is -(eps/r) cos(theta): removing the Coriolis term leaves
    exactly that, and its eps-derivative is -cos(theta)/r."""
    f3 = nondim.polar_rhs()[3]
    assert is_zero(f3 - (-2 * rd * thd / r) - (-eps * sp.cos(th) / r))
    assert is_zero(sp.diff(f3, eps) + sp.cos(th) / r)


def test_theta_equation_differs_from_paper_eq4():
    """Erratum of eq. (4): the paper prints -(eps/r) sin(theta); the derived equation differs from it
    (by eps (sin - cos)/r) while the r equation agrees with the paper."""
    f = nondim.polar_rhs()
    paper = M.paper_printed_rhs()
    assert is_zero(paper[3] - hand_polar_rhs(gravity=sp.sin)[3])  # the paper's form, as printed
    assert not is_zero(f[3] - paper[3])
    assert is_zero(f[3] - paper[3] - eps * (sp.sin(th) - sp.cos(th)) / r)
    assert is_zero(f[1] - paper[1])
    # numerically, too, at a point where sin != cos
    point = {r: 0.9, rd: 0.1, th: 0.4, thd: 0.3, eps: 0.1}
    assert abs(float(f[3].subs(point)) - float(paper[3].subs(point))) > 1e-3


def test_polar_rhs_guard_rejects_the_paper_form(monkeypatch):
    """polar_rhs raises DerivationError when the closed form it checks against is the paper's (wrong)
    eq. (4): a wrong derivation (or a wrong check) cannot be emitted silently."""
    monkeypatch.setattr(M, "design_rhs", M.paper_printed_rhs)
    nondim.polar_rhs.cache_clear()
    try:
        with pytest.raises(nondim.DerivationError):
            nondim.polar_rhs()
    finally:
        monkeypatch.undo()
        nondim.polar_rhs.cache_clear()
    assert is_zero(nondim.polar_rhs()[3] - hand_polar_rhs()[3])


def _takeoff(exprs, eps0=0.1, theta0=np.pi / 6):
    """Solve x'(tau_f) = 0 for vartheta0 with the RHS ``exprs`` (lambdified, SciPy DOP853).

    Returns (vartheta0, tau_f, apex after release, release state).
    """
    fun = sp.lambdify([M.STATE, M.PARAMS], list(exprs), "math")

    def release(speed):
        p = (eps0, speed, theta0)
        s0 = [1.0, -speed * np.cos(theta0), theta0, speed * np.sin(theta0)]
        event = lambda t, s: s[0] - 1.0  # noqa: E731
        event.terminal, event.direction = True, 1.0
        sol = solve_ivp(lambda t, s: fun(s, p), (0.0, 20.0), s0, method="DOP853", rtol=1e-11, atol=1e-12, events=event)
        assert sol.t_events[0].size == 1
        return sol.t_events[0][0], sol.y_events[0][0]

    def xdot(speed):
        _, (rr, rrd, tt, ttd) = release(speed)
        return rrd * np.cos(tt) - rr * ttd * np.sin(tt)

    speed = brentq(xdot, 0.3, 0.7, xtol=1e-13)
    tau, s = release(speed)
    rr, rrd, tt, ttd = s
    ydot = rrd * np.sin(tt) + rr * ttd * np.cos(tt)
    return speed, tau, rr * np.sin(tt) + ydot**2 / (2 * eps0), s


def test_takeoff_with_derived_equations_matches_paper_numbers():
    """With the derived equations the takeoff speed is the paper's 0.432, vartheta0 and tau_f equal the
    SciPy reference's (converged tau_f ~ 3.323, not the paper's 3.337) and the apex equals the energy
    prediction vartheta0^2/(2 eps) + sin(theta0) (docs/model.md)."""
    speed, tau, apex, _ = _takeoff(nondim.polar_rhs())
    assert speed == pytest.approx(0.432, abs=1e-3)  # the paper's (three-digit) value
    # the hand-written equations of tests/reference.py give the same takeoff and release, to solver accuracy
    assert speed == pytest.approx(ref.reference_takeoff(0.1, np.pi / 6), rel=0, abs=1e-9)
    assert tau == pytest.approx(ref.reference_release(0.1, speed, np.pi / 6)[0], rel=0, abs=1e-8)
    assert apex == pytest.approx(speed**2 / 0.2 + np.sin(np.pi / 6), rel=1e-8)
    assert apex == pytest.approx(1.432, abs=1e-3)


def test_takeoff_with_paper_eq4_gives_wrong_speed():
    """Erratum check: the paper's printed sin(theta) gives vartheta0 ~ 0.477, not its own 0.432."""
    speed, _, apex, _ = _takeoff(M.paper_printed_rhs())
    assert speed == pytest.approx(0.477, abs=1e-3)
    assert abs(speed - 0.432) > 0.03
    # and energy is not conserved: the apex misses the energy prediction
    assert abs(apex - (speed**2 / 0.2 + np.sin(np.pi / 6))) > 0.05


def test_on_spring_peak_height_is_papers_h():
    """The paper's h = 1.191 is the peak of y(tau) if the mass stays on the spring: ~1.1925 at
    tau ~ 4.6 (docs/model.md, section 2), well below the free-flight apex ~1.432."""
    speed, *_ = _takeoff(nondim.polar_rhs())
    fun = sp.lambdify([M.STATE, M.PARAMS], list(nondim.polar_rhs()), "math")
    p = (0.1, speed, np.pi / 6)
    s0 = [1.0, -speed * np.cos(np.pi / 6), np.pi / 6, speed * np.sin(np.pi / 6)]
    ydot = lambda t, s: s[1] * np.sin(s[2]) + s[0] * s[3] * np.cos(s[2])  # noqa: E731
    ydot.direction = -1.0  # y' = 0 at tau = 0 too: keep every crossing, take the one after takeoff
    sol = solve_ivp(lambda t, s: fun(s, p), (0.0, 10.0), s0, method="DOP853", rtol=1e-11, atol=1e-12, events=ydot)
    later = sol.t_events[0] > 1.0
    assert later.sum() == 1
    tau_peak = sol.t_events[0][later][0]
    rr, _, tt, _ = sol.y_events[0][later][0]
    assert tau_peak == pytest.approx(4.6, abs=0.1)
    assert rr * np.sin(tt) == pytest.approx(1.1925, abs=5e-4)


# --- (c) energy conservation ---------------------------------------------------------------------
def test_energy_is_the_design_expression():
    """model.energy_polar() is E = (r'^2 + r^2 theta'^2)/2 + (1 - r)^2/2 + eps r sin(theta)."""
    E = (rd**2 + r**2 * thd**2) / 2 + (1 - r) ** 2 / 2 + eps * r * sp.sin(th)
    assert sp.simplify(M.energy_polar() - E) == 0


def test_energy_is_conserved_symbolically():
    """grad E . f simplifies to 0 for the derived RHS (and not for the paper's eq. (4))."""
    E = M.energy_polar()
    f = nondim.polar_rhs()
    dE = sum(sp.diff(E, s) * fi for s, fi in zip(M.STATE, f))
    assert is_zero(dE)
    paper = M.paper_printed_rhs()
    dE_paper = sum(sp.diff(E, s) * fi for s, fi in zip(M.STATE, paper))
    assert not is_zero(dE_paper)
    assert is_zero(dE_paper - eps * r * thd * (sp.cos(th) - sp.sin(th)))


def test_cartesian_energy_is_conserved_symbolically():
    """The Cartesian form conserves (x'^2 + y'^2)/2 + (rho - 1)^2/2 + eps y, rho = |(x, y)|."""
    u = nondim.cartesian_rhs()
    rho = sp.sqrt(x**2 + y**2)
    E = (xd**2 + yd**2) / 2 + (rho - 1) ** 2 / 2 + eps * y
    assert sp.simplify(sum(sp.diff(E, s) * ui for s, ui in zip(M.CART_STATE, u))) == 0


# --- (d) output derivatives and the eq. (15) erratum ---------------------------------------------
@pytest.mark.parametrize("j", range(S.N_PARAM), ids=M.PARAM_NAMES)
def test_output_derivative_x_has_minus_sign(j):
    """Erratum of eq. (15): x^n = r^n cos(theta) - r theta^n sin(theta) from total_derivative of
    x = r cos(theta); the paper's '+' version is not equal."""
    Sr, Sth = S.S1[0][j], S.S1[2][j]
    got = S.total_derivative(r * sp.cos(th), j)
    minus = Sr * sp.cos(th) - r * Sth * sp.sin(th)
    plus = Sr * sp.cos(th) + r * Sth * sp.sin(th)
    assert sp.simplify(got - minus) == 0
    assert sp.simplify(got - plus) != 0


def test_horizontal_velocity_is_time_derivative_of_x():
    """The x' output is d/dtau (r cos theta) along the motion (same minus sign as eq. (15))."""
    q = M.outputs_polar()
    f = nondim.polar_rhs()
    for pos, vel in ((q[0], q[2]), (q[1], q[3])):
        ddt = sum(sp.diff(pos, s) * fi for s, fi in zip(M.STATE, f))
        assert sp.simplify(ddt - vel) == 0
    assert sp.simplify(q[2] - (rd * sp.cos(th) - r * thd * sp.sin(th))) == 0


def _chain_rule(expr: sp.Expr, ks: tuple[int, ...]) -> sp.Expr:
    """Independent total derivative: make s_i functions of p, differentiate, rename derivatives.

    Derivative(s_i, p_j) -> S_ij and Derivative(s_i, p_j, p_k) -> S_i(jk).
    """
    funcs = [sp.Function(f"F{i}")(*M.PARAMS) for i in range(S.N_STATE)]
    e = expr.subs(dict(zip(M.STATE, funcs)))
    for k in ks:
        e = sp.diff(e, M.PARAMS[k])
    for i, F in enumerate(funcs):  # second derivatives first, so no first derivative is split
        for a, b in S.PAIRS:
            e = e.subs(sp.diff(F, M.PARAMS[a], M.PARAMS[b]), S.S2[i][S.pair_index(a, b)])
        for a in range(S.N_PARAM):
            e = e.subs(sp.diff(F, M.PARAMS[a]), S.S1[i][a])
    assert not e.atoms(sp.Derivative)
    return e.subs(dict(zip(funcs, M.STATE)))


def _same(a: sp.Expr, b: sp.Expr) -> bool:
    """a == b after expansion (cheap), else after simplification."""
    d = sp.expand(a - b)
    return d == 0 or sp.simplify(d) == 0


CHAIN_RULE_CASES = {
    "f_rdot": lambda: nondim.polar_rhs()[1],
    "f_thetadot": lambda: nondim.polar_rhs()[3],
    "ydot": lambda: M.outputs_polar()[3],
    "apex": M.apex_height,
}


@pytest.mark.parametrize("name", sorted(CHAIN_RULE_CASES))
def test_total_derivative_is_the_chain_rule(name):
    """sensitivity.total_derivative (order 1 and 2) equals SymPy's chain rule with s = s(p)."""
    expr = CHAIN_RULE_CASES[name]()
    for j in range(S.N_PARAM):
        assert _same(S.total_derivative(expr, j), _chain_rule(expr, (j,))), (name, j)
    for j, k in ((0, 0), (0, 2), (1, 2), (2, 2)):
        second = S.total_derivative(S.total_derivative(expr, j), k)
        assert _same(second, _chain_rule(expr, (j, k))), (name, j, k)


def test_x_second_derivative_closed_form():
    """D_k D_j x = S_r,jk cos - (S_r,j S_th,k + S_r,k S_th,j) sin - r S_th,jk sin - r S_th,j S_th,k cos."""
    j, k = 1, 2
    m = S.pair_index(j, k)
    Srj, Srk, Stj, Stk = S.S1[0][j], S.S1[0][k], S.S1[2][j], S.S1[2][k]
    Srjk, Stjk = S.S2[0][m], S.S2[2][m]
    want = Srjk * sp.cos(th) - (Srj * Stk + Srk * Stj) * sp.sin(th) - r * Stjk * sp.sin(th) - r * Stj * Stk * sp.cos(th)
    got = S.total_derivative(S.total_derivative(r * sp.cos(th), j), k)
    assert sp.simplify(got - want) == 0


@pytest.mark.parametrize("j", range(S.N_PARAM), ids=M.PARAM_NAMES)
def test_release_time_sensitivity_closed_form(j):
    """For g = r - 1: d tau_f / d p_j = -S_r,j / r' (from D_j g = r' T_j + S_r,j = 0)."""
    got = S.release_event().first[j]
    assert sp.simplify(got + S.S1[0][j] / rd) == 0


# --- (e) Cartesian form --------------------------------------------------------------------------
def test_cartesian_rhs_equals_hand_form():
    """cartesian_rhs() = (x', y', x (1/rho - 1), y (1/rho - 1) - eps), trig-free."""
    u = nondim.cartesian_rhs()
    rho = sp.sqrt(x**2 + y**2)
    want = (xd, yd, x * (1 / rho - 1), y * (1 / rho - 1) - eps)
    assert all(sp.simplify(a - b) == 0 for a, b in zip(u, want, strict=True))
    assert not any(e.has(sp.sin, sp.cos) for e in u)


@pytest.mark.parametrize("wrong", ["gravity_up", "gravity_in_x", "spring_sign"])
def test_cartesian_matches_polar_rejects_wrong_forms(wrong):
    """Deliberately wrong Cartesian forms (gravity sign, gravity along x, spring sign) are rejected."""
    rho = sp.sqrt(x**2 + y**2)
    spring = 1 / rho - 1
    forms = {
        "gravity_up": (xd, yd, x * spring, y * spring + eps),
        "gravity_in_x": (xd, yd, x * spring - eps, y * spring),
        "spring_sign": (xd, yd, -x * spring, -y * spring - eps),
    }
    assert nondim.cartesian_matches_polar(forms[wrong]) is False


def test_lifted_rhs_is_the_polynomial_hand_form():
    """lifted_rhs() = (x', y', x (w - 1), y (w - 1) - eps, -w^3 (x x' + y y')): no root, no division."""
    w = M.cw
    got = nondim.lifted_rhs()
    want = (xd, yd, x * (w - 1), y * (w - 1) - eps, -(w**3) * (x * xd + y * yd))
    assert all(sp.expand(a - b) == 0 for a, b in zip(got, want, strict=True))
    for e in got:
        assert e.is_polynomial(*M.LIFTED_STATE, eps)
        assert not e.has(sp.sqrt(x**2 + y**2)) and all(p.exp > 0 for p in e.atoms(sp.Pow))


def test_lifted_form_keeps_w_equal_to_one_over_r():
    """Independently of derive's check: along the lifted flow d/dtau (w^2 (x^2 + y^2)) = 0 on w r = 1,
    so the manifold is invariant."""
    w = M.cw
    f = nondim.lifted_rhs()
    invariant = w**2 * (x**2 + y**2)
    rate = sum(sp.diff(invariant, v) * fv for v, fv in zip(M.LIFTED_STATE, f))
    assert sp.simplify(rate.subs(w, 1 / sp.sqrt(x**2 + y**2))) == 0


@pytest.mark.parametrize("wrong", ["w_rate_sign", "w_rate_power", "spring_in_w"])
def test_lifted_check_rejects_wrong_lifts(wrong):
    """nondim.lifted_matches_cartesian rejects lifts with a wrong w' (sign, power) or spring term."""
    w = M.cw
    good = list(nondim.lifted_rhs())
    forms = {
        "w_rate_sign": good[:4] + [w**3 * (x * xd + y * yd)],
        "w_rate_power": good[:4] + [-(w**2) * (x * xd + y * yd)],
        "spring_in_w": [xd, yd, x * (1 - w), y * (1 - w) - eps, good[4]],
    }
    assert nondim.lifted_matches_cartesian(tuple(forms[wrong])) is False


# --- (f) emission is pure and deterministic -------------------------------------------------------
def test_render_is_pure_and_deterministic(tmp_path, monkeypatch):
    """write.render() twice gives identical dicts of texts, touches no file, and matches generated/."""
    before = {p.name: p.stat().st_mtime_ns for p in write.GENERATED.glob("*.py")}
    first = write.render()
    second = write.render()
    assert first == second
    assert set(first) == {"__init__.py", "polar.py", "cartesian.py"}
    assert all(isinstance(text, str) and text.endswith("\n") for text in first.values())
    assert {p.name: p.stat().st_mtime_ns for p in write.GENERATED.glob("*.py")} == before
    assert write.check(first) == []
    # write() into an empty directory reproduces the texts byte for byte (without clearing the
    # project's Numba caches, which write() does whenever it writes)
    cleared = []
    monkeypatch.setattr(write, "clear_numba_caches", lambda root: cleared.append(root) or 0)
    written = write.write(first, directory=tmp_path)
    assert sorted(written) == sorted(first)
    assert {p.name: p.read_text() for p in tmp_path.glob("*.py")} == first
    assert len(cleared) == 1
    assert write.write(first, directory=tmp_path) == []
    assert len(cleared) == 1


def test_check_names_drifted_files(tmp_path):
    """write.check reports a changed, a missing and an extra file by path."""
    files = {"a.py": "A\n", "b.py": "B\n"}
    (tmp_path / "a.py").write_text("A changed\n")
    (tmp_path / "extra.py").write_text("X\n")
    bad = write.check(files, directory=tmp_path)
    assert len(bad) == 3
    assert any("a.py" in line and "differs" in line for line in bad)
    assert any("b.py" in line and "missing" in line for line in bad)
    assert any("extra.py" in line and "not emitted" in line for line in bad)
    (tmp_path / "a.py").write_text("A\n")
    (tmp_path / "b.py").write_text("B\n")
    (tmp_path / "extra.py").unlink()
    assert write.check(files, directory=tmp_path) == []


def test_check_passes_under_different_hash_seeds(root):
    """`python -m derive --check` passes in two subprocesses with different PYTHONHASHSEED values
    (set/dict ordering must not leak into the emitted text)."""
    procs = []
    for seed in ("0", "4242"):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        env.pop("PYTHONPATH", None)
        procs.append(
            subprocess.Popen(
                [sys.executable, "-m", "derive", "--check"],
                cwd=root,
                env=env,
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                text=True,
            )
        )
    for seed, proc in zip(("0", "4242"), procs):
        out, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, f"PYTHONHASHSEED={seed}: {out}\n{err}"
        assert "up to date" in out


# --- (g) the emitted addition theorem for an angle's stage values ----------------------------------
def test_shifted_trig_lines_give_sin_and_cos_of_the_shifted_angle():
    """The lines emit._shifted_trig prints give sin, cos of (a + d) to within 3e-16 of a 50-digit
    mpmath reference, on both sides of the switch to the math library (|d| = SHIFT_MAX)."""
    import math

    import mpmath

    from derive import emit

    lines = emit._shifted_trig("d", "z", "s0", "c0", "s1", "c1")
    code = compile("\n".join(lines), "<shifted_trig>", "exec")
    rng = np.random.default_rng(7)
    mpmath.mp.dps = 50
    worst = 0.0
    for a in rng.uniform(-2.0, 2.0, 200):  # |a + d| < 2.3: half an ulp of the sum is below 2.3e-16
        for d in (*rng.uniform(-emit.SHIFT_MAX, emit.SHIFT_MAX, 10), emit.SHIFT_MAX * 0.999, 0.05, -0.2, 1e-9):
            env = {"math": math, "d": d, "z": a + d, "s0": math.sin(a), "c0": math.cos(a)}
            exec(code, env)
            exact = mpmath.mpf(a) + mpmath.mpf(d)
            worst = max(worst, abs(env["s1"] - float(mpmath.sin(exact))), abs(env["c1"] - float(mpmath.cos(exact))))
    assert worst < 3e-16, worst


def test_emitted_step_follows_any_explicit_tableau():
    """emit_step with the 3/8 rule (rows with two and three terms, a negative coefficient) on the polar
    RHS: the emitted kernel equals that tableau applied to lambdify(RHS) in NumPy, for steps on both
    sides of the addition-theorem switch and for a negative step."""
    import math

    import numba

    from derive import emit

    a = ((), (sp.Rational(1, 3),), (sp.Rational(-1, 3), 1), (1, -1, 1))
    b = (sp.Rational(1, 8), sp.Rational(3, 8), sp.Rational(3, 8), sp.Rational(1, 8))
    f = nondim.polar_rhs()
    step = emit.Step("step_38", tuple(M.STATE), tuple(M.PARAMS), f, a, b, "3/8 rule")
    source = emit.emit_step(step).replace("cache=True, ", "")
    namespace = {"math": math, "numba": numba}
    exec(compile(source, "<step_38>", "exec"), namespace)
    kernel = namespace["step_38"]
    fun = sp.lambdify([M.STATE, M.PARAMS], list(f), "numpy")
    af = [[float(c) for c in row] for row in a]
    bf = [float(c) for c in b]
    p = np.array([0.1, 0.43, 0.5])
    rng = np.random.default_rng(3)
    for h in (1e-3, 0.02, 0.3, -0.05):
        for _ in range(20):
            z = np.array([rng.uniform(0.6, 1.2), rng.uniform(-1, 1), rng.uniform(0.2, 1.4), rng.uniform(-2, 2)])
            ks = []
            for row in af:
                zs = z + h * sum((c * k for c, k in zip(row, ks)), np.zeros(4))
                ks.append(np.array(fun(zs, p), dtype=float))
            want = z + h * sum(c * k for c, k in zip(bf, ks))
            got = np.empty(4)
            kernel(h, z, p, got)
            np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-14)
