"""Model predictions drawn beside the measurements (XHG model of :mod:`analysis.model`).

Frequencies are nondimensional ``omega`` (rotor frequencies, since the rotor turns at 1 rad per unit tau).
"""

from __future__ import annotations

import functools

import numpy as np

__all__ = ["linear_model", "model_transfer", "model_process_noise_psd", "first_mode", "model_stall_flow",
           "mode_shape_real_layout"]


@functools.lru_cache(maxsize=16)
def _cached(compressor_yaml: str, magnitude: float, extent_deg: float, center_deg: float, mean_flow: float,
            n_steady: int, n_perturbation: int):
    from analysis.model import Compressor, Distortion, linearize, solve_steady_state

    comp = Compressor.from_yaml(compressor_yaml)
    dist = Distortion.square(magnitude=magnitude, extent_deg=extent_deg, center_deg=center_deg)
    op = solve_steady_state(comp, dist, mean_flow=mean_flow, model="xhg", n_steady=n_steady)
    return op, linearize(op, n_perturbation=n_perturbation)


def linear_model(compressor_yaml, magnitude, extent_deg, mean_flow, *, center_deg=180.0, n_steady=32, n_perturbation=16):
    """(steady state, linear model) of the XHG model at one operating point (cached)."""
    return _cached(str(compressor_yaml), float(magnitude), float(extent_deg), float(center_deg), float(mean_flow),
                   int(n_steady), int(n_perturbation))


def model_transfer(lin, omega: np.ndarray) -> np.ndarray:
    """Complex transfer functions g_pq, harmonics 0..3 -> 0..3, shape (4, 4, n_omega)."""
    return lin.transfer_function(np.asarray(omega, float), outputs=(0, 1, 2, 3), inputs=(0, 1, 2, 3))


def model_process_noise_psd(lin, omega: np.ndarray, harmonic: int = 1, *, noise: str = "dp_t1") -> np.ndarray:
    """Analytical two-sided PSD of flow harmonic ``harmonic`` at x_m for white process noise (Fig. 4.17).

    ``S(w) = sum_j |H_j(i w)|^2`` over the noise inputs j with unit intensity each: every real coefficient of
    the far-upstream total pressure ``dp_t1`` (``noise="dp_t1"``) or the throttle-exit ``dp_s6``
    (``noise="dp_s6"``); ``H`` from :meth:`analysis.model.LinearModel.process_noise_response`.
    """
    H = lin.process_noise_response(np.asarray(omega, float), outputs=(harmonic,))[0]  # (2N+2, n_freq)
    H = H[:-1] if noise == "dp_t1" else H[-1:]
    return np.sum(np.abs(H) ** 2, axis=0)


def first_mode(lin, max_harmonic: int = 3):
    """Least-stable mode with dominant harmonic <= max_harmonic (the "first mode" of §4.2.1)."""
    return lin.least_stable(max_harmonic=max_harmonic)


def mode_shape_real_layout(lin, mode, n_max: int = 3) -> np.ndarray:
    """Flow-coefficient part of a mode's eigenvector in the real layout ``[v0, vc1, vs1, ...]`` (Eq. 4.7)."""
    v = np.asarray(mode.eigenvector)
    y = np.asarray(lin.C) @ v  # flow coefficients at the compressor face, real layout
    return y[: 2 * n_max + 1]


def model_stall_flow(compressor_yaml, magnitude, extent_deg, *, center_deg=180.0) -> float:
    """XHG stalling flow coefficient (Table 4.1 model column)."""
    from analysis.model import Compressor, Distortion, stall_point

    comp = Compressor.from_yaml(str(compressor_yaml))
    dist = Distortion.square(magnitude=magnitude, extent_deg=extent_deg, center_deg=center_deg)
    return float(stall_point(comp, dist, model="xhg").mean_flow)
