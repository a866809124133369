"""Sobol indices and non-Gaussian inputs in ``make bench``; alone: ``python -m benchmarks.sobol``.

* collocation Sobol, three parameters, q = 7 (343 runs), release mode: warm median wall time of
  ``polevault.sobol(study, q=7)`` on a ready Study (target: under 20 ms);
* Monte Carlo Sobol with n = 2**14 base samples on workload W (two parameters: n (d + 2) = 65536 runs)
  against ``monte_carlo`` with the same number of runs, interleaved, ratio of medians (target <= 1.3);
* log-normal Monte Carlo against Gaussian Monte Carlo (same n, cv and study), interleaved (target <= 1.2).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import polevault as pv

SIGMA = 0.05
N_BASE = 2**14
N_MC = 20000


def _interleaved(calls: dict, repeats: int) -> dict:
    """name -> median wall time of ``repeats`` rounds calling each in turn (one warm-up round first), so
    every call sees the same machine state."""
    for call in calls.values():
        call()
    times: dict = {name: [] for name in calls}
    for _ in range(repeats):
        for name, call in calls.items():
            t = time.perf_counter()
            call()
            times[name].append(time.perf_counter() - t)
    return {name: statistics.median(v) for name, v in times.items()}


def measure(say=lambda _msg: None, repeats: int = 5) -> dict:
    """The figures of the module docstring."""
    say("sobol: collocation q = 7, three parameters, release mode")
    three = pv.Study(SIGMA, random=("eps", "vartheta0", "theta0"), mode="release")
    coll_calls = {"sobol": lambda: pv.sobol(three, q=7), "moments": lambda: pv.collocation(three, q=7)}
    coll_times = _interleaved(coll_calls, 4 * repeats)  # the moments of the same runs: the kernel's share
    coll = coll_times["sobol"]
    runs_coll = pv.sobol(three, q=7).n

    say(f"sobol: Monte Carlo Sobol n = {N_BASE} base samples against monte_carlo, workload W")
    w = pv.Study(SIGMA, mode="spring")  # workload W: eps, vartheta0 at 5 %, spring mode, 101 grid points
    runs = N_BASE * (len(w.random) + 2)
    mc = _interleaved(
        {
            "sobol_mc": lambda: pv.sobol(w, method="mc", n=N_BASE),
            "monte_carlo": lambda: pv.monte_carlo(w, runs),
        },
        repeats,
    )

    say(f"sobol: log-normal against Gaussian Monte Carlo, n = {N_MC}")
    gauss = pv.Study(SIGMA, mode="spring")
    lognormal = pv.Study(uncertain={"eps": pv.LogNormal(SIGMA), "vartheta0": pv.LogNormal(SIGMA)}, mode="spring")
    dists = _interleaved(
        {"gaussian": lambda: pv.monte_carlo(gauss, N_MC), "lognormal": lambda: pv.monte_carlo(lognormal, N_MC)},
        repeats,
    )
    return {
        "collocation_q7": {
            "runs": runs_coll,
            "median_s": coll,
            "collocation_moments_median_s": coll_times["moments"],
            "target_s": 0.020,
        },
        "mc": {
            "n_base": N_BASE,
            "runs": runs,
            "sobol_median_s": mc["sobol_mc"],
            "monte_carlo_median_s": mc["monte_carlo"],
            "ratio": mc["sobol_mc"] / mc["monte_carlo"],
            "target_ratio": 1.3,
        },
        "lognormal_mc": {
            "n": N_MC,
            "gaussian_median_s": dists["gaussian"],
            "lognormal_median_s": dists["lognormal"],
            "ratio": dists["lognormal"] / dists["gaussian"],
            "target_ratio": 1.2,
        },
        "note": "medians of interleaved rounds after a warm-up round; wall times of the public calls on a ready Study",
    }


def lines(res: dict) -> list[str]:
    """The Sobol rows of the printed table."""
    c, m, ln = res["collocation_q7"], res["mc"], res["lognormal_mc"]
    return [
        f"sobol collocation q = 7 ({c['runs']} runs, release mode): {c['median_s'] * 1e3:.1f} ms "
        f"(target < {c['target_s'] * 1e3:.0f} ms; the moments of the same runs {c['collocation_moments_median_s'] * 1e3:.1f} ms)",
        f"sobol Monte Carlo n = {m['n_base']} ({m['runs']} runs): {m['sobol_median_s']:.3f} s, monte_carlo of as many "
        f"runs {m['monte_carlo_median_s']:.3f} s, ratio {m['ratio']:.2f} (target <= {m['target_ratio']})",
        f"log-normal / Gaussian Monte Carlo (n = {ln['n']}): {ln['lognormal_median_s']:.3f} / "
        f"{ln['gaussian_median_s']:.3f} s = {ln['ratio']:.2f} (target <= {ln['target_ratio']})",
    ]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.sobol", description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    res = measure(lambda m: print(f"[bench] {m}", file=sys.stderr, flush=True), args.repeats)
    print("\n".join(lines(res)))
    print(json.dumps(res, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
