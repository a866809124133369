"""`polevault clearance` and `polevault optimize` with the vaulter in SI: the bar, bounds and answers in SI
units, the same as the API with ``vaulter=``."""

from __future__ import annotations

import json
import math

import pytest

import polevault as pv
from polevault import cli

SI = ["--mass", "80", "--pole-length", "5", "--speed", "9.5", "--plant-angle", "30deg"]


def test_the_si_clearance_is_the_api_with_the_vaulter(capsys):
    assert cli.main(["clearance", "6.8", *SI, "--method", "collocation", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    v = pv.Vaulter(mass=80, pole_length=5.0, speed=9.5, plant_angle=math.radians(30), stiffness=None)
    want = pv.clearance_probability(6.8, vaulter=v, method="collocation", sigma=0.05)
    assert got["p"] == want.p and got["unit"] == "m" and got["height"] == 6.8


@pytest.mark.parametrize("extra", [["--eps", "0.1"], ["--theta0", "30deg"], ["--vartheta0", "0.43"]])
def test_si_and_nondimensional_options_do_not_mix(extra, capsys):
    assert cli.main(["clearance", "6.8", *SI, *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot be mixed" in err[0]


def test_the_si_optimum_is_the_api_with_the_vaulter(capsys):
    argv = [
        "optimize",
        *SI,
        "--design",
        "plant_angle,stiffness",
        "--bounds",
        "plant_angle=20deg:40deg,stiffness=1000:2500",
    ]
    assert cli.main([*argv, "--check-n", "0", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    v = pv.Vaulter(mass=80, pole_length=5.0, speed=9.5, plant_angle=math.radians(30), stiffness=None)
    want = pv.optimize_takeoff(
        vaulter=v,
        design=("plant_angle", "stiffness"),
        bounds={"plant_angle": (math.radians(20), math.radians(40)), "stiffness": (1000.0, 2500.0)},
        sigma=0.05,
        check_n=0,
    )
    assert got["physical"]["x"] == want.to_physical(v)["x"]
    assert got["physical"]["objective_m"] == pytest.approx(want.objective * 5.0, rel=1e-12)
    assert 1000.0 <= got["physical"]["x"]["stiffness_N_per_m"] <= 2500.0
