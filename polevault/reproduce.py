"""The paper's reproduction, the main job: figures 2-8 (Figs. 6-8 beyond the paper: the apex distribution and
the Sobol indices), Table 2, a summary and a plain report."""

from __future__ import annotations

import csv
import json
import math
import statistics
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from .model import parameters
from .model.takeoff import solve_takeoff
from .plots import figures
from .plots import sobol as sobol_plots
from .runtime import outputs, validate
from .uncertainty import moments
from .uncertainty.collocation import collocation
from .uncertainty.montecarlo import monte_carlo, release_samples
from .uncertainty.perturbation import perturbation
from .uncertainty.sobol import sobol
from .uncertainty.study import CoreKeywords

SIGMAS = (0.05, 0.10)
SOBOL_Q = 7  # collocation nodes per parameter of the Sobol section (49 runs for the paper's two parameters)
PAPER = {"vartheta0": 0.432, "tau_f": 3.337, "h": 1.191, "mc_cpu_s": 45.45, "n": 3000}
FIGURES = ("fig2.png", "fig3.png", "fig4.png", "fig5.png", "fig6.png", "fig7.png", "fig8.png")
#: everything ``reproduce`` writes into its output directory
FILES = FIGURES + ("table2.csv", "summary.json", "report.md")


def _max_rel(a: np.ndarray, b: np.ndarray, floor: float) -> float:
    """max |a - b| / max(|b|, floor) over the grid."""
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), floor)))


def _timed(fn, repeats: int):
    first_start = time.perf_counter()
    result = fn()
    first = time.perf_counter() - first_start
    walls, cpus = [], []
    for _ in range(repeats):
        w, c = time.perf_counter(), time.process_time()
        fn()
        walls.append(time.perf_counter() - w)
        cpus.append(time.process_time() - c)
    return result, first, statistics.median(walls), statistics.median(cpus)


def reproduce(
    out: str | Path = "out",
    *,
    n: int = 3000,
    seed: int = 0,
    dt: float = 1e-3,
    repeats: int = 5,
    progress: Callable[[str], None] | None = None,
    vaulter: str | None = None,
) -> dict:
    """Run the reproduction into ``out``; returns the summary (also written as summary.json).

    ``vaulter`` (a :meth:`~polevault.Vaulter.preset` name) adds the results in metres and seconds for that
    athlete beside measurements of real vaults (:mod:`polevault.athlete.reality`) to the report and the summary.

    The arguments and ``out`` are checked before anything is computed; the files (:data:`FILES`) are
    written under temporary names and renamed together at the end, so an interrupted or failed run
    leaves ``out`` as it was.
    """
    n = validate.integer("n", n, 2)
    seed = validate.integer("seed", seed, 0)
    dt = validate.dt(dt)
    repeats = validate.integer("repeats", repeats, 1)
    if vaulter is not None:
        from .athlete.vaulter import PRESETS

        validate.choice("vaulter", vaulter, PRESETS)
    out = Path(out)
    outputs.check_files(out, FILES, "out")
    with outputs.staged() as stage:
        return _reproduce(out, stage, n, seed, dt, repeats, progress or (lambda _msg: None), vaulter)


def _reproduce(
    out: Path,
    stage: outputs.Stage,
    n: int,
    seed: int,
    dt: float,
    repeats: int,
    say: Callable[[str], None],
    vaulter: str | None = None,
) -> dict:
    t_start = time.perf_counter()

    say("takeoff: solving the boundary-value problem")
    tk = solve_takeoff(parameters.PAPER["eps"], parameters.PAPER["theta0"], dt=dt)
    figures.save(
        figures.trajectory_figure(eps=tk.eps, theta0=tk.theta0, vartheta0=tk.vartheta0), out / "fig2.png", stage=stage
    )
    common = CoreKeywords(eps=tk.eps, theta0=tk.theta0, vartheta0=tk.vartheta0, dt=dt)

    say(f"table 2: CPU time, median of {repeats} repeats after warm-up")
    rows, timed_results = _table2(out, stage, common, n, seed, repeats)
    spring, release, hist = _both_sigmas(timed_results, common, n, seed, say)

    say("figures 3-6")
    figures.save(figures.band_figure(spring[0.05], "x"), out / "fig3.png", stage=stage)
    figures.save(figures.band_figure(spring[0.05], "y"), out / "fig4.png", stage=stage)
    figures.save(figures.std_figure(spring), out / "fig5.png", stage=stage)
    figures.save(figures.apex_figure(hist, release), out / "fig6.png", stage=stage)

    say(f"Sobol indices: collocation q = {SOBOL_Q}, release mode, sigma = 5 %")
    sob = sobol(0.05, method="collocation", q=SOBOL_Q, mode="release", **common)
    figures.save(sobol_plots.time_figure(sob), out / "fig7.png", stage=stage)
    figures.save(sobol_plots.bar_figure(sob), out / "fig8.png", stage=stage)

    summary: dict[str, Any] = {
        "takeoff": tk.to_dict(),
        "paper": PAPER,
        "n": n,
        "seed": seed,
        "dt": dt,
        "spring": {f"{sigma:g}": _spring_entry(spring[sigma]) for sigma in SIGMAS},
        "release": {f"{sigma:g}": _release_entry(release[sigma]) for sigma in SIGMAS},
        "table2": rows,
        "sobol": {"method": sob.method, "q": sob.q, "runs": sob.n, "elapsed_s": sob.elapsed_s, "table": sob.table()},
    }
    text = report(summary)
    if vaulter is not None:
        from .athlete import reality

        say(f"the model against real vaults, for {vaulter}")
        summary["reality"] = reality.reality(vaulter)
        text += "\n" + reality.report(summary["reality"])
    summary["elapsed_s"] = time.perf_counter() - t_start
    stage.write_text(out / "summary.json", json.dumps(moments.plain(summary), indent=2))
    stage.write_text(out / "report.md", text)
    say(f"done in {summary['elapsed_s']:.1f} s: {out}/")
    return summary


def _table2(
    out: Path, stage: outputs.Stage, common: CoreKeywords, n: int, seed: int, repeats: int
) -> tuple[list, dict]:
    """Table 2 (each method timed, written as table2.csv): its rows, and the sigma = 5 % spring-mode
    results, reused by the figures instead of recomputed."""
    rows = []
    timed_results = {}
    for key, label, fn in (
        ("mc", f"Monte Carlo (n = {n})", lambda: monte_carlo(0.05, n, seed=seed, **common)),
        ("pm1", "perturbation, order 1", lambda: perturbation(0.05, order=1, **common)),
        ("pm2", "perturbation, order 2", lambda: perturbation(0.05, order=2, **common)),
        ("gh5", "collocation, Gauss-Hermite q = 5 (25 runs)", lambda: collocation(0.05, q=5, **common)),
    ):
        timed_results[key], first, wall, cpu = _timed(fn, repeats)
        rows.append(
            {
                "method": label,
                "wall_median_s": wall,
                "cpu_median_s": cpu,
                "first_call_s": first,
                "jit_compile_s": max(first - wall, 0.0),  # compile or cache load
                "paper_cpu_s": PAPER["mc_cpu_s"] if label.startswith("Monte") else "",
            }
        )
    with stage.open(out / "table2.csv", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})
    return rows, timed_results


def _both_sigmas(timed_results: dict, common: CoreKeywords, n: int, seed: int, say: Callable[[str], None]):
    """Per sigma of :data:`SIGMAS`: the spring-mode and release-mode results of every method, and the
    release samples of Monte Carlo (Fig. 6's histogram)."""
    spring, release, hist = {}, {}, {}
    for sigma in SIGMAS:
        say(f"sigma = {sigma:.0%}: Monte Carlo (n = {n}) and perturbation, spring mode")
        spring[sigma] = (
            timed_results
            if sigma == 0.05
            else {
                "mc": monte_carlo(sigma, n, seed=seed, **common),
                "pm1": perturbation(sigma, order=1, **common),
                "pm2": perturbation(sigma, order=2, **common),
                "gh5": collocation(sigma, q=5, **common),
            }
        )
        say(f"sigma = {sigma:.0%}: release mode (each sample releases at its own tau_f)")
        release[sigma] = {
            "mc": monte_carlo(sigma, n, seed=seed, mode="release", **common),
            "pm1": perturbation(sigma, order=1, mode="release", **common),
            "pm2": perturbation(sigma, order=2, mode="release", **common),
            "gh5": collocation(sigma, q=5, mode="release", **common),
        }
        hist[sigma], _ = release_samples(sigma, n, seed=seed, **common)
    return spring, release, hist


def _spring_entry(results: dict) -> dict:
    """The summary of one sigma in spring mode: each method's largest differences from Monte Carlo."""
    mc = results["mc"]
    entry = {}
    for m in ("pm1", "pm2", "gh5"):
        pm = results[m]
        entry[m] = {
            "max_rel_diff_mean_x": _max_rel(pm.mean_x, mc.mean_x, 1e-3),
            "max_rel_diff_mean_y": _max_rel(pm.mean_y, mc.mean_y, 1e-3),
            "max_rel_diff_std_x": _max_rel(pm.std_x[1:], mc.std_x[1:], 1e-3),
            "max_rel_diff_std_y": _max_rel(pm.std_y[1:], mc.std_y[1:], 1e-3),
            "elapsed_s": pm.elapsed_s,
        }
    entry["mc"] = {"elapsed_s": mc.elapsed_s, "n_failed": mc.n_failed, "failures": mc.failures}
    return entry


def _release_entry(results: dict) -> dict:
    """The summary of one sigma in release mode: each method's release outcomes and variance shares."""
    return {
        m: {
            "release": r.release,
            "n_failed": r.n_failed,
            "shares": {k: {o: v for o, v in d.items() if o not in ("x", "y")} for k, d in (r.shares or {}).items()}
            or None,
        }
        for m, r in results.items()
    }


def _sobol_section(s: dict) -> list[str]:
    """Global sensitivity: the Sobol indices of the release outcomes beside PM1's linear shares."""
    sob = s.get("sobol")
    if not sob:
        return []
    pm1 = s["release"]["0.05"].get("pm1", {}).get("shares") or {}
    lines = [
        "## Global sensitivity: Sobol indices (release mode, sigma = 5 %)",
        "",
        f"Polynomial chaos on the Gauss-Hermite rule, q = {sob['q']} nodes per parameter ({sob['runs']} runs, "
        f"{sob['elapsed_s'] * 1e3:.0f} ms). First order: the share of the variance a parameter explains alone; "
        "total: with its interactions. The PM1 share is the linearised first-order index.",
        "",
        "| outcome | parameter | first order | total | PM1 share |",
        "|---|---|---|---|---|",
    ]
    for row in sob["table"]:
        share = pm1.get(row["param"], {}).get(row["output"])
        lines.append(
            f"| {row['output']} | {row['param']} | {row['first']:.4f} | {row['total']:.4f} | "
            f"{'' if share is None else f'{share:.4f}'} |"
        )
    lines += [
        "",
        "The totals exceed the first-order indices by the interactions, which the linearisation cannot see.",
        "",
        f"Fig. 7 leaves out (shaded grey) the times where the variance of x or y is below "
        f"{sobol_plots.VARIANCE_FLOOR:g} of its largest: at "
        "tau = 0 every vault starts at the plant, the variance is zero and the indices (ratios of variances) are "
        "undefined.",
        "",
        "![Fig. 7](fig7.png)",
        "",
        "![Fig. 8](fig8.png)",
        "",
    ]
    return lines


def report(s: dict) -> str:
    """The reproduction in plain words beside the paper's claims."""
    lines = _takeoff_section(s)
    lines += _agreement_section(s)
    lines += _release_section(s)
    lines += _sobol_section(s)
    lines += _table2_section(s)
    return "\n".join(lines)


def _takeoff_section(s: dict) -> list[str]:
    """The report's title, the takeoff beside the paper's (Fig. 2) and the errata of the paper's equations."""
    tk = s["takeoff"]
    return [
        '# Reproduction of "The Perturbation Method for Dynamic Analysis of Pole Vaulting"',
        "",
        f"Generated by `polevault reproduce` (n = {s['n']}, seed = {s['seed']}, RK4 dt = {s['dt']}).",
        "",
        "## Takeoff (Section 2, Fig. 2)",
        "",
        "| quantity | paper | polevault | note |",
        "|---|---|---|---|",
        f"| run-up speed vartheta0 | 0.432 | {tk['vartheta0']:.4f} | Newton shooting on x'(tau_f) = 0, {tk['iterations']} iterations |",
        f"| release time tau_f | 3.337 | {tk['release_time']:.4f} | the paper's value comes from coarse fixed steps taking the first step past r = 1; the event located inside the step converges to 3.323 |",
        f'| "maximum height" h | 1.191 | {tk["spring_peak_height"]:.4f} (spring peak at tau = {tk["spring_peak_time"]:.2f}) | the paper\'s h is the peak of y if the mass **stays on the spring** |',
        f"| free-flight apex | - | {tk['apex_height']:.4f} | after the ideal release; equals vartheta0^2/(2 eps) + sin(theta0) |",
        "",
        "![Fig. 2](fig2.png)",
        "",
        "## Errata the derivation corrects",
        "",
        "- Eq. (1)/(4): the gravity term of the theta equation is -(eps/r) cos(theta) (theta from the horizontal, y = r sin(theta) is height); the paper prints sin(theta).",
        "- Eq. (7): the release condition is r(tau_f) = 1, not r'(tau_f) = 1.",
        "- Eq. (15): x^n = r^n cos(theta) - r theta^n sin(theta) (the paper prints +).",
        "- Eq. (19): the two parameters use independent normals aleph_1, aleph_2.",
        "",
    ]


def _agreement_section(s: dict) -> list[str]:
    """Monte Carlo against the perturbation method and collocation, spring mode (Figs. 3-5)."""
    lines = [
        "## Monte Carlo against the perturbation method (Section 4, Figs. 3-5)",
        "",
        "Spring mode, as the paper plots: every sample stays on the spring over [0, tau_f nominal].",
        "Largest relative differences from Monte Carlo over the grid (std differences exclude t = 0, where both are 0):",
        "",
        "| sigma | method | mean x | mean y | std x | std y |",
        "|---|---|---|---|---|---|",
    ]
    for sigma, entry in s["spring"].items():
        for m in ("pm1", "pm2", "gh5"):
            e = entry[m]
            lines.append(
                f"| {float(sigma):.0%} | {m.upper()} | {e['max_rel_diff_mean_x']:.2%} | {e['max_rel_diff_mean_y']:.2%} | "
                f"{e['max_rel_diff_std_x']:.2%} | {e['max_rel_diff_std_y']:.2%} |"
            )
    lines += [
        "",
        f"With n = {s['n']} the Monte Carlo standard error of a standard deviation is about "
        f"{1 / math.sqrt(2 * (s['n'] - 1)):.1%} of it, so differences of that size are Monte Carlo noise, not PM error. "
        "As the paper says, the agreement degrades as sigma grows; the second-order method corrects the mean. "
        "GH5 is Gauss-Hermite collocation with 5 nodes per parameter (25 deterministic runs); it converges "
        "spectrally (`make bench` shows q = 9 agreeing with q = 12 to 1e-14), so its row is the best estimate of "
        "the truth and its difference from Monte Carlo is Monte Carlo's own error.",
        "",
        "![Fig. 3](fig3.png)",
        "",
        "![Fig. 4](fig4.png)",
        "",
        "![Fig. 5](fig5.png)",
        "",
    ]
    return lines


def _release_section(s: dict) -> list[str]:
    """The release outcomes of every method (Fig. 6)."""
    lines = [
        "## Performance of the vault (release mode)",
        "",
        "Each sample releases at its own tau_f and flies. Mean +- std of the outcomes:",
        "",
        "| sigma | method | tau_f | apex h | x'_f | share of eps in Var h |",
        "|---|---|---|---|---|---|",
    ]
    for sigma, entry in s["release"].items():
        for m, r in entry.items():
            rel = r["release"]
            share = r["shares"]["eps"]["apex"] if r.get("shares") else None
            lines.append(
                f"| {float(sigma):.0%} | {m.upper()} | {rel['tau_f'][0]:.4f} +- {rel['tau_f'][1]:.4f} | "
                f"{rel['apex'][0]:.4f} +- {rel['apex'][1]:.4f} | {rel['xdot_f'][0]:.4f} +- {rel['xdot_f'][1]:.4f} | "
                f"{'' if share is None else f'{share:.3f}'} |"
            )
    lines += [
        "",
        "At the ideal takeoff h = vartheta0^2/(2 eps) + sin(theta0), so with equal relative sigma the first-order "
        "share of eps in the apex variance is exactly 0.2; the PM1 column shows it.",
        "",
        "![Fig. 6](fig6.png)",
        "",
    ]
    return lines


def _table2_section(s: dict) -> list[str]:
    """Table 2: the computing time of each method, against the paper's Monte Carlo."""
    t2 = {row["method"]: row for row in s["table2"]}
    mc_row = next(v for k, v in t2.items() if k.startswith("Monte"))
    pm1_row = t2["perturbation, order 1"]
    lines = [
        "## Table 2: computing time",
        "",
        "| method | wall (median) | CPU (median) | first call | JIT compile | paper CPU |",
        "|---|---|---|---|---|---|",
    ]
    for row in s["table2"]:
        lines.append(
            f"| {row['method']} | {row['wall_median_s']:.4f} s | {row['cpu_median_s']:.4f} s | "
            f"{row['first_call_s']:.3f} s | {row['jit_compile_s']:.3f} s | {row['paper_cpu_s'] or '-'} |"
        )
    lines += [
        "",
        f"The paper's Monte Carlo took 45.45 s of CPU; here it takes {mc_row['wall_median_s']:.3f} s wall, and the "
        f"first-order perturbation method {pm1_row['wall_median_s'] * 1e3:.1f} ms.",
        "",
    ]
    return lines
