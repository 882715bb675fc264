"""Stall runs: inception before stall and the stalling flow (thesis §4.2.3, Figs 4.10, 4.12-4.14, Table 4.1).

A stall run is a slowly closing throttle at constant speed until the compressor stalls
(:func:`analysis.processing.stages.stall_index` finds the onset). Before onset, the perturbations of the 16 hot-wires
and their complex harmonics show the first mode travelling round the annulus (:func:`prestall_analysis`); the
stalling flow is the mean flow held over the last revolutions before onset
(:func:`analysis.processing.steady.stall_flow_from_run`), referred to the orifice plate with the steady runs'
ratio (:func:`hotwire_to_orifice_ratio`); :func:`stall_runs_table` and :func:`table_4_1` tabulate them.

Units: flow coefficients ``phi = c_x / u_w``; nondimensional time ``tau = 2 pi f_rotor t``; phase speeds in rotor
frequencies.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd

from analysis.processing import ProcessingError
from analysis.processing import harmonics as hm
from analysis.processing import steady as st

log = logging.getLogger(__name__)

__all__ = ["prestall_analysis", "hotwire_to_orifice_ratio", "stall_runs_table", "table_4_1", "RUNS_TABLE_COLUMNS"]

#: columns of the per-run stall table (Table 5.2's "simulated rig" column reads it)
RUNS_TABLE_COLUMNS = [
    "run_id",
    "distortion",
    "controller",
    "phi_stall_experiment",
    "stalled",
    "t_stall_s",
    "hotwire_mean_at_stall",
    "orifice_over_hotwire",
]


def prestall_analysis(p, k: int, cfg: dict):
    """Time origin at stall onset, ramp-detrended perturbations and harmonics, phase speeds (Figs 4.12-4.14).

    The slow throttle ramp is removed with a running mean over 5 rotor revolutions; phase speeds are least
    squares on the unwrapped phase over ``phase_window_tau`` (thesis: -15 < tau < -5).

    Parameters
    ----------
    p : analysis.processing.pipeline.ProcessedRun
        A stall run: ``tau`` (n,), ``phi`` (n, 16), ``harmonics`` (n, n_h) at the compressor face, ``fs`` [Hz],
        ``f_rotor_hz``.
    k : int
        Sample index of stall onset.
    cfg : dict
        Config ``processing.stall``, validated (``phase_window_tau``: [tau_start, tau_end], tau).

    Returns
    -------
    tau : ndarray, shape (n,)
        Nondimensional time from onset.
    dphi : ndarray, shape (n, 16)
        Perturbation of each wire from the first half's median, ramp removed.
    h_face : ndarray, complex, shape (n, n_h)
        Harmonics at the compressor face, ramp removed.
    speeds : dict
        ``{n: phase speed [omega_r]}`` for the harmonics 1..3 whose window could be fitted (a harmonic whose
        window holds too few samples is logged and left out).
    """
    from scipy.ndimage import uniform_filter1d  # here, not at import: ~0.7 s that most processing jobs never need

    tau = p.tau - p.tau[k]
    half = max(1, k // 2)
    dphi = p.phi - np.nanmedian(p.phi[:half], axis=0)
    nwin = max(3, int(5 / p.f_rotor_hz * p.fs))
    dphi = dphi - uniform_filter1d(np.nan_to_num(dphi), nwin, axis=0)
    w = cfg["phase_window_tau"]  # default: processing.schema.yaml
    h_face = (
        p.harmonics
        - uniform_filter1d(np.nan_to_num(p.harmonics.real), nwin, axis=0)
        - 1j * uniform_filter1d(np.nan_to_num(p.harmonics.imag), nwin, axis=0)
    )
    speeds = {}
    for n in (1, 2, 3):
        try:
            speeds[n] = hm.phase_speed(h_face[:, n], tau, n, window=tuple(w))
        except (ProcessingError, np.linalg.LinAlgError) as exc:  # too few samples in the window / no LS solution
            log.warning("phase speed of harmonic %d: %s", n, exc)
    return tau, dphi, h_face, speeds


def hotwire_to_orifice_ratio(steady_interim_paths: list, calibration_json, proc: dict) -> dict:
    """Ratio of the orifice-plate mean flow to the hot-wires' annulus mean, per distortion (steady runs).

    In distorted flow the 16 midspan hot-wires' mean at x_m is not the mass-flow coefficient (a few per cent
    high for the 1.9 dynamic head screen); the steady speed-line runs record both, so stall-run flows measured
    with the hot-wires are referred to the orifice plate (the thesis's mass-flow measurement) by this ratio.

    Parameters
    ----------
    steady_interim_paths : list of path
        Interim HDF5 files of the steady runs (runs with one Scanivalve scan and a hot-wire record count).
    calibration_json : path
        The campaign's King's-law calibration.
    proc : dict
        Config ``processing`` (``rig``).

    Returns
    -------
    dict
        ``{distortion: mean of phi_orifice / phi_hotwires}`` over that distortion's steady runs.
    """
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


def stall_runs_table(
    processed_paths: list,
    *,
    limit: float,
    hold_revs: float,
    flow_reference: dict | None,
    model_stall_flow: Callable[[float, float], float],
) -> pd.DataFrame:
    """The detected stalling flow of every stall run, the model's beside it (Table 4.1's rows).

    Parameters
    ----------
    processed_paths : list of path
        Processed HDF5 files of the stall runs (open and closed loop); the run id is the file stem.
    limit : float
        Stall-onset threshold on ``|delta phi|`` (:func:`analysis.processing.stages.stall_index`).
    hold_revs : float
        Rotor revolutions held stable before onset over which the stalling flow is averaged.
    flow_reference : dict or None
        ``{distortion: orifice / hot-wire ratio}`` (:func:`hotwire_to_orifice_ratio`); a distortion without one
        keeps the hot-wire mean (uniform flow: ratio 1; otherwise NaN in ``orifice_over_hotwire``).
    model_stall_flow : callable
        ``(magnitude, extent_deg) -> phi_stall`` of the model (NaN where it has none); called once per distortion.

    Returns
    -------
    DataFrame
        One row per run: ``run_id, distortion, controller, phi_stall_experiment, phi_stall_XHG, stalled,
        hotwire_mean_at_stall, orifice_over_hotwire, t_stall_s`` and, when any run is present,
        ``experiment_change_pct`` / ``XHG_change_pct`` re the uniform open-loop run (0.460 without one).
    """
    from analysis.processing.pipeline import read_processed
    from analysis.processing.stages import stall_index

    rows, model_cache = [], {}
    for path in processed_paths:
        rid = Path(path).stem
        p = read_processed(path)
        k = stall_index(p, limit)
        phi_mean = p.mean_phi.mean() + np.real(p.harmonics_xm[:, 0])
        res = st.stall_flow_from_run(phi_mean, p.fs, p.f_rotor_hz, k, hold_revs=hold_revs)
        ratio = (flow_reference or {}).get(p.run["distortion"], 1.0 if p.run["distortion"] == "uniform" else np.nan)
        res["phi_stall_hotwire_mean"] = res["phi_stall"]
        res["phi_stall"] = res["phi_stall"] * ratio if np.isfinite(ratio) else res["phi_stall"]
        key = (p.run["distortion_magnitude"], p.run["distortion_extent_deg"])
        if key not in model_cache:
            model_cache[key] = model_stall_flow(*key if key[0] > 0 else (0.0, 120.0))
        rows.append(
            {
                "run_id": rid,
                "distortion": p.run["distortion"],
                "controller": p.run["controller"],
                "phi_stall_experiment": res["phi_stall"],
                "phi_stall_XHG": model_cache[key],
                "stalled": res["stalled"],
                "hotwire_mean_at_stall": res["phi_stall_hotwire_mean"],
                "orifice_over_hotwire": ratio,
                "t_stall_s": res["t_stall_s"],
            }
        )
    table = pd.DataFrame(rows)
    if len(table):
        ref = table.loc[(table["distortion"] == "uniform") & (table["controller"] == "none"), "phi_stall_experiment"]
        ref_m = table.loc[(table["distortion"] == "uniform"), "phi_stall_XHG"]
        r_e = float(ref.mean()) if len(ref) else 0.460
        r_m = float(ref_m.mean()) if len(ref_m) else 0.460
        table["experiment_change_pct"] = 100 * (table["phi_stall_experiment"] / r_e - 1)
        table["XHG_change_pct"] = 100 * (table["phi_stall_XHG"] / r_m - 1)
    return table


def table_4_1(runs: pd.DataFrame) -> pd.DataFrame:
    """Table 4.1: the stalling flow per distortion and controller (mean over runs), model column beside.

    Parameters
    ----------
    runs : DataFrame
        :func:`stall_runs_table`.

    Returns
    -------
    DataFrame
        ``distortion, controller, phi_stall_experiment, experiment_runs, phi_stall_XHG, experiment_change_pct,
        XHG_change_pct`` (empty with the first four columns when there is no stall run).
    """
    if not len(runs):
        return pd.DataFrame(columns=["distortion", "controller", "phi_stall_experiment", "phi_stall_XHG"])
    return runs.groupby(["distortion", "controller"], as_index=False).agg(
        phi_stall_experiment=("phi_stall_experiment", "mean"),
        experiment_runs=("run_id", "count"),
        phi_stall_XHG=("phi_stall_XHG", "first"),
        experiment_change_pct=("experiment_change_pct", "mean"),
        XHG_change_pct=("XHG_change_pct", "first"),
    )
