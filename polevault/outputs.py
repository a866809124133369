"""Output paths: checked before any computation starts, written atomically when it ends.

A run that can only fail at its output should fail at once, not after minutes of computing; and an
output file is either complete or absent (and a previous version intact): each is written under a
temporary name in its own directory and renamed onto its name (``os.replace``) once complete, also
when the run is interrupted (Ctrl-C) or fails half-way.
"""

from __future__ import annotations

import os
import secrets
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO


def _existing_ancestor(path: Path) -> Path:
    """``path`` itself or its nearest ancestor that exists (the directory ``mkdir -p`` would start from)."""
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def _temporary_name(directory: Path, name: str) -> Path:
    # hidden, unique, and within the 255-byte name limit even for a long ``name``
    return directory / f".{name[:200]}.{secrets.token_hex(4)}.part"


def _create_exclusive(path: Path) -> int:
    """A new file's descriptor; the umask applies to its mode as to any ordinary file."""
    return os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)


def _probe(directory: Path, name: str, value) -> None:
    """Create and remove a file in ``directory``: permission bits alone mislead (root ignores them, and a
    read-only mount or /proc refuses files whatever they say)."""
    probe = _temporary_name(directory, "polevault-probe")
    try:
        os.close(_create_exclusive(probe))
    except OSError as err:
        raise ValueError(
            f"`{name}` must be in a writable directory, got {str(value)!r} "
            f"({str(directory)!r} is not writable: {err.strerror})"
        ) from None
    os.unlink(probe)


def check_dir(path, name: str) -> Path:
    """``path`` as a directory that exists or can be created, and in which files can be written.

    Nothing is created. ``name`` is the parameter or option named in the ``ValueError``.
    """
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ValueError(f"`{name}` must be a directory, got {str(path)!r}, which is a file")
    base = _existing_ancestor(p)
    if not base.is_dir():
        raise ValueError(
            f"`{name}` must be a directory that can be created, got {str(path)!r} ({str(base)!r} is a file)"
        )
    _probe(base, name, path)
    return p


def check_file(path, name: str) -> Path:
    """``path`` as a file that can be written: not a directory, in a directory that exists or can be created."""
    p = Path(path)
    if p.is_dir():
        raise ValueError(f"`{name}` must name a file, got {str(path)!r}, which is a directory")
    base = _existing_ancestor(p.parent)
    if not base.is_dir():
        raise ValueError(
            f"`{name}` must be in a directory that can be created, got {str(path)!r} ({str(base)!r} is a file)"
        )
    _probe(base, name, path)
    return p


def check_files(directory, names: Iterable[str], name: str) -> list[Path]:
    """``directory`` as by :func:`check_dir`, and none of ``names`` in it a directory."""
    d = check_dir(directory, name)
    paths = [d / n for n in names]
    for p in paths:
        if p.is_dir():
            raise ValueError(
                f"`{name}` must be a directory where {p.name} can be written, got {str(directory)!r} "
                f"({str(p)!r} is a directory)"
            )
    return paths


class Stage:
    """Files written under temporary names, all renamed onto their names by :meth:`commit`.

    Use through :func:`staged`.  Directories that had to be created are removed again (when left
    empty) if the stage is discarded.
    """

    def __init__(self) -> None:
        self._pending: list[tuple[Path, Path, IO]] = []
        self._created: list[Path] = []

    def _makedirs(self, directory: Path) -> None:
        missing = []
        while not directory.exists() and directory != directory.parent:
            missing.append(directory)
            directory = directory.parent
        for d in reversed(missing):
            d.mkdir()
            self._created.append(d)

    def open(self, path, mode: str = "w", newline: str | None = None) -> IO:
        """A new temporary file that :meth:`commit` renames onto ``path`` ("w" text UTF-8, or "wb")."""
        final = Path(path)
        self._makedirs(final.parent)
        while True:
            tmp = _temporary_name(final.parent, final.name)
            try:
                fd = _create_exclusive(tmp)
                break
            except FileExistsError:
                continue
        try:
            fh = os.fdopen(fd, mode, **({} if "b" in mode else {"encoding": "utf-8", "newline": newline}))
        except BaseException:
            os.close(fd)
            tmp.unlink(missing_ok=True)
            raise
        self._pending.append((tmp, final, fh))
        return fh

    def write_text(self, path, text: str) -> None:
        with self.open(path) as fh:
            fh.write(text)

    def commit(self) -> None:
        """Rename every complete temporary file onto its name, in the order they were opened."""
        for _, _, fh in self._pending:
            fh.close()
        while self._pending:
            tmp, final, _ = self._pending[0]
            os.replace(tmp, final)
            self._pending.pop(0)
        self._created.clear()

    def discard(self) -> None:
        """Remove every temporary file not yet renamed, and the directories created for them if empty."""
        for tmp, _, fh in self._pending:
            try:
                fh.close()
            except OSError:
                pass  # a full disk fails the final flush too; the file goes anyway
            tmp.unlink(missing_ok=True)
        self._pending.clear()
        for d in reversed(self._created):
            try:
                d.rmdir()
            except OSError:
                pass  # not empty (something else wrote there): leave it
        self._created.clear()


@contextmanager
def staged() -> Iterator[Stage]:
    """A :class:`Stage` committed when the block completes and discarded on any exception (Ctrl-C included)."""
    stage = Stage()
    try:
        yield stage
    except BaseException:
        stage.discard()
        raise
    try:
        stage.commit()
    except BaseException:
        stage.discard()
        raise


@contextmanager
def atomic(path, mode: str = "w", newline: str | None = None) -> Iterator[IO]:
    """One file written under a temporary name and renamed onto ``path`` when the block completes."""
    with staged() as stage:
        with stage.open(path, mode, newline) as fh:
            yield fh
