"""Raw instrument-log formats of the MIT three-stage rig (thesis §2.3) — readers and writers.

The layout of a campaign (documented in ``docs/raw-formats.md``; where it lives:
:mod:`analysis.rigdata.campaign`)::

    <campaign>/runs.tsv                     run sheet (one row per run)
    <campaign>/<run_id>/manifest.yaml       run description and list of files
    <campaign>/<run_id>/hotwire.h5          16 hot-wires + rotor pick-up + throttle (DAQ clock)
    <campaign>/<run_id>/agv.h5              12 AGV encoders (servo controllers' own clock)
    <campaign>/<run_id>/scanivalve.txt      one Scanivalve scan (steady runs)
    <campaign>/<run_id>/scanivalve_<k>.txt  several scans; hotwire_<k>.h5 several records

``<campaign>`` is a recorded campaign's folder (anywhere, never written) or ``data/simulated/<name>/raw``
(the simulator's tree, with the ground truth beside it in ``data/simulated/<name>/truth`` — never read by the
analysis).

The readers validate every file and raise :class:`RawFormatError` (a ``ValueError``) whose message
names the file, the group/dataset/column and what was expected vs found. HDF5 files are opened
read-only. The writers (used by the simulator only) produce byte-identical files for identical input:
no object timestamps, fixed attribute order, a fixed HDF5 file-format version.

HDF5 conventions (NWB ``TimeSeries``-like): time on axis 0; every dataset has a ``unit`` attribute;
raw ADC counts carry ``conversion`` and ``offset`` (``volts = counts * conversion + offset``);
sampling is ``starting_time`` (dataset, s) with attribute ``rate`` (Hz).
"""

from __future__ import annotations

import io
import math
import re
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath, PureWindowsPath
from typing import Any

import numpy as np
import pandas as pd
import yaml

__all__ = [
    "RawFormatError",
    "HotwireLog",
    "AgvLog",
    "ScanivalveScan",
    "read_hotwire_log",
    "read_agv_log",
    "read_scanivalve",
    "read_run_sheet",
    "read_manifest",
    "check_trigger",
    "agv_log_of",
    "validate_run",
    "INSTRUMENTS",
    "REQUIRED_INSTRUMENTS",
    "PLAUSIBLE_LIMITS",
    "write_hotwire_log",
    "write_agv_log",
    "write_scanivalve",
    "write_run_sheet",
    "write_manifest",
    "PRESSURE_UNITS_PA",
    "RUN_KINDS",
    "NOMINAL",
    "RUN_SHEET_COLUMNS",
    "HOTWIRE_FORMAT",
    "AGV_FORMAT",
    "FORMAT_VERSION",
]

FORMAT_VERSION = "1.0"
HOTWIRE_FORMAT = "stallscope-hotwire"
AGV_FORMAT = "stallscope-agv-encoder"
SCANIVALVE_MAGIC = "# Scanivalve DSA scan"

N_HOTWIRES = 16
N_VANES = 12
HOTWIRE_RATE_HZ = 500.0
AGV_RATE_HZ = 2000.0
ENCODER_COUNTS_PER_REV = 4096

#: Engineering units the scanner software can be configured for, and their value in pascal.
PRESSURE_UNITS_PA = {
    "Pa": 1.0,
    "kPa": 1000.0,
    "mbar": 100.0,
    "psi": 6894.757293168361,
    "inH2O": 249.08891,  # at 4 degC (conventional)
    "mmH2O": 9.80665,
    "Torr": 133.32236842105263,
}

RUN_KINDS = ("calibration", "steady", "noise", "forced", "stall")
DIRECTIONS = ("none", "co", "counter")
CONTROLLERS = ("none", "HF", "HFC", "DF", "HF-8", "DF-8", "LQG")  # -8: every other hot-wire; LQG: §5.2.1
#: ``rig_variant`` of a run on the design compressor (``model.compressor``); other names are simulator variants.
NOMINAL = "nominal"

#: Run-sheet columns (order as written) and their dtype kind.
RUN_SHEET_COLUMNS = {
    "run_id": "str",
    "kind": "str",
    "distortion": "str",  # label: uniform, d08, d19
    "distortion_magnitude": "float",  # inlet dynamic heads (Eq. 2.1)
    "distortion_extent_deg": "float",
    "screen_angle_deg": "float",  # screen rotation of the (first) record
    "mean_flow": "float",  # operating point phi (start of the ramp for stall runs)
    "end_flow": "float",  # stall runs: flow at the end of the throttle ramp; else NaN
    "flow_label": "str",  # e.g. 'stall+17%'
    "controller": "str",  # none, HF, HFC, DF, HF-8, DF-8, LQG
    "excitation_harmonic": "int",  # -1 when unforced
    "excitation_frequency": "float",  # rotor frequencies; NaN when unforced
    "excitation_amplitude_deg": "float",
    "excitation_direction": "str",  # none, co, counter
    "rotor_speed_rpm": "float",  # nominal rotor speed (calibration flows use reduced speeds)
    "screen_step_deg": "float",  # steady profile maps: screen rotation between scans; else NaN
    "duration_s": "float",  # recorded length (after settling); stall runs: throttle-ramp time
    "settle_s": "float",  # excitation/settling time before recording starts
    "seed": "int",
    "rig_variant": "str",  # 'nominal' (design compressor) or a key of simulation.rig_variants
}

#: Simulator-only columns: optional in a recorded campaign's sheet (filled with these values when absent).
OPTIONAL_RUN_SHEET_COLUMNS = {"seed": -1, "rig_variant": NOMINAL}


class RawFormatError(ValueError):
    """A raw log does not follow the documented format.

    The message names the file, the group/dataset/column and the expected vs found value.
    """


def _fail(path, where: str, expected: str, found) -> RawFormatError:
    return RawFormatError(f"{path}: {where}: expected {expected}, found {found}")


# =============================================================================================== data
@dataclass
class HotwireLog:
    """One hot-wire acquisition (16 bridge voltages at 500 Hz on the DAQ clock).

    Attributes
    ----------
    time : ndarray, shape (n_samples,)
        Sample times, s, DAQ clock (``starting_time + k / sample_rate``).
    voltages : ndarray, shape (n_samples, 16)
        Bridge voltages, V (``counts * conversion + offset``).
    counts : ndarray, shape (n_samples, 16)
        Raw 16-bit ADC counts.
    sample_rate : float
        Hz (500).
    sensor_angles_deg : ndarray, shape (16,)
        Circumferential position of each hot-wire, degrees, positive with the rotor.
    axial_station : float
        Nondimensional axial station ``x_m`` (mean radii, negative upstream).
    probe_ids : list of str, length 16
    start_time : str
        ISO-8601 start of the acquisition.
    trigger_time : float
        Time of the shared trigger pulse, s, DAQ clock.
    trigger_id : int
        Sequence number of the trigger pulse (the same in the AGV log of the run).
    rotor_pickup : ndarray, shape (n_samples,)
        Frequency-to-voltage output of the 60-tooth magnetic pick-up, V (``rotor_pickup_volts_per_hz``).
    rotor_pickup_volts_per_hz : float
        V per Hz of tooth-passing frequency; rotor speed [rev/s] = V / (volts_per_hz * teeth).
    rotor_pickup_teeth : int
        60.
    throttle : ndarray, shape (n_samples,)
        Throttle position, fraction of fully open.
    screen_angle_deg : float
        Distortion-screen rotation during the record.
    conversion, offset : float
        ADC scaling, V per count and V.
    path : pathlib.Path
    attrs : dict
        Remaining root attributes (run id, campaign, ...).
    """

    time: np.ndarray
    voltages: np.ndarray
    counts: np.ndarray
    sample_rate: float
    sensor_angles_deg: np.ndarray
    axial_station: float
    probe_ids: list
    start_time: str
    trigger_time: float
    rotor_pickup: np.ndarray
    throttle: np.ndarray
    path: Path
    trigger_id: int = 0
    rotor_pickup_volts_per_hz: float = 1e-3
    rotor_pickup_teeth: int = 60
    screen_angle_deg: float = 0.0
    conversion: float = 1.0
    offset: float = 0.0
    attrs: dict = field(default_factory=dict)
    adc_bits: int = 16

    @property
    def n_samples(self) -> int:
        return int(self.voltages.shape[0])

    @property
    def rotor_speed_hz(self) -> np.ndarray:
        """Rotor speed from the pick-up, rev/s, shape (n_samples,)."""
        return self.rotor_pickup / (self.rotor_pickup_volts_per_hz * self.rotor_pickup_teeth)


@dataclass
class AgvLog:
    """The 12 AGV servo controllers' log (2 kHz on the controllers' own, drifting clock).

    Attributes
    ----------
    time : ndarray, shape (n_samples,)
        s, controller clock.
    encoder_counts : ndarray, int, shape (n_samples, 12)
        Incremental shaft-encoder counts relative to the zero (undeflected) vane position.
    commanded_deg : ndarray, shape (n_samples, 12)
        Deflection commanded to each servo (after the ±15° limit), degrees.
    vane_angles_deg : ndarray, shape (12,)
        Circumferential position of each AGV, degrees.
    sample_rate : float
        Hz (2000, nominal, controller clock).
    counts_per_rev : int
        4096.
    trigger_time : float
        Shared trigger pulse, s, controller clock.
    trigger_id : int
    reference_deg : ndarray or None, shape (n_samples, 12)
        External reference (excitation) signal added to the controller output in closed-loop runs.
    path : pathlib.Path
    """

    time: np.ndarray
    encoder_counts: np.ndarray
    commanded_deg: np.ndarray
    vane_angles_deg: np.ndarray
    sample_rate: float
    counts_per_rev: int
    trigger_time: float
    path: Path
    trigger_id: int = 0
    reference_deg: np.ndarray | None = None
    attrs: dict = field(default_factory=dict)

    @property
    def deflection_deg(self) -> np.ndarray:
        """Measured vane deflections from the encoders, degrees, shape (n_samples, 12)."""
        return self.encoder_counts * (360.0 / self.counts_per_rev)


@dataclass
class ScanivalveScan:
    """One Scanivalve scan (per-port time-averaged pressures).

    Attributes
    ----------
    table : pandas.DataFrame
        Columns ``port`` (int), ``channel`` (str), ``pressure`` (as logged, in ``unit``) and
        ``pressure_Pa`` (gauge pressure relative to ambient, Pa, converted explicitly).
    screen_angle_deg, ambient_pressure_Pa, ambient_temperature_K : float
    unit : str
        Engineering unit named in the header.
    header : dict
        All header fields (strings).
    path : pathlib.Path
    """

    table: pd.DataFrame
    screen_angle_deg: float
    ambient_pressure_Pa: float
    ambient_temperature_K: float
    unit: str
    path: Path
    header: dict = field(default_factory=dict)

    def pressure(self, channel: str) -> float:
        """Gauge pressure of one channel, Pa.

        Parameters
        ----------
        channel : str
            Channel name of the port map (e.g. ``orifice_dp``, ``pitot_total_3``).

        Returns
        -------
        float
            Pa.

        Raises
        ------
        RawFormatError
            The scan has no row for that channel.
        """
        rows = self.table.loc[self.table["channel"] == channel, "pressure_Pa"]
        if rows.empty:
            raise _fail(self.path, "column 'channel'", f"a row for channel {channel!r}", "none")
        return float(rows.iloc[0])

    @property
    def air_density(self) -> float:
        """Ambient density, kg/m^3, ideal gas (R = 287.05 J/(kg K))."""
        return self.ambient_pressure_Pa / (287.05 * self.ambient_temperature_K)


# =============================================================================================== HDF5 helpers
def _open_h5(path):
    import h5py

    path = Path(path)
    if not path.exists():
        raise _fail(path, "file", "an existing HDF5 file", "no such file")
    try:
        return h5py.File(path, "r")
    except OSError as exc:  # truncated / not HDF5
        raise RawFormatError(
            f"{path}: file: expected a readable HDF5 file, found an unreadable or truncated file ({exc})"
        ) from None


def _dataset(f, path, name, *, ndim=None, unit=None, attrs=()):
    """The data of dataset ``name`` and its ``unit`` attribute (checked) and those of ``attrs`` it has: each read
    once, the others not read (every HDF5 lookup costs ~0.2 ms)."""
    import h5py

    try:
        obj = f[name]
    except KeyError:
        raise _fail(path, f"dataset '{name}'", "present", "missing") from None
    if not isinstance(obj, h5py.Dataset):
        raise _fail(path, f"'{name}'", "a dataset", type(obj).__name__)
    if ndim is not None and obj.ndim != ndim:
        raise _fail(path, f"dataset '{name}'", f"{ndim} dimension(s)", f"shape {obj.shape}")
    stored = obj.attrs
    found = {k: stored[k] for k in ("unit", *attrs) if k in stored}
    found_unit = found.get("unit")
    if isinstance(found_unit, bytes):
        found_unit = found_unit.decode()
    if found_unit is None:
        raise _fail(path, f"dataset '{name}' attribute 'unit'", "present", "missing")
    if unit is not None and found_unit != unit:
        raise _fail(path, f"dataset '{name}' attribute 'unit'", repr(unit), repr(found_unit))
    try:
        data = obj[()]
    except OSError as exc:
        raise RawFormatError(
            f"{path}: dataset '{name}': expected readable data, found a truncated or corrupt dataset ({exc})"
        ) from None
    return data, found


def _attr(attrs, path, where, key):
    if key not in attrs:
        raise _fail(path, f"{where} attribute '{key}'", "present", "missing")
    value = attrs[key]
    if isinstance(value, bytes):
        value = value.decode()
    if isinstance(value, np.generic):
        value = value.item()
    return value


def _num_attr(attrs, path, where, key, *, integer=False, positive=False):
    """A scalar numeric attribute (an integer if ``integer``; finite; > 0 if ``positive``), else a RawFormatError
    naming the file, the dataset and the attribute (arrays, strings and booleans are refused)."""
    value = _attr(attrs, path, where, key)
    kind = "an integer" if integer else "a number"
    if isinstance(value, np.ndarray):
        raise _fail(
            path,
            f"{where} attribute '{key}'",
            f"a scalar ({kind})",
            f"an array of shape {value.shape}: {np.array2string(value.ravel()[:4], separator=', ')}",
        )
    if isinstance(value, (str, bytes, bool)) or not isinstance(value, (int, float)):
        raise _fail(path, f"{where} attribute '{key}'", kind, f"{type(value).__name__} {value!r}")
    if integer and not isinstance(value, int):
        raise _fail(path, f"{where} attribute '{key}'", kind, f"{type(value).__name__} {value!r}")
    if not math.isfinite(value):
        raise _fail(path, f"{where} attribute '{key}'", f"a finite {kind[2:] if integer else 'number'}", repr(value))
    if positive and not value > 0:
        raise _fail(path, f"{where} attribute '{key}'", f"{kind} > 0", repr(value))
    return int(value) if integer else float(value)


def _str(value):
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.generic):
        return value.item()
    return value


def _check_rate(path, where, found, expected):
    if not np.isfinite(found) or abs(float(found) - expected) > 1e-9 * expected:
        raise _fail(path, f"{where} attribute 'rate'", f"{expected:g} Hz", f"{found} Hz")


def _check_finite(path, where, data):
    data = np.asarray(data)
    # real numbers tested as stored (float32 -> float64 keeps finiteness): no float64 copy of a large log
    bad = ~np.isfinite(data if data.dtype.kind in "fiu" else np.asarray(data, dtype=float))
    if bad.any():
        idx = np.argwhere(bad)
        first = tuple(int(i) for i in idx[0])
        raise _fail(
            path, f"dataset '{where}'", "finite values", f"{int(bad.sum())} NaN/inf values (first at index {first})"
        )


def _root_attrs(f) -> dict:
    """The root attributes of an open log, each read once (bytes decoded, numpy scalars as Python numbers)."""
    return {k: _str(v) for k, v in f.attrs.items()}


def _check_attr_format(root: dict, path, expected):
    fmt = _str(root.get("format"))
    if fmt != expected:
        raise _fail(path, "root attribute 'format'", repr(expected), repr(fmt))
    version = _str(root.get("format_version"))
    if version != FORMAT_VERSION:
        raise _fail(path, "root attribute 'format_version'", repr(FORMAT_VERSION), repr(version))


# =============================================================================================== readers
def _hotwire_counts(f, path: Path, g: str) -> tuple[np.ndarray, int, float, float]:
    """The hot-wire ADC counts of an open log, validated: 16 channels, at least 2 samples, integer counts within
    the ``adc_bits`` range (the attribute on the dataset); with the dataset's ``conversion`` (V/count) and
    ``offset`` (V).

    Returns
    -------
    counts : int array, shape (n_samples, 16)
    bits : int
    conversion, offset : float
    """
    counts, a = _dataset(f, path, f"{g}/data", ndim=2, unit="V", attrs=("adc_bits", "conversion", "offset"))
    if counts.shape[1] != N_HOTWIRES:
        raise _fail(
            path,
            f"dataset '{g}/data'",
            f"{N_HOTWIRES} channels (shape (n_samples, {N_HOTWIRES}))",
            f"{counts.shape[1]} channels, shape {counts.shape}",
        )
    if counts.shape[0] < 2:
        raise _fail(path, f"dataset '{g}/data'", "at least 2 samples", counts.shape[0])
    if counts.dtype.kind == "f":
        _check_finite(path, f"{g}/data", counts)
        raise _fail(path, f"dataset '{g}/data' dtype", "16-bit integer ADC counts", counts.dtype)
    if counts.dtype.kind not in "iu":
        raise _fail(path, f"dataset '{g}/data' dtype", "16-bit integer ADC counts", counts.dtype)
    if "adc_bits" not in a and "adc_bits" in f.attrs:
        raise _fail(
            path,
            f"dataset '{g}/data' attribute 'adc_bits'",
            "present on the dataset (the ADC resolution of these counts)",
            "missing (found as a root attribute instead)",
        )
    bits = _num_attr(a, path, f"dataset '{g}/data'", "adc_bits", integer=True, positive=True)
    if not 8 <= bits <= 16:
        raise _fail(
            path,
            f"dataset '{g}/data' attribute 'adc_bits'",
            "8 to 16 (bits of the A/D converter; uint16 counts)",
            bits,
        )
    if counts.min() < 0 or counts.max() >= 2**bits:
        raise _fail(
            path,
            f"dataset '{g}/data'",
            f"counts in [0, {2**bits - 1}] ({bits}-bit)",
            f"range [{int(counts.min())}, {int(counts.max())}]",
        )
    conversion = _num_attr(a, path, f"dataset '{g}/data'", "conversion", positive=True)
    offset = _num_attr(a, path, f"dataset '{g}/data'", "offset")
    return counts, bits, conversion, offset


def read_hotwire_log(path) -> HotwireLog:
    """Read and validate a hot-wire log (HDF5).

    Parameters
    ----------
    path : str or Path
        ``hotwire.h5`` (or ``hotwire_<k>.h5``) of a run.

    Returns
    -------
    HotwireLog

    Raises
    ------
    RawFormatError
        Unreadable/truncated file, missing dataset or attribute, wrong shape (not 16 channels),
        wrong sample rate, NaN samples, counts outside the 16-bit range, inconsistent lengths.
    """
    path = Path(path)
    with _open_h5(path) as f:
        attrs = _root_attrs(f)
        _check_attr_format(attrs, path, HOTWIRE_FORMAT)
        g = "acquisition/hotwire"
        counts, bits, conversion, offset = _hotwire_counts(f, path, g)
        t0, ta = _dataset(f, path, f"{g}/starting_time", ndim=0, unit="s", attrs=("rate",))
        rate = _num_attr(ta, path, f"dataset '{g}/starting_time'", "rate", positive=True)
        _check_rate(path, f"dataset '{g}/starting_time'", rate, HOTWIRE_RATE_HZ)
        angles, _ = _dataset(f, path, f"{g}/sensor_angles", ndim=1, unit="deg")
        if angles.shape != (N_HOTWIRES,):
            raise _fail(path, f"dataset '{g}/sensor_angles'", f"shape ({N_HOTWIRES},)", angles.shape)
        probe_ids, _ = _dataset(f, path, f"{g}/probe_ids", ndim=1)
        if probe_ids.shape != (N_HOTWIRES,):
            raise _fail(path, f"dataset '{g}/probe_ids'", f"shape ({N_HOTWIRES},)", probe_ids.shape)
        x_m, _ = _dataset(f, path, f"{g}/axial_station", ndim=0)
        n = counts.shape[0]
        pickup, pa = _dataset(
            f, path, "acquisition/rotor_pickup/data", ndim=1, unit="V", attrs=("volts_per_hz", "teeth")
        )
        throttle, _ = _dataset(f, path, "acquisition/throttle/data", ndim=1)
        for name, arr in (("acquisition/rotor_pickup/data", pickup), ("acquisition/throttle/data", throttle)):
            if arr.shape[0] != n:
                raise _fail(path, f"dataset '{name}'", f"{n} samples (as acquisition/hotwire/data)", arr.shape[0])
            _check_finite(path, name, arr)
        trig, tra = _dataset(f, path, "acquisition/trigger/time", ndim=0, unit="s", attrs=("trigger_id",))
        trigger_id = _num_attr(tra, path, "dataset 'acquisition/trigger/time'", "trigger_id", integer=True)
        start_time = _str(_attr(attrs, path, "root", "session_start_time"))
        screen, _ = _dataset(f, path, "general/screen_angle", ndim=0, unit="deg")
        volts_per_hz = _num_attr(pa, path, "dataset 'acquisition/rotor_pickup/data'", "volts_per_hz", positive=True)
        teeth = _num_attr(pa, path, "dataset 'acquisition/rotor_pickup/data'", "teeth", integer=True, positive=True)
        for name, val in (
            ("acquisition/hotwire/starting_time", t0),
            ("acquisition/hotwire/axial_station", x_m),
            ("acquisition/trigger/time", trig),
            ("general/screen_angle", screen),
        ):
            if np.ndim(val) or not np.issubdtype(np.asarray(val).dtype, np.number) or not np.isfinite(val):
                raise _fail(path, f"dataset '{name}'", "a finite number", repr(val))
    voltages = counts.astype(float) * conversion + offset
    time = float(t0) + np.arange(n) / rate
    if not (time[0] - 1e-9 <= float(trig) <= time[-1] + 1e-9):
        raise _fail(
            path,
            "dataset 'acquisition/trigger/time'",
            f"a time within the record [{time[0]:.6f}, {time[-1]:.6f}] s",
            f"{float(trig):.6f} s",
        )
    return HotwireLog(
        time=time,
        voltages=voltages,
        counts=counts,
        sample_rate=rate,
        sensor_angles_deg=np.asarray(angles, float),
        axial_station=float(x_m),
        probe_ids=[_str(p) for p in probe_ids],
        start_time=str(start_time),
        trigger_time=float(trig),
        rotor_pickup=np.asarray(pickup, float),
        throttle=np.asarray(throttle, float),
        path=path,
        trigger_id=trigger_id,
        rotor_pickup_volts_per_hz=volts_per_hz,
        rotor_pickup_teeth=teeth,
        screen_angle_deg=float(screen),
        conversion=conversion,
        offset=offset,
        attrs=attrs,
        adc_bits=bits,
    )


def read_agv_log(path) -> AgvLog:
    """Read and validate an AGV-encoder log (HDF5).

    Parameters
    ----------
    path : str or Path
        ``agv.h5`` (or ``agv_<k>.h5``) of a run.

    Returns
    -------
    AgvLog
        Encoder counts and deflections of the 12 vanes (deg), commanded deflections (deg), optional reference,
        controller-clock time (s), trigger time and id, vane angles (deg).

    Raises
    ------
    RawFormatError
        Unreadable file, missing dataset, not 12 vanes, wrong rate or counts per revolution, NaN
        commanded values, a trigger time outside the record.
    """
    path = Path(path)
    with _open_h5(path) as f:
        attrs = _root_attrs(f)
        _check_attr_format(attrs, path, AGV_FORMAT)
        g = "acquisition/encoder"
        counts, ea = _dataset(f, path, f"{g}/data", ndim=2, unit="count", attrs=("counts_per_rev",))
        if counts.shape[1] != N_VANES:
            raise _fail(
                path, f"dataset '{g}/data'", f"{N_VANES} vanes (shape (n_samples, {N_VANES}))", f"shape {counts.shape}"
            )
        if counts.dtype.kind not in "iu":
            raise _fail(path, f"dataset '{g}/data' dtype", "integer encoder counts", counts.dtype)
        cpr = _num_attr(ea, path, f"dataset '{g}/data'", "counts_per_rev", integer=True, positive=True)
        if cpr != ENCODER_COUNTS_PER_REV:
            raise _fail(path, f"dataset '{g}/data' attribute 'counts_per_rev'", ENCODER_COUNTS_PER_REV, cpr)
        t0, ta = _dataset(f, path, f"{g}/starting_time", ndim=0, unit="s", attrs=("rate",))
        rate = _num_attr(ta, path, f"dataset '{g}/starting_time'", "rate", positive=True)
        _check_rate(path, f"dataset '{g}/starting_time'", rate, AGV_RATE_HZ)
        n = counts.shape[0]
        cmd, _ = _dataset(f, path, "acquisition/commanded/data", ndim=2, unit="deg")
        if cmd.shape != counts.shape:
            raise _fail(
                path, "dataset 'acquisition/commanded/data'", f"shape {counts.shape} (as the encoder data)", cmd.shape
            )
        _check_finite(path, "acquisition/commanded/data", cmd)
        ref = None
        if "acquisition/reference/data" in f:
            ref, _ = _dataset(f, path, "acquisition/reference/data", ndim=2, unit="deg")
            if ref.shape != counts.shape:
                raise _fail(path, "dataset 'acquisition/reference/data'", f"shape {counts.shape}", ref.shape)
            _check_finite(path, "acquisition/reference/data", ref)
        vanes, _ = _dataset(f, path, "acquisition/vane_angles", ndim=1, unit="deg")
        if vanes.shape != (N_VANES,):
            raise _fail(path, "dataset 'acquisition/vane_angles'", f"shape ({N_VANES},)", vanes.shape)
        trig, tra = _dataset(f, path, "acquisition/trigger/time", ndim=0, unit="s", attrs=("trigger_id",))
        trigger_id = _num_attr(tra, path, "dataset 'acquisition/trigger/time'", "trigger_id", integer=True)
        for name, val in ((f"{g}/starting_time", t0), ("acquisition/trigger/time", trig)):
            if np.ndim(val) or not np.issubdtype(np.asarray(val).dtype, np.number) or not np.isfinite(val):
                raise _fail(path, f"dataset '{name}'", "a finite number", repr(val))
    time = float(t0) + np.arange(n) / rate
    if not (time[0] - 1e-9 <= float(trig) <= time[-1] + 1e-9):
        raise _fail(
            path,
            "dataset 'acquisition/trigger/time'",
            f"a time within the record [{time[0]:.6f}, {time[-1]:.6f}] s",
            f"{float(trig):.6f} s",
        )
    return AgvLog(
        time=time,
        encoder_counts=np.asarray(counts, dtype=np.int64),
        commanded_deg=np.asarray(cmd, float),
        vane_angles_deg=np.asarray(vanes, float),
        sample_rate=rate,
        counts_per_rev=cpr,
        trigger_time=float(trig),
        path=path,
        trigger_id=trigger_id,
        reference_deg=None if ref is None else np.asarray(ref, float),
        attrs=attrs,
    )


def check_trigger(hotwire: HotwireLog, agv: AgvLog) -> None:
    """Check that the hot-wire and AGV logs of a run share the same trigger pulse.

    Parameters
    ----------
    hotwire : HotwireLog
    agv : AgvLog
        The AGV log of the same record.

    Raises
    ------
    RawFormatError
        If the trigger sequence numbers differ (the logs belong to different acquisitions).
    """
    if hotwire.trigger_id != agv.trigger_id:
        raise _fail(
            agv.path,
            "dataset 'acquisition/trigger/time' attribute 'trigger_id'",
            f"{hotwire.trigger_id} (the trigger of {hotwire.path.name})",
            agv.trigger_id,
        )


_UNIT_RE = re.compile(r"^#\s*([A-Za-z_][A-Za-z0-9_ ]*?)\s*:\s*(.*?)\s*$")


def _digits(text: str) -> tuple[int, int]:
    """(significant digits, decimals) of a number as written: '-4.15949' -> (6, 5), '0.0031' -> (2, 4)."""
    mant = text.strip().lower().split("e")[0].lstrip("+-")
    decimals = len(mant.split(".", 1)[1]) if "." in mant else 0
    return len(mant.replace(".", "").lstrip("0")), decimals


def read_scanivalve(path, *, limits: dict | None = None) -> ScanivalveScan:
    """Read and validate a Scanivalve scan (text, as the scanner software writes it).

    The header names the engineering unit; pressures are converted explicitly to pascal.
    Ambient pressure and temperature carry their own unit in the header (``101325.0 Pa``, ``295.2 K``).

    A truncated write is refused: a row with missing or empty fields, or a file ending without a newline in a
    last value with fewer significant digits than the other rows (the scanner writes every row in full).
    Ambient pressure, temperature and screen angle must lie in physical ranges (``limits``, default
    :data:`PLAUSIBLE_LIMITS`: 50-110 kPa, 200-350 K, |angle| <= 720 deg). Port map and physics:
    :func:`validate_run`.

    Parameters
    ----------
    path : str or Path
        The scan file.
    limits : dict, optional
        ``ambient_pressure_Pa`` and ``ambient_temperature_K`` (low, high) and ``max_abs_screen_angle_deg``.

    Returns
    -------
    ScanivalveScan
        Ports, channels and pressures (Pa), the header's unit, screen angle (deg) and ambient conditions.

    Raises
    ------
    RawFormatError
        Missing header line, undeclared/unknown unit, missing column, non-numeric or NaN pressure,
        duplicate port, truncated last row, implausible ambient conditions or screen angle.
    """
    lim = {**PLAUSIBLE_LIMITS, **(limits or {})}
    path = Path(path)
    if not path.is_file():
        raise _fail(
            path,
            "file",
            "an existing Scanivalve text file",
            "no such file" if not path.exists() else "not a regular file",
        )
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise _fail(
            path, "file", "UTF-8 text", f"a byte that is not UTF-8 at offset {exc.start} ({exc.reason})"
        ) from None
    lines = text.splitlines()
    if not lines or lines[0].strip() != SCANIVALVE_MAGIC:
        raise _fail(path, "line 1", repr(SCANIVALVE_MAGIC), repr(lines[0] if lines else ""))
    header = {}
    body_start = None
    for i, line in enumerate(lines[1:], start=1):
        if line.startswith("#"):
            m = _UNIT_RE.match(line)
            if m:
                header[m.group(1).strip()] = m.group(2)
            continue
        body_start = i
        break
    if body_start is None:
        raise _fail(path, "table", "a header row 'port<TAB>channel<TAB>pressure' and data rows", "no table")
    for key in ("unit", "screen_angle", "ambient_pressure", "ambient_temperature"):
        if key not in header:
            raise _fail(path, f"header field '{key}'", "present", "missing")
    unit = header["unit"].strip()
    if unit not in PRESSURE_UNITS_PA:
        raise _fail(path, "header field 'unit'", f"one of {sorted(PRESSURE_UNITS_PA)}", repr(unit))
    amax = float(lim["max_abs_screen_angle_deg"])
    screen = _header_quantity(path, header, "screen_angle", {"deg": 1.0}, valid=(-amax, amax))
    p_amb = _header_quantity(path, header, "ambient_pressure", PRESSURE_UNITS_PA, valid=lim["ambient_pressure_Pa"])
    t_amb = _header_quantity(path, header, "ambient_temperature", {"K": 1.0}, valid=lim["ambient_temperature_K"])
    _check_scan_rows(path, text, lines, body_start)
    try:
        table = pd.read_csv(io.StringIO("\n".join(lines[body_start:])), sep="\t", dtype={"channel": str})
    except Exception as exc:  # pandas parser errors
        raise RawFormatError(
            f"{path}: table: expected tab-separated columns port, channel, pressure; found unparsable text ({exc})"
        ) from None
    for col in ("port", "channel", "pressure"):
        if col not in table.columns:
            raise _fail(path, f"column '{col}'", "present", f"columns {list(table.columns)}")
    pressure = pd.to_numeric(table["pressure"], errors="coerce")
    bad = pressure.isna() | ~np.isfinite(pressure.to_numpy(dtype=float, na_value=np.nan))
    if bad.any():
        row = int(np.flatnonzero(bad.to_numpy())[0])
        raise _fail(
            path,
            f"column 'pressure' (port {table['port'].iloc[row]})",
            "a finite number",
            repr(table["pressure"].iloc[row]),
        )
    if table["port"].duplicated().any():
        dup = table.loc[table["port"].duplicated(), "port"].iloc[0]
        raise _fail(path, "column 'port'", "unique port numbers", f"port {dup} more than once")
    table = table.assign(pressure=pressure.astype(float), pressure_Pa=pressure.astype(float) * PRESSURE_UNITS_PA[unit])
    table["port"] = table["port"].astype(int)
    return ScanivalveScan(
        table=table,
        screen_angle_deg=screen,
        ambient_pressure_Pa=p_amb,
        ambient_temperature_K=t_amb,
        unit=unit,
        path=path,
        header=header,
    )


def _check_scan_rows(path, text: str, lines: list, body_start: int) -> None:
    """Every table row complete (as many non-empty fields as the column header); a truncated last row refused."""
    head = lines[body_start].split("\t")
    rows = [(k + 1, line) for k, line in enumerate(lines[body_start + 1 :], start=body_start + 1) if line.strip()]
    cut = "" if text.endswith(("\n", "\r")) else " (the file ends there without a newline: a truncated write?)"
    for n, (lineno, line) in enumerate(rows):
        fields = line.split("\t")
        if len(fields) != len(head) or not all(f.strip() for f in fields):
            raise _fail(
                path,
                f"line {lineno}",
                f"{len(head)} tab-separated fields ({', '.join(head)})",
                f"{line!r}" + (cut if n == len(rows) - 1 else ""),
            )
    if cut and len(rows) > 1 and "pressure" in head:
        col = head.index("pressure")
        digits = np.array([_digits(line.split("\t")[col]) for _, line in rows], float)  # (n_rows, 2)
        typical = np.median(digits[:-1], axis=0)
        if np.all(digits[-1] < typical):  # shorter than the other rows both in significant digits and in decimals
            lineno, line = rows[-1]
            raise _fail(
                path,
                f"line {lineno} column 'pressure'",
                f"a complete last row (about {typical[0]:.0f} significant digits, {typical[1]:.0f} decimals as the other "
                f"rows) and a final newline",
                f"{line!r} with {digits[-1][0]:.0f} digit(s), {digits[-1][1]:.0f} decimal(s){cut}",
            )


def _header_quantity(path, header, key, units, valid=None):
    """Value of a ``# key: <value> <unit>`` header field in SI (``units``: unit -> factor); in ``valid`` (SI) if given."""
    parts = header[key].split()
    if len(parts) != 2:
        raise _fail(path, f"header field '{key}'", "'<value> <unit>'", repr(header[key]))
    value, unit = parts
    if unit not in units:
        raise _fail(path, f"header field '{key}' unit", f"one of {sorted(units)}", repr(unit))
    try:
        v = float(value)
    except ValueError:
        raise _fail(path, f"header field '{key}'", "a number", repr(value)) from None
    if not math.isfinite(v):
        raise _fail(path, f"header field '{key}'", "a finite number", value)
    si = v * units[unit]
    if valid is not None and not (valid[0] <= si <= valid[1]):
        si_unit = next(u for u, f in units.items() if f == 1.0)
        raise _fail(
            path,
            f"header field '{key}'",
            f"a value in [{valid[0]:g}, {valid[1]:g}] {si_unit} (physical range)",
            f"{value} {unit}",
        )
    return si


def read_run_sheet(path) -> pd.DataFrame:
    """Read and validate a campaign run sheet (tab-separated, one row per run).

    The simulator-only columns (:data:`OPTIONAL_RUN_SHEET_COLUMNS`: ``seed``, ``rig_variant``) may be left out of
    a recorded campaign's sheet. Errors name the file, the column and the run (its ``run_id``).

    Parameters
    ----------
    path : str or Path
        The run sheet (``runs.tsv``; ``#`` comment lines allowed).

    Returns
    -------
    pandas.DataFrame
        One row per run, the columns of :data:`RUN_SHEET_COLUMNS` (typed).

    Raises
    ------
    RawFormatError
        Unknown (e.g. misspelt) or missing column, duplicate run id, unknown kind/direction/controller, bad numbers.
    """
    path = Path(path)
    if not path.exists():
        raise _fail(path, "file", "an existing run sheet", "no such file")
    try:
        df = pd.read_csv(
            path,
            sep="\t",
            comment="#",
            dtype={
                "run_id": str,
                "kind": str,
                "distortion": str,
                "flow_label": str,
                "controller": str,
                "excitation_direction": str,
                "rig_variant": str,
            },
            keep_default_na=False,
            na_values=["NaN", "nan", ""],
        )
    except Exception as exc:
        raise RawFormatError(
            f"{path}: table: expected a tab-separated run sheet; found unparsable text ({exc})"
        ) from None
    unknown = [c for c in df.columns if c not in RUN_SHEET_COLUMNS]
    if unknown:
        import difflib

        hints = {c: difflib.get_close_matches(c, list(RUN_SHEET_COLUMNS), n=1) for c in unknown}
        said = ", ".join(f"{c!r}" + (f" (did you mean {h[0]!r}?)" if h else "") for c, h in hints.items())
        raise _fail(
            path, f"column(s) {said}", f"only the documented columns {list(RUN_SHEET_COLUMNS)}", "unknown column(s)"
        )
    for col, default in OPTIONAL_RUN_SHEET_COLUMNS.items():
        if col not in df.columns:
            df[col] = default
    missing = [c for c in RUN_SHEET_COLUMNS if c not in df.columns]
    if missing:
        raise _fail(path, f"column(s) {missing}", "present", f"columns {list(df.columns)}")
    df = df[list(RUN_SHEET_COLUMNS)]
    dup = df["run_id"][df["run_id"].duplicated()]
    if len(dup):
        raise _fail(path, "column 'run_id'", "unique run ids", f"duplicate run id {dup.iloc[0]!r}")
    for col, allowed in (("kind", RUN_KINDS), ("excitation_direction", DIRECTIONS), ("controller", CONTROLLERS)):
        bad = ~df[col].isin(allowed)
        if bad.any():
            raise _fail(
                path,
                f"column '{col}' (run {df['run_id'][bad].iloc[0]})",
                f"one of {list(allowed)}",
                repr(df[col][bad].iloc[0]),
            )
    bad = ~df["rig_variant"].astype(str).str.fullmatch(r"[A-Za-z][A-Za-z0-9_]*")
    if bad.any():
        raise _fail(
            path,
            f"column 'rig_variant' (run {df['run_id'][bad].iloc[0]})",
            "'nominal' or a variant name (letters, digits, '_')",
            repr(df["rig_variant"][bad].iloc[0]),
        )
    if not df["run_id"].str.fullmatch(r"[A-Za-z0-9_.\-]+").all():
        bad = df["run_id"][~df["run_id"].str.fullmatch(r"[A-Za-z0-9_.\-]+")].iloc[0]
        raise _fail(path, "column 'run_id'", "letters, digits, '_', '-', '.'", repr(bad))
    for col, kind in RUN_SHEET_COLUMNS.items():
        if kind in ("float", "int"):
            vals = pd.to_numeric(df[col], errors="coerce")
            if kind == "int" and vals.isna().any():
                raise _fail(
                    path,
                    f"column '{col}' (run {df['run_id'][vals.isna()].iloc[0]})",
                    "an integer",
                    "a missing/non-numeric value",
                )
            df[col] = vals.astype(int) if kind == "int" else vals.astype(float)
    for col in ("mean_flow", "duration_s", "rotor_speed_rpm"):
        bad = ~(df[col] > 0)
        if bad.any():
            raise _fail(
                path, f"column '{col}' (run {df['run_id'][bad].iloc[0]})", "a positive number", df[col][bad].iloc[0]
            )
    forced = df["kind"] == "forced"
    bad = forced & ~(
        (df["excitation_harmonic"] >= 0) & (df["excitation_frequency"] > 0) & (df["excitation_amplitude_deg"] > 0)
    )
    if bad.any():
        raise _fail(
            path,
            f"columns 'excitation_*' (run {df['run_id'][bad].iloc[0]})",
            "harmonic >= 0, frequency > 0, amplitude > 0 for a forced run",
            "missing excitation",
        )
    return df.reset_index(drop=True)


MANIFEST_FORMAT = "stallscope-run-manifest"

#: Instruments a manifest entry may name, and their readers (:func:`validate_run`).
INSTRUMENTS = ("hotwire", "agv", "scanivalve")

#: Instruments each kind of run must list (docs/raw-formats.md, "Which files a run has"); a steady speed-line
#: point (``screen_step_deg`` not set) also has its short hot-wire record.
REQUIRED_INSTRUMENTS = {
    "calibration": ("scanivalve", "hotwire"),
    "steady": ("scanivalve",),
    "noise": ("hotwire", "agv"),
    "forced": ("hotwire", "agv"),
    "stall": ("hotwire",),
}

#: Physical ranges of logged conditions (defaults of the config block ``processing.consistency``).
PLAUSIBLE_LIMITS = {
    "ambient_pressure_Pa": (50.0e3, 110.0e3),
    "ambient_temperature_K": (200.0, 350.0),
    "max_abs_screen_angle_deg": 720.0,
}


def _confined_file(run_dir: Path, path: Path, i: int, name) -> Path:
    """The file of manifest entry ``i`` inside ``run_dir``; refused (before anything is opened) if it could escape.

    A plain relative path without ``..``; after resolving symlinks it must still lie inside the run folder.
    """
    where = f"files[{i}] key 'file'"
    if not isinstance(name, str) or not name.strip():
        raise _fail(path, where, "a file name (text) in the run folder", repr(name))
    if "\x00" in name or "\\" in name:
        raise _fail(path, where, "a plain file name in the run folder (no NUL, no backslash)", repr(name))
    pure = PurePosixPath(name)
    if pure.is_absolute() or PureWindowsPath(name).drive:
        raise _fail(path, where, "a path relative to the run folder", f"the absolute path {name!r} (not opened)")
    if ".." in pure.parts:
        raise _fail(path, where, "a path inside the run folder (no '..')", f"{name!r} (not opened)")
    root = run_dir.resolve()
    target = (run_dir / pure).resolve()
    if target != root and root not in target.parents:
        raise _fail(
            path, where, "a file inside the run folder", f"{name!r}, a symbolic link to a file outside it (not opened)"
        )
    return target


def _check_manifest_keys(path: Path, run_dir: Path, data: dict) -> None:
    """The manifest's top-level keys: present, ``format`` / ``format_version`` known, ``run_id`` = the folder name,
    ``kind`` one of :data:`RUN_KINDS`, ``run`` a mapping whose ``run_id`` / ``kind`` (if given) agree."""
    for key in ("format", "run_id", "kind", "files", "run"):
        if key not in data:
            raise _fail(path, f"key '{key}'", "present", "missing")
    if data["format"] != MANIFEST_FORMAT:
        raise _fail(path, "key 'format'", repr(MANIFEST_FORMAT), repr(data["format"]))
    if "format_version" in data and str(data["format_version"]) != FORMAT_VERSION:
        raise _fail(path, "key 'format_version'", repr(FORMAT_VERSION), repr(data["format_version"]))
    if data["run_id"] != run_dir.name:
        raise _fail(path, "key 'run_id'", repr(run_dir.name) + " (the folder name)", repr(data["run_id"]))
    if data["kind"] not in RUN_KINDS:
        raise _fail(path, "key 'kind'", f"one of {list(RUN_KINDS)}", repr(data["kind"]))
    run = data["run"]
    if not isinstance(run, dict):
        raise _fail(
            path,
            "key 'run'",
            "a mapping (the run-sheet row: run_id, kind, mean_flow, ...)",
            f"{type(run).__name__} {str(run)[:40]!r}" if run is not None else "null",
        )
    for key in ("run_id", "kind"):
        if key in run and run[key] != data[key]:
            raise _fail(path, f"key 'run.{key}'", f"{data[key]!r} (as key '{key}')", repr(run[key]))


def _check_manifest_files(path: Path, run_dir: Path, kind: str, files, lim: dict) -> None:
    """The manifest's ``files``: a non-empty list of ``{file, instrument}`` mappings, each file inside the run folder,
    listed once, existing, of a known instrument, with a ``screen_angle_deg`` within ``lim`` if given."""
    if not isinstance(files, list):
        raise _fail(
            path,
            "key 'files'",
            "a list of {file, instrument} entries (acquisition order)",
            f"{type(files).__name__} {str(files)[:40]!r}" if files is not None else "null",
        )
    if not files:
        need = " and ".join(REQUIRED_INSTRUMENTS[kind])
        raise _fail(path, "key 'files'", f"the run's files (a {kind} run has {need} files)", "an empty list")
    seen: dict = {}
    for i, entry in enumerate(files):
        if not isinstance(entry, dict) or "file" not in entry or "instrument" not in entry:
            found = sorted(entry) if isinstance(entry, dict) else f"{type(entry).__name__} {str(entry)[:40]!r}"
            raise _fail(path, f"files[{i}]", "a mapping with keys 'file' and 'instrument'", found)
        target = _confined_file(run_dir, path, i, entry["file"])
        if target in seen:
            raise _fail(
                path,
                f"files[{i}] ({entry['file']})",
                "each file listed once",
                f"a second entry for the file of files[{seen[target]}]",
            )
        seen[target] = i
        if entry["instrument"] not in INSTRUMENTS:
            raise _fail(
                path,
                f"files[{i}] ({entry['file']}) key 'instrument'",
                f"one of {list(INSTRUMENTS)}",
                repr(entry["instrument"]),
            )
        if not target.is_file():
            raise _fail(
                path,
                f"files[{i}] ({entry['file']})",
                "an existing file in the run folder",
                "missing" if not target.exists() else "not a regular file",
            )
        if "screen_angle_deg" in entry:
            _check_range(
                path,
                f"files[{i}] ({entry['file']}) key 'screen_angle_deg'",
                entry["screen_angle_deg"],
                -lim["max_abs_screen_angle_deg"],
                lim["max_abs_screen_angle_deg"],
                "deg",
            )


def _check_instruments(path: Path, kind: str, run: dict, files: list) -> None:
    """The instruments a run of ``kind`` needs (:data:`REQUIRED_INSTRUMENTS`; a steady speed-line point without a
    screen step also a hot-wire record) are listed."""
    listed = {e["instrument"] for e in files}
    need = list(REQUIRED_INSTRUMENTS[kind])
    step = run.get("screen_step_deg")
    if kind == "steady" and not (isinstance(step, (int, float)) and math.isfinite(step)):
        need.append("hotwire")  # a speed-line point: scan + short hot-wire record
    missing = [k for k in need if k not in listed]
    if missing:
        raise _fail(
            path,
            "key 'files'",
            f"{' and '.join(need)} files for a {kind} run (docs/raw-formats.md)",
            f"no {' or '.join(missing)} file (instruments listed: {sorted(listed)})",
        )


def read_manifest(run_dir, *, limits: dict | None = None) -> dict:
    """Read and validate ``manifest.yaml`` of a run folder.

    Checks: UTF-8 YAML without duplicate keys; the keys ``format`` (= ``stallscope-run-manifest``), ``run_id``
    (= the folder name), ``kind`` (one of :data:`RUN_KINDS`), ``run`` (a mapping: the run-sheet row) and ``files``
    (a non-empty list of ``{file, instrument, ...}``). Each file must lie inside the run folder (a relative path,
    no ``..``, no symbolic link out of it — refused before anything is opened), be listed once, exist, and name a
    known instrument (:data:`INSTRUMENTS`); the run lists the instruments its kind needs
    (:data:`REQUIRED_INSTRUMENTS`); ``screen_angle_deg`` of an entry and the ambient ``conditions`` are finite
    and in physical ranges (``limits``, default :data:`PLAUSIBLE_LIMITS`).

    Parameters
    ----------
    run_dir : str or Path
        The run folder.
    limits : dict, optional
        ``ambient_pressure_Pa`` and ``ambient_temperature_K`` (low, high) and ``max_abs_screen_angle_deg``.

    Returns
    -------
    dict with at least ``run_id``, ``kind``, ``files`` (list of {file, instrument, ...}) and ``run``
    (the run-sheet row).

    Raises
    ------
    RawFormatError
        Naming the file, the key (``files[3] key 'instrument'``) and what was expected vs found.
    """
    from analysis.config import load_yaml

    lim = {**PLAUSIBLE_LIMITS, **(limits or {})}
    run_dir = Path(run_dir)
    path = run_dir / "manifest.yaml"
    if not path.is_file():
        raise _fail(
            path, "file", "an existing manifest.yaml", "no such file" if not path.exists() else "not a regular file"
        )
    try:
        data = load_yaml(path, what="run manifest")
    except ValueError as exc:
        # not UTF-8, invalid YAML, a duplicate key, not a mapping (the message names the file and line)
        raise RawFormatError(str(exc)) from None
    _check_manifest_keys(path, run_dir, data)
    run = data["run"]
    files = data["files"]
    _check_manifest_files(path, run_dir, data["kind"], files, lim)
    _check_instruments(path, data["kind"], run, files)
    cond = data.get("conditions")
    if cond is not None:
        if not isinstance(cond, dict):
            raise _fail(path, "key 'conditions'", "a mapping", f"{type(cond).__name__} {str(cond)[:40]!r}")
        for key, unit in (("ambient_pressure_Pa", "Pa"), ("ambient_temperature_K", "K")):
            if key in cond:
                _check_range(path, f"key 'conditions.{key}'", cond[key], *lim[key], unit)
    return data


def _check_range(path, where, value, low, high, unit) -> float:
    """``value`` as a finite float in [low, high] (physical range), else a RawFormatError naming ``where``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise _fail(path, where, f"a number ({unit})", repr(value)) from None
    if isinstance(value, bool) or not math.isfinite(v) or not (low <= v <= high):
        raise _fail(path, where, f"a value in [{low:g}, {high:g}] {unit} (physical range)", f"{value!r} {unit}")
    return v


_READERS = {"hotwire": read_hotwire_log, "agv": read_agv_log, "scanivalve": read_scanivalve}


def agv_log_of(hw_name: str, agv_files: list) -> str | None:
    """AGV log of a hot-wire record: same suffix (``hotwire_3.h5`` <-> ``agv_3.h5``) or the single AGV log.

    Parameters
    ----------
    hw_name : str
        File name of the hot-wire log.
    agv_files : list of str
        File names of the run's AGV logs.

    Returns
    -------
    str or None
        The matching AGV log's name; None if there is no unambiguous one.
    """
    m = re.match(r"hotwire(_\d+)?\.h5$", Path(hw_name).name)
    cand = f"agv{m.group(1) or ''}.h5" if m else None
    if cand in agv_files:
        return cand
    return agv_files[0] if len(agv_files) == 1 else None


def validate_run(run_dir, sheet_row=None, *, sheet_path=None, rig=None, checks: dict | None = None) -> dict:
    """The one gate before ingest: read every file of a run's manifest with its reader and check the run as a whole.

    Checks, in order: the manifest (:func:`read_manifest`: confined, unique, existing files of known instruments,
    the instruments the kind needs); with ``sheet_row``, the manifest's ``run:`` against the run sheet field by
    field (:func:`analysis.rigdata.consistency.check_manifest_against_sheet`); every file with its reader; the
    trigger of each hot-wire record against its AGV log (:func:`check_trigger`); each entry's ``screen_angle_deg``
    against the file's own; each Scanivalve scan against the rig's port map and against physics (the flow
    coefficients implied by the Pitot dynamic heads and the orifice at the run's rotor speed,
    :func:`analysis.rigdata.consistency.check_scan_sense`).

    Parameters
    ----------
    run_dir : str or Path
        The run folder.
    sheet_row : dict or pandas.Series, optional
        The run's row of the campaign's run sheet (:func:`read_run_sheet`); also the source of the rotor speed and
        operating point of the physics checks (else the manifest's ``run:``).
    sheet_path : path, optional
        The run sheet, for the messages (default ``<run_dir>/../runs.tsv``).
    rig : RigConfig or path, optional
        Rig description (default: the manifest's ``rig``; :func:`analysis.rigdata.consistency.resolve_rig`).
    checks : dict, optional
        Thresholds (config ``processing.consistency``; :data:`analysis.rigdata.consistency.DEFAULT_CHECKS`).

    Returns
    -------
    dict
        ``{"manifest": ..., "files": {name: parsed object}, "flags": [str, ...]}`` (flags: suspicious, not wrong).

    Raises
    ------
    RawFormatError
        From any reader or check: the message names the file, the key/field and expected vs found.
    """
    from analysis.rigdata import consistency as cons
    from analysis.rigdata.description import scanivalve_ports

    run_dir = Path(run_dir)
    chk = cons.resolve_checks(checks)
    manifest = read_manifest(run_dir, limits=chk)
    mpath = run_dir / "manifest.yaml"
    if sheet_row is not None:
        cons.check_manifest_against_sheet(
            manifest,
            sheet_row,
            manifest_path=mpath,
            sheet_path=sheet_path or run_dir.parent / "runs.tsv",
            rtol=chk["sheet_rtol"],
        )
    parsed, flags = {}, []
    for i, entry in enumerate(manifest["files"]):
        name, instrument = entry["file"], entry["instrument"]
        if instrument == "scanivalve":
            obj = read_scanivalve(run_dir / name, limits=chk)
        else:
            obj = _READERS[instrument](run_dir / name)
        parsed[name] = obj
        own = getattr(obj, "screen_angle_deg", None)
        amax = float(chk["max_abs_screen_angle_deg"])
        if own is not None and not abs(own) <= amax:
            where = "dataset 'general/screen_angle'" if instrument == "hotwire" else "header field 'screen_angle'"
            raise _fail(obj.path, where, f"a value in [{-amax:g}, {amax:g}] deg (physical range)", f"{own!r} deg")
        if (
            "screen_angle_deg" in entry
            and own is not None
            and abs(float(entry["screen_angle_deg"]) - own) > chk["screen_angle_tolerance_deg"]
        ):
            raise _fail(
                mpath,
                f"files[{i}] ({name}) key 'screen_angle_deg'",
                f"the screen angle logged in {name}, {own:g} deg",
                f"{entry['screen_angle_deg']!r} deg",
            )
    names = {k: [e["file"] for e in manifest["files"] if e["instrument"] == k] for k in INSTRUMENTS}
    for hw in names["hotwire"]:
        agv = agv_log_of(hw, names["agv"])
        if agv is not None:
            check_trigger(parsed[hw], parsed[agv])
    if names["scanivalve"]:
        rigcfg = cons.resolve_rig(rig, manifest, run_dir)
        ports = scanivalve_ports(rigcfg)
        row = dict(sheet_row) if sheet_row is not None else manifest["run"]
        rpm, mean_flow = row.get("rotor_speed_rpm"), row.get("mean_flow")
        for name in names["scanivalve"]:
            flags += cons.check_scan_ports(parsed[name], ports, cons.REQUIRED_QUANTITIES.get(manifest["kind"]))
            if isinstance(rpm, (int, float, np.number)) and np.isfinite(rpm) and rpm > 0:
                flags += cons.check_scan_sense(
                    parsed[name],
                    rotor_speed_rpm=float(rpm),
                    mean_radius_m=float(rigcfg["nominal"]["mean_radius_m"]),
                    discharge_constant=float(rigcfg["orifice"].get("discharge_constant", 1.0)),
                    mean_flow=mean_flow if isinstance(mean_flow, (int, float, np.number)) else None,
                    checks=chk,
                )
            else:
                flags.append(
                    f"{name}: pressures not checked against the rotor speed (no rotor_speed_rpm in the run sheet "
                    f"or the manifest's run:, found {rpm!r})"
                )
    return {"manifest": manifest, "files": parsed, "flags": flags}


# =============================================================================================== writers
def _h5_create(path):
    import h5py

    # Fixed format version and no timestamps -> byte-identical files for identical content.
    return h5py.File(path, "w", libver=("v108", "v108"), track_order=True)


def _ds(parent, name, data, unit, **attrs):
    d = parent.create_dataset(name, data=data, track_times=False, track_order=True)
    d.attrs["unit"] = unit
    for k, v in attrs.items():
        d.attrs[k] = v
    return d


def _group(parent, name):
    return parent.create_group(name, track_order=True)


def _write_header(f, fmt: str, session_start_time, attrs: dict | None) -> None:
    """File-level attributes shared by the HDF5 logs: format, version, ISO start time, extra attributes."""
    f.attrs["format"] = fmt
    f.attrs["format_version"] = FORMAT_VERSION
    f.attrs["session_start_time"] = session_start_time
    for k, v in (attrs or {}).items():
        f.attrs[k] = v


# shape: one keyword per dataset or attribute of the hot-wire log (docs/raw-formats.md, Hot-wire log);
# a record object would only rename the file's fields.
def write_hotwire_log(
    path,
    *,
    counts,
    conversion,
    offset,
    adc_bits,
    starting_time,
    sensor_angles_deg,
    probe_ids,
    axial_station,
    session_start_time,
    trigger_time,
    trigger_id,
    rotor_pickup,
    rotor_pickup_volts_per_hz,
    rotor_pickup_teeth,
    throttle,
    screen_angle_deg,
    attrs: dict | None = None,
    sample_rate=HOTWIRE_RATE_HZ,
    filter_description="4th-order Bessel low-pass, 200 Hz cut-off",
) -> Path:
    """Write a hot-wire log (simulator only). Arrays: counts (n_samples, 16) uint16; rotor_pickup, throttle (n_samples,).

    The layout of ``docs/raw-formats.md`` (Hot-wire log), deterministic (HDF5 v108, no timestamps).

    Parameters
    ----------
    path : str or Path
        The file (parent folders created).
    counts : int array, shape (n_samples, 16)
        ADC counts of the 16 bridge voltages.
    conversion, offset : float
        ``volts = counts * conversion + offset``: V/count and V.
    adc_bits : int
        Resolution of the A/D converter, bits.
    starting_time : float
        DAQ time of the first sample, s.
    sensor_angles_deg : array, shape (16,)
        Hot-wire angles, deg, positive with the rotor.
    probe_ids : list of str, length 16
    axial_station : float
        x_m, mean radii (negative upstream of the compressor face).
    session_start_time : str
        ISO start time of the session.
    trigger_time : float
        DAQ time of the shared trigger pulse, s.
    trigger_id : int
        Sequence number of the trigger (the same in the AGV log of the record).
    rotor_pickup : array, shape (n_samples,)
        Pick-up frequency-to-voltage output, V.
    rotor_pickup_volts_per_hz : float
        V per Hz of tooth-passing frequency.
    rotor_pickup_teeth : int
        Teeth of the pick-up wheel.
    throttle : array, shape (n_samples,)
        Throttle position, fraction open.
    screen_angle_deg : float
        Distortion-screen rotation, deg.
    attrs : dict, optional
        Extra file attributes.
    sample_rate : float
        Hz.
    filter_description : str
        The anti-alias filter, stored with the data.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with _h5_create(path) as f:
        _write_header(f, HOTWIRE_FORMAT, session_start_time, attrs)
        acq = _group(f, "acquisition")
        hw = _group(acq, "hotwire")
        _ds(
            hw,
            "data",
            np.asarray(counts, dtype=np.uint16),
            "V",
            conversion=float(conversion),
            offset=float(offset),
            adc_bits=int(adc_bits),
            description="bridge voltages of the 16 hot-wires as ADC counts (volts = counts*conversion + offset)",
            filter=filter_description,
        )
        _ds(hw, "starting_time", float(starting_time), "s", rate=float(sample_rate), clock="daq")
        _ds(
            hw,
            "sensor_angles",
            np.asarray(sensor_angles_deg, float),
            "deg",
            description="circumferential position, positive with the rotor",
        )
        _ds(hw, "probe_ids", np.array([s.encode() for s in probe_ids]), "none")
        _ds(
            hw,
            "axial_station",
            float(axial_station),
            "mean radii",
            description="x_m, nondimensional, negative upstream of the compressor face",
        )
        rp = _group(acq, "rotor_pickup")
        _ds(
            rp,
            "data",
            np.asarray(rotor_pickup, np.float32),
            "V",
            teeth=int(rotor_pickup_teeth),
            volts_per_hz=float(rotor_pickup_volts_per_hz),
            description="frequency-to-voltage output of the 60-tooth magnetic pick-up",
        )
        th = _group(acq, "throttle")
        _ds(th, "data", np.asarray(throttle, np.float32), "fraction open", description="throttle position")
        tr = _group(acq, "trigger")
        _ds(tr, "time", float(trigger_time), "s", trigger_id=int(trigger_id), clock="daq")
        gen = _group(f, "general")
        _ds(gen, "screen_angle", float(screen_angle_deg), "deg", description="distortion-screen rotation")
    return path


# shape: one keyword per dataset or attribute of the AGV-encoder log (docs/raw-formats.md, AGV-encoder log);
# a record object would only rename the file's fields.
def write_agv_log(
    path,
    *,
    encoder_counts,
    commanded_deg,
    vane_angles_deg,
    starting_time,
    trigger_time,
    trigger_id,
    session_start_time,
    reference_deg=None,
    attrs: dict | None = None,
    sample_rate=AGV_RATE_HZ,
    counts_per_rev=ENCODER_COUNTS_PER_REV,
) -> Path:
    """Write an AGV-encoder log (simulator only). Arrays (n_samples, 12).

    The layout of ``docs/raw-formats.md`` (AGV-encoder log), deterministic (HDF5 v108, no timestamps).

    Parameters
    ----------
    path : str or Path
        The file (parent folders created).
    encoder_counts : int array, shape (n_samples, 12)
        Encoder counts from the undeflected position.
    commanded_deg : array, shape (n_samples, 12)
        Commanded deflection gamma after the limit, deg.
    vane_angles_deg : array, shape (12,)
        Vane angles, deg, positive with the rotor.
    starting_time : float
        Controller-clock time of the first sample, s.
    trigger_time : float
        Controller-clock time of the latched trigger, s.
    trigger_id : int
        Sequence number of the trigger (as in the hot-wire log).
    session_start_time : str
        ISO start time of the session.
    reference_deg : array, shape (n_samples, 12), optional
        External reference added to the controller output (closed loop), deg.
    attrs : dict, optional
        Extra file attributes.
    sample_rate : float
        Controller rate, Hz.
    counts_per_rev : int
        Encoder counts per revolution.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with _h5_create(path) as f:
        _write_header(f, AGV_FORMAT, session_start_time, attrs)
        acq = _group(f, "acquisition")
        enc = _group(acq, "encoder")
        _ds(
            enc,
            "data",
            np.asarray(encoder_counts, dtype=np.int32),
            "count",
            counts_per_rev=int(counts_per_rev),
            conversion=360.0 / counts_per_rev,
            description="incremental encoder counts from the undeflected position",
        )
        _ds(enc, "starting_time", float(starting_time), "s", rate=float(sample_rate), clock="servo controller")
        cmd = _group(acq, "commanded")
        _ds(
            cmd,
            "data",
            np.asarray(commanded_deg, np.float32),
            "deg",
            description="commanded deflection after the +-15 deg limit",
        )
        if reference_deg is not None:
            ref = _group(acq, "reference")
            _ds(
                ref,
                "data",
                np.asarray(reference_deg, np.float32),
                "deg",
                description="external reference (excitation) added to the controller output",
            )
        _ds(acq, "vane_angles", np.asarray(vane_angles_deg, float), "deg")
        tr = _group(acq, "trigger")
        _ds(tr, "time", float(trigger_time), "s", trigger_id=int(trigger_id), clock="servo controller")
    return path


# shape: one keyword per header line and column of the Scanivalve log (docs/raw-formats.md); a record object
# would only rename the file's fields.
def write_scanivalve(
    path,
    *,
    ports,
    channels,
    pressures_Pa,
    unit,
    screen_angle_deg,
    ambient_pressure_Pa,
    ambient_temperature_K,
    run_id,
    timestamp,
    samples_averaged=64,
) -> Path:
    """Write a Scanivalve scan as the scanner software does (pressures in the configured unit).

    Parameters
    ----------
    path : str or Path
        The text file (parent folders created).
    ports : sequence of int
    channels : sequence of str
        Channel name of each port.
    pressures_Pa : sequence of float
        Gauge pressures, Pa (written in ``unit``, 6 significant digits).
    unit : str
        One of :data:`PRESSURE_UNITS_PA`.
    screen_angle_deg : float
        Distortion-screen rotation, deg.
    ambient_pressure_Pa : float
        Pa.
    ambient_temperature_K : float
        K.
    run_id : str
    timestamp : str
        Date line of the header.
    samples_averaged : int
        Scanner samples averaged per port.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    ValueError
        Unknown unit.
    """
    if unit not in PRESSURE_UNITS_PA:
        raise ValueError(f"unit must be one of {sorted(PRESSURE_UNITS_PA)}; got {unit!r}")
    scale = PRESSURE_UNITS_PA[unit]
    lines = [
        SCANIVALVE_MAGIC,
        "# scanner: Scanivalve 48-channel, reference port vented to ambient",
        f"# run_id: {run_id}",
        f"# date: {timestamp}",
        f"# unit: {unit}",
        f"# screen_angle: {screen_angle_deg:.3f} deg",
        f"# ambient_pressure: {ambient_pressure_Pa:.1f} Pa",
        f"# ambient_temperature: {ambient_temperature_K:.2f} K",
        f"# samples_averaged: {samples_averaged}",
        "port\tchannel\tpressure",
    ]
    for p, c, v in zip(ports, channels, pressures_Pa):
        lines.append(f"{int(p)}\t{c}\t{v / scale:.6g}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path


def write_run_sheet(df: pd.DataFrame, path) -> Path:
    """Write a run sheet (tab-separated, columns in :data:`RUN_SHEET_COLUMNS` order, NaN as 'NaN').

    Parameters
    ----------
    df : pandas.DataFrame
        One row per run, with every column of :data:`RUN_SHEET_COLUMNS`.
    path : str or Path
        The sheet (parent folders created).

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    out = df[list(RUN_SHEET_COLUMNS)].copy()
    out.to_csv(path, sep="\t", index=False, na_rep="NaN", float_format="%.6g", lineterminator="\n")
    return path


def write_manifest(run_dir, manifest: dict) -> Path:
    """Write ``manifest.yaml`` (keys in insertion order, deterministic).

    Parameters
    ----------
    run_dir : str or Path
        The run folder (created).
    manifest : dict
        ``format``, ``run_id``, ``kind``, ``run`` (the run-sheet row), ``files`` and optional ``conditions``;
        numpy values written as plain numbers (NaN as null, 10 significant digits).

    Returns
    -------
    Path
        The manifest's path.
    """
    path = Path(run_dir) / "manifest.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(_yaml_text(_plain(manifest), default_flow_style=None))
    return path


#: PyYAML's safe dumper with libyaml's emitter where PyYAML was built with it (:func:`_yaml_text`).
_C_SAFE_DUMPER = getattr(yaml, "CSafeDumper", None)


def _yaml_text(data, **options) -> str:
    """``yaml.safe_dump(data, sort_keys=False, width=120, **options)``, emitted by libyaml where that is the same text.

    libyaml's emitter writes PyYAML's text for documents whose strings are all printable ASCII (it folds long
    double-quoted scalars, the ones with escapes, at other places), at a fraction of the cost: those documents go to
    libyaml, any other to PyYAML's pure-Python emitter (``tests/rig/test_S5_yaml_writer.py`` compares the two).

    Parameters
    ----------
    data : object
        Plain Python data (:func:`_plain`): dicts, lists, strings, numbers, booleans, None.
    **options
        Further ``yaml.dump`` options (e.g. ``default_flow_style``).

    Returns
    -------
    str
        The YAML document.
    """
    dumper = _C_SAFE_DUMPER if _C_SAFE_DUMPER is not None and _printable_ascii(data) else yaml.SafeDumper
    return yaml.dump(data, Dumper=dumper, sort_keys=False, width=120, **options)


def _printable_ascii(obj) -> bool:
    """True if every string in ``obj`` (dict keys included) is printable ASCII: no escapes in its YAML."""
    if isinstance(obj, str):
        return obj.isascii() and obj.isprintable()
    if isinstance(obj, dict):
        return all(_printable_ascii(k) and _printable_ascii(v) for k, v in obj.items())
    if isinstance(obj, (list, tuple)):
        return all(_printable_ascii(v) for v in obj)
    return True


def _plain(obj: Any):
    """Convert numpy scalars/arrays inside nested containers to plain Python for YAML."""
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [_plain(v) for v in obj.tolist()]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float):
        if math.isnan(obj):
            return None
        return float(f"{obj:.10g}")
    return obj
