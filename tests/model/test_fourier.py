"""Fourier-coefficient algebra against analytic results (thesis §3.2, App. A, App. C.1)."""

import numpy as np
import pytest

from analysis import fourier


def test_appendix_a_worked_example_exact():
    # Eqs. A.13-A.15: f = 1 + 2cos + 4sin, g = -2 + 6cos - 8sin
    f = np.array([1.0, 2.0, 4.0])
    g = np.array([-2.0, 6.0, -8.0])
    expected_F = np.array([[1, 1, 2], [2, 1, 0], [4, 0, 1], [0, 1, -2], [0, 2, 1]], dtype=float)
    F = fourier.convolution_matrix(f)
    np.testing.assert_allclose(F, expected_F, atol=1e-14)
    np.testing.assert_allclose(F @ g, [-12, 2, -16, 22, 4], atol=1e-13)
    np.testing.assert_allclose(fourier.product(f, g), [-12, 2, -16, 22, 4], atol=1e-13)


@pytest.mark.parametrize("n_g,n_f,n_out", [(3, 5, 8), (7, 4, 4), (10, 10, 6)])
def test_convolution_matrix_matches_pointwise_product(n_g, n_f, n_out):
    rng = np.random.default_rng(n_g * 100 + n_f)
    g = rng.normal(size=2 * n_g + 1)
    f = rng.normal(size=2 * n_f + 1)
    theta = np.linspace(0, 2 * np.pi, 4001)
    p_full = fourier.convolution_matrix(g, n_in=n_f) @ f
    # full product reproduces the pointwise product everywhere
    np.testing.assert_allclose(
        fourier.synthesize(p_full, theta), fourier.synthesize(g, theta) * fourier.synthesize(f, theta), atol=1e-11
    )
    # truncated rows are the least-squares projection = first harmonics of the full product
    p_trunc = fourier.convolution_matrix(g, n_out=n_out, n_in=n_f) @ f
    np.testing.assert_allclose(p_trunc, fourier.pad(p_full, n_out), atol=1e-12)


def test_d_theta_is_the_derivative():
    rng = np.random.default_rng(1)
    f = rng.normal(size=11)
    theta = np.linspace(0, 2 * np.pi, 7, endpoint=False)
    h = 1e-6
    numeric = (fourier.synthesize(f, theta + h) - fourier.synthesize(f, theta - h)) / (2 * h)
    np.testing.assert_allclose(fourier.synthesize(fourier.d_theta(5) @ f, theta), numeric, atol=1e-6)
    # on complex harmonics D_theta is multiplication by -i n (errata 8)
    ch = fourier.to_complex_harmonics(f)
    np.testing.assert_allclose(fourier.to_complex_harmonics(fourier.d_theta(5) @ f)[1:], -1j * np.arange(1, 6) * ch[1:])


def test_analyze_inverts_synthesize():
    rng = np.random.default_rng(2)
    f = rng.normal(size=2 * 6 + 1)
    np.testing.assert_allclose(fourier.analyze(fourier.synthesize(f, fourier.grid(32)), 6), f, atol=1e-13)
    np.testing.assert_allclose(fourier.analysis_matrix(6, 32) @ fourier.synthesize(f, fourier.grid(32)), f, atol=1e-13)


def test_co_rotating_wave_has_positive_frequency():
    # a wave travelling with the rotor: phi = cos(n (theta - Omega t)); 16 sensors as on the rig
    n, omega_wave = 2, 0.4  # harmonic 2 rotating at 0.2 of rotor speed -> temporal frequency 0.4
    theta_s = np.deg2rad(np.arange(16) * 22.5 + 3.0)
    t = np.linspace(0, 200, 4001)
    v = np.cos(n * theta_s[None, :] - omega_wave * t[:, None])
    h = fourier.harmonics_from_sensors(v, theta_s, 3)[:, n]
    # the complex harmonic is exp(+i omega t): its phase advances
    np.testing.assert_allclose(h, np.exp(1j * omega_wave * t), atol=1e-12)
    spec = np.fft.fftshift(np.fft.fft(h))
    freqs = np.fft.fftshift(np.fft.fftfreq(t.size, d=t[1] - t[0])) * 2 * np.pi
    assert freqs[np.argmax(np.abs(spec))] > 0


def test_complex_transfer_matrix_c4_and_conjugate_relations_c6_c8():
    # a random real-coefficient system with harmonics 0..2 (5 real inputs/outputs)
    rng = np.random.default_rng(3)
    n, m = 6, 5
    A = rng.normal(size=(n, n)) - 3 * np.eye(n)
    B, C = rng.normal(size=(n, m)), rng.normal(size=(m, n))

    def G(w):
        return C @ np.linalg.solve(1j * w * np.eye(n) - A, B)

    w = 0.7
    Gp, Gm = G(w), G(-w)
    np.testing.assert_allclose(Gm, np.conj(Gp))  # real system: conjugate symmetry
    Cp = fourier.complex_transfer_matrix(Gp[:, :, None], [0, 1, 2], [0, 1, 2])[:, :, 0]
    Cm = fourier.complex_transfer_matrix(Gm[:, :, None], [0, 1, 2], [0, 1, 2])[:, :, 0]
    # C.4 entry by entry for p = q = 1 (indices c=1, s=2)
    gcc, gcs, gsc, gss = Gp[1, 1], Gp[1, 2], Gp[2, 1], Gp[2, 2]
    np.testing.assert_allclose(Cp[1, 1], 0.5 * ((gcc + gss) - 1j * (gcs - gsc)))
    # C.6: g_0u(-iw) = (g_0c* - i g_0s*)/2 ; C.7: g_y0(-iw) = g_c0* + i g_s0* ; C.8
    np.testing.assert_allclose(Cm[0, 1], 0.5 * (np.conj(Gp[0, 1]) - 1j * np.conj(Gp[0, 2])))
    np.testing.assert_allclose(Cm[1, 0], np.conj(Gp[1, 0]) + 1j * np.conj(Gp[2, 0]))
    np.testing.assert_allclose(Cm[1, 1], 0.5 * ((np.conj(gcc) + np.conj(gss)) - 1j * (np.conj(gcs) - np.conj(gsc))))
    # the complex TF is NOT conjugate symmetric in general
    assert abs(Cm[1, 1] - np.conj(Cp[1, 1])) > 1e-3
    # and it reproduces the response to a complex input: drive u_c = Re(U e^{iwt}) ... via T transform
    u = np.zeros(m, complex)
    u[1], u[2] = 0.5, -0.5j  # complex harmonic input U = u_c + i u_s = 1 (at this frequency), u-check = 0
    y = Gp @ u
    np.testing.assert_allclose(y[1] + 1j * y[2], Cp[1, 1])


def test_transforms_are_shared_read_only_and_handed_out_as_copies():
    """The real<->two-sided transforms are built once per harmonic count for the convolution matrices; the public
    ``real_to_complex_transform`` hands out a copy, so changing it cannot change a later F(g)."""
    g = np.array([1.0, 0.3, -0.2, 0.1, 0.05])
    before = fourier.convolution_matrix(g, n_in=3)
    R = fourier.real_to_complex_transform(3)
    R[:] = 0.0  # the caller's own array
    np.testing.assert_array_equal(fourier.convolution_matrix(g, n_in=3), before)
    # and F(g) f is still the product g(theta) f(theta) on a grid (the analytic definition, Eq. 3.3)
    f = np.array([0.5, -1.0, 0.25, 0.0, 0.3, 0.1, -0.2])
    theta = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    p = fourier.convolution_matrix(g, n_in=3) @ f
    np.testing.assert_allclose(
        fourier.synthesize(p, theta), fourier.synthesize(g, theta) * fourier.synthesize(f, theta)
    )
