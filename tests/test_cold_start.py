"""Cold start: how a cold ensemble run splits its compilation between the process and its forked child.

Each check runs a fresh subprocess on an empty ``NUMBA_CACHE_DIR`` (nothing cached by the test process
or an earlier run can hide a problem).  A dispatcher counts one cache miss per signature compiled in its
own process; what the forked child compiled shows only in the cache folder.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

#: the callees of the block kernel that the parent compiles while the child compiles the block kernel
RELEASE_PATH = ("radial_lifted", "step_lifted", "release_cartesian", "flight_cartesian")

#: one cold ensemble run, reporting what the checks below need (one cold compile for all of them)
_SPLIT = """
import json, os, sys
forks, loaded = [], []
os.register_at_fork(before=lambda: forks.append(1))
os.register_at_fork(before=lambda: loaded.append("numba.cpython.mathimpl" in sys.modules))
if sys.argv[1] == "parallel":  # a Numba thread pool runs before (native threads a forked child would not have)
    import numba, numpy as np
    @numba.njit(parallel=True)
    def total(a):
        s = 0.0
        for i in numba.prange(a.shape[0]):
            s += a[i]
        return s
    total(np.ones(1000))
from numba.core.caching import NullCache
import polevault as pv
from polevault.model import kernels
from polevault.uncertainty import ensemble as samples
if sys.argv[1] == "nocache":  # as when the functions compile in memory (a read-only cache folder)
    samples.reduce_blocks._cache = NullCache()
if sys.argv[1] == "collocation":
    m = pv.collocation(0.05, q=2, vartheta0=0.432, t=[0.0, 1.0, 2.0])
else:
    m = pv.monte_carlo(0.05, 200, vartheta0=0.432, t=[0.0, 1.0, 2.0])
k = samples.reduce_blocks
names = sys.argv[2:]
print(json.dumps({"forks": len(forks), "loaded": loaded, "std_y": m.std_y.tolist(),
                  "hits": sum(k.stats.cache_hits.values()), "block_misses": sum(k.stats.cache_misses.values()),
                  "misses": {n: sum(getattr(kernels, n).stats.cache_misses.values()) for n in names}}))
"""


def _split(cache: Path, driver: str) -> dict:
    """Run :data:`_SPLIT` (``driver``: mc, collocation, nocache or parallel) on the cache folder ``cache``."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    names = [*RELEASE_PATH, "step_block_lifted"]
    proc = subprocess.run(
        [sys.executable, "-c", _SPLIT, driver, *names], capture_output=True, text=True, env=env, timeout=600
    )
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def cold_mc(tmp_path_factory) -> tuple[Path, dict]:
    """One cold Monte Carlo run on an empty cache: (the cache folder, its report)."""
    cache = tmp_path_factory.mktemp("cold-mc")
    return cache, _split(cache, "mc")


@pytest.fixture(scope="module")
def in_process(tmp_path_factory) -> dict[str, dict]:
    """Two runs that compile the block kernel in the process, one after the other on one empty cache: with
    no cache for the block kernel ("nocache"), then after a Numba parallel region ("parallel").  The first
    leaves the block kernel uncached (asserted), so the second still finds it cold; it finds the rest of
    the release path cached, which neither check is about."""
    cache = tmp_path_factory.mktemp("in-process")
    memory = _split(cache, "nocache")
    assert not [p for p in cache.rglob("*.nbi") if ".reduce_blocks-" in p.name]
    return {"nocache": memory, "parallel": _split(cache, "parallel")}


needs_fork = pytest.mark.skipif(not hasattr(os, "fork"), reason="compiling ahead needs os.fork")


@needs_fork
@pytest.mark.parametrize("driver", ["mc", "collocation"])
def test_cold_ensemble_parent_compiles_the_release_path_under_the_child_s_signatures(cold_mc, tmp_path, driver):
    """On a cold cache the parent compiles the release path of the block kernel (which the child types
    last) and the child the block step: each kernel is compiled once, in one of the two processes, under
    one signature (a parent compiling another signature would leave the child a second one to compile)."""
    cache, got = cold_mc if driver == "mc" else (tmp_path, _split(tmp_path, driver))
    assert got["forks"] == 1
    assert got["misses"] == {**dict.fromkeys(RELEASE_PATH, 1), "step_block_lifted": 0}
    data = sorted(p.name for p in cache.rglob("*.nbc"))
    assert data and all(name.endswith(".1.nbc") for name in data), data
    for name in RELEASE_PATH:
        assert any(f".{name}-" in d for d in data), (name, data)


@needs_fork
def test_cold_ensemble_child_inherits_the_loaded_compiler(cold_mc):
    """Numba loads its typing and lowering registries on a process's first compilation; a cold ensemble
    run loads them before it forks, so the child compiling the block kernel does not load them again."""
    assert cold_mc[1]["loaded"] == [True]


@needs_fork
def test_cold_monte_carlo_compiles_its_kernel_in_a_child_and_a_warm_one_does_not_fork(cold_mc, in_process):
    """On a cold cache the block kernel compiles in one forked child beside the nominal problem and
    the parent loads it from the cache (a hit, no miss); a warm cache forks nothing; without a cache to
    hand over, nothing forks either and the kernel compiles in the process.  The moments are the same."""
    cache, cold = cold_mc
    assert (cold["forks"], cold["hits"], cold["block_misses"]) == (1, 1, 0)
    warm = _split(cache, "mc")
    assert (warm["forks"], warm["hits"], warm["block_misses"]) == (0, 1, 0)
    memory = in_process["nocache"]
    assert (memory["forks"], memory["hits"], memory["block_misses"]) == (0, 0, 1)
    assert cold["std_y"] == warm["std_y"] == memory["std_y"]


def test_no_compile_ahead_after_a_numba_parallel_region(cold_mc, in_process):
    """A process whose Numba thread pool runs (native threads a forked child would not have) compiles
    the block kernel itself: no fork, a miss, the same moments as with the child."""
    got = in_process["parallel"]
    assert (got["forks"], got["block_misses"]) == (0, 1)
    assert got["std_y"] == cold_mc[1]["std_y"]


@pytest.mark.parametrize("stamp", [".stamp-run", ".stamp-test", ".stamp-bench", "extras EXTRAS=units,tables"])
def test_every_install_recipe_is_valid_shell(tmp_path, stamp):
    """Each install recipe of the Makefile, as make expands it, parses as shell (a comma inside a $(call)
    argument once split the bench spec and left `make bench` with an unterminated quote)."""
    import shutil

    if shutil.which("make") is None:
        pytest.skip("make is not installed")
    root = Path(__file__).resolve().parents[1]
    venv = tmp_path / "v"
    done = subprocess.run(
        ["make", "-n", "-B", f"VENV={venv}", *([f"{venv}/{stamp}"] if stamp.startswith(".") else stamp.split())],
        cwd=root,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    # a recipe line continued with a backslash is one shell command
    lines = [line for line in done.stdout.replace("\\\n", " ").splitlines() if line.strip()]
    assert any("install" in line for line in lines)
    for line in lines:
        parsed = subprocess.run(["sh", "-n", "-c", line], capture_output=True, text=True)
        assert parsed.returncode == 0, (line, parsed.stderr)
