"""``vaulter=`` in every driver and Study: the athlete's nominal vault, kept by the result, so that
``to_physical()`` needs no argument and refuses another athlete; one TypeError for what is not a Vaulter;
every result in the model's units; the real defaults in every signature."""

from __future__ import annotations

import inspect
import json
import math
import warnings

import numpy as np
import pytest

import polevault as pv
from polevault.model.parameters import SPACE

M, R0, G, V0 = 80.0, 5.0, 9.81, 9.5
ATHLETE = pv.Vaulter(mass=M, pole_length=R0, speed=V0, plant_angle=math.radians(30), stiffness=None)
DONE = ATHLETE.solve()
#: the model's parameters of the athlete by the SI definitions (k = m g / (eps R0), V0 = vartheta0 R0 sqrt(k/m))
NOMINAL = dict(
    eps=M * G / (DONE.stiffness * R0),
    theta0=math.radians(30),
    vartheta0=V0 / (R0 * math.sqrt(DONE.stiffness / M)),
)
OTHER = pv.Vaulter(mass=60.0, pole_length=4.0, speed=8.0, plant_angle=math.radians(30), stiffness=None)

DRIVERS = {
    "perturbation": lambda **kw: pv.perturbation(0.05, mode="release", dt=1e-2, **kw),
    "collocation": lambda **kw: pv.collocation(0.05, q=2, mode="release", dt=1e-2, **kw),
    "monte_carlo": lambda **kw: pv.monte_carlo(0.05, n=128, mode="release", dt=1e-2, progress=False, **kw),
    "sobol": lambda **kw: pv.sobol(0.05, q=2, dt=1e-2, **kw),
    "Study": lambda **kw: pv.Study(0.05, mode="release", dt=1e-2, **kw),
}


def _same(a, b) -> None:
    """Two results' numbers equal bit for bit (elapsed times aside)."""
    if isinstance(a, pv.Study):
        np.testing.assert_array_equal(a.p0, b.p0)
        np.testing.assert_array_equal(a.t, b.t)
        return
    da, db = a.to_dict(), b.to_dict()
    for d in (da, db):
        d.pop("elapsed_s"), d.pop("vaulter")
    assert da == db


@pytest.mark.parametrize("name", DRIVERS)
def test_every_driver_and_study_take_vaulter_as_the_athletes_nominal_vault(name):
    res = DRIVERS[name](vaulter=ATHLETE)
    nominal = res.nominal if name == "Study" else res.problem
    for key, value in NOMINAL.items():
        assert nominal[key] == pytest.approx(value, rel=1e-9), key
    assert res.vaulter == DONE  # kept, complete (its stiffness solved)
    if name != "Study":  # no argument: the athlete it was computed with; the same athlete given is accepted
        _equal_dicts(res.to_physical(), res.to_physical(ATHLETE))


def _equal_dicts(a, b) -> None:
    assert a.keys() == b.keys()
    for k in a:
        if isinstance(a[k], dict):
            _equal_dicts(a[k], b[k])
        else:
            np.testing.assert_array_equal(a[k], b[k])


def test_a_study_records_its_athlete_in_its_dict():
    d = json.loads(json.dumps(pv.Study(0.05, vaulter=ATHLETE, dt=1e-2).to_dict()))
    assert d["vaulter"] == DONE.to_dict() and pv.Study(0.05, dt=1e-2).to_dict()["vaulter"] is None


def test_a_result_with_vaulter_is_the_nominal_result_bit_for_bit():
    study = pv.Study(0.05, vaulter=ATHLETE, mode="release", dt=1e-2)
    nominal = dict(zip(SPACE.names, study.p0.tolist()))
    a = pv.perturbation(0.05, vaulter=ATHLETE, mode="release", dt=1e-2)
    b = pv.perturbation(0.05, mode="release", dt=1e-2, **nominal)
    _same(a, b)
    assert a.vaulter == study.vaulter and b.vaulter is None


@pytest.mark.parametrize("name", [n for n in DRIVERS if n != "Study"])
def test_to_physical_refuses_another_athlete_naming_both(name):
    res = DRIVERS[name](vaulter=ATHLETE)
    with pytest.raises(ValueError, match=r"mass=60 kg.*is not the athlete this result was computed for.*mass=80 kg"):
        res.to_physical(OTHER)


def test_a_result_without_vaulter_needs_one_to_convert():
    res = pv.perturbation(0.05, mode="release", dt=1e-2)
    with pytest.raises(ValueError, match=r"^`vaulter` must be given: this result was computed .* without one"):
        res.to_physical()


@pytest.mark.parametrize("keyword, value", [("eps", 0.1), ("theta0", math.pi / 6), ("vartheta0", None)])
def test_vaulter_with_a_nominal_keyword_is_refused_even_at_its_default(keyword, value):
    for call in (pv.Study, pv.perturbation, pv.collocation, pv.monte_carlo, pv.sobol):
        with pytest.raises(ValueError, match=rf"^give `vaulter` or `{keyword}`, not both"):
            call(0.05, vaulter=ATHLETE, **{keyword: value})


def test_vaulter_with_a_study_is_refused():
    study = pv.Study(0.05, dt=1e-2)
    for call in (pv.perturbation, pv.collocation, pv.monte_carlo, pv.sobol):
        with pytest.raises(ValueError, match=r"^`vaulter` cannot be given together with a Study"):
            call(study, vaulter=ATHLETE)


BAD = [({"mass": 80.0}, "dict"), ("elite-men", "str"), (80.0, "float"), (3, "int")]
DRIVER_CALLS = {
    "Study": lambda bad: pv.Study(0.05, vaulter=bad),
    "perturbation": lambda bad: pv.perturbation(0.05, vaulter=bad),
    "collocation": lambda bad: pv.collocation(0.05, vaulter=bad),
    "monte_carlo": lambda bad: pv.monte_carlo(0.05, vaulter=bad),
    "sobol": lambda bad: pv.sobol(0.05, vaulter=bad),
    "Moments.to_physical": lambda bad: pv.perturbation(0.05, dt=1e-2).to_physical(bad),
}


@pytest.mark.parametrize("bad, kind", BAD)
@pytest.mark.parametrize("name", DRIVER_CALLS)
def test_what_is_not_a_vaulter_is_a_type_error_naming_vaulter_in_every_driver(name, bad, kind):
    _refused(DRIVER_CALLS[name], bad, kind)


def _refused(call, bad, kind) -> None:
    with pytest.raises(TypeError, match=rf"^`vaulter` must be a polevault.Vaulter .*got {kind} ") as err:
        call(bad)
    assert repr(bad) in str(err.value)


#: the defaults every driver documents (Study's): a sentinel shown as "<study default>" hid them
REAL_DEFAULTS = {
    "sigma": 0.05,
    "eps": 0.1,
    "theta0": math.pi / 6,
    "vartheta0": None,
    "random": ("eps", "vartheta0"),
    "mode": "spring",
    "dt": 1e-3,
    "uncertain": None,
    "correlation": None,
    "vaulter": None,
    "t": None,
}
SIGNED = [pv.Study, pv.monte_carlo, pv.perturbation, pv.collocation, pv.sobol, pv.release_samples]


@pytest.mark.parametrize("func", SIGNED, ids=lambda f: f.__name__)
def test_help_shows_the_real_default_of_every_keyword(func):
    _shows_real_defaults(func)


def _shows_real_defaults(func) -> None:
    sig = inspect.signature(func)
    assert "<study default>" not in str(sig)
    for name, param in sig.parameters.items():
        if name not in REAL_DEFAULTS:
            continue
        expected = "release" if (func is pv.sobol and name == "mode") else REAL_DEFAULTS[name]
        assert repr(param.default) == repr(expected), (func.__name__, name)


def test_a_marked_default_behaves_as_its_value():
    # the defaults are told apart from the same value given, yet compute as the value
    a = pv.perturbation(mode="release", dt=1e-2)
    b = pv.perturbation(0.05, eps=0.1, theta0=math.pi / 6, vartheta0=None, mode="release", dt=1e-2)
    _same(a, b)
    assert type(a.mode) is str and type(a.problem["eps"]) is float


@pytest.mark.parametrize("bad, kind", BAD)
def test_clearance_refuses_what_is_not_a_vaulter(bad, kind):
    _refused(lambda b: pv.clearance_probability(6.0, sigma=0.05, vaulter=b), bad, kind)


def test_help_of_clearance_shows_the_real_defaults():
    _shows_real_defaults(pv.clearance_probability)


def test_clearance_with_a_vaulter_answers_in_the_models_units_and_to_physical_in_metres():
    si = pv.clearance_probability(6.8, uncertain={"vartheta0": pv.Normal(0.03)}, vaulter=ATHLETE, method="pm1")
    nd = pv.clearance_probability(6.8 / R0, uncertain={"vartheta0": pv.Normal(0.03)}, method="pm1", **NOMINAL)
    assert si.unit == nd.unit == "R0"
    assert si.height == pytest.approx(6.8 / R0, rel=1e-15)
    assert si.mean == pytest.approx(nd.mean, rel=1e-9) and si.std == pytest.approx(nd.std, rel=1e-9)
    assert si.p == pytest.approx(nd.p, rel=1e-9)
    phys = si.to_physical()
    assert phys["height_m"] == pytest.approx(6.8, rel=1e-15)
    assert phys["apex_mean_m"] == pytest.approx(nd.mean * R0, rel=1e-9)
    assert phys["apex_std_m"] == pytest.approx(nd.std * R0, rel=1e-9)
    assert si.to_dict()["vaulter"] == DONE.to_dict()
    with pytest.raises(ValueError, match="is not the athlete this result was computed for"):
        si.to_physical(OTHER)


def _entry_points():
    v = ATHLETE
    tmap = pv.takeoff_map(stiffness=[1500.0], plant_angle=[math.radians(30)], mass=M, pole_length=R0, dt=1e-2)
    sweep = pv.sweep({"stiffness": [1500.0]}, vaulter=v, method="pm1", sigma=0.05, dt=1e-2)
    opt = pv.optimize_takeoff(vaulter=DONE, design="plant_angle", sigma=0.05, check_n=0, dt=1e-2)
    return {
        "optimize_takeoff": lambda bad: pv.optimize_takeoff(vaulter=bad, design="plant_angle"),
        "sweep": lambda bad: pv.sweep({"stiffness": [1500.0]}, vaulter=bad),
        "TakeoffMap.to_physical": tmap.to_physical,
        "SweepResult.to_physical": sweep.to_physical,
        "Optimum.to_physical": opt.to_physical,
    }


@pytest.fixture(scope="module")
def entry_points():
    return _entry_points()


@pytest.mark.parametrize("bad, kind", BAD)
def test_what_is_not_a_vaulter_is_the_same_type_error_in_optimize_sweep_and_to_physical(entry_points, bad, kind):
    for call in entry_points.values():
        _refused(call, bad, kind)


def test_vaulter_none_means_no_vaulter_and_to_physical_none_is_the_results_own(entry_points):
    # a result computed for an athlete converts for it with no argument (None), as with it given
    for name in ("TakeoffMap.to_physical", "SweepResult.to_physical", "Optimum.to_physical"):
        entry_points[name](None)


def test_a_takeoff_map_in_si_keeps_its_athlete_and_refuses_another():
    k, angle = 1500.0, math.radians(30)
    tmap = pv.takeoff_map(stiffness=[k], plant_angle=[angle], mass=M, pole_length=R0)
    si = tmap.to_physical()
    # V0 = vartheta0 R0 sqrt(k / m) for this athlete's mass and grip (the SI definitions)
    assert si["speed_mps"][0, 0] == pytest.approx(tmap.vartheta0[0, 0] * R0 * math.sqrt(k / M), rel=1e-14)
    assert si["stiffness_N_per_m"][0] == pytest.approx(k, rel=1e-14)
    same = pv.Vaulter(mass=M, pole_length=R0, speed=None, plant_angle=angle, stiffness=k)
    _equal_dicts(tmap.to_physical(same), si)
    with pytest.raises(ValueError, match=r"mass=60 kg.*is not the athlete this map was computed for.*mass=80 kg"):
        tmap.to_physical(OTHER)
    # a map over eps and theta0 has no athlete: any converts it, none is a clear error
    nd = pv.takeoff_map([0.1], [angle])
    assert nd.to_physical(OTHER)["stiffness_N_per_m"][0] == pytest.approx(60.0 * G / (0.1 * 4.0), rel=1e-14)
    with pytest.raises(ValueError, match="^`vaulter` must be given: this map is over eps and theta0"):
        nd.to_physical()


def test_an_optimum_refuses_another_athlete():
    opt = pv.optimize_takeoff(vaulter=DONE, design="plant_angle", sigma=0.05, check_n=0)
    assert opt.vaulter == DONE
    mine = opt.to_physical()
    assert mine["apex_mean_m"] == pytest.approx(opt.mean * R0, rel=1e-14)
    assert opt.to_physical(ATHLETE) == mine
    with pytest.raises(ValueError, match="is not the athlete this result was computed for"):
        opt.to_physical(OTHER)


def test_a_sweep_refuses_another_athlete_but_not_in_what_it_swept():
    res = pv.sweep({"stiffness": [1400.0, 1600.0]}, vaulter=ATHLETE, method="pm1", sigma=0.05, dt=1e-2)
    assert res.to_physical() == res.to_physical(ATHLETE)
    with pytest.raises(ValueError, match="is not the athlete this result was computed for"):
        res.to_physical(OTHER)
    # the stiffness is swept: a vaulter with a stiffness of its own is still this athlete
    assert res.to_physical(pv.Vaulter(M, R0, V0, math.radians(30), 1500.0)) == res.to_physical()


def test_help_of_optimize_takeoff_shows_the_real_defaults():
    _shows_real_defaults(pv.optimize_takeoff)


@pytest.mark.parametrize(
    "bounds, vaulter, match",
    [
        (
            {"stiffness": (1000.0, 1500.0, 2000.0)},
            DONE,
            r"^`bounds\['stiffness'\]` must be a pair \(low, high\) in N/m",
        ),
        ({"stiffness": 1500.0}, DONE, r"^`bounds\['stiffness'\]` must be a pair \(low, high\) in N/m, got 1500.0"),
        ({"stiffness": "ab"}, DONE, r"^`bounds\['stiffness'\]` must be a pair"),
        ({"eps": (0.05, 0.1, 0.2)}, None, r"^`bounds\['eps'\]` must be a pair \(low, high\), got \(0.05, 0.1, 0.2\)"),
    ],
)
def test_bounds_not_a_pair_are_refused_naming_the_key_and_value(bounds, vaulter, match):
    design = "stiffness" if vaulter is not None else "eps"
    with pytest.raises(ValueError, match=match):
        pv.optimize_takeoff(vaulter=vaulter, design=design, bounds=bounds, sigma=0.05, check_n=0)


def test_an_optimum_on_a_bound_warns_naming_it_in_the_questions_units():
    # the README's question: the stiffness goes to the top of (1000, 2500) N/m
    with pytest.warns(RuntimeWarning, match=r"the optimum of `stiffness` lies on its high bound 2500 N/m"):
        opt = pv.optimize_takeoff(
            vaulter=DONE,
            design=("plant_angle", "stiffness"),
            bounds={"stiffness": (1000.0, 2500.0)},
            sigma=0.05,
            check_n=0,
        )
    assert opt.to_physical()["x"]["stiffness_N_per_m"] == pytest.approx(2500.0, rel=1e-12)
    with pytest.warns(
        RuntimeWarning, match=r"the optimum of `theta0` lies on its high bound 0.4 \(`bounds` \(0.3, 0.4\)"
    ):
        pv.optimize_takeoff(design="theta0", bounds={"theta0": (0.3, 0.4)}, sigma=0.05, check_n=0)


def test_an_optimum_inside_its_bounds_does_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        opt = pv.optimize_takeoff(design="theta0", sigma=0.05, check_n=0)
    lo, hi = opt.bounds["theta0"]
    assert lo < opt.x["theta0"] < hi


def test_from_nondimensional_names_the_missing_nondimensional_arguments():
    with pytest.raises(ValueError, match=r"^at most one of `vartheta0`, `theta0` may be None .* got None for both"):
        pv.Vaulter.from_nondimensional(0.1, None, None, mass=M, pole_length=R0)
