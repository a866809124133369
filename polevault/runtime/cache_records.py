"""Checksums of a folder's Numba cache files, kept in one text file beside them.

The first line names the kernels the folder was built for (the cache key); every later line holds the
CRC-32 of one version of one cache file, appended by the process that wrote that version.  Appends are
single small writes, so processes that compile at the same time do not lose each other's lines, and a
file is accepted when its checksum matches any line for its name.
"""

from __future__ import annotations

import os
import shutil
import zlib
from dataclasses import dataclass, field
from pathlib import Path

NAME = "polevault-cache.sums"
HEADER = "polevault-cache-sums 1"
#: the files Numba writes: one index per function and one data file per compiled signature
SUFFIXES = (".nbi", ".nbc")


@dataclass
class Records:
    """What a records file says; ``key`` is None when there is none or it cannot be read."""

    key: str | None
    sums: dict[str, set[int]] = field(default_factory=dict)
    readable: bool = True
    lines: int = 0


def checksum(path: Path) -> int:
    """CRC-32 of a file's bytes (damage detection, not security: whoever can damage a file can edit its line)."""
    return zlib.crc32(path.read_bytes())


def cache_files(folder: Path) -> list[Path]:
    """Numba's cache files in ``folder`` (not below it: Numba keeps one flat folder per source folder)."""
    try:
        return sorted(p for p in folder.iterdir() if p.suffix in SUFFIXES)
    except FileNotFoundError:
        return []


def read(folder: Path) -> Records:
    """Parse the records file of ``folder``; an absent file is readable and empty, a garbled one is not."""
    try:
        raw = (folder / NAME).read_bytes()
    except FileNotFoundError:
        return Records(None)
    except OSError:  # a folder, or a file we may not read, in its place: replaced by the next rewrite
        return Records(None, readable=False)
    try:
        lines = raw.decode("ascii").splitlines()
        head = lines[0].rsplit(" ", 1)
        if len(head) != 2 or head[0] != HEADER:
            raise ValueError("no header")
        sums: dict[str, set[int]] = {}
        for line in lines[1:]:
            crc, name = line.split(" ", 1)
            sums.setdefault(name, set()).add(int(crc, 16))
    except (UnicodeDecodeError, ValueError, IndexError):
        return Records(None, readable=False)
    return Records(head[1], sums, lines=len(lines))


def _line(crc: int, name: str) -> str:
    return f"{crc:08x} {name}\n"


def rewrite(folder: Path, key: str, sums: dict[str, int]) -> None:
    """Replace the records file atomically with ``key`` and one line per file in ``sums``."""
    text = f"{HEADER} {key}\n" + "".join(_line(crc, name) for name, crc in sorted(sums.items()))
    tmp, target = folder / f"{NAME}.{os.getpid()}.tmp", folder / NAME
    for path in (tmp, target):  # a folder in the way (os.replace cannot replace a folder by a file)
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
    tmp.write_text(text, encoding="ascii")
    os.replace(tmp, target)


def add(folder: Path, name: str, crc: int) -> None:
    """Record one version of one file; does nothing without a records file (the guard starts one at
    import, and lines without a header would make the whole file unreadable)."""
    try:
        fd = os.open(folder / NAME, os.O_WRONLY | os.O_APPEND)
    except OSError:  # none, or something else in its place: the file goes unrecorded (dropped next time)
        return
    try:
        os.write(fd, _line(crc, name).encode("ascii"))  # one small append: concurrent writers do not mix
    finally:
        os.close(fd)
