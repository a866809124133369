"""Model-independent Sobol index estimators: Monte Carlo (Saltelli design) and polynomial chaos.

Monte Carlo.  For base matrices A and B (n rows each, d columns) and the d matrices AB_i (A with
column i taken from B), the outputs fA, fB (n, q) and fAB (d, n, q) give

* first order (Saltelli et al. 2010): V_i = mean((fB - mu) * (fAB_i - fA)),
* total (Jansen 1999): VT_i = mean((fA - fAB_i)^2) / 2,

divided by the variance of the 2n values of fA and fB pooled (mu is their mean; centring fB on it
removes the estimator's sensitivity to the output's mean and changes nothing in expectation).  The
samples are reduced per block of base samples to a :class:`BlockSums`; blocks are merged in index order
by a binary-counter tree (:class:`SaltelliMerger`), whose shape depends only on the block index, so the
indices are bit-identical however the blocks are chunked.  :func:`bootstrap` resamples whole blocks and
needs only the per-block sums, never the samples.  A block's sums are one Numba pass (the hot loop:
about the cost of ``moments.block_stats`` on the block's n * (d + 2) runs).

Polynomial chaos.  :func:`pce_coefficients` projects outputs on a tensor quadrature rule onto the
tensor basis orthonormal with respect to that rule (pseudo-spectral projection); :func:`tensor_indices`
reads the first and total indices off the squared coefficients.

An output with zero variance (e.g. x(0), fixed by the initial condition) gets indices 0, not NaN.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numba
import numpy as np

from ..runtime import validate
from . import moments

BOOT_MAX = 100_000
BOOT_CHUNK = 50
EVAL_CHUNK = 4096  # surrogate rows evaluated at once: bounds the (rows, terms) basis matrix


# --------------------------------------------------------------------------------------------- Monte Carlo


@dataclass(frozen=True)
class BlockSums:
    """Sums over a group of base samples that determine the Saltelli/Jansen estimators.

    Attributes
    ----------
    n : int
        Base samples in the group (each contributes one row of fA, fB and of every fAB_i).
    mean : ndarray, shape (q,)
        Mean of the 2n values of fA and fB pooled.
    m2 : ndarray, shape (q,)
        Sum of squared deviations of those 2n values from ``mean``.
    diff : ndarray, shape (d, q)
        Sum over the group of fAB_i - fA.
    cross : ndarray, shape (d, q)
        Sum over the group of (fB - mean) * (fAB_i - fA).
    sq : ndarray, shape (d, q)
        Sum over the group of (fA - fAB_i)^2.
    """

    n: int
    mean: np.ndarray
    m2: np.ndarray
    diff: np.ndarray
    cross: np.ndarray
    sq: np.ndarray

    def __post_init__(self):
        for name in ("mean", "m2", "diff", "cross", "sq"):
            a = np.array(getattr(self, name), dtype=float)  # a copy: the caller's arrays stay theirs
            a.flags.writeable = False
            object.__setattr__(self, name, a)

    @property
    def shape(self) -> tuple[int, int]:
        """(d, q): parameters and outputs."""
        return self.diff.shape


@numba.njit(cache=True, nogil=True)
def _block_kernel(fa, fb, fab, ok, mean, m2, diff, cross, sq):
    """Fill the sums of the rows of one block where ``ok``; returns their count.

    Fixed loops (rows outer, outputs inner), so the sums depend on the values only, not on the
    arrays' memory layout.  The pooled mean is shifted by the first kept fA value, as in
    ``moments.block_stats``: identical values give exactly that mean and M2 = 0.
    """
    n, q = fa.shape
    d = fab.shape[0]
    c = 0
    first = -1
    for i in range(n):
        if ok[i]:
            if first < 0:
                first = i
            c += 1
    for j in range(q):
        mean[j] = 0.0
        m2[j] = 0.0
        for k in range(d):
            diff[k, j] = 0.0
            cross[k, j] = 0.0
            sq[k, j] = 0.0
    if c == 0:
        return 0
    for i in range(n):
        if ok[i]:
            for j in range(q):
                mean[j] += (fa[i, j] - fa[first, j]) + (fb[i, j] - fa[first, j])
    for j in range(q):
        mean[j] = fa[first, j] + mean[j] / (2 * c)
    for i in range(n):
        if ok[i]:
            for j in range(q):
                da = fa[i, j] - mean[j]
                db = fb[i, j] - mean[j]
                m2[j] += da * da + db * db
            for k in range(d):  # outputs innermost: contiguous rows
                for j in range(q):
                    dl = fab[k, i, j] - fa[i, j]
                    diff[k, j] += dl
                    cross[k, j] += (fb[i, j] - mean[j]) * dl
                    sq[k, j] += dl * dl
    return c


def _as_float(name: str, value, ndim: int) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.ndim != ndim:
        raise ValueError(f"`{name}` must be a {ndim}-D array, got shape {tuple(int(s) for s in a.shape)}")
    return a


def saltelli_blocks(fA, fB, fAB, ok=None) -> BlockSums:
    """Sums of one block of base samples.

    Parameters
    ----------
    fA, fB : array_like, shape (n, q)
        Outputs at the rows of the base matrices A and B.
    fAB : array_like, shape (d, n, q)
        ``fAB[i]``: outputs at A with column i taken from B.
    ok : array_like of bool, shape (n,), optional
        Base samples to keep (e.g. those whose d + 2 runs all succeeded); default all.  The values of
        the others are ignored (they may be NaN).

    Returns
    -------
    BlockSums
        Sums over the kept samples (``n`` = 0 when none is kept).

    Raises
    ------
    ValueError
        A shape mismatch or a non-finite kept value, naming the argument.
    """
    fA, fB, fAB = _as_float("fA", fA, 2), _as_float("fB", fB, 2), _as_float("fAB", fAB, 3)
    n, q = fA.shape
    if fB.shape != (n, q):
        raise ValueError(f"`fB` must have the shape of `fA` {(n, q)}, got {fB.shape}")
    if fAB.shape[1:] != (n, q) or fAB.shape[0] < 1:
        raise ValueError(f"`fAB` must have shape (d, {n}, {q}) with d >= 1, got {fAB.shape}")
    if ok is None:
        ok = np.ones(n, dtype=bool)
    ok = np.asarray(ok)
    if ok.shape != (n,) or ok.dtype != bool:
        raise ValueError(f"`ok` must be a boolean array of shape ({n},), got {ok.dtype} {ok.shape}")
    d = fAB.shape[0]
    mean, m2 = np.empty(q), np.empty(q)
    diff, cross, sq = np.empty((d, q)), np.empty((d, q)), np.empty((d, q))
    c = _block_kernel(fA, fB, fAB, ok, mean, m2, diff, cross, sq)
    if not (np.isfinite(mean).all() and np.isfinite(m2).all() and np.isfinite(cross).all() and np.isfinite(sq).all()):
        for name, a in (("fA", fA[ok]), ("fB", fB[ok]), ("fAB", fAB[:, ok])):  # name the culprit
            if not np.isfinite(a).all():
                raise ValueError(
                    f"`{name}` must be finite where kept, got {int((~np.isfinite(a)).sum())} non-finite values"
                )
        raise ValueError("`fA`, `fB`, `fAB`: the sums overflow; rescale the outputs")
    return BlockSums(int(c), mean, m2, diff, cross, sq)


def block_sums(fA, fB, fAB, ok=None, block: int | None = None) -> list[BlockSums]:
    """:func:`saltelli_blocks` of each consecutive ``block`` rows (the last block may be shorter).

    Arguments as :func:`saltelli_blocks`; ``block`` defaults to ``moments.BLOCK``.  The rows must start
    at a block boundary for the blocks to be the same as those of any other chunking.
    """
    block = moments.BLOCK if block is None else validate.integer("block", block, 1)
    fA, fB, fAB = _as_float("fA", fA, 2), _as_float("fB", fB, 2), _as_float("fAB", fAB, 3)
    if fAB.shape[1:2] != fA.shape[:1]:
        raise ValueError(f"`fAB` must have shape (d, {fA.shape[0]}, {fA.shape[1]}), got {fAB.shape}")
    n = fA.shape[0]
    if ok is not None and np.shape(ok) != (n,):
        raise ValueError(f"`ok` must be a boolean array of shape ({n},), got shape {np.shape(ok)}")
    return [
        saltelli_blocks(
            fA[s : s + block],
            fB[s : s + block],
            fAB[:, s : s + block],
            None if ok is None else np.asarray(ok)[s : s + block],
        )
        for s in range(0, n, block)
    ]


def merge(a: BlockSums, b: BlockSums) -> BlockSums:
    """The sums of two groups of base samples together (Chan et al. for the pooled mean and M2)."""
    if a.shape != b.shape:
        raise ValueError(f"merge: both sums must have shape (d, q), got {a.shape} and {b.shape}")
    if b.n == 0:
        return a
    if a.n == 0:
        return b
    n = a.n + b.n
    fb = b.n / n
    d = b.mean - a.mean
    mean = a.mean + d * fb
    m2 = a.m2 + b.m2 + d * d * (2 * a.n * fb)
    # re-centre each group's cross sum on the merged mean: sum (fB - c) D = cross + (mean_g - c) * diff
    cross = a.cross + (a.mean - mean) * a.diff + b.cross + (b.mean - mean) * b.diff
    return BlockSums(n, mean, m2, a.diff + b.diff, cross, a.sq + b.sq)


class SaltelliMerger:
    """Binary-counter merge of :class:`BlockSums` pushed in block-index order.

    A new block enters at level 0; while the two newest entries share a level, they merge into one a
    level up.  The tree's shape depends only on the block index, so the result is bit-identical for
    any grouping of the pushes.  Memory O(log(blocks) * d * q).
    """

    def __init__(self) -> None:
        self._stack: list[tuple[int, BlockSums]] = []

    def push(self, sums: BlockSums) -> None:
        """Push the next block's sums."""
        if not isinstance(sums, BlockSums):
            raise ValueError(f"`sums` must be a BlockSums, got {type(sums).__name__}")
        if self._stack and self._stack[0][1].shape != sums.shape:
            raise ValueError(f"`sums` must have shape (d, q) = {self._stack[0][1].shape}, got {sums.shape}")
        self._stack.append((0, sums))
        while len(self._stack) >= 2 and self._stack[-2][0] == self._stack[-1][0]:
            (level, older), (_, newer) = self._stack[-2], self._stack.pop()
            self._stack[-1] = (level + 1, merge(older, newer))

    def push_blocks(self, blocks: Sequence[BlockSums]) -> None:
        """Push several blocks' sums, in order."""
        for b in blocks:
            self.push(b)

    def result(self) -> BlockSums:
        """Sums of everything pushed so far (newest groups merged first); the stack is left as it was."""
        if not self._stack:
            raise ValueError("SaltelliMerger.result: no block pushed")
        out = self._stack[-1][1]
        for _, older in reversed(self._stack[:-1]):
            out = merge(older, out)
        return out


def merge_blocks(blocks: Sequence[BlockSums]) -> BlockSums:
    """All blocks' sums, merged in index order as by :class:`SaltelliMerger`."""
    m = SaltelliMerger()
    m.push_blocks(blocks)
    return m.result()


def _ratio(v: np.ndarray, var: np.ndarray) -> np.ndarray:
    """v / var, and 0 where var is 0 (an output that does not vary depends on no parameter)."""
    safe = np.where(var > 0, var, 1.0)
    return np.where(var > 0, v / safe, 0.0)


def indices(sums: BlockSums) -> tuple[np.ndarray, np.ndarray]:
    """First-order (Saltelli 2010) and total (Jansen) indices from merged sums.

    Parameters
    ----------
    sums : BlockSums
        Sums over all base samples (:func:`merge_blocks` or :meth:`SaltelliMerger.result`).

    Returns
    -------
    first, total : ndarray, shape (d, q)
        Estimated indices; 0 for an output whose pooled variance is 0.  Estimates are not clipped:
        a first-order index near 0 can come out slightly negative.
    """
    if not isinstance(sums, BlockSums):
        raise ValueError(f"`sums` must be a BlockSums, got {type(sums).__name__}")
    if sums.n == 0:
        raise ValueError("`sums` must contain at least one base sample, got n=0")
    var = sums.m2 / (2 * sums.n)
    return _ratio(sums.cross / sums.n, var), _ratio(sums.sq / (2 * sums.n), var)


def _wsum(w: np.ndarray, x: np.ndarray) -> np.ndarray:
    """w @ x by einsum's own loops, not BLAS: these products are too small for BLAS threads, which on a
    busy machine (or beside the sample kernel's threads, or in Dask workers) wait on one another and
    made a bootstrap 50 times slower (0.5 s instead of 10 ms for 200 replicates of 64 blocks)."""
    return np.einsum("rb,b...->r...", w, x)


def _replicates(w: np.ndarray, n: np.ndarray, mean, m2, diff, cross, sq) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the blocks taken with multiplicities ``w`` (R, B), one replicate a row; the per-block
    arrays are stacked on axis 0.  Matrix products over the blocks, about the first block's mean ``s``:
    deviations from it are of the order of the spread, so the expansions lose no more than the
    estimators do, and identical block means (zero variance) give exactly 0."""
    r, b = w.shape
    e = mean - mean[0]  # (B, q)
    nn = _wsum(w, n)  # (R,)
    m = _wsum(w, 2 * n[:, None] * e) / (2 * nn[:, None])  # pooled mean - s, (R, q)
    var = (_wsum(w, m2) + _wsum(w, 2 * n[:, None] * e * e) - 2 * nn[:, None] * m * m) / (2 * nn[:, None])
    var = np.maximum(var, 0.0)[:, None, :]
    # sum (fB - mu) D = cross + (mean_b - s) D_b - (mu - s) D_b, summed over the blocks
    cr = _wsum(w, (cross + e[:, None, :] * diff).reshape(b, -1)).reshape((r,) + diff.shape[1:])
    cr -= m[:, None, :] * _wsum(w, diff.reshape(b, -1)).reshape(cr.shape)
    total = _wsum(w, sq.reshape(b, -1)).reshape(cr.shape) / (2 * nn[:, None, None])
    return _ratio(cr / nn[:, None, None], var), _ratio(total, var)


def bootstrap(
    block_sums_per_block: Sequence[BlockSums], n_boot: int = 200, seed: int = 0, level: float = 0.95
) -> tuple[np.ndarray, np.ndarray]:
    """Percentile bootstrap confidence intervals of :func:`indices`, resampling whole blocks.

    Parameters
    ----------
    block_sums_per_block : sequence of BlockSums
        One per block (not merged), all of shape (d, q).
    n_boot : int
        Bootstrap replicates.
    seed : int
        Seed of the resampling; a given seed and blocks always give the same intervals.
    level : float
        Confidence level, in (0, 1).

    Returns
    -------
    first_ci, total_ci : ndarray, shape (d, q, 2)
        Lower and upper bounds.  Memory O(n_boot * d * q + blocks * d * q).
    """
    level = validate.in_open("level", level, 0.0, 1.0)
    first, total = bootstrap_replicates(block_sums_per_block, n_boot, seed)
    return percentile_interval(first, level), percentile_interval(total, level)


def percentile_interval(replicates: np.ndarray, level: float) -> np.ndarray:
    """(..., 2) lower and upper percentile bounds at confidence ``level`` of replicates (R, ...): the
    (1 - level) / 2 and (1 + level) / 2 quantiles (equal tails)."""
    alpha = (1 - float(level)) / 2
    qs = [alpha, 1 - alpha]
    return np.moveaxis(np.quantile(replicates, qs, axis=0), 0, -1)


def bootstrap_replicates(
    block_sums_per_block: Sequence[BlockSums], n_boot: int = 200, seed: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """The bootstrap replicates (n_boot, d, q) of the first-order and total indices that :func:`bootstrap`
    takes the percentiles of (the same draws for a given seed), e.g. for intervals of their differences."""
    blocks = list(block_sums_per_block)
    if not blocks or not all(isinstance(b, BlockSums) for b in blocks):
        raise ValueError("`block_sums_per_block` must be a non-empty sequence of BlockSums")
    shape = blocks[0].shape
    if any(b.shape != shape for b in blocks):
        raise ValueError(f"`block_sums_per_block` must all have shape (d, q) = {shape}")
    n_boot = validate.integer("n_boot", n_boot, 1, BOOT_MAX)
    seed = validate.integer("seed", seed, 0)
    blocks = [b for b in blocks if b.n > 0]
    if not blocks:
        raise ValueError("`block_sums_per_block` must contain at least one base sample, got n=0")
    n = np.array([b.n for b in blocks], dtype=float)
    stacked = [np.stack([getattr(b, f) for b in blocks]) for f in ("mean", "m2", "diff", "cross", "sq")]
    rng = np.random.default_rng(seed)
    nb = len(blocks)
    first = np.empty((n_boot,) + shape)
    total = np.empty((n_boot,) + shape)
    for r in range(0, n_boot, BOOT_CHUNK):  # replicates in groups: bounds the (group, d, q) temporaries
        draws = rng.integers(0, nb, size=(min(BOOT_CHUNK, n_boot - r), nb))
        w = np.stack([np.bincount(row, minlength=nb) for row in draws]).astype(float)
        first[r : r + len(w)], total[r : r + len(w)] = _replicates(w, n, *stacked)
    return first, total


def implausible(first, total, first_ci, total_ci) -> np.ndarray:
    """Where estimates break what every Sobol index obeys (0 <= first <= total <= 1) by more than sampling
    error explains, as a bit mask (d, q).  OUT_OF_RANGE: a first-order or total estimate outside [0, 1]
    by more than its interval's half-width on that side, or by more than RANGE_SLACK whatever the interval
    (an interval that wide says the estimate is noise).  FIRST_ABOVE_TOTAL: the first-order estimate above
    the total's upper bound, or its lower bound above the total estimate.  Arrays as :func:`indices` and
    :func:`bootstrap` return them."""
    first, total = np.asarray(first), np.asarray(total)
    out = _outside(first, first_ci) | _outside(total, total_ci)
    above = (first > total_ci[..., 1]) | (first_ci[..., 0] > total)
    return np.where(out, OUT_OF_RANGE, 0) | np.where(above, FIRST_ABOVE_TOTAL, 0)


#: largest excess of an index estimate beyond [0, 1] taken as sampling noise, however wide its interval
RANGE_SLACK = 0.05


def _outside(est: np.ndarray, ci: np.ndarray) -> np.ndarray:
    """est below 0 by more than min(est - low, RANGE_SLACK), or above 1 by more than min(high - est, ...)."""
    below = -est > np.minimum(ci[..., 1] - est, RANGE_SLACK)
    above = est - 1 > np.minimum(est - ci[..., 0], RANGE_SLACK)
    return below | above


#: bits of :func:`implausible`'s mask
OUT_OF_RANGE, FIRST_ABOVE_TOTAL = 1, 2


# ---------------------------------------------------------------------------------------- polynomial chaos


@dataclass(frozen=True)
class Basis1D:
    """Polynomials p_0 = 1, ..., p_{q-1} orthonormal with respect to a q-node rule.

    p_j(x) = sum_k P_k((x - centre) / half_width) * r_inv[k, j], P_k the Legendre polynomials (a
    well-conditioned starting basis for the QR); r_inv is the inverse of the R factor of the weighted
    Legendre-Vandermonde matrix.  On a Gauss rule these are the orthonormal polynomials of the rule's
    distribution up to degree q - 1.
    """

    centre: float
    half_width: float
    r_inv: np.ndarray  # (q, q), upper triangular

    def __post_init__(self):
        a = np.array(self.r_inv, dtype=float)
        a.flags.writeable = False
        object.__setattr__(self, "r_inv", a)

    def __call__(self, x) -> np.ndarray:
        """Values (len(x), q) of p_0..p_{q-1} at the points ``x`` (m,)."""
        u = (np.asarray(x, dtype=float) - self.centre) / self.half_width
        return np.polynomial.legendre.legvander(u, self.r_inv.shape[0] - 1) @ self.r_inv


def _rule(nodes, weights, names: tuple[str, str] = ("nodes", "weights")) -> tuple[np.ndarray, np.ndarray]:
    """A validated 1-D rule: distinct finite nodes, positive weights summing to 1."""
    xn, wn = names
    x = np.asarray(nodes, dtype=float)
    w = np.asarray(weights, dtype=float)
    if x.ndim != 1 or x.shape != w.shape or len(x) < 1:
        raise ValueError(f"`{xn}` and `{wn}` must be 1-D of one length, got shapes {x.shape} and {w.shape}")
    if not (np.isfinite(x).all() and np.isfinite(w).all() and (w > 0).all()):
        raise ValueError(f"`{xn}` must be finite and `{wn}` finite and positive")
    if abs(float(w.sum()) - 1.0) > 1e-10:
        raise ValueError(f"`{wn}` must sum to 1, got {float(w.sum()):.12g}")
    if len(np.unique(x)) != len(x):
        raise ValueError(f"`{xn}` must be distinct")
    return x, w


def orthonormal_basis(nodes, weights) -> tuple[Basis1D, np.ndarray]:
    """The basis orthonormal w.r.t. the rule (``nodes``, ``weights``) (q,) and its projection matrix.

    Returns
    -------
    basis : Basis1D
    projection : ndarray, shape (q, q)
        ``projection[j, m] = weights[m] * p_j(nodes[m])``: coefficients of f = projection @ f(nodes).
        sqrt(weights) * p_j(nodes) is an orthogonal matrix, so the discrete Parseval identity holds.
    """
    x, w = _rule(nodes, weights)
    q = len(x)
    lo, hi = float(x.min()), float(x.max())
    centre, half = (lo + hi) / 2, ((hi - lo) / 2 if hi > lo else 1.0)  # one node: any scale
    sw = np.sqrt(w)
    qm, r = np.linalg.qr(sw[:, None] * np.polynomial.legendre.legvander((x - centre) / half, q - 1))
    sign = np.where(np.diag(r) < 0, -1.0, 1.0)  # p_0 = +1 and positive leading coefficients
    qm, r = qm * sign, r * sign[:, None]
    r_inv = np.linalg.solve(r, np.eye(q))
    return Basis1D(centre, half, np.triu(r_inv)), (qm * sw[:, None]).T


@dataclass(frozen=True)
class PCE:
    """Pseudo-spectral polynomial chaos of outputs on a tensor rule.

    Attributes
    ----------
    coefficients : ndarray, shape (P, q_out)
        Coefficient of each tensor basis function, P = prod(q_k), rows in ``itertools.product`` order.
    multi_indices : ndarray of int, shape (P, d)
        Degree per dimension of each basis function (row 0 is the constant, its coefficient the mean).
    bases : tuple of Basis1D
        The 1-D bases, one per dimension.
    """

    coefficients: np.ndarray
    multi_indices: np.ndarray
    bases: tuple

    def __post_init__(self):
        for name in ("coefficients", "multi_indices"):
            a = np.array(getattr(self, name))
            a.flags.writeable = False
            object.__setattr__(self, name, a)

    def __call__(self, x) -> np.ndarray:
        """Surrogate values (m, q_out) at the points ``x`` (m, d), in chunks of rows."""
        x = np.asarray(x, dtype=float)
        d = len(self.bases)
        if x.ndim != 2 or x.shape[1] != d:
            raise ValueError(f"`x` must have shape (m, {d}), got {x.shape}")
        out = np.empty((len(x), self.coefficients.shape[1]))
        for s in range(0, len(x), EVAL_CHUNK):
            psi = np.ones((len(x[s : s + EVAL_CHUNK]), len(self.multi_indices)))
            for k, basis in enumerate(self.bases):
                psi *= basis(x[s : s + EVAL_CHUNK, k])[:, self.multi_indices[:, k]]
            out[s : s + EVAL_CHUNK] = psi @ self.coefficients
        return out


def _values(values, sizes: list[int]) -> np.ndarray:
    v = np.array(values, dtype=float)
    p = math.prod(sizes)
    if v.ndim == 1:
        v = v[:, None]
    if v.ndim != 2 or v.shape[0] != p:
        raise ValueError(f"`values` must have shape ({p}, q_out) (prod of the rule sizes {sizes}), got {v.shape}")
    if not np.isfinite(v).all():
        raise ValueError(f"`values` must be finite, got {int((~np.isfinite(v)).sum())} non-finite values")
    return v


def _transform(values: np.ndarray, projections: list[np.ndarray]) -> np.ndarray:
    """Apply each 1-D projection along its dimension: (q_1, ..., q_d, q_out) in, same shape out (einsum on
    contiguous reshapes: no BLAS threads, see :func:`_wsum`, and no transposed copies)."""
    shape = values.shape
    c = np.ascontiguousarray(values)
    for k, p in enumerate(projections):
        c = np.einsum("ij,ajb->aib", p, c.reshape(math.prod(shape[:k]), shape[k], -1))
    return c.reshape(shape)


def _check_rules(weights_1d, nodes_1d) -> list[tuple[np.ndarray, np.ndarray]]:
    try:
        weights_1d, nodes_1d = list(weights_1d), list(nodes_1d)
    except TypeError:
        raise ValueError("`weights_1d` and `nodes_1d` must be sequences of 1-D arrays, one per dimension") from None
    if not weights_1d or len(weights_1d) != len(nodes_1d):
        raise ValueError(
            f"`weights_1d` and `nodes_1d` must have one rule per dimension (at least one), got "
            f"{len(weights_1d)} and {len(nodes_1d)}"
        )
    return [_rule(x, w, (f"nodes_1d[{k}]", f"weights_1d[{k}]")) for k, (x, w) in enumerate(zip(nodes_1d, weights_1d))]


def pce_coefficients(values, weights_1d, nodes_1d) -> PCE:
    """Polynomial chaos coefficients of outputs on a tensor rule, by discrete projection.

    Parameters
    ----------
    values : array_like, shape (prod(q_k), q_out) or (prod(q_k),)
        Outputs at the tensor nodes in ``itertools.product`` order (the last dimension fastest).
    weights_1d, nodes_1d : sequence of d array_like, each shape (q_k,)
        The 1-D rules (weights positive, summing to 1).

    Returns
    -------
    PCE
        Coefficients on the tensor basis orthonormal w.r.t. the rule; exact for the discrete measure
        (the sum of squared non-constant coefficients is the rule's variance).
    """
    rules = _check_rules(weights_1d, nodes_1d)
    sizes = [len(x) for x, _ in rules]
    v = _values(values, sizes)
    pairs = [orthonormal_basis(x, w) for x, w in rules]
    shift = v[0].copy()  # exactly constant outputs get exactly zero non-constant coefficients
    c = _transform((v - shift).reshape(sizes + [v.shape[1]]), [p for _, p in pairs]).reshape(v.shape)
    c[0] += shift
    multi = np.indices(sizes).reshape(len(sizes), -1).T
    return PCE(c, multi, tuple(b for b, _ in pairs))


def tensor_indices(values, weights_1d, nodes_1d) -> tuple[np.ndarray, np.ndarray]:
    """First and total Sobol indices of outputs on a tensor rule, off their polynomial chaos.

    Arguments as :func:`pce_coefficients`.

    Returns
    -------
    first, total : ndarray, shape (d, q_out)
        first_i: squared coefficients of the basis functions of x_i alone; total_i: of all with a
        non-zero degree in x_i; both over the sum of the non-constant ones (the rule's variance).
        0 for an output with zero variance on the rule.
    """
    pce = pce_coefficients(values, weights_1d, nodes_1d)
    return indices_from_pce(pce)


def indices_from_pce(pce: PCE) -> tuple[np.ndarray, np.ndarray]:
    """First and total indices (d, q_out) of a :class:`PCE` (see :func:`tensor_indices`)."""
    sq = pce.coefficients**2
    active = pce.multi_indices > 0  # (P, d)
    nonconst = active.any(axis=1)
    var = sq[nonconst].sum(axis=0)
    alone = active & (active.sum(axis=1) == 1)[:, None]
    # 0/1 masks times the squared coefficients: one pass each instead of a boolean gather per dimension
    first = _wsum(alone.T.astype(float), sq)
    total = _wsum(active.T.astype(float), sq)
    return _ratio(first, var), _ratio(total, var)
