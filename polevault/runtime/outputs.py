"""Output paths: checked before any computation starts, written atomically when it ends.

A run that can only fail at its output should fail at once, not after minutes of computing; and an
output file is either complete or absent (and a previous version intact): each is written under a
temporary name in its own directory and renamed onto its name (``os.replace``) once complete, also
when the run is interrupted (Ctrl-C) or fails half-way.
"""

from __future__ import annotations

import os
import secrets
import stat
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO


def _existing_ancestor(path: Path) -> Path:
    """``path`` itself or its nearest ancestor that exists (the directory ``mkdir -p`` would start from)."""
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def _kind(path: Path) -> str | None:
    """What ``path`` is when it exists and is not a regular file ("a directory", "a character device", ...),
    else None (a regular file, a symbolic link to one, or nothing there)."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return None  # nothing there (or a dangling link): the rename creates a regular file
    for test, kind in (
        (stat.S_ISREG, None),
        (stat.S_ISDIR, "a directory"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISFIFO, "a FIFO (named pipe)"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return kind
    return "not a regular file"


def check_regular(path, name: str) -> Path:
    """``path`` unless something other than a regular file is there: the rename that completes a write
    would replace a device node, a FIFO or a socket with a regular file (as root, deleting /dev/null)."""
    p = Path(path)
    text = os.fspath(path)
    # Path() drops a trailing separator: "out/" (a directory, maybe not made yet) would become a file "out"
    if isinstance(text, str) and text.endswith(tuple(sep for sep in (os.sep, os.altsep) if sep)):
        raise ValueError(f"`{name}` must name a file, got {str(path)!r}, which names a directory")
    kind = _kind(p)
    if kind == "a directory":
        raise ValueError(f"`{name}` must name a file, got {str(path)!r}, which is a directory")
    if kind is not None:
        raise ValueError(f"`{name}` must name a regular file or a new one, got {str(path)!r}, which is {kind}")
    return p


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
        kind = _kind(p) or "a file"
        raise ValueError(f"`{name}` must be a directory, got {str(path)!r}, which is {kind}")
    base = _existing_ancestor(p)
    if not base.is_dir():
        raise ValueError(
            f"`{name}` must be a directory that can be created, got {str(path)!r} ({str(base)!r} is a file)"
        )
    _probe(base, name, path)
    return p


def check_file(path, name: str) -> Path:
    """``path`` as a file that can be written: a regular file or nothing yet (not a directory, a device, a FIFO
    or a socket), in a directory that exists or can be created."""
    p = check_regular(path, name)
    base = _existing_ancestor(p.parent)
    if not base.is_dir():
        raise ValueError(
            f"`{name}` must be in a directory that can be created, got {str(path)!r} ({str(base)!r} is a file)"
        )
    _probe(base, name, path)
    return p


def check_files(directory, names: Iterable[str], name: str) -> list[Path]:
    """``directory`` as by :func:`check_dir`, and each of ``names`` in it a regular file or nothing yet."""
    d = check_dir(directory, name)
    paths = [d / n for n in names]
    for p in paths:
        kind = _kind(p)
        if kind is not None:
            raise ValueError(
                f"`{name}` must be a directory where {p.name} can be written, got {str(directory)!r} "
                f"({str(p)!r} is {kind})"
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

    def open(self, path, mode: str = "w", newline: str | None = None, *, name: str = "path") -> IO:
        """A new temporary file that :meth:`commit` renames onto ``path`` ("w" text UTF-8, or "wb").

        ``path`` must be a regular file or nothing yet (``ValueError`` naming ``name`` otherwise): the
        rename would replace a device node, a FIFO or a socket.  An ``OSError`` names ``path``, not the
        temporary file.
        """
        final = check_regular(path, name)
        try:
            self._makedirs(final.parent)
            while True:
                tmp = _temporary_name(final.parent, final.name)
                try:
                    fd = _create_exclusive(tmp)
                    break
                except FileExistsError:
                    continue
        except OSError as err:
            raise _naming(err, final) from None
        try:
            fh = os.fdopen(fd, mode) if "b" in mode else os.fdopen(fd, mode, encoding="utf-8", newline=newline)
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
        for _, final, fh in self._pending:
            try:
                fh.close()
            except OSError as err:  # the last flush: a full disk
                raise _naming(err, final) from None
        while self._pending:
            tmp, final, _ = self._pending[0]
            check_regular(final, "path")  # not replaced by a device or a FIFO since it was opened
            try:
                os.replace(tmp, final)
            except OSError as err:
                raise _naming(err, final) from None
            self._pending.pop(0)
        self._created.clear()

    def named(self, err: OSError) -> OSError:
        """``err`` naming the file given instead of its temporary file, if it names one of this stage's."""
        for tmp, final, _ in self._pending:
            if err.filename in (tmp, str(tmp)):
                return _naming(err, final)
        return err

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


def _naming(err: OSError, path: Path) -> OSError:
    """An OSError of the same kind (errno) as ``err`` naming ``path``."""
    if err.errno is None:
        return OSError(f"cannot write {str(path)!r}: {err}")
    return OSError(err.errno, err.strerror, str(path))


@contextmanager
def staged() -> Iterator[Stage]:
    """A :class:`Stage` committed when the block completes and discarded on any exception (Ctrl-C included)."""
    stage = Stage()
    try:
        yield stage
    except OSError as err:
        named = stage.named(err)
        stage.discard()
        if named is err:
            raise
        raise named from None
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
    final = Path(path)
    try:
        with staged() as stage:
            with stage.open(path, mode, newline) as fh:
                yield fh
    except OSError as err:
        if err.filename is not None:
            raise
        raise _naming(err, final) from None  # a write's error (a full disk) names no file
