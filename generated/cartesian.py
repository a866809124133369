# GENERATED FILE - DO NOT EDIT.
# Generator: derive (polevault symbolic stage); regenerate with `make regenerate-equations` (python -m derive).
# SymPy version: 1.14.0
# Input hash: 79bb336c0e1ee0b5a394fe45e44d340b746bca5175c9c223bf8a205c81d0dc35
"""Trig-free Cartesian form of the pole-vault model (one square root, one division per RHS).

State u = (x, y, x', y'); parameters p = (eps, vartheta0, theta0).  derive proves these equations
equal the polar ones under x = r cos(theta), y = r sin(theta) before emitting them.
"""
import math

import numba

INPUT_HASH = '79bb336c0e1ee0b5a394fe45e44d340b746bca5175c9c223bf8a205c81d0dc35'
N_STATE = 4
STATE_NAMES = ('x', 'y', 'xdot', 'ydot')
PARAM_NAMES = ('eps', 'vartheta0', 'theta0')
KERNELS = ('rhs_cartesian', 'initial_state_cartesian', 'radial_cartesian', 'flight_cartesian', 'release_cartesian')


@numba.njit(cache=True, nogil=True)
def rhs_cartesian(u, p, out):
    """Trig-free RHS du/dtau of the same model in Cartesian coordinates u = (x, y, x', y').

    Parameters
    ----------
    u : float64 array, shape (4,)
        slots 0: x, 1: y, 2: xdot, 3: ydot
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (4,), written
        slots 0: x, 1: y, 2: xdot, 3: ydot
    """
    x = u[0]
    y = u[1]
    xdot = u[2]
    ydot = u[3]
    epsilon = p[0]
    c0 = 1.0/math.sqrt((x*x) + (y*y))
    out[0] = xdot
    out[1] = ydot
    out[2] = x*(c0 - 1.0)
    out[3] = c0*y - epsilon - y


@numba.njit(cache=True, nogil=True)
def initial_state_cartesian(p, out):
    """Initial Cartesian state u0(p) = (cos theta0, sin theta0, -vartheta0, 0).

    Parameters
    ----------
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (4,), written
        slots 0: x, 1: y, 2: xdot, 3: ydot
    """
    vartheta_0 = p[1]
    theta_0 = p[2]
    out[0] = math.cos(theta_0)
    out[1] = math.sin(theta_0)
    out[2] = -vartheta_0
    out[3] = 0.0


@numba.njit(cache=True, nogil=True)
def radial_cartesian(u, out):
    """Spring length r and its rate r' of a Cartesian state (for the release event).

    Parameters
    ----------
    u : float64 array, shape (4,)
        slots 0: x, 1: y, 2: xdot, 3: ydot
    out : float64 array, shape (2,), written
        slots 0: r, 1: rdot
    """
    x = u[0]
    y = u[1]
    xdot = u[2]
    ydot = u[3]
    c0 = math.sqrt((x*x) + (y*y))
    out[0] = c0
    out[1] = (x*xdot + y*ydot)/c0


@numba.njit(cache=True, nogil=True)
def flight_cartesian(t, tau_f, u, p, out):
    """Ballistic flight (x, y, x', y') at time t after a release at tau_f in Cartesian state u.

    Parameters
    ----------
    t : float
        observation time, t >= tau_f
    tau_f : float
        release time
    u : float64 array, shape (4,)
        slots 0: x, 1: y, 2: xdot, 3: ydot
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (4,), written
        slots 0: x, 1: y, 2: xdot, 3: ydot
    """
    x = u[0]
    y = u[1]
    xdot = u[2]
    ydot = u[3]
    epsilon = p[0]
    c0 = t - tau_f
    out[0] = c0*xdot + x
    out[1] = -0.5*(c0*c0)*epsilon + c0*ydot + y
    out[2] = xdot
    out[3] = -c0*epsilon + ydot


@numba.njit(cache=True, nogil=True)
def release_cartesian(tau_f, u, p, out):
    """Release outcomes (tau_f, x_f, y_f, x'_f, y'_f, apex) of a Cartesian state.

    Parameters
    ----------
    tau_f : float
        release time
    u : float64 array, shape (4,)
        slots 0: x, 1: y, 2: xdot, 3: ydot
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (6,), written
        slots 0: tau_f, 1: x_f, 2: y_f, 3: xdot_f, 4: ydot_f, 5: apex
    """
    x = u[0]
    y = u[1]
    xdot = u[2]
    ydot = u[3]
    epsilon = p[0]
    out[0] = tau_f
    out[1] = x
    out[2] = y
    out[3] = xdot
    out[4] = ydot
    out[5] = y + (0.5)*(ydot*ydot)/epsilon
