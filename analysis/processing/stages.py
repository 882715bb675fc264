"""Stage drivers called by the workflow scripts (paths in, products out; all logic in the stage modules).

Every writer is atomic (:mod:`analysis.report.io`). Flags found on the way are logged (``logging`` ->
the rule's log file) and written into the products so that the run report can show them.
"""

from __future__ import annotations

import json
import logging

import numpy as np
import pandas as pd

from analysis.processing import ProcessingError
from analysis.processing import calibration as cal
from analysis.processing import ingest, pipeline
from analysis.processing import transfer as tf
from analysis.processing.campaign import opset_info
from analysis.rigdata.frd import FRD, write_frd

log = logging.getLogger(__name__)

__all__ = [
    "run_ingest",
    "run_calibration",
    "run_process",
    "run_spectra_stage",
    "run_transfer_stage",
    "load_spectrum",
    "save_spectrum",
    "calibration_readings",
    "processing_defaults",
]


# ------------------------------------------------------------------------------------------ ingest
def run_ingest(
    run_dir, out_path, checks: dict | None = None, *, rig=None, plausibility: dict | None = None, run_sheet=None
) -> list[str]:
    """Ingest one raw run folder into the interim HDF5; returns the flags.

    Parameters
    ----------
    run_dir : path
        The raw run folder (``manifest.yaml`` and the instrument logs, docs/raw-formats.md); only read.
    out_path : path
        The interim HDF5 (physical units, clocks aligned); written atomically.
    checks : dict, optional
        Config ``processing.consistency`` (:mod:`analysis.rigdata.consistency`); None: its default thresholds.
    rig : path or RigConfig, optional
        The rig description (config ``processing.rig``); None: the one the run's manifest names
        (:func:`analysis.rigdata.consistency.resolve_rig`).
    plausibility : dict, optional
        Config ``processing.plausibility`` (:mod:`analysis.rigdata.plausibility`); None: its default thresholds.
    run_sheet : path, optional
        The campaign's run sheet (default ``<run_dir>/../runs.tsv``).

    Returns
    -------
    list of str
        The run's flags (dead wires, ADC-rail samples, clock alignment, ...), as written into the interim file.
    """
    data = ingest.ingest_run(run_dir, checks=checks, rig=rig, thresholds=plausibility, run_sheet=run_sheet)
    ingest.write_interim(data, out_path)
    log.info(
        "%s: %d hot-wire record(s), %d scan(s), rotor %.4f rev/s, dead wires %s",
        data.run_id,
        len(data.records),
        len(data.scans),
        data.rotor_hz if data.records else float("nan"),
        data.dead_wires,
    )
    return data.flags


# ------------------------------------------------------------------------------------------ calibration
def _temperature_factor(T, hw_cfg) -> float:
    """Voltage factor normalising E to the reference temperature: sqrt((T_w - T_ref)/(T_w - T))."""
    if not hw_cfg or "wire_temperature_K" not in hw_cfg or T is None or not np.isfinite(T):
        return 1.0
    Tw, Tr = float(hw_cfg["wire_temperature_K"]), float(hw_cfg["reference_temperature_K"])
    return float(np.sqrt((Tw - Tr) / (Tw - T)))


def record_temperature(data: ingest.RunData, i: int) -> float | None:
    """Fluid temperature of record i (K): logged with the record, else from a scan of the run, else None.

    Parameters
    ----------
    data : RunData
        The ingested run.
    i : int
        Index of the hot-wire record (from 0); the scan of the same index is used, else the first scan.

    Returns
    -------
    float or None
        Temperature, K; None when neither the record nor a scan has one.
    """
    if i < len(data.records) and data.records[i].temperature_K is not None:
        return float(data.records[i].temperature_K)
    if data.scans:
        s = data.scans[i] if i < len(data.scans) else data.scans[0]
        return float(s["ambient_temperature_K"])
    return None


def pitot_velocities(scan: dict, pitot_angles_deg: np.ndarray) -> list[tuple[float, float]]:
    """(probe angle deg, velocity m/s) of the total-static Pitot probes of one scan.

    ``U = sqrt(2 (p_t - p_s) / rho)`` with the ambient density ``rho = p_amb / (R T_amb)``, R = 287.05 J/(kg K)
    (incompressible flow, as the model: the local static depression of ~1 kPa would change rho by ~1 %).

    Parameters
    ----------
    scan : dict
        One Scanivalve scan (``table`` with ``channel`` and ``pressure_Pa`` columns, ``ambient_pressure_Pa``,
        ``ambient_temperature_K``), as :class:`analysis.processing.ingest.RunData` holds it.
    pitot_angles_deg : (n_probes,) array
        The probes' angles around the annulus, deg (probe k reads channels ``pitot_total_k``/``pitot_static_k``).

    Returns
    -------
    list of (float, float)
        ``(angle deg, velocity m/s)`` of each probe with both channels in the scan (the others are skipped).
    """
    t = scan["table"]
    # each channel's first reading (a scan lists a channel once): one pass over the table, not a search per probe
    first = {}
    for channel, pressure in zip(t["channel"].tolist(), t["pressure_Pa"].to_numpy(float).tolist()):
        first.setdefault(channel, pressure)
    out = []
    for k, ang in enumerate(pitot_angles_deg, start=1):
        pt, ps = first.get(f"pitot_total_{k:02d}"), first.get(f"pitot_static_{k:02d}")
        if pt is None or ps is None:
            continue
        rho = scan["ambient_pressure_Pa"] / (287.05 * scan["ambient_temperature_K"])
        dq = max(pt - ps, 0.0)
        out.append((float(ang), float(np.sqrt(2 * dq / rho))))
    return out


def calibration_readings(datas: list[ingest.RunData], pitot_angles_deg, hw_cfg=None):
    """Pitot and hot-wire readings of the calibration runs (one flow point per run, or per manifest entry).

    Parameters
    ----------
    datas : list of RunData
        The ingested calibration runs; run i is flow point i.
    pitot_angles_deg : (n_probes,) array
        The Pitot probes' angles, deg (:func:`pitot_velocities`).
    hw_cfg : dict, optional
        ``wire_temperature_K`` and ``reference_temperature_K`` (K) of the hot-wires (:func:`rig_settings`
        ``["hotwire"]``): the voltages are normalised to the reference temperature; None: no correction.

    Returns
    -------
    pitot : list of PitotReading
        Flow point, screen angle (deg), probe angle (deg), velocity (m/s) of every probe of every scan.
    hot : list of HotwireReading
        Flow point, screen angle (deg), wire (from 0), wire angle (deg), record-mean voltage (V, normalised) of
        every usable wire of every record (dead wires and wires without finite samples left out).
    """
    pitot, hot = [], []
    for fp, data in enumerate(datas):
        for s in data.scans:
            for ang, u in pitot_velocities(s, pitot_angles_deg):
                pitot.append(cal.PitotReading(fp, float(s["screen_angle_deg"]), ang, u))
        for i, r in enumerate(data.records):
            factor = _temperature_factor(record_temperature(data, i), hw_cfg)
            fin = np.isfinite(r.voltage)
            n = np.maximum(fin.sum(axis=0), 1)
            mean_v = np.where(fin, r.voltage, 0).sum(axis=0) / n
            for w, ang in enumerate(data.sensor_angles_deg):
                if w in data.dead_wires or fin[:, w].sum() == 0:
                    continue
                hot.append(cal.HotwireReading(fp, float(r.screen_angle_deg), w, float(ang), float(mean_v[w] * factor)))
    return pitot, hot


def run_calibration(
    interim_paths, out_json, *, pitot_angles_deg, hw_cfg=None, max_rel_error=0.05, figure_path=None, table_path=None
):
    """§2.4.1 alignment and King's law per wire from the calibration runs; writes the calibration JSON.

    Parameters
    ----------
    interim_paths : list of path
        Interim HDF5 files of the calibration runs (one flow point each).
    out_json : path
        The calibration JSON (fits, points per wire, flags, runs, whether the temperature was corrected).
    pitot_angles_deg : (n_probes,) array
        The Pitot probes' angles, deg.
    hw_cfg : dict, optional
        The hot-wires' overheat (:func:`calibration_readings`); None: no temperature correction.
    max_rel_error : float
        Largest relative error (dimensionless) of a wire's King's-law fit before the wire is excluded.
    figure_path : path, optional
        Fig. 2.5 (:func:`analysis.processing.figures.fig_calibration`), PNG and SVG.
    table_path : path, optional
        The fits as a table (CSV and Markdown).

    Returns
    -------
    list of KingFit
        One fit per wire (numbered from 0), ``ok`` False with the ``reason`` for an excluded wire.

    Raises
    ------
    ProcessingError
        No calibration run.
    """
    from analysis.report.io import save_figure, write_table

    datas = [ingest.read_interim(p) for p in interim_paths]
    if not datas:
        raise ProcessingError("no calibration run in the run sheet; the hot-wires cannot be calibrated")
    pitot, hot = calibration_readings(datas, np.asarray(pitot_angles_deg, float), hw_cfg)
    pairs = cal.align_screen_rotation(pitot, hot)
    n_w = len(datas[0].sensor_angles_deg)
    fits = cal.calibrate_wires(pairs, n_w, max_rel_error=max_rel_error)
    counts = np.bincount([h.wire for h, _ in pairs], minlength=n_w)
    dead = sorted({w for d in datas for w in d.dead_wires})
    for w in dead:
        fits[w].ok = False
        fits[w].reason = (fits[w].reason + "; " if fits[w].reason else "") + "dead signal in the calibration runs"
    flags = [f"hot-wire {f.wire + 1} excluded: {f.reason}" for f in fits if not f.ok]
    for msg in flags:
        log.warning(msg)
    log.info(
        "calibration: %d Pitot readings, %d hot-wire readings, %d aligned pairs (per wire %s)",
        len(pitot),
        len(hot),
        len(pairs),
        counts.tolist(),
    )
    pipeline.save_calibration(
        fits,
        out_json,
        {
            "points_per_wire": counts.tolist(),
            "flags": flags,
            "runs": [d.run_id for d in datas],
            "temperature_correction": bool(hw_cfg),
        },
    )
    if table_path:
        write_table(pd.DataFrame([{k: v for k, v in f.to_dict().items()} for f in fits]), table_path)
    if figure_path:
        from analysis.processing.figures import fig_calibration

        save_figure(fig_calibration(pairs, fits, pitot=pitot, wire_angles_deg=datas[0].sensor_angles_deg), figure_path)
    return fits


# ------------------------------------------------------------------------------------------ per-run
def run_process(
    interim_path,
    calibration_json,
    out_path,
    *,
    mean_radius_m,
    n_max=3,
    hw_cfg=None,
    calibration_temperature=None,
    max_out_of_range=0.2,
    vane_sector_deg=None,
    on_unusable: str = "flag",
) -> pipeline.ProcessedRun:
    """Calibrate and decompose one run (temperature-normalised voltages as in the calibration).

    If the harmonics would be wrong (too few usable wires, e.g. velocities far outside the calibrated
    range), ``on_unusable="fail"`` raises; ``"flag"`` (default) logs an error and writes a processed file
    marked unusable, which every downstream product reports instead of using it.

    Parameters
    ----------
    interim_path : path
        The run's interim HDF5.
    calibration_json : path
        The calibration JSON (:func:`run_calibration`).
    out_path : path
        The processed HDF5 (calibrated flow coefficients, harmonics); written atomically.
    mean_radius_m : float
        Mean radius of the annulus, m (wheel speed u_w = 2 pi r f_rotor).
    n_max : int
        Highest spatial harmonic n of the decomposition (config ``processing.n_harmonics``).
    hw_cfg : dict, optional
        The hot-wires' overheat (:func:`calibration_readings`); None: no temperature correction.
    calibration_temperature : float, optional
        Unused (the voltages are normalised to the reference temperature of ``hw_cfg``); kept for callers, K.
    max_out_of_range : float
        Largest fraction (dimensionless) of a wire's samples outside its calibrated velocity range.
    vane_sector_deg : float, optional
        Width of the AGV sectors, deg (harmonics of the piecewise-constant deflection γ); None: a continuum.
    on_unusable : {"flag", "fail"}
        What an unusable run does (config ``processing.on_unusable_run``).

    Returns
    -------
    ProcessedRun
        The processed run (``unusable`` says why, when it is).

    Raises
    ------
    ProcessingError
        The run is unusable and ``on_unusable="fail"``.
    """
    data = ingest.read_interim(interim_path)
    fits = pipeline.load_calibration(calibration_json)
    for i, r in enumerate(data.records):
        r.voltage = r.voltage * _temperature_factor(record_temperature(data, i), hw_cfg)
    try:
        p = pipeline.process_run(
            data,
            fits,
            mean_radius_m=mean_radius_m,
            n_max=n_max,
            max_out_of_range=max_out_of_range,
            vane_sector_deg=vane_sector_deg,
        )
    except ProcessingError as exc:
        if on_unusable == "fail":
            raise
        log.error("%s: UNUSABLE RUN: %s", data.run_id, exc)
        applied = cal.apply_calibration(
            data.records[0].voltage, fits, exclude=data.dead_wires, max_out_of_range=max_out_of_range
        )
        p = pipeline.unusable_run(data, str(exc), data.flags + applied.flags)
    pipeline.write_processed(p, out_path)
    for f in p.flags:
        log.warning("%s: %s", p.run_id, f)
    return p


def save_spectrum(spec, path, meta: dict | None = None) -> None:
    """Write a spectrum as NPZ (atomically): ``frequency``, ``psd``, segment counts and ``meta`` as JSON.

    Parameters
    ----------
    spec : Spectrum
        The PSDs (``psd`` shape (n_harmonics, n_freq), signed rotor frequencies).
    path : path
        The NPZ file.
    meta : dict, optional
        Run id, rotor frequency (Hz), kind, flags, window (s), SNR ...; anything JSON can write (else as str).
    """
    from analysis.report.io import atomic_path

    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(
                fh,
                frequency=spec.frequency,
                psd=spec.psd,
                n_segments=spec.n_segments,
                n_dropped=spec.n_dropped,
                meta=json.dumps(meta or {}, default=str),
            )


def load_spectrum(path):
    """Read a spectrum NPZ written by :func:`save_spectrum`.

    Parameters
    ----------
    path : path
        The NPZ file.

    Returns
    -------
    Spectrum
        With its ``meta`` dict (empty for a spectrum saved without one).
    """
    from analysis.processing.spectra import Spectrum

    with np.load(path, allow_pickle=False) as d:
        return Spectrum(
            d["frequency"], d["psd"], int(d["n_segments"]), int(d["n_dropped"]), meta=json.loads(str(d["meta"]))
        )


def stall_index(p: pipeline.ProcessedRun, limit: float) -> int | None:
    """Sample where a wire's |dphi| first exceeds ``limit`` (time origin of Figs 4.12-4.14), or None.

    The perturbation is taken about each valid wire's median over the first half of the record (the mean of the
    whole record includes the stalled part).

    Parameters
    ----------
    p : ProcessedRun
        The processed stall run (``phi`` shape (n_samples, n_sensors), ``valid`` per wire).
    limit : float
        |δφ| (flow coefficient) that marks stall (config ``processing.stall.limit``).

    Returns
    -------
    int or None
        Sample index of the onset; None if the limit is never exceeded (the run did not stall).
    """
    from analysis.processing.harmonics import stall_onset_index

    dphi = p.phi - p.mean_phi
    # the mean over the whole record includes the stalled part; use the first half as the reference
    half = max(1, dphi.shape[0] // 2)
    ref = np.nanmedian(p.phi[:half], axis=0) if np.isfinite(p.phi[:half]).any() else p.mean_phi
    return stall_onset_index(np.where(p.valid, p.phi - ref, 0.0), limit)


def run_spectra_stage(processed_path, out_path, *, nperseg=1024, stall_limit=0.15, prestall_revs=2400):
    """PSDs of one run's harmonics (before stall for stall runs) and SNR per harmonic.

    Parameters
    ----------
    processed_path : path
        The run's processed HDF5.
    out_path : path
        The spectrum NPZ (:func:`save_spectrum`); an unusable run gets an empty spectrum saying why.
    nperseg : int
        Samples per Welch segment.
    stall_limit : float
        |δφ| that marks stall in a stall run (:func:`stall_index`).
    prestall_revs : float
        Rotor revolutions before the stall onset that a stall run's PSD uses.

    Returns
    -------
    Spectrum
        Two-sided PSDs of the harmonics (``psd`` shape (n_harmonics, n_freq), rotor frequencies).
    """
    from analysis.processing.spectra import snr

    p = pipeline.read_processed(processed_path)
    window = None
    meta = {
        "run_id": p.run_id,
        "f_rotor_hz": p.f_rotor_hz,
        "kind": p.run.get("kind"),
        "flags": p.flags,
        "unusable": p.unusable,
    }
    if p.unusable:
        from analysis.processing.spectra import Spectrum

        log.error("%s: unusable run, no spectrum (%s)", p.run_id, p.unusable)
        spec = Spectrum(np.zeros(0), np.zeros((4, 0)), 0)
        save_spectrum(spec, out_path, meta)
        return spec
    if p.run.get("kind") == "stall":
        k = stall_index(p, stall_limit)
        if k is not None:
            t_stall = k / p.fs
            t0 = max(0.0, t_stall - prestall_revs / p.f_rotor_hz)
            window = (t0, t_stall)
            meta["window_s"] = window
    spec = pipeline.run_spectra(p, nperseg=nperseg, window=window)
    meta["snr"] = snr(spec).tolist()
    meta["n_dropped_segments"] = spec.n_dropped
    if spec.n_dropped:
        log.warning("%s: %d Welch segments dropped (non-finite samples)", p.run_id, spec.n_dropped)
    save_spectrum(spec, out_path, meta)
    return spec


# ------------------------------------------------------------------------------------------ transfer functions
def run_transfer_stage(
    processed_paths,
    sheet: pd.DataFrame,
    opset: str,
    out_npz,
    *,
    settle_s=0.0,
    mode="trim",
    anti_alias=None,
    freq_rtol=2e-3,
):
    """Correlate every forced run of an opset and assemble the FRD (NPZ "FRD format").

    Parameters
    ----------
    processed_paths : list of path
        Processed HDF5 files of the opset's forced runs.
    sheet : DataFrame
        The run sheet (the opset's operating point, :func:`analysis.processing.campaign.opset_info`).
    opset : str
        The operating-point set's name.
    out_npz : path
        The FRD NPZ (:func:`analysis.rigdata.frd.write_frd`); an empty FRD saying why if no run gave a point.
    settle_s : float
        Record seconds (s) dropped after the forcing starts (config ``processing.transfer.settle_s``).
    mode : {"trim", "strict"}
        How a record that is not a whole number of forcing periods is treated (``processing.transfer.mode``).
    anti_alias : dict, optional
        ``order`` and ``cutoff_hz`` (Hz) of the DAQ's Butterworth anti-alias filter, divided out; None: none.
    freq_rtol : float
        Relative tolerance (dimensionless) of a run's forcing frequency vs its opset's.

    Returns
    -------
    FRD
        The frequency response ``[output, input, frequency]`` (4, 4, n_freq) at signed rotor frequencies, with
        STDs; open loop, or G2 G1^-1 of a closed loop with logged references.
    """
    info = opset_info(sheet, opset)
    runs, flags = [], []
    for path in processed_paths:
        p = pipeline.read_forced_run(path)  # the series the correlation reads, not phi, time, tau, ...
        rc, fl = pipeline.correlate_forced_run(p, settle_s=settle_s, mode=mode, anti_alias=anti_alias)
        flags += fl
        if rc is not None:
            runs.append(rc)
    for f in flags:
        log.warning(f)
    if not runs:
        msg = f"{opset}: none of the {len(processed_paths)} forced runs gave a transfer-function point"
        log.error(msg)
        frd = FRD(
            np.zeros(0),
            np.zeros((4, 4, 0), complex),
            np.zeros((4, 4, 0)),
            {**info, "empty": msg},
            conjugate=np.zeros((4, 4, 0), complex),
            flags=flags + [msg],
        )
        write_frd(out_npz, frd)
        return frd
    md = {
        **info,
        "input_unit": "rad (AGV deflection harmonics)",
        "output": "flow-coefficient harmonics at x_m",
        "anti_alias_removed": bool(anti_alias),
    }
    if all(r.r_aug_plus is not None for r in runs):
        # closed loop with logged references: full MIMO G2 G1^-1 where a complete reference set exists
        frd = tf.assemble_closed_loop(runs, metadata=md, freq_rtol=freq_rtol)
    else:
        frd = tf.assemble_frequency_response(runs, metadata=md, freq_rtol=freq_rtol)
    frd.flags = flags + frd.flags
    frd.metadata["flags"] = frd.flags
    frd.metadata["run_points"] = [
        {
            "run_id": r.run_id,
            "frequency": r.frequency,
            "f0_hz": r.f0_hz,
            "periods": r.window.n_periods,
            "integration_s": r.integration_s,
            **r.meta,
        }
        for r in runs
    ]
    write_frd(out_npz, frd)
    log.info("%s: %d runs -> %d signed frequencies", opset, len(runs), frd.frequency.size)
    return frd


# ------------------------------------------------------------------------------------------ config helpers
def read_sheet(path) -> pd.DataFrame:
    """The campaign run sheet, validated by :func:`analysis.rigdata.formats.read_run_sheet`.

    Parameters
    ----------
    path : path
        The run sheet (``runs.tsv``).

    Returns
    -------
    DataFrame
        One row per run (``run_id``, ``kind``, operating point, forcing ...).
    """
    from analysis.rigdata.formats import read_run_sheet

    return read_run_sheet(path)


def processing_defaults(proc: dict) -> dict:
    """Config ``processing`` (or some of its keys) validated against its schema, the schema's defaults filled in.

    The defaults of the processing settings live in ``workflow/schemas/processing.schema.yaml`` only; the workflow
    and the CLI pass sections completed by :func:`analysis.config.validate_config`. This completes a section built
    by hand (a test, a notebook: ``{}`` is every setting at its default) the same way, without changing ``proc``.

    Parameters
    ----------
    proc : dict
        Keys of config ``processing`` (any subset; no other keys).

    Returns
    -------
    dict
        A copy of ``proc`` with every key the schema defaults present (nested blocks such as ``transfer`` too).

    Raises
    ------
    ValueError
        A key the schema does not know, or a value it refuses (the message names the key).
    """
    import copy

    from analysis.config import validate_section

    key = _settings_key(proc)  # a batch's run reports complete the same settings once per run
    if key is None:
        return validate_section("processing", copy.deepcopy(proc), "processing settings")
    if key not in _DEFAULTED:
        if len(_DEFAULTED) >= 8:
            _DEFAULTED.clear()
        _DEFAULTED[key] = validate_section("processing", copy.deepcopy(proc), "processing settings")
    return copy.deepcopy(_DEFAULTED[key])


#: :func:`processing_defaults` of each settings text (:func:`_settings_key`) this process completed
_DEFAULTED: dict = {}


def _settings_key(proc: dict) -> str | None:
    """The JSON text of ``proc`` (keys in their order) when it reads back as an equal dict — plain JSON values only,
    so equal texts are equal settings — else None."""
    try:
        key = json.dumps(proc)
    except (TypeError, ValueError):
        return None
    return key if json.loads(key) == proc else None


def rig_settings(proc: dict) -> dict:
    """Instrument facts the analysis needs, from the rig and compressor configs (never the ground truth).

    Pitot-probe angles, the hot-wires' overheat (wire and reference temperatures, for the temperature
    correction), mean radius, AGV sector width.

    Parameters
    ----------
    proc : dict
        Config ``processing``; reads ``rig`` (rig description) and ``compressor`` (compressor file), paths.

    Returns
    -------
    dict
        ``pitot_angles_deg`` (n_probes,) deg; ``hotwire`` (``wire_temperature_K``, ``reference_temperature_K``,
        K); ``mean_radius_m`` (m, the compressor's, else the rig's nominal); ``vane_sector_deg`` (deg);
        ``calibration_range_m_s`` ([low, high], m/s); ``upstream_tap_angles_deg``, ``downstream_tap_angles_deg``
        (deg); ``x_m`` (the hot-wires' axial station x_m, in mean radii from the compressor face, negative
        upstream).
    """
    from analysis.config import load_yaml
    from analysis.rigdata.description import RigConfig

    rig = RigConfig.from_yaml(proc["rig"])
    comp = load_yaml(proc["compressor"], what="compressor file")
    hw = rig["hotwires"]
    return {
        "pitot_angles_deg": np.asarray(rig.pitot_angles_deg, float),
        "hotwire": {
            "wire_temperature_K": float(hw["wire_temperature_K"]),
            "reference_temperature_K": float(hw["reference_temperature_K"]),
        },
        "mean_radius_m": float(comp.get("mean_radius_m", rig["nominal"]["mean_radius_m"])),
        "vane_sector_deg": float(rig["agvs"]["spacing_deg"]),
        "calibration_range_m_s": list(hw.get("calibration_range_m_s", [6.0, 60.0])),
        "upstream_tap_angles_deg": np.asarray(rig.upstream_tap_angles_deg, float),
        "downstream_tap_angles_deg": np.asarray(rig.downstream_tap_angles_deg, float),
        "x_m": float(rig.axial_station),
    }
