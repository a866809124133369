"""RK4: the tableau, one step against a hand-written step, fourth-order convergence, event location."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from polevault.model import integrate, kernels, rk4

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

EPS, V0, TH0 = 0.1, 0.4317938021807541, math.pi / 6
P = np.array([EPS, V0, TH0])


def _s0(p=P):
    s = np.empty(4)
    kernels.initial_state(p, s)
    return s


def _observed_orders(errors):
    errors = np.asarray(errors)
    return np.log2(errors[:-1] / errors[1:])


# --- the method is data ------------------------------------------------------------------------------
def test_tableau_satisfies_the_fourth_order_conditions():
    c = np.array(rk4.RK4_C)
    a = np.zeros((4, 4))
    for i, row in enumerate(rk4.RK4_A):  # explicit: row i holds a[i, :i]
        assert len(row) == i
        a[i, :i] = row
    b = np.array(rk4.RK4_B)
    np.testing.assert_allclose(a.sum(axis=1), c, atol=1e-15)  # row-sum condition
    conditions = {  # Butcher's eight order conditions up to order 4
        "b.1": (b.sum(), 1.0),
        "b.c": (b @ c, 1 / 2),
        "b.c^2": (b @ c**2, 1 / 3),
        "b.Ac": (b @ a @ c, 1 / 6),
        "b.c^3": (b @ c**3, 1 / 4),
        "b.(c*Ac)": (b @ (c * (a @ c)), 1 / 8),
        "b.Ac^2": (b @ a @ c**2, 1 / 12),
        "b.AAc": (b @ a @ a @ c, 1 / 24),
    }
    for name, (got, want) in conditions.items():
        assert got == pytest.approx(want, abs=1e-15), name
    assert rk4.ORDER == 4


def test_one_step_matches_a_hand_written_rk4_step_of_the_reference_rhs():
    h = 0.05
    z = _s0()
    out = np.empty(4)
    rk4.step(rk4.STATE, h, z, P, out)

    def f(s):
        return ref.rhs(0.0, s, EPS)

    k1 = f(z)
    k2 = f(z + h / 2 * k1)
    k3 = f(z + h / 2 * k2)
    k4 = f(z + h * k3)
    expected = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-15)
    assert not np.allclose(out, z)  # the step moved


@pytest.mark.parametrize("system, n", [(rk4.SENS1, kernels.N_SENS1), (rk4.SENS2, kernels.N_SENS2)])
def test_augmented_step_carries_the_same_state(system, n):
    """The first four slots of an augmented step are the plain state step."""
    z = np.zeros(n)
    z[:4] = _s0()
    z[4:] = np.linspace(-1, 1, n - 4)
    out, plain = np.empty(n), np.empty(4)
    rk4.step(system, 0.03, z, P, out)
    rk4.step(rk4.STATE, 0.03, z[:4].copy(), P, plain)
    np.testing.assert_allclose(out[:4], plain, rtol=0, atol=1e-14)


# --- fourth-order convergence -------------------------------------------------------------------------
DTS = (0.04, 0.02, 0.01, 0.005)
T_END = 3.0


def _state_at(t_end, dt):
    times = integrate.uniform_times(t_end, dt)
    event = np.empty(4)
    status, count, tau = integrate.run(rk4.STATE, _s0(), P, times, False, True, np.empty((0, 4)), event)
    assert status == integrate.OK and count == len(times) and tau == t_end
    return event


def test_state_converges_at_fourth_order_against_scipy():
    exact = ref.reference_state(EPS, V0, TH0, [T_END])[0]
    errors = [np.abs(_state_at(T_END, dt) - exact).max() for dt in DTS]
    orders = _observed_orders(errors)
    assert np.all((orders > 3.7) & (orders < 4.3)), (errors, orders)


def test_state_converges_at_fourth_order_richardson():
    """Self-convergence: |y_h - y_h/2| / |y_h/2 - y_h/4| = 2^4, with no reference at all."""
    sols = [_state_at(T_END, dt) for dt in DTS + (DTS[-1] / 2,)]
    diffs = [np.abs(a - b).max() for a, b in zip(sols[:-1], sols[1:])]
    orders = _observed_orders(diffs)
    assert np.all((orders > 3.7) & (orders < 4.3)), (diffs, orders)
    # Richardson extrapolation of a coarse pair (dt = 0.04, 0.02) lands far closer to SciPy than
    # either solution (finer pairs would hit the reference's own ~1e-12 accuracy)
    exact = ref.reference_state(EPS, V0, TH0, [T_END])[0]
    richardson = sols[1] + (sols[1] - sols[0]) / 15.0
    assert np.abs(richardson - exact).max() < 0.1 * np.abs(sols[1] - exact).max()


def _located_release(dt, p=P):
    times = integrate.uniform_times(30.0, dt)
    event = np.empty(4)
    status, count, tau = integrate.run(rk4.STATE, _s0(p), p, times, True, True, np.empty((0, 4)), event)
    assert status == integrate.RELEASED
    return tau, event


def test_release_time_converges_at_fourth_order():
    tau_ref, _ = ref.reference_release(EPS, V0, TH0)
    errors = [abs(_located_release(dt)[0] - tau_ref) for dt in DTS]
    orders = _observed_orders(errors)
    assert np.all((orders > 3.7) & (orders < 4.3)), (errors, orders)


def test_release_time_richardson_ratios():
    taus = [_located_release(dt)[0] for dt in DTS + (DTS[-1] / 2,)]
    diffs = np.abs(np.diff(taus))
    orders = _observed_orders(diffs)
    assert np.all((orders > 3.7) & (orders < 4.3)), (taus, orders)


def test_first_step_past_the_crossing_is_only_first_order():
    """The coarse convention (no location) stops at the first step time past the crossing: late by more
    than nothing and at most one step (an error of order dt), which is why it must not be used."""
    tau_ref, _ = ref.reference_release(EPS, V0, TH0)
    errors = []
    for dt in DTS:
        times = integrate.uniform_times(30.0, dt)
        status, _, tau = integrate.run(rk4.STATE, _s0(), P, times, True, False, np.empty((0, 4)), np.empty(4))
        assert status == integrate.RELEASED
        assert 0 < tau - tau_ref <= dt, (dt, tau - tau_ref)
        assert tau in times  # a step time, not a located point
        errors.append(tau - tau_ref)
    assert min(errors) > 100 * abs(_located_release(DTS[-1])[0] - tau_ref)


# --- event location ---------------------------------------------------------------------------------
@pytest.mark.parametrize("dt", [0.1, 0.02, 1e-3])
@pytest.mark.parametrize(
    "p",
    [P, np.array([0.05, 0.55, math.radians(20)]), np.array([0.2, 0.34, math.radians(45)])],
    ids=["paper", "low-eps", "high-eps"],
)
def test_located_release_is_on_r_equals_one(dt, p):
    tau, event = _located_release(dt, p)
    assert abs(event[0] - 1.0) < 1e-13
    assert event[1] > 0  # extending through r = 1
    assert tau > 0


def test_locate_release_returns_the_partial_step_that_lands_on_r_equals_one():
    times = integrate.uniform_times(30.0, 0.05)
    states = np.empty((len(times), 4))
    status, count, _ = integrate.run(rk4.STATE, _s0(), P, times, True, False, states, np.empty(4))
    assert status == integrate.RELEASED
    z0 = states[count - 1]
    h = times[count] - times[count - 1]
    z1 = np.empty(4)
    rk4.step(rk4.STATE, h, z0, P, z1)
    assert z0[0] < 1.0 <= z1[0]
    out = np.empty(4)
    hs = rk4.locate_release(rk4.STATE, h, z0, z1, P, out)
    assert 0.0 < hs < h
    again = np.empty(4)
    rk4.step(rk4.STATE, hs, z0, P, again)
    np.testing.assert_array_equal(out, again)  # the event state is an RK4 step of the partial length
    assert abs(out[0] - 1.0) < 1e-13


def test_located_release_on_augmented_system():
    z0 = np.empty(kernels.N_SENS1)
    kernels.initial_sens1(P, z0)
    times = integrate.uniform_times(30.0, 0.01)
    event = np.empty(kernels.N_SENS1)
    status, _, tau = integrate.run(rk4.SENS1, z0, P, times, True, True, np.empty((0, kernels.N_SENS1)), event)
    assert status == integrate.RELEASED
    assert abs(event[0] - 1.0) < 1e-13
    tau_state, _ = _located_release(0.01)
    assert tau == pytest.approx(tau_state, abs=1e-13)


@pytest.mark.parametrize("h", [1.0, 0.37])
def test_hermite_crossing_is_exact_for_a_cubic(h):
    # r(s) = 0.8 + 0.1 s + 0.3 s^2 on s in [0, 1] crosses 1 at s = 2/3; r' = dr/dt = (dr/ds) / h
    r0, r1 = 0.8, 1.2
    v0, v1 = 0.1 / h, 0.7 / h
    assert rk4.hermite_crossing(r0, v0, r1, v1, h) == pytest.approx(2 / 3, abs=1e-12)
    # a genuine cubic: r(s) = 0.5 + s^3 crosses at s = 0.5^(1/3)
    assert rk4.hermite_crossing(0.5, 0.0, 1.5, 3.0 / h, h) == pytest.approx(0.5 ** (1 / 3), abs=1e-12)
