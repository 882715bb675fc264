"""One HTML page per run: ``reports/runs/<run_id>/report.html`` (thesis-style quick look).

Sections: the run's status and operating point; metadata (the run-sheet row as a key/value list); flags (dead
wires, ADC-rail samples, out-of-range velocities, clock alignment, unusable run) as written by ingest and
processing; calibration used (King's-law fits, excluded wires); time traces of the *whole* record (flow
coefficient per wire, harmonics at x_m, AGV harmonics) drawn as min/max envelopes of bins, one bin per pixel
column, so that a 60 s record stays a small figure without losing its peaks; the PSD (noise and stall runs); the
transfer-function point(s) of a forced run with their standard deviations. Only the run's own products are read,
so the page is cheap to rebuild. The page uses the report's templates (``analysis/report/templates/run_report.html``) and links
back to the campaign report when it sits in ``reports/runs/<run_id>/``.

A batch job writes hundreds of pages, so the figures are cheap: fixed margins (one draw, no tight layout), the
wires as one line collection, 256-colour PNGs, and one figure per layout drawn again for every run, everything
that depends on the run set anew (``tests/processing/test_R_run_report.py`` checks that a reused figure draws a
run exactly as a fresh one).
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

log = logging.getLogger(__name__)

__all__ = ["write_run_report", "envelope"]

#: the time-trace figure: width and height per panel (in), resolution (dots per inch) and fixed margins (in) — no
#: tight layout or tight bounding box, so the figure is drawn once per page
TRACE_WIDTH_IN, TRACE_PANEL_IN, TRACE_DPI = 9.0, 2.3, 96
TRACE_LEFT_IN, TRACE_RIGHT_IN, TRACE_TOP_IN, TRACE_BOTTOM_IN, TRACE_GAP_IN = 0.9, 0.15, 0.3, 0.5, 0.25
#: pixel columns of a panel's plotting area
TRACE_COLUMNS = int(np.ceil((TRACE_WIDTH_IN - TRACE_LEFT_IN - TRACE_RIGHT_IN) * TRACE_DPI))
#: points per trace in the time-trace figure: the minimum and maximum of one bin per pixel column, so that the
#: envelope keeps every excursion the pixels can show
TRACE_POINTS = 2 * TRACE_COLUMNS
#: colours of the PNG of a run report's figures (a few line colours and their anti-aliasing)
PALETTE = 256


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


@dataclass
class TraceFigure:
    """The time-trace figure of one layout, drawn again for every run of that layout (a batch's processes draw
    hundreds): :func:`_fill_traces` sets everything that depends on the run — wire segments and colours, harmonic
    curves, limits, title — so a page does not depend on the runs drawn before it.

    Attributes
    ----------
    fig : matplotlib.figure.Figure
    axes : list of Axes
        φ per wire, |δφ̃ₙ| at x_m and, with an AGV log, |γₙ|.
    wires : matplotlib.collections.LineCollection
        The envelopes of the wires used (one segment per wire).
    curves : list of list of Line2D
        Per harmonic panel, one curve per harmonic n = 0, 1, ...
    """

    fig: object
    axes: list
    wires: object
    curves: list


_TRACE_FIGURES: dict[tuple[int, ...], TraceFigure] = {}


def _new_trace_figure(harmonics: tuple[int, ...]) -> TraceFigure:
    """The empty time-trace figure: the wires' panel and one panel per entry of ``harmonics`` (its number of
    harmonics: the flow's at x_m and, with an AGV log, the AGV's) at fixed margins, labels and legends in place
    (the label positions fixed too: nothing is laid out again when a run is drawn)."""
    from matplotlib.collections import LineCollection

    from analysis.report.plots import GRID_ALPHA, new_figure

    n_panels = 1 + len(harmonics)
    h = TRACE_PANEL_IN * n_panels + 0.6
    plot_h = h - TRACE_TOP_IN - TRACE_BOTTOM_IN
    layout = {
        "left": TRACE_LEFT_IN / TRACE_WIDTH_IN,
        "right": 1 - TRACE_RIGHT_IN / TRACE_WIDTH_IN,
        "top": 1 - TRACE_TOP_IN / h,
        "bottom": TRACE_BOTTOM_IN / h,
        "hspace": TRACE_GAP_IN * n_panels / (plot_h - TRACE_GAP_IN * (n_panels - 1)),
    }
    fig, axes = new_figure(n_panels, 1, figsize=(TRACE_WIDTH_IN, h), sharex=True, gridspec_kw=layout)
    fig.dpi = TRACE_DPI
    axes = list(axes)
    wires = LineCollection([], linewidths=0.4)
    axes[0].add_collection(wires, autolim=False)
    curves = [[ax.plot([], [], lw=0.5, label=f"n = {n}")[0] for n in range(m)] for ax, m in zip(axes[1:], harmonics)]
    labels = ["φ per wire", "|δφ̃ₙ| at x_m", "|γₙ| AGV [deg]"]
    panel_w = TRACE_WIDTH_IN - TRACE_LEFT_IN - TRACE_RIGHT_IN
    for ax, label in zip(axes, labels):
        ax.set_ylabel(label)
        ax.yaxis.set_label_coords(-(TRACE_LEFT_IN - 0.2) / panel_w, 0.5)
        ax.grid(alpha=GRID_ALPHA)
    for ax, m in zip(axes[1:], harmonics):
        ax.legend(fontsize=7, ncol=m, loc="upper left")
    axes[-1].set_xlabel("t from the record start [s]")
    axes[-1].xaxis.set_label_coords(0.5, -(TRACE_BOTTOM_IN - 0.15) / TRACE_PANEL_IN)
    axes[0].set_title(" ", fontsize=9, y=1.0)
    return TraceFigure(fig=fig, axes=axes, wires=wires, curves=curves)


def _limits(lo: float, hi: float) -> tuple[float, float]:
    """Axis limits of data from ``lo`` to ``hi`` with matplotlib's default 5 % margins ((0, 1) without data; a
    constant widened by 5 % of its size, or by 0.05 when it is 0, as matplotlib does)."""
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return 0.0, 1.0
    if hi == lo:
        d = 0.05 * abs(lo) or 0.05
        lo, hi = lo - d, hi + d
    pad = 0.05 * (hi - lo)
    return lo - pad, hi + pad


def _fill_traces(tf: TraceFigure, t: np.ndarray, phi: np.ndarray, panels: list[np.ndarray]) -> int:
    """Draw one run into its layout's figure: the min/max envelopes (:func:`envelope`, one bin per pixel column)
    of ``phi`` (n, n_wires) and of each harmonic panel's (n, n_harmonics) magnitudes over ``t`` (n,), s; returns
    the samples per bin."""
    from matplotlib import rcParams

    te, phi_e, k = envelope(t, phi)
    tf.axes[0].set_xlim(*_limits(te[0], te[-1]))  # the panels share the time axis
    cycle = rcParams["axes.prop_cycle"].by_key()["color"]
    tf.wires.set_segments(np.stack(np.broadcast_arrays(te[:, None], phi_e), axis=-1).transpose(1, 0, 2))
    tf.wires.set_color([cycle[i % len(cycle)] for i in range(phi_e.shape[1])])
    with np.errstate(invalid="ignore"):
        tf.axes[0].set_ylim(*_limits(np.nanmin(phi_e, initial=np.inf), np.nanmax(phi_e, initial=-np.inf)))
        for ax, curves, y in zip(tf.axes[1:], tf.curves, panels):
            _, y_e, _ = envelope(t, y)
            for n, curve in enumerate(curves):
                curve.set_data(te, y_e[:, n])
            ax.set_ylim(*_limits(np.nanmin(y_e, initial=np.inf), np.nanmax(y_e, initial=-np.inf)))
    return k


def _traces_figure(p):
    """The whole-record time traces of a processed run (one layout's :class:`TraceFigure`, redrawn): flow
    coefficient per wire used, |δφ̃ₙ| at x_m and, with an AGV log, the AGV harmonics in degrees."""
    t = p.time - p.time[0]
    have_agv = p.agv is not None and np.any(np.isfinite(p.agv)) and np.nanmax(np.abs(p.agv)) > 0
    panels = [np.abs(p.harmonics_xm)] + ([np.rad2deg(np.abs(p.agv))] if have_agv else [])
    key = tuple(y.shape[1] for y in panels)
    if key not in _TRACE_FIGURES:
        _TRACE_FIGURES[key] = _new_trace_figure(key)
    tf = _TRACE_FIGURES[key]
    k = _fill_traces(tf, t, p.phi[:, p.valid] if p.valid.any() else p.phi, panels)
    duration = t.size / p.fs
    tf.axes[0].set_title(
        f"whole record, {duration:.1f} s" + (f" (min/max of {k}-sample bins)" if k > 1 else ""), fontsize=9, y=1.0
    )
    return tf.fig, k, duration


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
    from analysis.processing.pipeline import load_calibration, read_processed
    from analysis.report.index import operating_point
    from analysis.report.render import fmt, render_page

    out_html = Path(out_html)
    data = read_interim(inputs["interim"])
    fits = load_calibration(inputs["calibration"])
    cal_meta = json.loads(Path(inputs["calibration"]).read_text())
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
    """The whole-record time traces of a processed run (figure as a data URI) and what the figure shows."""
    from analysis.report.render import figure_data_uri

    fig, k, duration = _traces_figure(p)
    return {
        "uri": figure_data_uri(fig, TRACE_DPI, tight=False, palette=PALETTE),
        "duration_s": duration,
        "bin": k,
        "n": int(p.time.size),
        "fs": p.fs,
        "revolutions": duration * p.f_rotor_hz,
    }


_PSD_FIGURES: dict[int, object] = {}


def _psd_figure(s, run_id: str):
    """The PSD figure of one run (:func:`analysis.processing.figures.fig_psds` of ``{run_id: s}``, at fixed margins:
    no tight bounding box, one draw). Built once per number of harmonics and drawn again for the next runs: the
    curves (positive frequencies solid, negative dashed, in dB), the legend's run id and the autoscaled PSD axes
    are set from ``s``, so a page does not depend on the runs drawn before it."""
    from analysis.processing.figures import fig_psds
    from analysis.report.plots import db_power

    fig = _PSD_FIGURES.get(s.psd.shape[0])
    if fig is None:
        fig = _PSD_FIGURES[s.psd.shape[0]] = fig_psds({run_id: s})
        w, h = fig.get_size_inches()
        fig.subplots_adjust(left=0.85 / w, right=1 - 0.15 / w, top=1 - 0.15 / h, bottom=0.5 / h)
        fig.dpi = TRACE_DPI
        for ax in fig.axes:  # fixed label positions: nothing laid out again when a run is drawn
            ax.yaxis.set_label_coords(-0.65 / (w - 1.0), 0.5)
        fig.axes[-1].xaxis.set_label_coords(0.5, -0.35 / (fig.axes[-1].get_position().height * h))
        return fig
    pos, neg = s.frequency > 0, s.frequency < 0
    for n, ax in enumerate(fig.axes):
        plus, minus = ax.get_lines()
        plus.set_data(s.frequency[pos], db_power(s.psd[n, pos]))
        minus.set_data(-s.frequency[neg], db_power(s.psd[n, neg]))
        plus.set_label(f"{run_id} +f")
        minus.set_label(f"{run_id} -f")
        ax.relim()
        ax.autoscale_view()
    for text, line in zip(fig.axes[0].get_legend().get_texts(), fig.axes[0].get_lines()):
        text.set_text(line.get_label())
    return fig


def _psd_section(spectrum_path, run_id: str) -> dict | None:
    """The PSD figure (data URI), SNR per harmonic and segment counts of a run's spectrum; None for an empty one."""
    from analysis.processing.stages import load_spectrum
    from analysis.report.render import figure_data_uri

    s = load_spectrum(spectrum_path)
    if not s.frequency.size:
        return None
    return {
        "uri": figure_data_uri(_psd_figure(s, run_id), TRACE_DPI, tight=False, palette=PALETTE),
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
