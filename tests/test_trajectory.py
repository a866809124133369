"""Single trajectories: agreement with SciPy, energy, release continuity, ballistic flight, modes."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import polevault
from polevault import Trajectory, simulate

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

EPS, TH0 = 0.1, math.pi / 6


@pytest.fixture(scope="module")
def v_ideal():
    return ref.reference_takeoff(EPS, TH0)


@pytest.fixture(scope="module")
def vault(v_ideal):
    return simulate(EPS, TH0, v_ideal, mode="release", dt=1e-3)


def _energy(traj, sl=slice(None)):
    """E = (r'^2 + r^2 th'^2)/2 + (1 - r)^2/2 + eps r sin th from the Trajectory arrays."""
    r, rd, th, thd = traj.r[sl], traj.rdot[sl], traj.theta[sl], traj.thetadot[sl]
    return 0.5 * (rd**2 + r**2 * thd**2) + 0.5 * (1 - r) ** 2 + traj.eps * r * np.sin(th)


# --- agreement with the independent SciPy solution ---------------------------------------------------
def test_release_time_agrees_with_scipy(vault, v_ideal):
    tau_ref, s_ref = ref.reference_release(EPS, v_ideal, TH0)
    assert abs(vault.release_time - tau_ref) < 1e-8
    n = vault.n_pole
    assert vault.t[n - 1] == vault.release_time
    got = np.array([vault.r[n - 1], vault.rdot[n - 1], vault.theta[n - 1], vault.thetadot[n - 1]])
    assert np.abs(got - s_ref).max() < 1e-8


def test_pole_phase_agrees_with_scipy(vault, v_ideal):
    n = vault.n_pole
    exact = ref.reference_state(EPS, v_ideal, TH0, vault.t[: n - 1])  # the grid before the release
    got = np.column_stack([vault.r, vault.rdot, vault.theta, vault.thetadot])[: n - 1]
    assert np.abs(got - exact).max() < 1e-8
    cart = ref.cartesian(exact)
    got_cart = np.column_stack([vault.x, vault.y, vault.xdot, vault.ydot])[: n - 1]
    assert np.abs(got_cart - cart).max() < 1e-8


def test_spring_mode_past_the_release_agrees_with_scipy(v_ideal):
    traj = simulate(EPS, TH0, v_ideal, mode="spring", t_end=6.0)
    assert traj.t[-1] == 6.0 and traj.release_time is None
    exact = ref.reference_state(EPS, v_ideal, TH0, traj.t)
    got = np.column_stack([traj.r, traj.rdot, traj.theta, traj.thetadot])
    assert np.abs(got - exact).max() < 1e-8
    assert traj.r.max() > 1.0  # really stayed on the spring past the release
    # the paper's "h = 1.191" is this curve's maximum
    _, peak = ref.reference_spring_peak(EPS, v_ideal, TH0)
    assert traj.y.max() == pytest.approx(peak, abs=1e-6)


# --- energy and apex ---------------------------------------------------------------------------------------
def test_energy_drift_over_the_pole_phase(vault, v_ideal):
    e = _energy(vault, slice(0, vault.n_pole))
    e0 = v_ideal**2 / 2 + EPS * math.sin(TH0)  # closed form at tau = 0
    assert abs(e[0] - e0) < 1e-15
    assert np.abs(e - e0).max() < 1e-9


def test_energy_drift_grows_with_the_step(v_ideal):
    """Guard: the drift check is sensitive (a coarse step breaks it) and the drift is O(dt^4)."""
    drift = []
    for dt in (0.1, 0.05):
        coarse = simulate(EPS, TH0, v_ideal, dt=dt)
        e = _energy(coarse, slice(0, coarse.n_pole))
        drift.append(np.abs(e - e[0]).max())
    assert drift[0] > 1e-8
    assert 8 < drift[0] / drift[1] < 32


def test_apex_of_the_ideal_takeoff(vault, v_ideal):
    closed_form = v_ideal**2 / (2 * EPS) + math.sin(TH0)
    assert vault.apex_height == pytest.approx(closed_form, abs=1e-8)
    assert vault.y[-1] == pytest.approx(closed_form, abs=1e-8)  # default t_end is the apex
    assert vault.t[-1] == pytest.approx(vault.apex_time, abs=1e-12)
    assert abs(vault.ydot[-1]) < 1e-10
    assert vault.y.max() == pytest.approx(closed_form, abs=1e-8)
    assert abs(vault.release["xdot"]) < 1e-9  # ideal: vertical at release


def test_default_vartheta0_is_the_ideal_takeoff(v_ideal):
    traj = simulate(EPS, TH0)
    assert traj.vartheta0 == pytest.approx(v_ideal, abs=1e-9)
    assert abs(traj.release["xdot"]) < 1e-9


# --- release mode: continuity and ballistic flight ------------------------------------------------
def test_release_mode_is_continuous_across_the_release(vault):
    n = vault.n_pole
    assert n < len(vault.t)
    h = vault.t[n] - vault.t[n - 1]
    assert 0 < h <= vault.dt * (1 + 1e-12)
    # position moves by about speed * h, velocity by about acceleration * h: no jumps
    speed = math.hypot(vault.xdot[n - 1], vault.ydot[n - 1])
    assert math.hypot(vault.x[n] - vault.x[n - 1], vault.y[n] - vault.y[n - 1]) <= 1.01 * speed * h
    assert abs(vault.xdot[n] - vault.xdot[n - 1]) < 1e-12  # x'' = 0 in flight
    assert vault.ydot[n] - vault.ydot[n - 1] == pytest.approx(-EPS * h, abs=1e-12)
    # extrapolating the flight back to the release gives the pole's state there
    tf = vault.t[n:] - vault.release_time
    fit_x = np.polyfit(tf, vault.x[n:], 1)
    fit_y = np.polyfit(tf, vault.y[n:], 2)
    assert fit_x[-1] == pytest.approx(vault.x[n - 1], abs=1e-10)
    assert fit_x[0] == pytest.approx(vault.xdot[n - 1], abs=1e-10)
    assert fit_y[-1] == pytest.approx(vault.y[n - 1], abs=1e-10)
    assert fit_y[1] == pytest.approx(vault.ydot[n - 1], abs=1e-10)
    # polar arrays of the flight are those of the same points
    assert vault.r[n] * math.cos(vault.theta[n]) == pytest.approx(vault.x[n], abs=1e-14)
    assert abs(vault.r[n] - vault.r[n - 1]) <= 1.01 * abs(vault.rdot[n - 1]) * h + 1e-12
    assert vault.rdot[n] == pytest.approx(vault.rdot[n - 1], abs=1e-3)
    assert vault.thetadot[n] == pytest.approx(vault.thetadot[n - 1], abs=1e-3)


def test_flight_is_ballistic():
    traj = simulate(0.12, math.radians(25), 0.8, mode="release")  # a non-ideal vault: x' != 0 in flight
    n = traj.n_pole
    t, x, y = traj.t[n - 1 :], traj.x[n - 1 :], traj.y[n - 1 :]
    h = np.diff(t)
    np.testing.assert_allclose(h, h[0], rtol=1e-9)
    assert len(t) > 100
    # x linear, y quadratic with y'' = -eps, against the closed form from the reference release
    out = ref.release_outcomes(0.12, 0.8, math.radians(25))
    dt_ = t - out["tau_f"]
    np.testing.assert_allclose(x, out["x_f"] + out["xdot_f"] * dt_, rtol=0, atol=1e-8)
    np.testing.assert_allclose(y, out["y_f"] + out["ydot_f"] * dt_ - 0.06 * dt_**2, rtol=0, atol=1e-8)
    np.testing.assert_allclose(np.diff(x, 2), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.diff(y, 2) / h[0] ** 2, -0.12, rtol=1e-6)
    np.testing.assert_allclose(traj.xdot[n - 1 :], out["xdot_f"], atol=1e-8)
    np.testing.assert_allclose(np.diff(traj.ydot[n - 1 :]) / h, -0.12, rtol=1e-9)
    assert abs(out["xdot_f"]) > 0.1
    # r, theta in flight are the polar coordinates of (x, y)
    np.testing.assert_allclose(traj.r[n:] * np.cos(traj.theta[n:]), traj.x[n:], atol=1e-13)
    np.testing.assert_allclose(traj.r[n:] * np.sin(traj.theta[n:]), traj.y[n:], atol=1e-13)


def test_release_mode_with_explicit_end_time(vault, v_ideal):
    traj = simulate(EPS, TH0, v_ideal, t_end=8.0)
    assert traj.t[-1] == pytest.approx(8.0, abs=1e-12)
    assert traj.apex_height == pytest.approx(vault.apex_height, abs=1e-12)
    assert traj.y[-1] < traj.apex_height  # past the apex: falling
    assert traj.ydot[-1] == pytest.approx(-EPS * (8.0 - vault.apex_time), abs=1e-8)


# --- spring mode --------------------------------------------------------------------------------------
def test_spring_mode_default_horizon_is_the_release_time(vault, v_ideal):
    traj = simulate(EPS, TH0, v_ideal, mode="spring")
    tau_ref, s_ref = ref.reference_release(EPS, v_ideal, TH0)
    assert traj.mode == "spring"
    assert traj.t[-1] == traj.release_time
    assert traj.release_time == pytest.approx(tau_ref, abs=1e-8)
    assert traj.n_pole == len(traj.t)
    assert abs(traj.r[-1] - 1.0) < 1e-8
    assert traj.r[:-1].min() < 1.0
    assert traj.release == pytest.approx(vault.release, abs=1e-12)
    assert np.abs(np.array([traj.r[-1], traj.rdot[-1], traj.theta[-1], traj.thetadot[-1]]) - s_ref).max() < 1e-8
    assert np.all(np.diff(traj.t) <= 1e-3 * (1 + 1e-12))


# --- result object and validation ------------------------------------------------------------------
def test_trajectory_is_a_frozen_dataclass_with_json_to_dict(vault):
    assert isinstance(vault, Trajectory)
    with pytest.raises(AttributeError):
        vault.eps = 0.2
    d = vault.to_dict()
    back = json.loads(json.dumps(d))
    assert len(back["t"]) == len(vault.t) and back["mode"] == "release"
    for name in ("r", "rdot", "theta", "thetadot", "x", "y", "xdot", "ydot"):
        assert getattr(vault, name).shape == vault.t.shape
    assert np.all(np.diff(vault.t) > 0)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(eps=0.0), r"`eps` must be > 0, got 0\.0"),
        (dict(eps=-1.0), r"`eps` must be > 0, got -1\.0"),
        (dict(eps=math.nan), r"`eps` must be finite, got nan"),
        (dict(eps=math.inf), r"`eps` must be finite, got inf"),
        (dict(theta0=0.0), r"`theta0` must be in \(0, pi/2\) rad, got 0\.0"),
        (dict(theta0=2.0), r"`theta0` must be in \(0, pi/2\) rad, got 2\.0"),
        (dict(vartheta0=0.0), r"`vartheta0` must be > 0, got 0\.0"),
        (dict(vartheta0=-0.43), r"`vartheta0` must be > 0, got -0\.43"),
        (dict(dt=0.0), r"`dt` must be > 0, got 0\.0"),
        (dict(dt=-0.01), r"`dt` must be > 0, got -0\.01"),
        (dict(mode="spring", t_end=1.0, dt=1.0), r"`dt` must be <= 0\.1 .*, got 1\.0"),
        (dict(dt=40.0), r"`dt` must be smaller than the horizon 30, got 40\.0"),
        (dict(t_end=-2.0), r"`t_end` must be > 0, got -2\.0"),
        (dict(mode="flight"), r"`mode` must be one of 'release', 'spring', got 'flight'"),
    ],
)
def test_bad_input_raises_value_error(kwargs, match):
    args = dict(eps=EPS, theta0=TH0, vartheta0=0.432) | kwargs
    with pytest.raises(ValueError, match=match):
        simulate(**args)


def test_bad_input_without_vartheta0_is_still_named():
    with pytest.raises(ValueError, match=r"`eps` must be > 0, got -0\.1"):
        simulate(-0.1, TH0)
    with pytest.raises(ValueError, match=r"`theta0` must be in \(0, pi/2\) rad, got 0\.0"):
        simulate(EPS, 0.0)


@pytest.mark.parametrize("mode", ["release", "spring"])
def test_no_release_before_t_max_raises(mode):
    with pytest.raises(
        polevault.IntegrationError, match=r"never released.*tau = 1\b.*vartheta0=0\.432.*longer horizon \(`t_max`\)"
    ):
        simulate(EPS, TH0, 0.432, mode=mode, t_max=1.0)


@pytest.mark.parametrize("mode, t_end", [("release", None), ("spring", 5.0)])
def test_collapsing_spring_raises(mode, t_end):
    with pytest.raises(polevault.IntegrationError, match=r"spring collapsed"):
        simulate(0.9, math.pi / 2 - 1e-6, 1e-4, mode=mode, t_end=t_end)  # r swings to 1 - 2 eps < 0


# --- spring_outputs: the nominal trajectory on an output grid -------------------------------------------
def test_spring_outputs_match_scipy_and_are_the_nominal_of_the_stochastic_methods(v_ideal):
    from polevault import perturbation
    from polevault.model.trajectory import spring_outputs

    t = np.linspace(0.0, 3.3, 34)
    out = spring_outputs(t, eps=EPS, theta0=TH0, vartheta0=v_ideal, dt=1e-3)
    assert set(out) == {"t", "x", "y", "xdot", "ydot"}
    want = ref.cartesian(ref.reference_state(EPS, v_ideal, TH0, t))
    for i, name in enumerate(("x", "y", "xdot", "ydot")):
        np.testing.assert_allclose(out[name], want[:, i], rtol=0, atol=1e-10, err_msg=name)
    # PM1's mean is the nominal trajectory on the same output-aligned steps: equal to rounding
    pm1 = perturbation(0.05, order=1, eps=EPS, theta0=TH0, vartheta0=v_ideal, t=t, dt=1e-3)
    np.testing.assert_allclose(out["y"], pm1.mean_y, rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize(
    "t, message",
    [
        ([1.0, 0.5], "`t` must be strictly increasing"),
        ([-1.0, 0.5], "`t` must be non-negative"),
        ([[0.0, 1.0]], "`t` must be a non-empty 1-D sequence"),
        (["a"], "`t` must be a non-empty 1-D sequence of real times, got"),
        ([0.0, float("nan")], "`t` must be finite"),
    ],
)
def test_spring_outputs_validates_the_grid(t, message, v_ideal):
    from polevault.model.trajectory import spring_outputs

    with pytest.raises(ValueError, match=message.replace("[", r"\[")):
        spring_outputs(t, vartheta0=v_ideal)


# --- landing on t_end, bounded storage, the physical domain ----------------------------------------
def test_release_mode_lands_exactly_on_a_t_end_inside_the_pole_phase(v_ideal):
    t_end = 3.0004567  # before the release at 3.323, not on a step of 1e-3
    traj = simulate(EPS, TH0, v_ideal, mode="release", t_end=t_end)
    assert traj.t[-1] == t_end and traj.n_pole == len(traj.t)
    exact = ref.reference_state(EPS, v_ideal, TH0, np.array([t_end]))[0]
    got = np.array([traj.r[-1], traj.rdot[-1], traj.theta[-1], traj.thetadot[-1]])
    assert np.abs(got - exact).max() < 1e-8


@pytest.mark.parametrize("t_end", [3.6543219, 3.3229671154794, 4.4])
def test_release_mode_lands_exactly_on_a_t_end_in_flight_with_the_closed_form(v_ideal, t_end):
    traj = simulate(EPS, TH0, v_ideal, mode="release", t_end=t_end)
    assert traj.t[-1] == t_end
    rel = ref.release_outcomes(EPS, v_ideal, TH0)
    s = t_end - rel["tau_f"]
    assert s > 0
    assert traj.x[-1] == pytest.approx(rel["x_f"] + rel["xdot_f"] * s, abs=1e-8)
    assert traj.y[-1] == pytest.approx(rel["y_f"] + rel["ydot_f"] * s - 0.5 * EPS * s**2, abs=1e-8)


@pytest.mark.parametrize("kwargs", [dict(mode="spring", t_end=1e9), dict(mode="release", t_end=1e9)])
def test_a_trajectory_that_cannot_fit_memory_is_refused_with_its_size(v_ideal, kwargs):
    with pytest.raises(ValueError, match=r"would need [0-9.]+ [TP]iB of memory, more than the"):
        simulate(EPS, TH0, v_ideal, **kwargs)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(eps=1e-12), r"`eps` must be in \[0.001, 1\), got 1e-12"),
        (dict(eps=1.0), r"`eps` must be in \[0.001, 1\), got 1.0"),
        (dict(dt=1e-9), r"`dt` must be >= 1e-06"),
        (dict(eps=True), r"`eps` must be a real number, got True"),
        (dict(vartheta0=1j), r"`vartheta0` must be a real number, got 1j"),
        (dict(t_end=np.float64(-1.0)), r"`t_end` must be > 0, got -1.0$"),
        (dict(t_max=False), r"`t_max` must be a real number, got False"),
        (dict(mode=None), r"`mode` must be one of 'release', 'spring', got None"),
    ],
)
def test_hostile_input_is_named(kwargs, match):
    args = dict(eps=EPS, theta0=TH0, vartheta0=0.432) | kwargs
    with pytest.raises(ValueError, match=match):
        simulate(**args)


def test_trajectory_arrays_are_read_only(vault):
    for name in ("t", "r", "x", "ydot"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(vault, name)[0] = 0.0


@pytest.mark.parametrize(
    "t_end, dt, t0", [(30.0, 1e-3, 0.0), (6.37, 0.02, 3.32), (1.0, 1.0 / 3, 0.0), (1e-9, 1e-3, 0.0)]
)
def test_uniform_segments_are_the_uniform_times_piece_by_piece(t_end, dt, t0):
    from polevault.model import integrate, march

    whole = integrate.uniform_times(t_end, dt, t0)
    for size in (1, 7, 1 << 14):
        pieces = list(march.uniform_segments(t_end, dt, t0, size))
        assert np.array_equal(np.concatenate([pieces[0]] + [p[1:] for p in pieces[1:]]), whole)
        assert max(len(p) for p in pieces) <= size + 1
    for count in (1, len(whole) // 2, len(whole)):
        assert np.array_equal(march.uniform_head(t_end, dt, count, t0), whole[:count])


@pytest.mark.parametrize(
    "t, dt, t_max",
    [
        ([0.0, 0.5, 1.25, 2.0], 1e-3, None),
        (np.linspace(0, 4.4, 101), 1e-3, 30.0),
        ([0.3], 0.1, 30.0),
        ([1e-9], 1e-3, None),
        ([0.0], 1e-3, 30.0),
        ([0.0, 1.0, 1.0 + 1e-12, 7.0], 1e-3, None),
    ],
)
def test_aligned_grid_pieces_are_the_step_grid(t, dt, t_max):
    from polevault.model import integrate, march

    times, index = integrate.grid_times(np.asarray(t, dtype=float), dt)
    if t_max is not None and times[-1] < t_max:
        times = np.concatenate([times, integrate.uniform_times(t_max, dt, times[-1])[1:]])
    grid = march.AlignedGrid(np.asarray(t, dtype=float), dt, t_max)
    assert np.array_equal(grid.index, index) and grid.count == len(times) - 1
    for size in (7, 1 << 14):
        pieces = list(grid.pieces(size))
        assert np.array_equal(np.concatenate([pieces[0]] + [p[1:] for p in pieces[1:]]), times)


def test_march_in_segments_is_bit_identical_to_one_run(v_ideal):
    from polevault.model import integrate, kernels, march, rk4

    p = np.array([EPS, v_ideal, TH0])
    z0 = np.empty(kernels.N_SENS1)
    kernels.initial_sens1(p, z0)
    times = integrate.uniform_times(30.0, 1e-3)
    states = np.empty((len(times), len(z0)))
    event = np.empty(len(z0))
    status, count, tau = integrate.run(rk4.SENS1, z0, p, times, True, True, states, event)
    keep = np.array([0, 1, 999, 1000, 2047, count - 1])
    got = march.march(rk4.SENS1, z0, p, march.slices(times, 1000), True, keep=keep)
    assert got[:3] == (status, count, tau) and np.array_equal(got[3], event)
    assert np.array_equal(got[4], states[keep])


@pytest.mark.parametrize("mode", ["spring", "release"])
def test_a_t_end_shorter_than_the_default_step_is_one_short_step_not_blamed_on_dt(v_ideal, mode):
    traj = simulate(EPS, TH0, v_ideal, mode=mode, t_end=1e-6)
    assert traj.t.tolist() == [0.0, 1e-6]
    exact = ref.reference_state(EPS, v_ideal, TH0, np.array([1e-6]))[0]
    assert np.abs(np.array([traj.r[-1], traj.rdot[-1], traj.theta[-1], traj.thetadot[-1]]) - exact).max() < 1e-12


@pytest.mark.parametrize("mode", ["release", "spring"])
def test_a_long_horizon_costs_no_memory_once_released(mode, peak_memory):
    """The release is at tau 3.3: t_max = 3000 (3e6 steps, about 120 MB for the whole horizon) keeps only
    what the trajectory needs, and gives the t_max = 30 trajectory."""
    short = simulate(0.1, math.pi / 6, 0.432, mode=mode)
    long, peak = peak_memory(lambda: simulate(0.1, math.pi / 6, 0.432, mode=mode, t_max=3000.0))
    assert peak < 8e6, peak
    assert long.release_time == pytest.approx(short.release_time, abs=1e-12)
    assert long.t.shape == short.t.shape and long.n_pole == short.n_pole
    assert np.allclose(long.y, short.y, rtol=0, atol=1e-12)
