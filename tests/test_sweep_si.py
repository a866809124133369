"""A sweep over a vaulter's SI quantities: each point is the nondimensional study of that athlete
(eps = m g / (k R0), vartheta0 = V0 / (R0 sqrt(k / m)), theta0 = the plant angle), computed here."""

from __future__ import annotations

import math

import pytest

import polevault as pv

M, R0, G = 80.0, 5.0, 9.81


def _athlete(**changes):
    base = dict(mass=M, pole_length=R0, speed=9.5, plant_angle=math.radians(30), stiffness=1500.0)
    return pv.Vaulter(**{**base, **changes})


def test_each_point_is_the_study_of_its_athlete():
    res = pv.sweep(
        {"stiffness": [1300.0, 1700.0], "plant_angle": [math.radians(28), math.radians(32)]},
        vaulter=_athlete(),
        method="pm1",
    )
    assert len(res.rows) == 4
    # a soft pole planted steep (1300 N/m, 32 deg) takes PM1 out of its range for y_f (collocation: std 0.0080
    # against PM1's 0.0020): that point warns so; every point is computed
    for r in res.rows:
        assert r["status"] == "ok" or (r["status"] == "warning" and "range of its Taylor expansion" in r["reason"]), r
    for row in res.rows:
        k, angle = row["stiffness"], row["plant_angle"]
        eps, v0 = M * G / (k * R0), 9.5 / (R0 * math.sqrt(k / M))
        assert row["eps"] == pytest.approx(eps, rel=1e-14) and row["vartheta0"] == pytest.approx(v0, rel=1e-14)
        alone = pv.perturbation(0.05, eps=eps, vartheta0=v0, theta0=angle, mode="release", t=[0.0])
        assert row["apex_mean"] == pytest.approx(alone.release["apex"][0], rel=1e-12)
        assert row["apex_std"] == pytest.approx(alone.release["apex"][1], rel=1e-12)
    si = res.to_physical(_athlete())
    assert [r["stiffness_N_per_m"] for r in si] == pytest.approx([row["stiffness"] for row in res.rows], rel=1e-12)


def test_an_unknown_speed_is_the_ideal_takeoff_of_each_point():
    res = pv.sweep({"stiffness": [1400.0, 1600.0]}, vaulter=_athlete(speed=None), method="pm1")
    for row in res.rows:
        eps = M * G / (row["stiffness"] * R0)
        assert row["vartheta0"] == pytest.approx(
            pv.solve_takeoff(eps=eps, theta0=math.radians(30)).vartheta0, rel=1e-12
        )


@pytest.mark.parametrize(
    "grid, kwargs, match",
    [
        ({"stiffness": [1500.0]}, {}, r"give the athlete as `vaulter=`"),
        ({"stiffness": [-1.0]}, {"vaulter": "athlete"}, r"`grid\['stiffness'\]` must be > 0 N/m"),
        ({"plant_angle": [2.0]}, {"vaulter": "athlete"}, r"`grid\['plant_angle'\]` must be in \(0, pi/2\)"),
        ({"mass": [70.0]}, {"vaulter": "athlete", "eps": 0.1}, r"give `vaulter` or `eps`, not both"),
    ],
)
def test_bad_si_sweeps_name_the_argument(grid, kwargs, match):
    kwargs = dict(kwargs)
    if kwargs.get("vaulter") == "athlete":
        kwargs["vaulter"] = _athlete()
    with pytest.raises(ValueError, match=match):
        pv.sweep(grid, **kwargs)


def test_an_unknown_stiffness_is_the_ideal_pole_of_each_point():
    # a pole re-chosen at each speed: the rows carry the stiffness Vaulter.solve() gives that athlete
    speeds = [9.0, 9.5, 4.5]  # no ideal pole at 4.5 m/s: that point fails, naming the stiffness
    res = pv.sweep({"speed": speeds}, vaulter=_athlete(stiffness=None), method="pm1")
    assert "stiffness" in res.columns
    for row, speed in zip(res.rows[:2], speeds):
        done = _athlete(speed=speed, stiffness=None).solve()
        assert row["status"] == "ok", row["reason"]
        assert row["stiffness"] == pytest.approx(done.stiffness, rel=1e-12)
        assert row["eps"] == pytest.approx(done.eps, rel=1e-12)
        assert row["vartheta0"] == pytest.approx(done.vartheta0, rel=1e-12)
        alone = pv.perturbation(0.05, eps=done.eps, vartheta0=done.vartheta0, theta0=done.theta0, mode="release")
        assert row["apex_mean"] == pytest.approx(alone.release["apex"][0], rel=1e-10)
    failed = res.rows[2]
    assert failed["status"] == "failed" and "no ideal takeoff" in failed["reason"] and "`stiffness`" in failed["reason"]
    assert math.isnan(failed["stiffness"])
    si = res.to_physical(_athlete(stiffness=None))
    assert [r["stiffness_N_per_m"] for r in si[:2]] == pytest.approx([r["stiffness"] for r in res.rows[:2]], rel=1e-12)
    assert si[0]["speed_mps"] == pytest.approx(9.0, rel=1e-12)


def test_an_unknown_plant_angle_is_solved_at_each_swept_stiffness():
    res = pv.sweep({"stiffness": [1400.0, 1600.0]}, vaulter=_athlete(plant_angle=None), method="pm1")
    for row in res.rows:
        done = _athlete(plant_angle=None, stiffness=row["stiffness"]).solve()
        assert row["plant_angle"] == pytest.approx(done.plant_angle, rel=1e-12)
        assert row["theta0"] == pytest.approx(done.plant_angle, rel=1e-12)


def test_the_command_line_sweeps_speed_with_the_pole_solved_at_each_point(capsys):
    from polevault import cli

    assert cli.main(["sweep", "--grid", "speed=9,9.5", "--preset", "elite-men", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "stiffness_N_per_m" in out
    for speed in (9.0, 9.5):
        k = pv.Vaulter.preset("elite-men", speed=speed).solve().stiffness
        assert f"{k:.6g}" in out


def test_the_si_heat_map_is_in_the_athletes_units():
    pytest.importorskip("matplotlib")
    from polevault.plots import sweep as sweep_plots

    grid = {"stiffness": [1300.0, 1700.0], "plant_angle": [math.radians(28), math.radians(32)]}
    res = pv.sweep(grid, vaulter=_athlete(), method="pm1")
    fig = sweep_plots.heatmap_figure(res, "apex_mean_m", vaulter=_athlete())
    ax, bar = (a for a in fig.axes)
    assert ax.get_xlabel() == "stiffness (N/m)" and ax.get_ylabel() == "plant angle (deg)"
    assert ax.get_ylim() == pytest.approx((26.0, 34.0))  # cells about 28 and 32 degrees, not radians
    assert bar.get_ylabel() == "apex mean (m)"
    assert sweep_plots.value_label("apex_std") == "apex std (over $R_0$)"
    assert sweep_plots.value_label("speed_mps") == "speed (m/s)"
