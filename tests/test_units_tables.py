"""to_physical of the Sobol and sweep tables: each number converted by its kind, checked against the
scales computed here from the SI definitions (k = m g / (eps R0), V0 = vartheta0 R0 sqrt(k / m))."""

from __future__ import annotations

import math

import numpy as np
import pytest

import polevault as pv

M, R0, G = 80.0, 5.0, 9.81


def test_sobol_to_physical_keeps_the_indices_and_scales_times_and_variances():
    res = pv.sobol(0.05, q=3)
    p = res.problem
    v = pv.Vaulter.from_nondimensional(p["eps"], p["vartheta0"], p["theta0"], mass=M, pole_length=R0)
    si = res.to_physical(v)
    k = M * G / (p["eps"] * R0)
    time_scale = math.sqrt(M / k)
    assert si["first"] == res.first and si["total"] == res.total
    np.testing.assert_allclose(si["t_s"], res.t * time_scale, rtol=1e-14)
    assert si["variance_apex_m2"] == pytest.approx(res.variance["apex"] * R0**2, rel=1e-14)
    assert si["variance_tau_f_s2"] == pytest.approx(res.variance["tau_f"] * time_scale**2, rel=1e-14)
    speed = R0 * math.sqrt(k / M)
    assert si["variance_xdot_f_mps2"] == pytest.approx(res.variance["xdot_f"] * speed**2, rel=1e-14)
    other = pv.Vaulter.from_nondimensional(p["eps"] * 1.1, p["vartheta0"], p["theta0"], mass=M, pole_length=R0)
    with pytest.raises(ValueError, match="does not match"):
        res.to_physical(other)


def test_sweep_to_physical_gives_each_point_its_own_stiffness_and_speed():
    res = pv.sweep({"eps": [0.08, 0.1, 0.95]}, outputs=("apex", "tau_f"))
    v = pv.Vaulter(mass=M, pole_length=R0, speed=9.5, plant_angle=math.radians(30), stiffness=None)
    rows = res.to_physical(v)
    assert len(rows) == 3
    for row, si in zip(res.rows, rows):
        if row["status"] == "failed":
            assert math.isnan(si["stiffness_N_per_m"]) and si["reason"] == row["reason"]
            continue
        k = M * G / (row["eps"] * R0)
        assert si["stiffness_N_per_m"] == pytest.approx(k, rel=1e-14)
        assert si["speed_mps"] == pytest.approx(row["vartheta0"] * R0 * math.sqrt(k / M), rel=1e-14)
        assert si["apex_mean_m"] == pytest.approx(row["apex_mean"] * R0, rel=1e-14)
        assert si["tau_f_std_s"] == pytest.approx(row["tau_f_std"] * math.sqrt(M / k), rel=1e-14)
        assert si["release_time_s"] == pytest.approx(row["release_time"] * math.sqrt(M / k), rel=1e-14)
    assert any(r["status"] == "failed" for r in res.rows)  # eps = 0.95: no ideal takeoff, reported
