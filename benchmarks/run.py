"""``make bench``: polevault against its peers, side by side in one process; prints a table, writes
results.json and accuracy_cost.png.  Timings are medians of repeats after a warm-up, side by side in one run.

Workload W: eps0 = 0.1, theta0 = pi/6, vartheta0 the takeoff solution, sigma = 5 % on eps and
vartheta0, spring mode on [0, tau_f nominal], RK4 dt = 1e-3, moments of x and y on 101 points.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np

import polevault as pv
from polevault.model import integrate, kernels, trajectory
from polevault.uncertainty import collocation as quadrature
from polevault.uncertainty import moments, study

from . import distributed, peers, startup, takeoff_map, vaulter, vaulter_questions
from . import sobol as sobol_bench
from . import sweep as sweep_bench

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
SIGMA = 0.05
#: seeds of each Monte Carlo size in the accuracy figure (one seed's error is a random draw about n^-1/2)
MC_SEEDS = 5


def median_time(fn, repeats: int, warm: bool = True) -> tuple[float, object]:
    """(median wall time of ``repeats`` calls, the last result); ``warm`` first calls once untimed
    (JIT compile or cache load; pointless for pure-Python peers)."""
    if warm:
        fn()
    out = []
    for _ in range(repeats):
        t = time.perf_counter()
        result = fn()
        out.append(time.perf_counter() - t)
    return statistics.median(out), result


@numba.njit(nogil=True)
def _floor_block(times, eps, x, y, xd, yd, w):
    for k in range(times.shape[0] - 1):
        kernels.step_block_lifted(times[k + 1] - times[k], eps, x, y, xd, yd, w)


@numba.njit(parallel=True)
def _floor(times, n_blocks, block):
    for b in numba.prange(n_blocks):
        x = np.full(block, 0.8660254037844386)
        y = np.full(block, 0.5)
        xd = np.full(block, -0.43)
        yd = np.zeros(block)
        eps = np.full(block, 0.1)
        w = np.ones(block)
        _floor_block(times, eps, x, y, xd, yd, w)


def machine() -> dict:
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "numba_threads": numba.config.NUMBA_NUM_THREADS,
    }


def _child(code: str, env: dict | None = None) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={**os.environ, **(env or {})},
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--ivp-n", type=int, default=200, help="samples for the solve_ivp loop (scaled to 3000)")
    ap.add_argument("--quick", action="store_true", help="smaller scaling and accuracy sweeps")
    args = ap.parse_args(argv)
    res: dict = {
        "machine": machine(),
        "workload": "W: eps0=0.1, theta0=pi/6, vartheta0 ideal, sigma=5% on eps and "
        "vartheta0, spring mode, horizon tau_f, RK4 dt=1e-3, 101 grid points",
    }
    say = lambda m: print(f"[bench] {m}", file=sys.stderr, flush=True)  # noqa: E731

    tk = pv.solve_takeoff()
    v0 = tk.vartheta0
    W = dict(vartheta0=v0)
    prob = study.Study(
        SIGMA, eps=0.1, theta0=math.pi / 6, vartheta0=v0, random=("eps", "vartheta0"), t=None, mode="spring", dt=1e-3
    )
    times, index = integrate.grid_times(prob.t, prob.dt)
    steps = len(times) - 1
    n = 3000
    params = study.draw_range(prob, 0, 0, n)  # the samples of monte_carlo's default seed 0
    ref = pv.monte_carlo(SIGMA, n, **W)

    # ---- 1. Monte Carlo against the peers -------------------------------------------------------------
    say("Monte Carlo n = 3000 against the peers")
    rows = []
    # polevault and the floor interleaved, so both see the same machine state
    block = moments.BLOCK  # the floor integrates the same blocks of samples as monte_carlo
    n_blocks = math.ceil(n / block)
    pv.monte_carlo(SIGMA, n, **W)
    _floor(times, n_blocks, block)
    pv_times, floor_times = [], []
    for _ in range(3 * args.repeats):
        t = time.perf_counter()
        pv.monte_carlo(SIGMA, n, **W)
        pv_times.append(time.perf_counter() - t)
        t = time.perf_counter()
        _floor(times, n_blocks, block)
        floor_times.append(time.perf_counter() - t)
    t_pv, t_floor = statistics.median(pv_times), statistics.median(floor_times)
    rows.append(("polevault monte_carlo", n, t_pv))
    t_nj, out_nj = median_time(lambda: peers.njit_polar(params, times, index), args.repeats)
    rows.append(("njit(parallel) polar RK4, math.sin/cos", n, t_nj))
    t_np, out_np = median_time(lambda: peers.numpy_rk4(params, times, index), max(1, args.repeats // 3))
    rows.append(("NumPy RK4 vectorised across samples", n, t_np))
    peer_outputs = {"njit_polar": out_nj, "numpy_rk4": out_np}
    try:
        import jax  # noqa: F401  (optional: the `bench` extra)
    except ImportError:
        say("jax not installed: no JAX row (pip install jax, or the `bench` extra)")
    else:
        t_jax, peer_outputs["jax_vmap_rk4"] = median_time(
            lambda: peers.jax_vmap_rk4(params, times, index), args.repeats
        )
        rows.append(("JAX vmap + lax.scan RK4, float64, CPU, jit", n, t_jax))
    m = args.ivp_n
    t_ivp_m, _ = median_time(lambda: peers.solve_ivp_loop(params[:m], prob.t), 1, warm=False)
    t_ivp = t_ivp_m * n / m
    rows.append((f"solve_ivp RK45 loop (n={m}, scaled to 3000)", n, t_ivp))
    # the peers compute the same moments (sanity: they integrate the same equations)
    checks = {}
    for name, (mx, sx, my, sy) in peer_outputs.items():
        checks[name] = float(
            max(
                np.max(np.abs(sy - ref.std_y)),
                np.max(np.abs(my - ref.mean_y)),
                np.max(np.abs(sx - ref.std_x)),
                np.max(np.abs(mx - ref.mean_x)),
            )
        )
    res["peer_agreement_max_abs"] = checks

    # the floor: the generated block step alone, L1-resident blocks of moments.BLOCK, both cores, no
    # checks, no recording, no statistics: the arithmetic of the trig-free RK4 step itself
    floor_ns = t_floor / (n_blocks * block * steps) * 1e9
    pv_ns = t_pv / (n * steps) * 1e9
    res["mc"] = {
        "rows": [
            {
                "method": a,
                "n": b,
                "median_s": c,
                "ratio_to_polevault": c / t_pv,
                "ns_per_sample_step": c / (b * steps) * 1e9,
            }
            for a, b, c in rows
        ],
        "floor_ns_per_sample_step": floor_ns,
        "polevault_over_floor": pv_ns / floor_ns,
        "ratio_of_medians_of_interleaved_runs": True,
        "steps": steps,
    }

    # ---- 2. perturbation cost -------------------------------------------------------------------------
    say("perturbation cost")
    eps0, v0_, th0 = prob.p0

    def nominal():  # the nominal trajectory's outputs on the grid: what PM integrates, without sensitivities
        trajectory.spring_outputs(prob.t, eps=eps0, theta0=th0, vartheta0=v0_, dt=prob.dt)

    # interleaved, so every method sees the same machine state (this VM's speed drifts by up to 2x);
    # spring and release Monte Carlo are timed here too, for section 5
    def timed_nominal() -> float:
        t = time.perf_counter()
        nominal()
        return time.perf_counter() - t

    calls = {
        "nominal": timed_nominal,
        "pm1": lambda: pv.perturbation(SIGMA, order=1, **W).elapsed_s,
        "pm2": lambda: pv.perturbation(SIGMA, order=2, **W).elapsed_s,
        "mc": lambda: pv.monte_carlo(SIGMA, n, **W).elapsed_s,
        "mc_release": lambda: pv.monte_carlo(SIGMA, n, mode="release", t=prob.t, **W).elapsed_s,
    }
    for call in calls.values():
        call()  # warm-up
    samples: dict = {k: [] for k in calls}
    for _ in range(3 * args.repeats):
        for k, call in calls.items():
            samples[k].append(call())
    med = {k: statistics.median(v) for k, v in samples.items()}
    t_nom, pm1, pm2, mc_el = med["nominal"], med["pm1"], med["pm2"], med["mc"]
    res["pm"] = {
        "nominal_trajectory_s": t_nom,
        "pm1_s": pm1,
        "pm2_s": pm2,
        "mc3000_s": mc_el,
        "pm1_over_nominal": pm1 / t_nom,
        "mc_over_pm1": mc_el / pm1,
        "pm2_over_pm1": pm2 / pm1,
    }

    # ---- 3. scaling and memory ------------------------------------------------------------------------
    say("scaling in n (subprocesses for peak memory)")
    ns = [1000, 10000, 100000] if args.quick else [1000, 10000, 100000, 1000000]
    scale = []
    for k in ns:
        # median of 3 runs of each size (one run of a second or more can catch a slow phase of this VM)
        code = (
            "import json, resource, statistics, polevault as pv\n"
            f"pv.monte_carlo({SIGMA}, 1000, vartheta0={v0!r})\n"
            f"s = statistics.median(pv.monte_carlo({SIGMA}, {k}, vartheta0={v0!r}).elapsed_s for _ in range(3))\n"
            "print(json.dumps({'s': s, 'rss_mb': resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))"
        )
        scale.append({"n": k, **_child(code)})
    slope = float(np.polyfit(np.log([s["n"] for s in scale[1:]]), np.log([s["s"] for s in scale[1:]]), 1)[0])
    runs: dict = {1: [], 2: []}
    for th in (1, 2):
        pv.monte_carlo(SIGMA, 50000, threads=th, **W)  # warm-up: both threads awake
    for _ in range(9):  # interleaved, so both see the same machine state
        for th in (1, 2):
            runs[th].append(pv.monte_carlo(SIGMA, 50000, threads=th, **W).elapsed_s)
    nthreads = {th: statistics.median(v) for th, v in runs.items()}
    res["scaling"] = {
        "runs": scale,
        "loglog_slope_1e4_up": slope,
        "rss_spread_mb": max(s["rss_mb"] for s in scale) - min(s["rss_mb"] for s in scale),
        "threads_s": nthreads,
        "speedup_2_threads": nthreads[1] / nthreads[2],
    }

    # ---- 4. start-up: cold (empty Numba cache) and warm CLI commands, in benchmarks/startup.py ------------
    res["startup"] = startup.measure(say)
    res["vaulter"] = vaulter.measure(say)  # the SI layer, in benchmarks/vaulter.py

    # ---- 5. release mode ------------------------------------------------------------------------------
    t_rel = med["mc_release"]  # timed interleaved with spring mode in section 2
    res["release"] = {"spring_s": mc_el, "release_s": t_rel, "ratio": t_rel / mc_el}

    # ---- 6. takeoff maps: benchmarks/takeoff_map.py ---------------------------------------------------
    res["takeoff_map"] = takeoff_map.measure(say)
    # ---- 7. Sobol indices and non-Gaussian inputs, in benchmarks/sobol.py -----------------------------------
    res["sobol"] = sobol_bench.measure(say, repeats=max(3, args.repeats // 2))

    # ---- 8. accuracy per cost --------------------------------------------------------------------------
    say("accuracy against cost (reference: collocation q = 12, checked against MC n = 1e6)")
    res["accuracy"] = accuracy(prob, v0, quick=args.quick, pm_cost={1: pm1 / t_nom, 2: pm2 / t_nom})

    # ---- 9. sweep throughput (grid points per second, local and on a 2-worker LocalCluster) ------------------
    res["sweep"] = sweep_bench.measure(say, side=6 if args.quick else sweep_bench.SIDE)
    # ---- 10. the vaulter's questions: robust plant angle and clearance probability ----------------------
    res["vaulter_questions"] = vaulter_questions.measure(say, args.repeats)
    # ---- 11. Monte Carlo on a Dask LocalCluster, in benchmarks/distributed.py ---------------------------
    res["distributed"] = distributed.measure(say)

    (HERE / "results.json").write_text(json.dumps(res, indent=2, default=float))
    print_table(res)
    return 0


def accuracy(prob, v0: float, *, quick: bool, pm_cost: dict) -> dict:
    """Error of std_y against collocation q = 12 for every method and its cost in model runs; PM's cost
    (``pm_cost``, order -> nominal trajectories) is the ratio of the medians of section 2, as in the table."""
    W = dict(vartheta0=v0)
    ref = pv.collocation(SIGMA, q=12, **W)
    big = pv.monte_carlo(SIGMA, 100000 if quick else 1000000, seed=11, **W)
    inside = np.abs(ref.std_y - big.std_y) <= 4 * big.se["std_y"] + 1e-12
    scale = float(np.max(ref.std_y))

    def err(r):
        return float(np.max(np.abs(r.std_y - ref.std_y)) / scale)

    out = {
        "reference": "gh12",
        "reference_vs_mc_within_4se_fraction": float(inside.mean()),
        "mc_n_reference": big.n,
        "metric": "max_t |std_y - ref| / max_t ref std_y",
        "series": {},
    }
    mc = []
    for n in (100, 300, 1000, 3000, 10000, 30000, 100000):
        e = [err(pv.monte_carlo(SIGMA, n, seed=s, **W)) for s in range(MC_SEEDS)]
        mc.append({"runs": n, "error": statistics.median(e), "min": min(e), "max": max(e), "errors": e})
    out["series"][f"Monte Carlo (median of {MC_SEEDS} seeds)"] = mc
    for order in (1, 2):
        r = pv.perturbation(SIGMA, order=order, **W)
        out["series"][f"PM{order}"] = [
            {
                "runs": pm_cost[order],
                "error": err(r),
                "note": "runs = cost in nominal trajectories (medians of section 2)",
            }
        ]
    out["series"]["Gauss-Hermite collocation"] = [
        {"runs": q * q, "q": q, "error": err(pv.collocation(SIGMA, q=q, **W))} for q in range(2, 10)
    ]
    try:
        import chaospy  # noqa: F401
    except ImportError:
        out["series"]["chaospy PCE"] = "chaospy not installed"
    else:
        pce = []

        def evaluate(params):  # std_y needs y on the grid only; a failed node raises
            return quadrature.node_outputs(prob, params)["y"]

        for order in range(1, 7):
            mean, std, runs = peers.chaospy_pce(order, prob, evaluate)
            pce.append({"runs": runs, "order": order, "error": float(np.max(np.abs(std - ref.std_y)) / scale)})
        out["series"]["chaospy PCE (pseudo-spectral)"] = pce
    plot_accuracy(out)
    return out


def plot_accuracy(acc: dict) -> None:
    """Write :func:`accuracy_figure` into benchmarks/accuracy_cost.png."""
    import matplotlib.pyplot as plt

    fig = accuracy_figure(acc)
    fig.savefig(HERE / "accuracy_cost.png", dpi=120)
    plt.close(fig)


def accuracy_figure(acc: dict):
    """Error against cost of each series of ``acc`` (from :func:`accuracy`); Monte Carlo's median over its
    seeds, their range and the n^-1/2 line through the medians."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5.4))
    for k, ((name, pts), marker) in enumerate(zip(acc["series"].items(), "osD^v")):
        if isinstance(pts, str):
            continue
        runs = np.array([p["runs"] for p in pts], dtype=float)
        ax.loglog(runs, [max(p["error"], 1e-16) for p in pts], marker=marker, color=f"C{k}", label=name)
        if "min" in pts[0]:  # Monte Carlo: one run's error is random; its spread over the seeds, and the slope
            ax.fill_between(
                runs,
                [max(p["min"], 1e-16) for p in pts],
                [p["max"] for p in pts],
                color=f"C{k}",
                alpha=0.2,
                lw=0,
                label=f"Monte Carlo: range over {len(pts[0]['errors'])} seeds",
            )
            # the expected n^-1/2 through the medians (least squares in log-log with the slope fixed)
            c = math.exp(np.mean(np.log([p["error"] for p in pts]) + 0.5 * np.log(runs)))
            ax.loglog(
                runs, c / np.sqrt(runs), color=f"C{k}", ls=":", lw=1, label=r"$\propto n^{-1/2}$ (Monte Carlo's rate)"
            )
    ax.set_xlabel("model runs (PM: cost in nominal trajectories)")
    ax.set_ylabel("max relative error of std y(t)")
    ax.set_title(
        "accuracy against cost, workload W (sigma = 5 %)\nMonte Carlo's error is random: median and range over seeds",
        fontsize=10,
    )
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def print_table(res: dict) -> None:
    mc = res["mc"]
    print(
        f"\nMonte Carlo on W (n = 3000, {mc['steps']} RK4 steps), {res['machine']['cpu']}, "
        f"{res['machine']['cores']} cores"
    )
    print(f"  {'method':<46} {'n':>6} {'median s':>10} {'ratio':>8} {'ns/sample-step':>15}")
    for row in mc["rows"]:
        print(
            f"  {row['method']:<46} {row['n']:>6} {row['median_s']:>10.4f} {row['ratio_to_polevault']:>8.1f} "
            f"{row['ns_per_sample_step']:>15.2f}"
        )
    agree = ", ".join(f"{k} {v:.1e}" for k, v in res["peer_agreement_max_abs"].items())
    print(f"  peers' moments against polevault's (max abs difference): {agree}")
    print(
        f"  floor (generated block step alone, both cores): {mc['floor_ns_per_sample_step']:.2f} ns/sample-step; "
        f"polevault / floor = {mc['polevault_over_floor']:.2f}"
    )
    pm = res["pm"]
    print(
        f"perturbation: PM1 {pm['pm1_s'] * 1e3:.2f} ms = {pm['pm1_over_nominal']:.2f} x nominal trajectory "
        f"({pm['nominal_trajectory_s'] * 1e3:.2f} ms); MC/PM1 = {pm['mc_over_pm1']:.1f}; PM2/PM1 = {pm['pm2_over_pm1']:.2f}"
    )
    sc = res["scaling"]
    print(
        f"scaling: log-log slope {sc['loglog_slope_1e4_up']:.3f}; peak RSS spread {sc['rss_spread_mb']:.1f} MB "
        f"over n = {[r['n'] for r in sc['runs']]}; 2 threads / 1 thread = {sc['speedup_2_threads']:.2f}"
    )
    print("\n".join(startup.lines(res["startup"])))
    print("\n".join(vaulter.lines(res["vaulter"])))
    print(f"release mode / spring mode = {res['release']['ratio']:.2f}")
    print("\n".join(sweep_bench.lines(res["sweep"])))
    print("\n".join(takeoff_map.lines(res["takeoff_map"])))
    print("\n".join(sobol_bench.lines(res["sobol"])))
    print("\n".join(vaulter_questions.lines(res["vaulter_questions"])))
    print("\n".join(distributed.lines(res["distributed"])))
    print("accuracy (max relative error of std_y):")
    for name, pts in res["accuracy"]["series"].items():
        if isinstance(pts, str):
            print(f"  {name}: {pts}")
            continue
        print(f"  {name}: " + ", ".join(f"{p['runs']:.3g} runs -> {p['error']:.1e}" for p in pts))
