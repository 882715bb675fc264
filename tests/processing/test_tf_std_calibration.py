"""``analysis.processing.recovery.std_calibration``: the reported STDs of transfer-function points against their errors.

Reference: for complex circular Gaussian errors with ``E|e|^2 = sigma^2``, ``|e|^2 / sigma^2`` is exponential with
mean 1 and ``P(|e| > k sigma) = exp(-k^2)``; STDs reported ``c`` times too small scale the mean by ``c^2``.
"""

import numpy as np
import pytest

from analysis.processing.recovery import std_calibration


def _z(n, sigma_true, sigma_reported, seed):
    rng = np.random.default_rng(seed)
    e = sigma_true * (rng.standard_normal(n) + 1j * rng.standard_normal(n)) / np.sqrt(2)
    return np.abs(e) / sigma_reported


@pytest.mark.parametrize("k", [1.0, 2.5])
def test_right_stds_give_mean_one_and_the_gaussian_tail(k):
    n = 200_000
    c = std_calibration(_z(n, 0.3, 0.3, seed=1), k)
    assert c["n"] == n
    assert c["mean_z2"] == pytest.approx(1.0, abs=4 / np.sqrt(n))  # Exp(1): variance 1
    tail = np.exp(-(k**2))
    assert c["fraction_beyond_gaussian"] == pytest.approx(tail, rel=1e-15)
    assert c["fraction_beyond"] == pytest.approx(tail, abs=4 * np.sqrt(tail * (1 - tail) / n))


def test_optimistic_stds_scale_the_mean():
    # errors 1.2 times the reported STD: mean 1.44, tail exp(-(2.5/1.2)^2)
    n = 200_000
    c = std_calibration(_z(n, 1.2, 1.0, seed=2), 2.5)
    assert c["mean_z2"] == pytest.approx(1.44, abs=4 * 1.44 / np.sqrt(n))
    tail = np.exp(-((2.5 / 1.2) ** 2))
    assert c["fraction_beyond"] == pytest.approx(tail, abs=4 * np.sqrt(tail / n))


def test_no_points():
    c = std_calibration([], 2.5)
    assert c["n"] == 0 and np.isnan(c["mean_z2"]) and np.isnan(c["fraction_beyond"])


def test_bands_of_absolute_frequency():
    from analysis.processing.recovery import _calibration_by_band

    pts = [{"frequency": f, "z": z} for f, z in [(0.2, 1.0), (-0.5, 2.0), (0.7, 2.0), (1.5, 3.0), (-2.5, 0.0)]]
    bands = _calibration_by_band(pts, 2.5, (0.5, 1.0, 2.0))
    assert list(bands) == ["0-0.5", "0.5-1", "1-2", ">2"]
    assert [b["n"] for b in bands.values()] == [1, 2, 1, 1]  # |-0.5| = 0.5 opens the second band
    assert [b["mean_z2"] for b in bands.values()] == [1.0, 4.0, 9.0, 0.0]
    assert [b["fraction_beyond"] for b in bands.values()] == [0.0, 0.0, 1.0, 0.0]
    empty = _calibration_by_band(pts, 2.5, (5.0,))
    assert empty[">5"]["n"] == 0 and np.isnan(empty[">5"]["mean_z2"])
