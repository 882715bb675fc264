"""One HTML page per run: ``reports/runs/<run_id>/report.html`` (thesis-style quick look).

Sections: the run's status and operating point; metadata (the run-sheet row as a key/value list); flags (dead
wires, ADC-rail samples, out-of-range velocities, clock alignment, unusable run) as written by ingest and
processing; calibration used (King's-law fits, excluded wires); time traces of the *whole* record (flow
coefficient per wire, harmonics at x_m, AGV harmonics) drawn as min/max envelopes of bins, one bin per pixel
column, so that a 60 s record stays a small figure without losing its peaks; the PSD (noise and stall runs); the
transfer-function point(s) of a forced run with their standard deviations. Only the run's own products are read,
so the page is cheap to rebuild. The page uses the report's templates (``analysis/report/templates/run_report.html``) and links
back to the campaign report when it sits in ``reports/runs/<run_id>/``.

A batch job writes hundreds of pages, so the figures cost milliseconds: they are SVG images drawn without
matplotlib (:mod:`analysis.report.quicklook`: axes, ticks, labels and legends as SVG; the envelopes rasterised
with numpy into a palette PNG at one bin per pixel column; the PSD curves as SVG paths).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from analysis.report.quicklook import PLOT_WIDTH
from analysis.report.render import precompile

log = logging.getLogger(__name__)

__all__ = ["write_run_report", "envelope"]

#: pixel columns of a panel's plotting area (:mod:`analysis.report.quicklook`) and rows of a time-trace panel and
#: of a PSD panel
TRACE_COLUMNS, TRACE_PANEL_PX, PSD_PANEL_PX = PLOT_WIDTH, 196, 150
#: points per trace in the time-trace figure: the minimum and maximum of one bin per pixel column, so that the
#: envelope keeps every excursion the pixels can show
TRACE_POINTS = 2 * TRACE_COLUMNS
#: right end of the PSD figure's |frequency| axis, rotor frequencies (as :func:`analysis.processing.figures.fig_psds`)
PSD_FMAX = 1.6


def envelope(t: np.ndarray, y: np.ndarray, max_points: int = TRACE_POINTS) -> tuple[np.ndarray, np.ndarray, int]:
    """Min/max envelope of ``y`` over bins of consecutive samples, for plotting a long record.

    Parameters
    ----------
    t : (n,) array
        Sample times, s.
    y : (n,) or (n, m) real array
        Samples (NaN allowed: ignored within a bin; a bin of NaN stays NaN).
    max_points : int
        At most this many points per trace are returned.

    Returns
    -------
    t_env : (2 n_bins,) array
        Each bin's first and middle sample time.
    y_env : (2 n_bins,) or (2 n_bins, m) array
        Each bin's minimum and maximum, interleaved (every excursion of the record is kept).
    k : int
        Samples per bin (1: the record is returned unchanged).
    """
    t, y = np.asarray(t, float), np.asarray(y, float)
    n = t.size
    if n <= max_points:
        return t, y, 1
    k = int(np.ceil(n / (max_points // 2)))
    starts = np.arange(0, n, k)
    lo, hi = np.fmin.reduceat(y, starts, axis=0), np.fmax.reduceat(y, starts, axis=0)
    mids = np.minimum(starts + k // 2, n - 1)
    t_env = np.stack([t[starts], t[mids]], axis=1).reshape(-1)
    y_env = np.stack([lo, hi], axis=1).reshape((-1,) + y.shape[1:])
    return t_env, y_env, k


def _links_back(out_html: Path) -> dict:
    """Links to the campaign report when the page is ``<reports>/runs/<run_id>/report.html``."""
    if out_html.parent.parent.name == "runs":
        return {"index": "../../index.html", "run_list": f"../../index.html#run-{out_html.parent.name}"}
    return {"index": None, "run_list": None}


def _traces_figure(p) -> tuple[str, int, float]:
    """The whole-record time traces of a processed run as an SVG document: flow coefficient per wire used,
    |δφ̃ₙ| at x_m and, with an AGV log, the AGV harmonics in degrees, each the min/max envelope (:func:`envelope`)
    rasterised at one bin per pixel column; returns the SVG, the samples per bin and the record's duration, s."""
    from analysis.report.quicklook import raster_panel, svg_figure

    t = p.time - p.time[0]
    duration = t.size / p.fs
    have_agv = p.agv is not None and np.any(np.isfinite(p.agv)) and np.nanmax(np.abs(p.agv)) > 0
    harmonics = [np.abs(p.harmonics_xm)] + ([np.rad2deg(np.abs(p.agv))] if have_agv else [])
    te, phi_e, k = envelope(t, p.phi[:, p.valid] if p.valid.any() else p.phi)
    xlim = (0.0, duration)
    panels = [raster_panel(te, phi_e, xlim, TRACE_PANEL_PX, "φ per wire")]
    for y, label in zip(harmonics, ["|δφ̃ₙ| at x_m", "|γₙ| AGV [deg]"]):
        legend = [f"n = {n}" for n in range(y.shape[1])]
        panels.append(raster_panel(te, envelope(t, y)[1], xlim, TRACE_PANEL_PX, label, legend=legend))
    title = f"whole record, {duration:.1f} s" + (f" (min/max of {k}-sample bins)" if k > 1 else "")
    svg = svg_figure(panels, xlim, "t from the record start [s]", title, TRACE_PANEL_PX)
    return svg, k, duration


def write_run_report(inputs: dict, out_html, proc: dict) -> Path:
    """Write the run report from the run's interim file, calibration, processed file and spectrum.

    Parameters
    ----------
    inputs : dict
        ``interim`` (interim HDF5), ``calibration`` (calibration JSON); optional ``processed`` (processed HDF5 of a
        dynamic run) and ``spectrum`` (NPZ of a noise/stall run).
    out_html : path
        The page; written atomically. In ``reports/runs/<run_id>/`` it links back to ``reports/index.html``.
    proc : dict
        Config ``processing`` (or some of its keys): ``transfer`` (``settle_s``, ``mode``, ``anti_alias``) for the
        sine correlation of a forced run; what it leaves out has the schema's default
        (:func:`analysis.processing.stages.processing_defaults`).

    Returns
    -------
    Path
        ``out_html``.
    """
    from analysis.processing.ingest import read_interim
    from analysis.processing.pipeline import load_calibration, read_calibration_json, read_processed
    from analysis.report.index import operating_point
    from analysis.report.render import fmt, render_page

    out_html = Path(out_html)
    data = read_interim(inputs["interim"])
    fits = load_calibration(inputs["calibration"])
    cal_meta = read_calibration_json(inputs["calibration"])
    ctx = {
        "run_id": data.run_id,
        "kind": data.run.get("kind", ""),
        "op": operating_point(data.run),
        "links": _links_back(out_html),
        "metadata": [(k, fmt(v)) for k, v in data.run.items()],
        "unusable": "",
        "flags": list(data.flags),
        "record": [],
        "calibration_runs": ", ".join(cal_meta.get("runs", [])),
        "calibration": [],
        "traces": None,
        "psd": None,
        "tf": None,
    }
    ctx["calibration"] = _calibration_rows(fits)
    p = None
    if "processed" in inputs:
        p = read_processed(inputs["processed"])
        ctx["flags"] = list(p.flags)
        ctx["unusable"] = p.unusable
    if data.records:
        ctx["record"] = _record_rows(data)
    if p is not None and not p.unusable and p.phi.size:
        ctx["traces"] = _traces_section(p)
    if "spectrum" in inputs:
        ctx["psd"] = _psd_section(inputs["spectrum"], data.run_id)
    if p is not None and p.run.get("kind") == "forced":
        ctx["tf"] = _transfer_section(p, proc)
    return render_page("run_report.html", out_html, **ctx)


def _calibration_rows(fits) -> list[dict]:
    """The table of the King's-law fits used (one row per hot-wire, numbered from 1)."""
    from analysis.report.render import fmt

    return [
        {
            "wire": f.wire + 1,
            "ok": "yes" if f.ok else "no",
            "A [V²]": fmt(f.A),
            "B": fmt(f.B),
            "n": fmt(f.n),
            "U range [m/s]": f"{f.u_min:.1f}–{f.u_max:.1f}",
            "max error [%]": fmt(100 * f.max_error, 3),
            "RMS error [%]": fmt(100 * f.rms_error, 3),
            "note": f.reason or "",
        }
        for f in fits
    ]


def _record_rows(data) -> list[tuple[str, str]]:
    """(label, value) of the run's records: rotor speed of the first record, counts, sample rate, dead wires."""
    r = data.records[0]
    return [
        ("rotor speed (pick-up)", f"{np.nanmedian(r.rotor_hz):.4f} rev/s"),
        ("records", str(len(data.records))),
        ("scans", str(len(data.scans))),
        ("sample rate", f"{data.sample_rate:g} Hz"),
        ("dead or saturated hot-wires", ", ".join(str(w + 1) for w in data.dead_wires) or "none"),
    ]


def _traces_section(p) -> dict:
    """The whole-record time traces of a processed run (an SVG data URI) and what the figure shows."""
    from analysis.report.render import svg_data_uri

    svg, k, duration = _traces_figure(p)
    return {
        "uri": svg_data_uri(svg),
        "duration_s": duration,
        "bin": k,
        "n": int(p.time.size),
        "fs": p.fs,
        "revolutions": duration * p.f_rotor_hz,
    }


def _psd_figure(s, run_id: str) -> str:
    """The PSD of each harmonic of a run's spectrum as an SVG document (as
    :func:`analysis.processing.figures.fig_psds`): positive frequencies solid, negative dashed, in dB, over
    |frequency| 0..:data:`PSD_FMAX`; each y axis spans the curves drawn there, with 5 % margins."""
    from analysis.report.plots import db_power
    from analysis.report.quicklook import TAB10, Curve, Panel, axis_limits, svg_figure

    f = s.frequency
    pos, neg = f > 0, f < 0
    shown = np.abs(f) <= PSD_FMAX
    legend = [(f"{run_id} +f", TAB10[0], False), (f"{run_id} -f", TAB10[0], True)]
    panels = []
    for n, psd in enumerate(db_power(s.psd)):
        with np.errstate(invalid="ignore"):
            ylim = axis_limits(np.nanmin(psd[shown], initial=np.inf), np.nanmax(psd[shown], initial=-np.inf))
        curves = [Curve(f[pos], psd[pos], TAB10[0]), Curve(-f[neg], psd[neg], TAB10[0], dashed=True)]
        panels.append(Panel(ylim, f"PSD δφ̃{n} [dB]", curves=curves, legend=legend if n == 0 else [], legend_right=True))
    return svg_figure(panels, (0.0, PSD_FMAX), "|frequency| [rotor frequencies]", "", PSD_PANEL_PX)


def _psd_section(spectrum_path, run_id: str) -> dict | None:
    """The PSD figure (an SVG data URI), SNR per harmonic and segment counts of a run's spectrum; None for an empty
    one."""
    from analysis.processing.stages import load_spectrum
    from analysis.report.render import svg_data_uri

    s = load_spectrum(spectrum_path)
    if not s.frequency.size:
        return None
    return {
        "uri": svg_data_uri(_psd_figure(s, run_id)),
        "snr": ", ".join(f"n = {n}: {x:.3g}" for n, x in enumerate(s.meta.get("snr", []))),
        "n_segments": s.n_segments,
        "n_dropped": s.n_dropped,
    }


def _transfer_section(p, proc: dict) -> dict:
    """The transfer-function point of a forced run: the sine correlation with config ``processing.transfer``
    (``settle_s``, ``mode``, ``anti_alias``) and one row per flow harmonic of the forced AGV harmonic's column."""
    from analysis.processing.pipeline import correlate_forced_run
    from analysis.processing.stages import processing_defaults
    from analysis.report.render import fmt, fmt_db

    cfg = processing_defaults(proc)["transfer"]
    rc, fl = correlate_forced_run(p, settle_s=cfg["settle_s"], mode=cfg["mode"], anti_alias=cfg["anti_alias"] or None)
    tf = {"rows": [], "note": "", "flags": list(fl), "failed": rc is None}
    if rc is None:
        return tf
    from analysis.processing.transfer import assemble_frequency_response

    frd = assemble_frequency_response([rc])
    tf["flags"] += list(frd.flags)
    q = int(p.run["excitation_harmonic"])
    k = int(np.argmin(np.abs(frd.frequency - (rc.frequency if rc.meta["direction"] == "co" else -rc.frequency))))
    col = frd.response[:, q, k]
    ref = float(np.nanmax(np.abs(col))) if np.any(np.isfinite(col)) else None
    tf["rows"] = [
        {
            "output": f"flow harmonic {pp}",
            "input": f"AGV harmonic {q}",
            "ω [ω_r]": fmt(float(frd.frequency[k]), 5, signed=True),
            "|g| [dB]": fmt_db(col[pp], ref),
            "phase [deg]": fmt(float(np.rad2deg(np.angle(col[pp]))), 4),
            "STD": fmt(float(frd.std[pp, q, k]), 3),
        }
        for pp in range(frd.response.shape[0])
    ]
    tf["note"] = (
        f"{rc.window.n_periods} whole periods ({rc.integration_s:.3f} s) at {rc.f0_hz:.5f} Hz; "
        f"clock timing uncertainty {1e6 * rc.timing_std_s:.0f} µs (in the STD)."
    )
    return tf


# the page's template compiled at import: the warm job server imports this module once, so the batch jobs forked
# from it find it compiled (~40 ms a job)
precompile("run_report.html")
