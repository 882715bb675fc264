"""The anti-alias filter of the rig description: the tabled coefficients and the SciPy-free frequency response are
SciPy's, bit for bit, and the response is the Bessel low-pass it claims to be (-3 dB at the cut-off, unit DC gain,
conjugate symmetry)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from analysis.rigdata import description as desc


@pytest.mark.parametrize("key", sorted(desc._BESSEL_COEFFICIENTS))
def test_tabled_coefficients_are_scipys(key):
    order, cutoff = key
    b_ref, a_ref = scipy.signal.bessel(order, 2 * np.pi * cutoff, btype="low", analog=True, norm="mag")
    b, a = desc.bessel_analog(order, cutoff)
    assert b.tobytes() == b_ref.tobytes() and a.tobytes() == a_ref.tobytes()


@pytest.mark.parametrize("order, cutoff", [(4, 200.0), (4, 200), (2, 150.0), (6, 90.0)])
def test_response_is_scipy_freqs_bit_for_bit(order, cutoff):
    rng = np.random.default_rng(7)
    f = np.concatenate([rng.uniform(-400.0, 400.0, 500), [0.0, cutoff, -cutoff, 1e-3]])
    b, a = scipy.signal.bessel(order, 2 * np.pi * cutoff, btype="low", analog=True, norm="mag")
    for x in (f, f.reshape(4, -1), 37.25, -12.5):
        ref = scipy.signal.freqs(b, a, worN=2 * np.pi * np.asarray(x, float))[1]
        got = desc.bessel_response(x, order, cutoff)
        assert got.shape == ref.shape and got.tobytes() == ref.tobytes()


def test_response_is_a_bessel_lowpass():
    h = desc.bessel_response(np.array([0.0, 200.0, -200.0, 50.0, -50.0]), 4, 200.0)
    assert h[0] == pytest.approx(1.0, abs=1e-14)
    assert abs(h[1]) == pytest.approx(1 / np.sqrt(2), rel=1e-9)  # norm="mag": -3 dB at the cut-off
    assert h[2] == pytest.approx(np.conj(h[1]), rel=1e-14) and h[4] == pytest.approx(np.conj(h[3]), rel=1e-14)
    # 4th-order Bessel: H(s) = 105 / (s^4 + 10 s^3 + 45 s^2 + 105 s + 105) with s in units of w0, where the
    # magnitude normalisation puts |H| = 1/sqrt(2) at 200 Hz: check the shape at 50 Hz against that polynomial
    w0 = 2 * np.pi * 200.0 / _bessel4_mag_normalisation()
    s = 1j * 2 * np.pi * 50.0 / w0
    assert h[3] == pytest.approx(105 / (s**4 + 10 * s**3 + 45 * s**2 + 105 * s + 105), rel=1e-9)


def _bessel4_mag_normalisation() -> float:
    """The frequency (units of w0) where the unit-delay 4th-order Bessel polynomial's |H| is 1/sqrt(2)."""
    lo, hi = 1.0, 4.0
    for _ in range(200):  # bisection: |H| decreases with frequency
        w = 0.5 * (lo + hi)
        s = 1j * w
        if abs(105 / (s**4 + 10 * s**3 + 45 * s**2 + 105 * s + 105)) > 1 / np.sqrt(2):
            lo = w
        else:
            hi = w
    return 0.5 * (lo + hi)


def test_bessel_analog_returns_fresh_arrays():
    b, a = desc.bessel_analog()
    a[0] = 99.0
    assert desc.bessel_analog()[1][0] == 1.0
