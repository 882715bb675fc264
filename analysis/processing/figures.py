"""Figures of the measurement-processing stage (thesis Chapter 4, §5.3, App. C), model beside data.

Plot functions take data objects and return a :class:`matplotlib.figure.Figure` built with
:mod:`analysis.report.plots` (no pyplot); saving is done by the caller (:mod:`analysis.processing.steps`) with
:func:`analysis.report.plots.save_figure` (atomic). Frequencies in rotor frequencies, magnitudes in dB
(``20 log10 |g|``, PSDs ``10 log10``), phases in degrees, angles around the annulus in degrees.
"""

from __future__ import annotations

import numpy as np

from analysis.report.plots import (
    axes_note,
    db_magnitude,
    db_power,
    figure,
    finish_axes,
    memoise_passes,
    new_figure,
    panel_title,
    phase_axis,
    shade_sector,
    tight_layout,
)

__all__ = [
    "fig_psds",
    "fig_psd_model",
    "fig_transfer_block",
    "fig_transfer_operating_points",
    "fig_fir_filters",
    "fig_stall_inception",
    "fig_std_by_sign",
    "fig_harmonics_prestall",
    "fig_calibration",
    "fig_psd_difference",
    "fig_transfer_magnitudes",
    "fig_envelope",
    "coupling_note",
    "fig_static_pressure_profile",
    "fig_flow_profile",
    "fig_pressure_profiles",
    "fig_tangential_velocity",
    "fig_speed_line",
]


def fig_psds(
    spectra: dict, *, fmax: float = 1.6, title: str = "", overlay: dict | None = None, overlay_label: str = ""
):
    """PSDs of harmonics 0..3: positive frequencies solid, negative dashed (Figs 4.15, 4.16, 5.3).

    Parameters
    ----------
    spectra : dict of {str: Spectrum}
        Label -> spectrum (``psd`` shape (4, n_freq) of harmonics n = 0..3, ``frequency`` signed, rotor
        frequencies).
    fmax : float
        Right end of the |frequency| axis, rotor frequencies.
    title : str
        Title above the top panel.
    overlay : dict of {str: Spectrum}, optional
        Drawn dotted at positive frequencies (e.g. open loop under closed loop).
    overlay_label : str
        Unused (the overlay's labels are its keys); kept for callers.

    Returns
    -------
    Figure
        Four panels (harmonic n = 0..3), PSD in dB (saved by the caller, :func:`analysis.report.plots.save_figure`).
    """
    fig, axes = new_figure(4, 1, figsize=(7, 9), sharex=True)
    for n, ax in enumerate(axes):
        for label, s in spectra.items():
            f = s.frequency
            pos, neg = f > 0, f < 0
            (line,) = ax.plot(f[pos], db_power(s.psd[n, pos]), "-", lw=1, label=f"{label} +f")
            ax.plot(-f[neg], db_power(s.psd[n, neg]), "--", lw=1, color=line.get_color(), label=f"{label} -f")
        for label, s in (overlay or {}).items():
            f = s.frequency
            pos = f > 0
            ax.plot(f[pos], db_power(s.psd[n, pos]), ":", lw=1, color="0.4", label=f"{label} +f")
        ax.set_xlim(0, fmax)
        ax.set_ylabel(f"PSD δφ̃{n} [dB]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=2)
    axes[-1].set_xlabel("|frequency| [rotor frequencies]")
    panel_title(axes[0], title)
    return memoise_passes(fig)


def fig_psd_difference(hf, df, *, fmax: float = 1.1):
    """Delta|PSD_n| = |PSD_n^HF| - |PSD_n^DF| in dB at positive frequencies (Fig. 5.4, Eq. 5.9).

    Parameters
    ----------
    hf, df : Spectrum
        Closed-loop spectra with the HF and the DF controller (``psd`` shape (4, n_freq)); ``df`` is interpolated
        onto ``hf``'s frequencies (rotor frequencies).
    fmax : float
        Highest frequency drawn, rotor frequencies.

    Returns
    -------
    Figure
        Four panels (harmonic n = 0..3), difference in dB (saved by the caller, :func:`analysis.report.plots.save_figure`).
    """
    fig, axes = new_figure(4, 1, figsize=(7, 8), sharex=True)
    f = hf.frequency
    pos = (f > 0) & (f <= fmax)
    dfi = np.interp(f, df.frequency, np.zeros_like(df.frequency))  # noqa: F841 (same grid expected)
    for n, ax in enumerate(axes):
        d = db_power(hf.psd[n]) - db_power(np.interp(f, df.frequency, df.psd[n]))
        ax.plot(f[pos], d[pos], lw=1)
        ax.axhline(0, color="k", lw=0.5)
        ax.set_ylabel(f"Δ|PSD{n}| [dB]")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("frequency [rotor frequencies]")
    panel_title(axes[0], "HF − DF (positive: DF attenuates more)")
    return memoise_passes(fig)


def fig_psd_model(spectrum, model_freq, model_psd, *, harmonic: int = 1, scale_to: tuple[float, float] = (0.05, 0.3)):
    """Measured vs analytical PSD of one harmonic on a logarithmic frequency axis (Fig. 4.17).

    The analytical PSD (white process noise of unknown intensity) is scaled to the measurement by the median
    ratio over ``scale_to`` (rotor frequencies); a 20 dB/decade reference line is drawn.

    Parameters
    ----------
    spectrum : Spectrum
        The measured spectrum (``psd`` shape (4, n_freq), signed rotor frequencies); positive frequencies drawn.
    model_freq : (n_model,) array
        Frequencies of the model PSD, rotor frequencies.
    model_psd : (n_model,) array
        Analytical PSD of the harmonic (:func:`analysis.processing.model_overlay.model_process_noise_psd`).
    harmonic : int
        The flow harmonic n drawn.
    scale_to : (float, float)
        Band (rotor frequencies) over which the model is scaled to the measurement.

    Returns
    -------
    Figure
        One semilog panel, PSD in dB (saved by the caller, :func:`analysis.report.plots.save_figure`).
    """
    f = spectrum.frequency
    pos = f > 0
    meas = spectrum.psd[harmonic, pos]
    fm = np.asarray(model_freq)
    band = (f[pos] >= scale_to[0]) & (f[pos] <= scale_to[1])
    mi = np.interp(f[pos][band], fm, model_psd)
    k = np.median(meas[band] / np.maximum(mi, 1e-300)) if band.any() else 1.0
    fig, ax = new_figure(figsize=(7, 4.5))
    ax.semilogx(f[pos], db_power(meas), lw=1, label="experiment")
    ax.semilogx(fm, db_power(k * np.asarray(model_psd)), lw=1.5, label="XHG model, white δp_t1 (scaled)")
    ref = f[pos][(f[pos] > 0.02) & (f[pos] < 2)]
    if ref.size:
        y0 = db_power(np.interp(0.1, f[pos], meas))
        ax.semilogx(ref, y0 - 20 * np.log10(ref / 0.1), "k--", lw=0.8, label="−20 dB/decade")
    ax.set_xlabel("frequency [rotor frequencies]")
    ax.set_ylabel(f"PSD δφ̃{harmonic} [dB]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return memoise_passes(fig)


def _mag_phase(ax_m, ax_p, freq, g, std=None, *, style="o", label=None, color=None, ms=3):
    g = np.asarray(g)
    ok = np.isfinite(g)
    mag = db_magnitude(g[ok])
    if style == "o":
        if std is not None:
            s = np.asarray(std)[ok]
            lo = 20 * np.log10(np.maximum(np.abs(g[ok]) - s, 1e-6))
            hi = 20 * np.log10(np.abs(g[ok]) + s)
            ax_m.errorbar(freq[ok], mag, yerr=[mag - lo, hi - mag], fmt="o", ms=ms, lw=0.6, label=label, color=color)
        else:
            ax_m.plot(freq[ok], mag, "o", ms=ms, label=label, color=color)
        ax_p.plot(freq[ok], np.rad2deg(np.angle(g[ok])), "o", ms=ms, color=color)
    else:
        ax_m.plot(freq[ok], mag, style, lw=1.2, label=label, color=color)
        ax_p.plot(freq[ok], np.rad2deg(np.angle(g[ok])), style, lw=1.0, color=color)


def fig_transfer_block(frd, pairs, *, model=None, uniform=None, title: str = "", fmax: float = 3.0):
    """Four transfer functions g_pq with magnitude above phase (Figs 4.18-4.21).

    Parameters
    ----------
    frd : analysis.rigdata.frd.FRD
        The measured set (``response``, ``std`` shape (4, 4, n_freq), signed rotor frequencies): dots with one-STD
        bars.
    pairs : list of 4 (int, int)
        The (output p, input q) harmonic pairs of the four panels, row by row.
    model : (array, array), optional
        ``(omega, G)``: the model on ``omega`` (rotor frequencies), ``G`` shape (4, 4, n_omega); solid line.
    uniform : analysis.rigdata.frd.FRD, optional
        A uniform-flow set, dashed, on the diagonal entries (p == q) only.
    title : str
        Figure title.
    fmax : float
        The frequency axes span -fmax..fmax, rotor frequencies.

    Returns
    -------
    Figure
        Magnitude (dB) above phase (deg) for each pair (saved by the caller, :func:`analysis.report.plots.save_figure`).
    """
    fig, axes = new_figure(4, 2, figsize=(10, 10), sharex=True)
    for k, (p, q) in enumerate(pairs):
        ax_m = axes[2 * (k // 2), k % 2]
        ax_p = axes[2 * (k // 2) + 1, k % 2]
        if model is not None:
            w, G = model
            _mag_phase(ax_m, ax_p, np.asarray(w), G[p, q], style="-", label="XHG model", color="C0")
        _mag_phase(ax_m, ax_p, frd.frequency, frd.response[p, q], frd.std[p, q], label="experiment", color="C3")
        if uniform is not None and p == q:
            _mag_phase(
                ax_m,
                ax_p,
                uniform.frequency,
                uniform.response[p, q],
                style="--",
                label="uniform flow exp.",
                color="0.4",
            )
        panel_title(ax_m, f"δγ̃{q} → δφ̃{p}", fontsize=9)
        ax_m.set_ylabel("|g| [dB]")
        _style_transfer_axes(ax_m, ax_p, fmax)
    axes[0, 0].legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("frequency [rotor frequencies]")
    fig.suptitle(title, fontsize=10)
    tight_layout(fig, memoise=True)
    return memoise_passes(fig)


def _style_transfer_axes(ax_m, ax_p, fmax: float) -> None:
    """Common styling of a magnitude/phase pair of transfer-function axes over -fmax..fmax."""
    phase_axis(ax_p)
    for ax in (ax_m, ax_p):
        ax.grid(alpha=0.3)
        ax.set_xlim(-fmax, fmax)


def fig_transfer_operating_points(frds: list, labels: list, p: int, q: int, *, models=None, fmax: float = 3.0):
    """g_pq at several operating points: rows = operating points, columns = magnitude, phase (Figs 4.23-4.26).

    Parameters
    ----------
    frds : list of analysis.rigdata.frd.FRD or None
        One measured set per operating point (``response``, ``std`` shape (4, 4, n_freq)); None: model only.
    labels : list of str
        One row label per set.
    p, q : int
        Output (flow) and input (AGV) harmonic of the transfer function drawn.
    models : list of (array, array) or None, optional
        Per set ``(omega, G)`` of the model, ``G`` shape (4, 4, n_omega) on ``omega`` (rotor frequencies).
    fmax : float
        The frequency axes span -fmax..fmax, rotor frequencies.

    Returns
    -------
    Figure
        One row per operating point: |g_pq| (dB), phase (deg) (saved by the caller, :func:`analysis.report.plots.save_figure`).
    """
    fig, axes = new_figure(len(frds), 2, figsize=(10, 2.8 * len(frds)), squeeze=False)
    for i, (frd, lab) in enumerate(zip(frds, labels)):
        ax_m, ax_p = axes[i]
        if models is not None and models[i] is not None:
            w, G = models[i]
            _mag_phase(ax_m, ax_p, np.asarray(w), G[p, q], style="-", label="XHG model", color="C0")
        if frd is not None:
            _mag_phase(ax_m, ax_p, frd.frequency, frd.response[p, q], frd.std[p, q], label="experiment", color="C3")
        ax_m.set_ylabel(f"{lab}\n|g{p}{q}| [dB]")
        _style_transfer_axes(ax_m, ax_p, fmax)
    axes[0, 0].legend(fontsize=7)
    axes[-1, 0].set_xlabel("frequency [rotor frequencies]")
    axes[-1, 1].set_xlabel("frequency [rotor frequencies]")
    tight_layout(fig, memoise=True)
    return memoise_passes(fig)


def fig_transfer_magnitudes(
    frds: list,
    labels: list,
    *,
    models=None,
    notes: list | None = None,
    title: str = "",
    fmax: float = 3.0,
    floor_db: float | None = None,
):
    """Magnitudes of the full 4x4 G at one or more operating points, model beside the points (Fig. 5.6).

    Parameters
    ----------
    frds : list of analysis.rigdata.frd.FRD
        Measured sets (response/std shape (4, 4, n_freq), signed rotor frequencies): dots with one-STD bars
        (the lower bar clipped at the axis floor where ``|g| <= STD``).
    labels : list of str
        One legend entry per set.
    models : list of (omega, G) or None, optional
        Per set the model's ``G`` (4, 4, n_omega) on ``omega`` (rotor frequencies): solid line where it is
        non-zero; an entry the model predicts identically zero (uniform flow: every off-diagonal one) is
        written "model: 0" in the panel instead.
    notes : list of str, optional
        Lines written under the panels (e.g. the off-diagonal numbers of :func:`coupling_summary`).
    title : str
        Figure title (top left).
    fmax : float
        The frequency axes span -fmax..fmax, rotor frequencies.
    floor_db : float, optional
        Bottom of the magnitude axes (dB); default 10 dB below the smallest measured magnitude.

    Returns
    -------
    Figure
        A 4 x 4 grid of |g_pq| (dB), output p by row, input q by column (saved by the caller, :func:`analysis.report.plots.save_figure`).
    """
    n_out, n_in = frds[0].response.shape[:2]
    fig, axes = new_figure(
        n_out, n_in, figsize=(12, 10 + 0.18 * len(notes or [])), sharex=True, sharey=True, squeeze=False
    )
    colors = ["C3", "C0", "C2", "C1"]
    mags = [np.abs(f.response[np.isfinite(f.response)]) for f in frds]
    lo_all = min((m[m > 0].min() for m in mags if (m > 0).any()), default=1e-3)
    floor = 20 * np.log10(lo_all) - 10 if floor_db is None else floor_db
    hi_all = max((m.max() for m in mags if m.size), default=1.0)
    for w_g in models or []:
        if w_g is not None:
            hi_all = max(hi_all, float(np.abs(np.asarray(w_g[1])).max()))
    top = 20 * np.log10(hi_all) + 5
    for p in range(n_out):
        for q in range(n_in):
            ax = axes[p, q]
            zero_model = False
            for k, frd in enumerate(frds):
                color = colors[k % len(colors)]
                if models is not None and models[k] is not None:
                    w, G = models[k]
                    g_m = np.asarray(G[p, q])
                    if np.all(np.abs(g_m) < 1e-9):
                        zero_model = True
                    else:
                        ax.plot(
                            w,
                            db_magnitude(g_m),
                            "-",
                            lw=1.0,
                            color=color,
                            label=f"model, {labels[k]}" if (p, q) == (0, 0) else None,
                        )
                g = frd.response[p, q]
                ok = np.isfinite(g)
                if not ok.any():
                    continue
                mag = np.abs(g[ok])
                db = db_magnitude(mag)
                if frd.std is not None:
                    s_ = np.asarray(frd.std[p, q])[ok]
                    lo = np.where(mag > s_, 20 * np.log10(np.maximum(mag - s_, 1e-12)), floor)
                    hi = 20 * np.log10(mag + s_)
                    ax.errorbar(
                        frd.frequency[ok],
                        db,
                        yerr=[db - lo, hi - db],
                        fmt="o",
                        ms=2.5,
                        lw=0.6,
                        color=color,
                        label=labels[k] if (p, q) == (0, 0) else None,
                    )
                else:
                    ax.plot(
                        frd.frequency[ok], db, "o", ms=2.5, color=color, label=labels[k] if (p, q) == (0, 0) else None
                    )
            if zero_model:
                axes_note(ax, "model: 0", 0.03, 0.05)
            panel_title(ax, f"δγ̃{q} → δφ̃{p}", fontsize=8)
            ax.grid(alpha=0.3)
            ax.set_xlim(-fmax, fmax)
            ax.set_ylim(floor, top)
    for ax in axes[-1]:
        ax.set_xlabel("frequency [ω_r]")
    for ax in axes[:, 0]:
        ax.set_ylabel("|g| [dB]")
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="upper right", fontsize=7, ncol=2)
    fig.suptitle(title, fontsize=10, x=0.02, ha="left")
    bottom = 0.02
    if notes:
        fig.text(0.01, 0.005, "\n".join(notes), fontsize=7, family="monospace", va="bottom")
        bottom = 0.03 + 0.014 * len(notes)
    tight_layout(fig, memoise=True, rect=(0, bottom, 1, 0.95))
    return memoise_passes(fig)


def fig_fir_filters(ks=(10, 40), span: float = 0.1, n: int = 2001):
    """Correlator as FIR filters: 2|h_r|, 2|h_i| vs w/w0 for two k (Fig. C.4).

    Parameters
    ----------
    ks : sequence of int
        Numbers of whole forcing periods k of the correlation, one curve each.
    span : float
        Half-width of the frequency axis around w/w0 = 1 (dimensionless).
    n : int
        Points of the frequency axis.

    Returns
    -------
    Figure
        Two panels (2|h_r|, 2|h_i|) with the 2 / (pi k |1 - x^2|) envelope dotted (saved by the caller, :func:`analysis.report.plots.save_figure`).
    """
    from analysis.processing.transfer import fir_filter_response

    x = np.linspace(1 - span, 1 + span, n)
    fig, axes = new_figure(2, 1, figsize=(7, 6), sharex=True)
    for k in ks:
        hr, hi = fir_filter_response(x, k)
        axes[0].plot(x, 2 * np.abs(hr), lw=1, label=f"k = {k}")
        axes[1].plot(x, 2 * np.abs(hi), lw=1, label=f"k = {k}")
        env = 2 / (np.pi * k * np.abs(1 - x**2))
        for ax in axes:
            ax.plot(x, np.minimum(env, 1.2), ":", lw=0.8, color="0.5")
    axes[0].set_ylabel("2|h_r|")
    axes[1].set_ylabel("2|h_i|")
    axes[1].set_xlabel("ω/ω0")
    for ax in axes:
        ax.set_ylim(0, 1.1)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return memoise_passes(fig)


def fig_stall_inception(tau, dphi, angles_deg, *, window=(-40, 5), scale: float | None = None, speed_lines=None):
    """Velocity perturbation of each hot-wire vs tau, offset by its angle (Fig. 4.12).

    Parameters
    ----------
    tau : (n_samples,) array
        Nondimensional time, origin at the stall onset.
    dphi : (n_samples, n_sensors) array
        Flow-coefficient perturbation δφ of each hot-wire (NaN where a wire is excluded).
    angles_deg : (n_sensors,) array
        The hot-wires' angles θ around the annulus, deg; each trace is drawn about its angle.
    window : (float, float)
        The tau range drawn.
    scale : float, optional
        δφ that spans 0.9 of the 22.5 deg between traces; default three STDs of the window's first half.
    speed_lines : list of (float, float), optional
        ``(tau0, phase speed in rotor frequencies)``: dashed lines θ = speed (tau - tau0) around the annulus.

    Returns
    -------
    Figure
        One panel of traces against tau (saved by the caller, :func:`analysis.report.plots.save_figure`).
    """
    sel = (tau >= window[0]) & (tau <= window[1])
    x = np.asarray(dphi)[sel]
    s = scale or (3 * np.nanstd(x[: max(1, x.shape[0] // 2)]) + 1e-12)
    fig, ax = new_figure(figsize=(7, 9))
    for w, a in enumerate(angles_deg):
        ax.plot(tau[sel], a + 22.5 * 0.9 * x[:, w] / s, lw=0.7, color="k")
    if speed_lines:
        for tau0, speed in speed_lines:
            tt = np.linspace(window[0], window[1], 2000)
            th = np.rad2deg(speed * (tt - tau0)) % 360
            th[1:][np.abs(np.diff(th)) > 180] = np.nan  # break the line where it wraps around the annulus
            ax.plot(tt, th, "r--", lw=0.8, label=f"phase speed {speed:.3f} ω_r")
        ax.legend(fontsize=8, loc="upper left")
    ax.set_xlabel("τ (rotor revolutions × 2π), origin at stall")
    ax.set_ylabel("sensor angle θ [deg]")
    ax.set_yticks(angles_deg[::2])
    return memoise_passes(fig)


def fig_std_by_sign(angles_deg, std_pos, std_neg, *, sector=None, envelope=None):
    """STD of positive and negative perturbations per wire (Fig. 4.13), model envelope optional.

    Parameters
    ----------
    angles_deg : (n_sensors,) array
        The hot-wires' angles θ, deg.
    std_pos, std_neg : (n_sensors,) array
        STD of the positive and of the negative δφ samples of each wire (flow coefficient).
    sector : (float, float), optional
        ``(start_deg, extent_deg)`` of the run's distorted sector (the screen's, in the sensors' frame), shaded;
        None: no shading (uniform flow).
    envelope : (array, array), optional
        ``(theta_deg, envelope)`` of the model's first mode, scaled to the measurement; dashed.

    Returns
    -------
    Figure
        One panel against θ, the distorted sector shaded (saved by the caller, :func:`analysis.report.plots.save_figure`).
    """
    fig, ax = new_figure(figsize=(7, 4))
    ax.plot(angles_deg, std_pos, "o-", label="δφ > 0")
    ax.plot(angles_deg, std_neg, "s-", label="δφ < 0")
    if envelope is not None:
        th, env = envelope
        ax.plot(th, env, "k--", label="XHG envelope (scaled)")
    if sector is not None:
        shade_sector(ax, *sector, color="0.9")
    ax.set_xlabel("θ [deg]")
    ax.set_ylabel("STD of δφ")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return memoise_passes(fig)


def fig_envelope(angles_deg, waves, envelope, *, sector=None, measured=None):
    """Model wave forms over one period and envelope around the annulus (Fig. 4.10); measured STD beside.

    Parameters
    ----------
    angles_deg : (n_theta,) array
        Angles θ of the model curves, deg.
    waves : (n_waves, n_theta) array
        The first mode's wave at instants over one period (normalised), grey.
    envelope : (n_theta,) array
        Its envelope (normalised), drawn as ± envelope.
    sector : (float, float), optional
        ``(start_deg, extent_deg)`` of the distorted sector, shaded; None: no shading.
    measured : (array, array), optional
        ``(sensor angles deg (n_sensors,), RMS (n_sensors,))`` of the run, scaled like the envelope.

    Returns
    -------
    Figure
        One panel against θ, the distorted sector shaded (saved by the caller, :func:`analysis.report.plots.save_figure`).
    """
    fig, ax = new_figure(figsize=(7, 4))
    for w in waves:
        ax.plot(angles_deg, w, lw=0.8, color="0.5")
    ax.plot(angles_deg, envelope, "k-", lw=1.5, label="XHG envelope")
    ax.plot(angles_deg, -envelope, "k-", lw=1.5)
    if measured is not None:
        th, m = measured
        ax.plot(th, m, "o", color="C3", label="measured RMS (scaled)")
        ax.plot(th, -m, "o", color="C3")
    if sector is not None:
        shade_sector(ax, *sector, color="0.92")
    ax.set_xlabel("θ [deg]")
    ax.set_ylabel("δφ (normalised)")
    ax.legend(fontsize=8)
    return memoise_passes(fig)


def fig_harmonics_prestall(tau, harmonics, *, window=(-15, -5), speeds=None):
    """Magnitudes (top) and unwrapped phases (bottom) of harmonics 0..3 before stall (Fig. 4.14).

    Parameters
    ----------
    tau : (n_samples,) array
        Nondimensional time, origin at the stall onset.
    harmonics : (n_samples, n_harmonics) complex array
        Complex harmonics c_n + i s_n of δφ at the compressor face, n = 0, 1, ...
    window : (float, float)
        The phase-fit window (tau), shaded; each phase is drawn relative to its value at the window start.
    speeds : dict of {int: float}, optional
        Fitted phase speed (rotor frequencies) of each harmonic n, in the legend.

    Returns
    -------
    Figure
        Two panels against tau (saved by the caller, :func:`analysis.report.plots.save_figure`).
    """
    fig, (a1, a2) = new_figure(2, 1, figsize=(7, 7), sharex=True)
    for n in range(harmonics.shape[1]):
        a1.plot(tau, np.abs(harmonics[:, n]), lw=0.8, label=f"|δφ̃{n}|")
        if n >= 1:
            ph = np.unwrap(np.angle(harmonics[:, n]))
            lab = f"harmonic {n}" + (f": {speeds[n]:.3f} ω_r" if speeds and n in speeds else "")
            a2.plot(tau, ph - ph[np.argmin(np.abs(tau - window[0]))], lw=0.8, label=lab)
    for a in (a1, a2):
        a.axvspan(*window, color="0.92", zorder=0)
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    a1.set_ylabel("magnitude (compressor face)")
    a2.set_ylabel("unwrapped phase [rad]")
    a2.set_xlabel("τ")
    return memoise_passes(fig)


def fig_calibration(pairs, fits, *, max_wires: int = 16, pitot=None, wire_angles_deg=None):
    """Fig. 2.5: the screen-rotation alignment (top) and King's-law fits per wire (grid below).

    Top: Pitot velocities of the first flow point against the annulus angle relative to the screen
    (circles: scans at the base screen positions, stars: after the 22.5 deg rotation), hot-wire angles as grid
    lines. Below: calibration points (aligned Pitot velocity vs temperature-normalised voltage) and fits.

    Parameters
    ----------
    pairs : list of (HotwireReading, PitotReading)
        The calibration points: a wire's temperature-normalised mean voltage (V) with the aligned Pitot velocity
        (m/s) (:mod:`analysis.processing.calibration`).
    fits : list of KingFit
        King's-law fit of each wire, indexed by the wire (numbered from 0).
    max_wires : int
        Wires drawn, one panel each in a grid of four columns.
    pitot : list of PitotReading, optional
        Pitot readings (flow point, screen and probe angles deg, velocity m/s); those of the first flow point
        are drawn in the top panel.
    wire_angles_deg : sequence of float, optional
        The hot-wires' angles, deg, drawn as grid lines in the top panel.

    Returns
    -------
    Figure
        The alignment panel above the grid of fits (saved by the caller, :func:`analysis.report.plots.save_figure`).
    """
    fig = figure((11, 12))
    gs = fig.add_gridspec(5, 4, height_ratios=[1.2, 1, 1, 1, 1])
    top = fig.add_subplot(gs[0, :])
    if pitot:
        fp0 = [p for p in pitot if p.flow_point == 0]
        base = {round(p.screen_deg % 90.0, 3) for p in fp0}
        b0 = min(base) if base else 0.0
        for p in fp0:
            rel = (p.probe_deg - p.screen_deg) % 360
            star = abs(((p.screen_deg - b0) % 90.0)) > 1e-6
            top.plot(
                rel, p.velocity, "*" if star else "o", color="C1" if star else "C0", ms=6 if star else 4, mfc="none"
            )
        if wire_angles_deg is not None:
            for a in wire_angles_deg:
                top.axvline(a, color="0.8", lw=0.6, zorder=0)
        top.set_xlabel("angle relative to the screen, θ − a [deg]  (grid: hot-wire angles)")
        top.set_ylabel("Pitot velocity [m/s]")
        panel_title(
            top,
            "§2.4.1 alignment, first calibration flow: o = scans (a), * = scans (c) after 22.5° rotation",
            fontsize=9,
        )
    for w in range(max_wires):
        ax = fig.add_subplot(gs[1 + w // 4, w % 4])
        E = np.array([h.voltage for h, p in pairs if h.wire == w])
        U = np.array([p.velocity for h, p in pairs if h.wire == w])
        ax.plot(U, E, "o", ms=3)
        f = fits[w]
        if f.ok:
            uu = np.linspace(max(0.5, f.u_min * 0.8), f.u_max * 1.1, 100)
            ax.plot(uu, np.sqrt(f.A + f.B * uu**f.n), "-", lw=1)
            panel_title(ax, f"hot-wire {w + 1}: n={f.n:.3f}, max {100 * f.max_error:.2f} %", fontsize=7)
        else:
            panel_title(ax, f"hot-wire {w + 1}: EXCLUDED", fontsize=7, color="r")
        ax.grid(alpha=0.3)
        if w >= 12:
            ax.set_xlabel("U [m/s]")
        if w % 4 == 0:
            ax.set_ylabel("E [V]")
    tight_layout(fig, memoise=True)
    return memoise_passes(fig)


def coupling_note(summary: dict, metadata: dict) -> str:
    """One line of the off-diagonal numbers of a measured G under Fig. 5.6.

    Parameters
    ----------
    summary : dict
        :func:`analysis.processing.transfer.coupling_summary` of the set.
    metadata : dict
        The set's FRD metadata (``flow_label``, ``mean_flow``).

    Returns
    -------
    str
        Flow label and φ, largest diagonal and off-diagonal |g| (dB), the off-diagonal ones relative to g_qq, and
        how many off-diagonal points exceed three STDs.
    """
    c, m = summary, metadata
    return (
        f"{m.get('flow_label', '')} (φ={m['mean_flow']:.3f}): diag max {c['diagonal_max_db']:+.1f} dB; off-diag max "
        f"{c['off_diagonal_max_db']:+.1f} dB, ≤ {c['off_diagonal_over_diagonal_max_db']:+.1f} dB re g_qq; median |g|/STD "
        f"{c['off_diagonal_median_over_std']:.2f} (noise: 0.83); > 3 STD: {c['off_diagonal_beyond_3std']} of "
        f"{c['off_diagonal_points']}"
    )


# ---------------------------------------------------------------------------------------------- steady state
def fig_static_pressure_profile(profiles, theta_deg, static_model, *, title: str = "", sector=None):
    """Static pressure at x_m around the annulus, experiment and model, each about its mean (Fig. 4.1).

    Parameters
    ----------
    profiles : analysis.processing.steady.Profiles
        ``theta_static`` (deg) and ``static`` (rho u_w^2) of the scans with the screen rotated.
    theta_deg : ndarray, shape (n,)
        Angles of the model curve (deg, in the screen's frame as the profiles).
    static_model : ndarray, shape (n,)
        Model static pressure at x_m (rho u_w^2).
    sector : (float, float), optional
        ``(start_deg, extent_deg)`` of the distorted sector in the screen's frame; its edges drawn dotted.
    title : str
        Axes title.

    Returns
    -------
    Figure
        One panel, each curve about its mean (saved by the caller, :func:`analysis.report.plots.save_figure`).
    """
    fig, ax = new_figure(figsize=(7, 4))
    ax.plot(profiles.theta_static, profiles.static - profiles.static.mean(), "o", ms=3, label="experiment")
    ax.plot(theta_deg, static_model - static_model.mean(), "-", label="XHG")
    if sector is not None:
        ax.axvline(sector[0], ls=":", color="k")
        ax.axvline(sector[0] + sector[1], ls=":", color="k")
    finish_axes(ax, "θ [deg]", "δp_s at x_m [ρu_w²]", title, legend_size=None, title_size=None)
    return memoise_passes(fig)


def fig_flow_profile(profiles, theta_deg, flow_model):
    """Flow coefficient at x_m around the annulus from the Pitot probes, model beside (Fig. 4.2).

    Parameters
    ----------
    profiles : analysis.processing.steady.Profiles
        ``theta_pitot`` (deg) and ``flow`` (phi).
    theta_deg, flow_model : ndarray, shape (n,)
        Model curve: angles (deg) and phi at x_m.

    Returns
    -------
    Figure
        One panel (saved by the caller, :func:`analysis.report.plots.save_figure`).
    """
    fig, ax = new_figure(figsize=(7, 4))
    ax.plot(profiles.theta_pitot, profiles.flow, "o", ms=3, label="experiment (Pitot)")
    ax.plot(theta_deg, flow_model, "-", label="XHG")
    finish_axes(ax, "θ [deg]", "φ at x_m", legend_size=None)
    return memoise_passes(fig)


def fig_pressure_profiles(profiles, theta_deg, total_model, static_model):
    """Inlet total and static pressures at x_m and the exit static pressure, model beside (Fig. 4.3).

    Parameters
    ----------
    profiles : analysis.processing.steady.Profiles
        ``theta_pitot``/``total``, ``theta_static``/``static``, ``theta_exit``/``exit_static`` (deg, rho u_w^2).
    theta_deg, total_model, static_model : ndarray, shape (n,)
        Model curves: angles (deg), inlet total pressure and static pressure at x_m (rho u_w^2).

    Returns
    -------
    Figure
        One panel (saved by the caller, :func:`analysis.report.plots.save_figure`).
    """
    fig, ax = new_figure(figsize=(7, 4))
    ax.plot(profiles.theta_pitot, profiles.total, "o", ms=3, label="total (Pitot)")
    ax.plot(profiles.theta_static, profiles.static, "s", ms=3, label="static at x_m")
    ax.plot(profiles.theta_exit, profiles.exit_static - profiles.exit_static.mean(), "^", ms=3, label="p_s4 − mean")
    ax.plot(theta_deg, total_model, "-", label="XHG total")
    ax.plot(theta_deg, static_model, "--", label="XHG static")
    finish_axes(ax, "θ [deg]", "pressure [ρu_w²]")
    return memoise_passes(fig)


def fig_tangential_velocity(theta_exp, irrotational_exp, v_exp, theta_deg, irrotational_model, v_model):
    """Irrotational part of the axial flow (top) and the tangential velocity derived from it (bottom) (Fig. 4.6).

    Parameters
    ----------
    theta_exp : ndarray, shape (m,)
        Pitot angles (deg).
    irrotational_exp, v_exp : ndarray, shape (m,)
        Measured ``phi(x_m) - phi_far`` and tangential velocity (u_w).
    theta_deg, irrotational_model, v_model : ndarray, shape (n,)
        The model's, by the same procedure.

    Returns
    -------
    Figure
        Two panels against θ (saved by the caller, :func:`analysis.report.plots.save_figure`).
    """
    fig, (a1, a2) = new_figure(2, 1, figsize=(7, 7), sharex=True)
    a1.plot(theta_exp, irrotational_exp, "o", ms=3, label="φ(x_m) − φ_far (experiment)")
    a1.plot(theta_deg, irrotational_model, "-", label="XHG")
    a2.plot(theta_exp, v_exp, "o", ms=3, label="experiment (from irrotational part)")
    a2.plot(theta_deg, v_model, "-", label="XHG (same procedure)")
    finish_axes(a1, ylabel="irrotational axial part")
    finish_axes(a2, "θ [deg]", "tangential velocity [u_w]")
    return memoise_passes(fig)


def fig_speed_line(measured, distortion: str, uniform, phis, psi_model, psi_axisymmetric):
    """Speed line: measured total-to-static pressure rise against the orifice flow, model beside (Figs 4.7, 4.8).

    Parameters
    ----------
    measured, uniform : DataFrame
        Speed-line points (``mean_flow``, ``psi``) with the distortion and in uniform flow (may be empty).
    distortion : str
        Label of ``measured``.
    phis : ndarray, shape (n,)
        Flow coefficients of the model curves.
    psi_model : sequence of float, length n
        The XHG model's pressure rise with the area-averaged inlet total pressure (NaN where it did not solve).
    psi_axisymmetric : ndarray, shape (n,)
        The compressor's axisymmetric characteristic psi(phi).

    Returns
    -------
    Figure
        One panel ψ against φ (saved by the caller, :func:`analysis.report.plots.save_figure`).
    """
    fig, ax = new_figure(figsize=(7, 4.5))
    ax.plot(measured["mean_flow"], measured["psi"], "o", label=f"experiment, {distortion}")
    if len(uniform):
        ax.plot(uniform["mean_flow"], uniform["psi"], "s", mfc="none", label="experiment, uniform")
    ax.plot(phis, psi_model, "-", label="XHG (area-averaged inlet p_t)")
    ax.plot(phis, psi_axisymmetric, "k--", lw=0.8, label="axisymmetric ψ(φ)")
    finish_axes(ax, "φ", "ψ (total-to-static)")
    return memoise_passes(fig)
