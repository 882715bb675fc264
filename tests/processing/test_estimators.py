"""Estimators of the processing stage on signals with known answers."""

import numpy as np
import pytest
from scipy import signal

from analysis import fourier
from analysis.processing import ProcessingError
from analysis.processing import calibration as cal
from analysis.processing import harmonics as hm
from analysis.processing import spectra as sp
from analysis.processing import transfer as tf

ANGLES = np.arange(16) * 22.5


def travelling_wave(n, speed, amp=0.1, tau=None, angles=ANGLES):
    """cos(n theta - n*speed*tau): speed > 0 travels with the rotor."""
    tau = np.linspace(0, 40, 2001) if tau is None else tau
    th = np.deg2rad(angles)
    return tau, amp * np.cos(n * th[None, :] - n * speed * tau[:, None])


# ---------------------------------------------------------------- harmonics
def test_corotating_wave_is_positive_frequency():
    tau, v = travelling_wave(1, 0.4)
    h = hm.sensor_harmonics(v, ANGLES, 3)
    assert h.shape == (tau.size, 4)
    np.testing.assert_allclose(h[:, 1], 0.1 * np.exp(1j * 0.4 * tau), atol=1e-12)
    np.testing.assert_allclose(h[:, [0, 2, 3]], 0, atol=1e-12)
    assert hm.phase_speed(h[:, 1], tau, 1) == pytest.approx(0.4, rel=1e-9)


@pytest.mark.parametrize("n,speed", [(1, -0.3), (2, 0.19), (3, 0.5)])
def test_phase_speed_direction_and_harmonic(n, speed):
    tau, v = travelling_wave(n, speed)
    h = hm.sensor_harmonics(v, ANGLES, 3)
    assert hm.phase_speed(h[:, n], tau, n, window=(5, 30)) == pytest.approx(speed, rel=1e-9)


def test_matches_dft_and_dead_wire_excluded():
    rng = np.random.default_rng(0)
    coef = rng.normal(size=7)
    th = np.deg2rad(ANGLES)
    M = fourier.synthesis_matrix(3, th)
    v = M @ coef
    h = hm.sensor_harmonics(v, ANGLES, 3)
    dft = 2 / 16 * np.sum(v * np.exp(1j * np.outer(np.arange(4), th)), axis=1)
    dft[0] /= 2
    np.testing.assert_allclose(h, dft, atol=1e-12)
    valid = np.ones(16, bool)
    valid[5] = False
    v_dead = v.copy()
    v_dead[5] = 0.0  # dead wire reads nonsense; excluded -> exact
    np.testing.assert_allclose(hm.sensor_harmonics(v_dead, ANGLES, 3, valid=valid), h, atol=1e-12)
    np.testing.assert_allclose(fourier.synthesize(fourier.from_complex_harmonics(h), th), v, atol=1e-12)


def test_too_few_sensors_raises():
    with pytest.raises(ProcessingError, match="need at least 7 working sensors, found 6"):
        hm.sensor_harmonics(np.zeros(16), ANGLES, 3, valid=np.arange(16) < 6)


def test_scaling_to_compressor_face():
    h = np.ones((3, 4), complex)
    out = hm.scale_to_compressor_face(h, -0.6)
    np.testing.assert_allclose(out[0], np.exp(0.6 * np.arange(4)))


def test_std_by_sign_and_envelope():
    x = np.array([[1.0, -2.0], [-1.0, 2.0], [3.0, -2.0]])
    sp_, sn = hm.perturbation_std_by_sign(x)
    np.testing.assert_allclose(sp_, [np.sqrt(5), 2.0])
    np.testing.assert_allclose(sn, [1.0, 2.0])
    # mode with only harmonic 1 cosine: envelope |cos theta|
    v = np.zeros(7, complex)
    v[1] = 1.0
    waves, env = hm.wave_envelope(v, ANGLES, 5)
    np.testing.assert_allclose(env, np.abs(np.cos(np.deg2rad(ANGLES))), atol=1e-12)
    assert waves.shape == (5, 16)


# ---------------------------------------------------------------- spectra
def test_welch_matches_scipy_and_parseval():
    rng = np.random.default_rng(1)
    fs = 500.0
    t = np.arange(30000) / fs
    x = 0.3 * np.exp(2j * np.pi * 16 * t) + (rng.normal(size=t.size) + 1j * rng.normal(size=t.size)) * 0.05
    s = sp.welch_two_sided(x, fs, nperseg=500)
    f_ref, p_ref = signal.welch(x, fs, "hann", 500, return_onesided=False, scaling="density")
    np.testing.assert_allclose(s.frequency, np.fft.fftshift(f_ref))
    np.testing.assert_allclose(s.psd, np.fft.fftshift(p_ref), rtol=1e-10)
    # Parseval: integral of the density = mean |x - mean|^2
    assert np.sum(s.psd) * s.df == pytest.approx(np.mean(np.abs(x - x.mean()) ** 2), rel=0.02)
    # tone lands at +16 Hz (co-rotating) with its power 0.09
    band = np.abs(s.frequency - 16) < 3
    assert np.sum(s.psd[band]) * s.df == pytest.approx(0.09 + 2 * 0.05**2 * 6 / 500, rel=0.01)
    assert s.frequency[np.argmax(s.psd)] == pytest.approx(16, abs=1)


def test_welch_rotor_units_and_nan_segments():
    fs, frot = 500.0, 40.0
    t = np.arange(20000) / fs
    x = np.exp(-2j * np.pi * 0.44 * frot * t)  # counter-rotating
    x[5000:5100] = np.nan
    s = sp.welch_two_sided(x, fs, nperseg=1000, f_rotor_hz=frot)
    assert s.n_dropped >= 1 and s.n_segments > 30
    assert s.frequency[np.argmax(s.psd)] == pytest.approx(-0.44, abs=0.02)
    assert np.sum(s.psd) * s.df == pytest.approx(1.0, rel=1e-3)


def test_snr_and_model_psd():
    rng = np.random.default_rng(2)
    fs = 500.0
    n = 200000
    noise = (rng.normal(size=n) + 1j * rng.normal(size=n)) / np.sqrt(2)
    t = np.arange(n) / fs
    x = noise + 1.0 * np.exp(2j * np.pi * 15 * t)  # tone power 1, noise power 1 over +-250 Hz
    s = sp.welch_two_sided(x, fs, nperseg=1000, f_rotor_hz=40.0)
    # in band +-1.5 rotor freq = +-60 Hz the white noise power is 120/500 = 0.24
    assert sp.snr(s, exclude=())[()] == pytest.approx(1 / 0.24, rel=0.1)
    h = np.ones((2, 3, 5))
    np.testing.assert_allclose(sp.model_psd(h, 2.0), 6.0)


# ---------------------------------------------------------------- correlator
def first_order_response(fs, f0, n, tau_s=0.02, amp=1.0, complex_input=True, noise=0.0, seed=0):
    """u = amp e^{i 2 pi f0 t} (or cos) through G(s) = 1/(1 + s tau) in steady state, plus noise."""
    t = np.arange(n) / fs
    w = 2 * np.pi * f0
    g = 1 / (1 + 1j * w * tau_s)
    if complex_input:
        u = amp * np.exp(1j * w * t)
        y = g * u
    else:
        u = amp * np.cos(w * t)
        y = amp * np.abs(g) * np.cos(w * t + np.angle(g))
    rng = np.random.default_rng(seed)
    y = y + noise * (rng.normal(size=n) + 1j * rng.normal(size=n)) / np.sqrt(2)
    return t, u, y, g


def test_correlator_first_order_whole_periods():
    fs, f0 = 500.0, 7.3
    t, u, y, g = first_order_response(fs, f0, 5000, complex_input=False)
    win = tf.whole_period_window(5000, fs, f0, settle_s=1.0)
    assert win.n_periods == int(np.floor(9 * f0)) and win.note
    G = tf.correlate(y, fs, f0, win) / tf.correlate(u, fs, f0, win)
    assert abs(G - g) < 2e-3 * abs(g)
    # magnitude and phase (Eqs. C.11, C.12)
    X = tf.correlate(y, fs, f0, win)
    pr, pi = X.real, -X.imag
    assert 2 * np.hypot(pr, pi) == pytest.approx(abs(g), rel=2e-3)


def test_non_integer_periods_rejected_or_trimmed():
    fs, f0 = 500.0, 1.025  # 10 s -> 10.25 periods
    n = 5000
    with pytest.raises(ProcessingError, match="10.25.. periods|10.2500 periods"):
        tf.whole_period_window(n, fs, f0, mode="strict")
    t = np.arange(n) / fs
    y = np.cos(2 * np.pi * f0 * t + np.pi / 4)
    bad = tf.CorrelationWindow(0, n, 10, 10.25, 0.0)  # naive: integrate over 10.25 periods
    naive = 2 * abs(tf.correlate(y, fs, f0, bad))
    win = tf.whole_period_window(n, fs, f0, mode="trim")
    assert win.n_periods == 10 and "trimmed" in win.note
    trimmed = 2 * abs(tf.correlate(y, fs, f0, win))
    assert abs(trimmed - 1) < 1e-3
    assert abs(naive - 1) > 5e-3
    assert tf.whole_period_window(n, fs, 1.0, mode="strict").note == ""


def test_empty_segment_and_nan_in_window():
    with pytest.raises(ProcessingError, match="empty excitation segment"):
        tf.whole_period_window(100, 500.0, 5.0, settle_s=1.0)
    x = np.ones(1000)
    x[300] = np.nan
    with pytest.raises(ProcessingError, match="non-finite"):
        tf.correlate(x, 500.0, 5.0, tf.whole_period_window(1000, 500.0, 5.0))


def test_std_of_correlator_matches_scatter():
    fs, f0, n = 500.0, 12.0, 5000
    errs, stds = [], []
    for seed in range(60):
        t, u, y, g = first_order_response(fs, f0, n, noise=0.5, seed=seed)
        rc = tf.correlate_run("r", u[None], y[None], fs, f0, 40.0)
        frd = tf.assemble_frequency_response([rc], n_in=1)
        k = np.argmin(np.abs(frd.frequency - f0 / 40))
        errs.append(frd.response[0, 0, k] - g)
        stds.append(frd.std[0, 0, k])
    rms = np.sqrt(np.mean(np.abs(errs) ** 2))
    assert np.mean(stds) == pytest.approx(rms, rel=0.25)


def test_assemble_co_and_counter_rotating():
    """Complex TFs at +-w from co- and counter-rotating excitation of a 2-harmonic real system."""
    fs, f0, n = 500.0, 10.0, 5000
    t = np.arange(n) / fs
    w = 2 * np.pi * f0
    g_plus, g_minus, h_conj = 0.5 - 0.2j, 0.1 + 0.3j, 0.05j
    runs = []
    for sign in (+1, -1):
        u1 = np.exp(sign * 1j * w * t)
        g = g_plus if sign > 0 else g_minus
        y1 = g * u1 + h_conj * np.conj(u1)  # conjugate channel puts output at the opposite sign
        u = np.vstack([np.zeros(n), u1])
        y = np.vstack([np.zeros(n), y1])
        runs.append(tf.correlate_run(f"run{sign}", u, y, fs, f0, 40.0))
    frd = tf.assemble_frequency_response(runs, n_in=2)
    np.testing.assert_allclose(frd.frequency, [-0.25, 0.25])
    np.testing.assert_allclose(frd.response[1, 1], [g_minus, g_plus], atol=1e-9)
    np.testing.assert_allclose(frd.conjugate[1, 1], [h_conj, h_conj], atol=1e-9)


def simulate_proportional_loop(n=2**17, k=1.5, seed=3, noise=0.5):
    """Discrete plant y = a y[-1] + b u[-1] + v; u = r - k y (proportional feedback), white r and v."""
    from scipy.signal import lfilter

    rng = np.random.default_rng(seed)
    r = rng.normal(size=n)
    v = rng.normal(size=n) * noise
    a, b = 0.9, 0.5
    # closed loop: y[i] = (a - b k) y[i-1] + b r[i-1] + v[i]
    x = np.concatenate([[0.0], b * r[:-1]]) + v
    y = lfilter([1.0], [1.0, -(a - b * k)], x)
    u = r - k * y
    return r, u, y, a, b


def test_indirect_unbiased_where_direct_biased():
    r, u, y, a, b = simulate_proportional_loop()
    fs = 1.0
    f, Gd = tf.frf_direct(u, y, fs, 256)
    _, Gi = tf.frf_indirect(r, u, y, fs, 256)
    z = np.exp(2j * np.pi * f)
    G = b / (z - a)
    band = np.abs(f) < 0.2
    err_d = np.median(np.abs(Gd[band] - G[band]) / np.abs(G[band]))
    err_i = np.median(np.abs(Gi[band] - G[band]) / np.abs(G[band]))
    assert err_i < 0.1 and err_d > 0.5


# ---------------------------------------------------------------- calibration
def test_kings_law_recovers_coefficients():
    U = np.linspace(6, 60, 24)
    A, B, n = 2.1, 0.9, 0.43
    E = np.sqrt(A + B * U**n)
    fit = cal.fit_kings_law(E, U)
    assert fit.ok
    assert (fit.A, fit.B, fit.n) == pytest.approx((A, B, n), rel=1e-5)
    assert fit.max_error < 1e-6
    assert np.isfinite(fit.linear_A)
    np.testing.assert_allclose(cal.kings_velocity(E, fit.A, fit.B, fit.n), U, rtol=1e-6)


def test_dead_wire_is_bad():
    fit = cal.fit_kings_law(np.full(24, 0.01), np.linspace(6, 60, 24), wire=3)
    assert not fit.ok and "dead" in fit.reason


def test_screen_rotation_alignment_synthetic_profile():
    """The §2.4.1 procedure gives 8 points per wire per flow and recovers the profile at each wire."""

    def profile(rel_deg, flow):  # velocity pattern fixed to the screen (m/s)
        return flow * (30 - 15 * np.tanh((np.cos(np.deg2rad(rel_deg - 180)) - 0.5) * 5))

    wires = np.arange(16) * 22.5
    probes = wires[::2] + 5.0
    pitot, hot = [], []
    kings = [(2.0 + 0.01 * w, 0.8, 0.45) for w in range(16)]
    for fp, flow in enumerate([0.2, 0.6, 1.0]):
        for kind, a in cal.thesis_calibration_schedule():
            if kind == "pitot":
                pitot += [cal.PitotReading(fp, a, p, profile(p - a, flow)) for p in probes]
            else:
                for w, th in enumerate(wires):
                    A, B, n = kings[w]
                    E = np.sqrt(A + B * profile(th - a, flow) ** n)
                    hot.append(cal.HotwireReading(fp, a, w, th, E))
    pairs = cal.align_screen_rotation(pitot, hot)
    counts = np.bincount([h.wire for h, p in pairs], minlength=16)
    assert np.all(counts == 24)
    fits = cal.calibrate_wires(pairs, 16)
    for w, f in enumerate(fits):
        assert f.ok and f.n == pytest.approx(kings[w][2], rel=1e-4)


def test_gap_in_ring_does_not_leak_higher_harmonics():
    """Five wires excluded: harmonics 4..5 present in the flow must not leak into 0..3."""
    rng = np.random.default_rng(5)
    coef = rng.normal(size=11)  # harmonics 0..5
    v = fourier.synthesis_matrix(5, np.deg2rad(ANGLES)) @ coef
    valid = np.ones(16, bool)
    valid[6:11] = False
    full = hm.sensor_harmonics(v, ANGLES, 3)
    gap = hm.sensor_harmonics(v, ANGLES, 3, valid=valid, n_fit=5)
    naive = hm.sensor_harmonics(v, ANGLES, 3, valid=valid)
    np.testing.assert_allclose(gap, full, atol=1e-9)
    assert np.max(np.abs(naive - full)) > 1e-2
    assert hm.fit_condition(ANGLES, 3) == pytest.approx(1.0)
    assert hm.fit_condition(ANGLES, 3, valid) > 10


def test_tangential_velocity_of_potential_harmonic():
    """u = cos(2 theta) (irrotational part) -> v = -sin(2 theta); duplicated angles do not alias."""
    from analysis.processing.steady import tangential_velocity

    th = np.tile(5.0 + 45.0 * np.arange(8), 4)
    u = np.cos(2 * np.deg2rad(th)) + 0.3 * np.sin(np.deg2rad(th))
    v = tangential_velocity(th, u, np.zeros_like(u))
    np.testing.assert_allclose(v, -np.sin(2 * np.deg2rad(th)) + 0.3 * np.cos(np.deg2rad(th)), atol=1e-9)


@pytest.mark.parametrize("q", [0, 1, 2, 3])
@pytest.mark.parametrize("direction", [+1, -1])
def test_wave_phasor_is_the_travelling_wave_at_the_vanes(q, direction):
    """fourier.wave_phasor through the synthesis matrix: Re(P(theta) e^{i w t}) = cos(q theta - direction w t)."""
    th = np.deg2rad(15.0 + 30.0 * np.arange(12))
    P = fourier.synthesis_matrix(3, th) @ fourier.wave_phasor(3, q, direction)
    wt = np.linspace(0.0, 2 * np.pi, 7)
    expected = np.cos(q * th[None, :] - direction * wt[:, None])
    got = 2 * np.real(P[None, :] * np.exp(1j * wt[:, None]))
    np.testing.assert_allclose(got, expected, atol=1e-12)
