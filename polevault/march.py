"""March RK4 in bounded segments, keeping only the steps asked for.

The drivers never allocate for a whole horizon: times are made (or sliced) one segment at a time
and each segment's states go through a buffer of :data:`SEGMENT` rows, from which only the kept
step indices are copied.  Continuing a segment from the previous one's last state repeats exactly
the arithmetic of one long :func:`integrate.run`, so the results are bit-identical to it.
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Iterator

import numpy as np

from . import integrate

#: steps per segment (the buffer holds SEGMENT + 1 states)
SEGMENT = 1 << 14


def uniform_count(t_end: float, dt: float, t0: float = 0.0) -> int:
    """Number of steps of :func:`integrate.uniform_times` (its length minus one)."""
    return max(1, math.ceil((t_end - t0) / dt - 1e-12))


def uniform_head(t_end: float, dt: float, count: int, t0: float = 0.0) -> np.ndarray:
    """The first ``count`` times of ``integrate.uniform_times(t_end, dt, t0)``, bit-identical to it."""
    n = uniform_count(t_end, dt, t0)
    out = np.arange(count) * ((t_end - t0) / n) + t0  # numpy's linspace: k * step + start, end pinned
    if count == n + 1:
        out[-1] = t_end
    return out


def uniform_segments(t_end: float, dt: float, t0: float = 0.0, size: int = SEGMENT) -> Iterator[np.ndarray]:
    """``integrate.uniform_times(t_end, dt, t0)`` in consecutive pieces of at most ``size`` steps that
    share their end points, bit-identical to the whole array and never all of it at once."""
    n = uniform_count(t_end, dt, t0)
    step = (t_end - t0) / n
    for a in range(0, n, size):
        b = min(n, a + size)
        piece = np.arange(a, b + 1) * step + t0
        if b == n:
            piece[-1] = t_end
        yield piece


def slices(times: np.ndarray, size: int = SEGMENT) -> Iterator[np.ndarray]:
    """An existing step-time array in pieces of at most ``size`` steps sharing their end points."""
    for a in range(0, max(len(times) - 1, 1), size):
        yield times[a:a + size + 1]


def march(system: int, z0: np.ndarray, p: np.ndarray, pieces: Iterable[np.ndarray], release: bool,
          keep: np.ndarray | None = None, locate: bool = True):
    """:func:`integrate.run` over consecutive pieces of one step grid, keeping the states at ``keep``.

    Parameters
    ----------
    pieces : iterable of float arrays
        Consecutive pieces of the step times, each starting at the previous one's last time.
    keep : sorted int array, optional
        Global step indices whose states are returned (rows for indices not reached are left unset).

    Returns
    -------
    status, count, tau, event
        As :func:`integrate.run` for the whole grid (``count`` is global).
    kept : (len(keep), n) array
    """
    n = len(z0)
    keep = np.empty(0, dtype=np.int64) if keep is None else np.asarray(keep, dtype=np.int64)
    kept = np.empty((len(keep), n))
    z = np.array(z0, dtype=float)
    event = np.empty(n)
    buf = np.empty((SEGMENT + 1, n)) if len(keep) else np.empty((0, n))
    status, count, tau, offset, j = (integrate.NO_RELEASE if release else integrate.OK), 0, 0.0, 0, 0
    for piece in pieces:
        m = len(piece)
        if len(buf) < m and len(keep):
            buf = np.empty((m, n))
        need = j < len(keep) and keep[j] < offset + m
        states = buf[:m] if need else buf[:0]
        status, c, tau = integrate.run(system, z, p, piece, release, locate, states, event)
        count = offset + c
        if need:
            hi = int(np.searchsorted(keep, count, side="left"))  # kept indices the run reached
            kept[j:hi] = states[keep[j:hi] - offset]
            j = hi
        if status not in (integrate.OK, integrate.NO_RELEASE):
            break
        z[:] = event  # the state at the piece's last time: the next piece starts there
        offset += m - 1
    return status, count, tau, event, kept
