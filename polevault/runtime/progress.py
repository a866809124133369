"""Progress bars on stderr for long runs (tqdm), for every driver that works through many pieces.

``progress=None`` (the default: auto) shows a bar only when stderr is a terminal and once the run has
lasted :data:`DELAY` seconds, so short runs, pipes and log files stay clean; ``True`` shows it at once
wherever stderr goes; ``False`` never.  The driver moves the bar from its own thread, between pieces
(chunks of samples, completed Dask tasks), so a bar costs nothing inside the kernels.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager

from .validate import show

#: seconds a run lasts before the automatic bar appears
DELAY = 2.0


def check(progress) -> bool | None:
    """``progress`` as given when it is True, False or None; else ``ValueError`` naming it."""
    if progress is None or progress is True or progress is False:
        return progress
    raise ValueError(f"`progress` must be True, False or None (auto), got {show(progress)}")


def _nothing(_count: int) -> None:
    pass


def _is_terminal(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # no isatty, or a closed stream
        return False


@contextmanager
def bar(
    total: int, *, desc: str, unit: str = "sample", progress: bool | None = None
) -> Iterator[Callable[[int], None]]:
    """A function ``advance(count)`` that moves a bar of ``total`` units on stderr by ``count``.

    The bar is removed when the block ends, also on an exception (Ctrl-C).  With ``progress`` False,
    or None while stderr is not a terminal, ``advance`` does nothing and tqdm is not imported.
    """
    show_now = check(progress)
    if show_now is False or (show_now is None and not _is_terminal(sys.stderr)):
        yield _nothing
        return
    try:
        from tqdm import tqdm
    except ImportError:  # tqdm is a dependency; an install without it only loses the bar
        if show_now:
            raise ImportError("`progress=True` needs tqdm: pip install tqdm") from None
        yield _nothing
        return
    with tqdm(
        total=total,
        desc=desc,
        unit=unit,
        unit_scale=True,
        file=sys.stderr,
        leave=False,
        dynamic_ncols=True,
        delay=0.0 if show_now else DELAY,
    ) as meter:
        yield meter.update
