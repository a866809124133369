"""Command line: ``polevault sobol`` and the --dist / --correlation options of every stochastic command."""

from __future__ import annotations

import csv
import importlib
import json
import math

import numpy as np
import pytest

import polevault as pv
from polevault import cli
from polevault.model.kernels import RELEASE_NAMES

THREE = ("eps", "vartheta0", "theta0")
V0 = 0.4318  # a run-up speed near the ideal one: skips the takeoff solve
COMPUTE = {
    "mc": ("polevault.uncertainty.montecarlo", "monte_carlo"),
    "pm": ("polevault.uncertainty.perturbation", "perturbation"),
    "collocation": ("polevault.uncertainty.collocation", "collocation"),
    "sobol": ("polevault.uncertainty.sobol", "indices"),  # sobol() checks its arguments, then indices() computes
}


def _exit(argv) -> int:
    try:
        return cli.main(argv)
    except SystemExit as stop:
        return stop.code


def _one_line(capsys, prefix: str) -> str:
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, f"expected one line on stderr, got:\n{captured.err}"
    assert lines[0].startswith(prefix), lines[0]
    assert "Traceback" not in captured.err
    return lines[0]


@pytest.fixture
def no_compute(monkeypatch):
    """Make a command's computation fail loudly: its errors must be found before it starts."""

    def forbid(command):
        module, name = COMPUTE[command]

        def computed(*args, **kwargs):
            raise AssertionError(f"{command} started computing before rejecting its arguments")

        monkeypatch.setattr(importlib.import_module(module), name, computed)

    return forbid


# --- polevault sobol -----------------------------------------------------------------------------------


def test_sobol_collocation_prints_and_writes_what_the_library_returns(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["sobol", "--random", "eps,vartheta0,theta0", "--q", "4", "--dt", "1e-2", "--vartheta0", str(V0)]
    assert cli.main(argv + ["--out", str(out)]) == 0
    printed = capsys.readouterr().out
    ref = pv.sobol(0.05, random=THREE, q=4, dt=1e-2, vartheta0=V0)
    assert sorted(p.name for p in out.iterdir()) == ["sobol.csv", "sobol.json", "sobol_t.csv"]
    data = json.loads((out / "sobol.json").read_text())
    assert data["first"] == json.loads(json.dumps(ref.to_dict()))["first"]
    assert data["method"] == "collocation" and data["q"] == 4 and data["n"] == 64
    with open(out / "sobol.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [(r["output"], r["param"]) for r in rows] == [(o, p) for o in RELEASE_NAMES for p in THREE]
    for r in rows:
        assert float(r["first"]) == ref.first[r["output"]][r["param"]]  # repr round-trips exactly
        assert float(r["total"]) == ref.total[r["output"]][r["param"]]
    grid = np.loadtxt(out / "sobol_t.csv", delimiter=",", skiprows=1)
    header = (out / "sobol_t.csv").read_text().splitlines()[0].split(",")
    np.testing.assert_array_equal(grid[:, 0], ref.t)
    np.testing.assert_allclose(grid[:, header.index("total_y_vartheta0")], ref.total["y"]["vartheta0"], rtol=1e-15)
    apex = next(line for line in printed.splitlines() if line.split()[:2] == ["apex", "eps"])
    assert float(apex.split()[2]) == pytest.approx(ref.first["apex"]["eps"], abs=5e-5)


def test_sobol_mc_with_dist_prints_intervals_and_spring_mode_writes_no_table(tmp_path, capsys):
    argv = ["sobol", "--method", "mc", "--n", "256", "--dist", "eps=lognormal:0.1", "--dt", "1e-2"]
    assert cli.main(argv + ["--vartheta0", str(V0), "--outputs", "apex,tau_f"]) == 0
    out = capsys.readouterr().out
    assert "first CI" in out and "n = 256 base samples" in out
    ref = pv.sobol(uncertain={"eps": "lognormal:0.1"}, method="mc", n=256, dt=1e-2, vartheta0=V0, outputs=["apex"])
    line = next(line for line in out.splitlines() if line.split()[:2] == ["apex", "eps"])
    assert float(line.split()[2]) == pytest.approx(ref.first["apex"]["eps"], abs=5e-5)
    d = tmp_path / "spring"
    assert (
        cli.main(["sobol", "--mode", "spring", "--q", "3", "--dt", "1e-2", "--vartheta0", str(V0), "--out", str(d)])
        == 0
    )
    assert sorted(p.name for p in d.iterdir()) == ["sobol.json", "sobol_t.csv"]


@pytest.mark.parametrize(
    "args, words",
    [
        (["--outputs", "apex,height"], ["`outputs`", "'height'"]),
        (["--outputs", "apex", "--mode", "spring"], ["`outputs`", "release"]),
        (["--method", "pce"], ["--method", "'pce'"]),
        (["--correlation", "eps,vartheta0=0.5"], ["`correlation`", "independent"]),
        (["--q", "1"], ["`q`"]),
        (["--n", "1", "--method", "mc"], ["`n`"]),
        (["--n-boot", "0"], ["`n_boot`"]),
    ],
)
def test_sobol_usage_errors_exit_2_and_write_nothing(tmp_path, capsys, no_compute, args, words):
    no_compute("sobol")
    out = tmp_path / "out"
    assert _exit(["sobol", "--vartheta0", str(V0), "--out", str(out), *args]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    for w in words:
        assert w in err, (w, err)
    assert not out.exists()


@pytest.mark.parametrize(
    "args, words",
    [
        (["--dist", "eps=lognormal:-0.1"], ["`cv` of eps", ">= 0"]),
        (["--dist", "eps=normal:nan"], ["`cv` of eps", "finite"]),
        (["--dist", "eps=uniform:0.2:0.3"], ["`low`, `high` of eps", "nominal"]),
        (["--dist", "foo=normal:0.1"], ["`--dist` NAME must be a model parameter", "'foo'"]),
    ],
)
def test_sobol_bad_distributions_exit_2_and_write_nothing(tmp_path, capsys, args, words):
    out = tmp_path / "out"
    assert _exit(["sobol", "--vartheta0", str(V0), "--out", str(out), *args]) == 2
    line = _one_line(capsys, "polevault sobol: error:")
    for w in words:
        assert w in line, (w, line)
    assert not out.exists()


def test_a_failure_while_writing_leaves_no_file(tmp_path, capsys, monkeypatch):
    """sobol.json and sobol.csv are staged first; sobol_t.csv fails: no file appears, the directory created
    for them is removed again."""

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(np, "savetxt", broken)
    out = tmp_path / "out"
    assert _exit(["sobol", "--q", "3", "--dt", "1e-2", "--vartheta0", str(V0), "--out", str(out)]) == 1
    assert "disk full" in capsys.readouterr().err
    assert not out.exists()


def test_a_failure_while_computing_leaves_no_file(tmp_path, capsys, monkeypatch):
    module = importlib.import_module("polevault.uncertainty.sobol")

    def failing(*args, **kwargs):
        raise RuntimeError("the run failed half-way")

    monkeypatch.setattr(module, "mc_range", failing)
    out = tmp_path / "out"
    out.mkdir()
    argv = ["sobol", "--method", "mc", "--n", "128", "--dt", "1e-2", "--vartheta0", str(V0), "--out", str(out)]
    assert _exit(argv) == 1
    assert "half-way" in capsys.readouterr().err
    assert list(out.iterdir()) == []


# --- --dist and --correlation for mc, pm, collocation ------------------------------------------------------


@pytest.mark.parametrize("command", ["mc", "pm", "collocation"])
def test_dist_and_correlation_reach_the_library(tmp_path, capsys, command):
    out = tmp_path / command
    argv = [
        command,
        "--mode",
        "spring",
        "--dist",
        "eps=lognormal:0.1",
        "--dist",
        "vartheta0=uniform:0.05",
        "--dt",
        "1e-2",
    ]
    argv += ["--correlation", "vartheta0,eps=0.4", "--vartheta0", str(V0), "--out", str(out)]
    extra = {"mc": ["--n", "256"], "pm": [], "collocation": ["--q", "3"]}[command]
    assert cli.main(argv + extra) == 0
    capsys.readouterr()
    data = json.loads(next(out.glob("*.json")).read_text())
    kw = dict(
        uncertain={"eps": pv.LogNormal(0.1), "vartheta0": pv.Uniform(0.05)},
        correlation=[[1.0, 0.4], [0.4, 1.0]],
        dt=1e-2,
        vartheta0=V0,
    )
    ref = {
        "mc": lambda: pv.monte_carlo(n=256, **kw),
        "pm": lambda: pv.perturbation(**kw),
        "collocation": lambda: pv.collocation(q=3, **kw),
    }[command]()
    assert data["std_y"] == ref.std_y.tolist()
    assert data["problem"]["distributions"] == {"eps": "lognormal", "vartheta0": "uniform"}
    assert data["problem"]["correlation"] == [[1.0, 0.4], [0.4, 1.0]]


def test_correlation_of_sigma_parameters_is_in_the_parameter_order(capsys):
    argv = ["pm", "--mode", "spring", "--random", "theta0,eps,vartheta0", "--correlation", "theta0,eps=-0.3"]
    argv += ["--vartheta0", str(V0)]
    assert cli.main(argv + ["--correlation", "vartheta0,theta0=0.2", "--dt", "1e-2"]) == 0
    printed = capsys.readouterr().out
    c = np.eye(3)
    c[0, 2] = c[2, 0] = -0.3  # eps, theta0
    c[1, 2] = c[2, 1] = 0.2  # vartheta0, theta0
    ref = pv.perturbation(0.05, random=THREE, correlation=c, dt=1e-2, vartheta0=V0)
    row = next(line for line in printed.splitlines() if line.strip().startswith("3.3"))
    assert float(row.split()[-1]) == pytest.approx(float(ref.std_y[-1]), abs=1e-6)


@pytest.mark.parametrize("command", ["mc", "pm", "collocation", "sobol"])
@pytest.mark.parametrize(
    "args, words",
    [
        (["--dist", "eps"], ["`--dist` must be NAME=FORM", "'eps'"]),
        (["--dist", "eps="], ["`--dist` must be NAME=FORM"]),
        (["--dist", "=lognormal:0.1"], ["`--dist` must be NAME=FORM"]),
        (["--dist", "eps=lognorm:0.1"], ["`--dist`", "unknown distribution 'lognorm'"]),
        (["--dist", "eps=lognormal:abc"], ["`--dist`", "'abc'", "not a number"]),
        (["--dist", "eps=lognormal"], ["`--dist`", "number(s)"]),
        (["--dist", "eps=normal:0.1", "--dist", "eps=lognormal:0.1"], ["`--dist`", "'eps' twice"]),
        (["--dist", "eps=normal:0.1", "--sigma", "0.05"], ["`--sigma` or `--dist`"]),
        (["--correlation", "eps=0.5"], ["`--correlation` must be NAME,NAME=RHO", "'eps=0.5'"]),
        (["--correlation", "eps,vartheta0"], ["`--correlation` must be NAME,NAME=RHO"]),
        (["--correlation", "eps,vartheta0=abc"], ["`--correlation` must be NAME,NAME=RHO"]),
        (["--correlation", "eps,vartheta0,theta0=0.5"], ["`--correlation` must be NAME,NAME=RHO"]),
        (["--correlation", "eps,eps=0.5"], ["`--correlation`", "itself"]),
        (["--correlation", "eps,theta0=0.5"], ["`--correlation`", "'theta0'", "not random"]),
        (
            ["--correlation", "eps,vartheta0=0.5", "--correlation", "vartheta0,eps=0.4"],
            ["`--correlation`", "twice"],
        ),
    ],
)
def test_bad_forms_are_one_line_naming_the_option_before_computing(tmp_path, capsys, no_compute, command, args, words):
    no_compute(command)
    out = tmp_path / "out"
    assert _exit([command, "--vartheta0", str(V0), "--out", str(out), *args]) == 2
    line = _one_line(capsys, f"polevault {command}: error:")
    for w in words:
        assert w in line, (w, line)
    assert not out.exists()


@pytest.mark.parametrize(
    "args, words",
    [
        (["--correlation", "eps,vartheta0=1.5"], ["`correlation`", "positive definite"]),
        (["--correlation", "eps,vartheta0=nan"], ["`correlation`", "finite"]),
    ],
)
def test_bad_correlations_are_the_library_messages(capsys, args, words):
    assert _exit(["pm", "--vartheta0", str(V0), *args]) == 2
    line = _one_line(capsys, "polevault pm: error:")
    for w in words:
        assert w in line, (w, line)


def test_sigma_still_defaults_to_five_percent_on_eps_and_vartheta0(capsys):
    assert cli.main(["pm", "--mode", "spring", "--vartheta0", str(V0), "--dt", "1e-2"]) == 0
    printed = capsys.readouterr().out
    ref = pv.perturbation(0.05, dt=1e-2, vartheta0=V0)
    row = next(line for line in printed.splitlines() if line.strip().startswith("3.3"))
    assert float(row.split()[-1]) == pytest.approx(float(ref.std_y[-1]), abs=1e-6)
    assert math.isclose(ref.problem["sigma"]["eps"], 0.05)
