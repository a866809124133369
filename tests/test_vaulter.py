"""polevault.Vaulter: SI units, the nondimensional parameters they make, the ideal takeoff in SI.

References are independent of derive/ and of the generated kernels: the SI equations of motion of a
point mass on a linear spring, integrated with SciPy's solve_ivp, and energy conservation.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import polevault as pv
from polevault.athlete import units
from polevault.athlete.vaulter import STIFFNESS_TOL, xdot_at_release

G = 9.81
SETTINGS = dict(derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@pytest.fixture(autouse=True)
def _no_range_warnings():
    """Human-range warnings are tested on their own; elsewhere they are noise."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        yield


def si_rhs(k: float, m: float, R0: float, g: float):
    """SI equations of motion of a point mass m on a linear spring (stiffness k, free length R0) pivoting at
    the origin, under gravity -g in y: m X'' = -k (|X| - R0) X / |X| - m g e_y (written from scratch)."""

    def rhs(t, u):
        x, y, vx, vy = u
        length = math.hypot(x, y)
        pull = -k * (length - R0) / (m * length)
        return [vx, vy, pull * x, pull * y - g]

    return rhs


def si_start(v: pv.Vaulter):
    """The mass arrives at the top of the spring at rest length, moving horizontally towards the pivot."""
    return [v.pole_length * math.cos(v.plant_angle), v.pole_length * math.sin(v.plant_angle), -v.speed, 0.0]


# --- Vaulter -> nondimensional -> Vaulter ------------------------------------------------------------
@settings(max_examples=200, **SETTINGS)
@given(
    mass=st.floats(40, 120),
    pole_length=st.floats(2.0, 5.5),
    speed=st.floats(3.0, 11.0),
    plant_angle=st.floats(0.2, 1.3),
    stiffness=st.floats(300, 6000),
    g=st.floats(1.0, 25.0),
)
def test_nondimensional_round_trip_is_the_identity(mass, pole_length, speed, plant_angle, stiffness, g):
    v = pv.Vaulter(mass, pole_length, speed, plant_angle, stiffness, g=g)
    assert v.eps == pytest.approx(mass * g / (stiffness * pole_length), rel=1e-14)
    assert v.vartheta0 == pytest.approx(speed / (pole_length * math.sqrt(stiffness / mass)), rel=1e-14)
    if not (1e-3 <= v.eps < 1 and v.vartheta0 <= 10):  # outside the model's nominal domain
        return
    back = pv.Vaulter.from_nondimensional(v.eps, v.vartheta0, v.theta0, mass=mass, pole_length=pole_length, g=g)
    for name in ("mass", "pole_length", "speed", "plant_angle", "stiffness", "g"):
        assert getattr(back, name) == pytest.approx(getattr(v, name), rel=1e-12, abs=0), name


def test_scales_are_those_of_the_nondimensionalisation():
    v = pv.Vaulter(80.0, 5.0, 9.5, math.pi / 6, 1500.0)
    omega = math.sqrt(1500.0 / 80.0)
    assert v.length_scale == 5.0
    assert v.time_scale == pytest.approx(1 / omega, rel=1e-15)
    assert v.speed_scale == pytest.approx(5.0 * omega, rel=1e-15)
    assert v.energy_scale == pytest.approx(1500.0 * 25.0, rel=1e-15)
    assert v.froude == pytest.approx(v.vartheta0**2 / v.eps, rel=1e-14)  # independent of k
    assert units.to_si(2.0, "length", v) == 10.0
    assert units.si_name("apex_height", "length") == "apex_height_m"


# --- an SI trajectory integrated directly against the converted nondimensional one ---------------------
@settings(max_examples=4, **SETTINGS)
@given(
    mass=st.floats(50, 100),
    pole_length=st.floats(3.5, 5.2),
    plant_angle=st.floats(0.4, 0.7),
    stiffness=st.floats(900, 2500),
)
def test_si_trajectory_matches_solve_ivp_in_si(mass, pole_length, plant_angle, stiffness):
    v = pv.Vaulter(mass, pole_length, None, plant_angle, stiffness).solve()
    tr = pv.simulate(v.eps, v.theta0, v.vartheta0, mode="spring", dt=1e-3)
    si = tr.to_physical(v)
    t = si["t_s"]
    sol = solve_ivp(
        si_rhs(stiffness, mass, pole_length, G),
        (0.0, t[-1]),
        si_start(v),
        method="DOP853",
        t_eval=t,
        rtol=1e-13,
        atol=1e-13,
    )
    assert sol.success
    for i, name in enumerate(("x_m", "y_m", "xdot_mps", "ydot_mps")):
        ref = sol.y[i]
        err = np.max(np.abs(si[name] - ref)) / np.max(np.abs(ref))
        assert err < 1e-8, (name, err)
    assert not si["x_m"].flags.writeable


# --- the ideal takeoff in SI ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", pv.Vaulter.presets())
def test_ideal_apex_is_energy_conservation(name):
    # At the ideal takeoff the spring is back at its rest length at release (r = 1: no elastic energy) and
    # the horizontal velocity is zero (x' = 0), so the run-up's kinetic energy m V^2 / 2 and the start's
    # potential energy m g R0 sin(theta0) are all in the height of the apex: h = V^2 / (2 g) + R0 sin(theta0).
    v = pv.Vaulter.preset(name)
    d = v.takeoff().to_physical(v)
    expected = v.speed**2 / (2 * v.g) + v.pole_length * math.sin(v.plant_angle)
    assert d["apex_height_m"] == pytest.approx(expected, rel=1e-9)
    assert d["solved"] == "stiffness"
    for key in ("release_time_s", "apex_height_m", "spring_peak_height_m", "release_speed_mps", "stiffness_N_per_m"):
        assert math.isfinite(d[key]) and d[key] > 0, key
    # the speed at release is the vertical speed alone, the rest of the run-up's energy is height
    assert d["release_speed_mps"] ** 2 == pytest.approx(
        v.speed**2 - 2 * v.g * (d["release_y_m"] - v.pole_length * math.sin(v.plant_angle)), rel=1e-9
    )


def test_stiffness_none_returns_the_ideal_pole():
    v = pv.Vaulter(80.0, 5.0, 9.5, math.radians(30.0), None)
    k = v.solve().stiffness
    done = v.solve()
    assert abs(xdot_at_release(eps=done.eps, theta0=done.theta0, vartheta0=done.vartheta0)) < STIFFNESS_TOL
    # independently: SI integration to the release (the spring back at R0, growing) has no horizontal velocity
    release = lambda t, u: math.hypot(u[0], u[1]) - 5.0  # noqa: E731
    release.terminal, release.direction = True, 1
    sol = solve_ivp(
        si_rhs(k, 80.0, 5.0, G), (1e-6, 10.0), si_start(done), method="DOP853", events=release, rtol=1e-12, atol=1e-12
    )
    assert sol.t_events[0].size == 1
    assert abs(sol.y_events[0][0][2]) < 1e-7 * 9.5
    # the same pole from the nondimensional solver: its vartheta0 at this eps is the vaulter's speed
    tk = pv.solve_takeoff(done.eps, done.theta0)
    assert tk.vartheta0 * done.speed_scale == pytest.approx(9.5, rel=1e-9)


def test_speed_and_plant_angle_unknowns_solve_the_takeoff():
    v = pv.Vaulter(80.0, 5.0, None, math.pi / 6, 1500.0).solve()
    tk = pv.solve_takeoff(v.eps, v.theta0)
    assert v.speed == pytest.approx(tk.vartheta0 * v.speed_scale, rel=1e-12)
    w = pv.Vaulter(80.0, 5.0, v.speed, None, 1500.0).solve()
    assert w.plant_angle == pytest.approx(math.pi / 6, rel=1e-8)


def test_no_ideal_pole_is_a_clear_error():
    with pytest.raises(ValueError, match="`stiffness`"):
        pv.Vaulter(75.0, 5.0, 4.5, math.radians(29.0), None).solve()


def test_a_complete_vaulter_that_is_not_ideal_is_refused_by_takeoff():
    v = pv.Vaulter(80.0, 5.0, 9.0, math.pi / 6, 1500.0)
    with pytest.raises(ValueError, match="`speed` = 9 m/s does not give an ideal takeoff"):
        v.takeoff()


def test_paper_takeoff_in_si():
    v = pv.Vaulter.from_nondimensional(0.1, None, math.pi / 6, mass=80.0, pole_length=5.0)
    assert v.stiffness == pytest.approx(80 * G / 0.5, rel=1e-14)
    tk = pv.solve_takeoff(0.1, math.pi / 6)
    d = tk.to_physical(v)
    assert d["release_time_s"] == pytest.approx(tk.release_time * math.sqrt(80 / v.stiffness), rel=1e-14)
    assert d["speed_mps"] == pytest.approx(tk.vartheta0 * 5.0 * math.sqrt(v.stiffness / 80), rel=1e-12)
    with pytest.raises(ValueError, match="`vaulter.stiffness`"):
        tk.to_physical(pv.Vaulter(80.0, 5.0, None, math.pi / 6, 1000.0))


def test_moments_to_physical_scales_lengths_and_times():
    v = pv.Vaulter.from_nondimensional(0.1, None, math.pi / 6, mass=80.0, pole_length=5.0)
    mo = pv.perturbation(0.05, order=1)
    d = mo.to_physical(v)
    np.testing.assert_allclose(d["std_y_m"], 5.0 * mo.std_y, rtol=1e-15)
    np.testing.assert_allclose(d["t_s"], mo.t * v.time_scale, rtol=1e-15)
    assert d["speed_mps"] == pytest.approx(mo.problem["vartheta0"] * v.speed_scale, rel=1e-12)


# --- validation ----------------------------------------------------------------------------------------
GOOD = dict(mass=80.0, pole_length=5.0, speed=9.5, plant_angle=0.5, stiffness=1500.0)


@pytest.mark.parametrize(
    "name, value, match",
    [
        ("mass", 0.0, "`mass` must be > 0"),
        ("mass", -80.0, "`mass` must be > 0"),
        ("mass", math.nan, "`mass` must be finite"),
        ("mass", None, "`mass` must be given"),
        ("pole_length", 0.0, "`pole_length` must be > 0"),
        ("pole_length", math.inf, "`pole_length` must be finite"),
        ("speed", -9.5, "`speed` must be > 0"),
        ("speed", "fast", "`speed` must be a real number"),
        ("stiffness", 0.0, "`stiffness` must be > 0"),
        ("plant_angle", 0.0, r"`plant_angle` must be in \(0, pi/2\)"),
        ("plant_angle", math.pi / 2, r"`plant_angle` must be in \(0, pi/2\)"),
        ("plant_angle", 30.0, "for degrees use math.radians"),
        ("plant_angle", -0.1, r"`plant_angle` must be in \(0, pi/2\)"),
        ("g", 0.0, "`g` must be > 0"),
        ("g", np.float64(-1.0), r"`g` must be > 0 \(m/s\*\*2\), got -1.0$"),
    ],
)
def test_bad_input_names_the_quantity(name, value, match):
    with pytest.raises(ValueError, match=match):
        pv.Vaulter(**{**GOOD, name: value})


@pytest.mark.parametrize("missing", [("speed", "stiffness"), ("speed", "plant_angle"), ("plant_angle", "stiffness")])
def test_two_unknowns_are_refused(missing):
    with pytest.raises(ValueError, match=f"`{missing[0]}`, `{missing[1]}`"):
        pv.Vaulter(**{**GOOD, **dict.fromkeys(missing)})


def test_bad_preset_and_bad_kind():
    with pytest.raises(ValueError, match="`name` must be one of"):
        pv.Vaulter.preset("olympic-dogs")
    with pytest.raises(ValueError, match="`kind` must be one of"):
        units.to_si(1.0, "furlong", pv.Vaulter(**GOOD))
    with pytest.raises(ValueError, match="`vaulter` must be complete"):
        units.to_si(1.0, "time", pv.Vaulter(**{**GOOD, "stiffness": None}))


@pytest.mark.parametrize(
    "name, value",
    [
        ("speed", 12.0),
        ("mass", 35.0),
        ("mass", 130.0),
        ("pole_length", 7.0),
        ("stiffness", 20000.0),
        ("plant_angle", math.radians(70.0)),
    ],
)
def test_outside_human_ranges_warns_naming_the_quantity(name, value):
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        pv.Vaulter(**GOOD)  # inside every range: silent
    with pytest.warns(RuntimeWarning, match=f"`{name}` = .* outside the human range"):
        pv.Vaulter(**{**GOOD, name: value})


def test_presets_are_documented_and_inside_human_ranges():
    assert set(pv.Vaulter.presets()) >= {"elite-men", "elite-women"}
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        for name in pv.Vaulter.presets():
            v = pv.Vaulter.preset(name)
            assert v.unknown == "stiffness"
    assert pv.Vaulter.preset("elite-men", speed=9.0).speed == 9.0


# --- pint ----------------------------------------------------------------------------------------------
def test_pint_quantities_give_the_same_vaulter():
    pint = pytest.importorskip("pint")
    ureg = pint.UnitRegistry()
    q = pv.Vaulter(
        80 * ureg.kg,
        500 * ureg.cm,
        34.2 * ureg.km / ureg.hour,
        30 * ureg.deg,
        1.5 * ureg.kN / ureg.m,
        g=9.81 * ureg.m / ureg.s**2,
    )
    f = pv.Vaulter(80.0, 5.0, 34.2 / 3.6, math.radians(30.0), 1500.0)
    for name in ("mass", "pole_length", "speed", "plant_angle", "stiffness", "g"):
        assert getattr(q, name) == pytest.approx(getattr(f, name), rel=1e-14)
        assert type(getattr(q, name)) is float
    with pytest.raises(ValueError, match="`mass` must be a quantity in kg"):
        pv.Vaulter(80 * ureg.m, 5.0, 9.5, 0.5, 1500.0)
    solved = pv.Vaulter(80 * ureg.kg, 5 * ureg.m, 9.5 * ureg.m / ureg.s, 30 * ureg.deg, None).solve()
    assert solved.stiffness == pytest.approx(pv.Vaulter(80.0, 5.0, 9.5, math.pi / 6, None).solve().stiffness, rel=1e-14)


def test_a_solved_unknown_outside_human_ranges_warns_naming_it():
    v = pv.Vaulter(80.0, 2.5, 9.5, math.pi / 6, None)  # a fast run-up on a short grip needs a very stiff pole
    with pytest.warns(RuntimeWarning, match="`stiffness` = .* N/m is outside the human range"):
        done = v.solve()
    assert done.stiffness > 6000


def test_physical_results_are_plain_json():
    import json

    v = pv.Vaulter.preset("club-men")
    d = v.takeoff().to_physical(v)
    assert json.loads(json.dumps(d)) == d


# --- an athlete's own vault (ideal or not) ---------------------------------------------------------------
def _si_vault(v: pv.Vaulter) -> dict:
    """The release, apex and spring peak of ``v`` by SciPy in SI (DOP853, rtol 1e-12): the release is the first
    upward crossing of |X| = R0, the apex the vertex of the flight parabola from it, the spring peak the first
    later zero of y' turning negative with the mass kept on the spring."""
    rhs, start = si_rhs(v.stiffness, v.mass, v.pole_length, v.g), si_start(v)
    release = lambda t, u: math.hypot(u[0], u[1]) - v.pole_length  # noqa: E731
    release.terminal, release.direction = True, 1
    sol = solve_ivp(rhs, (0.0, 60.0), start, method="DOP853", events=release, rtol=1e-12, atol=1e-12)
    assert sol.t_events[0].size == 1
    t_f, (x, y, vx, vy) = sol.t_events[0][0], sol.y_events[0][0]
    peak = lambda t, u: u[3]  # noqa: E731
    peak.direction = -1
    on = solve_ivp(rhs, (0.0, 60.0), start, method="DOP853", events=peak, rtol=1e-12, atol=1e-12, dense_output=True)
    t_peak = next(t for t in on.t_events[0] if t > 1e-9)  # y'(0) = 0 turning negative is the start, not a peak
    return {
        "release_time_s": t_f,
        "release_x_m": x,
        "release_y_m": y,
        "release_xdot_mps": vx,
        "release_ydot_mps": vy,
        "release_speed_mps": math.hypot(vx, vy),
        "apex_height_m": y + vy**2 / (2 * v.g),
        "apex_time_s": t_f + vy / v.g,
        "spring_peak_time_s": t_peak,
        "spring_peak_height_m": on.sol(t_peak)[1],
    }


@pytest.mark.parametrize(
    "speed, outcome",
    [(9.5, "forward"), (5.0, "falls back"), (11.0, "forward")],
)
def test_vault_of_a_complete_athlete_matches_solve_ivp_in_si(speed, outcome):
    v = pv.Vaulter(80.0, 5.0, speed, math.radians(30.0), 1300.0)
    res = v.vault()
    d = res.to_physical()
    ref = _si_vault(v)
    for name, value in ref.items():
        assert d[name] == pytest.approx(value, rel=1e-8, abs=1e-8), name
    assert d["outcome"] == res.outcome == outcome
    assert (d["release_xdot_mps"] > 0) == (outcome == "falls back")
    assert d["solved"] is None and d["stiffness_N_per_m"] == 1300.0 and d["speed_mps"] == speed
    assert d == res.to_physical(v)  # the vault's own athlete is the default


def test_ideal_vault_apex_is_energy_conservation():
    # x' = 0 and r = R0 at release: all the run-up's energy is height, h = V^2 / (2 g) + R0 sin(theta0)
    v = pv.Vaulter.preset("elite-men")
    res = v.vault()
    expected = v.speed**2 / (2 * v.g) + v.pole_length * math.sin(v.plant_angle)
    d = res.to_physical()
    assert d["solved"] == "stiffness" and res.outcome == "ideal"
    assert d["apex_height_m"] == pytest.approx(expected, rel=1e-9)
    # the same pole given: the same vault, and takeoff() agrees
    own = pv.Vaulter.preset("elite-men", stiffness=d["stiffness_N_per_m"]).vault().to_physical()
    assert own["apex_height_m"] == pytest.approx(expected, rel=1e-9) and own["solved"] is None
    assert own["release_time_s"] == pytest.approx(v.takeoff().to_physical(v)["release_time_s"], rel=1e-9)


def test_vault_without_release_is_a_no_release_error():
    v = pv.Vaulter(80.0, 5.0, 9.5, math.radians(30.0), 1300.0)
    with pytest.raises(pv.IntegrationError, match=r"this athlete's vault has no release .*stiffness=1300 N/m.*r = 1"):
        v.vault(t_max=0.5)  # the spring is still compressed at tau = 0.5: a NoRelease, an IntegrationError
    with pytest.raises(ValueError, match="`t_max` must be"):
        v.vault(t_max=-1.0)


def test_vault_to_physical_refuses_another_athlete_and_is_plain_json():
    import json

    res = pv.Vaulter(80.0, 5.0, 9.5, math.radians(30.0), 1300.0).vault()
    with pytest.raises(ValueError, match="`vaulter.stiffness` = 1500"):
        res.to_physical(pv.Vaulter(80.0, 5.0, 9.5, math.radians(30.0), 1500.0))
    json.dumps(res.to_dict())
    json.dumps(res.to_physical())
    tr = res.trajectory()
    assert tr.release_time == res.release_time and tr.apex_height == res.apex_height


def test_takeoff_of_a_non_ideal_athlete_points_at_vault():
    with pytest.raises(ValueError, match=r"vault\(\) \(`polevault vault`\) gives this athlete's own vault"):
        pv.Vaulter(80.0, 5.0, 9.5, math.radians(30.0), 1300.0).takeoff()


def test_the_vault_result_and_its_failure_are_exported():
    # `except polevault.NoRelease` and isinstance(x, polevault.Vault) must work without reaching into modules
    from polevault.athlete import vaulter

    assert pv.Vault is vaulter.Vault and pv.NoRelease is vaulter.NoRelease
    assert {"Vault", "NoRelease"} <= set(pv.__all__)
