"""Drivers: time grids, status codes, stored states, and failures turned into IntegrationError."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import polevault
from polevault.model import integrate, kernels, march, rk4

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

EPS, V0, TH0 = 0.1, 0.4317938021807541, math.pi / 6
P = np.array([EPS, V0, TH0])
#: a vault that drops straight onto the pivot: pole vertical, heavy mass (eps > 1), no run-up
COLLAPSE_P = np.array([3.0, 1e-4, math.pi / 2 - 1e-6])


def _s0(p=P):
    s = np.empty(4)
    kernels.initial_state(p, s)
    return s


def _run(p=P, t_end=30.0, dt=1e-3, release=True, locate=True, store=True):
    times = integrate.uniform_times(t_end, dt)
    states = np.empty((len(times) if store else 0, 4))
    event = np.full(4, np.nan)
    status, count, tau = integrate.run(rk4.STATE, _s0(p), p, times, release, locate, states, event)
    return times, states, event, status, count, tau


# --- time grids ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("t_end, dt, t0", [(1.0, 0.3, 0.0), (3.0, 1e-3, 0.0), (6.37, 0.02, 3.32), (1.0, 1.0 / 3, 0.0)])
def test_uniform_times_land_on_the_end_with_steps_no_longer_than_dt(t_end, dt, t0):
    t = integrate.uniform_times(t_end, dt, t0)
    assert t[0] == t0 and t[-1] == t_end
    h = np.diff(t)
    assert np.all(h > 0) and np.all(h <= dt * (1 + 1e-12))
    np.testing.assert_allclose(h, h[0], rtol=1e-9)
    # the largest such step: one step fewer would be longer than dt
    assert len(h) == 1 or (t_end - t0) / (len(h) - 1) > dt


def test_uniform_times_steps_of_exact_quarter():
    np.testing.assert_allclose(integrate.uniform_times(1.0, 0.3), [0, 0.25, 0.5, 0.75, 1.0], atol=1e-15)


def test_grid_times_pass_through_every_output_time():
    t_out = np.array([0.5, 0.5, 1.234, 2.0, 3.3])
    times, index = integrate.grid_times(t_out, 0.1)
    np.testing.assert_array_equal(times[index], t_out)
    assert times[0] == 0.0
    h = np.diff(times)
    assert np.all(h > 0) and np.all(h <= 0.1 * (1 + 1e-12))
    assert index[0] == index[1]  # a repeated output time maps to the same step


# --- statuses ---------------------------------------------------------------------------------------
def test_spring_mode_reaches_the_horizon_and_stores_every_state():
    times, states, event, status, count, tau = _run(t_end=5.0, release=False)
    assert status == integrate.OK
    assert count == len(times) and tau == 5.0
    np.testing.assert_array_equal(states[-1], event)
    np.testing.assert_array_equal(states[0], _s0())
    exact = ref.reference_state(EPS, V0, TH0, times[::500])
    np.testing.assert_allclose(states[::500], exact, rtol=0, atol=1e-10)
    assert states[:, 0].min() < 1.0 and states[:, 0].max() > 1.0  # passes the release: no stop


def test_release_mode_stops_inside_the_step_of_the_crossing():
    times, states, event, status, count, tau = _run()
    assert status == integrate.RELEASED
    assert times[count - 1] < tau <= times[count]
    assert states[count - 1, 0] < 1.0  # last stored state is before the release
    assert abs(event[0] - 1.0) < 1e-13
    tau_ref, s_ref = ref.reference_release(EPS, V0, TH0)
    assert abs(tau - tau_ref) < 1e-10
    np.testing.assert_allclose(event, s_ref, rtol=0, atol=1e-10)


def test_unlocated_release_is_the_first_grid_time_past_the_crossing():
    times, states, event, status, count, tau = _run(dt=0.02, locate=False)
    assert status == integrate.RELEASED
    assert tau == times[count]
    assert event[0] >= 1.0 and states[count - 1, 0] < 1.0
    tau_ref, _ = ref.reference_release(EPS, V0, TH0)
    assert 0 < tau - tau_ref <= 0.02


def test_no_storage_gives_the_same_event():
    *_, event_a, status_a, count_a, tau_a = _run(store=True)
    *_, event_b, status_b, count_b, tau_b = _run(store=False)
    assert (status_a, count_a, tau_a) == (status_b, count_b, tau_b)
    np.testing.assert_array_equal(event_a, event_b)


def test_short_horizon_reports_no_release():
    times, states, event, status, count, tau = _run(t_end=2.0)
    assert status == integrate.NO_RELEASE
    assert count == len(times) and tau == 2.0
    assert np.all(np.isfinite(event))


def test_collapse_is_reported_with_its_time():
    times, states, event, status, count, tau = _run(p=COLLAPSE_P)
    assert status == integrate.COLLAPSE
    assert event[0] < integrate.R_MIN
    # on the vertical pole r'' = 1 - r - eps: r = 1 - eps (1 - cos t) reaches 0 at arccos(1 - 1/eps)
    assert tau == pytest.approx(math.acos(1 - 1 / COLLAPSE_P[0]), abs=5e-3)


def test_non_finite_state_is_reported():
    times = integrate.uniform_times(1.0, 0.1)
    z0 = _s0()
    z0[3] = np.nan
    event = np.empty(4)
    status, count, tau = integrate.run(rk4.STATE, z0, P, times, True, True, np.empty((0, 4)), event)
    assert status == integrate.NONFINITE
    assert count == 1 and tau == times[1]


# --- statuses into exceptions -----------------------------------------------------------------------
@pytest.mark.parametrize("status", [integrate.OK, integrate.RELEASED])
def test_success_statuses_do_not_raise(status):
    assert integrate.raise_for_status(status, 1.0, "here") is None


@pytest.mark.parametrize(
    "status, words",
    [
        (
            integrate.NO_RELEASE,
            r"never released.*by tau = 2\.5, the end of the horizon.*eps=0\.1.*too slow or too fast",
        ),
        (integrate.COLLAPSE, r"collapsed.*tau = 2\.5.*eps=0\.1"),
        (integrate.NONFINITE, r"non-finite.*tau = 2\.5.*eps=0\.1"),
    ],
)
def test_failure_statuses_raise_integration_error_that_says_so(status, words):
    with pytest.raises(polevault.IntegrationError, match=words) as info:
        integrate.raise_for_status(status, 2.5, "eps=0.1")
    assert info.value.status == status
    assert isinstance(info.value, RuntimeError)


def test_status_names_cover_every_status():
    assert set(integrate.STATUS_NAMES) == {
        integrate.OK,
        integrate.RELEASED,
        integrate.NO_RELEASE,
        integrate.COLLAPSE,
        integrate.NONFINITE,
        integrate.NO_PEAK,
    }


def test_the_no_release_hint_names_the_callers_horizon_option():
    with pytest.raises(polevault.IntegrationError, match=r"a longer horizon \(`t_max`\) helps"):
        integrate.raise_for_status(integrate.NO_RELEASE, 2.5, "eps=0.1", horizon="t_max")


@pytest.mark.parametrize("size", [1, 7, 1000, 3322, 3323, 4096, 10**6])
def test_marching_in_segments_to_the_release_equals_one_run(size):
    """Marching in segments (any size, the release at a segment's first or last step included) is the
    same computation as one run over the whole grid: same times, release time, event and kept states."""
    p = np.array([0.1, 0.432, math.pi / 6])
    s0 = np.empty(4)
    kernels.initial_state(p, s0)
    times = integrate.uniform_times(30.0, 1e-3)
    pieces = list(march.uniform_segments(30.0, 1e-3, size=size))
    assert np.array_equal(np.concatenate([pieces[0]] + [q[1:] for q in pieces[1:]]), times)
    states, event = np.empty((len(times), 4)), np.empty(4)
    status, count, tau = integrate.run(rk4.STATE, s0, p, times, True, True, states, event)
    status2, count2, tau2, got, kept_s = march.march(rk4.STATE, s0, p, iter(pieces), True, keep=np.arange(count))
    assert (status2, count2, tau2) == (status, count, tau) and np.array_equal(got, event)
    assert np.array_equal(kept_s, states[:count])
