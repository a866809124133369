"""``python -m derive [--check]``: regenerate ``generated/`` or check it for drift."""

from __future__ import annotations

import argparse
import sys
import time

from . import write


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m derive",
        description="Derive the pole-vault equations and their sensitivities with SymPy and emit Numba kernels.",
    )
    parser.add_argument(
        "--check",
        action="store_true",
        help="write nothing; exit 1 naming each generated file that differs from what derive emits",
    )
    args = parser.parse_args(argv)
    start = time.perf_counter()
    files = write.render()
    if args.check:
        bad = write.check(files)
        for line in bad:
            print(f"drift: {line}", file=sys.stderr)
        if bad:
            print("generated/ is out of date: run `make regenerate-equations`", file=sys.stderr)
            return 1
        print(f"generated/ is up to date ({len(files)} files, {time.perf_counter() - start:.1f} s)")
        return 0
    written = write.write(files)
    print(
        f"wrote {len(written)} of {len(files)} files in {time.perf_counter() - start:.1f} s"
        + (f": {', '.join(written)}" if written else " (all up to date)")
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
