"""Sobol index estimators against closed forms (Ishigami, linear models), SALib, and chunking."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from polevault.uncertainty import moments
from polevault.uncertainty import sobol_estimators as se

A_ISH, B_ISH = 7.0, 0.1


def ishigami(x: np.ndarray) -> np.ndarray:
    return np.sin(x[..., 0]) + A_ISH * np.sin(x[..., 1]) ** 2 + B_ISH * x[..., 2] ** 4 * np.sin(x[..., 0])


def ishigami_exact() -> tuple[np.ndarray, np.ndarray]:
    """Closed-form first and total indices of the Ishigami function on [-pi, pi]^3."""
    a, b, pi = A_ISH, B_ISH, math.pi
    v1 = 0.5 * (1 + b * pi**4 / 5) ** 2
    v2 = a**2 / 8
    v13 = b**2 * pi**8 * (1 / 18 - 1 / 50)
    v = v1 + v2 + v13
    return np.array([v1, v2, 0.0]) / v, np.array([v1 + v13, v2, v13]) / v


def saltelli_design(n: int, d: int, seed: int, low=-math.pi, high=math.pi):
    rng = np.random.default_rng(seed)
    a = rng.uniform(low, high, (n, d))
    b = rng.uniform(low, high, (n, d))
    ab = np.stack([np.where(np.arange(d) == i, b, a) for i in range(d)])  # (d, n, d)
    return a, b, ab


def ishigami_outputs(n: int, seed: int = 2):
    """fA (n, 2), fB (n, 2), fAB (3, n, 2): Ishigami and a constant second output."""
    a, b, ab = saltelli_design(n, 3, seed)

    def out(x):
        y = ishigami(x)
        return np.stack([y, np.full_like(y, 0.1)], axis=-1)

    return out(a), out(b), out(ab)


@pytest.fixture(scope="module")
def ishigami_mc():
    fa, fb, fab = ishigami_outputs(2**14)
    blocks = se.block_sums(fa, fb, fab)
    return blocks, se.indices(se.merge_blocks(blocks)), se.bootstrap(blocks, level=0.99)


def test_ishigami_mc_within_bootstrap_ci_and_close(ishigami_mc):
    _, (first, total), (first_ci, total_ci) = ishigami_mc
    s1, st = ishigami_exact()
    # 0.99: six intervals are checked at once
    assert np.all((first_ci[:, 0, 0] <= s1) & (s1 <= first_ci[:, 0, 1])), (first[:, 0], first_ci[:, 0], s1)
    assert np.all((total_ci[:, 0, 0] <= st) & (st <= total_ci[:, 0, 1])), (total[:, 0], total_ci[:, 0], st)
    np.testing.assert_allclose(first[:, 0], s1, atol=0.02)
    np.testing.assert_allclose(total[:, 0], st, atol=0.02)
    assert np.all(first_ci[..., 0] <= first) and np.all(first <= first_ci[..., 1])


def test_ishigami_mc_first_sum_at_most_one_at_most_total_sum(ishigami_mc):
    _, (first, total), (first_ci, total_ci) = ishigami_mc
    assert first_ci[:, 0, 0].sum() <= 1 <= total_ci[:, 0, 1].sum()
    assert first[:, 0].sum() <= 1 + 0.02 and total[:, 0].sum() >= 1 - 0.02


def test_zero_variance_output_gives_zero_indices(ishigami_mc):
    blocks, (first, total), (first_ci, total_ci) = ishigami_mc
    assert blocks[0].m2[1] == 0.0 and se.merge_blocks(blocks).m2[1] == 0.0
    for a in (first, total, first_ci, total_ci):
        assert np.all(a[:, 1] == 0.0)  # 0, not NaN
    x, w = gauss_legendre(5)
    values = np.full((125, 2), 0.1)
    values[:, 0] = ishigami(np.array(list(itertools.product(x, x, x))))
    f, t = se.tensor_indices(values, [w] * 3, [x] * 3)
    assert np.all(f[:, 1] == 0.0) and np.all(t[:, 1] == 0.0) and f[0, 0] > 0.1


def test_chunking_and_grouping_give_identical_indices():
    n = 64 * 23 + 17  # a partial last block
    fa, fb, fab = ishigami_outputs(n, seed=5)
    ref_blocks = se.block_sums(fa, fb, fab)
    assert len(ref_blocks) == 24 and ref_blocks[-1].n == 17
    ref = se.indices(se.merge_blocks(ref_blocks))
    ref_ci = se.bootstrap(ref_blocks, n_boot=50, seed=3)
    for cut in ([], [64], [64 * 5, 64 * 6], [64 * 7, 64 * 16, 64 * 22]):
        edges = [0, *cut, n]
        blocks = []
        merger = se.SaltelliMerger()
        for s, e in itertools.pairwise(edges):  # one call per chunk of rows, as a driver would
            chunk = se.block_sums(fa[s:e], fb[s:e], fab[:, s:e])
            merger.push_blocks(chunk)
            blocks += chunk
        for got in (se.indices(merger.result()), se.indices(se.merge_blocks(blocks))):
            assert all(np.array_equal(g, r) for g, r in zip(got, ref))
        assert all(np.array_equal(g, r) for g, r in zip(se.bootstrap(blocks, n_boot=50, seed=3), ref_ci))
    # one block at a time, with a result() taken midway (which must not disturb the stack)
    merger = se.SaltelliMerger()
    for i, b in enumerate(ref_blocks):
        merger.push(b)
        if i == 10:
            merger.result()
    assert all(np.array_equal(g, r) for g, r in zip(se.indices(merger.result()), ref))


def test_block_sums_do_not_depend_on_memory_layout():
    fa, fb, fab = ishigami_outputs(64, seed=9)
    ref = se.saltelli_blocks(fa, fb, fab)
    wide = np.zeros((3, 128, 4))
    wide[:, ::2, ::2] = fab  # a strided view
    views = (np.asfortranarray(fa), np.asfortranarray(fb), wide[:, ::2, ::2])
    got = se.saltelli_blocks(*views)
    for name in ("mean", "m2", "diff", "cross", "sq"):
        assert np.array_equal(getattr(got, name), getattr(ref, name))
    assert not ref.mean.flags.writeable


def test_block_sums_default_block_is_moments_block():
    fa, fb, fab = ishigami_outputs(3 * moments.BLOCK)
    assert [b.n for b in se.block_sums(fa, fb, fab)] == [moments.BLOCK] * 3


def test_ok_mask_equals_dropping_the_samples():
    fa, fb, fab = ishigami_outputs(64, seed=7)
    ok = np.ones(64, dtype=bool)
    ok[[3, 40, 41]] = False
    fa_bad = fa.copy()
    fa_bad[~ok] = np.nan  # failed samples' values are ignored
    masked = se.saltelli_blocks(fa_bad, fb, fab, ok=ok)
    dropped = se.saltelli_blocks(fa[ok], fb[ok], fab[:, ok])
    assert masked.n == 61
    for name in ("mean", "m2", "diff", "cross", "sq"):
        assert np.array_equal(getattr(masked, name), getattr(dropped, name))
    empty = se.saltelli_blocks(fa_bad, fb, fab, ok=np.zeros(64, dtype=bool))
    assert empty.n == 0
    assert all(
        np.array_equal(g, r) for g, r in zip(se.indices(se.merge_blocks([empty, dropped, empty])), se.indices(dropped))
    )


def test_merge_matches_one_block_of_everything():
    """Merged sums equal the sums of all samples as one block (to rounding): the merge algebra."""
    fa, fb, fab = ishigami_outputs(640, seed=8)
    merged = se.merge_blocks(se.block_sums(fa, fb, fab))
    whole = se.saltelli_blocks(fa, fb, fab)
    for name in ("mean", "m2", "diff", "cross", "sq"):
        np.testing.assert_allclose(getattr(merged, name), getattr(whole, name), rtol=1e-11, atol=1e-9)


def test_an_output_offset_changes_nothing(ishigami_mc):
    """fB is centred on the pooled mean: the plain Saltelli sum of fB * (fAB - fA) would move by
    offset * mean(fAB - fA) / variance, about 10^4 here."""
    fa, fb, fab = ishigami_outputs(2**14)
    blocks = se.block_sums(fa + 1e6, fb + 1e6, fab + 1e6)
    ref, ref_ci = ishigami_mc[1], ishigami_mc[2]
    for got, want in zip(se.indices(se.merge_blocks(blocks)), ref):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)
    for got, want in zip(se.bootstrap(blocks, level=0.99), ref_ci):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)


def test_bootstrap_is_deterministic_per_seed(ishigami_mc):
    blocks = ishigami_mc[0]
    a = se.bootstrap(blocks, n_boot=30, seed=11)
    b = se.bootstrap(blocks, n_boot=30, seed=11)
    c = se.bootstrap(blocks, n_boot=30, seed=12)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not np.array_equal(a[0], c[0])
    assert a[0].shape == (3, 2, 2) and a[1].shape == (3, 2, 2)


def test_bootstrap_width_matches_the_spread_of_independent_estimates():
    """The block bootstrap's 95 % half-width / 1.96 is the standard error of the estimates over
    independent designs (within the scatter of 40 repetitions)."""
    reps, half = [], []
    for seed in range(40):
        fa, fb, fab = ishigami_outputs(2**11, seed=100 + seed)
        blocks = se.block_sums(fa[:, :1], fb[:, :1], fab[:, :, :1])
        first, total = se.indices(se.merge_blocks(blocks))
        reps.append(np.concatenate([first[:, 0], total[:, 0]]))
        if seed < 8:
            fci, tci = se.bootstrap(blocks, n_boot=200, seed=seed)
            half.append(np.concatenate([fci[:, 0, 1] - fci[:, 0, 0], tci[:, 0, 1] - tci[:, 0, 0]]) / (2 * 1.96))
    spread = np.std(reps, axis=0, ddof=1)
    ratio = np.median(half, axis=0) / spread
    assert np.all((ratio > 0.6) & (ratio < 1.6)), ratio


def test_bootstrap_of_one_block_is_that_block():
    fa, fb, fab = ishigami_outputs(64, seed=3)
    b = se.saltelli_blocks(fa, fb, fab)
    first, total = se.indices(b)
    fci, tci = se.bootstrap([b], n_boot=5)
    for ci, ref in ((fci, first), (tci, total)):
        np.testing.assert_allclose(ci[..., 0], ref, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(ci[..., 1], ref, rtol=1e-12, atol=1e-14)


def gauss_legendre(q: int, half: float = math.pi):
    x, w = np.polynomial.legendre.leggauss(q)
    return half * x, w / w.sum()


def tensor_points(nodes_1d):
    return np.array(list(itertools.product(*nodes_1d)))


def test_ishigami_tensor_matches_closed_form():
    x, w = gauss_legendre(20)
    values = ishigami(tensor_points([x] * 3))
    first, total = se.tensor_indices(values, [w] * 3, [x] * 3)
    s1, st = ishigami_exact()
    np.testing.assert_allclose(first[:, 0], s1, rtol=0, atol=1e-12)
    np.testing.assert_allclose(total[:, 0], st, rtol=0, atol=1e-12)
    assert first.sum() <= 1 + 1e-12 <= total.sum() + 2e-12


def gauss_hermite(q: int, mu: float, sd: float):
    z, w = np.polynomial.hermite_e.hermegauss(q)
    return mu + sd * z, w / w.sum()


def test_linear_normal_model_tensor_is_exact():
    mus, sds = [1.0, -2.0, 0.5], [0.3, 1.5, 0.01]
    rules = [gauss_hermite(q, m, s) for q, m, s in zip((3, 4, 5), mus, sds)]
    pts = tensor_points([x for x, _ in rules])
    coef = np.array([[2.0, -1.0, 30.0], [0.0, 1.0, 1.0], [1.0, 0.0, 0.0]]).T  # (d, q_out)
    values = pts @ coef
    first, total = se.tensor_indices(values, [w for _, w in rules], [x for x, _ in rules])
    part = coef**2 * np.array(sds)[:, None] ** 2
    share = part / part.sum(axis=0)
    np.testing.assert_allclose(first, share, rtol=0, atol=1e-12)
    np.testing.assert_allclose(total, share, rtol=0, atol=1e-12)


def test_a_one_node_dimension_contributes_nothing():
    (x1, w1), (x2, w2) = gauss_hermite(4, 0.0, 1.0), (np.array([0.3]), np.array([1.0]))
    pts = tensor_points([x1, x2])
    first, total = se.tensor_indices(np.sin(pts[:, 0]) + 2 * pts[:, 1], [w1, w2], [x1, x2])
    np.testing.assert_allclose(first[:, 0], [1.0, 0.0], atol=1e-14)
    np.testing.assert_allclose(total[:, 0], [1.0, 0.0], atol=1e-14)


def test_basis_on_gauss_hermite_is_normalised_hermite():
    x, w = gauss_hermite(6, 0.0, 1.0)
    basis, projection = se.orthonormal_basis(x, w)
    u = np.linspace(-3, 3, 13)
    he = np.stack(
        [np.polynomial.hermite_e.hermeval(u, np.eye(6)[j]) / math.sqrt(math.factorial(j)) for j in range(6)], axis=1
    )
    np.testing.assert_allclose(basis(u), he, rtol=0, atol=1e-11)
    np.testing.assert_allclose(projection @ basis(x), np.eye(6), atol=1e-13)


def test_pce_reproduces_a_polynomial_everywhere():
    (x1, w1), (x2, w2) = gauss_legendre(4, 1.0), gauss_hermite(3, 2.0, 0.5)

    def f(p):
        return np.stack([1 + p[:, 0] ** 3 * p[:, 1] ** 2 - 2 * p[:, 1], p[:, 0] * p[:, 1]], axis=1)

    pce = se.pce_coefficients(f(tensor_points([x1, x2])), [w1, w2], [x1, x2])
    assert pce.coefficients.shape == (12, 2) and pce.multi_indices.shape == (12, 2)
    assert pce.multi_indices[1].tolist() == [0, 1]  # the last dimension fastest
    p = np.random.default_rng(0).uniform(-1.5, 3.0, (50, 2))
    np.testing.assert_allclose(pce(p), f(p), rtol=1e-10, atol=1e-10)
    mean = np.outer(w1, w2).ravel() @ f(tensor_points([x1, x2]))
    np.testing.assert_allclose(pce.coefficients[0], mean, rtol=1e-13, atol=1e-14)
    assert not pce.coefficients.flags.writeable


def test_agrees_with_salib_on_its_design():
    salib_sample = pytest.importorskip("SALib.sample.sobol")
    salib_analyze = pytest.importorskip("SALib.analyze.sobol")
    d, n = 3, 2**12
    problem = {"num_vars": d, "names": ["x1", "x2", "x3"], "bounds": [[-math.pi, math.pi]] * d}
    x = salib_sample.sample(problem, n, calc_second_order=False, seed=4)
    y = ishigami(x)
    ref = salib_analyze.analyze(problem, y, calc_second_order=False, num_resamples=200, seed=4)
    rows = y.reshape(n, d + 2)  # per base sample: A, AB_1..AB_d, B
    fa, fab, fb = rows[:, :1], rows[:, 1 : d + 1].T[:, :, None], rows[:, d + 1 :]
    first, total = se.indices(se.merge_blocks(se.block_sums(fa, fb, fab)))
    assert np.all(np.abs(first[:, 0] - ref["S1"]) <= ref["S1_conf"]), (first[:, 0], ref["S1"], ref["S1_conf"])
    assert np.all(np.abs(total[:, 0] - ref["ST"]) <= ref["ST_conf"]), (total[:, 0], ref["ST"], ref["ST_conf"])


@pytest.mark.parametrize(
    "args, name",
    [
        ((np.zeros(4), np.zeros((4, 1)), np.zeros((2, 4, 1))), "`fA`"),
        ((np.zeros((4, 1)), np.zeros((4, 2)), np.zeros((2, 4, 1))), "`fB`"),
        ((np.zeros((4, 1)), np.zeros((4, 1)), np.zeros((2, 3, 1))), "`fAB`"),
        ((np.zeros((4, 1)), np.zeros((4, 1)), np.zeros((0, 4, 1))), "`fAB`"),
        ((np.zeros((4, 1)), np.zeros((4, 1)), np.zeros((4, 1))), "`fAB`"),
        ((np.full((4, 1), np.inf), np.zeros((4, 1)), np.zeros((2, 4, 1))), "`fA`"),
        ((np.zeros((4, 1)), np.full((4, 1), np.nan), np.zeros((2, 4, 1))), "`fB`"),
        ((np.zeros((4, 1)), np.zeros((4, 1)), np.full((2, 4, 1), -np.inf)), "`fAB`"),
    ],
)
def test_saltelli_bad_input_names_argument(args, name):
    with pytest.raises(ValueError, match=name):
        se.saltelli_blocks(*args)


def test_other_bad_input_names_argument(ishigami_mc):
    z = np.zeros((4, 1))
    with pytest.raises(ValueError, match="`ok`"):
        se.saltelli_blocks(z, z, z[None], ok=np.ones(3, dtype=bool))
    with pytest.raises(ValueError, match="`n_boot`"):
        se.bootstrap(ishigami_mc[0], n_boot=0)
    with pytest.raises(ValueError, match=r"`level` must be in \(0, 1\), got 1.0$"):
        se.bootstrap(ishigami_mc[0], level=np.float64(1.0))  # shown as a plain number
    with pytest.raises(ValueError, match="`seed`"):
        se.bootstrap(ishigami_mc[0], seed=-1)
    merger = se.SaltelliMerger()
    merger.push(ishigami_mc[0][0])
    with pytest.raises(ValueError, match="`sums` must have shape"):
        merger.push(se.saltelli_blocks(z, z, z[None]))
    with pytest.raises(ValueError, match="no block pushed"):
        se.SaltelliMerger().result()
    with pytest.raises(ValueError, match="`nodes` must be distinct"):
        se.orthonormal_basis([0.0, 0.0], [0.5, 0.5])
    with pytest.raises(ValueError, match="`block_sums_per_block`"):
        se.bootstrap([])
    x, w = gauss_legendre(3)
    with pytest.raises(ValueError, match=r"`values` must have shape \(9, q_out\)"):
        se.tensor_indices(np.zeros((8, 1)), [w, w], [x, x])
    with pytest.raises(ValueError, match=r"`weights_1d\[1\]` must sum to 1, got 1.5"):
        se.tensor_indices(np.zeros((9, 1)), [w, np.full(3, 0.5)], [x, x])
    with pytest.raises(ValueError, match=r"`nodes_1d\[0\]` and `weights_1d\[0\]`"):
        se.tensor_indices(np.zeros((9, 1)), [w, w], [x[:2], x])
    with pytest.raises(ValueError, match="one rule per dimension"):
        se.tensor_indices(np.zeros((9, 1)), [w, w], [x])


# --- estimates that break 0 <= first <= total <= 1 -----------------------------------------------------
def test_implausible_marks_what_sampling_error_does_not_explain():
    ci = lambda lo, hi: np.array([[[lo, hi]]])  # noqa: E731  (one parameter, one output)
    one = lambda v: np.array([[v]])  # noqa: E731
    cases = [
        # first, first_ci, total, total_ci, mask
        (0.3, (0.2, 0.4), 0.5, (0.4, 0.6), 0),
        (-0.003, (-0.02, 0.015), 0.01, (0.005, 0.02), 0),  # below 0 by less than its interval reaches: noise
        (-0.003, (-0.004, -0.002), 0.01, (0.005, 0.02), se.OUT_OF_RANGE),  # its interval excludes 0
        (0.05, (0.03, 0.1), 2.09, (0.07, 5.2), se.OUT_OF_RANGE),  # by more than RANGE_SLACK, however wide
        (1.02, (0.4, 1.5), 1.0, (0.9, 1.1), 0),  # 0.02 above 1, inside the slack and the interval
        (1.0955, (0.37, 1.56), 0.8708, (0.67, 1.093), se.OUT_OF_RANGE | se.FIRST_ABOVE_TOTAL),
        (0.95, (0.85, 1.05), 0.93, (0.85, 1.01), 0),  # first above total within the intervals: noise
        (0.5, (0.45, 0.55), 0.3, (0.25, 0.35), se.FIRST_ABOVE_TOTAL),
    ]
    for f, fci, t, tci, want in cases:
        got = se.implausible(one(f), one(t), ci(*fci), ci(*tci))
        assert int(got[0, 0]) == want, (f, fci, t, tci)


def test_bootstrap_intervals_cover_the_closed_form_at_their_level_over_repeated_seeds():
    """Coverage of the six Ishigami intervals over REPS independent designs.  Band: the hits of one interval
    over REPS designs are Binomial(REPS, LEVEL); the six intervals of a design are correlated, and at worst
    move together, so the pooled coverage is taken with REPS trials, not 6 REPS: its sd is at most
    sqrt(LEVEL (1 - LEVEL) / REPS) = 0.028, and +-3.29 sd (two-sided 1e-3) gives [0.707, 0.893].
    Measured: 0.787 (the percentile bootstrap covers slightly less than its level at this n); with the
    quantiles at 1 - level instead of (1 - level) / 2, 80 % intervals shrink to 60 % ones: 0.589."""
    LEVEL, REPS, N, BLOCK = 0.8, 200, 8192, 256  # 32 blocks: above the 20 sobol() asks for
    s1, st = ishigami_exact()
    exact = np.concatenate([s1, st])
    hits = 0
    for seed in range(REPS):
        a, b, ab = saltelli_design(N, 3, seed)
        blocks = se.block_sums(ishigami(a)[:, None], ishigami(b)[:, None], ishigami(ab)[..., None], block=BLOCK)
        first_ci, total_ci = se.bootstrap(blocks, n_boot=200, seed=seed, level=LEVEL)
        ci = np.concatenate([first_ci[:, 0], total_ci[:, 0]])
        hits += int(np.count_nonzero((ci[:, 0] <= exact) & (exact <= ci[:, 1])))
    coverage = hits / (6 * REPS)
    assert abs(coverage - LEVEL) <= 3.29 * math.sqrt(LEVEL * (1 - LEVEL) / REPS), coverage
