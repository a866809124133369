"""The stochastic model: validation of the common arguments, the Study, the draws, the valid mask.

References: the SciPy solver of ``tests/reference.py`` (nominal release and apex time, the ideal
takeoff speed) and numpy's own generator (the draws are beta0 (1 + sigma aleph) with independent
standard normals aleph, taken from the stream in row order).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from polevault.model import kernels
from polevault.uncertainty import study as stochastic
from polevault.uncertainty.streams import standard_normals

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

EPS, THETA0 = 0.1, math.pi / 6


@pytest.fixture(scope="module")
def v_ideal() -> float:
    return ref.reference_takeoff(EPS, THETA0)


def make(
    sigma=0.05,
    *,
    random=stochastic.RANDOM_DEFAULT,
    t=None,
    mode="spring",
    vartheta0=0.4317938,
    dt=1e-3,
    eps=EPS,
    theta0=THETA0,
):
    return stochastic.Study(sigma, eps=eps, theta0=theta0, vartheta0=vartheta0, random=random, t=t, mode=mode, dt=dt)


# --- the Study ------------------------------------------------------------------------------------
def test_default_vartheta0_is_the_ideal_takeoff(v_ideal):
    prob = make(vartheta0=None)
    assert prob.p0[1] == pytest.approx(v_ideal, abs=1e-9)
    assert prob.p0[0] == EPS and prob.p0[2] == THETA0


@pytest.mark.parametrize("mode", stochastic.MODES)
def test_default_grid_spans_the_nominal_release_or_apex(v_ideal, mode):
    prob = make(vartheta0=v_ideal, mode=mode)
    rel = ref.release_outcomes(EPS, v_ideal, THETA0)
    apex_time = rel["tau_f"] + rel["ydot_f"] / EPS  # y' = y'_f - eps (t - tau_f) vanishes at the apex
    horizon = rel["tau_f"] if mode == "spring" else apex_time
    assert prob.t.shape == (101,)
    assert prob.t[0] == 0.0 and prob.t[-1] == pytest.approx(horizon, abs=1e-8)
    assert np.all(np.diff(prob.t) > 0)
    assert prob.mode == mode


def test_std_is_sigma_times_nominal_for_random_parameters_only():
    prob = make({"eps": 0.05, "vartheta0": 0.1})
    assert prob.std[0] == pytest.approx(0.05 * EPS, rel=1e-15)
    assert prob.std[1] == pytest.approx(0.1 * 0.4317938, rel=1e-15)
    assert prob.std[2] == 0.0
    np.testing.assert_allclose(prob.variance, prob.std**2, rtol=0)
    assert prob.sigma == {"eps": 0.05, "vartheta0": 0.1}


def test_random_parameters_are_put_in_parameter_order():
    prob = make(0.01, random=("theta0", "eps", "vartheta0"))
    assert prob.random == ("eps", "vartheta0", "theta0")
    assert prob.index == (0, 1, 2)
    assert prob.std[2] == pytest.approx(0.01 * THETA0)
    single = make(0.02, random="theta0")
    assert single.random == ("theta0",) and single.index == (2,)
    np.testing.assert_array_equal(single.std, [0.0, 0.0, 0.02 * THETA0])


def test_custom_grid_is_kept():
    t = np.array([0.0, 0.5, 1.25, 2.0])
    prob = make(t=t)
    np.testing.assert_array_equal(prob.t, t)


def test_describe_is_plain():
    d = make({"eps": 0.05, "vartheta0": 0.0}, mode="release").describe()
    assert d == {
        "eps": EPS,
        "vartheta0": 0.4317938,
        "theta0": THETA0,
        "random": ["eps", "vartheta0"],
        "sigma": {"eps": 0.05, "vartheta0": 0.0},
        "distributions": {"eps": "normal", "vartheta0": "normal"},
        "correlation": None,
        "mode": "release",
        "dt": 1e-3,
    }


# --- validation -----------------------------------------------------------------------------------
@pytest.mark.parametrize("sigma, shown", [(-0.1, "-0.1"), (0.5, "0.5"), (0.7, "0.7"), (float("inf"), "inf")])
def test_sigma_out_of_range_is_rejected_with_the_value(sigma, shown):
    with pytest.raises(ValueError, match=rf"`sigma` must .*{shown}"):
        make(sigma)


def test_sigma_at_the_bounds():
    assert make(0.0).std[0] == 0.0
    assert make(0.4999).sigma["eps"] == 0.4999


def test_sigma_mapping_out_of_range_names_the_parameter():
    with pytest.raises(ValueError, match=r"`sigma` must be in \[0, 0.5\), got 0.6 for 'vartheta0'"):
        make({"eps": 0.05, "vartheta0": 0.6})


def test_sigma_mapping_naming_a_non_random_parameter_is_rejected():
    with pytest.raises(ValueError, match=r"`sigma` names parameters that are not random: \['theta0'\]"):
        make({"eps": 0.05, "vartheta0": 0.05, "theta0": 0.01})


def test_sigma_mapping_missing_a_random_parameter_is_rejected():
    with pytest.raises(ValueError, match=r"`sigma` must give a value for every random parameter.*vartheta0"):
        make({"eps": 0.05})


def test_sigma_not_a_number_is_rejected():
    with pytest.raises(ValueError, match=r"`sigma` must be a real number, got 'big'"):
        make("big")


@pytest.mark.parametrize(
    "random, match",
    [
        (("eps", "mass"), r"`random` must be one of .*got 'mass'"),
        ("k", r"`random` must be one of .*got 'k'"),
        ((), r"`random` must name at least one parameter"),
        (("eps", "eps"), r"`random` must not repeat a parameter, got \('eps', 'eps'\)"),
    ],
)
def test_bad_random_is_rejected(random, match):
    with pytest.raises(ValueError, match=match):
        make(random=random)


@pytest.mark.parametrize(
    "t, match",
    [
        ([0.0, 1.0, 1.0, 2.0], r"`t` must be strictly increasing, got t\[1\] = 1.0 >= t\[2\] = 1.0"),
        ([0.0, 2.0, 1.0], r"`t` must be strictly increasing, got t\[1\] = 2.0 >= t\[2\] = 1.0"),
        ([-1.0, 0.0, 1.0], r"`t` must be non-negative, got t\[0\] = -1.0"),
        ([0.0, float("nan")], r"`t` must be finite"),
        ([], r"`t` must be a non-empty 1-D"),
        ([[0.0, 1.0]], r"`t` must be a non-empty 1-D .*\(1, 2\)"),
    ],
)
def test_bad_grid_is_rejected(t, match):
    with pytest.raises(ValueError, match=match):
        make(t=t)


def test_bad_mode_and_dt_are_rejected():
    with pytest.raises(ValueError, match=r"`mode` must be one of 'release', 'spring', got 'flight'"):
        make(mode="flight")
    with pytest.raises(ValueError, match=r"`dt` must be > 0, got -0.001"):
        make(dt=-1e-3)
    assert make(t=[0.0, 0.05], dt=0.08).t[-1] == 0.05  # steps aligned to t: one step of 0.05, nothing to refuse
    with pytest.raises(ValueError, match=r"`dt` must be <= 0.1 .*, got 0.6"):
        make(dt=0.6)


def test_bad_nominal_parameters_are_rejected():
    with pytest.raises(ValueError, match=r"`eps` must be > 0, got -0.1"):
        make(eps=-0.1)
    with pytest.raises(ValueError, match=r"`theta0` must be in \(0, pi/2\) rad, got 2.0"):
        make(theta0=2.0)


# --- draws ----------------------------------------------------------------------------------------
def test_draws_are_beta0_times_one_plus_sigma_independent_normals():
    prob = make({"eps": 0.05, "vartheta0": 0.1})
    draws = stochastic.draw_range(prob, 7, 0, 1000)
    z = standard_normals(7, 0, 1000, 2)
    assert draws.shape == (1000, 3)
    np.testing.assert_allclose(draws[:, 0], EPS * (1 + 0.05 * z[:, 0]), rtol=1e-15)
    np.testing.assert_allclose(draws[:, 1], 0.4317938 * (1 + 0.1 * z[:, 1]), rtol=1e-15)
    assert np.all(draws[:, 2] == THETA0)


def test_draws_have_the_requested_moments_and_independent_parameters():
    prob = make({"eps": 0.05, "vartheta0": 0.1}, random=("eps", "vartheta0"))
    n = 200_000
    d = stochastic.draw_range(prob, 11, 0, n)
    rel = d[:, :2] / prob.p0[:2] - 1.0
    se = 1.0 / math.sqrt(n)
    assert abs(rel[:, 0].mean()) < 4 * 0.05 * se and abs(rel[:, 1].mean()) < 4 * 0.1 * se
    assert rel[:, 0].std() == pytest.approx(0.05, rel=4 * math.sqrt(0.5 / n))
    assert rel[:, 1].std() == pytest.approx(0.1, rel=4 * math.sqrt(0.5 / n))
    # eq. (19) erratum: two independent normals, not aleph_1 twice
    assert abs(np.corrcoef(rel[:, 0], rel[:, 1])[0, 1]) < 4 * se


def test_ranges_of_draws_join_into_the_whole_stream():
    prob = make(0.05, random=("eps", "vartheta0", "theta0"))
    cuts = np.cumsum([0, 64, 1, 100, 35])
    parts = [stochastic.draw_range(prob, 3, a, b) for a, b in zip(cuts[:-1], cuts[1:])]
    whole = stochastic.draw_range(prob, 3, 0, 200)
    assert np.array_equal(np.vstack(parts), whole)


def test_valid_mask():
    half = math.pi / 2
    params = np.array(
        [
            [0.1, 0.4, 0.5],  # ok
            [0.0, 0.4, 0.5],  # eps = 0
            [-0.1, 0.4, 0.5],  # eps < 0
            [0.1, 0.0, 0.5],  # vartheta0 = 0
            [0.1, -0.2, 0.5],  # vartheta0 < 0
            [0.1, 0.4, 0.0],  # theta0 = 0
            [0.1, 0.4, half],  # theta0 = pi/2
            [0.1, 0.4, 1.6],  # theta0 > pi/2
            [1e-9, 1e-9, 1e-9],  # tiny but valid
            [0.1, 0.4, half - 1e-12],
        ]
    )
    np.testing.assert_array_equal(
        stochastic.valid_mask(params), [True, False, False, False, False, False, False, False, True, True]
    )


def test_parameter_names_match_the_kernels():
    assert kernels.PARAM_NAMES == ("eps", "vartheta0", "theta0")
    assert set(stochastic.RANDOM_DEFAULT) == {"eps", "vartheta0"}


# --- hostile input: every message names the parameter and shows plain numbers -----------------------
@pytest.mark.parametrize("random", [None, 5, 2.5, ("eps", 3)])
def test_random_that_is_not_names_is_rejected_by_name(random):
    with pytest.raises(ValueError, match=r"`random` must"):
        make(random=random)


@pytest.mark.parametrize(
    "t, match",
    [
        ([0.0, 1j], r"`t` must be real times, got a complex value"),
        (["a"], r"`t` must be a non-empty 1-D sequence of real times, got 'a'"),
        ([0.0, True], r"`t` must be .*real times"),
        ("0.5", r"`t` must be a non-empty 1-D sequence of real times"),
    ],
)
def test_grid_of_non_numbers_is_rejected_by_name(t, match):
    with pytest.raises(ValueError, match=match):
        make(t=t)


def test_grid_shorter_than_the_default_step_is_integrated_not_blamed_on_dt():
    # the steps are aligned to the output times (each interval split into steps <= dt), so an output
    # grid that ends before one default step is one short step, not a `dt` the user never set
    prob = make(t=[1e-9])
    assert prob.t.tolist() == [1e-9] and prob.dt == 1e-3


def test_caller_grid_is_copied_not_shared():
    t = np.array([0.0, 0.5, 1.0])
    prob = make(t=t)
    t[1] = 0.7
    assert prob.t[1] == 0.5


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(eps=True), "eps"),
        (dict(vartheta0=True), "vartheta0"),
        (dict(theta0=np.bool_(True)), "theta0"),
        (dict(dt=True), "dt"),
        (dict(sigma=True), "sigma"),
        (dict(eps=0.1 + 0j), "eps"),
        (dict(eps=np.complex128(0.1)), "eps"),
        (dict(sigma="0.05"), "sigma"),
    ],
)
def test_bools_complex_and_strings_are_not_numbers(kwargs, name):
    with pytest.raises(ValueError, match=rf"`{name}` must be a real number, got"):
        make(**kwargs)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(sigma=np.float64(0.7)), r"`sigma` must be in \[0, 0.5\), got 0.7$"),
        (dict(eps=np.float64(-0.1)), r"`eps` must be > 0, got -0.1$"),
        (dict(theta0=np.float32(2.0)), r"`theta0` must be in \(0, pi/2\) rad, got 2.0$"),
        (dict(dt=np.float64(0.6)), r"`dt` must be <= 0.1 .*, got 0.6$"),
    ],
)
def test_numpy_scalars_are_shown_as_plain_numbers(kwargs, match):
    with pytest.raises(ValueError, match=match) as err:
        make(**kwargs)
    assert "np." not in str(err.value)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(eps=1.0), r"`eps` must be in \[0.001, 1\), got 1.0"),
        (dict(eps=3.0), r"`eps` must be in \[0.001, 1\), got 3.0"),
        (dict(eps=1e-300), r"`eps` must be in \[0.001, 1\), got 1e-300"),
        (dict(eps=1e-12), r"`eps` must be in \[0.001, 1\), got 1e-12"),
        (dict(vartheta0=11.0), r"`vartheta0` must be in \(0, 10\], got 11.0"),
        (dict(dt=1e-9), r"`dt` must be >= 1e-06 .*, got 1e-09"),
    ],
)
def test_parameters_outside_their_physical_domain_are_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        make(**kwargs)


# --- one rule for a Gaussian parameter that leaves its domain --------------------------------------
def _p_outside(mu, s, lo, hi):
    """P(N(mu, s^2) outside (lo, hi)), from the normal CDF via math.erfc (independent of the code)."""
    return 0.5 * math.erfc((mu - lo) / (s * math.sqrt(2))) + 0.5 * math.erfc((hi - mu) / (s * math.sqrt(2)))


def test_much_of_a_distribution_outside_the_domain_is_rejected():
    # theta0 = 1.4 with 10 %: 11 % of the plant angles would lie above pi/2
    p = _p_outside(1.4, 0.14, 0.0, math.pi / 2)
    assert p > stochastic.P_OUTSIDE_MAX
    with pytest.raises(ValueError, match=rf"`sigma` puts {p:.2g} of `theta0` outside its domain \(0, pi/2\)"):
        make({"theta0": 0.1}, random=("theta0",), theta0=1.4)


def test_a_small_part_of_a_distribution_outside_the_domain_warns():
    # eps with 25 %: N(0.1, 0.025^2) has 3.2e-5 outside (0, 1); above the warning level, below the error
    p = _p_outside(0.1, 0.025, 0.0, 1.0)
    assert stochastic.P_OUTSIDE_WARN < p < stochastic.P_OUTSIDE_MAX
    with pytest.warns(RuntimeWarning, match=rf"`sigma` puts {p:.2g} of `eps` outside its domain \(0, 1\)"):
        make({"eps": 0.25}, random=("eps",))


def test_a_negligible_tail_is_silent():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        make(0.05)  # the paper's 5 %: the tails outside the domain are below 1e-80


def test_valid_mask_rejects_a_static_deflection_beyond_the_length():
    params = np.array([[0.999, 0.4, 0.5], [1.0, 0.4, 0.5], [1.5, 0.4, 0.5]])
    np.testing.assert_array_equal(stochastic.valid_mask(params), [True, False, False])


def test_sigma_mapping_with_keys_of_mixed_types_is_named():
    with pytest.raises(ValueError, match=r"`sigma` names parameters that are not random: \['5', 'theta0'\]"):
        make({"eps": 0.05, "vartheta0": 0.05, "theta0": 0.01, 5: 0.1})


def test_ragged_grid_is_rejected_by_name():
    with pytest.raises(ValueError, match=r"`t` must be a non-empty 1-D sequence of real times, got \[0.0, \[1.0"):
        make(t=[0.0, [1.0, 2.0]])
