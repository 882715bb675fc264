"""The AGV clock's latching fit: its band envelopes are the full maxima/minima bit for bit (the pruning leaves out
only lines that cannot be extreme), and the fit recovers a simulated offset and drift from latched ticks."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.processing import ingest


def _latched(n, offset, drift, rng, ctrl=2000.0, daq=500.0):
    t_tick = rng.uniform(0, 0.01) + np.arange(n) / daq
    t_det = np.ceil((offset + (1 + drift) * t_tick) * ctrl) / ctrl  # latched at the next controller tick
    return t_tick, t_det, 1.0 / ctrl


@pytest.mark.parametrize("seed", range(6))
def test_band_envelopes_are_the_full_extremes(seed):
    rng = np.random.default_rng(seed)
    t_tick, t_det, period = _latched(int(rng.integers(50, 5000)), rng.uniform(-0.5, 0.5), rng.uniform(-1e-4, 1e-4), rng)
    tm = float(np.mean(t_tick))
    x = t_tick - tm
    xs = x / np.max(np.abs(x))
    y = t_det - tm - x  # quantized: many lines tie on the envelope
    d = np.linspace(*np.sort(rng.uniform(-4e-4, 4e-4, 2)), 401)
    lo = ingest._band_envelope(y - period, xs, d, upper=True)
    hi = ingest._band_envelope(y, xs, d, upper=False)
    assert lo.tobytes() == np.max(y[None, :] - period - d[:, None] * xs[None, :], axis=1).tobytes()
    assert hi.tobytes() == np.min(y[None, :] - d[:, None] * xs[None, :], axis=1).tobytes()


def test_band_envelope_with_nan_is_nan():
    levels = np.array([0.0, np.nan, 1.0])
    out = ingest._band_envelope(levels, np.array([-1.0, 0.0, 1.0]), np.linspace(-1e-3, 1e-3, 5), upper=True)
    assert np.all(np.isnan(out))


@pytest.mark.parametrize("drift", [-60e-6, 0.0, 35e-6])
def test_latching_fit_recovers_the_simulated_clock(drift):
    rng = np.random.default_rng(11)
    offset = 0.0123
    # DAQ ticks not commensurate with the controller's: the latching phase sweeps the tick, which pins the drift
    t_tick, t_det, period = _latched(5000, offset, drift, rng, daq=487.3)
    a, b, std = ingest._latching_fit(t_tick, t_det, period)
    assert b - 1.0 == pytest.approx(drift, abs=2e-6)
    tm = float(np.mean(t_tick))
    err_mid = (a + b * tm) - (offset + (1 + drift) * tm)  # clock error at the record's centre
    assert abs(err_mid) < 4 * std + 1e-9 and std < period
