"""Command line: ``polevault <command>`` (also ``python -m polevault``).

Every failure is one line on stderr: ``polevault <command>: error: ...`` with exit status 2 for a
usage error (an argument or output path, found before anything is computed), ``... failed: ...``
with 1 for a failure while running, ``... interrupted`` with 130 on Ctrl-C.  ``--debug`` (or
``POLEVAULT_DEBUG=1``) lets an unexpected error's traceback through, for bug reports.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import signal
import sys
import threading
import warnings
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from . import __version__, outputs

EXIT_USAGE, EXIT_FAILED, EXIT_INTERRUPTED, EXIT_TERMINATED = 2, 1, 130, 143
DEBUG_ENV = "POLEVAULT_DEBUG"
#: a value that argparse would otherwise take for an option: -5deg, -1e-3, -.5, -inf
_NEGATIVE_VALUE = re.compile(r"-(\d|\.\d|inf|nan)", re.IGNORECASE)


class Angle(float):
    """An angle in radians that remembers the text it was read from (for the degrees hint)."""

    text: str = ""
    plain: bool = False  # typed without a unit, so read as radians


def angle(text: str) -> float:
    """An angle in radians, or in degrees with a ``deg`` suffix ("30deg"); any number is accepted here
    (the range is the library's to check, with its message)."""
    t = text.strip().lower()
    unit = next((u for u in ("deg", "°") if t.endswith(u)), "")
    try:
        value = float(t[: len(t) - len(unit)])
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an angle such as 30deg or 0.5236 (rad), got {text!r}") from None
    result = Angle(math.radians(value) if unit else value)
    result.text, result.plain = text.strip(), not unit
    return result


def _theta0(value: float) -> float:
    """The plant angle as a plain float; a plain number > pi/2 that is a valid angle in degrees gets a hint."""
    if getattr(value, "plain", False) and math.pi / 2 < value <= 90:
        from .parameters import SPACE

        try:
            SPACE.check("theta0", float(value))
        except ValueError as err:
            raise ValueError(f"{err}; a plain number is radians: for degrees write {value.text}deg") from None
    return float(value)


def number(text: str) -> float:
    """Any real number ("0.1", "-1e-3", "inf"); the range is the library's to check."""
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None


def integer(text: str) -> int | float:
    """An integer in any notation ("3000", "3e3", "4.0"); any other number is passed on for the library to
    reject with its message ("`n` must be an integer >= 2, got 2.5")."""
    try:
        return int(text)
    except ValueError:
        x = number(text)
    return int(x) if x.is_integer() and abs(x) < 2**53 else x


def _table(rows: list[tuple[str, str]]) -> str:
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"  {k:<{width}}  {v}" for k, v in rows)


def _cmd_takeoff(args) -> int:
    from .takeoff import solve_takeoff

    if args.plot:
        from .plots import image_format

        image_format(args.plot, "--plot")
        outputs.check_file(args.plot, "--plot")
    theta0 = None if args.theta0 is None else _theta0(args.theta0)
    res = solve_takeoff(args.eps, theta0, unknown=args.unknown, vartheta0=args.vartheta0, dt=args.dt, t_max=args.t_max)
    if args.json:
        print(json.dumps(res.to_dict(), indent=2, default=float))
    else:
        rel = res.release
        print(f"ideal takeoff (x' = 0 at release), solved for {res.unknown}:")
        print(
            _table(
                [
                    ("eps", f"{res.eps:.6g}"),
                    ("theta0", f"{res.theta0:.6f} rad ({math.degrees(res.theta0):.4f} deg)"),
                    ("vartheta0", f"{res.vartheta0:.6f}"),
                    ("release time tau_f", f"{res.release_time:.6f}"),
                    ("release x, y", f"{rel['x']:.6f}, {rel['y']:.6f}"),
                    ("release x', y'", f"{rel['xdot']:.3e}, {rel['ydot']:.6f}"),
                    ("free-flight apex h", f"{res.apex_height:.6f} at tau = {res.apex_time:.4f}"),
                    ("spring peak (paper's h)", f"{res.spring_peak_height:.6f} at tau = {res.spring_peak_time:.4f}"),
                    ("Newton iterations", f"{res.iterations} (|x'_f|: {', '.join(f'{r:.1e}' for r in res.residuals)})"),
                ]
                + (
                    [(f"other {res.unknown} found", ", ".join(f"{u:.6g}" for u in res.other_roots))]
                    if res.other_roots
                    else []
                )
            )
        )
    if args.plot:
        from .plots import save, trajectory_figure

        save(trajectory_figure(eps=res.eps, theta0=res.theta0, vartheta0=res.vartheta0), args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    return 0


def _sigma(text: str):
    """0.05, or per parameter: eps=0.05,vartheta0=0.1 (each name once)."""
    rule = f"`--sigma` must be a number or name=value pairs such as eps=0.05,vartheta0=0.1, got {text!r}"

    def value_of(part: str) -> float:
        try:
            return float(part)
        except ValueError:
            raise ValueError(rule) from None

    if "=" not in text:
        return value_of(text)
    out = {}
    for part in text.split(","):
        name, _, value = part.partition("=")
        name = name.strip()
        if not name:
            raise ValueError(rule)
        if name in out:  # a dict would keep the last one silently
            raise ValueError(f"`--sigma` names {name!r} twice, got {text!r}")
        out[name] = value_of(value)
    return out


def _moment_files(out_dir: str | None, method: str) -> list[Path]:
    """The json and csv ``method`` writes into ``out_dir``, checked before computing ([] without --out)."""
    if not out_dir:
        return []
    return outputs.check_files(out_dir, (f"{method}.json", f"{method}.csv"), "--out")


def _write_moments(res, out_dir: str | None) -> None:
    if not out_dir:
        return
    json_path, csv_path = Path(out_dir) / f"{res.method}.json", Path(out_dir) / f"{res.method}.csv"
    with outputs.staged() as stage:  # both files or neither
        stage.write_text(json_path, json.dumps(res.to_dict(), indent=2))
        with stage.open(csv_path) as fh:
            cols = [res.t, res.mean_x, res.std_x, res.mean_y, res.std_y]
            np.savetxt(fh, np.column_stack(cols), delimiter=",", header="t,mean_x,std_x,mean_y,std_y", comments="")
    print(f"wrote {json_path} and {csv_path}", file=sys.stderr)


def _print_moments(res) -> None:
    print(
        f"{res.method}: {res.mode} mode, n = {res.n}, failed = {res.n_failed} {res.failures or ''}, "
        f"{res.elapsed_s * 1e3:.1f} ms"
    )
    print(f"  {'t':>8} {'mean x':>10} {'std x':>10} {'mean y':>10} {'std y':>10}")
    for i in np.linspace(0, len(res.t) - 1, min(len(res.t), 11)).astype(int):
        print(
            f"  {res.t[i]:8.4f} {res.mean_x[i]:10.6f} {res.std_x[i]:10.6f} {res.mean_y[i]:10.6f} {res.std_y[i]:10.6f}"
        )
    if res.release:
        print(f"  {'release outcome':<16} {'mean':>10} {'std':>10}")
        for name, (mu, sd) in res.release.items():
            print(f"  {name:<16} {mu:10.6f} {sd:10.6f}")
    if res.shares:
        print("  variance shares at the last grid time" + (" / of the apex" if res.release else ""))
        for name, d in res.shares.items():
            extra = f", apex {d['apex']:.3f}" if "apex" in d else ""
            print(
                f"    {name:<12} x {float(np.atleast_1d(d['x'])[-1]):.3f}, y {float(np.atleast_1d(d['y'])[-1]):.3f}{extra}"
            )


def _stochastic_args(args) -> dict:
    return dict(
        eps=args.eps,
        theta0=_theta0(args.theta0),
        vartheta0=args.vartheta0,
        random=tuple(name.strip() for name in args.random.split(",")),
        mode=args.mode,
        dt=args.dt,
    )


@contextmanager
def _client(args):
    """The Dask client of ``--scheduler`` (a local cluster is started here and closed afterwards), or None."""
    if args.scheduler is None:
        yield None
        return
    from .distributed import connect, parse_scheduler

    parse_scheduler(args.scheduler, "--scheduler")  # a usage error before anything starts
    with connect(args.scheduler, name="--scheduler") as client:
        yield client


def _progress(args) -> bool | None:
    """The ``progress`` argument of the drivers: never with ``--quiet``, else automatic."""
    return False if args.quiet else None


def _cmd_mc(args) -> int:
    from .montecarlo import monte_carlo

    _moment_files(args.out, "mc")
    sigma = _sigma(args.sigma)
    with _client(args) as client:
        res = monte_carlo(
            sigma, args.n, seed=args.seed, client=client, progress=_progress(args), **_stochastic_args(args)
        )
    _print_moments(res)
    _write_moments(res, args.out)
    return 0


def _cmd_pm(args) -> int:
    from .perturb import perturbation

    _moment_files(args.out, f"pm{args.order}")
    res = perturbation(_sigma(args.sigma), order=args.order, **_stochastic_args(args))
    _print_moments(res)
    _write_moments(res, args.out)
    return 0


def _cmd_collocation(args) -> int:
    from .quadrature import collocation

    _moment_files(args.out, f"gh{args.q}")
    res = collocation(_sigma(args.sigma), q=args.q, **_stochastic_args(args))
    _print_moments(res)
    _write_moments(res, args.out)
    return 0


def _cmd_reproduce(args) -> int:
    from .reproduce import FILES, reproduce

    outputs.check_files(args.out, FILES, "--out")

    def progress(msg: str) -> None:
        print(f"[reproduce] {msg}", file=sys.stderr, flush=True)

    summary = reproduce(args.out, n=args.n, seed=args.seed, progress=progress)
    print("table 2 (seconds):")
    for row in summary["table2"]:
        print(
            f"  {row['method']:<26} wall {row['wall_median_s']:.4f}  cpu {row['cpu_median_s']:.4f}  "
            f"first call {row['first_call_s']:.3f}"
        )
    return 0


def _add_stochastic(p) -> None:
    p.add_argument(
        "--sigma",
        default="0.05",
        help="relative std of each random parameter, e.g. 0.05, or per parameter eps=0.05,vartheta0=0.1",
    )
    p.add_argument("--eps", type=number, default=0.1, help="nominal static deflection (default 0.1)")
    p.add_argument("--theta0", type=angle, default=math.pi / 6, help="nominal plant angle (default 30deg)")
    p.add_argument("--vartheta0", type=number, default=None, help="nominal run-up speed (default: the ideal takeoff)")
    p.add_argument(
        "--random", default="eps,vartheta0", help="comma-separated random parameters (default eps,vartheta0)"
    )
    p.add_argument(
        "--mode",
        choices=("spring", "release"),
        default="spring",
        help="spring: stay on the spring over [0, tau_f]; release: each sample releases and flies",
    )
    p.add_argument("--dt", type=number, default=1e-3, help="RK4 step (default 1e-3)")
    p.add_argument("--out", metavar="DIR", help="write <method>.json and <method>.csv into DIR (created if missing)")


def _add_execution(p) -> None:
    """``--scheduler`` and ``--quiet``: where a long ensemble runs, and whether it shows its progress."""
    p.add_argument(
        "--scheduler",
        metavar="local[:N]|tcp://HOST:PORT",
        help="run on Dask: 'local' starts a local cluster of N worker processes (default: one per core) "
        "and closes it afterwards; an address uses a running `dask scheduler` (needs polevault[distributed])",
    )
    p.add_argument(
        "--quiet", action="store_true", help="no progress bar (otherwise shown on a terminal after about 2 s)"
    )


class _Parser(argparse.ArgumentParser):
    """argparse with its errors as one line (no usage block) and exit status 2."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


_DEBUG_HELP = f"on an unexpected error, show the Python traceback (for bug reports; also {DEBUG_ENV}=1)"
_EPILOG = (
    f"Exit status: 0 done, 1 failed while running, 2 usage error (found before computing), "
    f"130 interrupted (Ctrl-C), 143 terminated (SIGTERM); every error is one line on stderr, and no output "
    f"file is left half-written. --debug or {DEBUG_ENV}=1 shows the traceback of an unexpected error."
)


def build_parser() -> argparse.ArgumentParser:
    from .takeoff import UNKNOWNS

    parser = _Parser(
        prog="polevault",
        description="Pole-vault spring-mass model (Perturbation Method for Dynamic Analysis of Pole Vaulting): "
        "takeoff solver, Monte Carlo and perturbation uncertainty propagation.",
        epilog=_EPILOG,
    )
    parser.add_argument("--version", action="version", version=f"polevault {__version__}")
    parser.add_argument("--debug", dest="debug_all", action="store_true", help=_DEBUG_HELP)
    common = _Parser(add_help=False)
    common.add_argument("--debug", action="store_true", help=_DEBUG_HELP)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser(
        "takeoff",
        help="solve the ideal takeoff (x' = 0 at release) and print it",
        parents=[common],
        description="Solve the takeoff boundary-value problem by Newton shooting.",
        epilog=_EPILOG,
    )
    # eps and theta0 default to None here so that, for the unknown, only a value the user gave is a start
    p.add_argument("--eps", type=number, default=None, help="static deflection over free length (default 0.1)")
    p.add_argument(
        "--theta0",
        type=angle,
        default=None,
        help="plant angle from the horizontal: radians, or degrees as 30deg (default 30deg)",
    )
    p.add_argument("--vartheta0", type=number, default=None, help="run-up speed; needed when solving for theta0 or eps")
    p.add_argument(
        "--unknown",
        choices=UNKNOWNS,
        default="vartheta0",
        help="which parameter to solve for (default vartheta0); its own option, if given, is "
        "Newton's start, else the only takeoff in its search range is wanted",
    )
    p.add_argument("--dt", type=number, default=1e-3, help="RK4 step (default 1e-3)")
    p.add_argument(
        "--t-max", type=number, default=30.0, help="horizon within which the release must happen (default 30)"
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument(
        "--plot",
        metavar="FILE",
        help="also draw the trajectory (the paper's Fig. 2) into FILE; its extension "
        "(.png, .pdf, .svg, ...) sets the format",
    )
    p.set_defaults(func=_cmd_takeoff)

    p = sub.add_parser(
        "mc", help="Monte Carlo moments of x(t), y(t) (and release outcomes)", parents=[common], epilog=_EPILOG
    )
    _add_stochastic(p)
    p.add_argument("--n", type=integer, default=3000, help="number of samples (default 3000)")
    p.add_argument("--seed", type=integer, default=0, help="random seed (default 0)")
    _add_execution(p)
    p.set_defaults(func=_cmd_mc)

    p = sub.add_parser("pm", help="perturbation-method moments (order 1 or 2)", parents=[common], epilog=_EPILOG)
    _add_stochastic(p)
    p.add_argument("--order", type=integer, default=1, metavar="{1,2}", help="Taylor order (default 1)")
    p.set_defaults(func=_cmd_pm)

    p = sub.add_parser(
        "collocation",
        help="Gauss-Hermite stochastic collocation moments (q^d deterministic runs)",
        parents=[common],
        epilog=_EPILOG,
    )
    _add_stochastic(p)
    p.add_argument("--q", type=integer, default=5, help="nodes per random parameter (default 5)")
    p.set_defaults(func=_cmd_collocation)

    p = sub.add_parser(
        "reproduce",
        help="reproduce the paper: figures 2-6, table2.csv, summary.json, report.md",
        description="Reproduce the paper's takeoff, Figs. 2-5 and Table 2, plus the apex distribution.",
        parents=[common],
        epilog=_EPILOG,
    )
    p.add_argument("--out", default="out", help="output directory (default out/, created if missing)")
    p.add_argument("--n", type=integer, default=3000, help="Monte Carlo samples per run (default 3000, as the paper)")
    p.add_argument("--seed", type=integer, default=0, help="random seed (default 0)")
    p.set_defaults(func=_cmd_reproduce)
    return parser


def _negative_values_attached(argv: list[str]) -> list[str]:
    """``--theta0 -5deg`` as ``--theta0=-5deg``: argparse takes a value starting with "-" for an option
    unless it is a plain negative number; any number must reach the library to be rejected by its rule."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        tok = argv[i]
        if tok == "--":
            return out + argv[i:]
        if tok.startswith("--") and "=" not in tok and i + 1 < len(argv) and _NEGATIVE_VALUE.match(argv[i + 1]):
            out.append(f"{tok}={argv[i + 1]}")
            i += 2
            continue
        out.append(tok)
        i += 1
    return out


@contextmanager
def _warnings_as_lines(prog: str):
    """Library warnings as one line each (``polevault mc: warning: ...``), not file:line plus source."""

    def show(message, category, filename, lineno, file=None, line=None):
        print(f"{prog}: warning: {_line(message)}", file=sys.stderr, flush=True)

    previous = warnings.showwarning
    warnings.showwarning = show
    try:
        yield
    finally:
        warnings.showwarning = previous


class _Terminated(BaseException):
    """SIGTERM as an exception, so the outputs in progress are discarded as on Ctrl-C."""


@contextmanager
def _sigterm_raises():
    if threading.current_thread() is not threading.main_thread():  # signal handlers live in the main thread
        yield
        return

    def terminate(signum, frame):
        raise _Terminated

    previous = signal.signal(signal.SIGTERM, terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _line(message, limit: int = 400) -> str:
    """``message`` on one line, cut at ``limit`` characters (a Numba typing error runs to pages)."""
    text = " ".join(part.strip() for part in str(message).splitlines() if part.strip())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _failure(err: BaseException) -> str:
    """One line for an exception that is not a usage error."""
    if isinstance(err, MemoryError):
        return f"out of memory{f' ({_line(err)})' if str(err) else ''}"
    # IntegrationError, Newton not converging; disk, permissions, a scheduler not answering; an optional
    # dependency not installed (the message names the extra)
    if isinstance(err, (RuntimeError, OSError, ImportError)):
        return _line(err) or type(err).__name__
    return f"internal error {type(err).__name__}: {_line(err)} (please report it; --debug shows the traceback)"


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(_negative_values_attached(sys.argv[1:] if argv is None else list(argv)))
    prog = f"polevault {args.command}"
    debug = args.debug or args.debug_all or os.environ.get(DEBUG_ENV, "") not in ("", "0")
    with _warnings_as_lines(prog), _sigterm_raises():
        try:
            return args.func(args)
        except ValueError as err:  # validation: the message names the parameter, the rule and the value
            if debug:
                raise
            print(f"{prog}: error: {_line(err, 2000)}", file=sys.stderr)
            return EXIT_USAGE
        except KeyboardInterrupt:
            if debug:
                raise
            print(f"{prog}: interrupted", file=sys.stderr)
            return EXIT_INTERRUPTED
        except _Terminated:
            print(f"{prog}: terminated", file=sys.stderr)
            return EXIT_TERMINATED
        except BrokenPipeError:  # stdout closed early (`polevault mc | head`): nothing left to say
            try:
                os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            except (OSError, ValueError):
                pass
            return EXIT_FAILED
        except Exception as err:
            if debug:
                raise
            print(f"{prog}: failed: {_failure(err)}", file=sys.stderr)
            return EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main())
