"""Fill the Numba cache ahead of the first real run: ``python -m polevault.warm``.

Each group runs small problems through the public API, so exactly the signatures that real runs use
are compiled and cached; later processes load them instead of compiling (seconds per command).  The
groups compile (nearly) disjoint kernel sets and run in parallel processes (compilation is single-threaded;
each group also compiles the small state driver that every problem uses for its nominal release):

* ``takeoff``: the takeoff solver, trajectories, first-order perturbation (state and first-order drivers), sweeps
* ``maps``: the takeoff-map kernels (both searches, with the spring peak): what the vaulter's maps add
* ``clearance``: the clearance surrogate's draws (the jitted stream and surrogate evaluation) of
  ``clearance_probability(method="collocation")``
* ``ensembles``: Monte Carlo, release samples, collocation and Sobol (the lifted block kernels, the
  Saltelli block sums)
* ``order2``: second-order perturbation (the 40-slot system and its output kernels)
"""

from __future__ import annotations

import argparse
import importlib
import math
import multiprocessing
import os
import sys
import time
import warnings

import numpy as np

from .model import kernels

#: the paper's takeoff speed at eps = 0.1, theta0 = pi/6 (close enough: only the signatures matter)
_VARTHETA0 = 0.432
_GRID = np.linspace(0.0, 3.3, 11)  # an explicit grid: no nominal release time to compute


def _takeoff() -> None:
    from .design.sweeps import sweep
    from .model.takeoff import solve_takeoff
    from .model.trajectory import simulate
    from .uncertainty.perturbation import perturbation

    solve_takeoff()
    for mode in ("spring", "release"):
        simulate(vartheta0=_VARTHETA0, mode=mode)
        perturbation(0.05, order=1, vartheta0=_VARTHETA0, mode=mode)
    sweep({"eps": [0.1]}, vartheta0=_VARTHETA0)  # a sweep's nominal apex calls release_cartesian from Python


def _clearance_steps() -> list:
    from .uncertainty.clearance import clearance_probability

    # the jitted stream and the Horner kernel (polevault.uncertainty.stream_kernel, clearance); not with the ensembles,
    # because the paper's reproduction does not use them
    return [lambda: clearance_probability(1.4, sigma=0.05, vartheta0=_VARTHETA0, method="collocation", q=2, n=64)]


def _clearance() -> None:
    for step in _clearance_steps():
        step()


def _maps_steps() -> list:
    from .maps import point_search
    from .maps.takeoff_map import takeoff_map

    one, ok = np.ones(1), np.empty(1, dtype=np.bool_)
    return [
        # the map kernels: both searches, with the spring peak
        lambda: takeoff_map([0.1, 0.11], [math.pi / 6, 0.55], search="scan"),
        lambda: takeoff_map([0.1, 0.11], [math.pi / 6, 0.55], search="continuation"),
        # the polar spring peak of the points continuation's gate re-solves (none of the grid above)
        lambda: point_search.peak_points(
            0.1 * one, _VARTHETA0 * one, math.pi / 6 * one, 10, 0.1, 1.0, np.empty(1), np.empty(1), ok, 0, 1
        ),
    ]


def _maps() -> None:
    for step in _maps_steps():
        step()


def _ensembles() -> None:
    from .uncertainty.collocation import collocation
    from .uncertainty.montecarlo import monte_carlo, release_samples
    from .uncertainty.sobol import sobol

    # the kernels first, under the signatures the sample kernel calls them with: meanwhile the takeoff
    # worker caches the state driver that every problem needs for its nominal release
    p = np.array([0.1, _VARTHETA0, math.pi / 6])
    v, out, ones = np.empty(5), np.empty(5), np.ones(64)
    kernels.initial_state_lifted(p, v)
    kernels.step_lifted(1e-3, v, p, out)
    kernels.radial_lifted(v, np.empty(2))
    kernels.step_block_lifted(1e-3, 0.1 * ones, *(ones.copy() for _ in range(5)))
    for mode in ("spring", "release"):
        monte_carlo(0.05, 64, vartheta0=_VARTHETA0, mode=mode, t=_GRID)
        collocation(0.05, q=2, vartheta0=_VARTHETA0, mode=mode, t=_GRID)
        sobol(0.05, method="mc", n=64, n_boot=1, vartheta0=_VARTHETA0, mode=mode, t=_GRID)
    release_samples(0.05, 64, vartheta0=_VARTHETA0)


def _order2() -> None:
    from .uncertainty.perturbation import perturbation

    # the large order-2 kernels first (as for the ensembles), under the signatures of the drivers
    p = np.array([0.1, _VARTHETA0, math.pi / 6])
    z, out = np.empty(kernels.N_SENS2), np.empty(kernels.N_SENS2)
    kernels.initial_sens2(p, z)
    kernels.step_sens2(1e-3, z, p, out)
    terms = 1 + kernels.N_PARAM + kernels.N_PAIR  # value, first and second derivatives
    q = np.empty((2, kernels.N_OUTPUT * terms))  # rows of a grid array, as the drivers pass them
    kernels.outputs_sens2(z, p, q[0])
    kernels.flight_sens2(3.5, 3.3, z, p, q[1])
    kernels.release_sens2(3.3, z, p, np.empty(kernels.N_RELEASE * terms))
    for mode in ("spring", "release"):
        perturbation(0.05, order=2, vartheta0=_VARTHETA0, mode=mode, t=_GRID)


GROUPS = {"takeoff": _takeoff, "maps": _maps, "clearance": _clearance, "ensembles": _ensembles, "order2": _order2}
#: the groups `polevault reproduce` needs (``make reproduce`` warms only these)
REPRODUCE = ("takeoff", "ensembles", "order2")
#: compile CPU seconds of each group measured on the 2-core development machine (only the order matters)
_SIZE = {"maps": 10.6, "ensembles": 9.1, "order2": 7.4, "takeoff": 4.7, "clearance": 2.0}


#: the commands whose kernels ``make reproduce`` leaves to their first use -> the group that compiles them and
#: the values of the command's ``--method`` that need it (None: every run of the command).  Measured: after
#: ``python -m polevault.warm --reproduce`` every other command (takeoff, vault, mc, pm, collocation, sobol,
#: sweep, optimize, clearance by mc or pm) runs with no cache miss
FIRST_USE = {"map": ("maps", None), "clearance": ("clearance", ("collocation",))}
#: what a group compiles, as the line before its first use says
_WHAT = {"maps": "the takeoff-map kernels", "clearance": "the clearance surrogate's kernels"}
#: the steps of a group that compiles on first use (each step one tick of the progress bar)
_STEPS = {"maps": _maps_steps, "clearance": _clearance_steps}
#: functions ("module.name") whose index file in the cache shows that their group was compiled
_MARKERS = {
    "maps": ("maps.point_search.solve_line", "maps.point_search.solve_points", "maps.point_search.peak_points"),
    "clearance": ("uncertainty.clearance.surrogate_sums", "uncertainty.stream_kernel.fill_standard_normals"),
}


def is_cached(group: str) -> bool:
    """Whether the Numba cache holds ``group``'s kernels (an index file for each of its marker functions);
    True where our functions compile in memory (the cache's own warning says so)."""
    for name in _MARKERS[group]:
        module, attr = name.rsplit(".", 1)
        dispatcher = getattr(importlib.import_module(f"{__package__}.{module}"), attr)
        index = getattr(getattr(dispatcher._cache, "_cache_file", None), "_index_path", None)
        if index is not None and not os.path.exists(index):
            return False
    return True


def compile_first_use(command: str, prog: str, quiet: bool = False, method: str | None = None) -> None:
    """Before ``command`` runs (by ``method``, where it has one): when the kernels it needs beyond ``make
    reproduce``'s are not cached yet, one line on stderr saying that they compile once, then their
    compilation under a progress bar (on a terminal; ``quiet``: neither), so that a first run that takes a
    minute does not look hung."""
    group, methods = FIRST_USE.get(command, (None, None))
    if group is None or (methods is not None and method not in methods) or is_cached(group):
        return
    if not quiet:
        print(
            f"{prog}: compiling {_WHAT[group]} once, for this and every later run (which load them from the "
            "cache; `make warm` compiles every command's kernels ahead)",
            file=sys.stderr,
            flush=True,
        )
    from tqdm import tqdm

    steps = _STEPS[group]()
    bar = tqdm(steps, desc=f"{prog}: compiling", unit="step", file=sys.stderr, leave=False, disable=quiet or None)
    with warnings.catch_warnings():  # tiny problems on purpose, as in warm()
        warnings.simplefilter("ignore")
        for step in bar:
            step()


def warm(group: str) -> None:
    """Compile (or load) the kernels of one group in this process."""
    if group not in GROUPS:
        raise ValueError(f"`group` must be one of {', '.join(GROUPS)}, got {group!r}")
    with warnings.catch_warnings():  # the groups' problems are tiny on purpose: what they warn of is moot
        warnings.simplefilter("ignore")
        GROUPS[group]()


def _warm_ok(group: str) -> tuple[str, bool]:
    try:
        warm(group)
    except Exception as err:  # reported by the parent; the other groups go on
        print(f"warm: {group}: {type(err).__name__}: {err}", file=sys.stderr)
        return group, False
    return group, True


def run_parallel(jobs: int, groups=None) -> list[tuple[str, bool]]:
    """Warm ``groups`` (default every group) in ``jobs`` worker processes; returns (group, succeeded) pairs.

    Workers are forked where the platform allows it: they inherit this process's imports (Numba
    and the package, about 0.6 s each) and compile nothing before the fork.
    """
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("fork" if "fork" in methods else None)
    order = sorted(groups or GROUPS, key=_SIZE.__getitem__, reverse=True)  # the largest first: they finish together
    with context.Pool(min(jobs, len(order))) as pool:
        return list(pool.imap_unordered(_warm_ok, order, chunksize=1))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m polevault.warm", description=__doc__.splitlines()[0])
    ap.add_argument(
        "--group",
        choices=list(GROUPS),
        action="append",
        help="warm this group (repeatable; one group runs in this process; default: all, in parallel)",
    )
    ap.add_argument(
        "--jobs",
        type=int,
        default=len(GROUPS),
        help="parallel processes for all groups (default: one per group; on two cores the third "
        "process evens out the unequal groups)",
    )
    ap.add_argument(
        "--reproduce", action="store_true", help="only the groups `polevault reproduce` needs (make reproduce)"
    )
    args = ap.parse_args(argv)
    if args.reproduce:
        args.group = sorted(set(args.group or ()) | set(REPRODUCE))
    if args.group and len(args.group) == 1:
        warm(args.group[0])
        return 0
    if args.jobs < 1:
        ap.error(f"`--jobs` must be >= 1, got {args.jobs}")
    start = time.perf_counter()
    failed = [group for group, ok in run_parallel(args.jobs, args.group) if not ok]
    if failed:
        print(f"warm: group(s) {', '.join(failed)} failed", file=sys.stderr)
        return 1
    print(f"warm: Numba cache ready in {time.perf_counter() - start:.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
