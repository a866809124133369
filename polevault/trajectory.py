"""Single trajectories: on the spring for a whole horizon, or released at tau_f and then flying."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import integrate, kernels, rk4, validate

MODES = ("release", "spring")


@dataclass(frozen=True)
class Trajectory:
    """One vault on a time grid.

    Arrays share the grid ``t``.  On the pole (``t <= release_time``) r, theta are the spring's length
    and angle; in flight they are the polar coordinates of the mass about the pivot.  In release mode
    the grid holds the pole phase at steps of ``dt``, the release instant, then the flight at steps of
    ``dt`` up to ``t_end`` (default: the apex).
    """

    mode: str
    eps: float
    theta0: float
    vartheta0: float
    dt: float
    t: np.ndarray
    r: np.ndarray
    rdot: np.ndarray
    theta: np.ndarray
    thetadot: np.ndarray
    x: np.ndarray
    y: np.ndarray
    xdot: np.ndarray
    ydot: np.ndarray
    n_pole: int  # t[:n_pole] are on the pole (release mode: through the release instant)
    release_time: float | None = None
    release: dict | None = None  # x, y, xdot, ydot at the release
    apex_time: float | None = None  # tau_f + y'_f/eps: the vertex of the flight parabola
    apex_height: float | None = None  # y_f + y'_f^2/(2 eps) (the generated apex kernel)

    def to_dict(self) -> dict:
        out = {}
        for name, value in self.__dict__.items():
            out[name] = value.tolist() if isinstance(value, np.ndarray) else value
        return out


def simulate(eps: float = 0.1, theta0: float = math.pi / 6, vartheta0: float | None = None, *,
             mode: str = "release", t_end: float | None = None, dt: float = 1e-3,
             t_max: float = 30.0) -> Trajectory:
    """Integrate one vault with RK4.

    Parameters
    ----------
    eps, theta0, vartheta0 : float
        Static deflection, plant angle (rad, in (0, pi/2)) and run-up speed; ``vartheta0=None`` takes
        the ideal takeoff speed for (eps, theta0).
    mode : {"release", "spring"}
        ``"release"``: the mass lets go at the first upward crossing of r = 1 and flies ballistically;
        ``t_end`` defaults to the apex.  ``"spring"``: the mass stays on the spring up to ``t_end``,
        which defaults to the release time tau_f of the same vault.
    dt : float
        RK4 step (steps are shortened slightly so the grid lands on ``t_end``).
    t_max : float
        Horizon within which a release must happen.
    """
    validate.choice("mode", mode, MODES)
    t_max = validate.positive("t_max", t_max)
    if vartheta0 is None:
        from .takeoff import solve_takeoff

        vartheta0 = solve_takeoff(eps, theta0, dt=dt).vartheta0
    eps, vartheta0, theta0 = validate.params(eps, vartheta0, theta0)
    if t_end is not None:
        t_end = validate.positive("t_end", t_end)
    dt = validate.dt(dt, t_end if t_end is not None else t_max)
    p = np.array([eps, vartheta0, theta0])
    where = f"eps={eps:.6g}, vartheta0={vartheta0:.6g}, theta0={theta0:.6g}"
    s0 = np.empty(4)
    kernels.initial_state(p, s0)

    if mode == "spring" and t_end is not None:
        times = integrate.uniform_times(t_end, dt)
        states = np.empty((len(times), 4))
        status, count, tau = integrate.run(rk4.STATE, s0, p, times, False, True, states, np.empty(4))
        integrate.raise_for_status(status, tau, where)
        return _assemble(mode, p, dt, times, states, len(times))

    # release first: the spring-mode default horizon is tau_f, and release mode needs it anyway
    # (segment by segment: memory follows tau_f, not t_max; spring mode needs only tau_f here)
    event = np.empty(4)
    if mode == "release":
        status, tau, times, states = integrate.run_to_release(rk4.STATE, s0, p, t_max, dt, True, event, keep=True)
    else:
        status, tau = integrate.run_to_release(rk4.STATE, s0, p, t_max, dt, True, event)
    integrate.raise_for_status(status, tau, where, horizon="t_max")
    q = np.empty(4)
    kernels.outputs(event, p, q)
    release = dict(zip(kernels.OUTPUT_NAMES, map(float, q)))
    # the apex is the vertex of the flight parabola, h = y_f + y'_f^2/(2 eps) at tau_f + y'_f/eps, as in
    # every other driver (the generated apex kernel); a mass falling at release has its vertex before tau_f
    apex_time = tau + q[3] / eps
    h = np.empty(8)
    kernels.apex_height(event, p, h)
    apex = float(h[0])
    if mode == "spring":
        times = integrate.uniform_times(tau, dt)
        states = np.empty((len(times), 4))
        status, _, t_last = integrate.run(rk4.STATE, s0, p, times, False, True, states, np.empty(4))
        integrate.raise_for_status(status, t_last, where)
        return _assemble(mode, p, dt, times, states, len(times), tau, release, apex_time, apex)

    end = max(apex_time, tau) if t_end is None else t_end
    pole_t = np.append(times, tau)
    pole_s = np.vstack([states, event])
    n_pole = len(pole_t)
    if end > tau:
        flight_t = integrate.uniform_times(end, dt, tau)[1:]
    else:
        flight_t = np.empty(0)
        keep = pole_t <= end
        pole_t, pole_s, n_pole = pole_t[keep], pole_s[keep], int(keep.sum())
    flight_q = np.empty((len(flight_t), 4))
    integrate.flight_of(flight_t, tau, event, p, flight_q)
    traj = _assemble(mode, p, dt, pole_t, pole_s, n_pole, tau, release, apex_time, apex, flight_t, flight_q)
    return traj


def _assemble(mode, p, dt, t, states, n_pole, tau=None, release=None, apex_time=None, apex=None,
              flight_t=None, flight_q=None) -> Trajectory:
    n = len(t)
    q = np.empty((n, 4))
    integrate.outputs_of(states, p, q)
    s = states[:n]
    if flight_t is not None and len(flight_t):
        fq = flight_q
        r = np.hypot(fq[:, 0], fq[:, 1])
        theta = np.arctan2(fq[:, 1], fq[:, 0])
        rdot = (fq[:, 0] * fq[:, 2] + fq[:, 1] * fq[:, 3]) / r
        thetadot = (fq[:, 0] * fq[:, 3] - fq[:, 1] * fq[:, 2]) / r**2
        s = np.vstack([s, np.column_stack([r, rdot, theta, thetadot])])
        q = np.vstack([q, fq])
        t = np.concatenate([t, flight_t])
    arrays = {name: np.ascontiguousarray(s[:, i]) for i, name in enumerate(kernels.STATE_NAMES)}
    arrays.update({name: np.ascontiguousarray(q[:, i]) for i, name in enumerate(kernels.OUTPUT_NAMES)})
    return Trajectory(mode=mode, eps=float(p[0]), theta0=float(p[2]), vartheta0=float(p[1]), dt=dt,
                      t=np.asarray(t, dtype=float), n_pole=n_pole, release_time=tau, release=release,
                      apex_time=apex_time, apex_height=apex, **arrays)
