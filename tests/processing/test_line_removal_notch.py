"""The Eq. C.13 noise PSD of a sine-correlated run is read from the residual after the lines are fitted out; the fit
takes the noise's own component along each line with it, a notch at +-f0 (``transfer.line_removal_fraction``).

References: the closed form of the notch at f0 for a periodic Hann window (``(sum w)^2 / (N sum w^2) = L / (1.5 N)``),
and the known PSD of white noise (``E|n|^2 / fs``, two-sided) that the corrected estimate must average to.
"""

import numpy as np
import pytest

from analysis.processing.transfer import correlate_run, line_removal_fraction


def test_notch_at_the_line_closed_form():
    fs, L, N = 500.0, 512, 5000
    f0 = 37 * fs / L  # on the segment's bin grid: W(2 f0) of the periodic Hann window is zero exactly
    rho = line_removal_fraction([f0, -f0, f0 + 3 * fs / L], f0, fs, L, N)
    assert rho[0] == pytest.approx(L / (1.5 * N), rel=1e-12)
    assert rho[1] == pytest.approx(L / (1.5 * N), rel=1e-12)
    assert rho[2] == pytest.approx(0.0, abs=1e-12)  # three bins off: outside the Hann main lobe (zeros at >= 2 bins)


@pytest.mark.parametrize("f0", [14.0, 120.0])
def test_noise_psd_at_the_line_is_unbiased_for_white_noise(f0):
    """400 records of 5,000 samples at 500 Hz: a complex line plus complex white noise of known PSD. The uncorrected
    residual PSD averages to 1 - 512 / 7500 = 0.932 of it; the corrected one to 1 within 4 standard errors."""
    fs, N, sigma = 500.0, 5000, 0.1
    rng = np.random.default_rng(7)
    t = np.arange(N) / fs
    u = np.exp(2j * np.pi * f0 * t)[None, :]
    est = []
    for _ in range(400):
        n = sigma * (rng.standard_normal((1, N)) + 1j * rng.standard_normal((1, N))) / np.sqrt(2)
        rc = correlate_run("mc", u, 0.5 * u + n, fs, f0, 40.0)
        est.append(rc.noise_plus[0])
    ratio = np.array(est) / (sigma**2 / fs)
    assert abs(ratio.mean() - 1.0) < 4 * ratio.std() / np.sqrt(ratio.size), ratio.mean()
