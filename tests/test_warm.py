"""The first use of kernels that ``make reproduce`` does not warm: one line says they compile once (with a
progress bar on a terminal), the command then compiles none of them itself, and the next run loads them.

Runs in fresh subprocesses on a private copy of the session's warm-up cache (``warmed_cache``) less the
kernels under test (nothing the test process compiled or cached can hide a problem).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest

pytestmark = pytest.mark.slow

#: cli.main(argv) in a child, reporting the compiles (cache misses) of our functions after the announced
#: first-use compilation and at the end
_RUN = """
import json, sys
from numba.core.dispatcher import Dispatcher
from polevault import cli, warm

def misses():
    out = {}
    for name, module in list(sys.modules.items()):
        if name.startswith("polevault"):
            for obj in vars(module).values():
                if isinstance(obj, Dispatcher) and sum(obj.stats.cache_misses.values()):
                    out[f"{obj.py_func.__module__}.{obj.py_func.__qualname__}"] = sum(obj.stats.cache_misses.values())
    return out

after_warm = {}
real = warm.compile_first_use
def spy(*args, **kwargs):
    real(*args, **kwargs)
    after_warm.update(misses())
warm.compile_first_use = spy
rc = cli.main(sys.argv[1:])
print(json.dumps({"rc": rc, "after_warm": after_warm, "end": misses()}))
"""


def _reproduce_cache(warmed_cache, cache, *modules: str) -> None:
    """A cache without the kernels of ``modules`` (e.g. ``takeoff_map``), as after ``make reproduce``: a copy of
    the full warm-up's cache less their files (missing files are no damage to the cache guard)."""
    shutil.copytree(warmed_cache, cache)
    dropped = [p for m in modules for p in cache.rglob(f"{m}.*") if p.suffix in (".nbi", ".nbc")]
    assert dropped
    for path in dropped:
        path.unlink()


def _cli(tmp_path, *argv: str) -> tuple[dict, list[str]]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "cache")
    proc = subprocess.run(
        [sys.executable, "-c", _RUN, *argv], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1]), proc.stderr.splitlines()


def _map(tmp_path, out: str) -> tuple[dict, list[str]]:
    return _cli(tmp_path, "map", "--eps", "0.1:0.11:2", "--theta0", "30deg:31deg:2", "--out", str(tmp_path / out))


def test_first_map_says_it_compiles_once_and_the_next_starts_warm(warmed_cache, tmp_path):
    """The first `polevault map` on a cache without the map kernels (as after `make reproduce`) says in one
    line that it compiles them once, and its own run compiles no map kernel after that; the second run
    says nothing of compiling and compiles nothing at all."""
    _reproduce_cache(warmed_cache, tmp_path / "cache", "point_search")
    first, err = _map(tmp_path, "one")
    assert first["rc"] == 0
    said = [line for line in err if "compiling" in line]
    assert len(said) == 1 and said[0].startswith("polevault map: compiling the takeoff-map kernels once"), err
    maps = {name: n for name, n in first["end"].items() if name.startswith("polevault.maps.point_search.")}
    assert maps and maps == {k: v for k, v in first["after_warm"].items() if k in maps}, first
    second, err = _map(tmp_path, "two")
    assert second["rc"] == 0 and not [line for line in err if "compiling" in line], err
    assert second["end"] == {} and second["after_warm"] == {}, second


def test_first_collocation_clearance_says_it_compiles_once_and_a_monte_carlo_one_does_not(warmed_cache, tmp_path):
    """`polevault clearance --method collocation` draws from the surrogate, whose kernels `make reproduce`
    does not warm: its first run says so in one line and compiles them before the run (the run compiles
    none of them itself); the next says nothing.  By Monte Carlo the surrogate is not used: no line."""
    _reproduce_cache(warmed_cache, tmp_path / "cache", "clearance", "stream_kernel")
    argv = ("clearance", "1.45", "--sigma", "0.05", "--n", "2000")
    mc, err = _cli(tmp_path, *argv, "--method", "mc")
    assert mc["rc"] == 0 and not [line for line in err if "compiling" in line], err
    surrogate = (
        "polevault.uncertainty.clearance.surrogate_sums",
        "polevault.uncertainty.stream_kernel.fill_standard_normals",
    )
    assert not set(surrogate) & set(mc["end"]), mc
    first, err = _cli(tmp_path, *argv, "--method", "collocation")
    said = [line for line in err if "compiling" in line]
    assert len(said) == 1 and said[0].startswith(
        "polevault clearance: compiling the clearance surrogate's kernels once"
    )
    assert {name: first["end"].get(name) for name in surrogate} == {name: 1 for name in surrogate}, first
    assert all(first["after_warm"].get(name) == 1 for name in surrogate), first  # compiled by the announced step
    second, err = _cli(tmp_path, *argv, "--method", "collocation")
    assert second["rc"] == 0 and not [line for line in err if "compiling" in line], err
    assert second["end"] == {}, second
