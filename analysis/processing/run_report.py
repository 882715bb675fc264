"""One HTML page per run: ``reports/runs/<run_id>/report.html`` (thesis-style quick look).

Sections: metadata (run sheet), calibration used (King's-law fits, excluded wires), flags (dead wires,
ADC-rail samples, out-of-range velocities, clock alignment, unusable run), time traces of the flow
coefficients and harmonics, the PSD (noise and stall runs), the transfer-function point(s) of a forced run
with their standard deviations. Only the run's own products are read, so the page is cheap to rebuild.
"""

from __future__ import annotations

import base64
import html
import io
import json
import logging
from pathlib import Path

import numpy as np

log = logging.getLogger(__name__)

__all__ = ["write_run_report"]


def _png(fig) -> str:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    plt.close(fig)
    return f'<img src="data:image/png;base64,{base64.b64encode(buf.getvalue()).decode()}">'


def _table(rows: list[dict]) -> str:
    if not rows:
        return "<p>(none)</p>"
    cols = list(rows[0])
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in cols)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(_fmt(r.get(c)))}</td>" for c in cols) + "</tr>" for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def write_run_report(inputs: dict, out_html, proc: dict) -> Path:
    """Write the run report from the run's interim file, calibration, processed file and spectrum."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from analysis.processing.ingest import read_interim
    from analysis.processing.pipeline import correlate_forced_run, load_calibration, read_processed
    from analysis.report.io import atomic_path

    data = read_interim(inputs["interim"])
    fits = load_calibration(inputs["calibration"])
    cal_meta = json.loads(Path(inputs["calibration"]).read_text())
    parts = [f"<h1>Run {html.escape(data.run_id)}</h1>", "<h2>Metadata</h2>",
             _table([{k: v for k, v in data.run.items()}])]
    parts.append("<h2>Calibration used</h2>")
    parts.append(f"<p>King's law E² = A + B Uⁿ per wire, from calibration runs {html.escape(', '.join(cal_meta.get('runs', [])))}.</p>")
    parts.append(_table([{"wire": f.wire, "ok": f.ok, "A [V²]": f.A, "B": f.B, "n": f.n, "U range [m/s]": f"{f.u_min:.1f}-{f.u_max:.1f}",
                          "max err %": 100 * f.max_error, "RMS err %": 100 * f.rms_error, "reason": f.reason} for f in fits]))
    flags = list(data.flags)
    p = None
    if "processed" in inputs:
        p = read_processed(inputs["processed"])
        flags = p.flags
    parts.append("<h2>Flags</h2>")
    if p is not None and p.unusable:
        parts.append(f"<p style='color:#b00'><b>UNUSABLE RUN:</b> {html.escape(p.unusable)}</p>")
    parts.append("<ul>" + "".join(f"<li>{html.escape(f)}</li>" for f in flags) + "</ul>" if flags else "<p>none</p>")
    if data.records:
        r = data.records[0]
        clock = None
        if r.clock is not None:
            clock = r.clock
        parts.append(f"<p>Rotor speed (pick-up): {np.nanmedian(r.rotor_hz):.4f} rev/s; records: {len(data.records)}; "
                     f"scans: {len(data.scans)}; dead wires: {data.dead_wires}.</p>")
        del clock
    if p is not None and not p.unusable and p.phi.size:
        t = p.time - p.time[0]
        fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        n_show = min(t.size, int(20 * p.fs / max(p.f_rotor_hz, 1e-9)) * 5)
        axes[0].plot(t[:n_show], p.phi[:n_show], lw=0.5)
        axes[0].set_ylabel("φ per wire")
        for n in range(p.harmonics_xm.shape[1]):
            axes[1].plot(t[:n_show], np.abs(p.harmonics_xm[:n_show, n]), lw=0.6, label=f"|δφ̃{n}| at x_m")
        axes[1].legend(fontsize=7)
        axes[1].set_xlabel("t [s]")
        parts.append("<h2>Time traces</h2>" + _png(fig))
    if "spectrum" in inputs:
        from analysis.processing.figures import fig_psds
        from analysis.processing.stages import load_spectrum

        s = load_spectrum(inputs["spectrum"])
        if s.frequency.size:
            parts.append("<h2>PSD of the complex harmonics</h2>" + _png(fig_psds({data.run_id: s})))
            parts.append(f"<p>SNR per harmonic (1 ω_r excluded): {', '.join(f'{x:.3g}' for x in s.meta.get('snr', []))}; "
                         f"segments averaged {s.n_segments}, dropped (non-finite) {s.n_dropped}.</p>")
    if p is not None and p.run.get("kind") == "forced":
        cfg = proc.get("transfer", {})
        rc, fl = correlate_forced_run(p, settle_s=cfg.get("settle_s", 0.0), mode=cfg.get("mode", "trim"),
                                      anti_alias=cfg.get("anti_alias", {"order": 4, "cutoff_hz": 200.0}) or None)
        parts.append("<h2>Transfer-function point (sine correlation)</h2>")
        if rc is None:
            parts.append("<p style='color:#b00'>no point: " + html.escape("; ".join(fl)) + "</p>")
        else:
            from analysis.processing.transfer import assemble_frequency_response

            frd = assemble_frequency_response([rc])
            fl = list(fl) + list(frd.flags)
            q = int(p.run["excitation_harmonic"])
            k = int(np.argmin(np.abs(frd.frequency - (rc.frequency if rc.meta["direction"] == "co" else -rc.frequency))))
            rows = [{"p": pp, "q": q, "ω [ω_r]": float(frd.frequency[k]), "|g| [dB]": float(20 * np.log10(abs(frd.response[pp, q, k]))),
                     "phase [deg]": float(np.rad2deg(np.angle(frd.response[pp, q, k]))), "STD": float(frd.std[pp, q, k])}
                    for pp in range(frd.response.shape[0])]
            parts.append(_table(rows))
            parts.append(f"<p>{rc.window.n_periods} whole periods ({rc.integration_s:.3f} s) at {rc.f0_hz:.5f} Hz; "
                         f"clock timing uncertainty {1e6 * rc.timing_std_s:.0f} µs (in the STD).</p>")
            if fl:
                parts.append("<ul>" + "".join(f"<li>{html.escape(f)}</li>" for f in fl) + "</ul>")
    page = ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>run " + html.escape(data.run_id) + "</title>"
            "<style>body{font-family:sans-serif;margin:2em} td,th{border:1px solid #ccc;padding:3px 6px;font-size:12px}"
            " table{border-collapse:collapse} img{max-width:900px}</style></head><body>" + "".join(parts) + "</body></html>")
    out_html = Path(out_html)
    with atomic_path(out_html) as tmp:
        tmp.write_text(page)
    return out_html
