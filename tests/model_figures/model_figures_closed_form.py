"""Uniform-flow closed forms of the extended model, harmonic n (independent of analysis.model).

Derived by hand from Eqs. 3.20-3.24, 3.31, 3.48, 3.63-3.64 with the Table 3.2 numbers typed in again here;
complex harmonics c_n + i s_n (Eq. 3.75), so d/dtheta -> -i n and a co-rotating wave has Im(s) > 0.

Per harmonic (phi = delta phi_n, AGV gamma = delta gamma_n, uniform steady flow phi0):

    m s phi = (psi_i' + i n mu_r) phi - l_r - l_s + psi_gamma gamma + e s gamma,   m = mu + 2/n
    s l_r = a_r L_r' phi - (a_r - i n) l_r,    a_r = phi0 / (tau_f b_r),  L_r' = r (psi_i - psi)'
    s l_s = a_s L_s' phi - a_s l_s,            a_s = phi0 / (tau_f b_s),  L_s' = (1 - r)(psi_i - psi)'
    y = exp(n x_m) (phi - i n mu_a phi0 gamma),   e = i mu_a phi0 (1 + n mu_a / 2)
"""

import numpy as np

MU_R, MU_S, MU_I, MU_A = 0.6792, 0.3335, 0.0709, 0.2863
B_R, B_S, TAU_F, REACTION, X_M = 0.1184, 0.1079, 1.5, 0.75, -0.6
PSI = np.poly1d([-10.07, 9.4306, -1.1849])
PSI_I = np.poly1d([-15.5341, 24.1238, -15.0262, 4.6951])
DPSI_DGAMMA = np.poly1d([2.8880, -3.6550, 0.8251])


def _parts(phi0, n):
    P = np.poly1d
    loss_slope = (PSI_I - PSI).deriv()(phi0)
    a_r, a_s = phi0 / (TAU_F * B_R), phi0 / (TAU_F * B_S)
    lr, ls = REACTION * loss_slope, (1 - REACTION) * loss_slope
    m = MU_R + MU_S + MU_I + MU_A + 2.0 / n
    d0 = P([m, -PSI_I.deriv()(phi0) - 1j * n * MU_R])
    fr, fs = P([1.0, a_r - 1j * n]), P([1.0, a_s])
    lag = a_r * lr * fs + a_s * ls * fr
    return d0, fr, fs, lag


def uniform_eigenvalues(phi0, n=1):
    """The three eigenvalues of harmonic n (rotor frequencies), sorted by real part (last = least stable)."""
    d0, fr, fs, lag = _parts(phi0, n)
    roots = np.roots((d0 * fr * fs + lag).coeffs)
    return roots[np.argsort(roots.real)]


def uniform_g_nn_zeros(phi0, n=1):
    """Zeros of g_nn(s) (AGV harmonic n -> flow harmonic n at x_m), rotor frequencies."""
    d0, fr, fs, lag = _parts(phi0, n)
    e = 1j * MU_A * phi0 * (1.0 + 0.5 * n * MU_A)
    k = 1j * n * MU_A * phi0
    num = (np.poly1d([e, DPSI_DGAMMA(phi0)]) - k * d0) * fr * fs - k * lag
    return np.roots(num.coeffs)
