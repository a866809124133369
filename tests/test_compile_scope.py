"""Start-up cost: a command compiles only the kernels it runs, and a second process compiles nothing.

Every check runs in fresh subprocesses sharing an empty ``NUMBA_CACHE_DIR``, so nothing compiled or
cached by the test process (or an earlier run) can hide a problem.  A kernel's dispatcher lists a
signature once it has been compiled (directly or as the callee of another function being compiled)
or loaded from the cache, and counts a cache miss for each compile; loading a caller from the cache
compiles none of its callees.  On a cold cache an ensemble compiles its block kernel in a forked
child (``samples.compiling_ahead``), so a function counts as compiled when the process lists it or
the cache folder holds it.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest

pytestmark = pytest.mark.slow

#: ``snap()`` records what the process (and its forked children) compiled so far: a kernel counts when
#: this process lists a signature (compiled or loaded) or the cache folder holds its index file (what a
#: forked child compiled shows only there)
_SNAP = """
import json, os
from pathlib import Path
STEP_NAMES = ("step_state", "step_sens1", "step_sens2", "step_lifted", "step_block_lifted")
ORDER2_NAMES = ("outputs_sens2", "flight_sens2", "release_sens2")
snaps = []
def snap():
    from polevault.model import kernels
    cached = {path.name.split("-")[0].split(".")[-1] for path in Path(os.environ["NUMBA_CACHE_DIR"]).rglob("*.nbi")}
    done = lambda name: bool(getattr(kernels, name).signatures) or name in cached
    snaps.append({"compiled_steps": {name: done(name) for name in STEP_NAMES},
                  "order2": {name: done(name) for name in ORDER2_NAMES}})
"""

_REPORT = """
from polevault.model import integrate, kernels, rk4
snap()
step_misses = {name: sum(getattr(kernels, name).stats.cache_misses.values()) for name in STEP_NAMES}
drivers = {f.__name__: {"hits": sum(f.stats.cache_hits.values()), "misses": sum(f.stats.cache_misses.values())}
           for f in (*getattr(integrate, "RUNS", ()), *getattr(rk4, "LOCATES", ()))}
print(json.dumps({**snaps[-1], "snaps": snaps, "step_misses": step_misses, "drivers": drivers,
                  "peak": globals().get("peak"), "extra": globals().get("extra")}))
"""


def _child(code: str, cache_dir) -> dict:
    """Run ``code`` in a fresh interpreter on the cache folder ``cache_dir`` and return its :data:`_REPORT`
    (``snaps``: each ``snap()`` the code took, the last one at the end; ``compiled_steps`` and ``order2``:
    that last one)."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache_dir)}
    proc = subprocess.run(
        [sys.executable, "-c", _SNAP + code + _REPORT], capture_output=True, text=True, env=env, timeout=600
    )
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def cold_takeoff(tmp_path_factory) -> list[dict]:
    """``solve_takeoff()`` twice on one empty cache (cold, then warm): each run's forks, the statuses of the
    forked children, the spring peak, and the :data:`_REPORT` of what it compiled."""
    cache = tmp_path_factory.mktemp("cold-takeoff")
    return [_child(_PEAK_AHEAD, cache) for _ in range(2)]


def test_takeoff_compiles_only_the_state_and_first_order_steps(cold_takeoff):
    """The takeoff runs the first-order system (Newton) and the state (spring peak); compiling its
    driver must not compile the 40-slot second-order step nor the lifted steps of Monte Carlo."""
    assert cold_takeoff[0]["compiled_steps"] == {
        "step_state": True,
        "step_sens1": True,
        "step_sens2": False,
        "step_lifted": False,
        "step_block_lifted": False,
    }


#: a cold ensemble process: Monte Carlo at a given vartheta0 (``snap()``), then the threaded release-mode Monte
#: Carlo and a collocation, reporting the ``parallel=True`` functions it holds and Numba's threading layer
_COLD_ENSEMBLES = """
import sys
import numba
from numba.core.dispatcher import Dispatcher
import polevault as pv
pv.monte_carlo(0.05, 64, vartheta0=0.432)
snap()
pv.monte_carlo(0.05, 640, vartheta0=0.432, mode="release", threads=2)
pv.collocation(0.05, q=2, vartheta0=0.432)
parallel = sorted(obj.py_func.__qualname__ for name, module in list(sys.modules.items()) if name.startswith("polevault")
                  for obj in vars(module).values()
                  if isinstance(obj, Dispatcher) and obj.targetoptions.get("parallel") and obj.signatures)
try:
    layer = numba.threading_layer()  # raises until a parallel region has launched Numba's thread pool
except ValueError:
    layer = None
extra = {"parallel": parallel, "layer": layer}
"""


@pytest.fixture(scope="module")
def cold_ensembles(tmp_path_factory) -> list[dict]:
    """Three processes on one empty cache: :data:`_COLD_ENSEMBLES`, then ``solve_takeoff()`` (which compiles
    and caches the takeoff drivers), then Monte Carlo at the default vartheta0; their :data:`_REPORT`."""
    cache = tmp_path_factory.mktemp("cold-ensembles")
    first = _child(_COLD_ENSEMBLES, cache)
    takeoff = _child("import polevault as pv\npv.solve_takeoff()\n", cache)
    again = _child("import polevault as pv\npv.monte_carlo(0.05, 64)\n", cache)
    return [first, takeoff, again]


def test_monte_carlo_compiles_no_polar_sensitivity_step_and_reuses_the_cached_drivers(cold_ensembles):
    """Monte Carlo at a given vartheta0 runs the lifted form (and the state, for the nominal release
    time that sets the default grid), no polar sensitivities; a later process that needs the takeoff
    driver (default vartheta0: the first-order Newton solve, no state run) loads it from the cache
    instead of compiling it."""
    first, _, again = cold_ensembles
    assert first["snaps"][0]["compiled_steps"] == {
        "step_state": True,
        "step_sens1": False,
        "step_sens2": False,
        "step_lifted": True,
        "step_block_lifted": True,
    }
    # nor did the rest of that process touch the first-order driver: the takeoff process compiled it
    assert first["drivers"]["run_sens1"] == {"hits": 0, "misses": 0} and not first["compiled_steps"]["step_sens1"]
    assert again["drivers"]["run_sens1"] == {"hits": 1, "misses": 0}
    assert again["drivers"]["run_state"] == {"hits": 0, "misses": 0}  # the ideal takeoff needs no spring peak
    assert not any(again["step_misses"].values())  # every kernel came from the cache


def test_monte_carlo_at_the_ideal_takeoff_compiles_no_spring_peak(tmp_path):
    """With the default vartheta0 the drivers need the solved takeoff's release only (first-order
    Newton), not the spring peak the takeoff report adds: the polar state step is not compiled."""
    got = _child("import polevault as pv\npv.monte_carlo(0.05, 64)\n", tmp_path)
    assert got["compiled_steps"] == {
        "step_state": False,
        "step_sens1": True,
        "step_sens2": False,
        "step_lifted": True,
        "step_block_lifted": True,
    }


def test_first_order_perturbation_compiles_no_second_order_kernel(tmp_path):
    """PM1 (release mode: grid outputs before and after the release) needs the order-1 kernels only."""
    got = _child("import polevault as pv\npv.perturbation(0.05, order=1, vartheta0=0.432, mode='release')\n", tmp_path)
    assert got["compiled_steps"]["step_sens1"] and not got["compiled_steps"]["step_sens2"]
    assert got["order2"] == {"outputs_sens2": False, "flight_sens2": False, "release_sens2": False}


def test_the_system_dispatchers_refuse_jitted_callers_with_the_function_to_call():
    """``rk4.step(system, ...)`` is for Python; in jitted code it must fail at compile time naming the
    per-system function, not compile every system's kernel."""
    code = """
import numba, numpy as np
from polevault.model import rk4
@numba.njit
def f(z):
    rk4.locate_release(rk4.LIFT, 0.1, z, z, z, z)
try:
    f(np.ones(5))
except numba.core.errors.TypingError as err:
    print(json.dumps({"message": str(err)}))
"""
    env = dict(os.environ)
    proc = subprocess.run(
        [sys.executable, "-c", "import json\n" + code], capture_output=True, text=True, env=env, timeout=600
    )
    assert proc.returncode == 0, proc.stderr
    message = json.loads(proc.stdout.strip().splitlines()[-1])["message"]
    assert "locate_release_lifted" in message and "Python callers" in message


_MISSES = """
import json, sys
from numba.core.dispatcher import Dispatcher
import polevault as pv
pv.solve_takeoff()
pv.simulate(mode="release")
for mode in ("spring", "release"):
    pv.monte_carlo(0.05, 64, mode=mode)
    pv.collocation(0.05, q=2, mode=mode)
    for order in (1, 2):
        pv.perturbation(0.05, order=order, mode=mode)
pv.release_samples(0.05, 64)
misses = {}
for name, module in list(sys.modules.items()):
    if name.startswith("polevault"):
        for obj in vars(module).values():
            if isinstance(obj, Dispatcher) and sum(obj.stats.cache_misses.values()):
                misses[obj.py_func.__qualname__] = sum(obj.stats.cache_misses.values())
print(json.dumps(misses))
"""


def test_warm_fills_the_cache_with_every_kernel_the_public_api_runs(warmed_cache, tmp_path):
    """After ``python -m polevault.warm`` a new process runs every driver of the public API (default
    arguments, both modes) without compiling anything: the warm-up compiled the same signatures.  The
    warm-up (into an empty cache) is the session's :func:`warmed_cache`; the API runs on a copy of it."""
    cache = tmp_path / "cache"
    shutil.copytree(warmed_cache, cache)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    proc = subprocess.run([sys.executable, "-c", _MISSES], capture_output=True, text=True, env=env, timeout=900)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout.strip().splitlines()[-1]) == {}


def test_warm_rejects_an_unknown_group():
    from polevault import warm

    with pytest.raises(ValueError, match="`group` must be one of takeoff, maps, clearance, ensembles, order2, got 'x'"):
        warm.warm("x")


def test_ensembles_compile_no_parallel_loop(cold_ensembles):
    """Monte Carlo and collocation share blocks of samples among Python threads running a serial
    ``nogil`` kernel: a cold run compiles no ``parallel=True`` function (a ``prange`` loop costs about
    2 s of compilation) and never launches Numba's threading layer."""
    assert cold_ensembles[0]["extra"] == {"parallel": [], "layer": None}


def test_warm_for_reproduce_skips_the_takeoff_map_group(monkeypatch):
    """`make reproduce` warms only what the reproduction runs (the map kernels are 12 s of compile CPU)."""
    from polevault import warm

    ran = []
    monkeypatch.setattr(warm, "run_parallel", lambda jobs, groups=None: ran.append(sorted(groups)) or [])
    assert warm.main(["--reproduce"]) == 0
    assert ran == [sorted(warm.REPRODUCE)] and "maps" not in warm.REPRODUCE
    assert set(warm.REPRODUCE) < set(warm.GROUPS)


def test_the_warm_up_prints_no_warnings_of_its_tiny_problems(monkeypatch):
    """The warm-up's problems are tiny on purpose (n = 64 Monte Carlo Sobol warns that its intervals are
    meaningless): `make test` and `make reproduce` must not print those warnings."""
    import warnings as w

    from polevault import warm

    def noisy():
        w.warn("tiny problem", RuntimeWarning, stacklevel=1)

    monkeypatch.setitem(warm.GROUPS, "takeoff", noisy)
    with w.catch_warnings(record=True) as seen:
        w.simplefilter("always")
        warm.warm("takeoff")
    assert not seen


_PEAK_AHEAD = """
import json, os
forks, statuses = [], []
os.register_at_fork(before=lambda: forks.append(1))
wait = os.waitpid
def recording(pid, options):
    got = wait(pid, options)
    statuses.append(got[1])
    return got
os.waitpid = recording
import polevault as pv
from polevault.model import integrate
res = pv.solve_takeoff()
peak = {"forks": len(forks), "statuses": statuses, "loaded": bool(integrate.run_state.signatures),
        "peak": [res.spring_peak_time, res.spring_peak_height]}
"""


@pytest.mark.skipif(not hasattr(os, "fork"), reason="compiling ahead needs os.fork")
def test_cold_takeoff_compiles_the_spring_peak_in_a_child_that_succeeds(cold_takeoff):
    """On a cold cache the spring peak's state march compiles in a forked child beside Newton, and the
    child succeeds (it once died at once on a step its own validation refused, and the parent compiled
    everything itself); a warm cache forks nothing.  The peak is the same."""
    cold, warm = (run["peak"] for run in cold_takeoff)
    assert (cold["forks"], cold["statuses"]) == (1, [0])
    assert (warm["forks"], warm["statuses"]) == (0, [])
    assert cold["peak"] == warm["peak"]
