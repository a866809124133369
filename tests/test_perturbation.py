"""The perturbation method: sensitivities of the discrete RK4 solution, moment propagation, shares,
agreement with Monte Carlo.

References, never the code under test:

* central finite differences (h = 1e-6 relative) of the *same* discrete RK4 solution (the value
  slots of :func:`augmented` at perturbed parameters: same step grid, so the same discrete map) for
  the first sensitivities, and of the first-sensitivity slots for the second ones, on the grid and
  at the release (tau_f and apex included).  Criterion |a - b| <= 1e-6 max(|b|, scale), where scale
  is, for grid outputs, the RMS over the grid of the finite difference of that output (its typical
  magnitude: slots that pass through zero are judged against it), and 1 for the release outcomes
  (nondimensional, of order one);
* the SciPy reference solver for the value slots themselves;
* the closed form of the apex at an ideal takeoff, h = vartheta0^2/(2 eps) + sin theta0 - x'_f^2/(2 eps)
  (energy conservation, x'_f = 0 at the nominal point), for dh/dbeta, the second derivatives and the
  variance share of eps (exactly 1/5 at first order with equal relative sigma);
* Monte Carlo with standard errors.

The Monte Carlo comparisons run both methods with ``dt = 1e-2`` (DT_STAT) to keep the sample runs
short: both integrate the same RK4 on the same output-aligned step grid, so the comparison measures
the method (Taylor truncation against sampling), not the time step.
"""

from __future__ import annotations

import copy
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from polevault.model import kernels
from polevault.uncertainty import study as stochastic
from polevault.uncertainty.montecarlo import monte_carlo
from polevault.uncertainty.perturbation import augmented, perturbation, propagate

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

EPS, THETA0 = 0.1, math.pi / 6
K = kernels.N_OUTPUT  # 4 outputs (x, y, x', y') per grid time
R = kernels.N_RELEASE  # 6 release outcomes
NP = kernels.N_PARAM
ALL = ("eps", "vartheta0", "theta0")
H_REL = 1e-5  # finite-difference step relative to each parameter: near the optimum eps_mach^(1/3) of a
# central difference (truncation ~ h^2, rounding ~ eps_mach / h); at 1e-6 rounding dominates the second derivatives
FD_TOL = 1e-6
DT_STAT = 1e-2


@pytest.fixture(scope="module")
def v_ideal() -> float:
    return ref.reference_takeoff(EPS, THETA0)


def _problem(mode: str, v0: float, sigma=0.05, random=ALL, t=None, dt=1e-3) -> stochastic.Study:
    return stochastic.Study(sigma, eps=EPS, theta0=THETA0, vartheta0=v0, random=random, t=t, mode=mode, dt=dt)


def _at(prob: stochastic.Study, p0: np.ndarray) -> stochastic.Study:
    """The study with its nominal moved to p0 and nothing else changed (same grid, same steps): a Study
    validates and solves on construction, so finite differences of the discrete solution copy it."""
    out = copy.copy(prob)
    object.__setattr__(out, "p0", p0)
    return out


def first_slots(vec: np.ndarray, n: int, j: int) -> np.ndarray:
    """d(base)/dp_j of a layout with ``n`` base entries (last axis)."""
    return vec[..., n + n * j : n + n * (j + 1)]


def second_slots(vec: np.ndarray, n: int, j: int, k: int) -> np.ndarray:
    m = kernels.pair_slot(j, k)
    off = n * (1 + NP) + n * m
    return vec[..., off : off + n]


def _mixed_close(actual, expected, scale, tol, label):
    """|a - b| <= tol * max(|b|, scale), slot-wise; names the worst slot on failure."""
    a, b = np.asarray(actual), np.asarray(expected)
    bound = tol * np.maximum(np.abs(b), scale)
    err = np.abs(a - b)
    bad = ~(err <= bound)
    assert not bad.any(), (
        f"{label}: {bad.sum()} slot(s) off; worst |diff|/bound = {np.max(err / bound):.3g} at "
        f"{np.unravel_index(np.argmax(err / bound), err.shape)}"
    )


@pytest.fixture(scope="module", params=["spring", "release"])
def fd_case(request, v_ideal):
    """Nominal order-2 augmented outputs and order-1 outputs at p0 +- h e_j."""
    prob = _problem(request.param, v_ideal)
    q2, r2 = augmented(prob, 2)
    plus, minus, steps = [], [], []
    for j in range(NP):
        h = H_REL * prob.p0[j]
        e = np.zeros(NP)
        e[j] = h
        plus.append(augmented(_at(prob, prob.p0 + e), 1))
        minus.append(augmented(_at(prob, prob.p0 - e), 1))
        steps.append(h)
    return prob, q2, r2, plus, minus, steps


def test_layouts_are_the_documented_ones():
    assert kernels.OUTPUT_LAYOUT[:K] == ("x", "y", "xdot", "ydot")
    assert kernels.OUTPUT_LAYOUT[K + K * 1] == "dx/dvartheta0"
    assert kernels.OUTPUT_LAYOUT[K * (1 + NP) + K * kernels.pair_slot(2, 0) + 1] == "d2y/d(eps,theta0)"
    assert kernels.RELEASE_LAYOUT[R + R * 0 + 5] == "dapex/deps"
    assert kernels.RELEASE_LAYOUT[R * (1 + NP) + R * kernels.pair_slot(1, 1) + 0] == "d2tau_f/d(vartheta0,vartheta0)"


@pytest.mark.parametrize("order", [1, 2])
def test_first_sensitivities_equal_finite_differences_of_the_discrete_solution(fd_case, order):
    prob, q2, r2, plus, minus, steps = fd_case
    q, r = augmented(prob, 1) if order == 1 else (q2, r2)
    for j in range(NP):
        (qp, rp), (qm, rm), h = plus[j], minus[j], steps[j]
        fd = (qp[:, :K] - qm[:, :K]) / (2 * h)  # (G, 4)
        scale = np.sqrt(np.mean(fd**2, axis=0))  # typical magnitude of each output's derivative on the grid
        _mixed_close(first_slots(q, K, j), fd, scale, FD_TOL, f"PM{order} {prob.mode}: d(x, y, x', y')/d{ALL[j]}")
        if prob.mode == "release":
            fd_r = (rp[:R] - rm[:R]) / (2 * h)  # tau_f, x_f, y_f, x'_f, y'_f, apex
            _mixed_close(first_slots(r, R, j), fd_r, 1.0, FD_TOL, f"PM{order}: d(release outcomes)/d{ALL[j]}")


def test_second_sensitivities_equal_finite_differences_of_the_first(fd_case):
    prob, q2, r2, plus, minus, steps = fd_case
    for j in range(NP):
        (qp, rp), (qm, rm), h = plus[j], minus[j], steps[j]
        for k in range(NP):
            fd = (first_slots(qp, K, k) - first_slots(qm, K, k)) / (2 * h)
            scale = np.sqrt(np.mean(fd**2, axis=0))
            _mixed_close(second_slots(q2, K, j, k), fd, scale, FD_TOL, f"{prob.mode}: d2/d({ALL[j]},{ALL[k]})")
            if prob.mode == "release":
                fd_r = (first_slots(rp, R, k) - first_slots(rm, R, k)) / (2 * h)
                _mixed_close(second_slots(r2, R, j, k), fd_r, 1.0, FD_TOL, f"release d2/d({ALL[j]},{ALL[k]})")


def test_order_one_and_two_share_the_value_and_first_slots(fd_case):
    prob = fd_case[0]
    q1, r1 = augmented(prob, 1)
    q2, r2 = fd_case[1], fd_case[2]
    assert q1.shape == (len(prob.t), K * (1 + NP)) and q2.shape == (len(prob.t), K * (1 + NP + 6))
    np.testing.assert_allclose(q1, q2[:, : K * (1 + NP)], rtol=1e-12, atol=1e-13)
    if prob.mode == "release":
        assert r1.shape == (R * (1 + NP),) and r2.shape == (R * (1 + NP + 6),)
        np.testing.assert_allclose(r1, r2[: R * (1 + NP)], rtol=1e-12, atol=1e-13)
    else:
        assert r1 is None


def test_spring_value_slots_match_the_scipy_reference(v_ideal):
    prob = _problem("spring", v_ideal)
    q, rel = augmented(prob, 1)
    assert rel is None
    expect = ref.cartesian(ref.reference_state(EPS, v_ideal, THETA0, prob.t))
    np.testing.assert_allclose(q[:, :K], expect, rtol=0, atol=1e-9)


def test_release_value_slots_match_the_scipy_reference_with_flight(v_ideal):
    prob = _problem("release", v_ideal)
    q, rel = augmented(prob, 1)
    out = ref.release_outcomes(EPS, v_ideal, THETA0)
    np.testing.assert_allclose(rel[:R], [out[n] for n in kernels.RELEASE_NAMES], rtol=0, atol=1e-9)
    tau = out["tau_f"]
    assert prob.t[0] < tau < prob.t[-1]  # the grid covers the spring phase and the flight to the apex
    before = prob.t < tau
    expect = np.empty((len(prob.t), K))
    expect[before] = ref.cartesian(ref.reference_state(EPS, v_ideal, THETA0, prob.t[before]))
    s = prob.t[~before] - tau
    expect[~before] = np.column_stack(
        [
            out["x_f"] + out["xdot_f"] * s,
            out["y_f"] + out["ydot_f"] * s - 0.5 * EPS * s**2,
            np.full_like(s, out["xdot_f"]),
            out["ydot_f"] - EPS * s,
        ]
    )
    np.testing.assert_allclose(q[:, :K], expect, rtol=0, atol=1e-9)
    assert q[-1, 3] == pytest.approx(0.0, abs=1e-9)  # the last grid time is the nominal apex
    assert q[-1, 1] == pytest.approx(out["apex"], abs=1e-9)


# --- moments from the derivatives -------------------------------------------------------------------
def _fd_derivatives(fd_case):
    prob, q2, r2, plus, minus, steps = fd_case
    d1 = np.array([(plus[j][0][:, :K] - minus[j][0][:, :K]) / (2 * steps[j]) for j in range(NP)])  # (3, G, 4)
    d2 = np.empty((NP, NP) + d1.shape[1:])
    for j in range(NP):
        for k in range(NP):
            d2[j, k] = (first_slots(plus[j][0], K, k) - first_slots(minus[j][0], K, k)) / (2 * steps[j])
    r = None
    if prob.mode == "release":
        r1 = np.array([(plus[j][1][:R] - minus[j][1][:R]) / (2 * steps[j]) for j in range(NP)])
        r2_ = np.empty((NP, NP, R))
        for j in range(NP):
            for k in range(NP):
                r2_[j, k] = (first_slots(plus[j][1], R, k) - first_slots(minus[j][1], R, k)) / (2 * steps[j])
        r = (r1, r2_)
    return d1, 0.5 * (d2 + d2.transpose(1, 0, 2, 3)), r


def _taylor(value, d1, d2, var):
    mean1 = value
    var1 = sum(d1[j] ** 2 * var[j] for j in range(NP))
    mean2 = value + 0.5 * sum(d2[j, j] * var[j] for j in range(NP))
    var2 = var1 + 0.5 * sum(d2[j, k] ** 2 * var[j] * var[k] for j in range(NP) for k in range(NP))
    return mean1, var1, mean2, var2


def test_perturbation_moments_follow_from_finite_difference_derivatives(fd_case, v_ideal):
    prob, q2, r2, plus, minus, steps = fd_case
    sigma = {"eps": 0.08, "vartheta0": 0.05, "theta0": 0.03}
    var = np.array([(sigma[n] * prob.p0[i]) ** 2 for i, n in enumerate(ALL)])
    d1, d2, rel = _fd_derivatives(fd_case)
    value = q2[:, :K]
    mean1, var1, mean2, var2 = _taylor(value, d1, d2, var)
    pm1 = perturbation(sigma, order=1, eps=EPS, theta0=THETA0, vartheta0=v_ideal, random=ALL, mode=prob.mode)
    pm2 = perturbation(sigma, order=2, eps=EPS, theta0=THETA0, vartheta0=v_ideal, random=ALL, mode=prob.mode)
    for pm, mean, v in ((pm1, mean1, var1), (pm2, mean2, var2)):
        np.testing.assert_allclose(pm.t, prob.t, rtol=0)
        np.testing.assert_allclose(pm.mean_x, mean[:, 0], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(pm.mean_y, mean[:, 1], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(pm.std_x, np.sqrt(v[:, 0]), rtol=1e-6, atol=1e-12)
        np.testing.assert_allclose(pm.std_y, np.sqrt(v[:, 1]), rtol=1e-6, atol=1e-12)
        assert pm.n == 1 and pm.n_failed == 0 and pm.mode == prob.mode
    if prob.mode == "release":
        r1, r2_ = rel
        value_r = r2[:R]
        m1, v1, m2, v2 = _taylor(value_r, r1, r2_, var)
        for pm, mean, v in ((pm1, m1, v1), (pm2, m2, v2)):
            got = np.array([pm.release[n] for n in kernels.RELEASE_NAMES])
            np.testing.assert_allclose(got[:, 0], mean, rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(got[:, 1], np.sqrt(v), rtol=1e-6, atol=1e-12)
    else:
        assert pm1.release is None and pm2.release is None


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("mode", ["spring", "release"])
def test_variance_shares_add_up_to_one(v_ideal, order, mode):
    pm = perturbation(0.05, order=order, eps=EPS, theta0=THETA0, vartheta0=v_ideal, random=ALL, mode=mode)
    expected_keys = set(ALL) | ({"interaction"} if order == 2 else set())
    assert set(pm.shares) == expected_keys
    for out in ("x", "y"):
        total = sum(np.asarray(pm.shares[k][out]) for k in pm.shares)
        # t = 0: x and y are fixed only if theta0 is not random; here it is, so every point has variance
        np.testing.assert_allclose(total, 1.0, atol=1e-12)
        for k in pm.shares:
            assert np.all(np.asarray(pm.shares[k][out]) >= 0)
    if mode == "release":
        for n in kernels.RELEASE_NAMES:
            assert sum(pm.shares[k][n] for k in pm.shares) == pytest.approx(1.0, abs=1e-12)


def test_share_is_zero_where_there_is_no_variance(v_ideal):
    pm = perturbation(0.05, eps=EPS, theta0=THETA0, vartheta0=v_ideal)  # theta0 fixed: x(0), y(0) certain
    assert pm.std_x[0] == 0.0 and pm.std_y[0] == 0.0
    for k in pm.shares:
        assert pm.shares[k]["x"][0] == 0.0 and pm.shares[k]["y"][0] == 0.0
    assert pm.shares["eps"]["y"][1:].min() > 0


# --- closed form at the ideal takeoff -----------------------------------------------------------------
@pytest.fixture(scope="module")
def ideal_release(v_ideal):
    prob = _problem("release", None, random=ALL)
    q2, r2 = augmented(prob, 2)
    return prob, r2


def test_ideal_takeoff_releases_with_zero_horizontal_velocity(ideal_release, v_ideal):
    prob, r2 = ideal_release
    assert prob.p0[1] == pytest.approx(v_ideal, abs=1e-9)
    assert abs(r2[kernels.RELEASE_NAMES.index("xdot_f")]) < 1e-10
    e, v, th = prob.p0
    assert r2[5] == pytest.approx(v**2 / (2 * e) + math.sin(th), abs=1e-9)


def test_apex_derivatives_match_the_closed_form(ideal_release):
    """h = v^2/(2 e) + sin th - xdot_f^2/(2 e); with xdot_f = 0 at the nominal point."""
    prob, r2 = ideal_release
    e, v, th = prob.p0
    apex = kernels.RELEASE_NAMES.index("apex")
    xdot = kernels.RELEASE_NAMES.index("xdot_f")
    d1 = np.array([first_slots(r2, R, j)[apex] for j in range(NP)])
    g = np.array([first_slots(r2, R, j)[xdot] for j in range(NP)])  # d xdot_f / d beta (FD-tested above)
    np.testing.assert_allclose(d1, [-(v**2) / (2 * e**2), v / e, math.cos(th)], rtol=1e-6)
    hess = np.array([[v**2 / e**3, -v / e**2, 0.0], [-v / e**2, 1 / e, 0.0], [0.0, 0.0, -math.sin(th)]])
    hess -= np.outer(g, g) / e  # the release is not ideal off the nominal point: -xdot_f^2/(2 e)
    for j in range(NP):
        for k in range(j, NP):
            got = second_slots(r2, R, j, k)[apex]
            assert got == pytest.approx(hess[j, k], rel=1e-6, abs=1e-6), (ALL[j], ALL[k])


@pytest.mark.parametrize("sigma", [0.05, 0.1])
def test_apex_share_of_eps_is_one_fifth_at_first_order(sigma):
    """Var h = (v^2/(2e^2))^2 (s e)^2 + (v/e)^2 (s v)^2 = s^2 v^4/e^2 (1/4 + 1): share of eps = 1/5."""
    pm = perturbation(sigma, mode="release", eps=EPS, theta0=THETA0)
    assert pm.shares["eps"]["apex"] == pytest.approx(0.2, abs=1e-6)
    assert pm.shares["vartheta0"]["apex"] == pytest.approx(0.8, abs=1e-6)
    v = pm.problem["vartheta0"]
    std_h = sigma * v**2 / EPS * math.sqrt(1.25)
    assert pm.release["apex"][1] == pytest.approx(std_h, rel=1e-6)
    assert pm.release["apex"][0] == pytest.approx(v**2 / (2 * EPS) + math.sin(THETA0), abs=1e-9)


def test_per_parameter_sigma_with_zero_vartheta0(v_ideal):
    """sigma = {eps: 0.05, vartheta0: 0}: everything comes from eps, as if eps alone were random."""
    pm = perturbation({"eps": 0.05, "vartheta0": 0.0}, mode="release", eps=EPS, theta0=THETA0, vartheta0=v_ideal)
    alone = perturbation(0.05, mode="release", eps=EPS, theta0=THETA0, vartheta0=v_ideal, random=("eps",))
    np.testing.assert_allclose(pm.std_x, alone.std_x, rtol=1e-14, atol=0)
    np.testing.assert_allclose(pm.std_y, alone.std_y, rtol=1e-14, atol=0)
    assert pm.shares["eps"]["apex"] == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(pm.shares["eps"]["y"][1:], 1.0, atol=1e-12)
    # std of the apex from eps alone: |dh/de| sigma e
    assert pm.release["apex"][1] == pytest.approx(0.05 * v_ideal**2 / (2 * EPS), rel=1e-6)


def test_per_parameter_sigma_zero_parameter_has_share_zero(v_ideal):
    pm = perturbation({"eps": 0.05, "vartheta0": 0.0}, mode="release", eps=EPS, theta0=THETA0, vartheta0=v_ideal)
    assert pm.shares["vartheta0"]["apex"] == 0.0
    assert np.all(np.asarray(pm.shares["vartheta0"]["y"]) == 0.0)


def test_propagate_ignores_fixed_parameters():
    first = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    second = np.arange(12.0).reshape(6, 2)
    mean, var, terms = propagate(np.array([10.0, 20.0]), first, second, np.array([0.01, 0.0, 0.04]), (0, 2))
    # pairs (0,0) m=0, (0,2) m=2, (2,2) m=5 carry variance
    np.testing.assert_allclose(mean, [10.0 + 0.5 * (0 * 0.01 + 10 * 0.04), 20.0 + 0.5 * (1 * 0.01 + 11 * 0.04)])
    var_ref = (
        first[0] ** 2 * 0.01
        + first[2] ** 2 * 0.04
        + 0.5 * (second[0] ** 2 * 0.01**2 + second[5] ** 2 * 0.04**2)
        + second[2] ** 2 * 0.01 * 0.04
    )
    np.testing.assert_allclose(var, var_ref, rtol=1e-15)
    assert set(terms) == {0, 2, "interaction"}


# --- validation -----------------------------------------------------------------------------------
@pytest.mark.parametrize("order", [0, 3, 1.5, "1", True])
def test_order_must_be_one_or_two(order):
    with pytest.raises(ValueError, match=rf"`order` must be 1 or 2, got {order!r}"):
        perturbation(0.05, order=order, vartheta0=0.43)


@pytest.mark.parametrize("sigma", [-0.01, 0.5, 0.9])
def test_sigma_is_validated(sigma):
    with pytest.raises(ValueError, match=rf"`sigma` must be in \[0, 0.5\), got {sigma!r}"):
        perturbation(sigma, vartheta0=0.43)


def test_sigma_mapping_with_non_random_parameter_is_rejected():
    with pytest.raises(ValueError, match=r"`sigma` names parameters that are not random: \['theta0'\]"):
        perturbation({"eps": 0.05, "vartheta0": 0.05, "theta0": 0.05}, vartheta0=0.43)


def test_unknown_random_parameter_is_rejected():
    with pytest.raises(ValueError, match=r"`random` must be one of .*got 'k'"):
        perturbation(0.05, random=("eps", "k"), vartheta0=0.43)


def test_bad_grid_is_rejected():
    with pytest.raises(ValueError, match=r"`t` must be strictly increasing, got t\[1\] = 1.0 >= t\[2\] = 0.5"):
        perturbation(0.05, t=[0.0, 1.0, 0.5], vartheta0=0.43)
    with pytest.raises(ValueError, match=r"`t` must be non-negative, got t\[0\] = -0.5"):
        perturbation(0.05, t=[-0.5, 1.0], vartheta0=0.43)


# --- against Monte Carlo --------------------------------------------------------------------------
def _std_within(pm, mc, k=4.0, slack=1e-12):
    for out in ("x", "y"):
        diff = np.abs(getattr(pm, f"std_{out}") - getattr(mc, f"std_{out}"))
        bound = k * mc.se[f"std_{out}"] + slack
        assert np.all(diff <= bound), (
            f"std {out}: worst |PM - MC| / SE = {np.max(diff / np.maximum(mc.se[f'std_{out}'], 1e-300)):.2f}"
        )


@pytest.fixture(scope="module")
def mc_1pct(v_ideal):
    return monte_carlo(0.01, 20_000, eps=EPS, theta0=THETA0, vartheta0=v_ideal, dt=DT_STAT, seed=1)


def test_pm1_std_agrees_with_monte_carlo_at_one_percent(mc_1pct, v_ideal):
    pm = perturbation(0.01, order=1, eps=EPS, theta0=THETA0, vartheta0=v_ideal, dt=DT_STAT)
    assert mc_1pct.n == 20_000 and mc_1pct.n_failed == 0
    np.testing.assert_array_equal(pm.t, mc_1pct.t)
    assert pm.std_x[0] == 0.0 and mc_1pct.std_x[0] <= 1e-12  # t = 0: the start is certain
    _std_within(pm, mc_1pct)


def _gauss_hermite_reference(v0: float, sigma: float, t: np.ndarray, q: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """(mean, std) of (x on t, then y on t) over eps, vartheta0 relative normals: a tensor Gauss-Hermite sum
    of SciPy trajectories, exact to ~1e-10 here (no sampling noise, unlike Monte Carlo)."""
    from scipy.special import roots_hermitenorm

    z, w = roots_hermitenorm(q)
    w = w / math.sqrt(2 * math.pi)
    values, weights = [], []
    for a in range(q):
        for b in range(q):
            c = ref.cartesian(ref.reference_state(EPS * (1 + sigma * z[a]), v0 * (1 + sigma * z[b]), THETA0, t))
            values.append(np.r_[c[:, 0], c[:, 1]])
            weights.append(w[a] * w[b])
    values, weights = np.array(values), np.array(weights)
    mean = weights @ values
    return mean, np.sqrt(weights @ (values - mean) ** 2)


def test_pm2_mean_removes_the_pm1_bias_at_one_percent(mc_1pct, v_ideal):
    """At sigma = 1 % PM1's mean (the nominal trajectory) is biased by 1/2 q'' var, ~1e-4: within Monte
    Carlo's noise, so the contrast is made against a noise-free quadrature reference instead.  PM2's
    error is O(sigma^4) and must be a thousand times smaller."""
    t = np.array([0.0, 0.8, 1.6, 2.4, 3.2])
    mean, _ = _gauss_hermite_reference(v_ideal, 0.01, t)
    errors = {}
    for order in (1, 2):
        pm = perturbation(0.01, order=order, eps=EPS, theta0=THETA0, vartheta0=v_ideal, t=t, dt=DT_STAT)
        errors[order] = float(np.max(np.abs(np.r_[pm.mean_x, pm.mean_y] - mean)))
    assert errors[1] > 1e-5, errors  # a real bias, far above the reference's and RK4's ~1e-10
    assert errors[2] < 1e-3 * errors[1], errors
    pm2 = perturbation(0.01, order=2, eps=EPS, theta0=THETA0, vartheta0=v_ideal, dt=DT_STAT)
    _std_within(pm2, mc_1pct)


def test_pm1_with_random_theta0_agrees_with_monte_carlo(v_ideal):
    random = ("eps", "vartheta0", "theta0")
    mc = monte_carlo(0.01, 20_000, eps=EPS, theta0=THETA0, vartheta0=v_ideal, random=random, dt=DT_STAT, seed=2)
    pm = perturbation(0.01, order=1, eps=EPS, theta0=THETA0, vartheta0=v_ideal, random=random, dt=DT_STAT)
    # t = 0 now carries the theta0 spread: std x(0) = sin(theta0) sigma theta0 at first order
    assert pm.std_x[0] == pytest.approx(math.sin(THETA0) * 0.01 * THETA0, rel=1e-12)
    assert pm.std_y[0] == pytest.approx(math.cos(THETA0) * 0.01 * THETA0, rel=1e-12)
    _std_within(pm, mc)
    assert pm.shares["theta0"]["x"][0] == pytest.approx(1.0)


def test_release_mode_pm1_agrees_with_monte_carlo_at_one_percent(v_ideal):
    kw = dict(eps=EPS, theta0=THETA0, vartheta0=v_ideal, mode="release", dt=DT_STAT)
    mc = monte_carlo(0.01, 20_000, seed=4, **kw)
    pm1 = perturbation(0.01, order=1, **kw)
    pm2 = perturbation(0.01, order=2, **kw)
    assert mc.n_failed == 0 and mc.release is not None
    _std_within(pm1, mc)
    for name in kernels.RELEASE_NAMES:
        (m_mc, s_mc), (se_m, se_s) = mc.release[name], mc.se["release"][name]
        assert abs(pm1.release[name][1] - s_mc) <= 4 * se_s, name
        assert abs(pm2.release[name][1] - s_mc) <= 4 * se_s, name
        assert abs(pm2.release[name][0] - m_mc) <= 4 * se_m + 1e-12, name


@pytest.fixture(scope="module")
def ten_percent(v_ideal):
    kw = dict(eps=EPS, theta0=THETA0, vartheta0=v_ideal, dt=DT_STAT)
    mc = monte_carlo(0.10, 100_000, seed=5, **kw)
    return mc, perturbation(0.10, order=1, **kw), perturbation(0.10, order=2, **kw)


def test_pm2_mean_is_closer_to_monte_carlo_than_pm1_at_ten_percent(ten_percent):
    mc, pm1, pm2 = ten_percent
    assert mc.n == 100_000
    for out in ("x", "y"):
        e1 = getattr(pm1, f"mean_{out}") - getattr(mc, f"mean_{out}")
        e2 = getattr(pm2, f"mean_{out}") - getattr(mc, f"mean_{out}")
        rms1, rms2 = np.sqrt(np.mean(e1**2)), np.sqrt(np.mean(e2**2))
        # margin: PM1's mean error (the missing 1/2 q'' var) is several times PM2's
        assert rms2 < 0.3 * rms1, (out, rms1, rms2)
        assert np.max(np.abs(e2)) < 0.3 * np.max(np.abs(e1)), out
        # PM1's error is a real bias, far above the Monte Carlo noise
        assert rms1 > 5 * np.sqrt(np.mean(mc.se[f"mean_{out}"] ** 2)), out


# --- zero spread, integer order, domain rule, bounded storage ----------------------------------------
@pytest.mark.parametrize("order", [1.0, 2.0, np.float64(1.0)])
def test_order_must_be_an_integer(order):
    with pytest.raises(ValueError, match=r"`order` must be 1 or 2, got "):
        perturbation(0.05, order=order, vartheta0=0.43)


def test_order_accepts_numpy_integers():
    assert perturbation(0.05, order=np.int64(2), vartheta0=0.43, dt=1e-2).method == "pm2"


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("mode", ["spring", "release"])
def test_zero_sigma_gives_exactly_the_nominal_trajectory_and_zero_std(v_ideal, order, mode):
    pm = perturbation(0.0, order=order, vartheta0=v_ideal, mode=mode, dt=1e-2)
    q, rel = augmented(_problem(mode, v_ideal, sigma=0.0, dt=1e-2), order)
    assert np.array_equal(pm.mean_x, q[:, 0]) and np.array_equal(pm.mean_y, q[:, 1])
    assert np.all(pm.std_x == 0.0) and np.all(pm.std_y == 0.0)
    if mode == "release":
        for i, name in enumerate(kernels.RELEASE_NAMES):
            assert pm.release[name] == (rel[i], 0.0)


@pytest.mark.parametrize("order", [1, 2])
def test_a_zero_sigma_parameter_contributes_exactly_nothing(v_ideal, order):
    part = perturbation({"eps": 0.05, "vartheta0": 0.0}, order=order, vartheta0=v_ideal, mode="release", dt=1e-2)
    alone = perturbation(0.05, order=order, vartheta0=v_ideal, random=("eps",), mode="release", dt=1e-2)
    for name in ("mean_x", "std_x", "mean_y", "std_y"):
        assert np.array_equal(getattr(part, name), getattr(alone, name)), name
    assert part.release == alone.release


def test_much_of_theta0_outside_its_domain_raises_as_in_every_method():
    with pytest.raises(ValueError, match=r"`sigma` puts .* of `theta0` outside its domain"):
        perturbation({"theta0": 0.1}, theta0=1.4, vartheta0=0.43, random=("theta0",), dt=1e-2)


def test_a_long_spring_horizon_keeps_only_the_grid_states(v_ideal, peak_memory):
    t = np.linspace(0.0, 300.0, 101)  # 3e5 steps: every SENS2 state would be 96 MB
    pm, peak = peak_memory(lambda: perturbation(0.05, order=2, vartheta0=v_ideal, t=t))
    assert peak < 15e6  # the SENS2 states alone would be 96 MB, the step grid 19 MB
    short = perturbation(0.05, order=2, vartheta0=v_ideal, t=t[:3])
    np.testing.assert_array_equal(pm.std_x[:3], short.std_x)  # the same steps, bit for bit


def test_a_small_part_of_a_distribution_outside_the_domain_warns_as_in_every_method():
    with pytest.warns(RuntimeWarning, match=r"`sigma` puts 3.2e-05 of `eps` outside its domain \(0, 1\)"):
        perturbation({"eps": 0.25}, vartheta0=0.43, random=("eps",), dt=1e-2)


# --- the range of the Taylor expansion ----------------------------------------------------------------
def test_pm_far_beyond_the_range_of_its_expansion_warns_and_names_collocation_or_mc():
    """At t = 100 PM2 gave mean x -74121.9 and std 1.05e5 (on the spring |x| < 1.7; collocation's std 0.68),
    PM1 std 1841, without a word."""
    import polevault as pv

    gh = pv.collocation(0.05, q=5, t=[0.0, 100.0], mode="spring")
    assert gh.std_x[-1] < 1.0  # the yardstick: the spread on the spring stays below the spring's size
    for order in (1, 2):
        with pytest.warns(
            pv.PerturbationRangeWarning, match=r"pm%d has left the range.*collocation.*Monte Carlo" % order
        ):
            pm = perturbation(0.05, order=order, t=[0.0, 100.0])
        assert pm.std_x[-1] > 100 * gh.std_x[-1]  # the warning is no false alarm


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("sigma", [0.05, 0.1])
def test_the_papers_nominal_case_stays_in_the_range_of_the_expansion(sigma, order):
    import warnings

    import polevault as pv

    with warnings.catch_warnings():
        warnings.simplefilter("error", pv.PerturbationRangeWarning)
        pm = perturbation(sigma, order=order)  # spring mode, t up to the nominal release
    assert pm.mode == "spring" and pm.t[-1] == pytest.approx(3.323, abs=1e-3)


def test_the_range_check_follows_the_spread_not_a_fixed_time():
    """The second-order terms grow with sigma relative to the first-order std: halving sigma moves the first
    warned time later, and the warned times are those where PM1 and collocation disagree."""
    import warnings

    import polevault as pv
    from polevault.uncertainty import perturbation as perturb

    t = np.linspace(0.0, 10.0, 41)
    onsets = {}
    for sigma in (0.05, 0.025):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            perturbation(sigma, order=1, t=t)
        text = " ".join(str(w.message) for w in caught if issubclass(w.category, pv.PerturbationRangeWarning))
        onsets[sigma] = float(text.split("y from t = ")[1].split(" ")[0])
    assert onsets[0.05] < onsets[0.025]
    # where PM1 is warned about, its std is off from collocation's by a third or more; before, by less
    pm = perturbation(0.05, order=1, t=t)
    gh = pv.collocation(0.05, q=7, t=t)
    miss = np.abs(pm.std_y[1:] - gh.std_y[1:]) / gh.std_y[1:]  # t = 0: both 0
    warned = t[1:] >= onsets[0.05]
    assert miss[warned].min() > 0.3  # 0.33 at the onset (t = 5.75, r = 0.72), up to 0.82
    assert miss[~warned].max() < 0.25  # 0.20 just before it (r = 0.48)
    assert perturb.RANGE_ERROR == 0.5


# --- the sign of each sensitivity as PM reads it --------------------------------------------------------
def _reference_outputs(mode: str, p, t) -> np.ndarray:
    """x, y, x', y' on ``t`` (spring mode) or the release outcomes (release mode), by SciPy."""
    eps, v0, th0 = p
    if mode == "spring":
        return ref.cartesian(ref.reference_state(eps, v0, th0, t)).T  # (4, G)
    out = ref.release_outcomes(eps, v0, th0)
    return np.array([out[n] for n in kernels.RELEASE_NAMES])


@pytest.mark.parametrize("mode", ["spring", "release"])
@pytest.mark.parametrize("j", range(NP), ids=ALL)
def test_each_first_sensitivity_pm_reads_has_the_sign_and_size_of_the_reference(v_ideal, mode, j):
    """d/dp_j as perturbation() takes it from the augmented layout (_split_grid, _split) against central
    differences of SciPy's solution.  PM1's variance squares each sensitivity, so a sign error (d/dvartheta0
    negated) survived every test but the correlated ones."""
    from polevault.uncertainty.perturbation import _split, _split_grid

    t = np.array([0.5, 1.5, 2.5, 3.2])
    prob = _problem(mode, v_ideal, t=t)
    q, rel = augmented(prob, 1)
    first = _split_grid(q, 1)[1][j] if mode == "spring" else _split(rel, R, 1)[1][j]
    h = H_REL * prob.p0[j]
    e = np.zeros(NP)
    e[j] = h
    fd = (_reference_outputs(mode, prob.p0 + e, t) - _reference_outputs(mode, prob.p0 - e, t)) / (2 * h)
    big = np.abs(fd) > 1e-3  # well above the differences' noise (~1e-7)
    assert big.sum() >= 4
    assert np.array_equal(np.sign(first[big]), np.sign(fd[big]))
    np.testing.assert_allclose(first, fd, rtol=1e-5, atol=1e-6)


def test_check_range_false_skips_the_check_and_changes_no_moment():
    import warnings

    import polevault as pv

    with warnings.catch_warnings():
        warnings.simplefilter("error", pv.PerturbationRangeWarning)
        quiet = perturbation(0.05, order=1, t=[0.0, 100.0], check_range=False)
    with pytest.warns(pv.PerturbationRangeWarning):
        checked = perturbation(0.05, order=1, t=[0.0, 100.0])
    assert np.array_equal(quiet.std_x, checked.std_x) and np.array_equal(quiet.mean_y, checked.mean_y)
    with pytest.raises(ValueError, match=r"`check_range` must be True or False, got 'no'"):
        perturbation(0.05, check_range="no")
