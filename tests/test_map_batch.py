"""The batched takeoff-map continuation (polevault.maps.continuation) and the batched spring peak
(polevault.maps.spring_peaks): every point equals solve_takeoff's in every field, the gate that keeps it so,
the Lagrange prediction, and the peak kernel against the polar one and SciPy."""

from __future__ import annotations

import math

import numpy as np
import pytest
import reference as ref

import polevault
from polevault.maps import continuation as map_batch
from polevault.maps import point_search, spring_peaks
from polevault.maps import takeoff_map as tm
from polevault.model import march
from polevault.model.takeoff import T_MAX, solve_takeoff

#: soft poles at low plant angles: the lifted form's RK4 error reaches 1e-10 here, so the gate must act
SOFT_EPS = np.linspace(0.1, 0.3, 6)
SOFT_THETA0 = np.radians(np.linspace(10.0, 20.0, 6))
FIELDS = {
    "vartheta0": "vartheta0",
    "release_time": "release_time",
    "apex_height": "apex_height",
    "spring_peak_height": "spring_peak_height",
    "spring_peak_time": "spring_peak_time",
}


def _worst_difference(tmap) -> float:
    """Largest difference, over the solved points and every field, from solve_takeoff started at the
    map's root (continuation follows a root; with that start solve_takeoff returns the same one)."""
    worst, solved = 0.0, 0
    for i, e in enumerate(tmap.eps):
        for j, th in enumerate(tmap.theta0):
            if tmap.status[i, j] != 0:
                continue
            got = solve_takeoff(float(e), float(th), start=float(tmap.vartheta0[i, j]))
            solved += 1
            for mine, theirs in FIELDS.items():
                worst = max(worst, abs(float(getattr(tmap, mine)[i, j]) - getattr(got, theirs)))
    assert solved >= 30
    return worst


def test_continuation_equals_solve_takeoff_in_every_field():
    tmap = polevault.takeoff_map(SOFT_EPS, SOFT_THETA0, search="continuation")
    assert _worst_difference(tmap) <= 1e-10


def test_the_gate_is_what_keeps_the_soft_corner_equal(monkeypatch):
    """Without the gate the batch keeps its own (lifted-form) numbers there, which differ from
    solve_takeoff's by more than 1e-10: the grid above exercises the gate."""
    monkeypatch.setattr(map_batch, "GATE", math.inf)
    tmap = polevault.takeoff_map(SOFT_EPS, SOFT_THETA0, search="continuation")
    assert _worst_difference(tmap) > 1e-10


def test_continuation_statuses_are_the_full_searchs_where_it_has_no_takeoff():
    eps, theta0 = np.linspace(0.02, 0.5, 6), np.radians(np.linspace(10.0, 80.0, 5))
    cont = polevault.takeoff_map(eps, theta0, search="continuation")
    scan = polevault.takeoff_map(eps, theta0, search="scan")
    none = scan.status != 0
    none &= scan.status != tm.MapStatus.AMBIGUOUS  # continuation follows one of several roots
    assert none.any()
    assert np.array_equal(cont.status[none], scan.status[none])


def test_default_search_is_the_fast_continuation():
    tmap = polevault.takeoff_map([0.1, 0.11], [0.5, 0.52, 0.54])
    assert not tmap.scanned[:, 1:].any()  # only the first column runs a search


def test_prediction_is_exact_for_a_cubic_on_an_uneven_axis():
    x = np.array([0.1, 0.13, 0.18, 0.2, 0.26, 0.3])
    u = np.stack([2 + x - 3 * x**2 + 5 * x**3, 1 - x**3])  # two rows
    ok = np.ones_like(u, dtype=bool)
    got = map_batch.predict(x, u, ok, np.full(2, np.nan), 5)
    assert got == pytest.approx(u[:, 5], abs=1e-13)


def test_prediction_uses_the_solved_run_the_slope_or_nothing():
    x = np.linspace(0.0, 0.4, 5)
    u = np.stack([1 + 2 * x, 1 + 2 * x, 1 + 2 * x])
    ok = np.ones_like(u, dtype=bool)
    ok[1, 2] = False  # row 1: only column 3 solved in a row before column 4
    ok[2, 3] = False  # row 2: the previous column unsolved
    slope = np.array([np.nan, 2.0, np.nan])
    got = map_batch.predict(x, u, ok, slope, 4)
    assert got[0] == pytest.approx(u[0, 4], abs=1e-13)  # the line through four points
    assert got[1] == pytest.approx(u[1, 4], abs=1e-13)  # one point and its slope
    assert math.isnan(got[2])


def _steps(dt: float = 1e-3, t_max: float = T_MAX):
    n = march.uniform_count(t_max, dt)
    return n, t_max / n, t_max


def test_batched_peaks_decide_as_the_polar_kernel_and_agree_where_rk4_is_accurate():
    """Random vaults (some collapse, some never turn): found where the polar kernel finds the peak, and
    the same peak wherever the lifted form's Richardson estimate is small."""
    rng = np.random.default_rng(11)
    n = 300
    params = np.stack([rng.uniform(0.01, 0.9, n), rng.uniform(0.05, 2.5, n), rng.uniform(0.05, 1.5, n)], axis=1)
    t, y, found = spring_peaks.spring_peaks(params, 1e-3, T_MAX)
    t2, y2, _ = spring_peaks.spring_peaks(params, 2e-3, T_MAX)
    close = 0
    for k, p in enumerate(params):
        ok, tp, yp = point_search._spring_peak(*p, *_steps())
        if not ok:
            continue
        assert found[k], p
        if max(abs(t2[k] - t[k]), abs(y2[k] - y[k])) / 15 <= map_batch.GATE:
            assert abs(t[k] - tp) <= 1e-10 and abs(y[k] - yp) <= 1e-10, p
            close += 1
    assert close >= 100


def test_batched_peaks_against_scipy():
    rng = np.random.default_rng(5)
    n = 40
    params = np.stack([rng.uniform(0.03, 0.3, n), rng.uniform(0.2, 0.9, n), rng.uniform(0.2, 1.0, n)], axis=1)
    t, y, found = spring_peaks.spring_peaks(params, 1e-3, T_MAX)
    assert found.all()
    for k, p in enumerate(params):
        t_ref, y_ref = ref.reference_spring_peak(*p)
        assert abs(t[k] - t_ref) <= 1e-6 and abs(y[k] - y_ref) <= 1e-8, p


def test_batched_peaks_keep_the_no_peak_rule_of_the_segment():
    """A failure later in the segment where y' turns fails the peak unless the energy rules it out, and
    no turn within t_max is no peak: as takeoff.spring_peak."""
    params = np.array([[0.6, 0.2, 0.2], [0.3, 0.9, 1.2], [0.1, 0.4317938021807958, math.pi / 6]])
    _, _, found = spring_peaks.spring_peaks(params, 1e-3, 30.0)
    for k, p in enumerate(params):
        ok, _, _ = point_search._spring_peak(*p, *_steps(t_max=30.0))
        assert found[k] == ok
    _, _, short = spring_peaks.spring_peaks(params[2:], 1e-3, 0.5)
    assert not short[0]


def test_scan_ahead_is_the_polar_scan_of_the_range():
    """The batched scan gives the values the polar full search computes at its scan points: the same
    failures, x'_f to RK4's form difference, dx'_f/du (a central difference there, exact here) closely."""
    from polevault.model import takeoff

    grid = takeoff._scan_grid("vartheta0")
    batch = map_batch.ReleaseBatch(T_MAX, 1e-3, 1)
    eps = np.array([0.3, 0.05, 0.02])
    theta0 = math.radians(50.0)
    ahead = map_batch.scan_ahead(batch, eps, theta0, grid)
    n, step, t_max = _steps()
    buf, out = np.empty(point_search._SEGMENT + 1), np.empty(point_search._N_OUT)
    for i, e in enumerate(eps):
        for k, u in enumerate(grid):
            status = point_search._release(e, u, theta0, n, step, t_max, buf, out)
            assert ahead[i, 1, k] == (0 if status == point_search._RELEASED else status)
            if status == point_search._RELEASED:
                assert abs(ahead[i, 0, k] - out[point_search._XDOT]) <= 1e-10
                assert ahead[i, 2, k] == pytest.approx(out[point_search._DXDOT], rel=1e-6)


def test_narrowed_brackets_hold_the_jump_or_the_root():
    """At (0.09, 60 deg) x'_f changes sign only across a jump of the release map (solve_takeoff says so):
    its bracket narrows to the jump test's width with |x'_f| >= JUMP_MIN at both ends; at the paper's
    point the bracket narrows around the root SciPy finds."""
    from polevault.model import takeoff

    grid = takeoff._scan_grid("vartheta0")
    span = takeoff.SEARCH_RANGE["vartheta0"][1] - takeoff.SEARCH_RANGE["vartheta0"][0]
    batch = map_batch.ReleaseBatch(T_MAX, 1e-3, 1)
    for eps, theta0 in ((0.09, math.radians(60.0)), (0.1, math.pi / 6)):
        ahead = map_batch.scan_ahead(batch, np.array([eps]), theta0, grid)
        narrow = map_batch.narrow_brackets(batch, np.array([eps]), theta0, grid, ahead, span, 1e-12)[0]
        cells = narrow[np.isfinite(narrow[:, 0])]
        assert len(cells) == 1
        lo, f_lo, hi, f_hi, kind = cells[0]
        assert lo < hi and (f_lo > 0) != (f_hi > 0)
        if theta0 > 1.0:
            with pytest.raises(takeoff.NoTakeoff, match="only across discontinuities"):
                solve_takeoff(eps, theta0)
            assert kind == map_batch.JUMP
            assert hi - lo <= takeoff.JUMP_WIDTH * span and min(abs(f_lo), abs(f_hi)) >= takeoff.JUMP_MIN
        else:
            assert kind == map_batch.NEWTON
            assert lo - 1e-9 <= ref.reference_takeoff(eps, theta0) <= hi + 1e-9
            assert hi - lo < 1e-3


@pytest.mark.parametrize("eps, theta0_deg", [(0.3, 11.0), (0.4, 16.0)])
def test_a_root_steeper_than_the_jump_test_is_handed_to_newton(eps, theta0_deg):
    """Here x'_f crosses zero with a slope of 1e3 to 1e5: bisected to the jump test's width it still
    has |x'_f| >= JUMP_MIN at both ends.  The batch must not call it a jump (it did, and the map said
    'no takeoff' where solve_takeoff finds one), and must hand Newton a bracket wide enough for the polar
    search to reach the root as it does from the whole cell."""
    from polevault.model import takeoff

    theta0 = math.radians(theta0_deg)
    root = solve_takeoff(eps, theta0).vartheta0
    grid = takeoff._scan_grid("vartheta0")
    span = takeoff.SEARCH_RANGE["vartheta0"][1] - takeoff.SEARCH_RANGE["vartheta0"][0]
    batch = map_batch.ReleaseBatch(T_MAX, 1e-3, 1)
    ahead = map_batch.scan_ahead(batch, np.array([eps]), theta0, grid)
    narrow = map_batch.narrow_brackets(batch, np.array([eps]), theta0, grid, ahead, span, 1e-12)[0]
    c = int(np.searchsorted(grid, root)) - 1
    lo, _, hi, _, kind = narrow[c]
    assert kind == map_batch.NEWTON
    assert lo <= root <= hi and hi - lo >= map_batch.HANDOFF * takeoff.JUMP_WIDTH * span
