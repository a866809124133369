"""The counter-based standard-normal stream of :mod:`polevault.uncertainty.streams`, drawn inside a Numba kernel.

Row i of ``streams.standard_normals(seed, start, stop, width)`` comes from block b = i // BLOCK_ROWS,
drawn by ``Generator(PCG64(SeedSequence(seed, spawn_key=(b,)))).standard_normal``.  NumPy spends about
8 us per block building those objects and 11 ns per normal in its generic generator; here the same three
steps run in one kernel, bit for bit:

* SeedSequence: the entropy words of ``seed`` (padded to the pool of four words because a spawn key
  follows) and of ``b``, hashed into the pool, then ``generate_state(4, uint64)``;
* PCG64: the 128-bit LCG seeded from those words (``pcg64_set_seed``), XSL-RR output;
* ``standard_normal``: NumPy's 256-layer ziggurat (its tables, as Numba's own Generator support
  carries them), with the same tail and wedge draws.

A test draws both ways over many seeds, blocks and widths and asserts equal arrays.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic, register_jitable

# the ziggurat of numpy/random/src/distributions/ziggurat_constants.h (Numba carries a copy for its own
# np.random.Generator support; the bit-for-bit test would catch a difference)
from numba.np.random._constants import fi_double, ki_double, wi_double, ziggurat_nor_inv_r, ziggurat_nor_r

from ..model import kernels  # noqa: F401  (the cache guard chooses the caches before the first @njit here)
from .streams import BLOCK_ROWS

_U = np.uint64
_M32 = _U(0xFFFFFFFF)
_M52 = _U(0x000FFFFFFFFFFFFF)
_ZERO, _ONE, _EIGHT, _ELEVEN, _SIXTEEN, _THIRTY_TWO = _U(0), _U(1), _U(8), _U(11), _U(16), _U(32)
_SIXTY_THREE, _FF = _U(63), _U(0xFF)
# SeedSequence's mixing constants (numpy/random/bit_generator.pyx; its hash constants below)
_MIX_L, _MIX_R = _U(0xCA01F9DD), _U(0x4973F715)
_POOL = 4
# PCG_DEFAULT_MULTIPLIER_128 (high, low words)
_PCG_HI, _PCG_LO = _U(2549297995355413924), _U(4865540595714422341)
SCRATCH = 6 + _POOL + 8  # seed_block's work space: the entropy words, the pool, the generated words
_TO_DOUBLE = 1.0 / 9007199254740992.0  # 2^-53: next_double of the top 53 bits


@intrinsic
def _mul_hi(typingctx, a, b):
    """The high 64 bits of the 128-bit product of two uint64 (one machine multiply)."""
    if a != types.uint64 or b != types.uint64:
        return None

    def codegen(context, builder, signature, args):
        wide = ir.IntType(128)
        product = builder.mul(builder.zext(args[0], wide), builder.zext(args[1], wide))
        return builder.trunc(builder.lshr(product, ir.Constant(wide, 64)), ir.IntType(64))

    return types.uint64(types.uint64, types.uint64), codegen


def _hash_constants(init: int, mult: int, count: int) -> np.ndarray:
    """The hash constants of SeedSequence's successive hash steps: init, init * mult, ... (mod 2^32); they
    do not depend on the data, so they are made once here and the kernel reads them."""
    out = [init]
    for _ in range(count - 1):
        out.append(out[-1] * mult % 2**32)
    return np.array(out, dtype=np.uint64)


_HASH_A = _hash_constants(0x43B0D7E5, 0x931E8875, 26)  # mixing the entropy: at most 24 steps, 1 ahead
_HASH_B = _hash_constants(0x8B51F9DD, 0x58F38DED, 9)  # generate_state: 8 words, 1 ahead


@register_jitable
def _hashmix(value, k):
    """SeedSequence's hashmix, its k-th call while mixing (32-bit words held in uint64)."""
    value = ((value ^ _HASH_A[k]) * _HASH_A[k + 1]) & _M32
    return value ^ (value >> _SIXTEEN)


@register_jitable
def _mix(x, y):
    result = (_MIX_L * x - _MIX_R * y) & _M32
    return result ^ (result >> _SIXTEEN)


@register_jitable
def seed_block(seed, block, scratch):
    """(state high, low, increment high, low words) of ``PCG64(SeedSequence(seed, spawn_key=(block,)))``.

    ``scratch`` (uint64[SCRATCH], overwritten) holds the entropy words, the pool and the generated words:
    arrays made inside a kernel cost compile time."""
    # the entropy words: seed's (one or two 32-bit words, padded with zeros to the pool of four because a
    # spawn key follows), then block's (one word, or two from 2^32 on)
    entropy, pool, words = scratch[:6], scratch[6 : 6 + _POOL], scratch[6 + _POOL :]
    entropy[2] = entropy[3] = _ZERO
    entropy[0], entropy[1] = seed & _M32, seed >> _THIRTY_TWO
    entropy[4], entropy[5] = block & _M32, block >> _THIRTY_TWO
    n = _POOL + (2 if entropy[5] != _ZERO else 1)
    k = 0  # hash steps taken
    for i in range(_POOL):
        pool[i] = _hashmix(entropy[i], k)
        k += 1
    for i_src in range(_POOL):
        for i_dst in range(_POOL):
            if i_src != i_dst:
                pool[i_dst] = _mix(pool[i_dst], _hashmix(pool[i_src], k))
                k += 1
    for i_src in range(_POOL, n):
        for i_dst in range(_POOL):
            pool[i_dst] = _mix(pool[i_dst], _hashmix(entropy[i_src], k))
            k += 1
    # generate_state(4, uint64): eight 32-bit words, paired little-endian
    for i in range(8):
        value = ((pool[i % _POOL] ^ _HASH_B[i]) * _HASH_B[i + 1]) & _M32
        words[i] = value ^ (value >> _SIXTEEN)
    s_hi, s_lo = words[0] | (words[1] << _THIRTY_TWO), words[2] | (words[3] << _THIRTY_TWO)
    q_hi, q_lo = words[4] | (words[5] << _THIRTY_TWO), words[6] | (words[7] << _THIRTY_TWO)
    # pcg_setseq_128_srandom_r: inc = initseq << 1 | 1; state = 0; step; state += initstate; step
    inc_hi, inc_lo = (q_hi << _ONE) | (q_lo >> _SIXTY_THREE), (q_lo << _ONE) | _ONE
    hi, lo = _step(_ZERO, _ZERO, inc_hi, inc_lo)
    lo, carry = lo + s_lo, _ZERO
    if lo < s_lo:
        carry = _ONE
    hi, lo = _step(hi + s_hi + carry, lo, inc_hi, inc_lo)
    return hi, lo, inc_hi, inc_lo


# The generator's state is passed and returned as scalars (high and low words of the 128-bit LCG state,
# its increment fixed per block): held in registers along the serial chain of steps, not in memory.


@register_jitable
def _step(hi, lo, inc_hi, inc_lo):
    """(hi, lo) of state * PCG_DEFAULT_MULTIPLIER_128 + inc (mod 2^128)."""
    new_hi = _mul_hi(lo, _PCG_LO) + lo * _PCG_HI + hi * _PCG_LO
    new_lo = lo * _PCG_LO
    lo = new_lo + inc_lo
    return new_hi + inc_hi + (_ONE if lo < new_lo else _ZERO), lo


@register_jitable
def _output(hi, lo):
    """PCG64's XSL-RR output of the (already stepped) state."""
    value = hi ^ lo
    rot = hi >> _U(58)
    return (value >> rot) | (value << ((_U(64) - rot) & _SIXTY_THREE))


@register_jitable
def _double(hi, lo):
    """next_double: the top 53 bits of the output over 2^53."""
    return float(_output(hi, lo) >> _ELEVEN) * _TO_DOUBLE


@register_jitable
def standard_normal(hi, lo, inc_hi, inc_lo):
    """(x, hi, lo): one standard normal as NumPy's ``random_standard_normal`` draws it, and the state after."""
    while True:
        hi, lo = _step(hi, lo, inc_hi, inc_lo)
        r = _output(hi, lo)
        idx = np.intp(r & _FF)
        r = r >> _EIGHT
        rabs = (r >> _ONE) & _M52
        x = float(rabs) * wi_double[idx]
        if r & _ONE:
            x = -x
        if rabs < ki_double[idx]:
            return x, hi, lo  # 99.3 % of the draws
        if idx == 0:  # the tail beyond ziggurat_nor_r
            while True:
                hi, lo = _step(hi, lo, inc_hi, inc_lo)
                xx = -ziggurat_nor_inv_r * math.log1p(-_double(hi, lo))
                hi, lo = _step(hi, lo, inc_hi, inc_lo)
                yy = -math.log1p(-_double(hi, lo))
                if yy + yy > xx * xx:
                    return (-(ziggurat_nor_r + xx) if (rabs >> _EIGHT) & _ONE else ziggurat_nor_r + xx), hi, lo
        else:
            hi, lo = _step(hi, lo, inc_hi, inc_lo)
            if (fi_double[idx - 1] - fi_double[idx]) * _double(hi, lo) + fi_double[idx] < math.exp(-0.5 * x * x):
                return x, hi, lo


@numba.njit(cache=True, nogil=True)
def fill_standard_normals(seed, start, out, scratch):
    """Rows start..start + len(out) - 1 of the stream of ``seed`` (uint64) into ``out`` (m, width), as
    :func:`polevault.uncertainty.streams.standard_normals` draws them (``scratch``: uint64[SCRATCH], overwritten)."""
    m, width = out.shape
    stop = start + m
    if m == 0 or width == 0:
        return
    for block in range(start // BLOCK_ROWS, (stop - 1) // BLOCK_ROWS + 1):
        b0 = block * BLOCK_ROWS
        lo, hi = max(start, b0), min(stop, b0 + BLOCK_ROWS)
        s_hi, s_lo, inc_hi, inc_lo = seed_block(seed, _U(block), scratch)
        for _ in range((lo - b0) * width):  # the block's rows before the range (a variable number of words)
            _, s_hi, s_lo = standard_normal(s_hi, s_lo, inc_hi, inc_lo)
        for i in range(lo - start, hi - start):
            for j in range(width):
                out[i, j], s_hi, s_lo = standard_normal(s_hi, s_lo, inc_hi, inc_lo)


def standard_normals(seed: int, start: int, stop: int, width: int) -> np.ndarray:
    """:func:`polevault.uncertainty.streams.standard_normals` (arguments already checked), drawn by the kernel."""
    out = np.empty((stop - start, width))
    fill_standard_normals(np.uint64(seed), start, out, np.empty(SCRATCH, dtype=np.uint64))
    return out
