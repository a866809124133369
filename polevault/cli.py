"""Command line: ``polevault <command>`` (also ``python -m polevault``)."""
from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np


def angle(text: str) -> float:
    """An angle in radians, or in degrees with a ``deg`` suffix ("30deg")."""
    t = text.strip().lower()
    try:
        if t.endswith("deg"):
            return math.radians(float(t[:-3]))
        if t.endswith("°"):
            return math.radians(float(t[:-1]))
        return float(t)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an angle such as 30deg or 0.5236 (rad), got {text!r}") from None


def _table(rows: list[tuple[str, str]]) -> str:
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"  {k:<{width}}  {v}" for k, v in rows)


def _cmd_takeoff(args) -> int:
    from .takeoff import solve_takeoff

    res = solve_takeoff(args.eps, args.theta0, unknown=args.unknown, vartheta0=args.vartheta0, dt=args.dt,
                        t_max=args.t_max)
    if args.json:
        print(json.dumps(res.to_dict(), indent=2, default=float))
    else:
        rel = res.release
        print(f"ideal takeoff (x' = 0 at release), solved for {res.unknown}:")
        print(_table([
            ("eps", f"{res.eps:.6g}"),
            ("theta0", f"{res.theta0:.6f} rad ({math.degrees(res.theta0):.4f} deg)"),
            ("vartheta0", f"{res.vartheta0:.6f}"),
            ("release time tau_f", f"{res.release_time:.6f}"),
            ("release x, y", f"{rel['x']:.6f}, {rel['y']:.6f}"),
            ("release x', y'", f"{rel['xdot']:.3e}, {rel['ydot']:.6f}"),
            ("free-flight apex h", f"{res.apex_height:.6f} at tau = {res.apex_time:.4f}"),
            ("spring peak (paper's h)", f"{res.spring_peak_height:.6f} at tau = {res.spring_peak_time:.4f}"),
            ("Newton iterations", f"{res.iterations} (|x'_f|: {', '.join(f'{r:.1e}' for r in res.residuals)})"),
        ] + ([(f"other {res.unknown} found", ", ".join(f"{u:.6g}" for u in res.other_roots))]
             if res.other_roots else [])))
    if args.plot:
        from .plots import save, trajectory_figure

        save(trajectory_figure(eps=res.eps, theta0=res.theta0, vartheta0=res.vartheta0), args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    return 0


def _sigma(text: str):
    """0.05, or per parameter: eps=0.05,vartheta0=0.1."""
    try:
        if "=" not in text:
            return float(text)
        out = {}
        for part in text.split(","):
            name, _, value = part.partition("=")
            out[name.strip()] = float(value)
        return out
    except ValueError:
        raise ValueError(f"`--sigma` must be a number or name=value pairs such as eps=0.05,vartheta0=0.1, "
                         f"got {text!r}") from None


def _write_moments(res, out_dir: str | None) -> None:
    if not out_dir:
        return
    from pathlib import Path

    path = Path(out_dir)
    path.mkdir(parents=True, exist_ok=True)
    (path / f"{res.method}.json").write_text(json.dumps(res.to_dict(), indent=2))
    cols = [res.t, res.mean_x, res.std_x, res.mean_y, res.std_y]
    np.savetxt(path / f"{res.method}.csv", np.column_stack(cols), delimiter=",",
               header="t,mean_x,std_x,mean_y,std_y", comments="")
    print(f"wrote {path / (res.method + '.json')} and {path / (res.method + '.csv')}", file=sys.stderr)


def _print_moments(res) -> None:
    print(f"{res.method}: {res.mode} mode, n = {res.n}, failed = {res.n_failed} {res.failures or ''}, "
          f"{res.elapsed_s * 1e3:.1f} ms")
    print(f"  {'t':>8} {'mean x':>10} {'std x':>10} {'mean y':>10} {'std y':>10}")
    for i in np.linspace(0, len(res.t) - 1, min(len(res.t), 11)).astype(int):
        print(f"  {res.t[i]:8.4f} {res.mean_x[i]:10.6f} {res.std_x[i]:10.6f} {res.mean_y[i]:10.6f} {res.std_y[i]:10.6f}")
    if res.release:
        print(f"  {'release outcome':<16} {'mean':>10} {'std':>10}")
        for name, (mu, sd) in res.release.items():
            print(f"  {name:<16} {mu:10.6f} {sd:10.6f}")
    if res.shares:
        print("  variance shares at the last grid time" + (" / of the apex" if res.release else ""))
        for name, d in res.shares.items():
            extra = f", apex {d['apex']:.3f}" if "apex" in d else ""
            print(f"    {name:<12} x {float(np.atleast_1d(d['x'])[-1]):.3f}, y {float(np.atleast_1d(d['y'])[-1]):.3f}{extra}")


def _stochastic_args(args) -> dict:
    return dict(eps=args.eps, theta0=args.theta0, vartheta0=args.vartheta0,
                random=tuple(name.strip() for name in args.random.split(",")),
                mode=args.mode, dt=args.dt)


def _cmd_mc(args) -> int:
    from .montecarlo import monte_carlo

    res = monte_carlo(_sigma(args.sigma), args.n, seed=args.seed, **_stochastic_args(args))
    _print_moments(res)
    _write_moments(res, args.out)
    return 0


def _cmd_pm(args) -> int:
    from .perturb import perturbation

    res = perturbation(_sigma(args.sigma), order=args.order, **_stochastic_args(args))
    _print_moments(res)
    _write_moments(res, args.out)
    return 0


def _cmd_collocation(args) -> int:
    from .quadrature import collocation

    res = collocation(_sigma(args.sigma), q=args.q, **_stochastic_args(args))
    _print_moments(res)
    _write_moments(res, args.out)
    return 0


def _cmd_reproduce(args) -> int:
    from .reproduce import reproduce

    def progress(msg: str) -> None:
        print(f"[reproduce] {msg}", file=sys.stderr, flush=True)

    summary = reproduce(args.out, n=args.n, seed=args.seed, progress=progress)
    print("table 2 (seconds):")
    for row in summary["table2"]:
        print(f"  {row['method']:<26} wall {row['wall_median_s']:.4f}  cpu {row['cpu_median_s']:.4f}  "
              f"first call {row['first_call_s']:.3f}")
    return 0


def _add_stochastic(p) -> None:
    p.add_argument("--sigma", default="0.05",
                   help="relative std of each random parameter, e.g. 0.05, or per parameter eps=0.05,vartheta0=0.1")
    p.add_argument("--eps", type=float, default=0.1, help="nominal static deflection (default 0.1)")
    p.add_argument("--theta0", type=angle, default=math.pi / 6, help="nominal plant angle (default 30deg)")
    p.add_argument("--vartheta0", type=float, default=None, help="nominal run-up speed (default: the ideal takeoff)")
    p.add_argument("--random", default="eps,vartheta0", help="comma-separated random parameters (default eps,vartheta0)")
    p.add_argument("--mode", choices=("spring", "release"), default="spring",
                   help="spring: stay on the spring over [0, tau_f]; release: each sample releases and flies")
    p.add_argument("--dt", type=float, default=1e-3, help="RK4 step (default 1e-3)")
    p.add_argument("--out", metavar="DIR", help="write <method>.json and <method>.csv into DIR")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="polevault",
        description="Pole-vault spring-mass model (Perturbation Method for Dynamic Analysis of Pole Vaulting): "
                    "takeoff solver, Monte Carlo and perturbation uncertainty propagation.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("takeoff", help="solve the ideal takeoff (x' = 0 at release) and print it",
                       description="Solve the takeoff boundary-value problem by Newton shooting.")
    # eps and theta0 default to None here so that, for the unknown, only a value the user gave is a start
    p.add_argument("--eps", type=float, default=None, help="static deflection over free length (default 0.1)")
    p.add_argument("--theta0", type=angle, default=None,
                   help="plant angle from the horizontal: radians, or degrees as 30deg (default 30deg)")
    p.add_argument("--vartheta0", type=float, default=None,
                   help="run-up speed; needed when solving for theta0 or eps")
    p.add_argument("--unknown", choices=("vartheta0", "theta0", "eps"), default="vartheta0",
                   help="which parameter to solve for (default vartheta0); its own option, if given, is "
                        "Newton's start, else the only takeoff in its search range is wanted")
    p.add_argument("--dt", type=float, default=1e-3, help="RK4 step (default 1e-3)")
    p.add_argument("--t-max", type=float, default=30.0,
                   help="horizon within which the release must happen (default 30)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--plot", metavar="FILE", help="also draw the trajectory (the paper's Fig. 2) into FILE")
    p.set_defaults(func=_cmd_takeoff)

    p = sub.add_parser("mc", help="Monte Carlo moments of x(t), y(t) (and release outcomes)")
    _add_stochastic(p)
    p.add_argument("--n", type=int, default=3000, help="number of samples (default 3000)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.set_defaults(func=_cmd_mc)

    p = sub.add_parser("pm", help="perturbation-method moments (order 1 or 2)")
    _add_stochastic(p)
    p.add_argument("--order", type=int, choices=(1, 2), default=1, help="Taylor order (default 1)")
    p.set_defaults(func=_cmd_pm)

    p = sub.add_parser("collocation", help="Gauss-Hermite stochastic collocation moments (q^d deterministic runs)")
    _add_stochastic(p)
    p.add_argument("--q", type=int, default=5, help="nodes per random parameter (default 5)")
    p.set_defaults(func=_cmd_collocation)

    p = sub.add_parser("reproduce", help="reproduce the paper: figures 2-6, table2.csv, summary.json, report.md",
                       description="Reproduce the paper's takeoff, Figs. 2-5 and Table 2, plus the apex distribution.")
    p.add_argument("--out", default="out", help="output directory (default out/)")
    p.add_argument("--n", type=int, default=3000, help="Monte Carlo samples per run (default 3000, as the paper)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.set_defaults(func=_cmd_reproduce)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ValueError as err:
        print(f"polevault {args.command}: error: {err}", file=sys.stderr)
        return 2
    except RuntimeError as err:  # IntegrationError (no release, collapse), Newton not converging
        print(f"polevault {args.command}: failed: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
