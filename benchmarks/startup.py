"""Start-up of the CLI commands: cold (an empty Numba cache: the first run after an install or an
upgrade) beside warm (the same command again, loading the cache), each in a fresh subprocess.

Every command gets its own empty ``NUMBA_CACHE_DIR``, so no command profits from another's
compilation; warm is the median of three later runs in that directory.  CPU time (user + system
of the child) is reported beside wall time: compilation is single-threaded, so on a busy machine
the CPU time is what the same run costs on an idle one.  ``warm_cache`` times ``python -m
polevault.warm`` (what ``make reproduce`` and ``make test`` run first) into another empty directory.

Run alone with ``python -m benchmarks.startup``: it replaces the ``startup`` entry of results.json.
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from . import standalone

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
#: command name -> CLI arguments (``mc`` with a small n: start-up, not throughput; spring mode, as the figures in
#: the README's start-up table were measured before --mode defaulted to release)
COMMANDS = {
    "takeoff": ["takeoff"],
    "mc": ["mc", "--n", "200", "--mode", "spring"],
    "pm": ["pm", "--mode", "spring"],
    "collocation": ["collocation", "--mode", "spring"],
}
WARM_REPEATS = 3
#: cold runs per command (one alone swung by 1-2 s on this VM)
COLD_REPEATS = 3


def _timed(args: list[str], cache_dir: str) -> tuple[float, float]:
    """(wall s, CPU s) of one subprocess ``python args`` with ``NUMBA_CACHE_DIR=cache_dir``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, *args],
        check=True,
        capture_output=True,
        cwd=ROOT,
        env={**os.environ, "NUMBA_CACHE_DIR": cache_dir},
    )
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def command(args: list[str]) -> dict:
    """Cold and warm figures of one ``python -m polevault`` command."""
    cold = []
    for _ in range(COLD_REPEATS):  # each in its own empty cache
        with tempfile.TemporaryDirectory() as cache_dir:
            cold.append(_timed(["-m", "polevault", *args], cache_dir))
    with tempfile.TemporaryDirectory() as cache_dir:
        _timed(["-m", "polevault", *args], cache_dir)  # fills it
        warm = [_timed(["-m", "polevault", *args], cache_dir) for _ in range(WARM_REPEATS)]
    return {
        "cold_s": statistics.median(w for w, _ in cold),
        "cold_cpu_s": statistics.median(c for _, c in cold),
        "cold_runs_s": [w for w, _ in cold],
        "warm_median_s": statistics.median(w for w, _ in warm),
        "warm_median_cpu_s": statistics.median(c for _, c in warm),
    }


def measure(say=lambda _msg: None) -> dict:
    """Start-up figures of every command in :data:`COMMANDS`, and of warming the whole cache."""
    out: dict = {
        "commands": {},
        "note": f"cold = median of {COLD_REPEATS} runs, each in an empty NUMBA_CACHE_DIR; warm = median of "
        f"{WARM_REPEATS} later runs; *_cpu_s = user + system CPU time of the child process",
    }
    for name, args in COMMANDS.items():
        say(f"start-up: {name}")
        out["commands"][name] = command(args)
    say("start-up: python -m polevault.warm (parallel processes)")
    with tempfile.TemporaryDirectory() as cache_dir:
        wall, cpu = _timed(["-m", "polevault.warm"], cache_dir)
    out["warm_cache"] = {"wall_s": wall, "cpu_s": cpu, "cores": os.cpu_count()}
    return out


def lines(res: dict) -> list[str]:
    """The start-up rows of the printed table."""
    rows = [
        f"start-up {name}: cold {s['cold_s']:.1f} s (CPU {s['cold_cpu_s']:.1f} s), warm {s['warm_median_s']:.2f} s "
        f"(CPU {s['warm_median_cpu_s']:.2f} s)"
        for name, s in res["commands"].items()
    ]
    w = res["warm_cache"]
    rows.append(f"start-up: filling the cache (python -m polevault.warm) {w['wall_s']:.1f} s (CPU {w['cpu_s']:.1f} s)")
    return rows


def main() -> int:
    res = measure(standalone.say)
    return standalone.report("startup", res, lines(res))


if __name__ == "__main__":
    sys.exit(main())
