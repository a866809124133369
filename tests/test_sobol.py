"""Sobol indices of the model (polevault.sobol): Ishigami through the model's path, collocation against
Monte Carlo, PM1's shares as cv -> 0, SALib on the same design, bit-identical streams, bad input."""

from __future__ import annotations

import json
import math
import random
import subprocess
import sys

import numpy as np
import pytest

import polevault as pv
from polevault.model.kernels import RELEASE_NAMES
from polevault.uncertainty import moments
from polevault.uncertainty import sobol_estimators as se
from polevault.uncertainty.collocation import node_values
from polevault.uncertainty.sobol import FunctionModel, StudyModel, design, indices, mc_range

A_ISH, B_ISH = 7.0, 0.1
THREE = ("eps", "vartheta0", "theta0")
COARSE = dict(mode="release", dt=1e-2)  # RK4 at dt = 1e-2 is ~1e-8 accurate: every method shares the grid


def ishigami(x: np.ndarray) -> np.ndarray:
    return np.sin(x[:, 0]) + A_ISH * np.sin(x[:, 1]) ** 2 + B_ISH * x[:, 2] ** 4 * np.sin(x[:, 0])


def ishigami_exact() -> tuple[np.ndarray, np.ndarray]:
    """Closed-form first and total indices of the Ishigami function on [-pi, pi]^3."""
    a, b, pi = A_ISH, B_ISH, math.pi
    v1 = 0.5 * (1 + b * pi**4 / 5) ** 2
    v2 = a**2 / 8
    v13 = b**2 * pi**8 * (1 / 18 - 1 / 50)
    v = v1 + v2 + v13
    return np.array([v1, v2, 0.0]) / v, np.array([v1 + v13, v2, v13]) / v


def ishigami_model() -> FunctionModel:
    marginals = [pv.Uniform(low=-math.pi, high=math.pi).bind(0.0, f"x{k + 1}") for k in range(3)]
    return FunctionModel(ishigami, marginals)


def as_arrays(res, out: str, kind: str = "first") -> np.ndarray:
    return np.array([getattr(res, kind)[out][p] for p in res.params])


# --- Ishigami through the model's path ------------------------------------------------------------------


def test_ishigami_collocation_converges_to_the_closed_form():
    s1, st = ishigami_exact()
    res = indices(ishigami_model(), method="collocation", q=16)  # sin is entire: spectral convergence
    assert res.n == 16**3 and res.method == "collocation"
    np.testing.assert_allclose(as_arrays(res, "f"), s1, atol=1e-9)
    np.testing.assert_allclose(as_arrays(res, "f", "total"), st, atol=1e-9)
    coarse = indices(ishigami_model(), method="collocation", q=5)
    assert np.max(np.abs(as_arrays(coarse, "f") - s1)) > 1e-3  # the check above can fail


def test_ishigami_mc_within_its_confidence_intervals():
    s1, st = ishigami_exact()
    # six intervals at once: at 0.999 each, all hold with probability >= 0.99 (Bonferroni); the percentile
    # bootstrap covers a little less than its level (measured: 5-9 % misses at 0.95 over 150 seeds)
    res = indices(ishigami_model(), method="mc", n=2**14, level=0.999, n_boot=2000)
    assert res.n == 2**14 * 5 and res.n_base == 2**14 and res.n_failed == 0
    for kind, exact in (("first", s1), ("total", st)):
        ci = np.array([getattr(res, f"{kind}_ci")["f"][p] for p in res.params])
        assert np.all((ci[:, 0] <= exact) & (exact <= ci[:, 1])), (kind, ci, exact)
        assert np.all(ci[:, 1] - ci[:, 0] < 0.1)  # informative intervals
        np.testing.assert_allclose(as_arrays(res, "f", kind), exact, atol=0.03)


def test_the_model_goes_through_the_function_path():
    """StudyModel is the model as a function: wrapping collocation's own node evaluation in a FunctionModel
    gives the same indices, for both methods."""
    study = pv.Study(0.05, random=THREE, t=[0.0, 1.0, 2.0], **COARSE)
    model = StudyModel(study, ("x", "tau_f", "apex"))
    slots = [study.random.index(n) for n in model.names]

    def through_collocation(x):
        params = np.tile(study.p0, (len(x), 1))
        params[:, slots] = x
        values = node_values(study, params)  # the rows of quadrature.collocation
        g = len(study.t)
        apex = 2 * g + RELEASE_NAMES.index("apex")
        return np.column_stack([values[:, :g], values[:, 2 * g], values[:, apex]])

    names = ["x0", "x1", "x2", "tau_f", "apex"]
    fn = FunctionModel(through_collocation, model.marginals, names)
    for method in ("collocation", "mc"):
        a = indices(model, method=method, q=4, n=256)
        b = indices(fn, method=method, q=4, n=256)
        # Monte Carlo's block sums are per output: bit-identical; the chaos is a matrix product over outputs
        same = np.array_equal if method == "mc" else lambda u, v: np.allclose(u, v, rtol=1e-12, atol=1e-15)
        for name in ("tau_f", "apex"):
            assert same(as_arrays(a, name), as_arrays(b, name))
            assert same(as_arrays(a, name, "total"), as_arrays(b, name, "total"))
        assert same(as_arrays(a, "x")[:, 1], as_arrays(b, "x1"))


# --- the model: collocation against Monte Carlo --------------------------------------------------------


@pytest.fixture(scope="module")
def study3():
    return pv.Study(0.05, random=THREE, **COARSE)


@pytest.fixture(scope="module")
def mc3(study3):
    # 36 intervals checked at once: at 0.999 each, all hold with probability >= 0.96 (Bonferroni)
    return pv.sobol(study3, method="mc", n=2**15, outputs=RELEASE_NAMES, level=0.999, n_boot=2000)


@pytest.fixture(scope="module")
def coll3(study3):
    return pv.sobol(study3, method="collocation", q=7)


def test_collocation_is_within_the_mc_confidence_intervals(mc3, coll3):
    assert mc3.n == 2**15 * 5 and mc3.n_failed == 0
    for out in RELEASE_NAMES:
        for p in THREE:
            for kind in ("first", "total"):
                lo, hi = getattr(mc3, f"{kind}_ci")[out][p]
                value = getattr(coll3, kind)[out][p]
                assert lo <= value <= hi, (out, p, kind, lo, value, hi)
                assert hi - lo < 0.1


def test_collocation_has_converged_in_q(study3, coll3):
    finer = pv.sobol(study3, q=9, outputs=RELEASE_NAMES)
    for out in RELEASE_NAMES:
        np.testing.assert_allclose(as_arrays(coll3, out), as_arrays(finer, out), atol=1e-5)
        np.testing.assert_allclose(as_arrays(coll3, out, "total"), as_arrays(finer, out, "total"), atol=1e-5)


def test_first_order_sum_at_most_one_at_most_total_sum(mc3, coll3):
    for out in RELEASE_NAMES:
        first, total = as_arrays(coll3, out), as_arrays(coll3, out, "total")
        assert first.sum() <= 1 + 1e-12 and total.sum() >= 1 - 1e-12
        assert np.all(first <= total + 1e-12) and np.all(first >= -1e-12)
        f_ci = np.array([mc3.first_ci[out][p] for p in THREE])
        t_ci = np.array([mc3.total_ci[out][p] for p in THREE])
        assert f_ci[:, 0].sum() <= 1 <= t_ci[:, 1].sum(), out
    x = np.array([coll3.first["x"][p] for p in THREE])
    xt = np.array([coll3.total["x"][p] for p in THREE])
    assert np.all(x.sum(axis=0) <= 1 + 1e-12) and np.all(xt.sum(axis=0)[1:] >= 1 - 1e-12)


def test_the_interactions_are_seen(coll3):
    """Totals exceed first-order indices where the outputs are not additive (y_f, ydot_f, apex)."""
    gap = as_arrays(coll3, "ydot_f", "total") - as_arrays(coll3, "ydot_f")
    assert gap.max() > 0.02


def test_grid_indices_are_arrays_on_t_and_x0_depends_on_theta0_only(coll3):
    assert coll3.t.shape == coll3.first["x"]["eps"].shape and not coll3.t.flags.writeable
    # x(0) = cos(theta0): all its variance is theta0's
    assert coll3.first["x"]["theta0"][0] == pytest.approx(1.0, abs=1e-12)
    assert abs(coll3.total["x"]["eps"][0]) < 1e-12


@pytest.mark.parametrize("mode", ["release", "spring"])
def test_first_order_indices_converge_to_pm1_shares(mode):
    """With cv -> 0 the output is linear in the parameters, whose first-order indices are the linear shares."""
    errors = []
    for cv in (1e-2, 1e-3):
        kw = dict(random=THREE, mode=mode, dt=1e-2, t=np.linspace(0.5, 3.0, 6))
        res = pv.sobol(cv, q=3, **kw)
        pm = pv.perturbation(cv, order=1, **kw).shares
        outs = ("x", "y") + (RELEASE_NAMES if mode == "release" else ())
        errors.append(max(np.max(np.abs(np.asarray(res.first[o][p]) - pm[p][o])) for o in outs for p in THREE))
    assert errors[1] < 1e-4 and errors[1] < errors[0] / 30, errors  # O(cv^2)


def test_mc_agrees_with_salib_on_the_same_design():
    salib = pytest.importorskip("SALib.analyze.sobol")
    study = pv.Study(0.05, random=THREE, **COARSE)
    model = StudyModel(study, ("tau_f", "apex"))
    n, d = 2**12, 3
    a, b = design(model, 7, 0, n)
    runs = [a] + [np.where(np.arange(d) == k, b, a) for k in range(d)] + [b]  # SALib's order: A, AB_k, B
    apex = model.columns(model.layout.width)["apex"]
    values = [model.evaluate(x)[0][:, apex] for x in runs]
    y = np.stack(values, axis=1).reshape(-1)  # per base sample: A, AB_1..AB_d, B
    problem = {"num_vars": d, "names": list(THREE), "bounds": [[0, 1]] * d}
    ref = salib.analyze(problem, y, calc_second_order=False, num_resamples=200, seed=4)
    ours = indices(model, method="mc", n=n, seed=7)
    first, total = as_arrays(ours, "apex"), as_arrays(ours, "apex", "total")
    assert np.all(np.abs(first - ref["S1"]) <= ref["S1_conf"]), (first, ref["S1"], ref["S1_conf"])
    assert np.all(np.abs(total - ref["ST"]) <= ref["ST_conf"]), (total, ref["ST"], ref["ST_conf"])


# --- streams: the same indices for any chunking, block order, thread count, process -----------------------


def _flat(res) -> np.ndarray:
    parts = []
    for kind in ("first", "total", "first_ci", "total_ci"):
        for out in res.outputs:
            for p in res.params:
                parts.append(np.ravel(getattr(res, kind)[out][p]))
    return np.concatenate(parts)


@pytest.fixture(scope="module")
def small():
    study = pv.Study(0.05, random=THREE, t=np.linspace(0, 4, 9), **COARSE)
    return study, pv.sobol(study, method="mc", n=1000, seed=3)


def test_chunks_and_threads_give_identical_indices(small):
    study, ref = small
    for kw in (dict(chunk=64), dict(chunk=320), dict(threads=1), dict(threads=2, chunk=128)):
        res = pv.sobol(study, method="mc", n=1000, seed=3, **kw)
        assert np.array_equal(_flat(res), _flat(ref)), kw


def test_ranges_in_shuffled_order_give_identical_indices(small):
    study, ref = small
    model = StudyModel(study, ref.outputs)
    n_blocks = math.ceil(1000 / moments.BLOCK)
    ranges = [(b, min(n_blocks, b + 3)) for b in range(0, n_blocks, 3)]
    random.Random(1).shuffle(ranges)
    parts = {r: mc_range(*r, model, 3, 1000) for r in ranges}  # evaluated in a shuffled order
    merger = se.SaltelliMerger()
    for r in sorted(parts):  # merged in block-index order
        merger.push_blocks(parts[r].blocks)
    first, total = se.indices(merger.result())
    col = model.columns(first.shape[1])["apex"]
    assert np.array_equal(first[:, col], as_arrays(ref, "apex"))
    assert np.array_equal(total[:, col], as_arrays(ref, "apex", "total"))


def test_a_second_process_gives_identical_indices(small):
    study, ref = small
    code = (
        "import json, numpy as np, polevault as pv\n"
        "s = pv.Study(0.05, random=('eps', 'vartheta0', 'theta0'), t=np.linspace(0, 4, 9), mode='release', dt=1e-2)\n"
        "print(json.dumps(pv.sobol(s, method='mc', n=1000, seed=3, threads=1).to_dict()))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    other = json.loads(out.strip().splitlines()[-1])
    mine = json.loads(json.dumps(ref.to_dict()))
    for key in ("first", "total", "first_ci", "total_ci", "variance"):
        assert other[key] == mine[key], key


def test_the_design_is_a_pure_function_of_the_base_index(small):
    """Base sample i is row i of the stream of width 2d: the first n of a longer design are the n."""
    study, _ = small
    model = StudyModel(study, ("apex",))
    a, b = design(model, 3, 0, 200)
    a2, b2 = design(model, 3, 150, 300)
    assert np.array_equal(a[150:], a2[:50]) and np.array_equal(b[150:], b2[:50])
    assert not np.array_equal(a, b)


# --- the result, zero spread, failures, progress -------------------------------------------------------


def test_result_is_frozen_and_serialises(small):
    _, res = small
    d = res.to_dict()
    json.dumps(d)
    assert d["method"] == "mc" and d["params"] == list(THREE) and d["n_base"] == 1000
    with pytest.raises(ValueError, match="read-only"):
        res.first["x"]["eps"][0] = 1.0
    rows = res.table()
    assert [(r["output"], r["param"]) for r in rows] == [(o, p) for o in RELEASE_NAMES for p in THREE]
    assert set(rows[0]) == {"output", "param", "first", "total", "first_low", "first_high", "total_low", "total_high"}
    assert all(isinstance(v, float) for r in rows for k, v in r.items() if k not in ("output", "param"))


def test_a_zero_spread_parameter_has_zero_indices():
    res = pv.sobol({"eps": 0.05, "vartheta0": 0.0}, q=5, outputs=["apex"], dt=1e-2)
    assert res.first["apex"]["vartheta0"] == 0.0 and res.total["apex"]["vartheta0"] == 0.0
    assert res.first["apex"]["eps"] == pytest.approx(1.0, abs=1e-12) and res.n == 5
    none = pv.sobol(0.0, method="mc", n=64, outputs=["apex"], dt=1e-2)
    assert none.first["apex"] == {"eps": 0.0, "vartheta0": 0.0} and none.first_ci["apex"]["eps"] == (0.0, 0.0)


def test_failed_runs_drop_their_base_sample_and_warn():
    # vartheta0 at cv 0.4 puts ~0.6 % of its draws below 0: those runs are invalid
    with pytest.warns(RuntimeWarning):
        study = pv.Study(uncertain={"eps": pv.Normal(0.05), "vartheta0": pv.Normal(0.4)}, **COARSE)
    with pytest.warns(RuntimeWarning, match="base samples dropped"):
        res = pv.sobol(study, method="mc", n=2048, outputs=["apex"])
    assert 0 < res.n_failed < 100 and res.n_base == 2048 - res.n_failed
    assert "non-positive or out-of-range parameter" in res.failures
    with pytest.raises(ValueError, match="collocation node"):
        pv.sobol(study, q=12, outputs=["apex"])


def test_progress_shows_a_bar_of_the_runs(small, capsys):
    study, _ = small
    pv.sobol(study, method="mc", n=300, chunk=128, outputs=["apex"], progress=True)
    err = capsys.readouterr().err
    assert "sobol:" in err and "/1.50k" in err  # 300 base samples of (d + 2) = 5 runs


def test_lognormal_inputs_use_their_own_rule():
    """A log-normal eps: collocation (Gauss-Hermite in log eps) agrees with Monte Carlo of the same study."""
    study = pv.Study(uncertain={"eps": pv.LogNormal(0.2), "vartheta0": pv.Uniform(0.05)}, **COARSE)
    coll = pv.sobol(study, q=8, outputs=["apex", "tau_f"])
    mc = pv.sobol(study, method="mc", n=2**13, outputs=["apex", "tau_f"], level=0.99)
    for out in ("apex", "tau_f"):
        for p in ("eps", "vartheta0"):
            lo, hi = mc.first_ci[out][p]
            assert lo <= coll.first[out][p] <= hi, (out, p)


# --- bad input --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, words",
    [
        (dict(uncertain={"eps": "lognorm:0.1"}), ["`uncertain", "unknown distribution 'lognorm'"]),
        (dict(uncertain={"foo": pv.LogNormal(0.1)}), ["`uncertain`", "'foo'"]),
        (dict(uncertain={"eps": pv.LogNormal(-0.1)}), ["`cv` of eps", ">= 0", "-0.1"]),
        (dict(uncertain={"eps": pv.Normal(float("nan"))}), ["`cv` of eps", "finite"]),
        (dict(uncertain={"eps": pv.Uniform(low=0.2, high=0.3)}), ["`low`, `high` of eps", "nominal"]),
        (dict(outputs=["apex", "height"]), ["`outputs`", "'height'"]),
        (dict(outputs=["apex"], mode="spring"), ["`outputs`", "release"]),
        (dict(outputs=[]), ["`outputs`"]),
        (dict(outputs=["x", "x"]), ["`outputs`", "repeat"]),
        (dict(correlation=[[1, 0.5], [0.5, 1]]), ["`correlation`", "independent"]),
        (dict(method="pce"), ["`method`", "'pce'"]),
        (dict(q=1), ["`q`", "[2, 20]"]),
        (dict(n=1, method="mc"), ["`n`", ">= 2"]),
        (dict(n_boot=0), ["`n_boot`"]),
        (dict(level=np.float64(1.0)), ["`level`", "got 1.0"]),
        (dict(seed=-1), ["`seed`"]),
        (dict(progress=3), ["`progress`"]),
    ],
)
def test_bad_input_names_the_argument(kwargs, words):
    with pytest.raises(ValueError) as err:
        pv.sobol(**kwargs)
    for w in words:
        assert w in str(err.value), (w, str(err.value))
    assert "np.float64" not in str(err.value)


def test_a_study_with_correlation_is_refused():
    study = pv.Study(0.05, correlation=[[1, 0.3], [0.3, 1]], mode="release")
    with pytest.raises(ValueError, match="`correlation`.*independent"):
        pv.sobol(study)
    with pytest.raises(ValueError, match="`mode` cannot be given together with a Study"):
        pv.sobol(pv.Study(0.05), mode="release")


# --- estimates that break the indices' bounds -------------------------------------------------------
def test_mc_estimates_outside_their_bounds_are_flagged_in_the_result_and_warned():
    """n = 512 at cv 0.49: first(eps) 1.0955 above its total 0.8708, total(vartheta0) 2.09, and only the
    small-n warning said anything."""
    with pytest.warns(RuntimeWarning, match=r"break 0 <= first <= total <= 1 .*raise `n`"):
        res = pv.sobol(0.49, method="mc", n=512, outputs=("apex",))
    first, total = res.first["apex"], res.total["apex"]
    assert first["eps"] > total["eps"] and total["vartheta0"] > 1  # the case is still the issue's
    flagged = " ".join(res.flags)
    assert "apex: first(eps)" in flagged and "above total(eps)" in flagged
    assert "total(vartheta0) = 2.09" in flagged and "outside [0, 1]" in flagged
    assert res.to_dict()["flags"] == list(res.flags)


def test_a_well_sampled_mc_run_flags_nothing(mc3):
    assert mc3.flags == ()


def test_collocation_indices_are_never_flagged(coll3):
    assert coll3.flags == ()


def test_mc_indices_have_no_2_percent_bias_against_a_closed_form():
    """f = x1 + 2 x2 + 3 x3 on [-1, 1]^3: first = total = (1, 4, 9) / 14.  At n = 2^18 the relative 95 %
    half-widths of first(x3) and the totals are ~0.5 % (SE ~0.25 %); their mean relative error must stay
    within 1 % (about 4 SE of the mean), which a bias of 2 % in every index (x1.02) cannot."""
    coef = np.array([1.0, 2.0, 3.0])
    exact = coef**2 / (coef**2).sum()
    marginals = [pv.Uniform(low=-1.0, high=1.0).bind(0.0, f"x{k + 1}") for k in range(3)]
    res = indices(FunctionModel(lambda x: x @ coef, marginals), method="mc", n=2**18, seed=0)
    first, total = as_arrays(res, "f"), as_arrays(res, "f", "total")
    est = np.array([first[2], *total])
    want = np.array([exact[2], *exact])
    ci = np.array([res.first_ci["f"]["x3"], *(res.total_ci["f"][p] for p in res.params)])
    assert np.all((ci[:, 1] - ci[:, 0]) / 2 / want < 0.007)  # the test is as tight as its docstring says
    assert abs(np.mean(est / want - 1)) < 0.01
    np.testing.assert_allclose(est, want, rtol=0.015)
