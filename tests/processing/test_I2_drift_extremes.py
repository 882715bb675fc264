"""The AGV clock's latching polygon: the exact drift extremes (Newton on the concave band gap) against two independent
references — every pair of bands (the vertex formula over all O(n^2) pairs) and scipy's HiGHS linear programs."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from analysis.processing import ingest


def _bands(n, offset, drift, rng, ctrl=2000.0, daq=487.3):
    """Latched ticks as ``_latching_fit`` sees them: upper band edges ``y``, normalised times ``xs``, the tick."""
    t_tick = (rng.uniform(0, 0.01) if rng is not None else 0.0) + np.arange(n) / daq
    t_det = np.ceil((offset + (1 + drift) * t_tick) * ctrl) / ctrl  # latched at the next controller tick
    tm = float(np.mean(t_tick))
    x = t_tick - tm
    xs = x / np.max(np.abs(x))
    rounding = 8.0 * np.finfo(float).eps * float(np.max(np.abs(t_det)) + np.max(np.abs(t_tick)))
    return t_det - tm - x, xs, 1.0 / ctrl, rounding


def _pairwise(y, xs, period):
    """Drift extremes from every pair of bands: ``d (xs_i - xs_j) <= y_i - (y_j - period)`` for all i, j."""
    num = y[:, None] - (y[None, :] - period)
    den = xs[:, None] - xs[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = num / den
    return float(np.max(ratio[den < 0])), float(np.min(ratio[den > 0]))


def _highs(y, xs, period):
    A = np.column_stack([np.ones_like(xs), xs])
    A = np.vstack([A, -A])
    ub = np.concatenate([y, -(y - period)])
    ext = [linprog(c, A_ub=A, b_ub=ub, bounds=[(None, None)] * 2, method="highs") for c in ([0, 1], [0, -1])]
    return [r.x[1] if r.success else None for r in ext]


@pytest.mark.parametrize("seed", range(8))
def test_drift_extremes_are_the_pairwise_vertices(seed):
    rng = np.random.default_rng(seed)
    y, xs, period, rounding = _bands(int(rng.integers(40, 400)), rng.uniform(-0.5, 0.5), rng.uniform(-1e-4, 1e-4), rng)
    lo, hi = ingest._drift_extremes(y, xs, period, rounding)
    ref_lo, ref_hi = _pairwise(y, xs, period)
    assert lo == pytest.approx(ref_lo, rel=1e-12, abs=1e-15)
    assert hi == pytest.approx(ref_hi, rel=1e-12, abs=1e-15)
    assert lo < hi


@pytest.mark.parametrize("drift", [-60e-6, 0.0, 35e-6])
def test_drift_extremes_match_the_linear_programs(drift):
    rng = np.random.default_rng(3)
    y, xs, period, rounding = _bands(5000, 0.0123, drift, rng)
    lo, hi = ingest._drift_extremes(y, xs, period, rounding)
    ref_lo, ref_hi = _highs(y, xs, period)
    assert lo == pytest.approx(ref_lo, rel=1e-9) and hi == pytest.approx(ref_hi, rel=1e-9)


@pytest.mark.parametrize("drift", [-40e-6, 30e-6])
def test_commensurate_clocks_meet_at_zero_drift(drift):
    """DAQ ticks on the controller's grid (500 Hz and 2 kHz from t = 0): bands a whole number of controller ticks
    apart touch at zero drift — one extreme is 0, which the rounding of the times alone would move to ~1e-12 — and
    HiGHS finds the same two extremes."""
    y, xs, period, rounding = _bands(5000, 0.0123, drift, None, daq=500.0)
    lo, hi = ingest._drift_extremes(y, xs, period, rounding)
    ref = _highs(y, xs, period)
    assert (lo if drift > 0 else hi) == 0.0
    assert lo == pytest.approx(ref[0], rel=1e-12, abs=0.0) and hi == pytest.approx(ref[1], rel=1e-12, abs=0.0)
    unrounded = ingest._drift_extremes(y, xs, period, 0.0)
    assert 0.0 < abs(unrounded[0] if drift > 0 else unrounded[1]) < 1e-11


def test_no_line_through_every_band_is_none():
    y, xs = np.array([0.0, 0.0, 1e-3]), np.array([-1.0, 0.0, 1.0])  # the middle band is far below both ends
    y[1] = -5e-3
    period = 5e-4
    assert ingest._drift_extremes(y, xs, period, 1e-18) is None
    assert None in _highs(y, xs, period)


@pytest.mark.parametrize("upper", [True, False])
def test_band_envelope_where_bands_touch_at_zero_drift(upper):
    """A grid ending at zero drift where thousands of latches tie (commensurate clocks): the pruned envelope is the
    full maximum/minimum bit for bit."""
    y, xs, period, rounding = _bands(5000, 0.0123, -40e-6, None, daq=500.0)
    lo, hi = ingest._drift_extremes(y, xs, period, rounding)
    d = np.linspace(lo, hi, 401)
    levels = y - period if upper else y
    full = (np.max if upper else np.min)(levels[None, :] - d[:, None] * xs[None, :], axis=1)
    assert ingest._band_envelope(levels, xs, d, upper=upper).tobytes() == full.tobytes()


def test_timing_std_of_a_thin_polygon_is_not_lost_to_cancellation():
    """A polygon whose offsets span ~1e-7 s about an offset of ~0.3 s: the std of the offset (the timing uncertainty)
    computed about its mean agrees with the same moments in extended precision (the raw second moment minus the
    squared mean loses ~1 % here in float64)."""
    t_tick = np.arange(5050) / 500.0  # 70 ppm over 10 s: the latching phase slips ~1.4 ticks, a thin polygon
    t_det = np.ceil((0.3123 + (1 + 70e-6) * t_tick) * 2000.0) / 2000.0
    offset, rate, std = ingest._latching_fit(t_tick, t_det, 1.0 / 2000.0)
    tm = float(np.mean(t_tick))
    x = t_tick - tm
    scale = float(np.max(np.abs(x)))
    xs, y = x / scale, t_det - tm - x
    rounding = 8.0 * np.finfo(float).eps * float(np.max(np.abs(t_det)) + np.max(np.abs(t_tick)))
    lo_d, hi_d = ingest._drift_extremes(y, xs, 1.0 / 2000.0, rounding)
    d = np.linspace(max(lo_d, -80e-6 * scale), min(hi_d, 80e-6 * scale), 401)
    lo = np.max((y - 1.0 / 2000.0)[None, :] - d[:, None] * xs[None, :], axis=1).astype(np.longdouble)
    hi = np.min(y[None, :] - d[:, None] * xs[None, :], axis=1).astype(np.longdouble)
    L = np.clip(hi - lo, 0, None)
    w = L / L.sum()
    am = (lo + hi) / 2
    var = np.sum(w * (L**2 / 12 + am**2)) - np.sum(w * am) ** 2
    assert std < 1e-6
    assert std == pytest.approx(float(np.sqrt(var)), rel=1e-3)
