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

__all__ = [
    "ProcessedRun",
    "process_run",
    "write_processed",
    "read_processed",
    "read_processed_header",
    "read_forced_run",
    "load_calibration",
    "read_calibration_json",
    "save_calibration",
]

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
    unusable: str = ""  # non-empty: why no harmonics could be computed (downstream stages skip the run)
    timing_std_s: float = 0.0  # AGV-to-DAQ clock uncertainty (1 sigma), s
    # relative variance of a transfer-function point from gain errors common to the record: King's-law
    # slope of the calibration (propagated from the fit covariance) + the residual of the encoder
    # quantizer's describing-function correction (see process_run)
    gain_var_rel: float = 0.0
    quantizer_gain: np.ndarray | None = None  # (12,) describing-function gain divided out of each vane (forced runs)


def unusable_run(data: RunData, reason: str, flags: list | None = None) -> ProcessedRun:
    """Placeholder for a run whose harmonics would be wrong (kept so that reports can say why).

    Parameters
    ----------
    data : RunData
        The ingested run (id, run-sheet row, sample rate, sensor angles, axial station).
    reason : str
        Why the run is unusable (appended to the flags and stored as ``unusable``).
    flags : list of str, optional
        Flags so far (default the run's ingest flags).

    Returns
    -------
    ProcessedRun
        With empty time series (zero samples), NaN rotor frequency and mean flows, no valid wire.
    """
    e = np.zeros((0,))
    return ProcessedRun(
        data.run_id,
        data.run,
        data.sample_rate,
        e,
        e,
        np.zeros((0, 16)),
        np.zeros((0, 4), complex),
        np.zeros((0, 4), complex),
        None,
        None,
        float("nan"),
        float("nan"),
        np.zeros(16, bool),
        np.full(16, np.nan),
        data.sensor_angles_deg,
        data.axial_station,
        np.full(16, np.nan),
        list(flags or data.flags) + [reason],
        reason,
    )


def save_calibration(fits: list[cal.KingFit], path, extra: dict | None = None) -> None:
    """Write the calibration (one King's-law fit per wire) as JSON, atomically.

    Parameters
    ----------
    fits : list of KingFit
        One per wire, in wire order (``fits`` of the JSON).
    path : str or Path
        The JSON file.
    extra : dict, optional
        Further top-level keys (e.g. the calibration runs).
    """
    from analysis.report.io import write_json

    write_json({"fits": [f.to_dict() for f in fits], **(extra or {})}, path)


def load_calibration(path) -> list[cal.KingFit]:
    """Read the calibration JSON written by :func:`save_calibration`.

    Parameters
    ----------
    path : str or Path
        The calibration JSON.

    Returns
    -------
    list of KingFit
        One per wire; errors written as null (infinite) read back as inf.
    """
    data = read_calibration_json(path)
    return [
        cal.KingFit(**{k: (np.inf if v is None and k.endswith("error") else v) for k, v in f.items()})
        for f in data["fits"]
    ]


def read_calibration_json(path) -> dict:
    """The calibration JSON as parsed (the file read once per version and process:
    :func:`analysis.processing.ingest.read_once`; a batch's runs and their reports all read it).

    Parameters
    ----------
    path : str or Path
        The calibration JSON (:func:`save_calibration`).

    Returns
    -------
    dict
        ``fits`` (one dict per wire) and the further keys (runs, flags, ...), a copy the caller may change.
    """
    from analysis.processing.ingest import read_once

    doc = read_once(path, _parse_json)
    return json.loads(doc) if isinstance(doc, _JsonText) else doc


class _JsonText(str):
    """A JSON document kept as its text: its deep copy (what :func:`analysis.processing.ingest.read_once` hands out)
    is the document parsed anew — a fresh copy at a tenth of the cost of deep-copying the parsed one (a batch job
    reads the calibration three times a run)."""

    def __deepcopy__(self, memo):
        return json.loads(self)


def _parse_json(path) -> _JsonText:
    return _JsonText(Path(path).read_text())


def process_run(
    data: RunData,
    fits: list[cal.KingFit],
    *,
    mean_radius_m: float,
    n_max: int = 3,
    record: int = 0,
    max_out_of_range: float = 0.2,
    vane_sector_deg: float | None = None,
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
    max_out_of_range : float
        Fraction of a wire's samples outside its calibrated velocity range above which it is excluded
        (:func:`analysis.processing.calibration.apply_calibration`).
    vane_sector_deg : float, optional
        Width of the sector each AGV turns (30 deg for 12 vanes). If given, the AGV harmonics are those of
        the piecewise-constant deflection: the point harmonics times ``sin(n h)/(n h)`` with ``h`` half the
        sector (the vanes are not a continuum, §4.4). None: harmonics of the vane values themselves.

    Raises
    ------
    ProcessingError
        Fewer than ``2 n_max + 1`` usable wires (the harmonics would be wrong).

    Returns
    -------
    ProcessedRun
        Time (s), flow coefficient per wire (n_samples, 16), complex harmonics 0..n_max at x_m and scaled to the
        compressor face, AGV harmonics (rad) of a forced run, rotor frequency (Hz), flags.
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
    flags += _check_usable_wires(data, valid, n_max, n_wires=phi.shape[1])
    mean_phi = _time_mean(phi)
    dphi = phi - mean_phi
    # the mean flow is kept in harmonic 0's record via mean_phi; harmonics are of the perturbation
    h_xm = hm.sensor_harmonics(np.where(valid, dphi, 0.0), data.sensor_angles_deg, n_max, valid=valid)
    h = hm.scale_to_compressor_face(h_xm, data.axial_station)
    agv = ref = None
    sector = _vane_sector_factor(n_max, vane_sector_deg)
    agv_deg = r.agv_deg
    q_gain, q_var = None, 0.0
    if (
        agv_deg is not None
        and str(data.run.get("kind")) == "forced"
        and str(data.run.get("controller", "none") or "none") == "none"
    ):
        agv_deg, q_gain, q_var = _encoder_quantization_corrected(agv_deg)
    cal_var = _calibration_variance(r.voltage, fits, valid, n_valid)
    if agv_deg is not None and data.vane_angles_deg is not None:
        agv = hm.sensor_harmonics(np.deg2rad(agv_deg), data.vane_angles_deg, n_max) * sector
    if r.reference_deg is not None and data.vane_angles_deg is not None:
        ref = hm.sensor_harmonics(np.deg2rad(r.reference_deg), data.vane_angles_deg, n_max) * sector
    n_nan = int(np.isnan(h[:, 0]).sum())
    if n_nan:
        flags.append(
            f"{n_nan} samples ({100 * n_nan / h.shape[0]:.2f} %) are NaN (bad samples); spectra drop those segments"
        )
    tau = 2 * np.pi * f_rot * (r.time - r.time[0])
    t_std = float(r.clock.timing_std_s) if (r.clock is not None and np.isfinite(r.clock.timing_std_s)) else 0.0
    return ProcessedRun(
        data.run_id,
        data.run,
        data.sample_rate,
        r.time,
        tau,
        phi,
        h,
        h_xm,
        agv,
        ref,
        f_rot,
        u_w,
        valid,
        mean_phi,
        data.sensor_angles_deg,
        data.axial_station,
        applied.out_of_range,
        flags,
        "",
        t_std,
        cal_var + q_var,
        q_gain,
    )


def _check_usable_wires(data: RunData, valid: np.ndarray, n_max: int, n_wires: int) -> list[str]:
    """Raise if fewer than ``2 n_max + 1`` wires are usable; flag a decomposition on fewer than all wires with the
    condition of its least-squares fit (1 = full ring)."""
    n_valid = int(valid.sum())
    if 2 * n_max + 1 > n_valid:
        raise ProcessingError(
            f"{data.run_id}: only {n_valid} usable hot-wires (excluded: {[int(w) + 1 for w in np.flatnonzero(~valid)]}); "
            f"harmonics 0..{n_max} need at least {2 * n_max + 1}"
        )
    if n_valid < n_wires:
        cond = hm.fit_condition(data.sensor_angles_deg, n_max, valid)
        return [
            f"harmonic decomposition uses {n_valid} of {n_wires} wires (excluded {[int(w) + 1 for w in np.flatnonzero(~valid)]}); "
            f"fit condition {cond:.1f} (1 = full ring)"
            + ("; DEGRADED: higher harmonics leak into 0..3 and noise is amplified" if cond > 3 else "")
        ]
    return []


def _time_mean(phi: np.ndarray) -> np.ndarray:
    """Time mean of each wire's flow coefficient over its finite samples (NaN for a wire without any)."""
    fin = np.isfinite(phi)
    cnt = fin.sum(axis=0)
    return np.where(cnt > 0, np.where(fin, phi, 0.0).sum(axis=0) / np.maximum(cnt, 1), np.nan)


def _vane_sector_factor(n_max: int, vane_sector_deg: float | None) -> np.ndarray:
    """``sin(n h)/(n h)`` per harmonic, ``h`` half the sector each AGV turns (§4.4); ones without a sector."""
    sector = np.ones(n_max + 1)
    if vane_sector_deg:
        x = np.arange(1, n_max + 1) * np.deg2rad(vane_sector_deg) / 2
        sector[1:] = np.sin(x) / x
    return sector


def _encoder_quantization_corrected(agv_deg: np.ndarray):
    """The vane deflections corrected for the encoder's rounding; returns them, the gain per vane and the variance.

    The encoder rounds to 360/4096 deg: for a sine of amplitude A its fundamental is N(A) A (describing
    function, +0.15 % at 2 deg). Divide each vane's deflection by N(A_v) (A_v from its RMS); the
    correction's residual (25 % of it: dither, finite sampling of the phases) goes into the STD.
    """
    from analysis.processing.transfer import encoder_describing_function
    from analysis.rigdata.formats import ENCODER_COUNTS_PER_REV

    step = 360.0 / ENCODER_COUNTS_PER_REV
    fin_a = np.isfinite(agv_deg)
    n_a = np.maximum(fin_a.sum(axis=0), 1)
    mean_v = np.where(fin_a, agv_deg, 0.0).sum(axis=0) / n_a
    var_v = np.where(fin_a, (agv_deg - mean_v) ** 2, 0.0).sum(axis=0) / n_a
    amp = np.sqrt(2.0 * np.maximum(var_v - step**2 / 12.0, 0.0))
    q_gain = encoder_describing_function(amp, step)
    ok = q_gain > 0.5
    q_gain = np.where(ok, q_gain, 1.0)
    agv_deg = mean_v + (agv_deg - mean_v) / q_gain
    q_var = float((0.25 * np.sqrt(np.mean((q_gain - 1.0) ** 2))) ** 2)
    return agv_deg, q_gain, q_var


def _calibration_variance(voltage: np.ndarray, fits: list, valid: np.ndarray, n_valid: int) -> float:
    """Relative variance of a harmonic from the King's-law slope error of each used wire at its operating voltage.

    ``y_p = (2/N) sum_w phi_w e^{i p theta_w}`` with independent per-wire gain errors ``eps_w`` gives
    ``E|dy|^2 = |y|^2 (2/N^2) sum_w var(eps_w)``.
    """
    fin_v = np.isfinite(voltage)
    e_mean = np.where(
        fin_v.any(axis=0), np.where(fin_v, voltage, 0.0).sum(axis=0) / np.maximum(fin_v.sum(axis=0), 1), np.nan
    )
    var_w = np.array(
        [cal.slope_relative_variance(fits[w], float(e_mean[w])) if valid[w] else 0.0 for w in range(len(fits))]
    )
    var_w = np.where(np.isfinite(var_w), var_w, 0.0)
    return float(2.0 * np.sum(var_w[valid]) / max(n_valid, 1) ** 2)


def write_processed(p: ProcessedRun, path) -> Path:
    """Write a processed run (HDF5, atomic).

    What :func:`read_processed` would read back from it is kept in memory
    (:func:`analysis.processing.ingest.remember_read`), so the batch's next stages do not read the file again.

    Parameters
    ----------
    p : ProcessedRun
        The processed run.
    path : str or Path
        The HDF5 file (format :data:`PROCESSED_FORMAT`).

    Returns
    -------
    Path
        ``path``.
    """
    import h5py

    from analysis.processing.ingest import remember_read
    from analysis.report.io import atomic_path

    path = Path(path)
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = PROCESSED_FORMAT
            f.attrs["run_id"] = p.run_id
            f.attrs["run"] = json.dumps(p.run, default=str)
            f.attrs["flags"] = json.dumps(p.flags)
            f.attrs["unusable"] = p.unusable
            for k in _FLOAT_ATTRS:
                f.attrs[k] = getattr(p, k)
            if p.quantizer_gain is not None:
                f.attrs["quantizer_gain"] = np.asarray(p.quantizer_gain, float)
            for k, unit in _DATASETS:
                v = getattr(p, k)
                if v is not None:
                    arr = np.asarray(v)
                    # complex records stored plainly: deflate gains 13-15 % on them at ~14 ms each (a forced run)
                    packed = arr.ndim and arr.size > 1000 and arr.dtype.kind != "c"
                    kw = dict(compression="gzip", compression_opts=1) if packed else {}
                    f.create_dataset(k, data=arr, **kw).attrs["unit"] = unit
    remember_read(path, _read_processed, _as_read(p))
    return path


#: the float attributes of a processed file (ProcessedRun fields of the same names)
_FLOAT_ATTRS = ("fs", "f_rotor_hz", "wheel_speed", "axial_station", "timing_std_s", "gain_var_rel")

#: the datasets of a processed file (ProcessedRun fields of the same names) and their units, in the file's order
_DATASETS = (
    ("time", "s"),
    ("tau", "1"),
    ("phi", "1"),
    ("harmonics", "1"),
    ("harmonics_xm", "1"),
    ("agv", "rad"),
    ("reference", "rad"),
    ("valid", "bool"),
    ("mean_phi", "1"),
    ("sensor_angles_deg", "deg"),
    ("out_of_range", "fraction"),
)


def _as_read(p: ProcessedRun) -> ProcessedRun:
    """What :func:`_read_processed` returns from the file :func:`write_processed` makes of ``p``, built in memory:
    each array a C-ordered copy at its stored dtype (``valid`` as bool; h5py reads C order), the attributes through their stored forms (JSON text,
    float)."""
    arrays = {k: None if getattr(p, k) is None else np.array(getattr(p, k), order="C") for k, _ in _DATASETS}
    arrays["valid"] = arrays["valid"].astype(bool)
    return ProcessedRun(
        run_id=str(p.run_id),
        run=json.loads(json.dumps(p.run, default=str)),
        flags=json.loads(json.dumps(p.flags)),
        unusable=str(p.unusable),
        quantizer_gain=None if p.quantizer_gain is None else np.array(p.quantizer_gain, float),
        **{k: float(getattr(p, k)) for k in _FLOAT_ATTRS},
        **arrays,
    )


def read_processed(path) -> ProcessedRun:
    """Read a processed run written by :func:`write_processed` (once per file version:
    :func:`analysis.processing.ingest.read_once`).

    Parameters
    ----------
    path : str or Path
        The HDF5 file.

    Returns
    -------
    ProcessedRun

    Raises
    ------
    ProcessingError
        Not a processed-run file (format attribute).
    """
    from analysis.processing.ingest import read_once

    return read_once(path, _read_processed)


def _check_processed(f, path) -> None:
    """Refuse an open HDF5 file that is not a processed run (its ``format`` attribute), naming the file."""
    if f.attrs.get("format") != PROCESSED_FORMAT:
        raise ProcessingError(f"{path}: expected format {PROCESSED_FORMAT!r}, found {f.attrs.get('format')!r}")


def read_processed_header(path) -> dict:
    """A processed run's attributes only, without its time series.

    Parameters
    ----------
    path : path
        A file written by :func:`write_processed`.

    Returns
    -------
    dict
        ``run_id``, ``run`` (the run-sheet row), ``unusable`` and ``has_reference`` — what :func:`read_processed`
        returns in ``run_id``, ``run``, ``unusable`` and ``reference is not None``.

    Raises
    ------
    ProcessingError
        Not a processed run file.
    """
    import h5py

    with h5py.File(path, "r") as f:
        _check_processed(f, path)
        return {
            "run_id": str(f.attrs["run_id"]),
            "run": json.loads(f.attrs["run"]),
            "unusable": str(f.attrs.get("unusable", "")),
            "has_reference": "reference" in f,
        }


def read_forced_run(path) -> ProcessedRun:
    """A processed run with only the series the sine correlation reads (:func:`correlate_forced_run`).

    The AGV harmonics, the flow harmonics at x_m and the reference (where stored) and every attribute, as
    :func:`read_processed` reads them; the other series (time, tau, phi, harmonics at the compressor face, valid
    wires, mean flows, sensor angles, out-of-range fractions) are not read and are None.

    Parameters
    ----------
    path : str or Path
        A file written by :func:`write_processed`.

    Returns
    -------
    ProcessedRun
        With ``agv``, ``harmonics_xm``, ``reference`` (None if not stored) and the attributes.

    Raises
    ------
    ProcessingError
        Not a processed-run file (format attribute).
    """
    return _read_processed(path, _CORRELATED_SERIES)


#: the series of a processed file that :func:`correlate_forced_run` reads
_CORRELATED_SERIES = ("agv", "harmonics_xm", "reference")


def _read_processed(path, series=None) -> ProcessedRun:
    """The processed run in ``path``; of its series only those named in ``series`` (None: all; the others None)."""
    import h5py

    with h5py.File(path, "r") as f:
        _check_processed(f, path)
        stored = set(f) if series is None else set(f) & set(series)  # one listing, not a lookup per series
        g = lambda k: f[k][()] if k in stored else None  # noqa: E731
        valid = g("valid")
        return ProcessedRun(
            str(f.attrs["run_id"]),
            json.loads(f.attrs["run"]),
            float(f.attrs["fs"]),
            g("time"),
            g("tau"),
            g("phi"),
            g("harmonics"),
            g("harmonics_xm"),
            g("agv"),
            g("reference"),
            float(f.attrs["f_rotor_hz"]),
            float(f.attrs["wheel_speed"]),
            None if valid is None else valid.astype(bool),
            g("mean_phi"),
            g("sensor_angles_deg"),
            float(f.attrs["axial_station"]),
            g("out_of_range"),
            json.loads(f.attrs["flags"]),
            str(f.attrs.get("unusable", "")),
            float(f.attrs.get("timing_std_s", 0.0)),
            float(f.attrs.get("gain_var_rel", 0.0)),
            np.asarray(f.attrs["quantizer_gain"], float) if "quantizer_gain" in f.attrs else None,
        )


# ============================================================================ spectra of a run
def run_spectra(p: ProcessedRun, *, nperseg: int = 1024, window: tuple[float, float] | None = None):
    """Two-sided Welch PSDs of the run's complex harmonics at the sensor station x_m, rotor-frequency units.

    At x_m, as the model's outputs (Eq. 3.48), so the analytical PSD of Fig. 4.17 compares directly.

    Parameters
    ----------
    p : ProcessedRun
    nperseg : int
        Welch segment length, samples (at most the record).
    window : (t_start, t_end) s from the record start, optional
        Restrict to a time window (e.g. before stall).

    Returns
    -------
    analysis.processing.spectra.Spectrum with ``psd`` shape (n_harmonics, n_freq)
    """
    from analysis.processing.spectra import welch_two_sided

    h = p.harmonics_xm
    if window is not None:
        t = p.time - p.time[0]
        h = h[(t >= window[0]) & (t < window[1])]
    nps = int(min(nperseg, h.shape[0]))
    return welch_two_sided(h.T, p.fs, nperseg=nps, f_rotor_hz=p.f_rotor_hz)


# ============================================================================ correlation of a forced run
def _longest_finite_stretch(mask: np.ndarray) -> tuple[int, int]:
    """[start, stop) of the longest run of True in ``mask``."""
    m = np.concatenate([[False], np.asarray(mask, bool), [False]])
    d = np.diff(m.astype(int))
    starts, stops = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    if starts.size == 0:
        return 0, 0
    k = int(np.argmax(stops - starts))
    return int(starts[k]), int(stops[k])


def refine_frequency(x: np.ndarray, fs: float, f_guess: float, *, rel_span: float = 3e-3, n_grid: int = 121) -> float:
    """Frequency (Hz, signed) near ``f_guess`` maximizing |correlation| of complex ``x`` (n_samples,).

    The correlations on the grid are evaluated block-separably (:func:`_grid_correlations`: a few thousand
    exponentials instead of one per grid point and sample). Their rounding (below 1e-12 of ``sum |x|``) can
    change which grid point is largest only when another comes within :data:`_NEAR_TIE` of it; then the direct
    sums decide (:func:`_direct_refinement`), so the grid point returned is the direct sums' own.

    Parameters
    ----------
    x : complex array, shape (n_samples,)
        Signal (mean removed before correlating).
    fs : float
        Sample rate, Hz.
    f_guess : float
        Starting frequency, Hz, signed (positive: ``x ~ e^{+i 2 pi f t}``).
    rel_span : float
        Half-width of the search grid relative to ``f_guess``.
    n_grid : int
        Grid points.

    Returns
    -------
    float
        The grid frequency of the largest ``|sum x e^{-i 2 pi f t}|``, Hz.
    """
    grid = f_guess * (1 + np.linspace(-rel_span, rel_span, n_grid))
    xs = x - np.mean(x)
    vals = _grid_correlations(xs, fs, grid)
    j = int(np.argmax(vals))
    others = np.delete(vals, j)
    if np.all(others < vals[j] - _NEAR_TIE * np.sum(np.abs(xs))):  # False for NaN: the direct sums decide
        return float(grid[j])
    return _direct_refinement(xs, fs, grid, f_guess)


#: Relative gap (to ``sum |x|``) between the two largest grid correlations below which
#: :func:`refine_frequency` recomputes them directly: the rounding of either evaluation is below
#: ``(n_samples + 4 pi |f t|_max) eps sum |x|`` (about 1e-12 of it for a 10 s record), far under this.
_NEAR_TIE = 1e-7


def _grid_correlations(xs: np.ndarray, fs: float, grid: np.ndarray) -> np.ndarray:
    """``|sum_k xs_k e^{-i 2 pi f t_k}|`` at each grid frequency, with ``e^{-i 2 pi f (L q + r)/fs}`` factored into
    ``e^{-i 2 pi f L q/fs} e^{-i 2 pi f r/fs}`` (blocks of L ~ sqrt(n) samples): shape (n_grid,)."""
    n = xs.size
    block = max(1, int(np.ceil(np.sqrt(n))))
    n_blocks = -(-n // block)
    padded = np.zeros(n_blocks * block, complex)
    padded[:n] = xs
    within = np.exp(-2j * np.pi * np.outer(grid, np.arange(block) / fs))  # (n_grid, L)
    between = np.exp(-2j * np.pi * np.outer(grid, block * np.arange(n_blocks) / fs))  # (n_grid, n_blocks)
    return np.abs(np.sum(between * (within @ padded.reshape(n_blocks, block).T), axis=1))


def _direct_refinement(xs: np.ndarray, fs: float, grid: np.ndarray, f_guess: float) -> float:
    """The grid frequency of the largest direct sum ``|xs @ e^{-i 2 pi f t}|`` (first of equals; ``f_guess`` when
    none is comparable, e.g. NaN samples), in chunks of grid points to bound the (chunk, n_samples) matrix."""
    t = np.arange(xs.size) / fs
    best, best_val = f_guess, -1.0
    step = max(1, int(2e6 // max(xs.size, 1)))
    for i in range(0, grid.size, step):  # loop over chunks of grid points, not samples
        g = grid[i : i + step]
        vals = np.abs(np.exp(-2j * np.pi * np.outer(g, t)) @ xs)
        j = int(np.argmax(vals))
        if vals[j] > best_val:
            best, best_val = float(g[j]), float(vals[j])
    return best


def _refined_excitation_frequency(seg: np.ndarray, fs: float, f0: float) -> float:
    """The excitation frequency refined on the excited input harmonic, snapped to whole periods when as good.

    Parameters
    ----------
    seg : array, shape (n_samples,)
        The excited input harmonic (or the reference) over the correlated stretch, rad.
    fs : float
        Sample rate, Hz.
    f0 : float
        Starting frequency (run sheet times measured rotor frequency), Hz; signed (negative: counter-rotating).

    Returns
    -------
    float
        Refined frequency, Hz, same sign convention as ``f0``.
    """
    f0 = refine_frequency(seg, fs, f0)
    # the excitation frequencies were chosen to fit whole periods in the record (App. C.2): prefer the
    # whole-period frequency next to the refined one when it explains the signal as well (flat peak)
    T = seg.size / fs
    f_snap = np.round(f0 * T) / T
    tt = np.arange(seg.size) / fs
    mag = lambda f: abs(np.sum((seg - seg.mean()) * np.exp(-2j * np.pi * f * tt)))  # noqa: E731
    if abs(f_snap - f0) < 0.5 / T and mag(f_snap) >= (1 - 1e-3) * mag(f0):
        f0 = f_snap
    return f0


def _remove_anti_alias(rc, anti_alias: dict) -> None:
    """Divide the known anti-alias filter out of a correlation's outputs, in place (Eq. C.19).

    ``y_plus`` / ``y_minus`` by the filter response A at +/- the excitation frequency, their noise by |A|^2 and
    the y rows and columns of the cross-spectral matrices (outputs first in ``[y, z_aug]``) by A.
    """
    from analysis.rigdata.description import bessel_response

    for attr, s in (("y_plus", +1), ("y_minus", -1)):
        A = bessel_response(s * abs(rc.f0_hz), anti_alias["order"], anti_alias["cutoff_hz"])
        setattr(rc, attr, getattr(rc, attr) / A)
        noise_attr = "noise_plus" if s > 0 else "noise_minus"
        setattr(rc, noise_attr, getattr(rc, noise_attr) / np.abs(A) ** 2)
        csd_attr = "csd_plus" if s > 0 else "csd_minus"
        if getattr(rc, csd_attr) is not None:  # outputs first in [y, z_aug]: undo the filter on the y rows
            S = getattr(rc, csd_attr)
            d = np.ones(S.shape[0], complex)
            d[: rc.y_plus.size] = 1 / A
            setattr(rc, csd_attr, d[:, None] * S * np.conj(d)[None, :])


def correlate_forced_run(
    p: ProcessedRun,
    *,
    settle_s: float = 0.0,
    integration_s: float | None = None,
    mode: str = "trim",
    refine: bool = True,
    min_excitation_fraction: float = 0.2,
    anti_alias: dict | None = None,
):
    """Sine-correlate a forced (or closed-loop, referenced) run; returns (RunCorrelation or None, flags).

    The excitation frequency is taken from the run sheet (rotor frequencies) times the measured rotor
    frequency, then refined on the excited input harmonic (the generator may run on the nominal speed).
    Inputs are the measured AGV harmonics (rad); outputs are the flow harmonics at the sensor station x_m
    (as the model's ``transfer_function``, Eq. 3.48) with the known anti-alias filter removed
    (Eq. C.19: ``G = A_phi^-1 G2 G1^-1``).

    Bad input is reported, never silently used: an empty excitation segment (input amplitude below
    ``min_excitation_fraction`` of the run sheet's), NaN samples (the longest finite stretch is used if it
    holds at least one period, else the point is dropped), a frequency that does not fit whole periods
    (trimmed, or rejected with ``mode='strict'``).

    Parameters
    ----------
    p : ProcessedRun
        A processed forced run: run-sheet row (``excitation_harmonic`` q, ``excitation_frequency`` in rotor
        frequencies, ``excitation_direction``, ``excitation_amplitude_deg``), AGV harmonics (rad, shape
        (n_samples, n_in)), flow harmonics at x_m (shape (n_samples, n_out)), optional reference.
    settle_s : float
        Start of the record left out before correlating, s.
    integration_s : float or None
        Integration time, s (None: the rest of the record).
    mode : {"trim", "strict"}
        Whole-period handling of :func:`analysis.processing.transfer.correlate_run`.
    refine : bool
        Refine the excitation frequency on the excited input harmonic (snapped to whole periods when as good).
    min_excitation_fraction : float
        Input amplitude below this fraction of the run sheet's: empty excitation segment, point dropped.
    anti_alias : dict or None
        Config ``processing.transfer.anti_alias`` (keys ``order``, ``cutoff_hz`` in Hz, schema defaults): the
        DAQ's Bessel filter divided out of the outputs; None: left in.

    Returns
    -------
    rc : RunCorrelation or None
        Correlations ``u_plus``/``u_minus``, ``y_plus``/``y_minus`` at ``±f0`` with noise and metadata (harmonic,
        direction, refined and nominal f0 in Hz, timing and gain errors); None when the point is dropped.
    flags : list of str
        What was found wrong or degraded, one line each, naming the run.
    """
    from analysis.processing import transfer as tf

    run = p.run
    flags: list[str] = []
    if p.unusable:
        return None, [f"{p.run_id}: unusable run ({p.unusable}); no transfer-function point"]
    q = int(run.get("excitation_harmonic", -1))
    f_nom = float(run.get("excitation_frequency", np.nan))
    if q < 0 or not np.isfinite(f_nom) or p.agv is None:
        return None, [f"{p.run_id}: not a forced run (no excitation harmonic/frequency or no AGV log)"]
    sign = -1.0 if str(run.get("excitation_direction", "co")) == "counter" else 1.0
    u = p.agv.T  # (n_in, n)
    y = p.harmonics_xm.T  # (n_out, n)
    src = p.reference.T if p.reference is not None else u
    finite = np.all(np.isfinite(y), axis=0) & np.all(np.isfinite(u), axis=0)
    a, b = 0, y.shape[1]
    if not finite.all():
        a, b = _longest_finite_stretch(finite)
        flags.append(
            f"{p.run_id}: {int((~finite).sum())} non-finite samples in the excitation record; "
            f"correlating the longest finite stretch {a / p.fs:.2f}-{b / p.fs:.2f} s"
        )
    if b - a < 2:
        flags.append(f"{p.run_id}: empty excitation segment (no finite samples); point dropped")
        return None, flags
    f0 = sign * f_nom * p.f_rotor_hz
    if refine:
        f0 = _refined_excitation_frequency(src[q, a:b], p.fs, f0)
    try:
        rc = tf.correlate_run(
            p.run_id,
            u[:, a:b],
            y[:, a:b],
            p.fs,
            abs(f0),
            p.f_rotor_hz,
            settle_s=settle_s,
            integration_s=integration_s,
            mode=mode,
            reference=None if p.reference is None else p.reference[a:b, q],
            reference_all=None if p.reference is None else p.reference[a:b].T,
        )
    except ProcessingError as exc:
        flags.append(f"{p.run_id}: {exc}; point dropped")
        return None, flags
    if rc.window.note:
        flags.append(f"{p.run_id}: {rc.window.note}")
    amp_expected = np.deg2rad(float(run.get("excitation_amplitude_deg", np.nan)))
    amp_found = abs(rc.u_plus[q] if sign > 0 else rc.u_minus[q])
    if q == 0:
        amp_found *= 2  # real cosine on the zeroth harmonic: half the amplitude at each sign
    if np.isfinite(amp_expected) and amp_found < min_excitation_fraction * amp_expected:
        flags.append(
            f"{p.run_id}: empty excitation segment: input harmonic {q} amplitude {np.rad2deg(amp_found):.3g} deg, "
            f"expected about {np.rad2deg(amp_expected):.3g} deg; point dropped"
        )
        return None, flags
    if anti_alias:
        _remove_anti_alias(rc, anti_alias)
    rc.timing_std_s = p.timing_std_s
    rc.gain_var_rel = p.gain_var_rel
    degraded = any("DEGRADED" in f for f in p.flags)
    if degraded:
        flags.append(f"{p.run_id}: harmonic fit degraded by excluded wires; its transfer-function points are flagged")
    rc.meta.update(
        {
            "degraded": degraded,
            "timing_std_s": p.timing_std_s,
            "gain_std_rel": float(np.sqrt(p.gain_var_rel)),
            "quantizer_gain_mean": None if p.quantizer_gain is None else float(np.mean(p.quantizer_gain)),
            "harmonic": q,
            "direction": "counter" if sign < 0 else "co",
            "f0_refined_hz": rc.f0_hz,
            "f0_nominal_hz": f_nom * p.f_rotor_hz,
        }
    )
    return rc, flags
