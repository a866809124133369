"""Results as tables and in short: ``to_pandas()`` of Moments, TakeoffMap, SobolResult (pandas an extra) and
reprs that summarise instead of dumping 101-element arrays."""

from __future__ import annotations

import math
import re
import sys

import numpy as np
import pytest

import polevault as pv
from polevault.runtime import extras

CURVES = ("mean_x", "std_x", "mean_y", "std_y")


@pytest.fixture(scope="module")
def mc():
    return pv.monte_carlo(0.05, n=500, mode="release", dt=0.01)


@pytest.fixture(scope="module")
def pm():
    return pv.perturbation(0.05, dt=0.01)


@pytest.fixture(scope="module")
def tmap():
    return pv.takeoff_map([0.1, 0.2], [0.5, 0.6, 1.5])  # theta0 = 1.5 rad has no takeoff


@pytest.fixture(scope="module")
def sobol_gh():
    return pv.sobol(0.05, mode="release", q=3, dt=0.01)


@pytest.fixture(scope="module")
def sobol_mc():
    with pytest.warns(RuntimeWarning):  # few blocks and replicates: the intervals are rough, which is fine here
        return pv.sobol(0.05, method="mc", n=256, mode="release", outputs=("apex", "y"), n_boot=20, dt=0.01)


def test_moments_to_pandas_has_a_row_per_time_and_the_release_outcomes(mc, pm):
    pytest.importorskip("pandas")
    df = mc.to_pandas()
    assert list(df.columns) == ["t", *CURVES, *(f"se_{c}" for c in CURVES)]
    assert len(df) == len(mc.t)
    np.testing.assert_array_equal(df["t"].to_numpy(), mc.t)
    for c in CURVES:
        np.testing.assert_array_equal(df[c].to_numpy(), getattr(mc, c))
        np.testing.assert_array_equal(df[f"se_{c}"].to_numpy(), mc.se[c])
    rel = mc.to_pandas(release=True)
    assert list(rel.index) == list(mc.release) and list(rel.columns) == ["mean", "std", "se_mean", "se_std"]
    for name, (mu, sd) in mc.release.items():
        assert (rel.loc[name, "mean"], rel.loc[name, "std"]) == (mu, sd)
        assert (rel.loc[name, "se_mean"], rel.loc[name, "se_std"]) == mc.se["release"][name]
    assert list(pm.to_pandas().columns) == ["t", *CURVES]  # no standard errors outside Monte Carlo
    with pytest.raises(ValueError, match=r"`release=True` needs release-mode moments, got mode='spring'"):
        pm.to_pandas(release=True)


def test_takeoff_map_to_pandas_has_a_row_per_point(tmap):
    pytest.importorskip("pandas")
    df = tmap.to_pandas()
    assert len(df) == tmap.status.size == 6
    for k, row in enumerate(df.itertuples()):
        i, j = divmod(k, len(tmap.theta0))
        assert (row.eps, row.theta0) == (tmap.eps[i], tmap.theta0[j])
        assert row.status == tmap.status[i, j] and row.reason == tmap.reason(i, j)
        for name in ("vartheta0", "release_time", "apex_height", "spring_peak_height", "spring_peak_time"):
            want = getattr(tmap, name)[i, j]
            got = getattr(row, name)
            assert got == want or (math.isnan(want) and math.isnan(got))
    assert df["apex_height"].isna().sum() == 2  # the two points without a takeoff


def test_sobol_to_pandas_has_a_row_per_output_parameter_and_time(sobol_gh, sobol_mc):
    pytest.importorskip("pandas")
    df = sobol_gh.to_pandas()
    scalars = df[df["t"].isna()]
    assert scalars[["output", "param", "first", "total"]].to_dict("records") == sobol_gh.table()
    x_eps = df[(df["output"] == "x") & (df["param"] == "eps")]
    np.testing.assert_array_equal(x_eps["t"].to_numpy(), sobol_gh.t)
    np.testing.assert_array_equal(x_eps["total"].to_numpy(), sobol_gh.total["x"]["eps"])
    assert len(df) == len(sobol_gh.params) * (2 * len(sobol_gh.t) + len(sobol_gh.outputs) - 2)
    mc_df = sobol_mc.to_pandas()
    apex = mc_df[mc_df["output"] == "apex"].drop(columns="t").to_dict("records")
    assert apex == sobol_mc.table()  # with the confidence intervals
    y = mc_df[(mc_df["output"] == "y") & (mc_df["param"] == "vartheta0")]
    np.testing.assert_array_equal(y["first_high"].to_numpy(), np.asarray(sobol_mc.first_ci["y"]["vartheta0"])[:, 1])


@pytest.mark.parametrize("which", ["mc", "tmap", "sobol_gh"])
def test_to_pandas_without_pandas_names_the_extra(request, monkeypatch, which):
    res = request.getfixturevalue(which)
    monkeypatch.setitem(sys.modules, "pandas", None)
    name = type(res).__name__
    line = re.escape(extras.install_line("tables"))  # a command that works as written (test_packaging runs it)
    with pytest.raises(ImportError, match=rf"{name}\.to_pandas needs pandas: {line}$"):
        res.to_pandas()


@pytest.mark.parametrize("which", ["mc", "pm", "tmap", "sobol_gh", "sobol_mc", "sweep"])
def test_reprs_summarise_instead_of_dumping_arrays(request, which):
    res = pv.sweep({"eps": [0.1, 0.12], "theta0": [0.5]}) if which == "sweep" else request.getfixturevalue(which)
    text = repr(res)
    assert "array(" not in text and "mappingproxy" not in text
    assert len(text) < 1000, len(text)
    assert text.startswith(type(res).__name__ + "(")


def test_the_reprs_figures_are_the_results(mc, tmap, sobol_gh):
    text = repr(mc)
    assert "method='mc'" in text and "mode='release'" in text and "n=500" in text
    assert f"t: {len(mc.t)} values in [0, {mc.t[-1]:.6g}]" in text
    mu, sd = mc.release["apex"]
    assert f"release apex = ({mu:.6g}, {sd:.6g})" in text
    assert f"mean_y(t={mc.t[-1]:.6g}) = {mc.mean_y[-1]:.6g}" in text
    text = repr(tmap)
    assert "2 eps x 3 theta0" in text and "4 of 6 with an ideal takeoff" in text
    assert f"apex_height: 2x3 values in [{np.nanmin(tmap.apex_height):.6g}, {np.nanmax(tmap.apex_height):.6g}]" in text
    text = repr(sobol_gh)
    first, total = sobol_gh.first["apex"]["eps"], sobol_gh.total["apex"]["eps"]
    assert f"apex first/total: eps {first:.4f}/{total:.4f}" in text
