"""noise_floor's running median without scipy.ndimage (slice P3 of issue 11): the same array as scipy's
median_filter (the reference implementation) bit for bit, and importing it for a batch job is not needed."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from scipy.ndimage import median_filter

from analysis.processing import spectra
from analysis.processing.spectra import Spectrum


@pytest.mark.parametrize("shape, nbin", [((4, 1025), 21), ((2049,), 3), ((3, 7), 5), ((4, 5), 9), ((2, 3, 64), 11)])
def test_running_median_is_scipys_median_filter(shape, nbin):
    rng = np.random.default_rng(nbin)
    x = rng.lognormal(-8.0, 2.0, shape)
    x.reshape(-1)[::17] = x.reshape(-1)[1]  # ties
    ref = median_filter(x, size=[1] * (x.ndim - 1) + [nbin], mode="nearest")
    got = spectra._running_median(x, nbin)
    assert got.dtype == ref.dtype and got.shape == ref.shape
    assert got.tobytes() == ref.tobytes()


def test_noise_floor_of_a_spectrum_and_with_nan():
    f = np.linspace(-2.0, 2.0, 401)
    psd = np.exp(-((f[None, :] - np.arange(4)[:, None] * 0.3) ** 2)) + 1e-3
    s = Spectrum(f, psd, 10)
    nbin = max(3, int(round(0.25 / s.df)) | 1)
    ref = median_filter(psd, size=[1, nbin], mode="nearest")
    assert spectra.noise_floor(s).tobytes() == ref.tobytes()
    psd_nan = psd.copy()
    psd_nan[1, 50] = np.nan
    s_nan = Spectrum(f, psd_nan, 10)
    np.testing.assert_array_equal(spectra.noise_floor(s_nan), median_filter(psd_nan, size=[1, nbin], mode="nearest"))


def test_snr_leaves_scipy_ndimage_out():
    code = (
        "import sys, numpy as np\n"
        "from analysis.processing.spectra import Spectrum, snr\n"
        "f = np.linspace(-2, 2, 401)\n"
        "snr(Spectrum(f, np.ones((4, 401)) + np.exp(-(f - 0.5) ** 2 * 400), 10))\n"
        "print('scipy.ndimage' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
