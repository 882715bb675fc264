"""Ingest one run (thesis §2.3): validate the raw logs, align clocks, convert to physical units.

Reads the run folder with the readers of :mod:`analysis.rigdata.formats` (never the ground truth), then

* hot-wire ADC counts -> bridge volts (the reader applies ``conversion`` and ``offset``); samples at the ADC
  rails (saturated or dropped-out acquisition) and non-finite samples are marked NaN and counted;
* plausibility checks (:mod:`analysis.rigdata.plausibility`, thresholds ``processing.plausibility``): angles
  against the rig description, the triggers, ambient temperature and screen angle, record length against the
  run sheet, rail fraction per channel (saturation), dead wires judged against the ADC resolution and the other
  wires, encoder slew and range, the AGV clock (trigger latch, command steps, drift, offset, log margins) —
  errors raise, flags with the number go into the run's flags;
* rotor speed from the 60-tooth pick-up (rev/s per sample, and the run's median);
* AGV encoder counts -> degrees (4096 counts per revolution), put on the DAQ clock through the shared
  trigger pulse and the steps of the commanded deflection (computed at the DAQ rate and held), which
  measure the controllers' clock offset and rate error (:func:`align_agv_clock`); linearly interpolated
  from 2 kHz onto the 500 Hz hot-wire samples;
* Scanivalve scans -> gauge pressures in Pa (the reader converts the declared unit).

The interim file ``data/interim/<campaign>/<run>.h5`` holds everything in physical units (time on axis 0,
``unit`` attribute on every dataset) and a ``flags`` JSON attribute with what was found.
"""

from __future__ import annotations

import copy
import json
import logging
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from analysis.processing import ProcessingError

log = logging.getLogger(__name__)

__all__ = [
    "RunData",
    "ingest_run",
    "align_agv_clock",
    "ClockAlignment",
    "write_interim",
    "read_interim",
    "read_once",
    "remember_read",
    "read_vane_angles",
    "detect_bad_samples",
    "resample_to",
    "rotor_frequency",
]

INTERIM_FORMAT = "stallscope-interim-run"


@dataclass
class HotwireRecord:
    """One hot-wire record of a run in physical units (DAQ clock)."""

    name: str
    time: np.ndarray  # (n,) s
    voltage: np.ndarray  # (n, 16) V, NaN where a sample was bad
    rotor_hz: np.ndarray  # (n,) rev/s
    throttle: np.ndarray  # (n,)
    screen_angle_deg: float
    trigger_time: float
    agv_deg: np.ndarray | None = None  # (n, 12) measured deflections on the DAQ clock
    reference_deg: np.ndarray | None = None  # (n, 12)
    commanded_deg: np.ndarray | None = None  # (n, 12)
    clock: object | None = None  # ClockAlignment
    temperature_K: float | None = None  # ambient (fluid) temperature logged with the record


@dataclass
class RunData:
    """Everything ingested for one run."""

    run_id: str
    run: dict
    sample_rate: float
    sensor_angles_deg: np.ndarray
    axial_station: float
    vane_angles_deg: np.ndarray | None
    records: list
    scans: list  # list of dicts: name, screen_angle_deg, ambient_pressure_Pa, ambient_temperature_K, table
    dead_wires: list = field(default_factory=list)  # excluded wires: dead or saturated (reasons in flags)
    flags: list = field(default_factory=list)
    plausibility: list = field(
        default_factory=list
    )  # plausibility findings (dicts: severity, file, field, expected, found)

    @property
    def rotor_hz(self) -> float:
        vals = np.concatenate([r.rotor_hz for r in self.records]) if self.records else np.array([np.nan])
        return float(np.nanmedian(vals))


def rotor_frequency(pickup_hz: np.ndarray) -> float:
    """Median rotor speed, rev/s, from the per-sample pick-up estimate (robust to spikes).

    Parameters
    ----------
    pickup_hz : array, shape (n_samples,)
        Rotor frequency from the pick-up per sample, Hz; non-finite and non-positive values are ignored.

    Returns
    -------
    float
        Rotor frequency, Hz (rev/s).

    Raises
    ------
    ProcessingError
        No positive finite sample.
    """
    v = np.asarray(pickup_hz, float)
    v = v[np.isfinite(v) & (v > 0)]
    if v.size == 0:
        raise ProcessingError("rotor pick-up gives no positive speed; expected about 40 rev/s (2400 rpm)")
    return float(np.median(v))


def detect_bad_samples(counts: np.ndarray, adc_bits: int = 16) -> np.ndarray:
    """Mask of bad hot-wire samples: at an ADC rail (0 or 2^bits - 1). Shape as ``counts`` (n, 16).

    Parameters
    ----------
    counts : int array, shape (n_samples, 16)
        ADC counts.
    adc_bits : int
        Resolution of the converter, bits.

    Returns
    -------
    bool array, shape (n_samples, 16)
        True at a rail.
    """
    c = np.asarray(counts)
    return (c <= 0) | (c >= 2**adc_bits - 1)


def resample_to(t_src: np.ndarray, x_src: np.ndarray, t_dst: np.ndarray, block: int = 1) -> np.ndarray:
    """Block-average ``x_src`` (n_src, n_ch) by ``block`` samples, then interpolate onto ``t_dst``.

    Samples of ``t_dst`` outside the source record are NaN.

    Parameters
    ----------
    t_src : array, shape (n_src,)
        Source times, s.
    x_src : array, shape (n_src, n_ch)
        Source samples (e.g. AGV deflections of the 12 vanes, deg).
    t_dst : array, shape (n_dst,)
        Target times on the same clock, s.
    block : int
        Samples averaged per block before interpolating (1: none).

    Returns
    -------
    array, shape (n_dst, n_ch)
        Linear interpolation of the block means at ``t_dst``.
    """
    x = np.asarray(x_src, float)
    t = np.asarray(t_src, float)
    if block > 1:
        m = (x.shape[0] // block) * block
        x = x[:m].reshape(-1, block, x.shape[1]).mean(axis=1)
        t = t[:m].reshape(-1, block).mean(axis=1)
    out = np.empty((t_dst.size, x.shape[1]))
    for ch in range(x.shape[1]):  # loop over channels (12), not samples
        out[:, ch] = np.interp(t_dst, t, x[:, ch], left=np.nan, right=np.nan)
    return out


def _record_files(run_dir: Path, manifest: dict, instrument: str) -> list[str]:
    return [e["file"] for e in manifest["files"] if e["instrument"] == instrument]


def ingest_run(
    run_dir: str | Path, *, checks: dict | None = None, rig=None, thresholds: dict | None = None, run_sheet=None
) -> RunData:
    """Read, validate and convert one run folder.

    Parameters
    ----------
    run_dir : path
        ``data/raw/<campaign>/<run_id>``.
    checks : dict, optional
        Thresholds of the validation (config ``processing.consistency``; its ambient-temperature and screen-angle
        ranges also apply to the hot-wire logs).
    rig : RigConfig or path, optional
        Rig description (config ``processing.rig``) for the plausibility checks against it (angles, servo slew,
        AGV clock ranges); default the manifest's ``rig`` (:func:`analysis.rigdata.consistency.resolve_rig`).
    thresholds : dict, optional
        Plausibility thresholds (config ``processing.plausibility``; :data:`analysis.rigdata.plausibility.DEFAULTS`).
        Errors raise; flags (with the number) go into ``RunData.flags`` and ``RunData.plausibility``.
    run_sheet : path, optional
        The campaign's run sheet (default ``<run_dir>/../runs.tsv``, if present).

    Returns
    -------
    RunData

    Raises
    ------
    analysis.rigdata.formats.RawFormatError
        A file does not follow the raw format (the workflow fails: nothing downstream would be right).
    ProcessingError
        Trigger mismatch between the hot-wire and AGV logs, no rotor speed, an implausible AGV clock (a trigger or
        command steps that disagree with the clock mapping), a record length far from the run sheet's.
    """
    from analysis.rigdata import formats as rf
    from analysis.rigdata.consistency import sheet_row_of

    run_dir = Path(run_dir)
    # the one gate: every file read and checked (manifest vs run sheet, port map, physics) before anything is used
    sheet_row, sheet_path = sheet_row_of(run_dir, run_sheet)
    checked = rf.validate_run(run_dir, sheet_row, sheet_path=sheet_path, rig=rig, checks=checks)
    manifest, parsed = checked["manifest"], checked["files"]
    run = dict(manifest.get("run", {}))
    run_id = manifest["run_id"]
    judge = _RunChecks(
        run_dir,
        manifest,
        checked["flags"],
        rig=rig,
        checks=checks,
        thresholds=thresholds,
        sheet=dict(sheet_row) if sheet_row is not None else run,
    )

    hw_files = sorted(_record_files(run_dir, manifest, "hotwire"), key=_natural)
    agv_files = _record_files(run_dir, manifest, "agv")
    scan_files = sorted(_record_files(run_dir, manifest, "scanivalve"), key=_natural)
    records = []
    excluded: set[int] = set()
    angles = x_m = fs = vanes = None
    for name in hw_files:
        hw = parsed[name]
        fs = hw.sample_rate
        angles = hw.sensor_angles_deg
        x_m = hw.axial_station
        rec, excluded_here = _hotwire_record(name, hw, judge)
        excluded.update(excluded_here)
        agv_name = rf.agv_log_of(name, agv_files)
        if agv_name is not None:
            agv = parsed[agv_name]
            vanes = agv.vane_angles_deg
            _align_agv_record(rec, name, hw, agv_name, agv, judge, run_id)
        records.append(rec)
    scans = []
    for name in scan_files:
        s = parsed[name]
        scans.append(
            {
                "name": name,
                "screen_angle_deg": s.screen_angle_deg,
                "ambient_pressure_Pa": s.ambient_pressure_Pa,
                "ambient_temperature_K": s.ambient_temperature_K,
                "table": s.table[["port", "channel", "pressure_Pa"]].copy(),
            }
        )
    # dead / saturated wires: judged per record against the ADC resolution and the other wires (check_wire_signals)
    dead = sorted(int(w) for w in excluded)
    flags = judge.flags
    data = RunData(
        run_id,
        run,
        float(fs) if fs else float("nan"),
        np.asarray(angles) if angles is not None else np.array([]),
        float(x_m) if x_m is not None else float("nan"),
        vanes,
        records,
        scans,
        dead,
        flags,
        [f.to_dict() for f in judge.findings],
    )
    if records:
        rotor_frequency(np.concatenate([r.rotor_hz for r in records]))
    for f in flags:
        log.warning("%s: %s", run_id, f)
    return data


class _RunChecks:
    """The plausibility checks of one run (rig description, thresholds, consistency limits, its run-sheet row) and
    what they found: flags (plain strings, file named, in the order found) and the findings for the run report.

    Calling it with a list of findings raises for errors and keeps the flags (:func:`analysis.rigdata.plausibility.raise_errors`).
    """

    def __init__(self, run_dir: Path, manifest: dict, flags, *, rig, checks, thresholds, sheet: dict):
        from analysis.rigdata import consistency as cons
        from analysis.rigdata import plausibility as pl

        self.flags: list[str] = list(flags)
        self.thr = pl.resolve_thresholds(thresholds)
        self.limits = cons.resolve_checks(checks)
        self.rig = cons.resolve_rig(rig, manifest, run_dir)
        self.sheet = sheet
        self.findings: list = []

    def __call__(self, found: list) -> None:
        """Raise for errors; keep flags (plain strings, file named) for the run report."""
        from analysis.rigdata import plausibility as pl

        pl.raise_errors(found, ProcessingError)
        self.findings.extend(found)
        self.flags.extend(f.message(short=True) for f in found)


def _hotwire_record(name: str, hw, judge: _RunChecks):
    """One hot-wire log checked (sensor angles, trigger, conditions, duration, ADC rails, dead wires) and converted:
    samples at an ADC rail set to NaN. Returns the record and the wires excluded in it (saturated or dead)."""
    from analysis.rigdata import plausibility as pl

    thr, rigcfg = judge.thr, judge.rig
    labels = [f"{p} at {a:g} deg" for p, a in zip(hw.probe_ids, hw.sensor_angles_deg)]
    judge(
        pl.check_angles(
            hw.sensor_angles_deg,
            rigcfg.hotwire_angles_deg,
            path=hw.path,
            dataset="acquisition/hotwire/sensor_angles",
            labels=list(hw.probe_ids),
            rig_path=rigcfg.path,
            thresholds=thr,
        )
        + pl.check_hotwire_trigger(hw.trigger_time, hw.time, path=hw.path, thresholds=thr)
        + pl.check_hotwire_conditions(hw.attrs, hw.screen_angle_deg, path=hw.path, limits=judge.limits)
        + pl.check_duration(hw.n_samples, hw.sample_rate, judge.sheet, path=hw.path, thresholds=thr)
    )
    bits = int(hw.adc_bits)  # the dataset's attribute (the reader checks it is there)
    bad = detect_bad_samples(hw.counts, bits)
    volt = np.where(bad, np.nan, hw.voltages)
    rail_found, saturated = pl.check_rails(hw.counts, bits, path=hw.path, labels=labels, thresholds=thr)
    judge(rail_found)
    wire_found, dead_here = pl.check_wire_signals(
        hw.counts,
        volt,
        conversion=hw.conversion,
        adc_bits=bits,
        path=hw.path,
        labels=labels,
        thresholds=thr,
        skip=saturated,
    )
    judge(wire_found)
    railed = np.zeros(hw.counts.shape[1], bool)
    railed[saturated + dead_here] = True  # excluded wires: their rail samples are not a burst
    rows = np.any(bad[:, ~railed], axis=1)
    n_bad_rows = int(rows.sum())
    if n_bad_rows:
        full = np.all(bad[:, ~railed], axis=1)
        judge.flags.append(
            f"{name}: {n_bad_rows} samples at an ADC rail (saturation or drop-out) set to NaN "
            f"({int(full.sum())} on all working channels, first at t = {hw.time[np.argmax(rows)]:.3f} s)"
        )
    rotor = hw.rotor_speed_hz
    rec = HotwireRecord(name, hw.time, volt, rotor, hw.throttle, hw.screen_angle_deg, hw.trigger_time)
    try:
        rec.temperature_K = float(hw.attrs.get("ambient_temperature_K"))
    except (TypeError, ValueError):
        rec.temperature_K = None
    return rec, saturated + dead_here


def _align_agv_record(rec: HotwireRecord, name: str, hw, agv_name: str, agv, judge: _RunChecks, run_id: str) -> None:
    """The AGV log of the same acquisition checked (vane angles, encoder, clock), its clock aligned to the DAQ's
    (:func:`align_agv_clock`) and its deflections, commands and reference resampled onto the hot-wire samples."""
    from analysis.rigdata import plausibility as pl

    thr, rigcfg = judge.thr, judge.rig
    fs = hw.sample_rate
    # same acquisition: validate_run checked the trigger ids of this pair (check_trigger)
    vanes = agv.vane_angles_deg
    judge(
        pl.check_angles(
            agv.vane_angles_deg,
            rigcfg.vane_angles_deg,
            path=agv.path,
            dataset="acquisition/vane_angles",
            labels=[f"vane {k + 1}" for k in range(len(vanes))],
            rig_path=rigcfg.path,
            thresholds=thr,
        )
        + pl.check_encoder(
            agv.encoder_counts,
            agv.counts_per_rev,
            agv.sample_rate,
            path=agv.path,
            vane_angles_deg=agv.vane_angles_deg,
            rig=rigcfg,
            thresholds=thr,
        )
    )
    clock = align_agv_clock(
        agv.time, agv.commanded_deg, agv.trigger_time, hw.trigger_time, hw.time[0], fs, agv.sample_rate
    )
    judge(pl.check_agv_clock(agv, hw, clock, rig=rigcfg, thresholds=thr))
    t_daq = clock.to_daq(agv.time)
    rec.clock = clock
    note = (
        f"{agv_name}: AGV clock aligned by {clock.method} ({clock.n_steps} command steps): "
        f"offset {clock.offset:+.6f} s, drift {clock.drift_ppm:+.1f} ppm, timing uncertainty {1e6 * clock.timing_std_s:.0f} us"
    )
    log.info("%s: %s", run_id, note)
    if clock.method != "command steps":
        judge.flags.append(note + " (rate error not measurable: no command steps)")
    # direct linear interpolation of the 2 kHz log (block averaging would attenuate ~0.5 % at 15 Hz;
    # the servo-limited deflections carry no power near the 250 Hz Nyquist frequency)
    block = 1
    rec.agv_deg = resample_to(t_daq, agv.deflection_deg, hw.time, block)
    rec.commanded_deg = resample_to(t_daq, agv.commanded_deg, hw.time, block)
    if agv.reference_deg is not None:
        rec.reference_deg = resample_to(t_daq, agv.reference_deg, hw.time, block)
    n_out = int(np.isnan(rec.agv_deg[:, 0]).sum())
    if n_out:
        judge.flags.append(f"{name}: {n_out} hot-wire samples fall outside the AGV record after clock alignment")


@dataclass
class ClockAlignment:
    """Map from the AGV controllers' clock to the DAQ clock: ``t_daq = (t_ctrl - offset) / rate``."""

    offset: float  # s
    rate: float  # controller seconds per DAQ second (1 + drift)
    method: str
    n_steps: int = 0
    residual_s: float = float("nan")
    timing_std_s: float = float("nan")  # 1-sigma timing uncertainty of the mapping over the record

    @property
    def drift_ppm(self) -> float:
        return (self.rate - 1.0) * 1e6

    def to_daq(self, t_ctrl: np.ndarray) -> np.ndarray:
        """Controller-clock times mapped to the DAQ clock: ``(t_ctrl - offset) / rate``.

        Parameters
        ----------
        t_ctrl : array
            AGV-controller times, s.

        Returns
        -------
        array, shape of ``t_ctrl``
            DAQ times, s.
        """
        return (np.asarray(t_ctrl, float) - self.offset) / self.rate


def _latching_fit(t_tick: np.ndarray, t_det: np.ndarray, period: float, max_drift: float = 80e-6):
    """Line ``t_ctrl = a + b t_daq`` consistent with every latch ``t_det - period < a + b t_tick <= t_det``.

    The feasible (a, b) set is a convex polygon (its drift extent exactly, :func:`_drift_extremes`); with the
    offset uniform a priori and the drift uniform within ``+-max_drift`` (documented: 80 ppm) the posterior
    is uniform over it: return its mean and the posterior std of the clock error at the centre of the
    steps (what the correlator's phase sees). None if infeasible (then the regression stands).

    When the latching phase does not slip through a whole controller tick during the record (small drift),
    the data cannot place the clocks closer than that tick: this uncertainty (up to ~0.15 ms) is real and
    is propagated into the transfer-function STDs.
    """
    tm = float(np.mean(t_tick))
    x = t_tick - tm
    scale = float(np.max(np.abs(x))) or 1.0
    xs = x / scale  # d' = (b - 1) * scale (seconds of drift over the half record)
    # the unit rate is taken out (t_ctrl - t_daq = a + (b - 1) t_daq): the LP then works on offsets ~ the
    # tick and drifts ~ 1e-4 s, not on b' ~ the record length (HiGHS' tolerances swallowed a 28 ppm drift)
    y = t_det - tm - x
    # variables (a', d'): y - period <= a' + d' xs <= y, a' = t_ctrl - t_daq at tm. The drift extremes are all the
    # estimate uses (for a drift in the feasible interval the offset lies between the bands)
    rounding = 8.0 * np.finfo(float).eps * float(np.max(np.abs(t_det)) + np.max(np.abs(t_tick)))
    ext = _drift_extremes(y, xs, period, rounding)
    if ext is None:
        return None
    # posterior of (a', d') uniform over the feasible polygon (the offset is uniform a priori, the drift
    # uniform within the documented +-max_drift): its mean is the estimate and the std of a' — the clock
    # error at the record's centre, which is what the correlator's phase sees — the timing uncertainty.
    # Exact on a grid in d' (the a' interval at each d' from the bands). A midpoint estimate with a
    # uniform-interval std understated the error when the true drift sat at an edge (104 us vs 48 us).
    d_lim = max_drift * scale
    d_lo, d_hi = max(ext[0], -d_lim), min(ext[1], d_lim)
    if d_hi < d_lo:  # the data demand a drift outside the documented range: keep the data's interval
        d_lo, d_hi = ext
    d = np.linspace(d_lo, d_hi, 401)
    lo = _band_envelope(y - period, xs, d, upper=True)
    hi = _band_envelope(y, xs, d, upper=False)
    L = np.clip(hi - lo, 0.0, None)
    if not L.sum() > 0:
        return None
    wts = L / L.sum()
    am = 0.5 * (lo + hi)
    a_mid = float(np.sum(wts * am))
    d_mid = float(np.sum(wts * d))
    var_a = float(np.sum(wts * (L**2 / 12.0 + (am - a_mid) ** 2)))  # about the mean: a' ~ 0.3 s, its std ~ 1e-8 s
    b = 1.0 + d_mid / scale
    timing_std = float(np.sqrt(max(var_a, 0.0)))
    return float(tm + a_mid - b * tm), float(b), timing_std


def _drift_extremes(y: np.ndarray, xs: np.ndarray, period: float, rounding: float):
    """Smallest and largest drift ``d'`` of a line ``a' + d' xs`` inside every band ``[y_i - period, y_i]``.

    Exact: the gap ``min_i (y_i - d xs_i) - max_j (y_j - period - d xs_j)`` is concave and piecewise linear in
    ``d``; Newton's method from a drift beyond the polygon (1 s over the half record) lands on the root of the
    active piece, right of the extreme (the piece lies above the gap), so it steps monotonically to the vertex
    ``(y_i - y_j + period) / (xs_i - xs_j)`` of the two bands that meet there, in a few steps of O(n). A vertex
    whose bands meet within the rounding of the times (``y_i - y_j + period`` below ``rounding``) is at zero drift:
    the two latches are a whole number of controller ticks apart on the same clock (a zero-width sliver of the
    polygon is the times' rounding, not the data). The two linear programs this replaces (HiGHS) gave the same
    extremes to ~1e-13 relative and exactly 0 at such slivers.

    Parameters
    ----------
    y : array, shape (n,)
        Upper band edges: the controller time of each latch minus its DAQ time, both about the record's centre (s).
    xs : array, shape (n,)
        The latches' normalised DAQ times (dimensionless, within [-1, 1]).
    period : float
        The controller tick, the bands' width (s).
    rounding : float
        The rounding of the times (s): band meetings closer than this to zero drift are at zero drift.

    Returns
    -------
    (float, float) or None
        ``(d_min, d_max)`` (s of drift over the half record), or None if no line fits every band.
    """
    hi = _max_drift(y, y - period, xs, rounding)
    lo = _max_drift(y, y - period, -xs, rounding)
    if hi is None or lo is None or -lo > hi:
        return None
    return -lo, hi


def _max_drift(upper: np.ndarray, lower: np.ndarray, xs: np.ndarray, rounding: float, start: float = 1.0):
    """Largest ``d`` with ``max_j (lower_j - d xs_j) <= min_i (upper_i - d xs_i)`` (Newton from ``start``, the
    right; see :func:`_drift_extremes`), or None if there is none (or ``start`` is not right of it)."""
    d, pair = start, None
    for _ in range(200):  # a few steps in practice
        i = int(np.argmin(upper - d * xs))
        j = int(np.argmax(lower - d * xs))
        if (upper[i] - d * xs[i]) - (lower[j] - d * xs[j]) >= 0.0 or (i, j) == pair:
            return d if pair is not None else None  # on the vertex (or inside: the previous piece's root)
        first, pair, den = pair is None, (i, j), xs[i] - xs[j]
        if not den > 0.0:
            return None  # a negative gap that does not grow to the left: no line fits
        meet = upper[i] - lower[j]
        d_new = 0.0 if abs(meet) <= rounding else meet / den
        if not d_new < d:  # no step left: on the vertex to rounding
            return None if first else d
        d = d_new
    return None


def _band_envelope(levels: np.ndarray, xs: np.ndarray, d: np.ndarray, *, upper: bool) -> np.ndarray:
    """``max_i (levels_i - d_k xs_i)`` (``upper``) or the min, at each drift ``d_k`` of a grid: shape (n_d,).

    Evaluated on the lines that can be extreme somewhere on the grid, the same floats as over all of them: the grid
    is cut into 16 segments, and a line ``i`` is left out when in every segment the extreme line at the segment's
    middle beats it by more than ``1e-9`` of the values' magnitude at both ends of the segment — the gap is linear
    in d, so everywhere on the segment, and the rounding of any value (a few ulp of that magnitude) cannot make
    ``i`` the extreme — or is at least as far out at zero drift and its slope keeps it so over the segment (then
    the floats are ordered too: rounding is monotone; this drops the lines that tie with it at a grid end at zero
    drift, thousands in a latching record whose quantised bands touch there; a segment end at exactly zero drift,
    where the envelope is the extreme level itself, is moved one grid point in). NaN values leave nothing out.

    Parameters
    ----------
    levels : array, shape (n,)
        The lines' values at zero drift (s).
    xs : array, shape (n,)
        Their slopes: the normalised DAQ times of the latches (dimensionless, within [-1, 1]).
    d : array, shape (n_d,)
        The drift grid, increasing (s).
    upper : bool
        The upper envelope (max) if True, else the lower (min).

    Returns
    -------
    array, shape (n_d,)
        The envelope at each ``d_k`` (s).
    """
    extreme = np.max if upper else np.min
    sign = 1.0 if upper else -1.0
    edges = np.linspace(0, d.size - 1, max(1, min(16, d.size - 1)) + 1).astype(int)  # segment ends, grid indices
    mids = d[(edges[:-1] + edges[1:]) // 2]
    refs = (np.argmax if upper else np.argmin)(levels[None, :] - mids[:, None] * xs[None, :], axis=1)  # (n_seg,)
    first, last = edges[:-1], edges[1:]
    # a segment end at exactly zero drift is moved one grid point in: there the values are the levels themselves
    # (set below), and the lines tied there to the last bit need not be kept
    first = np.where((d[first] == 0.0) & (first < last), first + 1, first)
    last = np.where((d[last] == 0.0) & (last > first), last - 1, last)
    ends = np.stack([d[first], d[last]], axis=1)  # (n_seg, 2)
    tol = 1e-9 * (np.max(np.abs(levels)) + np.max(np.abs(d[[0, -1]])) * np.max(np.abs(xs)))
    lead = sign * (levels[refs][:, None] - levels)  # (n_seg, n): the reference's lead at zero drift
    turn = sign * ends[:, :, None] * (xs - xs[refs][:, None, None])  # (n_seg, 2, n): what the drift adds to it
    beaten = np.all(lead[:, None, :] + turn > tol, axis=1)
    # or not ahead at zero drift and not catching up (the floats keep the order: rounding is monotone)
    beaten |= (lead >= 0.0) & np.all(turn >= 0.0, axis=1) & (np.arange(levels.size) != refs[:, None])
    keep = ~np.all(beaten, axis=0)  # (n,): not beaten in every segment
    out = extreme(levels[keep][None, :] - d[:, None] * xs[keep][None, :], axis=1)
    out[d == 0.0] = extreme(levels)  # level - 0 * slope is the level, exactly
    return out


def align_agv_clock(
    agv_time, commanded, agv_trigger, daq_trigger, daq_t0, daq_rate, ctrl_rate, *, min_steps: int = 20
) -> ClockAlignment:
    """Align the drifting AGV-controller clock to the DAQ clock (trigger + command steps).

    The trigger alone gives the offset to within one controller tick (the pulse is latched at the next
    2 kHz tick) and nothing about the rate error (tens of ppm: milliseconds over a run). The commands are
    computed by the main loop at the DAQ rate and held, so every change of ``commanded`` marks a DAQ tick:
    the controller time of the first sample after each step (minus half a controller period, the mean
    latching delay) is regressed on the DAQ time of that tick. Tick numbers come from the trigger for the
    step nearest to it and from the rounded step spacing for the others.

    Parameters
    ----------
    agv_time : array, shape (n,), s, controller clock
    commanded : array, shape (n, 12), deg
    agv_trigger, daq_trigger : float, s — the shared trigger pulse on each clock
    daq_t0 : float — DAQ time of the first hot-wire sample (the tick grid is ``daq_t0 + k / daq_rate``)
    daq_rate, ctrl_rate : float, Hz
    min_steps : int
        Command steps needed to fit the rate from the steps; fewer: the trigger offset alone.

    Returns
    -------
    ClockAlignment
        ``method`` is ``"command steps"`` or ``"trigger only"`` (fewer than ``min_steps`` steps).
    """
    t = np.asarray(agv_time, float)
    cmd = np.asarray(commanded, float)
    changed = np.flatnonzero(np.any(cmd[1:] != cmd[:-1], axis=1)) + 1
    # trigger only: latched at the next tick (mean delay half a tick) and an unknown rate error (< 100 ppm)
    trig_only = ClockAlignment(
        agv_trigger - 0.5 / ctrl_rate - daq_trigger,
        1.0,
        "trigger only",
        int(changed.size),
        timing_std_s=float(np.hypot(0.5 / ctrl_rate / np.sqrt(3.0), 5e-5 * (t[-1] - t[0]) / np.sqrt(3.0))),
    )
    if changed.size < min_steps:
        return trig_only
    tc = t[changed] - 0.5 / ctrl_rate
    coarse = daq_trigger + (tc - agv_trigger)
    gaps = np.round(np.diff(tc) * daq_rate).astype(np.int64)
    if np.any(gaps < 1):
        return trig_only
    k = np.concatenate([[0], np.cumsum(gaps)])
    ref = int(np.argmin(np.abs(coarse - daq_trigger)))
    k = k - k[ref] + int(np.round((coarse[ref] - daq_t0) * daq_rate))
    t_tick = daq_t0 + k / daq_rate
    rate, offset = np.polyfit(t_tick - daq_t0, tc, 1)
    offset = offset - rate * daq_t0
    # the trigger is latched the same way (next controller tick): one more constraint
    refined = _latching_fit(
        np.append(t_tick, daq_trigger), np.append(tc + 0.5 / ctrl_rate, agv_trigger), 1.0 / ctrl_rate
    )
    timing_std = 0.5 / ctrl_rate / np.sqrt(3.0)
    if refined is not None:
        offset, rate, timing_std = refined
    resid = tc - (offset + rate * t_tick)
    return ClockAlignment(
        float(offset), float(rate), "command steps", int(changed.size), float(np.std(resid)), float(timing_std)
    )


def _natural(name: str):
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name)]


def write_interim(data: RunData, path: str | Path) -> Path:
    """Write the interim per-run HDF5 (physical units) atomically via :func:`analysis.report.io.atomic_path`.

    What :func:`read_interim` would read back from it is kept in memory (:func:`remember_read`), so the batch's
    next stages do not read the file again.

    Parameters
    ----------
    data : RunData
        From :func:`ingest_run`.
    path : str or Path
        The interim file (format :data:`INTERIM_FORMAT`).

    Returns
    -------
    Path
        ``path``.
    """
    import h5py

    from analysis.report.io import atomic_path

    path = Path(path)
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w", track_order=True) as f:
            f.attrs["format"] = INTERIM_FORMAT
            f.attrs["run_id"] = data.run_id
            f.attrs["run"] = json.dumps(data.run, default=str)
            f.attrs["flags"] = json.dumps(data.flags)
            f.attrs["plausibility"] = json.dumps(data.plausibility)
            f.attrs["dead_wires"] = json.dumps([int(w) for w in data.dead_wires])
            f.attrs["sample_rate_hz"] = data.sample_rate
            f.attrs["axial_station"] = data.axial_station
            f.create_dataset("sensor_angles", data=data.sensor_angles_deg).attrs["unit"] = "deg"
            if data.vane_angles_deg is not None:
                f.create_dataset("vane_angles", data=data.vane_angles_deg).attrs["unit"] = "deg"
            for i, r in enumerate(data.records):
                g = f.create_group(f"records/{i:03d}")
                g.attrs["source"] = r.name
                g.attrs["screen_angle_deg"] = r.screen_angle_deg
                g.attrs["trigger_time_s"] = r.trigger_time
                if r.temperature_K is not None:
                    g.attrs["temperature_K"] = r.temperature_K
                if r.clock is not None:
                    g.attrs["agv_clock"] = _clock_json(r.clock)
                for attr, key, unit, dtype in _RECORD_DATASETS:
                    arr = getattr(r, attr)
                    if arr is not None:
                        # the held commands interpolated onto the DAQ samples: deflate gains 25 % at ~14 ms a run
                        packed = {} if key == "agv_commanded" else _PACKED
                        d = g.create_dataset(key, data=np.asarray(arr, dtype), **packed)
                        d.attrs["unit"] = unit
            for i, s in enumerate(data.scans):
                g = f.create_group(f"scans/{i:03d}")
                g.attrs["source"] = s["name"]
                for k in _SCAN_ATTRS:
                    g.attrs[k] = s[k]
                t = s["table"]
                g.create_dataset("port", data=t["port"].to_numpy(int))
                g.create_dataset("channel", data=_channel_bytes(t))
                g.create_dataset("pressure", data=t["pressure_Pa"].to_numpy(float)).attrs["unit"] = "Pa"
    remember_read(path, _read_interim, _as_read(data))
    return path


#: the series of an interim record: (HotwireRecord attribute, dataset, unit, stored dtype), in the file's order
_RECORD_DATASETS = (
    ("time", "time", "s", np.float64),
    ("voltage", "voltage", "V", np.float32),
    ("rotor_hz", "rotor_speed", "rev/s", np.float32),
    ("throttle", "throttle", "fraction open", np.float32),
    ("agv_deg", "agv_deflection", "deg", np.float32),
    ("commanded_deg", "agv_commanded", "deg", np.float32),
    ("reference_deg", "agv_reference", "deg", np.float32),
)

#: the conditions of a Scanivalve scan kept as attributes of its interim group
_SCAN_ATTRS = ("screen_angle_deg", "ambient_pressure_Pa", "ambient_temperature_K")

#: HDF5 storage of the interim file's records
_PACKED = {"compression": "gzip", "compression_opts": 1, "shuffle": True}


def _clock_json(clock) -> str:
    """A record's AGV clock alignment as the JSON text of its ``agv_clock`` attribute."""
    return json.dumps(
        {
            "offset": clock.offset,
            "rate": clock.rate,
            "method": clock.method,
            "n_steps": clock.n_steps,
            "residual_s": clock.residual_s,
            "timing_std_s": clock.timing_std_s,
        }
    )


def _channel_bytes(table) -> np.ndarray:
    """A scan's channel names as the fixed-length byte strings of its ``channel`` dataset."""
    return np.array([c.encode() for c in table["channel"].astype(str)])


def _stored(arr, dtype) -> np.ndarray | None:
    """A record's series as :func:`_read_interim` reads it back: stored as ``dtype``, read as float64 (a new array in
    C order, as h5py reads it)."""
    return None if arr is None else np.array(np.asarray(arr, dtype), float, order="C")


def _as_read(data: RunData) -> RunData:
    """What :func:`_read_interim` returns from the file :func:`write_interim` makes of ``data``, built in memory: the
    series at their stored precision (float32, the time float64) read as float64, the attributes through their
    stored forms (JSON text, float), the scans' tables rebuilt from their datasets' values."""
    import pandas as pd

    series = lambda r: {a: _stored(getattr(r, a), dtype) for a, _, _, dtype in _RECORD_DATASETS}  # noqa: E731
    records = [
        HotwireRecord(
            name=str(r.name),
            screen_angle_deg=float(r.screen_angle_deg),
            trigger_time=float(r.trigger_time),
            clock=ClockAlignment(**json.loads(_clock_json(r.clock))) if r.clock is not None else None,
            temperature_K=float(r.temperature_K) if r.temperature_K is not None else None,
            **series(r),
        )
        for r in data.records
    ]
    scans = [
        {
            "name": str(s["name"]),
            **{k: float(s[k]) for k in _SCAN_ATTRS},
            "table": pd.DataFrame(
                {
                    "port": s["table"]["port"].to_numpy(int).copy(),
                    "channel": [c.decode() for c in _channel_bytes(s["table"])],
                    "pressure_Pa": s["table"]["pressure_Pa"].to_numpy(float).copy(),
                }
            ),
        }
        for s in data.scans
    ]
    return RunData(
        str(data.run_id),
        json.loads(json.dumps(data.run, default=str)),
        float(data.sample_rate),
        np.array(data.sensor_angles_deg, order="C"),
        float(data.axial_station),
        np.array(data.vane_angles_deg, order="C") if data.vane_angles_deg is not None else None,
        records,
        scans,
        json.loads(json.dumps([int(w) for w in data.dead_wires])),
        json.loads(json.dumps(data.flags)),
        json.loads(json.dumps(data.plausibility)),
    )


#: what :func:`read_once` read (or :func:`remember_read` was given), by reader and file version (at most four)
_READ: dict = {}


def _version(path: Path, read) -> tuple:
    """The key of a file version in :data:`_READ`: the reader, the resolved path, inode, mtime (ns) and size."""
    st = path.stat()
    return (getattr(read, "__qualname__", repr(read)), str(path.resolve()), st.st_ino, st.st_mtime_ns, st.st_size)


def _keep(key: tuple, value) -> None:
    """Keep ``value`` under ``key`` in :data:`_READ`, the oldest entries dropped beyond four."""
    _READ.pop(key, None)
    while len(_READ) >= 4:
        del _READ[next(iter(_READ))]
    _READ[key] = value


def read_once(path: str | Path, read):
    """``read(path)``, from memory when this process read the same version of the file before: a deep copy.

    A batch job reads each run's interim (and processed) file twice — the next stage, then the run report — so
    the second read is served here (the first too when the writer kept what it wrote: :func:`remember_read`). The
    version is the file's inode, modification time (ns) and size: the atomic writers
    (:func:`analysis.report.io.atomic_path`) replace a file by a new one.

    Parameters
    ----------
    path : str or Path
        The file.
    read : callable
        The reader, ``read(path) -> object`` (e.g. :func:`read_interim`'s own reading).

    Returns
    -------
    object
        What ``read`` returns for the file (a copy the caller may change).
    """
    path = Path(path)
    try:
        key = _version(path, read)
    except OSError:
        return read(path)  # the reader's own error
    if key not in _READ:
        _keep(key, read(path))
    else:
        _READ[key] = _READ.pop(key)  # the most recently used last: the oldest unused one goes first
    return copy.deepcopy(_READ[key])


def remember_read(path: str | Path, read, value) -> None:
    """Keep ``value`` as what ``read(path)`` returns for the file's current version (:func:`read_once`).

    A writer that knows what its reader would read back from the file it has just written (e.g. the stored
    precision of each array) passes it here, so that a batch's next stage does not read the file again.

    Parameters
    ----------
    path : str or Path
        The file just written.
    read : callable
        The reader :func:`read_once` will be called with for it.
    value : object
        Exactly what ``read(path)`` would return (kept as is: pass an object nothing else holds).
    """
    try:
        key = _version(Path(path), read)
    except OSError:  # the file is gone (or cannot be seen): nothing to remember, the next read reports it
        return
    _keep(key, value)


def read_interim(path: str | Path) -> RunData:
    """Read an interim file written by :func:`write_interim` (once per file version: :func:`read_once`).

    Parameters
    ----------
    path : str or Path
        The interim HDF5.

    Returns
    -------
    RunData

    Raises
    ------
    ProcessingError
        Not an interim run file (format attribute).
    """
    return read_once(path, _read_interim)


def _check_interim(f, path) -> None:
    """Refuse an open HDF5 file that is not an interim run file (its ``format`` attribute), naming the file."""
    if f.attrs.get("format") != INTERIM_FORMAT:
        raise ProcessingError(
            f"{path}: expected an interim run file (format {INTERIM_FORMAT!r}), found {f.attrs.get('format')!r}"
        )


def read_vane_angles(path: str | Path) -> np.ndarray | None:
    """The vane angles of an interim file, without reading its records.

    Parameters
    ----------
    path : str or Path
        A file written by :func:`write_interim`.

    Returns
    -------
    (12,) array or None
        The ``vane_angles`` dataset (deg) — what :func:`read_interim` returns as ``vane_angles_deg``.

    Raises
    ------
    ProcessingError
        Not an interim run file.
    """
    import h5py

    with h5py.File(path, "r") as f:
        _check_interim(f, path)
        return np.asarray(f["vane_angles"][()]) if "vane_angles" in f else None


def _read_interim(path: Path) -> RunData:
    import h5py
    import pandas as pd

    with h5py.File(path, "r") as f:
        _check_interim(f, path)
        records = []
        for key in sorted(f.get("records", {})):
            g = f["records"][key]
            get = lambda k: np.asarray(g[k][()], float) if k in g else None  # noqa: E731
            records.append(
                HotwireRecord(
                    str(g.attrs["source"]),
                    get("time"),
                    get("voltage"),
                    get("rotor_speed"),
                    get("throttle"),
                    float(g.attrs["screen_angle_deg"]),
                    float(g.attrs["trigger_time_s"]),
                    get("agv_deflection"),
                    get("agv_reference"),
                    get("agv_commanded"),
                    ClockAlignment(**json.loads(g.attrs["agv_clock"])) if "agv_clock" in g.attrs else None,
                    float(g.attrs["temperature_K"]) if "temperature_K" in g.attrs else None,
                )
            )
        scans = []
        for key in sorted(f.get("scans", {})):
            g = f["scans"][key]
            table = pd.DataFrame(
                {
                    "port": g["port"][()],
                    "channel": [c.decode() for c in g["channel"][()]],
                    "pressure_Pa": g["pressure"][()],
                }
            )
            scans.append(
                {
                    "name": str(g.attrs["source"]),
                    **{
                        k: float(g.attrs[k])
                        for k in ("screen_angle_deg", "ambient_pressure_Pa", "ambient_temperature_K")
                    },
                    "table": table,
                }
            )
        return RunData(
            str(f.attrs["run_id"]),
            json.loads(f.attrs["run"]),
            float(f.attrs["sample_rate_hz"]),
            np.asarray(f["sensor_angles"][()]),
            float(f.attrs["axial_station"]),
            np.asarray(f["vane_angles"][()]) if "vane_angles" in f else None,
            records,
            scans,
            json.loads(f.attrs["dead_wires"]),
            json.loads(f.attrs["flags"]),
            json.loads(f.attrs["plausibility"]) if "plausibility" in f.attrs else [],
        )
