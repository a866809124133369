# GENERATED FILE - DO NOT EDIT.
# Generator: derive (polevault symbolic stage); regenerate with `make regenerate-equations` (python -m derive).
# SymPy version: 1.14.0
# Input hash: 979cd68ae160df2771a8613e234f8d8a34ddeac56b6d0245cf526fd85f603142
"""Trig-free Cartesian form of the pole-vault model (one square root, one division per RHS).

State u = (x, y, x', y'); parameters p = (eps, vartheta0, theta0).  derive proves these equations
equal the polar ones under x = r cos(theta), y = r sin(theta) before emitting them.
"""
import math

import numba

INPUT_HASH = '979cd68ae160df2771a8613e234f8d8a34ddeac56b6d0245cf526fd85f603142'
N_STATE = 4
STATE_NAMES = ('x', 'y', 'xdot', 'ydot')
PARAM_NAMES = ('eps', 'vartheta0', 'theta0')
KERNELS = ('rhs_cartesian', 'initial_state_cartesian')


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
    c0 = 1.0/math.sqrt(x*x + y*y)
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
