"""Sweeps: one row per grid point, equal to the driver called on that point's Study; failures kept."""

from __future__ import annotations

import json
import math
import re
import sys

import numpy as np
import pytest

import polevault as pv
from polevault import cli
from polevault.design import sweeps
from polevault.runtime import extras

EPS = [0.08, 0.1, 0.12]
THETA = [math.radians(25), math.radians(30), math.radians(35)]


@pytest.fixture(scope="module")
def pm1_3x3():
    return pv.sweep({"eps": EPS, "theta0": THETA}, method="pm1", outputs=("apex", "tau_f", "y"))


@pytest.fixture(scope="module")
def with_failures():
    # theta0 = 1.5 rad has no ideal takeoff; eps = 1.2 is outside the model's domain [0.001, 1)
    return pv.sweep({"eps": [0.1, 1.2], "theta0": [THETA[1], 1.5]}, method="pm1")


def test_3x3_rows_equal_individual_calls(pm1_3x3):
    res = pm1_3x3
    assert len(res.rows) == 9
    assert res.columns == sweeps.columns(["eps", "theta0"], ("apex", "tau_f", "y"))
    for row, (eps, theta0) in zip(res.rows, [(e, t) for e in EPS for t in THETA]):
        study = pv.Study(eps=eps, theta0=theta0, mode="release")
        ref = pv.perturbation(study, order=1)
        assert (row["eps"], row["theta0"], row["status"], row["reason"]) == (eps, theta0, "ok", "")
        assert row["vartheta0"] == study.nominal["vartheta0"]
        assert (row["apex_mean"], row["apex_std"]) == ref.release["apex"]
        assert (row["tau_f_mean"], row["tau_f_std"]) == ref.release["tau_f"]
        assert (row["y_mean"], row["y_std"]) == (ref.mean_y[-1], ref.std_y[-1])
        # the takeoff columns against the takeoff solver (its own Newton solve and release location)
        tk = pv.solve_takeoff(eps, theta0)
        assert row["vartheta0"] == pytest.approx(tk.vartheta0, abs=1e-9)
        assert row["release_time"] == pytest.approx(tk.release_time, abs=1e-9)
        assert row["apex"] == pytest.approx(tk.apex_height, abs=1e-9)


@pytest.mark.parametrize("method", ["pm2", "collocation", "mc"])
def test_other_methods_equal_their_driver(method):
    res = pv.sweep({"sigma": [0.02, 0.05]}, method=method, n=300, q=3, seed=4, outputs=("apex",))
    for row, sigma in zip(res.rows, [0.02, 0.05]):
        study = pv.Study(sigma, mode="release")
        ref = {
            "pm2": lambda: pv.perturbation(study, order=2),
            "collocation": lambda: pv.collocation(study, q=3),
            "mc": lambda: pv.monte_carlo(study, 300, seed=4),
        }[method]()
        assert (row["sigma"], row["status"]) == (sigma, "ok")
        assert (row["apex_mean"], row["apex_std"]) == ref.release["apex"]
        assert row["n_failed"] == ref.n_failed


def test_failing_points_are_reported_with_their_reason(with_failures):
    res = with_failures
    assert [(r["eps"], r["theta0"]) for r in res.rows] == [(0.1, THETA[1]), (0.1, 1.5), (1.2, THETA[1]), (1.2, 1.5)]
    assert [r["status"] for r in res.rows] == ["ok", "failed", "failed", "failed"]
    assert "no takeoff solution" in res.rows[1]["reason"]
    assert "`eps` must be in [0.001, 1), got 1.2" in res.rows[2]["reason"]
    assert res.failed == res.rows[1:]
    for r in res.failed:
        assert math.isnan(r["apex_mean"]) and math.isnan(r["apex_std"])
    assert math.isfinite(res.rows[0]["apex_mean"])
    assert res.to_dict()["rows"][1]["apex_mean"] is None  # JSON has no NaN
    json.dumps(res.to_dict(), allow_nan=False)


def test_a_spread_the_study_rejects_fails_that_point_only():
    res = pv.sweep({"sigma": [0.05, 0.7]}, method="pm1")
    assert [r["status"] for r in res.rows] == ["ok", "failed"]
    assert "`sigma` must be in [0, 0.5), got 0.7" in res.rows[1]["reason"]


def test_a_point_that_warns_keeps_its_values_and_the_warning():
    # at eps = 0.6, sigma = 0.15 puts 4.4e-6 of eps beyond 1: every method warns (stochastic.P_OUTSIDE_WARN)
    res = pv.sweep({"sigma": [0.15, 0.05]}, eps=0.6)
    with pytest.warns(RuntimeWarning, match="outside its domain") as caught:
        ref = pv.perturbation(pv.Study(0.15, eps=0.6, mode="release"), order=1)
    # and at eps = 0.6 PM1 is out of its range at either sigma (sigma 0.05: apex std 0.047 where collocation
    # q = 9 gives 0.316): each point's reason carries every warning it raised, in order
    assert [r["status"] for r in res.rows] == ["warning", "warning"]
    assert res.rows[0]["reason"].startswith(str(caught[0].message) + "; pm1 has left the range")
    assert res.rows[1]["reason"].startswith("pm1 has left the range of its Taylor expansion")
    assert (res.rows[0]["apex_mean"], res.rows[0]["apex_std"]) == ref.release["apex"]


def test_cv_keeps_each_distribution_kind():
    res = pv.sweep({"cv": [0.03]}, uncertain={"eps": "lognormal:0.1"}, method="pm1")
    ref = pv.perturbation(pv.Study(uncertain={"eps": pv.LogNormal(0.03)}, mode="release"), order=1)
    assert (res.rows[0]["apex_mean"], res.rows[0]["apex_std"]) == ref.release["apex"]


def test_a_registered_axis_is_a_grid_name(monkeypatch):
    def degrees(keywords, value):  # state under "_" reaches later axes, not the Study
        return {**keywords, "theta0": math.radians(value), "_unit": "deg"}

    monkeypatch.setitem(sweeps.AXES, "theta0_deg", sweeps.Axis("theta0_deg", "plant angle (deg)", degrees))
    res = pv.sweep({"theta0_deg": [25.0, 35.0]})
    ref = pv.sweep({"theta0": [math.radians(25.0), math.radians(35.0)]})
    assert [r["apex_mean"] for r in res.rows] == [r["apex_mean"] for r in ref.rows]
    assert res.rows[0]["theta0"] == math.radians(25.0)
    with pytest.raises(ValueError, match="exists already"):
        sweeps.register_axis(sweeps.Axis("eps", "again", degrees))


def test_rows_are_read_only(pm1_3x3):
    with pytest.raises(TypeError):
        pm1_3x3.rows[0]["apex_mean"] = 0.0


def test_to_pandas_round_trip(pm1_3x3, with_failures, tmp_path):
    pd = pytest.importorskip("pandas")
    for res in (pm1_3x3, with_failures):
        df = res.to_pandas()
        assert list(df.columns) == list(res.columns)
        assert len(df) == len(res.rows)
        for record, row in zip(df.to_dict("records"), res.rows):
            for c in res.columns:
                assert record[c] == row[c] or (
                    isinstance(row[c], float) and math.isnan(row[c]) and math.isnan(record[c])
                )
        # the CSV reads back into the same frame, floats exactly
        res.to_csv(tmp_path / "s.csv")
        back = pd.read_csv(tmp_path / "s.csv", keep_default_na=False, na_values=["nan"])
        pd.testing.assert_frame_equal(back, df, check_dtype=False)


def test_to_pandas_without_pandas_names_the_extra(pm1_3x3, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match=re.escape(extras.install_line("tables"))):  # a line that works as written
        pm1_3x3.to_pandas()


def test_csv_is_written_atomically(pm1_3x3, tmp_path, monkeypatch):
    path = tmp_path / "s.csv"
    path.write_text("previous\n")
    calls = []

    def failing(v):
        calls.append(v)
        if len(calls) > 20:  # half-way through the rows
            raise OSError("disk full")
        return repr(v) if isinstance(v, float) else str(v)

    monkeypatch.setattr(sweeps, "_csv_value", failing)
    with pytest.raises(OSError, match="disk full"):
        pm1_3x3.to_csv(path)
    assert path.read_text() == "previous\n"  # the old file intact, no partial one
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.csv"]  # no temporary file left


def test_heatmap_file_written(pm1_3x3, with_failures, tmp_path):
    for res, name in ((pm1_3x3, "a.png"), (with_failures, "b.svg")):
        res.heatmap("apex_std", tmp_path / name)
        assert (tmp_path / name).stat().st_size > 1000
    assert (tmp_path / "a.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png", "b.svg"]


def test_heatmap_values_are_the_rows(pm1_3x3):
    from polevault.plots.sweep import table

    xname, yname, xs, ys, z, failed = table(pm1_3x3, "apex_mean")
    assert (xname, yname) == ("eps", "theta0")
    assert z.shape == (3, 3) and not failed.any()
    assert z[2, 0] == pm1_3x3.rows[2]["apex_mean"]  # eps = 0.08, theta0 = 35 deg


def test_heatmap_needs_two_swept_parameters(tmp_path):
    res = pv.sweep({"eps": [0.1, 0.12], "theta0": [THETA[1]]})
    with pytest.raises(ValueError, match="exactly two swept parameters"):
        res.heatmap("apex_mean", tmp_path / "h.png")
    assert not (tmp_path / "h.png").exists()


@pytest.mark.parametrize(
    "grid, match",
    [
        ({"height": [70.0]}, r"`grid` names an unknown parameter 'height'"),
        ({"eps": []}, r"`grid\['eps'\]` must be a non-empty sequence"),
        ({"eps": 0.1}, r"`grid\['eps'\]` must be a non-empty sequence"),
        ({"eps": [0.1, math.nan]}, r"`grid\['eps'\]` must hold finite real numbers, got nan"),
        ({"theta0": [0.5, math.inf]}, r"`grid\['theta0'\]` must hold finite real numbers, got inf"),
        ({"eps": [np.float64(0.1), True]}, r"`grid\['eps'\]` must hold finite real numbers, got True"),
        ({}, r"`grid` must map parameter names"),
        ([0.1, 0.2], r"`grid` must map parameter names"),
        ({"eps": np.array(0.1)}, r"`grid\['eps'\]` must be a non-empty sequence"),
        # a 2-D axis was flattened into points its rows could not label
        ({"eps": [[0.1, 0.2]]}, r"`grid\['eps'\]` must be a one-dimensional sequence of numbers, .*shape \(1, 2\)"),
        ({"eps": np.array([[0.1], [0.2]])}, r"`grid\['eps'\]` must be a one-dimensional .*shape \(2, 1\)"),
        # the row said sigma = 0.02 and the point ran at cv = 5 %
        ({"sigma": [0.02], "cv": [0.05]}, r"`grid` sweeps 'sigma' and 'cv', which set the same `sigma`: sweep one"),
        ({"cv": [0.05], "sigma": [0.02]}, r"`grid` sweeps 'sigma' and 'cv', which set the same"),
    ],
)
def test_bad_grid_raises_naming_grid(grid, match):
    with pytest.raises(ValueError, match=match):
        pv.sweep(grid)


def test_a_vaulter_sweep_refuses_a_model_parameter_axis():
    """The row said eps = 0.2 beside the vartheta0 of the swept stiffness; the point ran at eps = 0.2."""
    v = pv.Vaulter(mass=80, pole_length=5.0, speed=9.5, plant_angle=math.radians(30), stiffness=None)
    for grid in ({"stiffness": [1500.0], "eps": [0.2]}, {"eps": [0.2], "stiffness": [1500.0]}):
        with pytest.raises(ValueError, match=r"`grid` sweeps 'eps', but `vaulter` fixes eps, vartheta0 and theta0"):
            pv.sweep(grid, vaulter=v)


def test_cli_sigma_and_cv_axes_together_are_a_usage_error(capsys):
    assert cli.main(["sweep", "--grid", "sigma=0.02", "--grid", "cv=0.05"]) == 2
    assert "`grid` sweeps 'sigma' and 'cv'" in capsys.readouterr().err


def test_a_swept_name_cannot_be_given_as_a_keyword_too():
    with pytest.raises(ValueError, match=r"`grid` sweeps 'eps', so `eps` cannot be given too"):
        pv.sweep({"eps": [0.1]}, eps=0.2)


def test_bad_arguments_raise_before_any_point():
    with pytest.raises(ValueError, match=r"`method` must be one of"):
        pv.sweep({"eps": [0.1]}, method="pm3")
    with pytest.raises(ValueError, match=r"needs mode='release'"):
        pv.sweep({"eps": [0.1]}, mode="spring", outputs=("apex",))
    with pytest.raises(ValueError, match=r"`outputs` must be one of"):
        pv.sweep({"eps": [0.1]}, outputs=("height",))
    with pytest.raises(ValueError, match=r"`progress` must be True, False or None \(auto\), got 1"):
        pv.sweep({"eps": [0.1]}, progress=1)


def test_client_without_dask_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(ImportError, match=re.escape(extras.install_line("distributed"))):
        pv.sweep({"eps": [0.1]}, client=object())


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        distributed.Client(cluster) as c,
    ):
        yield c


def test_local_cluster_rows_equal_local(pm1_3x3, with_failures, client):
    on_cluster = pv.sweep({"eps": EPS, "theta0": THETA}, method="pm1", outputs=("apex", "tau_f", "y"), client=client)
    assert on_cluster == pm1_3x3  # every row, column and the grid (elapsed_s aside)
    failing = pv.sweep({"eps": [0.1, 1.2], "theta0": [THETA[1], 1.5]}, method="pm1", client=client)
    assert [r["reason"] for r in failing.rows] == [r["reason"] for r in with_failures.rows]
    for a, b in zip(failing.rows, with_failures.rows):
        assert all(a[c] == b[c] or (a[c] != a[c] and b[c] != b[c]) for c in failing.columns)  # NaN == NaN


def test_the_same_sweep_again_on_one_client_gives_the_same_rows(client):
    """The points were scattered under a key hashed from their contents, so the next identical sweep got
    the same key, and the previous sweep's release of it cancelled the new one's tasks (6 of 8 repeats
    failed with "'FutureCancelledError' object is not iterable": a cancelled task's error handed on as
    its rows)."""
    grid = {"eps": [0.09, 0.1, 0.11], "vartheta0": [0.42, 0.43]}
    local = pv.sweep(grid, method="pm1")
    for _ in range(4):
        assert pv.sweep(grid, method="pm1", client=client).rows == local.rows


def test_cli_writes_csv_json_and_heatmap(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["sweep", "--grid", "eps=0.08:0.12:3", "--grid", "theta0=25deg:35deg:3", "--outputs", "apex,y"]
    assert cli.main([*argv, "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["sweep.csv", "sweep.json", "sweep.png"]
    data = json.loads((out / "sweep.json").read_text())
    assert len(data["rows"]) == 9 and data["grid"]["theta0"][0] == pytest.approx(math.radians(25))
    assert "apex_mean" in capsys.readouterr().out
    assert cli.main(["sweep", "--grid", "eps=0.08,0.1", "--out", str(tmp_path / "one")]) == 0
    assert sorted(p.name for p in (tmp_path / "one").iterdir()) == ["sweep.csv", "sweep.json"]  # no heat map


@pytest.mark.parametrize(
    "grid, match",
    [
        ("eps=0.1:0.2", r"`--grid` eps must be A:B:N"),
        ("eps=0.1:0.2:2.5", r"whole number N >= 1"),
        ("eps", r"`--grid` must be NAME=A:B:N"),
        ("spin=1,2", r"`grid` names an unknown parameter 'spin'"),
    ],
)
def test_cli_bad_grid_is_a_usage_error(grid, match, tmp_path, capsys):
    assert cli.main(["sweep", "--grid", grid, "--out", str(tmp_path / "o")]) == cli.EXIT_USAGE
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
