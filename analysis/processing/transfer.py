"""Transfer functions by sine correlation (thesis §4.4 and Appendix C.2).

A run is excited at one frequency ``f0``. After the settling time the complex harmonics of the input
(measured AGV deflections, or the logged reference r) and output (flow-coefficient harmonics) are correlated
with ``exp(-i 2 pi f0 t)`` over a WHOLE number of excitation periods (Eqs. C.9-C.10; the thesis chose the
frequencies so that full periods fit the 10 s integration time). The ratio gives magnitude and phase
(Eqs. C.11-C.12). Each point's standard deviation follows Eq. C.13 from the noise PSD at ``f0``:
``std = sqrt(PSD_n(f0) / T) / |U(f0)|`` — the complex (total) standard deviation of the estimate. ``PSD_n`` is the
Welch PSD of the residual after the lines are fitted out, divided by the notch that fit leaves at ``+-f0``
(:func:`line_removal_fraction`, ~7 % for segments of an eighth of the window). Added to
the variance, each as ``|y|^2`` times a relative variance common to the record: the AGV-to-DAQ clock's phase
``(2 pi f0 sigma_t)^2`` (``sigma_t`` the posterior std of the clock offset at the record's centre, from
the ingest), the King's-law slope error (``RunCorrelation.gain_var_rel``, propagated from the calibration's
fit covariance) and the residual of the encoder describing-function correction made in the pipeline.

Signed frequencies and complex harmonics (Eqs. C.2-C.8): for complex input ``u = u_c + i u_s`` and output
``y``, ``y(iw) = g_yu(iw) u(iw) + g_yu*(iw) u*(iw)`` where ``u*(iw)`` is the transform of the conjugate
signal, ``conj(u(-iw))``. A co-rotating excitation ``exp(+i w0 t)`` of harmonic q measures
``g_pq(+i w0)``; a counter-rotating one measures ``g_pq(-i w0)``; a standing wave needs a pair of runs.
All of these are handled by one least-squares solve over the runs that share ``|f0|`` in the "augmented"
input layout ``[u_0, u_1..u_N, conj(u_1(-w))..conj(u_N(-w))]`` (seven real channels for harmonics 0..3).

Closed loop (Eqs. C.14-C.27): correlating with the excitation frequency is correlating with the logged
reference ``r``; ``G = G2 G1^-1`` with ``G1 = gamma/r`` and ``G2 = phi/r`` is exactly the same solve with the
measured inputs, because ``r`` cancels. This is unbiased. The "direct" u -> y spectral estimate
``S_uy / S_uu`` (:func:`frf_direct`) is biased under feedback; :func:`frf_indirect` uses ``r``.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from analysis.processing import ProcessingError
from analysis.processing.spectra import segment_count, segment_spectra, welch_two_sided
from analysis.rigdata.frd import FRD

log = logging.getLogger(__name__)

__all__ = [
    "CorrelationWindow",
    "encoder_describing_function",
    "whole_period_window",
    "correlate",
    "RunCorrelation",
    "correlate_run",
    "augmented_inputs",
    "assemble_frequency_response",
    "plant_frequency_mask",
    "plant_points_only",
    "coupling_summary",
    "frf_direct",
    "frf_indirect",
    "fir_filter_response",
    "cross_spectral_matrix",
    "mimo_indirect",
    "closed_loop_mimo",
    "ClosedLoopMimo",
    "assemble_closed_loop",
]


@dataclass(frozen=True)
class CorrelationWindow:
    """Samples ``[start, stop)`` used by the correlator and how they were chosen."""

    start: int
    stop: int
    n_periods: int
    periods_available: float  # periods in the segment after settling (may be non-integer)
    trimmed_s: float  # time dropped at the end to make whole periods
    note: str = ""

    @property
    def n_samples(self) -> int:
        return self.stop - self.start


def whole_period_window(
    n_samples: int,
    fs: float,
    f0: float,
    *,
    settle_s: float = 0.0,
    integration_s: float | None = None,
    start_index: int = 0,
    mode: str = "trim",
    rtol: float = 1e-2,
) -> CorrelationWindow:
    """Choose the correlation window: whole periods of ``f0`` after the settling time.

    Parameters
    ----------
    n_samples : int
        Samples available from ``start_index`` (the excitation segment).
    fs : float
        Sample rate, Hz.
    f0 : float
        Excitation frequency, Hz (sign ignored).
    settle_s : float
        Settling time skipped at the start (the thesis excites 5 s before collecting).
    integration_s : float, optional
        Requested integration time (the thesis uses 10 s); default: all that is available.
    start_index : int
        First sample of the excitation segment in the record.
    mode : {"trim", "strict"}
        ``"trim"`` drops the incomplete last period (reported in ``note``); ``"strict"`` raises if the
        integration time does not hold a whole number of periods within ``rtol`` of a period.
    rtol : float
        Fraction of a period within which the segment counts as whole periods (1 % of a period changes the
        amplitude by < 0.1 %); the window never exceeds the samples available.

    Returns
    -------
    CorrelationWindow

    Raises
    ------
    ProcessingError
        Empty segment, fewer than one period, or (strict) a non-integer number of periods.
    """
    if mode not in ("trim", "strict"):
        raise ProcessingError(f"Invalid value for 'mode'. Allowed values are 'trim', 'strict', but got {mode!r}")
    f0 = abs(float(f0))
    if not f0 > 0:
        raise ProcessingError(f"excitation frequency must be non-zero, got {f0}")
    settle = int(np.ceil(settle_s * fs - 1e-9))
    avail = n_samples - settle
    if avail <= 0:
        raise ProcessingError(
            f"empty excitation segment: {n_samples} samples ({n_samples / fs:.3g} s) but the settling time "
            f"is {settle_s:g} s"
        )
    t_avail = avail / fs
    if integration_s is not None:
        if integration_s > t_avail + 0.5 / fs:
            raise ProcessingError(
                f"integration time {integration_s:g} s requested but only {t_avail:.4g} s follow the settling time"
            )
        t_avail = integration_s
    periods = t_avail * f0
    k = int(np.floor(periods + rtol))
    if k < 1:
        raise ProcessingError(
            f"excitation segment of {t_avail:.4g} s holds {periods:.3g} periods of {f0:g} Hz; need >= 1"
        )
    frac = periods - k
    note = ""
    if abs(frac) > rtol:
        msg = f"integration time {t_avail:.6g} s holds {periods:.4f} periods of {f0:g} Hz, not a whole number"
        if mode == "strict":
            raise ProcessingError(msg + " (mode='strict'); expected an integer number of periods")
        note = msg + f"; trimmed to {k} periods"
    if abs(frac) <= rtol:
        k = int(round(periods))
    n_win = min(int(round(k * fs / f0)), int(round(t_avail * fs)))
    start = start_index + settle
    return CorrelationWindow(start, start + n_win, k, periods, (t_avail - n_win / fs), note)


def encoder_describing_function(amplitude, step):
    """Fundamental gain of a rounding quantizer ``step * round(x / step)`` for ``x = A cos(w t)``.

    ``N(A) = (4 q / (pi A)) sum_{k=1}^{M} sqrt(1 - ((k - 1/2) q / A)^2)``, ``M = floor(A / q + 1/2)``
    (the describing function of a mid-tread quantizer; it oscillates about 1 with the position of A between
    steps: +0.151 % at A = 2 deg, -0.145 % at 2.05 deg for q = 360/4096 deg).

    Parameters
    ----------
    amplitude : array, shape (n,), same unit as ``step`` (deg)
    step : float — quantization step (deg)

    Returns
    -------
    array, shape (n,) — 0 where the amplitude is below half a step (the output does not move).
    """
    A = np.atleast_1d(np.asarray(amplitude, float))
    q = float(step)
    M = np.floor(A / q + 0.5).astype(int)
    kmax = int(M.max()) if M.size and np.isfinite(A).all() else 0
    if kmax < 1:
        return np.zeros_like(A)
    k = np.arange(1, kmax + 1)[None, :]
    arg = 1.0 - ((k - 0.5) * q / np.where(A > 0, A, 1.0)[:, None]) ** 2
    terms = np.where(k <= M[:, None], np.sqrt(np.clip(arg, 0.0, None)), 0.0)
    return np.where(M >= 1, 4 * q / (np.pi * np.where(A > 0, A, 1.0)) * terms.sum(axis=1), 0.0)


def correlate(x: np.ndarray, fs: float, f0: float, window: CorrelationWindow, *, axis: int = -1) -> np.ndarray:
    """Complex correlation ``X(f0) = (1/N) sum_j x_j exp(-i 2 pi f0 t_j)`` over the window (Eqs. C.9-C.10).

    ``t_j = j / fs`` from the start of the record, so phases of different signals are comparable. For a real
    ``A cos(2 pi f0 t + p)`` the result is ``(A/2) e^{ip}`` (``p_r = Re X``, ``p_i = -Im X`` in the
    thesis's notation); for a complex ``A exp(+i 2 pi f0 t)`` it is ``A``.

    Parameters
    ----------
    x : array, time along ``axis``
    fs : float
        Sample rate, Hz.
    f0 : float
        Signed frequency, Hz.
    window : CorrelationWindow
        Samples ``[start, stop)`` correlated (:func:`whole_period_window`).
    axis : int
        Time axis of ``x``.

    Returns
    -------
    X : complex array, shape of ``x`` without ``axis``
    """
    x = np.moveaxis(np.asarray(x), axis, -1)[..., window.start : window.stop]
    if not np.all(np.isfinite(x)):
        raise ProcessingError(
            f"non-finite samples inside the correlation window [{window.start}, {window.stop}); "
            "a NaN burst in an excitation segment makes that transfer-function point wrong"
        )
    t = np.arange(window.start, window.stop) / fs
    return x @ np.exp(-2j * np.pi * f0 * t) / window.n_samples


@dataclass
class RunCorrelation:
    """Correlator output of one excitation run.

    Attributes
    ----------
    f0_hz, f_rotor_hz : float
        Excitation and measured rotor frequencies.
    u_plus, u_minus : complex arrays, shape (n_in,)
        Input harmonics correlated at +f0 and -f0 (complex harmonic layout, harmonic 0 real signal).
    y_plus, y_minus : complex arrays, shape (n_out,)
    noise_plus, noise_minus : arrays, shape (n_out,)
        Two-sided noise PSD of each output at +f0 / -f0, per Hz (residual after removing the lines).
    r_plus, r_minus : complex or None
        Correlation of the logged reference, when present.
    window : CorrelationWindow
    """

    run_id: str
    f0_hz: float
    f_rotor_hz: float
    u_plus: np.ndarray
    u_minus: np.ndarray
    y_plus: np.ndarray
    y_minus: np.ndarray
    noise_plus: np.ndarray
    noise_minus: np.ndarray
    window: CorrelationWindow
    fs: float
    r_plus: complex | None = None
    r_minus: complex | None = None
    meta: dict = field(default_factory=dict)
    timing_std_s: float = 0.0  # input/output clock uncertainty (1 sigma), s: a phase error 2 pi f0 sigma
    # relative variance of the point from gain errors common to the whole record: the King's-law slope of
    # the calibration (output side) and the residual of the encoder quantizer's describing-function
    # correction (input side); adds |y|^2 gain_var_rel to the Eq. C.13 variance
    gain_var_rel: float = 0.0
    # closed-loop (MIMO) extras: augmented reference correlations at +-f0 (all harmonics of the logged
    # reference) and the cross-spectral matrices (per Hz) of the line-removed residuals of [y, z_aug] at +-f0
    r_aug_plus: np.ndarray | None = None
    r_aug_minus: np.ndarray | None = None
    csd_plus: np.ndarray | None = None
    csd_minus: np.ndarray | None = None
    csd_n_segments: int = 0

    @property
    def integration_s(self) -> float:
        return self.window.n_samples / self.fs

    @property
    def frequency(self) -> float:
        """|f0| in rotor frequencies."""
        return abs(self.f0_hz) / self.f_rotor_hz


# shape: twelve parameters - one run's signals (u, y and the logged references), its clocks (sample rate, excitation
# and rotor frequency) and the App. C.2 integration window; one production caller (pipeline), a record would only rename them.
def correlate_run(
    run_id: str,
    u: np.ndarray,
    y: np.ndarray,
    fs: float,
    f0_hz: float,
    f_rotor_hz: float,
    *,
    settle_s: float = 0.0,
    integration_s: float | None = None,
    mode: str = "trim",
    reference: np.ndarray | None = None,
    noise_nperseg: int | None = None,
    reference_all: np.ndarray | None = None,
) -> RunCorrelation:
    """Sine-correlate one run's input and output harmonics at ``+-f0`` and estimate the output noise PSD.

    Parameters
    ----------
    run_id : str
        Run named in the warnings and stored in the result.
    u : complex array, shape (n_in, n_samples)
        Input complex harmonics (AGV deflection harmonics 0..3, radians or degrees — consistent units).
    y : complex array, shape (n_out, n_samples)
        Output complex harmonics (flow-coefficient harmonics 0..3, at the compressor face).
    fs : float
        Sample rate of ``u`` and ``y`` (common clock), Hz.
    f0_hz : float
        Excitation frequency, Hz (positive).
    f_rotor_hz : float
        Measured rotor frequency, Hz (the result's ``frequency`` is ``f0_hz / f_rotor_hz``).
    settle_s, integration_s, mode
        The correlation window (:func:`whole_period_window`): settling time (s), integration time (s, None: all
        available), ``"trim"`` or ``"strict"``.
    reference : array, shape (n_samples,), optional
        Logged reference signal r (closed loop); correlated for the record.
    reference_all : complex array, shape (n_in, n_samples), optional
        All complex harmonics of the logged reference (closed loop): stored as augmented correlations
        ``r_aug_plus/minus`` for the MIMO estimate (:func:`closed_loop_mimo`), together with the residual
        cross-spectral matrices ``csd_plus/minus`` of ``[y, z_aug]`` at ``+-f0``.
    noise_nperseg : int, optional
        Welch segment length of the residual's noise PSD, samples (default: about an eighth of the window, a
        power of 2, at least 64).

    Returns
    -------
    RunCorrelation
    """
    u = np.atleast_2d(np.asarray(u))
    y = np.atleast_2d(np.asarray(y))
    if u.shape[-1] != y.shape[-1]:
        raise ProcessingError(f"input has {u.shape[-1]} samples but output has {y.shape[-1]}; expected equal")
    win = whole_period_window(y.shape[-1], fs, f0_hz, settle_s=settle_s, integration_s=integration_s, mode=mode)
    if win.note:
        log.warning("%s: %s", run_id, win.note)
    up, um = correlate(u, fs, +f0_hz, win), correlate(u, fs, -f0_hz, win)
    yp, ym = correlate(y, fs, +f0_hz, win), correlate(y, fs, -f0_hz, win)
    t = np.arange(win.start, win.stop) / fs
    seg = y[:, win.start : win.stop]
    resid = seg - yp[:, None] * np.exp(2j * np.pi * f0_hz * t) - ym[:, None] * np.exp(-2j * np.pi * f0_hz * t)
    nps = noise_nperseg or int(min(win.n_samples, max(64, 2 ** int(np.log2(max(win.n_samples // 8, 64))))))
    spec = welch_two_sided(resid, fs, nperseg=nps)
    # the residual lacks the noise's own share of the two lines: divide the notch out (line_removal_fraction)
    kept = np.ones(spec.frequency.shape)
    near = np.abs(np.abs(spec.frequency) - f0_hz) <= 1.5 * fs / nps  # the bins np.interp reads at +-f0
    kept[near] -= line_removal_fraction(spec.frequency[near], f0_hz, fs, nps, win.n_samples)
    noise_p, noise_m = (
        np.array([np.interp(f, spec.frequency, row) for row in spec.psd]) / np.interp(f, spec.frequency, kept)
        for f in (+f0_hz, -f0_hz)
    )
    rp = rm = None
    if reference is not None:
        rp, rm = (complex(correlate(np.asarray(reference), fs, s * f0_hz, win)) for s in (1, -1))
    rc = RunCorrelation(run_id, float(f0_hz), float(f_rotor_hz), up, um, yp, ym, noise_p, noise_m, win, fs, rp, rm)
    if reference_all is not None and u.shape[0] >= 2:
        ra = np.atleast_2d(np.asarray(reference_all))
        rap, ram = correlate(ra, fs, +f0_hz, win), correlate(ra, fs, -f0_hz, win)
        rc.r_aug_plus, rc.r_aug_minus = augmented_inputs(rap, ram), augmented_inputs(ram, rap)
        z = np.concatenate([u, np.conj(u[1:])])[:, win.start : win.stop]
        zp, zm = augmented_inputs(up, um), augmented_inputs(um, up)
        zres = z - zp[:, None] * np.exp(2j * np.pi * f0_hz * t) - zm[:, None] * np.exp(-2j * np.pi * f0_hz * t)
        s_all = np.concatenate([resid, zres])
        notch = line_removal_fraction(np.array([f0_hz, -f0_hz]), f0_hz, fs, nps, win.n_samples)
        rc.csd_plus, rc.csd_minus, rc.csd_n_segments = (
            *(cross_spectral_matrix(s_all, fs, sg * f0_hz, nps) / (1.0 - d) for sg, d in zip((1, -1), notch)),
            segment_count(s_all.shape[-1], nps),
        )
    return rc


def line_removal_fraction(frequency, f0: float, fs: float, nperseg: int, n_window: int) -> np.ndarray:
    """Expected fraction of a Welch noise PSD that removing the excitation lines takes out of the residual.

    The residual ``r = y - Y_+ e^{+i w0 t} - Y_- e^{-i w0 t}`` of :func:`correlate_run` has the two lines fitted over
    the whole window of ``N = n_window`` samples, and with them the noise's own component along each line (the very
    error of ``Y_+-``). For noise that is white near ``+-f0`` (PSD ``S``, ``E|n_t|^2`` per sample), a Hann-windowed
    segment ``w`` of the residual has the expected periodogram ``S (1 - rho(f))`` at ``f``, with

    ``rho(f) = (|W(f0 - f)|^2 + |W(-f0 - f)|^2) / (N sum w^2)``,  ``W(d) = sum_k w_k exp(i 2 pi d k / fs)``:

    a notch of about ``nperseg / (1.5 N)`` at ``+-f0`` (1.5: the Hann window's noise bandwidth in bins), e.g. 6.8 %
    for segments of 512 of 5,000 samples. Dividing the estimate by ``1 - rho`` makes the Eq. C.13 variance
    ``PSD / T`` unbiased for such noise; the cross-spectral matrices of the same residuals take the same factor.

    Parameters
    ----------
    frequency : array_like, shape (n_freq,)
        Signed frequencies at which the PSD is read, Hz.
    f0 : float
        Excitation frequency, Hz.
    fs : float
        Sample rate, Hz.
    nperseg : int
        Welch segment length, samples (periodic Hann window, as :func:`~analysis.processing.spectra.segment_spectra`).
    n_window : int
        Samples of the correlation window over which the lines were fitted.

    Returns
    -------
    ndarray, shape (n_freq,)
        ``rho`` at each frequency, dimensionless, in [0, 1).
    """
    f = np.atleast_1d(np.asarray(frequency, float))
    # W(line - f) is the windowed DFT of a constant segment at f - line: the stage's one segmentation and window
    ones = np.ones(nperseg)
    W = [segment_spectra(ones, fs, nperseg, detrend=False, frequencies=f - line) for line in (f0, -f0)]
    return sum(np.abs(w.X[0]) ** 2 for w in W) * fs / (n_window * W[0].norm)  # norm = fs sum w^2


def cross_spectral_matrix(x: np.ndarray, fs: float, f0: float, nperseg: int) -> np.ndarray:
    """Two-sided Welch cross-spectral matrix ``S_ij = E[X_i X_j^*]`` per Hz at exactly the signed ``f0``.

    :func:`analysis.processing.spectra.segment_spectra` (Hann window, half overlap, segment means removed;
    the normalisation of :func:`~analysis.processing.spectra.welch_two_sided`, whose PSD is the diagonal).

    Parameters
    ----------
    x : complex array, shape (n_ch, n_samples)
    fs : float
        Sample rate, Hz.
    f0 : float
        Signed frequency, Hz.
    nperseg : int

    Returns
    -------
    S : complex array, shape (n_ch, n_ch), Hermitian
    """
    return segment_spectra(np.atleast_2d(np.asarray(x)), fs, nperseg, frequencies=[f0]).matrix()[..., 0]


def augmented_inputs(u_at: np.ndarray, u_at_opposite: np.ndarray) -> np.ndarray:
    """Augmented complex input ``[u_0, u_1..u_N, conj(u_1(-w))..conj(u_N(-w))]`` at one signed frequency.

    Harmonic 0 is a real signal, so its conjugate channel is itself and appears once.

    Parameters
    ----------
    u_at : complex array, shape (n_in,) — correlations at the frequency w
    u_at_opposite : complex array, shape (n_in,) — correlations at -w

    Returns
    -------
    z : complex array, shape (2 n_in - 1,)
    """
    return np.concatenate([u_at, np.conj(u_at_opposite[1:])])


def augmented_channel_name(j: int, sign: int, n_in: int = 4) -> str:
    """Readable name of channel ``j`` of :func:`augmented_inputs` at a frequency of sign ``sign`` (+1 or -1).

    Channel 0 is AGV harmonic 0; channel ``q`` (1..n_in-1) is harmonic q at the signed frequency, a co-rotating
    wave for a positive frequency (Eq. 3.75); channel ``n_in - 1 + q`` is its conjugate, the opposite wave.

    Parameters
    ----------
    j : int
        Channel, 0..2 n_in - 2.
    sign : int
        Sign of the frequency (+1 or -1).
    n_in : int
        Input harmonics 0..n_in-1.

    Returns
    -------
    str
        E.g. ``"AGV harmonic 2 counter-rotating"``.
    """
    if j == 0:
        return "AGV harmonic 0"
    q, opposite = (j, False) if j < n_in else (j - n_in + 1, True)
    co = (sign > 0) != opposite
    return f"AGV harmonic {q} {'co' if co else 'counter'}-rotating"


def _frequency_groups(runs: list[RunCorrelation], freq_rtol: float) -> list[list[RunCorrelation]]:
    """Runs sorted by ``|f0|`` (rotor frequencies), grouped while within ``freq_rtol`` of the group's first."""
    groups: list[list[RunCorrelation]] = []
    for r in sorted(runs, key=lambda r: r.frequency):
        if groups and abs(r.frequency - groups[-1][0].frequency) <= freq_rtol * groups[-1][0].frequency:
            groups[-1].append(r)
        else:
            groups.append([r])
    return groups


def _output_variance(grp: list[RunCorrelation], sign: int) -> np.ndarray:
    """Variance of each run's output correlations at one sign, shape (n_out, n_runs).

    Eq. C.13 noise ``PSD_n / T``, plus the clock (timing) uncertainty — a phase error ``2 pi f0 sigma_t`` on the
    whole output correlation — plus the gain errors common to the record (calibration slope, quantizer-correction
    residual).
    """
    var = np.stack([(r.noise_plus if sign > 0 else r.noise_minus) / r.integration_s for r in grp], axis=1)
    var = var + np.stack(
        [np.abs(r.y_plus if sign > 0 else r.y_minus) ** 2 * (2 * np.pi * r.f0_hz * r.timing_std_s) ** 2 for r in grp],
        axis=1,
    )
    return var + np.stack([np.abs(r.y_plus if sign > 0 else r.y_minus) ** 2 * r.gain_var_rel for r in grp], axis=1)


def _solve_signed_point(
    grp: list[RunCorrelation], sign: int, fmag: float, n_in: int, min_ratio: float, max_cond: float, flags: list
) -> tuple[np.ndarray, np.ndarray, list]:
    """Least-squares ``G_aug`` of one frequency group at one sign (see :func:`assemble_frequency_response`).

    Returns
    -------
    g : complex array, shape (n_out, 2 n_in - 1)
        Responses to the augmented input channels (NaN for a channel left out).
    s : array, shape (n_out, 2 n_in - 1)
        Their standard deviations.
    unsolved : list of int
        Excited channels beyond the group's number of independent runs (coupling not separable).
    Appends a flag to ``flags`` for unsolved and for rank-deficient (dropped) channels.
    """
    n_aug = 2 * n_in - 1
    Z = np.stack(
        [augmented_inputs(*((r.u_plus, r.u_minus) if sign > 0 else (r.u_minus, r.u_plus)))[:n_aug] for r in grp],
        axis=1,
    )  # (n_aug, n_runs)
    Y = np.stack([(r.y_plus if sign > 0 else r.y_minus) for r in grp], axis=1)  # (n_out, n_runs)
    var = _output_variance(grp, sign)  # (n_out, n_runs)
    strength = np.max(np.abs(Z), axis=1)
    chans = list(np.flatnonzero(strength >= min_ratio * strength.max()))
    chans.sort(key=lambda j: -strength[j])
    unsolved = chans[len(grp) :]
    chans = chans[: len(grp)]
    if unsolved:
        said = ", ".join(
            f"{augmented_channel_name(j, sign, n_in)} ({100 * strength[j] / strength.max():.0f} %)" for j in unsolved
        )
        flags.append(
            f"{sign * fmag:+.4g} omega_r: inputs not excited independently: {said} of the excited input; "
            f"only {len(grp)} independent excitation(s): coupling not separable, points biased"
        )
    while chans:
        sv = np.linalg.svd(Z[chans], compute_uv=False)
        if sv[-1] > 0 and sv[0] / sv[-1] <= max_cond:
            break
        flags.append(
            f"{sign * fmag:+.4g} omega_r: input {augmented_channel_name(chans[-1], sign, n_in)} dropped "
            "(rank-deficient excitation)"
        )
        chans = chans[:-1]
    n_out = Y.shape[0]
    g = np.full((n_out, n_aug), np.nan + 0j)
    s = np.full((n_out, n_aug), np.nan)
    if chans:
        W = np.linalg.pinv(Z[chans])  # (n_runs, n_ch)
        g[:, chans] = Y @ W
        s[:, chans] = np.sqrt(var @ (np.abs(W) ** 2))
    return g, s, unsolved


def assemble_frequency_response(
    runs: list[RunCorrelation],
    *,
    n_in: int = 4,
    freq_rtol: float = 2e-3,
    min_ratio: float = 0.05,
    max_cond: float = 1e3,
    metadata: dict | None = None,
) -> FRD:
    """Assemble ``G(i w)`` (harmonics 0..n_in-1) from excitation runs by least squares per signed frequency.

    Runs whose ``|f0|`` agree within ``freq_rtol`` (relative, in rotor frequencies) form a group. At each sign
    the outputs are ``Y = G_aug Z`` with ``Z`` the augmented inputs (:func:`augmented_inputs`) of the group's
    runs, shape (2 n_in - 1, n_runs). Channels whose largest |z| is below ``min_ratio`` of the group's
    largest are treated as not excited and left out (their contribution goes into the noise). The solve
    uses the pseudo-inverse; if it is rank-deficient (condition number above ``max_cond``) the weakest channels
    are dropped and the point is flagged. Standard deviations propagate each run's Eq. C.13 noise
    ``PSD_n / T`` through the pseudo-inverse.

    Parameters
    ----------
    runs : list of RunCorrelation
        The forced runs of one operating point (:func:`correlate_run`).
    n_in : int
        Input harmonics 0..n_in-1 (AGV deflection harmonics).
    freq_rtol : float
        Relative tolerance of ``|f0|`` (rotor frequencies) within which runs form one frequency group.
    min_ratio : float
        Channels below this fraction of the group's strongest input are treated as not excited.
    max_cond : float
        Largest condition number of the excitation matrix before the weakest channel is dropped.
    metadata : dict, optional
        FRD metadata; ``run_ids``, ``std_definition``, ``frequency_unit``, ``harmonics`` are added if absent.

    Returns
    -------
    analysis.rigdata.frd.FRD
        ``response[p, q, k]`` for input harmonic q; the conjugate channels in ``conjugate``.
    """
    if not runs:
        raise ProcessingError("no excitation runs to assemble a frequency response from")
    n_out = runs[0].y_plus.size
    freqs, resp, stds, conj, flags, seps, conj_stds = [], [], [], [], [], [], []
    for grp in _frequency_groups(runs, freq_rtol):
        fmag = float(np.mean([r.frequency for r in grp]))
        for sign in (-1, +1):
            g, s, unsolved = _solve_signed_point(grp, sign, fmag, n_in, min_ratio, max_cond, flags)
            freqs.append(sign * fmag)
            seps.append(np.full((n_out, n_in), not unsolved) & np.isfinite(g[:, :n_in]))
            resp.append(g[:, :n_in])
            stds.append(s[:, :n_in])
            cj = np.full((n_out, n_in), np.nan + 0j)
            cj[:, 1:] = g[:, n_in:]
            conj.append(cj)
            cs = np.full((n_out, n_in), np.nan)
            cs[:, 1:] = s[:, n_in:]
            conj_stds.append(cs)
    order_f = np.argsort(freqs, kind="stable")
    freq = np.asarray(freqs)[order_f]
    response = np.stack(resp, axis=-1)[..., order_f]
    std = np.stack(stds, axis=-1)[..., order_f]
    conjugate = np.stack(conj, axis=-1)[..., order_f]
    conjugate_std = np.stack(conj_stds, axis=-1)[..., order_f]
    separable = np.stack(seps, axis=-1)[..., order_f]
    md = dict(metadata or {})
    md.setdefault("run_ids", [r.run_id for r in runs])
    md.setdefault("std_definition", "complex total standard deviation sqrt(E|G_hat - G|^2), thesis Eq. C.13")
    md.setdefault("frequency_unit", "rotor frequencies (signed; + = co-rotating)")
    md.setdefault("harmonics", list(range(n_out)))
    return FRD(
        freq, response, std, md, conjugate=conjugate, conjugate_std=conjugate_std, separable=separable, flags=flags
    )


def _spectra(x: np.ndarray, fs: float, nperseg: int):
    """Segment spectra of a complex record (no detrending: a constant offset is part of the signal here)."""
    return segment_spectra(np.asarray(x, complex), fs, nperseg, detrend=False)


def frf_direct(u: np.ndarray, y: np.ndarray, fs: float, nperseg: int = 512) -> tuple[np.ndarray, np.ndarray]:
    """Direct spectral estimate ``H1 = S_uy / S_uu`` (biased under feedback).

    Parameters
    ----------
    u, y : array, shape (n_samples,)
        Input and output records (complex harmonics).
    fs : float
        Sample rate, Hz.
    nperseg : int
        Welch segment length (:func:`analysis.processing.spectra.segment_spectra`, half overlap).

    Returns
    -------
    frequency : ndarray, shape (nperseg,)
        Hz, increasing.
    H : ndarray, shape (nperseg,), complex
    """
    U, Y = _spectra(u, fs, nperseg), _spectra(y, fs, nperseg)
    return U.frequency, U.cross(Y) / U.cross()


def frf_indirect(
    r: np.ndarray, u: np.ndarray, y: np.ndarray, fs: float, nperseg: int = 512
) -> tuple[np.ndarray, np.ndarray]:
    """Indirect (closed-loop) estimate ``G = G2 / G1 = S_ry / S_ru`` with the external reference r (Eq. C.26).

    Parameters
    ----------
    r : array, shape (n_samples,)
        The logged reference (closed loop).
    u, y : array, shape (n_samples,)
        Input and output records (complex harmonics).
    fs : float
        Sample rate, Hz.
    nperseg : int
        Welch segment length (half overlap).

    Returns
    -------
    frequency : ndarray, shape (nperseg,)
        Hz, increasing.
    G : ndarray, shape (nperseg,), complex
        ``S_ry / S_ru``.
    """
    R, U, Y = _spectra(r, fs, nperseg), _spectra(u, fs, nperseg), _spectra(y, fs, nperseg)
    return R.frequency, R.cross(Y) / R.cross(U)


def fir_filter_response(w_ratio: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Transfer functions of the correlator viewed as FIR filters (App. C.2, Fig. C.4).

    Impulse responses ``h_r = cos(w0 t)/(k t0)``, ``h_i = -sin(w0 t)/(k t0)`` on ``0 <= t <= k t0``.

    Parameters
    ----------
    w_ratio : array
        ``w / w0``.
    k : int
        Number of integration periods.

    Returns
    -------
    h_r, h_i : complex arrays, shape of ``w_ratio``
        Multiply the magnitudes by two to compensate for the 1/2 of Eq. C.11, as Fig. C.4 does. The first
        side-lobe zeros are at ``w / w0 = 1 +- 1/k`` (bandwidth ``2/k``).
    """
    x = np.asarray(w_ratio, float)
    a = np.pi * k * x
    den = 1.0 - x**2
    near = np.abs(den) < 1e-9
    den_safe = np.where(near, 1.0, den)
    phase = np.exp(-1j * a)
    hr = np.where(near, 0.5 + 0j, (-1.0 / (np.pi * k)) * x * np.sin(a) / den_safe * phase)
    hi = np.where(near, 0.5j * np.sign(x), (-1j / (np.pi * k)) * np.sin(a) / den_safe * phase)
    return hr, hi


# ------------------------------------------------------------------------------------------ closed loop, MIMO
def mimo_indirect(G1: np.ndarray, G2: np.ndarray, *, max_cond: float = 1e6) -> np.ndarray:
    """Indirect closed-loop estimate ``G = G2 G1^-1`` (thesis Eqs. C.21-C.27), least squares if over-determined.

    Parameters
    ----------
    G1 : complex array, shape (n_in, n_ref)
        Inputs per reference, ``u / r`` (one column per independent reference channel or experiment).
    G2 : complex array, shape (n_out, n_ref)
        Outputs per reference, ``y / r``.
    max_cond : float
        Largest condition number of ``G1`` accepted.

    Returns
    -------
    G : complex array, shape (n_out, n_in)
        The solution of ``G G1 = G2`` (exact for ``n_ref = n_in``, least squares for ``n_ref > n_in``).

    Raises
    ------
    ValueError
        Fewer references than inputs, or a rank-deficient / ill-conditioned ``G1`` (the references do not
        excite every input channel independently: the plant is not identifiable from this set).
    """
    G1, G2 = np.atleast_2d(np.asarray(G1, complex)), np.atleast_2d(np.asarray(G2, complex))
    n_in, n_ref = G1.shape
    if G2.shape[1] != n_ref:
        raise ValueError(f"G1 has {n_ref} reference columns but G2 has {G2.shape[1]}; expected equal")
    if n_ref < n_in:
        raise ValueError(
            f"rank-deficient reference set: {n_ref} independent reference(s) for {n_in} input channels; "
            f"need at least {n_in} (one experiment per input channel, Eq. C.24)"
        )
    sv = np.linalg.svd(G1, compute_uv=False)
    if not (sv[-1] > 0 and sv[0] / sv[-1] <= max_cond):
        cond = sv[0] / sv[-1] if sv[-1] > 0 else np.inf
        raise ValueError(
            f"rank-deficient reference set: G1 = u/r ({n_in}x{n_ref}) has condition number {cond:.3g} "
            f"(limit {max_cond:g}); the references do not excite all {n_in} input channels independently"
        )
    # G G1 = G2  <=>  G1^H G^H = G2^H  (least squares over the references)
    return np.linalg.lstsq(G1.conj().T, G2.conj().T, rcond=None)[0].conj().T


@dataclass
class ClosedLoopMimo:
    """MIMO indirect and direct estimates of one reference set at one signed frequency.

    ``G`` / ``G_std``: indirect ``G2 G1^-1`` in the augmented layout (n_out, 2 n_in - 1) and its first-order
    standard deviation; ``G_direct`` / ``G_direct_std``: direct H1 ``S_yz S_zz^-1`` from the loop-driven
    (line-removed) residuals of the same runs; ``G1``/``G2`` the matrices over the reference channels.
    """

    frequency: float
    G: np.ndarray
    G_std: np.ndarray
    G_direct: np.ndarray
    G_direct_std: np.ndarray
    G1: np.ndarray
    G2: np.ndarray
    run_ids: list
    cond_G1: float


def closed_loop_mimo(runs: list[RunCorrelation], sign: int, *, max_cond: float = 1e6) -> ClosedLoopMimo:
    """Full-matrix closed-loop estimate at ``sign * |f0|`` from a reference set (runs sharing ``|f0|``).

    Every run carries its logged reference correlations (``r_aug``: the reference is known exactly) and the
    measured inputs ``z`` (augmented layout) and outputs ``y``. Over the runs (columns), ``Z = G1 R`` and
    ``Y = G2 R`` give ``G1 = Z R^+`` and ``G2 = Y R^+`` over the reference channels, and
    ``G = G2 G1^-1`` (:func:`mimo_indirect`; with as many runs as channels, ``G = Y Z^-1``).

    STD (first order, Eq. C.13 per run): the error is ``E R^+ G1^-1`` with ``E = Y - G Z`` the correlation of
    the residual ``e = y - G z`` — the part of the output the plant does not explain (the loop feeds noise back
    into ``z``, so the output-noise PSD alone would be wrong). Each run's ``PSD_e(f0) = [I, -G] S [I, -G]^H``
    from its residual cross-spectral matrix ``S`` at ``f0``, divided by the integration time, plus the clock
    term ``|y|^2 (2 pi f0 sigma_t)^2``; runs are independent.

    Direct estimate (biased under feedback, App. C.2): ``H1 = S_yz S_zz^-1`` with the residual cross-spectra
    averaged over the runs, std ``sqrt(S_ee,pp [S_zz^-1]_qq / n_seg)``.

    Parameters
    ----------
    runs : list of RunCorrelation
        A reference set: runs sharing ``|f0|``, each with ``r_aug_plus/minus`` and ``csd_plus/minus``.
    sign : int
        Sign of the frequency (+1 co-rotating, -1 counter-rotating).
    max_cond : float
        Largest condition number of ``G1`` accepted.

    Returns
    -------
    ClosedLoopMimo
        Indirect and direct estimates with their standard deviations at ``sign * |f0|``.

    Raises
    ------
    ValueError
        A run without reference/cross-spectra, or a rank-deficient reference set.
    """
    if not runs:
        raise ValueError("empty reference set")
    for r in runs:
        if r.r_aug_plus is None or r.csd_plus is None:
            raise ValueError(f"{r.run_id}: no logged reference (closed-loop reference set expected)")

    def pick(r, a, b):  # the run's a for a positive, b for a negative reference set
        return getattr(r, a if sign > 0 else b)

    Z = np.stack([augmented_inputs(pick(r, "u_plus", "u_minus"), pick(r, "u_minus", "u_plus")) for r in runs], axis=1)
    Y = np.stack([pick(r, "y_plus", "y_minus") for r in runs], axis=1)
    R = np.stack([pick(r, "r_aug_plus", "r_aug_minus") for r in runs], axis=1)
    n_out, n_aug = Y.shape[0], Z.shape[0]
    # reference channels actually used (a run's reference excites one channel; the rest is round-off)
    strength = np.max(np.abs(R), axis=1)
    ref_ch = np.flatnonzero(strength > 1e-3 * strength.max())
    Rs = R[ref_ch]
    if ref_ch.size < n_aug or np.linalg.matrix_rank(Rs, tol=1e-6 * np.abs(Rs).max()) < ref_ch.size:
        raise ValueError(
            f"rank-deficient reference set at {sign:+d}|f0|: {ref_ch.size} independent reference channel(s) "
            f"over {len(runs)} run(s) for {n_aug} input channels (runs {[r.run_id for r in runs]})"
        )
    Rp = np.linalg.pinv(Rs)  # (n_runs, n_ref)
    G1, G2 = Z @ Rp, Y @ Rp
    G = mimo_indirect(G1, G2, max_cond=max_cond)
    M = Rp @ np.linalg.pinv(G1)  # (n_runs, n_aug): G_hat - G = E M
    var_e = np.zeros((n_out, len(runs)))
    Sm = np.zeros_like(runs[0].csd_plus)
    P = np.hstack([np.eye(n_out), -G])
    for j, r in enumerate(runs):
        S = pick(r, "csd_plus", "csd_minus")
        Sm = Sm + S / len(runs)
        var_e[:, j] = np.real(np.diag(P @ S @ P.conj().T)) / r.integration_s
        var_e[:, j] += np.abs(Y[:, j]) ** 2 * ((2 * np.pi * r.f0_hz * r.timing_std_s) ** 2 + r.gain_var_rel)
    G_std = np.sqrt(var_e @ (np.abs(M) ** 2))
    Syz, Szz = Sm[:n_out, n_out:], Sm[n_out:, n_out:]
    Szz_inv = np.linalg.pinv(Szz, rcond=1e-10, hermitian=True)
    Gd = Syz @ Szz_inv
    Pd = np.hstack([np.eye(n_out), -Gd])
    See = np.real(np.diag(Pd @ Sm @ Pd.conj().T))
    n_seg = sum(r.csd_n_segments for r in runs)
    Gd_std = np.sqrt(np.maximum(See, 0)[:, None] * np.real(np.diag(Szz_inv))[None, :] / max(n_seg, 1))
    sv = np.linalg.svd(G1, compute_uv=False)
    fmag = float(np.mean([r.frequency for r in runs]))
    return ClosedLoopMimo(sign * fmag, G, G_std, Gd, Gd_std, G1, G2, [r.run_id for r in runs], float(sv[0] / sv[-1]))


def plant_frequency_mask(frequency, metadata: dict) -> np.ndarray:
    """Boolean mask (n_freq,) of the frequencies at which an FRD estimates the open-loop plant G.

    Open-loop sets (``metadata['controller'] == 'none'``): every frequency. Closed-loop sets: only the
    frequencies of complete reference sets (the indirect MIMO estimate G = G2 G1^-1 of Eqs. C.14-C.27,
    ``metadata['reference_sets']``); single-reference points of a closed-loop set contain the loop's other
    inputs (flagged not separable) and are excluded.

    Parameters
    ----------
    frequency : array, shape (n_freq,)
        The FRD's signed frequencies, rotor frequencies.
    metadata : dict
        The FRD's metadata (``controller``, ``reference_sets``).

    Returns
    -------
    bool ndarray, shape (n_freq,)
    """
    frequency = np.asarray(frequency, float)
    if str(metadata.get("controller", "none") or "none") == "none":
        return np.ones(frequency.size, bool)
    ref = np.array([float(r["frequency"]) for r in metadata.get("reference_sets", [])], float)
    if ref.size == 0:
        return np.zeros(frequency.size, bool)
    return np.any(np.abs(frequency[:, None] - ref[None, :]) <= 1e-9 * np.maximum(1.0, np.abs(ref))[None, :], axis=1)


def assemble_closed_loop(
    runs: list[RunCorrelation],
    *,
    n_in: int = 4,
    freq_rtol: float = 2e-3,
    metadata: dict | None = None,
    max_cond: float = 1e6,
) -> FRD:
    """FRD of a closed-loop operating point: full MIMO ``G2 G1^-1`` where a frequency has a complete
    reference set, the single-reference solve of :func:`assemble_frequency_response` (flagged not
    separable) elsewhere.

    The FRD gains ``direct`` / ``direct_std`` (the biased direct H1 estimate, NaN where not computed) and
    ``metadata['reference_sets']``: per signed frequency the runs, ``cond(G1)`` and the estimator.

    Parameters
    ----------
    runs : list of RunCorrelation
        The closed-loop forced runs of one operating point, with their logged references.
    n_in : int
        Input harmonics 0..n_in-1.
    freq_rtol : float
        Relative tolerance of ``|f0|`` grouping runs into reference sets.
    metadata : dict, optional
        FRD metadata (completed as by :func:`assemble_frequency_response`).
    max_cond : float
        Largest condition number of ``G1`` for the MIMO estimate (:func:`closed_loop_mimo`).

    Returns
    -------
    analysis.rigdata.frd.FRD
        ``response`` / ``std`` / ``conjugate``, ``direct`` / ``direct_std``, flags.
    """
    groups = _frequency_groups(runs, freq_rtol)
    n_aug = 2 * n_in - 1
    full, partial, flags = [], [], []
    for grp in groups:
        try:
            full.append([closed_loop_mimo(grp, sg, max_cond=max_cond) for sg in (-1, +1)])
        except ValueError as exc:
            if len(grp) >= n_aug:
                flags.append(f"{grp[0].frequency:.4g} omega_r: {exc}; single-reference solve instead")
            partial += grp
    md = dict(metadata or {})
    md.setdefault("run_ids", [r.run_id for r in runs])
    base = assemble_frequency_response(partial, n_in=n_in, freq_rtol=freq_rtol, metadata=md) if partial else None
    freqs = [e.frequency for pair in full for e in pair]
    resp = [e.G[:, :n_in] for pair in full for e in pair]
    std = [e.G_std[:, :n_in] for pair in full for e in pair]
    conj = [np.hstack([np.full((e.G.shape[0], 1), np.nan + 0j), e.G[:, n_in:]]) for pair in full for e in pair]
    cstd = [np.hstack([np.full((e.G.shape[0], 1), np.nan), e.G_std[:, n_in:]]) for pair in full for e in pair]
    dres = [e.G_direct[:, :n_in] for pair in full for e in pair]
    dstd = [e.G_direct_std[:, :n_in] for pair in full for e in pair]
    sep = [np.ones((e.G.shape[0], n_in), bool) for pair in full for e in pair]
    if base is not None:
        n_out = base.response.shape[0]
        for k in range(base.frequency.size):
            freqs.append(float(base.frequency[k]))
            resp.append(base.response[..., k])
            std.append(base.std[..., k])
            conj.append(base.conjugate[..., k])
            cstd.append(
                base.conjugate_std[..., k] if base.conjugate_std is not None else np.full((n_out, n_in), np.nan)
            )
            dres.append(np.full((n_out, n_in), np.nan + 0j))
            dstd.append(np.full((n_out, n_in), np.nan))
            sep.append(base.separable[..., k])
        flags = base.flags + flags
    order = np.argsort(freqs, kind="stable")
    st = lambda a: np.stack(a, axis=-1)[..., order]  # noqa: E731
    md.setdefault("std_definition", "complex total standard deviation sqrt(E|G_hat - G|^2), thesis Eq. C.13")
    md.setdefault("frequency_unit", "rotor frequencies (signed; + = co-rotating)")
    md.setdefault("harmonics", list(range(len(resp[0]) if resp else n_in)))
    md["reference_sets"] = [
        {
            "frequency": e.frequency,
            "run_ids": e.run_ids,
            "cond_G1": e.cond_G1,
            "estimator": "closed-loop indirect MIMO G = G2 G1^-1 (Eqs. C.14-C.27), augmented inputs "
            "[AGV harmonic 0, AGV harmonics 1..3 at the signed frequency, their conjugates (the opposite "
            "waves)]; std first order from each run's residual y - G z",
            "direct": "H1 = S_yz S_zz^-1 from the loop-driven residuals of the same runs (biased)",
            "G_augmented": [[[z.real, z.imag] for z in row] for row in e.G],
            "G_augmented_std": e.G_std.tolist(),
            "G_direct_augmented": [[[z.real, z.imag] for z in row] for row in e.G_direct],
            "G_direct_augmented_std": e.G_direct_std.tolist(),
        }
        for pair in full
        for e in pair
    ]
    return FRD(
        np.asarray(freqs)[order],
        st(resp),
        st(std),
        md,
        conjugate=st(conj),
        conjugate_std=st(cstd),
        separable=st(sep),
        flags=flags,
        direct=st(dres),
        direct_std=st(dstd),
    )


def plant_points_only(frd: FRD) -> FRD | None:
    """The frequencies of an FRD at which it estimates the open-loop plant (:func:`plant_frequency_mask`).

    Parameters
    ----------
    frd : FRD
        Open- or closed-loop set (response/std shape (n_out, n_in, n_freq)).

    Returns
    -------
    FRD or None
        The same set restricted to those frequencies (metadata and flags copied); None, with a warning, when a
        closed-loop set has no complete reference set.
    """
    mask = plant_frequency_mask(frd.frequency, frd.metadata)
    if not mask.any():
        log.warning(
            "%s: no complete reference set; not shown as an open-loop plant estimate", frd.metadata.get("opset")
        )
        return None

    def sub(a):
        return None if a is None else a[..., mask]

    return FRD(
        frd.frequency[mask],
        frd.response[..., mask],
        frd.std[..., mask],
        dict(frd.metadata),
        conjugate=sub(frd.conjugate),
        conjugate_std=sub(frd.conjugate_std),
        separable=sub(frd.separable),
        flags=list(frd.flags),
    )


def coupling_summary(frd: FRD) -> dict:
    """Off-diagonal against diagonal magnitudes of a measured G (Fig. 5.6, §5.4).

    Parameters
    ----------
    frd : FRD
        Measured G, response and std shape (n_out, n_in, n_freq); NaN where nothing was measured.

    Returns
    -------
    dict
        ``diagonal_max_db`` / ``off_diagonal_max_db``: largest ``20 log10 |g_pq|`` with ``p == q`` / ``p != q``;
        ``off_diagonal_over_diagonal_max_db``: largest ``|g_pq(w)| / |g_qq(w)|`` (same input and frequency, dB);
        ``off_diagonal_median_over_std``: median ``|g_pq| / STD(g_pq)`` (``p != q``; a zero response measured with
        complex Gaussian errors gives ``sqrt(ln 2) = 0.83``); ``off_diagonal_beyond_3std`` / ``off_diagonal_points``:
        how many off-diagonal points exceed three STDs, of how many; ``per_entry_max_db``: (n_out, n_in) list, NaN
        where nothing was measured.
    """
    g = np.asarray(frd.response)
    n = min(g.shape[0], g.shape[1])
    eye = np.eye(g.shape[0], g.shape[1], dtype=bool)[:, :, None] & np.ones(g.shape, bool)
    ok = np.isfinite(g)
    mag = np.where(ok, np.abs(np.where(ok, g, 0)), np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        db = 20 * np.log10(mag)
        diag = np.stack([mag[q, q] for q in range(n)])  # (n, n_freq), |g_qq|
        ratio = mag[:, :n] / diag[None, :, :]
        std = np.asarray(frd.std) if frd.std is not None else np.full(g.shape, np.nan)
        over_std = mag / std
    off = ok & ~eye
    off_ratio = ratio[off[:, :n] & np.isfinite(ratio)]
    off_std = over_std[off & np.isfinite(over_std)]
    per_entry = np.where(ok.any(axis=2), np.nanmax(np.where(ok, db, -np.inf), axis=2), np.nan)
    return {
        "diagonal_max_db": float(np.nanmax(np.where(ok & eye, db, np.nan))) if (ok & eye).any() else float("nan"),
        "off_diagonal_max_db": float(np.nanmax(np.where(off, db, np.nan))) if off.any() else float("nan"),
        "off_diagonal_over_diagonal_max_db": float(20 * np.log10(off_ratio.max())) if off_ratio.size else float("nan"),
        "off_diagonal_median_over_std": float(np.median(off_std)) if off_std.size else float("nan"),
        "off_diagonal_beyond_3std": int(np.sum(off_std > 3)),
        "off_diagonal_points": int(off_std.size),
        "per_entry_max_db": per_entry.tolist(),
    }
