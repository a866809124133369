"""Section 8 of ``make bench`` alone: accuracy against cost, into results.json's "accuracy" and
accuracy_cost.png (``python -m benchmarks.accuracy_cost``; PM's cost is the one results.json holds)."""

from __future__ import annotations

import argparse
import json
import math
import sys

import polevault as pv
from polevault.uncertainty import study

from . import standalone
from .run import SIGMA, accuracy


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.accuracy_cost", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a reference Monte Carlo of 1e5 instead of 1e6 samples")
    args = ap.parse_args(argv)
    results = json.loads(standalone.RESULTS.read_text()) if standalone.RESULTS.exists() else {}
    series = results.get("accuracy", {}).get("series", {})
    if "PM1" not in series or "PM2" not in series:
        raise SystemExit("benchmarks/results.json has no PM cost: run `make bench` once")
    pm_cost = {order: series[f"PM{order}"][0]["runs"] for order in (1, 2)}
    v0 = pv.solve_takeoff().vartheta0
    prob = study.Study(
        SIGMA, eps=0.1, theta0=math.pi / 6, vartheta0=v0, random=("eps", "vartheta0"), t=None, mode="spring", dt=1e-3
    )
    standalone.say("accuracy against cost (reference: collocation q = 12, checked against MC n = 1e6)")
    res = accuracy(prob, v0, quick=args.quick, pm_cost=pm_cost)
    lines = [
        f"{name}: " + ", ".join(f"{p['runs']:g} runs {p['error']:.2e}" for p in pts)
        for name, pts in res["series"].items()
        if not isinstance(pts, str)
    ]
    return standalone.report("accuracy", res, lines)


if __name__ == "__main__":
    sys.exit(main())
