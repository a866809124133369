"""Takeoff maps: every point is the takeoff solve_takeoff returns (or a status where it raises), the SI
variant, the status table, bad input, the figure and the CLI."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

import polevault
from polevault import cli
from polevault.maps import point_search
from polevault.maps import takeoff_map as tm
from polevault.model.takeoff import AmbiguousTakeoff, NoTakeoff, solve_takeoff
from polevault.plots import takeoff_map as map_files

#: a grid crossing every outcome: takeoffs, no sign change, sign changes only at jumps, two takeoffs
EPS = np.linspace(0.02, 0.5, 6)
THETA0 = np.radians(np.linspace(10.0, 80.0, 5))
#: a grid around the paper's point, where every point has one takeoff
NEAR_EPS = np.linspace(0.06, 0.16, 7)
NEAR_THETA0 = np.radians(np.linspace(24.0, 38.0, 6))


@pytest.fixture(scope="module")
def wide():
    return polevault.takeoff_map(EPS, THETA0, search="scan")


def _expected(e: float, th: float):
    """('ok', Takeoff) or (status the map must report, the exception solve_takeoff raised)."""
    try:
        return "ok", solve_takeoff(e, th)
    except AmbiguousTakeoff as err:
        return tm.MapStatus.AMBIGUOUS, err
    except NoTakeoff as err:
        jumps = "only across discontinuities" in str(err)
        return (tm.MapStatus.DISCONTINUOUS if jumps else tm.MapStatus.NO_SIGN_CHANGE), err


def test_every_point_is_solve_takeoffs_result_or_names_why_it_raises(wide):
    kinds = set()
    for i, e in enumerate(EPS):
        for j, th in enumerate(THETA0):
            kind, got = _expected(float(e), float(th))
            kinds.add(kind)
            if kind == "ok":
                assert wide.status[i, j] == 0, (e, th, wide.reason(i, j))
                assert abs(wide.vartheta0[i, j] - got.vartheta0) <= 1e-10
                assert abs(wide.release_time[i, j] - got.release_time) <= 1e-10
                assert abs(wide.apex_height[i, j] - got.apex_height) <= 1e-10
                assert abs(wide.spring_peak_height[i, j] - got.spring_peak_height) <= 1e-10
                assert abs(wide.spring_peak_time[i, j] - got.spring_peak_time) <= 1e-10
                assert wide.roots[i, j] == 1
            else:
                assert wide.status[i, j] == kind, (e, th, str(got))
                for name in ("vartheta0", "release_time", "apex_height", "spring_peak_height"):
                    assert math.isnan(getattr(wide, name)[i, j]), name
                if kind == tm.MapStatus.AMBIGUOUS:
                    assert wide.roots[i, j] == len(got.roots)
    # the grid must exercise the failure statuses, or the test says nothing about them
    assert {"ok", tm.MapStatus.NO_SIGN_CHANGE, tm.MapStatus.DISCONTINUOUS, tm.MapStatus.AMBIGUOUS} <= kinds


def test_ideal_takeoff_turns_the_run_up_energy_into_height(wide):
    """eps h = vartheta0^2 / 2 + eps sin(theta0) at x'_f = 0 (energy conservation, independent of the search)."""
    ok = wide.status == 0
    E, T = np.meshgrid(wide.eps, wide.theta0, indexing="ij")
    closed = wide.vartheta0**2 / (2 * E) + np.sin(T)
    assert ok.sum() >= 10
    assert np.max(np.abs(wide.apex_height[ok] - closed[ok])) < 1e-8


def test_continuation_returns_the_scans_roots():
    scan = polevault.takeoff_map(NEAR_EPS, NEAR_THETA0, search="scan")
    cont = polevault.takeoff_map(NEAR_EPS, NEAR_THETA0, search="continuation")
    assert (scan.status == 0).all() and (cont.status == 0).all()
    assert scan.scanned.all() and cont.scanned.sum() == 1  # only the first point ran the full search
    for name in ("vartheta0", "release_time", "apex_height", "spring_peak_height", "spring_peak_time"):
        assert np.max(np.abs(getattr(cont, name) - getattr(scan, name))) <= 1e-10, name


def test_continuation_falls_back_to_the_full_search_beside_a_failure(wide):
    cont = polevault.takeoff_map(EPS, THETA0, search="continuation")
    assert np.array_equal(cont.status, wide.status)
    ok = wide.status == 0
    assert np.max(np.abs(cont.vartheta0[ok] - wide.vartheta0[ok])) <= 1e-10
    assert cont.scanned[~ok].all()


def test_status_table_results_read_only_and_json(wide):
    assert set(tm.MESSAGES) == {int(s) for s in tm.MapStatus}
    assert len(set(tm.MESSAGES.values())) == len(tm.MESSAGES)
    reasons = wide.reasons()
    assert sum(reasons.values()) == wide.status.size
    assert reasons[tm.MESSAGES[tm.MapStatus.OK]] == int((wide.status == 0).sum())
    assert wide.n_failed == int((wide.status != 0).sum())
    i, j = np.argwhere(wide.status == tm.MapStatus.AMBIGUOUS)[0]
    assert "ambiguous" in wide.reason(i, j)
    for name in ("eps", "theta0", "vartheta0", "release_time", "apex_height", "status", "roots"):
        arr = getattr(wide, name)
        assert arr.shape == ((len(EPS), len(THETA0)) if arr.ndim == 2 else arr.shape)
        with pytest.raises(ValueError):
            arr.flat[0] = 0
    d = json.loads(json.dumps(wide.to_dict()).replace("NaN", "null"))
    assert d["status"] == wide.status.tolist()
    assert d["messages"]["3"] == tm.MESSAGES[3]


def test_si_grid_for_one_athlete_and_to_physical():
    mass, length, g = 80.0, 5.0, 9.81
    k = np.array([1800.0, 2000.0, 2400.0])
    angles = np.radians([26.0, 30.0])
    si = polevault.takeoff_map(stiffness=k, plant_angle=angles, mass=mass, pole_length=length, g=g)
    eps = mass * g / (k * length)
    nd = polevault.takeoff_map(eps, angles)
    assert np.allclose(si.eps, eps, rtol=1e-15)
    assert np.array_equal(si.vartheta0, nd.vartheta0)
    phys = si.to_physical()  # the map's own athlete (its mass, pole length and g)
    assert np.allclose(phys["stiffness_N_per_m"], k, rtol=1e-14)
    speed = phys["speed_mps"]
    assert np.allclose(speed, si.vartheta0 * length * np.sqrt(k / mass)[:, None], rtol=1e-14)
    # energy in SI: the ideal release turns the run-up into height, h = V^2 / (2 g) + R0 sin(theta0)
    assert np.allclose(phys["apex_height_m"], speed**2 / (2 * g) + length * np.sin(angles)[None, :], atol=1e-7)
    assert np.allclose(phys["release_time_s"], si.release_time * np.sqrt(mass / k)[:, None], rtol=1e-14)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(eps=[], theta0=[0.5]), "eps"),
        (dict(eps=[0.1], theta0=np.empty(0)), "theta0"),
        (dict(eps=[0.1, math.nan], theta0=[0.5]), "eps"),
        (dict(eps=[0.1], theta0=[0.5, math.inf]), "theta0"),
        (dict(eps=[0.1, 1.5], theta0=[0.5]), "eps"),
        (dict(eps=[0.1], theta0=[math.pi / 2]), "theta0"),
        (dict(eps=[[0.1]], theta0=[0.5]), "eps"),
        (dict(eps="0.1", theta0=[0.5]), "eps"),
        (dict(eps=[0.1], theta0=[0.5], search="newton"), "search"),
        (dict(eps=[0.1], theta0=[0.5], dt=0.5), "dt"),
        (dict(eps=[0.1], theta0=[0.5], threads=0), "threads"),
        (dict(stiffness=[-1.0], plant_angle=[0.5], mass=80.0, pole_length=5.0), "stiffness"),
        (dict(stiffness=[2000.0], plant_angle=[0.5], mass=0.0, pole_length=5.0), "mass"),
        (dict(stiffness=[2000.0], plant_angle=[0.5], mass=80.0), "pole_length"),
        (dict(stiffness=[2000.0], plant_angle=[2.0], mass=80.0, pole_length=5.0), "plant_angle"),
        (dict(stiffness=[1.0], plant_angle=[0.5], mass=80.0, pole_length=5.0), "stiffness"),
        (dict(eps=[0.1], theta0=[0.5], stiffness=[2000.0], plant_angle=[0.5]), "stiffness"),
    ],
)
def test_bad_input_names_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=f"`{name}`"):
        polevault.takeoff_map(**kwargs)


def test_a_tol_as_large_as_the_jump_test_is_refused_as_in_solve_takeoff():
    """tol = 1.0 took every scanned point for a root (solve_takeoff listed 21 'solutions')."""
    with pytest.raises(ValueError, match=r"`tol` must be in \(0, 1e-06\) .*got 1\.0"):
        polevault.takeoff_map([0.1], [0.5], tol=1.0)


def test_bad_value_message_shows_plain_numbers_and_the_index():
    with pytest.raises(ValueError, match=r"`eps` must be in \[0.001, 1\), got 1.5 \(at eps\[1\]\)"):
        polevault.takeoff_map(np.array([0.1, 1.5]), [0.5])


def test_write_map_writes_the_figure_json_and_csv(wide, tmp_path):
    paths = map_files.write_map(wide, tmp_path / "new")
    assert [p.name for p in paths] == list(map_files.FILES)
    assert paths[2].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = list(csv.DictReader(paths[1].open()))
    assert len(rows) == wide.status.size
    failed = [r for r in rows if r["status"] != "0"]
    assert failed and all(r["vartheta0"] == "nan" and r["reason"] == tm.MESSAGES[int(r["status"])] for r in failed)
    assert json.loads(paths[0].read_text().replace("NaN", "null"))["eps"] == wide.eps.tolist()


def test_cli_map_writes_its_files_and_reports_bad_ranges(tmp_path, capsys):
    out = tmp_path / "map"
    assert cli.main(["map", "--eps", "0.1:0.12:2", "--theta0", "30deg:32deg:2", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "4 point(s)" in text and "ideal takeoff found" in text
    rows = list(csv.DictReader((out / "takeoff_map.csv").open()))
    want = solve_takeoff(0.12, math.radians(32.0)).vartheta0
    assert abs(float(rows[-1]["vartheta0"]) - want) <= 1e-10
    assert (out / "takeoff_map.png").stat().st_size > 0
    assert cli.main(["map", "--eps", "0.1:0.2", "--theta0", "30deg"]) == cli.EXIT_USAGE
    assert "`--eps` must be A:B:N" in capsys.readouterr().err
    assert cli.main(["map", "--eps", "0.1", "--theta0", "30:35:2"]) == cli.EXIT_USAGE
    assert "for degrees write 30deg" in capsys.readouterr().err


@pytest.mark.parametrize(
    "p", [(0.1, 0.4317938021807958, math.pi / 6), (0.05, 1.2, 0.4), (0.3, 0.9, 1.2), (0.6, 0.2, 0.2)]
)
def test_spring_peak_kernel_is_takeoffs_spring_peak(p):
    """The kernel stops at the turn only where the energy rules out a later failure; elsewhere it runs
    the segment out, and fails exactly where takeoff.spring_peak raises."""
    from polevault.model import integrate, march
    from polevault.model.takeoff import spring_peak

    n = march.uniform_count(30.0, 1e-3)
    ok, t, y = point_search._spring_peak(*p, n, 30.0 / n, 30.0)
    try:
        want = spring_peak(np.array(p))
    except integrate.IntegrationError:
        assert not ok
        return
    assert ok and abs(t - want[0]) <= 1e-12 and abs(y - want[1]) <= 1e-12
