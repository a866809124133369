"""Counter-based sample streams: the draws of sample i are a pure function of (seed, i, width).

Samples are grouped in fixed stream blocks of :data:`BLOCK_ROWS` rows by their global index.  Block b
draws its rows from its own generator, ``PCG64(SeedSequence(seed, spawn_key=(b,)))`` (the b-th child of
``SeedSequence(seed).spawn``, whose hashing makes the children's streams independent), so any range of
samples can be drawn on its own: by any chunking, thread count, block order or process, with
bit-identical rows.  A SeedSequence child per block costs less than a Philox keyed by (seed, block)
(measured 31 against 43 us per block of 1024 x 2 normals, most of it in the draws themselves).
:mod:`polevault.uncertainty.stream_kernel` draws the same rows, bit for bit, inside a Numba kernel.
"""

from __future__ import annotations

import numpy as np

from ..runtime import validate

#: rows drawn per stream block (the unit of the counter; changing it changes every sample)
BLOCK_ROWS = 1024
SEED_MAX = 2**64  # exclusive


def _check_seed(seed) -> int:
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < SEED_MAX:
        raise ValueError(f"`seed` must be an integer in [0, 2**64), got {validate.show(seed)}")
    return int(seed)


def block_generator(seed: int, block: int) -> np.random.Generator:
    """The generator of stream block ``block`` of ``seed``."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(block,))))


def standard_normals(seed, start, stop, width) -> np.ndarray:
    """Rows start..stop-1 (stop - start, width) of the standard-normal stream of ``seed``.

    Row i depends only on (seed, i, width): it is row i % BLOCK_ROWS of the (BLOCK_ROWS, width) draws of
    block i // BLOCK_ROWS, so ``standard_normals(s, 0, n, w)`` equals the concatenation of any split of
    [0, n) into ranges.  ``seed`` is an integer in [0, 2**64).
    """
    seed = _check_seed(seed)
    start = validate.integer("start", start, 0)
    stop = validate.integer("stop", stop, start)
    width = validate.integer("width", width, 0)
    out = np.empty((stop - start, width))
    if stop == start or width == 0:
        return out
    for block in range(start // BLOCK_ROWS, (stop - 1) // BLOCK_ROWS + 1):
        b0 = block * BLOCK_ROWS
        lo, hi = max(start, b0), min(stop, b0 + BLOCK_ROWS)
        # a partial block draws only its first rows: standard_normal fills row-major, so the prefix of
        # a longer draw is the same rows
        rows = block_generator(seed, block).standard_normal((hi - b0, width))
        out[lo - start : hi - start] = rows[lo - b0 :]
    return out
