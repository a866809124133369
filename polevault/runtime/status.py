"""Status codes of one integration or one sample, and what each means.

Jitted code never raises: it reports a :class:`Status` (as a plain int), and Python code turns it
into a message (:data:`MESSAGES`) or an exception.  Every module takes its codes from here;
``integrate.OK`` and friends are int aliases for jitted code.
"""

from __future__ import annotations

from enum import IntEnum
from types import MappingProxyType


class Status(IntEnum):
    """What happened to one integration (or one Monte Carlo sample)."""

    OK = 0  # horizon reached (spring mode)
    RELEASED = 1  # the spring re-extended to r = 1 (release mode)
    NO_RELEASE = 2  # the horizon was reached without a release
    COLLAPSE = 3  # r fell below integrate.R_MIN: the spring collapsed onto the pivot
    NONFINITE = 4  # the state (or a sensitivity) became NaN or infinite
    INVALID = 5  # a drawn parameter outside the model's sampling domain (never integrated)
    NO_PEAK = 6  # y(t) has no maximum on the spring within the horizon

    @property
    def message(self) -> str:
        return MESSAGES[self]


#: the one table of messages, per status
MESSAGES = MappingProxyType(
    {
        Status.OK: "ok",
        Status.RELEASED: "released",
        Status.NO_RELEASE: "no release",
        Status.COLLAPSE: "spring collapse",
        Status.NONFINITE: "non-finite state",
        Status.INVALID: "non-positive or out-of-range parameter",
        Status.NO_PEAK: "no peak",
    }
)
#: the statuses that succeed (a sample with one of them enters the moments)
SUCCESS = (Status.OK, Status.RELEASED)
#: the ways a sample of an ensemble can fail, in the order failures are reported
SAMPLE_FAILURES = (Status.INVALID, Status.NO_RELEASE, Status.COLLAPSE, Status.NONFINITE)


def names(statuses) -> MappingProxyType:
    """A read-only view code -> message of ``statuses``, keyed by plain ints."""
    return MappingProxyType({int(s): MESSAGES[Status(s)] for s in statuses})
