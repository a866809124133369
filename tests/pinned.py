"""Byte-for-byte pins of every driver's results, taken before a restructuring and compared after it.

``python -m tests.pinned`` records the digests of the calls in :data:`CALLS` into ``tests/data/pins.json``;
``tests/test_pins.py`` recomputes them and compares.  A pin is the SHA-256 of each numeric field's float64
bytes (timings left out), so a moved module that changes any result by one ulp fails, while a field that a
later change adds to a result is not compared (only the recorded fields are).  Record again only for a
change that is meant to change results, and say so in the commit.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import sys
from collections.abc import Mapping
from pathlib import Path

import numpy as np

PINS = Path(__file__).with_name("data") / "pins.json"
#: fields that measure the machine, not the model
SKIPPED = {"elapsed_s", "elapsed", "seconds", "wall_s"}


def _leaves(value, prefix: str):
    """(path, float64 array) for every numeric leaf of a result: dataclass fields, dicts, sequences."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        for f in dataclasses.fields(value):
            if f.name not in SKIPPED:
                yield from _leaves(getattr(value, f.name), f"{prefix}.{f.name}")
    elif isinstance(value, Mapping):
        for key in sorted(value, key=str):
            if str(key) not in SKIPPED:
                yield from _leaves(value[key], f"{prefix}[{key}]")
    elif isinstance(value, (bool, np.bool_)):
        yield prefix, np.asarray([float(value)])
    elif isinstance(value, (int, float, np.integer, np.floating)):
        yield prefix, np.asarray([float(value)], dtype=np.float64)
    elif isinstance(value, np.ndarray) and value.dtype.kind in "fiub":
        yield prefix, np.ascontiguousarray(value, dtype=np.float64)
    elif isinstance(value, (list, tuple)):
        if value and all(isinstance(v, (int, float, np.integer, np.floating)) for v in value):
            yield prefix, np.asarray(value, dtype=np.float64)
        else:
            for i, v in enumerate(value):
                yield from _leaves(v, f"{prefix}[{i}]")


def digest(result) -> dict[str, str]:
    """Each numeric leaf's path mapped to the SHA-256 of its float64 bytes."""
    return {path: hashlib.sha256(array.tobytes()).hexdigest()[:20] for path, array in _leaves(result, "")}


def _calls():
    import polevault as pv

    athlete = pv.Vaulter(80.0, 5.0, 9.5, math.radians(30), None).solve()
    return {
        "simulate_release": lambda: pv.simulate(0.1, math.pi / 6, 0.432),
        "simulate_spring": lambda: pv.simulate(0.1, math.pi / 6, 0.432, mode="spring", t_end=4.0),
        "solve_takeoff": lambda: pv.solve_takeoff(0.1, math.pi / 6),
        "solve_takeoff_theta0": lambda: pv.solve_takeoff(0.1, unknown="theta0", vartheta0=0.45),
        "monte_carlo_spring": lambda: pv.monte_carlo(0.05, n=2000, seed=3, threads=1),
        "monte_carlo_release": lambda: pv.monte_carlo(0.1, n=2000, mode="release", seed=1, threads=1),
        "perturbation_1": lambda: pv.perturbation(0.05),
        "perturbation_2_release": lambda: pv.perturbation(0.1, order=2, mode="release"),
        "collocation": lambda: pv.collocation(0.05, q=4),
        "collocation_uncertain": lambda: pv.collocation(
            uncertain={"eps": pv.Normal(0.05), "vartheta0": pv.Uniform(0.05)}, q=3, mode="release"
        ),
        "sobol_collocation": lambda: pv.sobol(0.05, q=4, mode="release", outputs=("apex",)),
        "sobol_mc": lambda: pv.sobol(0.05, method="mc", n=1280, mode="release", outputs=("apex",), threads=1),
        "takeoff_map": lambda: pv.takeoff_map(np.linspace(0.08, 0.12, 3), np.radians([25.0, 30.0, 35.0])),
        "sweep_pm1": lambda: pv.sweep({"theta0": [0.45, 0.5, 0.55]}, method="pm1", sigma=0.05),
        "clearance_collocation": lambda: pv.clearance_probability(1.45, sigma=0.05, method="collocation"),
        "clearance_mc": lambda: pv.clearance_probability(1.45, sigma=0.05, method="mc", n=4000),
        "optimize_pm1": lambda: pv.optimize_takeoff(design=("theta0",), sigma=0.05, check_n=2000),
        "vaulter_solve": lambda: athlete,
        "vaulter_takeoff_si": lambda: athlete.takeoff().to_physical(athlete),
    }


def compute(names=None) -> dict[str, dict[str, str]]:
    """The digests of the calls named (all by default)."""
    calls = _calls()
    return {name: digest(calls[name]()) for name in (names or calls)}


if __name__ == "__main__":
    PINS.parent.mkdir(exist_ok=True)
    PINS.write_text(json.dumps(compute(), indent=1, sort_keys=True) + "\n")
    print(f"recorded {PINS}", file=sys.stderr)
