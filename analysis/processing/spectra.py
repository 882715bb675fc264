"""Two-sided spectra of complex harmonics (thesis §4.2.2, §4.3, §5.3; Figs 4.15-4.17, 5.3, 5.4).

Welch's method with a Hann window on complex signals. Frequencies are returned in increasing order
(``fftshift`` applied): positive frequency = wave co-rotating with the rotor (Eq. 3.75 convention),
negative = counter-rotating. Frequencies are expressed in rotor frequencies using the measured shaft
frequency, and the density is per rotor frequency so that ``sum(P) * df = mean(|x|^2)`` holds in those
units (Parseval).

Segments that contain a non-finite sample (a NaN burst flagged at ingest) are dropped from the average
and counted, never zero-filled.

One Welch estimator (:func:`segment_spectra`, the pattern of scipy's ``_spectral_helper``) is behind every
spectral estimate of the processing stage: the PSD (:func:`welch_two_sided`), the cross-spectral matrices of
the correlation residuals and the H1 / indirect estimators (:mod:`analysis.processing.transfer`). Its one
normalisation: segments of ``nperseg`` samples, periodic Hann window ``w``, the segment mean removed if
``detrend``, ``X_k(f) = sum_n w_n x_k[n] exp(-2 pi i f n / fs)``, and

    S_xy(f) = mean_k conj(X_k(f)) Y_k(f) / (fs sum_n w_n^2)        (two-sided, per Hz)

so that ``S_xx`` integrates to the mean square (Parseval) and a white signal of variance ``s^2`` has
``S_xx = s^2 / fs``.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from analysis.processing import ProcessingError

__all__ = [
    "Spectrum",
    "SegmentSpectra",
    "segment_spectra",
    "segment_count",
    "welch_two_sided",
    "value_at",
    "noise_floor",
    "snr",
    "model_psd",
    "psd_difference_db",
    "first_mode_from_psd",
]

log = logging.getLogger(__name__)


@dataclass
class Spectrum:
    """Two-sided power spectral density.

    Attributes
    ----------
    frequency : array, shape (n_freq,)
        Increasing; rotor frequencies if ``f_rotor_hz`` was given, else Hz.
    psd : array, shape (..., n_freq)
        Density in (signal unit)^2 per unit of ``frequency``.
    n_segments : int
        Segments averaged.
    n_dropped : int
        Segments dropped because they contained non-finite samples.
    unit : str
        Unit of ``frequency``.
    """

    frequency: np.ndarray
    psd: np.ndarray
    n_segments: int
    n_dropped: int = 0
    unit: str = "rotor frequencies"
    meta: dict = field(default_factory=dict)

    @property
    def df(self) -> float:
        return float(self.frequency[1] - self.frequency[0])


def segment_count(n_samples: int, nperseg: int, noverlap: int | None = None) -> int:
    """Number of Welch segments of ``nperseg`` samples (overlap ``noverlap``, default half) in ``n_samples``.

    Parameters
    ----------
    n_samples : int
        Length of the record.
    nperseg : int
        Samples per segment.
    noverlap : int, optional
        Samples shared by consecutive segments (default ``nperseg // 2``).

    Returns
    -------
    int
        Segments that fit (not positive if the record is shorter than one segment).
    """
    step = nperseg - (nperseg // 2 if noverlap is None else noverlap)
    return 1 + (int(n_samples) - nperseg) // step


@dataclass
class SegmentSpectra:
    """Windowed DFTs of the Welch segments of one or several signals (:func:`segment_spectra`).

    Attributes
    ----------
    frequency : ndarray, shape (n_freq,)
        Hz; the FFT grid in increasing order, or the frequencies asked for.
    X : ndarray, shape (..., n_seg, n_freq), complex
        ``sum_n w_n x_k[n] exp(-2 pi i f n / fs)`` of each kept segment ``k`` (leading axes = the signals).
    norm : float
        ``fs * sum_n w_n^2``: the density normalisation (module docstring).
    n_segments, n_dropped : int
        Segments averaged, and dropped for non-finite samples.
    """

    frequency: np.ndarray
    X: np.ndarray
    norm: float
    n_segments: int
    n_dropped: int = 0

    def cross(self, other: "SegmentSpectra | None" = None) -> np.ndarray:
        """``S_xy = mean_k conj(X_k) Y_k / norm`` elementwise over the signals, shape (..., n_freq), per Hz.

        ``other`` must come from the same segmentation (same signal length, ``nperseg``, overlap); None: ``S_xx``.

        Parameters
        ----------
        other : SegmentSpectra or None
            The ``y`` signals (leading axes broadcast against this one's); None: the auto-spectra.

        Returns
        -------
        ndarray, shape (..., n_freq)
            Cross-spectral density, (unit of x)(unit of y) per Hz; real for ``S_xx``.

        Raises
        ------
        ProcessingError
            The two were segmented differently.
        """
        if other is None:
            return (np.abs(self.X) ** 2).mean(axis=-2) / self.norm
        if other.X.shape[-2:] != self.X.shape[-2:]:
            raise ProcessingError(f"cross spectrum of differently segmented signals: {self.X.shape} vs {other.X.shape}")
        return np.mean(np.conj(self.X) * other.X, axis=-2) / self.norm

    def matrix(self) -> np.ndarray:
        """Cross-spectral matrix ``S_ij = mean_k X_ik conj(X_jk) / norm`` (= ``S_{x_j x_i}``) per Hz.

        Returns
        -------
        ndarray, shape (n_ch, n_ch, n_freq), complex, Hermitian in (i, j)
            For ``X`` of shape (n_ch, n_seg, n_freq).
        """
        X = np.moveaxis(self.X, -1, 0)  # (n_freq, n_ch, n_seg)
        S = X @ np.conj(np.swapaxes(X, -1, -2)) / X.shape[-1] / self.norm
        return np.moveaxis(S, 0, -1)


def segment_spectra(
    x: np.ndarray,
    fs: float,
    nperseg: int,
    noverlap: int | None = None,
    *,
    detrend: bool = True,
    frequencies=None,
    drop_nonfinite: bool = False,
    axis: int = -1,
) -> SegmentSpectra:
    """The one Welch segmentation and windowed DFT of the stage (normalisation in the module docstring).

    Parameters
    ----------
    x : array, shape (..., n_samples) with time along ``axis``
        Real or complex signal(s).
    fs : float
        Sample rate, Hz.
    nperseg : int
        Segment length, samples.
    noverlap : int, optional
        Overlap, samples (default ``nperseg // 2``).
    detrend : bool
        Remove each segment's mean (scipy's ``detrend='constant'``).
    frequencies : array_like, optional
        Signed frequencies, Hz, at which to evaluate the DFT exactly; default: the ``nperseg``-point FFT grid,
        returned in increasing order (``fftshift``).
    drop_nonfinite : bool
        Drop the segments with a non-finite sample in any signal (counted in ``n_dropped``).
    axis : int
        Time axis.

    Returns
    -------
    SegmentSpectra

    Raises
    ------
    ProcessingError
        ``nperseg`` longer than the signal, an overlap outside [0, nperseg), or no finite segment left.
    """
    x = np.moveaxis(np.asarray(x), axis, -1)
    n = x.shape[-1]
    if noverlap is None:
        noverlap = nperseg // 2
    if nperseg > n:
        raise ProcessingError(f"nperseg = {nperseg} exceeds the signal length {n} samples")
    if not 0 <= noverlap < nperseg:
        raise ProcessingError(f"noverlap must be in [0, nperseg); got {noverlap} for nperseg {nperseg}")
    n_seg = segment_count(n, nperseg, noverlap)
    idx = (np.arange(n_seg) * (nperseg - noverlap))[:, None] + np.arange(nperseg)[None, :]
    segs = x[..., idx]  # (..., n_seg, nperseg)
    n_good = n_seg
    if drop_nonfinite:
        finite = np.all(np.isfinite(segs), axis=tuple(range(segs.ndim - 2)) + (segs.ndim - 1,))  # (n_seg,)
        n_good = int(finite.sum())
        if n_good == 0:
            raise ProcessingError(f"no finite segment of {nperseg} samples among {n_seg} (NaN everywhere?)")
        segs = segs[..., finite, :]
    if detrend:
        segs = segs - segs.mean(axis=-1, keepdims=True)
    win = np.hanning(nperseg + 1)[:-1]  # periodic Hann, as scipy.signal.get_window('hann')
    if frequencies is None:
        freq = np.fft.fftshift(np.fft.fftfreq(nperseg, 1.0 / fs))
        X = np.fft.fftshift(np.fft.fft(segs * win, axis=-1), axes=-1)
    else:
        freq = np.atleast_1d(np.asarray(frequencies, float))
        E = win[:, None] * np.exp(-2j * np.pi * freq[None, :] * np.arange(nperseg)[:, None] / fs)
        X = segs @ E
    return SegmentSpectra(freq, X, float(fs * np.sum(win**2)), n_good, n_seg - n_good)


def welch_two_sided(
    x: np.ndarray,
    fs: float,
    *,
    nperseg: int = 512,
    noverlap: int | None = None,
    f_rotor_hz: float | None = None,
    axis: int = -1,
    detrend: bool = True,
) -> Spectrum:
    """Two-sided Welch PSD (Hann window, constant detrend) of real or complex signals.

    Equivalent to ``scipy.signal.welch(x, fs, 'hann', nperseg, noverlap, return_onesided=False,
    scaling='density')`` followed by ``fftshift``, for finite data; segments containing NaN are dropped.

    Parameters
    ----------
    x : array, shape (..., n_samples) with time along ``axis``
        Signal(s), e.g. complex harmonics ``c_n + i s_n``.
    fs : float
        Sample rate, Hz.
    nperseg : int
        Segment length (samples).
    noverlap : int, optional
        Overlap (samples), default ``nperseg // 2``.
    f_rotor_hz : float, optional
        Measured rotor shaft frequency; if given, frequencies are in rotor frequencies and the density
        is per rotor frequency.
    axis : int
        Time axis.
    detrend : bool
        Subtract each segment's mean (scipy's ``detrend='constant'``).

    Returns
    -------
    Spectrum
        ``psd`` has shape ``(..., n_freq)`` (time axis replaced by frequency, moved last).
    """
    seg = segment_spectra(x, fs, nperseg, noverlap, detrend=detrend, drop_nonfinite=True, axis=axis)
    freq, p = seg.frequency, seg.cross()
    unit = "Hz"
    if f_rotor_hz is not None:
        if not f_rotor_hz > 0:
            raise ProcessingError(f"rotor frequency must be positive, got {f_rotor_hz}")
        freq = freq / f_rotor_hz
        p = p * f_rotor_hz
        unit = "rotor frequencies"
    return Spectrum(freq, p, seg.n_segments, seg.n_dropped, unit)


def value_at(spectrum: Spectrum, f: float | np.ndarray) -> np.ndarray:
    """Linear interpolation of the density at frequency ``f`` (same unit as ``spectrum.frequency``).

    Parameters
    ----------
    spectrum : Spectrum
        PSD of shape (..., n_freq).
    f : float or array, shape (n_f,)
        Frequencies (Hz or rotor frequencies, as the spectrum).

    Returns
    -------
    ndarray, shape (..., n_f)
        Density at ``f`` (clamped to the end values outside the grid).
    """
    f = np.atleast_1d(np.asarray(f, float))
    p = np.asarray(spectrum.psd)
    flat = p.reshape(-1, p.shape[-1])
    out = np.stack([np.interp(f, spectrum.frequency, row) for row in flat])
    return out.reshape(p.shape[:-1] + f.shape)


def noise_floor(spectrum: Spectrum, width: float = 0.25) -> np.ndarray:
    """Smooth noise floor: running median of the density over ``width`` (frequency units).

    Narrow peaks (the modes, the 1 omega_r disturbance) are removed by the median; the result follows
    broadband noise. Shape as ``spectrum.psd``.

    Parameters
    ----------
    spectrum : Spectrum
    width : float
        Median window, in the spectrum's frequency unit (at least 3 bins, an odd number).

    Returns
    -------
    ndarray, shape of ``spectrum.psd``
        The floor, in the density's unit.
    """
    nbin = max(3, int(round(width / spectrum.df)) | 1)
    psd = np.asarray(spectrum.psd)
    if psd.shape[-1] == 0 or not np.all(np.isfinite(psd)):  # NaN has no rank: scipy's own filter decides
        from scipy.ndimage import median_filter

        return median_filter(psd, size=[1] * (psd.ndim - 1) + [nbin], mode="nearest")
    return _running_median(psd, nbin)


def _running_median(x: np.ndarray, nbin: int) -> np.ndarray:
    """Median of each ``nbin`` (odd) consecutive values along the last axis, the ends padded with the edge values:
    ``scipy.ndimage.median_filter(x, size=[1, ..., nbin], mode="nearest")`` of finite ``x``, the same elements
    (the middle of a sorted odd window is a value of it, no arithmetic) without importing scipy.ndimage (~0.8 s
    CPU for a noise or stall batch job)."""
    half = nbin // 2
    padded = np.pad(x, [(0, 0)] * (x.ndim - 1) + [(half, half)], mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(padded, nbin, axis=-1)
    return np.partition(windows, half, axis=-1)[..., half]


def snr(
    spectrum: Spectrum,
    *,
    band: tuple[float, float] = (-1.5, 1.5),
    exclude: tuple[float, ...] = (1.0, -1.0, 2.0, -2.0, 3.0, -3.0),
    exclude_width: float = 0.04,
    floor_width: float = 0.25,
) -> np.ndarray:
    """Signal-to-noise ratio of each signal (thesis §4.2.2, "the peak at 1 omega_r excluded").

    Noise is the broadband floor (running median, :func:`noise_floor`); signal is the power above the
    floor. Both are integrated over ``band``; bins within ``exclude_width`` of the rotor-harmonic
    disturbance frequencies ``exclude`` are left out of both.

    Parameters
    ----------
    spectrum : Spectrum
        Two-sided, frequency in rotor frequencies.
    band : (float, float)
        Integration band, rotor frequencies.
    exclude : tuple of float
        Rotor-harmonic disturbance frequencies left out, rotor frequencies.
    exclude_width : float
        Half-width left out around each, rotor frequencies.
    floor_width : float
        Width of the running median of :func:`noise_floor`, rotor frequencies.

    Returns
    -------
    snr : array, shape ``spectrum.psd.shape[:-1]``
        Linear power ratio (the thesis quotes e.g. 0.63 = -4 dB for the first harmonic).
    """
    f = spectrum.frequency
    sel = (f >= band[0]) & (f <= band[1])
    for fe in exclude:
        sel &= np.abs(f - fe) > exclude_width
    floor = noise_floor(spectrum, floor_width)
    signal = np.clip(spectrum.psd - floor, 0, None)[..., sel].sum(axis=-1)
    noise = floor[..., sel].sum(axis=-1)
    return signal / np.where(noise > 0, noise, np.inf)


def model_psd(transfer: np.ndarray, noise_intensity: float = 1.0) -> np.ndarray:
    """Analytical output PSD for white process noise: ``S_y(w) = |H(i w)|^2 S_w`` (Fig. 4.17).

    Parameters
    ----------
    transfer : complex array, shape (n_out, n_noise, n_freq)
        Frequency response from the process-noise inputs to the outputs.
    noise_intensity : float
        Two-sided density of each (independent, white) noise input.

    Returns
    -------
    psd : array, shape (n_out, n_freq)
    """
    h = np.asarray(transfer)
    return noise_intensity * np.sum(np.abs(h) ** 2, axis=1)


def psd_difference_db(a: np.ndarray, b: np.ndarray, tiny: float = 1e-300) -> np.ndarray:
    """``10 log10(a) - 10 log10(b)``, the Delta|PSD| of Eq. 5.9 in dB (a = HF, b = DF).

    Parameters
    ----------
    a, b : array
        PSDs (same unit, broadcastable shapes).
    tiny : float
        Floor of both before the logarithm (no -inf for empty bins).

    Returns
    -------
    ndarray
        Difference, dB.
    """
    return 10 * np.log10(np.maximum(a, tiny)) - 10 * np.log10(np.maximum(b, tiny))


def first_mode_from_psd(
    spectrum: Spectrum, harmonic: int = 1, band: tuple[float, float] = (0.15, 0.9), min_peak_ratio: float = 1.5
) -> float:
    """First-mode frequency from the PSD peak of a harmonic (thesis §4.2.2); NaN if no peak stands out.

    The peak of ``f * PSD`` (which flattens the 1/f background) in ``band`` at positive frequency is refined by
    a least-squares Lorentzian plus a ``b / f`` background over ``+-0.12`` around it. Far from stall the mode is
    well damped and buried in the noise (§4.2.2: SNR < 1); if the peak is less than ``min_peak_ratio``
    times the running-median noise floor (:func:`noise_floor`, width 0.5) there, NaN is returned rather than a
    noise maximum.

    Parameters
    ----------
    spectrum : Spectrum
        Two-sided PSD of the harmonics, ``psd`` shape (n_h, n_freq), frequency in rotor frequencies.
    harmonic : int
        Row of ``spectrum.psd``.
    band : (float, float)
        Positive-frequency search range, rotor frequencies.
    min_peak_ratio : float
        Least peak-to-floor ratio (linear power) for a peak to count.

    Returns
    -------
    float
        Frequency of the peak, rotor frequencies (the unrefined maximum if the Lorentzian fit is ill-posed);
        NaN if no peak stands out.
    """
    f = spectrum.frequency
    p = spectrum.psd[harmonic]
    sel = (f >= band[0]) & (f <= band[1])
    f0 = f[sel][np.argmax((p * np.abs(f))[sel])]
    win = (f > f0 - 0.12) & (f < f0 + 0.12) & (f > 0.05)
    fw, pw = f[win], p[win]

    def model(x):
        a, fc, g, b = x
        return a / ((fw - fc) ** 2 + g**2) + b / fw

    x0 = [np.max(pw) * 0.02**2, f0, 0.03, np.min(pw) * fw.min()]
    floor = noise_floor(spectrum, 0.5)[harmonic]
    k0 = int(np.argmin(np.abs(f - f0)))
    if p[k0] < min_peak_ratio * floor[k0]:
        log.info("harmonic %d: no first-mode peak above %.1f x the noise floor in %s", harmonic, min_peak_ratio, band)
        return float("nan")
    from scipy.optimize import least_squares

    try:
        r = least_squares(
            lambda x: np.log(np.maximum(model(x), 1e-300)) - np.log(pw),
            x0,
            bounds=([0, f0 - 0.1, 1e-3, 0], [np.inf, f0 + 0.1, 0.3, np.inf]),
        )
        return float(r.x[1])
    except ValueError:
        return float(f0)
