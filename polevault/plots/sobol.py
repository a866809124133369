"""Figures of Sobol indices (matplotlib, imported only when a figure is drawn): the indices of x(t) and
y(t) over time, and a bar chart of the release outcomes' indices (with Monte Carlo's intervals)."""

from __future__ import annotations

import numpy as np

from .figures import _pyplot


def _title(res) -> str:
    how = f"collocation q = {res.q}" if res.method == "collocation" else f"Monte Carlo, n = {res.n_base}"
    return f"Sobol indices ({how}, {res.n} runs, {res.mode} mode)"


#: an output's indices are drawn only where its variance exceeds this fraction of its largest variance over
#: time: at tau = 0 the variance is zero (every vault starts at the plant) and the indices, ratios of
#: variances, are undefined (0/0: a method returns 0 there, then jumps to the true shares)
VARIANCE_FLOOR = 1e-9


def defined(variance) -> np.ndarray:
    """Where the indices of an output with this variance over time are defined (see :data:`VARIANCE_FLOOR`)."""
    v = np.asarray(variance, dtype=float)
    return v > VARIANCE_FLOOR * np.max(v, initial=0.0)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first index, index after the last) of each run of True in ``mask``."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return list(zip(edges[::2], edges[1::2]))


def time_figure(res):
    """The first-order (solid) and total (dashed) indices of x(t) and y(t), one colour per parameter;
    one panel per grid output of ``res`` (a :class:`polevault.SobolResult` with ``x`` or ``y``).  Monte
    Carlo's confidence band of the total index is shaded.  Times where the output's variance is below
    :data:`VARIANCE_FLOOR` of its largest (tau = 0: every vault starts at the plant) are left out and
    shaded grey: the indices are undefined there.  Returns the figure."""
    grid = [o for o in res.outputs if o in ("x", "y")]
    if not grid:
        raise ValueError(f"`res` must have the indices of x or y to draw them over time, got outputs {res.outputs}")
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(grid), figsize=(5 * len(grid), 4), squeeze=False)
    t = np.asarray(res.t, dtype=float)
    for ax, out in zip(axes[0], grid):
        ok = defined(res.variance[out])
        shown = lambda values: np.where(ok, np.asarray(values, dtype=float), np.nan)  # noqa: E731
        for k, p in enumerate(res.params):
            colour = f"C{k}"
            ax.plot(t, shown(res.first[out][p]), color=colour, lw=1.5, label=f"{p} first order")
            ax.plot(t, shown(res.total[out][p]), color=colour, lw=1.2, ls="--", label=f"{p} total")
            if res.total_ci is not None:
                ci = np.asarray(res.total_ci[out][p])
                ax.fill_between(t, shown(ci[:, 0]), shown(ci[:, 1]), color=colour, alpha=0.15, lw=0)
        label = f"variance < {VARIANCE_FLOOR:g} of its max: undefined"
        for i0, i1 in _runs(~ok):  # each run of undefined times, to the next defined one
            ax.axvspan(t[i0], t[min(i1, len(t) - 1)], color="0.85", lw=0, label=label)
            label = None
        ax.set_xlabel(r"$\tau$")
        ax.set_ylabel(rf"Sobol index of ${out}(\tau)$")
        ax.set_ylim(-0.05, 1.05)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(_title(res))
    fig.tight_layout()
    return fig


def bar_figure(res):
    """Grouped bars of the first-order (solid) and total (hatched) index of each parameter for each
    release outcome of ``res``; Monte Carlo's confidence intervals as error bars.  Returns the figure."""
    scalar = [o for o in res.outputs if o not in ("x", "y")]
    if not scalar:
        raise ValueError(f"`res` must have release outcomes to draw their bars, got outputs {res.outputs}")
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(min(14.0, max(6.0, 0.6 * len(scalar) * len(res.params))), 4.5))
    x = np.arange(len(scalar))
    width = 0.8 / (2 * len(res.params))
    for k, p in enumerate(res.params):
        for j, kind in enumerate(("first", "total")):
            values = np.array([getattr(res, kind)[o][p] for o in scalar])
            err = None
            cis = getattr(res, f"{kind}_ci")
            if cis is not None:
                ci = np.array([cis[o][p] for o in scalar])
                err = np.abs(np.stack([values - ci[:, 0], ci[:, 1] - values]))
            offset = (2 * k + j - len(res.params) + 0.5) * width
            ax.bar(
                x + offset,
                values,
                width,
                yerr=err,
                capsize=2,
                color=f"C{k}",
                alpha=1.0 if kind == "first" else 0.55,
                hatch=None if kind == "first" else "//",
                label=f"{p} {'first order' if kind == 'first' else 'total'}",
            )
    ax.set_xticks(x, scalar)
    ax.set_xlabel("release outcome")
    ax.set_ylabel("Sobol index")
    ax.set_ylim(0, 1.05)
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=7, ncol=len(res.params))
    ax.set_title(_title(res))
    fig.tight_layout()
    return fig
