"""The Numba cache guard: a matching cache is reused untouched, a stale one is dropped for this installation
only, a damaged one is dropped with one warning, and a read-only environment compiles in memory.

Every test runs polevault in subprocesses against a private ``NUMBA_CACHE_DIR`` (or a private copy of the
package), so the working tree's own caches are never touched.  Read-only folders are simulated with file
modes; as root (whom modes do not stop) the subprocess runs as ``nobody`` through ``setpriv``.
"""

from __future__ import annotations

import hashlib
import json
import os
import pwd
import shutil
import stat
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from polevault.runtime.cache import JITTED

ROOT = Path(__file__).resolve().parents[1]
NUMBA_FILES = (".nbi", ".nbc")
IGNORED = shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc", "*.pyc")

#: one generated kernel and one runtime kernel, each checked against a closed form, with their cache use
PROBE = """
import json, warnings
import numpy as np
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    import polevault
    from polevault.model import kernels
    from polevault.uncertainty import moments
    out = np.empty(4)
    kernels.rhs(np.array([0.9, 0.1, 0.5, 0.2]), np.array([0.1, 0.432, 0.5]), out)
    mean, m2 = np.array([1.0, -2.0]), np.array([0.5, 0.0])
    n = moments.merge(2, mean, m2, 3, np.array([4.0, 1.0]), np.array([2.0, 6.0]))
hits = {name: sum(f.stats.cache_hits.values()) for name, f in (("rhs", kernels.rhs), ("merge", moments.merge))}
print(json.dumps({"rhs": out.tolist(), "merge": [n, mean.tolist(), m2.tolist()], "hits": hits,
                  "file": polevault.__file__,
                  "warnings": [f"{w.category.__name__}: {w.message}" for w in caught]}))
"""


def expected_rhs() -> list[float]:
    """The polar right-hand side at the probe's point, written out by hand."""
    r, rd, th, thd, eps = 0.9, 0.1, 0.5, 0.2, 0.1
    return [rd, r * thd**2 + 1 - r - eps * np.sin(th), thd, -2 * rd * thd / r - eps * np.cos(th) / r]


def expected_merge() -> list:
    """Count, mean and M2 of the union of two groups with the probe's moments, from pooled sums."""
    na, nb = 2, 3
    mean_a, m2_a = np.array([1.0, -2.0]), np.array([0.5, 0.0])
    mean_b, m2_b = np.array([4.0, 1.0]), np.array([2.0, 6.0])
    n = na + nb
    mean = (na * mean_a + nb * mean_b) / n
    sum_sq = m2_a + na * mean_a**2 + m2_b + nb * mean_b**2
    return [n, mean, sum_sq - n * mean**2]


def check_results(info: dict) -> None:
    """The probe's kernels gave the closed-form values."""
    assert info["rhs"] == pytest.approx(expected_rhs(), rel=1e-14, abs=1e-15)
    n, mean, m2 = expected_merge()
    assert info["merge"][0] == n
    assert info["merge"][1] == pytest.approx(mean, rel=1e-14)
    assert info["merge"][2] == pytest.approx(m2, rel=1e-12)


def cache_warnings(info: dict) -> list[str]:
    """The warnings of a probe run that are about the cache."""
    return [w for w in info["warnings"] if "cache" in w.lower()]


def probe(env: dict[str, str], cwd: Path, user: list[str] | None = None, pythonpath: Path | None = None) -> dict:
    """Run :data:`PROBE` in a fresh interpreter; it must succeed and print one JSON line."""
    full = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "PYTHONPATH", "XDG_"))}
    full.update(env, PYTHONDONTWRITEBYTECODE="1")
    if pythonpath is not None:
        full["PYTHONPATH"] = str(pythonpath)
    proc = subprocess.run(
        [*(user or []), sys.executable, "-c", PROBE], cwd=cwd, env=full, capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, f"exit {proc.returncode}:\n{proc.stdout}\n{proc.stderr[-3000:]}"
    info = json.loads(proc.stdout.strip().splitlines()[-1])
    if pythonpath is not None:
        assert Path(info["file"]).is_relative_to(pythonpath), info["file"]
    check_results(info)
    return info


def numba_files(folder: Path) -> dict[Path, tuple[int, int]]:
    """Every Numba cache file below ``folder`` -> (inode, mtime in ns)."""
    return {p: (p.stat().st_ino, p.stat().st_mtime_ns) for p in folder.rglob("*") if p.suffix in NUMBA_FILES}


def cache_folder(cache_dir: Path, source: Path) -> Path:
    """The folder Numba uses under NUMBA_CACHE_DIR for functions defined in ``source`` (its documented rule:
    the source folder's name and the SHA-1 of its full path)."""
    return cache_dir / f"{source.name}_{hashlib.sha1(str(source).encode()).hexdigest()}"


def install_copy(dest: Path, input_hash: str | None = None) -> Path:
    """Lay polevault out in ``dest`` as an installation does (polevault/ with polevault/generated/)."""
    shutil.copytree(ROOT / "polevault", dest / "polevault", ignore=IGNORED)
    shutil.copytree(ROOT / "generated", dest / "polevault" / "generated", ignore=IGNORED)
    if input_hash is not None:  # what a regeneration does to the kernels' package hash
        init = dest / "polevault" / "generated" / "__init__.py"
        text = init.read_text()
        old = text.split("INPUT_HASH = '")[1].split("'")[0]
        init.write_text(text.replace(old, input_hash))
    return dest


@pytest.fixture
def shared_tmp() -> Iterator[Path]:
    """A temporary folder that another user can enter (pytest's tmp_path is private to its owner)."""
    path = Path(tempfile.mkdtemp(prefix="polevault-cache-test-"))
    path.chmod(0o755)
    yield path
    for sub in [path, *path.rglob("*")]:
        if sub.is_dir() and not sub.is_symlink():
            sub.chmod(sub.stat().st_mode | stat.S_IRWXU)
    shutil.rmtree(path, ignore_errors=True)


def unprivileged() -> list[str]:
    """A command prefix that runs a program as a user whom file modes restrict."""
    if os.geteuid() != 0:
        return []
    try:
        nobody = pwd.getpwnam("nobody")
    except KeyError:
        pytest.skip("running as root, and there is no `nobody` user to drop to")
    if shutil.which("setpriv") is None:
        pytest.skip("running as root, and setpriv (to drop to `nobody`) is not installed")
    prefix = ["setpriv", f"--reuid={nobody.pw_uid}", f"--regid={nobody.pw_gid}", "--clear-groups"]
    check = subprocess.run(
        [*prefix, sys.executable, "-c", "import numba, numpy"], cwd="/", capture_output=True, text=True, timeout=120
    )
    if check.returncode != 0:
        pytest.skip(f"running as root, and `nobody` cannot run this interpreter: {check.stderr.strip()[-200:]}")
    return prefix


def read_only(*folders: Path) -> None:
    """Take write permission away from everyone on ``folders`` and everything below (reading stays)."""
    for folder in folders:
        for path in [folder, *folder.rglob("*")]:
            path.chmod(0o555 if path.is_dir() else 0o444)


def writable_by_all(*folders: Path) -> None:
    """Let everyone write on ``folders`` (created if missing) and everything below."""
    for folder in folders:
        folder.mkdir(parents=True, exist_ok=True)
        for path in [folder, *folder.rglob("*")]:
            path.chmod(0o777 if path.is_dir() else 0o666)


# --- a matching cache ----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def primed(tmp_path_factory) -> Path:
    """A private NUMBA_CACHE_DIR filled by one run of the probe on the working tree."""
    cache = tmp_path_factory.mktemp("primed")
    info = probe({"NUMBA_CACHE_DIR": str(cache)}, cwd=cache)
    assert cache_warnings(info) == []
    return cache


def test_matching_cache_is_loaded_and_left_untouched(primed, tmp_path):
    """A second run with the same kernels loads both kernels from the cache, deletes and rewrites nothing
    and says nothing."""
    cache = tmp_path / "cache"
    shutil.copytree(primed, cache)
    before = numba_files(cache)
    assert any(p.parent.name.startswith("generated_") for p in before)
    assert any(p.parent.name.startswith("uncertainty_") for p in before)  # moments.merge's folder
    info = probe({"NUMBA_CACHE_DIR": str(cache)}, cwd=tmp_path)
    assert info["hits"] == {"rhs": 1, "merge": 1}
    assert cache_warnings(info) == []
    assert numba_files(cache) == before


def test_every_jitted_function_caches_through_the_guard(tmp_path):
    """Whichever runtime module is imported first, the guard has chosen the cache folders before Numba
    decorates any of polevault's functions: each one caches through the recording cache (a function cached
    past the guard would write files the next run has to drop as unrecorded)."""
    modules = sorted(
        ".".join(p.relative_to(ROOT / "polevault").with_suffix("").parts)
        for p in (ROOT / "polevault").rglob("*.py")
        if JITTED.search(p.read_bytes())  # the modules that define jitted functions
    )
    code = """
import importlib, json, sys
from numba.core.dispatcher import Dispatcher
importlib.import_module("polevault." + sys.argv[1])
from polevault.runtime import cache as _cache
seen = {}
for name, module in list(sys.modules.items()):
    if name.startswith("polevault"):
        for attr, value in vars(module).items():
            if isinstance(value, Dispatcher) and value.py_func.__module__.startswith("polevault"):
                seen[f"{value.py_func.__module__}.{attr}"] = type(value._cache).__name__
print(json.dumps(seen))
"""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "PYTHONPATH"))}
    env.update(NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    procs = {
        module: subprocess.Popen(
            [sys.executable, "-c", code, module],
            cwd=tmp_path,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for module in modules
    }
    for module, proc in procs.items():
        out, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err[-2000:]
        seen = json.loads(out.strip().splitlines()[-1])
        assert seen, f"importing polevault.{module} defined no jitted function"
        wrong = {name: kind for name, kind in seen.items() if kind != "RecordingCache"}
        assert not wrong, f"after importing polevault.{module} first: {wrong}"


# --- damaged files -------------------------------------------------------------------------------------
def _truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def _garble(path: Path) -> None:
    data = bytearray(path.read_bytes())
    start = min(40, len(data) // 2)  # past the pickled Numba version, so Numba unpickles the rest
    data[start:] = bytes((b * 7 + 13) % 256 for b in data[start:])
    path.write_bytes(bytes(data))


def _zero4(path: Path) -> None:
    data = bytearray(path.read_bytes())
    middle = len(data) // 2
    data[middle : middle + 4] = bytes(4)
    path.write_bytes(bytes(data))


def _binary(path: Path) -> None:
    path.write_bytes(bytes(range(256)) * 4)


DAMAGE = {
    "truncated index": ("polar.rhs-*.nbi", _truncate),
    "garbled index": ("polar.rhs-*.nbi", _garble),
    "zeroed bytes in data": ("polar.rhs-*.nbc", _zero4),
    "garbled runtime data": ("moments.merge-*.nbc", _garble),
}


@pytest.mark.parametrize("case", sorted(DAMAGE))
def test_damaged_cache_file_is_dropped_with_one_warning(primed, tmp_path, case):
    """A damaged cache file is found before Numba loads it: the run gives the right numbers, warns once
    naming the file, and the next run uses a repaired cache in silence."""
    cache = tmp_path / "cache"
    shutil.copytree(primed, cache)
    pattern, damage = DAMAGE[case]
    victims = sorted(cache.rglob(pattern))
    assert len(victims) >= 1, sorted(p.name for p in cache.rglob("*"))
    for victim in victims:
        damage(victim)
    info = probe({"NUMBA_CACHE_DIR": str(cache)}, cwd=tmp_path)
    warned = cache_warnings(info)
    assert len(warned) == 1, info["warnings"]
    assert all(victim.name in warned[0] for victim in victims), warned
    again = probe({"NUMBA_CACHE_DIR": str(cache)}, cwd=tmp_path)
    assert cache_warnings(again) == []
    assert again["hits"] == {"rhs": 1, "merge": 1}


def test_unreadable_bookkeeping_file_drops_the_cache_with_one_warning(primed, tmp_path):
    """Binary garbage in the guard's own files (everything in the cache folder that is not Numba's) costs a
    recompile and one warning, never an exception at import."""
    cache = tmp_path / "cache"
    shutil.copytree(primed, cache)
    ours = [p for p in cache.rglob("*") if p.is_file() and p.suffix not in NUMBA_FILES]
    assert ours, "the guard keeps no file in the cache folder"
    for path in ours:
        _binary(path)
    info = probe({"NUMBA_CACHE_DIR": str(cache)}, cwd=tmp_path)
    assert len(cache_warnings(info)) == 1, info["warnings"]
    again = probe({"NUMBA_CACHE_DIR": str(cache)}, cwd=tmp_path)
    assert cache_warnings(again) == []
    assert again["hits"] == {"rhs": 1, "merge": 1}


def _folder_for(path: Path) -> None:
    """A folder (with a file in it) in place of ``path``."""
    _remove(path)
    (path / "inside").mkdir(parents=True)
    (path / "inside" / "file").write_text("x")


def _dangling_link(path: Path) -> None:
    _remove(path)
    path.symlink_to(path.parent / "nowhere")


def _file_for(path: Path) -> None:
    _remove(path)
    path.write_text("a file where a folder belongs")


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink()


#: what is put in the way -> (the place, relative to the primed NUMBA_CACHE_DIR, and how)
IN_THE_WAY = {
    "index is a folder": ("generated_*/polar.rhs-*.nbi", _folder_for),
    "data is a folder": ("uncertainty_*/moments.merge-*.nbc", _folder_for),
    "index is a dangling link": ("generated_*/polar.rhs-*.nbi", _dangling_link),
    "records file is a folder": ("generated_*/polevault-cache.sums", _folder_for),
    "runtime records file is a folder": ("uncertainty_*/polevault-cache.sums", _folder_for),
    "cache folder is a file": ("generated_*", _file_for),
}


@pytest.mark.parametrize("case", sorted(IN_THE_WAY))
def test_something_in_the_way_of_a_cache_file_is_removed_and_the_next_run_is_cached(primed, tmp_path, case):
    """A folder, a link or a file where one of our cache files, records files or cache folders belongs is
    removed with one warning naming it; the run computes the right numbers and the next run loads both
    kernels from the cache in silence (they compiled in memory on every run, with a warning each time)."""
    cache = tmp_path / "cache"
    shutil.copytree(primed, cache, symlinks=True)
    pattern, obstruct = IN_THE_WAY[case]
    (victim,) = cache.glob(pattern)
    obstruct(victim)
    info = probe({"NUMBA_CACHE_DIR": str(cache)}, cwd=tmp_path)
    warned = cache_warnings(info)
    assert len(warned) == 1 and victim.name in warned[0] and "memory" not in warned[0], info["warnings"]
    again = probe({"NUMBA_CACHE_DIR": str(cache)}, cwd=tmp_path)
    assert cache_warnings(again) == []
    assert again["hits"] == {"rhs": 1, "merge": 1}


def test_the_command_warns_of_a_repair_in_one_line(primed, tmp_path):
    """Under the command, the repair's warning is one ``polevault: warning:`` line (Python's warning format
    printed the file, the line number and the source line of the import); in a library run (at the first use
    of the kernels: ``import polevault`` alone loads none) it is one line as well (no source line), and it
    comes once."""
    cache = tmp_path / "cache"
    shutil.copytree(primed, cache)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "PYTHONPATH"))}
    env["NUMBA_CACHE_DIR"] = str(cache)
    runs = {
        "command": [sys.executable, "-m", "polevault", "--help"],
        "library": [sys.executable, "-c", "import polevault; polevault.kernels"],  # the kernels' first use
    }
    for kind, cmd in runs.items():
        _folder_for(next(cache.glob("generated_*/polevault-cache.sums")))
        done = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr
        lines = done.stderr.splitlines()
        assert len(lines) == 1 and "polevault-cache.sums" in lines[0], (kind, done.stderr)
        start = (
            "polevault: warning: removed " if kind == "command" else "polevault:0: CacheWarning: polevault: removed "
        )
        assert lines[0].startswith(start), (kind, lines)


def test_processes_compiling_at_once_leave_a_cache_that_passes_the_check(tmp_path):
    """Processes that start together on an empty cache (as a parallel warm-up does) each record what they
    write, so the next run finds nothing to drop and loads everything."""
    cache = tmp_path / "cache"
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "PYTHONPATH"))}
    env.update(NUMBA_CACHE_DIR=str(cache))
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", PROBE],
            cwd=tmp_path,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for _ in range(3)
    ]
    for proc in procs:
        out, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err[-2000:]
        check_results(json.loads(out.strip().splitlines()[-1]))
    info = probe({"NUMBA_CACHE_DIR": str(cache)}, cwd=tmp_path)
    assert cache_warnings(info) == []
    assert info["hits"] == {"rhs": 1, "merge": 1}


# --- a shared NUMBA_CACHE_DIR --------------------------------------------------------------------------
def test_checkouts_of_different_versions_sharing_a_cache_dir_keep_their_caches(tmp_path):
    """Two installations with different kernels and a third project share one NUMBA_CACHE_DIR: running
    one never deletes the other's files (nor files of folders it does not own), and each reuses its own."""
    cache = tmp_path / "cache"
    a = install_copy(tmp_path / "a")
    b = install_copy(tmp_path / "b", input_hash="0" * 64)
    foreign = [
        cache / "otherproject_0123" / "f-1.py311.nbi",
        cache_folder(cache, tmp_path / "elsewhere" / "polevault") / "rk4.step-1.py311.nbi",
        cache_folder(cache, tmp_path / "elsewhere" / "generated") / "polar.rhs-1.py311.1.nbc",
    ]
    for path in foreign:
        path.parent.mkdir(parents=True)
        path.write_bytes(b"another project's cache")

    env = {"NUMBA_CACHE_DIR": str(cache)}
    probe(env, cwd=tmp_path, pythonpath=a)
    files_a = {p: v for p, v in numba_files(cache).items() if p not in foreign}
    assert files_a
    info_b = probe(env, cwd=tmp_path, pythonpath=b)
    assert cache_warnings(info_b) == []
    assert all(p.exists() for p in foreign)
    assert {p: v for p, v in numba_files(cache).items() if p in files_a} == files_a, "b's run rewrote a's cache"
    info_a = probe(env, cwd=tmp_path, pythonpath=a)
    assert info_a["hits"] == {"rhs": 1, "merge": 1}
    assert cache_warnings(info_a) == []
    assert all(p.read_bytes() == b"another project's cache" for p in foreign)


def test_new_kernels_or_runtime_code_drop_this_installations_runtime_cache(tmp_path):
    """Numba keys a cached function on its own file, so a driver that inlined a kernel or a function of
    another runtime module would keep old machine code: a regeneration (a new kernels hash) or a change to
    a runtime module with jitted code drops the runtime's cache in silence, while a change to a module
    without jitted code (the CLI) keeps it."""
    cache = tmp_path / "cache"
    site = install_copy(tmp_path / "site")
    env = {"NUMBA_CACHE_DIR": str(cache)}
    probe(env, cwd=tmp_path, pythonpath=site)
    assert numba_files(cache_folder(cache, site / "polevault" / "uncertainty"))  # moments.merge's folder
    with open(site / "polevault" / "cli" / "__init__.py", "a") as f:
        f.write("\n# a change without jitted code\n")
    assert probe(env, cwd=tmp_path, pythonpath=site)["hits"] == {"rhs": 1, "merge": 1}

    install_copy(tmp_path / "regenerated", input_hash="f" * 64)
    shutil.copy2(
        tmp_path / "regenerated" / "polevault" / "generated" / "__init__.py",
        site / "polevault" / "generated" / "__init__.py",
    )
    info = probe(env, cwd=tmp_path, pythonpath=site)
    assert info["hits"]["merge"] == 0
    assert cache_warnings(info) == []

    # a jitted module of another folder (model/) than the kernel that may inline it (uncertainty/moments)
    with open(site / "polevault" / "model" / "rk4.py", "a") as f:
        f.write("\n# a change in a module with jitted code\n")
    info = probe(env, cwd=tmp_path, pythonpath=site)
    assert info["hits"] == {"rhs": 1, "merge": 0}
    assert cache_warnings(info) == []


# --- read-only environments ----------------------------------------------------------------------------
def test_read_only_install_cache_dir_and_home_compile_in_memory(shared_tmp):
    """With the installation, NUMBA_CACHE_DIR and HOME all read-only, polevault imports and computes,
    warns once that it compiles in memory, and writes no cache file anywhere."""
    user = unprivileged()
    site, cache, home = install_copy(shared_tmp / "site"), shared_tmp / "cache", shared_tmp / "home"
    cache.mkdir()
    home.mkdir()
    read_only(site, cache, home)
    info = probe({"NUMBA_CACHE_DIR": str(cache), "HOME": str(home)}, cwd=shared_tmp, user=user, pythonpath=site)
    warned = cache_warnings(info)
    assert len(warned) == 1 and "memory" in warned[0], info["warnings"]
    assert numba_files(shared_tmp) == {}


def test_read_only_cache_dir_compiles_in_memory_instead_of_writing_into_the_install(shared_tmp):
    """With only NUMBA_CACHE_DIR read-only, polevault warns once naming it and compiles in memory; it does not
    silently cache into the installation's folders instead."""
    user = unprivileged()
    site, cache, home = install_copy(shared_tmp / "site"), shared_tmp / "cache", shared_tmp / "home"
    writable_by_all(site, home)
    cache.mkdir()
    read_only(cache)
    info = probe({"NUMBA_CACHE_DIR": str(cache), "HOME": str(home)}, cwd=shared_tmp, user=user, pythonpath=site)
    warned = cache_warnings(info)
    assert len(warned) == 1 and str(cache) in warned[0] and "memory" in warned[0], info["warnings"]
    assert numba_files(shared_tmp) == {}


def test_read_only_install_caches_in_the_user_cache_folder(shared_tmp):
    """A read-only installation without NUMBA_CACHE_DIR caches in the user's cache folder (Numba's own
    fallback) and reuses it in silence."""
    user = unprivileged()
    site, home = install_copy(shared_tmp / "site"), shared_tmp / "home"
    read_only(site)
    writable_by_all(home)
    env = {"HOME": str(home)}
    first = probe(env, cwd=shared_tmp, user=user, pythonpath=site)
    assert cache_warnings(first) == []
    assert numba_files(home) and not numba_files(site)
    second = probe(env, cwd=shared_tmp, user=user, pythonpath=site)
    assert second["hits"] == {"rhs": 1, "merge": 1}
    assert cache_warnings(second) == []


# --- the records file ----------------------------------------------------------------------------------
def test_records_file_round_trip_and_garbage(tmp_path):
    """Records written and appended read back (every recorded version of a file is accepted); an absent
    file is empty, garbage of any kind is unreadable, and appending never creates a headerless file."""
    import zlib

    from polevault.runtime import cache_records as records

    assert records.read(tmp_path) == records.Records(None)
    records.add(tmp_path, "f-1.py311.nbi", 1)
    assert not (tmp_path / records.NAME).exists()

    records.rewrite(tmp_path, "k" * 64, {"f-1.py311.nbi": 0xDEADBEEF})
    records.add(tmp_path, "f-1.py311.nbi", 7)
    records.add(tmp_path, "f-1.py311.1.nbc", zlib.crc32(b"data"))
    found = records.read(tmp_path)
    assert found.readable and found.key == "k" * 64 and found.lines == 4
    assert found.sums == {"f-1.py311.nbi": {0xDEADBEEF, 7}, "f-1.py311.1.nbc": {zlib.crc32(b"data")}}

    header = f"{records.HEADER} {'k' * 64}\n".encode()
    for garbage in (
        bytes(range(256)),
        b"",
        b"polevault-cache-sums 2 key\n",
        header + b"zz f.nbi\n",
        header + b"0000000f\n",
        header + "0000000f f\u00e9.nbi\n".encode(),
    ):
        (tmp_path / records.NAME).write_bytes(garbage)
        assert records.read(tmp_path) == records.Records(None, readable=False), garbage
