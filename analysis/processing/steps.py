"""Workflow steps of the processing stage: one job per batch of runs (called through :mod:`analysis.jobs`).

A batch job runs the per-run drivers of :mod:`analysis.processing.stages` for each run of its batch
(:func:`analysis.processing.campaign.plan_batches`) in one process, so that the fixed cost of a job (process start,
imports) is paid once per batch. Each run's products are its own files, written atomically, exactly as a one-run
job would write them. Progress is logged per run.

A run that cannot be processed does not stop the others: every run of the batch is tried, and the job then fails
with one error that names each failed run and why (Snakemake removes the batch's outputs; nothing is "fixed").
Runs that *can* be processed but give an unusable product are flagged, not failed (``on_unusable_run``).

The campaign figure steps (``make_*_figures``) write a fixed list of figures (the workflow's outputs), the model
beside the data (:mod:`analysis.processing.model_overlay`). When the campaign lacks the runs a figure needs, a
placeholder saying so is written (the index then shows what is missing and why) rather than failing or silently
omitting it; a model that does not solve at a point leaves a gap (NaN) or a placeholder naming the reason.

The campaign-wide rules of ``workflow/rules/processing.smk`` (data quality, calibration, transfer functions, the
figure rules, the recovery report) each run one step ``processing_<name>(job)`` through the light runner.
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.processing import ProcessingError
from analysis.processing import stall as stl
from analysis.processing import transfer as tf
from analysis.processing.spectra import first_mode_from_psd, snr
from analysis.report.io import save_figure, write_table
from analysis.rigdata.frd import read_frd

# The figure modules (matplotlib) and the model (analysis.model) are imported inside the campaign-figure steps
# below: the batch jobs (ingest_batch, process_batch) import this module too, and an ingest job needs neither.

log = logging.getLogger(__name__)

__all__ = [
    "ingest_batch",
    "process_batch",
    "process_run",
    "BatchError",
    "placeholder",
    "make_spectra_figures",
    "make_transfer_figures",
    "make_steady_figures",
    "make_stall_figures",
    "processing_data_quality",
    "processing_calibration",
    "processing_transfer",
    "processing_figures_spectra",
    "processing_figures_transfer",
    "processing_figures_stall",
    "processing_figures_steady",
    "processing_recovery",
]

#: model failures that leave a gap in a model curve or a placeholder (SteadyStateError is a ValueError)
MODEL_ERRORS = (ValueError, np.linalg.LinAlgError)


class BatchError(ProcessingError):
    """One or more runs of a batch could not be processed (the message lists each run and its error)."""


def _each_run(job, what: str, func) -> None:
    """Call ``func(entry)`` for each run of ``job.params.runs``; report progress; raise one error for all failures."""
    from analysis.jobs import progress

    runs = job.params.runs
    failed = []
    for i, entry in enumerate(runs, start=1):
        status = ""
        try:
            func(entry)
        except Exception as exc:  # noqa: BLE001 - collected and re-raised below as one error naming every run
            log.error("%s: %s failed: %s: %s", entry["run_id"], what, type(exc).__name__, exc)
            failed.append(f"{entry['run_id']}: {type(exc).__name__}: {exc}")
            status = " FAILED"
        progress(i, len(runs), f"{what} {entry['run_id']}{status}")
    if failed:
        raise BatchError(f"{job.name}: {len(failed)} of {len(runs)} run(s) failed to {what}:\n  " + "\n  ".join(failed))


def _ingest_settings(settings: dict) -> dict:
    """The ingest settings with the rig description read once for the whole batch (not once per run)."""
    from analysis.rigdata.description import RigConfig

    return {**settings, "rig": RigConfig.from_yaml(settings["rig"])}


def _ingest(entry: dict, settings: dict) -> None:
    from analysis.processing.stages import run_ingest

    run_ingest(
        entry["run_dir"],
        entry["interim"],
        checks=settings.get("consistency"),
        rig=settings["rig"],
        plausibility=settings.get("plausibility"),
    )


def ingest_batch(job) -> None:
    """Ingest every run of the batch (raw run folder -> interim HDF5).

    Parameters
    ----------
    job : analysis.jobs.Job
        ``job.params``: ``runs`` (list of ``{"run_id", "run_dir", "interim", ...}``), ``ingest_settings``
        (``{"rig": path, "plausibility": dict or None, "consistency": dict or None}``, from config
        ``processing``; None blocks: the default thresholds of :mod:`analysis.rigdata`).

    Raises
    ------
    BatchError
        One or more runs failed to ingest (every run is tried first; the message names each).
    """
    settings = _ingest_settings(job.params.ingest_settings)
    _each_run(job, "ingest", lambda entry: _ingest(entry, settings))


def process_run(entry: dict, proc: dict, calibration, *, rig: dict | None = None) -> dict:
    """Calibrate, decompose, spectra and report one ingested run (the chain after ingest, for one run).

    Parameters
    ----------
    entry : dict
        ``interim`` (the run's interim HDF5), ``report`` (HTML to write) and, where the run's kind has them,
        ``processed`` (noise, stall, forced: calibrated harmonics) and ``spectrum`` (noise, stall).
    proc : dict
        Config ``processing`` completed with the schema's defaults (:func:`analysis.config.validate_config`); reads
        ``rig``, ``compressor``, ``n_harmonics``, ``calibration`` (``temperature_correction``,
        ``max_out_of_range``), ``agv_sectors``, ``on_unusable_run``, ``spectra`` (``nperseg``, ``stall_limit``,
        ``prestall_revs``) and ``transfer`` (run report of a forced run).
    calibration : path
        The calibration JSON (:func:`analysis.processing.stages.run_calibration`).
    rig : dict, optional
        :func:`analysis.processing.stages.rig_settings` of ``proc`` (pass it when processing many runs).

    Returns
    -------
    dict
        ``flags`` (list of str) and ``unusable`` (the reason, or None) of the processed run (the interim file's
        flags for a run without harmonics).
    """
    from analysis.processing.run_report import write_run_report
    from analysis.processing.stages import rig_settings, run_process, run_spectra_stage

    rig = rig or rig_settings(proc)
    cal_cfg = proc["calibration"]
    spec_cfg = proc["spectra"]
    inputs = {"interim": str(entry["interim"]), "calibration": str(calibration)}
    result = {"flags": None, "unusable": None}
    if entry.get("processed"):
        p = run_process(
            entry["interim"],
            calibration,
            entry["processed"],
            mean_radius_m=rig["mean_radius_m"],
            n_max=proc["n_harmonics"],
            hw_cfg=rig["hotwire"] if cal_cfg["temperature_correction"] else None,
            max_out_of_range=cal_cfg["max_out_of_range"],
            vane_sector_deg=rig["vane_sector_deg"] if proc["agv_sectors"] else None,
            on_unusable=proc["on_unusable_run"],
        )
        inputs["processed"] = str(entry["processed"])
        result = {"flags": list(p.flags), "unusable": p.unusable or None}
    if entry.get("spectrum"):
        run_spectra_stage(
            entry["processed"],
            entry["spectrum"],
            nperseg=spec_cfg["nperseg"],
            stall_limit=spec_cfg["stall_limit"],
            prestall_revs=spec_cfg["prestall_revs"],
        )
        inputs["spectrum"] = str(entry["spectrum"])
    write_run_report(inputs, entry["report"], proc)
    return result


def process_batch(job) -> None:
    """Ingest (if the batch has ``ingest_settings``), calibrate, decompose, spectra and report every run.

    Parameters
    ----------
    job : analysis.jobs.Job
        ``job.params``: ``runs`` — per run ``run_id``, ``kind``, ``interim``, ``report``, and where the kind has
        them ``run_dir`` (to ingest), ``processed`` (noise, stall, forced), ``spectrum`` (noise, stall);
        ``calibration`` (the calibration JSON); ``settings`` (config ``processing``, validated: the keys
        :func:`process_run` reads); ``ingest_settings`` (as :func:`ingest_batch`) or None.

    Raises
    ------
    BatchError
        One or more runs failed (every run is tried first; the message names each).
    """
    from analysis.processing.stages import rig_settings

    proc = dict(job.params.settings)
    ingest_settings = job.params.get("ingest_settings")
    ingest_settings = _ingest_settings(ingest_settings) if ingest_settings else None
    calibration = job.params.calibration
    rig = rig_settings(proc)

    def one(entry: dict) -> None:
        if ingest_settings:
            _ingest(entry, ingest_settings)
        process_run(entry, proc, calibration, rig=rig)

    _each_run(job, "process", one)


# ---------------------------------------------------------------------------------------------- campaign figures
def placeholder(path, text: str) -> None:
    """Write a figure that states why the product is missing (and log it as a warning).

    Parameters
    ----------
    path : path
        The figure's PNG (an SVG is written beside it).
    text : str
        The reason.
    """
    from analysis.report.plots import placeholder_figure

    log.warning("%s: %s", Path(path).name, text)
    save_figure(placeholder_figure(text), path)


def _model_settings(proc: dict):
    """The model's numerics for the overlays: Chapter 3's (config ``model``, passed in ``proc["model"]``), else defaults."""
    from analysis.processing import model_overlay as mo

    return mo.model_overlay_settings(proc["model"]) if proc.get("model") else None


def _compressor(proc: dict) -> str:
    return proc["compressor"]


def _row(sheet: pd.DataFrame, run_id: str) -> dict:
    return sheet[sheet["run_id"] == run_id].iloc[0].to_dict()


def _op(proc: dict, magnitude, extent, mean_flow, screen: float = 0.0):
    """(steady state, linear model) of the overlay model at a square distortion's operating point."""
    from analysis.processing import model_overlay as mo

    return mo.linear_model(
        _compressor(proc), magnitude, extent, mean_flow, center_deg=180.0 + screen, settings=_model_settings(proc)
    )


def _model_for(meta: dict, proc: dict, omega: np.ndarray, memo: dict | None = None):
    """(omega, G (4, 4, n_omega)) of the model at the operating point of an FRD's metadata or a run row; with
    ``memo`` (a dict kept by the caller for one ``omega``) each operating point's G is computed once and shared,
    read-only, by the figures that draw it."""
    from analysis.processing import model_overlay as mo

    point = (
        meta["distortion_magnitude"],
        meta["distortion_extent_deg"],
        meta["mean_flow"],
        float(meta.get("screen_angle_deg", 0.0)),
    )
    if memo is not None and point in memo:
        return omega, memo[point]
    _, lin = _op(proc, *point)
    g = mo.model_transfer(lin, omega)
    if memo is not None:
        g.flags.writeable = False
        memo[point] = g
    return omega, g


def make_spectra_figures(inputs: dict, outputs: list, sheet: pd.DataFrame, proc: dict, snr_table=None) -> dict:
    """Figs 4.15, 4.16, 4.17, 5.3, 5.4 from the selected runs' spectra. Returns a summary (SNR, first mode).

    Parameters
    ----------
    inputs : dict
        ``{selection key: spectrum NPZ}``; keys ``psd_distorted``, ``psd_uniform``, ``psd_df``, ``psd_hf`` are drawn.
    outputs : list of path
        The five figures' PNGs in the order above.
    sheet : DataFrame
        The run sheet (operating point of the distorted run for the Fig. 4.17 model PSD).
    proc : dict
        Config ``processing`` (``compressor``) and ``model`` (Chapter 3's numerics, config ``model``).
    snr_table : path, optional
        CSV for the §4.2.2 SNR per harmonic (1, 2, 3 omega_r excluded) and the PSD first mode of the selected runs.

    Returns
    -------
    dict
        ``snr_distorted``, ``first_mode_distorted`` (of the distorted noise run) and ``snr_uniform``,
        ``first_mode_uniform`` (of the uniform one), where the campaign has them: SNR per harmonic n
        (dimensionless) and the PSD's first-mode frequency (rotor frequencies).
    """
    from analysis.processing import figures as F
    from analysis.processing import model_overlay as mo
    from analysis.processing.stages import load_spectrum

    out = dict(zip(["fig_4_15", "fig_4_16", "fig_4_17", "fig_5_3", "fig_5_4"], outputs))
    spec = {k: load_spectrum(v) for k, v in inputs.items()}
    for k in [k for k, v in spec.items() if v.meta.get("unusable")]:
        log.error(
            "spectrum %s (%s) skipped: unusable run (%s)", k, spec[k].meta.get("run_id"), spec[k].meta["unusable"]
        )
        del spec[k]
    summary = {}
    d = spec.get("psd_distorted")
    u = spec.get("psd_uniform")
    if d is not None:
        save_figure(
            F.fig_psds({"distorted": d}, title="PSDs of δφ̃0..δφ̃3, 1.9 dynamic head distortion (+f solid, −f dashed)"),
            out["fig_4_15"],
        )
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
        row = _row(sheet, d.meta["run_id"])
        _, lin = _op(
            proc,
            row["distortion_magnitude"],
            row["distortion_extent_deg"],
            row["mean_flow"],
            float(row.get("screen_angle_deg", 0.0)),
        )
        w = np.logspace(-2, np.log10(2.0), 200)
        s_model = mo.model_process_noise_psd(lin, w, 1)
        save_figure(F.fig_psd_model(d, w, s_model, harmonic=1), out["fig_4_17"])
    else:
        placeholder(out["fig_4_17"], "no open-loop noise run with the main distortion in this campaign")
    if snr_table:
        rows = []
        for key, sp in spec.items():
            vals = snr(sp)
            rows.append(
                {
                    "selection": key,
                    "run_id": sp.meta.get("run_id"),
                    **{f"snr_{n}": float(v) for n, v in enumerate(vals)},
                    **{f"snr_{n}_dB": float(10 * np.log10(max(v, 1e-12))) for n, v in enumerate(vals)},
                    "first_mode_psd": first_mode_from_psd(sp),
                }
            )
        write_table(pd.DataFrame(rows), snr_table)
    df, hf = spec.get("psd_df"), spec.get("psd_hf")
    if df is not None:
        save_figure(
            F.fig_psds(
                {"DF closed loop": df},
                overlay={"open loop": d} if d is not None else None,
                fmax=1.1,
                title="Closed-loop PSDs, DF controller (dotted: open loop)",
            ),
            out["fig_5_3"],
        )
    else:
        placeholder(out["fig_5_3"], "no closed-loop DF noise run in this campaign")
    if df is not None and hf is not None:
        save_figure(F.fig_psd_difference(hf, df), out["fig_5_4"])
    else:
        placeholder(out["fig_5_4"], "the campaign lacks an HF or a DF closed-loop noise run")
    return summary


def _frd_loader(frd_dir):
    """``load(name)``: the FRD ``<frd_dir>/<name>.npz``, or None for no name or an empty set (logged); each file is
    read once (the figures share the set: they only read it)."""
    frd_dir = Path(frd_dir)
    sets: dict = {}

    def load(name):
        if not name:
            return None
        if name not in sets:
            f = read_frd(frd_dir / f"{name}.npz")
            if f.frequency.size == 0:
                log.error("FRD %s is empty: %s", name, f.metadata.get("empty"))
                f = None
            sets[name] = f
        return sets[name]

    return load


def make_transfer_figures(frd_dir, selection: dict, outputs: list, proc: dict) -> None:
    """Figs 4.18-4.21 (full G at the main opset), 4.23-4.26 (g_qq at the operating points), 5.6, C.4.

    Parameters
    ----------
    frd_dir : path
        Folder of the campaign's FRD NPZ files (one per operating-point set).
    selection : dict
        Figure selection (``tf_main``, ``tf_uniform_overlay``, ``tf_operating_points``, ``tf_closed_loop``,
        ``tf_fig_5_6``, ``tf_fig_5_6_variants``: set names).
    outputs : list of path
        The ten figures' PNGs in the order above.
    proc : dict
        Config ``processing`` (``compressor``, ``main_distortion``, ``figures.model_points``) and ``model``
        (Chapter 3's numerics, config ``model``).
    """
    from analysis.processing import figures as F

    names = [
        "fig_4_18",
        "fig_4_19",
        "fig_4_20",
        "fig_4_21",
        "fig_4_23",
        "fig_4_24",
        "fig_4_25",
        "fig_4_26",
        "fig_5_6",
        "fig_C_4",
    ]
    out = dict(zip(names, outputs))
    load = _frd_loader(frd_dir)
    omega = np.linspace(-3.0, 3.0, int(proc["figures"]["model_points"]))
    models_at: dict = {}  # G of the model by operating point, on omega (the same point in several figures)
    main = load(selection.get("tf_main"))
    uni_overlay = load(selection.get("tf_uniform_overlay"))
    blocks = {
        "fig_4_18": [(0, 0), (0, 1), (1, 0), (1, 1)],
        "fig_4_19": [(0, 2), (0, 3), (1, 2), (1, 3)],
        "fig_4_20": [(2, 0), (2, 1), (3, 0), (3, 1)],
        "fig_4_21": [(2, 2), (2, 3), (3, 2), (3, 3)],
    }
    if main is not None:
        model = _model_for(main.metadata, proc, omega, models_at)
        t = f"φ = {main.metadata['mean_flow']:.3f}, {main.metadata['distortion']} ({main.metadata['flow_label']})"
        for k, pairs in blocks.items():
            save_figure(F.fig_transfer_block(main, pairs, model=model, uniform=uni_overlay, title=t), out[k])
    else:
        for k in blocks:
            placeholder(out[k], "no open-loop forced runs with the main distortion in this campaign")
    frds = [f for f in (load(n) for n in selection.get("tf_operating_points", [])) if f is not None]
    labels = [f"{f.metadata['flow_label']} (φ={f.metadata['mean_flow']:.3f})" for f in frds]
    # the thesis's bottom row (phi_stall - 0.4 %): closed-loop sets of the main distortion, plant points only
    main_dist = proc["main_distortion"]
    for n in selection.get("tf_closed_loop", []):
        f = load(n)
        if f is None or f.metadata.get("distortion") != main_dist:
            continue
        plant = tf.plant_points_only(f)
        if plant is not None:
            frds.append(plant)
            labels.append(
                f"{f.metadata['flow_label']} {f.metadata.get('controller')} (φ={f.metadata['mean_flow']:.3f})\n"
                "open-loop G = G2 G1⁻¹"
            )
    models = [_model_for(f.metadata, proc, omega, models_at) for f in frds]
    for q, k in zip(range(4), ("fig_4_23", "fig_4_24", "fig_4_25", "fig_4_26")):
        if frds:
            save_figure(F.fig_transfer_operating_points(frds, labels, q, q, models=models), out[k])
        else:
            placeholder(out[k], "no open-loop forced runs with the main distortion in this campaign")
    _fig_5_6(load, selection, proc, omega, out["fig_5_6"], models_at)
    save_figure(F.fig_fir_filters(), out["fig_C_4"])


def _fig_5_6(load, selection: dict, proc: dict, omega, path, models_at: dict | None = None) -> None:
    """Fig. 5.6: the full uniform-flow G near the stall point and at the next flow, model and STDs, the off-diagonal
    numbers of every set at those flows (amplitude variants included) under the panels."""
    from analysis.processing import figures as F

    frds = [f for f in (load(n) for n in selection.get("tf_fig_5_6", [])) if f is not None]
    if not frds:
        placeholder(path, "no uniform-flow open-loop forced runs on the design rig in this campaign")
        return
    variants = [f for f in (load(n) for n in selection.get("tf_fig_5_6_variants", [])) if f is not None]
    labels = [f"{f.metadata.get('flow_label', '')} (φ = {f.metadata['mean_flow']:.3f})" for f in frds]
    models = [_model_for(f.metadata, proc, omega, models_at) for f in frds]
    notes = [F.coupling_note(tf.coupling_summary(f), f.metadata) for f in frds + variants]
    for line in notes:
        log.info("fig_5_6: %s", line)
    notes.append("linear XHG model in uniform flow: no coupling (off-diagonal g_pq = 0)")
    save_figure(
        F.fig_transfer_magnitudes(
            frds,
            labels,
            models=models,
            notes=notes,
            title="Uniform flow: |g_pq|, measured (one-STD bars) and XHG model",
        ),
        path,
    )


def make_steady_figures(interim_paths: list, sheet: pd.DataFrame, outputs: list, proc: dict) -> dict:
    """Figs 4.1, 4.2, 4.3, 4.6 (profiles from scans with the screen rotated) and 4.7, 4.8 (speed lines).

    Parameters
    ----------
    interim_paths : list of path
        Interim HDF5 files of the steady runs.
    sheet : DataFrame
        The run sheet (the distortion of each speed line).
    outputs : list of path
        The six figures' PNGs in the order above (4.7/4.8: the ``*_experiment`` files).
    proc : dict
        Config ``processing`` (``rig``, ``compressor``, ``main_distortion``, ``nominal_wheel_speed_m_s``) and
        ``model`` (Chapter 3's numerics, config ``model``).

    Returns
    -------
    dict
        ``profile_run`` (the run of Figs 4.1-4.6, if any) and ``speed_line_points``.
    """
    from analysis.config import load_yaml
    from analysis.processing import figures as F
    from analysis.processing import steady as st
    from analysis.processing.ingest import read_interim
    from analysis.processing.stages import rig_settings

    out = dict(zip(["fig_4_1", "fig_4_2", "fig_4_3", "fig_4_6", "fig_4_7", "fig_4_8"], outputs))
    rig = rig_settings(proc)
    datas = [read_interim(p) for p in interim_paths]
    u_w_nom = float(proc["nominal_wheel_speed_m_s"])
    main = proc["main_distortion"]
    prof_runs = [d for d in datas if len(d.scans) > 1 and d.run.get("distortion") == main]
    summary = {}
    th = np.linspace(0, 360, 361)
    if prof_runs:
        d = prof_runs[0]
        row = d.run
        base = float(row.get("screen_angle_deg", 0.0))
        P = st.profiles_from_scans(d.scans, rig, u_w_nom, base)
        op = _op(proc, row["distortion_magnitude"], row["distortion_extent_deg"], row["mean_flow"], base)[0]
        x_m = rig["x_m"]
        thr = np.deg2rad(th + base)
        ps_model = op.static_pressure_at(thr, x_m)
        save_figure(
            F.fig_static_pressure_profile(
                P,
                th,
                ps_model,
                title=f"Static pressure at x = x_m, φ = {row['mean_flow']:.3f}, {main}",
                sector=_distorted_sector(row, screen_angle_deg=0.0),  # the profiles are in the screen's frame
            ),
            out["fig_4_1"],
        )
        flow_model = op.flow_at(thr, x_m)
        save_figure(F.fig_flow_profile(P, th, flow_model), out["fig_4_2"])
        pt_model = op.inlet_total_pressure_at(thr)
        save_figure(F.fig_pressure_profiles(P, th, pt_model, ps_model), out["fig_4_3"])
        far = np.sqrt(2 * np.clip(P.total - P.far_static, 0, None))
        v_exp = st.tangential_velocity(P.theta_pitot, P.flow, far)
        far_m = np.sqrt(2 * np.clip(pt_model - (op.inlet_total_pressure[0] - 0.5 * op.mean_flow**2), 0, None))
        v_mod = st.tangential_velocity(th, flow_model, far_m)
        save_figure(
            F.fig_tangential_velocity(P.theta_pitot, P.flow - far, v_exp, th, flow_model - far_m, v_mod), out["fig_4_6"]
        )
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
    comp_yaml = _compressor(proc)
    for key, dist in (("fig_4_7", "d08"), ("fig_4_8", "d19")):
        sub = pts[pts["distortion"] == dist] if len(pts) else pts
        uni = pts[pts["distortion"] == "uniform"] if len(pts) else pts
        if len(sub) == 0:
            placeholder(out[key], f"no speed-line (steady) runs with distortion {dist}")
            continue
        r0 = sheet[sheet["distortion"] == dist].iloc[0]
        phis = np.linspace(max(0.40, sub["mean_flow"].min() - 0.01), sub["mean_flow"].max() + 0.01, 12)
        psi_m = []
        for ph in phis:
            try:
                psi_m.append(
                    _op(proc, r0["distortion_magnitude"], r0["distortion_extent_deg"], float(ph))[0].pressure_rise(
                        "area"
                    )
                )
            except MODEL_ERRORS as exc:  # the model may not converge far left of the peak: a gap in the curve
                log.warning("model speed line at phi=%.3f: %s", ph, exc)
                psi_m.append(np.nan)
        cc = load_yaml(comp_yaml, what="compressor file")["characteristics"]["psi"]
        save_figure(F.fig_speed_line(sub, dist, uni, phis, psi_m, np.polyval(cc, phis)), out[key])
    summary["speed_line_points"] = points
    return summary


def make_stall_figures(
    processed_paths: list,
    sheet: pd.DataFrame,
    selection: dict,
    outputs: dict,
    proc: dict,
    flow_reference: dict | None = None,
) -> dict:
    """Figs 4.10, 4.12, 4.13, 4.14 (main stall run) and Table 4.1 (all stall runs, model column beside).

    Parameters
    ----------
    processed_paths : list of path
        Processed HDF5 files of every stall run (open and closed loop).
    sheet : DataFrame
        The run sheet (unused; the runs' own metadata give their operating points).
    selection : dict
        Figure selection (``stall_main``: the run of the figures).
    outputs : dict
        ``figures`` (4 paths), ``table`` (Table 4.1, per distortion and controller) and, optional, ``runs_table``:
        the detected stalling flow of every stall run (:data:`analysis.processing.stall.RUNS_TABLE_COLUMNS`), which
        Table 5.2's "simulated rig" column reads.
    proc : dict
        Config ``processing`` (``stall``: ``limit``, ``hold_revs``, ``phase_window_tau``; ``compressor``) and
        ``model`` (Chapter 3's numerics, config ``model``).
    flow_reference : dict, optional
        ``{distortion: orifice/hot-wire mean-flow ratio}`` from
        :func:`analysis.processing.stall.hotwire_to_orifice_ratio`; distortions without steady runs keep the
        hot-wire mean (reported in the table).

    Returns
    -------
    dict
        ``table_4_1`` (records), ``phase_speeds``, ``stall_main``, ``model_first_mode_at_stall``.
    """
    from analysis.processing.pipeline import read_processed
    from analysis.processing.stages import stall_index

    cfg = proc["stall"]
    limit = float(cfg["limit"])
    figs = dict(zip(["fig_4_10", "fig_4_12", "fig_4_13", "fig_4_14"], outputs["figures"]))
    runs = {Path(p).stem: p for p in processed_paths}
    summary = {"phase_speeds": {}}
    settings = _model_settings(proc)
    table = _stall_tables(runs, proc, settings, outputs, flow_reference, summary)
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
    tau, dphi, h_face, speeds = stl.prestall_analysis(p, k, cfg)
    summary["phase_speeds"] = speeds
    summary["stall_main"] = main
    phi_model = float(table.loc[table["run_id"] == main, "phi_stall_XHG"].iloc[0])
    _prestall_figures(
        p, main, (tau, dphi, h_face, speeds), cfg["phase_window_tau"], phi_model, proc, settings, figs, summary
    )
    return summary


def _stall_tables(runs: dict, proc: dict, settings, outputs: dict, flow_reference, summary: dict) -> pd.DataFrame:
    """Table 4.1 (and the optional runs table) of every stall run, the model's stall flow beside; returns the runs
    table (:data:`analysis.processing.stall.RUNS_TABLE_COLUMNS` and more) and adds ``table_4_1`` to ``summary``."""
    from analysis.processing import model_overlay as mo

    comp_yaml = _compressor(proc)

    def model_stall_flow(magnitude, extent_deg):
        try:
            return mo.model_stall_flow(comp_yaml, magnitude, extent_deg, settings=settings)
        except MODEL_ERRORS as exc:  # no stall point in the search range: the model column stays empty
            log.warning("model stall point for %s: %s", (magnitude, extent_deg), exc)
            return np.nan

    table = stl.stall_runs_table(
        list(runs.values()),
        limit=float(proc["stall"]["limit"]),
        hold_revs=float(proc["stall"]["hold_revs"]),
        flow_reference=flow_reference,
        model_stall_flow=model_stall_flow,
    )
    agg = stl.table_4_1(table)
    write_table(agg, outputs["table"])
    summary["table_4_1"] = agg.to_dict(orient="records")
    if outputs.get("runs_table"):
        write_table(table.reindex(columns=stl.RUNS_TABLE_COLUMNS), outputs["runs_table"], markdown=False)
    return table


def _prestall_figures(p, main: str, prestall: tuple, w, phi_model: float, proc, settings, figs: dict, summary) -> None:
    """Figs 4.12 (inception traces), 4.10 (model envelope of the first mode), 4.13 (STD by sign) and 4.14 (harmonics
    before stall) of the main stall run ``main``: ``prestall`` is :func:`analysis.processing.stall.prestall_analysis`'s
    ``(tau, dphi, h_face, speeds)``, ``w`` the phase-fit window (tau), ``phi_model`` the model stall flow."""
    from analysis.processing import figures as F
    from analysis.processing import harmonics as hm

    tau, dphi, h_face, speeds = prestall
    save_figure(
        F.fig_stall_inception(
            tau,
            np.where(p.valid, dphi, np.nan),
            p.sensor_angles_deg,
            speed_lines=[(0.0, speeds.get(1, 0.4))] if 1 in speeds else None,
        ),
        figs["fig_4_12"],
    )
    pre = (tau > -200) & (tau < w[1])
    std_pos, std_neg = hm.perturbation_std_by_sign(dphi[pre])
    envelope = _fig_4_10(p, main, phi_model, std_pos, std_neg, proc, settings, figs["fig_4_10"], summary)
    sector = _distorted_sector(p.run)
    save_figure(
        F.fig_std_by_sign(p.sensor_angles_deg, std_pos, std_neg, sector=sector, envelope=envelope), figs["fig_4_13"]
    )
    sel = (tau > min(-40.0, w[0] - 5.0)) & (tau < 5)  # show the whole phase-fit window
    save_figure(
        F.fig_harmonics_prestall(tau[sel], h_face[sel][:, :4], window=tuple(w), speeds=speeds), figs["fig_4_14"]
    )


def _distorted_sector(row, screen_angle_deg: float | None = None):
    """``(start_deg, extent_deg)`` of the sector a run's screen blocks (the one centre rule,
    :meth:`analysis.model.distortion.Distortion.from_run_row`: 180° + the screen angle), in the sensors' frame, or in
    the screen's with ``screen_angle_deg=0``; None for uniform flow."""
    from analysis.model.distortion import Distortion

    d = Distortion.from_run_row(row, screen_angle_deg=screen_angle_deg)
    if not (d.magnitude > 0 and d.extent_deg > 0):
        return None
    return (d.center_deg - d.extent_deg / 2.0) % 360.0, d.extent_deg


def _fig_4_10(p, main: str, phi_model: float, std_pos, std_neg, proc: dict, settings, path, summary: dict):
    """Fig. 4.10: the model's first-mode envelope just above the model stall flow (``phi_model + 0.002``) with the
    run's measured STD; returns ``(theta_deg, envelope)`` scaled to the measured STD for Fig. 4.13, or None (a
    placeholder says why); adds ``model_first_mode_at_stall`` to ``summary``."""
    from analysis.processing import figures as F
    from analysis.processing import harmonics as hm
    from analysis.processing import model_overlay as mo

    row = p.run
    try:
        op, lin = mo.linear_model(
            _compressor(proc),
            row["distortion_magnitude"],
            row["distortion_extent_deg"],
            phi_model + 0.002,
            center_deg=180.0 + float(row.get("screen_angle_deg", 0.0)),
            settings=settings,
        )
        mode = mo.first_mode(lin, settings.max_harmonic if settings is not None else 3)
    except MODEL_ERRORS as exc:  # no model stall point (NaN flow) or no first mode there
        log.warning("model envelope of %s at phi = %.4f: %s", main, phi_model + 0.002, exc)
        placeholder(path, f"model envelope unavailable: {exc}")
        return None
    v = mo.mode_shape_real_layout(lin, mode, n_max=7)
    thg = np.linspace(0, 360, 181)
    waves, env = hm.wave_envelope(v, thg, 5)
    scale = np.nanmax(std_neg) / env.max()
    save_figure(
        F.fig_envelope(
            thg,
            waves / env.max(),
            env / env.max(),
            sector=_distorted_sector(row),
            measured=(p.sensor_angles_deg, np.sqrt(0.5 * (std_pos**2 + std_neg**2)) / np.nanmax(std_neg)),
        ),
        path,
    )
    summary["model_first_mode_at_stall"] = float(mode.frequency)
    return thg, env * scale


# ------------------------------------------------------------------------------------ the campaign-wide rules' steps
# Each ``processing_<name>(job)`` is what rule ``processing_<name>`` (``workflow/rules/processing.smk``) runs through
# the light runner (``python -m analysis.jobs analysis.processing.steps:processing_<name> <spec>``, no Snakemake
# import in the job). The per-run files a rule reads are ``job.params`` entries where the rule depends on the batch
# summaries that cover them (:mod:`analysis.jobs`).
def processing_data_quality(job) -> None:
    """The campaign's data-quality table: every run of the run sheet, its flags and fate (CSV and Markdown).

    Parameters
    ----------
    job : analysis.jobs.Job
        Rule ``processing_data_quality``: ``params.sheet`` (the run sheet), ``params.interim`` (``{run_id: interim
        HDF5}`` of every run), ``params.processed`` (``{run_id: processed HDF5}`` of the dynamic runs: noise, stall,
        forced); writes ``output.csv`` and ``output.md``. The count of runs per status goes to the log.
    """
    from analysis.processing.quality import data_quality_markdown, data_quality_table
    from analysis.report.io import atomic_path
    from analysis.rigdata.formats import read_run_sheet

    sheet = read_run_sheet(job.params.sheet)
    df = data_quality_table(sheet, dict(job.params.interim), dict(job.params.processed))
    write_table(df, job.output.csv, markdown=False)
    with atomic_path(job.output.md) as tmp:
        tmp.write_text(data_quality_markdown(df))
    print(df["status"].value_counts().to_string(), file=sys.stderr)


def processing_calibration(job) -> None:
    """§2.4.1 screen-rotation alignment and King's law per hot-wire from the calibration runs (Fig. 2.5).

    Parameters
    ----------
    job : analysis.jobs.Job
        Rule ``processing_calibration``: ``input`` (the interim HDF5 of every calibration run, by position),
        ``params.proc`` (config ``processing``: ``rig`` and ``compressor`` for
        :func:`analysis.processing.stages.rig_settings`, ``calibration.temperature_correction`` and
        ``calibration.max_rel_error``); writes ``output.calibration`` (JSON), ``output.figure`` (Fig. 2.5, PNG and
        SVG) and ``output.table`` (the hot-wire fits, CSV).
    """
    from analysis.processing.stages import rig_settings, run_calibration

    proc = job.params.proc
    rig = rig_settings(proc)
    run_calibration(
        list(job.input),
        job.output.calibration,
        pitot_angles_deg=rig["pitot_angles_deg"],
        hw_cfg=rig["hotwire"] if proc["calibration"]["temperature_correction"] else None,
        max_rel_error=proc["calibration"]["max_rel_error"],
        figure_path=job.output.figure,
        table_path=job.output.table,
    )


def processing_transfer(job) -> None:
    """Sine-correlation transfer functions G(iω) of one operating-point set, assembled into its FRD (NPZ).

    Parameters
    ----------
    job : analysis.jobs.Job
        Rule ``processing_transfer``: ``wildcards.opset`` (the set's name), ``params.processed`` (the processed HDF5
        of every run of the set), ``params.sheet`` (the run sheet), ``params.transfer`` (config
        ``processing.transfer``: ``settle_s``, s; ``mode``; ``anti_alias``, a filter or empty for none;
        ``freq_rtol``, dimensionless); writes ``output[0]``, the FRD NPZ.
    """
    from analysis.processing.stages import read_sheet, run_transfer_stage

    cfg = job.params.transfer
    run_transfer_stage(
        list(job.params.processed),
        read_sheet(job.params.sheet),
        job.wildcards.opset,
        job.output[0],
        settle_s=cfg["settle_s"],
        mode=cfg["mode"],
        anti_alias=cfg["anti_alias"] or None,
        freq_rtol=cfg["freq_rtol"],
    )


def processing_figures_spectra(job) -> None:
    """Figs 4.15-4.17, 5.3, 5.4 and the SNR table (:func:`make_spectra_figures`); the summary goes to the log.

    Parameters
    ----------
    job : analysis.jobs.Job
        Rule ``processing_figures_spectra``: ``input`` (``{selection key: spectrum NPZ}``, the keys the campaign
        has), ``params.sheet`` (the run sheet), ``params.proc`` (config ``processing``: ``compressor``, and
        ``model``); writes ``output.figures`` (5 PNGs, SVG beside) and ``output.snr`` (CSV, Markdown beside).
    """
    from analysis.processing.stages import read_sheet

    summary = make_spectra_figures(
        dict(job.input.items()),
        list(job.output.figures),
        read_sheet(job.params.sheet),
        job.params.proc,
        snr_table=job.output.snr,
    )
    log.info("summary: %s", summary)


def processing_figures_transfer(job) -> None:
    """Figs 4.18-4.21, 4.23-4.26, 5.6 and C.4: measured G(iω) with the XHG model (:func:`make_transfer_figures`).

    Parameters
    ----------
    job : analysis.jobs.Job
        Rule ``processing_figures_transfer``: ``params.frd_dir`` (folder of the FRD NPZ files; ``input`` lists the
        ones used), ``params.selection`` (the figure selection, ``tf_*`` keys), ``params.proc`` (config
        ``processing``: ``compressor``, ``main_distortion``, ``figures``, and ``model``); writes
        ``output.figures`` (10 PNGs, SVG beside).
    """
    make_transfer_figures(job.params.frd_dir, job.params.selection, list(job.output.figures), job.params.proc)


def processing_figures_stall(job) -> None:
    """Figs 4.10, 4.12-4.14, Table 4.1 and the per-stall-run table from the stall runs (:func:`make_stall_figures`).

    The mean flow of each run is referred to the orifice through the steady runs' hot-wire / orifice ratio
    (:func:`analysis.processing.stall.hotwire_to_orifice_ratio`, logged); the summary goes to the log.

    Parameters
    ----------
    job : analysis.jobs.Job
        Rule ``processing_figures_stall``: ``input.stall`` (processed HDF5 of every stall run), ``input.steady``
        (interim HDF5 of the steady runs), ``input.calibration`` (JSON), ``params.sheet`` (the run sheet),
        ``params.selection`` (``stall_main``), ``params.proc`` (config ``processing``: ``rig``, ``compressor``,
        ``stall``, ``spectra``, and ``model``); writes ``output.figures`` (4 PNGs, SVG beside), ``output.table``
        (Table 4.1, CSV and Markdown) and ``output.runs_table`` (CSV).
    """
    from analysis.processing.stages import read_sheet

    proc = job.params.proc
    ratio = stl.hotwire_to_orifice_ratio(list(job.input.steady), job.input.calibration, proc)
    log.info("orifice / hot-wire mean-flow ratio per distortion: %s", ratio)
    summary = make_stall_figures(
        list(job.input.stall),
        read_sheet(job.params.sheet),
        job.params.selection,
        {"figures": list(job.output.figures), "table": job.output.table, "runs_table": job.output.runs_table},
        proc,
        flow_reference=ratio,
    )
    log.info("summary: %s", summary)


def processing_figures_steady(job) -> None:
    """Figs 4.1-4.3, 4.6 (profiles at x_m) and 4.7, 4.8 (speed lines) (:func:`make_steady_figures`); the summary
    goes to the log.

    Parameters
    ----------
    job : analysis.jobs.Job
        Rule ``processing_figures_steady``: ``input`` (interim HDF5 of the steady runs, by position),
        ``params.sheet`` (the run sheet), ``params.proc`` (config ``processing``: ``rig``, ``compressor``,
        ``main_distortion``, ``nominal_wheel_speed_m_s``, and ``model``); writes ``output.figures`` (6 PNGs, SVG
        beside).
    """
    from analysis.processing.stages import read_sheet

    summary = make_steady_figures(
        list(job.input), read_sheet(job.params.sheet), list(job.output.figures), job.params.proc
    )
    log.info("summary: %s", summary)


def processing_recovery(job) -> None:
    """The ground-truth recovery section (HTML and JSON): the only processing product that reads the truth files.

    Parameters
    ----------
    job : analysis.jobs.Job
        Rule ``processing_recovery``: ``input.calibration`` (JSON), ``input.frds`` (FRD NPZ of every operating-point
        set), ``params.spectra`` (spectrum NPZ of the noise and stall runs), ``params.processed`` (processed HDF5 of
        the dynamic runs), ``params.truth_dir`` and ``params.interim_dir`` (folders), ``params.proc`` (config
        ``processing``: ``stall``); writes ``output.html`` and ``output.json``.
    """
    from types import SimpleNamespace

    from analysis.processing.recovery import write_recovery_report

    # the per-run files are params (the rule depends on the batch summaries that cover them)
    inputs = SimpleNamespace(
        calibration=job.input.calibration,
        frds=list(job.input.frds),
        spectra=list(job.params.spectra),
        processed=list(job.params.processed),
    )
    write_recovery_report(
        inputs,
        Path(job.params.truth_dir),
        Path(job.params.interim_dir),
        job.output.html,
        job.output.json,
        job.params.proc,
    )
