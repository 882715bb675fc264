"""Uniform-flow model against closed forms (domain-notes: Moore-Greitzer eigenvalues; per-harmonic loss lags)."""

import numpy as np
import pytest

from analysis.model import Compressor, Distortion, linearize, solve_steady_state

COMP = Compressor.mit_three_stage()


def _match(expected, actual, atol):
    """Every expected root appears among `actual` (or its conjugate: real A has both)."""
    actual = np.concatenate([actual, np.conj(actual)])
    for r in np.atleast_1d(expected):
        assert np.min(np.abs(actual - r)) < atol, f"root {r} not found; nearest {actual[np.argmin(np.abs(actual - r))]}"


@pytest.mark.parametrize("phi0", [0.44, 0.50, 0.56])
def test_basic_model_uniform_eigenvalues_closed_form(phi0):
    op = solve_steady_state(COMP, Distortion.uniform(), phi0, model="basic", n_steady=8)
    lin = linearize(op, 6)
    mu = COMP.mu_r + COMP.mu_s + COMP.mu_i + COMP.mu_a
    slope = COMP.dpsi_dphi(phi0)
    n = np.arange(1, 7)
    expected = (slope + 1j * n * COMP.mu_r) / (mu + 2.0 / n)
    _match(expected, lin.eigenvalues(), 1e-10)
    # Table 3.2 values with zero slope: n = 1 frequency 0.6792 / 3.3699 = 0.2016 rotor frequencies
    assert abs(COMP.mu_r / (mu + 2.0) - 0.2016) < 1e-4  # printed to 4 decimals


def test_basic_uniform_surge_pair_closed_form():
    phi0 = 0.5
    op = solve_steady_state(COMP, Distortion.uniform(), phi0, model="basic", n_steady=4)
    lin = linearize(op, 2)
    # zeroth harmonic + plenum: l_t dphi/dt = psi' phi - p ; dp/dt = (phi - p/(k_t phi0)) / (4 B^2 l_t)
    k_t = 2 * COMP.psi(phi0) / phi0**2
    a = 1 / (4 * COMP.b_G**2 * COMP.l_t)
    M = np.array([[COMP.dpsi_dphi(phi0) / COMP.l_t, -1 / COMP.l_t], [a, -a / (k_t * phi0)]])
    _match(np.linalg.eigvals(M), lin.eigenvalues(), 1e-10)


@pytest.mark.parametrize("phi0", [0.46, 0.52])
def test_xhg_uniform_eigenvalues_match_per_harmonic_characteristic_equation(phi0):
    op = solve_steady_state(COMP, Distortion.uniform(), phi0, model="xhg", n_steady=8)
    lin = linearize(op, 5)
    mu = COMP.mu_r + COMP.mu_s + COMP.mu_i + COMP.mu_a
    r = COMP.reaction
    ar = phi0 * r * COMP.loss_slope(phi0) / (COMP.tau_f * COMP.b_r)
    cr = phi0 / (COMP.tau_f * COMP.b_r)
    as_ = phi0 * (1 - r) * COMP.loss_slope(phi0) / (COMP.tau_f * COMP.b_s)
    cs = phi0 / (COMP.tau_f * COMP.b_s)
    for n in range(1, 6):
        # (mu + 2/n) s - (psi_i' + i n mu_r) + ar/(s + cr - i n) + as/(s + cs) = 0   (rotor-frame lag)
        k = mu + 2.0 / n
        b = COMP.dpsi_i_dphi(phi0) + 1j * n * COMP.mu_r
        p1 = np.poly1d([1.0, cr - 1j * n])
        p2 = np.poly1d([1.0, cs])
        poly = (np.poly1d([k, -b]) * p1 * p2) + ar * p2 + as_ * p1
        _match(poly.roots, lin.eigenvalues(), 1e-9)


@pytest.mark.parametrize("model", ["basic", "xhg"])
def test_uniform_transfer_function_g_nn_closed_form(model):
    phi0 = 0.5
    op = solve_steady_state(COMP, Distortion.uniform(), phi0, model=model, n_steady=8)
    lin = linearize(op, 4)
    omega = np.array([-1.3, -0.4, 0.1, 0.35, 0.9, 2.5])
    s = 1j * omega
    g = lin.transfer_function(omega, outputs=(1, 2, 3), inputs=(1, 2, 3))
    mu = COMP.mu_r + COMP.mu_s + COMP.mu_i + COMP.mu_a
    ma = COMP.mu_a
    for i, n in enumerate((1, 2, 3)):
        slope = COMP.dpsi_dphi(phi0) if model == "basic" else COMP.dpsi_i_dphi(phi0)
        den = (mu + 2.0 / n) * s - slope - 1j * n * COMP.mu_r
        if model == "xhg":
            r = COMP.reaction
            den = den + (phi0 * r * COMP.loss_slope(phi0) / (COMP.tau_f * COMP.b_r)) / (
                s + phi0 / (COMP.tau_f * COMP.b_r) - 1j * n
            )
            den = den + (phi0 * (1 - r) * COMP.loss_slope(phi0) / (COMP.tau_f * COMP.b_s)) / (
                s + phi0 / (COMP.tau_f * COMP.b_s)
            )
        num = COMP.dpsi_dgamma(phi0) + 1j * ma * phi0 * (1 + n * ma / 2) * s
        expected = np.exp(n * COMP.x_m) * (num / den - 1j * n * ma * phi0)
        np.testing.assert_allclose(g[i, i], expected, rtol=1e-9)
        # uniform flow: no coupling between harmonics
        off = [j for j in range(3) if j != i]
        assert np.max(np.abs(g[i, off])) < 1e-12


def test_co_rotating_resonance_at_positive_frequency():
    # lightly damped uniform flow (basic model just right of the peak of psi): the first mode is a
    # co-rotating wave, so g_11 resonates at +omega_1 and not at -omega_1
    op = solve_steady_state(COMP, Distortion.uniform(), 0.470, model="basic", n_steady=4)
    lin = linearize(op, 3)
    first = [m for m in lin.modes() if m.number == 1][0]
    assert first.frequency > 0 and -0.02 < first.growth_rate < 0
    g11 = lin.transfer_function([first.frequency, -first.frequency], outputs=(1,), inputs=(1,))[0, 0]
    assert abs(g11[0]) > 10 * abs(g11[1])


def test_uniform_steady_state_is_the_axisymmetric_characteristic():
    for model in ("basic", "xhg"):
        op = solve_steady_state(COMP, Distortion.uniform(), 0.48, model=model, n_steady=6)
        np.testing.assert_allclose(op.phi, [0.48] + [0] * 12, atol=1e-13)
        assert abs(op.plenum_pressure - COMP.psi(0.48)) < 1e-12
        assert abs(op.throttle_constant - 2 * COMP.psi(0.48) / 0.48**2) < 1e-10


def test_process_noise_response_closed_form_uniform_basic():
    # uniform basic model, harmonic n >= 1 driven by far-upstream total pressure p_t1 (coefficient c_n):
    # (mu + 2/n) s phi_n = (psi' + i n mu_r) phi_n + p_t1,n  ->  y_n = e^{n x_m} phi_n  (complex c + i s)
    phi0 = 0.5
    op = solve_steady_state(COMP, Distortion.uniform(), phi0, model="basic", n_steady=6)
    lin = linearize(op, 3)
    omega = np.array([-0.7, 0.05, 0.3, 1.2])
    H = lin.process_noise_response(omega, outputs=(1, 2))
    mu = COMP.mu_r + COMP.mu_s + COMP.mu_i + COMP.mu_a
    for a, n in enumerate((1, 2)):
        den = (mu + 2.0 / n) * 1j * omega - COMP.dpsi_dphi(phi0) - 1j * n * COMP.mu_r
        # a real cosine input c_n drives the complex harmonic c + i s with unit weight (u = c)
        np.testing.assert_allclose(H[a, 2 * n - 1], np.exp(n * COMP.x_m) / den, rtol=1e-9)
        # the sine coefficient s_n enters as u = i s
        np.testing.assert_allclose(H[a, 2 * n], 1j * np.exp(n * COMP.x_m) / den, rtol=1e-9)
    # throttle-exit noise does not reach harmonics n >= 1 in uniform flow
    assert np.max(np.abs(H[:, -1])) < 1e-12


def test_zeros_of_g11_are_where_the_transfer_function_vanishes():
    op = solve_steady_state(COMP, Distortion.square(1.9, 120, 180), 0.5, n_steady=16)
    lin = linearize(op, 8)
    z = lin.zeros(1)
    A, b, c, d = lin.complex_siso(1, 1)
    near = z[np.argsort(np.abs(z - 1j))][:3]  # zeros near 1 omega_r
    for zk in near:
        g = c @ np.linalg.solve(zk * np.eye(A.shape[0]) - A, b) + d
        assert abs(g) < 1e-6 * (abs(d) + 1)


def test_mode_eigenvector_matches_its_eigenvalue():
    op = solve_steady_state(COMP, Distortion.square(3.0, 240, 180), 0.6, n_steady=16)
    lin = linearize(op, 8)
    for m in lin.modes():
        v = m.eigenvector
        assert np.linalg.norm(lin.A @ v - m.eigenvalue * v) < 1e-8 * max(1.0, abs(m.eigenvalue))
