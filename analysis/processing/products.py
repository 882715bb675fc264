"""Campaign-level figures of the processing stage: measured data with the XHG model beside it.

Each ``make_*`` function writes a fixed list of figures (the workflow's outputs). When the campaign lacks
the runs a figure needs, a placeholder saying so is written (the index then shows what is missing and why)
rather than failing or silently omitting it.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.processing import figures as F
from analysis.processing import model_overlay as mo
from analysis.processing import transfer as tf
from analysis.rigdata.frd import FRD, read_frd
from analysis.report.io import save_figure, write_table

log = logging.getLogger(__name__)

__all__ = ["placeholder", "make_spectra_figures", "make_transfer_figures", "first_mode_from_psd", "coupling_summary"]


def placeholder(path, text: str) -> None:
    """Write a figure that states why the product is missing."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 2))
    ax.axis("off")
    ax.text(0.5, 0.5, text, ha="center", va="center", wrap=True, fontsize=10)
    log.warning("%s: %s", Path(path).name, text)
    save_figure(fig, path)


def _model_settings(proc: dict):
    """The model's numerics for the overlays: Chapter 3's (config ``model``, passed in ``proc["model"]``), else defaults."""
    return mo.model_overlay_settings(proc["model"]) if proc.get("model") else None


def _row(sheet: pd.DataFrame, run_id: str) -> dict:
    return sheet[sheet["run_id"] == run_id].iloc[0].to_dict()


def first_mode_from_psd(spectrum, harmonic: int = 1, band=(0.15, 0.9), min_peak_ratio: float = 1.5) -> float:
    """First-mode frequency (rotor frequencies) from the PSD peak of a harmonic; NaN if no peak stands out.

    The peak of ``f * PSD`` (which flattens the 1/f background) in ``band`` at positive frequency is refined by
    a least-squares Lorentzian plus a ``b / f`` background over ``+-0.12`` around it. Far from stall the mode is
    well damped and buried in the noise (thesis §4.2.2: SNR < 1); if the peak is less than ``min_peak_ratio``
    times the running-median noise floor there, NaN is returned rather than a noise maximum.
    """
    from scipy.optimize import least_squares

    from analysis.processing.spectra import noise_floor

    f = spectrum.frequency
    p = spectrum.psd[harmonic]
    sel = (f >= band[0]) & (f <= band[1])
    f0 = f[sel][np.argmax((p * np.abs(f))[sel])]
    win = (f > f0 - 0.12) & (f < f0 + 0.12) & (f > 0.05)
    fw, pw = f[win], p[win]

    def model(x):
        a, fc, g, b = x
        return a / ((fw - fc) ** 2 + g**2) + b / fw

    x0 = [np.max(pw) * 0.02**2, f0, 0.03, np.min(pw) * fw.min()]
    floor = noise_floor(spectrum, 0.5)[harmonic]
    k0 = int(np.argmin(np.abs(f - f0)))
    if p[k0] < min_peak_ratio * floor[k0]:
        log.info("harmonic %d: no first-mode peak above %.1f x the noise floor in %s", harmonic, min_peak_ratio, band)
        return float("nan")
    try:
        r = least_squares(lambda x: np.log(np.maximum(model(x), 1e-300)) - np.log(pw), x0,
                          bounds=([0, f0 - 0.1, 1e-3, 0], [np.inf, f0 + 0.1, 0.3, np.inf]))
        return float(r.x[1])
    except ValueError:
        return float(f0)


def make_spectra_figures(inputs: dict, outputs: list, sheet: pd.DataFrame, proc: dict, snr_table=None) -> dict:
    """Figs 4.15, 4.16, 4.17, 5.3, 5.4 from the selected runs' spectra. Returns a summary (SNR, first mode).

    ``snr_table``: CSV path for the §4.2.2 SNR per harmonic (1, 2, 3 omega_r excluded) of the selected runs.
    """
    from analysis.processing.spectra import snr
    from analysis.processing.stages import load_spectrum

    out = dict(zip(["fig_4_15", "fig_4_16", "fig_4_17", "fig_5_3", "fig_5_4"], outputs))
    spec = {k: load_spectrum(v) for k, v in inputs.items()}
    for k in [k for k, v in spec.items() if v.meta.get("unusable")]:
        log.error("spectrum %s (%s) skipped: unusable run (%s)", k, spec[k].meta.get("run_id"), spec[k].meta["unusable"])
        del spec[k]
    summary = {}
    d = spec.get("psd_distorted")
    u = spec.get("psd_uniform")
    if d is not None:
        save_figure(F.fig_psds({"distorted": d}, title="PSDs of δφ̃0..δφ̃3, 1.9 dynamic head distortion (+f solid, −f dashed)"),
                    out["fig_4_15"])
        summary["snr_distorted"] = snr(d).tolist()
        summary["first_mode_distorted"] = first_mode_from_psd(d)
    else:
        placeholder(out["fig_4_15"], "no open-loop noise run with the main distortion in this campaign")
    if u is not None:
        save_figure(F.fig_psds({"uniform": u}, title="Uniform flow PSDs of δφ̃0..δφ̃3"), out["fig_4_16"])
        summary["snr_uniform"] = snr(u).tolist()
        summary["first_mode_uniform"] = first_mode_from_psd(u)
    else:
        placeholder(out["fig_4_16"], "no open-loop uniform-flow noise run in this campaign")
    if d is not None:
        meta = d.meta
        row = _row(sheet, meta["run_id"])
        _, lin = mo.linear_model(proc.get("compressor", "config/compressors/mit_three_stage.yaml"), row["distortion_magnitude"],
                                 row["distortion_extent_deg"], row["mean_flow"], center_deg=180.0 + float(row.get("screen_angle_deg", 0.0)),
                                 settings=_model_settings(proc))
        w = np.logspace(-2, np.log10(2.0), 200)
        s_model = mo.model_process_noise_psd(lin, w, 1)
        save_figure(F.fig_psd_model(d, w, s_model, harmonic=1), out["fig_4_17"])
    else:
        placeholder(out["fig_4_17"], "no open-loop noise run with the main distortion in this campaign")
    if snr_table:
        from analysis.processing.spectra import snr as _snr

        rows = []
        for key, sp in spec.items():
            vals = _snr(sp)
            rows.append({"selection": key, "run_id": sp.meta.get("run_id"), **{f"snr_{n}": float(v) for n, v in enumerate(vals)},
                         **{f"snr_{n}_dB": float(10 * np.log10(max(v, 1e-12))) for n, v in enumerate(vals)},
                         "first_mode_psd": first_mode_from_psd(sp)})
        write_table(pd.DataFrame(rows), snr_table)
    df, hf = spec.get("psd_df"), spec.get("psd_hf")
    if df is not None:
        save_figure(F.fig_psds({"DF closed loop": df}, overlay={"open loop": d} if d is not None else None, fmax=1.1,
                               title="Closed-loop PSDs, DF controller (dotted: open loop)"), out["fig_5_3"])
    else:
        placeholder(out["fig_5_3"], "no closed-loop DF noise run in this campaign")
    if df is not None and hf is not None:
        save_figure(F.fig_psd_difference(hf, df), out["fig_5_4"])
    else:
        placeholder(out["fig_5_4"], "the campaign lacks an HF or a DF closed-loop noise run")
    return summary


def _model_for(meta: dict, proc: dict, omega: np.ndarray):
    _, lin = mo.linear_model(proc.get("compressor", "config/compressors/mit_three_stage.yaml"), meta["distortion_magnitude"],
                             meta["distortion_extent_deg"], meta["mean_flow"], center_deg=180.0 + float(meta.get("screen_angle_deg", 0.0)),
                             settings=_model_settings(proc))
    return omega, mo.model_transfer(lin, omega)


def _plant_points_only(frd):
    """The frequencies of a closed-loop FRD at which it estimates the open-loop plant (None if there are none)."""
    mask = tf.plant_frequency_mask(frd.frequency, frd.metadata)
    if not mask.any():
        log.warning("%s: no complete reference set; not shown as an open-loop plant estimate", frd.metadata.get("opset"))
        return None
    sub = lambda a: None if a is None else a[..., mask]  # noqa: E731
    return FRD(frd.frequency[mask], frd.response[..., mask], frd.std[..., mask], dict(frd.metadata),
               conjugate=sub(frd.conjugate), conjugate_std=sub(frd.conjugate_std), separable=sub(frd.separable),
               flags=list(frd.flags))


def make_transfer_figures(frd_dir, selection: dict, outputs: list, proc: dict) -> None:
    """Figs 4.18-4.21 (full G at the main opset), 4.23-4.26 (g_qq at the operating points), 5.6, C.4."""
    names = ["fig_4_18", "fig_4_19", "fig_4_20", "fig_4_21", "fig_4_23", "fig_4_24", "fig_4_25", "fig_4_26", "fig_5_6", "fig_C_4"]
    out = dict(zip(names, outputs))
    frd_dir = Path(frd_dir)
    def load(n):
        if not n:
            return None
        f = read_frd(frd_dir / f"{n}.npz")
        if f.frequency.size == 0:
            log.error("FRD %s is empty: %s", n, f.metadata.get("empty"))
            return None
        return f

    omega = np.linspace(-3.0, 3.0, int(proc.get("figures", {}).get("model_points", 161)))
    main = load(selection.get("tf_main"))
    uni_overlay = load(selection.get("tf_uniform_overlay"))
    blocks = {"fig_4_18": [(0, 0), (0, 1), (1, 0), (1, 1)], "fig_4_19": [(0, 2), (0, 3), (1, 2), (1, 3)],
              "fig_4_20": [(2, 0), (2, 1), (3, 0), (3, 1)], "fig_4_21": [(2, 2), (2, 3), (3, 2), (3, 3)]}
    if main is not None:
        model = _model_for(main.metadata, proc, omega)
        t = f"φ = {main.metadata['mean_flow']:.3f}, {main.metadata['distortion']} ({main.metadata['flow_label']})"
        for k, pairs in blocks.items():
            save_figure(F.fig_transfer_block(main, pairs, model=model, uniform=uni_overlay, title=t), out[k])
    else:
        for k in blocks:
            placeholder(out[k], "no open-loop forced runs with the main distortion in this campaign")
    ops = selection.get("tf_operating_points", [])
    frds = [f for f in (load(n) for n in ops) if f is not None]
    labels = [f"{f.metadata['flow_label']} (φ={f.metadata['mean_flow']:.3f})" for f in frds]
    # the thesis's bottom row (phi_stall - 0.4 %): closed-loop sets of the main distortion, plant points only
    main_dist = proc.get("main_distortion", "d19")
    for n in selection.get("tf_closed_loop", []):
        f = load(n)
        if f is None or f.metadata.get("distortion") != main_dist:
            continue
        plant = _plant_points_only(f)
        if plant is not None:
            frds.append(plant)
            labels.append(f"{f.metadata['flow_label']} {f.metadata.get('controller')} (φ={f.metadata['mean_flow']:.3f})\n"
                          "open-loop G = G2 G1⁻¹")
    models = [_model_for(f.metadata, proc, omega) for f in frds]
    for q, k in zip(range(4), ("fig_4_23", "fig_4_24", "fig_4_25", "fig_4_26")):
        if frds:
            save_figure(F.fig_transfer_operating_points(frds, labels, q, q, models=models), out[k])
        else:
            placeholder(out[k], "no open-loop forced runs with the main distortion in this campaign")
    _fig_5_6(load, selection, proc, omega, out["fig_5_6"])
    save_figure(F.fig_fir_filters(), out["fig_C_4"])


def coupling_summary(frd) -> dict:
    """Off-diagonal against diagonal magnitudes of a measured G (Fig. 5.6, §5.4).

    Returns
    -------
    dict
        ``diagonal_max_db`` / ``off_diagonal_max_db``: largest ``20 log10 |g_pq|`` with ``p == q`` / ``p != q``;
        ``off_diagonal_over_diagonal_max_db``: largest ``|g_pq(w)| / |g_qq(w)|`` (same input and frequency, dB);
        ``off_diagonal_median_over_std``: median ``|g_pq| / STD(g_pq)`` (``p != q``; a zero response measured with
        complex Gaussian errors gives ``sqrt(ln 2) = 0.83``); ``off_diagonal_beyond_3std`` / ``off_diagonal_points``:
        how many off-diagonal points exceed three STDs, of how many; ``per_entry_max_db``: (4, 4) list, NaN where
        nothing was measured.
    """
    g = np.asarray(frd.response)
    n = min(g.shape[0], g.shape[1])
    eye = np.eye(g.shape[0], g.shape[1], dtype=bool)[:, :, None] & np.ones(g.shape, bool)
    ok = np.isfinite(g)
    mag = np.where(ok, np.abs(np.where(ok, g, 0)), np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        db = 20 * np.log10(mag)
        diag = np.stack([mag[q, q] for q in range(n)])                         # (n, n_freq), |g_qq|
        ratio = mag[:, :n] / diag[None, :, :]
        std = np.asarray(frd.std) if frd.std is not None else np.full(g.shape, np.nan)
        over_std = mag / std
    off = ok & ~eye
    off_ratio = ratio[off[:, :n] & np.isfinite(ratio)]
    off_std = over_std[off & np.isfinite(over_std)]
    per_entry = np.where(ok.any(axis=2), np.nanmax(np.where(ok, db, -np.inf), axis=2), np.nan)
    return {"diagonal_max_db": float(np.nanmax(np.where(ok & eye, db, np.nan))) if (ok & eye).any() else float("nan"),
            "off_diagonal_max_db": float(np.nanmax(np.where(off, db, np.nan))) if off.any() else float("nan"),
            "off_diagonal_over_diagonal_max_db": float(20 * np.log10(off_ratio.max())) if off_ratio.size else float("nan"),
            "off_diagonal_median_over_std": float(np.median(off_std)) if off_std.size else float("nan"),
            "off_diagonal_beyond_3std": int(np.sum(off_std > 3)), "off_diagonal_points": int(off_std.size),
            "per_entry_max_db": per_entry.tolist()}


def _coupling_note(frd) -> str:
    c = coupling_summary(frd)
    m = frd.metadata
    return (f"{m.get('flow_label', '')} (φ={m['mean_flow']:.3f}): diag max {c['diagonal_max_db']:+.1f} dB; off-diag max "
            f"{c['off_diagonal_max_db']:+.1f} dB, ≤ {c['off_diagonal_over_diagonal_max_db']:+.1f} dB re g_qq; median |g|/STD "
            f"{c['off_diagonal_median_over_std']:.2f} (noise: 0.83); > 3 STD: {c['off_diagonal_beyond_3std']} of "
            f"{c['off_diagonal_points']}")


def _fig_5_6(load, selection: dict, proc: dict, omega, path) -> None:
    """Fig. 5.6: the full uniform-flow G near the stall point and at the next flow, model and STDs, the off-diagonal
    numbers of every set at those flows (amplitude variants included) under the panels."""
    frds = [f for f in (load(n) for n in selection.get("tf_fig_5_6", [])) if f is not None]
    if not frds:
        placeholder(path, "no uniform-flow open-loop forced runs on the design rig in this campaign")
        return
    variants = [f for f in (load(n) for n in selection.get("tf_fig_5_6_variants", [])) if f is not None]
    labels = [f"{f.metadata.get('flow_label', '')} (φ = {f.metadata['mean_flow']:.3f})" for f in frds]
    models = [_model_for(f.metadata, proc, omega) for f in frds]
    notes = [_coupling_note(f) for f in frds + variants]
    for line in notes:
        log.info("fig_5_6: %s", line)
    notes.append("linear XHG model in uniform flow: no coupling (off-diagonal g_pq = 0)")
    save_figure(F.fig_transfer_magnitudes(frds, labels, models=models, notes=notes,
                                          title="Uniform flow: |g_pq|, measured (one-STD bars) and XHG model"), path)


# ---------------------------------------------------------------------------------------------- steady state
def _op(proc, magnitude, extent, mean_flow, screen=0.0):
    return mo.linear_model(proc.get("compressor", "config/compressors/mit_three_stage.yaml"), magnitude, extent, mean_flow,
                           center_deg=180.0 + screen, settings=_model_settings(proc))[0]


def make_steady_figures(interim_paths: list, sheet: pd.DataFrame, outputs: list, proc: dict) -> dict:
    """Figs 4.1, 4.2, 4.3, 4.6 (profiles from scans with the screen rotated) and 4.7, 4.8 (speed lines)."""
    import matplotlib.pyplot as plt

    from analysis.processing import steady as st
    from analysis.processing.ingest import read_interim
    from analysis.processing.stages import rig_settings

    out = dict(zip(["fig_4_1", "fig_4_2", "fig_4_3", "fig_4_6", "fig_4_7", "fig_4_8"], outputs))  # 4.7/4.8: *_experiment files
    rig = rig_settings(proc)
    datas = [read_interim(p) for p in interim_paths]
    u_w_nom = float(proc.get("nominal_wheel_speed_m_s", 72.0))
    main = proc.get("main_distortion", "d19")
    prof_runs = [d for d in datas if len(d.scans) > 1 and d.run.get("distortion") == main]
    summary = {}
    th = np.linspace(0, 360, 361)
    if prof_runs:
        d = prof_runs[0]
        row = d.run
        base = float(row.get("screen_angle_deg", 0.0))
        P = st.profiles_from_scans(d.scans, rig, u_w_nom, base)
        op = _op(proc, row["distortion_magnitude"], row["distortion_extent_deg"], row["mean_flow"], base)
        x_m = rig["x_m"]
        thr = np.deg2rad(th + base)
        ps_model = op.static_pressure_at(thr, x_m)
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(P.theta_static, P.static - P.static.mean(), "o", ms=3, label="experiment")
        ax.plot(th, ps_model - ps_model.mean(), "-", label="XHG")
        ax.axvline(120, ls=":", color="k"); ax.axvline(240, ls=":", color="k")
        ax.set_xlabel("θ [deg]"); ax.set_ylabel("δp_s at x_m [ρu_w²]"); ax.legend(); ax.grid(alpha=0.3)
        ax.set_title(f"Static pressure at x = x_m, φ = {row['mean_flow']:.3f}, {main}")
        save_figure(fig, out["fig_4_1"])
        flow_model = op.flow_at(thr, x_m)
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(P.theta_pitot, P.flow, "o", ms=3, label="experiment (Pitot)")
        ax.plot(th, flow_model, "-", label="XHG")
        ax.set_xlabel("θ [deg]"); ax.set_ylabel("φ at x_m"); ax.legend(); ax.grid(alpha=0.3)
        save_figure(fig, out["fig_4_2"])
        pt_model = op.inlet_total_pressure_at(thr)
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(P.theta_pitot, P.total, "o", ms=3, label="total (Pitot)")
        ax.plot(P.theta_static, P.static, "s", ms=3, label="static at x_m")
        ax.plot(P.theta_exit, P.exit_static - P.exit_static.mean(), "^", ms=3, label="p_s4 − mean")
        ax.plot(th, pt_model, "-", label="XHG total")
        ax.plot(th, ps_model, "--", label="XHG static")
        ax.set_xlabel("θ [deg]"); ax.set_ylabel("pressure [ρu_w²]"); ax.legend(fontsize=8); ax.grid(alpha=0.3)
        save_figure(fig, out["fig_4_3"])
        far = np.sqrt(2 * np.clip(P.total - P.far_static, 0, None))
        v_exp = st.tangential_velocity(P.theta_pitot, P.flow, far)
        far_m = np.sqrt(2 * np.clip(pt_model - (op.inlet_total_pressure[0] - 0.5 * op.mean_flow**2), 0, None))
        v_mod = st.tangential_velocity(th, flow_model, far_m)
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
        a1.plot(P.theta_pitot, P.flow - far, "o", ms=3, label="φ(x_m) − φ_far (experiment)")
        a1.plot(th, flow_model - far_m, "-", label="XHG")
        a2.plot(P.theta_pitot, v_exp, "o", ms=3, label="experiment (from irrotational part)")
        a2.plot(th, v_mod, "-", label="XHG (same procedure)")
        a1.set_ylabel("irrotational axial part"); a2.set_ylabel("tangential velocity [u_w]"); a2.set_xlabel("θ [deg]")
        for a in (a1, a2):
            a.legend(fontsize=8); a.grid(alpha=0.3)
        save_figure(fig, out["fig_4_6"])
        summary["profile_run"] = d.run_id
    else:
        for k in ("fig_4_1", "fig_4_2", "fig_4_3", "fig_4_6"):
            placeholder(out[k], f"no steady profile run (scans with the screen rotated) with distortion {main}")
    # speed lines
    points = []
    for d in datas:
        if len(d.scans) != 1:
            continue
        u_w = 2 * np.pi * rig["mean_radius_m"] * d.rotor_hz if d.records else u_w_nom
        pt = st.speed_line_point(d.scans[0], u_w)
        points.append({"run_id": d.run_id, "distortion": d.run.get("distortion"), **pt})
    pts = pd.DataFrame(points)
    comp_yaml = proc.get("compressor", "config/compressors/mit_three_stage.yaml")
    for key, dist in (("fig_4_7", "d08"), ("fig_4_8", "d19")):
        sub = pts[pts["distortion"] == dist] if len(pts) else pts
        uni = pts[pts["distortion"] == "uniform"] if len(pts) else pts
        if len(sub) == 0:
            placeholder(out[key], f"no speed-line (steady) runs with distortion {dist}")
            continue
        r0 = sheet[sheet["distortion"] == dist].iloc[0]
        fig, ax = plt.subplots(figsize=(7, 4.5))
        ax.plot(sub["mean_flow"], sub["psi"], "o", label=f"experiment, {dist}")
        if len(uni):
            ax.plot(uni["mean_flow"], uni["psi"], "s", mfc="none", label="experiment, uniform")
        phis = np.linspace(max(0.40, sub["mean_flow"].min() - 0.01), sub["mean_flow"].max() + 0.01, 12)
        psi_m = []
        for ph in phis:
            try:
                psi_m.append(_op(proc, r0["distortion_magnitude"], r0["distortion_extent_deg"], float(ph)).pressure_rise("area"))
            except Exception as exc:  # noqa: BLE001 - model may not converge far left of the peak
                log.warning("model speed line at phi=%.3f: %s", ph, exc)
                psi_m.append(np.nan)
        ax.plot(phis, psi_m, "-", label="XHG (area-averaged inlet p_t)")
        import yaml

        cc = yaml.safe_load(Path(comp_yaml).read_text())["characteristics"]["psi"]
        ax.plot(phis, np.polyval(cc, phis), "k--", lw=0.8, label="axisymmetric ψ(φ)")
        ax.set_xlabel("φ"); ax.set_ylabel("ψ (total-to-static)"); ax.legend(fontsize=8); ax.grid(alpha=0.3)
        save_figure(fig, out[key])
    summary["speed_line_points"] = points
    return summary


# ---------------------------------------------------------------------------------------------- stall runs
def prestall_analysis(p, k: int, cfg: dict):
    """Time origin at stall onset, ramp-detrended perturbations and harmonics, phase speeds (Figs 4.12-4.14).

    Returns (tau (n,), dphi (n, 16), harmonics at the compressor face (n, 4), {n: phase speed in omega_r}).
    The slow throttle ramp is removed with a running mean over 5 rotor revolutions; phase speeds are least
    squares over ``phase_window_tau`` (thesis: -15 < tau < -5).
    """
    from scipy.ndimage import uniform_filter1d

    from analysis.processing import harmonics as hm

    tau = p.tau - p.tau[k]
    half = max(1, k // 2)
    dphi = p.phi - np.nanmedian(p.phi[:half], axis=0)
    nwin = max(3, int(5 / p.f_rotor_hz * p.fs))
    dphi = dphi - uniform_filter1d(np.nan_to_num(dphi), nwin, axis=0)
    w = cfg.get("phase_window_tau", [-15.0, -5.0])
    h_face = p.harmonics - uniform_filter1d(np.nan_to_num(p.harmonics.real), nwin, axis=0) - 1j * uniform_filter1d(
        np.nan_to_num(p.harmonics.imag), nwin, axis=0)
    speeds = {}
    for n in (1, 2, 3):
        try:
            speeds[n] = hm.phase_speed(h_face[:, n], tau, n, window=tuple(w))
        except Exception as exc:  # noqa: BLE001
            log.warning("phase speed of harmonic %d: %s", n, exc)
    return tau, dphi, h_face, speeds


def hotwire_to_orifice_ratio(steady_interim_paths: list, calibration_json, proc: dict) -> dict:
    """Ratio of the orifice-plate mean flow to the hot-wires' annulus mean, per distortion (steady runs).

    In distorted flow the 16 midspan hot-wires' mean at x_m is not the mass-flow coefficient (a few per cent
    high for the 1.9 dynamic head screen); the steady speed-line runs record both, so stall-run flows measured
    with the hot-wires are referred to the orifice plate (the thesis's mass-flow measurement) by this ratio.
    """
    from analysis.processing import steady as st
    from analysis.processing.calibration import apply_calibration
    from analysis.processing.ingest import read_interim
    from analysis.processing.pipeline import load_calibration
    from analysis.processing.stages import _temperature_factor, record_temperature, rig_settings

    rig = rig_settings(proc)
    fits = load_calibration(calibration_json)
    ratios: dict = {}
    for path in steady_interim_paths:
        d = read_interim(path)
        if len(d.scans) != 1 or not d.records:
            continue
        r = d.records[0]
        v = r.voltage * _temperature_factor(record_temperature(d, 0), rig["hotwire"])
        a = apply_calibration(v, fits, exclude=d.dead_wires)
        u_w = 2 * np.pi * rig["mean_radius_m"] * d.rotor_hz
        phi_hw = np.nanmean(np.nanmean(a.velocity[:, a.valid], axis=0)) / u_w
        phi_or = st.speed_line_point(d.scans[0], u_w)["mean_flow"]
        ratios.setdefault(d.run.get("distortion"), []).append(phi_or / phi_hw)
    return {k: float(np.mean(v)) for k, v in ratios.items()}


def make_stall_figures(processed_paths: list, sheet: pd.DataFrame, selection: dict, outputs: dict, proc: dict,
                       flow_reference: dict | None = None) -> dict:
    """Figs 4.10, 4.12, 4.13, 4.14 (main stall run) and Table 4.1 (all stall runs, model column beside).

    ``outputs``: ``figures`` (4 paths), ``table`` (Table 4.1, per distortion and controller) and, optional,
    ``runs_table``: the detected stalling flow of every stall run (open and closed loop; columns ``run_id,
    distortion, controller, phi_stall_experiment, stalled, t_stall_s, hotwire_mean_at_stall, orifice_over_hotwire``),
    which Table 5.2's "simulated rig" column reads.

    ``flow_reference``: {distortion: orifice/hot-wire mean-flow ratio} from :func:`hotwire_to_orifice_ratio`;
    distortions without steady runs keep the hot-wire mean (reported in the table).
    """
    from analysis.processing import harmonics as hm
    from analysis.processing import steady as st
    from analysis.processing.pipeline import read_processed
    from analysis.processing.stages import stall_index

    cfg = proc.get("stall", {})
    limit = float(cfg.get("limit", proc.get("spectra", {}).get("stall_limit", 0.15)))
    figs = dict(zip(["fig_4_10", "fig_4_12", "fig_4_13", "fig_4_14"], outputs["figures"]))
    runs = {Path(p).stem: p for p in processed_paths}
    rows, summary = [], {"phase_speeds": {}}
    comp_yaml = proc.get("compressor", "config/compressors/mit_three_stage.yaml")
    model_cache = {}
    for rid, path in runs.items():
        p = read_processed(path)
        k = stall_index(p, limit)
        phi_mean = p.mean_phi.mean() + np.real(p.harmonics_xm[:, 0])
        res = st.stall_flow_from_run(phi_mean, p.fs, p.f_rotor_hz, k, hold_revs=float(cfg.get("hold_revs", 20)))
        ratio = (flow_reference or {}).get(p.run["distortion"], 1.0 if p.run["distortion"] == "uniform" else np.nan)
        res["phi_stall_hotwire_mean"] = res["phi_stall"]
        res["phi_stall"] = res["phi_stall"] * ratio if np.isfinite(ratio) else res["phi_stall"]
        key = (p.run["distortion_magnitude"], p.run["distortion_extent_deg"])
        if key not in model_cache:
            try:
                model_cache[key] = mo.model_stall_flow(comp_yaml, *key if key[0] > 0 else (0.0, 120.0),
                                                       settings=_model_settings(proc))
            except Exception as exc:  # noqa: BLE001
                log.warning("model stall point for %s: %s", key, exc)
                model_cache[key] = np.nan
        rows.append({"run_id": rid, "distortion": p.run["distortion"], "controller": p.run["controller"],
                     "phi_stall_experiment": res["phi_stall"], "phi_stall_XHG": model_cache[key], "stalled": res["stalled"],
                     "hotwire_mean_at_stall": res["phi_stall_hotwire_mean"], "orifice_over_hotwire": ratio,
                     "t_stall_s": res["t_stall_s"]})
    table = pd.DataFrame(rows)
    if len(table):
        ref = table.loc[(table["distortion"] == "uniform") & (table["controller"] == "none"), "phi_stall_experiment"]
        ref_m = table.loc[(table["distortion"] == "uniform"), "phi_stall_XHG"]
        r_e = float(ref.mean()) if len(ref) else 0.460
        r_m = float(ref_m.mean()) if len(ref_m) else 0.460
        table["experiment_change_pct"] = 100 * (table["phi_stall_experiment"] / r_e - 1)
        table["XHG_change_pct"] = 100 * (table["phi_stall_XHG"] / r_m - 1)
        agg = table.groupby(["distortion", "controller"], as_index=False).agg(
            phi_stall_experiment=("phi_stall_experiment", "mean"), experiment_runs=("run_id", "count"),
            phi_stall_XHG=("phi_stall_XHG", "first"), experiment_change_pct=("experiment_change_pct", "mean"),
            XHG_change_pct=("XHG_change_pct", "first"))
    else:
        agg = pd.DataFrame(columns=["distortion", "controller", "phi_stall_experiment", "phi_stall_XHG"])
    write_table(agg, outputs["table"])
    summary["table_4_1"] = agg.to_dict(orient="records")
    if outputs.get("runs_table"):
        cols = ["run_id", "distortion", "controller", "phi_stall_experiment", "stalled", "t_stall_s",
                "hotwire_mean_at_stall", "orifice_over_hotwire"]
        write_table(table.reindex(columns=cols), outputs["runs_table"], markdown=False)
    main = selection.get("stall_main")
    if not main or main not in runs:
        for k in figs:
            placeholder(figs[k], "no open-loop stall run with the main distortion in this campaign")
        return summary
    p = read_processed(runs[main])
    k = stall_index(p, limit)
    if k is None:
        for kk in figs:
            placeholder(figs[kk], f"stall run {main} did not stall (|δφ| never exceeded {limit})")
        return summary
    tau, dphi, h_face, speeds = prestall_analysis(p, k, cfg)
    w = cfg.get("phase_window_tau", [-15.0, -5.0])
    summary["phase_speeds"] = speeds
    summary["stall_main"] = main
    save_figure(F.fig_stall_inception(tau, np.where(p.valid, dphi, np.nan), p.sensor_angles_deg,
                                      speed_lines=[(0.0, speeds.get(1, 0.4))] if 1 in speeds else None), figs["fig_4_12"])
    pre = (tau > -200) & (tau < w[1])
    std_pos, std_neg = hm.perturbation_std_by_sign(dphi[pre])
    # model envelope of the first mode at the stall point's operating point
    try:
        row = p.run
        phi_model = float(table.loc[table["run_id"] == main, "phi_stall_XHG"].iloc[0])
        settings = _model_settings(proc)
        op, lin = mo.linear_model(comp_yaml, row["distortion_magnitude"], row["distortion_extent_deg"], phi_model + 0.002,
                                  center_deg=180.0 + float(row.get("screen_angle_deg", 0.0)), settings=settings)
        mode = mo.first_mode(lin, settings.max_harmonic if settings is not None else 3)
        v = mo.mode_shape_real_layout(lin, mode, n_max=7)
        thg = np.linspace(0, 360, 181)
        waves, env = hm.wave_envelope(v, thg, 5)
        scale = np.nanmax(std_neg) / env.max()
        save_figure(F.fig_envelope(thg, waves / env.max(), env / env.max(),
                                   measured=(p.sensor_angles_deg, np.sqrt(0.5 * (std_pos**2 + std_neg**2)) / np.nanmax(std_neg))),
                    figs["fig_4_10"])
        envelope = (thg, env * scale)
        summary["model_first_mode_at_stall"] = float(mode.frequency)
    except Exception as exc:  # noqa: BLE001
        log.warning("model envelope: %s", exc)
        placeholder(figs["fig_4_10"], f"model envelope unavailable: {exc}")
        envelope = None
    save_figure(F.fig_std_by_sign(p.sensor_angles_deg, std_pos, std_neg, envelope=envelope), figs["fig_4_13"])
    sel = (tau > min(-40.0, w[0] - 5.0)) & (tau < 5)  # show the whole phase-fit window
    save_figure(F.fig_harmonics_prestall(tau[sel], h_face[sel][:, :4], window=tuple(w), speeds=speeds), figs["fig_4_14"])
    return summary
