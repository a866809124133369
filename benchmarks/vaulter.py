"""The SI layer: solving a vaulter's unknown (the stiffness search is a scan plus Brent's method over eps,
speed and plant angle go through the nondimensional takeoff solver) and the model-against-measurements report.

Run alone with ``python -m benchmarks.vaulter``: it prints the medians (it does not touch results.json).
"""

from __future__ import annotations

import math
import statistics
import time
import warnings

import polevault as pv
from polevault.athlete import reality

REPEATS = 5


def _median(fn) -> float:
    fn()  # warm-up: JIT cache load
    out = []
    for _ in range(REPEATS):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return statistics.median(out)


def measure(say=lambda _msg: None) -> dict:
    """Median wall seconds of each SI operation."""
    say("vaulter: SI solves and the reality report")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return {
            "solve_stiffness_s": _median(lambda: pv.Vaulter.preset("elite-men").solve()),
            "solve_speed_s": _median(lambda: pv.Vaulter(80.0, 5.0, None, math.pi / 6, 1500.0).solve()),
            "solve_plant_angle_s": _median(lambda: pv.Vaulter(80.0, 5.0, 9.5, None, 1500.0).solve()),
            "takeoff_si_s": _median(lambda: pv.Vaulter.preset("elite-men").takeoff()),
            "reality_s": _median(lambda: reality.reality("elite-men")),
        }


def lines(res: dict) -> list[str]:
    return [
        "vaulter (SI): solve for stiffness {:.1f} ms, speed {:.1f} ms, plant angle {:.1f} ms; takeoff {:.1f} ms; "
        "reality report {:.2f} s".format(
            res["solve_stiffness_s"] * 1e3,
            res["solve_speed_s"] * 1e3,
            res["solve_plant_angle_s"] * 1e3,
            res["takeoff_si_s"] * 1e3,
            res["reality_s"],
        )
    ]


if __name__ == "__main__":
    print("\n".join(lines(measure())))
