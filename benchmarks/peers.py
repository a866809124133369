"""The alternatives a user would write instead of polevault, on workload W.

Each peer takes the same parameter draws (n, 3) and the same output grid, integrates the polar
equations of the paper (corrected: -eps cos(theta)/r), and returns (mean_x, std_x, mean_y, std_y).
They are written the way a competent user would write them, not handicapped.
"""

from __future__ import annotations

import math

import numba
import numpy as np


def _moments(x: np.ndarray, y: np.ndarray):
    return x.mean(axis=0), x.std(axis=0, ddof=1), y.mean(axis=0), y.std(axis=0, ddof=1)


def _polar(t, s, eps):
    r, rd, th, thd = s
    return [rd, r * thd * thd + 1.0 - r - eps * math.sin(th), thd, -(2.0 * rd * thd + eps * math.cos(th)) / r]


def solve_ivp_loop(params: np.ndarray, grid: np.ndarray):
    """A per-sample ``scipy.integrate.solve_ivp`` loop (RK45, rtol 1e-8, atol 1e-10, t_eval = grid)."""
    from scipy.integrate import solve_ivp

    n = len(params)
    x = np.empty((n, len(grid)))
    y = np.empty((n, len(grid)))
    for i, (eps, v0, th0) in enumerate(params):
        s0 = [1.0, -v0 * math.cos(th0), th0, v0 * math.sin(th0)]
        sol = solve_ivp(_polar, (0.0, grid[-1]), s0, method="RK45", rtol=1e-8, atol=1e-10, t_eval=grid, args=(eps,))
        x[i] = sol.y[0] * np.cos(sol.y[2])
        y[i] = sol.y[0] * np.sin(sol.y[2])
    return _moments(x, y)


def numpy_rk4(params: np.ndarray, times: np.ndarray, index: np.ndarray):
    """RK4 vectorised across samples in plain NumPy, on the same step times as polevault."""
    eps, v0, th0 = params[:, 0], params[:, 1], params[:, 2]
    s = np.array([np.ones_like(eps), -v0 * np.cos(th0), th0, v0 * np.sin(th0)])

    def f(s):
        r, rd, th, thd = s
        return np.array([rd, r * thd * thd + 1.0 - r - eps * np.sin(th), thd, -(2.0 * rd * thd + eps * np.cos(th)) / r])

    record = {int(k): j for j, k in enumerate(index)}
    x = np.empty((len(params), len(index)))
    y = np.empty((len(params), len(index)))

    def keep(k, s):
        j = record.get(k)
        if j is not None:
            x[:, j] = s[0] * np.cos(s[2])
            y[:, j] = s[0] * np.sin(s[2])

    keep(0, s)
    for k in range(len(times) - 1):
        h = times[k + 1] - times[k]
        k1 = f(s)
        k2 = f(s + 0.5 * h * k1)
        k3 = f(s + 0.5 * h * k2)
        k4 = f(s + h * k3)
        s = s + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        keep(k + 1, s)
    return _moments(x, y)


@numba.njit(inline="always")
def _f(r, rd, th, thd, eps):
    return rd, r * thd * thd + 1.0 - r - eps * math.sin(th), thd, -(2.0 * rd * thd + eps * math.cos(th)) / r


@numba.njit(parallel=True, cache=True)
def _njit_polar(params, times, index, x, y):
    n = params.shape[0]
    for i in numba.prange(n):
        eps, v0, th0 = params[i, 0], params[i, 1], params[i, 2]
        r, rd, th, thd = 1.0, -v0 * math.cos(th0), th0, v0 * math.sin(th0)
        j = 0
        if index[0] == 0:
            x[i, 0] = r * math.cos(th)
            y[i, 0] = r * math.sin(th)
            j = 1
        for k in range(times.shape[0] - 1):
            h = times[k + 1] - times[k]
            a1, b1, c1, d1 = _f(r, rd, th, thd, eps)
            a2, b2, c2, d2 = _f(r + 0.5 * h * a1, rd + 0.5 * h * b1, th + 0.5 * h * c1, thd + 0.5 * h * d1, eps)
            a3, b3, c3, d3 = _f(r + 0.5 * h * a2, rd + 0.5 * h * b2, th + 0.5 * h * c2, thd + 0.5 * h * d2, eps)
            a4, b4, c4, d4 = _f(r + h * a3, rd + h * b3, th + h * c3, thd + h * d3, eps)
            r += h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
            rd += h / 6.0 * (b1 + 2 * b2 + 2 * b3 + b4)
            th += h / 6.0 * (c1 + 2 * c2 + 2 * c3 + c4)
            thd += h / 6.0 * (d1 + 2 * d2 + 2 * d3 + d4)
            if j < index.shape[0] and index[j] == k + 1:
                x[i, j] = r * math.cos(th)
                y[i, j] = r * math.sin(th)
                j += 1


def njit_polar(params: np.ndarray, times: np.ndarray, index: np.ndarray):
    """A straightforward per-sample ``@njit(parallel=True)`` RK4 in polar coordinates (math.sin/cos)."""
    x = np.empty((len(params), len(index)))
    y = np.empty((len(params), len(index)))
    _njit_polar(params, times, index, x, y)
    return _moments(x, y)


def chaospy_pce(order: int, prob, evaluate):
    """chaospy pseudo-spectral polynomial chaos of ``order`` (Gauss-Hermite nodes, order + 1 per axis).

    ``evaluate(params (m, 3)) -> values (m, q)`` runs the model; returns (mean, std) of every column
    and the number of model runs.
    """
    import chaospy

    dims = len(prob.index)
    dist = chaospy.J(*[chaospy.Normal(0, 1) for _ in range(dims)])
    nodes, weights = chaospy.generate_quadrature(order, dist, rule="gaussian")
    expansion = chaospy.generate_expansion(order, dist)
    from polevault.uncertainty import study

    params = study.scaled(prob, nodes.T)
    values = evaluate(params)
    model = chaospy.fit_quadrature(expansion, nodes, weights, values)
    return np.asarray(chaospy.E(model, dist)), np.asarray(chaospy.Std(model, dist)), nodes.shape[1]


def _jax_ensemble():
    """The jitted JAX ensemble function, built once per process (float64 on the CPU)."""
    import jax

    jax.config.update("jax_enable_x64", True)
    jax.config.update("jax_platforms", "cpu")
    import jax.numpy as jnp
    from jax import lax

    def f(s, eps):
        r, rd, th, thd = s
        return jnp.stack(
            [rd, r * thd * thd + 1.0 - r - eps * jnp.sin(th), thd, -(2.0 * rd * thd + eps * jnp.cos(th)) / r]
        )

    def one(p, hs, slot, n_out):
        eps, v0, th0 = p[0], p[1], p[2]
        s0 = jnp.stack([1.0, -v0 * jnp.cos(th0), th0, v0 * jnp.sin(th0)])
        # row n_out is a scratch row that takes the steps not on the output grid
        buf = jnp.zeros((n_out + 1, 2)).at[slot[0]].set(jnp.stack([s0[0] * jnp.cos(s0[2]), s0[0] * jnp.sin(s0[2])]))

        def step(carry, inp):
            s, buf = carry
            h, j = inp
            k1 = f(s, eps)
            k2 = f(s + 0.5 * h * k1, eps)
            k3 = f(s + 0.5 * h * k2, eps)
            k4 = f(s + h * k3, eps)
            s = s + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            buf = buf.at[j].set(jnp.stack([s[0] * jnp.cos(s[2]), s[0] * jnp.sin(s[2])]))
            return (s, buf), None

        (_, buf), _ = lax.scan(step, (s0, buf), (hs, slot[1:]))
        return buf[:n_out]

    return jax.jit(jax.vmap(one, in_axes=(0, None, None, None)), static_argnums=3)


_JAX = []


def jax_vmap_rk4(params: np.ndarray, times: np.ndarray, index: np.ndarray):
    """JAX: RK4 by ``lax.scan`` over the same step times, ``jax.vmap`` over samples, float64, CPU, jitted.

    The first call compiles (the benchmark's warm-up); later calls with the same shapes reuse it.
    """
    if not _JAX:
        _JAX.append(_jax_ensemble())
    import jax.numpy as jnp

    n_out = len(index)
    slot = np.full(len(times), n_out, dtype=np.int64)  # step k's state goes to row slot[k]
    slot[index] = np.arange(n_out)
    xy = np.asarray(_JAX[0](jnp.asarray(params), jnp.asarray(np.diff(times)), jnp.asarray(slot), n_out))
    return _moments(xy[:, :, 0], xy[:, :, 1])
