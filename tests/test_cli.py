"""Command line: ``polevault takeoff`` table, JSON, angle units, plot file, errors, help."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from polevault import cli
from polevault.cli import takeoff as takeoff_command
from polevault.cli.arguments import angle

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

EXE_DIR = Path(sys.executable).parent


def _row(text: str, key: str) -> str:
    for line in text.splitlines():
        if line.strip().startswith(key + " "):
            return line.strip()[len(key) :].strip()
    raise AssertionError(f"no row {key!r} in:\n{text}")


@pytest.fixture(scope="module")
def v_ideal():
    return ref.reference_takeoff(0.1, math.pi / 6)


def _json(capsys, *args):
    assert cli.main(["takeoff", "--json", *args]) == 0
    return json.loads(capsys.readouterr().out)


def test_takeoff_prints_a_table(capsys, v_ideal):
    assert cli.main(["takeoff"]) == 0
    out = capsys.readouterr().out
    vartheta0 = float(_row(out, "vartheta0"))
    assert round(vartheta0, 4) == 0.4318
    assert vartheta0 == pytest.approx(v_ideal, abs=1e-6)
    tau_f = float(_row(out, "release time tau_f"))
    assert tau_f == pytest.approx(ref.reference_release(0.1, v_ideal, math.pi / 6)[0], abs=1e-6)
    apex = float(_row(out, "free-flight apex h").split()[0])
    assert apex == pytest.approx(v_ideal**2 / 0.2 + 0.5, abs=1e-6)
    peak = float(_row(out, "spring peak (paper's h)").split()[0])
    assert peak == pytest.approx(ref.reference_spring_peak(0.1, v_ideal, math.pi / 6)[1], abs=1e-6)
    assert "Newton iterations" in out


def test_json_output_parses_and_has_keys(capsys, v_ideal):
    d = _json(capsys)
    for key in (
        "eps",
        "theta0",
        "vartheta0",
        "unknown",
        "release_time",
        "release",
        "apex_height",
        "apex_time",
        "spring_peak_height",
        "spring_peak_time",
        "iterations",
        "converged",
        "residuals",
        "dt",
    ):
        assert key in d, key
    assert d["vartheta0"] == pytest.approx(v_ideal, abs=1e-9)
    assert d["converged"] is True and d["unknown"] == "vartheta0"
    assert set(d["release"]) == {"x", "y", "xdot", "ydot"}
    assert len(d["residuals"]) == d["iterations"]


def test_theta0_in_degrees_equals_radians(capsys):
    deg = _json(capsys, "--theta0", "30deg")
    assert deg["theta0"] == pytest.approx(0.5236, abs=5e-5)
    assert deg["theta0"] == pytest.approx(math.pi / 6, abs=1e-15)
    rad = _json(capsys, "--theta0", "0.5235987755982988")
    assert rad["vartheta0"] == pytest.approx(deg["vartheta0"], abs=1e-14)
    assert angle("30deg") == pytest.approx(angle("0.5235987755982988"), abs=1e-15)
    assert angle(" 45DEG ") == pytest.approx(math.pi / 4)
    assert angle("45°") == pytest.approx(math.pi / 4)


def _assert_newton_stepped(d):
    """Newton started away from the answer (the first residual is not the answer's) and took steps."""
    assert d["converged"] is True and d["iterations"] >= 2 and len(d["residuals"]) == d["iterations"]
    assert d["residuals"][0] > 1e-6 and d["residuals"][-1] <= 1e-12


@pytest.mark.parametrize("start", [[], ["--theta0", "50deg"], ["--theta0", "0.2"]], ids=["no-start", "50deg", "0.2"])
def test_theta0_from_the_command_line(capsys, v_ideal, start):
    d = _json(capsys, "--unknown", "theta0", "--vartheta0", repr(v_ideal), "--eps", "0.1", *start)
    assert d["theta0"] == pytest.approx(math.pi / 6, abs=1e-9) and d["unknown"] == "theta0"
    _assert_newton_stepped(d)


@pytest.mark.parametrize("start", [[], ["--eps", "0.3"], ["--eps", "0.02"]], ids=["no-start", "0.3", "0.02"])
def test_eps_from_the_command_line(capsys, v_ideal, start):
    d = _json(capsys, "--unknown", "eps", "--vartheta0", repr(v_ideal), "--theta0", "30deg", *start)
    assert d["eps"] == pytest.approx(0.1, abs=1e-9) and d["unknown"] == "eps"
    _assert_newton_stepped(d)


def test_several_roots_are_listed_and_the_unknowns_option_picks_one(capsys):
    """eps 0.2, theta0 10 deg: the takeoff speed has a second eps (about 0.35); without a start both
    are listed (exit 2), and --eps near one returns it."""
    theta0 = math.radians(10)
    v0 = _json(capsys, "--eps", "0.2", "--theta0", "10deg")["vartheta0"]
    assert abs(ref.release_outcomes(0.2, v0, theta0)["xdot_f"]) < 1e-9
    assert cli.main(["takeoff", "--unknown", "eps", "--vartheta0", repr(v0), "--theta0", "10deg"]) == 2
    err = capsys.readouterr().err
    assert "several takeoff solutions for `eps`" in err and "pass `eps` near the one you want" in err
    assert "0.2" in err
    d = _json(capsys, "--unknown", "eps", "--vartheta0", repr(v0), "--theta0", "10deg", "--eps", "0.25")
    assert d["eps"] == pytest.approx(0.2, abs=1e-8)
    (other,) = d["other_roots"]  # the table shows it too
    assert abs(ref.release_outcomes(other, v0, theta0)["xdot_f"]) < 1e-8 and other > 0.3
    assert cli.main(["takeoff", "--unknown", "eps", "--vartheta0", repr(v0), "--theta0", "10deg", "--eps", "0.25"]) == 0
    assert float(_row(capsys.readouterr().out, "other eps found")) == pytest.approx(other, abs=1e-6)


@pytest.mark.parametrize("args", [["--eps", "0.13"], ["--theta0", "35deg"]])
def test_spring_peak_is_the_first_maximum_after_the_start(capsys, args):
    """These inputs once printed "spring peak 0.5 at tau = 0" (y'(0) rounding to +2.8e-17)."""
    d = _json(capsys, *args)
    t_ref, y_ref = ref.reference_spring_peak(d["eps"], d["vartheta0"], d["theta0"])
    assert d["spring_peak_time"] == pytest.approx(t_ref, abs=1e-6)
    assert d["spring_peak_height"] == pytest.approx(y_ref, abs=1e-8)


def test_t_max_is_an_option_and_the_no_release_message_names_it(capsys):
    """The hint "a longer horizon (`t_max`)" must point at an option the command has."""
    assert cli.main(["takeoff", "--t-max", "0.5"]) == 1  # no release anywhere: an integration failure
    err = capsys.readouterr().err
    assert "never released" in err and "(`t_max`)" in err and "Traceback" not in err
    assert cli.main(["takeoff", "--theta0", "60deg"]) == 2
    err = capsys.readouterr().err
    assert "raise t_max" not in err and "no takeoff solution for `vartheta0`" in err
    d = _json(capsys, "--t-max", "60")
    assert d["vartheta0"] == pytest.approx(ref.reference_takeoff(0.1, math.pi / 6), abs=1e-9)


def test_plot_writes_the_file(capsys, tmp_path):
    path = tmp_path / "fig2.png"
    assert cli.main(["takeoff", "--plot", str(path)]) == 0
    assert path.stat().st_size > 1000
    assert path.read_bytes()[:4] == b"\x89PNG"
    assert str(path) in capsys.readouterr().err


@pytest.mark.parametrize(
    "args, match",
    [
        (["--eps", "-0.1"], "`eps` must be > 0, got -0.1"),
        (["--eps", "nan"], "`eps` must be finite, got nan"),
        (["--theta0", "100deg"], "`theta0` must be in (0, pi/2) rad, got 1.745"),
        (["--theta0", "0"], "`theta0` must be in (0, pi/2) rad, got 0.0"),
        (["--dt", "0"], "`dt` must be > 0, got 0.0"),
        (["--unknown", "theta0"], "`vartheta0` must be given"),
        (["--unknown", "theta0", "--vartheta0", "-1"], "`vartheta0` must be > 0, got -1.0"),
        (["--theta0", "80deg"], "no takeoff solution for `vartheta0` in the searched range (0.05, 3)"),
        (
            ["--vartheta0", "7"],
            "`vartheta0` is Newton's start for vartheta0 and must lie in its searched range (0.05, 3), got 7.0",
        ),
        (["--eps", "0.5"], "changes sign only across discontinuities of the release map"),
        (["--t-max", "-1"], "`t_max` must be > 0, got -1.0"),
    ],
)
def test_bad_input_exits_2_naming_the_parameter(capsys, args, match):
    assert cli.main(["takeoff", *args]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith("polevault takeoff: error: ")
    assert match in captured.err


@pytest.mark.parametrize(
    "args, word", [(["--theta0", "thirty"], "30deg"), (["--unknown", "speed"], "speed"), (["--eps", "x"], "--eps")]
)
def test_unparsable_arguments_exit_2(capsys, args, word):
    with pytest.raises(SystemExit) as info:
        cli.main(["takeoff", *args])
    assert info.value.code == 2
    assert word in capsys.readouterr().err


def test_help_in_process(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert "takeoff" in out and "usage: polevault" in out


def test_python_m_polevault_takeoff_subprocess():
    proc = subprocess.run([sys.executable, "-m", "polevault", "takeoff"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert round(float(_row(proc.stdout, "vartheta0")), 4) == 0.4318
    bad = subprocess.run(
        [sys.executable, "-m", "polevault", "takeoff", "--eps", "0"], capture_output=True, text=True, timeout=120
    )
    assert bad.returncode == 2
    assert "`eps` must be > 0, got 0.0" in bad.stderr


def test_console_script_help():
    exe = EXE_DIR / "polevault"
    if not exe.exists():
        pytest.skip("console script not installed next to this interpreter")
    proc = subprocess.run([str(exe), "--help"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "usage: polevault" in proc.stdout and "takeoff" in proc.stdout
    sub = subprocess.run([str(exe), "takeoff", "--help"], capture_output=True, text=True, timeout=120)
    assert sub.returncode == 0 and "--theta0" in sub.stdout and "--plot" in sub.stdout and "--t-max" in sub.stdout


def test_integration_failure_exits_1_with_a_message_not_a_traceback(capsys, monkeypatch):
    """An IntegrationError (here: a collapse) is reported as a failure with its message, exit code 1."""
    import polevault.model.takeoff
    from polevault.model.integrate import COLLAPSE, IntegrationError

    def collapse(*args, **kwargs):
        raise IntegrationError("the spring collapsed (r < 0.001) at tau = 15", COLLAPSE)

    monkeypatch.setattr(polevault.model.takeoff, "solve_takeoff", collapse)
    assert cli.main(["takeoff"]) == 1
    err = capsys.readouterr().err
    assert "failed: the spring collapsed" in err and "Traceback" not in err


def test_coarse_dt_is_refused(capsys):
    assert cli.main(["takeoff", "--dt", "2"]) == 2
    assert "`dt` must be <= 0.1" in capsys.readouterr().err


def test_bad_sigma_names_the_option(capsys):
    assert cli.main(["pm", "--sigma", "eps=abc", "--vartheta0", "0.4318"]) == 2
    assert "`--sigma` must be a number or name=value pairs" in capsys.readouterr().err


# --- one line per error, output paths checked before computing, atomic outputs ----------------------
V0 = 0.431793802181272
STOCHASTIC = ("mc", "pm", "collocation")
CHEAP = {"mc": ["--n", "300", "--dt", "0.01"], "pm": ["--dt", "0.01"], "collocation": ["--q", "3", "--dt", "0.01"]}
COMPUTE = {
    "takeoff": ("polevault.model.takeoff", "solve_takeoff"),
    "mc": ("polevault.uncertainty.montecarlo", "monte_carlo"),
    "pm": ("polevault.uncertainty.perturbation", "perturbation"),
    "collocation": ("polevault.uncertainty.collocation", "collocation"),
    "reproduce": ("polevault.reproduce", "solve_takeoff"),
}


def _exit(argv) -> int:
    """cli.main's exit status, whether it returns it or argparse raises SystemExit."""
    try:
        return cli.main(argv)
    except SystemExit as stop:
        return stop.code


def _one_line(capsys, prefix: str) -> str:
    """The single line on stderr, which must start with ``prefix``."""
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, f"expected one line on stderr, got:\n{captured.err}"
    assert lines[0].startswith(prefix), lines[0]
    assert "Traceback" not in captured.err
    return lines[0]


@pytest.fixture
def no_compute(monkeypatch):
    """Make every command's computation fail loudly: errors must be found before it starts."""
    import importlib

    def forbid(command):
        module, name = COMPUTE[command]

        def computed(*args, **kwargs):
            raise AssertionError(f"{command} started computing before rejecting its arguments")

        monkeypatch.setattr(importlib.import_module(module), name, computed)

    return forbid


def _bad_dirs(tmp_path) -> dict:
    afile = tmp_path / "afile"
    afile.write_text("keep")
    return {
        "a file": afile,
        "under a file": afile / "sub",
        "/proc/x": Path("/proc/x"),
        "an unwritable directory": Path("/proc"),
    }


@pytest.mark.parametrize("command", STOCHASTIC)
@pytest.mark.parametrize("case", ["a file", "under a file", "/proc/x", "an unwritable directory"])
def test_out_path_errors_exit_2_before_computing(capsys, tmp_path, no_compute, command, case):
    no_compute(command)
    target = _bad_dirs(tmp_path)[case]
    assert _exit([command, "--vartheta0", str(V0), "--out", str(target)]) == 2
    line = _one_line(capsys, f"polevault {command}: error: `--out`")
    assert str(target) in line
    assert (tmp_path / "afile").read_text() == "keep"


def test_out_read_only_directory_is_refused(capsys, tmp_path, no_compute):
    import os

    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        if os.access(ro, os.W_OK):  # root ignores permission bits (the /proc case above covers it)
            pytest.skip("permission bits do not apply to this user")
        no_compute("mc")
        assert _exit(["mc", "--out", str(ro)]) == 2
        assert "not writable" in _one_line(capsys, "polevault mc: error: `--out`")
    finally:
        ro.chmod(0o755)


def test_out_target_that_is_a_directory_leaves_nothing_half_written(capsys, tmp_path, no_compute):
    no_compute("mc")
    (tmp_path / "mc.csv").mkdir()
    assert _exit(["mc", "--vartheta0", str(V0), "--out", str(tmp_path)]) == 2
    line = _one_line(capsys, "polevault mc: error: `--out`")
    assert "mc.csv" in line and "directory" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mc.csv"]


def test_out_creates_missing_directories(capsys, tmp_path):
    out = tmp_path / "new" / "deeper"
    assert _exit(["mc", *CHEAP["mc"], "--vartheta0", str(V0), "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["mc.csv", "mc.json"]
    assert f"wrote {out / 'mc.json'} and {out / 'mc.csv'}" in capsys.readouterr().err


def test_a_failing_write_leaves_no_partial_file(capsys, tmp_path, monkeypatch):
    """The disk filling up half-way through mc.csv: exit 1, one line, neither mc.json nor mc.csv nor a temp."""

    def full(fh, *args, **kwargs):
        fh.write("t,mean_x")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(np, "savetxt", full)
    (tmp_path / "mc.json").write_text("old")
    assert _exit(["mc", *CHEAP["mc"], "--vartheta0", str(V0), "--out", str(tmp_path)]) == 1
    assert "No space left on device" in _one_line(capsys, "polevault mc: failed: ")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mc.json"]
    assert (tmp_path / "mc.json").read_text() == "old"


def test_collocation_out_writes_json_and_csv(capsys, tmp_path):
    from polevault import collocation

    args = [
        "collocation",
        "--mode",
        "spring",  # the library's default, compared with below
        "--q",
        "3",
        "--dt",
        "0.01",
        "--vartheta0",
        str(V0),
        "--sigma",
        "0.04",
        "--out",
        str(tmp_path),
    ]
    assert cli.main(args) == 0
    assert "gh3: spring mode" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["gh3.csv", "gh3.json"]
    direct = collocation(0.04, q=3, vartheta0=V0, dt=0.01)
    data = json.loads((tmp_path / "gh3.json").read_text())
    assert data["method"] == "gh3" and data["n"] == 9
    table = np.loadtxt(tmp_path / "gh3.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(
        table, np.column_stack([direct.t, direct.mean_x, direct.std_x, direct.mean_y, direct.std_y]), rtol=1e-15, atol=0
    )


# --- --plot -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("name, magic", [("fig.png", b"\x89PNG"), ("fig.PDF", b"%PDF"), ("fig.svg", b"<?xml")])
def test_plot_format_follows_the_extension_and_the_name_is_the_real_one(capsys, tmp_path, name, magic):
    path = tmp_path / "sub" / name  # a missing parent directory is created
    assert cli.main(["takeoff", "--plot", str(path)]) == 0
    assert path.read_bytes()[: len(magic)] == magic
    assert sorted(p.name for p in path.parent.iterdir()) == [name]
    assert capsys.readouterr().err.strip().splitlines()[-1] == f"wrote {path}"


@pytest.mark.parametrize(
    "case", ["no extension", "unknown extension", "a directory", "missing parent under a file", "/proc/x.png"]
)
def test_plot_path_errors_exit_2_before_computing(capsys, tmp_path, no_compute, case):
    no_compute("takeoff")
    (tmp_path / "afile").write_text("keep")
    (tmp_path / "adir.png").mkdir()
    target = {
        "no extension": tmp_path / "fig",
        "unknown extension": tmp_path / "fig.txt",
        "a directory": tmp_path / "adir.png",
        "missing parent under a file": tmp_path / "afile" / "x.png",
        "/proc/x.png": Path("/proc/x.png"),
    }[case]
    assert _exit(["takeoff", "--plot", str(target)]) == 2
    line = _one_line(capsys, "polevault takeoff: error: `--plot`")
    assert str(target) in line
    if "extension" in case:
        assert ".png" in line and ".pdf" in line  # says which names are accepted
    assert sorted(p.name for p in tmp_path.iterdir()) == ["adir.png", "afile"]


# --- angles, numbers, --sigma -----------------------------------------------------------------------
@pytest.mark.parametrize("command", ["takeoff", *STOCHASTIC])
@pytest.mark.parametrize(
    "value, got",
    [
        ("-5deg", "got -0.0872664"),
        ("-0.2", "got -0.2"),
        ("-1e-3", "got -0.001"),
        ("-inf", "got -inf"),
        ("100deg", "got 1.745"),
        ("100", "got 100.0"),
    ],
)
def test_any_number_for_theta0_is_rejected_by_the_rule(capsys, command, value, got):
    assert _exit([command, "--theta0", value, "--vartheta0", str(V0)]) == 2
    line = _one_line(capsys, f"polevault {command}: error: ")
    assert "`theta0` must be" in line and got in line
    assert "deg?" not in line and "write" not in line  # no degrees hint: these were not degrees by mistake


@pytest.mark.parametrize("value", ["90", "45", "1.6"])
def test_theta0_plain_number_that_looks_like_degrees_gets_a_hint(capsys, value):
    assert _exit(["takeoff", "--theta0", value]) == 2
    line = _one_line(capsys, "polevault takeoff: error: `theta0` must be in (0, pi/2) rad")
    assert f"{value}deg" in line


@pytest.mark.parametrize(
    "command, args, words",
    [
        ("mc", ["--n", "abc"], ["--n", "abc"]),
        ("mc", ["--n", "-5"], ["`n`", "-5"]),
        ("mc", ["--n", "2.5"], ["`n`", "2.5"]),
        ("mc", ["--n", "1e300"], ["`n`"]),
        ("mc", ["--seed", "-1"], ["`seed`", "-1"]),
        ("mc", ["--seed", "1.5"], ["`seed`", "1.5"]),
        ("mc", ["--seed", "x"], ["--seed", "'x'"]),
        ("mc", ["--dt", "-1e-3"], ["`dt` must be > 0", "-0.001"]),
        ("mc", ["--dt", "nan"], ["`dt` must be finite"]),
        ("mc", ["--dt", "fast"], ["--dt", "'fast'"]),
        ("mc", ["--eps", "-1e-2"], ["`eps` must be > 0", "-0.01"]),
        ("mc", ["--vartheta0", "-4e-1"], ["`vartheta0` must be > 0", "-0.4"]),
        ("mc", ["--sigma", "-1e-2"], ["`sigma` must be in [0, 0.5)", "-0.01"]),
        ("mc", ["--random", "eps,,vartheta0"], ["`--random`", "''"]),
        ("mc", ["--random", "eps,eps"], ["`--random`", "repeat"]),
        ("mc", ["--mode", "fly"], ["--mode", "'fly'"]),
        ("pm", ["--order", "3"], ["`order` must be 1 or 2, got 3"]),
        ("pm", ["--order", "-1"], ["`order` must be 1 or 2, got -1"]),
        ("pm", ["--order", "two"], ["--order", "'two'"]),
        ("collocation", ["--q", "0"], ["`q` must be an integer", "got 0"]),
        ("collocation", ["--q", "-3"], ["`q` must be an integer", "got -3"]),
        ("collocation", ["--q", "2.5"], ["`q` must be an integer", "got 2.5"]),
        ("collocation", ["--q", "many"], ["--q", "'many'"]),
        ("takeoff", ["--dt", "-1e-4"], ["`dt` must be > 0", "-0.0001"]),
        ("takeoff", ["--unknown", "mass"], ["--unknown", "'mass'"]),
        ("takeoff", ["--eps"], ["--eps", "expected one argument"]),
        ("reproduce", ["--n", "-1e3"], ["`n`", "-1000"]),
        ("reproduce", ["--seed", "-1"], ["`seed`", "-1"]),
    ],
)
def test_every_numeric_option_fails_with_one_line(capsys, command, args, words):
    base = [] if command in ("takeoff", "reproduce") else ["--vartheta0", str(V0)]
    assert _exit([command, *base, *args]) == 2
    line = _one_line(capsys, f"polevault {command}: error: ")
    for word in words:
        assert word in line, (word, line)


def test_integral_numbers_in_any_notation_are_integers(capsys):
    assert cli.main(["mc", "--n", "3e2", "--seed", "4.0", "--dt", "0.01", "--vartheta0", str(V0)]) == 0
    assert "mc: release mode, n = 300" in capsys.readouterr().out


@pytest.mark.parametrize(
    "text, words",
    [
        ("eps=0.05,eps=0.1", ["`--sigma`", "'eps'", "twice"]),
        ("eps=0.05, eps =0.1,vartheta0=0.1", ["`--sigma`", "'eps'", "twice"]),
        ("foo=0.05", ["foo"]),
        ("eps=0.05,=0.1", ["`--sigma`"]),
        ("eps=0.05,", ["`--sigma`"]),
        ("0.05,0.1", ["`--sigma`"]),
    ],
)
def test_sigma_duplicates_and_unknown_names_give_one_line(capsys, no_compute, text, words):
    assert _exit(["pm", "--vartheta0", str(V0), "--sigma", text]) == 2
    line = _one_line(capsys, "polevault pm: error: ")
    for word in words:
        assert word in line, (word, line)


# --- unexpected errors, Ctrl-C, --debug, --version, warnings ----------------------------------------
@pytest.mark.parametrize(
    "exc, words",
    [
        (TypeError("unsupported operand"), ["TypeError: unsupported operand", "--debug"]),
        (MemoryError(), ["out of memory"]),
        (OSError(5, "Input/output error"), ["Input/output error"]),
        (ZeroDivisionError("float division by zero"), ["ZeroDivisionError", "--debug"]),
        (
            TypeError("Failed in nopython mode pipeline\n\nNo implementation of function\n" + "x" * 5000),
            ["TypeError: Failed in nopython mode pipeline No implementation", "..."],
        ),
        (RuntimeError("Newton did not converge\nafter 50 iterations"), ["Newton did not converge after 50 iterations"]),
    ],
)
def test_unexpected_exceptions_become_one_line_exit_1(capsys, monkeypatch, exc, words):
    import polevault.model.takeoff

    def boom(*args, **kwargs):
        raise exc

    monkeypatch.setattr(polevault.model.takeoff, "solve_takeoff", boom)
    monkeypatch.delenv("POLEVAULT_DEBUG", raising=False)
    assert _exit(["takeoff"]) == 1
    line = _one_line(capsys, "polevault takeoff: failed: ")
    for word in words:
        assert word in line, (word, line)


@pytest.mark.parametrize("how", ["flag", "global flag", "env"])
def test_debug_keeps_the_traceback(capsys, monkeypatch, how):
    import polevault.model.takeoff

    def boom(*args, **kwargs):
        raise TypeError("unsupported operand")

    monkeypatch.setattr(polevault.model.takeoff, "solve_takeoff", boom)
    monkeypatch.delenv("POLEVAULT_DEBUG", raising=False)
    argv = {"flag": ["takeoff", "--debug"], "global flag": ["--debug", "takeoff"], "env": ["takeoff"]}[how]
    if how == "env":
        monkeypatch.setenv("POLEVAULT_DEBUG", "1")
    with pytest.raises(TypeError, match="unsupported operand"):
        cli.main(argv)


def test_help_mentions_debug_and_exit_statuses(capsys):
    assert _exit(["--help"]) == 0
    out = capsys.readouterr().out
    assert "POLEVAULT_DEBUG" in out and "--debug" in out and "130" in out
    assert _exit(["mc", "--help"]) == 0
    assert "--debug" in capsys.readouterr().out


def test_keyboard_interrupt_in_process_exits_130_with_one_line(capsys, monkeypatch, tmp_path):
    import polevault.uncertainty.montecarlo

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(polevault.uncertainty.montecarlo, "monte_carlo", interrupted)
    assert _exit(["mc", "--out", str(tmp_path / "new")]) == 130
    assert _one_line(capsys, "polevault mc: ") == "polevault mc: interrupted"
    assert list(tmp_path.iterdir()) == []


@pytest.mark.exclusive  # a timing of signals: run alone, after the parallel part of the suite
@pytest.mark.slow
@pytest.mark.parametrize("signame, code, word", [("SIGINT", 130, "interrupted"), ("SIGTERM", 143, "terminated")])
def test_ctrl_c_or_sigterm_during_a_long_monte_carlo_subprocess(tmp_path, signame, code, word):
    import os
    import signal
    import time

    out = tmp_path / "out"
    out.mkdir()
    proc = subprocess.Popen(
        [sys.executable, "-m", "polevault", "mc", "--n", "2000000", "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "POLEVAULT_DEBUG": ""},
    )
    try:
        stat = Path(f"/proc/{proc.pid}/stat")
        cpu = 0.0
        while proc.poll() is None and cpu < 1.5:  # importing takes ~0.4 s of CPU: by 1.5 s it computes
            time.sleep(0.2)
            fields = stat.read_text().rsplit(")", 1)[1].split()
            cpu = (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
        assert proc.poll() is None, "the run ended before it could be interrupted"
        proc.send_signal(getattr(signal, signame))
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == code, stderr
    assert stderr.strip().splitlines() == [f"polevault mc: {word}"], stderr
    assert stdout == ""
    assert list(out.iterdir()) == []


def test_version(capsys):
    import polevault

    assert _exit(["--version"]) == 0
    assert capsys.readouterr().out == f"polevault {polevault.__version__}\n"


def test_library_warnings_are_one_line(capsys, monkeypatch):
    import warnings

    import polevault.uncertainty.montecarlo

    real = polevault.uncertainty.montecarlo.monte_carlo

    def warn_then_run(*args, **kwargs):
        warnings.warn("mc: 3 of 300 samples excluded ({'collapse': 3})", RuntimeWarning, stacklevel=2)
        return real(*args, **kwargs)

    monkeypatch.setattr(polevault.uncertainty.montecarlo, "monte_carlo", warn_then_run)
    assert _exit(["mc", *CHEAP["mc"], "--vartheta0", str(V0)]) == 0
    assert capsys.readouterr().err.strip().splitlines() == [
        "polevault mc: warning: mc: 3 of 300 samples excluded ({'collapse': 3})"
    ]


def test_a_closed_stdout_ends_quietly(capsys, monkeypatch):
    """``polevault takeoff | head -1``: the reader went away; no message, no traceback, status 1."""

    def closed(*args, **kwargs):
        raise BrokenPipeError(32, "Broken pipe")

    monkeypatch.setattr(takeoff_command, "table", closed)
    assert _exit(["takeoff"]) == 1
    assert capsys.readouterr().err == ""


def test_a_long_output_name_is_written(tmp_path, capsys):
    """A 244-character name (the limit is 255): the temporary name must fit too."""
    path = tmp_path / ("f" * 240 + ".png")
    assert _exit(["takeoff", "--plot", str(path)]) == 0
    assert [p.name for p in tmp_path.iterdir()] == [path.name]


# --- outputs onto a device node or a FIFO: refused before computing, the node left as it was ---------------
_WRITERS = {
    "takeoff --plot": (["takeoff", "--plot", "{file}"], "polevault.model.takeoff", "solve_takeoff"),
    "clearance --out": (
        ["clearance", "1.6", "--out", "{file}"],
        "polevault.uncertainty.clearance",
        "clearance_probability",
    ),
    "optimize --out": (["optimize", "--out", "{file}"], "polevault.design.optimize", "optimize_takeoff"),
    "optimize --plot": (["optimize", "--plot", "{file}"], "polevault.design.optimize", "optimize_takeoff"),
    "mc --plot": (["mc", "--plot", "{file}"], "polevault.uncertainty.montecarlo", "monte_carlo"),
    "collocation --plot": (["collocation", "--plot", "{file}"], "polevault.uncertainty.collocation", "collocation"),
    "sweep --plot": (
        ["sweep", "--grid", "eps=0.1,0.12", "--grid", "theta0=0.5,0.6", "--plot", "{file}"],
        "polevault.design.sweeps",
        "sweep",
    ),
    "map --plot": (["map", "--plot", "{file}"], "polevault.maps.takeoff_map", "takeoff_map"),
    "sobol --plot": (["sobol", "--plot", "{file}"], "polevault.uncertainty.sobol", "sobol"),
    "mc --out": (["mc", "--out", "{dir}"], "polevault.uncertainty.montecarlo", "monte_carlo"),
    "sweep --out": (["sweep", "--grid", "eps=0.1,0.12", "--out", "{dir}"], "polevault.design.sweeps", "sweep"),
    "map --out": (["map", "--out", "{dir}"], "polevault.maps.takeoff_map", "takeoff_map"),
    "sobol --out": (["sobol", "--out", "{dir}"], "polevault.uncertainty.sobol", "sobol"),
    "reproduce --out": (["reproduce", "--out", "{dir}"], "polevault.reproduce", "solve_takeoff"),
}
#: the file of each command's directory that is made a FIFO
_IN_DIR = {
    "mc": "mc.csv",
    "sweep": "sweep.csv",
    "map": "takeoff_map.csv",
    "sobol": "sobol.json",
    "reproduce": "fig2.png",
}


@pytest.mark.parametrize(
    "writer, node",
    # /dev/null has no image extension, so a --plot onto it is refused for that first
    [(w, n) for w in _WRITERS for n in ("fifo", "/dev/null") if not (n == "/dev/null" and "--plot" in w)],
)
def test_an_output_onto_a_fifo_or_a_device_is_refused_before_computing(capsys, tmp_path, monkeypatch, writer, node):
    import importlib
    import os
    import stat

    from polevault.runtime import outputs

    argv, module, name = _WRITERS[writer]
    command = argv[0]

    def computed(*args, **kwargs):
        raise AssertionError(f"{command} started computing before rejecting its output")

    real = os.replace

    def replace(src, dst, *args, **kwargs):  # a guard: a regression fails here instead of replacing /dev/null
        assert os.path.realpath(dst) != os.devnull, "an output was renamed onto /dev/null"
        return real(src, dst, *args, **kwargs)

    monkeypatch.setattr(importlib.import_module(module), name, computed)
    monkeypatch.setattr(outputs.os, "replace", replace)
    in_dir = "{dir}" in argv
    if node == "/dev/null":
        target, fifo = os.devnull, None  # also as a directory option: a device is not a directory
    elif in_dir:
        target, fifo = str(tmp_path), tmp_path / _IN_DIR[command]
    else:
        target = str(tmp_path / ("pipe.png" if "--plot" in writer else "pipe.json"))
        fifo = Path(target)
    if fifo is not None:
        os.mkfifo(fifo)
    assert _exit([a.replace("{file}", target).replace("{dir}", target) for a in argv]) == 2
    line = _one_line(capsys, f"polevault {command}: error: `--")
    assert ("FIFO" if fifo is not None else "character device") in line, line
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)
    if fifo is not None:
        assert stat.S_ISFIFO(os.stat(fifo).st_mode)
        assert sorted(p.name for p in tmp_path.iterdir()) == [fifo.name]


# --- an empty value is refused, not its option's default; a run whose every point failed exits 1 -------------
_COMPUTE_OF = {
    "map": ("polevault.maps.takeoff_map", "takeoff_map"),
    "optimize": ("polevault.design.optimize", "optimize_takeoff"),
    "sweep": ("polevault.design.sweeps", "sweep"),
    "mc": ("polevault.uncertainty.montecarlo", "monte_carlo"),
    "sobol": ("polevault.uncertainty.sobol", "sobol"),
    "clearance": ("polevault.uncertainty.clearance", "clearance_probability"),
}


@pytest.mark.parametrize(
    "argv, option",
    [
        (["map", "--eps=", "--theta0="], "--eps"),  # it ran the default grid
        (["map", "--theta0", " "], "--theta0"),
        (["optimize", "--design="], "--design"),  # it optimised theta0
        (["optimize", "--bounds="], "--bounds"),  # it took the default bounds
        (["sweep", "--grid", "eps=0.1", "--outputs="], "--outputs"),
        (["mc", "--random="], "--random"),
        (["sobol", "--outputs="], "--outputs"),
        (["clearance", "1.6", "--method="], "--method"),
    ],
)
def test_an_empty_option_value_is_a_usage_error_not_its_default(capsys, monkeypatch, argv, option):
    import importlib

    module, name = _COMPUTE_OF[argv[0]]

    def computed(*args, **kwargs):
        raise AssertionError(f"{argv[0]} computed with an empty {option}")

    monkeypatch.setattr(importlib.import_module(module), name, computed)
    assert _exit(argv) == 2
    _one_line(capsys, f"polevault {argv[0]}: error: `{option}` must not be empty, got ")


def test_a_sweep_whose_every_point_failed_exits_1_and_writes_nothing(capsys, tmp_path):
    out = tmp_path / "out"
    assert _exit(["sweep", "--grid", "theta0=1.5,1.52", "--out", str(out)]) == 1
    captured = capsys.readouterr()
    assert captured.out.count("failed  NoTakeoff") == 2  # the rows and their reasons are still shown
    line = captured.err.strip().splitlines()[-1]
    assert line.startswith("polevault sweep: failed: every point of the sweep failed (2 of 2); first: NoTakeoff")
    assert not out.exists()


def test_a_sweep_with_some_failed_points_still_succeeds(capsys):
    assert _exit(["sweep", "--grid", "theta0=0.5,1.5"]) == 0
    assert "(1 failed)" in capsys.readouterr().out


def test_a_sweep_grid_plain_number_that_looks_like_degrees_gets_the_hint_before_computing(capsys, monkeypatch):
    import polevault.design.sweeps

    monkeypatch.setattr(polevault.design.sweeps, "sweep", lambda *a, **k: pytest.fail("computed"))
    assert _exit(["sweep", "--grid", "theta0=25:35:3"]) == 2  # every point failed: 25 rad is outside the domain
    assert "for degrees write 25deg" in _one_line(capsys, "polevault sweep: error: `theta0` must be in (0, pi/2)")


def test_a_map_without_any_takeoff_exits_1_and_writes_nothing(capsys, tmp_path):
    out = tmp_path / "map"
    assert _exit(["map", "--eps", "0.1", "--theta0", "1.5:1.52:2", "--out", str(out)]) == 1
    line = capsys.readouterr().err.strip().splitlines()[-1]
    assert line.startswith(
        "polevault map: failed: no point of the map has an ideal takeoff (2 of 2); first: no takeoff"
    )
    assert not out.exists()


def test_a_clearance_whose_every_sample_failed_exits_1(capsys, monkeypatch, tmp_path):
    import dataclasses

    import polevault.uncertainty.clearance

    real = polevault.uncertainty.clearance.clearance_probability

    def every_vault_failed(*args, **kwargs):  # a failed vault does not clear: p = 0 over nothing that flew
        res = real(*args, **kwargs)
        return dataclasses.replace(res, p=0.0, se=0.0, n_failed=res.n)

    monkeypatch.setattr(polevault.uncertainty.clearance, "clearance_probability", every_vault_failed)
    out = tmp_path / "c.json"
    assert _exit(["clearance", "1.6", "--n", "1000", "--out", str(out)]) == 1
    assert "every sampled vault failed (1000 of 1000)" in capsys.readouterr().err
    assert not out.exists()


# --- messages that name what the user typed ----------------------------------------------------------------
@pytest.mark.parametrize(
    "argv, words",
    [
        (["mc", "--dist", "foo=normal:0.1"], ["`--dist` NAME must be a model parameter", "'foo=normal:0.1'"]),
        (["sobol", "--dist", "foo=normal:0.1"], ["`--dist` NAME must be a model parameter", "got 'foo'"]),
        (["mc", "--random", "eps,foo"], ["`--random` must name model parameters (eps, vartheta0, theta0)", "'foo'"]),
        (["clearance", "1.6", "--random", "foo"], ["`--random` must name model parameters", "got 'foo'"]),
        (["sweep", "--grid", "eps=0.1", "--random", "foo"], ["`--random` must name model parameters"]),
        (["mc", "--dist", "eps=normal:0.1", "--random", "vartheta0"], ["`--random` must name the --dist parameters"]),
    ],
)
def test_spread_errors_name_the_options_not_the_python_keywords(capsys, argv, words):
    assert _exit(argv) == 2
    line = _one_line(capsys, f"polevault {argv[0]}: error: ")
    for word in words:
        assert word in line, (word, line)
    assert "uncertain" not in line and "`random`" not in line


def test_every_option_a_help_mentions_exists_in_that_command(capsys, monkeypatch):
    """clearance --help and optimize --help spoke of --dist, which both reject."""
    import re

    monkeypatch.setenv("COLUMNS", "10000")  # no option name broken across lines
    parser = cli.build_parser()
    commands = next(a for a in parser._actions if isinstance(a, __import__("argparse")._SubParsersAction)).choices
    for name, sub in commands.items():
        mentioned = set(re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*", sub.format_help()))
        assert mentioned <= set(sub._option_string_actions), (name, mentioned - set(sub._option_string_actions))


def test_debug_keeps_the_exit_status_of_a_usage_error(capsys):
    """--debug showed the traceback by re-raising, which turned the no-takeoff status 2 into 1."""
    assert _exit(["takeoff", "--theta0", "1.5"]) == 2
    plain = capsys.readouterr().err
    assert _exit(["takeoff", "--debug", "--theta0", "1.5"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" in err and err.strip().splitlines()[-1] == plain.strip()


def test_debug_keeps_the_exit_status_of_an_interrupt(capsys, monkeypatch):
    import polevault.uncertainty.montecarlo

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(polevault.uncertainty.montecarlo, "monte_carlo", interrupted)
    try:
        code = _exit(["mc", "--debug"])
    except KeyboardInterrupt:
        pytest.fail("--debug let the KeyboardInterrupt through: the process dies by SIGINT instead of exiting 130")
    assert code == 130
    err = capsys.readouterr().err
    assert "Traceback" in err and err.strip().splitlines()[-1] == "polevault mc: interrupted"


def test_mode_has_one_default_in_every_command_and_each_help_states_it(capsys, monkeypatch):
    """--mode defaulted to spring in mc, pm, collocation and to release in sweep, sobol."""
    monkeypatch.setenv("COLUMNS", "10000")
    parser = cli.build_parser()
    commands = next(a for a in parser._actions if isinstance(a, __import__("argparse")._SubParsersAction)).choices
    with_mode = {name: sub for name, sub in commands.items() if "--mode" in sub._option_string_actions}
    assert set(with_mode) == {"mc", "pm", "collocation", "sweep", "sobol"}
    for name, sub in with_mode.items():
        assert sub._option_string_actions["--mode"].default == "release", name
        assert "(default release, in every command)" in sub.format_help(), name


def test_mc_pm_collocation_default_to_release_mode(capsys):
    for argv, head in (
        (["mc", "--n", "300", "--dt", "0.01"], "mc: release mode"),
        (["pm", "--dt", "0.01"], "pm1: release mode"),
        (["collocation", "--q", "3", "--dt", "0.01"], "gh3: release mode"),
    ):
        assert cli.main(argv) == 0
        out = capsys.readouterr().out
        assert out.startswith(head) and "apex" in out, out


def test_every_command_has_a_description_and_reproduce_names_what_it_writes(capsys, monkeypatch):
    from polevault.reproduce import FIGURES

    monkeypatch.setenv("COLUMNS", "10000")
    parser = cli.build_parser()
    commands = next(a for a in parser._actions if isinstance(a, __import__("argparse")._SubParsersAction)).choices
    for name, sub in commands.items():
        assert sub.description and len(sub.description) > 40, name
    text = commands["reproduce"].format_help()
    assert f"{FIGURES[0]} ... {FIGURES[-1]}" in text and "Figs. 2-5" in text
    top = parser.format_help()
    assert f"{FIGURES[0]} ... {FIGURES[-1]}" in top  # the command list says the same


# --- --plot on every command that has a figure ---------------------------------------------------------------
@pytest.mark.parametrize(
    "argv",
    [
        ["mc", "--n", "300", "--dt", "0.01"],
        ["pm", "--dt", "0.01"],
        ["collocation", "--q", "3", "--dt", "0.01"],
        ["sobol", "--q", "3", "--dt", "0.01"],
        ["sobol", "--q", "3", "--dt", "0.01", "--mode", "spring"],  # no release outcome: x(t), y(t) over time
        ["map", "--eps", "0.08:0.1:2", "--theta0", "25deg:30deg:2"],
        ["sweep", "--grid", "eps=0.08,0.1", "--grid", "theta0=25deg,30deg"],
    ],
    ids=["mc", "pm", "collocation", "sobol", "sobol-spring", "map", "sweep"],
)
def test_plot_draws_the_figure_into_the_file(capsys, tmp_path, argv):
    path = tmp_path / "sub" / "fig.png"
    assert cli.main([*argv, "--plot", str(path)]) == 0
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert capsys.readouterr().err.strip().splitlines()[-1] == f"wrote {path}"
    assert sorted(p.name for p in path.parent.iterdir()) == ["fig.png"]


def test_mc_plot_draws_the_moments_of_the_run(capsys, tmp_path, monkeypatch):
    import polevault as pv
    from polevault.plots import figures as plots

    drawn = []
    real = plots.save
    monkeypatch.setattr(plots, "save", lambda fig, path, **kw: (drawn.append(fig.axes), real(fig, path, **kw)))
    assert cli.main(["mc", "--n", "300", "--dt", "0.01", "--plot", str(tmp_path / "mc.png")]) == 0
    ref = pv.monte_carlo(0.05, n=300, dt=0.01, mode="release")
    ax_mean, ax_std = drawn[0]
    np.testing.assert_array_equal(ax_mean.lines[0].get_ydata(), ref.mean_y)
    np.testing.assert_array_equal(ax_std.lines[0].get_ydata(), ref.std_y)


@pytest.mark.parametrize(
    "argv, words",
    [
        (["sweep", "--grid", "eps=0.08,0.1", "--plot"], ["`--plot` draws a heat map over two swept parameters, got 1"]),
        (
            ["mc", "--mass", "80", "--pole-length", "5", "--speed", "9.5", "--plot"],
            ["`--plot` draws y(t)", "SI options"],
        ),
        (["map", "--plot"], ["`--plot` must end in an image extension"]),
    ],
)
def test_plot_refusals_come_before_computing(capsys, tmp_path, monkeypatch, argv, words):
    import importlib

    module, name = _COMPUTE_OF[argv[0]]
    monkeypatch.setattr(importlib.import_module(module), name, lambda *a, **k: pytest.fail("computed"))
    import polevault.athlete.vaulter

    monkeypatch.setattr(polevault.athlete.vaulter.Vaulter, "solve", lambda self: pytest.fail("solved the takeoff"))
    target = str(tmp_path / ("fig" if argv[0] == "map" else "fig.png"))
    assert _exit([*argv, target]) == 2
    line = _one_line(capsys, f"polevault {argv[0]}: error: ")
    for word in words:
        assert word in line, (word, line)
    assert list(tmp_path.iterdir()) == []
