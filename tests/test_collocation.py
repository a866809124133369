"""Gauss-Hermite stochastic collocation: q-convergence, agreement with Monte Carlo, exactness, and
equality with an independent tensor Gauss-Hermite sum over SciPy trajectories (tests/reference.py)."""

from __future__ import annotations

import itertools
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import polevault as pv
from polevault.model import kernels
from polevault.uncertainty import collocation as C
from polevault.uncertainty import study as stochastic

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

V0 = 0.4317938021807528  # an input near the ideal takeoff speed at eps = 0.1, theta0 = pi/6 (fixed to skip the solve)


@pytest.fixture(scope="module")
def mc_reference():
    return pv.monte_carlo(0.05, 100_000, vartheta0=V0, seed=3)


def test_q_convergence_differences_shrink():
    """|gh(q) - gh(q+2)| of std_y decreases as q = 3, 5, 7, 9."""
    res = {q: pv.collocation(0.10, q=q, vartheta0=V0) for q in (3, 5, 7, 9)}
    d = [np.max(np.abs(res[a].std_y - res[b].std_y)) for a, b in ((3, 5), (5, 7), (7, 9))]
    assert d[0] > d[1] > d[2]
    assert d[2] < 1e-6


def test_agrees_with_monte_carlo_within_4_standard_errors(mc_reference):
    mc = mc_reference
    gh = pv.collocation(0.05, q=5, vartheta0=V0)
    for name in ("mean_x", "mean_y", "std_x", "std_y"):
        diff = np.abs(getattr(gh, name) - getattr(mc, name))
        assert np.all(diff <= 4 * mc.se[name] + 1e-12), name
    assert gh.method == "gh5" and gh.n == 25


def _tensor_gauss_hermite(fun, q: int, nominal: tuple[float, ...], sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """(mean, std) of ``fun(*params)`` over independent relative normals p_i = nominal_i (1 + sigma z_i),
    as a tensor sum of SciPy's probabilists' Gauss-Hermite rule (q nodes per parameter)."""
    from scipy.special import roots_hermitenorm

    z, w = roots_hermitenorm(q)
    w = w / math.sqrt(2 * math.pi)  # the rule integrates against exp(-z^2/2): normalise to the N(0, 1) density
    values, weights = [], []
    for idx in itertools.product(range(q), repeat=len(nominal)):
        values.append(fun(*(p * (1 + sigma * z[i]) for p, i in zip(nominal, idx))))
        weights.append(math.prod(w[i] for i in idx))
    values, weights = np.array(values), np.array(weights)
    mean = weights @ values
    return mean, np.sqrt(weights @ (values - mean) ** 2)


#: the RK4 error at dt = 1e-3 is ~1e-12 on these outputs, so 1e-9 is a real check (a 0.5 % error in a
#: std of ~0.05 is 2.5e-4, and a rule with the wrong weights or nodes is off by far more)
TOL_GH = 1e-9


def test_spring_moments_equal_a_tensor_gauss_hermite_sum_of_scipy_trajectories():
    t = np.array([0.0, 0.8, 1.6, 2.4, 3.2])
    gh = pv.collocation(0.05, q=5, vartheta0=V0, t=t)

    def xy(e, v):
        return ref.cartesian(ref.reference_state(e, v, math.pi / 6, t))[:, :2].T.ravel()  # x on t, then y on t

    mean, std = _tensor_gauss_hermite(xy, 5, (0.1, V0), 0.05)
    g = len(t)
    for name, got, want in (
        ("mean_x", gh.mean_x, mean[:g]),
        ("mean_y", gh.mean_y, mean[g:]),
        ("std_x", gh.std_x, std[:g]),
        ("std_y", gh.std_y, std[g:]),
    ):
        np.testing.assert_allclose(got, want, rtol=0, atol=TOL_GH, err_msg=name)
    assert np.min(std[g + 1 :]) > 1e-3  # the spread compared is not negligible


def test_release_moments_equal_a_tensor_gauss_hermite_sum_of_scipy_releases():
    gh = pv.collocation(0.05, q=4, vartheta0=V0, mode="release", random=kernels.PARAM_NAMES)

    def outcomes(e, v, th):
        out = ref.release_outcomes(e, v, th)
        return [out[k] for k in ("tau_f", "x_f", "y_f", "xdot_f", "ydot_f", "apex")]

    mean, std = _tensor_gauss_hermite(outcomes, 4, (0.1, V0, math.pi / 6), 0.05)
    for i, name in enumerate(kernels.RELEASE_NAMES):
        assert gh.release[name][0] == pytest.approx(mean[i], rel=0, abs=TOL_GH), name
        assert gh.release[name][1] == pytest.approx(std[i], rel=0, abs=TOL_GH), name


def test_nodes_integrate_polynomials_exactly():
    """q nodes integrate E[z^k] of a standard normal exactly for k <= 2q - 1 (the rule's degree)."""
    prob = stochastic.Study(
        0.1,
        eps=0.1,
        theta0=math.pi / 6,
        vartheta0=V0,
        random=("eps", "vartheta0"),
        t=[0.0, 1.0],
        mode="spring",
        dt=1e-3,
    )
    q = 4
    params, w = C.nodes(prob, q)
    z_eps = (params[:, 0] / prob.p0[0] - 1) / 0.1
    z_v = (params[:, 1] / prob.p0[1] - 1) / 0.1
    assert math.isclose(w.sum(), 1.0, rel_tol=1e-14)
    normal_moments = {0: 1, 1: 0, 2: 1, 3: 0, 4: 3, 5: 0, 6: 15, 7: 0}
    for a in range(2 * q):
        for b in range(2 * q - a):
            exact = normal_moments[a] * normal_moments[b]
            assert abs(w @ (z_eps**a * z_v**b) - exact) < 1e-10 * max(1, exact)


def test_release_mode_gives_release_statistics(mc_reference):
    gh = pv.collocation(0.05, q=5, vartheta0=V0, mode="release")
    mc = pv.monte_carlo(0.05, 20_000, vartheta0=V0, mode="release", seed=1)
    for name, (mu, sd) in gh.release.items():
        se_mu, se_sd = mc.se["release"][name]
        assert abs(mu - mc.release[name][0]) <= 4 * se_mu + 1e-12, name
        assert abs(sd - mc.release[name][1]) <= 4 * se_sd + 1e-12, name


@pytest.mark.parametrize("mode", ["spring", "release"])
def test_node_outputs_name_the_values_of_each_point(mode):
    """node_outputs: x and y on the grid and the release outcomes by name, equal to SciPy at each point."""
    t = np.array([0.0, 1.0, 2.0])
    prob = stochastic.Study(
        0.05, eps=0.1, theta0=math.pi / 6, vartheta0=V0, random=("eps", "vartheta0"), t=t, mode=mode, dt=1e-3
    )
    params, _ = C.nodes(prob, 2)
    out = C.node_outputs(prob, params)
    extra = set(kernels.RELEASE_NAMES) if mode == "release" else set()
    assert set(out) == {"x", "y"} | extra
    for k, (e, v, th) in enumerate(params):
        xy = ref.cartesian(ref.reference_state(e, v, th, t))
        np.testing.assert_allclose(out["x"][k], xy[:, 0], rtol=0, atol=1e-10)
        np.testing.assert_allclose(out["y"][k], xy[:, 1], rtol=0, atol=1e-10)
        if mode == "release":
            rel = ref.release_outcomes(e, v, th)
            assert [out[name][k] for name in kernels.RELEASE_NAMES] == pytest.approx(
                [rel[name] for name in kernels.RELEASE_NAMES], rel=0, abs=1e-9
            )


@pytest.mark.parametrize("q", [0, 21, 2.5, True])
def test_bad_q(q):
    with pytest.raises(ValueError, match=r"`q` must be an integer in \[2, 20\], got"):
        pv.collocation(0.05, q=q, vartheta0=V0)


def test_node_outside_the_domain_raises():
    """sigma = 0.45 puts outer nodes at eps <= 0: a quadrature cannot drop them, so it refuses."""
    with pytest.raises(ValueError, match="failed: non-positive or out-of-range parameter"):
        pv.collocation(0.45, q=9, vartheta0=V0)


def test_q_one_is_rejected():
    # one node per parameter is the nominal point alone: std 0 whatever sigma is
    with pytest.raises(ValueError, match=r"`q` must be an integer in \[2, 20\], got 1"):
        pv.collocation(0.05, q=1, vartheta0=V0)


@pytest.mark.parametrize("mode", ["spring", "release"])
def test_zero_sigma_gives_exactly_the_nominal_trajectory_and_zero_std(mode):
    gh = pv.collocation(0.0, q=5, vartheta0=V0, mode=mode, dt=1e-2)
    prob = stochastic.Study(
        0.0, eps=0.1, theta0=math.pi / 6, vartheta0=V0, random=stochastic.RANDOM_DEFAULT, t=None, mode=mode, dt=1e-2
    )
    nominal = C.node_values(prob, prob.p0[None, :])[0]
    g = len(prob.t)
    assert np.array_equal(gh.mean_x, nominal[:g]) and np.array_equal(gh.mean_y, nominal[g : 2 * g])
    assert np.all(gh.std_x == 0.0) and np.all(gh.std_y == 0.0)
    if mode == "release":
        assert all(gh.release[n][1] == 0.0 for n in gh.release)


def test_a_zero_sigma_parameter_contributes_exactly_nothing():
    part = pv.collocation({"eps": 0.05, "vartheta0": 0.0}, q=5, vartheta0=V0, mode="release", dt=1e-2)
    alone = pv.collocation(0.05, q=5, vartheta0=V0, random=("eps",), mode="release", dt=1e-2)
    for name in ("mean_x", "std_x", "mean_y", "std_y"):
        assert np.array_equal(getattr(part, name), getattr(alone, name)), name
    assert part.release == alone.release


def test_much_of_theta0_outside_its_domain_raises_as_in_every_method():
    with pytest.raises(ValueError, match=r"`sigma` puts .* of `theta0` outside its domain"):
        pv.collocation({"theta0": 0.1}, q=3, theta0=1.4, vartheta0=V0, random=("theta0",), dt=1e-2)


def test_a_small_part_of_a_distribution_outside_the_domain_warns_as_in_every_method():
    # P(outside) = 3.2e-5 (0.5 erfc(4 / sqrt 2)); q = 5 keeps every node inside (outer node at 2.86 sigma)
    with pytest.warns(RuntimeWarning, match=r"`sigma` puts 3.2e-05 of `eps` outside its domain \(0, 1\)"):
        pv.collocation({"eps": 0.25}, q=5, vartheta0=V0, random=("eps",), dt=1e-2)
