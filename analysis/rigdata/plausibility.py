"""Plausibility (sense) checks of the hot-wire and AGV logs: files of the right form that cannot be right.

The readers of :mod:`analysis.rigdata.formats` check *form* (datasets, shapes, types, units). These checks
compare what a log says with physics and with the rig description (:class:`~analysis.rigdata.description.RigConfig`)
and return :class:`Finding` s: an ``error`` where the file cannot be right (the ingest raises), a ``flag`` with
the number where it is only suspicious (the flag reaches the run report). Thresholds: :data:`DEFAULTS`, the
config block ``processing.plausibility`` (``workflow/schemas/processing.schema.yaml``); the rules with their
numbers are documented in ``docs/raw-formats.md`` ("Plausibility checks").

All functions are pure: parsed logs + rig description + thresholds in, list of findings out.

* :func:`check_angles` — hot-wire ``sensor_angles`` / AGV ``vane_angles`` against the rig description
  (radians labelled ``deg`` are named as such).
* :func:`check_hotwire_trigger` — the hot-wire trigger is the first sample of the record.
* :func:`check_hotwire_conditions` — ambient temperature (root attribute) and screen angle in physical ranges.
* :func:`check_rails` — fraction of samples at an ADC rail per channel (``adc_bits`` of the dataset):
  saturation, distinct from a dead wire.
* :func:`check_wire_signals` — dead wires judged against the ADC resolution and the other wires of the record.
* :func:`check_encoder` — encoder steps faster than the servos can move, deflections beyond the limit.
* :func:`check_agv_clock` — the AGV trigger and log margins against the clock mapping from the command steps;
  command steps off the DAQ grid (a controller reset), drift and offset against the documented ranges.
* :func:`check_duration` — record length against the run sheet's ``duration_s``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from analysis.rigdata.formats import RawFormatError

__all__ = [
    "Finding",
    "DEFAULTS",
    "resolve_thresholds",
    "errors_of",
    "raise_errors",
    "check_angles",
    "check_hotwire_trigger",
    "check_hotwire_conditions",
    "check_rails",
    "check_wire_signals",
    "check_encoder",
    "check_agv_clock",
    "check_duration",
    "command_step_residuals",
]

#: Thresholds (config ``processing.plausibility``; the schema states the same defaults, with units).
DEFAULTS = {
    "angle_tolerance_deg": 0.5,  # sensor / vane angles vs the rig description
    "hotwire_trigger_tolerance_s": 1.0e-3,  # |trigger - first sample| (half a 500 Hz sample)
    "agv_trigger_tolerance_ticks": 1.0,  # AGV trigger latch vs the step-derived mapping, controller ticks beyond [0, 1]
    "agv_trigger_grid_tolerance_ticks": 0.01,  # latched trigger off the controller's sample grid
    "clock_step_tolerance_ticks": 0.75,  # command step off the DAQ grid on the aligned clock, controller ticks (clean: <= 0.5)
    "clock_drift_margin_ppm": 10.0,  # beyond the documented drift range (plus one tick over the record)
    "clock_offset_margin_s": 0.01,  # beyond the documented offset range
    "agv_log_margin_s": 0.05,  # the AGV log starts/ends this long before/after the hot-wire record
    "agv_margin_tolerance_s": 3.0e-3,
    "encoder_slew_factor": 1.0,  # step limit = factor * 2 * limit * omega_n * (1 + mismatch) / rate
    "deflection_margin_deg": 2.0,  # |deflection| allowed beyond the +-limit (servo overshoot)
    "rail_flag_fraction": 1.0e-3,  # flag a channel with more samples than this at an ADC rail
    "rail_unusable_fraction": 0.5,  # exclude it (saturated) above this
    "dead_min_std_counts": 0.5,  # std below half an ADC count: nothing the ADC resolves
    "dead_max_distinct_counts": 2,  # stuck: at most this many distinct ADC values
    "dead_relative_std": 0.05,  # std below this fraction of the median std of the other wires
    "dead_min_mean_V": 0.05,  # a live CTA bridge sits at ~1-3 V
    "duration_flag_rtol": 0.01,  # |record length / duration_s - 1| above this: a flag
    "duration_error_rtol": 0.5,  # ... above this: an error
}


@dataclass(frozen=True)
class Finding:
    """One plausibility finding.

    Attributes
    ----------
    severity : str
        ``"error"`` (the file cannot be right) or ``"flag"`` (suspicious; reported with the number).
    file : str
        The file (path).
    field : str
        The group/dataset/attribute (``dataset 'acquisition/trigger/time'``).
    expected, found : str
        What the rule expects and what the file holds (with numbers and units).
    note : str
        Interpretation (e.g. ``radians labelled 'deg'?``).
    kind : str
        ``"file"`` (one file; a :class:`~analysis.rigdata.formats.RawFormatError`) or ``"cross"`` (between files
        or against the run sheet / clock mapping; a ``ProcessingError`` at ingest).
    """

    severity: str
    file: str
    field: str
    expected: str
    found: str
    note: str = ""
    kind: str = "file"

    def message(self, short: bool = False) -> str:
        """The finding as one line: ``<file>: <field>: expected <expected>, found <found> (<note>)``.

        Parameters
        ----------
        short : bool
            Name the file without its folder.

        Returns
        -------
        str
        """
        name = Path(self.file).name if short else self.file
        return f"{name}: {self.field}: expected {self.expected}, found {self.found}" + (
            f" ({self.note})" if self.note else ""
        )

    def to_dict(self) -> dict:
        """The finding's fields as a plain dict (for JSON).

        Returns
        -------
        dict
        """
        return asdict(self)


def resolve_thresholds(thresholds: dict | None) -> dict:
    """:data:`DEFAULTS` updated by ``thresholds`` (config ``processing.plausibility``); unknown keys are an error.

    Parameters
    ----------
    thresholds : dict or None
        Thresholds to override (None: the defaults).

    Returns
    -------
    dict
        Every key of :data:`DEFAULTS`.

    Raises
    ------
    ValueError
        A key not in :data:`DEFAULTS`.
    """
    thresholds = dict(thresholds or {})
    unknown = sorted(k for k in thresholds if k not in DEFAULTS)
    if unknown:
        raise ValueError(f"processing.plausibility: unknown key(s) {unknown}; expected some of {sorted(DEFAULTS)}")
    return {**DEFAULTS, **thresholds}


def errors_of(findings) -> list:
    """The findings of severity ``"error"``.

    Parameters
    ----------
    findings : iterable of Finding

    Returns
    -------
    list of Finding
        In the given order.
    """
    return [f for f in findings if f.severity == "error"]


def raise_errors(findings, cross_error=ValueError) -> None:
    """Raise for the error findings (all messages, one per line): RawFormatError for file-level ones, else ``cross_error``.

    Parameters
    ----------
    findings : iterable of Finding
    cross_error : type of Exception
        Raised when an error finding is between files (``kind == "cross"``), e.g. ``ProcessingError``.
    """
    errs = errors_of(findings)
    if not errs:
        return
    text = "\n".join(f.message() for f in errs)
    if all(f.kind == "file" for f in errs):
        raise RawFormatError(text)
    raise cross_error(text)


def _fmt_list(values, unit="deg", k=3) -> str:
    v = [f"{float(x):.4g}" for x in np.asarray(values, float)]
    body = ", ".join(v) if len(v) <= 2 * k else ", ".join(v[:k]) + ", ..., " + ", ".join(v[-k:])
    return f"[{body}] {unit}"


def _wrap_deg(d):
    return (np.asarray(d, float) + 180.0) % 360.0 - 180.0


# ============================================================================================ angles
def check_angles(found_deg, expected_deg, *, path, dataset: str, labels, rig_path, thresholds: dict) -> list[Finding]:
    """Logged sensor/vane angles against the rig description (circular difference, degrees).

    Parameters
    ----------
    found_deg, expected_deg : array, shape (n,), deg
    path : str or Path
        The file the findings name.
    dataset : str
        The dataset holding ``found_deg``.
    labels : list of str, length n (probe ids or ``vane k``)
    rig_path : str or Path
        The rig description the expected angles come from (named in the finding).
    thresholds : dict
        Resolved plausibility thresholds (:func:`resolve_thresholds`, config ``processing.plausibility``); reads
        ``angle_tolerance_deg``.

    Returns
    -------
    list of Finding
        An error if the counts differ, an angle is not finite or one is off by more than the tolerance.
    """
    tol = float(thresholds["angle_tolerance_deg"])
    f, e = np.asarray(found_deg, float), np.asarray(expected_deg, float)
    if f.shape != e.shape:
        return [
            Finding(
                "error", str(path), f"dataset '{dataset}'", f"{e.size} angles (rig description {rig_path})", f"{f.size}"
            )
        ]
    if not np.all(np.isfinite(f)):
        i = int(np.flatnonzero(~np.isfinite(f))[0])
        return [Finding("error", str(path), f"dataset '{dataset}'", "finite angles (deg)", f"{f[i]} at {labels[i]}")]
    d = np.abs(_wrap_deg(f - e))
    if d.max() <= tol:
        return []
    i = int(np.argmax(d))
    note = ""
    if np.max(np.abs(_wrap_deg(np.rad2deg(f) - e))) <= tol:
        note = "these are the expected angles in radians, labelled 'deg'"
    return [
        Finding(
            "error",
            str(path),
            f"dataset '{dataset}'",
            f"the rig description's angles +-{tol:g} deg ({rig_path}: {_fmt_list(e)})",
            f"{_fmt_list(f)}, {d.max():.4g} deg off at {labels[i]} ({f[i]:.4g} instead of {e[i]:.4g} deg)",
            note,
        )
    ]


# ============================================================================================ hot-wire
def check_hotwire_trigger(trigger_time: float, time, *, path, thresholds: dict) -> list[Finding]:
    """The hot-wire trigger must be the first sample of the record (docs/raw-formats.md).

    Parameters
    ----------
    trigger_time : float
        DAQ time of the trigger, s.
    time : array, shape (n_samples,)
        DAQ times of the record, s.
    path : str or Path
        The file the findings name.
    thresholds : dict
        Resolved plausibility thresholds (:func:`resolve_thresholds`, config ``processing.plausibility``); reads
        ``hotwire_trigger_tolerance_s``.

    Returns
    -------
    list of Finding
        An error if the trigger is off the first sample by more than the tolerance.
    """
    tol = float(thresholds["hotwire_trigger_tolerance_s"])
    t = np.asarray(time, float)
    dt = float(trigger_time) - float(t[0])
    if abs(dt) <= tol:
        return []
    rate = 1.0 / float(t[1] - t[0]) if t.size > 1 else float("nan")
    return [
        Finding(
            "error",
            str(path),
            "dataset 'acquisition/trigger/time'",
            f"the first sample of the record, {t[0]:.6f} s (+-{1e3 * tol:g} ms)",
            f"{float(trigger_time):.6f} s, {1e3 * dt:+.3f} ms = sample {dt * rate:.1f} of {t.size}",
            "the trigger marks the start of the record; the AGV log is aligned to it",
        )
    ]


def check_hotwire_conditions(attrs: dict, screen_angle_deg: float, *, path, limits: dict) -> list[Finding]:
    """Root attribute ``ambient_temperature_K`` and ``general/screen_angle`` in physical ranges.

    ``limits``: ``ambient_temperature_K`` (low, high) K and ``max_abs_screen_angle_deg`` (config
    ``processing.consistency``, shared with the Scanivalve and manifest checks).

    Parameters
    ----------
    attrs : dict
        Root attributes of the hot-wire log.
    screen_angle_deg : float
        ``general/screen_angle``, deg.
    path : str or Path
        The file the findings name.
    limits : dict
        As above.

    Returns
    -------
    list of Finding
        A flag for a missing temperature; errors for values outside the ranges.
    """
    out = []
    lo, hi = (float(x) for x in limits["ambient_temperature_K"])
    if "ambient_temperature_K" not in attrs:
        out.append(
            Finding(
                "flag",
                str(path),
                "root attribute 'ambient_temperature_K'",
                "present (K)",
                "missing",
                "no temperature correction from this record",
            )
        )
    else:
        v = attrs["ambient_temperature_K"]
        try:
            T = float(v)
        except (TypeError, ValueError):
            T = None
        if T is None or isinstance(v, (bool, str)) or not np.isfinite(T) or not (lo <= T <= hi):
            out.append(
                Finding(
                    "error",
                    str(path),
                    "root attribute 'ambient_temperature_K'",
                    f"a temperature in [{lo:g}, {hi:g}] K (physical range)",
                    f"{v!r} K",
                )
            )
    amax = float(limits["max_abs_screen_angle_deg"])
    s = float(screen_angle_deg)
    if not np.isfinite(s) or abs(s) > amax:
        out.append(
            Finding(
                "error",
                str(path),
                "dataset 'general/screen_angle'",
                f"an angle in [{-amax:g}, {amax:g}] deg",
                f"{s!r} deg",
            )
        )
    return out


def check_rails(counts, adc_bits: int, *, path, labels, thresholds: dict) -> tuple[list[Finding], list[int]]:
    """Fraction of samples at an ADC rail (0 or 2**adc_bits - 1) per channel: saturation (or drop-out).

    A channel at a rail in more than ``rail_flag_fraction`` of its samples is flagged with the fraction; above
    ``rail_unusable_fraction`` it is excluded (saturated: the record shows the rail, not the flow). A channel that
    sits on one rail in *every* sample is left to :func:`check_wire_signals` (stuck, dead).

    Parameters
    ----------
    counts : int array, shape (n_samples, n_wires)
        ADC counts.
    adc_bits : int
        Resolution of the converter, bits.
    path : str or Path
        The file the findings name.
    labels : list of str, length n_wires
        Probe ids.
    thresholds : dict
        Resolved plausibility thresholds (:func:`resolve_thresholds`, config ``processing.plausibility``); reads
        ``rail_flag_fraction``, ``rail_unusable_fraction``.

    Returns
    -------
    findings : list of Finding
    excluded : list of int
        Channel indices (from 0) above ``rail_unusable_fraction``.
    """
    c = np.asarray(counts)
    top = 2 ** int(adc_bits) - 1
    low_frac, high_frac = (c <= 0).mean(axis=0), (c >= top).mean(axis=0)
    frac = low_frac + high_frac
    flag_at, bad_at = float(thresholds["rail_flag_fraction"]), float(thresholds["rail_unusable_fraction"])
    stuck = (low_frac >= 1.0) | (high_frac >= 1.0)  # one value throughout: stuck (dead), check_wire_signals
    hit = np.flatnonzero((frac > flag_at) & ~stuck)
    excluded = [int(w) for w in hit if frac[w] > bad_at]
    suspicious = [int(w) for w in hit if frac[w] <= bad_at]

    def listing(ws):
        return ", ".join(
            f"{labels[w]} {100 * frac[w]:.1f} % at the "
            + (f"upper rail ({top} counts)" if high_frac[w] >= low_frac[w] else "lower rail (0 counts)")
            for w in ws
        )

    where = "dataset 'acquisition/hotwire/data'"
    out = []
    if excluded:
        out.append(
            Finding(
                "flag",
                str(path),
                where + f" channel(s) {[w + 1 for w in excluded]}",
                f"at most {100 * bad_at:g} % of samples at an ADC rail ({adc_bits}-bit, adc_bits of the dataset)",
                listing(excluded),
                "saturated: excluded from the products, not a dead wire",
            )
        )
    if suspicious:
        out.append(
            Finding(
                "flag",
                str(path),
                where + f" channel(s) {[w + 1 for w in suspicious]}",
                f"at most {100 * flag_at:g} % of samples at an ADC rail ({adc_bits}-bit, adc_bits of the dataset)",
                listing(suspicious),
                "saturation or drop-out; those samples set to NaN",
            )
        )
    return out, excluded


def check_wire_signals(
    counts, voltage, *, conversion: float, adc_bits: int, path, labels, thresholds: dict, skip=()
) -> tuple[list[Finding], list[int]]:
    """Dead wires, judged against what a wire could show (docs/raw-formats.md, "Plausibility checks").

    A wire is dead if (with its rail samples removed) it has fewer than 10 samples, at most
    ``dead_max_distinct_counts`` distinct ADC values (stuck), a standard deviation below
    ``dead_min_std_counts`` ADC counts (nothing the ADC resolves), a mean below ``dead_min_mean_V`` (no bridge
    voltage), or a standard deviation below ``dead_relative_std`` times the median of the other wires of the record
    (the run's own noise floor). A quiet but live wire (a std of a few counts) is not dead.

    Parameters
    ----------
    counts : array, shape (n_samples, n_wires), ADC counts
    voltage : array, shape (n_samples, n_wires), V, NaN at bad (rail) samples
    conversion : float
        V per count.
    adc_bits : int
        Resolution of the converter, bits.
    path : str or Path
        The file the findings name.
    labels : list of str, length n_wires
        Probe ids.
    thresholds : dict
        Resolved plausibility thresholds (:func:`resolve_thresholds`, config ``processing.plausibility``); reads
        ``dead_max_distinct_counts``, ``dead_min_std_counts``, ``dead_min_mean_V``, ``dead_relative_std``.
    skip : wire indices already excluded (saturated)

    Returns
    -------
    findings (flags), dead wire indices
    """
    c = np.asarray(counts)
    v = np.asarray(voltage, float)
    top = 2 ** int(adc_bits) - 1
    ok = (c > 0) & (c < top) & np.isfinite(v)
    n_w = c.shape[1]
    n_ok = ok.sum(axis=0)
    std_counts = np.full(n_w, np.nan)
    mean_v = np.full(n_w, np.nan)
    distinct = np.zeros(n_w, int)
    whole = _whole_wire_statistics(c, v, (n_ok == c.shape[0]) & (n_ok > 0))
    for w in range(n_w):  # 16 channels, not samples
        if w in whole:
            std_counts[w], mean_v[w], distinct[w] = whole[w]
        elif n_ok[w]:
            cw = c[ok[:, w], w]
            std_counts[w] = float(np.std(cw.astype(float)))
            mean_v[w] = float(np.mean(v[ok[:, w], w]))
            # integer counts within the ADC range: one histogram pass instead of a sort
            distinct[w] = np.count_nonzero(np.bincount(cw - cw.min())) if c.dtype.kind in "iu" else np.unique(cw).size
    live = [w for w in range(n_w) if w not in skip]
    out, dead = [], []
    for w in live:
        others = [o for o in live if o != w and n_ok[o] >= 10]
        med = float(np.median(std_counts[others])) if others else float("nan")
        reason = None
        if n_ok[w] < 10:
            stuck = np.unique(c[:, w])
            reason = (
                f"stuck at {int(stuck[0])} counts (an ADC rail) in every sample"
                if stuck.size == 1
                else f"{int(n_ok[w])} valid samples of {c.shape[0]}"
            )
        elif distinct[w] <= int(thresholds["dead_max_distinct_counts"]):
            reason = f"stuck: {int(distinct[w])} distinct ADC value(s) in {int(n_ok[w])} samples"
        elif std_counts[w] < float(thresholds["dead_min_std_counts"]):
            reason = (
                f"std {std_counts[w]:.3g} ADC counts ({1e3 * std_counts[w] * conversion:.3g} mV), below "
                f"{thresholds['dead_min_std_counts']:g} count (the ADC resolution)"
            )
        elif abs(mean_v[w]) < float(thresholds["dead_min_mean_V"]):
            reason = f"mean {mean_v[w]:.4g} V, below {thresholds['dead_min_mean_V']:g} V (no bridge voltage)"
        elif np.isfinite(med) and std_counts[w] < float(thresholds["dead_relative_std"]) * med:
            reason = (
                f"std {std_counts[w]:.3g} ADC counts, below {thresholds['dead_relative_std']:g} x the median "
                f"{med:.3g} counts of the other wires"
            )
        if reason is not None:
            dead.append(w)
            out.append(
                Finding(
                    "flag",
                    str(path),
                    f"dataset 'acquisition/hotwire/data' channel {w + 1} ({labels[w]})",
                    "a live wire (docs/raw-formats.md, Plausibility checks)",
                    f"dead: {reason}",
                    "excluded",
                )
            )
    return out, dead


def _whole_wire_statistics(c: np.ndarray, v: np.ndarray, whole: np.ndarray) -> dict:
    """``{wire: (std of its counts, mean voltage, distinct counts)}`` of the wires whose every sample is usable, each
    row of the transposed copies one wire's samples in order: the same reductions over the same contiguous values as
    one wire at a time (:func:`check_wire_signals`), in three array operations instead of three per wire."""
    cols = np.flatnonzero(whole)
    if not cols.size:
        return {}
    ct = np.ascontiguousarray(c[:, cols].T)  # (n_whole, n_samples)
    std = np.std(ct.astype(float), axis=1)
    mean = np.mean(np.ascontiguousarray(v[:, cols].T), axis=1)
    if c.dtype.kind in "iu":  # integer counts: one histogram of every wire's values, offset per wire
        lo = ct.min(axis=1)
        span = ct.max(axis=1).astype(np.int64) - lo + 1
        first = np.concatenate([[0], np.cumsum(span)[:-1]])
        hist = np.bincount((ct - lo[:, None] + first[:, None]).ravel(), minlength=int(span.sum()))
        distinct = np.add.reduceat((hist > 0).astype(np.int64), first)
    else:
        distinct = np.array([np.unique(row).size for row in ct])
    return {int(w): (float(std[i]), float(mean[i]), int(distinct[i])) for i, w in enumerate(cols)}


# ============================================================================================ AGV
def _servo(rig) -> dict:
    a = rig["agvs"]
    f_r = float(rig["nominal"]["rotor_speed_rpm"]) / 60.0
    wn = (
        2
        * np.pi
        * f_r
        * float(a.get("servo_bandwidth_rotor_freq", 2.0))
        * (1 + float(a.get("bandwidth_mismatch", 0.0)))
    )
    return {"omega_n": wn, "limit_deg": float(a.get("deflection_limit_deg", 15.0))}


def check_encoder(
    encoder_counts, counts_per_rev: int, sample_rate: float, *, path, vane_angles_deg, rig, thresholds: dict
) -> list[Finding]:
    """Encoder steps faster than the servos can move, and deflections beyond the deflection limit.

    A servo of natural frequency ``omega_n`` (bandwidth from the rig description, ``servo_bandwidth_rotor_freq``
    rotor frequencies at the nominal speed, plus ``bandwidth_mismatch``) driven within ``+-limit`` moves at most
    about ``2 limit omega_n`` (deg/s; a full-range step peaks at 0.46 of that for damping 0.7) — per encoder sample
    ``encoder_slew_factor * 2 limit omega_n / rate`` plus one count.

    Parameters
    ----------
    encoder_counts : int array, shape (n_samples, 12)
        Encoder counts from the undeflected position.
    counts_per_rev : int
        Encoder counts per revolution.
    sample_rate : float
        Controller rate, Hz.
    path : str or Path
        The file the findings name.
    vane_angles_deg : array, shape (12,)
        Vane angles, deg (named in the findings).
    rig : RigConfig or dict
        Reads ``nominal.rotor_speed_rpm`` and ``agvs``: ``servo_bandwidth_rotor_freq``, ``bandwidth_mismatch``,
        ``deflection_limit_deg``.
    thresholds : dict
        Resolved plausibility thresholds (:func:`resolve_thresholds`, config ``processing.plausibility``); reads
        ``encoder_slew_factor``, ``deflection_margin_deg``.

    Returns
    -------
    list of Finding
        Errors for a step faster than the servos and for a deflection beyond the limit plus margin.
    """
    s = _servo(rig)
    c = np.asarray(encoder_counts, np.int64)
    deg_per_count = 360.0 / int(counts_per_rev)
    lim_deg = s["limit_deg"] + float(thresholds["deflection_margin_deg"])
    max_step_deg = float(thresholds["encoder_slew_factor"]) * 2 * s["limit_deg"] * s["omega_n"] / float(sample_rate)
    max_step = int(np.ceil(max_step_deg / deg_per_count)) + 1
    out = []
    steps = np.abs(np.diff(c, axis=0))
    if steps.size and steps.max() > max_step:
        n_bad = int((steps > max_step).sum())
        i, k = np.unravel_index(int(np.argmax(steps)), steps.shape)
        step = int(c[i + 1, k] - c[i, k])
        out.append(
            Finding(
                "error",
                str(path),
                f"dataset 'acquisition/encoder/data' vane {k + 1} ({vane_angles_deg[k]:g} deg)",
                f"steps of at most {max_step} counts ({max_step_deg:.2f} deg) per sample (servo: "
                f"omega_n = {s['omega_n']:.0f} rad/s, +-{s['limit_deg']:g} deg, {sample_rate:g} Hz)",
                f"a step of {step:+d} counts ({step * deg_per_count:+.4g} deg) between samples {i} and {i + 1}"
                + (f" ({n_bad} such steps)" if n_bad > 1 else ""),
                "an encoder glitch",
            )
        )
    # the largest |count| times the step is the largest deflection (rounding is monotone): no float copy of the log
    peak = np.abs(c).max() if c.size else 0
    if c.size and peak * deg_per_count > lim_deg:
        defl = np.abs(c) * deg_per_count
        i, k = np.unravel_index(int(np.argmax(defl)), defl.shape)
        out.append(
            Finding(
                "error",
                str(path),
                f"dataset 'acquisition/encoder/data' vane {k + 1} ({vane_angles_deg[k]:g} deg)",
                f"|deflection| <= {lim_deg:g} deg (limit +-{s['limit_deg']:g} deg + {thresholds['deflection_margin_deg']:g})",
                f"{int(c[i, k])} counts = {c[i, k] * deg_per_count:.6g} deg at sample {i}",
            )
        )
    return out


def command_step_residuals(agv_time, commanded, clock, daq_t0: float, daq_rate: float, ctrl_rate: float):
    """Command steps on the aligned clock: (sample index of each step, offset from the nearest DAQ tick in s).

    The commands change at the DAQ ticks ``daq_t0 + k / daq_rate`` and are seen at the next controller sample; the
    step's controller time minus half a controller period, mapped by ``clock`` (:class:`ClockAlignment`-like with
    ``to_daq``), lies within half a controller period of a DAQ tick on a consistent clock.

    Parameters
    ----------
    agv_time : array, shape (n,)
        Controller-clock times of the AGV log, s.
    commanded : array, shape (n, 12)
        Commanded deflections, deg.
    clock : ClockAlignment
        The controller-to-DAQ mapping.
    daq_t0 : float
        DAQ time of the first hot-wire sample, s.
    daq_rate, ctrl_rate : float
        DAQ and controller rates, Hz.

    Returns
    -------
    index : int array, shape (n_steps,)
        Sample of each command step.
    residual : array, shape (n_steps,)
        Offset of each step from the nearest DAQ tick, s.
    """
    t = np.asarray(agv_time, float)
    cmd = np.asarray(commanded, float)
    changed = np.flatnonzero(np.any(cmd[1:] != cmd[:-1], axis=1)) + 1
    td = clock.to_daq(t[changed] - 0.5 / ctrl_rate)
    x = (td - daq_t0) * daq_rate
    return changed, (x - np.round(x)) / daq_rate


def _best_split(r):
    """Index k maximising the mean difference of r[:k] and r[k:] (weighted), and that difference."""
    n = r.size
    cs = np.cumsum(r)
    k = np.arange(1, n)
    left = cs[:-1] / k
    right = (cs[-1] - cs[:-1]) / (n - k)
    score = np.abs(left - right) * np.sqrt(k * (n - k) / n)
    j = int(np.argmax(score))
    return j + 1, float(right[j] - left[j])


def _trigger_on_grid(agv, t: np.ndarray, tick: float, thresholds: dict) -> list[Finding]:
    """The latched trigger is a controller tick: ``starting_time + k / rate`` within the grid tolerance."""
    path = str(agv.path)
    trig = "dataset 'acquisition/trigger/time'"
    out = []
    k = (float(agv.trigger_time) - float(t[0])) / tick
    off_grid = abs(k - round(k))
    if off_grid > float(thresholds["agv_trigger_grid_tolerance_ticks"]):
        out.append(
            Finding(
                "error",
                path,
                trig,
                f"a controller tick (starting_time + k/{agv.sample_rate:g} Hz: the trigger is latched at the next tick)",
                f"{float(agv.trigger_time):.6f} s = tick {k:.3f}, {1e3 * off_grid * tick:.3f} ms off the grid",
                kind="cross",
            )
        )
    return out


def _steps_off_the_daq_ticks(agv, clock, t: np.ndarray, daq_rate: float, min_steps: int) -> list[Finding]:
    """Command steps that exist but could not give a clock (not whole DAQ ticks apart): the controller clock jumped."""
    path = str(agv.path)
    out = []
    changed = (
        np.flatnonzero(np.any(np.asarray(agv.commanded_deg)[1:] != np.asarray(agv.commanded_deg)[:-1], axis=1)) + 1
    )
    if clock.method != "command steps" and changed.size >= min_steps:
        # the steps exist but do not advance by whole DAQ ticks: the controller clock jumped
        tc = t[changed]
        gaps = np.diff(tc) * daq_rate
        i = int(np.argmin(gaps))
        out.append(
            Finding(
                "error",
                path,
                "dataset 'acquisition/commanded/data'",
                f"command steps at least one DAQ tick ({1e3 / daq_rate:g} ms) apart on the controller clock",
                f"{1e3 * gaps[i] / daq_rate:.3f} ms between the steps at samples {int(changed[i])} and {int(changed[i + 1])} "
                f"({changed.size} steps)",
                "the controller clock jumped back: a controller reset mid-log?",
                kind="cross",
            )
        )
    return out


def _step_residuals(agv, hw, clock, t: np.ndarray, tick: float, daq_rate: float, thresholds: dict) -> list[Finding]:
    """Every command step on a DAQ tick of the aligned clock (one line through all steps), else where it shifts."""
    path = str(agv.path)
    out = []
    idx, resid = command_step_residuals(
        t, agv.commanded_deg, clock, float(hw.time[0]), daq_rate, float(agv.sample_rate)
    )
    tol = float(thresholds["clock_step_tolerance_ticks"]) * tick
    worst = float(np.max(np.abs(resid))) if resid.size else 0.0
    if worst > tol:
        r = resid - np.median(resid)
        r = (r * daq_rate - np.round(r * daq_rate)) / daq_rate
        j, jump = _best_split(r)
        out.append(
            Finding(
                "error",
                path,
                "dataset 'acquisition/commanded/data'",
                f"every command step within {1e3 * tol:.3g} ms of a DAQ tick on the aligned clock (one line "
                f"t_ctrl = offset + (1 + drift) t_daq through {idx.size} steps)",
                f"steps up to {1e3 * worst:.3f} ms off; the step pattern shifts by {1e3 * jump:+.3f} ms (mod "
                f"{1e3 / daq_rate:g} ms) at sample {int(idx[j])} (controller t = {t[idx[j]]:.4f} s)",
                "the controller clock jumped: a controller reset or lost samples mid-log?",
                kind="cross",
            )
        )
    return out


def _trigger_latch(agv, hw, clock, tick: float, thresholds: dict) -> list[Finding]:
    """The AGV trigger latched 0 to 1 tick after the DAQ trigger mapped through the aligned clock."""
    path = str(agv.path)
    trig = "dataset 'acquisition/trigger/time'"
    out = []
    # trigger latch vs the mapping: latched at the next tick after the DAQ trigger
    pred = clock.offset + clock.rate * float(hw.trigger_time)
    lag = float(agv.trigger_time) - pred
    allow = float(thresholds["agv_trigger_tolerance_ticks"]) * tick + 3.0 * float(
        clock.timing_std_s if np.isfinite(clock.timing_std_s) else 0.0
    )
    if not (-allow <= lag <= tick + allow):
        out.append(
            Finding(
                "error",
                path,
                trig,
                f"the latch 0-{1e3 * tick:g} ms after the DAQ trigger ({float(hw.trigger_time):.6f} s of {hw.path.name}) "
                f"on the clock from {clock.n_steps} command steps, i.e. at {pred:.6f}-{pred + tick:.6f} s "
                f"(+-{1e3 * allow:.3g} ms)",
                f"{float(agv.trigger_time):.6f} s, {1e3 * lag:+.3f} ms after",
                kind="cross",
            )
        )
    return out


def _documented_clock_ranges(agv, clock, rig, tick: float, span: float, thresholds: dict) -> list[Finding]:
    """Drift (ppm) and offset (s) of the aligned clock within the rig's documented ranges plus margins (none
    without a rig description)."""
    path = str(agv.path)
    out = []
    if rig is not None:
        a = rig["agvs"]
        if "clock_drift_ppm" in a:
            lo, hi = float(a["clock_drift_ppm"]["low"]), float(a["clock_drift_ppm"]["high"])
            m = float(thresholds["clock_drift_margin_ppm"]) + 1e6 * tick / max(span, tick)
            if not (lo - m <= clock.drift_ppm <= hi + m):
                out.append(
                    Finding(
                        "flag",
                        path,
                        "AGV clock drift (command steps)",
                        f"the documented range [{lo:g}, {hi:g}] ppm (+-{m:.3g}; rig {getattr(rig, 'path', '')})",
                        f"{clock.drift_ppm:+.1f} ppm",
                        "a controller reset or a wrong clock model?",
                        kind="cross",
                    )
                )
        if "clock_offset_s" in a:
            lo, hi = float(a["clock_offset_s"]["low"]), float(a["clock_offset_s"]["high"])
            m = float(thresholds["clock_offset_margin_s"])
            if not (lo - m <= clock.offset <= hi + m):
                out.append(
                    Finding(
                        "flag",
                        path,
                        "AGV clock offset (command steps)",
                        f"the documented range [{lo:g}, {hi:g}] s (+-{m:g})",
                        f"{clock.offset:+.6f} s",
                        kind="cross",
                    )
                )
    return out


def _log_margins(agv, hw, clock, rig, t: np.ndarray, tick: float, span: float, thresholds: dict) -> list[Finding]:
    """The AGV log's start and end around the hot-wire record on the aligned clock vs ``agv_log_margin_s``."""
    path = str(agv.path)
    daq_rate = float(hw.sample_rate)
    out = []
    margin = thresholds.get("agv_log_margin_s")
    if margin is not None:
        tol = float(thresholds["agv_margin_tolerance_s"]) + tick
        if clock.method != "command steps" and rig is not None and "clock_drift_ppm" in rig["agvs"]:
            d = rig["agvs"]["clock_drift_ppm"]
            drift_tol = 1e-6 * max(abs(float(d["low"])), abs(float(d["high"]))) * span
        else:
            drift_tol = 0.0
        lead = float(hw.time[0]) - float(clock.to_daq(t[0]))
        trail = float(clock.to_daq(t[-1])) - (float(hw.time[-1]) + 1.0 / daq_rate)
        for name, val, tl in (("starts", lead, tol), ("ends", trail, tol + drift_tol + 1.0 / daq_rate)):
            if abs(val - float(margin)) > tl:
                out.append(
                    Finding(
                        "flag",
                        path,
                        f"AGV log {'start' if name == 'starts' else 'end'} on the aligned clock",
                        f"{1e3 * float(margin):g} ms {'before' if name == 'starts' else 'after'} the hot-wire record of "
                        f"{hw.path.name} (+-{1e3 * tl:.3g} ms)",
                        f"{1e3 * val:.2f} ms",
                        f"{1e3 * (val - float(margin)):+.2f} ms from the documented value: the AGV trigger or the "
                        f"clock mapping is off by that much"
                        if name == "starts"
                        else f"{1e3 * (val - float(margin)):+.2f} ms: a clock jump or lost samples?",
                        kind="cross",
                    )
                )
    return out


def check_agv_clock(agv, hw, clock, *, rig, thresholds: dict, min_steps: int = 20) -> list[Finding]:
    """The AGV clock mapping against the trigger, the log margins and the documented clock ranges.

    Parameters
    ----------
    agv : AgvLog
    hw : HotwireLog
        The record the AGV log belongs to.
    clock : ClockAlignment
        From ``analysis.processing.ingest.align_agv_clock`` (the commands' steps and the trigger).
    rig : RigConfig or None
        ``agvs.clock_drift_ppm`` / ``clock_offset_s`` ranges (skipped without).
    thresholds : dict
        Resolved plausibility thresholds (:func:`resolve_thresholds`, config ``processing.plausibility``); reads
        ``agv_trigger_grid_tolerance_ticks``, ``clock_step_tolerance_ticks``, ``agv_trigger_tolerance_ticks``,
        ``clock_drift_margin_ppm``, ``clock_offset_margin_s``, ``agv_log_margin_s`` (optional), ``agv_margin_tolerance_s``.
    min_steps : int
        Command steps from which a clock that is not from the steps means a clock jump.

    Returns
    -------
    list of Finding
        In order: trigger off the tick grid, steps off the DAQ ticks, step residuals, trigger latch,
        documented drift and offset ranges, log margins.
    """
    tick = 1.0 / float(agv.sample_rate)
    daq_rate = float(hw.sample_rate)
    t = np.asarray(agv.time, float)
    span = float(t[-1] - t[0])
    # 1. the trigger and the command steps against the clock mapping
    out = _trigger_on_grid(agv, t, tick, thresholds)
    out += _steps_off_the_daq_ticks(agv, clock, t, daq_rate, min_steps)
    if clock.method == "command steps":
        out += _step_residuals(agv, hw, clock, t, tick, daq_rate, thresholds)
        out += _trigger_latch(agv, hw, clock, tick, thresholds)
        out += _documented_clock_ranges(agv, clock, rig, tick, span, thresholds)
    # 2. log margins on the aligned clock
    out += _log_margins(agv, hw, clock, rig, t, tick, span, thresholds)
    return out


# ============================================================================================ run sheet
def check_duration(n_samples: int, sample_rate: float, run: dict, *, path, thresholds: dict) -> list[Finding]:
    """Record length against the run sheet's ``duration_s`` (forced and noise runs; stall records are longer).

    Parameters
    ----------
    n_samples : int
        Samples of the hot-wire record.
    sample_rate : float
        Hz.
    run : dict
        Run-sheet row (``kind``, ``duration_s`` in s).
    path : str or Path
        The file the findings name.
    thresholds : dict
        Resolved plausibility thresholds (:func:`resolve_thresholds`, config ``processing.plausibility``); reads
        ``duration_flag_rtol``, ``duration_error_rtol``.

    Returns
    -------
    list of Finding
        An error above ``duration_error_rtol``, a flag above ``duration_flag_rtol``, else none.
    """
    kind = run.get("kind")
    d = run.get("duration_s")
    if kind not in ("forced", "noise") or not isinstance(d, (int, float)) or not np.isfinite(d) or d <= 0:
        return []
    T = int(n_samples) / float(sample_rate)
    rel = T / float(d) - 1.0
    where = "dataset 'acquisition/hotwire/data' (record length)"
    exp = f"duration_s = {float(d):g} s of the run sheet"
    if abs(rel) > float(thresholds["duration_error_rtol"]):
        return [
            Finding(
                "error",
                str(path),
                where,
                exp + f" (+-{100 * thresholds['duration_error_rtol']:g} %)",
                f"{T:g} s ({int(n_samples)} samples, {100 * rel:+.1f} %)",
                kind="cross",
            )
        ]
    if abs(rel) > float(thresholds["duration_flag_rtol"]):
        return [
            Finding(
                "flag",
                str(path),
                where,
                exp + f" (+-{100 * thresholds['duration_flag_rtol']:g} %)",
                f"{T:g} s ({int(n_samples)} samples, {100 * rel:+.1f} %)",
                kind="cross",
            )
        ]
    return []
