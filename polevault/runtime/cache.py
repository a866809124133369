"""Cache policy of polevault's Numba kernels: where they are cached, which cached files are dropped, and
when they compile in memory instead.

Numba caches the functions of one source folder in one cache folder, the first that is writable of
``$NUMBA_CACHE_DIR/<name>_<sha1 of the source folder's path>``, the source folder's ``__pycache__`` and
the user's cache folder (``~/.cache/numba/<name>_<sha1>``).  Each of these belongs to one installation,
so the guard touches only the cache folders of this installation's ``polevault`` and
``polevault.generated`` sources, never another project's or another checkout's:

* stale: each cache folder's records file names the key it was built for (the generated kernels' hash
  and the text of the folder's jitted modules); on a new key its cache files are deleted.  Numba keys a
  cached function on its own file only, so a driver that inlined an old kernel would keep old code.
* damaged: every cache file must match a checksum recorded by the process that wrote it; a damaged or
  unrecorded file is deleted before Numba can load it, and Numba recompiles it (one warning).
* in the way: a folder, or a file that cannot be read, where a cache file, the records file or a cache
  folder of ours belongs is removed (one warning), so the next run is cached again.
* read-only: with no writable cache folder for our sources, or a NUMBA_CACHE_DIR that is not writable,
  our functions compile in memory for this process (one warning) instead of failing or caching elsewhere.

:func:`prepare` runs at ``import polevault`` before any generated module is imported, so before Numba
decorates (and locates a cache for) any of our functions; see ``docs/cache.md``.
"""

from __future__ import annotations

import contextlib
import hashlib
import inspect
import os
import re
import shutil
import sys
import warnings
import zlib
from collections.abc import Iterable
from pathlib import Path

from numba.core import config
from numba.core.caching import (
    FunctionCache,
    IndexDataCacheFile,
    InTreeCacheLocator,
    UserProvidedCacheLocator,
    UserWideCacheLocator,
)
from numba.core.dispatcher import Dispatcher

from . import cache_records as records

#: a decorator that makes a jitted function, at the start of a line
JITTED = re.compile(rb"^[ \t]*@(numba\.)?(n?jit|vectorize|guvectorize|cfunc|stencil)\b", re.M)
#: the stamp of earlier versions, kept in polevault's own __pycache__
LEGACY_STAMP = "generated-kernels.hash"

#: absolute source folder -> its verified cache folder, or None to compile its functions in memory
_FOLDERS: dict[str, Path | None] = {}


class CacheWarning(UserWarning):
    """polevault dropped Numba cache files, or compiles its kernels without a cache."""


class _ChecksumWriter:
    """A binary file that also computes the CRC-32 of what is written to it."""

    def __init__(self, file) -> None:
        self.file, self.crc = file, 0

    def write(self, data: bytes) -> int:
        self.crc = zlib.crc32(data, self.crc)
        return self.file.write(data)


class _RecordingFile(IndexDataCacheFile):
    """Numba's index and data files of one function, recording each file's checksum before the file
    takes its name, so that no reader ever sees an unrecorded version (Numba writes a temporary file and
    renames it)."""

    @contextlib.contextmanager
    def _open_for_write(self, filepath):
        with super()._open_for_write(filepath) as file:
            writer = _ChecksumWriter(file)
            yield writer
            records.add(Path(filepath).parent, Path(filepath).name, writer.crc)


class RecordingCache(FunctionCache):
    """Numba's per-function cache, writing through :class:`_RecordingFile`."""

    def __init__(self, py_func) -> None:
        super().__init__(py_func)
        self._cache_file = _RecordingFile(
            cache_path=self._cache_path,
            filename_base=self._impl.filename_base,
            source_stamp=self._impl.locator.get_source_stamp(),
        )


def prepare(kernels_hash: str, sources: Iterable[Path], self_contained: Iterable[Path] = ()) -> None:
    """Check the cache folders of ``sources`` (the folders of our jitted modules) and choose how their
    functions are cached in this process; warns once (:class:`CacheWarning`) when anything went wrong.

    One key covers the text of every folder of ``sources`` (a function may inline one of another folder),
    except for the ``self_contained`` among them (the generated kernels, which call nothing of ours): each of
    those has a key of its own text."""
    config.reload_config()  # NUMBA_CACHE_DIR as it is now, as Numba reads it when it compiles
    dropped: list[str] = []
    in_memory: list[str] = []
    reasons: list[str] = []
    folders = list(dict.fromkeys(os.path.abspath(source) for source in sources))  # installed: generated is inside
    alone = {os.path.abspath(source) for source in self_contained}
    shared = cache_key(kernels_hash, [Path(source) for source in folders if source not in alone])
    for source in folders:
        try:
            dropped += clear_folders(source)
        except OSError:  # an obstacle we cannot remove: Numba's locators pass over it
            pass
        folder, reason = locate(source)
        if folder is not None:
            try:
                key = cache_key(kernels_hash, [Path(source)]) if source in alone else shared
                dropped += check(folder, key)
            except OSError as exc:
                folder, reason = None, f"cannot repair {folder} ({exc})"
        if folder is None:
            in_memory.append(source)
            if reason not in reasons:
                reasons.append(reason)
        _FOLDERS[source] = folder
    _hook_numba()
    notes = []
    if dropped:
        notes.append(f"removed damaged or unrecorded Numba cache files, to compile again: {'; '.join(dropped)}")
    if in_memory:
        notes.append(
            f"no writable Numba cache folder for {', '.join(in_memory)} ({'; '.join(reasons)}): "
            "compiling in memory for this run; set NUMBA_CACHE_DIR to a writable folder to keep "
            "the compiled kernels"
        )
    if notes:
        _warn("polevault: " + ". ".join(notes))


def _warn(text: str) -> None:
    """Warn once (:class:`CacheWarning`) in one line: ``polevault: warning: ...`` under the ``polevault``
    command (whose own one-line warnings start only after this import), else Python's
    ``file:line: category: message`` without a source line (the place is the cache, not a line of code)."""
    from .environment import started_as_command

    with warnings.catch_warnings():
        if started_as_command():
            warnings.showwarning = lambda message, *_, **__: print(
                f"polevault: warning: {text.removeprefix('polevault: ')}", file=sys.stderr
            )
        warnings.warn_explicit(text, CacheWarning, filename="polevault", lineno=0, module=__name__)


def _remove(path: Path) -> bool:
    """Remove whatever is at ``path`` (a folder with its contents); False when there was nothing."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
        return True
    try:
        path.unlink()
    except FileNotFoundError:
        return False
    return True


def clear_folders(source: str) -> list[str]:
    """Remove anything but a folder where Numba would keep the cache folder of ``source`` (NUMBA_CACHE_DIR's
    subfolder, the source folder's ``__pycache__``, the user cache folder's subfolder): Numba would pass
    over that place, and compile in memory where NUMBA_CACHE_DIR asked for it.  Returns what was removed."""
    probe, file = _probe_function(Path(source) / "__init__.py"), str(Path(source) / "__init__.py")
    locators: list[type[InTreeCacheLocator | UserWideCacheLocator | UserProvidedCacheLocator]]
    locators = [InTreeCacheLocator, UserWideCacheLocator]
    if config.CACHE_DIR:  # type: ignore[attr-defined]  # numba's config sets its settings at run time
        locators.append(UserProvidedCacheLocator)
    removed = []
    for locator in locators:
        path = Path(locator(probe, file).get_cache_path())
        if os.path.lexists(path) and not path.is_dir() and _remove(path):
            removed.append(f"{path} (not a folder)")
    return removed


def locate(source: str) -> tuple[Path | None, str]:
    """The cache folder Numba would use for functions defined in ``source``, or None and why there is none.

    Numba's own locator chain decides (it creates the folder and checks that it can write there); a
    NUMBA_CACHE_DIR that Numba had to pass over counts as none, since caching elsewhere was not asked for.
    """
    probe = _probe_function(Path(source) / "__init__.py")
    try:
        folder = Path(os.path.abspath(FunctionCache(probe).cache_path))
    except RuntimeError:
        wanted = config.CACHE_DIR  # type: ignore[attr-defined]  # numba's config sets its settings at run time
        tried = f"NUMBA_CACHE_DIR={wanted}, " if wanted else ""
        return None, f"{tried}its __pycache__ and the user cache folder are not writable"
    wanted = config.CACHE_DIR  # type: ignore[attr-defined]  # numba's config sets its settings at run time
    if wanted and not folder.is_relative_to(os.path.abspath(wanted)):
        return None, f"NUMBA_CACHE_DIR={wanted} is not writable"
    return folder, ""


def _probe_function(file: Path):
    """A function that Numba would take as defined in ``file`` (which must exist)."""
    namespace: dict = {}
    exec(compile("def probe():\n    pass\n", str(file), "exec"), namespace)
    return namespace["probe"]


def cache_key(kernels_hash: str, sources: Iterable[Path]) -> str:
    """The generated kernels' hash and the text of every module with jitted functions in any of ``sources``
    (one key for all of them): a change to any may change machine code that Numba inlined into a cached
    function of another file, in another folder."""
    digest = hashlib.sha256(kernels_hash.encode())
    for path in sorted(jitted_modules(sources)):
        digest.update(f"{path.parent.name}/{path.name}".encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def jitted_modules(sources: Iterable[Path]) -> list[Path]:
    """The modules of the folders ``sources`` (not their subfolders) that define jitted functions."""
    return [
        path for source in sources for path in sorted(Path(source).glob("*.py")) if JITTED.search(path.read_bytes())
    ]


def jitted_folders(root: Path) -> list[Path]:
    """``root`` and its package folders, those holding a module with jitted functions."""
    folders = [root, *sorted(p for p in root.iterdir() if (p / "__init__.py").is_file())]
    return [folder for folder in folders if jitted_modules([folder])]


def check(folder: Path, key: str) -> list[str]:
    """Delete the cache files in ``folder`` that are stale, damaged or unrecorded; returns what to report
    (stale files, and files dropped because the records are missing, are dropped in silence)."""
    _remove(folder / LEGACY_STAMP)
    # a folder, a link or anything else but a readable file where Numba writes a cache file is in the way
    files: list[Path] = []
    in_the_way: list[Path] = []
    for path in records.cache_files(folder):
        (files if path.is_file() and not path.is_symlink() else in_the_way).append(path)
    # checksums before records: a file written meanwhile was recorded before it took its name
    sums: dict[Path, int | None] = {}
    for path in files:
        try:
            sums[path] = records.checksum(path)
        except FileNotFoundError:  # removed meanwhile (another process's check)
            files.remove(path)
        except OSError:  # unreadable: damaged
            sums[path] = None
    for path in in_the_way:
        _remove(path)
    reported = [f"{path} (not a file)" for path in in_the_way]
    found = records.read(folder)
    if found.key != key:
        for path in files:
            path.unlink(missing_ok=True)
        records.rewrite(folder, key, {})
        if not found.readable:
            reported.append(
                f"{folder / records.NAME} (unreadable; replaced, with the {len(files)} cache file(s) it vouched for)"
            )
        return reported
    bad = [path for path, crc in sums.items() if crc is None or crc not in found.sums.get(path.name, ())]
    for path in bad:
        path.unlink(missing_ok=True)
    if found.lines > 2 * len(files) + 64:  # drop the lines of superseded versions
        records.rewrite(
            folder, key, {path.name: crc for path, crc in sums.items() if crc is not None and path not in bad}
        )
    return reported + [str(path) for path in bad]


def _hook_numba() -> None:
    """Make Numba cache our functions through :class:`RecordingCache`, or not at all where we compile in
    memory; functions of other packages keep Numba's own caching."""
    if getattr(Dispatcher.enable_caching, "polevault", False):
        return
    numba_enable_caching = Dispatcher.enable_caching

    def enable_caching(self) -> None:
        source = os.path.dirname(os.path.abspath(inspect.getfile(self.py_func)))
        if source not in _FOLDERS:
            numba_enable_caching(self)
        elif _FOLDERS[source] is not None:
            self._cache = RecordingCache(self.py_func)
        # else: keep the NullCache every dispatcher starts with, i.e. compile in memory

    enable_caching.polevault = True  # type: ignore[attr-defined]  # marks the hook: installed once
    Dispatcher.enable_caching = enable_caching  # type: ignore[method-assign]  # Numba's, wrapped
