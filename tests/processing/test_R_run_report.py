"""The run report's figures (issue 11): the min/max envelope at the figure's pixel resolution keeps every excursion
of a record (checked against numpy's extremes of each bin), and the figures reused between the runs of a batch
draw a run exactly as a fresh figure does (the page does not depend on the runs drawn before it)."""

from __future__ import annotations

import base64
import io
from types import SimpleNamespace

import numpy as np
import pytest


@pytest.fixture
def rr():
    """The run-report module with empty figure caches (restored afterwards)."""
    from analysis.processing import run_report

    saved = dict(run_report._TRACE_FIGURES), dict(run_report._PSD_FIGURES)
    run_report._TRACE_FIGURES.clear()
    run_report._PSD_FIGURES.clear()
    yield run_report
    run_report._TRACE_FIGURES.clear()
    run_report._PSD_FIGURES.clear()
    run_report._TRACE_FIGURES.update(saved[0])
    run_report._PSD_FIGURES.update(saved[1])


def _run(seed: int, n: int = 5000, agv: bool = True, dead: tuple = (3,), spike: float | None = None):
    """A processed-run stand-in: 16 wires (``dead`` ones all NaN, excluded), 4 harmonics, optional AGV log."""
    rng = np.random.default_rng(seed)
    fs = 500.0
    t = 3.0 + np.arange(n) / fs
    phi = 0.3 + 0.4 * rng.random(16) + 0.01 * rng.standard_normal((n, 16))
    valid = np.ones(16, bool)
    valid[list(dead)] = False
    phi[:, ~valid] = np.nan
    phi[n // 3 : n // 3 + 7, 5] = np.nan  # a short NaN stretch in a wire used
    if spike is not None:
        phi[1234, 7] = spike
    h = rng.standard_normal((n, 4)) * [0.01, 0.02, 0.005, 0.003] * (1 + 1j)
    g = np.deg2rad(2.0) * np.exp(2j * np.pi * 3.0 * t)[:, None] * [0, 1, 0, 0] if agv else None
    return SimpleNamespace(time=t, phi=phi, valid=valid, harmonics_xm=h, agv=g, fs=fs, f_rotor_hz=40.0)


def _png(uri: str):
    from PIL import Image

    return Image.open(io.BytesIO(base64.b64decode(uri.split(",", 1)[1])))


def test_envelope_at_pixel_resolution_keeps_each_bins_extremes(rr):
    rng = np.random.default_rng(1)
    n = 20_000  # a 40 s noise run at 500 Hz
    t = np.arange(n) / 500.0
    y = rng.standard_normal((n, 3))
    y[12_345, 1] = 50.0  # one spike
    y[777, 2] = -40.0
    te, ye, k = rr.envelope(t, y)
    assert te.size <= rr.TRACE_POINTS and k == int(np.ceil(n / (rr.TRACE_POINTS // 2)))
    assert rr.TRACE_POINTS // 2 == rr.TRACE_COLUMNS  # one bin per pixel column of a panel
    n_bins = -(-n // k)
    pad = np.full((n_bins * k, 3), np.nan)
    pad[:n] = y
    bins = pad.reshape(n_bins, k, 3)
    np.testing.assert_array_equal(ye[0::2], np.nanmin(bins, axis=1))
    np.testing.assert_array_equal(ye[1::2], np.nanmax(bins, axis=1))
    assert ye[:, 1].max() == y[:, 1].max() == 50.0 and ye[:, 2].min() == y[:, 2].min() == -40.0
    assert te[0] == 0.0 and te[-1] >= t[-1] - k / 500.0


def test_trace_figure_keeps_the_spike_and_the_whole_record(rr):
    p = _run(2, spike=1.9)
    fig, k, duration = rr._traces_figure(p)
    phi = p.phi[:, p.valid]
    lo, hi = np.nanmin(phi), np.nanmax(phi)
    assert hi == 1.9
    assert fig.axes[0].get_ylim() == pytest.approx((lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo)))
    assert fig.axes[0].get_xlim() == pytest.approx((-0.05 * duration, 1.05 * duration), abs=k / p.fs)
    assert duration == pytest.approx(10.0) and len(fig.axes) == 3
    assert [t.get_text() for t in fig.axes[1].get_legend().get_texts()] == [f"n = {n}" for n in range(4)]
    img = _png(rr._traces_section(p)["uri"])
    assert img.size == (864, round((2.3 * 3 + 0.6) * 96))  # 9 in at 96 dpi, no tight crop


@pytest.mark.parametrize("first", [dict(seed=5, agv=True, dead=()), dict(seed=6, agv=False, dead=(0, 9, 15))])
def test_a_reused_trace_figure_draws_a_run_as_a_fresh_one(rr, first):
    second = _run(7, n=6000, dead=(2,))
    fresh = rr._traces_section(second)["uri"]
    rr._TRACE_FIGURES.clear()
    rr._traces_section(_run(**first, n=9000))
    rr._traces_section(_run(8, n=2000, agv=True, dead=(4, 5)))  # a short record: k = 1
    assert rr._traces_section(second)["uri"] == fresh


def test_a_reused_psd_figure_draws_a_run_as_a_fresh_one(rr):
    from analysis.report.render import figure_data_uri

    def spectrum(seed, scale):
        f = np.linspace(-2.0, 2.0, 401)
        rng = np.random.default_rng(seed)
        return SimpleNamespace(frequency=f, psd=scale * (1 + rng.random((4, f.size))) / (1 + 30 * (np.abs(f) - 1) ** 2))

    b = spectrum(2, 1e-3)
    fresh = figure_data_uri(rr._psd_figure(b, "run_b"), 96, tight=False, palette=rr.PALETTE)
    rr._PSD_FIGURES.clear()
    figure_data_uri(rr._psd_figure(spectrum(1, 1e-6), "run_a"), 96, tight=False, palette=rr.PALETTE)
    fig = rr._psd_figure(b, "run_b")
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()] == ["run_b +f", "run_b -f"]
    assert figure_data_uri(fig, 96, tight=False, palette=rr.PALETTE) == fresh


def test_palette_png_keeps_the_pixels(rr):
    """The palette PNG against matplotlib's RGBA PNG of the same figure: the same size, colours within a few
    levels on 98 % of the pixels (anti-aliasing shades merged)."""
    from analysis.report.render import figure_data_uri

    fig, _, _ = rr._traces_figure(_run(3))
    ref = np.asarray(_png(figure_data_uri(fig, 96, tight=False)).convert("RGB"), float)
    pal = np.asarray(_png(figure_data_uri(fig, 96, tight=False, palette=256)).convert("RGB"), float)
    assert ref.shape == pal.shape
    err = np.abs(ref - pal).max(axis=-1)
    assert np.mean(err > 24) < 0.02 and err.mean() < 4
    with pytest.raises(ValueError, match="tight=False"):
        figure_data_uri(fig, 96, palette=256)
