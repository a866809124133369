"""Streaming moments (Welford within a block, Chan's merge across blocks) and the result type.

Samples are grouped in fixed blocks of :data:`BLOCK` by their global index.  Each block's count,
mean and M2 are computed independently (by any thread); blocks are then merged in index order by a
binary-counter tree (:class:`Merger`), whose shape depends only on the block index.  The result is
therefore bit-identical however the samples are chunked or threaded, and memory is O(grid).
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields

import numba
import numpy as np

BLOCK = 64


@numba.njit(cache=True, nogil=True)
def block_stats(values, ok, count, mean, m2):
    """Count, mean and M2 of the rows of ``values`` (n, q) where ``ok``; two-pass within the block."""
    n, q = values.shape
    c = 0
    for i in range(n):
        if ok[i]:
            c += 1
    count[0] = c
    for j in range(q):
        mean[j] = 0.0
        m2[j] = 0.0
    if c == 0:
        return
    for i in range(n):
        if ok[i]:
            for j in range(q):
                mean[j] += values[i, j]
    for j in range(q):
        mean[j] /= c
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
        mean_a[:] = mean_b
        m2_a[:] = m2_b
        return nb
    n = na + nb
    fb = nb / n
    w = na * fb
    for j in range(mean_a.shape[0]):
        d = mean_b[j] - mean_a[j]
        mean_a[j] += d * fb
        m2_a[j] += m2_b[j] + d * d * w
    return n


class Merger:
    """Binary-counter merge of block statistics fed in block-index order."""

    def __init__(self, q: int):
        self.q = q
        self._stack: list[tuple[int, int, np.ndarray, np.ndarray]] = []  # (level, count, mean, m2)

    def push(self, count: int, mean: np.ndarray, m2: np.ndarray) -> None:
        level, c, mu, s2 = 0, int(count), mean.copy(), m2.copy()
        while self._stack and self._stack[-1][0] == level:
            _, c0, mu0, s20 = self._stack.pop()
            c = merge(c0, mu0, s20, c, mu, s2)
            mu, s2 = mu0, s20
            level += 1
        self._stack.append((level, c, mu, s2))

    def result(self) -> tuple[int, np.ndarray, np.ndarray]:
        c, mu, s2 = 0, np.zeros(self.q), np.zeros(self.q)
        for _, c1, mu1, s21 in reversed(self._stack):
            mu1, s21 = mu1.copy(), s21.copy()
            c = merge(c1, mu1, s21, c, mu, s2)
            mu, s2 = mu1, s21
        return c, mu, s2


@dataclass(frozen=True)
class Moments:
    """Mean and standard deviation of x(t), y(t) (and release outcomes) from one method.

    ``method`` is "mc", "pm1", "pm2" or "gh{q}".  Arrays are on ``t``.  ``release`` maps each of
    tau_f, x_f, y_f, xdot_f, ydot_f, apex to (mean, std) in release mode (None in spring mode).
    Monte Carlo fills the standard errors (``se``: name -> array or (se_mean, se_std)); the
    perturbation method fills ``shares``: random parameter -> output -> share of the variance.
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

    def to_dict(self) -> dict:
        return {f.name: _plain(getattr(self, f.name)) for f in fields(self)}


def _plain(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value
