"""A Study of stated distributions (``uncertain=``) and a Gaussian copula (``correlation=``): the draws
every method shares, and the errors for bad input."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.stats

import polevault as pv
from polevault.model.parameters import SPACE
from polevault.uncertainty import distributions, streams
from polevault.uncertainty import study as stochastic

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

V0 = 0.432
N = 40_000

KINDS = {
    "normal": distributions.Normal(cv=0.1),
    "lognormal": distributions.LogNormal(cv=0.1),
    "uniform": distributions.Uniform(cv=0.1),
    "truncnormal": distributions.TruncatedNormal(cv=0.1, low=0.07, high=0.12),
}


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_draws_have_the_stated_mean_and_cv_for_every_kind(kind):
    """Sample mean and std within 4 SE of (nominal, cv nominal); the values follow the kind's own
    distribution (a KS test against scipy.stats, an independent quantile)."""
    study = pv.Study(uncertain={"eps": KINDS[kind], "vartheta0": "normal:0.05"}, vartheta0=V0, t=[0.0, 1.0])
    x = stochastic.draw_range(study, 7, 0, N)[:, SPACE.index("eps")]
    mean, std = 0.1, 0.1 * 0.1
    assert abs(x.mean() - mean) < 4 * std / math.sqrt(N)
    se_std = std * math.sqrt((scipy.stats.kurtosis(x, fisher=False) - 1) / (4 * N))
    assert abs(x.std(ddof=1) - std) < 4 * se_std
    reference = {
        "normal": scipy.stats.norm(0.1, 0.01),
        "lognormal": scipy.stats.lognorm(math.sqrt(math.log(1.01)), scale=0.1 / math.sqrt(1.01)),
        "uniform": scipy.stats.uniform(0.1 - 0.01 * math.sqrt(3), 0.02 * math.sqrt(3)),
    }.get(kind)
    if reference is not None:
        assert scipy.stats.kstest(x, reference.cdf).pvalue > 1e-3


def test_sigma_is_uncertain_of_normals():
    """``sigma=s`` and ``uncertain`` of Normal(cv=s) are the same study and draw the same samples."""
    a = pv.Study(0.05, vartheta0=V0, t=[0.0, 1.0])
    b = pv.Study(uncertain={"eps": pv.Normal(cv=0.05), "vartheta0": pv.Normal(cv=0.05)}, vartheta0=V0, t=[0.0, 1.0])
    assert a.describe() == b.describe()
    assert np.array_equal(stochastic.draw_range(a, 3, 0, 2000), stochastic.draw_range(b, 3, 0, 2000))


def test_correlated_draws_have_the_stated_copula_correlation():
    rho = 0.6
    study = pv.Study(
        uncertain={"eps": pv.LogNormal(cv=0.1), "vartheta0": pv.Normal(cv=0.05)},
        correlation=[[1.0, rho], [rho, 1.0]],
        vartheta0=V0,
        t=[0.0, 1.0],
    )
    p = stochastic.draw_range(study, 11, 0, N)
    eps, v = p[:, SPACE.index("eps")], p[:, SPACE.index("vartheta0")]
    z = np.log(eps)  # the log-normal's underlying normal: its copula coordinate up to an affine map
    r = np.corrcoef(z, v)[0, 1]
    assert abs(r - rho) < 4 * (1 - rho**2) / math.sqrt(N)
    # the Pearson covariance the perturbation method uses, against the sample covariance
    cov = study.covariance[np.ix_(study.index, study.index)]
    assert cov[0, 1] == pytest.approx(np.cov(eps, v)[0, 1], rel=0.05)
    assert not study.covariance.flags.writeable and not study.correlation.flags.writeable


def test_the_identity_correlation_is_independent_exactly():
    a = pv.Study(0.05, vartheta0=V0, t=[0.0, 1.0])
    b = pv.Study(0.05, vartheta0=V0, t=[0.0, 1.0], correlation=np.eye(2))
    assert b.correlation is None and b.copula is None
    assert np.array_equal(stochastic.draw_range(a, 3, 0, 640), stochastic.draw_range(b, 3, 0, 640))


def test_correlated_log_normal_monte_carlo_matches_scipy_on_independently_made_draws():
    """Monte Carlo of a log-normal eps and a uniform vartheta0 under a copula correlation 0.5: its moments
    equal those of solve_ivp trajectories at draws made here from the same standard normals with
    numpy's Cholesky factor and scipy.stats quantiles (independent of polevault.uncertainty.distributions)."""
    n, seed, t = 40, 5, [0.0, 1.0, 2.0]
    rho = 0.5
    uncertain = {"eps": "lognormal:0.1", "vartheta0": pv.Uniform(cv=0.05)}
    res = pv.monte_carlo(n=n, uncertain=uncertain, correlation=[[1, rho], [rho, 1]], vartheta0=V0, t=t, seed=seed)
    z = streams.standard_normals(seed, 0, n, 2) @ np.linalg.cholesky([[1, rho], [rho, 1]]).T
    s = math.sqrt(math.log(1.01))
    eps = scipy.stats.lognorm(s, scale=0.1 / math.sqrt(1.01)).ppf(scipy.stats.norm.cdf(z[:, 0]))
    half = V0 * 0.05 * math.sqrt(3)
    v = scipy.stats.uniform(V0 - half, 2 * half).ppf(scipy.stats.norm.cdf(z[:, 1]))
    xy = np.array([ref.cartesian(ref.reference_state(e, vi, math.pi / 6, t))[:, :2] for e, vi in zip(eps, v)])
    np.testing.assert_allclose(res.mean_x, xy[:, :, 0].mean(axis=0), rtol=0, atol=1e-9)
    np.testing.assert_allclose(res.std_y, xy[:, :, 1].std(axis=0, ddof=1), rtol=0, atol=1e-9)
    assert res.problem["distributions"] == {"eps": "lognormal", "vartheta0": "uniform"}


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"uncertain": {"eps": "weibull:0.1"}}, r"unknown distribution 'weibull'"),
        ({"uncertain": {"eps": pv.Normal(cv=-0.1)}}, r"cv"),
        ({"uncertain": {"eps": pv.LogNormal(cv=math.nan)}}, r"cv"),
        ({"uncertain": {"eps": pv.Uniform(low=0.11, high=0.2)}}, r"eps"),
        ({"uncertain": {"height": pv.Normal(cv=0.1)}}, r"`uncertain` must be one of"),
        ({"uncertain": {"eps": 0.1}}, r"`uncertain\['eps'\]` must be a distribution"),
        ({"uncertain": {}}, r"`uncertain` must name at least one parameter"),
        ({"uncertain": [("eps", "normal:0.1")]}, r"`uncertain` must map parameter names"),
        ({"uncertain": {"eps": "normal:0.1"}, "sigma": 0.05}, r"give `sigma` or `uncertain`, not both"),
        ({"uncertain": {"eps": "normal:0.1"}, "random": ("eps", "theta0")}, r"`random` .* must name the parameters"),
        ({"correlation": [[1.0, 1.2], [1.2, 1.0]]}, r"`correlation` must be positive definite"),
        ({"correlation": [[1.0, 0.2], [0.3, 1.0]]}, r"`correlation` must be symmetric"),
        ({"correlation": np.eye(3)}, r"`correlation` must be a 2 x 2 matrix"),
        ({"uncertain": {"eps": pv.Normal(cv=0.7)}}, r"`uncertain` puts .* of `eps` outside its domain"),
    ],
)
def test_bad_uncertain_or_correlation_names_the_argument(kwargs, match):
    with pytest.raises(ValueError, match=match):
        pv.Study(**kwargs, vartheta0=V0, t=[0.0, 1.0])


@pytest.mark.parametrize("driver", ["monte_carlo", "collocation"])
def test_the_drivers_take_uncertain_and_correlation(driver):
    kwargs = dict(uncertain={"eps": "lognormal:0.05", "vartheta0": "normal:0.02"}, correlation=[[1, 0.5], [0.5, 1]])
    res = getattr(pv, driver)(**kwargs, vartheta0=V0, t=[0.0, 1.0])
    assert res.problem["correlation"] == [[1.0, 0.5], [0.5, 1.0]] and res.std_x[1] > 0
    with pytest.raises(ValueError, match="`uncertain` cannot be given together with a Study"):
        getattr(pv, driver)(pv.Study(0.05, vartheta0=V0, t=[0.0, 1.0]), uncertain=kwargs["uncertain"])


def test_a_gaussian_study_does_not_import_scipy_stats():
    """scipy.stats costs about half a second of import: the paper's (Gaussian) studies never load it."""
    code = "import sys, polevault as pv; pv.Study(0.05, vartheta0=0.432); print('scipy.stats' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


@pytest.mark.parametrize("kind", ["normal", "uniform", "truncnormal"])
def test_the_collocation_rule_of_each_kind_integrates_polynomials_exactly(kind):
    """E[eps^a vartheta0^b] for a + b <= 2q - 1 by the tensor rule equals the product of the raw moments
    of the two marginals, from scipy.stats (independent of the rules)."""
    from polevault.uncertainty import collocation as quadrature

    q = 4
    study = pv.Study(uncertain={"eps": KINDS[kind], "vartheta0": "uniform:0.05"}, vartheta0=V0, t=[0.0, 1.0])
    rule = quadrature.tensor_rule(study, q)
    eps, v = rule.params[:, SPACE.index("eps")], rule.params[:, SPACE.index("vartheta0")]
    frozen = {
        "normal": scipy.stats.norm(0.1, 0.01),
        "uniform": scipy.stats.uniform(0.1 - 0.01 * math.sqrt(3), 0.02 * math.sqrt(3)),
        "truncnormal": None,
    }[kind]
    half = V0 * 0.05 * math.sqrt(3)
    v_dist = scipy.stats.uniform(V0 - half, 2 * half)
    if frozen is None:  # the truncated normal's parent, as bound: scipy's truncnorm of it is the reference
        m = study.marginals["eps"]
        mu, sd = m.parent
        lo, hi = m.bounds
        frozen = scipy.stats.truncnorm((lo - mu) / sd, (hi - mu) / sd, loc=mu, scale=sd)
    for a in range(2 * q):
        for b in range(2 * q - a):
            got = rule.weights @ (eps**a * v**b)
            assert got == pytest.approx(frozen.moment(a) * v_dist.moment(b), rel=1e-10), (a, b)


def test_log_normal_collocation_agrees_with_its_own_monte_carlo():
    uncertain = {"eps": pv.LogNormal(cv=0.1), "vartheta0": pv.Normal(cv=0.05)}
    t = np.linspace(0.0, 3.0, 7)
    gh = pv.collocation(q=6, uncertain=uncertain, vartheta0=V0, t=t)
    mc = pv.monte_carlo(n=20_000, uncertain=uncertain, vartheta0=V0, t=t, seed=2)
    assert np.all(np.abs(gh.mean_y - mc.mean_y) <= 4 * mc.se["mean_y"] + 1e-12)
    assert np.all(np.abs(gh.std_x - mc.std_x) <= 4 * mc.se["std_x"] + 1e-12)
    assert gh.method == "gh6" and gh.n == 36
