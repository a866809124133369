"""The fast path of the collocation clearance: the jitted counter-based stream against NumPy's
SeedSequence/PCG64/ziggurat bit for bit, the jitted surrogate evaluation against the NumPy Horner
evaluation of the same polynomial at the same draws, and the surrogate's draws against the model for
every kind of rule variable."""

from __future__ import annotations

import math

import numpy as np
import pytest

import polevault as pv
from polevault.uncertainty import clearance, distributions, stream_kernel, streams
from polevault.uncertainty import collocation as quadrature
from polevault.uncertainty.study import draw_range

V0 = 0.4317938  # the ideal takeoff of eps = 0.1, theta0 = pi/6 (explicit: no takeoff solve per study)
B = streams.BLOCK_ROWS


@pytest.mark.parametrize("seed", [0, 1, 12345, 2**32 - 1, 2**32, 2**63 + 5, 2**64 - 1])
@pytest.mark.parametrize("start, stop, width", [(0, 3 * B, 1), (B - 3, 4 * B + 17, 2), (5, 6, 3), (2 * B, 2 * B, 2)])
def test_stream_kernel_draws_numpys_stream_bit_for_bit(seed, start, stop, width):
    # seeds of one and two 32-bit words (2**32 - 1 / 2**32), ranges that start and end inside blocks
    expected = streams.standard_normals(seed, start, stop, width)
    assert np.array_equal(stream_kernel.standard_normals(seed, start, stop, width), expected)


def test_stream_kernel_takes_the_tail_and_wedges_and_far_blocks_as_numpy():
    # 2^18 normals: about 70 beyond the ziggurat's base strip (x > 3.654, the log1p loop) and about 2000
    # in its wedges (the exp test); a block index of two 32-bit words (rows beyond 2^32 blocks)
    expected = streams.standard_normals(9, 0, 128 * B, 2)
    assert np.count_nonzero(np.abs(expected) > 3.6541528853610088) > 20
    assert np.array_equal(stream_kernel.standard_normals(9, 0, 128 * B, 2), expected)
    far = 2**32 * B + 5
    expected = streams.standard_normals(3, far, far + 2 * B, 3)
    assert np.array_equal(stream_kernel.standard_normals(3, far, far + 2 * B, 3), expected)


STUDIES = {
    "one normal": dict(sigma=0.05, random=("eps",)),
    "two normals": dict(sigma=0.05),
    "three normals": dict(
        sigma={"eps": 0.05, "vartheta0": 0.03, "theta0": 0.04}, random=("eps", "vartheta0", "theta0")
    ),
    "log-normal and uniform": dict(uncertain={"eps": "lognormal:0.05", "vartheta0": "uniform:0.03"}),
    "truncated normal": dict(uncertain={"vartheta0": pv.TruncatedNormal(0.03, 0.40, 0.47)}),
    "copula": dict(uncertain={"eps": "lognormal:0.05", "vartheta0": "normal:0.03"}, correlation=[[1, 0.5], [0.5, 1]]),
    "a zero spread": dict(sigma={"eps": 0.05, "vartheta0": 0.0}),
}


def _surrogate(name: str, q: int = 5) -> clearance.ApexSurrogate:
    study = pv.Study(**STUDIES[name], vartheta0=V0, mode="release", t=[0.0])
    return clearance.apex_surrogate(study, q)


@pytest.mark.parametrize("name", list(STUDIES))
def test_surrogate_draws_reproduce_the_model_off_the_nodes(name):
    """The rule's variables of every kind (x, log x, the copula's e, a mapped uniform or truncated x):
    the surrogate at Monte Carlo's draws against the model itself at the same parameters."""
    sur = _surrogate(name, q=7)
    params = draw_range(sur.study, 5, 0, 300)
    exact = quadrature.node_outputs(sur.study, params)["apex"]
    # q = 7 resolves the apex over +-3 std to about 1e-5 of its spread; a wrong variable misses by O(1)
    assert np.max(np.abs(sur.draws(5, 0, 300) - exact)) < 1e-3 * np.std(exact)


@pytest.mark.parametrize("name", list(STUDIES))
def test_kernel_sums_equal_the_numpy_evaluation_at_the_same_draws(name):
    sur = _surrogate(name)
    n, seed = 3 * clearance.SURROGATE_CHUNK + 77, 4
    apex = sur.draws(seed, 0, n)  # the NumPy reference: streams.standard_normals and nested Horner
    for h in np.quantile(apex, [0.0, 0.05, 0.5, 0.95]):  # bars exactly at draws: any difference of a value shows
        p, se, mean, std = clearance.surrogate_exceedance(sur, h, n, seed)
        assert p == np.count_nonzero(apex > h) / n
        assert se == math.sqrt(p * (1 - p) / n)
        assert mean == pytest.approx(np.mean(apex), rel=1e-12, abs=1e-14)
        assert std == pytest.approx(np.std(apex, ddof=1), rel=1e-9)


def test_the_result_does_not_depend_on_threads_or_chunk_groups(monkeypatch):
    sur = _surrogate("two normals")
    n = 10 * clearance.SURROGATE_CHUNK + 5
    h = sur.constant
    one = clearance.surrogate_exceedance(sur, h, n, 7, threads=1)
    assert clearance.surrogate_exceedance(sur, h, n, 7, threads=2) == one
    monkeypatch.setattr(clearance, "_CHUNK_GROUP", 3)  # groups of chunks: the same sums in the same order
    assert clearance.surrogate_exceedance(sur, h, n, 7, threads=2) == one


@pytest.mark.parametrize("n", [1, 2, 255, 257])
def test_few_draws_equal_the_numpy_evaluation(n):
    sur = _surrogate("two normals")
    apex = sur.draws(0, 0, n)
    h = float(np.median(apex))
    p, _, mean, std = clearance.surrogate_exceedance(sur, h, n, 0)
    assert p == np.count_nonzero(apex > h) / n
    assert mean == pytest.approx(float(np.mean(apex)), rel=1e-13)
    assert std == (0.0 if n == 1 else pytest.approx(float(np.std(apex, ddof=1)), rel=1e-9))


def test_no_spread_clears_as_its_constant():
    sur = _surrogate("one normal")
    flat = clearance.apex_surrogate(pv.Study(0.0, vartheta0=V0, mode="release", t=[0.0]), 5)
    assert flat.pce is None
    for h, p in ((flat.constant - 1e-9, 1.0), (flat.constant, 0.0)):
        assert clearance.surrogate_exceedance(flat, h, 1000, 0) == (p, 0.0, flat.constant, 0.0)
    assert sur.pce is not None


def test_gauss_hermite_rule_is_made_once_and_handed_out_safely():
    x, w = np.polynomial.hermite_e.hermegauss(7)
    nodes, weights = distributions.gauss_hermite(7)
    assert np.array_equal(nodes, x) and np.array_equal(weights, w / w.sum())
    assert distributions.gauss_hermite(7)[0] is nodes  # cached
    assert not nodes.flags.writeable and not weights.flags.writeable
    marginal = pv.Normal(0.05).bind(0.1, "eps")
    rx, rw = marginal.rule(7)
    rw[0] = -1.0  # a caller's own copy: the cached rule is untouched
    assert np.array_equal(marginal.rule(7)[1], w / w.sum())
    assert np.array_equal(rx, 0.1 + marginal.std * x)


def test_without_numbas_ziggurat_tables_the_draws_come_from_numpy(monkeypatch):
    """The stream kernel imports Numba's private copy of NumPy's ziggurat tables; should a Numba release
    move them, the surrogate draws NumPy's stream instead, with the same result."""
    import builtins
    import sys

    import polevault as pv

    want = pv.clearance_probability(1.3, uncertain={"vartheta0": pv.Normal(0.05)}, method="collocation", n=5000)
    real_import = builtins.__import__

    def no_tables(name, *args, **kwargs):
        if name == "numba.np.random._constants":
            raise ImportError("moved")
        return real_import(name, *args, **kwargs)

    monkeypatch.delitem(sys.modules, "polevault.uncertainty.stream_kernel", raising=False)
    monkeypatch.setattr(builtins, "__import__", no_tables)
    got = pv.clearance_probability(1.3, uncertain={"vartheta0": pv.Normal(0.05)}, method="collocation", n=5000)
    assert (got.p, got.se) == (want.p, want.se)
