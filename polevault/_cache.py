"""Guard against stale Numba caches after ``generated/`` changes.

Numba keys a cached function on its own source file only: a runtime driver that inlined an old
kernel would keep running the old machine code after a regeneration (or a ``git pull``).  On import
we compare the generated modules' input hashes with the ones the caches were built for and, when they
differ, delete the runtime's cache files so Numba recompiles against the new kernels.
"""
from __future__ import annotations

import os
from pathlib import Path

STAMP = "generated-kernels.hash"


#: this project's source folders; under a shared NUMBA_CACHE_DIR Numba names cache folders
#: "<folder>_<hash>", and only files below such a folder of ours are ours to delete
OWN = ("polevault", "generated")


def _cache_dirs() -> list[tuple[Path, bool]]:
    """(folder, shared) pairs: our own __pycache__, and NUMBA_CACHE_DIR when set (shared with others)."""
    here = Path(__file__).resolve().parent
    dirs = [(here / "__pycache__", False)]
    custom = os.environ.get("NUMBA_CACHE_DIR")
    if custom:
        dirs.append((Path(custom), True))
    return dirs


def ensure_fresh(digest: str) -> bool:
    """Drop cache files built for other kernels. Returns True when caches were cleared."""
    cleared = False
    for folder, shared in _cache_dirs():
        stamp = folder / STAMP
        try:
            if stamp.exists() and stamp.read_text() == digest:
                continue
            if folder.is_dir():
                for pattern in ("**/*.nbi", "**/*.nbc"):
                    for path in folder.glob(pattern):
                        parts = path.relative_to(folder).parts[:-1]
                        if shared and not any(part.split("_")[0] in OWN for part in parts):
                            continue
                        path.unlink(missing_ok=True)
                        cleared = True
            folder.mkdir(parents=True, exist_ok=True)
            stamp.write_text(digest)
        except OSError:
            # a read-only install cannot hold caches either; Numba then compiles in memory
            continue
    return cleared
