"""Command line: ``polevault <command>`` (also ``python -m polevault``)."""
from __future__ import annotations

import argparse
import json
import math
import sys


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

    res = solve_takeoff(args.eps, args.theta0, unknown=args.unknown, vartheta0=args.vartheta0, dt=args.dt)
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
        ]))
    if args.plot:
        from .plots import save, trajectory_figure

        save(trajectory_figure(eps=res.eps, theta0=res.theta0, vartheta0=res.vartheta0), args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="polevault",
        description="Pole-vault spring-mass model (Perturbation Method for Dynamic Analysis of Pole Vaulting): "
                    "takeoff solver, Monte Carlo and perturbation uncertainty propagation.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("takeoff", help="solve the ideal takeoff (x' = 0 at release) and print it",
                       description="Solve the takeoff boundary-value problem by Newton shooting.")
    p.add_argument("--eps", type=float, default=0.1, help="static deflection over free length (default 0.1)")
    p.add_argument("--theta0", type=angle, default=math.pi / 6,
                   help="plant angle from the horizontal: radians, or degrees as 30deg (default 30deg)")
    p.add_argument("--vartheta0", type=float, default=None,
                   help="run-up speed; needed when solving for theta0 or eps")
    p.add_argument("--unknown", choices=("vartheta0", "theta0", "eps"), default="vartheta0",
                   help="which parameter to solve for (default vartheta0)")
    p.add_argument("--dt", type=float, default=1e-3, help="RK4 step (default 1e-3)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--plot", metavar="FILE", help="also draw the trajectory (the paper's Fig. 2) into FILE")
    p.set_defaults(func=_cmd_takeoff)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ValueError as err:
        print(f"polevault {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
