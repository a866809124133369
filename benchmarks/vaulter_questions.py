"""The vaulter's questions: how long a robust plant angle and a clearance probability take (warm).

* ``optimize_takeoff`` by PM1 over the plant angle (sigma = 5 % on eps and vartheta0, the ideal takeoff of
  the paper's point solved once), without the Monte Carlo check (its n = 10^5 release samples are timed
  beside it: the check costs what a Monte Carlo run costs); target under 0.5 s.
* ``clearance_probability`` by collocation (q = 7: 49 model runs, then 10^5 draws of the apex's polynomial
  chaos from the counter-based stream), the nominal speed given; target under 10 ms.

Medians of repeats after a warm-up call.  Run alone with ``python -m benchmarks.vaulter_questions`` (prints,
writes nothing); ``benchmarks.run`` stores it under ``vaulter_questions`` in results.json.
"""

from __future__ import annotations

import math
import sys

import polevault as pv

V0 = 0.4317938  # the ideal takeoff of eps = 0.1, theta0 = pi/6


def measure(say=lambda _msg: None, repeats: int = 7) -> dict:
    from .run import median_time

    say("vaulter questions: optimize_takeoff (PM1), clearance_probability (collocation)")
    bounds = {"theta0": (math.radians(20), math.radians(50))}
    t_opt, opt = median_time(lambda: pv.optimize_takeoff(sigma=0.05, bounds=bounds, check_n=0), repeats)
    t_check, checked = median_time(lambda: pv.optimize_takeoff(sigma=0.05, bounds=bounds, check_n=100_000), 1)
    t_col, col = median_time(
        lambda: pv.clearance_probability(1.5, sigma=0.05, vartheta0=V0, method="collocation"), 3 * repeats
    )
    t_mc, mc = median_time(lambda: pv.clearance_probability(1.5, sigma=0.05, vartheta0=V0, method="mc"), 1)
    return {
        "optimize_pm1_s": t_opt,
        "optimize_pm1_target_s": 0.5,
        "optimize_pm1_evaluations": opt.evaluations,
        "optimize_pm1_theta0_deg": math.degrees(opt.x["theta0"]),
        "optimize_pm1_with_mc_check_1e5_s": t_check,
        "optimize_objective_pm1": checked.objective,
        "optimize_objective_mc": checked.objective_mc,
        "optimize_objective_mc_se": checked.objective_mc_se,
        "clearance_collocation_s": t_col,
        "clearance_collocation_target_s": 0.01,
        "clearance_collocation_p": col.p,
        "clearance_mc_1e5_s": t_mc,
        "clearance_mc_p": mc.p,
        "clearance_mc_se": mc.se,
    }


def lines(res: dict) -> list[str]:
    return [
        f"optimize_takeoff PM1 (theta0): {res['optimize_pm1_s']:.3f} s (target {res['optimize_pm1_target_s']} s, "
        f"{res['optimize_pm1_evaluations']} evaluations); with the MC check (n = 1e5) "
        f"{res['optimize_pm1_with_mc_check_1e5_s']:.2f} s: PM1 {res['optimize_objective_pm1']:.5f}, "
        f"MC {res['optimize_objective_mc']:.5f} +- {res['optimize_objective_mc_se']:.1g}",
        f"clearance_probability collocation: {res['clearance_collocation_s'] * 1e3:.1f} ms (target "
        f"{res['clearance_collocation_target_s'] * 1e3:.0f} ms), p = {res['clearance_collocation_p']:.4f}; "
        f"MC n = 1e5 {res['clearance_mc_1e5_s']:.2f} s, p = {res['clearance_mc_p']:.4f} +- {res['clearance_mc_se']:.1g}",
    ]


def main() -> int:
    res = measure(lambda m: print(f"[bench] {m}", file=sys.stderr, flush=True))
    print("\n".join(lines(res)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
