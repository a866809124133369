"""``polevault sobol``: Sobol first-order and total indices (polynomial chaos on the collocation rule, or
Monte Carlo with bootstrap confidence intervals)."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from ..runtime import outputs
from ..uncertainty import sobol
from .arguments import declared, integer
from .athlete import athlete_line
from .execution import client_of, progress_of
from .options import add_execution, add_plot, add_seed, add_stochastic
from .plotting import check_plot, draw
from .study import stochastic_args
from .writers import UNIT_TEXT, with_physical

#: the outputs that are curves over time (the others are release outcomes)
_CURVES = ("x", "y")

#: the defaults of the options, as the driver declares them
DEFAULTS = declared(sobol.sobol, "method", "q", "n", "n_boot", "seed")


def register(add) -> None:
    p = add(
        "sobol",
        help="Sobol first-order and total indices (polynomial chaos on the collocation rule, or Monte Carlo)",
        description="Global sensitivity: the share of each output's variance a random parameter explains alone "
        "(first-order index) and with its interactions (total index), by polynomial chaos on the q^d collocation "
        "rule or by the Monte Carlo Saltelli design with bootstrap confidence intervals.",
    )
    add_stochastic(p, files="sobol.json, sobol.csv (release outcomes) and sobol_t.csv (x, y)")
    method, q, n, n_boot, seed = DEFAULTS.values()
    p.add_argument(
        "--method",
        choices=("collocation", "mc"),
        default=method,
        help="collocation: polynomial chaos on q^d Gauss nodes (default); mc: Saltelli design, n (d + 2) runs",
    )
    p.add_argument("--q", type=integer, default=q, help=f"collocation nodes per random parameter (default {q})")
    p.add_argument("--n", type=integer, default=n, help=f"Monte Carlo base samples (default {n})")
    p.add_argument(
        "--outputs",
        default=None,
        help="comma-separated outputs: x, y and in release mode tau_f, x_f, y_f, xdot_f, ydot_f, apex (default all)",
    )
    add_seed(p, seed, "random seed of mc and its bootstrap")
    p.add_argument("--n-boot", type=integer, default=n_boot, help=f"bootstrap replicates of mc (default {n_boot})")
    add_plot(p, "the indices: a bar chart of the release outcomes', or those of x(t), y(t) over time")
    add_execution(p)
    p.set_defaults(func=_cmd_sobol)


def _cmd_sobol(args) -> int:
    paths = _sobol_files(args.out, sobol._outputs(args.outputs, args.mode))
    check_plot(args)
    if args.scheduler is not None and args.method != "mc":
        raise ValueError(f"`--scheduler` runs --method mc on a Dask cluster, got --method {args.method}")
    study, vaulter = stochastic_args(args)
    with client_of(args) as client:
        res = sobol.sobol(
            method=args.method,
            q=args.q,
            n=args.n,
            outputs=args.outputs,
            seed=args.seed,
            n_boot=args.n_boot,
            client=client,
            worker_timeout=args.worker_timeout,
            progress=progress_of(args),
            **study,
        )
    si = None if vaulter is None else res.to_physical(vaulter)
    _print_sobol(res, vaulter, si)
    _write_sobol(res, paths, si)
    draw(args, lambda: _sobol_figure(res))
    return 0


def _sobol_files(out_dir: str | None, analysed: tuple[str, ...]) -> list[Path]:
    """The files ``polevault sobol`` writes into ``out_dir`` for the outputs ``analysed``, checked before computing:
    sobol.json, sobol.csv (the release outcomes' table) and sobol_t.csv (the indices of x(t), y(t))."""
    if not out_dir:
        return []
    names = ["sobol.json"]
    if any(o not in _CURVES for o in analysed):
        names.append("sobol.csv")
    if any(o in _CURVES for o in analysed):
        names.append("sobol_t.csv")
    return outputs.check_files(out_dir, names, "--out")


def _variance_si(name: str, si: dict) -> tuple[str, float]:
    """(the SI name of output ``name``, its variance in that unit squared) from ``SobolResult.to_physical``."""
    from ..athlete.units import KIND_OF, si_name

    out = si_name(name, KIND_OF[name])
    return out, si[f"variance_{out}2"]


def _sobol_rows(res, si: dict | None) -> list[dict]:
    """The rows of sobol.csv: ``SobolResult.table()``, with a vaulter also each output's SI name and variance."""
    rows = res.table()
    if si is None:
        return rows
    return [{**row, **dict(zip(("output_si", "variance_si"), _variance_si(row["output"], si)))} for row in rows]


def _write_sobol(res, paths: list[Path], si: dict | None = None) -> None:
    if not paths:
        return
    by_name = {p.name: p for p in paths}
    with outputs.staged() as stage:  # every file or none
        stage.write_text(by_name["sobol.json"], json.dumps(with_physical(res, si), indent=2))
        if "sobol.csv" in by_name:
            rows = _sobol_rows(res, si)
            with stage.open(by_name["sobol.csv"], newline="") as fh:
                fh.write(",".join(rows[0]) + "\n")
                for row in rows:
                    fh.write(",".join(v if isinstance(v, str) else repr(float(v)) for v in row.values()) + "\n")
        if "sobol_t.csv" in by_name:
            header, cols = _curve_columns(res, si)
            with stage.open(by_name["sobol_t.csv"]) as fh:
                np.savetxt(fh, np.column_stack(cols), delimiter=",", header=",".join(header), comments="")
    print(f"wrote {', '.join(str(p) for p in paths)}", file=sys.stderr)


def _curve_columns(res, si: dict | None) -> tuple[list[str], list]:
    """(header, columns) of sobol_t.csv: the time (in s too with a vaulter), then every index of x(t), y(t)."""
    cols, header = [res.t], ["t"]
    if si is not None:
        cols, header = [si["t_s"], res.t], ["t_s", "t"]
    for out in (o for o in res.outputs if o in _CURVES):
        for kind in ("first", "total"):
            for p in res.params:
                cols.append(getattr(res, kind)[out][p])
                header.append(f"{kind}_{out}_{p}")
    return header, cols


def _print_sobol(res, vaulter=None, si: dict | None = None) -> None:
    what = f"q = {res.q}" if res.method == "collocation" else f"n = {res.n_base} base samples, {res.level:.0%} CI"
    print(
        f"sobol ({res.method}, {what}): {res.mode} mode, {res.n} model runs, "
        f"{res.elapsed_s * 1e3:.1f} ms"
        + (f", {res.n_failed} base samples dropped {res.failures}" if res.n_failed else "")
    )
    if vaulter is not None:
        print(f"  {athlete_line(vaulter, res.problem)}")
    _print_indices(res.table(), res.first_ci is not None)
    for out in (o for o in res.outputs if o in _CURVES):
        t = f"{float(res.t[-1]):.4f}" if si is None else f"{float(si['t_s'][-1]):.4f} s"
        parts = [f"{p} {res.first[out][p][-1]:.4f}/{res.total[out][p][-1]:.4f}" for p in res.params]
        print(f"  {out}(t = {t}) first/total: " + ", ".join(parts))
    if si is not None:
        _print_stds(res, si)


def _print_indices(rows: list[dict], ci: bool) -> None:
    """The release outcomes' indices, one row per (output, parameter), with their CIs (mc)."""
    if not rows:
        return
    print(f"  {'output':<8} {'param':<10} {'first':>8} {'total':>8}" + ("  first CI          total CI" if ci else ""))
    for r in rows:
        line = f"  {r['output']:<8} {r['param']:<10} {r['first']:8.4f} {r['total']:8.4f}"
        if ci:
            line += (
                f"  [{r['first_low']:6.3f}, {r['first_high']:6.3f}]  [{r['total_low']:6.3f}, {r['total_high']:6.3f}]"
            )
        print(line)


def _print_stds(res, si: dict) -> None:
    """The release outcomes' standard deviations in their SI units."""
    stds = []
    for o in (o for o in res.outputs if o not in _CURVES):
        name, variance = _variance_si(o, si)
        stds.append(f"{o} {math.sqrt(variance):.4f} {UNIT_TEXT[name.rpartition('_')[2]]}")
    if stds:
        print("  std: " + ", ".join(stds))


def _sobol_figure(res):
    """--plot of sobol: the release outcomes' bar chart, or without them the indices of x(t), y(t)."""
    from ..plots.sobol import bar_figure, time_figure

    return bar_figure(res) if any(o not in _CURVES for o in res.outputs) else time_figure(res)
