"""Input distributions and the Gaussian copula, against references built independently with scipy.stats."""

import json
import math

import numpy as np
import pytest
import scipy.integrate
import scipy.stats as st

from polevault.uncertainty import distributions as D

NOMINAL = 0.1


def reference(marginal):
    """The scipy.stats distribution a marginal should be, built from the user's numbers (not the module's)."""
    m, cv = marginal.mean, marginal.cv
    if marginal.kind == "normal":
        return st.norm(m, cv * abs(m))
    if marginal.kind == "lognormal":
        s = math.sqrt(math.log(1 + cv**2))
        return st.lognorm(s, scale=m / math.sqrt(1 + cv**2))
    if marginal.kind == "uniform":
        lo, hi = marginal.bounds
        return st.uniform(lo, hi - lo)
    mu, sigma = marginal.parent  # checked against the moments in test_truncnormal_parent_moments
    lo, hi = marginal.bounds
    return st.truncnorm((lo - mu) / sigma, (hi - mu) / sigma, loc=mu, scale=sigma)


CASES = {
    "normal": (D.Normal(0.05), NOMINAL),
    "normal-negative": (D.Normal(0.2), -2.0),
    "lognormal": (D.LogNormal(0.1), NOMINAL),
    "lognormal-wide": (D.LogNormal(0.5), 3.0),
    "uniform-cv": (D.Uniform(0.05), NOMINAL),
    "uniform-bounds": (D.Uniform(low=0.09, high=0.11), NOMINAL),
    "truncnormal": (D.TruncatedNormal(0.1, 0.05, 0.2), NOMINAL),
    "truncnormal-tight": (D.TruncatedNormal(0.3, 0.05, 0.2), NOMINAL),
    "truncnormal-onesided": (D.TruncatedNormal(0.4, 0.0, 10.0), 1.0),
}


@pytest.fixture(params=sorted(CASES))
def marginal(request):
    dist, nominal = CASES[request.param]
    return dist.bind(nominal, "eps")


def test_kinds_are_the_classes():
    assert D.KINDS == ("normal", "lognormal", "uniform", "truncnormal")
    assert {c.kind for c in (D.Normal, D.LogNormal, D.Uniform, D.TruncatedNormal)} == set(D.KINDS)


def test_mean_is_nominal_and_std_is_cv_nominal(marginal):
    ref = reference(marginal)
    assert isinstance(marginal.mean, float) and isinstance(marginal.std, float)
    assert ref.mean() == pytest.approx(marginal.mean, rel=1e-10)
    assert ref.std() == pytest.approx(marginal.std, rel=1e-10)
    if marginal.kind != "uniform" or marginal.bounds is None:
        assert marginal.std == pytest.approx(marginal.cv * abs(marginal.mean), rel=1e-15)


def test_samples_within_4_standard_errors(marginal):
    n = 400_000
    z = np.random.default_rng(20261214).standard_normal(n)
    x = marginal.from_normal(z)
    assert x.dtype == np.float64 and x.shape == (n,)
    ref = reference(marginal)
    var, kurt = ref.var(), float(ref.stats(moments="k")) + 3.0
    se_mean = math.sqrt(var / n)
    se_std = math.sqrt((kurt - 1.0) * var / (4.0 * n))  # delta method: Var(s) ~ (mu4 - var^2) / (4 var n)
    assert abs(x.mean() - marginal.mean) < 4 * se_mean
    assert abs(x.std() - marginal.std) < 4 * se_std


def _truncated_quantile_mp(marginal, z: float) -> float:
    """The truncated normal's F^-1(Phi(z)) in 50-digit arithmetic (mpmath): scipy's truncnorm.isf loses
    10 % of the tail probability at z = 8 of a one-sided truncation (S(x) = 6.8e-16 for 6.2e-16)."""
    import mpmath

    mpmath.mp.dps = 50
    mu, sd = (mpmath.mpf(v) for v in marginal.parent)
    lo, hi = ((mpmath.mpf(c) - mu) / sd for c in marginal.bounds)
    p = mpmath.ncdf(lo) + mpmath.ncdf(z) * (mpmath.ncdf(hi) - mpmath.ncdf(lo))
    return float(mu + sd * mpmath.sqrt(2) * mpmath.erfinv(2 * p - 1))


def test_from_normal_quantiles_match_scipy_to_the_tails(marginal):
    z = np.array([-8.0, -5.0, -2.5, -1.0, -0.1, 0.0, 0.3, 1.0, 2.5, 5.0, 8.0])
    ref = reference(marginal)
    # the reference takes the tail it is accurate in: ppf of the lower, isf of the upper probability
    expected = np.where(z <= 0, ref.ppf(st.norm.cdf(z)), ref.isf(st.norm.sf(z)))
    if marginal.kind == "truncnormal":  # beyond |z| = 5 scipy's truncnorm is not accurate enough
        far = np.abs(z) > 5
        expected[far] = [_truncated_quantile_mp(marginal, v) for v in z[far]]
    got = marginal.from_normal(z)
    lo, hi = marginal.support
    assert np.all((got >= lo) & (got <= hi))
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-12 * marginal.std)
    assert marginal.from_normal(z.reshape(11, 1)).shape == (11, 1)
    assert marginal.from_normal(0.0).shape == ()
    assert np.all(np.diff(got) >= 0)


def test_from_normal_exact_forms():
    n = D.Normal(0.05).bind(2.0, "v")
    z = np.linspace(-3, 3, 7)
    assert np.array_equal(n.from_normal(z), 2.0 + 0.1 * z)
    ln = D.LogNormal(0.1).bind(2.0, "v")
    s = math.sqrt(math.log(1.01))
    np.testing.assert_allclose(ln.from_normal(z), np.exp(math.log(2.0) - s * s / 2 + s * z), rtol=1e-15)
    # no Phi round trip: the far tails stay finite and distinct
    far = ln.from_normal(np.array([-40.0, 40.0]))
    assert far[0] > 0 and np.isfinite(far[1])


def underlying(marginal, x):
    """The variable the rule is Gaussian in: log x for a LogNormal, x otherwise."""
    return np.log(x) if marginal.kind == "lognormal" else x


def underlying_moment(marginal, k):
    """E[v^k] of the rule's variable v (standardised), by an independent scipy computation."""
    ref = reference(marginal)
    if marginal.kind == "lognormal":
        mu, s = math.log(ref.kwds["scale"]), ref.args[0]
        return st.norm(0, 1).moment(k), (mu, s)
    m, sd = ref.mean(), ref.std()
    if marginal.kind == "normal":
        return st.norm(0, 1).moment(k), (m, sd)
    if marginal.kind == "uniform":  # uniform on (-sqrt 3, sqrt 3)
        return (0.0 if k % 2 else 3 ** (k / 2) / (k + 1)), (m, sd)
    lo, hi = ref.support()
    val = scipy.integrate.quad(
        lambda x: ((x - m) / sd) ** k * ref.pdf(x),
        max(lo, m - 40 * sd),
        min(hi, m + 40 * sd),
        points=[m],
        epsabs=1e-12,
        epsrel=1e-11,
        limit=200,
    )[0]
    return val, (m, sd)


@pytest.mark.parametrize("q", [1, 2, 3, 5, 8, 12, 20])
def test_rule_is_exact_to_degree_2q_minus_1(marginal, q):
    x, w = marginal.rule(q)
    assert x.shape == w.shape == (q,)
    assert w.sum() == pytest.approx(1.0, abs=1e-14)
    assert np.all(w > 0) and np.all(np.diff(x) > 0)
    lo, hi = marginal.support
    assert np.all((x > lo) & (x < hi))
    for k in range(2 * q):
        expected, (centre, scale) = underlying_moment(marginal, k)
        v = (underlying(marginal, x) - centre) / scale
        assert w @ v**k == pytest.approx(expected, rel=1e-9, abs=1e-11 * math.factorial(k) ** 0.5), k


@pytest.mark.parametrize("q", [2, 3, 7])
def test_rule_mean_and_variance(marginal, q):
    x, w = marginal.rule(q)
    mean = w @ x
    var = w @ (x - mean) ** 2
    if marginal.kind == "lognormal":
        return  # not polynomial in the rule's variable: see test_lognormal_rule_converges
    assert mean == pytest.approx(marginal.mean, rel=1e-12)
    assert var == pytest.approx(marginal.std**2, rel=1e-12)


def test_lognormal_rule_converges():
    m = D.LogNormal(0.5).bind(3.0, "v")
    errors = []
    for q in (2, 4, 6, 8, 10):
        x, w = m.rule(q)
        mean = w @ x
        errors.append(max(abs(mean / 3.0 - 1), abs(math.sqrt(w @ (x - mean) ** 2) / 1.5 - 1)))
    assert all(b < a for a, b in zip(errors, errors[1:]))
    assert errors[-1] < 1e-9
    x, w = D.LogNormal(0.1).bind(NOMINAL, "eps").rule(6)
    assert w @ x == pytest.approx(NOMINAL, rel=1e-12)


def test_truncnormal_parent_moments():
    cases = [
        (0.1, 0.05, 0.2, 0.1),
        (0.3, 0.05, 0.2, 0.1),
        (0.4, 0.0, 10.0, 1.0),
        (0.015, 0.098, 0.2, 0.1),
        (0.5, 0.0, 1.0, 0.3),
        (0.15, -1.0, 3.0, 2.5),
    ]
    for cv, lo, hi, nominal in cases:
        m = D.TruncatedNormal(cv, lo, hi).bind(nominal, "eps")
        mu, sigma = m.parent
        assert isinstance(mu, float) and isinstance(sigma, float)
        ref = st.truncnorm((lo - mu) / sigma, (hi - mu) / sigma, loc=mu, scale=sigma)
        mean, var = ref.stats(moments="mv")
        assert float(mean) == pytest.approx(nominal, rel=1e-10), (cv, lo, hi)
        assert math.sqrt(float(var)) == pytest.approx(cv * nominal, rel=1e-10), (cv, lo, hi)


def test_truncnormal_near_its_largest_spread():
    # the largest std of a truncated normal with mean 0.3 on (0, 1): the truncated exponential's, by quad
    lam = __import__("scipy.optimize").optimize.brentq(
        lambda x: 1 / math.tanh(x) - 1 / x - (0.3 - 0.5) / 0.5, -50, -1e-6
    )
    var_u = 1 / lam**2 - 1 / math.sinh(lam) ** 2
    cv_max = math.sqrt(var_u) * 0.5 / 0.3
    m = D.TruncatedNormal(0.999 * cv_max, 0.0, 1.0).bind(0.3, "eps")
    x, w = m.rule(6)
    assert w @ x == pytest.approx(0.3, rel=1e-10)
    assert math.sqrt(w @ (x - w @ x) ** 2) == pytest.approx(0.999 * cv_max * 0.3, rel=1e-10)
    with pytest.raises(ValueError, match=r"`cv` of eps must be < 0\.\d+"):
        D.TruncatedNormal(1.001 * cv_max, 0.0, 1.0).bind(0.3, "eps")


@pytest.mark.parametrize("bounds", [(0.2, 0.3), (0.0, 0.1), (0.1, 0.3), (-1.0, 0.05)])
def test_truncnormal_bounds_excluding_nominal(bounds):
    with pytest.raises(ValueError, match=r"`low`, `high` of eps must contain its nominal value 0\.1"):
        D.TruncatedNormal(0.1, *bounds).bind(NOMINAL, "eps")


def test_truncnormal_impossible_cv():
    # the largest std on (0.05, 0.2) is below the uniform's (0.15 / sqrt 12 = 0.043): cv 1 asks 0.1
    with pytest.raises(ValueError, match=r"`cv` of eps must be < .*got 1\.0"):
        D.TruncatedNormal(1.0, 0.05, 0.2).bind(NOMINAL, "eps")


def test_central_moments_match_scipy(marginal):
    ref = reference(marginal)
    got = marginal.central_moments()
    assert all(isinstance(v, float) for v in got)
    var, skew, kurt = (float(v) for v in ref.stats(moments="vsk"))
    scale = np.array([var, var**1.5, var**2])  # compared standardised: mu3 of a symmetric law is ~0
    np.testing.assert_allclose(np.array(got) / scale, [1.0, skew, kurt + 3], rtol=1e-8, atol=1e-12)
    # and by the central moments of the rule, independent of scipy's closed forms
    if marginal.kind != "lognormal":
        x, w = marginal.rule(4)
        m = w @ x
        rule = np.array([w @ (x - m) ** k for k in (2, 3, 4)])
        np.testing.assert_allclose(np.array(got) / scale, rule / scale, rtol=1e-9, atol=1e-12)


def test_cdf_and_outside_probability(marginal):
    ref = reference(marginal)
    for x in (marginal.mean - marginal.std, marginal.mean, marginal.mean + 2 * marginal.std):
        assert marginal.cdf(x) == pytest.approx(float(ref.cdf(x)), rel=1e-12)
        assert isinstance(marginal.cdf(x), float)
    lo, hi = marginal.mean - marginal.std, marginal.mean + 1.5 * marginal.std
    expected = float(ref.cdf(lo) + ref.sf(hi))
    assert marginal.outside_probability(lo, hi) == pytest.approx(expected, rel=1e-12)
    assert marginal.outside_probability(-math.inf, math.inf) == 0.0
    assert marginal.outside_probability(-math.inf, hi) == pytest.approx(float(ref.sf(hi)), rel=1e-12)


def test_to_dict_is_json(marginal):
    d = marginal.to_dict()
    assert json.loads(json.dumps(d, allow_nan=False)) == d
    assert d["kind"] == marginal.kind and d["mean"] == marginal.mean and d["std"] == marginal.std
    assert (d["bounds"] is None) == (marginal.kind in ("normal", "lognormal"))


@pytest.mark.parametrize("dist", [D.Normal(0), D.LogNormal(0.0), D.Uniform(0), D.TruncatedNormal(0, 0.05, 0.2)])
def test_zero_spread_is_the_nominal(dist):
    m = dist.bind(NOMINAL, "eps")
    assert m.std == 0.0 and m.support == (NOMINAL, NOMINAL)
    assert np.all(m.from_normal(np.linspace(-9, 9, 5)) == NOMINAL)
    x, w = m.rule(3)
    assert np.all(x == NOMINAL) and w.sum() == pytest.approx(1.0, abs=1e-15)
    assert m.central_moments() == (0.0, 0.0, 0.0)
    assert m.outside_probability(0.0, 1.0) == 0.0 and m.outside_probability(0.2, 1.0) == 1.0
    assert m.cdf(0.0) == 0.0 and m.cdf(NOMINAL) == 1.0


# --- correlation ----------------------------------------------------------------------------------


MARGINALS = [
    D.LogNormal(0.3).bind(0.1, "eps"),
    D.Normal(0.1).bind(0.43, "vartheta0"),
    D.Uniform(0.2).bind(0.5, "theta0"),
    D.TruncatedNormal(0.3, 0.05, 0.2).bind(0.1, "extra"),
]
CORR = np.array([[1.0, 0.6, -0.3, 0.2], [0.6, 1.0, 0.1, -0.2], [-0.3, 0.1, 1.0, 0.3], [0.2, -0.2, 0.3, 1.0]])


def test_covariance_without_correlation_is_exactly_diagonal():
    cov = D.covariance(MARGINALS)
    assert np.array_equal(cov, np.diag([m.std**2 for m in MARGINALS]))


def test_covariance_closed_forms():
    s1, s2 = math.sqrt(math.log(1.09)), math.sqrt(math.log(1.01))
    ln1, ln2 = D.LogNormal(0.3).bind(2.0, "a"), D.LogNormal(0.1).bind(5.0, "b")
    nrm, uni = D.Normal(0.1).bind(0.43, "c"), D.Uniform(0.2).bind(0.5, "d")
    uni2 = D.Uniform(low=-1.0, high=3.0).bind(1.0, "e")
    rho = 0.7
    c = np.array([[1, rho], [rho, 1]])
    # log-normal pair: m1 m2 (exp(rho s1 s2) - 1)
    assert D.covariance([ln1, ln2], c)[0, 1] == pytest.approx(10.0 * math.expm1(rho * s1 * s2), rel=1e-12)
    # normal with anything, Stein's lemma: rho sigma E[g'(Z)]
    assert D.covariance([nrm, ln2], c)[0, 1] == pytest.approx(rho * 0.043 * 5.0 * s2, rel=1e-12)
    h = math.sqrt(3) * 0.1
    assert D.covariance([nrm, uni], c)[0, 1] == pytest.approx(rho * 0.043 * 2 * h / (2 * math.sqrt(math.pi)), rel=1e-12)
    # uniform pair: Pearson correlation (6 / pi) asin(rho / 2)
    expected = 6 / math.pi * math.asin(rho / 2) * uni.std * uni2.std
    assert D.covariance([uni, uni2], c)[0, 1] == pytest.approx(expected, rel=1e-12)


def test_covariance_matches_monte_carlo_of_the_copula():
    n = 400_000
    lower = np.linalg.cholesky(CORR)
    z = np.random.default_rng(7).standard_normal((n, 4)) @ lower.T
    x = np.column_stack([m.from_normal(z[:, i]) for i, m in enumerate(MARGINALS)])
    cov = D.covariance(MARGINALS, CORR)
    assert np.allclose(np.diag(cov), [m.std**2 for m in MARGINALS], rtol=0, atol=0)
    d = x - x.mean(axis=0)
    for i in range(4):
        for j in range(i + 1, 4):
            prod = d[:, i] * d[:, j]
            se = prod.std() / math.sqrt(n)
            assert abs(prod.mean() - cov[i, j]) < 4 * se, (i, j)
    assert np.array_equal(cov, cov.T)


def test_copula_factor_is_cholesky():
    lower = D.copula_factor(CORR.tolist(), [m.name for m in MARGINALS])
    np.testing.assert_allclose(lower @ lower.T, CORR, atol=1e-15)
    assert np.all(np.triu(lower, 1) == 0)
    assert np.array_equal(D.copula_factor([[1]], ["eps"]), [[1.0]])


NAMES = ["eps", "vartheta0"]


@pytest.mark.parametrize(
    "matrix, match",
    [
        ([[1, 0.5], [0.4, 1]], r"symmetric .*\[eps, vartheta0\] = 0\.5 but .*\[vartheta0, eps\] = 0\.4"),
        ([[1, 0.5], [0.5, 0.9]], r"unit diagonal, got correlation\[vartheta0, vartheta0\] = 0\.9"),
        ([[1, 1.2], [1.2, 1]], r"positive definite .*smallest eigenvalue -0\.2"),
        ([[1, 1.0], [1.0, 1]], r"positive definite .*smallest eigenvalue 0\b"),
        ([[1, 0, 0], [0, 1, 0], [0, 0, 1]], r"2 x 2 matrix .*got shape \(3, 3\)"),
        ([1, 0.5], r"2 x 2 matrix .*got shape \(2,\)"),
        ([[1, 0.5], [0.5]], r"2 x 2 matrix"),
        ([[1, math.nan], [math.nan, 1]], r"finite, got correlation\[eps, vartheta0\] = nan"),
        ([[1, math.inf], [0.5, 1]], r"finite"),
        ([[True, False], [False, True]], r"real numbers, got a boolean"),
        ([[1, 0.5j], [0.5j, 1]], r"real numbers"),
        ([[1, "a"], ["a", 1]], r"real numbers, got 'a'"),
        ("identity", r"2 x 2 matrix"),
    ],
)
def test_copula_factor_rejects(matrix, match):
    with pytest.raises(ValueError, match=r"`correlation` must .*" + match):
        D.copula_factor(matrix, NAMES)
    with pytest.raises(ValueError, match=r"`correlation`"):
        D.covariance([D.Normal(0.1).bind(1.0, n) for n in NAMES], matrix)


# --- text form --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, expected",
    [
        ("normal:0.05", D.Normal(0.05)),
        ("lognormal:0.1", D.LogNormal(0.1)),
        ("uniform:0.05", D.Uniform(0.05)),
        ("uniform:0.09:0.11", D.Uniform(low=0.09, high=0.11)),
        ("truncnormal:0.1:0.05:0.2", D.TruncatedNormal(0.1, 0.05, 0.2)),
        (" normal:1e-2 ", D.Normal(0.01)),
    ],
)
def test_parse_accepted_forms(text, expected):
    got = D.parse(text)
    assert got == expected and type(got) is type(expected)
    assert D.parse(str(got)) == got


@pytest.mark.parametrize(
    "text",
    [
        "gauss:0.1",
        "normal",
        "normal:0.1:0.2",
        "lognormal:",
        "uniform:1:2:3",
        "truncnormal:0.1:0.2",
        "normal:abc",
        "uniform:0.09:x",
        "",
        "Normal:0.1",
        0.1,
    ],
)
def test_parse_rejects_with_the_forms(text):
    with pytest.raises(ValueError) as err:
        D.parse(text)
    for form in D.FORMS:
        assert form in str(err.value)


def test_parsed_values_are_checked_at_bind():
    with pytest.raises(ValueError, match=r"`cv` of eps must be >= 0, got -0\.1"):
        D.parse("normal:-0.1").bind(NOMINAL, "eps")
    with pytest.raises(ValueError, match=r"`cv` of eps must be finite, got nan"):
        D.parse("lognormal:nan").bind(NOMINAL, "eps")


# --- bad input ----------------------------------------------------------------------------------


CV_KINDS = [D.Normal, D.LogNormal, D.Uniform, lambda cv: D.TruncatedNormal(cv, 0.05, 0.2)]


@pytest.mark.parametrize("make", CV_KINDS)
@pytest.mark.parametrize(
    "cv, match",
    [
        (-0.1, r"`cv` of eps must be >= 0, got -0\.1"),
        (math.nan, r"`cv` of eps must be finite, got nan"),
        (math.inf, r"`cv` of eps must be finite, got inf"),
        (True, r"`cv` of eps must be a real number, got True"),
        (0.1 + 0j, r"`cv` of eps must be a real number, got \(0\.1\+0j\)"),
        ("0.1", r"`cv` of eps must be a real number, got '0\.1'"),
        (np.float64(-0.5), r"`cv` of eps must be >= 0, got -0\.5$"),
    ],
)
def test_bad_cv(make, cv, match):
    with pytest.raises(ValueError, match=match):
        make(cv).bind(NOMINAL, "eps")


@pytest.mark.parametrize("nominal", [0.0, -0.1])
def test_lognormal_needs_positive_nominal(nominal):
    with pytest.raises(ValueError, match=r"LogNormal eps needs a nominal value > 0"):
        D.LogNormal(0.1).bind(nominal, "eps")


def test_spread_relative_to_zero_nominal():
    with pytest.raises(ValueError, match=r"`cv` of x is relative to its nominal value, which is 0"):
        D.Normal(0.1).bind(0.0, "x")
    assert D.Normal(0).bind(0.0, "x").std == 0.0


@pytest.mark.parametrize(
    "dist",
    [
        D.Uniform(0.05, low=0.09, high=0.11),
        D.Uniform(low=0.09),
        D.Uniform(high=0.11),
        D.Uniform(),
        D.Uniform(0.05, high=0.11),
    ],
)
def test_uniform_either_cv_or_both_bounds(dist):
    with pytest.raises(ValueError, match=r"a Uniform eps takes either `cv` or both `low` and `high`"):
        dist.bind(NOMINAL, "eps")


def test_uniform_bounds_rules():
    with pytest.raises(ValueError, match=r"must be centred on its nominal value 0\.1 .*centred on 0\.105"):
        D.Uniform(low=0.09, high=0.12).bind(NOMINAL, "eps")
    with pytest.raises(ValueError, match=r"`low` of eps must be < `high`, got low=0\.11, high=0\.09"):
        D.Uniform(low=0.11, high=0.09).bind(NOMINAL, "eps")
    with pytest.raises(ValueError, match=r"`high` of eps must be finite, got inf"):
        D.Uniform(low=0.09, high=math.inf).bind(NOMINAL, "eps")
    with pytest.raises(ValueError, match=r"`low` of eps must be a real number, got True"):
        D.TruncatedNormal(0.1, True, 0.2).bind(NOMINAL, "eps")


@pytest.mark.parametrize("nominal", [math.nan, True, "0.1"])
def test_bad_nominal(nominal):
    with pytest.raises(ValueError, match=r"the nominal value of eps must be"):
        D.Normal(0.1).bind(nominal, "eps")


@pytest.mark.parametrize("q", [0, 21, 2.0, True])
def test_rule_q(q):
    with pytest.raises(ValueError, match=r"`q` must be an integer in \[1, 20\]"):
        D.Normal(0.1).bind(NOMINAL, "eps").rule(q)


def test_marginal_pickles(marginal):
    # a distributed run ships the marginals to the workers
    import pickle

    back = pickle.loads(pickle.dumps(marginal))
    assert back == marginal
    z = np.linspace(-4, 4, 9)
    assert np.array_equal(back.from_normal(z), marginal.from_normal(z))
