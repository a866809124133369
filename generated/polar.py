# GENERATED FILE - DO NOT EDIT.
# Generator: derive (polevault symbolic stage); regenerate with `make regenerate-equations` (python -m derive).
# SymPy version: 1.14.0
# Input hash: 69d318c5d5d59300886f833ab82442d47afa5fb170a35feebf8ffeda8174e4fb
"""Polar kernels of the pole-vault spring-mass model and their sensitivities.

State s = (r, r', theta, theta'), parameters p = (eps, vartheta0, theta0); theta is measured from
the horizontal, y = r sin(theta) is height.  f = (r', r theta'^2 + 1 - r - eps sin(theta), theta',
-2 r' theta'/r - eps cos(theta)/r).  Layouts of every augmented vector: see STATE_LAYOUT,
OUTPUT_LAYOUT, RELEASE_LAYOUT, GRADIENT_LAYOUT and the docstring of each kernel.
"""
import math

import numba

INPUT_HASH = '69d318c5d5d59300886f833ab82442d47afa5fb170a35feebf8ffeda8174e4fb'
RK4_A = ((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0))
RK4_B = (0.16666666666666666, 0.3333333333333333, 0.3333333333333333, 0.16666666666666666)
RK4_C = (0.0, 0.5, 0.5, 1.0)
RK4_ORDER = 4
N_STATE = 4
N_PARAM = 3
STATE_NAMES = ('r', 'rdot', 'theta', 'thetadot')
PARAM_NAMES = ('eps', 'vartheta0', 'theta0')
OUTPUT_NAMES = ('x', 'y', 'xdot', 'ydot')
RELEASE_NAMES = ('tau_f', 'x_f', 'y_f', 'xdot_f', 'ydot_f', 'apex')
PAIRS = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))
N_SENS1 = 16
N_SENS2 = 40
SENS1_OFFSET = 4
SENS2_OFFSET = 16
STATE_LAYOUT = ('r', 'rdot', 'theta', 'thetadot', 'dr/deps', 'drdot/deps', 'dtheta/deps', 'dthetadot/deps', 'dr/dvartheta0', 'drdot/dvartheta0', 'dtheta/dvartheta0', 'dthetadot/dvartheta0', 'dr/dtheta0', 'drdot/dtheta0', 'dtheta/dtheta0', 'dthetadot/dtheta0', 'd2r/d(eps,eps)', 'd2rdot/d(eps,eps)', 'd2theta/d(eps,eps)', 'd2thetadot/d(eps,eps)', 'd2r/d(eps,vartheta0)', 'd2rdot/d(eps,vartheta0)', 'd2theta/d(eps,vartheta0)', 'd2thetadot/d(eps,vartheta0)', 'd2r/d(eps,theta0)', 'd2rdot/d(eps,theta0)', 'd2theta/d(eps,theta0)', 'd2thetadot/d(eps,theta0)', 'd2r/d(vartheta0,vartheta0)', 'd2rdot/d(vartheta0,vartheta0)', 'd2theta/d(vartheta0,vartheta0)', 'd2thetadot/d(vartheta0,vartheta0)', 'd2r/d(vartheta0,theta0)', 'd2rdot/d(vartheta0,theta0)', 'd2theta/d(vartheta0,theta0)', 'd2thetadot/d(vartheta0,theta0)', 'd2r/d(theta0,theta0)', 'd2rdot/d(theta0,theta0)', 'd2theta/d(theta0,theta0)', 'd2thetadot/d(theta0,theta0)')
OUTPUT_LAYOUT = ('x', 'y', 'xdot', 'ydot', 'dx/deps', 'dy/deps', 'dxdot/deps', 'dydot/deps', 'dx/dvartheta0', 'dy/dvartheta0', 'dxdot/dvartheta0', 'dydot/dvartheta0', 'dx/dtheta0', 'dy/dtheta0', 'dxdot/dtheta0', 'dydot/dtheta0', 'd2x/d(eps,eps)', 'd2y/d(eps,eps)', 'd2xdot/d(eps,eps)', 'd2ydot/d(eps,eps)', 'd2x/d(eps,vartheta0)', 'd2y/d(eps,vartheta0)', 'd2xdot/d(eps,vartheta0)', 'd2ydot/d(eps,vartheta0)', 'd2x/d(eps,theta0)', 'd2y/d(eps,theta0)', 'd2xdot/d(eps,theta0)', 'd2ydot/d(eps,theta0)', 'd2x/d(vartheta0,vartheta0)', 'd2y/d(vartheta0,vartheta0)', 'd2xdot/d(vartheta0,vartheta0)', 'd2ydot/d(vartheta0,vartheta0)', 'd2x/d(vartheta0,theta0)', 'd2y/d(vartheta0,theta0)', 'd2xdot/d(vartheta0,theta0)', 'd2ydot/d(vartheta0,theta0)', 'd2x/d(theta0,theta0)', 'd2y/d(theta0,theta0)', 'd2xdot/d(theta0,theta0)', 'd2ydot/d(theta0,theta0)')
RELEASE_LAYOUT = ('tau_f', 'x_f', 'y_f', 'xdot_f', 'ydot_f', 'apex', 'dtau_f/deps', 'dx_f/deps', 'dy_f/deps', 'dxdot_f/deps', 'dydot_f/deps', 'dapex/deps', 'dtau_f/dvartheta0', 'dx_f/dvartheta0', 'dy_f/dvartheta0', 'dxdot_f/dvartheta0', 'dydot_f/dvartheta0', 'dapex/dvartheta0', 'dtau_f/dtheta0', 'dx_f/dtheta0', 'dy_f/dtheta0', 'dxdot_f/dtheta0', 'dydot_f/dtheta0', 'dapex/dtheta0', 'd2tau_f/d(eps,eps)', 'd2x_f/d(eps,eps)', 'd2y_f/d(eps,eps)', 'd2xdot_f/d(eps,eps)', 'd2ydot_f/d(eps,eps)', 'd2apex/d(eps,eps)', 'd2tau_f/d(eps,vartheta0)', 'd2x_f/d(eps,vartheta0)', 'd2y_f/d(eps,vartheta0)', 'd2xdot_f/d(eps,vartheta0)', 'd2ydot_f/d(eps,vartheta0)', 'd2apex/d(eps,vartheta0)', 'd2tau_f/d(eps,theta0)', 'd2x_f/d(eps,theta0)', 'd2y_f/d(eps,theta0)', 'd2xdot_f/d(eps,theta0)', 'd2ydot_f/d(eps,theta0)', 'd2apex/d(eps,theta0)', 'd2tau_f/d(vartheta0,vartheta0)', 'd2x_f/d(vartheta0,vartheta0)', 'd2y_f/d(vartheta0,vartheta0)', 'd2xdot_f/d(vartheta0,vartheta0)', 'd2ydot_f/d(vartheta0,vartheta0)', 'd2apex/d(vartheta0,vartheta0)', 'd2tau_f/d(vartheta0,theta0)', 'd2x_f/d(vartheta0,theta0)', 'd2y_f/d(vartheta0,theta0)', 'd2xdot_f/d(vartheta0,theta0)', 'd2ydot_f/d(vartheta0,theta0)', 'd2apex/d(vartheta0,theta0)', 'd2tau_f/d(theta0,theta0)', 'd2x_f/d(theta0,theta0)', 'd2y_f/d(theta0,theta0)', 'd2xdot_f/d(theta0,theta0)', 'd2ydot_f/d(theta0,theta0)', 'd2apex/d(theta0,theta0)')
GRADIENT_LAYOUT = ('value', 'd/dr', 'd/drdot', 'd/dtheta', 'd/dthetadot', 'd/deps', 'd/dvartheta0', 'd/dtheta0')
KERNELS = ('rhs', 'jac', 'dfdp', 'initial_state', 'rhs_sens1', 'initial_sens1', 'rhs_sens2', 'initial_sens2', 'outputs', 'outputs_sens1', 'outputs_sens2', 'release_residual', 'horizontal_velocity', 'apex_height', 'energy', 'flight', 'step_state', 'step_sens1', 'step_sens2', 'release_sens1', 'flight_sens1', 'release_sens2', 'flight_sens2')


@numba.njit(cache=True, nogil=True)
def rhs(s, p, out):
    """State RHS ds/dtau = f(s, p) of the polar equations of motion.

    Parameters
    ----------
    s : float64 array, shape (4,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (4,), written
        slots 0: r, 1: rdot, 2: theta, 3: thetadot
    """
    r = s[0]
    rdot = s[1]
    theta = s[2]
    thetadot = s[3]
    epsilon = p[0]
    out[0] = rdot
    out[1] = -epsilon*math.sin(theta) + r*(thetadot*thetadot) - r + 1.0
    out[2] = thetadot
    out[3] = -(epsilon*math.cos(theta) + 2.0*rdot*thetadot)/r


@numba.njit(cache=True, nogil=True)
def jac(s, p, out):
    """State Jacobian df/ds, row-major: out[4 i + j] = d f_i / d s_j.

    Parameters
    ----------
    s : float64 array, shape (4,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (16,), written
        slots 0: dfr/dr, 1: dfr/drdot, 2: dfr/dtheta, 3: dfr/dthetadot, 4: dfrdot/dr, 5: dfrdot/drdot, 6: dfrdot/dtheta, 7: dfrdot/dthetadot, 8: dftheta/dr, 9: dftheta/drdot, 10: dftheta/dtheta, 11: dftheta/dthetadot, 12: dfthetadot/dr, 13: dfthetadot/drdot, 14: dfthetadot/dtheta, 15: dfthetadot/dthetadot
    """
    r = s[0]
    rdot = s[1]
    theta = s[2]
    thetadot = s[3]
    epsilon = p[0]
    c0 = epsilon*math.cos(theta)
    c1 = 2.0*thetadot
    c2 = 1.0/(r)
    out[0] = 0.0
    out[1] = 1.0
    out[2] = 0.0
    out[3] = 0.0
    out[4] = (thetadot*thetadot) - 1.0
    out[5] = 0.0
    out[6] = -c0
    out[7] = c1*r
    out[8] = 0.0
    out[9] = 0.0
    out[10] = 0.0
    out[11] = 1.0
    out[12] = (c0 + c1*rdot)/(r*r)
    out[13] = -c1*c2
    out[14] = c2*epsilon*math.sin(theta)
    out[15] = -2.0*c2*rdot


@numba.njit(cache=True, nogil=True)
def dfdp(s, p, out):
    """Parameter derivative df/dp, row-major: out[3 i + j] = d f_i / d p_j.

    Parameters
    ----------
    s : float64 array, shape (4,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (12,), written
        slots 0: dfr/deps, 1: dfr/dvartheta0, 2: dfr/dtheta0, 3: dfrdot/deps, 4: dfrdot/dvartheta0, 5: dfrdot/dtheta0, 6: dftheta/deps, 7: dftheta/dvartheta0, 8: dftheta/dtheta0, 9: dfthetadot/deps, 10: dfthetadot/dvartheta0, 11: dfthetadot/dtheta0
    """
    r = s[0]
    theta = s[2]
    out[0] = 0.0
    out[1] = 0.0
    out[2] = 0.0
    out[3] = -math.sin(theta)
    out[4] = 0.0
    out[5] = 0.0
    out[6] = 0.0
    out[7] = 0.0
    out[8] = 0.0
    out[9] = -math.cos(theta)/r
    out[10] = 0.0
    out[11] = 0.0


@numba.njit(cache=True, nogil=True)
def initial_state(p, out):
    """Initial state s0(p): r = 1, theta = theta0, moving horizontally towards -x at vartheta0.

    Parameters
    ----------
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (4,), written
        slots 0: r, 1: rdot, 2: theta, 3: thetadot
    """
    vartheta_0 = p[1]
    theta_0 = p[2]
    out[0] = 1.0
    out[1] = -vartheta_0*math.cos(theta_0)
    out[2] = theta_0
    out[3] = vartheta_0*math.sin(theta_0)


@numba.njit(cache=True, nogil=True)
def rhs_sens1(z, p, out):
    """RHS of the order-1 augmented system (state and its parameter sensitivities).

    Parameters
    ----------
    z : float64 array, shape (16,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot, 4: S_r_eps, 5: S_rdot_eps, 6: S_theta_eps, 7: S_thetadot_eps, 8: S_r_vartheta0, 9: S_rdot_vartheta0, 10: S_theta_vartheta0, 11: S_thetadot_vartheta0, 12: S_r_theta0, 13: S_rdot_theta0, 14: S_theta_theta0, 15: S_thetadot_theta0
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (16,), written
        slots 0: r, 1: rdot, 2: theta, 3: thetadot, 4: dr/deps, 5: drdot/deps, 6: dtheta/deps, 7: dthetadot/deps, 8: dr/dvartheta0, 9: drdot/dvartheta0, 10: dtheta/dvartheta0, 11: dthetadot/dvartheta0, 12: dr/dtheta0, 13: drdot/dtheta0, 14: dtheta/dtheta0, 15: dthetadot/dtheta0
    """
    r = z[0]
    rdot = z[1]
    theta = z[2]
    thetadot = z[3]
    S_r_eps = z[4]
    S_rdot_eps = z[5]
    S_theta_eps = z[6]
    S_thetadot_eps = z[7]
    S_r_vartheta0 = z[8]
    S_rdot_vartheta0 = z[9]
    S_theta_vartheta0 = z[10]
    S_thetadot_vartheta0 = z[11]
    S_r_theta0 = z[12]
    S_rdot_theta0 = z[13]
    S_theta_theta0 = z[14]
    S_thetadot_theta0 = z[15]
    epsilon = p[0]
    c0 = math.sin(theta)
    c1 = c0*epsilon
    c2 = (thetadot*thetadot)
    c3 = 1.0/(r)
    c4 = math.cos(theta)
    c5 = c4*epsilon
    c6 = 2.0*thetadot
    c7 = c5 + c6*rdot
    c8 = c3*c7
    c9 = c6*r
    c10 = c2 - 1.0
    c11 = 2.0*rdot
    out[0] = rdot
    out[1] = -c1 + c2*r - r + 1.0
    out[2] = thetadot
    out[3] = -c8
    out[4] = S_rdot_eps
    out[5] = S_r_eps*c10 - S_theta_eps*c5 + S_thetadot_eps*c9 - c0
    out[6] = S_thetadot_eps
    out[7] = c3*(S_r_eps*c3*c7 - S_rdot_eps*c6 + S_theta_eps*c0*epsilon - S_thetadot_eps*c11 - c4)
    out[8] = S_rdot_vartheta0
    out[9] = S_r_vartheta0*c10 - S_theta_vartheta0*c5 + S_thetadot_vartheta0*c9
    out[10] = S_thetadot_vartheta0
    out[11] = c3*(S_r_vartheta0*c8 - S_rdot_vartheta0*c6 + S_theta_vartheta0*c1 - S_thetadot_vartheta0*c11)
    out[12] = S_rdot_theta0
    out[13] = S_r_theta0*c10 - S_theta_theta0*c5 + S_thetadot_theta0*c9
    out[14] = S_thetadot_theta0
    out[15] = c3*(S_r_theta0*c8 - S_rdot_theta0*c6 + S_theta_theta0*c1 - S_thetadot_theta0*c11)


@numba.njit(cache=True, nogil=True)
def initial_sens1(p, out):
    """Initial value of the order-1 augmented system.

    Parameters
    ----------
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (16,), written
        slots 0: r, 1: rdot, 2: theta, 3: thetadot, 4: dr/deps, 5: drdot/deps, 6: dtheta/deps, 7: dthetadot/deps, 8: dr/dvartheta0, 9: drdot/dvartheta0, 10: dtheta/dvartheta0, 11: dthetadot/dvartheta0, 12: dr/dtheta0, 13: drdot/dtheta0, 14: dtheta/dtheta0, 15: dthetadot/dtheta0
    """
    vartheta_0 = p[1]
    theta_0 = p[2]
    c0 = math.cos(theta_0)
    c1 = c0*vartheta_0
    c2 = math.sin(theta_0)
    c3 = c2*vartheta_0
    out[0] = 1.0
    out[1] = -c1
    out[2] = theta_0
    out[3] = c3
    out[4] = 0.0
    out[5] = 0.0
    out[6] = 0.0
    out[7] = 0.0
    out[8] = 0.0
    out[9] = -c0
    out[10] = 0.0
    out[11] = c2
    out[12] = 0.0
    out[13] = c3
    out[14] = 1.0
    out[15] = c1


@numba.njit(cache=True, nogil=True)
def rhs_sens2(z, p, out):
    """RHS of the order-2 augmented system (state and its parameter sensitivities).

    Parameters
    ----------
    z : float64 array, shape (40,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot, 4: S_r_eps, 5: S_rdot_eps, 6: S_theta_eps, 7: S_thetadot_eps, 8: S_r_vartheta0, 9: S_rdot_vartheta0, 10: S_theta_vartheta0, 11: S_thetadot_vartheta0, 12: S_r_theta0, 13: S_rdot_theta0, 14: S_theta_theta0, 15: S_thetadot_theta0, 16: S_r_eps_eps, 17: S_rdot_eps_eps, 18: S_theta_eps_eps, 19: S_thetadot_eps_eps, 20: S_r_eps_vartheta0, 21: S_rdot_eps_vartheta0, 22: S_theta_eps_vartheta0, 23: S_thetadot_eps_vartheta0, 24: S_r_eps_theta0, 25: S_rdot_eps_theta0, 26: S_theta_eps_theta0, 27: S_thetadot_eps_theta0, 28: S_r_vartheta0_vartheta0, 29: S_rdot_vartheta0_vartheta0, 30: S_theta_vartheta0_vartheta0, 31: S_thetadot_vartheta0_vartheta0, 32: S_r_vartheta0_theta0, 33: S_rdot_vartheta0_theta0, 34: S_theta_vartheta0_theta0, 35: S_thetadot_vartheta0_theta0, 36: S_r_theta0_theta0, 37: S_rdot_theta0_theta0, 38: S_theta_theta0_theta0, 39: S_thetadot_theta0_theta0
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (40,), written
        slots 0: r, 1: rdot, 2: theta, 3: thetadot, 4: dr/deps, 5: drdot/deps, 6: dtheta/deps, 7: dthetadot/deps, 8: dr/dvartheta0, 9: drdot/dvartheta0, 10: dtheta/dvartheta0, 11: dthetadot/dvartheta0, 12: dr/dtheta0, 13: drdot/dtheta0, 14: dtheta/dtheta0, 15: dthetadot/dtheta0, 16: d2r/d(eps,eps), 17: d2rdot/d(eps,eps), 18: d2theta/d(eps,eps), 19: d2thetadot/d(eps,eps), 20: d2r/d(eps,vartheta0), 21: d2rdot/d(eps,vartheta0), 22: d2theta/d(eps,vartheta0), 23: d2thetadot/d(eps,vartheta0), 24: d2r/d(eps,theta0), 25: d2rdot/d(eps,theta0), 26: d2theta/d(eps,theta0), 27: d2thetadot/d(eps,theta0), 28: d2r/d(vartheta0,vartheta0), 29: d2rdot/d(vartheta0,vartheta0), 30: d2theta/d(vartheta0,vartheta0), 31: d2thetadot/d(vartheta0,vartheta0), 32: d2r/d(vartheta0,theta0), 33: d2rdot/d(vartheta0,theta0), 34: d2theta/d(vartheta0,theta0), 35: d2thetadot/d(vartheta0,theta0), 36: d2r/d(theta0,theta0), 37: d2rdot/d(theta0,theta0), 38: d2theta/d(theta0,theta0), 39: d2thetadot/d(theta0,theta0)
    """
    r = z[0]
    rdot = z[1]
    theta = z[2]
    thetadot = z[3]
    S_r_eps = z[4]
    S_rdot_eps = z[5]
    S_theta_eps = z[6]
    S_thetadot_eps = z[7]
    S_r_vartheta0 = z[8]
    S_rdot_vartheta0 = z[9]
    S_theta_vartheta0 = z[10]
    S_thetadot_vartheta0 = z[11]
    S_r_theta0 = z[12]
    S_rdot_theta0 = z[13]
    S_theta_theta0 = z[14]
    S_thetadot_theta0 = z[15]
    S_r_eps_eps = z[16]
    S_rdot_eps_eps = z[17]
    S_theta_eps_eps = z[18]
    S_thetadot_eps_eps = z[19]
    S_r_eps_vartheta0 = z[20]
    S_rdot_eps_vartheta0 = z[21]
    S_theta_eps_vartheta0 = z[22]
    S_thetadot_eps_vartheta0 = z[23]
    S_r_eps_theta0 = z[24]
    S_rdot_eps_theta0 = z[25]
    S_theta_eps_theta0 = z[26]
    S_thetadot_eps_theta0 = z[27]
    S_r_vartheta0_vartheta0 = z[28]
    S_rdot_vartheta0_vartheta0 = z[29]
    S_theta_vartheta0_vartheta0 = z[30]
    S_thetadot_vartheta0_vartheta0 = z[31]
    S_r_vartheta0_theta0 = z[32]
    S_rdot_vartheta0_theta0 = z[33]
    S_theta_vartheta0_theta0 = z[34]
    S_thetadot_vartheta0_theta0 = z[35]
    S_r_theta0_theta0 = z[36]
    S_rdot_theta0_theta0 = z[37]
    S_theta_theta0_theta0 = z[38]
    S_thetadot_theta0_theta0 = z[39]
    epsilon = p[0]
    c0 = math.sin(theta)
    c1 = c0*epsilon
    c2 = (thetadot*thetadot)
    c3 = 1.0/(r)
    c4 = math.cos(theta)
    c5 = c4*epsilon
    c6 = 2.0*thetadot
    c7 = c5 + c6*rdot
    c8 = c3*c7
    c9 = S_thetadot_eps*r
    c10 = S_theta_eps*c5
    c11 = c2 - 1.0
    c12 = 2.0*rdot
    c13 = S_theta_eps*c1
    c14 = S_rdot_eps*c6 + S_thetadot_eps*c12 - c13 + c4
    c15 = S_thetadot_vartheta0*r
    c16 = S_r_vartheta0*c8
    c17 = S_theta_vartheta0*c1
    c18 = -S_rdot_vartheta0*c6 - S_thetadot_vartheta0*c12 + c17
    c19 = S_thetadot_theta0*r
    c20 = S_r_theta0*c8
    c21 = -S_rdot_theta0*c6 + S_theta_theta0*c1 - S_thetadot_theta0*c12
    c22 = S_r_eps*thetadot
    c23 = 2.0*S_thetadot_eps
    c24 = c6*r
    c25 = c22 + c9
    c26 = c13 - c4
    c27 = S_r_eps*c3
    c28 = -2.0*S_thetadot_eps + 2.0*c22*c3
    c29 = -S_rdot_eps + c27*rdot
    c30 = c0 - c1*c27 + c10
    c31 = -2.0*S_r_eps*c8 + c14
    c32 = S_r_vartheta0*thetadot
    c33 = 2.0*S_thetadot_vartheta0
    c34 = c3*c31
    c35 = S_r_theta0*thetadot
    c36 = 2.0*S_thetadot_theta0
    c37 = c15 + c32
    c38 = -S_thetadot_vartheta0 + c3*c32
    c39 = S_r_vartheta0*c3
    c40 = -S_rdot_vartheta0 + c39*rdot
    c41 = epsilon*(-S_theta_vartheta0*c4 + c0*c39)
    c42 = 2.0*c16 + c18
    c43 = S_r_theta0*c3
    out[0] = rdot
    out[1] = -c1 + c2*r - r + 1.0
    out[2] = thetadot
    out[3] = -c8
    out[4] = S_rdot_eps
    out[5] = S_r_eps*c11 - c0 - c10 + c6*c9
    out[6] = S_thetadot_eps
    out[7] = c3*(S_r_eps*c3*c7 - c14)
    out[8] = S_rdot_vartheta0
    out[9] = S_r_vartheta0*c11 - S_theta_vartheta0*c5 + c15*c6
    out[10] = S_thetadot_vartheta0
    out[11] = c3*(c16 + c18)
    out[12] = S_rdot_theta0
    out[13] = S_r_theta0*c11 - S_theta_theta0*c5 + c19*c6
    out[14] = S_thetadot_theta0
    out[15] = c3*(c20 + c21)
    out[16] = S_rdot_eps_eps
    out[17] = S_r_eps_eps*c11 + S_theta_eps*c26 - S_theta_eps*c4 - S_theta_eps_eps*c5 + S_thetadot_eps_eps*c24 + c22*c23 + c23*c25
    out[18] = S_thetadot_eps_eps
    out[19] = c3*(S_r_eps_eps*c8 + S_rdot_eps*c28 - S_rdot_eps_eps*c6 + S_theta_eps*c0 + S_theta_eps*c30 + S_theta_eps_eps*c1 - S_thetadot_eps_eps*c12 + c23*c29 + c27*c31 + c27*c4)
    out[20] = S_rdot_eps_vartheta0
    out[21] = S_r_eps_vartheta0*c11 - S_theta_eps_vartheta0*c5 + S_theta_vartheta0*c26 + S_thetadot_eps_vartheta0*c24 + c23*c32 + c25*c33
    out[22] = S_thetadot_eps_vartheta0
    out[23] = c3*(S_r_eps_vartheta0*c8 + S_r_vartheta0*c34 - S_rdot_eps_vartheta0*c6 + S_rdot_vartheta0*c28 + S_theta_eps_vartheta0*c1 + S_theta_vartheta0*c30 - S_thetadot_eps_vartheta0*c12 + c29*c33)
    out[24] = S_rdot_eps_theta0
    out[25] = S_r_eps_theta0*c11 - S_theta_eps_theta0*c5 + S_theta_theta0*c26 + S_thetadot_eps_theta0*c24 + c23*c35 + c25*c36
    out[26] = S_thetadot_eps_theta0
    out[27] = c3*(S_r_eps_theta0*c8 + S_r_theta0*c34 - S_rdot_eps_theta0*c6 + S_rdot_theta0*c28 + S_theta_eps_theta0*c1 + S_theta_theta0*c30 - S_thetadot_eps_theta0*c12 + c29*c36)
    out[28] = S_rdot_vartheta0_vartheta0
    out[29] = S_r_vartheta0_vartheta0*c11 + (S_theta_vartheta0*S_theta_vartheta0)*c1 - S_theta_vartheta0_vartheta0*c5 + S_thetadot_vartheta0_vartheta0*c24 + c32*c33 + c33*c37
    out[30] = S_thetadot_vartheta0_vartheta0
    out[31] = c3*(S_r_vartheta0_vartheta0*c3*c7 + 2.0*S_rdot_vartheta0*c38 - S_rdot_vartheta0_vartheta0*c6 - S_theta_vartheta0*c41 + S_theta_vartheta0_vartheta0*c0*epsilon + 2.0*S_thetadot_vartheta0*c40 - S_thetadot_vartheta0_vartheta0*c12 - c39*c42)
    out[32] = S_rdot_vartheta0_theta0
    out[33] = S_r_vartheta0_theta0*c11 + S_theta_theta0*c17 - S_theta_vartheta0_theta0*c5 + S_thetadot_vartheta0_theta0*c24 + c33*c35 + c36*c37
    out[34] = S_thetadot_vartheta0_theta0
    out[35] = c3*(S_r_vartheta0_theta0*c3*c7 + 2.0*S_rdot_theta0*c38 - S_rdot_vartheta0_theta0*c6 - S_theta_theta0*c41 + S_theta_vartheta0_theta0*c0*epsilon + 2.0*S_thetadot_theta0*c40 - S_thetadot_vartheta0_theta0*c12 - c42*c43)
    out[36] = S_rdot_theta0_theta0
    out[37] = S_r_theta0_theta0*c11 + (S_theta_theta0*S_theta_theta0)*c1 - S_theta_theta0_theta0*c5 + S_thetadot_theta0_theta0*c24 + c35*c36 + c36*(c19 + c35)
    out[38] = S_thetadot_theta0_theta0
    out[39] = c3*(S_r_theta0_theta0*c3*c7 + 2.0*S_rdot_theta0*(-S_thetadot_theta0 + c3*c35) - S_rdot_theta0_theta0*c6 - S_theta_theta0*epsilon*(-S_theta_theta0*c4 + c0*c43) + S_theta_theta0_theta0*c0*epsilon + 2.0*S_thetadot_theta0*(-S_rdot_theta0 + c43*rdot) - S_thetadot_theta0_theta0*c12 - c43*(2.0*c20 + c21))


@numba.njit(cache=True, nogil=True)
def initial_sens2(p, out):
    """Initial value of the order-2 augmented system.

    Parameters
    ----------
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (40,), written
        slots 0: r, 1: rdot, 2: theta, 3: thetadot, 4: dr/deps, 5: drdot/deps, 6: dtheta/deps, 7: dthetadot/deps, 8: dr/dvartheta0, 9: drdot/dvartheta0, 10: dtheta/dvartheta0, 11: dthetadot/dvartheta0, 12: dr/dtheta0, 13: drdot/dtheta0, 14: dtheta/dtheta0, 15: dthetadot/dtheta0, 16: d2r/d(eps,eps), 17: d2rdot/d(eps,eps), 18: d2theta/d(eps,eps), 19: d2thetadot/d(eps,eps), 20: d2r/d(eps,vartheta0), 21: d2rdot/d(eps,vartheta0), 22: d2theta/d(eps,vartheta0), 23: d2thetadot/d(eps,vartheta0), 24: d2r/d(eps,theta0), 25: d2rdot/d(eps,theta0), 26: d2theta/d(eps,theta0), 27: d2thetadot/d(eps,theta0), 28: d2r/d(vartheta0,vartheta0), 29: d2rdot/d(vartheta0,vartheta0), 30: d2theta/d(vartheta0,vartheta0), 31: d2thetadot/d(vartheta0,vartheta0), 32: d2r/d(vartheta0,theta0), 33: d2rdot/d(vartheta0,theta0), 34: d2theta/d(vartheta0,theta0), 35: d2thetadot/d(vartheta0,theta0), 36: d2r/d(theta0,theta0), 37: d2rdot/d(theta0,theta0), 38: d2theta/d(theta0,theta0), 39: d2thetadot/d(theta0,theta0)
    """
    vartheta_0 = p[1]
    theta_0 = p[2]
    c0 = math.cos(theta_0)
    c1 = c0*vartheta_0
    c2 = math.sin(theta_0)
    c3 = c2*vartheta_0
    out[0] = 1.0
    out[1] = -c1
    out[2] = theta_0
    out[3] = c3
    out[4] = 0.0
    out[5] = 0.0
    out[6] = 0.0
    out[7] = 0.0
    out[8] = 0.0
    out[9] = -c0
    out[10] = 0.0
    out[11] = c2
    out[12] = 0.0
    out[13] = c3
    out[14] = 1.0
    out[15] = c1
    out[16] = 0.0
    out[17] = 0.0
    out[18] = 0.0
    out[19] = 0.0
    out[20] = 0.0
    out[21] = 0.0
    out[22] = 0.0
    out[23] = 0.0
    out[24] = 0.0
    out[25] = 0.0
    out[26] = 0.0
    out[27] = 0.0
    out[28] = 0.0
    out[29] = 0.0
    out[30] = 0.0
    out[31] = 0.0
    out[32] = 0.0
    out[33] = c2
    out[34] = 0.0
    out[35] = c0
    out[36] = 0.0
    out[37] = c1
    out[38] = 0.0
    out[39] = -c3


@numba.njit(cache=True, nogil=True)
def outputs(s, p, out):
    """Cartesian outputs (x, y, x', y') of a polar state.

    Parameters
    ----------
    s : float64 array, shape (4,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (4,), written
        slots 0: x, 1: y, 2: xdot, 3: ydot
    """
    r = s[0]
    rdot = s[1]
    theta = s[2]
    thetadot = s[3]
    c0 = math.cos(theta)
    c1 = c0*r
    c2 = math.sin(theta)
    c3 = c2*r
    out[0] = c1
    out[1] = c3
    out[2] = c0*rdot - c3*thetadot
    out[3] = c1*thetadot + c2*rdot


@numba.njit(cache=True, nogil=True)
def outputs_sens1(z, p, out):
    """Outputs (x, y, x', y') and their order-1 parameter derivatives.

    Parameters
    ----------
    z : float64 array, shape (16,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot, 4: S_r_eps, 5: S_rdot_eps, 6: S_theta_eps, 7: S_thetadot_eps, 8: S_r_vartheta0, 9: S_rdot_vartheta0, 10: S_theta_vartheta0, 11: S_thetadot_vartheta0, 12: S_r_theta0, 13: S_rdot_theta0, 14: S_theta_theta0, 15: S_thetadot_theta0
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (16,), written
        slots 0: x, 1: y, 2: xdot, 3: ydot, 4: dx/deps, 5: dy/deps, 6: dxdot/deps, 7: dydot/deps, 8: dx/dvartheta0, 9: dy/dvartheta0, 10: dxdot/dvartheta0, 11: dydot/dvartheta0, 12: dx/dtheta0, 13: dy/dtheta0, 14: dxdot/dtheta0, 15: dydot/dtheta0
    """
    r = z[0]
    rdot = z[1]
    theta = z[2]
    thetadot = z[3]
    S_r_eps = z[4]
    S_rdot_eps = z[5]
    S_theta_eps = z[6]
    S_thetadot_eps = z[7]
    S_r_vartheta0 = z[8]
    S_rdot_vartheta0 = z[9]
    S_theta_vartheta0 = z[10]
    S_thetadot_vartheta0 = z[11]
    S_r_theta0 = z[12]
    S_rdot_theta0 = z[13]
    S_theta_theta0 = z[14]
    S_thetadot_theta0 = z[15]
    c0 = math.cos(theta)
    c1 = c0*r
    c2 = math.sin(theta)
    c3 = c2*r
    c4 = -c0*rdot + c3*thetadot
    c5 = c1*thetadot + c2*rdot
    c6 = S_r_eps*c0
    c7 = S_r_eps*c2
    c8 = S_r_vartheta0*c0
    c9 = S_r_vartheta0*c2
    c10 = S_r_theta0*c0
    c11 = S_r_theta0*c2
    out[0] = c1
    out[1] = c3
    out[2] = -c4
    out[3] = c5
    out[4] = -S_theta_eps*c3 + c6
    out[5] = S_theta_eps*c1 + c7
    out[6] = S_rdot_eps*c0 - S_theta_eps*c5 - S_thetadot_eps*c3 - c7*thetadot
    out[7] = S_rdot_eps*c2 - S_theta_eps*c4 + S_thetadot_eps*c1 + c6*thetadot
    out[8] = -S_theta_vartheta0*c3 + c8
    out[9] = S_theta_vartheta0*c1 + c9
    out[10] = S_rdot_vartheta0*c0 - S_theta_vartheta0*c5 - S_thetadot_vartheta0*c3 - c9*thetadot
    out[11] = S_rdot_vartheta0*c2 - S_theta_vartheta0*c4 + S_thetadot_vartheta0*c1 + c8*thetadot
    out[12] = -S_theta_theta0*c3 + c10
    out[13] = S_theta_theta0*c1 + c11
    out[14] = S_rdot_theta0*c0 - S_theta_theta0*c5 - S_thetadot_theta0*c3 - c11*thetadot
    out[15] = S_rdot_theta0*c2 - S_theta_theta0*c4 + S_thetadot_theta0*c1 + c10*thetadot


@numba.njit(cache=True, nogil=True)
def outputs_sens2(z, p, out):
    """Outputs (x, y, x', y') and their order-2 parameter derivatives.

    Parameters
    ----------
    z : float64 array, shape (40,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot, 4: S_r_eps, 5: S_rdot_eps, 6: S_theta_eps, 7: S_thetadot_eps, 8: S_r_vartheta0, 9: S_rdot_vartheta0, 10: S_theta_vartheta0, 11: S_thetadot_vartheta0, 12: S_r_theta0, 13: S_rdot_theta0, 14: S_theta_theta0, 15: S_thetadot_theta0, 16: S_r_eps_eps, 17: S_rdot_eps_eps, 18: S_theta_eps_eps, 19: S_thetadot_eps_eps, 20: S_r_eps_vartheta0, 21: S_rdot_eps_vartheta0, 22: S_theta_eps_vartheta0, 23: S_thetadot_eps_vartheta0, 24: S_r_eps_theta0, 25: S_rdot_eps_theta0, 26: S_theta_eps_theta0, 27: S_thetadot_eps_theta0, 28: S_r_vartheta0_vartheta0, 29: S_rdot_vartheta0_vartheta0, 30: S_theta_vartheta0_vartheta0, 31: S_thetadot_vartheta0_vartheta0, 32: S_r_vartheta0_theta0, 33: S_rdot_vartheta0_theta0, 34: S_theta_vartheta0_theta0, 35: S_thetadot_vartheta0_theta0, 36: S_r_theta0_theta0, 37: S_rdot_theta0_theta0, 38: S_theta_theta0_theta0, 39: S_thetadot_theta0_theta0
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (40,), written
        slots 0: x, 1: y, 2: xdot, 3: ydot, 4: dx/deps, 5: dy/deps, 6: dxdot/deps, 7: dydot/deps, 8: dx/dvartheta0, 9: dy/dvartheta0, 10: dxdot/dvartheta0, 11: dydot/dvartheta0, 12: dx/dtheta0, 13: dy/dtheta0, 14: dxdot/dtheta0, 15: dydot/dtheta0, 16: d2x/d(eps,eps), 17: d2y/d(eps,eps), 18: d2xdot/d(eps,eps), 19: d2ydot/d(eps,eps), 20: d2x/d(eps,vartheta0), 21: d2y/d(eps,vartheta0), 22: d2xdot/d(eps,vartheta0), 23: d2ydot/d(eps,vartheta0), 24: d2x/d(eps,theta0), 25: d2y/d(eps,theta0), 26: d2xdot/d(eps,theta0), 27: d2ydot/d(eps,theta0), 28: d2x/d(vartheta0,vartheta0), 29: d2y/d(vartheta0,vartheta0), 30: d2xdot/d(vartheta0,vartheta0), 31: d2ydot/d(vartheta0,vartheta0), 32: d2x/d(vartheta0,theta0), 33: d2y/d(vartheta0,theta0), 34: d2xdot/d(vartheta0,theta0), 35: d2ydot/d(vartheta0,theta0), 36: d2x/d(theta0,theta0), 37: d2y/d(theta0,theta0), 38: d2xdot/d(theta0,theta0), 39: d2ydot/d(theta0,theta0)
    """
    r = z[0]
    rdot = z[1]
    theta = z[2]
    thetadot = z[3]
    S_r_eps = z[4]
    S_rdot_eps = z[5]
    S_theta_eps = z[6]
    S_thetadot_eps = z[7]
    S_r_vartheta0 = z[8]
    S_rdot_vartheta0 = z[9]
    S_theta_vartheta0 = z[10]
    S_thetadot_vartheta0 = z[11]
    S_r_theta0 = z[12]
    S_rdot_theta0 = z[13]
    S_theta_theta0 = z[14]
    S_thetadot_theta0 = z[15]
    S_r_eps_eps = z[16]
    S_rdot_eps_eps = z[17]
    S_theta_eps_eps = z[18]
    S_thetadot_eps_eps = z[19]
    S_r_eps_vartheta0 = z[20]
    S_rdot_eps_vartheta0 = z[21]
    S_theta_eps_vartheta0 = z[22]
    S_thetadot_eps_vartheta0 = z[23]
    S_r_eps_theta0 = z[24]
    S_rdot_eps_theta0 = z[25]
    S_theta_eps_theta0 = z[26]
    S_thetadot_eps_theta0 = z[27]
    S_r_vartheta0_vartheta0 = z[28]
    S_rdot_vartheta0_vartheta0 = z[29]
    S_theta_vartheta0_vartheta0 = z[30]
    S_thetadot_vartheta0_vartheta0 = z[31]
    S_r_vartheta0_theta0 = z[32]
    S_rdot_vartheta0_theta0 = z[33]
    S_theta_vartheta0_theta0 = z[34]
    S_thetadot_vartheta0_theta0 = z[35]
    S_r_theta0_theta0 = z[36]
    S_rdot_theta0_theta0 = z[37]
    S_theta_theta0_theta0 = z[38]
    S_thetadot_theta0_theta0 = z[39]
    c0 = math.cos(theta)
    c1 = c0*r
    c2 = math.sin(theta)
    c3 = c2*r
    c4 = -c0*rdot + c3*thetadot
    c5 = c1*thetadot + c2*rdot
    c6 = S_r_eps*c0
    c7 = -S_theta_eps*c3 + c6
    c8 = S_r_eps*c2
    c9 = S_theta_eps*c1 + c8
    c10 = -S_rdot_eps*c0 + S_theta_eps*c5 + S_thetadot_eps*c3 + c8*thetadot
    c11 = S_rdot_eps*c2
    c12 = -S_theta_eps*c4 + S_thetadot_eps*c1 + c11 + c6*thetadot
    c13 = S_r_vartheta0*c0
    c14 = -S_theta_vartheta0*c3 + c13
    c15 = S_r_vartheta0*c2
    c16 = S_theta_vartheta0*c1 + c15
    c17 = -S_rdot_vartheta0*c0 + S_theta_vartheta0*c5 + S_thetadot_vartheta0*c3 + c15*thetadot
    c18 = S_rdot_vartheta0*c2
    c19 = -S_theta_vartheta0*c4 + S_thetadot_vartheta0*c1 + c13*thetadot + c18
    c20 = S_r_theta0*c0
    c21 = -S_theta_theta0*c3 + c20
    c22 = S_r_theta0*c2
    c23 = S_theta_theta0*c1 + c22
    c24 = -S_rdot_theta0*c0 + S_theta_theta0*c5 + S_thetadot_theta0*c3 + c22*thetadot
    c25 = S_rdot_theta0*c2
    c26 = -S_theta_theta0*c4 + S_thetadot_theta0*c1 + c20*thetadot + c25
    c27 = S_r_eps_eps*c2
    c28 = S_theta_eps*thetadot
    c29 = S_thetadot_eps*c2 + c0*c28
    c30 = -S_thetadot_eps*c0 + c2*c28
    c31 = S_r_eps_vartheta0*c2
    c32 = S_rdot_vartheta0*c0
    c33 = S_r_eps_theta0*c2
    c34 = S_rdot_theta0*c0
    c35 = S_r_vartheta0_vartheta0*c2
    c36 = S_theta_vartheta0*thetadot
    c37 = S_thetadot_vartheta0*c2 + c0*c36
    c38 = -S_thetadot_vartheta0*c0 + c2*c36
    c39 = S_r_vartheta0_theta0*c2
    c40 = S_r_theta0_theta0*c2
    c41 = S_theta_theta0*thetadot
    out[0] = c1
    out[1] = c3
    out[2] = -c4
    out[3] = c5
    out[4] = c7
    out[5] = c9
    out[6] = -c10
    out[7] = c12
    out[8] = c14
    out[9] = c16
    out[10] = -c17
    out[11] = c19
    out[12] = c21
    out[13] = c23
    out[14] = -c24
    out[15] = c26
    out[16] = S_r_eps_eps*c0 - S_theta_eps*c8 - S_theta_eps*c9 - S_theta_eps_eps*c3
    out[17] = S_theta_eps*c6 + S_theta_eps*c7 + S_theta_eps_eps*c1 + c27
    out[18] = -S_r_eps*c29 + S_rdot_eps_eps*c0 - S_theta_eps*c11 - S_theta_eps*c12 - S_theta_eps_eps*c5 - S_thetadot_eps*c9 - S_thetadot_eps_eps*c3 - c27*thetadot
    out[19] = -S_r_eps*c30 + S_r_eps_eps*c0*thetadot + S_rdot_eps*S_theta_eps*c0 + S_rdot_eps_eps*c2 - S_theta_eps*c10 - S_theta_eps_eps*c4 + S_thetadot_eps*c7 + S_thetadot_eps_eps*c1
    out[20] = S_r_eps_vartheta0*c0 - S_theta_eps*c15 - S_theta_eps_vartheta0*c3 - S_theta_vartheta0*c9
    out[21] = S_theta_eps*c13 + S_theta_eps_vartheta0*c1 + S_theta_vartheta0*c7 + c31
    out[22] = -S_r_vartheta0*c29 + S_rdot_eps_vartheta0*c0 - S_theta_eps*c18 - S_theta_eps_vartheta0*c5 - S_theta_vartheta0*c12 - S_thetadot_eps_vartheta0*c3 - S_thetadot_vartheta0*c9 - c31*thetadot
    out[23] = S_r_eps_vartheta0*c0*thetadot - S_r_vartheta0*c30 + S_rdot_eps_vartheta0*c2 + S_theta_eps*c32 - S_theta_eps_vartheta0*c4 - S_theta_vartheta0*c10 + S_thetadot_eps_vartheta0*c1 + S_thetadot_vartheta0*c7
    out[24] = S_r_eps_theta0*c0 - S_theta_eps*c22 - S_theta_eps_theta0*c3 - S_theta_theta0*c9
    out[25] = S_theta_eps*c20 + S_theta_eps_theta0*c1 + S_theta_theta0*c7 + c33
    out[26] = -S_r_theta0*c29 + S_rdot_eps_theta0*c0 - S_theta_eps*c25 - S_theta_eps_theta0*c5 - S_theta_theta0*c12 - S_thetadot_eps_theta0*c3 - S_thetadot_theta0*c9 - c33*thetadot
    out[27] = S_r_eps_theta0*c0*thetadot - S_r_theta0*c30 + S_rdot_eps_theta0*c2 + S_theta_eps*c34 - S_theta_eps_theta0*c4 - S_theta_theta0*c10 + S_thetadot_eps_theta0*c1 + S_thetadot_theta0*c7
    out[28] = S_r_vartheta0_vartheta0*c0 - S_theta_vartheta0*c15 - S_theta_vartheta0*c16 - S_theta_vartheta0_vartheta0*c3
    out[29] = S_theta_vartheta0*c13 + S_theta_vartheta0*c14 + S_theta_vartheta0_vartheta0*c1 + c35
    out[30] = -S_r_vartheta0*c37 + S_rdot_vartheta0_vartheta0*c0 - S_theta_vartheta0*c18 - S_theta_vartheta0*c19 - S_theta_vartheta0_vartheta0*c5 - S_thetadot_vartheta0*c16 - S_thetadot_vartheta0_vartheta0*c3 - c35*thetadot
    out[31] = -S_r_vartheta0*c38 + S_r_vartheta0_vartheta0*c0*thetadot + S_rdot_vartheta0_vartheta0*c2 - S_theta_vartheta0*c17 + S_theta_vartheta0*c32 - S_theta_vartheta0_vartheta0*c4 + S_thetadot_vartheta0*c14 + S_thetadot_vartheta0_vartheta0*c1
    out[32] = S_r_vartheta0_theta0*c0 - S_theta_theta0*c16 - S_theta_vartheta0*c22 - S_theta_vartheta0_theta0*c3
    out[33] = S_theta_theta0*c14 + S_theta_vartheta0*c20 + S_theta_vartheta0_theta0*c1 + c39
    out[34] = -S_r_theta0*c37 + S_rdot_vartheta0_theta0*c0 - S_theta_theta0*c19 - S_theta_vartheta0*c25 - S_theta_vartheta0_theta0*c5 - S_thetadot_theta0*c16 - S_thetadot_vartheta0_theta0*c3 - c39*thetadot
    out[35] = -S_r_theta0*c38 + S_r_vartheta0_theta0*c0*thetadot + S_rdot_vartheta0_theta0*c2 - S_theta_theta0*c17 + S_theta_vartheta0*c34 - S_theta_vartheta0_theta0*c4 + S_thetadot_theta0*c14 + S_thetadot_vartheta0_theta0*c1
    out[36] = S_r_theta0_theta0*c0 - S_theta_theta0*c22 - S_theta_theta0*c23 - S_theta_theta0_theta0*c3
    out[37] = S_theta_theta0*c20 + S_theta_theta0*c21 + S_theta_theta0_theta0*c1 + c40
    out[38] = -S_r_theta0*(S_thetadot_theta0*c2 + c0*c41) + S_rdot_theta0_theta0*c0 - S_theta_theta0*c25 - S_theta_theta0*c26 - S_theta_theta0_theta0*c5 - S_thetadot_theta0*c23 - S_thetadot_theta0_theta0*c3 - c40*thetadot
    out[39] = -S_r_theta0*(-S_thetadot_theta0*c0 + c2*c41) + S_r_theta0_theta0*c0*thetadot + S_rdot_theta0_theta0*c2 - S_theta_theta0*c24 + S_theta_theta0*c34 - S_theta_theta0_theta0*c4 + S_thetadot_theta0*c21 + S_thetadot_theta0_theta0*c1


@numba.njit(cache=True, nogil=True)
def release_residual(s, p, out):
    """Release event function g = r - 1 with its gradient.

    Parameters
    ----------
    s : float64 array, shape (4,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (8,), written
        slots 0: value, 1: d/dr, 2: d/drdot, 3: d/dtheta, 4: d/dthetadot, 5: d/deps, 6: d/dvartheta0, 7: d/dtheta0
    """
    r = s[0]
    out[0] = r - 1.0
    out[1] = 1.0
    out[2] = 0.0
    out[3] = 0.0
    out[4] = 0.0
    out[5] = 0.0
    out[6] = 0.0
    out[7] = 0.0


@numba.njit(cache=True, nogil=True)
def horizontal_velocity(s, p, out):
    """Horizontal velocity x' = r' cos(theta) - r theta' sin(theta) with its gradient.

    Parameters
    ----------
    s : float64 array, shape (4,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (8,), written
        slots 0: value, 1: d/dr, 2: d/drdot, 3: d/dtheta, 4: d/dthetadot, 5: d/deps, 6: d/dvartheta0, 7: d/dtheta0
    """
    r = s[0]
    rdot = s[1]
    theta = s[2]
    thetadot = s[3]
    c0 = math.cos(theta)
    c1 = math.sin(theta)
    c2 = c1*thetadot
    out[0] = c0*rdot - c2*r
    out[1] = -c2
    out[2] = c0
    out[3] = -c0*r*thetadot - c1*rdot
    out[4] = -c1*r
    out[5] = 0.0
    out[6] = 0.0
    out[7] = 0.0


@numba.njit(cache=True, nogil=True)
def apex_height(s, p, out):
    """Free-flight apex h = y + y'^2/(2 eps) after a release in s, with its gradient.

    Parameters
    ----------
    s : float64 array, shape (4,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (8,), written
        slots 0: value, 1: d/dr, 2: d/drdot, 3: d/dtheta, 4: d/dthetadot, 5: d/deps, 6: d/dvartheta0, 7: d/dtheta0
    """
    r = s[0]
    rdot = s[1]
    theta = s[2]
    thetadot = s[3]
    epsilon = p[0]
    c0 = math.sin(theta)
    c1 = c0*r
    c2 = 1.0/(epsilon)
    c3 = math.cos(theta)
    c4 = c3*r
    c5 = c0*rdot + c4*thetadot
    c6 = (0.5)*(c5*c5)
    c7 = c2*c5
    out[0] = c1 + c2*c6
    out[1] = c0 + c3*c7*thetadot
    out[2] = c0*c7
    out[3] = c4 - c7*(c1*thetadot - c3*rdot)
    out[4] = c4*c7
    out[5] = -c6/(epsilon*epsilon)
    out[6] = 0.0
    out[7] = 0.0


@numba.njit(cache=True, nogil=True)
def energy(s, p, out):
    """Energy E = (r'^2 + r^2 theta'^2)/2 + (1 - r)^2/2 + eps r sin(theta) with its gradient.

    Parameters
    ----------
    s : float64 array, shape (4,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (8,), written
        slots 0: value, 1: d/dr, 2: d/drdot, 3: d/dtheta, 4: d/dthetadot, 5: d/deps, 6: d/dvartheta0, 7: d/dtheta0
    """
    r = s[0]
    rdot = s[1]
    theta = s[2]
    thetadot = s[3]
    epsilon = p[0]
    c0 = math.sin(theta)
    c1 = c0*epsilon
    c2 = r - 1.0
    c3 = (r*r)
    c4 = (thetadot*thetadot)
    out[0] = c1*r + (0.5)*(c2*c2) + (0.5)*c3*c4 + (0.5)*(rdot*rdot)
    out[1] = c1 + c2 + c4*r
    out[2] = rdot
    out[3] = epsilon*r*math.cos(theta)
    out[4] = c3*thetadot
    out[5] = c0*r
    out[6] = 0.0
    out[7] = 0.0


@numba.njit(cache=True, nogil=True)
def flight(t, tau_f, s, p, out):
    """Ballistic flight (x, y, x', y') at time t after a release at tau_f in state s.

    Parameters
    ----------
    t : float
        observation time, t >= tau_f
    tau_f : float
        release time
    s : float64 array, shape (4,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (4,), written
        slots 0: x, 1: y, 2: xdot, 3: ydot
    """
    r = s[0]
    rdot = s[1]
    theta = s[2]
    thetadot = s[3]
    epsilon = p[0]
    c0 = math.cos(theta)
    c1 = c0*r
    c2 = t - tau_f
    c3 = math.sin(theta)
    c4 = c3*r
    c5 = -c0*rdot + c4*thetadot
    c6 = c1*thetadot + c3*rdot
    out[0] = c1 - c2*c5
    out[1] = -0.5*(c2*c2)*epsilon + c2*c6 + c4
    out[2] = -c5
    out[3] = -c2*epsilon + c6


@numba.njit(cache=True, nogil=True, fastmath={'contract'})
def step_state(h, z, p, out):
    """One classical RK4 step of the state system, all stages fused.

    Parameters
    ----------
    h : float
        the step
    z : float64 array, shape (4,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (4,), written (may be z itself)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot
    """
    epsilon = p[0]
    h0 = 0.5*h
    h1 = 0.16666666666666666*h
    h2 = 0.3333333333333333*h
    z0_0 = z[0]
    z0_1 = z[1]
    z0_2 = z[2]
    z0_3 = z[3]
    sin0_2 = math.sin(z0_2)
    cos0_2 = math.cos(z0_2)
    k0_0 = z0_1
    k0_1 = -sin0_2*epsilon + z0_0*(z0_3*z0_3) - z0_0 + 1.0
    k0_2 = z0_3
    k0_3 = -(cos0_2*epsilon + 2.0*z0_1*z0_3)/z0_0
    z1_0 = z0_0 + h0*k0_0
    z1_1 = z0_1 + h0*k0_1
    d1_2 = h0*k0_2
    z1_2 = z0_2 + d1_2
    if abs(d1_2) < 0.03125:
        dd = d1_2*d1_2
        sd = d1_2 + d1_2*dd*(-0.16666666666666666 + dd*(0.008333333333333333 + dd*(-0.0001984126984126984)))
        cm = dd*(-0.5 + dd*(0.041666666666666664 + dd*(-0.001388888888888889 + dd*(2.48015873015873e-05))))
        sin1_2 = sin0_2 + (sin0_2*cm + cos0_2*sd)
        cos1_2 = cos0_2 + (cos0_2*cm - sin0_2*sd)
    else:
        sin1_2 = math.sin(z1_2)
        cos1_2 = math.cos(z1_2)
    z1_3 = z0_3 + h0*k0_3
    k1_0 = z1_1
    k1_1 = -sin1_2*epsilon + z1_0*(z1_3*z1_3) - z1_0 + 1.0
    k1_2 = z1_3
    k1_3 = -(cos1_2*epsilon + 2.0*z1_1*z1_3)/z1_0
    z2_0 = z0_0 + h0*k1_0
    z2_1 = z0_1 + h0*k1_1
    d2_2 = h0*k1_2
    z2_2 = z0_2 + d2_2
    if abs(d2_2) < 0.03125:
        dd = d2_2*d2_2
        sd = d2_2 + d2_2*dd*(-0.16666666666666666 + dd*(0.008333333333333333 + dd*(-0.0001984126984126984)))
        cm = dd*(-0.5 + dd*(0.041666666666666664 + dd*(-0.001388888888888889 + dd*(2.48015873015873e-05))))
        sin2_2 = sin0_2 + (sin0_2*cm + cos0_2*sd)
        cos2_2 = cos0_2 + (cos0_2*cm - sin0_2*sd)
    else:
        sin2_2 = math.sin(z2_2)
        cos2_2 = math.cos(z2_2)
    z2_3 = z0_3 + h0*k1_3
    k2_0 = z2_1
    k2_1 = -sin2_2*epsilon + z2_0*(z2_3*z2_3) - z2_0 + 1.0
    k2_2 = z2_3
    k2_3 = -(cos2_2*epsilon + 2.0*z2_1*z2_3)/z2_0
    z3_0 = z0_0 + h*k2_0
    z3_1 = z0_1 + h*k2_1
    d3_2 = h*k2_2
    z3_2 = z0_2 + d3_2
    if abs(d3_2) < 0.03125:
        dd = d3_2*d3_2
        sd = d3_2 + d3_2*dd*(-0.16666666666666666 + dd*(0.008333333333333333 + dd*(-0.0001984126984126984)))
        cm = dd*(-0.5 + dd*(0.041666666666666664 + dd*(-0.001388888888888889 + dd*(2.48015873015873e-05))))
        sin3_2 = sin0_2 + (sin0_2*cm + cos0_2*sd)
        cos3_2 = cos0_2 + (cos0_2*cm - sin0_2*sd)
    else:
        sin3_2 = math.sin(z3_2)
        cos3_2 = math.cos(z3_2)
    z3_3 = z0_3 + h*k2_3
    k3_0 = z3_1
    k3_1 = -sin3_2*epsilon + z3_0*(z3_3*z3_3) - z3_0 + 1.0
    k3_2 = z3_3
    k3_3 = -(cos3_2*epsilon + 2.0*z3_1*z3_3)/z3_0
    out[0] = z0_0 + h1*k0_0 + h2*k1_0 + h2*k2_0 + h1*k3_0
    out[1] = z0_1 + h1*k0_1 + h2*k1_1 + h2*k2_1 + h1*k3_1
    out[2] = z0_2 + h1*k0_2 + h2*k1_2 + h2*k2_2 + h1*k3_2
    out[3] = z0_3 + h1*k0_3 + h2*k1_3 + h2*k2_3 + h1*k3_3


@numba.njit(cache=True, nogil=True, fastmath={'contract'})
def step_sens1(h, z, p, out):
    """One classical RK4 step of the order-1 augmented system, all stages fused.

    Parameters
    ----------
    h : float
        the step
    z : float64 array, shape (16,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot, 4: S_r_eps, 5: S_rdot_eps, 6: S_theta_eps, 7: S_thetadot_eps, 8: S_r_vartheta0, 9: S_rdot_vartheta0, 10: S_theta_vartheta0, 11: S_thetadot_vartheta0, 12: S_r_theta0, 13: S_rdot_theta0, 14: S_theta_theta0, 15: S_thetadot_theta0
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (16,), written (may be z itself)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot, 4: S_r_eps, 5: S_rdot_eps, 6: S_theta_eps, 7: S_thetadot_eps, 8: S_r_vartheta0, 9: S_rdot_vartheta0, 10: S_theta_vartheta0, 11: S_thetadot_vartheta0, 12: S_r_theta0, 13: S_rdot_theta0, 14: S_theta_theta0, 15: S_thetadot_theta0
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
    z0_5 = z[5]
    z0_6 = z[6]
    z0_7 = z[7]
    z0_8 = z[8]
    z0_9 = z[9]
    z0_10 = z[10]
    z0_11 = z[11]
    z0_12 = z[12]
    z0_13 = z[13]
    z0_14 = z[14]
    z0_15 = z[15]
    sin0_2 = math.sin(z0_2)
    cos0_2 = math.cos(z0_2)
    c0_0 = sin0_2*epsilon
    c1_0 = (z0_3*z0_3)
    c2_0 = 1.0/(z0_0)
    c3_0 = cos0_2*epsilon
    c4_0 = 2.0*z0_3
    c5_0 = c3_0 + c4_0*z0_1
    c6_0 = c2_0*c5_0
    c7_0 = c4_0*z0_0
    c8_0 = c1_0 - 1.0
    c9_0 = 2.0*z0_1
    k0_0 = z0_1
    k0_1 = -c0_0 + c1_0*z0_0 - z0_0 + 1.0
    k0_2 = z0_3
    k0_3 = -c6_0
    k0_4 = z0_5
    k0_5 = z0_4*c8_0 - z0_6*c3_0 + z0_7*c7_0 - sin0_2
    k0_6 = z0_7
    k0_7 = c2_0*(z0_4*c2_0*c5_0 - z0_5*c4_0 + z0_6*sin0_2*epsilon - z0_7*c9_0 - cos0_2)
    k0_8 = z0_9
    k0_9 = z0_8*c8_0 - z0_10*c3_0 + z0_11*c7_0
    k0_10 = z0_11
    k0_11 = c2_0*(z0_8*c6_0 - z0_9*c4_0 + z0_10*c0_0 - z0_11*c9_0)
    k0_12 = z0_13
    k0_13 = z0_12*c8_0 - z0_14*c3_0 + z0_15*c7_0
    k0_14 = z0_15
    k0_15 = c2_0*(z0_12*c6_0 - z0_13*c4_0 + z0_14*c0_0 - z0_15*c9_0)
    z1_0 = z0_0 + h0*k0_0
    z1_1 = z0_1 + h0*k0_1
    d1_2 = h0*k0_2
    z1_2 = z0_2 + d1_2
    if abs(d1_2) < 0.03125:
        dd = d1_2*d1_2
        sd = d1_2 + d1_2*dd*(-0.16666666666666666 + dd*(0.008333333333333333 + dd*(-0.0001984126984126984)))
        cm = dd*(-0.5 + dd*(0.041666666666666664 + dd*(-0.001388888888888889 + dd*(2.48015873015873e-05))))
        sin1_2 = sin0_2 + (sin0_2*cm + cos0_2*sd)
        cos1_2 = cos0_2 + (cos0_2*cm - sin0_2*sd)
    else:
        sin1_2 = math.sin(z1_2)
        cos1_2 = math.cos(z1_2)
    z1_3 = z0_3 + h0*k0_3
    z1_4 = z0_4 + h0*k0_4
    z1_5 = z0_5 + h0*k0_5
    z1_6 = z0_6 + h0*k0_6
    z1_7 = z0_7 + h0*k0_7
    z1_8 = z0_8 + h0*k0_8
    z1_9 = z0_9 + h0*k0_9
    z1_10 = z0_10 + h0*k0_10
    z1_11 = z0_11 + h0*k0_11
    z1_12 = z0_12 + h0*k0_12
    z1_13 = z0_13 + h0*k0_13
    z1_14 = z0_14 + h0*k0_14
    z1_15 = z0_15 + h0*k0_15
    c0_1 = sin1_2*epsilon
    c1_1 = (z1_3*z1_3)
    c2_1 = 1.0/(z1_0)
    c3_1 = cos1_2*epsilon
    c4_1 = 2.0*z1_3
    c5_1 = c3_1 + c4_1*z1_1
    c6_1 = c2_1*c5_1
    c7_1 = c4_1*z1_0
    c8_1 = c1_1 - 1.0
    c9_1 = 2.0*z1_1
    k1_0 = z1_1
    k1_1 = -c0_1 + c1_1*z1_0 - z1_0 + 1.0
    k1_2 = z1_3
    k1_3 = -c6_1
    k1_4 = z1_5
    k1_5 = z1_4*c8_1 - z1_6*c3_1 + z1_7*c7_1 - sin1_2
    k1_6 = z1_7
    k1_7 = c2_1*(z1_4*c2_1*c5_1 - z1_5*c4_1 + z1_6*sin1_2*epsilon - z1_7*c9_1 - cos1_2)
    k1_8 = z1_9
    k1_9 = z1_8*c8_1 - z1_10*c3_1 + z1_11*c7_1
    k1_10 = z1_11
    k1_11 = c2_1*(z1_8*c6_1 - z1_9*c4_1 + z1_10*c0_1 - z1_11*c9_1)
    k1_12 = z1_13
    k1_13 = z1_12*c8_1 - z1_14*c3_1 + z1_15*c7_1
    k1_14 = z1_15
    k1_15 = c2_1*(z1_12*c6_1 - z1_13*c4_1 + z1_14*c0_1 - z1_15*c9_1)
    z2_0 = z0_0 + h0*k1_0
    z2_1 = z0_1 + h0*k1_1
    d2_2 = h0*k1_2
    z2_2 = z0_2 + d2_2
    if abs(d2_2) < 0.03125:
        dd = d2_2*d2_2
        sd = d2_2 + d2_2*dd*(-0.16666666666666666 + dd*(0.008333333333333333 + dd*(-0.0001984126984126984)))
        cm = dd*(-0.5 + dd*(0.041666666666666664 + dd*(-0.001388888888888889 + dd*(2.48015873015873e-05))))
        sin2_2 = sin0_2 + (sin0_2*cm + cos0_2*sd)
        cos2_2 = cos0_2 + (cos0_2*cm - sin0_2*sd)
    else:
        sin2_2 = math.sin(z2_2)
        cos2_2 = math.cos(z2_2)
    z2_3 = z0_3 + h0*k1_3
    z2_4 = z0_4 + h0*k1_4
    z2_5 = z0_5 + h0*k1_5
    z2_6 = z0_6 + h0*k1_6
    z2_7 = z0_7 + h0*k1_7
    z2_8 = z0_8 + h0*k1_8
    z2_9 = z0_9 + h0*k1_9
    z2_10 = z0_10 + h0*k1_10
    z2_11 = z0_11 + h0*k1_11
    z2_12 = z0_12 + h0*k1_12
    z2_13 = z0_13 + h0*k1_13
    z2_14 = z0_14 + h0*k1_14
    z2_15 = z0_15 + h0*k1_15
    c0_2 = sin2_2*epsilon
    c1_2 = (z2_3*z2_3)
    c2_2 = 1.0/(z2_0)
    c3_2 = cos2_2*epsilon
    c4_2 = 2.0*z2_3
    c5_2 = c3_2 + c4_2*z2_1
    c6_2 = c2_2*c5_2
    c7_2 = c4_2*z2_0
    c8_2 = c1_2 - 1.0
    c9_2 = 2.0*z2_1
    k2_0 = z2_1
    k2_1 = -c0_2 + c1_2*z2_0 - z2_0 + 1.0
    k2_2 = z2_3
    k2_3 = -c6_2
    k2_4 = z2_5
    k2_5 = z2_4*c8_2 - z2_6*c3_2 + z2_7*c7_2 - sin2_2
    k2_6 = z2_7
    k2_7 = c2_2*(z2_4*c2_2*c5_2 - z2_5*c4_2 + z2_6*sin2_2*epsilon - z2_7*c9_2 - cos2_2)
    k2_8 = z2_9
    k2_9 = z2_8*c8_2 - z2_10*c3_2 + z2_11*c7_2
    k2_10 = z2_11
    k2_11 = c2_2*(z2_8*c6_2 - z2_9*c4_2 + z2_10*c0_2 - z2_11*c9_2)
    k2_12 = z2_13
    k2_13 = z2_12*c8_2 - z2_14*c3_2 + z2_15*c7_2
    k2_14 = z2_15
    k2_15 = c2_2*(z2_12*c6_2 - z2_13*c4_2 + z2_14*c0_2 - z2_15*c9_2)
    z3_0 = z0_0 + h*k2_0
    z3_1 = z0_1 + h*k2_1
    d3_2 = h*k2_2
    z3_2 = z0_2 + d3_2
    if abs(d3_2) < 0.03125:
        dd = d3_2*d3_2
        sd = d3_2 + d3_2*dd*(-0.16666666666666666 + dd*(0.008333333333333333 + dd*(-0.0001984126984126984)))
        cm = dd*(-0.5 + dd*(0.041666666666666664 + dd*(-0.001388888888888889 + dd*(2.48015873015873e-05))))
        sin3_2 = sin0_2 + (sin0_2*cm + cos0_2*sd)
        cos3_2 = cos0_2 + (cos0_2*cm - sin0_2*sd)
    else:
        sin3_2 = math.sin(z3_2)
        cos3_2 = math.cos(z3_2)
    z3_3 = z0_3 + h*k2_3
    z3_4 = z0_4 + h*k2_4
    z3_5 = z0_5 + h*k2_5
    z3_6 = z0_6 + h*k2_6
    z3_7 = z0_7 + h*k2_7
    z3_8 = z0_8 + h*k2_8
    z3_9 = z0_9 + h*k2_9
    z3_10 = z0_10 + h*k2_10
    z3_11 = z0_11 + h*k2_11
    z3_12 = z0_12 + h*k2_12
    z3_13 = z0_13 + h*k2_13
    z3_14 = z0_14 + h*k2_14
    z3_15 = z0_15 + h*k2_15
    c0_3 = sin3_2*epsilon
    c1_3 = (z3_3*z3_3)
    c2_3 = 1.0/(z3_0)
    c3_3 = cos3_2*epsilon
    c4_3 = 2.0*z3_3
    c5_3 = c3_3 + c4_3*z3_1
    c6_3 = c2_3*c5_3
    c7_3 = c4_3*z3_0
    c8_3 = c1_3 - 1.0
    c9_3 = 2.0*z3_1
    k3_0 = z3_1
    k3_1 = -c0_3 + c1_3*z3_0 - z3_0 + 1.0
    k3_2 = z3_3
    k3_3 = -c6_3
    k3_4 = z3_5
    k3_5 = z3_4*c8_3 - z3_6*c3_3 + z3_7*c7_3 - sin3_2
    k3_6 = z3_7
    k3_7 = c2_3*(z3_4*c2_3*c5_3 - z3_5*c4_3 + z3_6*sin3_2*epsilon - z3_7*c9_3 - cos3_2)
    k3_8 = z3_9
    k3_9 = z3_8*c8_3 - z3_10*c3_3 + z3_11*c7_3
    k3_10 = z3_11
    k3_11 = c2_3*(z3_8*c6_3 - z3_9*c4_3 + z3_10*c0_3 - z3_11*c9_3)
    k3_12 = z3_13
    k3_13 = z3_12*c8_3 - z3_14*c3_3 + z3_15*c7_3
    k3_14 = z3_15
    k3_15 = c2_3*(z3_12*c6_3 - z3_13*c4_3 + z3_14*c0_3 - z3_15*c9_3)
    out[0] = z0_0 + h1*k0_0 + h2*k1_0 + h2*k2_0 + h1*k3_0
    out[1] = z0_1 + h1*k0_1 + h2*k1_1 + h2*k2_1 + h1*k3_1
    out[2] = z0_2 + h1*k0_2 + h2*k1_2 + h2*k2_2 + h1*k3_2
    out[3] = z0_3 + h1*k0_3 + h2*k1_3 + h2*k2_3 + h1*k3_3
    out[4] = z0_4 + h1*k0_4 + h2*k1_4 + h2*k2_4 + h1*k3_4
    out[5] = z0_5 + h1*k0_5 + h2*k1_5 + h2*k2_5 + h1*k3_5
    out[6] = z0_6 + h1*k0_6 + h2*k1_6 + h2*k2_6 + h1*k3_6
    out[7] = z0_7 + h1*k0_7 + h2*k1_7 + h2*k2_7 + h1*k3_7
    out[8] = z0_8 + h1*k0_8 + h2*k1_8 + h2*k2_8 + h1*k3_8
    out[9] = z0_9 + h1*k0_9 + h2*k1_9 + h2*k2_9 + h1*k3_9
    out[10] = z0_10 + h1*k0_10 + h2*k1_10 + h2*k2_10 + h1*k3_10
    out[11] = z0_11 + h1*k0_11 + h2*k1_11 + h2*k2_11 + h1*k3_11
    out[12] = z0_12 + h1*k0_12 + h2*k1_12 + h2*k2_12 + h1*k3_12
    out[13] = z0_13 + h1*k0_13 + h2*k1_13 + h2*k2_13 + h1*k3_13
    out[14] = z0_14 + h1*k0_14 + h2*k1_14 + h2*k2_14 + h1*k3_14
    out[15] = z0_15 + h1*k0_15 + h2*k1_15 + h2*k2_15 + h1*k3_15


@numba.njit(cache=True, nogil=True, fastmath={'contract'})
def step_sens2(h, z, p, out):
    """One classical RK4 step of the order-2 augmented system, all stages fused.

    Parameters
    ----------
    h : float
        the step
    z : float64 array, shape (40,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot, 4: S_r_eps, 5: S_rdot_eps, 6: S_theta_eps, 7: S_thetadot_eps, 8: S_r_vartheta0, 9: S_rdot_vartheta0, 10: S_theta_vartheta0, 11: S_thetadot_vartheta0, 12: S_r_theta0, 13: S_rdot_theta0, 14: S_theta_theta0, 15: S_thetadot_theta0, 16: S_r_eps_eps, 17: S_rdot_eps_eps, 18: S_theta_eps_eps, 19: S_thetadot_eps_eps, 20: S_r_eps_vartheta0, 21: S_rdot_eps_vartheta0, 22: S_theta_eps_vartheta0, 23: S_thetadot_eps_vartheta0, 24: S_r_eps_theta0, 25: S_rdot_eps_theta0, 26: S_theta_eps_theta0, 27: S_thetadot_eps_theta0, 28: S_r_vartheta0_vartheta0, 29: S_rdot_vartheta0_vartheta0, 30: S_theta_vartheta0_vartheta0, 31: S_thetadot_vartheta0_vartheta0, 32: S_r_vartheta0_theta0, 33: S_rdot_vartheta0_theta0, 34: S_theta_vartheta0_theta0, 35: S_thetadot_vartheta0_theta0, 36: S_r_theta0_theta0, 37: S_rdot_theta0_theta0, 38: S_theta_theta0_theta0, 39: S_thetadot_theta0_theta0
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (40,), written (may be z itself)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot, 4: S_r_eps, 5: S_rdot_eps, 6: S_theta_eps, 7: S_thetadot_eps, 8: S_r_vartheta0, 9: S_rdot_vartheta0, 10: S_theta_vartheta0, 11: S_thetadot_vartheta0, 12: S_r_theta0, 13: S_rdot_theta0, 14: S_theta_theta0, 15: S_thetadot_theta0, 16: S_r_eps_eps, 17: S_rdot_eps_eps, 18: S_theta_eps_eps, 19: S_thetadot_eps_eps, 20: S_r_eps_vartheta0, 21: S_rdot_eps_vartheta0, 22: S_theta_eps_vartheta0, 23: S_thetadot_eps_vartheta0, 24: S_r_eps_theta0, 25: S_rdot_eps_theta0, 26: S_theta_eps_theta0, 27: S_thetadot_eps_theta0, 28: S_r_vartheta0_vartheta0, 29: S_rdot_vartheta0_vartheta0, 30: S_theta_vartheta0_vartheta0, 31: S_thetadot_vartheta0_vartheta0, 32: S_r_vartheta0_theta0, 33: S_rdot_vartheta0_theta0, 34: S_theta_vartheta0_theta0, 35: S_thetadot_vartheta0_theta0, 36: S_r_theta0_theta0, 37: S_rdot_theta0_theta0, 38: S_theta_theta0_theta0, 39: S_thetadot_theta0_theta0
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
    z0_5 = z[5]
    z0_6 = z[6]
    z0_7 = z[7]
    z0_8 = z[8]
    z0_9 = z[9]
    z0_10 = z[10]
    z0_11 = z[11]
    z0_12 = z[12]
    z0_13 = z[13]
    z0_14 = z[14]
    z0_15 = z[15]
    z0_16 = z[16]
    z0_17 = z[17]
    z0_18 = z[18]
    z0_19 = z[19]
    z0_20 = z[20]
    z0_21 = z[21]
    z0_22 = z[22]
    z0_23 = z[23]
    z0_24 = z[24]
    z0_25 = z[25]
    z0_26 = z[26]
    z0_27 = z[27]
    z0_28 = z[28]
    z0_29 = z[29]
    z0_30 = z[30]
    z0_31 = z[31]
    z0_32 = z[32]
    z0_33 = z[33]
    z0_34 = z[34]
    z0_35 = z[35]
    z0_36 = z[36]
    z0_37 = z[37]
    z0_38 = z[38]
    z0_39 = z[39]
    sin0_2 = math.sin(z0_2)
    cos0_2 = math.cos(z0_2)
    c0_0 = sin0_2*epsilon
    c1_0 = (z0_3*z0_3)
    c2_0 = 1.0/(z0_0)
    c3_0 = cos0_2*epsilon
    c4_0 = 2.0*z0_3
    c5_0 = c3_0 + c4_0*z0_1
    c6_0 = c2_0*c5_0
    c7_0 = z0_6*c3_0
    c8_0 = z0_7*z0_0
    c9_0 = c1_0 - 1.0
    c10_0 = 2.0*z0_1
    c11_0 = z0_6*c0_0
    c12_0 = z0_5*c4_0 + z0_7*c10_0 + cos0_2 - c11_0
    c13_0 = z0_11*z0_0
    c14_0 = z0_8*c6_0
    c15_0 = z0_10*c0_0
    c16_0 = -z0_9*c4_0 - z0_11*c10_0 + c15_0
    c17_0 = z0_15*z0_0
    c18_0 = z0_12*c6_0
    c19_0 = -z0_13*c4_0 + z0_14*c0_0 - z0_15*c10_0
    c20_0 = z0_4*z0_3
    c21_0 = 2.0*z0_7
    c22_0 = c4_0*z0_0
    c23_0 = -cos0_2 + c11_0
    c24_0 = c20_0 + c8_0
    c25_0 = z0_4*c2_0
    c26_0 = -2.0*z0_7 + 2.0*c2_0*c20_0
    c27_0 = -z0_5 + c25_0*z0_1
    c28_0 = sin0_2 - c0_0*c25_0 + c7_0
    c29_0 = -2.0*z0_4*c6_0 + c12_0
    c30_0 = z0_8*z0_3
    c31_0 = 2.0*z0_11
    c32_0 = c2_0*c29_0
    c33_0 = z0_12*z0_3
    c34_0 = 2.0*z0_15
    c35_0 = c13_0 + c30_0
    c36_0 = -z0_11 + c2_0*c30_0
    c37_0 = z0_8*c2_0
    c38_0 = -z0_9 + c37_0*z0_1
    c39_0 = epsilon*(-z0_10*cos0_2 + sin0_2*c37_0)
    c40_0 = 2.0*c14_0 + c16_0
    c41_0 = z0_12*c2_0
    k0_0 = z0_1
    k0_1 = -c0_0 + c1_0*z0_0 - z0_0 + 1.0
    k0_2 = z0_3
    k0_3 = -c6_0
    k0_4 = z0_5
    k0_5 = z0_4*c9_0 - sin0_2 + c4_0*c8_0 - c7_0
    k0_6 = z0_7
    k0_7 = c2_0*(z0_4*c2_0*c5_0 - c12_0)
    k0_8 = z0_9
    k0_9 = z0_8*c9_0 - z0_10*c3_0 + c13_0*c4_0
    k0_10 = z0_11
    k0_11 = c2_0*(c14_0 + c16_0)
    k0_12 = z0_13
    k0_13 = z0_12*c9_0 - z0_14*c3_0 + c17_0*c4_0
    k0_14 = z0_15
    k0_15 = c2_0*(c18_0 + c19_0)
    k0_16 = z0_17
    k0_17 = z0_16*c9_0 - z0_6*cos0_2 + z0_6*c23_0 - z0_18*c3_0 + z0_19*c22_0 + c20_0*c21_0 + c21_0*c24_0
    k0_18 = z0_19
    k0_19 = c2_0*(z0_16*c6_0 + z0_5*c26_0 - z0_17*c4_0 + z0_6*sin0_2 + z0_6*c28_0 + z0_18*c0_0 - z0_19*c10_0 + cos0_2*c25_0 + c21_0*c27_0 + c25_0*c29_0)
    k0_20 = z0_21
    k0_21 = z0_20*c9_0 - z0_22*c3_0 + z0_10*c23_0 + z0_23*c22_0 + c21_0*c30_0 + c24_0*c31_0
    k0_22 = z0_23
    k0_23 = c2_0*(z0_20*c6_0 + z0_8*c32_0 - z0_21*c4_0 + z0_9*c26_0 + z0_22*c0_0 + z0_10*c28_0 - z0_23*c10_0 + c27_0*c31_0)
    k0_24 = z0_25
    k0_25 = z0_24*c9_0 - z0_26*c3_0 + z0_14*c23_0 + z0_27*c22_0 + c21_0*c33_0 + c24_0*c34_0
    k0_26 = z0_27
    k0_27 = c2_0*(z0_24*c6_0 + z0_12*c32_0 - z0_25*c4_0 + z0_13*c26_0 + z0_26*c0_0 + z0_14*c28_0 - z0_27*c10_0 + c27_0*c34_0)
    k0_28 = z0_29
    k0_29 = z0_28*c9_0 + (z0_10*z0_10)*c0_0 - z0_30*c3_0 + z0_31*c22_0 + c30_0*c31_0 + c31_0*c35_0
    k0_30 = z0_31
    k0_31 = c2_0*(z0_28*c2_0*c5_0 + 2.0*z0_9*c36_0 - z0_29*c4_0 - z0_10*c39_0 + z0_30*sin0_2*epsilon + 2.0*z0_11*c38_0 - z0_31*c10_0 - c37_0*c40_0)
    k0_32 = z0_33
    k0_33 = z0_32*c9_0 + z0_14*c15_0 - z0_34*c3_0 + z0_35*c22_0 + c31_0*c33_0 + c34_0*c35_0
    k0_34 = z0_35
    k0_35 = c2_0*(z0_32*c2_0*c5_0 + 2.0*z0_13*c36_0 - z0_33*c4_0 - z0_14*c39_0 + z0_34*sin0_2*epsilon + 2.0*z0_15*c38_0 - z0_35*c10_0 - c40_0*c41_0)
    k0_36 = z0_37
    k0_37 = z0_36*c9_0 + (z0_14*z0_14)*c0_0 - z0_38*c3_0 + z0_39*c22_0 + c33_0*c34_0 + c34_0*(c17_0 + c33_0)
    k0_38 = z0_39
    k0_39 = c2_0*(z0_36*c2_0*c5_0 + 2.0*z0_13*(-z0_15 + c2_0*c33_0) - z0_37*c4_0 - z0_14*epsilon*(-z0_14*cos0_2 + sin0_2*c41_0) + z0_38*sin0_2*epsilon + 2.0*z0_15*(-z0_13 + c41_0*z0_1) - z0_39*c10_0 - c41_0*(2.0*c18_0 + c19_0))
    z1_0 = z0_0 + h0*k0_0
    z1_1 = z0_1 + h0*k0_1
    d1_2 = h0*k0_2
    z1_2 = z0_2 + d1_2
    if abs(d1_2) < 0.03125:
        dd = d1_2*d1_2
        sd = d1_2 + d1_2*dd*(-0.16666666666666666 + dd*(0.008333333333333333 + dd*(-0.0001984126984126984)))
        cm = dd*(-0.5 + dd*(0.041666666666666664 + dd*(-0.001388888888888889 + dd*(2.48015873015873e-05))))
        sin1_2 = sin0_2 + (sin0_2*cm + cos0_2*sd)
        cos1_2 = cos0_2 + (cos0_2*cm - sin0_2*sd)
    else:
        sin1_2 = math.sin(z1_2)
        cos1_2 = math.cos(z1_2)
    z1_3 = z0_3 + h0*k0_3
    z1_4 = z0_4 + h0*k0_4
    z1_5 = z0_5 + h0*k0_5
    z1_6 = z0_6 + h0*k0_6
    z1_7 = z0_7 + h0*k0_7
    z1_8 = z0_8 + h0*k0_8
    z1_9 = z0_9 + h0*k0_9
    z1_10 = z0_10 + h0*k0_10
    z1_11 = z0_11 + h0*k0_11
    z1_12 = z0_12 + h0*k0_12
    z1_13 = z0_13 + h0*k0_13
    z1_14 = z0_14 + h0*k0_14
    z1_15 = z0_15 + h0*k0_15
    z1_16 = z0_16 + h0*k0_16
    z1_17 = z0_17 + h0*k0_17
    z1_18 = z0_18 + h0*k0_18
    z1_19 = z0_19 + h0*k0_19
    z1_20 = z0_20 + h0*k0_20
    z1_21 = z0_21 + h0*k0_21
    z1_22 = z0_22 + h0*k0_22
    z1_23 = z0_23 + h0*k0_23
    z1_24 = z0_24 + h0*k0_24
    z1_25 = z0_25 + h0*k0_25
    z1_26 = z0_26 + h0*k0_26
    z1_27 = z0_27 + h0*k0_27
    z1_28 = z0_28 + h0*k0_28
    z1_29 = z0_29 + h0*k0_29
    z1_30 = z0_30 + h0*k0_30
    z1_31 = z0_31 + h0*k0_31
    z1_32 = z0_32 + h0*k0_32
    z1_33 = z0_33 + h0*k0_33
    z1_34 = z0_34 + h0*k0_34
    z1_35 = z0_35 + h0*k0_35
    z1_36 = z0_36 + h0*k0_36
    z1_37 = z0_37 + h0*k0_37
    z1_38 = z0_38 + h0*k0_38
    z1_39 = z0_39 + h0*k0_39
    c0_1 = sin1_2*epsilon
    c1_1 = (z1_3*z1_3)
    c2_1 = 1.0/(z1_0)
    c3_1 = cos1_2*epsilon
    c4_1 = 2.0*z1_3
    c5_1 = c3_1 + c4_1*z1_1
    c6_1 = c2_1*c5_1
    c7_1 = z1_6*c3_1
    c8_1 = z1_7*z1_0
    c9_1 = c1_1 - 1.0
    c10_1 = 2.0*z1_1
    c11_1 = z1_6*c0_1
    c12_1 = z1_5*c4_1 + z1_7*c10_1 + cos1_2 - c11_1
    c13_1 = z1_11*z1_0
    c14_1 = z1_8*c6_1
    c15_1 = z1_10*c0_1
    c16_1 = -z1_9*c4_1 - z1_11*c10_1 + c15_1
    c17_1 = z1_15*z1_0
    c18_1 = z1_12*c6_1
    c19_1 = -z1_13*c4_1 + z1_14*c0_1 - z1_15*c10_1
    c20_1 = z1_4*z1_3
    c21_1 = 2.0*z1_7
    c22_1 = c4_1*z1_0
    c23_1 = -cos1_2 + c11_1
    c24_1 = c20_1 + c8_1
    c25_1 = z1_4*c2_1
    c26_1 = -2.0*z1_7 + 2.0*c2_1*c20_1
    c27_1 = -z1_5 + c25_1*z1_1
    c28_1 = sin1_2 - c0_1*c25_1 + c7_1
    c29_1 = -2.0*z1_4*c6_1 + c12_1
    c30_1 = z1_8*z1_3
    c31_1 = 2.0*z1_11
    c32_1 = c2_1*c29_1
    c33_1 = z1_12*z1_3
    c34_1 = 2.0*z1_15
    c35_1 = c13_1 + c30_1
    c36_1 = -z1_11 + c2_1*c30_1
    c37_1 = z1_8*c2_1
    c38_1 = -z1_9 + c37_1*z1_1
    c39_1 = epsilon*(-z1_10*cos1_2 + sin1_2*c37_1)
    c40_1 = 2.0*c14_1 + c16_1
    c41_1 = z1_12*c2_1
    k1_0 = z1_1
    k1_1 = -c0_1 + c1_1*z1_0 - z1_0 + 1.0
    k1_2 = z1_3
    k1_3 = -c6_1
    k1_4 = z1_5
    k1_5 = z1_4*c9_1 - sin1_2 + c4_1*c8_1 - c7_1
    k1_6 = z1_7
    k1_7 = c2_1*(z1_4*c2_1*c5_1 - c12_1)
    k1_8 = z1_9
    k1_9 = z1_8*c9_1 - z1_10*c3_1 + c13_1*c4_1
    k1_10 = z1_11
    k1_11 = c2_1*(c14_1 + c16_1)
    k1_12 = z1_13
    k1_13 = z1_12*c9_1 - z1_14*c3_1 + c17_1*c4_1
    k1_14 = z1_15
    k1_15 = c2_1*(c18_1 + c19_1)
    k1_16 = z1_17
    k1_17 = z1_16*c9_1 - z1_6*cos1_2 + z1_6*c23_1 - z1_18*c3_1 + z1_19*c22_1 + c20_1*c21_1 + c21_1*c24_1
    k1_18 = z1_19
    k1_19 = c2_1*(z1_16*c6_1 + z1_5*c26_1 - z1_17*c4_1 + z1_6*sin1_2 + z1_6*c28_1 + z1_18*c0_1 - z1_19*c10_1 + cos1_2*c25_1 + c21_1*c27_1 + c25_1*c29_1)
    k1_20 = z1_21
    k1_21 = z1_20*c9_1 - z1_22*c3_1 + z1_10*c23_1 + z1_23*c22_1 + c21_1*c30_1 + c24_1*c31_1
    k1_22 = z1_23
    k1_23 = c2_1*(z1_20*c6_1 + z1_8*c32_1 - z1_21*c4_1 + z1_9*c26_1 + z1_22*c0_1 + z1_10*c28_1 - z1_23*c10_1 + c27_1*c31_1)
    k1_24 = z1_25
    k1_25 = z1_24*c9_1 - z1_26*c3_1 + z1_14*c23_1 + z1_27*c22_1 + c21_1*c33_1 + c24_1*c34_1
    k1_26 = z1_27
    k1_27 = c2_1*(z1_24*c6_1 + z1_12*c32_1 - z1_25*c4_1 + z1_13*c26_1 + z1_26*c0_1 + z1_14*c28_1 - z1_27*c10_1 + c27_1*c34_1)
    k1_28 = z1_29
    k1_29 = z1_28*c9_1 + (z1_10*z1_10)*c0_1 - z1_30*c3_1 + z1_31*c22_1 + c30_1*c31_1 + c31_1*c35_1
    k1_30 = z1_31
    k1_31 = c2_1*(z1_28*c2_1*c5_1 + 2.0*z1_9*c36_1 - z1_29*c4_1 - z1_10*c39_1 + z1_30*sin1_2*epsilon + 2.0*z1_11*c38_1 - z1_31*c10_1 - c37_1*c40_1)
    k1_32 = z1_33
    k1_33 = z1_32*c9_1 + z1_14*c15_1 - z1_34*c3_1 + z1_35*c22_1 + c31_1*c33_1 + c34_1*c35_1
    k1_34 = z1_35
    k1_35 = c2_1*(z1_32*c2_1*c5_1 + 2.0*z1_13*c36_1 - z1_33*c4_1 - z1_14*c39_1 + z1_34*sin1_2*epsilon + 2.0*z1_15*c38_1 - z1_35*c10_1 - c40_1*c41_1)
    k1_36 = z1_37
    k1_37 = z1_36*c9_1 + (z1_14*z1_14)*c0_1 - z1_38*c3_1 + z1_39*c22_1 + c33_1*c34_1 + c34_1*(c17_1 + c33_1)
    k1_38 = z1_39
    k1_39 = c2_1*(z1_36*c2_1*c5_1 + 2.0*z1_13*(-z1_15 + c2_1*c33_1) - z1_37*c4_1 - z1_14*epsilon*(-z1_14*cos1_2 + sin1_2*c41_1) + z1_38*sin1_2*epsilon + 2.0*z1_15*(-z1_13 + c41_1*z1_1) - z1_39*c10_1 - c41_1*(2.0*c18_1 + c19_1))
    z2_0 = z0_0 + h0*k1_0
    z2_1 = z0_1 + h0*k1_1
    d2_2 = h0*k1_2
    z2_2 = z0_2 + d2_2
    if abs(d2_2) < 0.03125:
        dd = d2_2*d2_2
        sd = d2_2 + d2_2*dd*(-0.16666666666666666 + dd*(0.008333333333333333 + dd*(-0.0001984126984126984)))
        cm = dd*(-0.5 + dd*(0.041666666666666664 + dd*(-0.001388888888888889 + dd*(2.48015873015873e-05))))
        sin2_2 = sin0_2 + (sin0_2*cm + cos0_2*sd)
        cos2_2 = cos0_2 + (cos0_2*cm - sin0_2*sd)
    else:
        sin2_2 = math.sin(z2_2)
        cos2_2 = math.cos(z2_2)
    z2_3 = z0_3 + h0*k1_3
    z2_4 = z0_4 + h0*k1_4
    z2_5 = z0_5 + h0*k1_5
    z2_6 = z0_6 + h0*k1_6
    z2_7 = z0_7 + h0*k1_7
    z2_8 = z0_8 + h0*k1_8
    z2_9 = z0_9 + h0*k1_9
    z2_10 = z0_10 + h0*k1_10
    z2_11 = z0_11 + h0*k1_11
    z2_12 = z0_12 + h0*k1_12
    z2_13 = z0_13 + h0*k1_13
    z2_14 = z0_14 + h0*k1_14
    z2_15 = z0_15 + h0*k1_15
    z2_16 = z0_16 + h0*k1_16
    z2_17 = z0_17 + h0*k1_17
    z2_18 = z0_18 + h0*k1_18
    z2_19 = z0_19 + h0*k1_19
    z2_20 = z0_20 + h0*k1_20
    z2_21 = z0_21 + h0*k1_21
    z2_22 = z0_22 + h0*k1_22
    z2_23 = z0_23 + h0*k1_23
    z2_24 = z0_24 + h0*k1_24
    z2_25 = z0_25 + h0*k1_25
    z2_26 = z0_26 + h0*k1_26
    z2_27 = z0_27 + h0*k1_27
    z2_28 = z0_28 + h0*k1_28
    z2_29 = z0_29 + h0*k1_29
    z2_30 = z0_30 + h0*k1_30
    z2_31 = z0_31 + h0*k1_31
    z2_32 = z0_32 + h0*k1_32
    z2_33 = z0_33 + h0*k1_33
    z2_34 = z0_34 + h0*k1_34
    z2_35 = z0_35 + h0*k1_35
    z2_36 = z0_36 + h0*k1_36
    z2_37 = z0_37 + h0*k1_37
    z2_38 = z0_38 + h0*k1_38
    z2_39 = z0_39 + h0*k1_39
    c0_2 = sin2_2*epsilon
    c1_2 = (z2_3*z2_3)
    c2_2 = 1.0/(z2_0)
    c3_2 = cos2_2*epsilon
    c4_2 = 2.0*z2_3
    c5_2 = c3_2 + c4_2*z2_1
    c6_2 = c2_2*c5_2
    c7_2 = z2_6*c3_2
    c8_2 = z2_7*z2_0
    c9_2 = c1_2 - 1.0
    c10_2 = 2.0*z2_1
    c11_2 = z2_6*c0_2
    c12_2 = z2_5*c4_2 + z2_7*c10_2 + cos2_2 - c11_2
    c13_2 = z2_11*z2_0
    c14_2 = z2_8*c6_2
    c15_2 = z2_10*c0_2
    c16_2 = -z2_9*c4_2 - z2_11*c10_2 + c15_2
    c17_2 = z2_15*z2_0
    c18_2 = z2_12*c6_2
    c19_2 = -z2_13*c4_2 + z2_14*c0_2 - z2_15*c10_2
    c20_2 = z2_4*z2_3
    c21_2 = 2.0*z2_7
    c22_2 = c4_2*z2_0
    c23_2 = -cos2_2 + c11_2
    c24_2 = c20_2 + c8_2
    c25_2 = z2_4*c2_2
    c26_2 = -2.0*z2_7 + 2.0*c2_2*c20_2
    c27_2 = -z2_5 + c25_2*z2_1
    c28_2 = sin2_2 - c0_2*c25_2 + c7_2
    c29_2 = -2.0*z2_4*c6_2 + c12_2
    c30_2 = z2_8*z2_3
    c31_2 = 2.0*z2_11
    c32_2 = c2_2*c29_2
    c33_2 = z2_12*z2_3
    c34_2 = 2.0*z2_15
    c35_2 = c13_2 + c30_2
    c36_2 = -z2_11 + c2_2*c30_2
    c37_2 = z2_8*c2_2
    c38_2 = -z2_9 + c37_2*z2_1
    c39_2 = epsilon*(-z2_10*cos2_2 + sin2_2*c37_2)
    c40_2 = 2.0*c14_2 + c16_2
    c41_2 = z2_12*c2_2
    k2_0 = z2_1
    k2_1 = -c0_2 + c1_2*z2_0 - z2_0 + 1.0
    k2_2 = z2_3
    k2_3 = -c6_2
    k2_4 = z2_5
    k2_5 = z2_4*c9_2 - sin2_2 + c4_2*c8_2 - c7_2
    k2_6 = z2_7
    k2_7 = c2_2*(z2_4*c2_2*c5_2 - c12_2)
    k2_8 = z2_9
    k2_9 = z2_8*c9_2 - z2_10*c3_2 + c13_2*c4_2
    k2_10 = z2_11
    k2_11 = c2_2*(c14_2 + c16_2)
    k2_12 = z2_13
    k2_13 = z2_12*c9_2 - z2_14*c3_2 + c17_2*c4_2
    k2_14 = z2_15
    k2_15 = c2_2*(c18_2 + c19_2)
    k2_16 = z2_17
    k2_17 = z2_16*c9_2 - z2_6*cos2_2 + z2_6*c23_2 - z2_18*c3_2 + z2_19*c22_2 + c20_2*c21_2 + c21_2*c24_2
    k2_18 = z2_19
    k2_19 = c2_2*(z2_16*c6_2 + z2_5*c26_2 - z2_17*c4_2 + z2_6*sin2_2 + z2_6*c28_2 + z2_18*c0_2 - z2_19*c10_2 + cos2_2*c25_2 + c21_2*c27_2 + c25_2*c29_2)
    k2_20 = z2_21
    k2_21 = z2_20*c9_2 - z2_22*c3_2 + z2_10*c23_2 + z2_23*c22_2 + c21_2*c30_2 + c24_2*c31_2
    k2_22 = z2_23
    k2_23 = c2_2*(z2_20*c6_2 + z2_8*c32_2 - z2_21*c4_2 + z2_9*c26_2 + z2_22*c0_2 + z2_10*c28_2 - z2_23*c10_2 + c27_2*c31_2)
    k2_24 = z2_25
    k2_25 = z2_24*c9_2 - z2_26*c3_2 + z2_14*c23_2 + z2_27*c22_2 + c21_2*c33_2 + c24_2*c34_2
    k2_26 = z2_27
    k2_27 = c2_2*(z2_24*c6_2 + z2_12*c32_2 - z2_25*c4_2 + z2_13*c26_2 + z2_26*c0_2 + z2_14*c28_2 - z2_27*c10_2 + c27_2*c34_2)
    k2_28 = z2_29
    k2_29 = z2_28*c9_2 + (z2_10*z2_10)*c0_2 - z2_30*c3_2 + z2_31*c22_2 + c30_2*c31_2 + c31_2*c35_2
    k2_30 = z2_31
    k2_31 = c2_2*(z2_28*c2_2*c5_2 + 2.0*z2_9*c36_2 - z2_29*c4_2 - z2_10*c39_2 + z2_30*sin2_2*epsilon + 2.0*z2_11*c38_2 - z2_31*c10_2 - c37_2*c40_2)
    k2_32 = z2_33
    k2_33 = z2_32*c9_2 + z2_14*c15_2 - z2_34*c3_2 + z2_35*c22_2 + c31_2*c33_2 + c34_2*c35_2
    k2_34 = z2_35
    k2_35 = c2_2*(z2_32*c2_2*c5_2 + 2.0*z2_13*c36_2 - z2_33*c4_2 - z2_14*c39_2 + z2_34*sin2_2*epsilon + 2.0*z2_15*c38_2 - z2_35*c10_2 - c40_2*c41_2)
    k2_36 = z2_37
    k2_37 = z2_36*c9_2 + (z2_14*z2_14)*c0_2 - z2_38*c3_2 + z2_39*c22_2 + c33_2*c34_2 + c34_2*(c17_2 + c33_2)
    k2_38 = z2_39
    k2_39 = c2_2*(z2_36*c2_2*c5_2 + 2.0*z2_13*(-z2_15 + c2_2*c33_2) - z2_37*c4_2 - z2_14*epsilon*(-z2_14*cos2_2 + sin2_2*c41_2) + z2_38*sin2_2*epsilon + 2.0*z2_15*(-z2_13 + c41_2*z2_1) - z2_39*c10_2 - c41_2*(2.0*c18_2 + c19_2))
    z3_0 = z0_0 + h*k2_0
    z3_1 = z0_1 + h*k2_1
    d3_2 = h*k2_2
    z3_2 = z0_2 + d3_2
    if abs(d3_2) < 0.03125:
        dd = d3_2*d3_2
        sd = d3_2 + d3_2*dd*(-0.16666666666666666 + dd*(0.008333333333333333 + dd*(-0.0001984126984126984)))
        cm = dd*(-0.5 + dd*(0.041666666666666664 + dd*(-0.001388888888888889 + dd*(2.48015873015873e-05))))
        sin3_2 = sin0_2 + (sin0_2*cm + cos0_2*sd)
        cos3_2 = cos0_2 + (cos0_2*cm - sin0_2*sd)
    else:
        sin3_2 = math.sin(z3_2)
        cos3_2 = math.cos(z3_2)
    z3_3 = z0_3 + h*k2_3
    z3_4 = z0_4 + h*k2_4
    z3_5 = z0_5 + h*k2_5
    z3_6 = z0_6 + h*k2_6
    z3_7 = z0_7 + h*k2_7
    z3_8 = z0_8 + h*k2_8
    z3_9 = z0_9 + h*k2_9
    z3_10 = z0_10 + h*k2_10
    z3_11 = z0_11 + h*k2_11
    z3_12 = z0_12 + h*k2_12
    z3_13 = z0_13 + h*k2_13
    z3_14 = z0_14 + h*k2_14
    z3_15 = z0_15 + h*k2_15
    z3_16 = z0_16 + h*k2_16
    z3_17 = z0_17 + h*k2_17
    z3_18 = z0_18 + h*k2_18
    z3_19 = z0_19 + h*k2_19
    z3_20 = z0_20 + h*k2_20
    z3_21 = z0_21 + h*k2_21
    z3_22 = z0_22 + h*k2_22
    z3_23 = z0_23 + h*k2_23
    z3_24 = z0_24 + h*k2_24
    z3_25 = z0_25 + h*k2_25
    z3_26 = z0_26 + h*k2_26
    z3_27 = z0_27 + h*k2_27
    z3_28 = z0_28 + h*k2_28
    z3_29 = z0_29 + h*k2_29
    z3_30 = z0_30 + h*k2_30
    z3_31 = z0_31 + h*k2_31
    z3_32 = z0_32 + h*k2_32
    z3_33 = z0_33 + h*k2_33
    z3_34 = z0_34 + h*k2_34
    z3_35 = z0_35 + h*k2_35
    z3_36 = z0_36 + h*k2_36
    z3_37 = z0_37 + h*k2_37
    z3_38 = z0_38 + h*k2_38
    z3_39 = z0_39 + h*k2_39
    c0_3 = sin3_2*epsilon
    c1_3 = (z3_3*z3_3)
    c2_3 = 1.0/(z3_0)
    c3_3 = cos3_2*epsilon
    c4_3 = 2.0*z3_3
    c5_3 = c3_3 + c4_3*z3_1
    c6_3 = c2_3*c5_3
    c7_3 = z3_6*c3_3
    c8_3 = z3_7*z3_0
    c9_3 = c1_3 - 1.0
    c10_3 = 2.0*z3_1
    c11_3 = z3_6*c0_3
    c12_3 = z3_5*c4_3 + z3_7*c10_3 + cos3_2 - c11_3
    c13_3 = z3_11*z3_0
    c14_3 = z3_8*c6_3
    c15_3 = z3_10*c0_3
    c16_3 = -z3_9*c4_3 - z3_11*c10_3 + c15_3
    c17_3 = z3_15*z3_0
    c18_3 = z3_12*c6_3
    c19_3 = -z3_13*c4_3 + z3_14*c0_3 - z3_15*c10_3
    c20_3 = z3_4*z3_3
    c21_3 = 2.0*z3_7
    c22_3 = c4_3*z3_0
    c23_3 = -cos3_2 + c11_3
    c24_3 = c20_3 + c8_3
    c25_3 = z3_4*c2_3
    c26_3 = -2.0*z3_7 + 2.0*c2_3*c20_3
    c27_3 = -z3_5 + c25_3*z3_1
    c28_3 = sin3_2 - c0_3*c25_3 + c7_3
    c29_3 = -2.0*z3_4*c6_3 + c12_3
    c30_3 = z3_8*z3_3
    c31_3 = 2.0*z3_11
    c32_3 = c2_3*c29_3
    c33_3 = z3_12*z3_3
    c34_3 = 2.0*z3_15
    c35_3 = c13_3 + c30_3
    c36_3 = -z3_11 + c2_3*c30_3
    c37_3 = z3_8*c2_3
    c38_3 = -z3_9 + c37_3*z3_1
    c39_3 = epsilon*(-z3_10*cos3_2 + sin3_2*c37_3)
    c40_3 = 2.0*c14_3 + c16_3
    c41_3 = z3_12*c2_3
    k3_0 = z3_1
    k3_1 = -c0_3 + c1_3*z3_0 - z3_0 + 1.0
    k3_2 = z3_3
    k3_3 = -c6_3
    k3_4 = z3_5
    k3_5 = z3_4*c9_3 - sin3_2 + c4_3*c8_3 - c7_3
    k3_6 = z3_7
    k3_7 = c2_3*(z3_4*c2_3*c5_3 - c12_3)
    k3_8 = z3_9
    k3_9 = z3_8*c9_3 - z3_10*c3_3 + c13_3*c4_3
    k3_10 = z3_11
    k3_11 = c2_3*(c14_3 + c16_3)
    k3_12 = z3_13
    k3_13 = z3_12*c9_3 - z3_14*c3_3 + c17_3*c4_3
    k3_14 = z3_15
    k3_15 = c2_3*(c18_3 + c19_3)
    k3_16 = z3_17
    k3_17 = z3_16*c9_3 - z3_6*cos3_2 + z3_6*c23_3 - z3_18*c3_3 + z3_19*c22_3 + c20_3*c21_3 + c21_3*c24_3
    k3_18 = z3_19
    k3_19 = c2_3*(z3_16*c6_3 + z3_5*c26_3 - z3_17*c4_3 + z3_6*sin3_2 + z3_6*c28_3 + z3_18*c0_3 - z3_19*c10_3 + cos3_2*c25_3 + c21_3*c27_3 + c25_3*c29_3)
    k3_20 = z3_21
    k3_21 = z3_20*c9_3 - z3_22*c3_3 + z3_10*c23_3 + z3_23*c22_3 + c21_3*c30_3 + c24_3*c31_3
    k3_22 = z3_23
    k3_23 = c2_3*(z3_20*c6_3 + z3_8*c32_3 - z3_21*c4_3 + z3_9*c26_3 + z3_22*c0_3 + z3_10*c28_3 - z3_23*c10_3 + c27_3*c31_3)
    k3_24 = z3_25
    k3_25 = z3_24*c9_3 - z3_26*c3_3 + z3_14*c23_3 + z3_27*c22_3 + c21_3*c33_3 + c24_3*c34_3
    k3_26 = z3_27
    k3_27 = c2_3*(z3_24*c6_3 + z3_12*c32_3 - z3_25*c4_3 + z3_13*c26_3 + z3_26*c0_3 + z3_14*c28_3 - z3_27*c10_3 + c27_3*c34_3)
    k3_28 = z3_29
    k3_29 = z3_28*c9_3 + (z3_10*z3_10)*c0_3 - z3_30*c3_3 + z3_31*c22_3 + c30_3*c31_3 + c31_3*c35_3
    k3_30 = z3_31
    k3_31 = c2_3*(z3_28*c2_3*c5_3 + 2.0*z3_9*c36_3 - z3_29*c4_3 - z3_10*c39_3 + z3_30*sin3_2*epsilon + 2.0*z3_11*c38_3 - z3_31*c10_3 - c37_3*c40_3)
    k3_32 = z3_33
    k3_33 = z3_32*c9_3 + z3_14*c15_3 - z3_34*c3_3 + z3_35*c22_3 + c31_3*c33_3 + c34_3*c35_3
    k3_34 = z3_35
    k3_35 = c2_3*(z3_32*c2_3*c5_3 + 2.0*z3_13*c36_3 - z3_33*c4_3 - z3_14*c39_3 + z3_34*sin3_2*epsilon + 2.0*z3_15*c38_3 - z3_35*c10_3 - c40_3*c41_3)
    k3_36 = z3_37
    k3_37 = z3_36*c9_3 + (z3_14*z3_14)*c0_3 - z3_38*c3_3 + z3_39*c22_3 + c33_3*c34_3 + c34_3*(c17_3 + c33_3)
    k3_38 = z3_39
    k3_39 = c2_3*(z3_36*c2_3*c5_3 + 2.0*z3_13*(-z3_15 + c2_3*c33_3) - z3_37*c4_3 - z3_14*epsilon*(-z3_14*cos3_2 + sin3_2*c41_3) + z3_38*sin3_2*epsilon + 2.0*z3_15*(-z3_13 + c41_3*z3_1) - z3_39*c10_3 - c41_3*(2.0*c18_3 + c19_3))
    out[0] = z0_0 + h1*k0_0 + h2*k1_0 + h2*k2_0 + h1*k3_0
    out[1] = z0_1 + h1*k0_1 + h2*k1_1 + h2*k2_1 + h1*k3_1
    out[2] = z0_2 + h1*k0_2 + h2*k1_2 + h2*k2_2 + h1*k3_2
    out[3] = z0_3 + h1*k0_3 + h2*k1_3 + h2*k2_3 + h1*k3_3
    out[4] = z0_4 + h1*k0_4 + h2*k1_4 + h2*k2_4 + h1*k3_4
    out[5] = z0_5 + h1*k0_5 + h2*k1_5 + h2*k2_5 + h1*k3_5
    out[6] = z0_6 + h1*k0_6 + h2*k1_6 + h2*k2_6 + h1*k3_6
    out[7] = z0_7 + h1*k0_7 + h2*k1_7 + h2*k2_7 + h1*k3_7
    out[8] = z0_8 + h1*k0_8 + h2*k1_8 + h2*k2_8 + h1*k3_8
    out[9] = z0_9 + h1*k0_9 + h2*k1_9 + h2*k2_9 + h1*k3_9
    out[10] = z0_10 + h1*k0_10 + h2*k1_10 + h2*k2_10 + h1*k3_10
    out[11] = z0_11 + h1*k0_11 + h2*k1_11 + h2*k2_11 + h1*k3_11
    out[12] = z0_12 + h1*k0_12 + h2*k1_12 + h2*k2_12 + h1*k3_12
    out[13] = z0_13 + h1*k0_13 + h2*k1_13 + h2*k2_13 + h1*k3_13
    out[14] = z0_14 + h1*k0_14 + h2*k1_14 + h2*k2_14 + h1*k3_14
    out[15] = z0_15 + h1*k0_15 + h2*k1_15 + h2*k2_15 + h1*k3_15
    out[16] = z0_16 + h1*k0_16 + h2*k1_16 + h2*k2_16 + h1*k3_16
    out[17] = z0_17 + h1*k0_17 + h2*k1_17 + h2*k2_17 + h1*k3_17
    out[18] = z0_18 + h1*k0_18 + h2*k1_18 + h2*k2_18 + h1*k3_18
    out[19] = z0_19 + h1*k0_19 + h2*k1_19 + h2*k2_19 + h1*k3_19
    out[20] = z0_20 + h1*k0_20 + h2*k1_20 + h2*k2_20 + h1*k3_20
    out[21] = z0_21 + h1*k0_21 + h2*k1_21 + h2*k2_21 + h1*k3_21
    out[22] = z0_22 + h1*k0_22 + h2*k1_22 + h2*k2_22 + h1*k3_22
    out[23] = z0_23 + h1*k0_23 + h2*k1_23 + h2*k2_23 + h1*k3_23
    out[24] = z0_24 + h1*k0_24 + h2*k1_24 + h2*k2_24 + h1*k3_24
    out[25] = z0_25 + h1*k0_25 + h2*k1_25 + h2*k2_25 + h1*k3_25
    out[26] = z0_26 + h1*k0_26 + h2*k1_26 + h2*k2_26 + h1*k3_26
    out[27] = z0_27 + h1*k0_27 + h2*k1_27 + h2*k2_27 + h1*k3_27
    out[28] = z0_28 + h1*k0_28 + h2*k1_28 + h2*k2_28 + h1*k3_28
    out[29] = z0_29 + h1*k0_29 + h2*k1_29 + h2*k2_29 + h1*k3_29
    out[30] = z0_30 + h1*k0_30 + h2*k1_30 + h2*k2_30 + h1*k3_30
    out[31] = z0_31 + h1*k0_31 + h2*k1_31 + h2*k2_31 + h1*k3_31
    out[32] = z0_32 + h1*k0_32 + h2*k1_32 + h2*k2_32 + h1*k3_32
    out[33] = z0_33 + h1*k0_33 + h2*k1_33 + h2*k2_33 + h1*k3_33
    out[34] = z0_34 + h1*k0_34 + h2*k1_34 + h2*k2_34 + h1*k3_34
    out[35] = z0_35 + h1*k0_35 + h2*k1_35 + h2*k2_35 + h1*k3_35
    out[36] = z0_36 + h1*k0_36 + h2*k1_36 + h2*k2_36 + h1*k3_36
    out[37] = z0_37 + h1*k0_37 + h2*k1_37 + h2*k2_37 + h1*k3_37
    out[38] = z0_38 + h1*k0_38 + h2*k1_38 + h2*k2_38 + h1*k3_38
    out[39] = z0_39 + h1*k0_39 + h2*k1_39 + h2*k2_39 + h1*k3_39


@numba.njit(cache=True, nogil=True)
def release_sens1(tau_f, z, p, out):
    """Release outcomes (tau_f, x_f, y_f, x'_f, y'_f, apex) and their order-1 derivatives through the moving event time (z is the augmented state at the release).

    Parameters
    ----------
    tau_f : float
        release time (r = 1 crossing)
    z : float64 array, shape (16,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot, 4: S_r_eps, 5: S_rdot_eps, 6: S_theta_eps, 7: S_thetadot_eps, 8: S_r_vartheta0, 9: S_rdot_vartheta0, 10: S_theta_vartheta0, 11: S_thetadot_vartheta0, 12: S_r_theta0, 13: S_rdot_theta0, 14: S_theta_theta0, 15: S_thetadot_theta0
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (24,), written
        slots 0: tau_f, 1: x_f, 2: y_f, 3: xdot_f, 4: ydot_f, 5: apex, 6: dtau_f/deps, 7: dx_f/deps, 8: dy_f/deps, 9: dxdot_f/deps, 10: dydot_f/deps, 11: dapex/deps, 12: dtau_f/dvartheta0, 13: dx_f/dvartheta0, 14: dy_f/dvartheta0, 15: dxdot_f/dvartheta0, 16: dydot_f/dvartheta0, 17: dapex/dvartheta0, 18: dtau_f/dtheta0, 19: dx_f/dtheta0, 20: dy_f/dtheta0, 21: dxdot_f/dtheta0, 22: dydot_f/dtheta0, 23: dapex/dtheta0
    """
    r = z[0]
    rdot = z[1]
    theta = z[2]
    thetadot = z[3]
    S_r_eps = z[4]
    S_rdot_eps = z[5]
    S_theta_eps = z[6]
    S_thetadot_eps = z[7]
    S_r_vartheta0 = z[8]
    S_rdot_vartheta0 = z[9]
    S_theta_vartheta0 = z[10]
    S_thetadot_vartheta0 = z[11]
    S_r_theta0 = z[12]
    S_rdot_theta0 = z[13]
    S_theta_theta0 = z[14]
    S_thetadot_theta0 = z[15]
    epsilon = p[0]
    c0 = 1.0/(rdot)
    T_eps = -S_r_eps*c0
    T_vartheta0 = -S_r_vartheta0*c0
    T_theta0 = -S_r_theta0*c0
    c1 = math.cos(theta)
    c2 = c1*r
    c3 = math.sin(theta)
    c4 = c3*r
    c5 = -c1*rdot + c4*thetadot
    c6 = c2*thetadot + c3*rdot
    c7 = 1.0/(epsilon)
    c8 = (0.5)*(c6*c6)
    c9 = S_r_eps + T_eps*rdot
    c10 = S_theta_eps + T_eps*thetadot
    c11 = c3*c9
    c12 = (c1*epsilon + 2.0*rdot*thetadot)/r
    c13 = S_thetadot_eps - T_eps*c12
    c14 = c3*epsilon - r*(thetadot*thetadot) + r - 1.0
    c15 = S_rdot_eps - T_eps*c14
    c16 = c15*c3
    c17 = c13*c2
    c18 = c6*c7
    c19 = c1*c18*thetadot + c3
    c20 = -c18*c5 + c2
    c21 = S_r_vartheta0 + T_vartheta0*rdot
    c22 = S_theta_vartheta0 + T_vartheta0*thetadot
    c23 = c21*c3
    c24 = S_thetadot_vartheta0 - T_vartheta0*c12
    c25 = S_rdot_vartheta0 - T_vartheta0*c14
    c26 = c25*c3
    c27 = c2*c24
    c28 = S_r_theta0 + T_theta0*rdot
    c29 = S_theta_theta0 + T_theta0*thetadot
    c30 = c28*c3
    c31 = S_thetadot_theta0 - T_theta0*c12
    c32 = S_rdot_theta0 - T_theta0*c14
    c33 = c3*c32
    c34 = c2*c31
    out[0] = tau_f
    out[1] = c2
    out[2] = c4
    out[3] = -c5
    out[4] = c6
    out[5] = c4 + c7*c8
    out[6] = T_eps
    out[7] = c1*c9 - c10*c4
    out[8] = c10*c2 + c11
    out[9] = c1*c15 - c10*c6 - c11*thetadot - c13*c4
    out[10] = c1*c9*thetadot - c10*c5 + c16 + c17
    out[11] = c10*c20 + c16*c18 + c17*c18 + c19*c9 - c8/(epsilon*epsilon)
    out[12] = T_vartheta0
    out[13] = c1*c21 - c22*c4
    out[14] = c2*c22 + c23
    out[15] = c1*c25 - c22*c6 - c23*thetadot - c24*c4
    out[16] = c1*c21*thetadot - c22*c5 + c26 + c27
    out[17] = c18*c26 + c18*c27 + c19*c21 + c20*c22
    out[18] = T_theta0
    out[19] = c1*c28 - c29*c4
    out[20] = c2*c29 + c30
    out[21] = c1*c32 - c29*c6 - c30*thetadot - c31*c4
    out[22] = c1*c28*thetadot - c29*c5 + c33 + c34
    out[23] = c18*c33 + c18*c34 + c19*c28 + c20*c29


@numba.njit(cache=True, nogil=True)
def flight_sens1(t, tau_f, z, p, out):
    """Flight outputs (x, y, x', y') at a fixed time t after the release, with their order-1 derivatives (the release time moves with p).

    Parameters
    ----------
    t : float
        observation time, t >= tau_f
    tau_f : float
        release time (r = 1 crossing)
    z : float64 array, shape (16,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot, 4: S_r_eps, 5: S_rdot_eps, 6: S_theta_eps, 7: S_thetadot_eps, 8: S_r_vartheta0, 9: S_rdot_vartheta0, 10: S_theta_vartheta0, 11: S_thetadot_vartheta0, 12: S_r_theta0, 13: S_rdot_theta0, 14: S_theta_theta0, 15: S_thetadot_theta0
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (16,), written
        slots 0: x, 1: y, 2: xdot, 3: ydot, 4: dx/deps, 5: dy/deps, 6: dxdot/deps, 7: dydot/deps, 8: dx/dvartheta0, 9: dy/dvartheta0, 10: dxdot/dvartheta0, 11: dydot/dvartheta0, 12: dx/dtheta0, 13: dy/dtheta0, 14: dxdot/dtheta0, 15: dydot/dtheta0
    """
    r = z[0]
    rdot = z[1]
    theta = z[2]
    thetadot = z[3]
    S_r_eps = z[4]
    S_rdot_eps = z[5]
    S_theta_eps = z[6]
    S_thetadot_eps = z[7]
    S_r_vartheta0 = z[8]
    S_rdot_vartheta0 = z[9]
    S_theta_vartheta0 = z[10]
    S_thetadot_vartheta0 = z[11]
    S_r_theta0 = z[12]
    S_rdot_theta0 = z[13]
    S_theta_theta0 = z[14]
    S_thetadot_theta0 = z[15]
    epsilon = p[0]
    c0 = 1.0/(rdot)
    T_eps = -S_r_eps*c0
    T_vartheta0 = -S_r_vartheta0*c0
    T_theta0 = -S_r_theta0*c0
    c1 = math.cos(theta)
    c2 = c1*r
    c3 = t - tau_f
    c4 = math.sin(theta)
    c5 = c4*r
    c6 = -c1*rdot + c5*thetadot
    c7 = c2 - c3*c6
    c8 = (0.5)*(c3*c3)
    c9 = c2*thetadot + c4*rdot
    c10 = c3*c9 + c5
    c11 = -c3*epsilon + c9
    c12 = S_r_eps + T_eps*rdot
    c13 = c3*thetadot
    c14 = -c1 + c13*c4
    c15 = (c1*epsilon + 2.0*rdot*thetadot)/r
    c16 = S_thetadot_eps - T_eps*c15
    c17 = c16*c5
    c18 = S_theta_eps + T_eps*thetadot
    c19 = c4*epsilon - r*(thetadot*thetadot) + r - 1.0
    c20 = S_rdot_eps - T_eps*c19
    c21 = c1*c13 + c4
    c22 = c20*c4
    c23 = c16*c2
    c24 = c12*thetadot
    c25 = S_r_vartheta0 + T_vartheta0*rdot
    c26 = S_thetadot_vartheta0 - T_vartheta0*c15
    c27 = c26*c5
    c28 = S_theta_vartheta0 + T_vartheta0*thetadot
    c29 = S_rdot_vartheta0 - T_vartheta0*c19
    c30 = c29*c4
    c31 = c2*c26
    c32 = c25*thetadot
    c33 = S_r_theta0 + T_theta0*rdot
    c34 = S_thetadot_theta0 - T_theta0*c15
    c35 = c34*c5
    c36 = S_theta_theta0 + T_theta0*thetadot
    c37 = S_rdot_theta0 - T_theta0*c19
    c38 = c37*c4
    c39 = c2*c34
    c40 = c33*thetadot
    out[0] = c7
    out[1] = c10 - c8*epsilon
    out[2] = -c6
    out[3] = c11
    out[4] = T_eps*c6 + c1*c20*c3 - c10*c18 - c12*c14 - c17*c3
    out[5] = -T_eps*c11 + c12*c21 + c18*c7 + c22*c3 + c23*c3 - c8
    out[6] = c1*c20 - c17 - c18*c9 - c24*c4
    out[7] = T_eps*epsilon + c1*c24 - c18*c6 + c22 + c23 - t + tau_f
    out[8] = T_vartheta0*c6 + c1*c29*c3 - c10*c28 - c14*c25 - c27*c3
    out[9] = -T_vartheta0*c11 + c21*c25 + c28*c7 + c3*c30 + c3*c31
    out[10] = c1*c29 - c27 - c28*c9 - c32*c4
    out[11] = T_vartheta0*epsilon + c1*c32 - c28*c6 + c30 + c31
    out[12] = T_theta0*c6 + c1*c3*c37 - c10*c36 - c14*c33 - c3*c35
    out[13] = -T_theta0*c11 + c21*c33 + c3*c38 + c3*c39 + c36*c7
    out[14] = c1*c37 - c35 - c36*c9 - c4*c40
    out[15] = T_theta0*epsilon + c1*c40 - c36*c6 + c38 + c39


@numba.njit(cache=True, nogil=True)
def release_sens2(tau_f, z, p, out):
    """Release outcomes (tau_f, x_f, y_f, x'_f, y'_f, apex) and their order-2 derivatives through the moving event time (z is the augmented state at the release).

    Parameters
    ----------
    tau_f : float
        release time (r = 1 crossing)
    z : float64 array, shape (40,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot, 4: S_r_eps, 5: S_rdot_eps, 6: S_theta_eps, 7: S_thetadot_eps, 8: S_r_vartheta0, 9: S_rdot_vartheta0, 10: S_theta_vartheta0, 11: S_thetadot_vartheta0, 12: S_r_theta0, 13: S_rdot_theta0, 14: S_theta_theta0, 15: S_thetadot_theta0, 16: S_r_eps_eps, 17: S_rdot_eps_eps, 18: S_theta_eps_eps, 19: S_thetadot_eps_eps, 20: S_r_eps_vartheta0, 21: S_rdot_eps_vartheta0, 22: S_theta_eps_vartheta0, 23: S_thetadot_eps_vartheta0, 24: S_r_eps_theta0, 25: S_rdot_eps_theta0, 26: S_theta_eps_theta0, 27: S_thetadot_eps_theta0, 28: S_r_vartheta0_vartheta0, 29: S_rdot_vartheta0_vartheta0, 30: S_theta_vartheta0_vartheta0, 31: S_thetadot_vartheta0_vartheta0, 32: S_r_vartheta0_theta0, 33: S_rdot_vartheta0_theta0, 34: S_theta_vartheta0_theta0, 35: S_thetadot_vartheta0_theta0, 36: S_r_theta0_theta0, 37: S_rdot_theta0_theta0, 38: S_theta_theta0_theta0, 39: S_thetadot_theta0_theta0
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (60,), written
        slots 0: tau_f, 1: x_f, 2: y_f, 3: xdot_f, 4: ydot_f, 5: apex, 6: dtau_f/deps, 7: dx_f/deps, 8: dy_f/deps, 9: dxdot_f/deps, 10: dydot_f/deps, 11: dapex/deps, 12: dtau_f/dvartheta0, 13: dx_f/dvartheta0, 14: dy_f/dvartheta0, 15: dxdot_f/dvartheta0, 16: dydot_f/dvartheta0, 17: dapex/dvartheta0, 18: dtau_f/dtheta0, 19: dx_f/dtheta0, 20: dy_f/dtheta0, 21: dxdot_f/dtheta0, 22: dydot_f/dtheta0, 23: dapex/dtheta0, 24: d2tau_f/d(eps,eps), 25: d2x_f/d(eps,eps), 26: d2y_f/d(eps,eps), 27: d2xdot_f/d(eps,eps), 28: d2ydot_f/d(eps,eps), 29: d2apex/d(eps,eps), 30: d2tau_f/d(eps,vartheta0), 31: d2x_f/d(eps,vartheta0), 32: d2y_f/d(eps,vartheta0), 33: d2xdot_f/d(eps,vartheta0), 34: d2ydot_f/d(eps,vartheta0), 35: d2apex/d(eps,vartheta0), 36: d2tau_f/d(eps,theta0), 37: d2x_f/d(eps,theta0), 38: d2y_f/d(eps,theta0), 39: d2xdot_f/d(eps,theta0), 40: d2ydot_f/d(eps,theta0), 41: d2apex/d(eps,theta0), 42: d2tau_f/d(vartheta0,vartheta0), 43: d2x_f/d(vartheta0,vartheta0), 44: d2y_f/d(vartheta0,vartheta0), 45: d2xdot_f/d(vartheta0,vartheta0), 46: d2ydot_f/d(vartheta0,vartheta0), 47: d2apex/d(vartheta0,vartheta0), 48: d2tau_f/d(vartheta0,theta0), 49: d2x_f/d(vartheta0,theta0), 50: d2y_f/d(vartheta0,theta0), 51: d2xdot_f/d(vartheta0,theta0), 52: d2ydot_f/d(vartheta0,theta0), 53: d2apex/d(vartheta0,theta0), 54: d2tau_f/d(theta0,theta0), 55: d2x_f/d(theta0,theta0), 56: d2y_f/d(theta0,theta0), 57: d2xdot_f/d(theta0,theta0), 58: d2ydot_f/d(theta0,theta0), 59: d2apex/d(theta0,theta0)
    """
    r = z[0]
    rdot = z[1]
    theta = z[2]
    thetadot = z[3]
    S_r_eps = z[4]
    S_rdot_eps = z[5]
    S_theta_eps = z[6]
    S_thetadot_eps = z[7]
    S_r_vartheta0 = z[8]
    S_rdot_vartheta0 = z[9]
    S_theta_vartheta0 = z[10]
    S_thetadot_vartheta0 = z[11]
    S_r_theta0 = z[12]
    S_rdot_theta0 = z[13]
    S_theta_theta0 = z[14]
    S_thetadot_theta0 = z[15]
    S_r_eps_eps = z[16]
    S_rdot_eps_eps = z[17]
    S_theta_eps_eps = z[18]
    S_thetadot_eps_eps = z[19]
    S_r_eps_vartheta0 = z[20]
    S_rdot_eps_vartheta0 = z[21]
    S_theta_eps_vartheta0 = z[22]
    S_thetadot_eps_vartheta0 = z[23]
    S_r_eps_theta0 = z[24]
    S_rdot_eps_theta0 = z[25]
    S_theta_eps_theta0 = z[26]
    S_thetadot_eps_theta0 = z[27]
    S_r_vartheta0_vartheta0 = z[28]
    S_rdot_vartheta0_vartheta0 = z[29]
    S_theta_vartheta0_vartheta0 = z[30]
    S_thetadot_vartheta0_vartheta0 = z[31]
    S_r_vartheta0_theta0 = z[32]
    S_rdot_vartheta0_theta0 = z[33]
    S_theta_vartheta0_theta0 = z[34]
    S_thetadot_vartheta0_theta0 = z[35]
    S_r_theta0_theta0 = z[36]
    S_rdot_theta0_theta0 = z[37]
    S_theta_theta0_theta0 = z[38]
    S_thetadot_theta0_theta0 = z[39]
    epsilon = p[0]
    c0 = 1.0/(rdot)
    T_eps = -S_r_eps*c0
    T_vartheta0 = -S_r_vartheta0*c0
    T_theta0 = -S_r_theta0*c0
    c1 = 1.0/(rdot)
    c2 = epsilon*math.sin(theta) - r*(thetadot*thetadot) + r - 1.0
    c3 = S_rdot_vartheta0 - T_vartheta0*c2
    c4 = S_rdot_theta0 - T_theta0*c2
    T_eps_eps = -c1*(S_r_eps_eps + S_rdot_eps*T_eps + T_eps*(S_rdot_eps - T_eps*c2))
    T_eps_vartheta0 = -c1*(S_r_eps_vartheta0 + S_rdot_eps*T_vartheta0 + T_eps*c3)
    T_eps_theta0 = -c1*(S_r_eps_theta0 + S_rdot_eps*T_theta0 + T_eps*c4)
    T_vartheta0_vartheta0 = -c1*(S_r_vartheta0_vartheta0 + S_rdot_vartheta0*T_vartheta0 + T_vartheta0*c3)
    T_vartheta0_theta0 = -c1*(S_r_vartheta0_theta0 + S_rdot_vartheta0*T_theta0 + T_vartheta0*c4)
    T_theta0_theta0 = -c1*(S_r_theta0_theta0 + S_rdot_theta0*T_theta0 + T_theta0*c4)
    c5 = math.cos(theta)
    c6 = c5*r
    c7 = math.sin(theta)
    c8 = c7*r
    c9 = -c5*rdot + c8*thetadot
    c10 = c7*rdot
    c11 = c6*thetadot
    c12 = c10 + c11
    c13 = 1.0/(epsilon)
    c14 = (c12*c12)
    c15 = c13*c14
    c16 = S_r_eps + T_eps*rdot
    c17 = c16*c5
    c18 = T_eps*thetadot
    c19 = S_theta_eps + c18
    c20 = -c17 + c19*c8
    c21 = c16*c7
    c22 = c19*c6 + c21
    c23 = c12*c19
    c24 = c5*epsilon
    c25 = 2.0*thetadot
    c26 = c24 + c25*rdot
    c27 = 1.0/(r)
    c28 = c26*c27
    c29 = S_thetadot_eps - T_eps*c28
    c30 = c29*c8
    c31 = c7*epsilon
    c32 = (thetadot*thetadot)
    c33 = c31 - c32*r + r - 1.0
    c34 = S_rdot_eps - T_eps*c33
    c35 = c21*thetadot + c23 + c30 - c34*c5
    c36 = c34*c7
    c37 = c29*c6
    c38 = c17*thetadot
    c39 = -c19*c9 + c37 + c38
    c40 = 1.0/(epsilon*epsilon)
    c41 = c12*thetadot
    c42 = c13*c41
    c43 = c42*c5 + c7
    c44 = c12*c13
    c45 = -c12*c13*c9 + c6
    c46 = S_r_vartheta0 + T_vartheta0*rdot
    c47 = c46*c5
    c48 = T_vartheta0*thetadot
    c49 = S_theta_vartheta0 + c48
    c50 = -c47 + c49*c8
    c51 = c46*c7
    c52 = c49*c6 + c51
    c53 = S_thetadot_vartheta0 - T_vartheta0*c28
    c54 = c53*c8
    c55 = S_rdot_vartheta0 - T_vartheta0*c33
    c56 = c12*c49 - c5*c55 + c51*thetadot + c54
    c57 = c55*c7
    c58 = c53*c6
    c59 = c47*thetadot
    c60 = -c49*c9 + c58 + c59
    c61 = S_r_theta0 + T_theta0*rdot
    c62 = c5*c61
    c63 = T_theta0*thetadot
    c64 = S_theta_theta0 + c63
    c65 = -c62 + c64*c8
    c66 = c61*c7
    c67 = c6*c64 + c66
    c68 = S_thetadot_theta0 - T_theta0*c28
    c69 = c68*c8
    c70 = S_rdot_theta0 - T_theta0*c33
    c71 = c12*c64 - c5*c70 + c66*thetadot + c69
    c72 = c7*c70
    c73 = c6*c68
    c74 = c62*thetadot
    c75 = -c64*c9 + c73 + c74
    c76 = S_r_eps_eps + S_rdot_eps*T_eps
    c77 = S_theta_eps_eps + S_thetadot_eps*T_eps
    c78 = c7*c76
    c79 = c25*r
    c80 = c32 - 1.0
    c81 = S_r_eps*c80 - S_theta_eps*c24 + S_thetadot_eps*c79 - c7
    c82 = S_rdot_eps_eps + T_eps*c81
    c83 = 2.0*rdot
    c84 = c27*(-S_r_eps*c28 + S_rdot_eps*c25 - S_theta_eps*c31 + S_thetadot_eps*c83 + c5)
    c85 = S_thetadot_eps_eps - T_eps*c84
    c86 = -c10*thetadot + c26*c7 - c33*c5 - c41
    c87 = c19*thetadot
    c88 = T_eps*c80
    c89 = c26*c7
    c90 = T_eps*c27
    c91 = c29*c7
    c92 = c5*c87 - c5*c88 + c89*c90 + c91
    c93 = T_eps*c12
    c94 = 2.0*T_eps*c5*r*thetadot + 2.0*T_eps*c7*rdot - c22 - c93
    c95 = -c33
    c96 = (c5*c5)
    c97 = T_eps*c96
    c98 = (c7*c7)
    c99 = T_eps*c98
    c100 = c39 + c7*(S_rdot_eps + T_eps*c95) + c97*epsilon + c99*epsilon
    c101 = c5*rdot
    c102 = c26*c5
    c103 = c9*thetadot
    c104 = c33*c7
    c105 = -c101*thetadot + c102 + c103 + c104
    c106 = c29*c5
    c107 = c102*c90 + c106 - c7*c87 + c7*c88
    c108 = 2.0*c18
    c109 = c108*c8
    c110 = 2.0*T_eps*c101 + T_eps*c9 - c109 + c20
    c111 = c13*c98
    c112 = c13*c96
    c113 = c40*c41
    c114 = c12*c40
    c115 = -c102*c44 - c104*c44 + c43*rdot + c45*thetadot
    c116 = c13*c7
    c117 = c12*c7
    c118 = c12*c5
    c119 = c118*c13
    c120 = c13*c6
    c121 = c13*(-c118 + c7*c9)
    c122 = T_eps*c43 - c108*c119 + c111*c34 + c116*c38 - c117*c40 + c120*c91 - c121*c19
    c123 = c13*c93
    c124 = 2.0*c101
    c125 = c13*(c10 + 2.0*c11)
    c126 = c112*(r*r)
    c127 = c13*r*(c117 + c5*c9)
    c128 = T_eps*c45 + c109*c44 - c114*c6 + c120*c36 - c123*c124 + c125*c17 + c126*c29 - c127*c19
    c129 = c112*c32
    c130 = c112*r*thetadot
    c131 = c116*thetadot
    c132 = c102*c27
    c133 = c103*c13*c5 + c42*c7 - c5
    c134 = c106*c44 - c113*c5 + c116*c80*c93 + c123*c132 + c129*c16 + c130*c29 + c131*c34*c5 - c133*c19
    c135 = c13*c9
    c136 = -c13*(c9*c9) + c15 + c8
    c137 = c12*c13*c34*c5 + c12*c40*c9 - c133*c16 - c135*c36 - c135*c37 - c136*c19 - c30*c44
    c138 = S_r_eps_vartheta0 + S_rdot_eps*T_vartheta0
    c139 = S_theta_eps_vartheta0 + S_thetadot_eps*T_vartheta0
    c140 = c138*c7
    c141 = S_rdot_eps_vartheta0 + T_vartheta0*c81
    c142 = S_thetadot_eps_vartheta0 - T_vartheta0*c84
    c143 = c5*c55
    c144 = c142*c6
    c145 = c117*c13
    c146 = S_r_eps_theta0 + S_rdot_eps*T_theta0
    c147 = S_theta_eps_theta0 + S_thetadot_eps*T_theta0
    c148 = c146*c7
    c149 = S_rdot_eps_theta0 + T_theta0*c81
    c150 = S_thetadot_eps_theta0 - T_theta0*c84
    c151 = c5*c70
    c152 = c150*c6
    c153 = S_r_vartheta0_vartheta0 + S_rdot_vartheta0*T_vartheta0
    c154 = S_theta_vartheta0_vartheta0 + S_thetadot_vartheta0*T_vartheta0
    c155 = c153*c7
    c156 = S_r_vartheta0*c80 - S_theta_vartheta0*c24 + S_thetadot_vartheta0*c79
    c157 = S_rdot_vartheta0_vartheta0 + T_vartheta0*c156
    c158 = c27*(S_r_vartheta0*c28 - S_rdot_vartheta0*c25 + S_theta_vartheta0*c31 - S_thetadot_vartheta0*c83)
    c159 = S_thetadot_vartheta0_vartheta0 + T_vartheta0*c158
    c160 = c49*thetadot
    c161 = T_vartheta0*c80
    c162 = T_vartheta0*c27
    c163 = c53*c7
    c164 = c160*c5 - c161*c5 + c162*c89 + c163
    c165 = T_vartheta0*c12
    c166 = 2.0*T_vartheta0*c5*r*thetadot + 2.0*T_vartheta0*c7*rdot - c165 - c52
    c167 = T_vartheta0*epsilon
    c168 = c167*c96 + c167*c98 + c60 + c7*(S_rdot_vartheta0 + T_vartheta0*c95)
    c169 = c159*c6
    c170 = c102*c162 - c160*c7 + c161*c7 + c5*c53
    c171 = 2.0*c48
    c172 = c171*c8
    c173 = 2.0*T_vartheta0*c101 + T_vartheta0*c9 - c172 + c50
    c174 = T_vartheta0*c43 + c111*c55 + c116*c59 - c119*c171 + c120*c163 - c121*c49
    c175 = c13*c165
    c176 = T_vartheta0*c45 + c120*c57 - c124*c175 + c125*c47 + c126*c53 - c127*c49 + c172*c44
    c177 = c119*c53 + c129*c46 + c130*c53 + c131*c143 + c132*c175 - c133*c49 + c145*c161
    c178 = c12*c13*c5*c55 - c133*c46 - c135*c57 - c135*c58 - c136*c49 - c44*c54
    c179 = S_r_vartheta0_theta0 + S_rdot_vartheta0*T_theta0
    c180 = S_theta_vartheta0_theta0 + S_thetadot_vartheta0*T_theta0
    c181 = c179*c7
    c182 = S_rdot_vartheta0_theta0 + T_theta0*c156
    c183 = S_thetadot_vartheta0_theta0 + T_theta0*c158
    c184 = c183*c6
    c185 = S_r_theta0_theta0 + S_rdot_theta0*T_theta0
    c186 = S_theta_theta0_theta0 + S_thetadot_theta0*T_theta0
    c187 = c185*c7
    c188 = S_rdot_theta0_theta0 + T_theta0*(S_r_theta0*c80 - S_theta_theta0*c24 + S_thetadot_theta0*c79)
    c189 = T_theta0*c27
    c190 = S_thetadot_theta0_theta0 + c189*(S_r_theta0*c28 - S_rdot_theta0*c25 + S_theta_theta0*c31 - S_thetadot_theta0*c83)
    c191 = c64*thetadot
    c192 = T_theta0*c80
    c193 = c68*c7
    c194 = T_theta0*c12
    c195 = T_theta0*epsilon
    c196 = c190*c6
    c197 = 2.0*c63
    c198 = c197*c8
    c199 = c13*c194
    out[0] = tau_f
    out[1] = c6
    out[2] = c8
    out[3] = -c9
    out[4] = c12
    out[5] = (0.5)*c15 + c8
    out[6] = T_eps
    out[7] = -c20
    out[8] = c22
    out[9] = -c35
    out[10] = c36 + c39
    out[11] = -0.5*c14*c40 + c16*c43 + c19*c45 + c36*c44 + c37*c44
    out[12] = T_vartheta0
    out[13] = -c50
    out[14] = c52
    out[15] = -c56
    out[16] = c57 + c60
    out[17] = c43*c46 + c44*c57 + c44*c58 + c45*c49
    out[18] = T_theta0
    out[19] = -c65
    out[20] = c67
    out[21] = -c71
    out[22] = c72 + c75
    out[23] = c43*c61 + c44*c72 + c44*c73 + c45*c64
    out[24] = T_eps_eps
    out[25] = -T_eps*c30 + T_eps*c34*c5 - T_eps_eps*c9 - c19*c21 - c19*c22 + c5*c76 - c77*c8
    out[26] = T_eps*c36 + T_eps*c37 + T_eps_eps*c12 + c17*c19 - c19*c20 + c6*c77 + c78
    out[27] = -S_theta_eps*c36 + T_eps_eps*c86 - c100*c19 - c12*c77 - c16*c92 + c29*c94 + c5*c82 - c78*thetadot - c8*c85
    out[28] = S_theta_eps*c34*c5 - T_eps_eps*c105 + c107*c16 - c110*c29 - c19*c35 + c5*c76*thetadot + c5*c85*r + c7*c82 - c77*c9 - c97 - c99
    out[29] = T_eps_eps*c115 - c111*c93 - c112*c93 - c113*c17 - c114*c36 - c114*c37 + c122*c34 + c128*c29 + c134*c16 + c137*c19 + c14/(epsilon*epsilon*epsilon) + c23*c40*c9 + c43*c76 + c44*c6*c85 + c44*c7*c82 + c45*c77
    out[30] = T_eps_vartheta0
    out[31] = T_eps*c5*c55 - T_eps*c54 - T_eps_vartheta0*c9 + c138*c5 - c139*c8 - c19*c51 - c22*c49
    out[32] = T_eps*c57 + T_eps*c58 + T_eps_vartheta0*c12 + c139*c6 + c140 + c19*c47 - c20*c49
    out[33] = -S_theta_eps*c57 + T_eps_vartheta0*c86 - c100*c49 - c12*c139 - c140*thetadot + c141*c5 - c142*c8 - c46*c92 + c53*c94
    out[34] = S_theta_eps*c143 - T_eps_vartheta0*c105 + c107*c46 - c110*c53 + c138*c5*thetadot - c139*c9 + c141*c7 + c144 - c35*c49
    out[35] = T_eps_vartheta0*c115 + c122*c55 + c128*c53 + c134*c46 + c137*c49 + c138*c43 + c139*c45 + c141*c145 + c144*c44
    out[36] = T_eps_theta0
    out[37] = T_eps*c5*c70 - T_eps*c69 - T_eps_theta0*c9 + c146*c5 - c147*c8 - c19*c66 - c22*c64
    out[38] = T_eps*c72 + T_eps*c73 + T_eps_theta0*c12 + c147*c6 + c148 + c19*c62 - c20*c64
    out[39] = -S_theta_eps*c72 + T_eps_theta0*c86 - c100*c64 - c12*c147 - c148*thetadot + c149*c5 - c150*c8 - c61*c92 + c68*c94
    out[40] = S_theta_eps*c151 - T_eps_theta0*c105 + c107*c61 - c110*c68 + c146*c5*thetadot - c147*c9 + c149*c7 + c152 - c35*c64
    out[41] = T_eps_theta0*c115 + c122*c70 + c128*c68 + c134*c61 + c137*c64 + c145*c149 + c146*c43 + c147*c45 + c152*c44
    out[42] = T_vartheta0_vartheta0
    out[43] = T_vartheta0*c5*c55 - T_vartheta0*c54 - T_vartheta0_vartheta0*c9 + c153*c5 - c154*c8 - c49*c51 - c49*c52
    out[44] = T_vartheta0*c57 + T_vartheta0*c58 + T_vartheta0_vartheta0*c12 + c154*c6 + c155 + c47*c49 - c49*c50
    out[45] = -S_theta_vartheta0*c57 + T_vartheta0_vartheta0*c86 - c12*c154 - c155*thetadot + c157*c5 - c159*c8 - c164*c46 + c166*c53 - c168*c49
    out[46] = S_theta_vartheta0*c143 - T_vartheta0_vartheta0*c105 + c153*c5*thetadot - c154*c9 + c157*c7 + c169 + c170*c46 - c173*c53 - c49*c56
    out[47] = T_vartheta0_vartheta0*c115 + c145*c157 + c153*c43 + c154*c45 + c169*c44 + c174*c55 + c176*c53 + c177*c46 + c178*c49
    out[48] = T_vartheta0_theta0
    out[49] = T_vartheta0*c5*c70 - T_vartheta0*c69 - T_vartheta0_theta0*c9 + c179*c5 - c180*c8 - c49*c66 - c52*c64
    out[50] = T_vartheta0*c72 + T_vartheta0*c73 + T_vartheta0_theta0*c12 + c180*c6 + c181 + c49*c62 - c50*c64
    out[51] = -S_theta_vartheta0*c72 + T_vartheta0_theta0*c86 - c12*c180 - c164*c61 + c166*c68 - c168*c64 - c181*thetadot + c182*c5 - c183*c8
    out[52] = S_theta_vartheta0*c151 - T_vartheta0_theta0*c105 + c170*c61 - c173*c68 + c179*c5*thetadot - c180*c9 + c182*c7 + c184 - c56*c64
    out[53] = T_vartheta0_theta0*c115 + c145*c182 + c174*c70 + c176*c68 + c177*c61 + c178*c64 + c179*c43 + c180*c45 + c184*c44
    out[54] = T_theta0_theta0
    out[55] = T_theta0*c5*c70 - T_theta0*c69 - T_theta0_theta0*c9 + c185*c5 - c186*c8 - c64*c66 - c64*c67
    out[56] = T_theta0*c72 + T_theta0*c73 + T_theta0_theta0*c12 + c186*c6 + c187 + c62*c64 - c64*c65
    out[57] = -S_theta_theta0*c72 + T_theta0_theta0*c86 - c12*c186 - c187*thetadot + c188*c5 - c190*c8 - c61*(c189*c89 + c191*c5 - c192*c5 + c193) - c64*(c195*c96 + c195*c98 + c7*(S_rdot_theta0 + T_theta0*c95) + c75) + c68*(2.0*T_theta0*c5*r*thetadot + 2.0*T_theta0*c7*rdot - c194 - c67)
    out[58] = S_theta_theta0*c151 - T_theta0_theta0*c105 + c185*c5*thetadot - c186*c9 + c188*c7 + c196 + c61*(c102*c189 - c191*c7 + c192*c7 + c5*c68) - c64*c71 - c68*(2.0*T_theta0*c101 + T_theta0*c9 - c198 + c65)
    out[59] = T_theta0_theta0*c115 + c145*c188 + c185*c43 + c186*c45 + c196*c44 + c61*(c119*c68 + c129*c61 + c130*c68 + c131*c151 + c132*c199 - c133*c64 + c145*c192) + c64*(c12*c13*c5*c70 - c133*c61 - c135*c72 - c135*c73 - c136*c64 - c44*c69) + c68*(T_theta0*c45 + c120*c72 - c124*c199 + c125*c62 + c126*c68 - c127*c64 + c198*c44) + c70*(T_theta0*c43 + c111*c70 + c116*c74 - c119*c197 + c120*c193 - c121*c64)


@numba.njit(cache=True, nogil=True)
def flight_sens2(t, tau_f, z, p, out):
    """Flight outputs (x, y, x', y') at a fixed time t after the release, with their order-2 derivatives (the release time moves with p).

    Parameters
    ----------
    t : float
        observation time, t >= tau_f
    tau_f : float
        release time (r = 1 crossing)
    z : float64 array, shape (40,)
        slots 0: r, 1: rdot, 2: theta, 3: thetadot, 4: S_r_eps, 5: S_rdot_eps, 6: S_theta_eps, 7: S_thetadot_eps, 8: S_r_vartheta0, 9: S_rdot_vartheta0, 10: S_theta_vartheta0, 11: S_thetadot_vartheta0, 12: S_r_theta0, 13: S_rdot_theta0, 14: S_theta_theta0, 15: S_thetadot_theta0, 16: S_r_eps_eps, 17: S_rdot_eps_eps, 18: S_theta_eps_eps, 19: S_thetadot_eps_eps, 20: S_r_eps_vartheta0, 21: S_rdot_eps_vartheta0, 22: S_theta_eps_vartheta0, 23: S_thetadot_eps_vartheta0, 24: S_r_eps_theta0, 25: S_rdot_eps_theta0, 26: S_theta_eps_theta0, 27: S_thetadot_eps_theta0, 28: S_r_vartheta0_vartheta0, 29: S_rdot_vartheta0_vartheta0, 30: S_theta_vartheta0_vartheta0, 31: S_thetadot_vartheta0_vartheta0, 32: S_r_vartheta0_theta0, 33: S_rdot_vartheta0_theta0, 34: S_theta_vartheta0_theta0, 35: S_thetadot_vartheta0_theta0, 36: S_r_theta0_theta0, 37: S_rdot_theta0_theta0, 38: S_theta_theta0_theta0, 39: S_thetadot_theta0_theta0
    p : float64 array, shape (3,)
        slots 0: epsilon, 1: vartheta_0, 2: theta_0
    out : float64 array, shape (40,), written
        slots 0: x, 1: y, 2: xdot, 3: ydot, 4: dx/deps, 5: dy/deps, 6: dxdot/deps, 7: dydot/deps, 8: dx/dvartheta0, 9: dy/dvartheta0, 10: dxdot/dvartheta0, 11: dydot/dvartheta0, 12: dx/dtheta0, 13: dy/dtheta0, 14: dxdot/dtheta0, 15: dydot/dtheta0, 16: d2x/d(eps,eps), 17: d2y/d(eps,eps), 18: d2xdot/d(eps,eps), 19: d2ydot/d(eps,eps), 20: d2x/d(eps,vartheta0), 21: d2y/d(eps,vartheta0), 22: d2xdot/d(eps,vartheta0), 23: d2ydot/d(eps,vartheta0), 24: d2x/d(eps,theta0), 25: d2y/d(eps,theta0), 26: d2xdot/d(eps,theta0), 27: d2ydot/d(eps,theta0), 28: d2x/d(vartheta0,vartheta0), 29: d2y/d(vartheta0,vartheta0), 30: d2xdot/d(vartheta0,vartheta0), 31: d2ydot/d(vartheta0,vartheta0), 32: d2x/d(vartheta0,theta0), 33: d2y/d(vartheta0,theta0), 34: d2xdot/d(vartheta0,theta0), 35: d2ydot/d(vartheta0,theta0), 36: d2x/d(theta0,theta0), 37: d2y/d(theta0,theta0), 38: d2xdot/d(theta0,theta0), 39: d2ydot/d(theta0,theta0)
    """
    r = z[0]
    rdot = z[1]
    theta = z[2]
    thetadot = z[3]
    S_r_eps = z[4]
    S_rdot_eps = z[5]
    S_theta_eps = z[6]
    S_thetadot_eps = z[7]
    S_r_vartheta0 = z[8]
    S_rdot_vartheta0 = z[9]
    S_theta_vartheta0 = z[10]
    S_thetadot_vartheta0 = z[11]
    S_r_theta0 = z[12]
    S_rdot_theta0 = z[13]
    S_theta_theta0 = z[14]
    S_thetadot_theta0 = z[15]
    S_r_eps_eps = z[16]
    S_rdot_eps_eps = z[17]
    S_theta_eps_eps = z[18]
    S_thetadot_eps_eps = z[19]
    S_r_eps_vartheta0 = z[20]
    S_rdot_eps_vartheta0 = z[21]
    S_theta_eps_vartheta0 = z[22]
    S_thetadot_eps_vartheta0 = z[23]
    S_r_eps_theta0 = z[24]
    S_rdot_eps_theta0 = z[25]
    S_theta_eps_theta0 = z[26]
    S_thetadot_eps_theta0 = z[27]
    S_r_vartheta0_vartheta0 = z[28]
    S_rdot_vartheta0_vartheta0 = z[29]
    S_theta_vartheta0_vartheta0 = z[30]
    S_thetadot_vartheta0_vartheta0 = z[31]
    S_r_vartheta0_theta0 = z[32]
    S_rdot_vartheta0_theta0 = z[33]
    S_theta_vartheta0_theta0 = z[34]
    S_thetadot_vartheta0_theta0 = z[35]
    S_r_theta0_theta0 = z[36]
    S_rdot_theta0_theta0 = z[37]
    S_theta_theta0_theta0 = z[38]
    S_thetadot_theta0_theta0 = z[39]
    epsilon = p[0]
    c0 = 1.0/(rdot)
    T_eps = -S_r_eps*c0
    T_vartheta0 = -S_r_vartheta0*c0
    T_theta0 = -S_r_theta0*c0
    c1 = 1.0/(rdot)
    c2 = epsilon*math.sin(theta) - r*(thetadot*thetadot) + r - 1.0
    c3 = S_rdot_vartheta0 - T_vartheta0*c2
    c4 = S_rdot_theta0 - T_theta0*c2
    T_eps_eps = -c1*(S_r_eps_eps + S_rdot_eps*T_eps + T_eps*(S_rdot_eps - T_eps*c2))
    T_eps_vartheta0 = -c1*(S_r_eps_vartheta0 + S_rdot_eps*T_vartheta0 + T_eps*c3)
    T_eps_theta0 = -c1*(S_r_eps_theta0 + S_rdot_eps*T_theta0 + T_eps*c4)
    T_vartheta0_vartheta0 = -c1*(S_r_vartheta0_vartheta0 + S_rdot_vartheta0*T_vartheta0 + T_vartheta0*c3)
    T_vartheta0_theta0 = -c1*(S_r_vartheta0_theta0 + S_rdot_vartheta0*T_theta0 + T_vartheta0*c4)
    T_theta0_theta0 = -c1*(S_r_theta0_theta0 + S_rdot_theta0*T_theta0 + T_theta0*c4)
    c5 = math.cos(theta)
    c6 = c5*r
    c7 = t - tau_f
    c8 = c5*rdot
    c9 = math.sin(theta)
    c10 = c9*r
    c11 = c10*thetadot
    c12 = c11 - c8
    c13 = -c12*c7 + c6
    c14 = (0.5)*(c7*c7)
    c15 = c9*rdot
    c16 = c15 + c6*thetadot
    c17 = c10 + c16*c7
    c18 = c7*epsilon
    c19 = c16 - c18
    c20 = S_r_eps + T_eps*rdot
    c21 = c7*thetadot
    c22 = c21*c9 - c5
    c23 = c5*epsilon
    c24 = 2.0*thetadot
    c25 = c23 + c24*rdot
    c26 = 1.0/(r)
    c27 = c25*c26
    c28 = S_thetadot_eps - T_eps*c27
    c29 = c10*c28
    c30 = T_eps*thetadot
    c31 = S_theta_eps + c30
    c32 = c9*epsilon
    c33 = (thetadot*thetadot)
    c34 = c32 - c33*r + r - 1.0
    c35 = S_rdot_eps - T_eps*c34
    c36 = -T_eps*c12 + c17*c31 + c20*c22 + c29*c7 - c35*c5*c7
    c37 = c21*c5 + c9
    c38 = c35*c9
    c39 = c28*c6
    c40 = c13*c31 + c20*c37 + c38*c7 + c39*c7
    c41 = c20*c9
    c42 = c16*c31 + c29 - c35*c5 + c41*thetadot
    c43 = T_eps*epsilon
    c44 = c20*c5
    c45 = -c12*c31 + c39 + c44*thetadot
    c46 = c38 + c43 + c45 - t + tau_f
    c47 = S_r_vartheta0 + T_vartheta0*rdot
    c48 = S_thetadot_vartheta0 - T_vartheta0*c27
    c49 = c10*c48
    c50 = T_vartheta0*thetadot
    c51 = S_theta_vartheta0 + c50
    c52 = S_rdot_vartheta0 - T_vartheta0*c34
    c53 = -T_vartheta0*c12 + c17*c51 + c22*c47 + c49*c7 - c5*c52*c7
    c54 = c52*c9
    c55 = c48*c6
    c56 = c13*c51 + c37*c47 + c54*c7 + c55*c7
    c57 = c47*c9
    c58 = c16*c51 + c49 - c5*c52 + c57*thetadot
    c59 = T_vartheta0*epsilon
    c60 = c47*c5
    c61 = -c12*c51 + c55 + c60*thetadot
    c62 = c54 + c59 + c61
    c63 = S_r_theta0 + T_theta0*rdot
    c64 = S_thetadot_theta0 - T_theta0*c27
    c65 = c10*c64
    c66 = T_theta0*thetadot
    c67 = S_theta_theta0 + c66
    c68 = S_rdot_theta0 - T_theta0*c34
    c69 = -T_theta0*c12 + c17*c67 + c22*c63 - c5*c68*c7 + c65*c7
    c70 = c68*c9
    c71 = c6*c64
    c72 = c13*c67 + c37*c63 + c7*c70 + c7*c71
    c73 = c63*c9
    c74 = c16*c67 - c5*c68 + c65 + c73*thetadot
    c75 = T_theta0*epsilon
    c76 = c5*c63
    c77 = -c12*c67 + c71 + c76*thetadot
    c78 = c70 + c75 + c77
    c79 = S_r_eps_eps + S_rdot_eps*T_eps
    c80 = S_theta_eps_eps + S_thetadot_eps*T_eps
    c81 = c24*r
    c82 = c33 - 1.0
    c83 = S_r_eps*c82 - S_theta_eps*c23 + S_thetadot_eps*c81 - c9
    c84 = S_rdot_eps_eps + T_eps*c83
    c85 = 2.0*rdot
    c86 = c26*(-S_r_eps*c27 + S_rdot_eps*c24 - S_theta_eps*c32 + S_thetadot_eps*c85 + c5)
    c87 = S_thetadot_eps_eps - T_eps*c86
    c88 = c10*c87
    c89 = T_eps*c5
    c90 = c30*c9
    c91 = 2.0*c7
    c92 = c31*c7
    c93 = T_eps*c22 + c89 + c9*c92 - c90*c91
    c94 = c25*c9
    c95 = c7*c94
    c96 = c34*c5
    c97 = -c11 + c17*thetadot + c22*rdot + c7*c96 + c8 - c95
    c98 = c82*c89
    c99 = T_eps*c7
    c100 = c28*c9
    c101 = c100*c7 + c26*c94*c99 + c31*c37 - c7*c98 - c90
    c102 = 2.0*c99
    c103 = c30*c91
    c104 = T_eps*c10 - T_eps*c17 + c102*c15 + c103*c6 - c41*c7 - c6*c92
    c105 = T_eps*c16
    c106 = (c5*c5)
    c107 = T_eps*c106
    c108 = (c9*c9)
    c109 = T_eps*c108
    c110 = -c105 + c107*c18 + c109*c18 + c40
    c111 = c84*c9
    c112 = c6*c87
    c113 = T_eps*c9
    c114 = c30*c5
    c115 = -T_eps*c37 + c113 + c114*c91 - c5*c92
    c116 = c27*c89
    c117 = c28*c5
    c118 = -c114 + c116*c7 + c117*c7 - c22*c31 + c82*c9*c99
    c119 = c25*c5
    c120 = c119*c7
    c121 = c34*c9
    c122 = c120 + c121*c7 - c13*thetadot + c19 - c37*rdot
    c123 = T_eps*c13 - T_eps*c6 + c10*c103 - c10*c92 - c102*c8 + c44*c7
    c124 = c79*thetadot
    c125 = -c15*thetadot - c16*thetadot + c25*c9 - c96
    c126 = c31*thetadot
    c127 = c100 + c113*c27 + c126*c5 - c98
    c128 = 2.0*T_eps*c5*r*thetadot + 2.0*T_eps*c9*rdot - c105 - c31*c6 - c41
    c129 = -c34
    c130 = c106*c43 + c108*c43 + c45 + c9*(S_rdot_eps + T_eps*c129)
    c131 = 2.0*T_eps
    c132 = c119 + c12*thetadot + c121 - c8*thetadot - epsilon
    c133 = c113*c82 + c116 + c117 - c126*c9
    c134 = T_eps*c12 - 2.0*c10*c30 + c10*c31 + c131*c8 - c44
    c135 = S_r_eps_vartheta0 + S_rdot_eps*T_vartheta0
    c136 = S_theta_eps_vartheta0 + S_thetadot_eps*T_vartheta0
    c137 = S_rdot_eps_vartheta0 + T_vartheta0*c83
    c138 = S_thetadot_eps_vartheta0 - T_vartheta0*c86
    c139 = c10*c138
    c140 = c137*c9
    c141 = c138*c6
    c142 = c135*thetadot
    c143 = c5*c52
    c144 = S_r_eps_theta0 + S_rdot_eps*T_theta0
    c145 = S_theta_eps_theta0 + S_thetadot_eps*T_theta0
    c146 = S_rdot_eps_theta0 + T_theta0*c83
    c147 = S_thetadot_eps_theta0 - T_theta0*c86
    c148 = c10*c147
    c149 = c146*c9
    c150 = c147*c6
    c151 = c144*thetadot
    c152 = c5*c68
    c153 = S_r_vartheta0_vartheta0 + S_rdot_vartheta0*T_vartheta0
    c154 = S_theta_vartheta0_vartheta0 + S_thetadot_vartheta0*T_vartheta0
    c155 = S_r_vartheta0*c82 - S_theta_vartheta0*c23 + S_thetadot_vartheta0*c81
    c156 = S_rdot_vartheta0_vartheta0 + T_vartheta0*c155
    c157 = c26*(S_r_vartheta0*c27 - S_rdot_vartheta0*c24 + S_theta_vartheta0*c32 - S_thetadot_vartheta0*c85)
    c158 = S_thetadot_vartheta0_vartheta0 + T_vartheta0*c157
    c159 = c10*c158
    c160 = T_vartheta0*c5
    c161 = c50*c9
    c162 = c51*c7
    c163 = T_vartheta0*c22 + c160 - c161*c91 + c162*c9
    c164 = c160*c82
    c165 = T_vartheta0*c26
    c166 = c48*c9
    c167 = -c161 - c164*c7 + c165*c95 + c166*c7 + c37*c51
    c168 = 2.0*T_vartheta0
    c169 = c50*c91
    c170 = T_vartheta0*c10 - T_vartheta0*c17 + c15*c168*c7 - c162*c6 + c169*c6 - c57*c7
    c171 = T_vartheta0*c16
    c172 = T_vartheta0*c18
    c173 = c106*c172 + c108*c172 - c171 + c56
    c174 = c156*c9
    c175 = c158*c6
    c176 = T_vartheta0*c9
    c177 = c5*c50
    c178 = -T_vartheta0*c37 - c162*c5 + c176 + c177*c91
    c179 = c176*c82
    c180 = c48*c5
    c181 = c120*c165 - c177 + c179*c7 + c180*c7 - c22*c51
    c182 = c168*c8
    c183 = T_vartheta0*c13 - T_vartheta0*c6 - c10*c162 + c10*c169 - c182*c7 + c60*c7
    c184 = c153*thetadot
    c185 = c51*thetadot
    c186 = -c164 + c165*c94 + c166 + c185*c5
    c187 = 2.0*T_vartheta0*c5*r*thetadot + 2.0*T_vartheta0*c9*rdot - c171 - c51*c6 - c57
    c188 = c106*c59 + c108*c59 + c61 + c9*(S_rdot_vartheta0 + T_vartheta0*c129)
    c189 = c119*c165 + c179 + c180 - c185*c9
    c190 = T_vartheta0*c12 - 2.0*c10*c50 + c10*c51 + c182 - c60
    c191 = S_r_vartheta0_theta0 + S_rdot_vartheta0*T_theta0
    c192 = S_theta_vartheta0_theta0 + S_thetadot_vartheta0*T_theta0
    c193 = S_rdot_vartheta0_theta0 + T_theta0*c155
    c194 = S_thetadot_vartheta0_theta0 + T_theta0*c157
    c195 = c10*c194
    c196 = c193*c9
    c197 = c194*c6
    c198 = c191*thetadot
    c199 = S_r_theta0_theta0 + S_rdot_theta0*T_theta0
    c200 = S_theta_theta0_theta0 + S_thetadot_theta0*T_theta0
    c201 = S_rdot_theta0_theta0 + T_theta0*(S_r_theta0*c82 - S_theta_theta0*c23 + S_thetadot_theta0*c81)
    c202 = T_theta0*c26
    c203 = S_thetadot_theta0_theta0 + c202*(S_r_theta0*c27 - S_rdot_theta0*c24 + S_theta_theta0*c32 - S_thetadot_theta0*c85)
    c204 = c10*c203
    c205 = T_theta0*c5
    c206 = c66*c9
    c207 = c67*c7
    c208 = c205*c82
    c209 = c64*c9
    c210 = 2.0*T_theta0
    c211 = c66*c91
    c212 = T_theta0*c16
    c213 = T_theta0*c18
    c214 = c201*c9
    c215 = c203*c6
    c216 = T_theta0*c9
    c217 = c5*c66
    c218 = c216*c82
    c219 = c5*c64
    c220 = c210*c8
    c221 = c199*thetadot
    c222 = c67*thetadot
    out[0] = c13
    out[1] = -c14*epsilon + c17
    out[2] = -c12
    out[3] = c19
    out[4] = -c36
    out[5] = -T_eps*c19 - c14 + c40
    out[6] = -c42
    out[7] = c46
    out[8] = -c53
    out[9] = -T_vartheta0*c19 + c56
    out[10] = -c58
    out[11] = c62
    out[12] = -c69
    out[13] = -T_theta0*c19 + c72
    out[14] = -c74
    out[15] = c78
    out[16] = T_eps*c42 - T_eps_eps*c97 - c101*c20 + c104*c28 - c110*c31 - c17*c80 - c22*c79 - c35*c93 + c5*c7*c84 - c7*c88
    out[17] = -T_eps*c46 - T_eps_eps*c122 - c106*c99 - c108*c99 + c111*c7 + c112*c7 - c115*c35 + c118*c20 + c123*c28 + c13*c80 - c31*c36 + c37*c79 + c99
    out[18] = -S_theta_eps*c38 + T_eps_eps*c125 - c124*c9 - c127*c20 + c128*c28 - c130*c31 - c16*c80 + c5*c84 - c88
    out[19] = S_theta_eps*c35*c5 - T_eps_eps*c132 - c107 - c109 + c111 + c112 - c12*c80 + c124*c5 + c131 + c133*c20 - c134*c28 - c31*c42
    out[20] = -T_eps_vartheta0*c97 + T_vartheta0*c42 - c101*c47 + c104*c48 - c110*c51 - c135*c22 - c136*c17 + c137*c5*c7 - c139*c7 - c52*c93
    out[21] = -T_eps_vartheta0*c122 - T_vartheta0*c46 - c115*c52 + c118*c47 + c123*c48 + c13*c136 + c135*c37 + c140*c7 + c141*c7 - c36*c51
    out[22] = -S_theta_eps*c54 + T_eps_vartheta0*c125 - c127*c47 + c128*c48 - c130*c51 - c136*c16 + c137*c5 - c139 - c142*c9
    out[23] = S_theta_eps*c143 - T_eps_vartheta0*c132 + T_vartheta0 - c12*c136 + c133*c47 - c134*c48 + c140 + c141 + c142*c5 - c42*c51
    out[24] = -T_eps_theta0*c97 + T_theta0*c42 - c101*c63 + c104*c64 - c110*c67 - c144*c22 - c145*c17 + c146*c5*c7 - c148*c7 - c68*c93
    out[25] = -T_eps_theta0*c122 - T_theta0*c46 - c115*c68 + c118*c63 + c123*c64 + c13*c145 + c144*c37 + c149*c7 + c150*c7 - c36*c67
    out[26] = -S_theta_eps*c70 + T_eps_theta0*c125 - c127*c63 + c128*c64 - c130*c67 - c145*c16 + c146*c5 - c148 - c151*c9
    out[27] = S_theta_eps*c152 - T_eps_theta0*c132 + T_theta0 - c12*c145 + c133*c63 - c134*c64 + c149 + c150 + c151*c5 - c42*c67
    out[28] = T_vartheta0*c58 - T_vartheta0_vartheta0*c97 - c153*c22 - c154*c17 + c156*c5*c7 - c159*c7 - c163*c52 - c167*c47 + c170*c48 - c173*c51
    out[29] = -T_vartheta0*c62 - T_vartheta0_vartheta0*c122 + c13*c154 + c153*c37 + c174*c7 + c175*c7 - c178*c52 + c181*c47 + c183*c48 - c51*c53
    out[30] = -S_theta_vartheta0*c54 + T_vartheta0_vartheta0*c125 - c154*c16 + c156*c5 - c159 - c184*c9 - c186*c47 + c187*c48 - c188*c51
    out[31] = S_theta_vartheta0*c143 - T_vartheta0_vartheta0*c132 - c12*c154 + c174 + c175 + c184*c5 + c189*c47 - c190*c48 - c51*c58
    out[32] = T_theta0*c58 - T_vartheta0_theta0*c97 - c163*c68 - c167*c63 - c17*c192 + c170*c64 - c173*c67 - c191*c22 + c193*c5*c7 - c195*c7
    out[33] = -T_theta0*c62 - T_vartheta0_theta0*c122 + c13*c192 - c178*c68 + c181*c63 + c183*c64 + c191*c37 + c196*c7 + c197*c7 - c53*c67
    out[34] = -S_theta_vartheta0*c70 + T_vartheta0_theta0*c125 - c16*c192 - c186*c63 + c187*c64 - c188*c67 + c193*c5 - c195 - c198*c9
    out[35] = S_theta_vartheta0*c152 - T_vartheta0_theta0*c132 - c12*c192 + c189*c63 - c190*c64 + c196 + c197 + c198*c5 - c58*c67
    out[36] = T_theta0*c74 - T_theta0_theta0*c97 - c17*c200 - c199*c22 + c201*c5*c7 - c204*c7 - c63*(c202*c95 - c206 - c208*c7 + c209*c7 + c37*c67) + c64*(T_theta0*c10 - T_theta0*c17 + c15*c210*c7 - c207*c6 + c211*c6 - c7*c73) - c67*(c106*c213 + c108*c213 - c212 + c72) - c68*(T_theta0*c22 + c205 - c206*c91 + c207*c9)
    out[37] = -T_theta0*c78 - T_theta0_theta0*c122 + c13*c200 + c199*c37 + c214*c7 + c215*c7 + c63*(c120*c202 - c217 + c218*c7 + c219*c7 - c22*c67) + c64*(T_theta0*c13 - T_theta0*c6 - c10*c207 + c10*c211 - c220*c7 + c7*c76) - c67*c69 - c68*(-T_theta0*c37 - c207*c5 + c216 + c217*c91)
    out[38] = -S_theta_theta0*c70 + T_theta0_theta0*c125 - c16*c200 + c201*c5 - c204 - c221*c9 - c63*(c202*c94 - c208 + c209 + c222*c5) + c64*(2.0*T_theta0*c5*r*thetadot + 2.0*T_theta0*c9*rdot - c212 - c6*c67 - c73) - c67*(c106*c75 + c108*c75 + c77 + c9*(S_rdot_theta0 + T_theta0*c129))
    out[39] = S_theta_theta0*c152 - T_theta0_theta0*c132 - c12*c200 + c214 + c215 + c221*c5 + c63*(c119*c202 + c218 + c219 - c222*c9) - c64*(T_theta0*c12 - 2.0*c10*c66 + c10*c67 + c220 - c76) - c67*c74
