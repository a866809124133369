"""Counter-based sample streams: the draws of sample i depend only on (seed, i), however they are split.

References: numpy's SeedSequence/PCG64 for the distribution (scipy.stats.norm for the KS test) and the
whole range drawn at once for every split.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy import stats

from polevault.model.parameters import SPACE
from polevault.uncertainty import streams
from polevault.uncertainty import study as stochastic

N = 5 * streams.BLOCK_ROWS + 37  # several blocks and a partial one


def _cuts(rng, n: int, k: int) -> list[tuple[int, int]]:
    cuts = np.unique(np.concatenate(([0, n], rng.integers(0, n, k))))
    return [(int(a), int(b)) for a, b in zip(cuts[:-1], cuts[1:])]


@pytest.mark.parametrize("width", [1, 2, 3])
def test_any_split_into_ranges_gives_the_same_rows(width):
    whole = streams.standard_normals(7, 0, N, width)
    assert whole.shape == (N, width) and whole.dtype == np.float64
    rng = np.random.default_rng(1)
    for k in (1, 5, 40):
        parts = [streams.standard_normals(7, a, b, width) for a, b in _cuts(rng, N, k)]
        assert np.array_equal(np.concatenate(parts), whole)


def test_ranges_drawn_in_shuffled_order_give_the_same_rows():
    whole = streams.standard_normals(11, 0, N, 2)
    ranges = _cuts(np.random.default_rng(2), N, 30)
    order = np.random.default_rng(3).permutation(len(ranges))
    got = np.empty_like(whole)
    for i in order:
        a, b = ranges[i]
        got[a:b] = streams.standard_normals(11, a, b, 2)
    assert np.array_equal(got, whole)


_CHILD = """
import json, sys
from polevault.uncertainty import streams
a, b = int(sys.argv[1]), int(sys.argv[2])
print(json.dumps(streams.standard_normals(2**63 + 5, a, b, 3).tolist()))
"""


@pytest.mark.slow
def test_two_processes_draw_the_same_rows_as_one():
    mid = 2 * streams.BLOCK_ROWS + 300
    rows = []
    for a, b in ((mid, N), (0, mid)):
        out = subprocess.run(
            [sys.executable, "-c", _CHILD, str(a), str(b)], capture_output=True, text=True, check=True, timeout=300
        )
        rows.append(np.array(json.loads(out.stdout)))
    assert np.array_equal(np.concatenate([rows[1], rows[0]]), streams.standard_normals(2**63 + 5, 0, N, 3))


def test_distinct_seeds_and_distinct_blocks_differ():
    b = streams.BLOCK_ROWS
    a0 = streams.standard_normals(0, 0, b, 2)
    assert not np.any(a0 == streams.standard_normals(1, 0, b, 2))
    assert not np.any(a0 == streams.standard_normals(0, b, 2 * b, 2))
    # a row depends on the width through its block's draws, not only by truncation
    assert not np.array_equal(streams.standard_normals(0, 0, b, 3)[:, :2], a0)


def test_the_draws_are_independent_standard_normals():
    n = 64 * streams.BLOCK_ROWS
    z = streams.standard_normals(2024, 0, n, 2)
    se = 1 / math.sqrt(n)
    assert np.all(np.abs(z.mean(axis=0)) < 4 * se)
    assert np.all(np.abs(z.std(axis=0, ddof=1) - 1) < 4 * math.sqrt(0.5 / n))
    assert abs(np.corrcoef(z[:, 0], z[:, 1])[0, 1]) < 4 * se
    for col in range(2):
        assert stats.kstest(z[:, col], stats.norm.cdf).pvalue > 1e-3
    # across the block boundaries: the first rows of consecutive blocks are not correlated
    firsts = z[:: streams.BLOCK_ROWS, 0]
    assert abs(firsts.mean()) < 4 / math.sqrt(len(firsts))


@pytest.mark.parametrize("seed", [-1, 2**64, 1.5, True, "1", None])
def test_bad_seed_names_the_argument(seed):
    with pytest.raises(ValueError, match=r"`seed` must be an integer in \[0, 2\*\*64\)"):
        streams.standard_normals(seed, 0, 10, 2)


def test_bad_range_names_the_argument():
    with pytest.raises(ValueError, match="`stop` must be an integer >= 5, got 4"):
        streams.standard_normals(0, 5, 4, 2)
    with pytest.raises(ValueError, match="`start`"):
        streams.standard_normals(0, -1, 4, 2)
    assert streams.standard_normals(2**64 - 1, 3, 3, 2).shape == (0, 2)


def test_draw_range_is_the_study_scaled_stream_and_splits_alike():
    study = stochastic.Study({"eps": 0.05, "vartheta0": 0.1}, vartheta0=0.4317938, dt=1e-2)
    whole = stochastic.draw_range(study, 9, 0, 3000)
    z = streams.standard_normals(9, 0, 3000, 2)
    for col, name in enumerate(study.random):
        nominal, sigma = study.nominal[name], study.sigma[name]
        np.testing.assert_allclose(SPACE.column(whole, name), nominal * (1 + sigma * z[:, col]), rtol=1e-15)
    for name in SPACE:
        if name not in study.random:
            assert np.all(SPACE.column(whole, name) == study.nominal[name])
    parts = [stochastic.draw_range(study, 9, a, b) for a, b in ((1500, 3000), (0, 700), (700, 1500))]
    assert np.array_equal(np.concatenate([parts[1], parts[2], parts[0]]), whole)
