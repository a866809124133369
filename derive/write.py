"""Writing and drift-checking ``generated/`` (the only module here that touches disk)."""

from __future__ import annotations

from pathlib import Path

from . import catalog
from .emit import emit_module, header, input_hash

ROOT = Path(__file__).resolve().parent.parent
GENERATED = ROOT / "generated"

INIT_DOC = (
    "Generated Numba kernels of polevault (installed as ``polevault.generated``).\n\n"
    "Every module here is written by ``python -m derive``; never edit them by hand.\n"
)


def render() -> dict[str, str]:
    """File name -> full text of every generated file (pure; nothing is written)."""
    files = {}
    for name, (doc, kernels, meta) in catalog.modules().items():
        files[name] = emit_module(doc, kernels, meta)
    digest = input_hash((), "".join(f"{name}\n{files[name]}" for name in sorted(files)))
    # the package hash covers the full text of every module, so it changes with the emitter too
    files["__init__.py"] = header(INIT_DOC, digest) + f"\nINPUT_HASH = {digest!r}\n"
    return files


def write(files: dict[str, str], directory: Path = GENERATED) -> list[str]:
    """Write the files that changed; remove stale Numba caches. Returns the names written."""
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in sorted(files.items()):
        path = directory / name
        if not path.exists() or path.read_text() != text:
            path.write_text(text)
            written.append(name)
    if written:
        clear_numba_caches(directory.parent)
    return written


def check(files: dict[str, str], directory: Path = GENERATED) -> list[str]:
    """Names of files in ``directory`` that differ from ``files`` (or are missing or extra)."""
    bad = []
    for name, text in sorted(files.items()):
        path = directory / name
        if not path.exists():
            bad.append(f"{path}: missing")
        elif path.read_text() != text:
            bad.append(f"{path}: differs from what derive emits")
    for path in sorted(directory.glob("*.py")):
        if path.name not in files:
            bad.append(f"{path}: not emitted by derive")
    return bad


def clear_numba_caches(root: Path) -> int:
    """Delete Numba cache files under the runtime and generated packages.

    Numba keys a cached function on its own file only, so a driver that inlines a regenerated kernel
    would keep stale machine code.  Returns the number of files removed.
    """
    n = 0
    for folder in (root / "generated", root / "polevault"):
        for pattern in ("**/*.nbi", "**/*.nbc"):
            for path in folder.glob(pattern):
                path.unlink(missing_ok=True)
                n += 1
    return n
