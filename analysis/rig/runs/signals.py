"""The signals that drive a simulated run: process noise, the excitation, the disturbances at the measurement plane.

* process noise ``[dp_t1 (2N+1), dp_s6]`` with a ``1/f`` spectrum (§4.3), harmonics decaying;
* the commanded excitation at the 12 vanes (counter- or co-rotating travelling wave of one harmonic);
* a once-per-revolution pattern (``+1 omega_r`` in harmonics 0..3, stronger with distortion, §4.2.2) and a
  rotor-locked modulation ``dphi (1 + eps cos(theta - tau))`` of the flow perturbation (sidebands ``omega_r ± omega_1``).
"""

from __future__ import annotations

import numpy as np

from analysis import fourier
from analysis.rig.instruments import one_over_f_noise

__all__ = ["process_noise", "excitation", "once_per_rev_amplitudes", "disturbance_terms"]


def process_noise(sim, rng, n_sim, m) -> np.ndarray:
    """Process noise at the simulation rate, shape (n_sim, m + 1): ``m = 2N+1`` inlet total-pressure
    coefficients (rms ``p_t1_rms e^{-harmonic_decay n}``) and the plenum pressure (``p_s6_rms``), over ``rho u_w^2``."""
    pc = sim.s["process_noise"]
    f_min = pc["f_min_rotor"] * sim.rig.rotor_frequency_hz
    W = one_over_f_noise(rng, n_sim, m + 1, sim.fs, f_min)
    hidx = fourier.harmonic_index(sim.N)
    W[:, :m] *= pc["p_t1_rms"] * np.exp(-pc["harmonic_decay"] * hidx)[None, :]
    W[:, m] *= pc["p_s6_rms"]
    return W


def excitation(sim, row, t) -> np.ndarray:
    """Commanded excitation at the vanes, shape (n, 12), degrees, at times ``t`` (s, shape (n,)); zero unless forced."""
    if row["kind"] != "forced":
        return np.zeros((t.size, 12))
    q = int(row["excitation_harmonic"])
    f = float(row["excitation_frequency"]) * sim.rig.rotor_frequency_hz
    amp = float(row["excitation_amplitude_deg"])
    sign = {"counter": 1.0, "co": -1.0, "none": -1.0}[row["excitation_direction"]]
    # counter-rotating: cos(q theta + w t) (complex harmonic ~ e^{-i w t}); co-rotating: cos(q theta - w t)
    return amp * np.cos(q * sim.theta_a[None, :] + sign * 2 * np.pi * f * t[:, None])


def once_per_rev_amplitudes(sim, row) -> np.ndarray:
    """Once-per-revolution amplitudes of harmonics 0..3 (flow coefficient), shape (4,): uniform part + per dynamic head."""
    c = sim.s["once_per_rev"]
    return np.asarray(c["uniform"]) + float(row["distortion_magnitude"]) * np.asarray(c["per_dynamic_head"])


def disturbance_terms(sim, row, rng, tau):
    """Once-per-revolution additive pattern and the rotor-locked modulation factor at the hot-wires.

    Parameters
    ----------
    tau : ndarray, shape (n,)
        Nondimensional time.

    Returns
    -------
    d, modulation : ndarray, shape (n, 16)
    """
    amp = once_per_rev_amplitudes(sim, row)
    phase = rng.uniform(0, 2 * np.pi, 4)
    c, s = np.cos(tau), np.sin(tau)
    d = np.zeros((tau.size, 16))
    for n in range(4):
        # complex harmonic a e^{i(tau + phase)} -> f(theta) = Re(a e^{i(tau + phase)} e^{-i n theta})
        #   = a [cos(tau + phase) cos(n theta) + sin(tau + phase) sin(n theta)]
        cn, sn = np.cos(n * sim.theta_s - phase[n]), np.sin(n * sim.theta_s - phase[n])
        d += amp[n] * (np.outer(c, cn) + np.outer(s, sn))
    eps = float(sim.s["modulation"]["epsilon"])
    phase_m = rng.uniform(0, 2 * np.pi)
    # 1 + eps cos(theta - tau - phase_m)
    modulation = 1.0 + eps * (np.outer(c, np.cos(sim.theta_s - phase_m)) + np.outer(s, np.sin(sim.theta_s - phase_m)))
    return d, modulation
