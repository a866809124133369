"""clearance_probability: Monte Carlo against the sampled polynomial chaos, PM's normal approximation
against Monte Carlo, failures counted, bad input named."""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

import polevault as pv
from polevault import cli
from polevault.uncertainty import clearance
from polevault.uncertainty import collocation as quadrature
from polevault.uncertainty.study import draw_range

V0 = 0.4317938  # the ideal takeoff of eps = 0.1, theta0 = pi/6 (explicit: no takeoff solve per call)


def _pm1(sigma):
    return pv.perturbation(sigma, order=1, vartheta0=V0, mode="release").release["apex"]


@pytest.mark.parametrize("z", [-1.645, 0.0, 1.645])  # the bar at about 95 %, 50 % and 5 % clearance
def test_monte_carlo_within_4_se_of_the_collocation_surrogate(z):
    mean, std = _pm1(0.05)
    h = mean + z * std
    mc = pv.clearance_probability(h, sigma=0.05, vartheta0=V0, method="mc", n=20_000, seed=1)
    col = pv.clearance_probability(h, sigma=0.05, vartheta0=V0, method="collocation", n=400_000, seed=2)
    assert mc.n == 20_000 and col.n == 400_000
    assert 0.02 < mc.p < 0.98  # the bar is where asked: centre or a tail, not beyond
    assert abs(mc.p - col.p) <= 4 * math.hypot(mc.se, col.se)


def test_surrogate_reproduces_the_model_off_its_nodes():
    study = pv.Study(0.05, vartheta0=V0, mode="release", t=[0.0])
    sur = clearance.apex_surrogate(study, 7)
    draws = sur.draws(5, 0, 200)
    params = draw_range(study, 5, 0, 200)  # the same inputs, through the model itself
    exact = quadrature.node_outputs(study, params)["apex"]
    assert np.max(np.abs(draws - exact)) < 1e-4 * np.std(exact) * 10


@pytest.mark.parametrize("method", clearance.METHODS)
def test_probability_is_in_the_unit_interval_and_falls_with_the_bar(method):
    ps = [
        pv.clearance_probability(h, sigma=0.05, vartheta0=V0, method=method, n=2000).p
        for h in (0.0, 1.3, 1.45, 1.6, 9.0)
    ]
    assert all(0.0 <= p <= 1.0 for p in ps)
    assert ps[0] == 1.0 and ps[-1] == 0.0
    assert all(a >= b for a, b in zip(ps, ps[1:]))


@pytest.mark.parametrize("order", [1, 2])
def test_pm_normal_approximation_matches_monte_carlo_at_cv_1_percent(order):
    mean, std = _pm1(0.01)
    for z in (-1.0, 0.0, 1.0):
        h = mean + z * std
        mc = pv.clearance_probability(h, sigma=0.01, vartheta0=V0, method="mc", n=20_000, seed=3)
        pm = pv.clearance_probability(h, sigma=0.01, vartheta0=V0, method=f"pm{order}")
        assert pm.se is None and pm.n == 1
        assert abs(pm.p - 0.5 * math.erfc(z / math.sqrt(2))) < 0.05  # the bar sits where it was put
        assert abs(pm.p - mc.p) <= 4 * mc.se


def test_failed_samples_count_as_not_clearing():
    # eps = 0.96 with a 2 % spread: a few draws leave eps < 1 (the model's domain) and fail
    kw = dict(sigma={"eps": 0.02, "vartheta0": 0.02}, eps=0.96, vartheta0=0.5, theta0=0.5)
    with pytest.warns(RuntimeWarning):
        res = pv.clearance_probability(0.3, method="mc", n=4000, seed=0, **kw)
    with pytest.warns(RuntimeWarning):
        outcomes, failures = pv.release_samples(n=4000, seed=0, **kw)
    apex = outcomes[:, pv.kernels.RELEASE_NAMES.index("apex")]
    n_failed = sum(failures.values())
    assert n_failed > 0 and res.n_failed == n_failed and res.n == 4000
    assert res.p == np.count_nonzero(apex > 0.3) / 4000  # over every sample, the failed ones included
    assert res.p < 1.0


def test_vaulter_takes_metres_and_the_result_stays_in_r0():
    athlete = pv.Vaulter.from_nondimensional(0.1, V0, math.pi / 6, mass=80.0, pole_length=5.0)
    si = pv.clearance_probability(7.2, sigma=0.05, vaulter=athlete, method="pm1")
    nd = pv.clearance_probability(7.2 / 5.0, sigma=0.05, vartheta0=V0, method="pm1")
    assert si.unit == nd.unit == "R0"  # every result is in the model's units
    assert si.p == pytest.approx(nd.p, rel=1e-12)
    assert si.mean == pytest.approx(nd.mean, rel=1e-12) and si.height == pytest.approx(7.2 / 5.0, rel=1e-15)
    assert si.to_physical()["apex_mean_m"] == pytest.approx(5.0 * nd.mean, rel=1e-12)


ATHLETE = SimpleNamespace(eps=0.1, vartheta0=V0, theta0=0.5, pole_length=5.0)


@pytest.mark.parametrize(
    "height, kwargs, name",
    [
        (math.nan, {}, "height"),
        (math.inf, {}, "height"),
        ("1.4", {}, "height"),
        (1.4, dict(method="gauss"), "method"),
        (1.4, dict(n=0), "n"),
        (1.4, dict(q=1), "q"),
        (1.4, dict(seed=-1), "seed"),
        (1.4, dict(sigma=0.7), "sigma"),
        (1.4, dict(vaulter=ATHLETE), "vaulter"),  # beside vartheta0: both fix the nominal vault
        (1.4, dict(sigma="spring study"), "sigma"),  # the apex is a release outcome
    ],
)
def test_bad_input_names_the_quantity(height, kwargs, name):
    if kwargs.get("sigma") == "spring study":
        kwargs["sigma"] = pv.Study(0.05, vartheta0=V0)
        keywords = {}
    else:
        keywords = dict(vartheta0=V0)
    with pytest.raises(ValueError, match=f"`{name}`"):
        pv.clearance_probability(height, **keywords, **kwargs)


def test_result_is_frozen_and_json():
    res = pv.clearance_probability(1.45, sigma=0.05, vartheta0=V0, method="collocation", n=1000)
    with pytest.raises(AttributeError):
        res.p = 0.0
    back = json.loads(json.dumps(res.to_dict()))
    assert back["p"] == res.p and back["method"] == "collocation" and back["q"] == 7


def test_cli_prints_and_writes(tmp_path, capsys):
    out = tmp_path / "c.json"
    code = cli.main(["clearance", "1.45", "--method", "pm1", "--vartheta0", str(V0), "--out", str(out)])
    assert code == 0
    assert "P(apex > 1.45)" in capsys.readouterr().out
    assert json.loads(out.read_text())["method"] == "pm1"
    assert cli.main(["clearance", "nan", "--method", "pm1"]) == cli.EXIT_USAGE
    assert "`height` must be finite" in capsys.readouterr().err


def test_a_failed_collocation_node_gives_the_hint_collocation_gives():
    """At sigma 0.49 a node of the rule has a negative eps: say what to change, as collocation() does."""
    with pytest.raises(ValueError) as direct:
        pv.collocation(0.49, mode="release", q=7)
    assert "lower `sigma` or `q` (got sigma=" in str(direct.value)
    with pytest.raises(ValueError) as info:
        pv.clearance_probability(1.6, sigma=0.49, method="collocation")
    message = str(info.value)
    assert message.startswith("collocation node 0 (eps=-0.0837715")
    assert "lower `sigma` or `q` (got sigma={'eps': 0.49, 'vartheta0': 0.49}, q=7), or use method='mc'" in message
