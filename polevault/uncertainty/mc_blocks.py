"""The Monte Carlo evaluation of a range of sample blocks: the one evaluation of the local chunks and of the
Dask tasks alike (:mod:`polevault.uncertainty.distributed` maps aligned block ranges to these partial results;
the client merges them in the block-index tree), so a distributed run is bit-identical to the local one."""

from __future__ import annotations

import numpy as np

from ..model.parameters import SPACE
from ..runtime import budget
from . import moments, study
from .ensemble import INVALID, run_blocks


def reduce_range(prob: study.Study, seed: int, n: int, times, index, b0: int, b1: int, threads: int | None = None):
    """Blocks ``b0`` to ``b1`` of the ``n`` samples of ``seed``'s stream, integrated on the step grid
    ``times``, ``index`` (:func:`step_grid`): per block its (count, mean, M2), and the samples' counts
    per status code.  The one evaluation of a range, for the local chunks and the Dask tasks alike.

    Returns counts (B,), means (B, q), m2s (B, q) and status counts (``INVALID + 1``,), B = b1 - b0.
    """
    i0, i1 = b0 * moments.BLOCK, min(n, b1 * moments.BLOCK)
    params = study.draw_range(prob, seed, i0, i1)
    valid = study.valid_mask(params)
    q = moments.ValueLayout.of(prob).width
    counts = np.zeros(b1 - b0, dtype=np.int64)
    means = np.empty((b1 - b0, q))
    m2s = np.empty((b1 - b0, q))
    status = np.empty(i1 - i0, dtype=np.int64)
    run_blocks(params, valid, times, index, prob.mode == "release", q, counts, means, m2s, status, threads)
    return counts, means, m2s, np.bincount(status, minlength=INVALID + 1)


def chunk_blocks(chunk: int) -> int:
    """Blocks in a chunk of ``chunk`` samples (rounded down to a multiple of ``moments.BLOCK``, at least one)."""
    return max(1, chunk // moments.BLOCK)


def check_chunk_memory(prob: study.Study, n: int, chunk: int) -> None:
    """``ValueError`` before allocating when one chunk's draws and block moments cannot fit memory."""
    q = moments.ValueLayout.of(prob).width
    m = min(chunk_blocks(chunk) * moments.BLOCK, n)  # the draws, parameters, mask and status; per block its moments
    budget.require_memory(
        m * (8 * (len(prob.index) + len(SPACE)) + 9) + 2 * (m // moments.BLOCK + 1) * q * 8 * 2,
        f"a chunk of {m} samples",
        "lower `chunk`",
    )
