"""`polevault clearance` with the vaulter in SI: the bar in metres, the same answer as the API."""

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
