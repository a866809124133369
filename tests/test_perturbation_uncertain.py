"""The perturbation method with stated distributions and correlation: PM1's J Σ Jᵀ against finite
differences of the RK4 samples and a correlated Monte Carlo, PM2's third- and fourth-moment terms
against closed forms and collocation, and Gaussian independent results unchanged."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import polevault as pv
from polevault.model import kernels
from polevault.model.parameters import SPACE
from polevault.uncertainty import collocation as quadrature
from polevault.uncertainty import perturbation as perturb
from polevault.uncertainty import study as stochastic

V0 = 0.432
EPS = 0.1
NP = kernels.N_PARAM
RHO3 = [[1.0, 0.6, -0.3], [0.6, 1.0, 0.2], [-0.3, 0.2, 1.0]]


def _uncertain(cv: float) -> dict:
    return {
        "eps": pv.LogNormal(cv=cv),
        "vartheta0": pv.Uniform(cv=cv),
        "theta0": pv.TruncatedNormal(cv, 0.5, 0.56),
    }


# --- PM1: J Σ Jᵀ -------------------------------------------------------------------------------
def _fd_jacobian(study: stochastic.Study) -> dict[str, np.ndarray]:
    """d output / d parameter (n_param, ...) by Richardson-extrapolated central differences of the
    Monte Carlo sample kernel (an RK4 run per point), independent of the sensitivity equations."""
    p0 = np.array(study.p0)

    def central(h_rel):
        rows = []
        for j in range(NP):
            for sign in (1.0, -1.0):
                p = p0.copy()
                p[j] += sign * h_rel * p0[j]
                rows.append(p)
        out = quadrature.node_outputs(study, np.array(rows))
        step = h_rel * p0
        return {k: np.array([(v[2 * j] - v[2 * j + 1]) / (2 * step[j]) for j in range(NP)]) for k, v in out.items()}

    coarse, fine = central(2e-3), central(1e-3)
    return {k: (4.0 * fine[k] - coarse[k]) / 3.0 for k in fine}


@pytest.mark.parametrize("mode", ["spring", "release"])
def test_pm1_with_correlation_is_the_finite_difference_j_sigma_jt(mode):
    study = pv.Study(uncertain=_uncertain(0.03), correlation=RHO3, vartheta0=V0, mode=mode, t=np.linspace(0, 1.2, 7))
    cov = np.asarray(study.covariance)
    assert abs(cov[0, 1]) > 0.1 * math.sqrt(cov[0, 0] * cov[1, 1])  # the cross terms matter
    jac = _fd_jacobian(study)
    pm = pv.perturbation(study)
    for name, got in (("x", pm.std_x), ("y", pm.std_y)):
        var = np.einsum("a...,ab,b...->...", jac[name], cov, jac[name])
        np.testing.assert_allclose(got**2, var, rtol=1e-8, atol=1e-8 * var.max(), err_msg=name)
    if mode == "release":
        for name in kernels.RELEASE_NAMES:
            var = float(jac[name] @ cov @ jac[name])
            assert pm.release[name][1] ** 2 == pytest.approx(var, rel=1e-8), name


@pytest.mark.parametrize("order", [1, 2])
def test_shares_with_correlation_sum_to_one_with_a_correlation_entry(order):
    study = pv.Study(uncertain=_uncertain(0.03), correlation=RHO3, vartheta0=V0, mode="release", t=[0.0, 0.6, 1.2])
    pm = pv.perturbation(study, order=order)
    expected = {"eps", "vartheta0", "theta0", "correlation"} | ({"interaction"} if order == 2 else set())
    assert set(pm.shares) == expected
    for name in kernels.RELEASE_NAMES:
        assert sum(pm.shares[k][name] for k in pm.shares) == pytest.approx(1.0, abs=1e-12), name
    np.testing.assert_allclose(sum(np.asarray(pm.shares[k]["y"]) for k in pm.shares)[1:], 1.0, atol=1e-12)
    assert any(pm.shares["correlation"][n] != 0.0 for n in kernels.RELEASE_NAMES)
    # each parameter's own share is its J_n^2 C_nn part: the independent study's variance times its share there
    alone = pv.perturbation(pv.Study(uncertain=_uncertain(0.03), vartheta0=V0, mode="release", t=[0.0, 0.6, 1.2]))
    if order == 1:
        for k in ("eps", "vartheta0", "theta0"):
            own = pm.shares[k]["apex"] * pm.release["apex"][1] ** 2
            assert own == pytest.approx(alone.shares[k]["apex"] * alone.release["apex"][1] ** 2, rel=1e-12), k


def test_correlated_monte_carlo_agrees_with_pm1_within_4_se():
    uncertain = {"eps": pv.LogNormal(cv=0.01), "vartheta0": pv.Normal(cv=0.01)}
    rho = [[1.0, 0.8], [0.8, 1.0]]
    kw = dict(vartheta0=V0, mode="release", t=[0.0, 0.8, 1.6])
    mc = pv.monte_carlo(n=6000, uncertain=uncertain, correlation=rho, seed=11, **kw)
    pm = pv.perturbation(uncertain=uncertain, correlation=rho, **kw)
    independent = pv.perturbation(uncertain=uncertain, **kw)
    far = 0
    for name in kernels.RELEASE_NAMES:
        se_mean, se_std = mc.se["release"][name]
        assert abs(mc.release[name][0] - pm.release[name][0]) <= 4 * se_mean, name
        assert abs(mc.release[name][1] - pm.release[name][1]) <= 4 * se_std, name
        far += abs(mc.release[name][1] - independent.release[name][1]) > 4 * se_std
    for got, ref, se in ((pm.std_y, mc.std_y, mc.se["std_y"]), (pm.std_x, mc.std_x, mc.se["std_x"])):
        assert np.all(np.abs(got - ref) <= 4 * se + 1e-15)
    assert far >= 3  # the test sees the correlation: without it PM1 would be off


def test_non_positive_definite_correlation_raises_through_perturbation():
    with pytest.raises(ValueError, match="`correlation` must be positive definite"):
        pv.perturbation(uncertain=_uncertain(0.02), correlation=[[1, 0.9, 0.9], [0.9, 1, -0.9], [0.9, -0.9, 1]])


def test_pm1_and_collocation_agree_as_cv_goes_to_zero():
    errors = []
    for cv in (1e-2, 1e-3):
        kw = dict(uncertain=_uncertain(cv), correlation=RHO3, vartheta0=V0, mode="release", t=[0.0, 0.8])
        pm = pv.perturbation(**kw)
        gh = pv.collocation(q=12, **kw)  # Gauss-Hermite in the copula's normals: the uniform's Phi(z) needs q ~ 12
        errors.append(max(abs(pm.release[n][1] / gh.release[n][1] - 1) for n in ("apex", "x_f", "tau_f")))
    assert errors[1] < 1e-4
    assert errors[1] < 0.1 * errors[0]  # the error vanishes with cv (here as cv^2)


# --- PM2: third and fourth central moments -----------------------------------------------------
def _pm_errors(study) -> dict[str, np.ndarray]:
    """Relative error of the std of each release outcome against collocation (q = 12, the Gauss rule of
    the distribution: an independent quadrature) for PM1, PM2 and PM2 with Gaussian moments (the old
    formula: the variances alone)."""
    gh = pv.collocation(study, q=12)
    ref = np.array([gh.release[n][1] for n in kernels.RELEASE_NAMES])
    pm1, pm2 = (pv.perturbation(study, order=k) for k in (1, 2))
    _, rel = perturb.augmented(study, 2)
    _, var_g, _ = _old_propagate(*perturb._split(rel, kernels.N_RELEASE, 2), study.variance, study.index)
    return {
        "pm1": np.abs(np.array([pm1.release[n][1] for n in kernels.RELEASE_NAMES]) / ref - 1),
        "pm2": np.abs(np.array([pm2.release[n][1] for n in kernels.RELEASE_NAMES]) / ref - 1),
        "gauss": np.abs(np.sqrt(var_g) / ref - 1),
    }


@pytest.mark.parametrize("name", ["eps", "vartheta0"])
def test_pm2_with_a_skewed_input_converges_faster_than_pm1_and_gaussian_pm2(name):
    """A truncated normal whose bounds scale with its spread keeps its skewness (-0.61) as cv -> 0, so
    the J H mu3 term is the leading correction (order cv^3 against J^2 v of order cv^2): with it PM2's
    std error falls as cv^2, without it (PM1, or PM2 fed the variances alone) as cv."""
    errors = {}
    for cv in (0.04, 0.02):
        nominal = EPS if name == "eps" else V0
        spread = {name: pv.TruncatedNormal(cv, nominal * (1 - 3 * cv), nominal * (1 + 1.5 * cv))}
        study = pv.Study(uncertain=spread, vartheta0=V0, mode="release", t=[0.0, 0.8])
        m = study.marginals[name]
        var, third, _ = m.central_moments()
        assert third / var**1.5 == pytest.approx(-0.61, abs=0.01)
        errors[cv] = _pm_errors(study)
    fine, coarse = errors[0.02], errors[0.04]
    assert np.median(fine["pm2"] / fine["pm1"]) < 0.3 and np.median(fine["pm2"] / fine["gauss"]) < 0.3, fine
    if name == "eps":  # every release outcome (with vartheta0, PM1 of x_f is close by luck: 1.5e-3)
        assert np.all(fine["pm2"] < 0.4 * fine["pm1"]) and np.all(fine["pm2"] < 0.4 * fine["gauss"]), fine
    assert np.all(fine["pm2"] < 0.35 * coarse["pm2"]), (fine["pm2"], coarse["pm2"])  # ~ cv^2
    assert np.median(fine["pm1"] / coarse["pm1"]) > 0.4  # ~ cv


def test_pm2_under_a_copula_corrects_the_mean_and_converges_as_cv_squared():
    """Correlated log-normal, uniform and skewed truncated-normal inputs: PM2's mean (1/2 tr(H C)) is far
    closer to collocation (Gauss-Hermite in the copula's normals, q = 12) than PM1's nominal value, and
    its std error (joint third and fourth moments of the copula) falls as cv^2."""
    fine, coarse = {}, {}
    for cv, out in ((0.04, coarse), (0.02, fine)):
        theta = math.pi / 6
        uncertain = _uncertain(cv) | {"theta0": pv.TruncatedNormal(cv, theta * (1 - 3 * cv), theta * (1 + 1.5 * cv))}
        study = pv.Study(uncertain=uncertain, correlation=RHO3, vartheta0=V0, mode="release", t=[0.0, 0.8])
        gh = pv.collocation(study, q=12)
        pm1, pm2 = (pv.perturbation(study, order=k) for k in (1, 2))
        sd = np.array([gh.release[n][1] for n in kernels.RELEASE_NAMES])
        for key, res in (("pm1", pm1), ("pm2", pm2)):
            got = np.array([res.release[n] for n in kernels.RELEASE_NAMES])
            out[key + " mean"] = np.abs(got[:, 0] - [gh.release[n][0] for n in kernels.RELEASE_NAMES]) / sd
            out[key + " std"] = np.abs(got[:, 1] / sd - 1)
    assert np.all(fine["pm2 mean"] < 1e-3), fine["pm2 mean"]
    assert np.median(fine["pm2 mean"] / fine["pm1 mean"]) < 0.05, fine
    assert np.all(fine["pm2 std"] < 0.4 * coarse["pm2 std"]), (fine["pm2 std"], coarse["pm2 std"])


def _central_moments_exact(marginal, k_max=4) -> list[float]:
    """E[(X - mean)^k], k = 0..k_max, without scipy.stats: closed forms (normal, log-normal, uniform) or
    the marginal's own Gauss rule (exact for polynomials) for the truncated normal."""
    m, s = marginal.mean, marginal.std
    if marginal.kind == "normal":
        return [0.0 if k % 2 else s**k * math.prod(range(k - 1, 0, -2)) for k in range(k_max + 1)]
    if marginal.kind == "lognormal":
        mu, sl = marginal.parent
        raw = [math.exp(j * mu + 0.5 * j * j * sl * sl) for j in range(k_max + 1)]
        return [sum(math.comb(k, j) * raw[j] * (-m) ** (k - j) for j in range(k + 1)) for k in range(k_max + 1)]
    if marginal.kind == "uniform":
        a = 0.5 * (marginal.parent[1] - marginal.parent[0])
        return [0.0 if k % 2 else a**k / (k + 1) for k in range(k_max + 1)]
    x, w = marginal.rule(5)
    return [float(w @ (x - m) ** k) for k in range(k_max + 1)]


def _quadratic_moments_independent(study, jac, hess):
    """Exact mean and variance of J·d + 1/2 d·H d for independent d (polynomial expansion)."""
    d = len(study.random)
    mom = [_central_moments_exact(study.marginals[n]) for n in study.random]
    poly = {}  # exponent tuple -> coefficient
    for a in range(d):
        e = [0] * d
        e[a] += 1
        poly[tuple(e)] = poly.get(tuple(e), 0.0) + jac[a]
        for b in range(d):
            e = [0] * d
            e[a] += 1
            e[b] += 1
            poly[tuple(e)] = poly.get(tuple(e), 0.0) + 0.5 * hess[a, b]

    def expect(p):
        return sum(c * math.prod(mom[i][k] for i, k in enumerate(e)) for e, c in p.items())

    square = {}
    for (e1, c1), (e2, c2) in itertools.product(poly.items(), repeat=2):
        e = tuple(i + j for i, j in zip(e1, e2))
        square[e] = square.get(e, 0.0) + c1 * c2
    mean = expect(poly)
    return mean, expect(square) - mean * mean


def _derivative_arrays(study, jacs, hessians, value=1.5):
    """value (k,), first (n_param, k), second (n_pair, k) of k quadratic outputs of the random parameters."""
    k = len(jacs)
    first, second = np.zeros((NP, k)), np.zeros((kernels.N_PAIR, k))
    for out, (jac, hess) in enumerate(zip(jacs, hessians)):
        for a, j in enumerate(study.index):
            first[j, out] = jac[a]
            for b, kk in enumerate(study.index):
                second[kernels.pair_slot(j, kk), out] = hess[a, b]
    return np.full(k, value), first, second


QUADRATICS = (
    (np.array([3.0, -1.0, 2.0]), np.array([[40.0, -5.0, 3.0], [-5.0, 8.0, 1.0], [3.0, 1.0, -6.0]])),
    (np.array([-0.5, 2.0, 0.0]), np.array([[-20.0, 0.0, 0.0], [0.0, 30.0, 4.0], [0.0, 4.0, 0.0]])),
)


@pytest.mark.parametrize("cv", [0.05, 0.2])
def test_pm2_of_a_quadratic_is_its_exact_mean_and_variance_independent(cv):
    study = pv.Study(uncertain=_uncertain(cv) | {"theta0": pv.TruncatedNormal(0.05, 0.45, 0.6)}, vartheta0=V0, t=[0, 1])
    jacs, hessians = zip(*QUADRATICS)
    mean, var, terms = perturb.moments_from_derivatives(*_derivative_arrays(study, jacs, hessians), study)
    for i, (jac, hess) in enumerate(QUADRATICS):
        m_ref, v_ref = _quadratic_moments_independent(study, jac, hess)
        assert mean[i] == pytest.approx(1.5 + m_ref, rel=1e-12)
        assert var[i] == pytest.approx(v_ref, rel=1e-9)
        assert sum(t[i] for t in terms.values()) == pytest.approx(var[i], rel=1e-12)


@pytest.mark.parametrize("kind", ["normal", "skewed"])
def test_pm2_of_a_quadratic_under_a_copula_matches_its_sampled_moments(kind):
    cv = 0.15
    uncertain = (
        {n: pv.Normal(cv=cv) for n in ("eps", "vartheta0", "theta0")} if kind == "normal" else _uncertain(cv)
    ) | ({"theta0": pv.TruncatedNormal(0.05, 0.45, 0.6)} if kind == "skewed" else {})
    study = pv.Study(uncertain=uncertain, correlation=RHO3, vartheta0=V0, t=[0, 1])
    jacs, hessians = zip(*QUADRATICS)
    mean, var, terms = perturb.moments_from_derivatives(*_derivative_arrays(study, jacs, hessians), study)
    x = stochastic.draw_range(study, 5, 0, 400_000)[:, list(study.index)]
    dev = x - np.asarray(study.p0)[list(study.index)]
    for i, (jac, hess) in enumerate(QUADRATICS):
        q = 1.5 + dev @ jac + 0.5 * np.einsum("ia,ab,ib->i", dev, hess, dev)
        n = len(q)
        se_mean = q.std() / math.sqrt(n)
        se_var = math.sqrt(np.mean((q - q.mean()) ** 4) - q.var() ** 2) / math.sqrt(n)
        assert abs(mean[i] - q.mean()) < 4 * se_mean, (i, mean[i], q.mean(), se_mean)
        assert abs(var[i] - q.var()) < 4 * se_var, (i, var[i], q.var(), se_var)
        assert sum(t[i] for t in terms.values()) == pytest.approx(var[i], rel=1e-12)
    if kind == "normal":  # Isserlis, checked in rotated coordinates d = A e with e independent standard normals
        a = np.linalg.cholesky(np.asarray(study.covariance)[np.ix_(study.index, study.index)])
        for i, (jac, hess) in enumerate(QUADRATICS):
            jr, hr = a.T @ jac, a.T @ hess @ a
            assert var[i] == pytest.approx(jr @ jr + 0.5 * np.sum(hr * hr), rel=1e-12)
            assert mean[i] == pytest.approx(1.5 + 0.5 * np.trace(hr), rel=1e-12)


# --- Gaussian independent results unchanged -------------------------------------------------------
def _old_propagate(value, first, second, variance, random_index):
    """The formula of independent Gaussians as it was before distributions (a copy)."""
    v = np.asarray(variance)
    terms = {j: first[j] ** 2 * v[j] for j in random_index}
    mean = np.array(value, dtype=float, copy=True)
    if second is not None:
        inter = np.zeros_like(mean)
        for m, (j, k) in enumerate(kernels.PAIRS):
            if j not in terms or k not in terms:
                continue
            if j == k:
                mean = mean + 0.5 * second[m] * v[j]
                terms[j] = terms[j] + 0.5 * second[m] ** 2 * v[j] ** 2
            else:
                inter = inter + second[m] ** 2 * v[j] * v[k]
        terms["interaction"] = inter
    var = sum(terms.values()) if terms else np.zeros_like(mean)
    return mean, var, terms


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("random", [("eps", "vartheta0"), ("eps", "vartheta0", "theta0")])
def test_gaussian_independent_results_are_bitwise_unchanged(order, random):
    study = pv.Study(
        {"eps": 0.05, "vartheta0": 0.03, "theta0": 0.02} if len(random) == 3 else 0.05,
        random=random,
        vartheta0=V0,
        mode="release",
        t=np.linspace(0, 1.5, 9),
    )
    pm = pv.perturbation(study, order=order)
    q, rel = perturb.augmented(study, order)
    mean, var, _ = _old_propagate(*perturb._split_grid(q, order), study.variance, study.index)
    std = np.sqrt(np.maximum(var, 0.0))
    assert np.array_equal(pm.mean_x, mean[0]) and np.array_equal(pm.mean_y, mean[1])
    assert np.array_equal(pm.std_x, std[0]) and np.array_equal(pm.std_y, std[1])
    mean_r, var_r, _ = _old_propagate(*perturb._split(rel, kernels.N_RELEASE, order), study.variance, study.index)
    for i, name in enumerate(kernels.RELEASE_NAMES):
        assert pm.release[name] == (float(mean_r[i]), float(math.sqrt(max(var_r[i], 0.0)))), name
    assert "correlation" not in pm.shares
    assert SPACE.names  # the parameter space the study was built on
