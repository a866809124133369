"""``--plot FILE``: checked before computing, drawn after."""

from __future__ import annotations

import sys

from ..runtime import outputs


def check_plot(args) -> None:
    """``--plot FILE``: an image extension, a regular file or a new one, checked before computing."""
    if args.plot:
        from ..plots.figures import image_format

        image_format(args.plot, "--plot")
        outputs.check_file(args.plot, "--plot")


def draw(args, figure) -> None:
    """Draw ``figure()`` into ``--plot FILE`` (nothing without --plot)."""
    if args.plot:
        from ..plots.figures import save

        save(figure(), args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
