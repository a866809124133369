"""optimize_takeoff asked in SI: a vaulter's plant angle, stiffness and speed, bounds in their units,
heights in metres."""

from __future__ import annotations

import math

import pytest

import polevault as pv

M, R0, G = 80.0, 5.0, 9.81


def _vaulter(**changes):
    base = dict(mass=M, pole_length=R0, speed=9.5, plant_angle=math.radians(30), stiffness=None)
    return pv.Vaulter(**{**base, **changes}).solve()


def test_the_si_question_is_the_nondimensional_one_with_its_units_converted_by_hand():
    v = _vaulter()
    k_lo, k_hi = 0.8 * v.stiffness, 1.2 * v.stiffness
    si = pv.optimize_takeoff(
        vaulter=v,
        design=("plant_angle", "stiffness"),
        bounds={"plant_angle": (math.radians(22), math.radians(38)), "stiffness": (k_lo, k_hi)},
        sigma=0.05,
        check_n=0,
    )
    # the same question in the model's numbers: eps = m g / (k R0), the vaulter's nominal parameters
    eps_bounds = (M * G / (k_hi * R0), M * G / (k_lo * R0))
    nd = pv.optimize_takeoff(
        design=("theta0", "eps"),
        bounds={"theta0": (math.radians(22), math.radians(38)), "eps": eps_bounds},
        sigma=0.05,
        eps=M * G / (v.stiffness * R0),
        theta0=math.radians(30),
        vartheta0=9.5 / (R0 * math.sqrt(v.stiffness / M)),
        check_n=0,
    )
    assert si.model_x == pytest.approx(nd.x, rel=1e-12) and si.objective == pytest.approx(nd.objective, rel=1e-12)
    phys = si.to_physical(v)
    k = phys["x"]["stiffness_N_per_m"]
    assert k_lo <= k <= k_hi and k == pytest.approx(M * G / (si.model_x["eps"] * R0), rel=1e-12)
    # asked in SI, the design answers in SI names and units
    assert si.x == phys["x"] and si.deterministic_x == phys["deterministic_x"]
    assert set(si.x) == {"stiffness_N_per_m", "plant_angle_rad"} and set(nd.x) == {"theta0", "eps"}
    assert math.radians(22) <= phys["x"]["plant_angle_rad"] <= math.radians(38)
    assert phys["objective_m"] == pytest.approx((si.mean - si.std) * R0, rel=1e-9)  # k = 1: mean - std, in m


def test_a_clearance_bar_in_metres_is_the_bar_over_the_pole_length():
    v = _vaulter()
    si = pv.optimize_takeoff(vaulter=v, design="plant_angle", objective="clearance", height=6.0, sigma=0.05, check_n=0)
    nd = pv.optimize_takeoff(
        design="theta0",
        objective="clearance",
        height=6.0 / R0,
        sigma=0.05,
        eps=v.eps,
        theta0=v.theta0,
        vartheta0=v.vartheta0,
        check_n=0,
    )
    assert si.height == pytest.approx(6.0 / R0) and si.objective == pytest.approx(nd.objective, rel=1e-12)
    assert si.to_physical(v)["height_m"] == pytest.approx(6.0)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"design": "theta0"}, r"`design` must be one of"),
        ({"design": ("speed", "stiffness")}, r"cannot move both speed and stiffness"),
        ({"design": "stiffness", "bounds": {"stiffness": (-1.0, 2000.0)}}, r"bounds\['stiffness'\]"),
        ({"design": "stiffness", "bounds": {"plant_angle": (0.4, 0.6)}}, r"`bounds` names 'plant_angle'"),
        ({"design": "plant_angle", "eps": 0.1}, r"give `vaulter` or `eps`, not both"),
    ],
)
def test_bad_si_questions_name_the_argument(kwargs, match):
    with pytest.raises(ValueError, match=match):
        pv.optimize_takeoff(vaulter=_vaulter(), sigma=0.05, check_n=0, **kwargs)
