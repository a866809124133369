"""optimize_takeoff: at least as good as a dense grid search of the public drivers' moments, inside the
bounds, checked by Monte Carlo within 3 SE plus the method's error, bad input named."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import polevault as pv
from polevault import cli
from polevault.design import optimize

V0 = 0.4317938  # the ideal takeoff of eps = 0.1, theta0 = pi/6
THETA = (0.35, 0.9)
EPS = (0.06, 0.2)


def _apex_moments(theta0, eps=0.1, order=1):
    """(mean, std) of the apex by the public perturbation driver; a moving eps keeps the athlete's speed."""
    v = V0 * math.sqrt(eps / 0.1)
    return pv.perturbation(0.05, order=order, eps=eps, theta0=theta0, vartheta0=v, mode="release", t=[0.0]).release[
        "apex"
    ]


def _score(mean, std, objective, height):
    return mean - std if objective == "mean-kstd" else 0.5 * math.erfc((height - mean) / (std * math.sqrt(2)))


@pytest.mark.parametrize("objective, height", [("mean-kstd", None), ("clearance", 1.42)])
def test_one_variable_beats_a_dense_grid(objective, height):
    opt = pv.optimize_takeoff(
        design="theta0",
        objective=objective,
        height=height,
        sigma=0.05,
        vartheta0=V0,
        bounds={"theta0": THETA},
        check_n=0,
    )
    grid = np.linspace(*THETA, 121)
    values = np.array([_score(*_apex_moments(t), objective, height) for t in grid])
    best = int(np.argmax(values))
    assert THETA[0] <= opt.x["theta0"] <= THETA[1]
    assert opt.objective >= values[best] - 1e-9
    assert abs(opt.x["theta0"] - grid[best]) <= grid[1] - grid[0]
    # the method's value is the public driver's at the optimum
    assert opt.objective == pytest.approx(_score(*_apex_moments(opt.x["theta0"]), objective, height), abs=1e-9)


@pytest.mark.parametrize("objective, height", [("mean-kstd", None), ("clearance", 1.5)])
def test_two_variables_beat_a_dense_grid(objective, height):
    bounds = {"theta0": THETA, "eps": EPS}
    opt = pv.optimize_takeoff(
        design=("theta0", "eps"),
        objective=objective,
        height=height,
        sigma=0.05,
        vartheta0=V0,
        bounds=bounds,
        check_n=0,
    )
    thetas, epss = np.linspace(*THETA, 23), np.linspace(*EPS, 15)
    values = np.array([[_score(*_apex_moments(t, e), objective, height) for e in epss] for t in thetas])
    i, j = np.unravel_index(np.argmax(values), values.shape)
    assert THETA[0] <= opt.x["theta0"] <= THETA[1] and EPS[0] <= opt.x["eps"] <= EPS[1]
    assert opt.objective >= values[i, j] - 1e-9
    assert abs(opt.x["theta0"] - thetas[i]) <= thetas[1] - thetas[0]
    assert abs(opt.x["eps"] - epss[j]) <= epss[1] - epss[0]


@pytest.mark.parametrize("method", ["pm1", "pm2", "collocation"])
def test_monte_carlo_check_agrees_within_3_se_plus_the_method_error(method):
    opt = pv.optimize_takeoff(
        design="theta0", sigma=0.05, vartheta0=V0, bounds={"theta0": THETA}, method=method, check_n=20_000, seed=4
    )
    # the method's error at that spread: against collocation with many nodes (exact to ~1e-8 here)
    ref_mean, ref_std = pv.collocation(
        0.05, q=10, theta0=opt.x["theta0"], vartheta0=V0, mode="release", t=[0.0]
    ).release["apex"]
    error = abs(opt.objective - (ref_mean - ref_std))
    assert opt.n_mc == 20_000 and opt.objective_mc_se > 0
    assert abs(opt.objective - opt.objective_mc) <= 3 * opt.objective_mc_se + error


def test_pm1_gradient_is_the_derivative_of_its_objective():
    for objective, height in (("mean-kstd", None), ("clearance", 1.45)):
        prob = optimize.Problem.build(
            design=("theta0", "eps"),
            objective=objective,
            k=1.5,
            height=height,
            bounds={"eps": EPS},
            method="pm1",
            q=5,
            n=10,
            seed=0,
            eps=0.1,
            theta0=0.55,
            vartheta0=V0,
            dt=1e-3,
            sigma=0.05,
        )
        u = np.array([0.4, 0.3])
        _, grad = prob.minus_objective(u, True)
        h = 1e-6
        fd = [(prob.minus_objective(u + h * e) - prob.minus_objective(u - h * e)) / (2 * h) for e in np.eye(2)]
        assert np.allclose(grad, fd, rtol=1e-5, atol=1e-7)


def test_deterministic_optimum_is_the_highest_nominal_apex():
    opt = pv.optimize_takeoff(design="theta0", sigma=0.05, vartheta0=V0, bounds={"theta0": THETA}, check_n=0)
    grid = np.linspace(*THETA, 101)
    apex = [pv.simulate(eps=0.1, theta0=t, vartheta0=V0, mode="release").apex_height for t in grid]
    assert abs(opt.deterministic_x["theta0"] - grid[int(np.argmax(apex))]) <= grid[1] - grid[0]
    assert opt.x["theta0"] != pytest.approx(opt.deterministic_x["theta0"], abs=1e-3)  # the spread moves it


def test_bounds_without_a_feasible_takeoff_raise_naming_bounds():
    # theta0 random with 5 %: near pi/2 more than 5 % of every design's plant angles leave (0, pi/2)
    with pytest.raises(ValueError, match="`bounds`"):
        pv.optimize_takeoff(
            design="theta0", sigma=0.05, random=("theta0",), vartheta0=V0, bounds={"theta0": (1.5, 1.55)}
        )


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(design="speed"), "design"),
        (dict(design=()), "design"),
        (dict(objective="max"), "objective"),
        (dict(method="mc"), "method"),
        (dict(k=-1.0), "k"),
        (dict(objective="clearance"), "height"),
        (dict(objective="clearance", height=math.inf), "height"),
        (dict(bounds={"theta0": (0.9, 0.3)}), "bounds"),
        (dict(bounds={"theta0": (0.3, 2.0)}), "bounds"),
        (dict(bounds={"eps": (0.05, 0.2)}), "bounds"),  # not a design variable
        (dict(check_n=-1), "check_n"),
        (dict(profile_points=2), "profile_points"),
    ],
)
def test_bad_input_names_the_quantity(kwargs, name):
    with pytest.raises(ValueError, match=f"`{name}"):
        pv.optimize_takeoff(sigma=0.05, vartheta0=V0, check_n=kwargs.pop("check_n", 0), **kwargs)


def test_cli_writes_the_profile_figure_and_json(tmp_path, capsys):
    fig, out = tmp_path / "opt.png", tmp_path / "opt.json"
    args = ["optimize", "--vartheta0", str(V0), "--bounds", "theta0=20deg:50deg", "--check-n", "2000"]
    assert cli.main(args + ["--plot", str(fig), "--out", str(out)]) == 0
    assert "optimum theta0" in capsys.readouterr().out
    assert fig.stat().st_size > 10_000
    data = json.loads(out.read_text())
    assert data["method"] == "pm1" and len(data["profiles"]["theta0"]["grid"]) == 41
    assert cli.main(["optimize", "--bounds", "theta0=1:0.5"]) == cli.EXIT_USAGE


def test_the_monte_carlo_check_is_the_samples_objective_and_its_standard_error():
    """The check at the optimum against values computed here from the same draws (``release_samples`` of
    the same seed): mean - k std by numpy, and the standard error by scipy's bootstrap of that statistic.
    The 3-SE test above let a std 3 % too large or an SE 3 times too large through."""
    import scipy.stats

    from polevault.model.kernels import RELEASE_NAMES

    k, n = 1.5, 20_000
    opt = pv.optimize_takeoff(
        design="theta0", k=k, sigma=0.05, vartheta0=V0, bounds={"theta0": THETA}, check_n=n, seed=7, dt=1e-2
    )
    values, failed = pv.release_samples(0.05, n, theta0=opt.x["theta0"], vartheta0=V0, dt=1e-2, seed=7)
    apex = values[:, RELEASE_NAMES.index("apex")]
    assert not failed and len(apex) == n

    def statistic(a, axis):
        return a.mean(axis=axis) - k * a.std(axis=axis, ddof=1)

    assert opt.objective_mc == pytest.approx(statistic(apex, None), rel=1e-12, abs=1e-12)
    boot = scipy.stats.bootstrap(
        (apex,), statistic, n_resamples=400, vectorized=True, method="percentile", random_state=np.random.default_rng(1)
    )
    # the bootstrap SE from 400 resamples is itself within ~3.5 % (1/sqrt(2 * 400)): 15 % is > 4 of those
    assert opt.objective_mc_se == pytest.approx(boot.standard_error, rel=0.15)
