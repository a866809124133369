"""``polevault takeoff`` in SI units, ``polevault reality`` and the model-against-measurements section."""

from __future__ import annotations

import json
import math
import warnings

import pytest

import polevault as pv
from polevault import cli
from polevault.athlete import reality

G = 9.81


def _run(capsys, *args) -> tuple[int, str, str]:
    rc = cli.main(list(args))
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_si_takeoff_solves_the_stiffness_and_prints_si(capsys):
    rc, out, err = _run(
        capsys, "takeoff", "--mass", "80", "--pole-length", "5", "--speed", "9.5", "--plant-angle", "30deg"
    )
    assert rc == 0, err
    assert "solved for stiffness" in out
    k = pv.Vaulter(80.0, 5.0, 9.5, math.pi / 6, None).solve().stiffness
    assert f"{k:.2f} N/m  (solved)" in out
    apex = 9.5**2 / (2 * G) + 5.0 * math.sin(math.pi / 6)  # energy conservation at the ideal takeoff
    assert f"{apex:.4f} m at t" in out


def test_si_takeoff_json_carries_physical_and_nondimensional(capsys):
    rc, out, _ = _run(capsys, "takeoff", "--json", "--preset", "elite-women", "--speed", "8.2")
    assert rc == 0
    d = json.loads(out)
    assert d["physical"]["speed_mps"] == 8.2 and d["physical"]["solved"] == "stiffness"
    v = pv.Vaulter.preset("elite-women", speed=8.2)
    assert d["physical"]["apex_height_m"] == pytest.approx(8.2**2 / (2 * G) + v.pole_length * math.sin(v.plant_angle))
    assert d["nondimensional"]["unknown"] == "vartheta0"


def test_si_takeoff_solves_speed_and_plant_angle(capsys):
    rc, out, _ = _run(
        capsys, "takeoff", "--mass", "80", "--pole-length", "5", "--stiffness", "1500", "--plant-angle", "0.5236"
    )
    assert rc == 0 and "solved for speed" in out
    rc, out, _ = _run(
        capsys, "takeoff", "--preset", "elite-men", "--stiffness", "1500", "--solve-for", "plant-angle", "--json"
    )
    assert rc == 0
    d = json.loads(out)["physical"]
    assert d["solved"] == "plant_angle" and d["stiffness_N_per_m"] == 1500.0


@pytest.mark.parametrize(
    "args, match",
    [
        (
            ("--mass", "80", "--pole-length", "5", "--speed", "9.5", "--eps", "0.1"),
            r"--mass \(SI\) cannot be mixed with --eps",
        ),
        (("--preset", "elite-men", "--theta0", "30deg"), r"--preset \(SI\) cannot be mixed with --theta0"),
        (("--speed", "9.5", "--plant-angle", "30deg"), "--mass is needed"),
        (("--mass", "80", "--pole-length", "5", "--speed", "9.5"), "missing: --plant-angle, --stiffness"),
        (("--mass", "80", "--pole-length", "5", "--speed", "9.5", "--plant-angle", "30"), "for degrees write 30deg"),
        (("--mass", "-80", "--pole-length", "5", "--speed", "9.5", "--plant-angle", "30deg"), "`mass` must be > 0"),
        (("--preset", "elite-men", "--speed", "9", "--solve-for", "speed"), "--speed is given and is also"),
        (
            ("--mass", "80", "--pole-length", "5", "--speed", "4.5", "--plant-angle", "30deg"),
            "no ideal takeoff .* `stiffness`",
        ),
    ],
)
def test_si_usage_errors_are_one_line(capsys, args, match):
    import re

    rc, out, err = _run(capsys, "takeoff", *args)
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and re.search(match, err), err


def test_si_warnings_are_one_line_naming_the_quantity(capsys):
    rc, _, err = _run(
        capsys, "takeoff", "--mass", "150", "--pole-length", "5", "--speed", "9.5", "--plant-angle", "30deg"
    )
    assert rc == 0
    assert "polevault takeoff: warning: `mass` = 150 kg is outside the human range" in err


# --- the model against real vaults ---------------------------------------------------------------------
@pytest.fixture(scope="module")
def elite():
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # the presets and the sweep stay quiet
        return reality.reality("elite-men")


def test_model_dh_dv_is_energy_conservation(elite):
    d = elite["dh_dv"]
    v = d["speed_mps"]
    assert d["energy_V_over_g"] == pytest.approx(v / G, rel=1e-15)
    # at the vaulter's own (ideal) speed both ways of changing V have dh/dV = V/g (x'_f = 0 is stationary)
    assert d["adapted_pole"] == pytest.approx(v / G, rel=1e-6)
    assert d["fixed_pole"] == pytest.approx(v / G, rel=1e-8)
    s = elite["sweep"]
    for speed, h in zip(s["speed_mps"], s["adapted_pole_apex_m"]):
        if h is not None:
            rest = elite["vaulter"]["pole_length_m"] * math.sin(elite["vaulter"]["plant_angle_rad"])
            assert h == pytest.approx(speed**2 / (2 * G) + rest, rel=1e-9)
    # a kept pole wastes the horizontal energy x'_f^2 / 2 away from its own speed: never above the energy bound
    for h, e in zip(s["fixed_pole_apex_m"], s["energy_apex_m"]):
        assert h is None or h <= e + 1e-9


def test_paper_vault_in_si(elite):
    p = elite["paper"]
    v = pv.Vaulter.preset("elite-men")
    assert p["stiffness_N_per_m"] == pytest.approx(v.mass * G / (0.1 * v.pole_length), rel=1e-12)
    tk = pv.solve_takeoff(0.1, math.pi / 6)
    assert p["spring_peak_height_m"] == pytest.approx(tk.spring_peak_height * v.pole_length, rel=1e-12)


def test_reality_report_names_the_measurements(elite, capsys):
    text = reality.report(elite)
    wr = reality.WORLD_RECORD
    assert "0.54 m per 1 m/s" in text and f"{wr['height_m']:.2f} m" in text and str(wr["year"]) in text
    for reason in ("Lossless spring", "No muscle work", "Point mass", "bending"):
        assert reason in text
    rc, out, _ = _run(capsys, "reality", "--vaulter", "elite-men")
    assert rc == 0 and out.strip() == text.strip()
    rc, out, _ = _run(capsys, "reality", "--vaulter", "elite-women", "--json")
    assert rc == 0 and json.loads(out)["world_record"]["height_m"] == 5.06


def test_reproduce_refuses_an_unknown_vaulter(tmp_path):
    from polevault.reproduce import reproduce

    with pytest.raises(ValueError, match="`vaulter` must be one of"):
        reproduce(tmp_path / "out", vaulter="martians")


def test_reproduce_with_a_vaulter_adds_the_section(tmp_path):
    from polevault.reproduce import reproduce

    out = tmp_path / "out"
    summary = reproduce(out, n=2, repeats=1, vaulter="club-men")  # the hook, not the statistics
    text = (out / "report.md").read_text()
    assert "## The model against real vaults" in text and 'Vaulter "club-men"' in text
    saved = json.loads((out / "summary.json").read_text())
    assert saved["reality"]["vaulter"]["stiffness_N_per_m"] == pytest.approx(
        summary["reality"]["vaulter"]["stiffness_N_per_m"]
    )


def test_reality_refuses_an_unknown_vaulter():
    with pytest.raises(ValueError, match="`vaulter` must be one of"):
        reality.reality("martians")


# --- polevault vault: an athlete's own vault ---------------------------------------------------------------
VAULT_ARGS = ("--mass", "80", "--pole-length", "5", "--speed", "9.5", "--plant-angle", "30deg", "--stiffness", "1300")


def test_vault_prints_the_si_figures_and_writes_json_and_plot(capsys, tmp_path):
    out_json, plot = tmp_path / "out" / "vault.json", tmp_path / "out" / "vault.png"
    rc, out, err = _run(capsys, "vault", *VAULT_ARGS, "--out", str(out_json), "--plot", str(plot))
    assert rc == 0, err
    d = pv.Vaulter(80.0, 5.0, 9.5, math.radians(30.0), 1300.0).vault().to_physical()
    assert "x' < 0 at release: the mass moves on over the box" in out
    assert f"release time            {d['release_time_s']:.4f} s" in out
    assert f"release speed           {d['release_speed_mps']:.4f} m/s" in out
    assert f"free-flight apex        {d['apex_height_m']:.4f} m" in out
    assert f"spring peak             {d['spring_peak_height_m']:.4f} m" in out
    written = json.loads(out_json.read_text())
    assert written["physical"] == pytest.approx(d) and written["nondimensional"]["outcome"] == "forward"
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rc, out, _ = _run(capsys, "vault", *VAULT_ARGS, "--json")
    assert rc == 0 and json.loads(out) == written


def test_vault_of_a_preset_solves_its_pole(capsys):
    rc, out, err = _run(capsys, "vault", "--preset", "elite-men", "--json")
    assert rc == 0, err
    d = json.loads(out)["physical"]
    v = pv.Vaulter.preset("elite-men")
    assert d["solved"] == "stiffness" and d["outcome"] == "ideal"
    assert d["apex_height_m"] == pytest.approx(v.speed**2 / (2 * G) + v.pole_length * math.sin(v.plant_angle), rel=1e-9)


@pytest.mark.parametrize(
    "args, rc, match",
    [
        ((), 2, "polevault vault: error: give the athlete: --mass --pole-length"),
        ((*VAULT_ARGS, "--t-max", "0.5"), 1, "polevault vault: failed: this athlete's vault has no release"),
        ((*VAULT_ARGS, "--plot", "out/vault"), 2, "`--plot` must end in an image extension"),
    ],
)
def test_vault_failures_are_one_line(capsys, args, rc, match):
    code, out, err = _run(capsys, "vault", *args)
    assert code == rc and out == "" and err.count("\n") == 1 and match in err, err


def test_takeoff_of_a_complete_non_ideal_athlete_points_at_vault(capsys):
    rc, _, err = _run(capsys, "takeoff", *VAULT_ARGS)
    assert rc == 2 and "(`polevault vault`) gives this athlete's own vault" in err, err


def test_si_map_names_its_axes_in_si(capsys):
    argv = ["map", "--mass", "80", "--pole-length", "5", "--stiffness", "1400:1600:2", "--plant-angle", "30deg"]
    rc, out, err = _run(capsys, *argv)
    assert rc == 0, err
    assert out.startswith("takeoff map: 2 stiffness x 1 plant angle, ")


@pytest.mark.parametrize(
    "args, match",
    [
        (("--mass", "-80", "--pole-length", "5", "--speed", "9.5", "--plant-angle", "30deg"), "`mass` must be > 0"),
        (
            ("--mass", "80", "--pole-length", "5", "--speed", "9.5", "--plant-angle", "100deg", "--stiffness", "1300"),
            "`plant_angle` must be in",
        ),
        (("--mass", "80", "--pole-length", "5", "--speed", "9.5"), "missing: --plant-angle, --stiffness"),
        ((*VAULT_ARGS, "--dt", "0"), "`dt` must be"),
        ((*VAULT_ARGS, "--out", "out/"), "--out"),
    ],
)
def test_bad_vault_input_is_one_line_before_computing(capsys, args, match):
    import re

    rc, out, err = _run(capsys, "vault", *args)
    assert rc == 2 and out == "" and err.count("\n") == 1, err
    assert err.startswith("polevault vault: error: ") and re.search(match, err), err
