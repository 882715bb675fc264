"""Spatial harmonic decomposition of the hot-wire array (thesis §3.5, §4.2.1, Figs 4.10, 4.12-4.14).

Convention (thesis Eq. 3.75, defined once here for the sensor array): a perturbation around the annulus

    f(theta) = f_0 + sum_n c_n cos(n theta) + s_n sin(n theta),   theta positive with the rotor,

has complex harmonics ``f_n = c_n + i s_n`` (``f_0`` real). A wave ``cos(n theta - w t)`` travelling WITH the
rotor gives ``f_n = exp(+i w t)``: co-rotating waves sit at positive frequency. (numpy's FFT convention
``sum_k v_k exp(-i n theta_k)`` is the complex conjugate; it is never used here.)

The estimator is a least-squares fit of harmonics 0..n_max to the working sensors, so a dead or excluded
wire is handled explicitly (the fit uses the remaining wires) and, for a complete equally spaced array,
the result equals the DFT exactly.
"""

from __future__ import annotations

import numpy as np

from analysis import fourier
from analysis.processing import ProcessingError

__all__ = [
    "sensor_harmonics",
    "fit_condition",
    "scale_to_compressor_face",
    "unwrapped_phase",
    "phase_speed",
    "perturbation_std_by_sign",
    "wave_envelope",
    "stall_onset_index",
]


def sensor_harmonics(
    values: np.ndarray,
    angles_deg: np.ndarray,
    n_max: int = 3,
    *,
    axis: int = -1,
    valid: np.ndarray | None = None,
    n_fit: int | str | None = None,
    max_cond: float = 10.0,
) -> np.ndarray:
    """Complex spatial harmonics ``c_n + i s_n`` of a sensor array (thesis Eq. 3.75).

    Parameters
    ----------
    values : array, shape (..., n_sensors, ...)
        Sensor signals (e.g. flow coefficient perturbations); sensors along ``axis``.
    angles_deg : array, shape (n_sensors,)
        Sensor angles in degrees, positive with the rotor.
    n_max : int
        Highest harmonic returned. Needs ``2 n_max + 1 <= number of valid sensors``.
    axis : int
        Sensor axis of ``values`` (default last).
    valid : bool array, shape (n_sensors,), optional
        Sensors used in the fit; excluded sensors (dead wires) are ignored, never zero-filled.
    n_fit : int, "auto" or None
        Harmonics fitted (>= n_max; only 0..n_max are returned). With a gap in the ring the lower harmonics
        are no longer orthogonal to the higher ones, so fitting only 0..n_max lets harmonics n_max+1.. leak
        into them; ``"auto"`` fits the most harmonics (up to ``(n_valid - 1) // 2`` and 7) whose design
        matrix has a condition number (relative to a full ring) below ``max_cond``. For a complete equally
        spaced ring the result is the DFT whatever ``n_fit``. None (default): fit exactly 0..n_max — with a
        large gap higher harmonics leak in, but fitting more of them amplifies the noise by the condition
        number (see :func:`fit_condition`); the pipeline flags the run instead.
    max_cond : float
        With ``n_fit="auto"``: the largest condition number of the fit relative to a full ring (dimensionless).

    Returns
    -------
    harmonics : complex array, shape (..., n_max + 1, ...)
        Harmonic axis replaces the sensor axis; index 0 is the (real) mean ``f_0``, index n >= 1 is
        ``c_n + i s_n``.
    """
    values = np.asarray(values, dtype=float)
    angles = np.asarray(angles_deg, dtype=float)
    x = np.moveaxis(values, axis, -1)
    if x.shape[-1] != angles.size:
        raise ProcessingError(f"sensor axis has {x.shape[-1]} entries but {angles.size} sensor angles were given")
    keep = np.ones(angles.size, bool) if valid is None else np.asarray(valid, bool)
    if keep.shape != angles.shape:
        raise ProcessingError(f"valid mask has shape {keep.shape}, expected {angles.shape}")
    n_valid = int(keep.sum())
    if 2 * n_max + 1 > n_valid:
        raise ProcessingError(f"harmonics 0..{n_max} need at least {2 * n_max + 1} working sensors, found {n_valid}")
    th = np.deg2rad(angles[keep])
    n_use = n_max
    if n_fit == "auto":
        for n_try in range(min(7, (n_valid - 1) // 2), n_max, -1):
            sv = np.linalg.svd(fourier.synthesis_matrix(n_try, th), compute_uv=False)
            # a full ring has singular values sqrt(K) (mean) and sqrt(K/2): normalise by that ratio
            if sv[-1] > 0 and sv[0] / sv[-1] <= max_cond * np.sqrt(2.0):
                n_use = n_try
                break
    elif n_fit is not None:
        n_use = max(n_max, int(n_fit))
    M = fourier.synthesis_matrix(n_use, th)
    pinv = np.linalg.pinv(M)[: 2 * n_max + 1]  # (2n+1, n_valid)
    coeffs = x[..., keep] @ pinv.T  # (..., 2n+1)
    return np.moveaxis(fourier.to_complex_harmonics(coeffs), -1, axis)


def fit_condition(angles_deg: np.ndarray, n_max: int, valid: np.ndarray | None = None) -> float:
    """Condition number of the harmonic fit relative to a complete ring (1.0 for equally spaced sensors).

    Parameters
    ----------
    angles_deg : array, shape (n_sensors,)
        Sensor angles, deg, positive with the rotor.
    n_max : int
        Highest harmonic fitted.
    valid : bool array, shape (n_sensors,), optional
        Sensors in the fit (default all).

    Returns
    -------
    float
        ``sigma_max / sigma_min / sqrt(2)`` of the design matrix (dimensionless); inf if it is singular.
    """
    a = np.asarray(angles_deg, float)
    keep = np.ones(a.size, bool) if valid is None else np.asarray(valid, bool)
    sv = np.linalg.svd(fourier.synthesis_matrix(n_max, np.deg2rad(a[keep])), compute_uv=False)
    return float(sv[0] / sv[-1] / np.sqrt(2.0)) if sv[-1] > 0 else float("inf")


def scale_to_compressor_face(harmonics: np.ndarray, x_m: float, *, axis: int = -1) -> np.ndarray:
    """Scale harmonic n by ``exp(+n |x_m|)`` so that magnitudes are those seen by the compressor (§4.2.1).

    The upstream potential field decays as ``exp(n x)`` (x < 0 upstream), so the hot-wires at ``x_m`` see
    harmonic n attenuated by ``exp(-n |x_m|)``.

    Parameters
    ----------
    harmonics : complex array, harmonic index along ``axis`` (0..n_max).
    x_m : float
        Nondimensional axial station of the sensors (mean radii; sign ignored).
    axis : int
        Harmonic axis of ``harmonics``.

    Returns
    -------
    complex array, same shape as ``harmonics``
        Harmonic n multiplied by ``exp(n |x_m|)``.
    """
    h = np.moveaxis(np.asarray(harmonics), axis, -1)
    gain = np.exp(np.arange(h.shape[-1]) * abs(float(x_m)))
    return np.moveaxis(h * gain, -1, axis)


def unwrapped_phase(harmonic: np.ndarray) -> np.ndarray:
    """Unwrapped phase (rad) of a complex harmonic time series, shape (n_samples,).

    Parameters
    ----------
    harmonic : complex array, shape (n_samples,)
        ``c_n + i s_n`` of one harmonic over time.

    Returns
    -------
    array, shape (n_samples,)
        Phase, rad, without 2 pi jumps (increasing for a co-rotating wave).
    """
    return np.unwrap(np.angle(np.asarray(harmonic)))


def phase_speed(harmonic: np.ndarray, tau: np.ndarray, n: int, window: tuple[float, float] | None = None) -> float:
    """Phase speed of harmonic n by least squares on its unwrapped phase (Fig. 4.14).

    Parameters
    ----------
    harmonic : complex array, shape (n_samples,)
        ``c_n + i s_n`` over time.
    tau : array, shape (n_samples,)
        Nondimensional time ``tau = 2 pi f_rotor t`` (one rotor revolution = 2 pi).
    n : int
        Harmonic number (>= 1).
    window : (tau_start, tau_end), optional
        Fit range (the thesis uses -15 < tau < -5 before stall).

    Returns
    -------
    speed : float
        Wave speed in rotor frequencies (fraction of rotor speed); positive = with the rotor.
        The phase of ``c_n + i s_n`` grows at ``n * speed`` rad per unit tau.
    """
    if n < 1:
        raise ProcessingError(f"phase speed needs a harmonic n >= 1, got {n}")
    tau = np.asarray(tau, float)
    sel = np.ones(tau.shape, bool) if window is None else (tau >= window[0]) & (tau <= window[1])
    sel &= np.isfinite(np.asarray(harmonic))
    if sel.sum() < 3:
        raise ProcessingError(f"phase-speed window {window} holds {int(sel.sum())} samples, need >= 3")
    ph = unwrapped_phase(np.asarray(harmonic)[sel])
    slope = np.polyfit(tau[sel], ph, 1)[0]
    return float(slope / n)


def perturbation_std_by_sign(dphi: np.ndarray, *, axis: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Standard deviations of the positive and the negative perturbations per sensor (Fig. 4.13).

    ``STD+ = sqrt(mean(dphi^2 | dphi > 0))`` and likewise for ``dphi < 0``; NaN samples are ignored.

    Parameters
    ----------
    dphi : array, shape (n_samples, n_sensors) for ``axis=0``
        Perturbations about each sensor's mean.
    axis : int
        Time axis of ``dphi``.

    Returns
    -------
    std_pos, std_neg : arrays, shape (n_sensors,)
    """
    x = np.moveaxis(np.asarray(dphi, float), axis, 0)
    finite = np.isfinite(x)
    pos = finite & (x > 0)
    neg = finite & (x < 0)
    x0 = np.where(finite, x, 0.0)
    std_pos = np.sqrt(np.sum(np.where(pos, x0**2, 0), axis=0) / np.maximum(pos.sum(axis=0), 1))
    std_neg = np.sqrt(np.sum(np.where(neg, x0**2, 0), axis=0) / np.maximum(neg.sum(axis=0), 1))
    return std_pos, std_neg


def wave_envelope(
    mode_real_layout: np.ndarray, angles_deg: np.ndarray, n_times: int = 5
) -> tuple[np.ndarray, np.ndarray]:
    """Wave forms and envelope of a single-frequency mode around the annulus (Eqs. 4.6-4.8, Fig. 4.10).

    Parameters
    ----------
    mode_real_layout : complex array, shape (2 n_max + 1,)
        Flow-coefficient part of an eigenvector in the real layout ``[v0, vc1, vs1, ...]`` (Eq. 4.7):
        ``delta phi(theta, t) = Re[(v0 + sum_n vcn cos n theta + vsn sin n theta) exp(i w t)]``.
    angles_deg : array, shape (n_angles,)
    n_times : int
        Number of wave forms equally spaced over one period (the thesis shows five).

    Returns
    -------
    waves : array, shape (n_times, n_angles)
        ``delta phi(theta, t_j)``.
    envelope : array, shape (n_angles,)
        Amplitude ``|v(theta)|`` of the oscillation at each angle (maximum over a period).
    """
    v = np.asarray(mode_real_layout, complex)
    if v.ndim != 1 or v.size % 2 != 1:
        raise ProcessingError(f"mode must be 1-D of odd length 2 n_max + 1, got shape {v.shape}")
    M = fourier.synthesis_matrix((v.size - 1) // 2, np.deg2rad(np.asarray(angles_deg, float)))
    shape = M @ v  # complex (n_angles,)
    phases = np.linspace(0, 2 * np.pi, n_times, endpoint=False)
    waves = np.real(np.exp(1j * phases)[:, None] * shape[None, :])
    return waves, np.abs(shape)


def stall_onset_index(values: np.ndarray, limit: float, *, axis: int = 0) -> int | None:
    """First sample where any sensor's |perturbation| exceeds ``limit`` (time origin of Fig. 4.12).

    Parameters
    ----------
    values : array, shape (n_samples, n_sensors) for ``axis=0``
    limit : float
        The "arbitrary large limit" of §4.2.1 (same units as ``values``).
    axis : int
        Time axis of ``values``.

    Returns
    -------
    index : int or None
        None if the limit is never exceeded (the run did not stall).
    """
    x = np.moveaxis(np.asarray(values, float), axis, 0)
    over = np.any(np.abs(np.nan_to_num(x)) > limit, axis=tuple(range(1, x.ndim)))
    idx = np.flatnonzero(over)
    return int(idx[0]) if idx.size else None
