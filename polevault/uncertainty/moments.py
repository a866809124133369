"""Streaming moments (Welford within a block, Chan's merge across blocks) and the result type.

Samples are grouped in fixed blocks of :data:`BLOCK` by their global index.  Each block's count,
mean and M2 are computed independently (by any thread); blocks are then merged in index order by a
binary-counter tree (:class:`Merger`), whose shape depends only on the block index.  The result is
therefore bit-identical however the samples are chunked or threaded, and memory is O(grid).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any

import numba
import numpy as np

from ..athlete.vaulter import Vaulter
from ..model.kernels import RELEASE_NAMES

BLOCK = 64


@numba.njit(cache=True, nogil=True)
def block_stats(values, ok, count, mean, m2):
    """Count, mean and M2 of the rows of ``values`` (n, q) where ``ok``; two passes within the block.

    The mean is shifted by the block's first row: mean = v0 + (sum of (v - v0)) / c.  Identical rows
    (a zero-spread study) then give exactly v0 and M2 = 0, which a plain sum / c does not, and the
    deviations are smaller than the values, so the sums also lose less to rounding.
    """
    n, q = values.shape
    c = 0
    first = -1
    for i in range(n):
        if ok[i]:
            if first < 0:
                first = i
            c += 1
    count[0] = c
    for j in range(q):
        mean[j] = 0.0
        m2[j] = 0.0
    if c == 0:
        return
    for i in range(first + 1, n):
        if ok[i]:
            for j in range(q):
                mean[j] += values[i, j] - values[first, j]
    for j in range(q):
        mean[j] = values[first, j] + mean[j] / c
    for i in range(n):
        if ok[i]:
            for j in range(q):
                d = values[i, j] - mean[j]
                m2[j] += d * d


@numba.njit(cache=True, nogil=True)
def merge(na, mean_a, m2_a, nb, mean_b, m2_b):
    """Chan et al.: merge (nb, mean_b, m2_b) into (na, mean_a, m2_a) in place; returns the count."""
    if nb == 0:
        return na
    if na == 0:
        for j in range(mean_a.shape[0]):  # element loops: a slice copy compiles Numba's shape-error path
            mean_a[j] = mean_b[j]
            m2_a[j] = m2_b[j]
        return nb
    n = na + nb
    fb = nb / n
    w = na * fb
    for j in range(mean_a.shape[0]):
        d = mean_b[j] - mean_a[j]
        mean_a[j] += d * fb
        m2_a[j] += m2_b[j] + d * d * w
    return n


@numba.njit(cache=True, nogil=True)
def _push(levels, counts, means, m2s, depth, block_counts, block_means, block_m2s):
    """Push blocks, in order, onto the binary-counter stack (entries 0..depth-1); returns the depth.

    A new block enters at level 0; while the two top entries share a level, the newer merges into
    the older one, which moves up a level (each merge combines two equal-size groups).
    """
    for b in range(block_counts.shape[0]):
        levels[depth] = 0
        counts[depth] = block_counts[b]
        for j in range(means.shape[1]):  # element loops, as in merge
            means[depth, j] = block_means[b, j]
            m2s[depth, j] = block_m2s[b, j]
        depth += 1
        while depth >= 2 and levels[depth - 2] == levels[depth - 1]:
            lo, hi = depth - 2, depth - 1
            counts[lo] = merge(counts[lo], means[lo], m2s[lo], counts[hi], means[hi], m2s[hi])
            levels[lo] += 1
            depth -= 1
    return depth


class Merger:
    """Binary-counter merge of block statistics fed in block-index order.

    An entry at level L holds the merge of 2^L consecutive blocks starting at a multiple of 2^L.  Blocks
    can be pushed one by one (:meth:`push_blocks`) or as such merged groups (:meth:`push_node`, e.g.
    computed elsewhere by :func:`tree_nodes`): the tree, and so every bit of the result, is the same.
    """

    DEPTH = 64  # stack entries: enough for 2^63 blocks

    def __init__(self, q: int):
        self.q = q
        self.blocks = 0  # blocks pushed so far
        self._levels = np.zeros(self.DEPTH, dtype=np.int64)
        self._counts = np.zeros(self.DEPTH, dtype=np.int64)
        self._means = np.zeros((self.DEPTH, q))
        self._m2s = np.zeros((self.DEPTH, q))
        self._depth = 0

    def push(self, count: int, mean: np.ndarray, m2: np.ndarray) -> None:
        """Push one block's (count, mean, M2)."""
        self.push_blocks(
            np.array([count], dtype=np.int64),
            np.asarray(mean, dtype=float)[None, :],
            np.asarray(m2, dtype=float)[None, :],
        )

    def push_blocks(self, counts: np.ndarray, means: np.ndarray, m2s: np.ndarray) -> None:
        """Push blocks (counts (B,), means (B, q), m2s (B, q)) in order, in one jitted pass."""
        counts = np.asarray(counts, dtype=np.int64)
        means = np.ascontiguousarray(means, dtype=float)
        m2s = np.ascontiguousarray(m2s, dtype=float)
        b = counts.shape[0]
        if counts.ndim != 1 or means.shape != (b, self.q) or m2s.shape != (b, self.q):
            raise ValueError(
                f"push_blocks: counts (B,), means and m2s (B, {self.q}) expected, got "
                f"{counts.shape}, {means.shape}, {m2s.shape}"
            )
        self._depth = _push(self._levels, self._counts, self._means, self._m2s, self._depth, counts, means, m2s)
        self.blocks += b

    def push_node(self, level: int, count: int, mean: np.ndarray, m2: np.ndarray) -> None:
        """Push the merged statistics of the 2^``level`` blocks that follow those pushed so far.

        The node must be what pushing those blocks into an empty merger leaves as its one entry (see
        :func:`tree_nodes`), and the blocks pushed so far a multiple of 2^``level``: then every entry on
        the stack is at ``level`` or above, and the carries below are exactly the merges that pushing
        the blocks one by one would end with.
        """
        if self.blocks % (1 << level):
            raise ValueError(f"push_node: a node of 2^{level} blocks cannot follow {self.blocks} blocks")
        d = self._depth
        self._levels[d] = level
        self._counts[d] = count
        self._means[d] = mean
        self._m2s[d] = m2
        d += 1
        while d >= 2 and self._levels[d - 2] == self._levels[d - 1]:  # the carries of _push
            lo, hi = d - 2, d - 1
            self._counts[lo] = merge(
                int(self._counts[lo]),
                self._means[lo],
                self._m2s[lo],
                int(self._counts[hi]),
                self._means[hi],
                self._m2s[hi],
            )
            self._levels[lo] += 1
            d -= 1
        self._depth = d
        self.blocks += 1 << level

    def nodes(self) -> list[tuple[int, int, np.ndarray, np.ndarray]]:
        """The stack's entries (level, count, mean, M2), oldest first, as copies."""
        return [
            (int(self._levels[d]), int(self._counts[d]), self._means[d].copy(), self._m2s[d].copy())
            for d in range(self._depth)
        ]

    def result(self) -> tuple[int, np.ndarray, np.ndarray]:
        """(count, mean, M2) of everything pushed so far; the stack is left as it was."""
        c, mu, s2 = 0, np.zeros(self.q), np.zeros(self.q)
        for d in range(self._depth - 1, -1, -1):
            mu1, s21 = self._means[d].copy(), self._m2s[d].copy()
            c = merge(int(self._counts[d]), mu1, s21, c, mu, s2)
            mu, s2 = mu1, s21
        return c, mu, s2


def aligned_pieces(b0: int, b1: int) -> list[tuple[int, int]]:
    """Blocks ``b0`` to ``b1`` as consecutive (start, level) pieces of 2^level blocks, each starting at a
    multiple of its size (the largest such piece at every start): the entries :class:`Merger` builds."""
    out = []
    while b0 < b1:
        level = 0
        while b0 % (2 << level) == 0 and b0 + (2 << level) <= b1:
            level += 1
        out.append((b0, level))
        b0 += 1 << level
    return out


def tree_nodes(counts: np.ndarray, means: np.ndarray, m2s: np.ndarray, b0: int) -> list[tuple]:
    """The statistics of blocks ``b0``, ``b0 + 1``, ... (counts (B,), means and m2s (B, q)) reduced to
    one node (level, count, mean, M2) per :func:`aligned_pieces` piece, for :meth:`Merger.push_node`.

    Pushing these nodes, in order, onto a merger that holds the blocks before ``b0`` gives bit for bit
    what pushing the blocks themselves gives; a node is a few values per output instead of a row per
    block, so a range of blocks computed elsewhere (a Dask task) travels back small.
    """
    out = []
    for start, level in aligned_pieces(b0, b0 + len(counts)):
        piece = slice(start - b0, start - b0 + (1 << level))
        merger = Merger(means.shape[1])
        merger.push_blocks(counts[piece], means[piece], m2s[piece])
        ((lev, count, mean, m2),) = merger.nodes()
        out.append((lev, count, mean, m2))
    return out


@dataclass(frozen=True)
class Moments:
    """Mean and standard deviation of x(t), y(t) (and release outcomes) from one method.

    ``method`` is "mc", "pm1", "pm2" or "gh{q}".  Arrays are on ``t``.  ``release`` maps each of
    tau_f, x_f, y_f, xdot_f, ydot_f, apex to (mean, std) in release mode (None in spring mode).
    Monte Carlo fills the standard errors (``se``: name -> array or (se_mean, se_std)); the
    perturbation method fills ``shares``: random parameter -> output -> share of the variance.

    Like every result, the fields are in the model's units (lengths over the pole length R0, times over
    sqrt(m/k)) whatever units the question was asked in; ``vaulter`` is the athlete of a study computed with
    ``vaulter=`` (None otherwise), and :meth:`to_physical` gives the result in SI.
    """

    method: str
    mode: str
    t: np.ndarray
    mean_x: np.ndarray
    std_x: np.ndarray
    mean_y: np.ndarray
    std_y: np.ndarray
    release: dict | None
    n: int  # samples used (MC), model runs (collocation), augmented trajectories (PM)
    n_failed: int
    elapsed_s: float
    problem: dict = field(default_factory=dict)
    failures: dict = field(default_factory=dict)
    se: dict | None = None
    shares: dict | None = None
    vaulter: Vaulter | None = None

    def __post_init__(self):
        # frozen all the way down: every array (also inside se and shares) is a read-only copy, so
        # neither the caller's arrays nor the result can be changed through the other
        for f in fields(self):
            object.__setattr__(self, f.name, frozen(getattr(self, f.name)))

    def __repr__(self) -> str:
        # a summary: the arrays (101 points each) are in the fields and in to_dict()
        from ..runtime.tables import span

        parts = [
            f"method={self.method!r}",
            f"mode={self.mode!r}",
            f"n={self.n}",
            f"n_failed={self.n_failed}",
            f"t: {span(self.t)}",
        ]
        if len(self.t):
            parts += [
                f"{c}(t={self.t[-1]:.6g}) = {getattr(self, c)[-1]:.6g}" for c in ("mean_x", "std_x", "mean_y", "std_y")
            ]
        if self.release:
            parts += [f"release {name} = ({mu:.6g}, {sd:.6g})" for name, (mu, sd) in self.release.items()]
        if self.shares:
            parts.append(f"shares of {', '.join(self.shares)}")
        return f"Moments({', '.join(parts)})"

    def to_pandas(self, release: bool = False):
        """The moments as a ``pandas.DataFrame`` (pandas is optional: ``make extras EXTRAS=tables`` in the checkout).

        Parameters
        ----------
        release : bool
            False (default): one row per output time ``t``, columns t, mean_x, std_x, mean_y, std_y (and
            Monte Carlo's standard errors se_mean_x, se_std_x, se_mean_y, se_std_y).  True: one row per
            release outcome (index ``output``), columns mean, std (and se_mean, se_std); release mode only.
        """
        from ..runtime.tables import pandas

        pd = pandas("Moments.to_pandas")
        curves = ("mean_x", "std_x", "mean_y", "std_y")
        if not release:
            data = {"t": self.t, **{c: getattr(self, c) for c in curves}}
            if self.se is not None:
                data.update({f"se_{c}": self.se[c] for c in curves})
            return pd.DataFrame({k: np.asarray(v) for k, v in data.items()})
        if self.release is None:
            raise ValueError(f"`release=True` needs release-mode moments, got mode={self.mode!r}")
        rows = {name: {"mean": mu, "std": sd} for name, (mu, sd) in self.release.items()}
        if self.se is not None and "release" in self.se:
            for name, (se_mu, se_sd) in self.se["release"].items():
                rows[name].update(se_mean=se_mu, se_std=se_sd)
        return pd.DataFrame.from_dict(rows, orient="index").rename_axis("output")

    def to_dict(self) -> dict:
        """Every field as plain Python (for JSON; the vaulter as its ``to_dict()``, or None)."""
        return {f.name: plain(getattr(self, f.name)) for f in fields(self)}

    def to_physical(self, vaulter: Vaulter | None = None) -> dict:
        """This result in SI units, names carrying the unit (see :func:`polevault.athlete.units.moments_to_physical`):
        for the athlete it was computed with (``vaulter=`` of the driver) when ``vaulter`` is None; a
        ``vaulter`` given must be that athlete (ValueError naming both), or, for a result computed without
        one, any athlete whose scales match the nominal vault."""
        from ..athlete.units import moments_to_physical, result_vaulter

        return moments_to_physical(self, result_vaulter(self.vaulter, vaulter))


@dataclass(frozen=True)
class ValueLayout:
    """The layout of one sample's flat value row: x on the G grid times, y on the grid times, then in
    release mode the release outcomes (``kernels.RELEASE_NAMES``).  Every method evaluates rows in this
    layout (the sample kernel writes it); :meth:`split` and :meth:`moments` read it by name."""

    g: int  # grid times
    release: bool

    @classmethod
    def of(cls, study) -> "ValueLayout":
        """The layout of a study's rows (its grid and mode)."""
        return cls(len(study.t), study.mode == "release")

    @property
    def width(self) -> int:
        return 2 * self.g + (len(RELEASE_NAMES) if self.release else 0)

    def split(self, values: np.ndarray) -> dict[str, np.ndarray]:
        """Views of the last axis of ``values`` (..., width) by name: "x" and "y" (..., G), and in
        release mode each release outcome (...)."""
        g = self.g
        out = {"x": values[..., :g], "y": values[..., g : 2 * g]}
        if self.release:
            out.update({name: values[..., 2 * g + i] for i, name in enumerate(RELEASE_NAMES)})
        return out

    def moments(
        self,
        mean: np.ndarray,
        std: np.ndarray,
        *,
        se_mean: np.ndarray | None = None,
        se_std: np.ndarray | None = None,
        **fields,
    ) -> "Moments":
        """The :class:`Moments` of flat mean and std rows (and, for Monte Carlo, their standard errors);
        ``fields`` are the other fields of the result (method, mode, t, n, n_failed, elapsed_s, ...)."""
        m, s = self.split(mean), self.split(std)
        release = {n: (float(m[n]), float(s[n])) for n in RELEASE_NAMES} if self.release else None
        se: dict[str, Any] | None = None
        if se_mean is not None:
            assert se_std is not None  # the standard errors come in pairs
            em, es = self.split(se_mean), self.split(se_std)
            se = {"mean_x": em["x"], "std_x": es["x"], "mean_y": em["y"], "std_y": es["y"]}
            if self.release:
                se["release"] = {n: (float(em[n]), float(es[n])) for n in RELEASE_NAMES}
        return Moments(mean_x=m["x"], std_x=s["x"], mean_y=m["y"], std_y=s["y"], release=release, se=se, **fields)


def frozen(value):
    """``value`` with every numpy array (inside dicts, lists, tuples) replaced by a read-only copy."""
    if isinstance(value, np.ndarray):
        out = value.copy()
        out.flags.writeable = False
        return out
    if isinstance(value, dict):
        return {k: frozen(v) for k, v in value.items()}
    if isinstance(value, (tuple, list)):
        return type(value)(frozen(v) for v in value)
    return value


def plain(value):
    """``value`` with numpy arrays and scalars (inside dicts, lists, tuples) as plain Python, for JSON."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (tuple, list)):
        return [plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Vaulter):  # its SI fields by name
        return value.to_dict()
    return value
