"""Command line: ``polevault takeoff`` table, JSON, angle units, plot file, errors, help."""
from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from polevault import cli

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

EXE_DIR = Path(sys.executable).parent


def _row(text: str, key: str) -> str:
    for line in text.splitlines():
        if line.strip().startswith(key + " "):
            return line.strip()[len(key):].strip()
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
    for key in ("eps", "theta0", "vartheta0", "unknown", "release_time", "release", "apex_height", "apex_time",
                "spring_peak_height", "spring_peak_time", "iterations", "converged", "residuals", "dt"):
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
    assert cli.angle("30deg") == pytest.approx(cli.angle("0.5235987755982988"), abs=1e-15)
    assert cli.angle(" 45DEG ") == pytest.approx(math.pi / 4)
    assert cli.angle("45°") == pytest.approx(math.pi / 4)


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


@pytest.mark.parametrize("args, match", [
    (["--eps", "-0.1"], "`eps` must be > 0, got -0.1"),
    (["--eps", "nan"], "`eps` must be finite, got nan"),
    (["--theta0", "100deg"], "`theta0` must be in (0, pi/2) rad, got 1.745"),
    (["--theta0", "0"], "`theta0` must be in (0, pi/2) rad, got 0.0"),
    (["--dt", "0"], "`dt` must be > 0, got 0.0"),
    (["--unknown", "theta0"], "`vartheta0` must be given"),
    (["--unknown", "theta0", "--vartheta0", "-1"], "`vartheta0` must be > 0, got -1.0"),
    (["--theta0", "80deg"], "no takeoff solution for `vartheta0` in the searched range (0.05, 3)"),
    (["--vartheta0", "7"], "`vartheta0` is Newton's start for vartheta0 and must lie in its searched range (0.05, 3), "
                           "got 7.0"),
    (["--eps", "0.5"], "changes sign only across discontinuities of the release map"),
    (["--t-max", "-1"], "`t_max` must be > 0, got -1.0"),
])
def test_bad_input_exits_2_naming_the_parameter(capsys, args, match):
    assert cli.main(["takeoff", *args]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith("polevault takeoff: error: ")
    assert match in captured.err


@pytest.mark.parametrize("args, word", [(["--theta0", "thirty"], "30deg"), (["--unknown", "speed"], "speed"),
                                        (["--eps", "x"], "--eps")])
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
    proc = subprocess.run([sys.executable, "-m", "polevault", "takeoff"], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert round(float(_row(proc.stdout, "vartheta0")), 4) == 0.4318
    bad = subprocess.run([sys.executable, "-m", "polevault", "takeoff", "--eps", "0"], capture_output=True,
                         text=True, timeout=120)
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
    import polevault.takeoff
    from polevault.integrate import COLLAPSE, IntegrationError

    def collapse(*args, **kwargs):
        raise IntegrationError("the spring collapsed (r < 0.001) at tau = 15", COLLAPSE)

    monkeypatch.setattr(polevault.takeoff, "solve_takeoff", collapse)
    assert cli.main(["takeoff"]) == 1
    err = capsys.readouterr().err
    assert "failed: the spring collapsed" in err and "Traceback" not in err


def test_coarse_dt_is_refused(capsys):
    assert cli.main(["takeoff", "--dt", "2"]) == 2
    assert "`dt` must be <= 0.1" in capsys.readouterr().err


def test_bad_sigma_names_the_option(capsys):
    assert cli.main(["pm", "--sigma", "eps=abc", "--vartheta0", "0.4318"]) == 2
    assert "`--sigma` must be a number or name=value pairs" in capsys.readouterr().err
