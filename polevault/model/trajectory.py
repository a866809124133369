"""Single trajectories: on the spring for a whole horizon, or released at tau_f and then flying."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..runtime import budget, validate
from . import integrate, kernels, march, physical, rk4
from .parameters import SPACE
from .takeoff import T_MAX

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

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

    def __post_init__(self) -> None:
        # frozen all the way down: the arrays are read-only views (no copy: a trajectory can be large)
        for name, value in self.__dict__.items():
            if isinstance(value, np.ndarray):
                view = value.view()
                view.flags.writeable = False
                object.__setattr__(self, name, view)

    def to_dict(self) -> dict[str, Any]:
        out = {}
        for name, value in self.__dict__.items():
            out[name] = value.tolist() if isinstance(value, np.ndarray) else value
        return out

    def to_physical(self, vaulter: object) -> dict[str, Any]:  # a Vaulter, checked by the athlete layer above
        """This result in SI units for ``vaulter`` (a :class:`~polevault.Vaulter`), names carrying the unit;
        see :func:`polevault.athlete.units.trajectory_to_physical`."""
        return physical.to_physical(self, vaulter)


#: bytes a trajectory on the spring needs per point at its peak: t and the 8 state and output arrays,
#: plus the state and output buffers they are assembled from (peak RSS measured 134-141 B per point)
BYTES_PER_POINT = 18 * 8
#: bytes a trajectory with a flight needs per point at its peak: the flight's times and outputs, its polar
#: state (and their temporaries), the stacked state and outputs, then the 9 returned arrays (peak RSS
#: measured 205-213 B per point at 1e6-1e7 points)
BYTES_PER_FLIGHT_POINT = 28 * 8


def simulate(
    eps: float = 0.1,
    theta0: float = math.pi / 6,
    vartheta0: float | None = None,
    *,
    mode: str = "release",
    t_end: float | None = None,
    dt: float = 1e-3,
    t_max: float = T_MAX,
) -> Trajectory:
    """Integrate one vault with RK4.

    Parameters
    ----------
    eps, theta0, vartheta0 : float
        Static deflection (in [1e-3, 1)), plant angle (rad, in (0, pi/2)) and run-up speed (in (0, 10]);
        see :data:`polevault.model.parameters.SPACE`.  ``vartheta0=None`` takes the ideal takeoff speed for
        (eps, theta0).
    mode : {"release", "spring"}
        ``"release"``: the mass lets go at the first upward crossing of r = 1 and flies ballistically;
        ``t_end`` defaults to the apex (a ``t_end`` before the release ends the pole phase there).
        ``"spring"``: the mass stays on the spring up to ``t_end``, which defaults to the release time
        tau_f of the same vault.
    dt : float
        RK4 step, in [1e-6, 0.1] (steps are shortened slightly so the grid lands on ``t_end``).
    t_max : float
        Horizon within which a release must happen.  It costs no memory: the release is located by
        marching in bounded segments, and only the returned points are stored.

    A trajectory whose points cannot fit the available memory is refused (``ValueError`` giving the
    size) before it is stored; one estimated to take more than a few minutes warns first.
    """
    validate.choice("mode", mode, MODES)
    t_max = validate.positive("t_max", t_max)
    if vartheta0 is None:
        from .takeoff import ideal_release

        vartheta0 = SPACE.by_name(ideal_release(eps, theta0, dt=dt).p)["vartheta0"]
    eps, theta0, vartheta0 = _nominal(eps=eps, theta0=theta0, vartheta0=vartheta0)
    if t_end is not None:
        t_end = validate.positive("t_end", t_end)
    # not checked against t_end: the steps are shortened to land on it (a t_end < dt is one short step)
    dt = validate.dt(dt, t_max)
    p = SPACE.vector(eps=eps, vartheta0=vartheta0, theta0=theta0)
    where = SPACE.where(p)
    s0 = np.empty(4)
    kernels.initial_state(p, s0)

    if mode == "spring" and t_end is not None:
        times, states = _pole(s0, p, t_end, dt, where)
        return _assemble(mode, p, dt, times, states, len(times))

    # locate the release first, storing nothing: the spring-mode default horizon is tau_f, and the size
    # of a release-mode trajectory is known only once tau_f and the apex are
    count, tau, event, release, apex_time, apex = _locate_release(s0, p, eps, t_max, dt, where)
    if mode == "spring":
        times, states = _pole(s0, p, tau, dt, where)
        return _assemble(mode, p, dt, times, states, len(times), tau, release, apex_time, apex)

    end = max(apex_time, tau) if t_end is None else t_end
    if end < tau:  # the pole phase alone, landing on t_end (steps shortened as in spring mode)
        times, states = _pole(s0, p, end, dt, where)
        return _assemble(mode, p, dt, times, states, len(times), tau, release, apex_time, apex)
    n_flight = march.uniform_count(end, dt, tau) if end > tau else 0
    _require(count + 1 + n_flight, f"the trajectory to t = {end:.6g} at `dt` = {dt:g}", BYTES_PER_FLIGHT_POINT)
    pole_t, pole_s = _kept_pole(s0, p, t_max, dt, count, tau, event)
    flight_t = integrate.uniform_times(end, dt, tau)[1:] if end > tau else np.empty(0)
    flight_q = np.empty((len(flight_t), 4))
    integrate.flight_of(flight_t, tau, event, p, flight_q)
    return _assemble(mode, p, dt, pole_t, pole_s, len(pole_t), tau, release, apex_time, apex, flight_t, flight_q)


def _locate_release(
    s0: np.ndarray, p: np.ndarray, eps: float, t_max: float, dt: float, where: str
) -> tuple[int, float, np.ndarray, dict[str, float], float, float]:
    """The release, marched in segments without storing a step: the steps before it, tau_f, the state
    there, the outputs there, and the apex (time, height) of the flight that follows."""
    status, count, tau, event, _ = march.march(rk4.STATE, s0, p, march.uniform_segments(t_max, dt), True)
    integrate.raise_for_status(status, tau, where, horizon="t_max")
    q = np.empty(4)
    kernels.outputs(event, p, q)
    release = dict(zip(kernels.OUTPUT_NAMES, map(float, q)))
    # the apex is the vertex of the flight parabola, h = y_f + y'_f^2/(2 eps) at tau_f + y'_f/eps, as in
    # every other driver (the generated apex kernel); a mass falling at release has its vertex before tau_f
    apex_time = tau + q[3] / eps
    h = np.empty(8)
    kernels.apex_height(event, p, h)
    return count, tau, event, release, apex_time, float(h[0])


def _kept_pole(
    s0: np.ndarray, p: np.ndarray, t_max: float, dt: float, count: int, tau: float, event: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The pole phase's times and states through the release instant: the same steps as
    :func:`_locate_release` marched again, now keeping them (bit-identical: the same segments from the
    same start)."""
    _, _, _, _, pole_s = march.march(rk4.STATE, s0, p, march.uniform_segments(t_max, dt), True, keep=np.arange(count))
    pole_t = np.append(march.uniform_head(t_max, dt, count), tau)
    return pole_t, np.vstack([pole_s, event])


def _nominal(*, eps: float, theta0: float, vartheta0: float) -> tuple[float, float, float]:
    """The validated nominal (eps, theta0, vartheta0), checked in the kernels' slot order (the first bad one
    is reported)."""
    eps, vartheta0 = SPACE.check("eps", eps), SPACE.check("vartheta0", vartheta0)
    return eps, SPACE.check("theta0", theta0), vartheta0


def _require(points: int, what: str, per_point: int = BYTES_PER_POINT) -> None:
    budget.require_memory(points * per_point, f"{what} ({points} points)", "shorten `t_end` or raise `dt`")


def _pole(s0: np.ndarray, p: np.ndarray, t_end: float, dt: float, where: str) -> tuple[np.ndarray, np.ndarray]:
    """Times and states on the spring from 0 to exactly t_end, refused before storing when too large."""
    n = march.uniform_count(t_end, dt)
    _require(n + 1, f"the trajectory to t = {t_end:.6g} at `dt` = {dt:g}")
    budget.warn_duration(
        n * budget.NS_PER_STEP[0] * 1e-9, f"simulate over {n} steps", stacklevel=4, lower="`t_end` or raise `dt`"
    )
    times = integrate.uniform_times(t_end, dt)
    states = np.empty((len(times), 4))
    status, _, t_last = integrate.run(rk4.STATE, s0, p, times, False, True, states, np.empty(4))
    integrate.raise_for_status(status, t_last, where)
    return times, states


def _assemble(
    mode: str,
    p: np.ndarray,
    dt: float,
    t: np.ndarray,
    states: np.ndarray,
    n_pole: int,
    tau: float | None = None,
    release: dict[str, float] | None = None,
    apex_time: float | None = None,
    apex: float | None = None,
    flight_t: np.ndarray | None = None,
    flight_q: np.ndarray | None = None,
) -> Trajectory:
    n = len(t)
    q = np.empty((n, 4))
    integrate.outputs_of(states, p, q)
    s = states[:n]
    if flight_t is not None and flight_q is not None and len(flight_t):
        fq = flight_q
        r = np.hypot(fq[:, 0], fq[:, 1])
        theta = np.arctan2(fq[:, 1], fq[:, 0])
        rdot = (fq[:, 0] * fq[:, 2] + fq[:, 1] * fq[:, 3]) / r
        thetadot = (fq[:, 0] * fq[:, 3] - fq[:, 1] * fq[:, 2]) / r**2
        s = np.vstack([s, np.column_stack([r, rdot, theta, thetadot])])
        q = np.vstack([q, fq])
        t = np.concatenate([t, flight_t])
    # by name, as the kernels' layouts give them: the parameters, the states and the outputs
    named: dict[str, Any] = SPACE.by_name(p)
    named.update({name: np.ascontiguousarray(s[:, i]) for i, name in enumerate(kernels.STATE_NAMES)})
    named.update({name: np.ascontiguousarray(q[:, i]) for i, name in enumerate(kernels.OUTPUT_NAMES)})
    return Trajectory(
        mode=mode,
        dt=dt,
        t=np.asarray(t, dtype=float),
        n_pole=n_pole,
        release_time=tau,
        release=release,
        apex_time=apex_time,
        apex_height=apex,
        **named,
    )


def spring_outputs(
    t: ArrayLike, *, eps: float = 0.1, theta0: float = math.pi / 6, vartheta0: float, dt: float = 1e-3
) -> dict[str, np.ndarray]:
    """Outputs of one vault that stays on the spring, at the output times ``t``.

    The steps are aligned to ``t`` (each interval split into equal steps <= ``dt``), exactly as in
    :func:`~polevault.monte_carlo`, :func:`~polevault.perturbation` and :func:`~polevault.collocation`,
    so this is the nominal trajectory those methods perturb, at the cost of one integration.

    Parameters
    ----------
    t : (G,) array_like
        Output times, non-negative and strictly increasing.
    eps, theta0, vartheta0 : float
        The vault's parameters (theta0 in radians, in (0, pi/2)).
    dt : float
        Largest RK4 step.

    Returns
    -------
    dict
        ``"t"`` (G,) and ``"x"``, ``"y"``, ``"xdot"``, ``"ydot"`` (G,) each (``kernels.OUTPUT_NAMES``).
    """
    eps, theta0, vartheta0 = _nominal(eps=eps, theta0=theta0, vartheta0=vartheta0)
    t = validate.times(t)
    dt = validate.dt(dt)
    p = SPACE.vector(eps=eps, vartheta0=vartheta0, theta0=theta0)
    steps = march.AlignedGrid(t, dt).count  # counted without making the steps
    # the step times, their index temporaries and the states of every step
    budget.require_memory(
        steps * (budget.GRID_BYTES_PER_STEP + 32),
        f"the steps to t = {float(t[-1]):.6g} at `dt` = {dt:g} ({steps} steps)",
        "shorten `t` or raise `dt`",
    )
    times, index = integrate.grid_times(t, dt)
    s0 = np.empty(4)
    kernels.initial_state(p, s0)
    states = np.empty((len(times), 4))
    status, _, tau = integrate.run(rk4.STATE, s0, p, times, False, True, states, np.empty(4))
    integrate.raise_for_status(status, tau, SPACE.where(p))
    q = np.empty((len(t), 4))
    integrate.outputs_of(states[index], p, q)
    return {"t": t, **{name: np.ascontiguousarray(q[:, i]) for i, name in enumerate(kernels.OUTPUT_NAMES)}}
