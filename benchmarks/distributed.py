"""Monte Carlo on a Dask ``LocalCluster`` of 1 and 2 worker processes (one thread each) against the local
threaded run, on workload W at n = 10^6 (wall time of the whole call: task submission, transfer and merge
included), interleaved so that every configuration sees the same machine state.

Expected on 2 cores: 2 workers at least 1.7x as fast as 1, and at most 15 % slower than the local run on
both threads.  The three results are also checked to be bit-identical.

Run alone with ``python -m benchmarks.distributed [--n N]``: it replaces the ``distributed`` entry of
results.json.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
import time

import numpy as np

import polevault as pv

from . import standalone

N = 1_000_000
SIGMA = 0.05
REPEATS = 3


def _timed(fn) -> tuple[float, pv.Moments]:
    start = time.perf_counter()
    res = fn()
    return time.perf_counter() - start, res


def measure(say=lambda _msg: None, n: int = N, repeats: int = REPEATS) -> dict:
    """Median wall seconds of ``repeats`` interleaved runs of each configuration, and their ratios."""
    if importlib.util.find_spec("distributed") is None:
        return {"skipped": "dask.distributed not installed (make extras EXTRAS=distributed)"}
    from polevault.uncertainty.distributed import connect

    v0 = pv.solve_takeoff().vartheta0
    say(f"Monte Carlo n = {n}: local threads against LocalCluster 1 and 2 workers")
    with connect("local:1") as one, connect("local:2") as two:
        runs = {
            "local_threads": lambda: pv.monte_carlo(SIGMA, n, vartheta0=v0),
            "cluster_1_worker": lambda: pv.monte_carlo(SIGMA, n, vartheta0=v0, client=one),
            "cluster_2_workers": lambda: pv.monte_carlo(SIGMA, n, vartheta0=v0, client=two),
        }
        for run in runs.values():
            run()  # warm-up: kernels loaded in every process
        times: dict = {k: [] for k in runs}
        results: dict = {}
        for _ in range(repeats):
            for k, run in runs.items():
                t, results[k] = _timed(run)
                times[k].append(t)
    med = {k: statistics.median(v) for k, v in times.items()}
    ref = results["local_threads"]
    identical = all(
        np.array_equal(getattr(r, a), getattr(ref, a))
        for r in results.values()
        for a in ("mean_x", "std_x", "mean_y", "std_y")
    )
    return {
        "n": n,
        "repeats": repeats,
        "median_s": med,
        "samples_per_s": {k: n / v for k, v in med.items()},
        "speedup_2_over_1_worker": med["cluster_1_worker"] / med["cluster_2_workers"],
        "overhead_2_workers_over_local": med["cluster_2_workers"] / med["local_threads"] - 1.0,
        "bit_identical": identical,
    }


def lines(res: dict) -> list[str]:
    if "skipped" in res:
        return [f"distributed: {res['skipped']}"]
    med = res["median_s"]
    return [
        f"distributed Monte Carlo, n = {res['n']} (median of {res['repeats']} interleaved runs): local threads "
        f"{med['local_threads']:.2f} s, LocalCluster 1 worker {med['cluster_1_worker']:.2f} s, 2 workers "
        f"{med['cluster_2_workers']:.2f} s; 2 / 1 worker speed-up {res['speedup_2_over_1_worker']:.2f}, "
        f"overhead over local {100 * res['overhead_2_workers_over_local']:+.1f} %, "
        f"bit-identical {res['bit_identical']}"
    ]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.distributed", description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=N)
    ap.add_argument("--repeats", type=int, default=REPEATS)
    args = ap.parse_args(argv)
    res = measure(standalone.say, args.n, args.repeats)
    return standalone.report("distributed", res, lines(res))


if __name__ == "__main__":
    sys.exit(main())
