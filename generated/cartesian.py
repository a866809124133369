# GENERATED FILE - DO NOT EDIT.
# Generator: derive (polevault symbolic stage); regenerate with `make regenerate-equations` (python -m derive).
# SymPy version: 1.14.0
# Input hash: fb419af5e107384f9ca0d2ea27132be2b364d1d81f9c17004777f11f690a4d69
"""Trig-free Cartesian form of the pole-vault model and its polynomial lift.

State u = (x, y, x', y'); parameters p = (eps, vartheta0, theta0).  derive proves these equations
equal the polar ones under x = r cos(theta), y = r sin(theta) before emitting them (one square
root, one division per RHS).  The lifted state (x, y, x', y', w) carries w = 1/r, which makes the
RHS polynomial; derive proves it equals the Cartesian RHS on w = 1/r, a manifold the flow keeps.
"""
import math

import numba

INPUT_HASH = 'fb419af5e107384f9ca0d2ea27132be2b364d1d81f9c17004777f11f690a4d69'
N_STATE = 4
STATE_NAMES = ('x', 'y', 'xdot', 'ydot')
PARAM_NAMES = ('eps', 'vartheta0', 'theta0')
N_LIFTED = 5
LIFTED_STATE_NAMES = ('x', 'y', 'xdot', 'ydot', 'w')
RK4_A = ((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0))
RK4_B = (0.16666666666666666, 0.3333333333333333, 0.3333333333333333, 0.16666666666666666)
RK4_C = (0.0, 0.5, 0.5, 1.0)
RK4_ORDER = 4
KERNELS = ('rhs_cartesian', 'initial_state_cartesian', 'flight_cartesian', 'release_cartesian', 'step_cartesian', 'rhs_lifted', 'initial_state_lifted', 'radial_lifted', 'step_lifted', 'step_block_lifted')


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


@numba.njit(cache=True, nogil=True, fastmath={'contract'})
def step_cartesian(h, z, p, out):
    """One classical RK4 step of the Cartesian form, all stages fused (the discretisation the lifted
    step is checked against).

    Parameters
    ----------
    h : float
        the step
    z : float64 array, shape (4,)
        slots 0: x, 1: y, 2: xdot, 3: ydot
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (4,), written (may be z itself)
        slots 0: x, 1: y, 2: xdot, 3: ydot
    """
    epsilon = p[0]
    h0 = 0.5*h
    h1 = 0.16666666666666666*h
    h2 = 0.3333333333333333*h
    z0_0 = z[0]
    z0_1 = z[1]
    z0_2 = z[2]
    z0_3 = z[3]
    c0_0 = 1.0/math.sqrt((z0_0*z0_0) + (z0_1*z0_1))
    k0_0 = z0_2
    k0_1 = z0_3
    k0_2 = z0_0*(c0_0 - 1.0)
    k0_3 = c0_0*z0_1 - epsilon - z0_1
    z1_0 = z0_0 + h0*k0_0
    z1_1 = z0_1 + h0*k0_1
    z1_2 = z0_2 + h0*k0_2
    z1_3 = z0_3 + h0*k0_3
    c0_1 = 1.0/math.sqrt((z1_0*z1_0) + (z1_1*z1_1))
    k1_0 = z1_2
    k1_1 = z1_3
    k1_2 = z1_0*(c0_1 - 1.0)
    k1_3 = c0_1*z1_1 - epsilon - z1_1
    z2_0 = z0_0 + h0*k1_0
    z2_1 = z0_1 + h0*k1_1
    z2_2 = z0_2 + h0*k1_2
    z2_3 = z0_3 + h0*k1_3
    c0_2 = 1.0/math.sqrt((z2_0*z2_0) + (z2_1*z2_1))
    k2_0 = z2_2
    k2_1 = z2_3
    k2_2 = z2_0*(c0_2 - 1.0)
    k2_3 = c0_2*z2_1 - epsilon - z2_1
    z3_0 = z0_0 + h*k2_0
    z3_1 = z0_1 + h*k2_1
    z3_2 = z0_2 + h*k2_2
    z3_3 = z0_3 + h*k2_3
    c0_3 = 1.0/math.sqrt((z3_0*z3_0) + (z3_1*z3_1))
    k3_0 = z3_2
    k3_1 = z3_3
    k3_2 = z3_0*(c0_3 - 1.0)
    k3_3 = c0_3*z3_1 - epsilon - z3_1
    out[0] = z0_0 + h1*k0_0 + h2*k1_0 + h2*k2_0 + h1*k3_0
    out[1] = z0_1 + h1*k0_1 + h2*k1_1 + h2*k2_1 + h1*k3_1
    out[2] = z0_2 + h1*k0_2 + h2*k1_2 + h2*k2_2 + h1*k3_2
    out[3] = z0_3 + h1*k0_3 + h2*k1_3 + h2*k2_3 + h1*k3_3


@numba.njit(cache=True, nogil=True)
def rhs_lifted(v, p, out):
    """Polynomial RHS dv/dtau of the lifted state v = (x, y, x', y', w = 1/r).

    Parameters
    ----------
    v : float64 array, shape (5,)
        slots 0: x, 1: y, 2: xdot, 3: ydot, 4: w
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (5,), written
        slots 0: x, 1: y, 2: xdot, 3: ydot, 4: w
    """
    x = v[0]
    y = v[1]
    xdot = v[2]
    ydot = v[3]
    w = v[4]
    epsilon = p[0]
    c0 = w - 1.0
    out[0] = xdot
    out[1] = ydot
    out[2] = c0*x
    out[3] = c0*y - epsilon
    out[4] = -(w*w*w)*(x*xdot + y*ydot)


@numba.njit(cache=True, nogil=True)
def initial_state_lifted(p, out):
    """Initial lifted state (cos theta0, sin theta0, -vartheta0, 0, w = 1/r = 1).

    Parameters
    ----------
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (5,), written
        slots 0: x, 1: y, 2: xdot, 3: ydot, 4: w
    """
    vartheta_0 = p[1]
    theta_0 = p[2]
    out[0] = math.cos(theta_0)
    out[1] = math.sin(theta_0)
    out[2] = -vartheta_0
    out[3] = 0.0
    out[4] = 1.0


@numba.njit(cache=True, nogil=True)
def radial_lifted(v, out):
    """Spring length r and its rate r' of a lifted state (computed from x, y, x', y'; w is not used).

    Parameters
    ----------
    v : float64 array, shape (5,)
        slots 0: x, 1: y, 2: xdot, 3: ydot, 4: w
    out : float64 array, shape (2,), written
        slots 0: r, 1: rdot
    """
    x = v[0]
    y = v[1]
    xdot = v[2]
    ydot = v[3]
    c0 = math.sqrt((x*x) + (y*y))
    out[0] = c0
    out[1] = (x*xdot + y*ydot)/c0


@numba.njit(cache=True, nogil=True, fastmath={'contract'})
def step_lifted(h, z, p, out):
    """One classical RK4 step of the lifted form, all stages fused (the scalar twin of the block step).

    Parameters
    ----------
    h : float
        the step
    z : float64 array, shape (5,)
        slots 0: x, 1: y, 2: xdot, 3: ydot, 4: w
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (5,), written (may be z itself)
        slots 0: x, 1: y, 2: xdot, 3: ydot, 4: w
    """
    epsilon = p[0]
    h0 = 0.5*h
    h1 = 0.16666666666666666*h
    h2 = 0.3333333333333333*h
    z0_0 = z[0]
    z0_1 = z[1]
    z0_2 = z[2]
    z0_3 = z[3]
    z0_4 = z[4]
    c0_0 = z0_4 - 1.0
    k0_0 = z0_2
    k0_1 = z0_3
    k0_2 = c0_0*z0_0
    k0_3 = c0_0*z0_1 - epsilon
    k0_4 = -(z0_4*z0_4*z0_4)*(z0_0*z0_2 + z0_1*z0_3)
    z1_0 = z0_0 + h0*k0_0
    z1_1 = z0_1 + h0*k0_1
    z1_2 = z0_2 + h0*k0_2
    z1_3 = z0_3 + h0*k0_3
    z1_4 = z0_4 + h0*k0_4
    c0_1 = z1_4 - 1.0
    k1_0 = z1_2
    k1_1 = z1_3
    k1_2 = c0_1*z1_0
    k1_3 = c0_1*z1_1 - epsilon
    k1_4 = -(z1_4*z1_4*z1_4)*(z1_0*z1_2 + z1_1*z1_3)
    z2_0 = z0_0 + h0*k1_0
    z2_1 = z0_1 + h0*k1_1
    z2_2 = z0_2 + h0*k1_2
    z2_3 = z0_3 + h0*k1_3
    z2_4 = z0_4 + h0*k1_4
    c0_2 = z2_4 - 1.0
    k2_0 = z2_2
    k2_1 = z2_3
    k2_2 = c0_2*z2_0
    k2_3 = c0_2*z2_1 - epsilon
    k2_4 = -(z2_4*z2_4*z2_4)*(z2_0*z2_2 + z2_1*z2_3)
    z3_0 = z0_0 + h*k2_0
    z3_1 = z0_1 + h*k2_1
    z3_2 = z0_2 + h*k2_2
    z3_3 = z0_3 + h*k2_3
    z3_4 = z0_4 + h*k2_4
    c0_3 = z3_4 - 1.0
    k3_0 = z3_2
    k3_1 = z3_3
    k3_2 = c0_3*z3_0
    k3_3 = c0_3*z3_1 - epsilon
    k3_4 = -(z3_4*z3_4*z3_4)*(z3_0*z3_2 + z3_1*z3_3)
    out[0] = z0_0 + h1*k0_0 + h2*k1_0 + h2*k2_0 + h1*k3_0
    out[1] = z0_1 + h1*k0_1 + h2*k1_1 + h2*k2_1 + h1*k3_1
    out[2] = z0_2 + h1*k0_2 + h2*k1_2 + h2*k2_2 + h1*k3_2
    out[3] = z0_3 + h1*k0_3 + h2*k1_3 + h2*k2_3 + h1*k3_3
    out[4] = z0_4 + h1*k0_4 + h2*k1_4 + h2*k2_4 + h1*k3_4


@numba.njit(cache=True, nogil=True, error_model='numpy', fastmath={'contract'})
def step_block_lifted(h, eps, x, y, xdot, ydot, w):
    """RK4 step of many samples at once (structure of arrays) of the polynomial lifted form
    (x, y, x', y', w = 1/r): no root, no division, vectorisable across samples; products and
    sums may fuse into FMAs (fastmath 'contract' only).

    Parameters
    ----------
    h : float
        the step
    eps : float64 array, shape (n,)
        eps of each sample
    x, y, xdot, ydot, w : float64 arrays, shape (n,)
        the state of each sample (0: x, 1: y, 2: xdot, 3: ydot, 4: w), updated in place
    """
    h0 = 0.5*h
    h1 = 0.16666666666666666*h
    h2 = 0.3333333333333333*h
    for i in range(x.shape[0]):
        eps_i = eps[i]
        z0_0 = x[i]
        z0_1 = y[i]
        z0_2 = xdot[i]
        z0_3 = ydot[i]
        z0_4 = w[i]
        c0_0 = z0_4 - 1.0
        k0_0 = z0_2
        k0_1 = z0_3
        k0_2 = c0_0*z0_0
        k0_3 = c0_0*z0_1 - eps_i
        k0_4 = -(z0_4*z0_4*z0_4)*(z0_0*z0_2 + z0_1*z0_3)
        z1_0 = z0_0 + h0*k0_0
        z1_1 = z0_1 + h0*k0_1
        z1_2 = z0_2 + h0*k0_2
        z1_3 = z0_3 + h0*k0_3
        z1_4 = z0_4 + h0*k0_4
        c0_1 = z1_4 - 1.0
        k1_0 = z1_2
        k1_1 = z1_3
        k1_2 = c0_1*z1_0
        k1_3 = c0_1*z1_1 - eps_i
        k1_4 = -(z1_4*z1_4*z1_4)*(z1_0*z1_2 + z1_1*z1_3)
        z2_0 = z0_0 + h0*k1_0
        z2_1 = z0_1 + h0*k1_1
        z2_2 = z0_2 + h0*k1_2
        z2_3 = z0_3 + h0*k1_3
        z2_4 = z0_4 + h0*k1_4
        c0_2 = z2_4 - 1.0
        k2_0 = z2_2
        k2_1 = z2_3
        k2_2 = c0_2*z2_0
        k2_3 = c0_2*z2_1 - eps_i
        k2_4 = -(z2_4*z2_4*z2_4)*(z2_0*z2_2 + z2_1*z2_3)
        z3_0 = z0_0 + h*k2_0
        z3_1 = z0_1 + h*k2_1
        z3_2 = z0_2 + h*k2_2
        z3_3 = z0_3 + h*k2_3
        z3_4 = z0_4 + h*k2_4
        c0_3 = z3_4 - 1.0
        k3_0 = z3_2
        k3_1 = z3_3
        k3_2 = c0_3*z3_0
        k3_3 = c0_3*z3_1 - eps_i
        k3_4 = -(z3_4*z3_4*z3_4)*(z3_0*z3_2 + z3_1*z3_3)
        x[i] = z0_0 + h1*k0_0 + h2*k1_0 + h2*k2_0 + h1*k3_0
        y[i] = z0_1 + h1*k0_1 + h2*k1_1 + h2*k2_1 + h1*k3_1
        xdot[i] = z0_2 + h1*k0_2 + h2*k1_2 + h2*k2_2 + h1*k3_2
        ydot[i] = z0_3 + h1*k0_3 + h2*k1_3 + h2*k2_3 + h1*k3_3
        w[i] = z0_4 + h1*k0_4 + h2*k1_4 + h2*k2_4 + h1*k3_4
