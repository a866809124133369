"""The status vocabulary: what happened to one integration or sample (:class:`Status`), why a takeoff-map
point has or has not an ideal takeoff (:class:`MapStatus`), and the outcome of a sweep point
(:class:`PointOutcome`); each member carries its message.

Jitted code never raises: it reports a status as a plain int, and Python code turns it into a message or an
exception.  Every module takes its codes from here (``integrate.OK`` and friends are int aliases for jitted
code).  The codes are those stored in results (``TakeoffMap.status``, the CSV ``status`` columns), so each
kind keeps its own numbering; ``status.message`` reads the same for all of them.
"""

from __future__ import annotations

from collections.abc import Iterable
from enum import Enum, IntEnum
from types import MappingProxyType


class _Coded(IntEnum):
    """An integer code with its message: members are declared as ``NAME = code, "message"``."""

    message: str

    def __new__(cls, code: int, message: str):
        member = int.__new__(cls, code)
        member._value_ = code
        member.message = message
        return member


class Status(_Coded):
    """What happened to one integration (or one Monte Carlo sample)."""

    OK = 0, "ok"  # horizon reached (spring mode)
    RELEASED = 1, "released"  # the spring re-extended to r = 1 (release mode)
    NO_RELEASE = 2, "no release"  # the horizon was reached without a release
    COLLAPSE = 3, "spring collapse"  # r fell below integrate.R_MIN: the spring collapsed onto the pivot
    NONFINITE = 4, "non-finite state"  # the state (or a sensitivity) became NaN or infinite
    INVALID = 5, "non-positive or out-of-range parameter"  # drawn outside the sampling domain (never integrated)
    NO_PEAK = 6, "no peak"  # y(t) has no maximum on the spring within the horizon


class MapStatus(_Coded):
    """Why a grid point of a takeoff map has (or has not) an ideal takeoff."""

    OK = 0, "ideal takeoff found"  # exactly one takeoff in the searched range
    NO_SIGN_CHANGE = 1, "no takeoff: x'_f does not change sign in the searched vartheta0 range"
    DISCONTINUOUS = 2, "no takeoff: x'_f changes sign only across jumps of the release map"
    AMBIGUOUS = 3, "several takeoffs in the searched vartheta0 range (ambiguous)"
    NOT_CONVERGED = 4, "Newton's iteration budget ran out before |x'_f| <= tol"  # inside the bracket
    INTEGRATION_FAILED = 5, "the integration fails at every scanned vartheta0"  # no release, collapse
    NO_SPRING_PEAK = 6, "the solved vault has no peak on the spring within t_max"


class PointOutcome(str, Enum):
    """The ``status`` of a sweep point (its row keeps the plain string ``.value``)."""

    OK = "ok"  # the study ran
    WARNING = "warning"  # it ran and warned: the warning is the row's reason
    FAILED = "failed"  # it failed: the error is the row's reason


#: code -> message of every :class:`Status`
MESSAGES = MappingProxyType({s: s.message for s in Status})
#: the same keyed by plain ints (for :func:`names`)
_STATUS_MESSAGES = {int(s): s.message for s in Status}
#: code -> message of every :class:`MapStatus` (keyed by plain ints)
MAP_MESSAGES = MappingProxyType({int(s): s.message for s in MapStatus})
#: the statuses that succeed (a sample with one of them enters the moments)
SUCCESS = (Status.OK, Status.RELEASED)
#: the ways a sample of an ensemble can fail, in the order failures are reported
SAMPLE_FAILURES = (Status.INVALID, Status.NO_RELEASE, Status.COLLAPSE, Status.NONFINITE)


def names(statuses: Iterable[int]) -> MappingProxyType[int, str]:
    """A read-only view code -> message of ``statuses``, keyed by plain ints."""
    return MappingProxyType({int(s): _STATUS_MESSAGES[int(s)] for s in statuses})
