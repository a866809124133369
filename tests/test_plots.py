"""Figures: the paper's Fig. 2 (trajectory) is drawn with equal axes and saves to a PNG."""

from __future__ import annotations

import math

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

from polevault import simulate  # noqa: E402
from polevault.plots import figures as plots  # noqa: E402

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def traj():
    return simulate(0.1, math.pi / 6, 0.4317938021807541, mode="release")


def test_trajectory_figure_has_equal_aspect_and_the_path(traj):
    fig = plots.trajectory_figure(traj)
    try:
        assert isinstance(fig, matplotlib.figure.Figure)
        (ax,) = fig.axes
        assert ax.get_aspect() == 1.0  # "equal"
        # the pole phase and the flight are drawn from the trajectory's own arrays
        lines = ax.get_lines()
        n = traj.n_pole
        pole = lines[0]
        np.testing.assert_array_equal(pole.get_xdata(), traj.x[:n])
        np.testing.assert_array_equal(pole.get_ydata(), traj.y[:n])
        flight = lines[1]
        np.testing.assert_array_equal(flight.get_ydata(), traj.y[n - 1 :])
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert any("release" in s and f"{traj.release_time:.3f}" in s for s in labels)
        assert any("apex" in s and f"{traj.apex_height:.3f}" in s for s in labels)
        assert ax.get_xlabel() and ax.get_ylabel()
    finally:
        matplotlib.pyplot.close(fig)


def test_save_writes_a_png(traj, tmp_path):
    fig = plots.trajectory_figure(traj)
    path = tmp_path / "vault.png"
    plots.save(fig, path)
    assert path.stat().st_size > 1000
    assert path.read_bytes()[:8] == PNG_MAGIC
    assert not matplotlib.pyplot.fignum_exists(fig.number)  # save closes the figure


def test_figure_on_a_given_axes_and_from_parameters(tmp_path):
    plt = matplotlib.pyplot
    fig, ax = plt.subplots()
    try:
        out = plots.trajectory_figure(eps=0.12, theta0=math.radians(25), vartheta0=0.8, ax=ax)
        assert out is fig
        assert ax.get_aspect() == 1.0
        assert "0.8000" in ax.get_title()
        # drawn from a simulation of those parameters
        ref = simulate(0.12, math.radians(25), 0.8)
        np.testing.assert_allclose(ax.get_lines()[0].get_xdata(), ref.x[: ref.n_pole])
        fig.savefig(tmp_path / "b.png")
        assert (tmp_path / "b.png").stat().st_size > 0
    finally:
        plt.close(fig)


# --- save: the format from a known extension, written atomically ------------------------------------
@pytest.mark.parametrize("name", ["vault", "vault.txt", "vault.png.bak"])
def test_save_requires_a_known_image_extension(traj, tmp_path, name):
    fig = plots.trajectory_figure(traj)
    with pytest.raises(ValueError, match=r"`path` must end in an image extension \(.*\), got ") as info:
        plots.save(fig, tmp_path / name)
    assert ".png" in str(info.value) and ".pdf" in str(info.value) and repr(str(tmp_path / name)) in str(info.value)
    assert list(tmp_path.iterdir()) == []
    assert not matplotlib.pyplot.fignum_exists(fig.number)


def test_save_pdf_and_a_new_directory(traj, tmp_path):
    path = tmp_path / "new" / "vault.pdf"
    plots.save(plots.trajectory_figure(traj), path)
    assert path.read_bytes()[:4] == b"%PDF"
    assert [p.name for p in path.parent.iterdir()] == ["vault.pdf"]


def test_a_failing_save_keeps_the_previous_file_and_leaves_no_temporary(traj, tmp_path, monkeypatch):
    path = tmp_path / "vault.png"
    path.write_bytes(b"previous")
    fig = plots.trajectory_figure(traj)

    def half_then_fail(target, *args, **kwargs):
        target.write(b"\x89PNG half")
        raise KeyboardInterrupt

    monkeypatch.setattr(fig, "savefig", half_then_fail)
    with pytest.raises(KeyboardInterrupt):
        plots.save(fig, path)
    assert [p.name for p in tmp_path.iterdir()] == ["vault.png"]
    assert path.read_bytes() == b"previous"


# --- the takeoff map's figure: an athlete's in SI, labelled colorbars, even bands ---------------------------
def _colorbar_labels(fig) -> list[str]:
    """The labels of the figure's colorbars (the axes a colorbar draws into carry its label)."""
    return [ax.get_ylabel() for ax in fig.axes if ax.get_label() == "<colorbar>"]


@pytest.fixture(scope="module")
def si_map():
    import polevault as pv

    k, angle = np.array([1200.0, 1600.0, 2000.0]), np.radians([25.0, 30.0, 35.0])
    return pv.takeoff_map(stiffness=k, plant_angle=angle, mass=80.0, pole_length=5.0)


def test_si_map_figure_is_in_metres_newtons_and_degrees(si_map, tmp_path, monkeypatch):
    from polevault.maps import takeoff_map as takeoffmap
    from polevault.plots import takeoff_map as map_files
    from polevault.plots import takeoff_map as map_plots

    drawn = []
    monkeypatch.setattr(plots, "save", lambda fig, path, stage=None: drawn.append(fig))
    map_files.write_map(si_map, tmp_path / "map")  # the figure the CLI's --out writes (the map keeps its athlete)
    [fig] = drawn
    panels = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert panels[0].get_ylabel() == "pole stiffness $k$ (N/m)"
    assert all(ax.get_xlabel() == r"plant angle $\theta_0$ (deg)" for ax in panels)
    assert _colorbar_labels(fig) == ["run-up speed $V_0$ (m/s)", "apex $h$ (m)"]
    lo, hi = panels[0].get_ylim()
    assert lo == pytest.approx(1200.0) and hi == pytest.approx(2000.0)  # the stiffness axis, not eps
    lo, hi = panels[0].get_xlim()
    assert lo == pytest.approx(25.0) and hi == pytest.approx(35.0)
    # the map keeps its athlete: drawn without a vaulter it is still the athlete's figure (the CLI's --plot)
    own = map_plots.takeoff_map_figure(si_map)
    assert _colorbar_labels(own) == ["run-up speed $V_0$ (m/s)", "apex $h$ (m)"]
    assert own.axes[0].get_ylabel() == "pole stiffness $k$ (N/m)"
    nd = map_plots.takeoff_map_figure(
        takeoffmap.takeoff_map([0.1, 0.11], np.radians([28.0, 32.0]))
    )  # over eps: the model's
    assert _colorbar_labels(nd) == [r"$\vartheta_0 = V_0 / (R_0 \sqrt{k/m})$", "$h$ (over $R_0$)"]


def test_map_bands_are_even_with_a_long_tail_in_one_band():
    from polevault.plots import takeoff_map as map_plots

    rng = np.random.default_rng(0)
    apex = np.concatenate([rng.uniform(1.0, 1.5, 950), rng.uniform(1.5, 13.5, 50)])  # a 1/eps tail
    levels, extend = map_plots._levels(apex)
    steps = np.diff(levels)
    assert np.allclose(steps, steps[0]) and extend == "max"
    assert levels[0] <= apex.min() and levels[-1] < apex.max() and len(levels) >= 6
    levels, extend = map_plots._levels(np.linspace(0.05, 0.95, 400))
    assert extend == "neither" and levels[0] <= 0.05 and levels[-1] >= 0.95
    assert np.allclose(np.diff(levels), np.diff(levels)[0])


def test_sobol_time_figure_leaves_out_the_times_of_zero_variance():
    import polevault as pv
    from polevault.plots import sobol as sobol_plots

    res = pv.sobol(0.05, method="collocation", q=3, mode="release", random=("eps", "vartheta0"))
    assert res.variance["x"][0] == 0.0  # every vault starts at the plant: the indices are 0/0 at tau = 0
    fig = sobol_plots.time_figure(res)
    panels = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    for ax, out in zip(panels, ("x", "y")):
        variance = np.asarray(res.variance[out])
        ok = variance > 1e-9 * variance.max()
        assert not ok[0] and ok[1:].all()
        for line in ax.get_lines():
            y = np.asarray(line.get_ydata(), dtype=float)
            assert np.isnan(y[0]) and np.isfinite(y[1:]).all(), line.get_label()
        labels = ax.get_legend_handles_labels()[1]
        assert any("undefined" in label for label in labels)
        assert ax.get_ylabel() == rf"Sobol index of ${out}(\tau)$"


def test_accuracy_cost_figure_shows_the_spread_over_seeds_and_the_mc_rate():
    import json
    from pathlib import Path

    from benchmarks.run import accuracy_figure

    acc = json.loads((Path(__file__).resolve().parents[1] / "benchmarks" / "results.json").read_text())["accuracy"]
    fig = accuracy_figure(acc)
    [ax] = fig.axes
    labels = ax.get_legend_handles_labels()[1]
    assert "Monte Carlo: range over 5 seeds" in labels and r"$\propto n^{-1/2}$ (Monte Carlo's rate)" in labels
    [mc] = [p for name, p in acc["series"].items() if name.startswith("Monte Carlo")]
    runs = np.array([p["runs"] for p in mc], dtype=float)
    [rate] = [line for line in ax.get_lines() if line.get_label().startswith(r"$\propto")]
    y = np.asarray(rate.get_ydata())
    assert np.allclose(y * np.sqrt(runs), y[0] * np.sqrt(runs[0]))  # slope -1/2
    for p in mc:  # each size's median lies inside its seeds' range
        assert len(p["errors"]) == 5 and p["min"] <= p["error"] <= p["max"]


def test_optimize_profile_axes_name_every_design_variable_with_its_definition():
    import polevault as pv
    from polevault.plots.optimize import profile_figure

    res = pv.optimize_takeoff(design=("theta0", "vartheta0"), sigma=0.05, check_n=0, profile_points=5)
    fig = profile_figure(res)
    xlabels = [ax.get_xlabel() for ax in fig.axes]
    assert xlabels == [r"plant angle $\theta_0$ (deg)", r"run-up speed $\vartheta_0 = V_0 / (R_0 \sqrt{k/m})$"]
    assert all(ax.get_ylabel() == r"$E[h] - 1\,\mathrm{std}[h]$" for ax in fig.axes)


def test_readme_and_help_examples_never_write_into_the_tracked_docs():
    import re
    from pathlib import Path

    from polevault import cli

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    written = re.findall(r"--(?:plot|out)[ =]([^\s`]+)", readme)
    assert written and not [p for p in written if p.startswith("docs")], written
    assert [p for p in written if p.startswith("out/")], written  # the examples' files go under out/
    parser = cli.build_parser()
    helps = [a.help or "" for sub in parser._subparsers._group_actions[0].choices.values() for a in sub._actions]
    assert not [h for h in helps if "docs/" in h]
