"""The takeoff TPBVP: paper reproduction, quadratic Newton, other unknowns, bad input."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import polevault
from polevault.model import integrate, kernels, rk4, takeoff
from polevault.model.takeoff import release, solve_takeoff, spring_peak

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

EPS, TH0 = 0.1, math.pi / 6
#: the paper's coarse-step values, and the converged release time
PAPER_VARTHETA0, PAPER_TAU_F, PAPER_SPRING_PEAK, CONVERGED_TAU_F = 0.432, 3.337, 1.191, 3.323


@pytest.fixture(scope="module")
def paper():
    return solve_takeoff(EPS, TH0)


@pytest.fixture(scope="module")
def paper_reference():
    v0 = ref.reference_takeoff(EPS, TH0)
    return v0, ref.release_outcomes(EPS, v0, TH0)


# --- paper reproduction -------------------------------------------------------------------------------
def test_paper_vartheta0(paper, paper_reference):
    assert round(paper.vartheta0, 3) == PAPER_VARTHETA0
    assert paper.converged and paper.unknown == "vartheta0"
    assert paper.vartheta0 == pytest.approx(paper_reference[0], abs=1e-9)
    assert abs(paper.release["xdot"]) <= 1e-12


def test_paper_release_time_and_state(paper, paper_reference):
    out = paper_reference[1]
    assert round(paper.release_time, 2) == 3.32
    assert abs(paper.release_time - out["tau_f"]) < 1e-8
    for k in ("x", "y", "ydot"):
        assert paper.release[k] == pytest.approx(out[k + "_f"], abs=1e-8), k


def test_paper_spring_peak_is_the_papers_h(paper):
    """The paper's "h = 1.191" is the peak of y with the mass kept on the spring."""
    t_ref, y_ref = ref.reference_spring_peak(EPS, paper.vartheta0, TH0)
    assert abs(paper.spring_peak_height - PAPER_SPRING_PEAK) < 2e-3
    assert paper.spring_peak_height == pytest.approx(y_ref, abs=1e-8)
    assert paper.spring_peak_time == pytest.approx(t_ref, abs=1e-6)
    assert paper.spring_peak_time == pytest.approx(4.6, abs=0.01)


def test_paper_free_flight_apex(paper, paper_reference):
    v0 = paper.vartheta0
    closed_form = v0**2 / (2 * EPS) + math.sin(TH0)  # eps h = E at an ideal release
    assert round(paper.apex_height, 3) == 1.432
    assert paper.apex_height == pytest.approx(closed_form, abs=1e-8)
    assert paper.apex_height == pytest.approx(paper_reference[1]["apex"], abs=1e-8)
    assert paper.apex_time == pytest.approx(paper.release_time + paper.release["ydot"] / EPS, abs=1e-12)
    # the stored energy is the initial one, which an ideal release turns entirely into height
    assert paper.energy == pytest.approx(v0**2 / 2 + EPS * math.sin(TH0), abs=1e-9)
    assert paper.energy == pytest.approx(EPS * paper.apex_height, abs=1e-9)


def test_paper_tau_f_discrepancy_is_the_coarse_step_convention(paper):
    """dt = 0.02 with "first step past the crossing" gives the paper's 3.337 (to 0.005); locating the
    event inside the step at the same dt is already within 1e-4 of the converged 3.323."""
    p = np.array([EPS, paper.vartheta0, TH0])
    s0 = np.empty(4)
    kernels.initial_state(p, s0)
    times = integrate.uniform_times(30.0, 0.02)
    results = {}
    for locate in (False, True):
        status, _, tau = integrate.run(rk4.STATE, s0, p, times, True, locate, np.empty((0, 4)), np.empty(4))
        assert status == integrate.RELEASED
        results[locate] = tau
    tau_ref = ref.reference_release(EPS, paper.vartheta0, TH0)[0]
    assert round(tau_ref, 3) == CONVERGED_TAU_F
    assert abs(results[False] - PAPER_TAU_F) < 0.005
    assert results[False] == pytest.approx(3.34, abs=1e-9)  # a grid point: 167 steps of 0.02
    assert abs(results[True] - CONVERGED_TAU_F) < 1e-4
    assert abs(results[True] - tau_ref) < 1e-7
    assert abs(results[False] - tau_ref) > 100 * abs(results[True] - tau_ref)
    # the same through the public release(): the coarse convention is an option, not the default
    assert release(p, dt=0.02, locate=False).tau_f == pytest.approx(results[False], abs=1e-12)
    assert release(p, dt=0.02).tau_f == pytest.approx(results[True], abs=1e-12)


def test_release_outcomes_and_gradient_against_the_reference():
    p = (EPS, 0.45, math.radians(35))
    rel = release(p)
    want = ref.release_outcomes(*p)
    for name in kernels.RELEASE_NAMES:
        assert rel.outcomes[name] == pytest.approx(want[name], abs=1e-9), name
    assert rel.gradient.shape == (len(kernels.RELEASE_NAMES), 3)
    # d xdot_f / d vartheta0 by central differences of the reference
    h = 1e-5
    fd = (
        ref.release_outcomes(p[0], p[1] + h, p[2])["xdot_f"] - ref.release_outcomes(p[0], p[1] - h, p[2])["xdot_f"]
    ) / (2 * h)
    assert rel.gradient[kernels.RELEASE_NAMES.index("xdot_f"), 1] == pytest.approx(fd, abs=1e-6)


@pytest.mark.parametrize("p", [(EPS, 0.45, math.radians(35)), (0.08, 0.38, 0.52), (0.15, 0.5, math.radians(30))])
def test_release_state_is_where_and_when_the_reference_releases(p):
    """takeoff.release_state (state only, no sensitivities) against the SciPy reference, and against
    release() of the augmented system (same RK4 and event location)."""
    tau, q = takeoff.release_state(p)
    want = ref.release_outcomes(*p)
    assert tau == pytest.approx(want["tau_f"], abs=1e-9)
    for i, name in enumerate(("x_f", "y_f", "xdot_f", "ydot_f")):
        assert q[i] == pytest.approx(want[name], abs=1e-9), name
    full = release(p)
    assert tau == pytest.approx(full.tau_f, abs=1e-13)
    assert q == pytest.approx([full.outcomes[n] for n in ("x_f", "y_f", "xdot_f", "ydot_f")], abs=1e-13)


@pytest.mark.parametrize("kwargs, match", [({"dt": 0.0}, "dt"), ({"t_max": -1.0}, "t_max")])
def test_release_state_validates(kwargs, match):
    with pytest.raises(ValueError, match=match):
        takeoff.release_state((EPS, 0.45, 0.5), **kwargs)


def test_spring_peak_function_against_reference():
    p = (0.15, 0.5, math.radians(30))
    t, y = spring_peak(p)
    t_ref, y_ref = ref.reference_spring_peak(*p)
    assert t == pytest.approx(t_ref, abs=1e-6) and y == pytest.approx(y_ref, abs=1e-9)


def test_takeoff_to_dict_is_json_serialisable(paper):
    d = paper.to_dict()
    for key in (
        "eps",
        "theta0",
        "vartheta0",
        "release_time",
        "apex_height",
        "spring_peak_height",
        "residuals",
        "iterations",
        "release",
    ):
        assert key in d
    back = json.loads(json.dumps(d, default=float))
    assert back["vartheta0"] == pytest.approx(paper.vartheta0, abs=0)


# --- Newton ---------------------------------------------------------------------------------------------
GRID = [(e, math.radians(t)) for e in np.linspace(0.05, 0.2, 4) for t in np.linspace(20.0, 45.0, 4)]
FLOOR = 1e-13  # residuals below this are rounding, not Newton


def _assert_quadratic(residuals, c=5.0):
    res = np.asarray(residuals)
    assert res[-1] <= 1e-12
    checked = 0
    for k in range(len(res) - 1):
        if res[k + 1] > FLOOR:
            assert res[k + 1] <= c * res[k] ** 2, (k, res)
            checked += 1
    return checked


def test_newton_residuals_fall_quadratically_at_the_paper_case(paper):
    res = paper.residuals
    assert len(res) == paper.iterations
    assert _assert_quadratic(res) >= 1
    # the digits double: each residual is below the square of the previous one (times O(1))
    assert res[1] < 1e-3 * res[0]


@pytest.mark.parametrize("eps, theta0", GRID, ids=[f"eps={e:.2f}-th0={math.degrees(t):.1f}deg" for e, t in GRID])
def test_newton_converges_quadratically_in_at_most_8_iterations(eps, theta0):
    res = solve_takeoff(eps, theta0)
    assert res.converged
    assert res.iterations <= 8
    _assert_quadratic(res.residuals)
    # the solution is a takeoff of the independent reference: x' = 0 at its release
    assert abs(ref.release_outcomes(eps, res.vartheta0, theta0)["xdot_f"]) < 1e-9
    t_ref, y_ref = ref.reference_spring_peak(eps, res.vartheta0, theta0)
    assert res.spring_peak_height == pytest.approx(y_ref, abs=1e-8)
    assert res.spring_peak_time == pytest.approx(t_ref, abs=1e-6)


def test_a_linear_method_would_fail_the_quadratic_check():
    """Guard the guard: a geometric sequence (linear convergence, rate 0.1) is rejected."""
    with pytest.raises(AssertionError):
        _assert_quadratic([1e-2 * 0.1**k for k in range(12)])


@pytest.mark.parametrize("start", [0.06, 1.2, 2.9])
def test_bracketing_safeguard_recovers_from_a_poor_start(paper, start):
    res = solve_takeoff(EPS, TH0, start=start)
    assert res.converged
    assert res.vartheta0 == pytest.approx(paper.vartheta0, abs=1e-10)


def _assert_real_newton(res, answer, value):
    """Newton took steps: it started away from the answer and converged quadratically to it."""
    assert res.converged and res.iterations >= 2
    assert res.residuals[0] > 1e-6  # the first iterate is not the answer
    _assert_quadratic(res.residuals)
    assert value == pytest.approx(answer, abs=1e-9)


@pytest.mark.parametrize("start", [None, 0.2, math.radians(60)])
def test_unknown_theta0_recovers_theta0(paper, start):
    res = solve_takeoff(EPS, unknown="theta0", vartheta0=paper.vartheta0, start=start)
    assert res.unknown == "theta0"
    _assert_real_newton(res, TH0, res.theta0)
    assert res.vartheta0 == paper.vartheta0 and res.eps == EPS


@pytest.mark.parametrize("start", [None, 0.03, 0.25])
def test_unknown_eps_recovers_eps(paper, start):
    res = solve_takeoff(theta0=TH0, unknown="eps", vartheta0=paper.vartheta0, start=start)
    assert res.unknown == "eps"
    _assert_real_newton(res, EPS, res.eps)
    assert res.theta0 == TH0


def test_the_unknowns_own_argument_is_newtons_start(paper):
    """solve_takeoff(theta0=..., unknown="theta0") starts Newton there (as start= would)."""
    a = solve_takeoff(EPS, math.radians(40), unknown="theta0", vartheta0=paper.vartheta0)
    b = solve_takeoff(EPS, unknown="theta0", vartheta0=paper.vartheta0, start=math.radians(40))
    assert a.residuals == b.residuals and a.theta0 == pytest.approx(TH0, abs=1e-9)


@pytest.mark.parametrize("eps, theta0", [(0.07, math.radians(25)), (0.18, math.radians(40))])
def test_other_unknowns_round_trip_off_the_paper_case(eps, theta0):
    v0 = solve_takeoff(eps, theta0).vartheta0
    assert solve_takeoff(eps, unknown="theta0", vartheta0=v0).theta0 == pytest.approx(theta0, abs=1e-9)
    assert solve_takeoff(theta0=theta0, unknown="eps", vartheta0=v0).eps == pytest.approx(eps, abs=1e-9)


# --- bad input --------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(eps=0.0), r"`eps` must be > 0, got 0\.0"),
        (dict(eps=-0.1), r"`eps` must be > 0, got -0\.1"),
        (dict(eps=math.nan), r"`eps` must be finite, got nan"),
        (dict(eps=math.inf), r"`eps` must be finite, got inf"),
        (dict(eps="abc"), r"`eps` must be a real number, got 'abc'"),
        (dict(theta0=0.0), r"`theta0` must be in \(0, pi/2\) rad, got 0\.0"),
        (dict(theta0=math.pi / 2), r"`theta0` must be in \(0, pi/2\) rad, got 1\.57"),
        (dict(theta0=-0.3), r"`theta0` must be in \(0, pi/2\) rad, got -0\.3"),
        (dict(theta0=30.0), r"`theta0` must be in \(0, pi/2\) rad, got 30\.0"),
        (dict(unknown="theta0", vartheta0=0.0), r"`vartheta0` must be > 0, got 0\.0"),
        (dict(unknown="eps", vartheta0=-0.4), r"`vartheta0` must be > 0, got -0\.4"),
        (dict(unknown="theta0"), r"`vartheta0` must be given when solving for 'theta0', got None"),
        (dict(dt=0.0), r"`dt` must be > 0, got 0\.0"),
        (dict(dt=-1e-3), r"`dt` must be > 0, got -0\.001"),
        (dict(dt=30.0), r"`dt` must be smaller than the horizon 30, got 30\.0"),
        (dict(dt=0.6, t_max=0.5), r"`dt` must be smaller than the horizon 0\.5, got 0\.6"),
        (dict(unknown="speed"), r"`unknown` must be one of 'vartheta0', 'theta0', 'eps', got 'speed'"),
        (dict(tol=0.0), r"`tol` must be in \(0, 1e-06\) .*got 0\.0"),
        (dict(tol=1.0), r"`tol` must be in \(0, 1e-06\) .*every scanned point.*got 1\.0"),
        (dict(tol=1e-6), r"`tol` must be in \(0, 1e-06\) .*got 1e-06"),
        (dict(accuracy=0.0), r"`accuracy` must be > 0, got 0\.0"),
        (dict(accuracy=float("nan")), r"`accuracy` must be finite, got nan"),
        (
            dict(start=5.0),
            r"`start` is Newton's start for vartheta0 and must lie in its searched range "
            r"\(0\.05, 3\), got 5\.0",
        ),
        (
            dict(vartheta0=-1.0),
            r"`vartheta0` is Newton's start for vartheta0 and must lie in its searched range "
            r"\(0\.05, 3\), got -1\.0",
        ),
        (dict(vartheta0=7), r"`vartheta0` is Newton's start for vartheta0 .*got 7\b"),
        (
            dict(unknown="eps", vartheta0=0.4, start=0.9),
            r"`start` is Newton's start for eps .*\(0\.005, 0\.6\), got 0\.9",
        ),
    ],
)
def test_bad_input_raises_value_error_naming_parameter_rule_and_value(kwargs, match):
    with pytest.raises(ValueError, match=match):
        solve_takeoff(**kwargs)


def _reference_xdot_signs(eps, theta0s, v0s):
    return {np.sign(ref.release_outcomes(eps, v, t)["xdot_f"]) for t in theta0s for v in v0s}


def test_no_takeoff_for_a_steep_plant_explains_the_range():
    """At theta0 = 80 deg the mass always leaves moving backwards (x' < 0) for vartheta0 in (0.05, 3)."""
    theta0 = math.radians(80)
    lo, hi = takeoff.SEARCH_RANGE["vartheta0"]
    assert _reference_xdot_signs(EPS, [theta0], np.linspace(lo + 1e-3, hi - 1e-3, 15)) == {-1.0}
    with pytest.raises(
        ValueError,
        match=r"no takeoff solution for `vartheta0` in the searched range \(0\.05, 3\)"
        r".*does not change sign",
    ):
        solve_takeoff(EPS, theta0)


@pytest.mark.parametrize("vartheta0, sign", [(0.02, 1.0), (2.9, -1.0)])
def test_no_plant_angle_for_a_run_up_too_slow_or_too_fast(vartheta0, sign):
    """Too slow: the mass falls back (x'_f > 0, away from the pit) at every plant angle; too fast: it
    is still moving forwards (x'_f < 0) at every plant angle.  Either way no theta0 in (5, 85) deg."""
    lo, hi = takeoff.SEARCH_RANGE["theta0"]
    assert _reference_xdot_signs(EPS, np.linspace(lo + 1e-3, hi - 1e-3, 12), [vartheta0]) == {sign}
    with pytest.raises(
        ValueError,
        match=r"no takeoff solution for `theta0` in the searched range "
        r"\(0\.0872665, 1\.48353\)",
    ):
        solve_takeoff(EPS, unknown="theta0", vartheta0=vartheta0)


def test_never_releasing_raises_integration_error_not_nan():
    with pytest.raises(
        polevault.IntegrationError,
        match=r"never released.*by tau = 1, the end of the horizon.*"
        r"longer horizon \(`t_max`\)",
    ) as info:
        release((EPS, 0.432, TH0), t_max=1.0)
    assert info.value.status == integrate.NO_RELEASE
    # the scan meets releases before tau = 1 only at high speeds (x'_f < 0 there): no root, and why
    with pytest.raises(takeoff.NoTakeoff, match=r"does not change sign.*never released.*`t_max`"):
        solve_takeoff(EPS, TH0, t_max=1.0)
    with pytest.raises(polevault.IntegrationError, match=r"never released.*`t_max`.*every scanned vartheta0"):
        solve_takeoff(EPS, TH0, t_max=0.5)


def test_the_no_release_hint_names_no_option_unless_told():
    """raise_for_status is shared by drivers without a horizon option: the default hint names none."""
    with pytest.raises(polevault.IntegrationError) as info:
        integrate.raise_for_status(integrate.NO_RELEASE, 30.0, "eps=0.1")
    assert "t_max" not in str(info.value) and "the end of the horizon" in str(info.value)


def test_collapsing_spring_raises_integration_error():
    p = (3.0, 1e-4, math.pi / 2 - 1e-6)  # heavy mass on a vertical pole, no run-up: falls onto the pivot
    with pytest.raises(polevault.IntegrationError, match=r"spring collapsed \(r < 0\.001\).*eps=3") as info:
        release(p)
    assert info.value.status == integrate.COLLAPSE


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(dt=2.0), r"`dt` must be <= 0\.1 .*got 2\.0"),
        (dict(t_max=float("nan")), r"`t_max` must be finite, got nan"),
        (dict(t_max=-1.0), r"`t_max` must be > 0, got -1\.0"),
        (dict(max_iter=0), r"`max_iter` must be an integer >= 1, got 0"),
        (dict(max_iter=2.5), r"`max_iter` must be an integer >= 1, got 2\.5"),
    ],
)
def test_solver_settings_are_validated(kwargs, match):
    """A coarse dt would 'solve' the takeoff at a wrong speed (dt = 2 gives 0.386): refused."""
    with pytest.raises(ValueError, match=match):
        solve_takeoff(0.1, math.pi / 6, **kwargs)


# --- the spring peak ------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "kwargs",
    [dict(eps=0.13), dict(theta0=math.radians(35)), dict(start=0.4)],
    ids=["eps=0.13", "theta0=35deg", "start=0.4"],
)
def test_spring_peak_is_not_the_start_where_y_prime_rounds_positive(kwargs):
    """y'(0) = 0 analytically; rounded to +2.8e-17 it once made tau = 0 the "peak" (h = 0.5 = sin 30 deg)."""
    res = solve_takeoff(**kwargs)
    t_ref, y_ref = ref.reference_spring_peak(res.eps, res.vartheta0, res.theta0)
    assert res.spring_peak_time == pytest.approx(t_ref, abs=1e-6)
    assert res.spring_peak_height == pytest.approx(y_ref, abs=1e-8)


def test_spring_peak_over_random_inputs_against_the_reference():
    """A few hundred random parameter sets (seeded): the first maximum of y after the start, as SciPy's
    event on y' = 0 (direction -1, the start ignored) finds it, in height and time.  Where RK4 at dt = 1e-3
    is not that accurate (fast, flat vaults) the error must be RK4's: it falls ~16x when dt halves (a
    wrongly detected peak would not move)."""
    rng = np.random.default_rng(20261214)
    n = 200
    eps = rng.uniform(0.01, 0.5, n)
    theta0 = rng.uniform(math.radians(5), math.radians(80), n)
    vartheta0 = rng.uniform(0.05, 1.2, n)
    bad = []
    for p in zip(eps, vartheta0, theta0):
        t_ref, y_ref = ref.reference_spring_peak(*p)
        t, y = spring_peak(p)
        if abs(t - t_ref) <= 1e-6 and abs(y - y_ref) <= 1e-8:
            continue
        t2, y2 = spring_peak(p, dt=5e-4)
        rk4_error = abs(t2 - t_ref) < abs(t - t_ref) / 8 and abs(y2 - y_ref) < abs(y - y_ref) / 8
        if not (rk4_error and abs(y - y_ref) < 1e-6):
            bad.append((p, (t, y), (t_ref, y_ref)))
    assert not bad, f"{len(bad)} of {n} wrong, e.g. {bad[:3]}"


def test_spring_peak_after_newton_from_random_starts():
    """solve_takeoff over random (eps, theta0, start) (the peak detector once depended on the last bits of
    vartheta0, hence on Newton's start): the peak of the solution against the reference."""
    rng = np.random.default_rng(7)
    solved = 0
    for eps, theta0, start in zip(
        rng.uniform(0.03, 0.3, 40), rng.uniform(math.radians(12), math.radians(50), 40), rng.uniform(0.1, 2.9, 40)
    ):
        try:
            res = solve_takeoff(eps, theta0, start=start)
        except takeoff.NoTakeoff:
            continue
        solved += 1
        t_ref, y_ref = ref.reference_spring_peak(eps, res.vartheta0, theta0)
        assert (res.spring_peak_time, res.spring_peak_height) == (
            pytest.approx(t_ref, abs=1e-6),
            pytest.approx(y_ref, abs=1e-8),
        ), (eps, theta0, start)
    assert solved >= 30


@pytest.mark.parametrize("fn", [spring_peak, release, takeoff.release_state], ids=lambda f: f.__name__)
def test_memory_is_bounded_by_a_segment_not_by_t_max(fn, peak_memory):
    """A long horizon costs nothing once the event is found: t_max = 3000 (3e6 steps, 96 MB of states
    for the whole horizon) uses well under 4 MB and gives the t_max = 30 answer."""
    p = (EPS, 0.432, TH0)
    short = fn(p)
    long, peak = peak_memory(lambda: fn(p, t_max=3000.0))
    assert peak < 4e6, peak
    a = short[0] if fn is spring_peak else (short.tau_f if fn is release else short[0])
    b = long[0] if fn is spring_peak else (long.tau_f if fn is release else long[0])
    assert b == pytest.approx(a, abs=1e-12)


# --- the inverse map: non-existence, jumps, several roots -------------------------------------------
def test_a_jump_of_the_release_map_is_reported_as_such():
    """eps = 0.5: x'_f jumps from about +0.66 (vartheta0 0.65) to -0.95 (0.7) where the release switches
    branch; there is no takeoff, and the message says so instead of "Newton did not converge"."""
    assert ref.release_outcomes(0.5, 0.65, TH0)["xdot_f"] > 0.5 > -0.5 > ref.release_outcomes(0.5, 0.7, TH0)["xdot_f"]
    match = (
        r"no takeoff solution for `vartheta0`.*discontinuities.*never through zero.*"
        r"at vartheta0 = 0\.6\d+ it jumps from \+0\.\d+ to -0\.\d+"
    )
    with pytest.raises(takeoff.NoTakeoff, match=match) as info:
        solve_takeoff(0.5, TH0)
    assert info.value.unknown == "vartheta0" and len(info.value.jumps) == 1
    u, left, right = info.value.jumps[0]
    assert 0.65 < u < 0.7 and left > 0.1 and right < -0.1
    # the reference agrees that x'_f changes sign across u without coming near zero
    lo, hi = ref.release_outcomes(0.5, u - 1e-7, TH0)["xdot_f"], ref.release_outcomes(0.5, u + 1e-7, TH0)["xdot_f"]
    assert lo > 0.1 and hi < -0.1


def test_max_iter_1_says_the_budget_ran_out_not_that_there_is_no_sign_change():
    with pytest.raises(RuntimeError, match=r"iteration budget.*max_iter = 1") as info:
        solve_takeoff(EPS, TH0, max_iter=1)
    assert "does not change sign" not in str(info.value)


def test_several_roots_with_no_start_are_reported_and_a_start_picks_one():
    """eps 0.2, theta0 10 deg: solving eps back from the takeoff speed once returned eps = 0.338.
    With no start both roots are listed; a start near either returns that one."""
    theta0 = math.radians(10)
    v0 = solve_takeoff(0.2, theta0).vartheta0
    assert abs(ref.release_outcomes(0.2, v0, theta0)["xdot_f"]) < 1e-9
    try:
        back = solve_takeoff(theta0=theta0, unknown="eps", vartheta0=v0)
    except takeoff.AmbiguousTakeoff as err:
        assert err.unknown == "eps" and len(err.roots) >= 2
        assert min(abs(r - 0.2) for r in err.roots) < 1e-8
        assert "pass `eps` near the one you want as Newton's start" in str(err)
        for r in err.roots:  # each listed root is a takeoff of the reference, and a start near it returns it
            assert abs(ref.release_outcomes(r, v0, theta0)["xdot_f"]) < 1e-8
            near = solve_takeoff(theta0=theta0, unknown="eps", vartheta0=v0, start=r * 1.05)
            assert near.eps == pytest.approx(r, abs=1e-9) and len(near.other_roots) == len(err.roots) - 1
        back = solve_takeoff(theta0=theta0, unknown="eps", vartheta0=v0, start=0.21)
    assert back.eps == pytest.approx(0.2, abs=1e-8)


def _back_solve(unknown: str, want: float, **kwargs) -> float:
    """Solve ``unknown`` with the default start; if that is ambiguous, the wanted root must be listed."""
    try:
        res = solve_takeoff(unknown=unknown, **kwargs)
    except takeoff.AmbiguousTakeoff as err:
        assert min(abs(r - want) for r in err.roots) < 1e-8, (err.roots, want)
        res = solve_takeoff(unknown=unknown, start=want, **kwargs)
    return getattr(res, unknown)


@pytest.mark.parametrize(
    "eps, theta0_deg, unknown",
    [(0.23826712975053616, 6.203288922597148, "theta0"), (0.01314528135830971, 24.01846069007811, "eps")],
)
def test_round_trip_with_the_root_between_the_range_end_and_the_first_scan_cell(eps, theta0_deg, unknown):
    """theta0 = 6.2 deg (range from 5 deg) and eps = 0.013 (range from 0.005) lay below a scan that
    started one cell inside the range: the first came back as theta0 = 10.5 deg, the second as no root."""
    theta0 = math.radians(theta0_deg)
    v0 = solve_takeoff(eps, theta0).vartheta0
    want = {"eps": eps, "theta0": theta0}[unknown]
    known = {"theta0": theta0} if unknown == "eps" else {"eps": eps}
    assert _back_solve(unknown, want, vartheta0=v0, **known) == pytest.approx(want, abs=1e-8)


def test_round_trip_through_the_three_unknowns():
    from hypothesis import HealthCheck, assume, given, settings
    from hypothesis import strategies as st

    # derandomized; the timing-based health check alone could fail it on a loaded machine
    @settings(derandomize=True, max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(st.floats(0.008, 0.5), st.floats(math.radians(5.5), math.radians(75)))
    def check(eps, theta0):
        try:
            v0 = solve_takeoff(eps, theta0).vartheta0
        except (ValueError, polevault.IntegrationError):
            assume(False)  # no (unique) forward takeoff there: nothing to round-trip
        assert _back_solve("theta0", theta0, eps=eps, vartheta0=v0) == pytest.approx(theta0, abs=1e-8)
        assert _back_solve("eps", eps, theta0=theta0, vartheta0=v0) == pytest.approx(eps, abs=1e-8)

    check()


def test_a_spring_collapse_inside_a_sign_bracket_does_not_hide_its_root():
    """At eps = 0.408 the bracket of x'_f(theta0) around theta0 = 0.28007 also holds a collapsing vault
    (theta0 ~ 0.2804); a Newton iterate landing there made the whole bracket a "jump", so the back solve
    returned the other root 0.2411 as if it were the only one (found by the round-trip property)."""
    eps, theta0 = 0.408203125, 0.2800694115793265
    v0 = solve_takeoff(eps, theta0).vartheta0
    with pytest.raises(takeoff.AmbiguousTakeoff) as err:
        solve_takeoff(eps=eps, unknown="theta0", vartheta0=v0)
    assert min(abs(r - theta0) for r in err.value.roots) < 1e-8
    assert solve_takeoff(eps=eps, unknown="theta0", vartheta0=v0, start=0.279).theta0 == pytest.approx(theta0, abs=1e-8)


def test_a_root_steeper_than_the_tolerance_allows_is_found_at_floating_point_resolution():
    """At (eps 0.455, theta0 0.352) x'_f is so steep in vartheta0 near its root that adjacent floats give
    |x'_f| ~ 1e-11 > tol: Newton stalled there until the budget ran out (a RuntimeError) instead of
    returning the root as closely as floating point resolves it."""
    res = solve_takeoff(0.455078125, 0.3515625)
    assert res.converged and abs(res.release["xdot"]) < 1e-10
    assert res.residuals[-1] > 1e-12  # the case really is beyond tol: the test would not pass on tol alone


# --- accuracy at the domain's corners ---------------------------------------------------------------
def _tight_reference(eps, v0, theta0):
    """SciPy DOP853 at rtol 1e-12, atol 1e-14 (tighter than reference.py's atol: r passes ~1e-3)."""
    from scipy.integrate import solve_ivp

    def run(event):
        return solve_ivp(
            ref.rhs, (0.0, 30.0), ref.initial_state(v0, theta0), method="DOP853", rtol=1e-12, atol=1e-14,
            events=event, args=(eps,),
        )  # fmt: skip

    rel = run(ref._release_event)
    k = int(np.flatnonzero(rel.t_events[0] > 1e-9)[0])
    x, y, xd, yd = ref.cartesian(rel.y_events[0][k])
    peak = run(ref._ydot_event)
    m = int(np.flatnonzero(peak.t_events[0] > 1e-9)[0])
    s = peak.y_events[0][m]
    return {
        "xdot": xd,
        "tau_f": rel.t_events[0][k],
        "apex": y + yd**2 / (2 * eps),
        "peak_t": peak.t_events[0][m],
        "peak_y": s[0] * math.sin(s[2]),
    }


@pytest.mark.parametrize("theta0_deg", [80, 70, 60, 50])
def test_a_vault_passing_close_to_the_pivot_refines_the_step_until_it_agrees_with_scipy(theta0_deg):
    """At eps 0.6 the mass passes within ~0.001-0.005 of the pivot: at dt = 1e-3 the root left x'_f =
    -8.6e-5 (80 deg) and the spring peak off by 3.6e-3.  The Richardson estimate at 2 dt halves the step."""
    theta0 = math.radians(theta0_deg)
    res = solve_takeoff(0.6, theta0)
    want = _tight_reference(0.6, res.vartheta0, theta0)
    assert abs(want["xdot"]) < 1e-8
    assert res.release_time == pytest.approx(want["tau_f"], abs=1e-8)
    assert res.apex_height == pytest.approx(want["apex"], abs=1e-8)
    assert res.spring_peak_time == pytest.approx(want["peak_t"], abs=1e-8)
    assert res.spring_peak_height == pytest.approx(want["peak_y"], abs=1e-8)
    assert res.dt < 1e-3 and res.error_estimate <= takeoff.ACCURACY


def test_the_paper_vault_keeps_its_step_and_is_bit_identical_without_the_estimate(paper):
    plain = solve_takeoff(EPS, TH0, accuracy=None)
    assert paper.dt == 1e-3 and paper.error_estimate <= takeoff.ACCURACY
    assert math.isnan(plain.error_estimate)
    assert dict(paper.to_dict(), error_estimate=None) == dict(plain.to_dict(), error_estimate=None)


def test_an_accuracy_the_halvings_cannot_reach_warns_with_the_estimate(monkeypatch):
    monkeypatch.setattr(takeoff, "MAX_HALVINGS", 1)
    with pytest.warns(
        takeoff.TakeoffAccuracyWarning, match=r"estimated RK4 error is .* at dt = 0\.0005, above `accuracy`"
    ):
        res = solve_takeoff(0.6, math.radians(80))
    assert res.dt == 5e-4 and res.error_estimate > takeoff.ACCURACY


def test_a_takeoff_without_a_spring_peak_says_the_takeoff_exists():
    """At (0.6, 3 deg) the takeoff exists (the map finds it); the mass kept on the spring afterwards
    passes through the pivot.  The message said only 'the state became non-finite at tau = 4.454'."""
    with pytest.raises(
        integrate.IntegrationError, match=r"the takeoff exists \(vartheta0 = 2\.385.*no spring peak"
    ) as err:
        solve_takeoff(0.6, math.radians(3))
    assert "non-finite at tau = 4.45" in str(err.value)


def test_the_step_refinement_holds_for_every_unknown():
    """Back-solving the refined (0.6, 80 deg) vault for theta0 or eps returns them to 1e-9, each at the
    refined step; eps's root sits on its search range's end (0.6), where Newton's polish must not stop."""
    import warnings

    res = solve_takeoff(0.6, math.radians(80))
    with warnings.catch_warnings():
        warnings.simplefilter("error", takeoff.TakeoffAccuracyWarning)
        th = solve_takeoff(0.6, unknown="theta0", vartheta0=res.vartheta0, start=math.radians(79))
        ep = solve_takeoff(None, math.radians(80), unknown="eps", vartheta0=res.vartheta0, start=0.59)
    assert th.theta0 == pytest.approx(math.radians(80), abs=1e-9) and th.dt < 1e-3
    assert ep.eps == pytest.approx(0.6, abs=1e-9) and ep.dt < 1e-3
