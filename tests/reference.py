"""Independent SciPy reference for the pole-vault spring-mass model.

The equations are written out here by hand (numpy), *not* taken from ``polevault.model.kernels``, and
integrated with SciPy's DOP853 at ``rtol = atol = 1e-12``; the release is a terminal event.  Tests
of the runtime core, Monte Carlo and perturbation modules compare against these functions.

State s = (r, r', theta, theta'); parameters (eps, v0, theta0) with v0 = vartheta0:

    r''     = r theta'^2 + 1 - r - eps sin(theta)
    theta'' = -2 r' theta' / r - eps cos(theta) / r

Initial state r = 1, theta = theta0, r' = -v0 cos(theta0), theta' = v0 sin(theta0).  Release: the
first upward crossing of r = 1 after the compression.

API
---
``initial_state(v0, th0)``                    -> (4,) initial state
``rhs(t, s, eps)``                            -> (4,) ds/dtau
``reference_release(eps, v0, th0)``           -> (tau_f, state at release (4,))
``reference_state(eps, v0, th0, t_eval)``     -> (len(t_eval), 4) states on the spring (no release)
``cartesian(s)``                              -> (..., 4) (x, y, x', y') of polar states (..., 4)
``energy(s, eps)``                            -> (...) energy of polar states (..., 4)
``release_outcomes(eps, v0, th0)``            -> dict tau_f, x_f, y_f, xdot_f, ydot_f, apex
``reference_spring_peak(eps, v0, th0)``       -> (time, height) of the first maximum of y on the spring
``reference_takeoff(eps, th0)``               -> vartheta0 with x' = 0 at the release (brentq)
"""

from __future__ import annotations

import functools

import numpy as np
from scipy.integrate import solve_ivp

RTOL = 1e-12
ATOL = 1e-12
METHOD = "DOP853"
#: horizon searched for the release
T_MAX = 30.0


def initial_state(v0: float, th0: float) -> np.ndarray:
    """(r, r', theta, theta') at tau = 0: the mass moves horizontally towards -x at speed v0."""
    return np.array([1.0, -v0 * np.cos(th0), th0, v0 * np.sin(th0)])


def rhs(t: float, s: np.ndarray, eps: float) -> np.ndarray:
    """Right-hand side of the polar equations of motion (hand-written)."""
    r, rd, th, thd = s
    return np.array(
        [
            rd,
            r * thd**2 + 1.0 - r - eps * np.sin(th),
            thd,
            -2.0 * rd * thd / r - eps * np.cos(th) / r,
        ]
    )


def _release_event(t, s, eps):
    return s[0] - 1.0


_release_event.terminal = True
_release_event.direction = 1.0  # r - 1 crossing upwards: the re-extension after the compression


def _to_event(eps: float, v0: float, th0: float, t_max: float, event):
    """solve_ivp of the spring from the initial state over [0, t_max], with ``event`` located."""
    return solve_ivp(
        rhs, (0.0, t_max), initial_state(v0, th0), method=METHOD, rtol=RTOL, atol=ATOL, events=event, args=(float(eps),)
    )


@functools.lru_cache(maxsize=512)
def _release(eps: float, v0: float, th0: float, t_max: float):
    sol = _to_event(eps, v0, th0, t_max, _release_event)
    # r starts at 1 going down (r' = -v0 cos th0 < 0), so t = 0 is not an upward crossing
    times = sol.t_events[0]
    times_pos = times[times > 1e-9]
    if len(times_pos) == 0:
        raise RuntimeError(f"reference: no release before tau = {t_max} (eps={eps}, v0={v0}, th0={th0})")
    idx = int(np.flatnonzero(times > 1e-9)[0])
    return float(times_pos[0]), np.array(sol.y_events[0][idx])


def reference_release(eps: float, v0: float, th0: float, t_max: float = T_MAX) -> tuple[float, np.ndarray]:
    """Release time tau_f and the state (4,) there (first upward crossing of r = 1)."""
    tau, s = _release(float(eps), float(v0), float(th0), float(t_max))
    return tau, s.copy()


def reference_state(eps: float, v0: float, th0: float, t_eval) -> np.ndarray:
    """States (len(t_eval), 4) at ``t_eval`` when the mass stays on the spring (no release)."""
    t_eval = np.atleast_1d(np.asarray(t_eval, dtype=float))
    t_end = float(t_eval.max())
    s0 = initial_state(v0, th0)
    if t_end == 0.0:
        return np.tile(s0, (len(t_eval), 1))
    sol = solve_ivp(
        rhs,
        (0.0, t_end),
        s0,
        method=METHOD,
        rtol=RTOL,
        atol=ATOL,
        t_eval=np.sort(t_eval),
        args=(float(eps),),
        dense_output=False,
    )
    if not sol.success:
        raise RuntimeError(f"reference: {sol.message}")
    order = np.argsort(t_eval, kind="stable")
    out = np.empty((len(t_eval), 4))
    out[order] = sol.y.T
    return out


def cartesian(s) -> np.ndarray:
    """(x, y, x', y') of polar states ``s`` (..., 4)."""
    s = np.asarray(s, dtype=float)
    r, rd, th, thd = s[..., 0], s[..., 1], s[..., 2], s[..., 3]
    c, sn = np.cos(th), np.sin(th)
    return np.stack([r * c, r * sn, rd * c - r * thd * sn, rd * sn + r * thd * c], axis=-1)


def energy(s, eps: float) -> np.ndarray:
    """E = (r'^2 + r^2 theta'^2)/2 + (1 - r)^2/2 + eps r sin(theta) of polar states (..., 4)."""
    s = np.asarray(s, dtype=float)
    r, rd, th, thd = s[..., 0], s[..., 1], s[..., 2], s[..., 3]
    return 0.5 * (rd**2 + r**2 * thd**2) + 0.5 * (1.0 - r) ** 2 + eps * r * np.sin(th)


def release_outcomes(eps: float, v0: float, th0: float, t_max: float = T_MAX) -> dict:
    """tau_f, x_f, y_f, xdot_f, ydot_f and the free-flight apex y_f + y'_f^2/(2 eps)."""
    tau, s = reference_release(eps, v0, th0, t_max)
    x, y, xd, yd = cartesian(s)
    return {"tau_f": tau, "x_f": x, "y_f": y, "xdot_f": xd, "ydot_f": yd, "apex": y + yd**2 / (2.0 * eps)}


def _ydot_event(t, s, eps):
    r, rd, th, thd = s
    return rd * np.sin(th) + r * thd * np.cos(th)


_ydot_event.terminal = False  # y' = 0 at tau = 0 (horizontal arrival): keep going, skip that one
_ydot_event.direction = -1.0  # y' turning from + to -: a maximum of y


def reference_spring_peak(eps: float, v0: float, th0: float, t_max: float = T_MAX) -> tuple[float, float]:
    """(time, height) of the first maximum of y(t) = r sin(theta) when the mass stays on the spring."""
    sol = _to_event(eps, v0, th0, t_max, _ydot_event)
    keep = np.flatnonzero(sol.t_events[0] > 1e-9)
    if len(keep) == 0:
        raise RuntimeError(f"reference: y has no maximum before tau = {t_max}")
    s = sol.y_events[0][keep[0]]
    return float(sol.t_events[0][keep[0]]), float(s[0] * np.sin(s[2]))


def reference_takeoff(eps: float, th0: float, bracket=(0.05, 3.0), xtol: float = 1e-14) -> float:
    """vartheta0 with x' = 0 at the release (brentq on the reference solution); independent of polevault."""
    from scipy.optimize import brentq

    def xdot_f(v0):
        return release_outcomes(eps, v0, th0)["xdot_f"]

    grid = np.linspace(bracket[0], bracket[1], 60)
    vals = []
    for v in grid:
        try:
            vals.append(xdot_f(v))
        except RuntimeError:
            vals.append(np.nan)
    for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:]):
        if np.isfinite(fa) and np.isfinite(fb) and fa * fb < 0:
            return brentq(xdot_f, a, b, xtol=xtol, rtol=1e-15)
    raise RuntimeError(f"reference: no takeoff in {bracket} (eps={eps}, th0={th0})")
