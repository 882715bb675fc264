"""The run report's figures (issue 11): the min/max envelope at the figure's pixel resolution keeps every excursion
of a record (checked against numpy's extremes of each bin); the SVG time traces and PSD show each panel,
put the data at the pixels the axes say (decoded with PIL, read back from the SVG path), and a page of a forced
run and of a run with a spectrum carries every section."""

from __future__ import annotations

import base64
import io
import re
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from analysis.processing import run_report as rr
from analysis.report import quicklook as q

sys.path.insert(0, str(Path(__file__).parent))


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


def _images(svg: str) -> list:
    """The PNG images of an SVG figure, decoded by PIL (palette indices)."""
    from PIL import Image

    return [
        np.asarray(Image.open(io.BytesIO(base64.b64decode(u))))
        for u in re.findall(r'href="data:image/png;base64,([^"]+)"', svg)
    ]


def test_envelope_at_pixel_resolution_keeps_each_bins_extremes():
    rng = np.random.default_rng(1)
    n = 20_000  # a 40 s noise run at 500 Hz
    t = np.arange(n) / 500.0
    y = rng.standard_normal((n, 3))
    y[12_345, 1] = 50.0  # one spike
    y[777, 2] = -40.0
    te, ye, k = rr.envelope(t, y)
    assert te.size <= rr.TRACE_POINTS and k == int(np.ceil(n / (rr.TRACE_POINTS // 2)))
    assert rr.TRACE_POINTS // 2 == rr.TRACE_COLUMNS == q.PLOT_WIDTH  # one bin per pixel column of a panel
    n_bins = -(-n // k)
    pad = np.full((n_bins * k, 3), np.nan)
    pad[:n] = y
    bins = pad.reshape(n_bins, k, 3)
    np.testing.assert_array_equal(ye[0::2], np.nanmin(bins, axis=1))
    np.testing.assert_array_equal(ye[1::2], np.nanmax(bins, axis=1))
    assert ye[:, 1].max() == y[:, 1].max() == 50.0 and ye[:, 2].min() == y[:, 2].min() == -40.0
    assert te[0] == 0.0 and te[-1] >= t[-1] - k / 500.0


def test_trace_figure_shows_each_panel_and_keeps_the_spike():
    """Three panels (wires, flow harmonics, AGV harmonics) with their labels and legends; the spike of wire 8
    (the 7th wire used: colour 7 of the cycle) is the top of the first panel's axis, 5 % under its upper edge."""
    p = _run(2, spike=1.9)
    svg, k, duration = rr._traces_figure(p)
    assert k == 7 and duration == pytest.approx(10.0)
    assert "whole record, 10.0 s (min/max of 7-sample bins)" in svg
    for label in ("φ per wire", "|δφ̃ₙ| at x_m", "|γₙ| AGV [deg]", "t from the record start [s]"):
        assert f">{label}</text>" in svg, label
    assert all(svg.count(f">n = {n}</text>") == 2 for n in range(4))
    wires, flow, agv = _images(svg)
    assert wires.shape == flow.shape == agv.shape == (rr.TRACE_PANEL_PX, q.PLOT_WIDTH)
    phi = p.phi[:, p.valid]
    lo, hi = np.nanmin(phi), np.nanmax(phi)
    row = int(np.floor(0.05 / 1.1 * rr.TRACE_PANEL_PX))  # 1.9 is 5 % of the range under the top
    column = int(1234 / 5000 * q.PLOT_WIDTH)
    assert hi == 1.9 and wires[row, column] == 7 and not wires[:row].any()
    assert wires[int(np.floor((1 - 0.05 / 1.1) * rr.TRACE_PANEL_PX)) :].any()  # the lowest wire at the bottom
    assert lo < 0.35 and set(np.unique(flow)) == {0, 1, 2, 3, 4} and (agv == 2).any()
    assert "|γₙ| AGV" not in rr._traces_figure(_run(3, agv=False))[0]


def test_psd_figure_puts_the_curves_where_its_axes_say():
    """The +f path of harmonic 1, read back through the panel's axes (0..1.6 rotor frequencies, the visible dB
    range with 5 % margins), is 10 log10 of the PSD at each frequency shown, to the 0.1 px rounding."""
    f = np.linspace(-3.0, 3.0, 601)
    rng = np.random.default_rng(2)
    psd = 1e-3 * (1 + rng.random((4, f.size))) / (1 + 30 * (np.abs(f) - 1) ** 2)
    svg = rr._psd_figure(SimpleNamespace(frequency=f, psd=psd), "run_b")
    assert [f"PSD δφ̃{n} [dB]" in svg for n in range(4)] == [True] * 4 and ">|frequency| [rotor frequencies]<" in svg
    assert ">run_b +f</text>" in svg and ">run_b -f</text>" in svg and svg.count('clip-path="url(#clip') == 4
    paths = re.findall(r'<path d="(M[^"]+)" fill="none" stroke="#1f77b4" stroke-width="1.2"( stroke-dasharray)?', svg)
    assert len(paths) == 8 and [bool(d) for _, d in paths] == [False, True] * 4
    xy = np.array([[float(v) for v in pt.split(",")] for pt in paths[2][0][1:].split()])
    shown = (f > 0) & (f <= 1.6)
    db = 10 * np.log10(psd[1])
    y0, y1 = q.axis_limits(db[np.abs(f) <= 1.6].min(), db[np.abs(f) <= 1.6].max())
    top = q.TOP + rr.PSD_PANEL_PX + q.GAP  # the second panel
    freq = (xy[:, 0] - q.LEFT) / q.PLOT_WIDTH * 1.6
    level = y1 - (xy[:, 1] - top) / rr.PSD_PANEL_PX * (y1 - y0)
    assert len(xy) == shown.sum() + 1  # and one point beyond 1.6, so that the curve reaches the frame
    np.testing.assert_allclose(freq, f[f > 0][: len(xy)], atol=0.06 * 1.6 / q.PLOT_WIDTH)
    np.testing.assert_allclose(level, db[f > 0][: len(xy)], atol=0.06 * (y1 - y0) / rr.PSD_PANEL_PX)


@pytest.fixture(scope="module")
def forced_pages(tmp_path_factory):
    """The page of a forced run (tests/processing/synthetic_raw.py) and of the same run with a spectrum."""
    import synthetic_raw as syn

    from analysis.processing import ingest, pipeline
    from analysis.processing.spectra import Spectrum
    from analysis.processing.stages import save_spectrum

    root = tmp_path_factory.mktemp("run_reports")
    run_dir, _ = syn.write_forced_run(root / "raw", "f001", duration_s=10.0)
    ingest.write_interim(ingest.ingest_run(run_dir), root / "f001.h5")
    cal = root / "calibration.json"
    pipeline.save_calibration(syn.king_fits(), cal, {"runs": ["cal_1"]})
    p = pipeline.process_run(ingest.read_interim(root / "f001.h5"), syn.king_fits(), mean_radius_m=syn.R_MEAN)
    pipeline.write_processed(p, root / "runs" / "f001.h5")
    f = np.linspace(-2.0, 2.0, 401)
    save_spectrum(Spectrum(f, np.tile(1e-4 / (1 + 30 * (np.abs(f) - 1) ** 2), (4, 1)), 12, 0), root / "f001.npz")
    inputs = {"interim": root / "f001.h5", "calibration": cal, "processed": root / "runs" / "f001.h5"}
    forced = rr.write_run_report(inputs, root / "reports" / "runs" / "f001" / "report.html", {})
    spectral = rr.write_run_report({**inputs, "spectrum": root / "f001.npz"}, root / "with_psd.html", {})
    return forced.read_text(), spectral.read_text()


def _figures(html: str) -> list[str]:
    """The SVG documents of a page's ``<img class="plot">`` figures."""
    uris = re.findall(r'<img class="plot" src="data:image/svg\+xml;base64,([^"]+)" alt="[^"]+">', html)
    return [base64.b64decode(u).decode() for u in uris]


def test_pages_carry_every_section_and_panel(forced_pages):
    forced, spectral = forced_pages
    for page in forced_pages:
        for section in ("metadata", "flags", "calibration", "traces", "transfer"):
            assert f'<section id="{section}">' in page, section
        traces = page.split('<section id="traces">')[1].split("</section>")[0]
        (svg,) = _figures(traces)
        assert svg.startswith('<svg xmlns="http://www.w3.org/2000/svg"') and len(_images(svg)) == 3
        assert "Whole record: <b>10 s</b> (5000 samples at 500 Hz" in traces
        assert len(page.encode()) < 250 * 1024 and "data:image/png" not in page  # the PNGs are inside the SVGs
    assert '<section id="psd">' not in forced
    psd = spectral.split('<section id="psd">')[1].split("</section>")[0]
    (svg,) = _figures(psd)
    assert svg.count("stroke-dasharray") == 5 and svg.count(">PSD δφ̃") == 4  # 4 panels' -f and the legend's
    assert "segments averaged 12, dropped (non-finite) 0" in psd
