"""Streaming moments: ``block_stats`` (two-pass within a block), Chan's ``merge`` and the ``Merger`` tree.

References are plain numpy (``mean``, ``var(ddof=0) * count``) on the same rows.  Data sets include
empty blocks (count 0), blocks of one row, masked rows and a large common offset (where the naive
sum-of-squares formula would lose about 12 digits).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from polevault.uncertainty import moments

Q = 7  # columns (outputs) of the test data


def _stats(values: np.ndarray, ok: np.ndarray):
    count = np.zeros(1, dtype=np.int64)
    mean = np.full(values.shape[1], np.nan)
    m2 = np.full(values.shape[1], np.nan)
    moments.block_stats(np.ascontiguousarray(values), np.ascontiguousarray(ok), count, mean, m2)
    return int(count[0]), mean, m2


def _merged(values: np.ndarray, ok: np.ndarray, bounds) -> tuple[int, np.ndarray, np.ndarray]:
    """Feed the blocks values[bounds[i]:bounds[i+1]] through a Merger, in order."""
    merger = moments.Merger(values.shape[1])
    for a, b in zip(bounds[:-1], bounds[1:]):
        merger.push(*_stats(values[a:b], ok[a:b]))
    return merger.result()


def _data(rng, n: int, offset: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    scales = np.geomspace(1e-6, 1e3, Q)
    values = offset + (rng.standard_normal((n, Q)) + rng.uniform(-3, 3, Q)) * scales
    ok = rng.random(n) > 0.2
    return values, ok


def _assert_matches_numpy(count, mean, m2, values, ok, rtol):
    kept = values[ok]
    assert count == kept.shape[0]
    np.testing.assert_allclose(mean, kept.mean(axis=0), rtol=rtol, atol=0)
    var = m2 / (count - 1)
    np.testing.assert_allclose(var, kept.var(axis=0, ddof=1), rtol=rtol, atol=0)


def test_block_stats_matches_numpy(rng):
    values, ok = _data(rng, 200)
    count, mean, m2 = _stats(values, ok)
    _assert_matches_numpy(count, mean, m2, values, ok, 1e-12)


def test_block_stats_of_an_empty_block_is_count_zero(rng):
    values, _ = _data(rng, 64)
    count, mean, m2 = _stats(values, np.zeros(64, dtype=bool))
    assert count == 0
    assert np.array_equal(mean, np.zeros(Q)) and np.array_equal(m2, np.zeros(Q))
    count, mean, m2 = _stats(np.empty((0, Q)), np.empty(0, dtype=bool))
    assert count == 0 and np.array_equal(m2, np.zeros(Q))


def test_block_stats_single_row_has_zero_m2(rng):
    values, _ = _data(rng, 5)
    ok = np.array([False, False, True, False, False])
    count, mean, m2 = _stats(values, ok)
    assert count == 1
    assert np.array_equal(mean, values[2]) and np.array_equal(m2, np.zeros(Q))


@pytest.mark.parametrize("split", ["blocks64", "uneven", "with_empty", "one_block", "singletons"])
def test_merger_matches_numpy_for_any_block_split(rng, split):
    n = 1000
    values, ok = _data(rng, n)
    if split == "blocks64":
        bounds = list(range(0, n, 64)) + [n]
    elif split == "uneven":
        bounds = [0, 1, 3, 100, 101, 517, 640, 999, n]
    elif split == "with_empty":
        bounds = [0, 0, 64, 64, 64, 128, 300, 300, 700, n, n]
        ok[300:700] = False  # a whole block with count 0 (all rows masked)
    elif split == "one_block":
        bounds = [0, n]
    else:
        bounds = list(range(0, n + 1))
    count, mean, m2 = _merged(values, ok, bounds)
    _assert_matches_numpy(count, mean, m2, values, ok, 1e-12)


def test_merger_is_accurate_with_a_large_common_offset(rng):
    # mean 1e6, std <= 1e3 down to 1e-6: the naive E[x^2] - E[x]^2 would be wrong in most digits
    values, ok = _data(rng, 4096, offset=1e6)
    scales = np.geomspace(1e-6, 1e3, Q)
    count, mean, m2 = _merged(values, ok, list(range(0, 4096, 64)) + [4096])
    kept = values[ok]
    np.testing.assert_allclose(mean, kept.mean(axis=0), rtol=1e-13)
    # relative accuracy of the variance is limited by rounding of the data about the offset
    var = m2 / (count - 1)
    ref = kept.var(axis=0, ddof=1)
    bound = 1e-9 + 1e-16 * 1e6 / scales * 10  # rounding of x ~ 1e6 is ~1e-10 absolute
    assert np.all(np.abs(var / ref - 1) <= bound), np.abs(var / ref - 1)


def test_merger_result_is_a_pure_function_of_the_block_sequence(rng):
    """Same blocks in the same order -> bitwise the same moments; result() does not disturb the state."""
    values, ok = _data(rng, 64 * 37 + 11)
    bounds = list(range(0, values.shape[0], 64)) + [values.shape[0]]
    blocks = [_stats(values[a:b], ok[a:b]) for a, b in zip(bounds[:-1], bounds[1:])]

    plain = moments.Merger(Q)
    for blk in blocks:
        plain.push(*blk)
    ref = plain.result()

    peeking = moments.Merger(Q)
    for i, blk in enumerate(blocks):
        peeking.push(*blk)
        if i % 5 == 0:
            peeking.result()  # must not alter the stack
    # the same blocks, computed in a different "chunking" of the input (stats recomputed per block)
    again = moments.Merger(Q)
    for a, b in zip(bounds[:-1], bounds[1:]):
        again.push(*_stats(values[a:b].copy(), ok[a:b].copy()))
    for other in (peeking.result(), again.result(), plain.result()):
        assert other[0] == ref[0]
        assert np.array_equal(other[1], ref[1]) and np.array_equal(other[2], ref[2])


def _tree_reference(blocks):
    """The binary-counter merge written out with Python lists (the order the Merger promises)."""
    stack = []  # (level, count, mean, m2)
    for c, mu, s2 in blocks:
        level, c, mu, s2 = 0, int(c), mu.copy(), s2.copy()
        while stack and stack[-1][0] == level:
            _, c0, mu0, s20 = stack.pop()
            c = moments.merge(c0, mu0, s20, c, mu, s2)
            mu, s2 = mu0, s20
            level += 1
        stack.append((level, c, mu, s2))
    c, mu, s2 = 0, np.zeros(Q), np.zeros(Q)
    for _, c1, mu1, s21 in reversed(stack):
        mu1, s21 = mu1.copy(), s21.copy()
        c = moments.merge(c1, mu1, s21, c, mu, s2)
        mu, s2 = mu1, s21
    return c, mu, s2


def test_push_blocks_equals_pushing_one_by_one_in_the_tree_order(rng):
    """push_blocks over any grouping of the block sequence (zero-count blocks included) gives bitwise
    the moments of one push per block and of the list-based binary-counter reference."""
    values, ok = _data(rng, 64 * 45 + 7)
    ok[64:128] = False  # an empty block
    bounds = list(range(0, values.shape[0], 64)) + [values.shape[0]]
    blocks = [_stats(values[a:b], ok[a:b]) for a, b in zip(bounds[:-1], bounds[1:])]
    ref = _tree_reference(blocks)
    single = moments.Merger(Q)
    for blk in blocks:
        single.push(*blk)
    for cuts in ([0, len(blocks)], [0, 1, 2, 9, 30, len(blocks)], list(range(len(blocks) + 1))):
        grouped = moments.Merger(Q)
        for a, b in zip(cuts[:-1], cuts[1:]):
            grouped.push_blocks(
                np.array([blk[0] for blk in blocks[a:b]]),
                np.array([blk[1] for blk in blocks[a:b]]).reshape(-1, Q),
                np.array([blk[2] for blk in blocks[a:b]]).reshape(-1, Q),
            )
        for got in (grouped.result(), single.result()):
            assert got[0] == ref[0]
            assert np.array_equal(got[1], ref[1]) and np.array_equal(got[2], ref[2])


def test_push_blocks_checks_shapes():
    merger = moments.Merger(3)
    with pytest.raises(ValueError, match="push_blocks"):
        merger.push_blocks(np.array([1, 2]), np.zeros((1, 3)), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="push_blocks"):
        merger.push_blocks(np.array([1]), np.zeros((1, 4)), np.zeros((1, 4)))


def test_merger_push_does_not_keep_references_to_caller_arrays(rng):
    values, ok = _data(rng, 128)
    c, mu, s2 = _stats(values[:64], ok[:64])
    merger = moments.Merger(Q)
    merger.push(c, mu, s2)
    mu[:] = 1e300
    s2[:] = 1e300
    merger.push(*_stats(values[64:], ok[64:]))
    count, mean, m2 = merger.result()
    _assert_matches_numpy(count, mean, m2, values, ok, 1e-12)


def test_merge_handles_empty_sides():
    a_mean, a_m2 = np.array([1.0, 2.0]), np.array([3.0, 4.0])
    b_mean, b_m2 = np.array([5.0, 6.0]), np.array([7.0, 8.0])
    assert moments.merge(4, a_mean, a_m2, 0, b_mean, b_m2) == 4
    assert np.array_equal(a_mean, [1.0, 2.0]) and np.array_equal(a_m2, [3.0, 4.0])
    assert moments.merge(0, a_mean, a_m2, 3, b_mean, b_m2) == 3
    assert np.array_equal(a_mean, b_mean) and np.array_equal(a_m2, b_m2)


def test_merger_of_nothing_is_empty():
    count, mean, m2 = moments.Merger(3).result()
    assert count == 0 and np.array_equal(mean, np.zeros(3)) and np.array_equal(m2, np.zeros(3))


def test_moments_to_dict_is_json_serialisable():
    t = np.linspace(0, 1, 3)
    m = moments.Moments(
        method="mc",
        mode="release",
        t=t,
        mean_x=t,
        std_x=t,
        mean_y=t,
        std_y=t,
        release={"apex": (np.float64(1.0), 0.1)},
        n=np.int64(5),
        n_failed=0,
        elapsed_s=0.1,
        se={"mean_x": t, "release": {"apex": (0.1, 0.2)}},
        shares={"eps": {"x": t, "apex": 0.2}},
    )
    d = json.loads(json.dumps(m.to_dict()))
    assert d["mean_x"] == [0.0, 0.5, 1.0]
    assert d["release"]["apex"] == [1.0, 0.1]
    assert d["shares"]["eps"]["x"] == [0.0, 0.5, 1.0]
    assert d["n"] == 5 and d["method"] == "mc"


def test_block_stats_of_identical_rows_is_exact():
    # a zero-spread study: the mean must be the value itself and M2 exactly 0 (a sum / count is not)
    for value in (0.1, 0.8660254037844386, 1.4317938, -3.3e-7, 1e300):
        values = np.full((64, Q), value)
        count, mean, m2 = _stats(values, np.ones(64, dtype=bool))
        assert count == 64 and np.all(mean == value) and np.all(m2 == 0.0), value


def test_merger_of_identical_blocks_is_exact():
    values = np.full((64 * 37 + 5, Q), 0.8660254037844386)
    ok = np.ones(len(values), dtype=bool)
    for bounds in (list(range(0, len(values), 64)) + [len(values)], [0, 64, 128, len(values)]):
        count, mean, m2 = _merged(values, ok, bounds)
        assert count == len(values) and np.all(mean == values[0]) and np.all(m2 == 0.0)


def _moments(**kw):
    base = dict(
        method="mc",
        mode="release",
        t=np.linspace(0, 1, 3),
        mean_x=np.zeros(3),
        std_x=np.ones(3),
        mean_y=np.zeros(3),
        std_y=np.ones(3),
        release={"tau_f": (3.3, 0.1)},
        n=10,
        n_failed=0,
        elapsed_s=0.1,
        se={"mean_x": np.zeros(3), "release": {"tau_f": (0.01, 0.01)}},
        shares={"eps": {"x": np.ones(3), "tau_f": 1.0}},
    )
    return moments.Moments(**(base | kw))


def test_moments_arrays_are_read_only():
    res = _moments()
    for arr in (res.t, res.mean_x, res.std_x, res.mean_y, res.std_y, res.se["mean_x"], res.shares["eps"]["x"]):
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 5.0


def test_moments_do_not_freeze_the_callers_arrays():
    mine = np.zeros(3)
    res = _moments(mean_x=mine)
    mine[0] = 1.0  # still writable, and the result does not see it
    assert res.mean_x[0] == 0.0
