"""Sweep throughput: grid points per second of a PM1 sweep (eps x theta0, the ideal takeoff solved at every
point, release mode, the apex), run locally and on a 2-worker ``LocalCluster`` (one thread per worker).

Each figure is the median of a few sweeps after a warm-up sweep (which loads the Numba cache, also in
the workers); the cluster's start-up is reported apart.  Run alone with ``python -m benchmarks.sweep``:
it replaces the ``sweep`` entry of results.json.
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np

import polevault as pv

from . import standalone

SIDE = 10  # a SIDE x SIDE grid
REPEATS = 3


def grid(side: int = SIDE) -> dict:
    return {"eps": np.linspace(0.08, 0.12, side).tolist(), "theta0": np.radians(np.linspace(25, 35, side)).tolist()}


def _rate(run, points: int) -> dict:
    run()  # warm-up: cache loads (and, on a cluster, each worker's)
    times = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    median = statistics.median(times)
    return {"median_s": median, "points_per_s": points / median}


def measure(say=lambda _msg: None, side: int = SIDE) -> dict:
    g = grid(side)
    points = side * side
    say(f"sweep throughput: PM1 on a {side} x {side} grid, locally")
    out = {"grid": f"{side} x {side} eps x theta0, ideal takeoff per point, release mode, apex", "points": points}
    out["local"] = _rate(lambda: pv.sweep(g, method="pm1"), points)
    given = {"eps": g["eps"], "vartheta0": np.linspace(0.40, 0.46, side).tolist()}
    out["local_vartheta0_given"] = _rate(lambda: pv.sweep(given, method="pm1"), points)  # no takeoff solve
    try:
        import distributed
    except ImportError:
        say("dask.distributed not installed: no cluster row (make extras EXTRAS=distributed)")
        return out
    say("sweep throughput on a 2-worker LocalCluster")
    start = time.perf_counter()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            out["cluster_start_s"] = time.perf_counter() - start
            out["cluster_2_workers"] = _rate(lambda: pv.sweep(g, method="pm1", client=client), points)
    out["cluster_over_local"] = out["cluster_2_workers"]["points_per_s"] / out["local"]["points_per_s"]
    return out


def lines(res: dict) -> list[str]:
    rows = [
        f"sweep PM1 {res['grid']}: local {res['local']['points_per_s']:.0f} points/s "
        f"({res['local_vartheta0_given']['points_per_s']:.0f} with vartheta0 given, no takeoff solve)"
    ]
    if "cluster_2_workers" in res:
        rows.append(
            f"sweep PM1 on a 2-worker LocalCluster: {res['cluster_2_workers']['points_per_s']:.0f} points/s "
            f"= {res['cluster_over_local']:.2f} x local (cluster start {res['cluster_start_s']:.1f} s)"
        )
    return rows


def main() -> int:
    res = measure(standalone.say)
    return standalone.report("sweep", res, lines(res))


if __name__ == "__main__":
    sys.exit(main())
