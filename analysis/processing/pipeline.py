"""Per-run processing chain used by the workflow scripts: interim run -> flow coefficients -> harmonics.

``process_run`` applies the campaign's hot-wire calibration to every record of a run, converts velocity
to flow coefficient with the run's measured wheel speed ``u_w = 2 pi f_rotor r``, removes each sensor's
mean, decomposes into complex harmonics 0..n_max (dead/excluded wires left out of the fit), scales them to
the compressor face, and does the same for the AGV deflections (radians) and the logged reference.
Nondimensional time is ``tau = 2 pi f_rotor t``.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from analysis.processing import ProcessingError
from analysis.processing import calibration as cal
from analysis.processing import harmonics as hm
from analysis.processing.ingest import RunData

log = logging.getLogger(__name__)

__all__ = ["ProcessedRun", "process_run", "write_processed", "read_processed", "load_calibration", "save_calibration"]

PROCESSED_FORMAT = "stallscope-processed-run"


@dataclass
class ProcessedRun:
    """Flow coefficients and complex harmonics of one run (first record, or concatenated records).

    Attributes
    ----------
    time : (n,) s, DAQ clock; tau : (n,) nondimensional time from the record start
    phi : (n, 16) flow coefficient per wire (NaN for excluded wires / bad samples)
    harmonics : (n, n_max + 1) complex, perturbation harmonics at the compressor face (scaled e^{+n|x_m|})
    harmonics_xm : same, at the sensor station (unscaled)
    agv : (n, n_max + 1) complex AGV deflection harmonics, rad (None if no AGV log)
    reference : (n, n_max + 1) complex reference harmonics, rad (closed-loop runs), or None
    f_rotor_hz, wheel_speed : measured shaft frequency (rev/s) and u_w (m/s)
    valid : (16,) bool — wires used in the decomposition
    mean_phi : (16,) mean flow coefficient per wire
    """

    run_id: str
    run: dict
    fs: float
    time: np.ndarray
    tau: np.ndarray
    phi: np.ndarray
    harmonics: np.ndarray
    harmonics_xm: np.ndarray
    agv: np.ndarray | None
    reference: np.ndarray | None
    f_rotor_hz: float
    wheel_speed: float
    valid: np.ndarray
    mean_phi: np.ndarray
    sensor_angles_deg: np.ndarray
    axial_station: float
    out_of_range: np.ndarray
    flags: list = field(default_factory=list)


def save_calibration(fits: list[cal.KingFit], path, extra: dict | None = None) -> None:
    """Write the calibration (one King's-law fit per wire) as JSON, atomically."""
    from analysis.report.io import write_json

    write_json({"fits": [f.to_dict() for f in fits], **(extra or {})}, path)


def load_calibration(path) -> list[cal.KingFit]:
    """Read the calibration JSON written by :func:`save_calibration`."""
    data = json.loads(Path(path).read_text())
    return [cal.KingFit(**{k: (np.inf if v is None and k.endswith("error") else v) for k, v in f.items()}) for f in data["fits"]]


def process_run(
    data: RunData,
    fits: list[cal.KingFit],
    *,
    mean_radius_m: float,
    n_max: int = 3,
    record: int = 0,
    max_out_of_range: float = 0.2,
) -> ProcessedRun:
    """Calibrate one record of an ingested run and decompose it into complex harmonics.

    Parameters
    ----------
    data : RunData
        From :func:`analysis.processing.ingest.ingest_run` or ``read_interim``.
    fits : list of KingFit (16)
    mean_radius_m : float
        Mean rotor radius (the wheel speed is ``2 pi f_rotor r``).
    n_max : int
        Highest harmonic (the thesis uses 0..3).
    record : int
        Which hot-wire record (runs normally have one).

    Raises
    ------
    ProcessingError
        Fewer than ``2 n_max + 1`` usable wires (the harmonics would be wrong).
    """
    if not data.records:
        raise ProcessingError(f"{data.run_id}: no hot-wire record to process")
    r = data.records[record]
    flags = list(data.flags)
    applied = cal.apply_calibration(r.voltage, fits, exclude=data.dead_wires, max_out_of_range=max_out_of_range)
    flags += applied.flags
    f_rot = float(np.nanmedian(r.rotor_hz))
    u_w = 2 * np.pi * f_rot * mean_radius_m
    phi = applied.velocity / u_w
    valid = applied.valid.copy()
    n_valid = int(valid.sum())
    if 2 * n_max + 1 > n_valid:
        raise ProcessingError(
            f"{data.run_id}: only {n_valid} usable hot-wires (excluded: {list(np.flatnonzero(~valid))}); "
            f"harmonics 0..{n_max} need at least {2 * n_max + 1}"
        )
    if n_valid < phi.shape[1]:
        flags.append(f"harmonic decomposition uses {n_valid} of {phi.shape[1]} wires (excluded {list(map(int, np.flatnonzero(~valid)))})")
    mean_phi = np.nanmean(phi, axis=0) if np.any(np.isfinite(phi)) else np.full(phi.shape[1], np.nan)
    dphi = phi - mean_phi
    # the mean flow is kept in harmonic 0's record via mean_phi; harmonics are of the perturbation
    h_xm = hm.sensor_harmonics(np.where(valid, dphi, 0.0), data.sensor_angles_deg, n_max, valid=valid)
    h = hm.scale_to_compressor_face(h_xm, data.axial_station)
    agv = ref = None
    if r.agv_deg is not None and data.vane_angles_deg is not None:
        agv = hm.sensor_harmonics(np.deg2rad(r.agv_deg), data.vane_angles_deg, n_max)
    if r.reference_deg is not None and data.vane_angles_deg is not None:
        ref = hm.sensor_harmonics(np.deg2rad(r.reference_deg), data.vane_angles_deg, n_max)
    n_nan = int(np.isnan(h[:, 0]).sum())
    if n_nan:
        flags.append(f"{n_nan} samples ({100 * n_nan / h.shape[0]:.2f} %) are NaN (bad samples); spectra drop those segments")
    tau = 2 * np.pi * f_rot * (r.time - r.time[0])
    return ProcessedRun(data.run_id, data.run, data.sample_rate, r.time, tau, phi, h, h_xm, agv, ref, f_rot, u_w, valid,
                        mean_phi, data.sensor_angles_deg, data.axial_station, applied.out_of_range, flags)


def write_processed(p: ProcessedRun, path) -> Path:
    """Write a processed run (HDF5, atomic)."""
    import h5py

    from analysis.report.io import atomic_path

    path = Path(path)
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = PROCESSED_FORMAT
            f.attrs["run_id"] = p.run_id
            f.attrs["run"] = json.dumps(p.run, default=str)
            f.attrs["flags"] = json.dumps(p.flags)
            for k in ("fs", "f_rotor_hz", "wheel_speed", "axial_station"):
                f.attrs[k] = getattr(p, k)
            for k, unit in (("time", "s"), ("tau", "1"), ("phi", "1"), ("harmonics", "1"), ("harmonics_xm", "1"),
                            ("agv", "rad"), ("reference", "rad"), ("valid", "bool"), ("mean_phi", "1"),
                            ("sensor_angles_deg", "deg"), ("out_of_range", "fraction")):
                v = getattr(p, k)
                if v is not None:
                    arr = np.asarray(v)
                    kw = dict(compression="gzip", compression_opts=1) if arr.ndim and arr.size > 1000 else {}
                    f.create_dataset(k, data=arr, **kw).attrs["unit"] = unit
    return path


def read_processed(path) -> ProcessedRun:
    """Read a processed run written by :func:`write_processed`."""
    import h5py

    with h5py.File(path, "r") as f:
        if f.attrs.get("format") != PROCESSED_FORMAT:
            raise ProcessingError(f"{path}: expected format {PROCESSED_FORMAT!r}, found {f.attrs.get('format')!r}")
        g = lambda k: f[k][()] if k in f else None  # noqa: E731
        return ProcessedRun(str(f.attrs["run_id"]), json.loads(f.attrs["run"]), float(f.attrs["fs"]), g("time"), g("tau"),
                            g("phi"), g("harmonics"), g("harmonics_xm"), g("agv"), g("reference"), float(f.attrs["f_rotor_hz"]),
                            float(f.attrs["wheel_speed"]), g("valid").astype(bool), g("mean_phi"), g("sensor_angles_deg"),
                            float(f.attrs["axial_station"]), g("out_of_range"), json.loads(f.attrs["flags"]))
