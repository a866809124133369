"""Figures (matplotlib, Agg backend; imported only when a figure is drawn)."""
from __future__ import annotations

import math

import numpy as np


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def trajectory_figure(traj=None, *, eps: float = 0.1, theta0: float = math.pi / 6, vartheta0: float | None = None,
                      n_springs: int = 6, ax=None):
    """Fig. 2 of the paper: the x-y path of the mass, pole phase and flight.

    Draws the spring at ``n_springs`` instants of the pole phase, marks the release and the apex,
    equal axes, labels in the paper's symbols.  ``traj`` is a release-mode :class:`Trajectory`
    (simulated from eps, theta0, vartheta0 when None).  Returns the figure.
    """
    from .trajectory import simulate

    if traj is None:
        traj = simulate(eps, theta0, vartheta0, mode="release")
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 5.6))
    else:
        fig = ax.figure
    n = traj.n_pole
    ax.plot(traj.x[:n], traj.y[:n], color="C0", lw=2, label="on the pole (spring)")
    if n < len(traj.t):
        ax.plot(traj.x[n - 1:], traj.y[n - 1:], color="C1", lw=2, ls="--", label="free flight")
    for i in np.linspace(0, n - 1, n_springs).astype(int):
        ax.plot([0, traj.x[i]], [0, traj.y[i]], color="0.6", lw=1)
        ax.plot(traj.x[i], traj.y[i], "o", color="0.4", ms=3)
    ax.plot([0], [0], "k^", ms=8, label="pivot")
    if traj.release is not None:
        ax.plot(traj.release["x"], traj.release["y"], "s", color="C3", ms=7,
                label=rf"release $\tau_f$ = {traj.release_time:.3f}")
    if traj.apex_height is not None and n < len(traj.t):
        i = int(np.argmax(traj.y))
        ax.plot(traj.x[i], traj.y[i], "*", color="C2", ms=12, label=f"apex h = {traj.apex_height:.3f}")
    ax.set_aspect("equal")
    ax.set_xlabel(r"$x = r\cos\theta$ (over $R_0$)")
    ax.set_ylabel(r"$y = r\sin\theta$ (over $R_0$)")
    ax.set_title(rf"$\varepsilon$ = {traj.eps:g}, $\theta_0$ = {math.degrees(traj.theta0):.4g}$^\circ$, "
                 rf"$\vartheta_0$ = {traj.vartheta0:.4f}")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def save(fig, path) -> None:
    fig.savefig(path, dpi=120)
    _pyplot().close(fig)
