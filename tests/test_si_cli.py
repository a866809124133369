"""`polevault clearance` and `polevault optimize` with the vaulter in SI: the bar, bounds and answers in SI
units, the same as the API with ``vaulter=``."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import polevault as pv
from polevault import cli

SI = ["--mass", "80", "--pole-length", "5", "--speed", "9.5", "--plant-angle", "30deg"]


def test_the_si_clearance_is_the_api_with_the_vaulter(capsys):
    assert cli.main(["clearance", "6.8", *SI, "--method", "collocation", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    v = pv.Vaulter(mass=80, pole_length=5.0, speed=9.5, plant_angle=math.radians(30), stiffness=None)
    want = pv.clearance_probability(6.8, vaulter=v, method="collocation", sigma=0.05)
    assert got["physical"]["p"] == want.p and got["physical"]["height_m"] == pytest.approx(6.8, rel=1e-15)
    assert got["nondimensional"]["unit"] == "R0" and got["nondimensional"]["height"] == want.height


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


# --- every command with the nominal parameters takes the vaulter in SI --------------------------------------
# A complete athlete (no solve: fast) whose nondimensional parameters are written out here, independently of
# polevault.athlete.units: eps = m g / (k R0), vartheta0 = V0 / (R0 sqrt(k/m)); back to SI, lengths times R0, times
# times sqrt(m/k), speeds times R0 sqrt(k/m).
M, R0, V0, K, G = 80.0, 5.0, 9.5, 1500.0, 9.81
ANGLE = math.radians(30)
FULL = ["--mass", "80", "--pole-length", "5", "--speed", "9.5", "--plant-angle", "30deg", "--stiffness", "1500"]
EPS, VT0 = M * G / (K * R0), V0 / (R0 * math.sqrt(K / M))
T_SCALE, V_SCALE = math.sqrt(M / K), R0 * math.sqrt(K / M)
SI_OF = {"tau_f": T_SCALE, "x_f": R0, "y_f": R0, "xdot_f": V_SCALE, "ydot_f": V_SCALE, "apex": R0}
SUFFIX = {"tau_f": "s", "x_f": "m", "y_f": "m", "xdot_f": "mps", "ydot_f": "mps", "apex": "m"}


def _csv(path) -> dict[str, list]:
    import csv

    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    return {k: [r[k] for r in rows] for k in rows[0]}


def _floats(values) -> list[float]:
    return [float(v) for v in values]


@pytest.mark.parametrize(
    "command, api",
    [
        (["pm", "--order", "1"], lambda **kw: pv.perturbation(order=1, **kw)),
        (["collocation", "--q", "3"], lambda **kw: pv.collocation(q=3, **kw)),
        (["mc", "--n", "200"], lambda **kw: pv.monte_carlo(n=200, seed=0, **kw)),
    ],
)
def test_the_si_moments_are_the_api_converted(command, api, tmp_path, capsys):
    argv = [*command, *FULL, "--mode", "release", "--sigma", "0.05", "--out", str(tmp_path), "--quiet"]
    argv = [a for a in argv if not (a == "--quiet" and command[0] != "mc")]
    assert cli.main(argv) == 0, capsys.readouterr().err
    printed = capsys.readouterr().out
    want = api(eps=EPS, theta0=ANGLE, vartheta0=VT0, mode="release", sigma=0.05)
    name = want.method
    got = _csv(tmp_path / f"{name}.csv")
    assert _floats(got["t_s"]) == pytest.approx(list(want.t * T_SCALE), rel=1e-12)
    for col in ("mean_x", "std_x", "mean_y", "std_y"):
        assert _floats(got[f"{col}_m"]) == pytest.approx(list(getattr(want, col) * R0), rel=1e-12, abs=1e-15)
        assert _floats(got[col]) == pytest.approx(list(getattr(want, col)), rel=1e-12, abs=1e-15)
    d = json.loads((tmp_path / f"{name}.json").read_text())
    assert d["physical"]["stiffness_N_per_m"] == K and d["nondimensional"]["problem"]["eps"] == pytest.approx(EPS)
    for out, factor in SI_OF.items():
        mean, std = d["physical"]["release"][f"{out}_{SUFFIX[out]}"]
        assert mean == pytest.approx(want.release[out][0] * factor, rel=1e-12)
        assert std == pytest.approx(want.release[out][1] * factor, rel=1e-12)
    apex_m = want.release["apex"][0] * R0
    assert f"{apex_m:.6f}" in printed and "(m)" in printed and "apex_m" in printed


def test_the_si_moments_solve_the_unknown(capsys):
    """The stiffness left out is the ideal takeoff's (the vaulter's solve()); the nominal vault is its."""
    si = ["--mass", "80", "--pole-length", "5", "--speed", "9.5", "--plant-angle", "30deg"]
    assert cli.main(["pm", *si, "--mode", "release"]) == 0
    printed = capsys.readouterr().out
    k = pv.Vaulter(M, R0, V0, ANGLE, None).solve().stiffness
    eps = M * G / (k * R0)
    want = pv.perturbation(order=1, eps=eps, theta0=ANGLE, mode="release")  # vartheta0: the ideal takeoff
    assert want.problem["vartheta0"] * R0 * math.sqrt(k / M) == pytest.approx(V0, rel=1e-9)
    assert f"{want.release['apex'][0] * R0:.6f}" in printed and f"{k:.2f} N/m" in printed


def test_the_si_sobol_is_the_api_converted(tmp_path, capsys):
    argv = ["sobol", *FULL, "--q", "3", "--outputs", "apex,tau_f,x", "--out", str(tmp_path)]
    assert cli.main(argv) == 0, capsys.readouterr().err
    printed = capsys.readouterr().out
    want = pv.sobol(method="collocation", q=3, outputs="apex,tau_f,x", eps=EPS, theta0=ANGLE, vartheta0=VT0)
    d = json.loads((tmp_path / "sobol.json").read_text())
    assert d["physical"]["variance_apex_m2"] == pytest.approx(want.variance["apex"] * R0**2, rel=1e-12)
    assert d["physical"]["variance_tau_f_s2"] == pytest.approx(want.variance["tau_f"] * T_SCALE**2, rel=1e-12)
    assert d["physical"]["first"]["apex"]["eps"] == pytest.approx(want.first["apex"]["eps"], rel=1e-12)
    table = _csv(tmp_path / "sobol.csv")
    si_of = dict(zip(table["output"], zip(table["output_si"], _floats(table["variance_si"]))))
    assert si_of["apex"] == ("apex_m", pytest.approx(want.variance["apex"] * R0**2, rel=1e-12))
    assert si_of["tau_f"] == ("tau_f_s", pytest.approx(want.variance["tau_f"] * T_SCALE**2, rel=1e-12))
    t = _csv(tmp_path / "sobol_t.csv")
    assert _floats(t["t_s"]) == pytest.approx(list(want.t * T_SCALE), rel=1e-12)
    assert f"{math.sqrt(want.variance['apex']) * R0:.4f} m" in printed


def test_the_si_sweep_is_the_api_converted(tmp_path, capsys):
    si = ["--mass", "80", "--pole-length", "5", "--plant-angle", "30deg"]  # the speed: ideal at each point
    argv = ["sweep", "--grid", "stiffness=1300:1700:3", "--grid", "sigma=0.03,0.05", *si, "--out", str(tmp_path)]
    assert cli.main([*argv, "--quiet"]) == 0, capsys.readouterr().err
    printed = capsys.readouterr().out
    got = _csv(tmp_path / "sweep.csv")
    assert len(got["stiffness_N_per_m"]) == 6
    for i, (k, sigma) in enumerate((k, s) for k in (1300.0, 1500.0, 1700.0) for s in (0.03, 0.05)):
        eps = M * G / (k * R0)
        tk = pv.solve_takeoff(eps, ANGLE)
        alone = pv.perturbation(sigma, eps=eps, theta0=ANGLE, vartheta0=tk.vartheta0, mode="release", t=[0.0])
        assert float(got["stiffness_N_per_m"][i]) == pytest.approx(k, rel=1e-12)
        assert float(got["speed_mps"][i]) == pytest.approx(tk.vartheta0 * R0 * math.sqrt(k / M), rel=1e-9)
        assert float(got["apex_mean_m"][i]) == pytest.approx(alone.release["apex"][0] * R0, rel=1e-10)
        assert float(got["apex_std_m"][i]) == pytest.approx(alone.release["apex"][1] * R0, rel=1e-10)
        assert float(got["release_time_s"][i]) == pytest.approx(tk.release_time * math.sqrt(M / k), rel=1e-9)
        assert float(got["sigma"][i]) == sigma and float(got["eps"][i]) == pytest.approx(eps, rel=1e-12)
        assert f"{alone.release['apex'][0] * R0:.6g}" in printed
    d = json.loads((tmp_path / "sweep.json").read_text())
    assert d["physical"][0]["stiffness_N_per_m"] == pytest.approx(1300.0) and d["nondimensional"]["rows"]
    assert (tmp_path / "sweep.png").stat().st_size > 0


def test_the_si_sweep_of_the_mass_converts_each_row_with_its_own_mass(capsys, tmp_path):
    """A swept mass changes every scale: each row in SI is its own athlete's (k = m g / (eps R0) with the row's m)."""
    argv = ["sweep", "--grid", "mass=70,90", "--pole-length", "5", "--speed", "9.5", "--plant-angle", "30deg"]
    assert cli.main([*argv, "--stiffness", "1500", "--out", str(tmp_path), "--quiet"]) == 0
    got = _csv(tmp_path / "sweep.csv")
    for i, m in enumerate((70.0, 90.0)):
        eps, vt0 = m * G / (K * R0), V0 / (R0 * math.sqrt(K / m))
        assert float(got["stiffness_N_per_m"][i]) == pytest.approx(K, rel=1e-12)
        assert float(got["speed_mps"][i]) == pytest.approx(V0, rel=1e-12)
        alone = pv.perturbation(0.05, eps=eps, theta0=ANGLE, vartheta0=vt0, mode="release", t=[0.0])
        assert float(got["apex_mean_m"][i]) == pytest.approx(alone.release["apex"][0] * R0, rel=1e-10)


# --- bad SI input and mixing: exit 2, one line naming the option -------------------------------------------
BAD = [
    (["--mass", "-80", "--pole-length", "5", "--speed", "9.5", "--plant-angle", "30deg"], "`mass` must be > 0"),
    (["--mass", "80", "--pole-length", "5", "--speed", "9.5", "--plant-angle", "100deg"], "`plant_angle` must be in"),
    (["--mass", "80", "--pole-length", "5", "--speed", "9.5"], "missing: --plant-angle, --stiffness"),
    ([*FULL, "--eps", "0.1"], r"--mass \(SI\) cannot be mixed with --eps"),
    ([*FULL, "--theta0", "30deg"], r"cannot be mixed with --theta0"),
]
COMMANDS = [["mc", "--n", "100"], ["pm"], ["collocation"], ["sobol"], ["sweep", "--grid", "sigma=0.03,0.05"]]
#: the commands that take the vaulter through the API's ``vaulter=`` (their results in SI are tested above)
API_VAULTER = [["clearance", "6.8", "--method", "pm1"], ["optimize", "--check-n", "0"]]


@pytest.mark.parametrize("command", COMMANDS + API_VAULTER, ids=lambda c: c[0])
@pytest.mark.parametrize("args, match", BAD, ids=("negative-mass", "100deg", "two-unknowns", "eps", "theta0"))
def test_bad_si_input_is_one_line(command, args, match, capsys, tmp_path):
    import re

    assert cli.main([*command, *args, "--out", str(tmp_path / "o")]) == 2
    out = capsys.readouterr()
    assert out.out == "" and out.err.count("\n") == 1 and re.search(match, out.err), out.err
    assert out.err.startswith(f"polevault {command[0]}: error: ")
    assert not (tmp_path / "o").exists()  # found before anything is computed or written


@pytest.mark.parametrize(
    "grid, match",
    [
        ("eps=0.08,0.1", r"--grid eps \(nondimensional\) cannot be mixed with the SI options"),
        ("stiffness=-5,1000", r"`grid\['stiffness'\]` must be > 0 N/m, got -5.0"),
    ],
)
def test_a_bad_si_sweep_is_one_line(grid, match, capsys):
    import re

    assert cli.main(["sweep", "--grid", grid, "--preset", "elite-men"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and re.search(match, err), err


def test_a_swept_quantity_is_not_also_an_option(capsys):
    assert cli.main(["sweep", "--grid", "stiffness=1000,1200", *FULL]) == 2
    assert "--stiffness is given and is also swept (--grid stiffness=...)" in capsys.readouterr().err


@pytest.mark.parametrize("command", COMMANDS + API_VAULTER, ids=lambda c: c[0])
def test_the_human_range_warning_is_one_line(command, capsys):
    argv = [*command, "--mass", "150", "--pole-length", "5", "--speed", "9.5", "--plant-angle", "30deg"]
    assert (
        cli.main([*argv, "--stiffness", "2800", *(["--quiet"] if command[0] in ("mc", "sweep", "sobol") else [])]) == 0
    )
    err = capsys.readouterr().err.splitlines()
    warned = [line for line in err if "`mass` = 150 kg is outside the human range" in line]
    assert len(warned) == 1 and warned[0].startswith(f"polevault {command[0]}: warning: "), err


def test_sweep_to_physical_converts_a_swept_mass_with_each_rows_mass():
    """The API under the CLI: a row of mass m has k = m g / (eps R0), not the vaulter's mass."""
    v = pv.Vaulter(M, R0, V0, ANGLE, K)
    rows = pv.sweep({"mass": [60.0, 100.0], "pole_length": [4.5]}, vaulter=v, method="pm1").to_physical(v)
    for row, m in zip(rows, (60.0, 100.0)):
        assert row["stiffness_N_per_m"] == pytest.approx(K, rel=1e-12) and row["speed_mps"] == pytest.approx(V0)
        eps, vt0 = m * G / (K * 4.5), V0 / (4.5 * math.sqrt(K / m))
        alone = pv.perturbation(eps=eps, theta0=ANGLE, vartheta0=vt0, mode="release", t=[0.0])
        assert row["release_time_s"] == pytest.approx(alone.release["tau_f"][0] * math.sqrt(m / K), rel=1e-9)
        assert row["apex_mean_m"] == pytest.approx(alone.release["apex"][0] * 4.5, rel=1e-10)


# --- figures in metres, seconds and the design's units ------------------------------------------------------
@pytest.fixture
def figures(monkeypatch):
    """The figures the CLI saves (matplotlib objects, inspected instead of the image)."""
    from polevault.plots import figures as plots

    saved = []
    monkeypatch.setattr(plots, "save", lambda fig, path, stage=None: saved.append(fig))
    return saved


def test_the_si_takeoff_figure_is_in_metres(figures, tmp_path, capsys):
    si = ["--mass", "80", "--pole-length", "5", "--speed", "9.5", "--plant-angle", "30deg"]
    assert cli.main(["takeoff", *si, "--plot", str(tmp_path / "t.png")]) == 0
    (ax,) = figures[0].axes
    assert "(m)" in ax.get_xlabel() and "(m)" in ax.get_ylabel()
    [apex] = [line for line in ax.lines if line.get_marker() == "*"]
    # the ideal takeoff's apex by energy conservation, V^2 / (2 g) + R0 sin(theta0)
    assert apex.get_ydata()[0] == pytest.approx(V0**2 / (2 * G) + R0 * math.sin(ANGLE), rel=1e-6)
    assert max(line.get_ydata().max() for line in ax.lines) == pytest.approx(apex.get_ydata()[0], rel=1e-12)


def test_the_si_optimize_figure_is_in_the_designs_units(figures, tmp_path, capsys):
    argv = ["optimize", *FULL, "--design", "plant_angle,stiffness", "--bounds", "plant_angle=20deg:40deg"]
    assert cli.main([*argv, "--check-n", "0", "--plot", str(tmp_path / "o.png"), "--json"]) == 0
    got = json.loads(capsys.readouterr().out)["nondimensional"]
    left, right = figures[0].axes
    assert left.get_xlabel() == "plant angle (deg)" and right.get_xlabel() == "pole stiffness k (N/m)"
    assert "(m)" in left.get_ylabel()
    [star] = [line for line in left.lines if line.get_marker() == "*"]
    assert star.get_xdata()[0] == pytest.approx(math.degrees(got["x"]["theta0"]), rel=1e-12)
    assert star.get_ydata()[0] == pytest.approx(got["objective"] * R0, rel=1e-12)
    [star] = [line for line in right.lines if line.get_marker() == "*"]
    assert star.get_xdata()[0] == pytest.approx(M * G / (got["x"]["eps"] * R0), rel=1e-12)  # k = m g / (eps R0)
    grid = np.asarray(got["profiles"]["eps"]["grid"])
    profile = right.lines[0]
    assert profile.get_xdata() == pytest.approx(M * G / (grid * R0), rel=1e-12)
    assert profile.get_ydata() == pytest.approx(np.asarray(got["profiles"]["eps"]["objective"]) * R0, rel=1e-12)


def test_the_si_sweep_heat_map_is_in_si(figures, tmp_path, capsys):
    si = ["--mass", "80", "--pole-length", "5", "--speed", "9.5"]
    argv = ["sweep", "--grid", "stiffness=1400,1600", "--grid", "plant_angle=28deg,32deg", *si]
    assert cli.main([*argv, "--out", str(tmp_path), "--quiet"]) == 0
    (ax, _colorbar) = figures[0].axes
    assert ax.get_xlabel() == "stiffness (N/m)" and ax.get_ylabel() == "plant angle (deg)"
    z = np.asarray(ax.collections[0].get_array()).reshape(2, 2)  # rows: plant angle, columns: stiffness
    for j, k in enumerate((1400.0, 1600.0)):
        for i, deg in enumerate((28.0, 32.0)):
            eps, vt0 = M * G / (k * R0), V0 / (R0 * math.sqrt(k / M))
            alone = pv.perturbation(eps=eps, theta0=math.radians(deg), vartheta0=vt0, mode="release", t=[0.0])
            assert z[i, j] == pytest.approx(alone.release["apex"][0] * R0, rel=1e-10)


def test_the_si_optimize_file_carries_si_and_the_models_numbers(tmp_path, capsys):
    out = tmp_path / "o.json"
    argv = ["optimize", *FULL, "--design", "stiffness", "--bounds", "stiffness=1000:2500", "--check-n", "0"]
    assert cli.main([*argv, "--out", str(out)]) == 0
    d = json.loads(out.read_text())
    eps = d["nondimensional"]["x"]["eps"]
    assert d["physical"]["x"]["stiffness_N_per_m"] == pytest.approx(M * G / (eps * R0), rel=1e-12)
    assert d["physical"]["objective_m"] == pytest.approx(d["nondimensional"]["objective"] * R0, rel=1e-12)
    assert f"{d['physical']['objective_m']:.4f} m" in capsys.readouterr().out


def test_the_si_map_is_one_athletes_stiffness_by_plant_angle(tmp_path, capsys):
    """`polevault map --mass --pole-length --stiffness A:B:N --plant-angle A:B:N`: each point's run-up speed is
    solve_takeoff's vartheta0 at eps = m g / (k R0) times R0 sqrt(k / m), and its apex the energy's
    V^2 / (2 g) + R0 sin(theta0) (the ideal takeoff has x' = 0 at release)."""
    import csv
    import math

    from polevault import cli
    from polevault.model.takeoff import solve_takeoff

    mass, length, g = 80.0, 5.0, 9.81
    out = tmp_path / "map"
    args = ["map", "--mass", "80", "--pole-length", "5", "--stiffness", "1500:2000:2", "--plant-angle"]
    assert cli.main([*args, "28deg:30deg:2", "--out", str(out)]) == 0
    assert "m/s" in capsys.readouterr().out
    rows = list(csv.DictReader((out / "takeoff_map.csv").open()))
    assert len(rows) == 4
    for row in rows:
        k, theta0 = float(row["stiffness_N_per_m"]), math.radians(float(row["plant_angle_deg"]))
        speed = solve_takeoff(mass * g / (k * length), theta0).vartheta0 * length * math.sqrt(k / mass)
        assert float(row["speed_mps"]) == pytest.approx(speed, rel=1e-9)
        apex = speed**2 / (2 * g) + length * math.sin(theta0)
        assert float(row["apex_height_m"]) == pytest.approx(apex, rel=1e-6)


@pytest.mark.parametrize(
    "extra, words",
    [
        (["--eps", "0.1:0.2:2", "--mass", "80"], "either --eps/--theta0"),
        (["--mass", "80", "--stiffness", "1000:2000:2", "--plant-angle", "30deg"], "missing --pole-length"),
        (["--mass", "-80", "--pole-length", "5", "--stiffness", "1000:2000:2", "--plant-angle", "30deg"], "mass"),
    ],
)
def test_a_bad_si_map_is_one_line(tmp_path, capsys, extra, words):
    from polevault import cli

    out = tmp_path / "never"
    assert cli.main(["map", *extra, "--out", str(out)]) == cli.EXIT_USAGE
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0]
    assert not out.exists()
