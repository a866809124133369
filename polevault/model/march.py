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
        yield times[a : a + size + 1]


def march(
    system: int,
    z0: np.ndarray,
    p: np.ndarray,
    pieces: Iterable[np.ndarray],
    release: bool,
    keep: np.ndarray | None = None,
    locate: bool = True,
):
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


class AlignedGrid:
    """The output-aligned steps of :func:`integrate.grid_times` (optionally extended by uniform steps
    to ``t_max``, as ``samples.step_grid`` does in release mode), made one piece at a time.

    ``index[j]`` is the step index of output time j and ``count`` the number of steps; :meth:`pieces`
    yields the step times bit-identical to the whole array, in O(SEGMENT) memory.
    """

    def __init__(self, t_out: np.ndarray, dt: float, t_max: float | None = None) -> None:
        knots = np.concatenate(([0.0], np.asarray(t_out, dtype=float)))
        self._start, self._end = knots[:-1], knots[1:]
        d = self._end - self._start
        self._m = np.where(d > 0, np.maximum(1, np.ceil(d / dt - 1e-12)), 0).astype(np.int64)
        self.index = np.cumsum(self._m)
        last = self.index[-1]
        t_last = float(knots[-1])
        self._extra = uniform_count(t_max, dt, t_last) if t_max is not None and t_last < t_max else 0
        self._t_last = t_last
        self._t_max = t_last if t_max is None else t_max  # the end of the uniform steps (none without t_max)
        self.count = int(last + self._extra)

    def times(self, s0: int, s1: int) -> np.ndarray:
        """Step times s0..s1 (inclusive)."""
        s = np.arange(s0, s1 + 1, dtype=np.int64)
        out = np.empty(len(s))
        last = self.index[-1]
        grid = s <= last
        sg = s[grid]
        j = np.searchsorted(self.index, sg, side="left")  # the interval whose end step is >= s
        jj = np.minimum(j, len(self._m) - 1)
        m = self._m[jj]
        k = sg - (self.index[jj] - m)
        vals = self._start[jj] + k * ((self._end[jj] - self._start[jj]) / np.maximum(m, 1))
        ends = sg == self.index[jj]
        vals[ends] = self._end[jj][ends]  # each interval lands exactly on its output time
        vals[sg == 0] = 0.0
        out[grid] = vals
        if self._extra:
            se = s[~grid] - last
            ext = se * ((self._t_max - self._t_last) / self._extra) + self._t_last
            ext[se == self._extra] = self._t_max
            out[~grid] = ext
        return out

    def pieces(self, size: int = SEGMENT) -> Iterator[np.ndarray]:
        """Consecutive pieces of at most ``size`` steps sharing their end points."""
        for a in range(0, max(self.count, 1), size):
            yield self.times(a, min(self.count, a + size))
