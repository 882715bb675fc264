"""Model predictions drawn beside the measurements (XHG model of :mod:`analysis.model`).

The model at an operating point is the one of Chapter 3: built by :meth:`analysis.model.ModelSettings.operating_point`
with the numerics of the ``model:`` config section (:func:`model_overlay_settings`), the distortion of a run
from its run-sheet row or FRD metadata by :meth:`analysis.model.Distortion.from_run_row`.

Frequencies are nondimensional ``omega`` (rotor frequencies, since the rotor turns at 1 rad per unit tau).
"""

from __future__ import annotations

import functools

import numpy as np

from analysis.model import Compressor, Distortion, ModelSettings, OperatingPoint

__all__ = [
    "model_overlay_settings",
    "linear_model",
    "row_operating_point",
    "model_transfer",
    "model_process_noise_psd",
    "first_mode",
    "model_stall_flow",
    "mode_shape_real_layout",
]


def model_overlay_settings(model_cfg: dict) -> ModelSettings:
    """The numerics of the model overlays: those of Chapter 3, from the ``model:`` config section.

    Parameters
    ----------
    model_cfg : dict
        ``config["model"]`` (keys of :meth:`analysis.model.ModelSettings.from_config`).

    Returns
    -------
    ModelSettings
        Harmonics, tolerance, dynamic-head reference and loss options of the model.
    """
    return ModelSettings.from_config(model_cfg)


@functools.lru_cache(maxsize=16)
def _compressor(compressor_yaml: str) -> Compressor:
    return Compressor.from_yaml(compressor_yaml)


@functools.lru_cache(maxsize=16)
def _cached(compressor_yaml: str, distortion: Distortion, mean_flow: float, settings: ModelSettings) -> OperatingPoint:
    return settings.operating_point(_compressor(compressor_yaml), distortion, mean_flow)


def linear_model(
    compressor_yaml, magnitude, extent_deg, mean_flow, *, center_deg=180.0, settings: ModelSettings | None = None
) -> OperatingPoint:
    """(steady state, linear model) of the model at one operating point (cached).

    Parameters
    ----------
    compressor_yaml : str or path
        Compressor file (``config/compressors/*.yaml``).
    magnitude, extent_deg, center_deg : float
        Square distortion: inlet dynamic heads (0 = uniform), extent and centre in degrees.
    mean_flow : float
        Mean flow coefficient φ (dimensionless).
    settings : ModelSettings, optional
        Numerics; pass :func:`model_overlay_settings` of the config (None: the documented defaults).

    Returns
    -------
    OperatingPoint
        ``(steady, linear)``.
    """
    dist = Distortion.square(magnitude=float(magnitude), extent_deg=float(extent_deg), center_deg=float(center_deg))
    return _cached(str(compressor_yaml), dist, float(mean_flow), settings or ModelSettings())


def row_operating_point(
    compressor_yaml, row, *, settings: ModelSettings | None = None, mean_flow: float | None = None
) -> OperatingPoint:
    """The model at the operating point of a run-sheet row or an FRD's metadata (cached).

    Parameters
    ----------
    compressor_yaml : str or path
        Compressor file (``config/compressors/*.yaml``).
    row : mapping
        ``distortion_magnitude``, ``distortion_extent_deg``, ``screen_angle_deg`` (optional), ``mean_flow``
        (:meth:`analysis.model.Distortion.from_run_row`).
    settings : ModelSettings, optional
        As in :func:`linear_model`.
    mean_flow : float, optional
        Another mean flow than the row's.

    Returns
    -------
    OperatingPoint
        ``(steady, linear)``.
    """
    phi = float(row["mean_flow"] if mean_flow is None else mean_flow)
    return _cached(str(compressor_yaml), Distortion.from_run_row(row), phi, settings or ModelSettings())


def model_transfer(lin, omega: np.ndarray) -> np.ndarray:
    """Complex transfer functions g_pq of the model from AGV harmonic q to flow harmonic p, harmonics 0..3.

    Parameters
    ----------
    lin : LinearModel
        The linear model at the operating point (second item of :func:`linear_model`).
    omega : (n_omega,) array
        Signed frequencies, rotor frequencies (positive = co-rotating wave).

    Returns
    -------
    (4, 4, n_omega) complex array
        ``g[p, q, k]``: flow harmonic p at x_m per AGV deflection harmonic q (``[output, input, frequency]``).
    """
    return lin.transfer_function(np.asarray(omega, float), outputs=(0, 1, 2, 3), inputs=(0, 1, 2, 3))


def model_process_noise_psd(lin, omega: np.ndarray, harmonic: int = 1, *, noise: str = "dp_t1") -> np.ndarray:
    """Analytical two-sided PSD of flow harmonic ``harmonic`` at x_m for white process noise (Fig. 4.17).

    ``S(w) = sum_j |H_j(i w)|^2`` over the noise inputs j with unit intensity each: every real coefficient of
    the far-upstream total pressure ``dp_t1`` (``noise="dp_t1"``) or the throttle-exit ``dp_s6``
    (``noise="dp_s6"``); ``H`` from :meth:`analysis.model.LinearModel.process_noise_response`.

    Parameters
    ----------
    lin : LinearModel
        The linear model at the operating point.
    omega : (n_omega,) array
        Signed frequencies, rotor frequencies.
    harmonic : int
        The flow harmonic n whose PSD is returned.
    noise : {"dp_t1", "dp_s6"}
        Where the white noise enters: far-upstream total pressure or throttle-exit static pressure.

    Returns
    -------
    (n_omega,) array
        The PSD (dimensionless flow coefficient squared per unit noise intensity), at each ``omega``.
    """
    H = lin.process_noise_response(np.asarray(omega, float), outputs=(harmonic,))[0]  # (2N+2, n_freq)
    H = H[:-1] if noise == "dp_t1" else H[-1:]
    return np.sum(np.abs(H) ** 2, axis=0)


def first_mode(lin, max_harmonic: int = 3):
    """Least-stable mode with dominant harmonic <= max_harmonic (the "first mode" of §4.2.1).

    Parameters
    ----------
    lin : LinearModel
        The linear model at the operating point.
    max_harmonic : int
        Highest dominant harmonic n of a mode that counts (plenum pressure counts as 0).

    Returns
    -------
    Mode
        The mode; ``eigenvalue`` in the complex-harmonic convention (imaginary part: rotor frequencies, positive =
        co-rotating).

    Raises
    ------
    ValueError
        No mode has its dominant harmonic ``<= max_harmonic``.
    """
    return lin.least_stable(max_harmonic=max_harmonic)


def mode_shape_real_layout(lin, mode, n_max: int = 3) -> np.ndarray:
    """Flow-coefficient part of a mode's eigenvector in the real layout ``[v0, vc1, vs1, ...]`` (Eq. 4.7).

    Parameters
    ----------
    lin : LinearModel
        The linear model whose mode it is (its output matrix ``C`` gives the flow coefficients).
    mode : Mode
        The mode (e.g. :func:`first_mode`).
    n_max : int
        Highest harmonic n kept.

    Returns
    -------
    (2 n_max + 1,) complex array
        Flow-coefficient coefficients ``[v0, vc1, vs1, ..., vc_n_max, vs_n_max]`` at the compressor face.
    """
    v = np.asarray(mode.eigenvector)
    y = np.asarray(lin.C) @ v  # flow coefficients at the compressor face, real layout
    return y[: 2 * n_max + 1]


def model_stall_flow(
    compressor_yaml, magnitude, extent_deg, *, center_deg=180.0, settings: ModelSettings | None = None
) -> float:
    """Stalling flow coefficient of the model (Table 4.1 model column) with ``settings`` (as :func:`linear_model`).

    Parameters
    ----------
    compressor_yaml, magnitude, extent_deg, center_deg : str or path, float
        The compressor file and the square distortion (dynamic heads, deg), as in :func:`linear_model`.
    settings : ModelSettings, optional
        Numerics (:func:`model_overlay_settings`); None: the documented defaults.

    Returns
    -------
    float
        Mean flow coefficient φ (dimensionless) of the model's stall point.

    Raises
    ------
    ValueError
        No stall point in the search range (or the steady state does not converge).
    """
    dist = Distortion.square(magnitude=float(magnitude), extent_deg=float(extent_deg), center_deg=float(center_deg))
    return float((settings or ModelSettings()).stall_point(_compressor(str(compressor_yaml)), dist).mean_flow)
