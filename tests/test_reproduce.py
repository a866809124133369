"""The reproduction (``polevault reproduce``) and the stochastic CLI commands ``mc`` and ``pm``.

``reproduce`` runs once (module fixture, in-process through ``cli.main``, n = 500) and every artefact
is checked: the figures are PNG files, table2.csv has the three method rows, summary.json parses and
carries the takeoff, spring, release and table2 sections with values checked against independent
references (SciPy takeoff, the closed-form apex share), report.md states the errata and the paper's
3.337.  ``mc`` and ``pm`` write <method>.json and <method>.csv, compared with the library results.
"""

from __future__ import annotations

import csv
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from polevault import cli, monte_carlo, perturbation

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

FIGURES = ("fig2.png", "fig3.png", "fig4.png", "fig5.png", "fig6.png", "fig7.png", "fig8.png")
FILES = FIGURES + ("table2.csv", "summary.json", "report.md")
V0 = 0.431793802181272


#: the texts of each figure reproduce saves (file name -> texts), recorded as they are saved
DRAWN: dict = {}


def _texts(fig) -> dict:
    """A figure's suptitle, and each axes' title, x and y labels (a colorbar's axes: its label)."""
    parts = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    bars = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
    return {
        "suptitle": fig._suptitle.get_text() if fig._suptitle is not None else "",
        "axes": [(ax.get_title(), ax.get_xlabel(), ax.get_ylabel()) for ax in parts],
        "colorbars": [ax.get_ylabel() or ax.get_xlabel() for ax in bars],
    }


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    from polevault.plots import figures as plots

    out = tmp_path_factory.mktemp("reproduce")
    save = plots.save

    def recording(fig, path, **kwargs):
        DRAWN[Path(path).name] = _texts(fig)
        save(fig, path, **kwargs)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(plots, "save", recording)
        code = cli.main(["reproduce", "--out", str(out), "--n", "500"])
    return code, out


def test_reproduce_figures_have_titles_axis_and_colorbar_labels(reproduced):
    assert sorted(DRAWN) == sorted(FIGURES)
    for name, texts in DRAWN.items():
        for title, xlabel, ylabel in texts["axes"]:
            assert xlabel and ylabel, (name, texts)
            assert texts["suptitle"] or title, (name, texts)  # every panel is titled, or the figure is
            if xlabel == r"$\tau$":  # a curve over tau is labelled as a function of tau, not of t
                assert "(t)" not in ylabel and "(t)" not in texts["suptitle"], (name, texts)
        assert all(texts["colorbars"]), (name, texts)
    assert "(over $R_0$)" in DRAWN["fig6.png"]["axes"][0][1]  # the apex has its unit


@pytest.fixture(scope="module")
def summary(reproduced):
    return json.loads((reproduced[1] / "summary.json").read_text())


def test_reproduce_exits_zero_and_writes_every_file(reproduced):
    code, out = reproduced
    assert code == 0
    missing = [name for name in FILES if not (out / name).is_file()]
    assert not missing, f"missing {missing} in {sorted(p.name for p in out.iterdir())}"
    for name in FIGURES:
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n", name
        assert len(data) > 10_000, f"{name} is suspiciously small ({len(data)} bytes)"


def test_table2_has_the_four_methods(reproduced):
    with open(reproduced[1] / "table2.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["method"] for r in rows] == [
        "Monte Carlo (n = 500)",
        "perturbation, order 1",
        "perturbation, order 2",
        "collocation, Gauss-Hermite q = 5 (25 runs)",
    ]
    assert list(rows[0]) == ["method", "wall_median_s", "cpu_median_s", "first_call_s", "jit_compile_s", "paper_cpu_s"]
    for r in rows:
        for col in ("wall_median_s", "cpu_median_s", "first_call_s", "jit_compile_s"):
            assert float(r[col]) >= 0.0, (r["method"], col)
        assert float(r["wall_median_s"]) > 0.0
    assert float(rows[0]["paper_cpu_s"]) == 45.45
    assert all(r["paper_cpu_s"] == "" for r in rows[1:])


def test_summary_sections(summary):
    for key in ("takeoff", "spring", "release", "table2"):
        assert key in summary, key
    assert summary["n"] == 500
    assert set(summary["spring"]) == {"0.05", "0.1"} and set(summary["release"]) == {"0.05", "0.1"}
    assert len(summary["table2"]) == 4
    for sigma, entry in summary["spring"].items():
        assert set(entry) == {"mc", "pm1", "pm2", "gh5"}
        assert entry["mc"]["n_failed"] == 0
        for m in ("pm1", "pm2", "gh5"):
            assert all(math.isfinite(v) for v in entry[m].values())


def test_summary_takeoff_matches_the_reference(summary):
    tk = summary["takeoff"]
    v = ref.reference_takeoff(0.1, math.pi / 6)
    assert tk["vartheta0"] == pytest.approx(v, abs=1e-9)
    rel = ref.release_outcomes(0.1, v, math.pi / 6)
    assert tk["release_time"] == pytest.approx(rel["tau_f"], abs=1e-6)
    assert tk["apex_height"] == pytest.approx(v**2 / 0.2 + 0.5, abs=1e-9)
    assert tk["spring_peak_height"] == pytest.approx(ref.reference_spring_peak(0.1, v, math.pi / 6)[1], abs=1e-6)


def test_summary_release_statistics(summary):
    for sigma, entry in summary["release"].items():
        assert set(entry) == {"mc", "pm1", "pm2", "gh5"}
        # closed form at the ideal takeoff: first-order share of eps in Var(apex) is 1/5
        assert entry["pm1"]["shares"]["eps"]["apex"] == pytest.approx(0.2, abs=1e-6)
        assert entry["mc"]["shares"] is None
        for m in ("mc", "pm1", "pm2", "gh5"):
            mean, std = entry[m]["release"]["apex"]
            assert 1.3 < mean < 1.6 and std > 0
        # first-order std of the apex: sigma v^2/eps sqrt(5/4)
        v = summary["takeoff"]["vartheta0"]
        assert entry["pm1"]["release"]["apex"][1] == pytest.approx(
            float(sigma) * v**2 / 0.1 * math.sqrt(1.25), rel=1e-6
        )


def _release_gauss_hermite(v: float, sigma: float, q: int = 5) -> dict:
    """name -> (mean, std) of the release outcomes over eps, vartheta0 relative normals (theta0 fixed, as in
    the reproduction): a tensor Gauss-Hermite sum of SciPy releases, independent of polevault."""
    from scipy.special import roots_hermitenorm

    z, w = roots_hermitenorm(q)
    w = w / math.sqrt(2 * math.pi)
    names = ("tau_f", "x_f", "y_f", "xdot_f", "ydot_f", "apex")
    rows, weights = [], []
    for a in range(q):
        for b in range(q):
            out = ref.release_outcomes(0.1 * (1 + sigma * z[a]), v * (1 + sigma * z[b]), math.pi / 6)
            rows.append([out[k] for k in names])
            weights.append(w[a] * w[b])
    rows, weights = np.array(rows), np.array(weights)
    mean = weights @ rows
    std = np.sqrt(weights @ (rows - mean) ** 2)
    return {k: (float(mean[i]), float(std[i])) for i, k in enumerate(names)}


def test_summary_pm1_release_is_the_closed_form_at_the_ideal_takeoff(summary):
    """PM1's means are the nominal release: tau_f of SciPy, x'_f = 0 and the energy apex
    vartheta0^2/(2 eps) + sin(theta0); its apex std is sigma v^2/eps sqrt(5/4) (checked above)."""
    v = summary["takeoff"]["vartheta0"]
    tau_ref, _ = ref.reference_release(0.1, v, math.pi / 6)
    for sigma, entry in summary["release"].items():
        rel = entry["pm1"]["release"]
        assert rel["apex"][0] == pytest.approx(v**2 / 0.2 + 0.5, rel=0, abs=1e-9), sigma
        assert rel["tau_f"][0] == pytest.approx(tau_ref, rel=0, abs=1e-8), sigma
        assert abs(rel["xdot_f"][0]) < 1e-9, sigma


def test_summary_release_moments_match_a_quadrature_of_scipy_releases(summary):
    """gh5 equals the same q = 5 tensor Gauss-Hermite rule summed over SciPy releases (RK4 and SciPy agree
    to ~1e-11 on these outcomes), Monte Carlo is within 4 standard errors of it, and PM2's apex mean is closer to it
    than PM1's by a factor O(sigma^2) (PM1 misses the 1/2 h'' var term, O(sigma^2); PM2's remainder is
    O(sigma^4); measured ratio ~14 sigma^2 here)."""
    v, n = summary["takeoff"]["vartheta0"], summary["n"]
    for sigma, entry in summary["release"].items():
        exact = _release_gauss_hermite(v, float(sigma))
        for name, (mean, std) in exact.items():
            got_mean, got_std = entry["gh5"]["release"][name]
            assert got_mean == pytest.approx(mean, rel=0, abs=1e-9), (sigma, name)
            assert got_std == pytest.approx(std, rel=0, abs=1e-9), (sigma, name)
            mc_mean, mc_std = entry["mc"]["release"][name]
            assert abs(mc_mean - mean) <= 4 * std / math.sqrt(n), (sigma, name)
            assert abs(mc_std - std) <= 4 * std / math.sqrt(2 * (n - 1)), (sigma, name)
        err = {m: abs(entry[m]["release"]["apex"][0] - exact["apex"][0]) for m in ("pm1", "pm2")}
        assert err["pm2"] < 20 * float(sigma) ** 2 * err["pm1"], (sigma, err)


def test_report_states_the_errata_and_the_paper_values(reproduced, summary):
    text = (reproduced[1] / "report.md").read_text()
    assert "Errata" in text
    assert "3.337" in text and "0.432" in text and "1.191" in text
    assert "cos(theta)" in text  # eq. (1)/(4) gravity term
    assert "r(tau_f) = 1" in text  # eq. (7)
    assert "independent normals" in text  # eq. (19)
    assert f"{summary['takeoff']['release_time']:.4f}" in text
    assert f"{summary['takeoff']['vartheta0']:.4f}" in text
    for name in FIGURES:
        assert f"({name})" in text, f"report does not embed {name}"


# --- CLI mc and pm ------------------------------------------------------------------------------------
def _read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    header = path.read_text().splitlines()[0].split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1)


def test_cli_mc_writes_json_and_csv(tmp_path, capsys):
    args = [
        "mc",
        "--mode",
        "spring",  # as the library's default, compared with below
        "--n",
        "300",
        "--seed",
        "4",
        "--vartheta0",
        str(V0),
        "--dt",
        "0.01",
        "--out",
        str(tmp_path),
        "--sigma",
        "eps=0.05,vartheta0=0.1",
    ]
    assert cli.main(args) == 0
    printed = capsys.readouterr()
    assert "mc: spring mode, n = 300" in printed.out
    data = json.loads((tmp_path / "mc.json").read_text())
    header, table = _read_csv(tmp_path / "mc.csv")
    assert header == ["t", "mean_x", "std_x", "mean_y", "std_y"]
    direct = monte_carlo({"eps": 0.05, "vartheta0": 0.1}, 300, vartheta0=V0, dt=0.01, seed=4)
    assert data["method"] == "mc" and data["n"] == 300 and data["problem"]["sigma"] == {"eps": 0.05, "vartheta0": 0.1}
    np.testing.assert_array_equal(np.array(data["std_y"]), direct.std_y)
    assert table.shape == (101, 5)
    np.testing.assert_allclose(
        table, np.column_stack([direct.t, direct.mean_x, direct.std_x, direct.mean_y, direct.std_y]), rtol=1e-15, atol=0
    )


def test_cli_pm_release_writes_json_and_csv(tmp_path, capsys):
    args = [
        "pm",
        "--order",
        "2",
        "--mode",
        "release",
        "--vartheta0",
        str(V0),
        "--random",
        "eps,vartheta0,theta0",
        "--sigma",
        "0.03",
        "--theta0",
        "30deg",
        "--out",
        str(tmp_path),
    ]
    assert cli.main(args) == 0
    printed = capsys.readouterr().out
    assert "pm2: release mode" in printed and "apex" in printed
    data = json.loads((tmp_path / "pm2.json").read_text())
    header, table = _read_csv(tmp_path / "pm2.csv")
    direct = perturbation(0.03, order=2, mode="release", vartheta0=V0, random=("eps", "vartheta0", "theta0"))
    assert data["method"] == "pm2" and data["mode"] == "release"
    assert set(data["shares"]) == {"eps", "vartheta0", "theta0", "interaction"}
    assert data["release"]["apex"] == pytest.approx(list(direct.release["apex"]), rel=1e-14)
    np.testing.assert_allclose(table[:, 4], direct.std_y, rtol=1e-15)
    np.testing.assert_allclose(table[:, 0], direct.t, rtol=1e-15)


def test_cli_reports_bad_arguments_with_the_value(capsys):
    assert cli.main(["pm", "--sigma", "0.7", "--vartheta0", str(V0)]) == 2
    assert "`sigma` must be in [0, 0.5), got 0.7" in capsys.readouterr().err
    assert cli.main(["mc", "--n", "1", "--vartheta0", str(V0)]) == 2
    assert "`n` must be an integer >= 2, got 1" in capsys.readouterr().err
    assert cli.main(["mc", "--random", "eps,mass", "--vartheta0", str(V0)]) == 2
    assert "got 'mass'" in capsys.readouterr().err


# --- reproduce: arguments and output paths checked before computing, nothing partial left ------------
def test_reproduce_leaves_only_its_files(reproduced):
    assert sorted(p.name for p in reproduced[1].iterdir()) == sorted(FILES)  # no temporary names left


@pytest.mark.parametrize("args, words", [(["--seed", "-1"], ["`seed`", "-1"]), (["--n", "1"], ["`n`", "got 1"])])
def test_reproduce_rejects_bad_arguments_before_writing_anything(tmp_path, capsys, args, words):
    out = tmp_path / "out"
    assert cli.main(["reproduce", "--out", str(out), *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("polevault reproduce: error: "), err
    assert all(word in err[0] for word in words), err
    assert not out.exists() or list(out.iterdir()) == []


def _exit_code(argv) -> int:
    try:
        return cli.main(argv)
    except SystemExit as stop:
        return stop.code


def _reproduce_must_not_compute(monkeypatch):
    import polevault.reproduce

    def computed(*args, **kwargs):
        raise AssertionError("reproduce started computing before checking --out")

    monkeypatch.setattr(polevault.reproduce, "solve_takeoff", computed)


@pytest.mark.parametrize("case", ["a file", "/proc/x", "an unwritable directory", "a figure name is a directory"])
def test_reproduce_out_errors_exit_2_before_computing(tmp_path, capsys, monkeypatch, case):
    _reproduce_must_not_compute(monkeypatch)
    (tmp_path / "afile").write_text("keep")
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "fig4.png").mkdir()
    target = {
        "a file": tmp_path / "afile",
        "/proc/x": Path("/proc/x"),
        "an unwritable directory": Path("/proc"),
        "a figure name is a directory": tmp_path / "out",
    }[case]
    assert _exit_code(["reproduce", "--out", str(target)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("polevault reproduce: error: `--out`"), err
    assert str(target) in err[0]
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["fig4.png"]


def test_reproduce_interrupted_half_way_leaves_no_file(tmp_path, capsys, monkeypatch):
    """Ctrl-C after fig2 and the Monte Carlo timing: exit 130, one line, the output directory as before."""
    import polevault.reproduce

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(polevault.reproduce, "perturbation", interrupted)
    out = tmp_path / "out"
    out.mkdir()
    (out / "report.md").write_text("previous run")
    assert cli.main(["reproduce", "--out", str(out), "--n", "100"]) == 130
    assert capsys.readouterr().err.strip().splitlines()[-1] == "polevault reproduce: interrupted"
    assert sorted(p.name for p in out.iterdir()) == ["report.md"]
    assert (out / "report.md").read_text() == "previous run"


def test_reproduce_api_checks_out_before_computing(tmp_path, monkeypatch):
    from polevault.reproduce import reproduce

    _reproduce_must_not_compute(monkeypatch)
    (tmp_path / "afile").write_text("keep")
    with pytest.raises(ValueError, match="`out` must be a directory"):
        reproduce(tmp_path / "afile")
    with pytest.raises(ValueError, match="`repeats` must be an integer >= 1, got 0"):
        reproduce(tmp_path / "out", repeats=0)
    with pytest.raises(ValueError, match="`dt` must be > 0"):
        reproduce(tmp_path / "out", dt=-1e-3)
    assert not (tmp_path / "out").exists()
