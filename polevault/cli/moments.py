"""The moments of x(t), y(t) that mc, pm and collocation print and write (<method>.json and <method>.csv), in
the model's units or with a vaulter in SI, and their --plot."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from ..runtime import outputs
from .athlete import athlete_line, si_given
from .plotting import check_plot, draw
from .writers import si_heading, with_physical

#: the columns of the moments' CSV (and of their table on screen), the curves' kind is length
MOMENT_COLUMNS = ("t", "mean_x", "std_x", "mean_y", "std_y")


def moment_files(out_dir: str | None, method: str) -> list[Path]:
    """The json and csv ``method`` writes into ``out_dir``, checked before computing ([] without --out)."""
    if not out_dir:
        return []
    return outputs.check_files(out_dir, (f"{method}.json", f"{method}.csv"), "--out")


def check_moments_plot(args) -> None:
    """The moments' --plot: checked before computing; it draws the model's numbers (tau, x/R0, y/R0)."""
    check_plot(args)
    if args.plot and si_given(args):
        raise ValueError(
            "`--plot` draws y(t) in the model's units (tau, y/R0), not with the SI options: give --eps --theta0 "
            "--vartheta0, or use --out for the SI columns"
        )


def report(args, res, vaulter) -> None:
    """Print the moments, write them into --out DIR and draw them into --plot FILE."""
    print_moments(res, vaulter)
    write_moments(res, args.out, vaulter)
    draw(args, lambda: _band(res))


def _band(res):
    from ..plots.figures import band_figure

    return band_figure({res.method: res}, "y")


def moment_table(res, vaulter) -> tuple[list[str], list[np.ndarray], dict | None]:
    """(column names, columns, release outcomes {name: (mean, std)}) of a Moments: the model's numbers, or with
    a vaulter in SI (``Moments.to_physical``: names carrying the unit, t_s, mean_x_m, ..., apex_m)."""
    if vaulter is None:
        return list(MOMENT_COLUMNS), [getattr(res, c) for c in MOMENT_COLUMNS], res.release
    si = res.to_physical(vaulter)
    names = ["t_s", *(f"{c}_m" for c in MOMENT_COLUMNS[1:])]
    return names, [si[n] for n in names], si["release"]


def write_moments(res, out_dir: str | None, vaulter=None) -> None:
    if not out_dir:
        return
    json_path, csv_path = Path(out_dir) / f"{res.method}.json", Path(out_dir) / f"{res.method}.csv"
    names, cols, _ = moment_table(res, vaulter)
    if vaulter is not None:  # the model's numbers beside the SI ones
        names, cols = names + list(MOMENT_COLUMNS), cols + [getattr(res, c) for c in MOMENT_COLUMNS]
    data = with_physical(res, None if vaulter is None else res.to_physical(vaulter))
    with outputs.staged() as stage:  # both files or neither
        stage.write_text(json_path, json.dumps(data, indent=2))
        with stage.open(csv_path) as fh:
            np.savetxt(fh, np.column_stack(cols), delimiter=",", header=",".join(names), comments="")
    print(f"wrote {json_path} and {csv_path}", file=sys.stderr)


def print_moments(res, vaulter=None) -> None:
    print(
        f"{res.method}: {res.mode} mode, n = {res.n}, failed = {res.n_failed} {res.failures or ''}, "
        f"{res.elapsed_s * 1e3:.1f} ms"
    )
    names, cols, release = moment_table(res, vaulter)
    if vaulter is not None:
        print(f"  {athlete_line(vaulter, res.problem)}")
    heads = [n.replace("_", " ") if vaulter is None else si_heading(n) for n in names]
    print("  " + " ".join(f"{h:>{8 if i == 0 else 10}}" for i, h in enumerate(heads)))
    for i in np.linspace(0, len(res.t) - 1, min(len(res.t), 11)).astype(int):
        print(f"  {cols[0][i]:8.4f} " + " ".join(f"{c[i]:10.6f}" for c in cols[1:]))
    if release:
        print(f"  {'release outcome':<16} {'mean':>10} {'std':>10}")
        for name, (mu, sd) in release.items():
            print(f"  {name:<16} {mu:10.6f} {sd:10.6f}")
    if res.shares:
        _print_shares(res)


def _print_shares(res) -> None:
    print("  variance shares at the last grid time" + (" / of the apex" if res.release else ""))
    for name, d in res.shares.items():
        extra = f", apex {d['apex']:.3f}" if "apex" in d else ""
        print(
            f"    {name:<12} x {float(np.atleast_1d(d['x'])[-1]):.3f}, y {float(np.atleast_1d(d['y'])[-1]):.3f}{extra}"
        )
