"""Figures (matplotlib, Agg backend; imported only when a figure is drawn)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..runtime import outputs


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def trajectory_figure(
    traj=None,
    *,
    eps: float = 0.1,
    theta0: float = math.pi / 6,
    vartheta0: float | None = None,
    n_springs: int = 6,
    ax=None,
    vaulter=None,
):
    """Fig. 2 of the paper: the x-y path of the mass, pole phase and flight.

    Draws the spring at ``n_springs`` instants of the pole phase, marks the release and the apex,
    equal axes, labels in the paper's symbols.  ``traj`` is a release-mode :class:`Trajectory`
    (simulated from eps, theta0, vartheta0 when None).  With ``vaulter`` (a :class:`polevault.Vaulter`
    of this vault, its unknown may be open) lengths are in metres and times in seconds.  Returns the figure.
    """
    from ..model.trajectory import simulate

    if traj is None:
        traj = simulate(eps, theta0, vartheta0, mode="release")
    length, time, unit = 1.0, 1.0, ""
    if vaulter is not None:
        from ..athlete.units import matching_vaulter

        v = matching_vaulter(vaulter, eps=traj.eps, theta0=traj.theta0, vartheta0=traj.vartheta0)
        assert v.time_scale is not None  # a complete vaulter has its scales
        length, time, unit = v.length_scale, v.time_scale, " m"
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 5.6))
    else:
        fig = ax.figure
    n = traj.n_pole
    x, y = traj.x * length, traj.y * length
    ax.plot(x[:n], y[:n], color="C0", lw=2, label="on the pole (spring)")
    if n < len(traj.t):
        ax.plot(x[n - 1 :], y[n - 1 :], color="C1", lw=2, ls="--", label="free flight")
    for i in np.linspace(0, n - 1, n_springs).astype(int):
        ax.plot([0, x[i]], [0, y[i]], color="0.6", lw=1)
        ax.plot(x[i], y[i], "o", color="0.4", ms=3)
    ax.plot([0], [0], "k^", ms=8, label="pivot")
    if traj.release is not None:
        when = rf"$\tau_f$ = {traj.release_time:.3f}" if vaulter is None else f"t = {traj.release_time * time:.3f} s"
        ax.plot(traj.release["x"] * length, traj.release["y"] * length, "s", color="C3", ms=7, label=f"release {when}")
    if traj.apex_height is not None and n < len(traj.t):
        i = int(np.argmax(traj.y))
        ax.plot(x[i], y[i], "*", color="C2", ms=12, label=f"apex h = {traj.apex_height * length:.3f}{unit}")
    ax.set_aspect("equal")
    over = r"(over $R_0$)" if vaulter is None else "(m)"
    ax.set_xlabel(rf"$x = r\cos\theta$ {over}")
    ax.set_ylabel(rf"$y = r\sin\theta$ {over}")
    title = (
        rf"$\varepsilon$ = {traj.eps:g}, $\theta_0$ = {math.degrees(traj.theta0):.4g}$^\circ$, "
        rf"$\vartheta_0$ = {traj.vartheta0:.4f}"
    )
    if vaulter is not None:
        title = (
            f"{v.mass:g} kg, $R_0$ = {v.pole_length:g} m, {v.speed:.2f} m/s, "
            rf"{math.degrees(v.model_parameters()[2]):.4g}$^\circ$, k = {v.stiffness:.0f} N/m"
        )
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def image_formats() -> tuple[str, ...]:
    """The file extensions matplotlib can write (png, pdf, svg, ...), without the dot, sorted."""
    from matplotlib.backend_bases import FigureCanvasBase

    return tuple(sorted(FigureCanvasBase.get_supported_filetypes()))


def image_format(path, name: str = "path") -> str:
    """The image format named by the extension of ``path``; ``ValueError`` (naming ``name``) for none or an
    unknown one.  A known extension is required so the file written is the one named: matplotlib would
    append ".png" to "fig" and write "fig.png"."""
    suffix = Path(path).suffix.lower().lstrip(".")
    formats = image_formats()
    if suffix not in formats:
        raise ValueError(
            f"`{name}` must end in an image extension ({', '.join('.' + f for f in formats)}), got {str(path)!r}"
        )
    return suffix


def save(fig, path, *, stage: outputs.Stage | None = None) -> None:
    """Write ``fig`` to ``path`` in the format of its extension and close it.

    The file appears complete or not at all (written under a temporary name, then renamed); with
    ``stage`` the rename waits for ``stage``'s commit.  Missing parent directories are created.
    """
    try:
        fmt = image_format(path)
        with stage.open(path, "wb") if stage is not None else outputs.atomic(path, "wb") as fh:
            fig.savefig(fh, format=fmt, dpi=120)
    finally:
        _pyplot().close(fig)


_STYLE = {
    "mc": dict(color="k", lw=1.5, label="Monte Carlo"),
    "pm1": dict(color="C0", lw=1.5, ls="--", label="PM order 1"),
    "pm2": dict(color="C3", lw=1.2, ls=":", label="PM order 2"),
    "gh5": dict(color="C2", lw=1.0, ls="-.", label="collocation GH q=5"),
}


def band_figure(results: dict, which: str):
    """Figs. 3/4: mean and +-std band of x(t) or y(t), Monte Carlo against the perturbation method.

    ``results`` maps method ("mc", "pm1", "pm2") -> :class:`Moments` at one sigma.
    """
    plt = _pyplot()
    fig, (ax_mean, ax_std) = plt.subplots(1, 2, figsize=(10, 4))
    sigma = next(iter(results.values())).problem.get("sigma", {})
    for method, res in results.items():
        mean, std = getattr(res, f"mean_{which}"), getattr(res, f"std_{which}")
        style = _STYLE.get(method, dict(label=method))
        ax_mean.plot(res.t, mean, **style)
        if method == "mc":
            ax_mean.fill_between(res.t, mean - std, mean + std, color="0.8", label="MC mean +- std")
        else:
            ax_mean.plot(res.t, mean - std, color=style.get("color"), lw=0.8, ls=style.get("ls"))
            ax_mean.plot(res.t, mean + std, color=style.get("color"), lw=0.8, ls=style.get("ls"))
        ax_std.plot(res.t, std, **style)
    ax_mean.set_xlabel(r"$\tau$")
    ax_mean.set_ylabel(rf"$E[{which}(\tau)]$ and $\pm$ std")
    ax_std.set_xlabel(r"$\tau$")
    ax_std.set_ylabel(rf"std of ${which}(\tau)$")
    ax_mean.legend(fontsize=8)
    ax_std.legend(fontsize=8)
    fig.suptitle(rf"${which}(\tau)$, sigma = {', '.join(f'{k} {v:.0%}' for k, v in sigma.items())}")
    fig.tight_layout()
    return fig


def std_figure(results_by_sigma: dict):
    """Fig. 5: std of x(t) and y(t) at each sigma, Monte Carlo against PM order 1 (and 2)."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for which, ax in zip("xy", axes):
        for k, (sigma, results) in enumerate(results_by_sigma.items()):
            for method, res in results.items():
                style = dict(_STYLE.get(method, {}))
                style["label"] = f"{style.get('label', method)}, sigma = {sigma:.0%}"
                style["alpha"] = 1.0 if k == 0 else 0.6
                style["lw"] = 1.5 if k == 0 else 2.5
                ax.plot(res.t, getattr(res, f"std_{which}"), **style)
        ax.set_xlabel(r"$\tau$")
        ax.set_ylabel(rf"std of ${which}(\tau)$")
        ax.legend(fontsize=7)
    sigmas = ", ".join(f"{s:.0%}" for s in results_by_sigma)
    fig.suptitle(rf"std of $x(\tau)$ and $y(\tau)$ at sigma = {sigmas}: Monte Carlo against the perturbation method")
    fig.tight_layout()
    return fig


def apex_figure(samples_by_sigma: dict, release_by_sigma: dict):
    """Fig. 6 (new): apex distribution, MC histogram against the PM normal approximations."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(samples_by_sigma), figsize=(5 * len(samples_by_sigma), 4))
    axes = np.atleast_1d(axes)
    from ..model.kernels import RELEASE_NAMES

    col = RELEASE_NAMES.index("apex")
    for ax, (sigma, values) in zip(axes, samples_by_sigma.items()):
        h = values[:, col]
        ax.hist(h, bins=50, density=True, color="0.75", label=f"Monte Carlo (n = {len(h)})")
        grid = np.linspace(h.min(), h.max(), 300)
        for method in ("pm1", "pm2", "gh5"):
            res = release_by_sigma[sigma].get(method)
            if res is None:
                continue
            mu, sd = res.release["apex"]
            ax.plot(grid, np.exp(-0.5 * ((grid - mu) / sd) ** 2) / (sd * math.sqrt(2 * math.pi)), **_STYLE[method])
        ax.set_xlabel("free-flight apex $h$ (over $R_0$)")
        ax.set_ylabel("density")
        ax.set_title(f"sigma = {sigma:.0%}")
        ax.legend(fontsize=8)
    fig.suptitle("distribution of the free-flight apex: Monte Carlo against the normal approximations")
    fig.tight_layout()
    return fig
