"""The one Welch estimator (analysis.processing.spectra.segment_spectra) against analytic cases.

* complex white noise of variance s^2 sampled at fs has the two-sided density s^2 / fs per Hz (flat);
* a complex exponential A exp(2 pi i f0 t) on a DFT bin: the density integrates to |A|^2 (Parseval), and at
  exactly f0 every segment's windowed DFT is A (sum w) e^{i phase}, so S(f0) = |A|^2 (sum w)^2 / (fs sum w^2);
* y = h x: S_xy / S_xx = h at every frequency.
The PSD, the cross-spectral matrix and H1 estimators are built on it, so they agree with each other and these.
"""

import numpy as np
import pytest

from analysis.processing import spectra as sp
from analysis.processing import transfer as tf

FS = 500.0


def _white(n, var, seed=0, channels=1):
    rng = np.random.default_rng(seed)
    return np.sqrt(var / 2) * (rng.standard_normal((channels, n)) + 1j * rng.standard_normal((channels, n)))


def test_white_noise_density_level():
    var = 2.5
    x = _white(2**18, var)[0]
    s = sp.welch_two_sided(x, FS, nperseg=512)
    # ~1000 half-overlapping segments x 512 bins: the bin-average is within ~0.1 % of the level
    assert np.mean(s.psd) == pytest.approx(var / FS, rel=0.01)
    # each bin scatters like chi^2 with ~2 * 1000 * (Hann overlap efficiency) dof: a few percent
    assert np.std(s.psd / (var / FS)) < 0.06
    # Parseval: the density integrates to the mean square of the record (detrended segments)
    assert np.sum(s.psd) * s.df == pytest.approx(np.mean(np.abs(x) ** 2), rel=0.01)
    # in rotor frequencies the density is per rotor frequency: level s^2 / fs * f_rotor
    s_r = sp.welch_two_sided(x, FS, nperseg=512, f_rotor_hz=40.0)
    assert np.mean(s_r.psd) == pytest.approx(var / FS * 40.0, rel=0.01)


def test_sinusoid_power_and_peak_density():
    nps = 500
    f0 = 37 * FS / nps  # on a bin
    amp = 0.7 - 0.4j
    t = np.arange(20 * nps) / FS
    x = amp * np.exp(2j * np.pi * f0 * t)
    s = sp.welch_two_sided(x, FS, nperseg=nps)
    assert np.sum(s.psd) * s.df == pytest.approx(abs(amp) ** 2, rel=1e-12)
    win = np.hanning(nps + 1)[:-1]
    peak = abs(amp) ** 2 * np.sum(win) ** 2 / (FS * np.sum(win**2))
    assert s.psd[np.argmin(np.abs(s.frequency - f0))] == pytest.approx(peak, rel=1e-12)
    # the cross-spectral matrix at exactly f0 of [x, 2x]: the same density, times [[1, 2], [2, 4]]
    S = tf.cross_spectral_matrix(np.stack([x, 2 * x]), FS, f0, nps)
    assert np.allclose(S, peak * np.array([[1, 2], [2, 4]]), rtol=1e-12, atol=0)
    # and at the opposite frequency there is nothing but the window's far sidelobes (Hann: exact zeros on bins)
    assert np.max(np.abs(tf.cross_spectral_matrix(np.stack([x]), FS, -f0, nps))) < 1e-20 * peak


def test_cross_spectrum_of_a_static_gain():
    h = 1.5 * np.exp(0.7j)
    x = _white(2**14, 1.0, seed=3)[0]
    f, H = tf.frf_direct(x, h * x, FS, 256)
    assert np.allclose(H, h, rtol=1e-12)
    assert f[0] == pytest.approx(-FS / 2) and np.all(np.diff(f) > 0)
    X, Y = sp.segment_spectra(x, FS, 256), sp.segment_spectra(h * x, FS, 256)
    assert np.allclose(X.cross(Y), h * X.cross(), rtol=1e-12)
    # matrix convention S_ij = E[X_i conj(X_j)] = S_{x_j x_i}
    M = sp.segment_spectra(np.stack([x, h * x]), FS, 256).matrix()
    assert np.allclose(M[1, 0], X.cross(Y), rtol=1e-12) and np.allclose(M[0, 1], np.conj(X.cross(Y)), rtol=1e-12)


def test_segmentation_errors_and_counts():
    x = np.ones(1000)
    assert sp.segment_count(1000, 256) == 1 + (1000 - 256) // 128
    with pytest.raises(sp.ProcessingError, match="exceeds the signal length"):
        sp.segment_spectra(x, FS, 2048)
    with pytest.raises(sp.ProcessingError, match="noverlap must be in"):
        sp.segment_spectra(x, FS, 256, 256)
    y = x.copy()
    y[:] = np.nan
    with pytest.raises(sp.ProcessingError, match="no finite segment"):
        sp.segment_spectra(y, FS, 256, drop_nonfinite=True)
